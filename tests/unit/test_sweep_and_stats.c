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

static void sweep_order(void)
{
    char text[2048];
    snprintf(text, sizeof text, "%ssweep: { position = { from = 0.1; to = 0.9; step = 0.2; }; mode = [1, 3]; };\n", base);
    const char *path = write_job(text);
    pg_job job;
    pg_error err;
    CHECK(path && pg_job_load(&job, path, 0, NULL, &err) == PG_OK, "load: %s", err.msg);
    CHECK(job.n_points == 10, "points %d", job.n_points);
    /* first axis slowest: (0.1,1) (0.1,3) (0.3,1) ... ; range end 0.9 included */
    CHECK(job.points[0].mode == 1 && job.points[1].mode == 3, "mode order");
    CHECK_CLOSE(job.points[2].position[0], 0.3, 1e-12);
    CHECK_CLOSE(job.points[9].position[0], 0.9, 1e-12);
    CHECK(job.n_steps == 20 && job.n_out == 21, "steps %ld out %d", job.n_steps, job.n_out);
    pg_job_free(&job);

    char *sets[] = {"sweep.mode=[2]", "job.realizations=7"};
    CHECK(pg_job_load(&job, path, 2, sets, &err) == PG_OK, "load with --set: %s", err.msg);
    CHECK(job.n_points == 5 && job.points[0].mode == 2 && job.realizations == 7, "--set ignored");
    CHECK(strstr(job.job_text, "realizations = 7") != NULL, "job_text lacks the override:\n%s", job.job_text);
    pg_job_free(&job);
    unlink(path);

    snprintf(text, sizeof text, "%ssweep: { positions = ([0.277, 0.379, 0.477, 0.567, 0.65], [0.9]); };\n", base);
    path = write_job(text);
    CHECK(path && pg_job_load(&job, path, 0, NULL, &err) == PG_OK, "load zipped: %s", err.msg);
    CHECK(job.n_points == 2 && job.points[0].n_outriggers == 5 && job.points[1].n_outriggers == 1 &&
          job.max_outriggers == 5, "zipped positions");
    CHECK_CLOSE(job.points[0].position[4], 0.65, 1e-15);
    pg_job_free(&job);
    unlink(path);
}

static void merge_and_summary(void)
{
    /* 5 realizations in blocks of 3 and 2, one observable, 2 output times; lane 1 of
     * block 0 diverged */
    pg_block_stats b0, b1;
    pg_error err;
    CHECK(pg_block_stats_alloc(&b0, 0, 0, 3, 1, 2, 0, &err) == PG_OK, "alloc");
    CHECK(pg_block_stats_alloc(&b1, 0, 1, 2, 1, 2, 0, &err) == PG_OK, "alloc");
    const double peaks[5] = {1.0, NAN, 3.0, 4.0, 6.0};
    for (int l = 0; l < 3; ++l) b0.peak[l] = peaks[l], b0.time_rms[l] = peaks[l] / 2;
    for (int l = 0; l < 2; ++l) b1.peak[l] = peaks[3 + l], b1.time_rms[l] = peaks[3 + l] / 2;
    b0.n_valid = 2; b1.n_valid = 2;
    b0.sumsq[0] = 2.0; b0.sumsq[1] = 8.0; b1.sumsq[0] = 2.0; b1.sumsq[1] = 0.0;
    b0.sum[0] = 1.0; b1.sum[0] = 1.0;
    pg_point_stats s;
    CHECK(pg_point_stats_init(&s, 1, 2, 5, 0, &err) == PG_OK, "init");
    pg_point_stats_add(&s, &b0, 0);
    pg_point_stats_add(&s, &b1, 3);
    double rms[2], mean[2];
    pg_obs_summary sum;
    pg_point_stats_summary(&s, 0, rms, mean, &sum);
    CHECK(s.n_valid == 4, "n_valid %ld", s.n_valid);
    CHECK_CLOSE(rms[0], 1.0, 1e-15);            /* sqrt(4/4) */
    CHECK_CLOSE(rms[1], sqrt(2.0), 1e-15);      /* sqrt(8/4) */
    CHECK(sum.i_peak_rms == 1, "argmax");
    CHECK_CLOSE(mean[0], 0.5, 1e-15);
    CHECK_CLOSE(sum.mean_peak, 3.5, 1e-15);     /* (1+3+4+6)/4 */
    /* sample variance of {1,3,4,6} = 13/3; se = sqrt(13/3/4) */
    CHECK_CLOSE(sum.mean_peak_se, sqrt(13.0 / 12.0), 1e-14);
    CHECK_CLOSE(sum.mean_time_rms, 1.75, 1e-15);
    CHECK(isnan(s.peak[1]), "diverged realization must stay NaN");
    pg_point_stats_free(&s);
    pg_block_stats_free(&b0);
    pg_block_stats_free(&b1);
}

int main(void)
{
    sweep_order();
    merge_and_summary();
    return check_report("test_sweep_and_stats");
}
