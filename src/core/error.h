/* Error reporting with context: a message plus where it arose (after SUNDIALS'
 * arkProcessError). Functions that can fail take a pg_error * and return its code. */
#ifndef PG_ERROR_H
#define PG_ERROR_H

#include <stddef.h>

enum pg_status {
    PG_OK = 0,
    PG_EINPUT = 1,       /* bad input: the message names file, line and setting */
    PG_ERUNTIME = 2,     /* runtime failure: allocation, MPI, HDF5, numerics */
    PG_EINTERRUPTED = 3  /* stopped by a signal */
};

typedef struct pg_error {
    int code;
    char msg[1024];
    const char *func; /* where it was raised, for runtime failures */
    const char *src_file;
    int src_line;
    int from_peer;    /* 1: this rank only learnt that another rank failed */
} pg_error;

void pg_error_clear(pg_error *err);
int pg_error_set(pg_error *err, int code, const char *func, const char *src_file,
                 int src_line, const char *fmt, ...) __attribute__((format(printf, 6, 7)));

/* Raise an error at the current source location; evaluates to the code. */
#define PG_FAIL(err, code, ...) pg_error_set((err), (code), __func__, __FILE__, __LINE__, __VA_ARGS__)

/* One line on stderr: input errors as the message alone (it names file and line of the
 * job), runtime errors with the function and source location that raised them. */
void pg_error_print(const pg_error *err);

/* malloc/calloc that report failure through err. */
void *pg_calloc(size_t n, size_t size, pg_error *err);

#endif
