/* The scheduler's re-entrant "run these points" call with an in-memory result sink, as a
 * resume or an optimizer would use it: subsets of points run in separate calls give the
 * same statistics, bit for bit, as one call over all points; each point reaches the sink
 * exactly once per call; the points in flight stay few. Streams keyed by point
 * (common_random_numbers = false) make a mix-up of list index and point index show. */
#include <math.h>
#include <mpi.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "check.h"
#include "job/job.h"
#include "run/plan.h"
#include "run/scheduler.h"

enum { MAX_P = 8 };

typedef struct memory_sink {
    int calls[MAX_P];
    double mean[MAX_P], se[MAX_P], sum0[MAX_P];
    long n_valid[MAX_P];
} memory_sink;

static int keep(void *ctx, int p, const pg_point_stats *st, pg_error *err)
{
    memory_sink *m = ctx;
    if (p < 0 || p >= MAX_P)
        return PG_FAIL(err, PG_ERUNTIME, "point %d out of range", p);
    ++m->calls[p];
    pg_point_stats_field_mean(st, 0, &m->mean[p], &m->se[p]);
    m->sum0[p] = st->sumsq[st->n_out - 1];
    m->n_valid[p] = st->n_valid;
    return PG_OK;
}

static const char *job_text =
    "job: { name = \"t\"; model = \"eb_outrigger\"; seed = 5; realizations = 300; dt = 0.05; duration = 20.0;"
    " block = 64; common_random_numbers = false; };\n"
    "model: { form = \"single_mode\"; C_d = 50000.0; };\n"
    "excitation: { type = \"kanai_tajimi\"; units = \"dimensionless\"; S0 = 1e-4; omega_g = 2.5; zeta_g = 0.4; };\n"
    "sweep: { position = [0.3, 0.6, 0.9]; mode = [1, 2]; };\n";

static int run(const pg_plan *plan, const int *points, int n, memory_sink *m, pg_run_info *info)
{
    pg_error err;
    pg_error_clear(&err);
    pg_sink sink = {.ctx = m, .point_done = keep};
    int rc = pg_run_points(plan, points, n, MPI_COMM_WORLD, 1, NULL, &sink, info, &err);
    CHECK(rc == PG_OK, "pg_run_points: %s", err.msg);
    return rc;
}

int main(int argc, char **argv)
{
    MPI_Init(&argc, &argv);
    char path[] = "/tmp/pagoda_test_runXXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0, "mkstemp");
    FILE *f = fdopen(fd, "w");
    fputs(job_text, f);
    fclose(f);
    pg_job job;
    pg_plan plan;
    pg_error err;
    CHECK(pg_job_load(&job, path, 0, NULL, &err) == PG_OK, "load: %s", err.msg);
    CHECK(pg_plan_build(&plan, &job, &err) == PG_OK, "plan: %s", err.msg);
    unlink(path);
    CHECK(job.n_points == 6 && plan.n_blocks == 5, "points %d blocks %d", job.n_points, plan.n_blocks);

    memory_sink all, first, second;
    memset(&all, 0, sizeof all);
    memset(&first, 0, sizeof first);
    memset(&second, 0, sizeof second);
    pg_run_info info;
    const int every[] = {0, 1, 2, 3, 4, 5}, odd[] = {5, 3, 1}, even[] = {0, 4, 2};
    run(&plan, every, 6, &all, &info);
    CHECK(info.max_points_in_flight >= 1 && info.max_points_in_flight <= 2,
          "points in flight %d", info.max_points_in_flight);
    run(&plan, odd, 3, &first, &info);
    run(&plan, even, 3, &second, &info);
    for (int p = 0; p < 6; ++p) {
        const memory_sink *part = p % 2 ? &first : &second;
        CHECK(all.calls[p] == 1 && part->calls[p] == 1, "point %d reached the sink %d and %d times", p,
              all.calls[p], part->calls[p]);
        CHECK(part->calls[p] == 1 && (p % 2 ? second.calls[p] : first.calls[p]) == 0,
              "point %d run by the wrong call", p);
        CHECK(memcmp(&all.mean[p], &part->mean[p], sizeof(double)) == 0 &&
              memcmp(&all.se[p], &part->se[p], sizeof(double)) == 0 &&
              memcmp(&all.sum0[p], &part->sum0[p], sizeof(double)) == 0 && all.n_valid[p] == part->n_valid[p],
              "point %d differs between the full run and the partial run", p);
        CHECK(isfinite(all.mean[p]) && all.mean[p] > 0 && all.n_valid[p] == 300, "point %d statistics", p);
    }
    /* different points, different results: the comparison above is not vacuous */
    CHECK(all.mean[0] != all.mean[2], "positions 0.3 and 0.6 give the same mean peak");
    pg_plan_free(&plan);
    pg_job_free(&job);
    int rc = check_report("test_run_points");
    MPI_Finalize();
    return rc;
}
