#include <limits.h>

#include "core/mpi_check.h"

int pg_mpi_check(int rc, const char *what, const char *func, const char *file, int line, pg_error *err)
{
    if (rc == MPI_SUCCESS)
        return PG_OK;
    char text[MPI_MAX_ERROR_STRING];
    int len = 0;
    MPI_Error_string(rc, text, &len);
    return pg_error_set(err, PG_ERUNTIME, func, file, line, "%s failed: %s", what, text);
}

int pg_mpi_agree(MPI_Comm comm, int rc, const char *phase, pg_error *err)
{
    int rank = 0, first = INT_MAX;
    MPI_Comm_rank(comm, &rank);
    const int mine = rc != PG_OK ? rank : INT_MAX;
    if (MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, comm) != MPI_SUCCESS) {
        /* cannot even agree: nothing safe is left but to stop every rank */
        pg_error_set(err, PG_ERUNTIME, __func__, __FILE__, __LINE__,
                     "MPI_Allreduce failed while agreeing after %s", phase);
        pg_error_print(err);
        MPI_Abort(comm, PG_ERUNTIME);
    }
    if (first == INT_MAX)
        return PG_OK;
    if (rc != PG_OK) {
        /* the lowest failing rank tells; the others (often failing the same way in a
         * collective call) stay quiet so the user reads one line */
        err->from_peer = rank != first;
        return rc;
    }
    PG_FAIL(err, PG_ERUNTIME, "another rank failed during %s", phase);
    err->from_peer = 1;
    return PG_ERUNTIME;
}
