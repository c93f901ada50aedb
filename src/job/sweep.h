/* Expansion of the sweep group into design points: the Cartesian product of its axes
 * (position | positions, mode), the first axis listed varying slowest. */
#ifndef PG_SWEEP_H
#define PG_SWEEP_H

#include "job/job.h"
#include "job/settings.h"

int pg_sweep_expand(const pg_cfg *c, pg_job *job, pg_error *err);

#endif
