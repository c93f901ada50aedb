/* The sdof model's drift and observables for one lane under a ground acceleration, for the
 * fused stepper (run/fused.c): the same operations, in the same order, as sdof_drift's
 * ground-motion loop and sdof_observe in sdof.c, so that a fused step equals the generic one
 * bit for bit. */
#ifndef PG_SDOF_LANE_H
#define PG_SDOF_LANE_H

#include "models/model.h"

typedef struct pg_sdof_lane {
    double k, c;   /* omega^2, 2 zeta omega */
} pg_sdof_lane;

/* x, v, a_abs */
#define PG_SDOF_LANE_OBS 3

/* 1 and k filled when m is the sdof model under a ground acceleration (not a load); 0
 * otherwise. */
int pg_sdof_lane_of(const pg_model *m, pg_sdof_lane *k);

static inline void pg_sdof_lane_drift(const pg_sdof_lane *k, const double *x, double a, double *dx)
{
    dx[0] = x[1];
    dx[1] = -k->c * x[1] - k->k * x[0] - a;
}

static inline void pg_sdof_lane_observe(const pg_sdof_lane *k, const double *x, double *obs)
{
    obs[0] = x[0];
    obs[1] = x[1];
    obs[2] = -(k->c * x[1] + k->k * x[0]);
}

#endif
