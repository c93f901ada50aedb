/* Sweep expansion (order, ranges, zipped positions, --set) and the merge of block
 * statistics into a point's summary. */
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "core/stats.h"
#include "job/job.h"

static const char *write_job(const char *body)
{
    static char path[] = "/tmp/pagoda_test_sweepXXXXXX";
    strcpy(path, "/tmp/pagoda_test_sweepXXXXXX");
    int fd = mkstemp(path);
    if (fd < 0)
        return NULL;
    FILE *f = fdopen(fd, "w");
    fputs(body, f);
    fclose(f);
    return path;
}

static const char *base =
    "job: { name = \"t\"; model = \"eb_outrigger\"; seed = 1; realizations = 10; dt = 0.05; duration = 1.0; };\n"
    "model: { form = \"single_mode\"; };\n"
    "excitation: { type = \"kanai_tajimi\"; units = \"dimensionless\"; S0 = 1e-6; omega_g = 9.42; zeta_g = 0.4; };\n";

/* The model's positions and mode at point p, through the typed settings the model sees. */
typedef struct eb_view {
    int n;
    double pos[5];
    int mode;
} eb_view;

static eb_view eb_at(const pg_job *job, int p)
{
    char buf[1024];
    eb_view v = {0};
    const pg_schema *sc = job->section[PG_SECTION_MODEL].schema;
    CHECK(sc->params_size <= sizeof buf, "params too large for the test buffer");
    pg_job_point_params(job, p, PG_SECTION_MODEL, buf);
    const pg_setting *pos = &sc->settings[pg_schema_find(sc, "positions")];
    const pg_setting *mode = &sc->settings[pg_schema_find(sc, "mode")];
    v.n = *(int *)(buf + pos->count_offset);
    memcpy(v.pos, buf + pos->offset, sizeof v.pos);
    v.mode = *(int *)(buf + mode->offset);
    return v;
}

static double real_at(const pg_job *job, int p, pg_section_id sec, const char *name)
{
    char buf[1024];
    const pg_schema *sc = job->section[sec].schema;
    pg_job_point_params(job, p, sec, buf);
    return *(double *)(buf + sc->settings[pg_schema_find(sc, name)].offset);
}

static void sweep_order(void)
{
    char text[2048];
    snprintf(text, sizeof text, "%ssweep: { position = { from = 0.1; to = 0.9; step = 0.2; }; mode = [1, 3]; };\n", base);
    const char *path = write_job(text);
    pg_job job;
    pg_error err;
    CHECK(path && pg_job_load(&job, path, 0, NULL, &err) == PG_OK, "load: %s", err.msg);
    CHECK(job.n_points == 10, "points %d", job.n_points);
    CHECK(job.n_axes == 2 && strcmp(job.axes[0].path, "model.positions") == 0 &&
          strcmp(job.axes[1].path, "model.mode") == 0, "axis paths %s %s", job.axes[0].path, job.axes[1].path);
    /* first axis slowest: (0.1,1) (0.1,3) (0.3,1) ... ; range end 0.9 included, and the
     * range values are the decimal numbers written (0.3, not 0.1 + 0.2) */
    CHECK(eb_at(&job, 0).mode == 1 && eb_at(&job, 1).mode == 3, "mode order");
    CHECK(eb_at(&job, 2).pos[0] == 0.3 && eb_at(&job, 2).n == 1, "range value 0.3 exactly, got %.17g",
          eb_at(&job, 2).pos[0]);
    CHECK(eb_at(&job, 4).pos[0] == 0.5 && eb_at(&job, 6).pos[0] == 0.7, "range values");
    CHECK(eb_at(&job, 9).pos[0] == 0.9, "range end %.17g", eb_at(&job, 9).pos[0]);
    CHECK(job.n_steps == 20 && job.n_out == 21, "steps %ld out %d", job.n_steps, job.n_out);
    pg_job_free(&job);

    char *sets[] = {"sweep.mode=[2]", "job.realizations=7"};
    CHECK(pg_job_load(&job, path, 2, sets, &err) == PG_OK, "load with --set: %s", err.msg);
    CHECK(job.n_points == 5 && eb_at(&job, 0).mode == 2 && job.realizations == 7, "--set ignored");
    CHECK(strstr(job.job_text, "realizations = 7") != NULL, "job_text lacks the override:\n%s", job.job_text);
    pg_job_free(&job);
    unlink(path);

    snprintf(text, sizeof text, "%ssweep: { positions = ([0.277, 0.379, 0.477, 0.567, 0.65], [0.9]); };\n", base);
    path = write_job(text);
    CHECK(path && pg_job_load(&job, path, 0, NULL, &err) == PG_OK, "load zipped: %s", err.msg);
    CHECK(job.n_points == 2 && eb_at(&job, 0).n == 5 && eb_at(&job, 1).n == 1, "position lists");
    CHECK_CLOSE(eb_at(&job, 0).pos[4], 0.65, 1e-15);
    pg_job_free(&job);
    unlink(path);
}

/* Any setting is an axis: a damper and an excitation setting, nested by section, and a
 * zip group whose axes vary together. */
static void sweep_any_setting(void)
{
    char text[2048];
    snprintf(text, sizeof text,
             "%ssweep: { model: { C_d = [1000, 5000]; positions = ([0.5]); };\n"
             "          zip: { excitation: { S0 = [1e-6, 2e-6, 4e-6]; }; model: { r = [1.0, 2.0, 3.0]; }; }; };\n",
             base);
    const char *path = write_job(text);
    pg_job job;
    pg_error err;
    CHECK(path && pg_job_load(&job, path, 0, NULL, &err) == PG_OK, "load: %s", err.msg);
    CHECK(job.n_points == 6, "2 x 1 x 3 zipped = 6 points, got %d", job.n_points);
    CHECK(job.n_axes == 4 && job.n_dims == 3, "axes %d dims %d", job.n_axes, job.n_dims);
    CHECK(real_at(&job, 0, PG_SECTION_MODEL, "C_d") == 1000 && real_at(&job, 3, PG_SECTION_MODEL, "C_d") == 5000,
          "C_d slowest");
    for (int p = 0; p < 6; ++p) {
        const double S0 = real_at(&job, p, PG_SECTION_EXCITATION, "S0");
        const double r = real_at(&job, p, PG_SECTION_MODEL, "r");
        CHECK(S0 == 1e-6 * (1 << (p % 3)) && r == 1.0 + p % 3, "zip pairs at point %d: S0 %g r %g", p, S0, r);
    }
    pg_job_free(&job);
    unlink(path);

    snprintf(text, sizeof text, "%ssweep: { zip: { model: { C_d = [1, 2]; r = [1, 2, 3]; }; }; };\n", base);
    path = write_job(text);
    CHECK(path && pg_job_load(&job, path, 0, NULL, &err) == PG_EINPUT && strstr(err.msg, "model.r") &&
          strstr(err.msg, "vary together"), "unequal zip lengths must be refused: %s", err.msg);
    unlink(path);
    snprintf(text, sizeof text, "%ssweep: { model: { C_dd = [1, 2]; }; };\n", base);
    path = write_job(text);
    CHECK(path && pg_job_load(&job, path, 0, NULL, &err) == PG_EINPUT && strstr(err.msg, "did you mean 'C_d'"),
          "a misspelt axis gets a suggestion: %s", err.msg);
    unlink(path);
}

static void merge_and_summary(void)
{
    /* 5 realizations in blocks of 3 and 2, one observable with peak and time-RMS fields,
     * 2 output times; lane 1 of block 0 diverged */
    pg_block_stats b0, b1;
    pg_error err;
    CHECK(pg_block_stats_alloc(&b0, 0, 0, 3, 1, 2, 2, 0, &err) == PG_OK, "alloc");
    CHECK(pg_block_stats_alloc(&b1, 0, 1, 2, 1, 2, 2, 0, &err) == PG_OK, "alloc");
    const double peaks[5] = {1.0, NAN, 3.0, 4.0, 6.0};
    for (int l = 0; l < 3; ++l) b0.lane[l] = peaks[l], b0.lane[3 + l] = peaks[l] / 2;
    for (int l = 0; l < 2; ++l) b1.lane[l] = peaks[3 + l], b1.lane[2 + l] = peaks[3 + l] / 2;
    b0.n_valid = 2; b1.n_valid = 2;
    b0.sumsq[0] = 2.0; b0.sumsq[1] = 8.0; b1.sumsq[0] = 2.0; b1.sumsq[1] = 0.0;
    b0.sum[0] = 1.0; b1.sum[0] = 1.0;
    pg_point_stats s;
    CHECK(pg_point_stats_init(&s, 1, 2, 2, 5, 0, &err) == PG_OK, "init");
    pg_point_stats_add(&s, &b0, 0);
    pg_point_stats_add(&s, &b1, 3);
    double rms[2], mean[2], peak_rms, mp, se, mt, set;
    int i_peak;
    pg_point_stats_ensemble(&s, 0, rms, mean, &peak_rms, &i_peak);
    pg_point_stats_field_mean(&s, 0, &mp, &se);
    pg_point_stats_field_mean(&s, 1, &mt, &set);
    CHECK(s.n_valid == 4, "n_valid %ld", s.n_valid);
    CHECK(s.next_block == 2, "blocks merged %d", s.next_block);
    CHECK_CLOSE(rms[0], 1.0, 1e-15);            /* sqrt(4/4) */
    CHECK_CLOSE(rms[1], sqrt(2.0), 1e-15);      /* sqrt(8/4) */
    CHECK(i_peak == 1, "argmax");
    CHECK_CLOSE(peak_rms, sqrt(2.0), 1e-15);
    CHECK_CLOSE(mean[0], 0.5, 1e-15);
    CHECK_CLOSE(mp, 3.5, 1e-15);                /* (1+3+4+6)/4 */
    /* sample variance of {1,3,4,6} = 13/3; se = sqrt(13/3/4) */
    CHECK_CLOSE(se, sqrt(13.0 / 12.0), 1e-14);
    CHECK_CLOSE(mt, 1.75, 1e-15);
    CHECK(isnan(s.lane[1]), "diverged realization must stay NaN");
    pg_point_stats_free(&s);
    pg_block_stats_free(&b0);
    pg_block_stats_free(&b1);
}

int main(void)
{
    sweep_order();
    sweep_any_setting();
    merge_and_summary();
    return check_report("test_sweep_and_stats");
}
