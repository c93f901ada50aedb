/* pagoda run: integrate the job's design points (or a range of them) into OUT.h5, and
 * continue a run a signal stopped (--resume).
 *
 * The output's life: OUT.h5.partial while points are being written (each one as it
 * completes, /design/complete marking it); renamed to OUT.h5 when every point asked for
 * is complete. A stop by SIGTERM/SIGINT keeps OUT.h5.partial and exits 3; --resume checks
 * that it belongs to this very job (schema, seed, effective job text) and runs only the
 * points not yet complete. Because a realization's noise depends only on (seed, point,
 * realization), the resumed file's results equal an uninterrupted run's bit for bit. */
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#ifdef _OPENMP
#include <omp.h>
#endif

#include "cli/cli.h"
#include "core/mpi_check.h"
#include "io/h5out.h"
#include "io/output_lock.h"
#include "run/budget.h"
#include "run/scheduler.h"

/* What rank 0 decided about the output, broadcast to every rank. */
typedef struct output_plan {
    char path[1024];
    int resume;          /* continue path.partial */
    int nothing_to_do;   /* path is complete for the points asked for */
} output_plan;

static int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

/* Rank 0: where the results go and whether the run starts afresh or resumes; complete[P]
 * holds the points already complete. */
static int decide_output(const pg_cli *c, const pg_job *job, long from, long to, output_plan *o,
                         unsigned char *complete, pg_output_lock *lock, pg_error *err)
{
    if (pg_cli_output_path(c, o->path, sizeof o->path, err))
        return err->code;
    /* before anything looks at the files: whatever is decided below stays true while we run */
    if (pg_output_lock_acquire(lock, o->path, stderr, err))
        return err->code;
    char partial[1100];
    snprintf(partial, sizeof partial, "%s.partial", o->path);
    const int have_partial = exists(partial), have_done = exists(o->path);
    struct stat st;
    if (have_partial && (stat(partial, &st) != 0 || !S_ISREG(st.st_mode)))
        return PG_FAIL(err, PG_EINPUT, "%s is in the way (not a file): move it, or choose another -o", partial);
    memset(complete, 0, (size_t)job->n_points);
    if (c->overwrite)
        return PG_OK; /* a new partial; OUT.h5 is replaced only when the new run completes */
    if (!c->resume) {
        if (have_partial)
            return PG_FAIL(err, PG_EINPUT, "%s is a stopped run's output: continue it with --resume, or start "
                           "again with --overwrite", partial);
        if (have_done)
            return PG_FAIL(err, PG_EINPUT, "%s exists: replace it with --overwrite (or choose another -o)",
                           o->path);
        return PG_OK;
    }
    int nothing_readable = 0;
    if (have_partial) {
        if (pg_h5_resume_check(partial, job, c->allow_mixed_builds, complete, &nothing_readable, err)) {
            if (!nothing_readable)
                return err->code;
            /* a requeued job whose first run was killed while creating the file: start over */
            fprintf(stderr, "pagoda: %s: starting afresh\n", err->msg);
            pg_error_clear(err);
            memset(complete, 0, (size_t)job->n_points);
            return PG_OK;
        }
        o->resume = 1;
        return PG_OK;
    }
    if (have_done) {
        if (pg_h5_resume_check(o->path, job, c->allow_mixed_builds, complete, &nothing_readable, err))
            return err->code;
        for (long p = from; p < to; ++p)
            if (!complete[p])
                return PG_FAIL(err, PG_EINPUT, "%s is complete but lacks design point %ld of the points asked "
                               "for: run them into another file, or start again with --overwrite", o->path, p);
        o->nothing_to_do = 1;
        return PG_OK;
    }
    if (!c->quiet)
        fprintf(stderr, "pagoda: nothing to resume at %s: starting the run\n", partial);
    return PG_OK;
}

int pg_command_run(const pg_cli *c, int rank, int size, const volatile sig_atomic_t *stop, int *hdf5_unusable,
                   pg_error *err)
{
    pg_job job;
    pg_plan plan;
    if (pg_job_load(&job, c->target, c->n_sets, c->sets, err))
        return err->code;
    int rc = pg_plan_build(&plan, &job, err);
    if (rc != PG_OK) {
        pg_job_free(&job);
        return rc;
    }
    const long from = c->has_points ? c->points_from : 0, to = c->has_points ? c->points_to : job.n_points;
    if (c->has_points && to > job.n_points)
        rc = PG_FAIL(err, PG_EINPUT, "--points %ld:%ld: the job has %d design points (0:%d)", from, to, job.n_points,
                     job.n_points);
    output_plan o;
    memset(&o, 0, sizeof o);
    pg_output_lock lock = {.fd = -1};
    unsigned char *complete = rc == PG_OK ? pg_calloc((size_t)job.n_points, 1, err) : NULL;
    int *points = complete ? pg_calloc((size_t)job.n_points, sizeof *points, err) : NULL;
    if (rc == PG_OK && !points)
        rc = err->code;
    if (rc == PG_OK && rank == 0)
        rc = decide_output(c, &job, from, to, &o, complete, &lock, err);
    /* rank 0, before anything is written: does the job fit the memory and the disk? A new
     * file holds every point's rows; a resumed one gets the rows of the points still to run */
    char budget_warning[600] = "";
    if (rc == PG_OK && rank == 0 && !o.nothing_to_do) {
        long rows = job.n_points;
        if (o.resume) {
            rows = 0;
            for (long p = from; p < to; ++p)
                rows += !complete[p];
        }
        pg_budget b;
        pg_budget_estimate(&job, &plan, &b);
        rc = pg_budget_check(&job, &b, o.path, rows, budget_warning, sizeof budget_warning, err);
    }
    /* every rank needs the same path, the same verdict and the same points */
    int ok = rc == PG_OK;
    if (PG_MPI(MPI_Bcast(&ok, 1, MPI_INT, 0, MPI_COMM_WORLD), err))
        rc = err->code;
    else if (!ok && rank != 0)
        rc = PG_FAIL(err, PG_EINPUT, "rank 0 rejected the output");
    if (ok && (PG_MPI(MPI_Bcast(&o, sizeof o, MPI_BYTE, 0, MPI_COMM_WORLD), err) ||
               PG_MPI(MPI_Bcast(complete, job.n_points, MPI_UNSIGNED_CHAR, 0, MPI_COMM_WORLD), err)))
        rc = err->code;
    int n_points = 0, n_done_before = 0;
    for (long p = from; rc == PG_OK && p < to; ++p) {
        if (complete[p])
            ++n_done_before;
        else
            points[n_points++] = (int)p;
    }
    /* after every input check, so that a bad input is still one line */
    if (rc == PG_OK && rank == 0 && job.warning[0])
        fprintf(stderr, "pagoda: warning: %s\n", job.warning);
    if (rc == PG_OK && rank == 0 && plan.warning[0])
        fprintf(stderr, "pagoda: warning: %s\n", plan.warning);
    if (rc == PG_OK && rank == 0 && budget_warning[0])
        fprintf(stderr, "pagoda: warning: %s\n", budget_warning);
    if (rc == PG_OK && o.nothing_to_do) {
        if (rank == 0 && !c->quiet)
            fprintf(stderr, "pagoda: %s is complete: nothing to resume\n", o.path);
        goto done;
    }
    /* a signal during start-up (MPI_Init, loading, planning) stops before any file exists */
    if (rc == PG_OK && stop && *stop) {
        rc = PG_FAIL(err, PG_EINTERRUPTED, "stopped by a signal before the run began; nothing was written");
        goto done;
    }
    if (rc == PG_OK && !c->quiet && rank == 0) {
        if (o.resume)
            fprintf(stderr, "pagoda: resuming %s.partial: %d of %ld points complete, %d to run\n", o.path,
                    n_done_before, to - from, n_points);
        fprintf(stderr, "pagoda: %s: %d points x %ld realizations = %.3g realization-steps on %d rank(s)\n",
                job.name, n_points, job.realizations, pg_cli_work(&job, &plan, points, n_points), size);
    }
    int threads = 1;
#ifdef _OPENMP
    threads = omp_get_max_threads();
#endif
    pg_h5_run *h5 = NULL;
    if (rc == PG_OK)
        rc = pg_h5_open_run(&h5, o.path, &job, &plan, threads, o.resume, MPI_COMM_WORLD, err);
    if (rc == PG_OK) {
        pg_sink sink = {.ctx = h5, .point_done = pg_h5_point_done, .flush = pg_h5_flush};
        pg_run_info info;
        rc = pg_run_points(&plan, points, n_points, MPI_COMM_WORLD, c->quiet, stop, &sink, &info, err);
        pg_error close_err;
        pg_error_clear(&close_err);
        /* a completed run is renamed; a stopped or failed one keeps its complete points */
        const pg_h5_outcome outcome = rc == PG_OK ? PG_H5_DONE : PG_H5_KEEP;
        int crc = pg_h5_close_run(h5, outcome, info.seconds, MPI_COMM_WORLD, hdf5_unusable, rc == PG_OK ? err : &close_err);
        if (rc == PG_OK)
            rc = crc;
        long long total = 0;
        if (PG_MPI(MPI_Reduce(&info.diverged, &total, 1, MPI_LONG_LONG, MPI_SUM, 0, MPI_COMM_WORLD), err) &&
            rc == PG_OK)
            rc = err->code;
        if (rc == PG_EINTERRUPTED && crc == PG_OK) {
            /* one line, from rank 0; the command to continue is the one that was given */
            char points_opt[64] = "";
            if (c->has_points)
                snprintf(points_opt, sizeof points_opt, " --points %ld:%ld", from, to);
            const int w = snprintf(err->msg, sizeof err->msg, "stopped by a signal; the complete points are kept "
                                   "in %.300s.partial; resume with: pagoda run %.300s -o %.300s --resume%s", o.path,
                                   c->target, o.path, points_opt);
            (void)w; /* a truncated message is still one line */
            err->from_peer = rank != 0;
        } else if (rc != PG_OK && rc != PG_EINPUT && crc == PG_OK && !err->from_peer) {
            const size_t n = strlen(err->msg);
            const int w = snprintf(err->msg + n, sizeof err->msg - n, " (the complete points are kept in "
                                   "%.300s.partial: --resume continues)", o.path);
            (void)w;
        }
        if (rc == PG_OK && !c->quiet && getenv("PAGODA_REPORT_TIMES"))
            fprintf(stderr, "pagoda: rank %d: %ld items, %.3f s integrating, %.3f s between items, %.3f s "
                    "idle after the last (thread-seconds, %d thread(s)), %.3f s waiting for the peers at the end\n",
                    rank, info.items, info.busy_seconds, info.between_seconds,
                    info.threads * info.loop_seconds - info.busy_seconds - info.between_seconds, info.threads,
                    info.finish_seconds);
        if (rc == PG_OK && !c->quiet && getenv("PAGODA_REPORT_MEMORY"))
            fprintf(stderr, "pagoda: rank %d held at most %d point(s) in flight\n", rank,
                    info.max_points_in_flight);
        if (rc == PG_OK && rank == 0 && !c->quiet) {
            fprintf(stderr, "pagoda: wrote %s: %d points, %lld of %.0f realizations diverged and were left out\n",
                    o.path, n_points, total, (double)n_points * job.realizations);
            fprintf(stderr, "pagoda: %.1f s on %d rank(s) x %d thread(s), %.3g realization-steps/s\n",
                    info.seconds, size, info.threads, pg_cli_work(&job, &plan, points, n_points) / info.seconds);
        }
    }
done:
    /* after the rename (pg_h5_close_run): the output is ours until it is final */
    pg_output_lock_release(&lock);
    free(points);
    free(complete);
    pg_plan_free(&plan);
    pg_job_free(&job);
    return rc;
}
