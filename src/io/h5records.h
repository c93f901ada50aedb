/* `pagoda excitation`: the records of one design point's excitation and their PSD, written
 * serially (one process) as PATH.partial, renamed when complete. */
#ifndef PG_H5RECORDS_H
#define PG_H5RECORDS_H

#include "run/records.h"

int pg_h5_write_records(const char *path, const pg_job *job, int point, const pg_records *rec,
                        pg_error *err);

#endif
