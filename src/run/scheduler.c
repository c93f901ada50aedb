#include <stdlib.h>
#include <string.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "run/block.h"
#include "run/progress.h"
#include "run/scheduler.h"

static int owner_of(int point, int size)
{
    return point % size;
}

/* Take the next work item from the shared counter on rank 0 (a plain counter when the
 * run has one rank: singleton MPI cannot always create windows). */
static int next_item(MPI_Win win, long *local_counter, long *item, pg_error *err)
{
    const long one = 1;
    if (win == MPI_WIN_NULL) {
        *item = (*local_counter)++;
        return PG_OK;
    }
    if (PG_MPI(MPI_Win_lock(MPI_LOCK_SHARED, 0, 0, win), err) ||
        PG_MPI(MPI_Fetch_and_op(&one, item, MPI_LONG, 0, 0, MPI_SUM, win), err) ||
        PG_MPI(MPI_Win_unlock(0, win), err))
        return err->code;
    return PG_OK;
}

/* Every rank integrates what it takes; local[item] holds the finished blocks. */
static int work_loop(const pg_plan *plan, MPI_Comm comm, int quiet, const volatile sig_atomic_t *stop_flag,
                     pg_block_stats *local, int *threads, pg_error *err)
{
    int rank, size;
    long counter = 0;
    MPI_Win win = MPI_WIN_NULL;
    if (PG_MPI(MPI_Comm_rank(comm, &rank), err) || PG_MPI(MPI_Comm_size(comm, &size), err))
        return err->code;
    if (size > 1 && PG_MPI(MPI_Win_create(&counter, rank == 0 ? (MPI_Aint)sizeof counter : 0,
                                          sizeof counter, MPI_INFO_NULL, comm, &win), err))
        return err->code;
    pg_progress progress;
    pg_progress_start(&progress, plan->n_items, !quiet && rank == 0);
    int failed = 0;
    *threads = 1;
#pragma omp parallel shared(failed)
    {
#ifdef _OPENMP
#pragma omp single
        *threads = omp_get_num_threads();
#endif
        pg_error terr;
        pg_error_clear(&terr);
        pg_block_work w;
        int rc = pg_block_work_init(&w, plan, &terr);
        w.stop = stop_flag;
        while (rc == PG_OK) {
            long item = 0;
            int stop;
#pragma omp critical(pg_mpi)
            {
                rc = next_item(win, &counter, &item, &terr);
                stop = failed;
                if (rc == PG_OK && stop_flag && *stop_flag)
                    rc = PG_FAIL(&terr, PG_ERUNTIME, "interrupted by a signal; nothing was written "
                                 "(checkpoint/resume is not implemented yet)");
                if (rc == PG_OK && !stop)
                    pg_progress_update(&progress, item < plan->n_items ? item : plan->n_items);
            }
            if (rc != PG_OK || stop || item >= plan->n_items)
                break;
            rc = pg_block_run(plan, (int)(item / plan->n_blocks), (int)(item % plan->n_blocks), &w,
                              &local[item], &terr);
        }
        pg_block_work_free(&w);
        if (rc != PG_OK) {
#pragma omp critical(pg_mpi)
            {
                if (!failed)
                    *err = terr;
                failed = 1;
            }
        }
    }
    int rc = win == MPI_WIN_NULL ? PG_OK : PG_MPI(MPI_Win_free(&win), err);
    if (!failed)
        pg_progress_finish(&progress);
    return failed ? err->code : rc;
}

/* Send each finished block to its point's owner; receive the blocks of owned points. */
static int exchange(const pg_plan *plan, MPI_Comm comm, int rank, int size, pg_block_stats *local,
                    pg_error *err)
{
    int *who = pg_calloc((size_t)plan->n_items, sizeof *who, err);
    MPI_Request *req = who ? pg_calloc((size_t)plan->n_items, sizeof *req, err) : NULL;
    if (!req) {
        free(who);
        return PG_ERUNTIME;
    }
    for (long i = 0; i < plan->n_items; ++i)
        who[i] = local[i].buf ? rank : -1;
    int rc = PG_MPI(MPI_Allreduce(MPI_IN_PLACE, who, (int)plan->n_items, MPI_INT, MPI_MAX, comm), err);
    int n_req = 0, expected = 0;
    for (long i = 0; rc == PG_OK && i < plan->n_items; ++i) {
        int owner = owner_of((int)(i / plan->n_blocks), size);
        if (who[i] == rank && owner != rank)
            rc = PG_MPI(MPI_Isend(local[i].buf, (int)local[i].buf_len, MPI_DOUBLE, owner, 0, comm,
                                  &req[n_req++]), err);
        else if (who[i] != rank && owner == rank)
            ++expected;
    }
    for (int m = 0; rc == PG_OK && m < expected; ++m) {
        MPI_Status st;
        int count = 0;
        rc = PG_MPI(MPI_Probe(MPI_ANY_SOURCE, 0, comm, &st), err);
        if (rc == PG_OK)
            rc = PG_MPI(MPI_Get_count(&st, MPI_DOUBLE, &count), err);
        double *buf = rc == PG_OK ? pg_calloc((size_t)count, sizeof(double), err) : NULL;
        if (!buf) {
            rc = PG_ERUNTIME;
            break;
        }
        rc = PG_MPI(MPI_Recv(buf, count, MPI_DOUBLE, st.MPI_SOURCE, 0, comm, MPI_STATUS_IGNORE), err);
        pg_block_stats b;
        if (rc == PG_OK)
            rc = pg_block_stats_adopt(&b, buf, (size_t)count, err);
        if (rc != PG_OK) {
            free(buf);
            break;
        }
        long item = (long)b.point * plan->n_blocks + b.block;
        local[item] = b;
    }
    /* the send buffers are freed below: wait for the sends even after a failure */
    if (n_req > 0) {
        int wrc = PG_MPI(MPI_Waitall(n_req, req, MPI_STATUSES_IGNORE), rc == PG_OK ? err : NULL);
        if (rc == PG_OK)
            rc = wrc;
    }
    for (long i = 0; i < plan->n_items; ++i)
        if (who[i] == rank && owner_of((int)(i / plan->n_blocks), size) != rank)
            pg_block_stats_free(&local[i]);
    free(req);
    free(who);
    return rc;
}

static int merge_owned(const pg_plan *plan, pg_block_stats *local, pg_run_result *res, pg_error *err)
{
    const pg_job *job = plan->job;
    for (int p = 0; p < plan->n_points; ++p) {
        if (!res->owned[p])
            continue;
        if (pg_point_stats_init(&res->point[p], plan->n_obs, job->n_out, job->realizations,
                                job->samples, err))
            return err->code;
        for (int b = 0; b < plan->n_blocks; ++b) {
            pg_block_stats *blk = &local[(long)p * plan->n_blocks + b];
            if (!blk->buf)
                return PG_FAIL(err, PG_ERUNTIME, "block %d of point %d is missing", b, p);
            pg_point_stats_add(&res->point[p], blk, (long)b * job->block);
            pg_block_stats_free(blk);
        }
    }
    return PG_OK;
}

int pg_run_execute(const pg_plan *plan, MPI_Comm comm, int quiet, const volatile sig_atomic_t *stop,
                   pg_run_result *res, pg_error *err)
{
    memset(res, 0, sizeof *res);
    res->n_points = plan->n_points;
    if (PG_MPI(MPI_Comm_rank(comm, &res->rank), err) || PG_MPI(MPI_Comm_size(comm, &res->size), err))
        return err->code;
    pg_block_stats *local = pg_calloc((size_t)plan->n_items, sizeof *local, err);
    res->owned = local ? pg_calloc((size_t)plan->n_points, 1, err) : NULL;
    res->point = res->owned ? pg_calloc((size_t)plan->n_points, sizeof *res->point, err) : NULL;
    if (!res->point) {
        free(local);
        pg_run_result_free(res);
        return PG_ERUNTIME;
    }
    for (int p = 0; p < plan->n_points; ++p)
        res->owned[p] = owner_of(p, res->size) == res->rank;

    double t0 = MPI_Wtime();
    int rc = work_loop(plan, comm, quiet, stop, local, &res->threads, err);
    rc = pg_mpi_agree(comm, rc, "the integration", err);
    if (rc == PG_OK)
        rc = exchange(plan, comm, res->rank, res->size, local, err);
    rc = pg_mpi_agree(comm, rc, "the exchange of block statistics", err);
    if (rc == PG_OK)
        rc = merge_owned(plan, local, res, err);
    rc = pg_mpi_agree(comm, rc, "the merge of block statistics", err);
    res->seconds = MPI_Wtime() - t0;
    for (long i = 0; i < plan->n_items; ++i)
        pg_block_stats_free(&local[i]);
    free(local);
    if (rc != PG_OK)
        pg_run_result_free(res);
    return rc;
}

void pg_run_result_free(pg_run_result *res)
{
    for (int p = 0; res->point && p < res->n_points; ++p)
        pg_point_stats_free(&res->point[p]);
    free(res->point);
    free(res->owned);
    res->point = NULL;
    res->owned = NULL;
}
