/* Work distribution: MPI ranks take work items (point, block) dynamically from a shared
 * counter (one-sided MPI_Fetch_and_op on rank 0), OpenMP threads inside a rank do the
 * same. Block statistics then travel to the rank that owns their point (p mod ranks),
 * which merges them in block order. The scheduler knows nothing of physics. */
#ifndef PG_SCHEDULER_H
#define PG_SCHEDULER_H

#include <mpi.h>
#include <signal.h>

#include "core/mpi_check.h"
#include "core/stats.h"
#include "run/plan.h"

typedef struct pg_run_result {
    int rank, size, threads;
    int n_points;
    unsigned char *owned;       /* [P] 1 where this rank owns the point */
    pg_point_stats *point;      /* [P], initialised for owned points only */
    double seconds;             /* wall time of the integration */
} pg_run_result;

/* stop, when not NULL, is polled between work items: once it is nonzero no further items
 * are taken and the run fails (a signal handler sets it). */
int pg_run_execute(const pg_plan *plan, MPI_Comm comm, int quiet, const volatile sig_atomic_t *stop,
                   pg_run_result *res, pg_error *err);
void pg_run_result_free(pg_run_result *res);

#endif
