/* The run's HDF5 file (docs/hdf5-schema.md), written with parallel HDF5: every rank takes
 * part in creating the file and its datasets, then writes the rows of the points it owns.
 * The file is written as PATH.partial and renamed to PATH once complete. HDF5 is called
 * from one thread per rank only (Debian's parallel HDF5 is not thread-safe). */
#ifndef PG_H5OUT_H
#define PG_H5OUT_H

#include <mpi.h>

#include "run/plan.h"
#include "run/scheduler.h"

#define PG_SCHEMA_VERSION 1

int pg_h5_write_run(const char *path, const pg_job *job, const pg_plan *plan,
                    const pg_run_result *res, MPI_Comm comm, pg_error *err);

#endif
