#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <hdf5.h>

#include "io/h5info.h"

typedef struct info_file {
    hid_t file;
    long P;
    int nmax;
    double *position;
    int *n_out, *mode;
    unsigned char *complete;
} info_file;

static int read_attr_string(hid_t loc, const char *name, char *buf, size_t n)
{
    buf[0] = '\0';
    hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
    if (a < 0)
        return -1;
    hid_t t = H5Aget_type(a);
    herr_t r = -1;
    if (t >= 0 && H5Tis_variable_str(t) > 0) {
        char *value = NULL;
        hid_t mem = H5Tcopy(H5T_C_S1);
        if (mem >= 0 && H5Tset_size(mem, H5T_VARIABLE) >= 0 && H5Tset_cset(mem, H5Tget_cset(t)) >= 0)
            r = H5Aread(a, mem, &value);
        if (r >= 0 && value) {
            snprintf(buf, n, "%s", value);
            H5free_memory(value);
        }
        if (mem >= 0)
            H5Tclose(mem);
    }
    if (t >= 0)
        H5Tclose(t);
    H5Aclose(a);
    return r < 0 ? -1 : 0;
}

static long long read_attr_long(hid_t loc, const char *name)
{
    long long v = -1;
    hid_t a = H5Aopen(loc, name, H5P_DEFAULT);
    if (a >= 0) {
        if (H5Aread(a, H5T_NATIVE_LLONG, &v) < 0)
            v = -1;
        H5Aclose(a);
    }
    return v;
}

/* Read a whole dataset into a new buffer; dims[0..rank) returned. */
static void *read_all(hid_t file, const char *name, hid_t memtype, size_t elem, hsize_t *dims, int *rank)
{
    hid_t ds = H5Dopen2(file, name, H5P_DEFAULT);
    if (ds < 0)
        return NULL;
    hid_t sp = H5Dget_space(ds);
    hsize_t d[3] = {1, 1, 1};
    int r = H5Sget_simple_extent_ndims(sp);
    if (r < 0 || r > 3) { /* not one of ours: the schema has at most 3 dimensions */
        H5Sclose(sp);
        H5Dclose(ds);
        return NULL;
    }
    r = H5Sget_simple_extent_dims(sp, d, NULL);
    size_t n = (size_t)d[0] * (r > 1 ? d[1] : 1) * (r > 2 ? d[2] : 1);
    void *buf = r >= 0 ? calloc(n ? n : 1, elem) : NULL;
    if (buf && H5Dread(ds, memtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) < 0) {
        free(buf);
        buf = NULL;
    }
    H5Sclose(sp);
    H5Dclose(ds);
    if (dims)
        memcpy(dims, d, sizeof d);
    if (rank)
        *rank = r;
    return buf;
}

static void describe_point(const info_file *f, long p, char *buf, size_t n)
{
    size_t used = (size_t)snprintf(buf, n, "point %ld: ", p);
    if (f->mode[p] > 0 && used < n)
        used += (size_t)snprintf(buf + used, n - used, "mode %d, ", f->mode[p]);
    if (used < n)
        used += (size_t)snprintf(buf + used, n - used, "%d outrigger%s at", f->n_out[p],
                                 f->n_out[p] == 1 ? "" : "s");
    for (int k = 0; k < f->n_out[p] && used < n; ++k)
        used += (size_t)snprintf(buf + used, n - used, " %.4g", f->position[p * f->nmax + k]);
}

static herr_t list_obs(hid_t g, const char *name, const H5L_info_t *info, void *data)
{
    (void)info;
    hid_t sub = H5Gopen2(g, name, H5P_DEFAULT); /* only the observables are groups */
    if (sub >= 0) {
        H5Gclose(sub);
        char (*names)[32] = data;
        for (int i = 0; i < 16; ++i)
            if (!names[i][0]) {
                snprintf(names[i], 32, "%s", name);
                break;
            }
    }
    return 0;
}

/* The best (smallest) complete point of one statistic; same points per mode when swept. */
static void print_best(FILE *out, const info_file *f, const char *obs, const char *stat)
{
    char path[96];
    snprintf(path, sizeof path, "results/%s/%s", obs, stat);
    hsize_t dims[3];
    double *v = read_all(f->file, path, H5T_NATIVE_DOUBLE, sizeof(double), dims, NULL);
    if (!v || (long)dims[0] != f->P) {
        if (v)
            fprintf(out, "  %s has %llu rows, not one per design point: skipped\n", path,
                    (unsigned long long)dims[0]);
        free(v);
        return;
    }
    int modes[8] = {0}, n_modes = 0;
    for (long p = 0; p < f->P; ++p) {
        int seen = 0;
        for (int i = 0; i < n_modes; ++i)
            seen |= modes[i] == f->mode[p];
        if (!seen && n_modes < 8)
            modes[n_modes++] = f->mode[p];
    }
    for (int i = 0; i < n_modes; ++i) {
        long best = -1;
        for (long p = 0; p < f->P; ++p)
            if (f->mode[p] == modes[i] && f->complete[p] && isfinite(v[p]) && (best < 0 || v[p] < v[best]))
                best = p;
        if (best < 0)
            continue;
        char desc[200];
        describe_point(f, best, desc, sizeof desc);
        fprintf(out, "  lowest %s/%s%s%.0d: %.6g  (%s)\n", obs, stat, modes[i] ? " in mode " : "",
                modes[i], v[best], desc);
    }
    free(v);
}

int pg_h5_info(const char *path, FILE *out, pg_error *err)
{
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL);
    info_file f = {0};
    if (H5Fis_hdf5(path) <= 0)
        return PG_FAIL(err, PG_EINPUT, "%s: not a readable HDF5 file", path);
    f.file = H5Fopen(path, H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f.file < 0)
        return PG_FAIL(err, PG_EINPUT, "%s: cannot open", path);
    long long version = read_attr_long(f.file, "schema_version");
    if (version != 1) {
        H5Fclose(f.file);
        return PG_FAIL(err, PG_EINPUT, "%s: not a pagoda result file of schema version 1 (found %lld)",
                       path, version);
    }
    char name[256], model[64], form[64], integ[64], created[64], commit[64], unit[16];
    read_attr_string(f.file, "job_file", name, sizeof name);
    read_attr_string(f.file, "model", model, sizeof model);
    read_attr_string(f.file, "form", form, sizeof form);
    read_attr_string(f.file, "integrator", integ, sizeof integ);
    read_attr_string(f.file, "created_utc", created, sizeof created);
    read_attr_string(f.file, "git_commit", commit, sizeof commit);
    read_attr_string(f.file, "time_unit", unit, sizeof unit);
    hsize_t dims[3];
    int rank = 0;
    f.position = read_all(f.file, "design/position", H5T_NATIVE_DOUBLE, sizeof(double), dims, &rank);
    f.nmax = rank == 2 ? (int)dims[1] : 1;
    f.P = (long)dims[0];
    hsize_t d1[3] = {0}, d2[3] = {0}, d3[3] = {0}, d4[3] = {0};
    f.n_out = read_all(f.file, "design/n_outriggers", H5T_NATIVE_INT, sizeof(int), d1, NULL);
    f.mode = read_all(f.file, "design/mode", H5T_NATIVE_INT, sizeof(int), d2, NULL);
    f.complete = read_all(f.file, "design/complete", H5T_NATIVE_UCHAR, 1, d3, NULL);
    long long *div = read_all(f.file, "results/diverged", H5T_NATIVE_LLONG, sizeof(long long), d4, NULL);
    if (f.position && ((long)d1[0] != f.P || (long)d2[0] != f.P || (long)d3[0] != f.P ||
                       (long)d4[0] != f.P || f.nmax < 1)) {
        free(div);
        div = NULL; /* reported below as unreadable */
    }
    hsize_t tdims[3] = {0};
    double *t = read_all(f.file, "time", H5T_NATIVE_DOUBLE, sizeof(double), tdims, NULL);
    int rc = PG_OK;
    if (!f.position || !f.n_out || !f.mode || !f.complete || !div || !t) {
        rc = PG_FAIL(err, PG_EINPUT, "%s: /design, /results/diverged or /time is missing or unreadable", path);
    } else {
        long complete = 0, diverged = 0;
        for (long p = 0; p < f.P; ++p) {
            complete += f.complete[p];
            diverged += div[p];
        }
        fprintf(out, "%s: pagoda %s result (schema 1, commit %s, created %s)\n", path, model, commit, created);
        fprintf(out, "  job file %s, form %s, integrator %s, seed %lld, %lld realizations per point\n",
                name, form, integ, read_attr_long(f.file, "seed"), read_attr_long(f.file, "realizations"));
        fprintf(out, "  %ld design points, %ld complete; %ld realizations diverged in all\n", f.P,
                complete, diverged);
        fprintf(out, "  %llu output times, 0 .. %g %s; run on %lld rank(s) x %lld thread(s)\n",
                (unsigned long long)tdims[0], tdims[0] ? t[tdims[0] - 1] : 0.0, unit,
                read_attr_long(f.file, "ranks"), read_attr_long(f.file, "threads"));
        char obs[16][32];
        memset(obs, 0, sizeof obs);
        hid_t g = H5Gopen2(f.file, "results", H5P_DEFAULT);
        if (g >= 0) {
            H5Literate(g, H5_INDEX_NAME, H5_ITER_INC, NULL, list_obs, obs);
            H5Gclose(g);
        }
        fprintf(out, "  observables:");
        for (int i = 0; i < 16 && obs[i][0]; ++i)
            fprintf(out, " %s", obs[i]);
        fprintf(out, "\n");
        for (int i = 0; i < 16 && obs[i][0]; ++i) {
            print_best(out, &f, obs[i], "mean_peak");
            print_best(out, &f, obs[i], "peak_rms");
        }
    }
    free(f.position); free(f.n_out); free(f.mode); free(f.complete); free(div); free(t);
    H5Fclose(f.file);
    return rc;
}
