/* Checked MPI calls and agreement on failure. Every collective step of a run must be
 * entered by all ranks or by none: after any phase that can fail on one rank only, the
 * ranks agree (pg_mpi_agree) before the next collective call, so a failure never leaves
 * the others waiting in a collective. */
#ifndef PG_MPI_CHECK_H
#define PG_MPI_CHECK_H

#include <mpi.h>

#include "core/error.h"

/* Check an MPI return code (the communicator's handler is set to MPI_ERRORS_RETURN). */
int pg_mpi_check(int rc, const char *what, const char *func, const char *file, int line, pg_error *err);
#define PG_MPI(call, err) pg_mpi_check((call), #call, __func__, __FILE__, __LINE__, (err))

/* All ranks call this with their own rc after a phase; every rank returns nonzero if any
 * rank failed. A rank that did not fail itself gets a runtime error "another rank failed
 * during <phase>"; every error but the lowest failing rank's is marked from_peer, so that
 * exactly one rank prints. */
int pg_mpi_agree(MPI_Comm comm, int rc, const char *phase, pg_error *err);

#endif
