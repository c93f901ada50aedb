/* pagoda: Monte-Carlo design sweeps for stochastically excited, controlled tall structures.
 *
 *   pagoda run JOB.cfg [-o OUT.h5] [--set key.path=value]... [--quiet]
 *   pagoda check JOB.cfg [--set ...]
 *   pagoda info OUT.h5
 *   pagoda settings [COMPONENT] [--markdown]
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
#ifdef _OPENMP
#include <omp.h>
#endif

#include "io/h5info.h"
#include "io/h5out.h"
#include "io/h5records.h"
#include "job/job.h"
#include "job/settings_doc.h"
#include "run/plan.h"
#include "run/records.h"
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
    int help, markdown;
    const char *target;   /* job file or result file */
    const char *output;
    char *sets[MAX_SETS];
    int n_sets;
    int quiet;
} cli;

static void usage(FILE *f, const char *command)
{
    if (command && strcmp(command, "run") == 0)
        fprintf(f,
                "usage: pagoda run JOB.cfg [-o OUT.h5] [--set key.path=value]... [--quiet]\n"
                "Integrate every design point of the job and write OUT.h5 (default\n"
                "results/<job file name>.h5; written as OUT.h5.partial, renamed when complete).\n"
                "  -o, --output FILE   result file\n"
                "  --set PATH=VALUE    change any setting, libconfig syntax: --set job.realizations=500,\n"
                "                      --set 'sweep.model.mode=[1,2]', --set excitation.S0=0.01\n"
                "  -q, --quiet         no progress lines\n"
                "Run on K ranks with mpirun -n K pagoda run ...; threads per rank from OMP_NUM_THREADS.\n"
                "Exit codes: 0 done, 1 bad input, 2 runtime failure.\n");
    else if (command && strcmp(command, "check") == 0)
        fprintf(f, "usage: pagoda check JOB.cfg [--set key.path=value]...\n"
                   "Validate the job; print its design space, work, output size and the model's\n"
                   "natural periods at the first points.\n");
    else if (command && strcmp(command, "info") == 0)
        fprintf(f, "usage: pagoda info OUT.h5\n"
                   "What a result file holds: axes, completeness, diverged realizations, and the\n"
                   "best point per statistic within each group of comparable points.\n");
    else if (command && strcmp(command, "excitation") == 0)
        fprintf(f, "usage: pagoda excitation JOB.cfg -o X.h5 [--set key.path=value]...\n"
                   "Sample records [K][T] of the job's excitation at design point 0 (K = job.realizations,\n"
                   "the same streams the structure sees), their Welch PSD estimate and the target PSD\n"
                   "(stationary excitations; the first tenth of each record is skipped).\n");
    else if (command && strcmp(command, "settings") == 0)
        fprintf(f, "usage: pagoda settings [COMPONENT] [--markdown]\n"
                   "Every setting of the job file, or of one model, excitation, envelope or section\n"
                   "(job, output), with type, unit, range, default and meaning. --markdown prints\n"
                   "docs/settings.md.\n");
    else
        fprintf(f,
                "usage: pagoda run JOB.cfg [-o OUT.h5] [--set key.path=value]... [--quiet]\n"
                "       pagoda check JOB.cfg [--set key.path=value]...\n"
                "       pagoda info OUT.h5\n"
                "       pagoda settings [COMPONENT] [--markdown]\n"
                "       pagoda excitation JOB.cfg -o X.h5 [--set key.path=value]...\n"
                "       pagoda --version | --help | COMMAND --help\n"
                "Job settings: pagoda settings, docs/settings.md; output layout: docs/hdf5-schema.md.\n"
                "Run on K ranks with mpirun -n K pagoda run ...; threads per rank from OMP_NUM_THREADS.\n");
}

static int parse_cli(int argc, char **argv, cli *c, pg_error *err)
{
    memset(c, 0, sizeof *c);
    if (argc < 2)
        return PG_FAIL(err, PG_EINPUT, "missing command (run, check, info or settings); see pagoda --help");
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
        } else if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            c->help = 1;
        } else if (strcmp(a, "--markdown") == 0) {
            c->markdown = 1;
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
        strcmp(c->command, "info") != 0 && strcmp(c->command, "settings") != 0 &&
        strcmp(c->command, "excitation") != 0)
        return PG_FAIL(err, PG_EINPUT, "unknown command '%s' (run, check, info, settings or excitation)",
                       c->command);
    if (c->help || strcmp(c->command, "settings") == 0)
        return PG_OK;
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

/* Realization-steps of the whole run (points may step differently: job.steps_per_period). */
static double work_of(const pg_job *job, const pg_plan *plan)
{
    double steps = 0.0;
    for (int p = 0; p < plan->n_points; ++p)
        steps += (double)plan->pt[p].n_steps;
    return steps * (double)job->realizations;
}

/* The natural periods and damping the plan's first points see, in seconds where known. */
static void print_point_dynamics(const pg_job *job, const pg_plan *plan, int p)
{
    const pg_plan_point *pp = &plan->pt[p];
    char desc[400];
    pg_job_describe_point(job, p, desc, sizeof desc);
    printf("  point %d: %s\n", p, desc[0] ? desc : "(no sweep)");
    printf("    model time tau = %.6g t; step h = %.4g tau (%d per job.dt); h omega_max = %.3g\n",
           pp->model.time_scale, pp->h, pp->substeps,
           pp->h * (pp->model.omega_max > pp->ex.max_rate ? pp->model.omega_max : pp->ex.max_rate));
    for (int n = 0; n < pp->model.n_modal; ++n)
        printf(pp->model.n_modal == 1 ? "    natural period%.0d: %.4g s, damping ratio %.3g %%\n"
                                      : "    natural period of mode %d: %.4g s, damping ratio %.3g %%\n",
               pp->model.n_modal == 1 ? 0 : n + 1, pp->model.period_s[n],
               100.0 * pp->model.damping_ratio[n]);
}

static int command_check(const cli *c, pg_error *err)
{
    pg_job job;
    pg_plan plan;
    if (pg_job_load(&job, c->target, c->n_sets, c->sets, err))
        return err->code;
    int rc = pg_plan_build(&plan, &job, err);
    if (rc == PG_OK && job.warning[0])
        fprintf(stderr, "pagoda: warning: %s\n", job.warning);
    if (rc == PG_OK && plan.warning[0])
        fprintf(stderr, "pagoda: warning: %s\n", plan.warning);
    if (rc == PG_OK) {
        printf("%s: job \"%s\", model %s, excitation %s%s%s, integrator %s\n", c->target, job.name,
               job.model, job.excitation_type->schema.name, job.envelope_type ? " with envelope " : "",
               job.envelope_type ? job.envelope_type->schema.name : "", job.integrator);
        printf("  design points: %d", job.n_points);
        for (int a = 0; a < job.n_axes; ++a)
            printf("%s%s (%d)", a ? " x " : " = ", job.axes[a].path, job.axes[a].count);
        printf("\n");
        printf("  realizations per point: %ld, in %d blocks of up to %d\n", job.realizations,
               plan.n_blocks, job.block);
        printf("  steps: %ld of %g %s (%d output times)\n", job.n_steps, job.dt,
               job.units_si ? "s" : "tau", job.n_out);
        printf("  work: %ld items, %.4g realization-steps\n", plan.n_items, work_of(&job, &plan));
        /* what the results occupy: in the file, and held in memory per rank during the run
         * (a point's statistics live only while its blocks are being merged) */
        const double per_point = 8.0 * (plan.n_obs * (2.0 * job.n_out + (double)job.samples * job.n_out + 2.0) +
                                        plan.layout.n_fields * ((job.per_realization ? job.realizations : 0.0) + 2.0));
        const double in_memory = 8.0 * (plan.n_obs * 2.0 * job.n_out + plan.layout.n_fields * (double)job.realizations +
                                        (double)job.samples * plan.n_obs * job.n_out);
        printf("  output: about %.3g MB; statistics in memory per point in flight: about %.3g MB\n",
               job.n_points * per_point / 1e6, in_memory / 1e6);
        for (int p = 0; p < job.n_points && p < 12; ++p)
            print_point_dynamics(&job, &plan, p);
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
    /* after every input check, so that a bad input is still one line */
    if (rc == PG_OK && rank == 0 && job.warning[0])
        fprintf(stderr, "pagoda: warning: %s\n", job.warning);
    if (rc == PG_OK && rank == 0 && plan.warning[0])
        fprintf(stderr, "pagoda: warning: %s\n", plan.warning);
    if (rc == PG_OK && !c->quiet && rank == 0)
        fprintf(stderr, "pagoda: %s: %d points x %ld realizations = %.3g realization-steps on %d rank(s)\n",
                job.name, job.n_points, job.realizations, work_of(&job, &plan), size);
    int threads = 1;
#ifdef _OPENMP
    threads = omp_get_max_threads();
#endif
    int *points = rc == PG_OK ? pg_calloc((size_t)job.n_points, sizeof *points, err) : NULL;
    if (rc == PG_OK && !points)
        rc = err->code;
    for (int p = 0; points && p < job.n_points; ++p)
        points[p] = p;
    pg_h5_run *h5 = NULL;
    if (rc == PG_OK)
        rc = pg_h5_open_run(&h5, out, &job, &plan, threads, MPI_COMM_WORLD, err);
    if (rc == PG_OK) {
        pg_sink sink = {.ctx = h5, .point_done = pg_h5_point_done};
        pg_run_info info;
        rc = pg_run_points(&plan, points, job.n_points, MPI_COMM_WORLD, c->quiet, &stop_requested, &sink,
                           &info, err);
        pg_error close_err;
        pg_error_clear(&close_err);
        int crc = pg_h5_close_run(h5, rc == PG_OK, info.seconds, MPI_COMM_WORLD, rc == PG_OK ? err : &close_err);
        if (rc == PG_OK)
            rc = crc;
        long long total = 0;
        if (PG_MPI(MPI_Reduce(&info.diverged, &total, 1, MPI_LONG_LONG, MPI_SUM, 0, MPI_COMM_WORLD), err) &&
            rc == PG_OK)
            rc = err->code;
        if (rc == PG_OK && !c->quiet && getenv("PAGODA_REPORT_MEMORY"))
            fprintf(stderr, "pagoda: rank %d held at most %d point(s) in flight\n", rank,
                    info.max_points_in_flight);
        if (rc == PG_OK && rank == 0 && !c->quiet) {
            fprintf(stderr, "pagoda: wrote %s: %d points, %lld of %.0f realizations diverged and were left out\n",
                    out, job.n_points, total, (double)job.n_points * job.realizations);
            fprintf(stderr, "pagoda: %.1f s on %d rank(s) x %d thread(s), %.3g realization-steps/s\n",
                    info.seconds, size, info.threads, work_of(&job, &plan) / info.seconds);
        }
    }
    free(points);
    pg_plan_free(&plan);
    pg_job_free(&job);
    return rc;
}

/* Records of the excitation at design point 0 and their PSD. */
static int command_excitation(const cli *c, pg_error *err)
{
    if (!c->output)
        return PG_FAIL(err, PG_EINPUT, "excitation: give the output file with -o X.h5");
    pg_job job;
    pg_plan plan;
    if (pg_job_load(&job, c->target, c->n_sets, c->sets, err))
        return err->code;
    char out[1024];
    int rc = pg_plan_build(&plan, &job, err);
    if (rc != PG_OK) {
        pg_job_free(&job);
        return rc;
    }
    rc = output_path(c, out, sizeof out, err);
    pg_records rec;
    if (rc == PG_OK)
        rc = pg_records_make(&plan, 0, job.realizations, &rec, err);
    if (rc == PG_OK) {
        const int skip = job.n_out / 10;
        int segment = 8;
        while (segment * 2 <= (job.n_out - skip) / 4 && segment < 1024)
            segment *= 2;
        if (job.n_out - skip >= 2 * segment)
            rc = pg_records_psd(&plan, 0, &rec, segment, skip, err);
        if (rc == PG_OK)
            rc = pg_h5_write_records(out, &job, 0, &rec, err);
        if (rc == PG_OK && !c->quiet)
            fprintf(stderr, "pagoda: wrote %s: %ld records of %d samples%s\n", out, rec.K, rec.T,
                    rec.F ? ", their PSD estimate and the target" : " (too short for a PSD estimate)");
        pg_records_free(&rec);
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
        usage(stdout, argc >= 3 ? argv[2] : NULL);
        return 0;
    }
    if (argc >= 2 && strcmp(argv[1], "--version") == 0) {
        printf("pagoda %s (%s)\n", PAGODA_VERSION, PAGODA_GIT_COMMIT);
        return 0;
    }
    cli c;
    int rc = parse_cli(argc, argv, &c, &err);
    if (rc == PG_OK && c.help) {
        usage(stdout, c.command);
        return 0;
    }
    if (rc == PG_OK && strcmp(c.command, "settings") == 0) {
        rc = c.markdown ? pg_settings_markdown(stdout, &err) : pg_settings_print(stdout, c.target, &err);
    } else if (rc == PG_OK && strcmp(c.command, "excitation") == 0) {
        rc = command_excitation(&c, &err);
    } else if (rc == PG_OK && strcmp(c.command, "check") == 0) {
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
        rc = PG_FAIL(&err, PG_EINPUT, "unknown command '%s' (run, check, info or settings)", c.command);
    }
    if (rc != PG_OK)
        pg_error_print(&err);
    return rc;
}
