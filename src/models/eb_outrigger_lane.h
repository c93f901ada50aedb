/* eb_outrigger's single-mode drift and observables for one lane, for the fused stepper
 * (run/fused.c): the same operations, in the same order, as single_drift's ground-motion
 * loop and eb_observe in eb_outrigger.c, so that a fused step equals the generic one bit
 * for bit. */
#ifndef PG_EB_OUTRIGGER_LANE_H
#define PG_EB_OUTRIGGER_LANE_H

#include "models/model.h"

typedef struct pg_eb_single_lane {
    double damping, beta, V;   /* gamma + H, the cubic coefficient, the participation */
    double tip;                /* tip = tip * theta */
} pg_eb_single_lane;

/* The observables theta, theta', tip (without the optional energy: with it the model has
 * one more, and the fused stepper leaves the observables to eb_observe). */
#define PG_EB_SINGLE_LANE_OBS 3

/* 1 and k filled when m is the single-mode form under a ground acceleration without the
 * inextensible inertia term (the form this lane drift is); 0 otherwise. */
int pg_eb_single_lane_of(const pg_model *m, pg_eb_single_lane *k);

/* x = [theta, theta'], a the ground acceleration: dx = [theta', -c theta' - theta +
 * beta theta^3 - V a] */
static inline void pg_eb_single_lane_drift(const pg_eb_single_lane *k, const double *x, double a, double *dx)
{
    const double q = x[0];
    dx[0] = x[1];
    dx[1] = -k->damping * x[1] - q + k->beta * q * q * q - k->V * a;
}

static inline void pg_eb_single_lane_observe(const pg_eb_single_lane *k, const double *x, double *obs)
{
    obs[0] = x[0];
    obs[1] = x[1];
    obs[2] = k->tip * x[0];
}

#endif
