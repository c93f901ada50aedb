/* Work distribution: MPI ranks take work items (point, block) dynamically from a shared
 * counter (one-sided MPI_Fetch_and_op on rank 0, in window memory MPI allocates, so that
 * ranks on one node take items by a shared-memory atomic without waiting for rank 0 to
 * enter MPI; many small items are taken a few at a time), OpenMP threads inside a rank do
 * the same. A finished block travels to the rank
 * that owns its point (points are dealt to the ranks in runs of consecutive places in the
 * list: runs of one, round robin, unless the list is long), which merges blocks in block
 * order as they arrive; when a point's last block is in, the point goes to the result sink
 * and is forgotten. Memory per rank
 * is therefore the points in flight, not the whole run. The scheduler knows nothing of
 * physics or files. */
#ifndef PG_SCHEDULER_H
#define PG_SCHEDULER_H

#include <mpi.h>
#include <signal.h>

#include "core/mpi_check.h"
#include "core/stats.h"
#include "run/plan.h"

/* Where finished points go: io/ writes them to HDF5, an optimizer or a test can keep them
 * in memory. point_done is called on the owner rank only, by one thread per rank (the one
 * that makes the MPI calls), with no other MPI or sink call running on that rank.
 * flush (optional, NULL for a sink that keeps nothing back) is called the same way between
 * work items with force = 0, for a sink that batches points to write what is due, and once
 * with force = 1 after this rank's last point, before pg_run_points returns (also when
 * the run was stopped or another rank failed: the points it took are complete). */
typedef struct pg_sink {
    void *ctx;
    int (*point_done)(void *ctx, int point, const pg_point_stats *st, pg_error *err);
    int (*flush)(void *ctx, int force, pg_error *err);
} pg_sink;

typedef struct pg_run_info {
    int rank, size, threads;
    double seconds;             /* wall time of the run */
    long long diverged;         /* realizations left out, over the points this rank owned */
    int max_points_in_flight;   /* the most points this rank held partial statistics for */
    /* where this rank's time went, summed over its threads (seconds): integrating its
     * blocks, in the scheduler between them (waiting for the turn, servicing MPI and the
     * sink, taking items), and after its last item until every peer finished (finish():
     * the end-of-run imbalance between ranks); loop_seconds is the wall time of the work
     * loop, so threads x loop_seconds - busy - between is the threads' idle time at its end.
     * PAGODA_REPORT_TIMES=1 makes `pagoda run` print them. */
    double busy_seconds, between_seconds, finish_seconds, loop_seconds;
    long items;                 /* work items this rank integrated */
} pg_run_info;

/* Integrate the listed points of the plan (all ranks call it together with the same
 * list). stop, when not NULL, is polled between work items and inside long ones: once it
 * is nonzero no further items are taken, the items in flight are dropped, and every rank
 * returns PG_EINTERRUPTED: the points that were complete went to the sink, the others did
 * not, so a later run of the remaining points completes the work. */
int pg_run_points(const pg_plan *plan, const int *points, int n_points, MPI_Comm comm, int quiet,
                  const volatile sig_atomic_t *stop, const pg_sink *sink, pg_run_info *info,
                  pg_error *err);

#endif
