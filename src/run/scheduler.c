#include <limits.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "run/block.h"
#include "run/progress.h"
#include "run/scheduler.h"

enum { TAG_BLOCK = 1, TAG_FINISH = 2 };

/* The partial statistics of a point this rank owns. */
typedef struct owned_point {
    pg_point_stats st;
    pg_block_stats *pending;   /* [n_blocks], blocks that arrived before their predecessors */
    int started, done;
} owned_point;

typedef struct run_state {
    const pg_plan *plan;
    const int *points;
    int n_points, rank, size;
    int run_length;            /* owner_of: points dealt to one owner in a row */
    long n_items;
    long take;                 /* items a thread takes from the counter at once */
    MPI_Comm comm;
    const pg_sink *sink;
    owned_point *own;          /* [n_points], used where owner_of(j) == rank */
    /* blocks finished by the threads, waiting for the MPI thread (guarded by pg_queue) */
    pg_block_stats *queue;
    int q_len, q_cap;
    /* blocks sent to their owners, kept until the send completes */
    pg_block_stats *out_blk;
    MPI_Request *out_req;
    int out_len, out_cap;
    int finished_peers;
    int failed;                /* set by any thread (pg_mpi critical) */
    pg_error err;              /* the first failure */
    int in_flight, max_in_flight;
    long long diverged;
    double busy_seconds, between_seconds; /* summed over the threads (pg_mpi critical) */
    long items;
} run_state;

/* The threads' own clock (MPI_Wtime is an MPI call, and under MPI_THREAD_SERIALIZED only one
 * thread at a time may make one). */
static double thread_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int owner_of(const run_state *rs, int j)
{
    return (j / rs->run_length) % rs->size;
}

/* Points are dealt to the owners in runs of this many consecutive places: one (round
 * robin) for short lists, up to 1024 for sweeps of many points, so that the points a rank
 * hands its sink in a second are a few runs of consecutive points instead of every size-th
 * one (for the HDF5 sink: a few pieces of each dataset per flush instead of one write per
 * row); a rank still owns at least 16 runs. */
static int ownership_run_length(int n_points, int size)
{
    const long per_run = (long)n_points / (16L * size);
    return per_run < 1 ? 1 : per_run > 1024 ? 1024 : (int)per_run;
}

static void fail(run_state *rs, const pg_error *e)
{
    if (!rs->failed)
        rs->err = *e;
    rs->failed = 1;
}

/* The shared counters on rank 0: the next work item, and the realization-steps of the
 * blocks finished on every rank (what the progress ETA is based on). */
enum { COUNTER_ITEM = 0, COUNTER_WORK_DONE = 1, N_COUNTERS = 2 };

/* Report the realization-steps of the blocks finished since the last take (0: none) and take
 * the next `count` work items [*item, *item + count) from the shared counter on rank 0, in
 * one access epoch; *work_done (when not NULL) gets the run's finished realization-steps (a
 * plain counter when the run has one rank: singleton MPI cannot always create windows). */
static int next_items(MPI_Win win, long *local_counter, long count, long finished, long *item, long *work_done,
                      pg_error *err)
{
    if (win == MPI_WIN_NULL) {
        local_counter[COUNTER_WORK_DONE] += finished;
        *item = local_counter[COUNTER_ITEM];
        local_counter[COUNTER_ITEM] += count;
        if (work_done)
            *work_done = local_counter[COUNTER_WORK_DONE];
        return PG_OK;
    }
    long ignored = 0;
    if (PG_MPI(MPI_Win_lock(MPI_LOCK_SHARED, 0, 0, win), err) ||
        (finished > 0 && PG_MPI(MPI_Accumulate(&finished, 1, MPI_LONG, 0, COUNTER_WORK_DONE, 1, MPI_LONG, MPI_SUM,
                                               win), err)) ||
        PG_MPI(MPI_Fetch_and_op(&count, item, MPI_LONG, 0, COUNTER_ITEM, MPI_SUM, win), err) ||
        (work_done && PG_MPI(MPI_Fetch_and_op(&ignored, work_done, MPI_LONG, 0, COUNTER_WORK_DONE, MPI_NO_OP, win),
                             err)) ||
        PG_MPI(MPI_Win_unlock(0, win), err))
        return err->code;
    return PG_OK;
}

/* Items a thread takes from the counter at once. One, unless the items are many and
 * small: a sweep of many one-second points spent more time on the counter on rank 0 (which
 * answers a remote fetch only when it is itself in MPI, between its items) than on
 * integrating. A take holds about 1e5 realization-steps of the shortest point (a few ms)
 * and at most 1/64 of every worker's share, so the last takes still balance the ranks. */
static long items_per_take(const pg_plan *plan, const int *points, int n_points, int workers)
{
    long steps = LONG_MAX;
    for (int j = 0; j < n_points; ++j)
        if (plan->pt[points[j]].n_steps < steps)
            steps = plan->pt[points[j]].n_steps;
    const double item_work = (double)(steps > 0 ? steps : 1) * (double)plan->job->block;
    const double by_work = 1e5 / item_work;
    const double by_share = (double)n_points * plan->n_blocks / (64.0 * workers);
    const double take = by_work < by_share ? by_work : by_share;
    return take < 1.0 ? 1 : take > 4096.0 ? 4096 : (long)take;
}

/* A block of an owned point arrives: merge what is now in order; a complete point goes to
 * the sink and is freed. Takes ownership of blk's buffer. */
static int deliver(run_state *rs, pg_block_stats *blk, pg_error *err)
{
    const pg_plan *plan = rs->plan;
    const pg_job *job = plan->job;
    const int j = blk->point, b = blk->block;
    if (j < 0 || j >= rs->n_points || b < 0 || b >= plan->n_blocks || owner_of(rs, j) != rs->rank ||
        rs->own[j].done) {
        pg_block_stats_free(blk);
        return PG_FAIL(err, PG_ERUNTIME, "unexpected block %d of point %d", b, j);
    }
    owned_point *op = &rs->own[j];
    if (!op->started) {
        op->pending = pg_calloc((size_t)plan->n_blocks, sizeof *op->pending, err);
        if (!op->pending || pg_point_stats_init(&op->st, plan->n_obs, job->n_out, plan->layout.n_fields,
                                                job->realizations, job->samples, err)) {
            free(op->pending);
            op->pending = NULL;
            pg_block_stats_free(blk);
            return PG_ERUNTIME;
        }
        op->started = 1;
        if (++rs->in_flight > rs->max_in_flight)
            rs->max_in_flight = rs->in_flight;
    }
    op->pending[b] = *blk;
    while (op->st.next_block < plan->n_blocks && op->pending[op->st.next_block].buf) {
        pg_block_stats *next = &op->pending[op->st.next_block];
        pg_point_stats_add(&op->st, next, (long)next->block * job->block);
        pg_block_stats_free(next);
    }
    if (op->st.next_block < plan->n_blocks)
        return PG_OK;
    int rc = rs->sink && rs->sink->point_done ? rs->sink->point_done(rs->sink->ctx, rs->points[j], &op->st, err)
                                              : PG_OK;
    rs->diverged += op->st.realizations - op->st.n_valid;
    pg_point_stats_free(&op->st);
    free(op->pending);
    op->pending = NULL;
    op->done = 1;
    --rs->in_flight;
    return rc;
}

static int send_block(run_state *rs, pg_block_stats *blk, pg_error *err)
{
    if (rs->out_len == rs->out_cap) {
        int cap = rs->out_cap ? 2 * rs->out_cap : 64;
        pg_block_stats *b = realloc(rs->out_blk, (size_t)cap * sizeof *b);
        if (b)
            rs->out_blk = b;
        MPI_Request *r = b ? realloc(rs->out_req, (size_t)cap * sizeof *r) : NULL;
        if (!r) {
            pg_block_stats_free(blk);
            return PG_FAIL(err, PG_ERUNTIME, "out of memory for outgoing blocks");
        }
        rs->out_req = r;
        rs->out_cap = cap;
    }
    rs->out_blk[rs->out_len] = *blk;
    if (PG_MPI(MPI_Isend(blk->buf, (int)blk->buf_len, MPI_DOUBLE, owner_of(rs, blk->point), TAG_BLOCK,
                         rs->comm, &rs->out_req[rs->out_len]), err)) {
        pg_block_stats_free(blk);
        return err->code;
    }
    ++rs->out_len;
    return PG_OK;
}

/* Free the send buffers whose sends completed. */
static int reap_sends(run_state *rs, pg_error *err)
{
    int keep = 0;
    for (int i = 0; i < rs->out_len; ++i) {
        int done = 0;
        if (PG_MPI(MPI_Test(&rs->out_req[i], &done, MPI_STATUS_IGNORE), err))
            return err->code;
        if (done) {
            pg_block_stats_free(&rs->out_blk[i]);
        } else {
            rs->out_blk[keep] = rs->out_blk[i];
            rs->out_req[keep] = rs->out_req[i];
            ++keep;
        }
    }
    rs->out_len = keep;
    return PG_OK;
}

/* Receive one message whose envelope is st. */
static int receive(run_state *rs, const MPI_Status *st, pg_error *err)
{
    if (st->MPI_TAG == TAG_FINISH) {
        int status = 0;
        if (PG_MPI(MPI_Recv(&status, 1, MPI_INT, st->MPI_SOURCE, TAG_FINISH, rs->comm, MPI_STATUS_IGNORE), err))
            return err->code;
        ++rs->finished_peers;
        if (status != PG_OK && !rs->failed) {
            pg_error peer;
            pg_error_clear(&peer);
            PG_FAIL(&peer, status, "rank %d failed", st->MPI_SOURCE);
            peer.from_peer = 1;
            fail(rs, &peer);
        }
        return PG_OK;
    }
    int count = 0;
    if (PG_MPI(MPI_Get_count(st, MPI_DOUBLE, &count), err))
        return err->code;
    double *buf = pg_calloc((size_t)(count > 0 ? count : 1), sizeof(double), err);
    if (!buf)
        return err->code;
    if (PG_MPI(MPI_Recv(buf, count, MPI_DOUBLE, st->MPI_SOURCE, TAG_BLOCK, rs->comm, MPI_STATUS_IGNORE), err)) {
        free(buf);
        return err->code;
    }
    pg_block_stats b;
    if (pg_block_stats_adopt(&b, buf, (size_t)count, err)) {
        free(buf);
        return err->code;
    }
    if (rs->failed) { /* draining after a failure: nothing more is merged */
        pg_block_stats_free(&b);
        return PG_OK;
    }
    return deliver(rs, &b, err);
}

/* The MPI thread's turn: route finished blocks, take in what arrived, reap sends. Called
 * inside the pg_mpi critical section (or outside any parallel region). */
static void service(run_state *rs)
{
    pg_error err;
    pg_error_clear(&err);
    int rc = PG_OK;
    pg_block_stats *batch = NULL;
    int n = 0;
#pragma omp critical(pg_queue)
    {
        batch = rs->queue;
        n = rs->q_len;
        rs->queue = NULL;
        rs->q_len = rs->q_cap = 0;
    }
    for (int i = 0; i < n; ++i) {
        if (rc != PG_OK || rs->failed) {
            pg_block_stats_free(&batch[i]);
            continue;
        }
        rc = owner_of(rs, batch[i].point) == rs->rank ? deliver(rs, &batch[i], &err)
                                                      : send_block(rs, &batch[i], &err);
    }
    free(batch);
    if (rs->size > 1) {
        int flag = 1;
        while (rc == PG_OK && flag) {
            MPI_Status st;
            rc = PG_MPI(MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, rs->comm, &flag, &st), &err);
            if (rc == PG_OK && flag)
                rc = receive(rs, &st, &err);
        }
        if (rc == PG_OK)
            rc = reap_sends(rs, &err);
    }
    /* a sink that holds finished points back writes them when they are due */
    if (rc == PG_OK && !rs->failed && rs->sink && rs->sink->flush)
        rc = rs->sink->flush(rs->sink->ctx, 0, &err);
    if (rc != PG_OK)
        fail(rs, &err);
}

static int enqueue(run_state *rs, pg_block_stats *blk, pg_error *err)
{
    int rc = PG_OK;
#pragma omp critical(pg_queue)
    {
        if (rs->q_len == rs->q_cap) {
            int cap = rs->q_cap ? 2 * rs->q_cap : 16;
            pg_block_stats *q = realloc(rs->queue, (size_t)cap * sizeof *q);
            if (q) {
                rs->queue = q;
                rs->q_cap = cap;
            } else {
                rc = PG_FAIL(err, PG_ERUNTIME, "out of memory for finished blocks");
            }
        }
        if (rc == PG_OK)
            rs->queue[rs->q_len++] = *blk;
    }
    if (rc != PG_OK)
        pg_block_stats_free(blk);
    return rc;
}

static void work_loop(run_state *rs, MPI_Win win, long *counter, pg_progress *progress,
                      const volatile sig_atomic_t *stop_flag, int *threads)
{
    const pg_plan *plan = rs->plan;
    *threads = 1;
#pragma omp parallel
    {
#ifdef _OPENMP
        const int is_mpi_thread = omp_get_thread_num() == 0;
#pragma omp single
        *threads = omp_get_num_threads();
#else
        const int is_mpi_thread = 1;
#endif
        pg_error terr;
        pg_error_clear(&terr);
        pg_block_work w;
        int rc = pg_block_work_init(&w, plan, &terr);
        w.stop = stop_flag;
        long next = 0, end = 0; /* this thread's items taken and not yet run */
        long finished = 0;      /* realization-steps of its blocks since its last take, not yet reported */
        long work_done = 0;     /* the run's finished realization-steps, as of its last take */
        double busy = 0.0, between = 0.0, mark = thread_seconds();
        long items = 0;
        while (rc == PG_OK) {
            long item = 0;
            int stop = 0;
#pragma omp critical(pg_mpi)
            {
                if (is_mpi_thread)
                    service(rs);
                stop = rs->failed;
                if (!stop && next == end &&
                    (rc = next_items(win, counter, rs->take, finished, &next, progress->enabled ? &work_done : NULL,
                                     &terr)) == PG_OK) {
                    end = next + rs->take;
                    finished = 0;
                }
                if (!stop && rc == PG_OK)
                    item = next++;
                if (rc == PG_OK && !stop && stop_flag && *stop_flag)
                    rc = PG_FAIL(&terr, PG_EINTERRUPTED, "stopped by a signal");
                if (rc == PG_OK && !stop)
                    pg_progress_update(progress, item < rs->n_items ? item : rs->n_items, (double)work_done);
            }
            const double taken = thread_seconds();
            between += taken - mark;
            mark = taken;
            if (rc != PG_OK || stop || item >= rs->n_items)
                break;
            const int j = (int)(item / plan->n_blocks), b = (int)(item % plan->n_blocks);
            pg_block_stats blk;
            rc = pg_block_run(plan, rs->points[j], b, &w, &blk, &terr);
            finished += (long)pg_plan_block_lanes(plan, b) * plan->pt[rs->points[j]].n_steps;
            ++items;
            if (rc == PG_OK) {
                blk.point = j; /* the owner finds the point by its place in the list */
                pg_block_stats_set_valid(&blk, blk.n_valid);
                rc = enqueue(rs, &blk, &terr);
            }
            const double done = thread_seconds();
            busy += done - mark;
            mark = done;
        }
        pg_block_work_free(&w);
#pragma omp critical(pg_mpi)
        {
            rs->busy_seconds += busy;
            rs->between_seconds += between;
            rs->items += items;
            if (rc != PG_OK)
                fail(rs, &terr);
        }
    }
}

/* Wait for the next message without holding a core: OpenMPI's MPI_Probe spins, and a rank
 * that has finished its items while a peer still integrates would take from that peer the
 * core its threads need whenever the machine has no core to spare (2 ranks x 2 threads on
 * 2 cores, or other work beside the run). Probe, then sleep a while that grows from 20 us
 * to 1 ms: a message waits at most that long, against items of tenths of seconds. */
static int probe_without_spinning(MPI_Comm comm, MPI_Status *st, pg_error *err)
{
    long pause_ns = 20000;
    for (;;) {
        int flag = 0;
        if (PG_MPI(MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, comm, &flag, st), err))
            return err->code;
        if (flag)
            return PG_OK;
        const struct timespec pause = {0, pause_ns};
        nanosleep(&pause, NULL); /* woken early by a signal: probes again, no harm */
        if (pause_ns < 1000000)
            pause_ns *= 2;
    }
}

/* After the work: send every peer our status, then take in blocks until every peer has
 * said it is finished (its blocks precede its FINISH), so no send is left unmatched even
 * when a rank failed. */
static void finish(run_state *rs)
{
    service(rs);
    if (rs->size == 1)
        return;
    MPI_Request *req = calloc((size_t)rs->size, sizeof *req);
    int status = rs->failed ? (rs->err.code ? rs->err.code : PG_ERUNTIME) : PG_OK, n_req = 0;
    pg_error err;
    pg_error_clear(&err);
    int rc = req ? PG_OK : PG_FAIL(&err, PG_ERUNTIME, "out of memory");
    for (int r = 0; rc == PG_OK && r < rs->size; ++r)
        if (r != rs->rank)
            rc = PG_MPI(MPI_Isend(&status, 1, MPI_INT, r, TAG_FINISH, rs->comm, &req[n_req++]), &err);
    while (rc == PG_OK && rs->finished_peers < rs->size - 1) {
        MPI_Status st;
        rc = probe_without_spinning(rs->comm, &st, &err);
        if (rc == PG_OK)
            rc = receive(rs, &st, &err);
        if (rc != PG_OK) {
            /* a message that cannot be taken in (no memory for it, or MPI failing) would be
             * probed again forever, and the peers wait for this rank: stop them all */
            pg_error_print(&err);
            MPI_Abort(rs->comm, PG_ERUNTIME);
        }
    }
    if (n_req > 0 && PG_MPI(MPI_Waitall(n_req, req, MPI_STATUSES_IGNORE), &err) == PG_OK &&
        rs->out_len > 0)
        PG_MPI(MPI_Waitall(rs->out_len, rs->out_req, MPI_STATUSES_IGNORE), &err);
    for (int i = 0; i < rs->out_len; ++i)
        pg_block_stats_free(&rs->out_blk[i]);
    rs->out_len = 0;
    if (err.code)
        fail(rs, &err);
    free(req);
}

int pg_run_points(const pg_plan *plan, const int *points, int n_points, MPI_Comm comm, int quiet,
                  const volatile sig_atomic_t *stop, const pg_sink *sink, pg_run_info *info,
                  pg_error *err)
{
    memset(info, 0, sizeof *info);
    run_state rs;
    memset(&rs, 0, sizeof rs);
    rs.plan = plan;
    rs.points = points;
    rs.n_points = n_points;
    rs.n_items = (long)n_points * plan->n_blocks;
    rs.comm = comm;
    rs.sink = sink;
    if (PG_MPI(MPI_Comm_rank(comm, &rs.rank), err) || PG_MPI(MPI_Comm_size(comm, &rs.size), err))
        return err->code;
    rs.run_length = ownership_run_length(n_points, rs.size);
#ifdef _OPENMP
    rs.take = items_per_take(plan, points, n_points, rs.size * omp_get_max_threads());
#else
    rs.take = items_per_take(plan, points, n_points, rs.size);
#endif
    info->rank = rs.rank;
    info->size = rs.size;
    rs.own = pg_calloc((size_t)(n_points > 0 ? n_points : 1), sizeof *rs.own, err);
    int rc = rs.own ? PG_OK : PG_ERUNTIME;
    rc = pg_mpi_agree(comm, rc, "allocating the run's bookkeeping", err);
    if (rc != PG_OK) {
        free(rs.own);
        return rc;
    }
    long counter[N_COUNTERS] = {0};
    MPI_Win win = MPI_WIN_NULL;
    if (rs.size > 1) {
        /* The window's memory is MPI's (MPI_Win_allocate, not MPI_Win_create on our array):
         * then ranks on one node share it (OpenMPI's osc/sm) and a take is an atomic on
         * shared memory. On memory of our own OpenMPI falls back to osc/rdma over vader,
         * whose fetch-and-op waits until rank 0 itself enters MPI, i.e. until it finishes
         * its current item: rank 1 idled up to a whole item (~0.3 s) per take. */
        long *shared = NULL;
        rc = PG_MPI(MPI_Win_allocate(rs.rank == 0 ? (MPI_Aint)sizeof counter : 0, sizeof counter[0], MPI_INFO_NULL,
                                     comm, &shared, &win), err);
        if (rc == PG_OK && rs.rank == 0 &&
            (rc = PG_MPI(MPI_Win_lock(MPI_LOCK_EXCLUSIVE, 0, 0, win), err)) == PG_OK) {
            memset(shared, 0, sizeof counter); /* before any peer's first access: the agreement below */
            rc = PG_MPI(MPI_Win_unlock(0, win), err);
        }
    }
    rc = pg_mpi_agree(comm, rc, "creating the work counter", err);
    if (rc != PG_OK) {
        free(rs.own);
        return rc;
    }
    const double t0 = MPI_Wtime();
    pg_progress progress;
    double total_work = 0.0; /* realization-steps of the listed points: the ETA's basis */
    for (int j = 0; j < n_points; ++j)
        total_work += (double)plan->pt[points[j]].n_steps * (double)plan->job->realizations;
    pg_progress_start(&progress, rs.n_items, plan->n_blocks, total_work, !quiet && rs.rank == 0);
    const double loop_from = MPI_Wtime();
    work_loop(&rs, win, counter, &progress, stop, &info->threads);
    const double finish_from = MPI_Wtime();
    info->loop_seconds = finish_from - loop_from;
    finish(&rs);
    info->finish_seconds = MPI_Wtime() - finish_from;
    info->busy_seconds = rs.busy_seconds;
    info->between_seconds = rs.between_seconds;
    info->items = rs.items;
    /* the sink's last batch: every point it took is written before the run returns; a
     * failure to write outranks a stop, and this rank's own failure one it heard of */
    if (sink && sink->flush) {
        pg_error e;
        pg_error_clear(&e);
        if (sink->flush(sink->ctx, 1, &e) != PG_OK) {
            if (rs.failed && (rs.err.code == PG_EINTERRUPTED || rs.err.from_peer))
                rs.failed = 0;
            fail(&rs, &e);
        }
    }
    if (!rs.failed)
        for (int j = 0; j < n_points; ++j)
            if (owner_of(&rs, j) == rs.rank && !rs.own[j].done) {
                pg_error e;
                pg_error_clear(&e);
                PG_FAIL(&e, PG_ERUNTIME, "point %d is incomplete after every rank finished", points[j]);
                fail(&rs, &e);
                break;
            }
    if (!rs.failed)
        pg_progress_finish(&progress);
    else
        pg_progress_abandon(&progress);
    if (win != MPI_WIN_NULL && PG_MPI(MPI_Win_free(&win), err) && !rs.failed)
        fail(&rs, err);
    for (int j = 0; j < n_points; ++j) {
        if (rs.own[j].started && !rs.own[j].done) {
            for (int b = 0; b < plan->n_blocks; ++b)
                pg_block_stats_free(&rs.own[j].pending[b]);
            free(rs.own[j].pending);
            pg_point_stats_free(&rs.own[j].st);
        }
    }
    for (int i = 0; i < rs.q_len; ++i)
        pg_block_stats_free(&rs.queue[i]);
    free(rs.queue);
    free(rs.out_blk);
    free(rs.out_req);
    free(rs.own);
    info->seconds = MPI_Wtime() - t0;
    info->diverged = rs.diverged;
    info->max_points_in_flight = rs.max_in_flight;
    /* one verdict for all ranks. A stop by a signal (on any rank: the others learn it from
     * its FINISH) is the resumable outcome when nothing worse happened anywhere: every
     * rank returns PG_EINTERRUPTED. Otherwise a rank that failed itself reports (the
     * lowest of them); a rank that only heard of another's failure, or was only stopped,
     * enters the agreement as fine. */
    const int interrupted = rs.failed && rs.err.code == PG_EINTERRUPTED;
    const int severity = rs.failed ? (interrupted ? 1 : 2) : 0;
    int worst = 0;
    if (PG_MPI(MPI_Allreduce(&severity, &worst, 1, MPI_INT, MPI_MAX, comm), err))
        return err->code;
    if (worst == 1) {
        int rank_stopped = interrupted && !rs.err.from_peer ? rs.rank : INT_MAX, first = INT_MAX;
        if (PG_MPI(MPI_Allreduce(&rank_stopped, &first, 1, MPI_INT, MPI_MIN, comm), err))
            return err->code;
        PG_FAIL(err, PG_EINTERRUPTED, "stopped by a signal");
        err->from_peer = first != INT_MAX ? rs.rank != first : rs.rank != 0;
        return PG_EINTERRUPTED;
    }
    rc = PG_OK;
    if (rs.failed && !rs.err.from_peer && !interrupted) {
        *err = rs.err;
        rc = rs.err.code ? rs.err.code : PG_ERUNTIME;
    }
    return pg_mpi_agree(comm, rc, "the integration", err);
}
