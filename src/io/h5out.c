#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <hdf5.h>

#include "io/h5out.h"

#define H5_TRY(expr, err, what)                                                      \
    do {                                                                             \
        if ((expr) < 0)                                                              \
            return PG_FAIL((err), PG_ERUNTIME, "HDF5: %s failed", (what));           \
    } while (0)

/* Variable-length UTF-8, so that h5py hands back str. Every rank writes the same value. */
static int attr_string(hid_t loc, const char *name, const char *value, pg_error *err)
{
    hid_t type = H5Tcopy(H5T_C_S1);
    H5_TRY(type, err, "H5Tcopy");
    herr_t t = H5Tset_size(type, H5T_VARIABLE);
    if (t >= 0)
        t = H5Tset_cset(type, H5T_CSET_UTF8);
    hid_t space = t < 0 ? -1 : H5Screate(H5S_SCALAR);
    hid_t attr = space < 0 ? -1 : H5Acreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
    herr_t w = attr < 0 ? -1 : H5Awrite(attr, type, &value);
    if (attr >= 0)
        H5Aclose(attr);
    if (space >= 0)
        H5Sclose(space);
    H5Tclose(type);
    if (w < 0)
        return PG_FAIL(err, PG_ERUNTIME, "HDF5: cannot write attribute %s", name);
    return PG_OK;
}

static int attr_long(hid_t loc, const char *name, long long value, pg_error *err)
{
    hid_t space = H5Screate(H5S_SCALAR);
    hid_t attr = space < 0 ? -1 : H5Acreate2(loc, name, H5T_NATIVE_LLONG, space, H5P_DEFAULT, H5P_DEFAULT);
    herr_t w = attr < 0 ? -1 : H5Awrite(attr, H5T_NATIVE_LLONG, &value);
    if (attr >= 0)
        H5Aclose(attr);
    if (space >= 0)
        H5Sclose(space);
    if (w < 0)
        return PG_FAIL(err, PG_ERUNTIME, "HDF5: cannot write attribute %s", name);
    return PG_OK;
}

static int make_group(hid_t loc, const char *name, hid_t *out, pg_error *err)
{
    *out = H5Gcreate2(loc, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5_TRY(*out, err, name);
    return PG_OK;
}

/* Collective: a dataset of up to 3 dimensions. */
static int make_dataset(hid_t loc, const char *name, hid_t type, int rank, const hsize_t *dims,
                        hid_t *out, pg_error *err)
{
    hid_t space = H5Screate_simple(rank, dims, NULL);
    H5_TRY(space, err, "H5Screate_simple");
    *out = H5Dcreate2(loc, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Sclose(space);
    if (*out < 0)
        return PG_FAIL(err, PG_ERUNTIME, "HDF5: cannot create dataset %s", name);
    return PG_OK;
}

/* Independent: rows [row, row + n) of a dataset, each row holding row_len elements. */
static int write_rows(hid_t ds, hid_t memtype, hsize_t row, hsize_t n, const void *data, pg_error *err)
{
    hid_t fspace = H5Dget_space(ds);
    H5_TRY(fspace, err, "H5Dget_space");
    hsize_t dims[3] = {1, 1, 1}, start[3] = {0, 0, 0};
    int rank = H5Sget_simple_extent_dims(fspace, dims, NULL);
    hsize_t count[3] = {dims[0], dims[1], dims[2]};
    start[0] = row;
    count[0] = n;
    herr_t s = H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start, NULL, count, NULL);
    hid_t mspace = s < 0 ? -1 : H5Screate_simple(rank, count, NULL);
    herr_t w = mspace < 0 ? -1 : H5Dwrite(ds, memtype, mspace, fspace, H5P_DEFAULT, data);
    if (mspace >= 0)
        H5Sclose(mspace);
    H5Sclose(fspace);
    if (w < 0)
        return PG_FAIL(err, PG_ERUNTIME, "HDF5: H5Dwrite failed");
    return PG_OK;
}

static int write_root_attributes(hid_t file, const pg_job *job, const pg_run_result *res,
                                 MPI_Comm comm, pg_error *err)
{
    char stamp[32];
    time_t now = time(NULL);
    struct tm tmv;
    strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", gmtime_r(&now, &tmv));
    /* every rank must write the same value: rank 0's timestamp is broadcast */
    if (PG_MPI(MPI_Bcast(stamp, sizeof stamp, MPI_CHAR, 0, comm), err))
        return err->code;
    if (attr_long(file, "schema_version", PG_SCHEMA_VERSION, err) ||
        attr_string(file, "pagoda_version", PAGODA_VERSION, err) ||
        attr_string(file, "git_commit", PAGODA_GIT_COMMIT, err) ||
        attr_string(file, "created_utc", stamp, err) ||
        attr_string(file, "job_text", job->job_text, err) ||
        attr_string(file, "job_file", job->file, err) ||
        attr_long(file, "seed", (long long)job->seed, err) ||
        attr_string(file, "model", job->model, err) ||
        attr_string(file, "form", job->form, err) ||
        attr_string(file, "integrator", job->integrator, err) ||
        attr_long(file, "realizations", job->realizations, err) ||
        attr_string(file, "time_unit", job->units_si ? "s" : "tau", err) ||
        attr_long(file, "ranks", res->size, err) ||
        attr_long(file, "threads", res->threads, err))
        return err->code;
    return PG_OK;
}

/* /time, /design (but complete) and /coefficients: known to every rank, written by rank 0. */
static int write_grid_and_design(hid_t file, const pg_job *job, const pg_plan *plan, int rank,
                                 pg_error *err)
{
    const hsize_t P = (hsize_t)job->n_points, T = (hsize_t)job->n_out;
    const hsize_t nmax = (hsize_t)(job->max_outriggers > 0 ? job->max_outriggers : 1);
    hid_t ds_time = -1, g_design = -1, ds_pos = -1, ds_n = -1, ds_mode = -1, g_coef = -1;
    hsize_t dims[3] = {T, 0, 0};
    if (make_dataset(file, "time", H5T_IEEE_F64LE, 1, dims, &ds_time, err) ||
        attr_string(ds_time, "units", job->units_si ? "s" : "tau", err) ||
        make_group(file, "design", &g_design, err))
        return err->code;
    dims[0] = P; dims[1] = nmax;
    if (make_dataset(g_design, "position", H5T_IEEE_F64LE, 2, dims, &ds_pos, err) ||
        make_dataset(g_design, "n_outriggers", H5T_STD_I32LE, 1, dims, &ds_n, err) ||
        make_dataset(g_design, "mode", H5T_STD_I32LE, 1, dims, &ds_mode, err) ||
        make_group(file, "coefficients", &g_coef, err))
        return err->code;
    const pg_model *m0 = &plan->pt[0].model;
    hid_t ds_coef[PG_MODEL_MAX_COEF];
    for (int c = 0; c < m0->n_coef; ++c) {
        const pg_coefficient *co = &m0->coef[c];
        hsize_t cd[3] = {P, (hsize_t)co->dims[0], (hsize_t)co->dims[1]};
        if (make_dataset(g_coef, co->name, H5T_IEEE_F64LE, 1 + co->rank, cd, &ds_coef[c], err))
            return err->code;
    }
    int rc = PG_OK;
    if (rank == 0) {
        double *buf = pg_calloc(P * nmax + T + P * 25, sizeof(double), err);
        int *ibuf = buf ? pg_calloc(P, sizeof(int), err) : NULL;
        if (!ibuf) {
            free(buf);
            return PG_ERUNTIME;
        }
        for (hsize_t i = 0; i < T; ++i)
            buf[i] = (double)i * job->output_every * job->dt;
        rc = write_rows(ds_time, H5T_NATIVE_DOUBLE, 0, T, buf, err);
        for (hsize_t p = 0; p < P; ++p)
            for (hsize_t k = 0; k < nmax; ++k)
                buf[p * nmax + k] = (int)k < job->points[p].n_outriggers ? job->points[p].position[k] : NAN;
        if (rc == PG_OK)
            rc = write_rows(ds_pos, H5T_NATIVE_DOUBLE, 0, P, buf, err);
        for (hsize_t p = 0; p < P; ++p)
            ibuf[p] = job->points[p].n_outriggers;
        if (rc == PG_OK)
            rc = write_rows(ds_n, H5T_NATIVE_INT, 0, P, ibuf, err);
        for (hsize_t p = 0; p < P; ++p)
            ibuf[p] = job->points[p].mode;
        if (rc == PG_OK)
            rc = write_rows(ds_mode, H5T_NATIVE_INT, 0, P, ibuf, err);
        for (int c = 0; rc == PG_OK && c < m0->n_coef; ++c) {
            const size_t per = (size_t)m0->coef[c].dims[0] * m0->coef[c].dims[1];
            for (hsize_t p = 0; p < P; ++p)
                memcpy(buf + p * per, plan->pt[p].model.coef[c].values, per * sizeof(double));
            rc = write_rows(ds_coef[c], H5T_NATIVE_DOUBLE, 0, P, buf, err);
        }
        free(ibuf);
        free(buf);
    }
    for (int c = 0; c < m0->n_coef; ++c)
        H5Dclose(ds_coef[c]);
    H5Dclose(ds_time); H5Dclose(ds_pos); H5Dclose(ds_n); H5Dclose(ds_mode);
    H5Gclose(g_coef); H5Gclose(g_design);
    return rc;
}

enum { R_MEAN_PEAK, R_MEAN_PEAK_SE, R_PEAK_RMS, R_T_PEAK_RMS, R_MEAN_TIME_RMS, R_RMS, R_MEAN,
       R_PEAK, R_TIME_RMS, R_COUNT };
static const char *const result_names[R_COUNT] = {"mean_peak", "mean_peak_se", "peak_rms",
                                                  "t_peak_rms", "mean_time_rms", "rms", "mean",
                                                  "peak", "time_rms"};

typedef struct result_datasets {
    hid_t complete, n_valid, diverged;
    hid_t obs[PG_MODEL_MAX_OBS][R_COUNT];
    hid_t samples[PG_MODEL_MAX_OBS];
} result_datasets;

static int create_results(hid_t file, const pg_job *job, const pg_plan *plan, result_datasets *d,
                          pg_error *err)
{
    const hsize_t P = (hsize_t)job->n_points, T = (hsize_t)job->n_out, R = (hsize_t)job->realizations;
    hid_t g_res, g_samples = -1, g_design;
    hsize_t dims[3] = {P, 0, 0};
    if (make_group(file, "results", &g_res, err))
        return err->code;
    g_design = H5Gopen2(file, "design", H5P_DEFAULT);
    H5_TRY(g_design, err, "H5Gopen2 design");
    if (make_dataset(g_design, "complete", H5T_STD_U8LE, 1, dims, &d->complete, err) ||
        make_dataset(g_res, "n_valid", H5T_STD_I64LE, 1, dims, &d->n_valid, err) ||
        make_dataset(g_res, "diverged", H5T_STD_I64LE, 1, dims, &d->diverged, err))
        return err->code;
    H5Gclose(g_design);
    if (job->samples > 0 && make_group(file, "samples", &g_samples, err))
        return err->code;
    const pg_model *m0 = &plan->pt[0].model;
    for (int k = 0; k < plan->n_obs; ++k) {
        hid_t g;
        if (make_group(g_res, m0->obs[k].name, &g, err) ||
            attr_string(g, "units", m0->obs[k].units, err) ||
            attr_string(g, "description", m0->obs[k].description, err))
            return err->code;
        for (int r = 0; r < R_COUNT; ++r) {
            int rank = 1;
            if (r == R_RMS || r == R_MEAN) {
                rank = 2;
                dims[1] = T;
            } else if (r == R_PEAK || r == R_TIME_RMS) {
                if (!job->per_realization)
                    continue;
                rank = 2;
                dims[1] = R;
            }
            if (make_dataset(g, result_names[r], H5T_IEEE_F64LE, rank, dims, &d->obs[k][r], err))
                return err->code;
        }
        if (job->samples > 0) {
            hsize_t sd[3] = {P, (hsize_t)job->samples, T};
            if (make_dataset(g_samples, m0->obs[k].name, H5T_IEEE_F64LE, 3, sd, &d->samples[k], err))
                return err->code;
        }
        H5Gclose(g);
    }
    if (g_samples >= 0)
        H5Gclose(g_samples);
    H5Gclose(g_res);
    return PG_OK;
}

static void close_results(result_datasets *d)
{
    hid_t *all = (hid_t *)d;
    for (size_t i = 0; i < sizeof *d / sizeof(hid_t); ++i)
        if (all[i] >= 0)
            H5Dclose(all[i]);
}

/* The rows of one owned point. */
static int write_point(const pg_job *job, const pg_plan *plan, const pg_point_stats *st, int p,
                       const result_datasets *d, double *rms, double *mean, pg_error *err)
{
    const unsigned char one = 1;
    long long n_valid = st->n_valid, diverged = job->realizations - st->n_valid;
    if (write_rows(d->n_valid, H5T_NATIVE_LLONG, (hsize_t)p, 1, &n_valid, err) ||
        write_rows(d->diverged, H5T_NATIVE_LLONG, (hsize_t)p, 1, &diverged, err))
        return err->code;
    const size_t field = (size_t)st->n_obs * st->n_out;
    double *sample_rows = job->samples > 0 ? pg_calloc((size_t)job->samples * st->n_out, sizeof(double), err) : NULL;
    if (job->samples > 0 && !sample_rows)
        return err->code;
    int rc = PG_OK;
    for (int k = 0; k < plan->n_obs && rc == PG_OK; ++k) {
        pg_obs_summary s;
        pg_point_stats_summary(st, k, rms, mean, &s);
        const double t_peak = s.i_peak_rms >= 0 ? (double)s.i_peak_rms * job->output_every * job->dt : NAN;
        const double scalars[] = {s.mean_peak, s.mean_peak_se, s.peak_rms, t_peak, s.mean_time_rms};
        for (int r = 0; r <= R_MEAN_TIME_RMS && rc == PG_OK; ++r)
            rc = write_rows(d->obs[k][r], H5T_NATIVE_DOUBLE, (hsize_t)p, 1, &scalars[r], err);
        if (rc == PG_OK)
            rc = write_rows(d->obs[k][R_RMS], H5T_NATIVE_DOUBLE, (hsize_t)p, 1, rms, err);
        if (rc == PG_OK)
            rc = write_rows(d->obs[k][R_MEAN], H5T_NATIVE_DOUBLE, (hsize_t)p, 1, mean, err);
        if (rc == PG_OK && job->per_realization)
            rc = write_rows(d->obs[k][R_PEAK], H5T_NATIVE_DOUBLE, (hsize_t)p, 1,
                            st->peak + (size_t)k * job->realizations, err);
        if (rc == PG_OK && job->per_realization)
            rc = write_rows(d->obs[k][R_TIME_RMS], H5T_NATIVE_DOUBLE, (hsize_t)p, 1,
                            st->time_rms + (size_t)k * job->realizations, err);
        if (rc == PG_OK && job->samples > 0) {
            for (int j = 0; j < job->samples; ++j)
                memcpy(sample_rows + (size_t)j * st->n_out,
                       st->samples + (size_t)j * field + (size_t)k * st->n_out, st->n_out * sizeof(double));
            rc = write_rows(d->samples[k], H5T_NATIVE_DOUBLE, (hsize_t)p, 1, sample_rows, err);
        }
    }
    free(sample_rows);
    if (rc == PG_OK)
        rc = write_rows(d->complete, H5T_NATIVE_UCHAR, (hsize_t)p, 1, &one, err);
    return rc;
}

/* Phases that can fail on one rank only are followed by an agreement, so no rank enters a
 * collective HDF5 call (dataset creation, closing) that another has skipped. */
static int write_file(hid_t file, const pg_job *job, const pg_plan *plan, const pg_run_result *res,
                      MPI_Comm comm, pg_error *err)
{
    result_datasets d;
    memset(&d, 0xff, sizeof d); /* every hid_t = -1 */
    int rc = write_root_attributes(file, job, res, comm, err);
    if (rc == PG_OK)
        rc = write_grid_and_design(file, job, plan, res->rank, err);
    rc = pg_mpi_agree(comm, rc, "writing /time, /design and /coefficients", err);
    if (rc == PG_OK)
        rc = create_results(file, job, plan, &d, err);
    rc = pg_mpi_agree(comm, rc, "creating /results", err);
    double *rms = rc == PG_OK ? pg_calloc(2 * (size_t)job->n_out, sizeof(double), err) : NULL;
    if (rc == PG_OK && !rms)
        rc = err->code;
    for (int p = 0; rc == PG_OK && p < job->n_points; ++p)
        if (res->owned[p])
            rc = write_point(job, plan, &res->point[p], p, &d, rms, rms + job->n_out, err);
    free(rms);
    close_results(&d);
    return rc;
}

/* After a failure some groups, datasets or types may still be open, and H5Fclose would
 * leave the file open for HDF5 to tear down inside MPI_Finalize: close them all first. */
static void close_open_objects(hid_t file)
{
    const unsigned types = H5F_OBJ_DATASET | H5F_OBJ_GROUP | H5F_OBJ_DATATYPE | H5F_OBJ_ATTR | H5F_OBJ_LOCAL;
    ssize_t n = H5Fget_obj_count(file, types);
    hid_t *ids = n > 0 ? calloc((size_t)n, sizeof *ids) : NULL;
    if (!ids)
        return;
    n = H5Fget_obj_ids(file, types, (size_t)n, ids);
    for (ssize_t i = 0; i < n; ++i) {
        switch (H5Iget_type(ids[i])) {
        case H5I_DATASET: H5Dclose(ids[i]); break;
        case H5I_GROUP: H5Gclose(ids[i]); break;
        case H5I_DATATYPE: H5Tclose(ids[i]); break;
        case H5I_ATTR: H5Aclose(ids[i]); break;
        default: break;
        }
    }
    free(ids);
}

int pg_h5_write_run(const char *path, const pg_job *job, const pg_plan *plan,
                    const pg_run_result *res, MPI_Comm comm, pg_error *err)
{
    char partial[1100];
    snprintf(partial, sizeof partial, "%s.partial", path);
    H5Eset_auto2(H5E_DEFAULT, NULL, NULL); /* failures are reported once, through err */
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    if (fapl < 0 || H5Pset_fapl_mpio(fapl, comm, MPI_INFO_NULL) < 0)
        return PG_FAIL(err, PG_ERUNTIME, "HDF5: cannot set up MPI-IO file access");
    hid_t file = H5Fcreate(partial, H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
    H5Pclose(fapl);
    /* H5Fcreate is collective: agree on it before anything else */
    int rc = pg_mpi_agree(comm, file < 0 ? PG_FAIL(err, PG_ERUNTIME, "cannot create %s", partial) : PG_OK,
                          "creating the output file", err);
    if (rc == PG_OK)
        rc = write_file(file, job, plan, res, comm, err);
    if (file >= 0) {
        close_open_objects(file);
        if (H5Fclose(file) < 0) {
            /* HDF5 keeps a file whose close failed and crashes tearing it down later (in
             * MPI_Finalize): report, remove the partial file and stop every rank now. */
            if (rc == PG_OK)
                PG_FAIL(err, PG_ERUNTIME, "HDF5: closing %s failed (disk full?)", partial);
            pg_error_print(err);
            unlink(partial);
            fflush(stderr);
            MPI_Abort(comm, PG_ERUNTIME);
        }
    }
    rc = pg_mpi_agree(comm, rc, "writing the output file", err);
    if (res->rank == 0) {
        if (rc == PG_OK && rename(partial, path) != 0)
            rc = PG_FAIL(err, PG_ERUNTIME, "cannot rename %s to %s", partial, path);
        if (rc != PG_OK)
            unlink(partial);
    }
    return rc;
}
