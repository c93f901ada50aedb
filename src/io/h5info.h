/* `pagoda info`: what a result file holds and the best design point per statistic. */
#ifndef PG_H5INFO_H
#define PG_H5INFO_H

#include <stdio.h>

#include "core/error.h"

int pg_h5_info(const char *path, FILE *out, pg_error *err);

#endif
