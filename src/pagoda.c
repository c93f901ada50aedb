/* pagoda: Monte-Carlo design sweeps for stochastically excited, controlled tall structures.
 *
 *   pagoda run JOB.cfg [-o OUT.h5] [--set key.path=value]... [--quiet]
 *   pagoda check JOB.cfg [--set ...]
 *   pagoda info OUT.h5
 *
 * Exit codes: 0 success, 1 bad input, 2 runtime failure (3, interrupted with a resumable
 * checkpoint, is reserved for checkpoint/resume). */
#include <errno.h>
#include <libgen.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <hdf5.h>
#include <mpi.h>

#include "io/h5info.h"
#include "io/h5out.h"
#include "job/job.h"
#include "run/plan.h"
#include "run/scheduler.h"

#define MAX_SETS 256

/* Set by SIGINT/SIGTERM; the one piece of global state, because a signal handler has no
 * other way to talk to the run. The scheduler polls it between work items. */
static volatile sig_atomic_t stop_requested = 0;

static void request_stop(int sig)
{
    stop_requested = sig;
}

static void install_stop_handlers(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = request_stop;
    sa.sa_flags = SA_RESETHAND; /* a second signal kills at once */
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}

typedef struct cli {
    const char *command;
    const char *target;   /* job file or result file */
    const char *output;
    char *sets[MAX_SETS];
    int n_sets;
    int quiet;
} cli;

static void usage(FILE *f)
{
    fprintf(f,
            "usage: pagoda run JOB.cfg [-o OUT.h5] [--set key.path=value]... [--quiet]\n"
            "       pagoda check JOB.cfg [--set key.path=value]...\n"
            "       pagoda info OUT.h5\n"
            "Job settings: docs/job-file.md; output layout: docs/hdf5-schema.md.\n"
            "Run on K ranks with mpirun -n K pagoda run ...; threads per rank from OMP_NUM_THREADS.\n");
}

static int parse_cli(int argc, char **argv, cli *c, pg_error *err)
{
    memset(c, 0, sizeof *c);
    if (argc < 2)
        return PG_FAIL(err, PG_EINPUT, "missing command (run, check or info); see pagoda --help");
    c->command = argv[1];
    for (int i = 2; i < argc; ++i) {
        const char *a = argv[i];
        if ((strcmp(a, "-o") == 0 || strcmp(a, "--output") == 0) && i + 1 < argc) {
            c->output = argv[++i];
        } else if (strcmp(a, "--set") == 0 && i + 1 < argc) {
            if (c->n_sets == MAX_SETS)
                return PG_FAIL(err, PG_EINPUT, "more than %d --set options", MAX_SETS);
            c->sets[c->n_sets++] = argv[++i];
        } else if (strncmp(a, "--set=", 6) == 0) {
            if (c->n_sets == MAX_SETS)
                return PG_FAIL(err, PG_EINPUT, "more than %d --set options", MAX_SETS);
            c->sets[c->n_sets++] = argv[i] + 6;
        } else if (strcmp(a, "--quiet") == 0 || strcmp(a, "-q") == 0) {
            c->quiet = 1;
        } else if (strcmp(a, "--resume") == 0) {
            return PG_FAIL(err, PG_EINPUT, "--resume: checkpoints are not implemented in this version");
        } else if (a[0] == '-' && a[1] != '\0') {
            return PG_FAIL(err, PG_EINPUT, "unknown or incomplete option '%s'; see pagoda --help", a);
        } else if (!c->target) {
            c->target = a;
        } else {
            return PG_FAIL(err, PG_EINPUT, "unexpected argument '%s'", a);
        }
    }
    if (strcmp(c->command, "run") != 0 && strcmp(c->command, "check") != 0 &&
        strcmp(c->command, "info") != 0)
        return PG_FAIL(err, PG_EINPUT, "unknown command '%s' (run, check or info)", c->command);
    if (!c->target)
        return PG_FAIL(err, PG_EINPUT, "%s: missing %s file", c->command,
                       strcmp(c->command, "info") == 0 ? "result" : "job");
    return PG_OK;
}

/* results/<job file name without .cfg>.h5, creating results/ when needed. */
static int output_path(const cli *c, char *buf, size_t n, pg_error *err)
{
    if (c->output) {
        struct stat st;
        size_t len = strlen(c->output);
        if (len == 0 || c->output[len - 1] == '/' || (stat(c->output, &st) == 0 && S_ISDIR(st.st_mode)))
            return PG_FAIL(err, PG_EINPUT, "-o '%s': names a directory; give a file name such as "
                           "results/sweep.h5", c->output);
        char tmp[1024];
        snprintf(tmp, sizeof tmp, "%s", c->output);
        const char *dir = dirname(tmp);
        if (stat(dir, &st) != 0 || !S_ISDIR(st.st_mode))
            return PG_FAIL(err, PG_EINPUT, "-o %s: directory %s does not exist", c->output, dir);
        snprintf(buf, n, "%s", c->output);
        return PG_OK;
    }
    char tmp[1024];
    snprintf(tmp, sizeof tmp, "%s", c->target);
    char *base = basename(tmp);
    char *dot = strrchr(base, '.');
    if (dot && strcmp(dot, ".cfg") == 0)
        *dot = '\0';
    if (mkdir("results", 0777) != 0 && errno != EEXIST)
        return PG_FAIL(err, PG_ERUNTIME, "cannot create directory results/: %s", strerror(errno));
    snprintf(buf, n, "results/%s.h5", base);
    return PG_OK;
}

static double work_of(const pg_job *job)
{
    return (double)job->n_points * (double)job->realizations * (double)job->n_steps;
}

static int command_check(const cli *c, pg_error *err)
{
    pg_job job;
    pg_plan plan;
    if (pg_job_load(&job, c->target, c->n_sets, c->sets, err))
        return err->code;
    int rc = pg_plan_build(&plan, &job, err);
    if (rc == PG_OK) {
        printf("%s: job \"%s\", model %s (%s), integrator %s\n", c->target, job.name, job.model,
               job.form, job.integrator);
        printf("  design points: %d\n", job.n_points);
        printf("  realizations per point: %ld, in %d blocks of up to %d\n", job.realizations,
               plan.n_blocks, job.block);
        printf("  steps: %ld of %g %s (%d output times)\n", job.n_steps, job.dt,
               job.units_si ? "s" : "tau", job.n_out);
        printf("  work: %d items, %.4g realization-steps\n", (int)plan.n_items, work_of(&job));
        /* what the results occupy: in the file, and held in memory until the run ends */
        const double per_point = 8.0 * plan.n_obs *
            (2.0 * job.n_out + (job.per_realization ? 2.0 * job.realizations : 0.0) +
             (double)job.samples * job.n_out + 5.0);
        const double blocks = 8.0 * plan.n_items *
            (2.0 * plan.n_obs * job.n_out + 2.0 * plan.n_obs * job.block);
        printf("  output: about %.3g MB; results in memory during the run: about %.3g MB over all ranks\n",
               job.n_points * per_point / 1e6, (blocks + job.n_points * per_point) / 1e6);
        for (int p = 0; p < job.n_points && p < 12; ++p) {
            const pg_point *pt = &job.points[p];
            printf("  point %d:", p);
            if (pt->mode)
                printf(" mode %d,", pt->mode);
            printf(" %d outrigger(s) at", pt->n_outriggers);
            for (int k = 0; k < pt->n_outriggers; ++k)
                printf(" %g", pt->position[k]);
            printf("\n");
        }
        if (job.n_points > 12)
            printf("  ... %d more points\n", job.n_points - 12);
        pg_plan_free(&plan);
    }
    pg_job_free(&job);
    return rc;
}

static int command_run(const cli *c, int rank, int size, pg_error *err)
{
    pg_job job;
    pg_plan plan;
    char out[1024];
    if (pg_job_load(&job, c->target, c->n_sets, c->sets, err))
        return err->code;
    int rc = pg_plan_build(&plan, &job, err);
    if (rc != PG_OK) {
        pg_job_free(&job);
        return rc;
    }
    rc = rank == 0 ? output_path(c, out, sizeof out, err) : PG_OK;
    /* every rank needs the same path and the same verdict */
    int ok = rc == PG_OK;
    if (PG_MPI(MPI_Bcast(&ok, 1, MPI_INT, 0, MPI_COMM_WORLD), err) ||
        PG_MPI(MPI_Bcast(out, sizeof out, MPI_CHAR, 0, MPI_COMM_WORLD), err))
        rc = err->code;
    else if (!ok && rank != 0)
        rc = PG_FAIL(err, PG_EINPUT, "rank 0 rejected the output path");
    if (rc == PG_OK && !c->quiet && rank == 0)
        fprintf(stderr, "pagoda: %s: %d points x %ld realizations x %ld steps = %.3g realization-steps on %d rank(s)\n",
                job.name, job.n_points, job.realizations, job.n_steps, work_of(&job), size);
    pg_run_result res;
    if (rc == PG_OK)
        rc = pg_run_execute(&plan, MPI_COMM_WORLD, c->quiet, &stop_requested, &res, err);
    if (rc == PG_OK) {
        rc = pg_h5_write_run(out, &job, &plan, &res, MPI_COMM_WORLD, err);
        long long diverged = 0, total = 0;
        for (int p = 0; p < job.n_points; ++p)
            if (res.owned[p])
                diverged += job.realizations - res.point[p].n_valid;
        if (PG_MPI(MPI_Reduce(&diverged, &total, 1, MPI_LONG_LONG, MPI_SUM, 0, MPI_COMM_WORLD), err) &&
            rc == PG_OK)
            rc = err->code;
        if (rc == PG_OK && rank == 0 && !c->quiet) {
            fprintf(stderr, "pagoda: wrote %s: %d points, %lld of %.0f realizations diverged and were left out\n",
                    out, job.n_points, total, (double)job.n_points * job.realizations);
            fprintf(stderr, "pagoda: %.1f s on %d rank(s) x %d thread(s), %.3g realization-steps/s\n",
                    res.seconds, size, res.threads, work_of(&job) / res.seconds);
        }
        pg_run_result_free(&res);
    }
    pg_plan_free(&plan);
    pg_job_free(&job);
    return rc;
}

int main(int argc, char **argv)
{
    pg_error err;
    pg_error_clear(&err);
    if (argc >= 2 && (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 ||
                      strcmp(argv[1], "help") == 0)) {
        usage(stdout);
        return 0;
    }
    if (argc >= 2 && strcmp(argv[1], "--version") == 0) {
        printf("pagoda %s (%s)\n", PAGODA_VERSION, PAGODA_GIT_COMMIT);
        return 0;
    }
    cli c;
    int rc = parse_cli(argc, argv, &c, &err);
    if (rc == PG_OK && strcmp(c.command, "check") == 0) {
        rc = command_check(&c, &err);
    } else if (rc == PG_OK && strcmp(c.command, "info") == 0) {
        rc = pg_h5_info(c.target, stdout, &err);
    } else if (rc == PG_OK && strcmp(c.command, "run") == 0) {
        int provided = 0, rank = 0, size = 1;
        if (MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided) != MPI_SUCCESS) {
            fprintf(stderr, "pagoda: error: MPI_Init_thread failed\n");
            return PG_ERUNTIME;
        }
        install_stop_handlers();
        if (PG_MPI(MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN), &err) ||
            PG_MPI(MPI_Comm_rank(MPI_COMM_WORLD, &rank), &err) ||
            PG_MPI(MPI_Comm_size(MPI_COMM_WORLD, &size), &err))
            rc = err.code;
        else if (provided < MPI_THREAD_SERIALIZED)
            rc = PG_FAIL(&err, PG_ERUNTIME, "the MPI library does not provide MPI_THREAD_SERIALIZED");
        else
            rc = command_run(&c, rank, size, &err);
        /* input errors are the same on every rank: rank 0 says it once; a runtime error is
         * told by the rank where it arose */
        if (rc != PG_OK && !err.from_peer && (rank == 0 || rc != PG_EINPUT))
            pg_error_print(&err);
        H5close(); /* before MPI_Finalize, which would otherwise tear HDF5 down itself */
        MPI_Finalize();
        return rc;
    } else if (rc == PG_OK) {
        rc = PG_FAIL(&err, PG_EINPUT, "unknown command '%s' (run, check or info)", c.command);
    }
    if (rc != PG_OK)
        pg_error_print(&err);
    return rc;
}
