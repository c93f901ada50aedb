/* MPI_Init_thread (as pagoda calls it) and MPI_Finalize, nothing else: the start-up and
 * tear-down a run on K ranks pays that is MPI's, measured beside pagoda's own by
 * bench/parallel_efficiency.py. */
#include <mpi.h>
#include <stdio.h>

int main(int argc, char **argv)
{
    int provided = 0;
    if (MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided) != MPI_SUCCESS) {
        fprintf(stderr, "bench_mpi_init: MPI_Init_thread failed\n");
        return 2;
    }
    if (MPI_Finalize() != MPI_SUCCESS) {
        fprintf(stderr, "bench_mpi_init: MPI_Finalize failed\n");
        return 2;
    }
    return 0;
}
