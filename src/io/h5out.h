/* The run's HDF5 file (docs/hdf5-schema.md), written with parallel HDF5 as the run goes:
 * every rank takes part in creating the file and all its datasets before the
 * integration; then each point's rows are written by its owner as soon as the point is
 * complete (the result sink), and /design/complete marks it. The file is PATH.partial
 * until it is closed complete and renamed to PATH. HDF5 is called by one thread per rank
 * only (Debian's parallel HDF5 is not thread-safe). */
#ifndef PG_H5OUT_H
#define PG_H5OUT_H

#include <mpi.h>

#include "run/plan.h"
#include "run/scheduler.h"

#define PG_SCHEMA_VERSION 2

typedef struct pg_h5_run pg_h5_run;

/* Collective: create PATH.partial with the attributes, /time, /design, /coefficients and
 * every /results and /samples dataset. */
int pg_h5_open_run(pg_h5_run **out, const char *path, const pg_job *job, const pg_plan *plan,
                   int threads, MPI_Comm comm, pg_error *err);
/* The sink: write point's rows (owner rank only). */
int pg_h5_point_done(void *run, int point, const pg_point_stats *st, pg_error *err);
/* Collective: close; when ok on every rank, record the run's wall time and rename to PATH,
 * otherwise remove the partial file. Frees run. */
int pg_h5_close_run(pg_h5_run *run, int ok, double seconds, MPI_Comm comm, pg_error *err);

#endif
