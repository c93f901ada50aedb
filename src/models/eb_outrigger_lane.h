/* eb_outrigger's drift and observables for one lane, for the fused stepper (run/fused.c):
 * the single-mode form and the coupled form of M modes (a compile-time M, one instance per M
 * of run/fused.def) under a ground acceleration, with the same operations, in the same order,
 * as single_drift's / coupled_drift's ground-motion loops and eb_observe in eb_outrigger.c,
 * so that a fused step equals the generic one bit for bit. */
#ifndef PG_EB_OUTRIGGER_LANE_H
#define PG_EB_OUTRIGGER_LANE_H

#include "models/model.h"

/* Complete unrolling of the loops over a lane's modes: the fused stepper's lane loop is
 * vectorised only when they leave no loop behind (run/fused.c). */
#if defined(__GNUC__) && !defined(__clang__)
#define PG_LANE_UNROLL _Pragma("GCC unroll 32")
#else
#define PG_LANE_UNROLL
#endif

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

/* The coupled form without the inextensible terms (cubic energy, strong_form or none):
 * states [theta_1..theta_M, theta_1'..theta_M'], observables q1..qM, tip, tip_dot (not the
 * optional energy: with it the fused stepper leaves the observables to eb_observe). */
#define PG_EB_LANE_MAX_MODES 5
typedef struct pg_eb_coupled_lane {
    int stretching;           /* the cubic term (theta^T A theta)(K theta)_n is on */
    double gamma;
    double rate[PG_EB_LANE_MAX_MODES], V[PG_EB_LANE_MAX_MODES];  /* r_n, P_n / M_n */
    double hM[PG_EB_LANE_MAX_MODES][PG_EB_LANE_MAX_MODES], kK[PG_EB_LANE_MAX_MODES][PG_EB_LANE_MAX_MODES];
    double A[PG_EB_LANE_MAX_MODES][PG_EB_LANE_MAX_MODES];
    double tipn[PG_EB_LANE_MAX_MODES];
} pg_eb_coupled_lane;

/* 1 and k filled when m is the coupled form of exactly M modes as above; 0 otherwise. */
int pg_eb_coupled_lane_of(const pg_model *m, int M, pg_eb_coupled_lane *k);

/* The lane functions of the coupled form of M modes. */
#define PG_EB_COUPLED_LANE(M)                                                                                     \
    static inline int pg_eb_coupled##M##_lane_of(const pg_model *m, pg_eb_coupled_lane *k)                      \
    {                                                                                                             \
        return pg_eb_coupled_lane_of(m, M, k);                                                                    \
    }                                                                                                             \
    static inline void pg_eb_coupled##M##_lane_drift(const pg_eb_coupled_lane *k, const double *x, double a,   \
                                                     double *dx)                                                  \
    {                                                                                                             \
        double quad = 0.0;                                                                                        \
        PG_LANE_UNROLL                                                                                            \
        for (int n = 0; n < M; ++n)                                                                               \
            PG_LANE_UNROLL                                                                                        \
            for (int j = 0; j < M; ++j)                                                                           \
                quad += k->A[n][j] * x[n] * x[j];                                                                 \
        quad = k->stretching ? quad : 0.0;                                                                        \
        PG_LANE_UNROLL                                                                                            \
        for (int n = 0; n < M; ++n) {                                                                             \
            const double rn = k->rate[n];                                                                         \
            dx[n] = x[M + n];                                                                                     \
            double dv = -k->gamma * rn * x[M + n] - rn * rn * x[n] - k->V[n] * a;                                 \
            PG_LANE_UNROLL                                                                                        \
            for (int j = 0; j < M; ++j)                                                                           \
                dv += -k->hM[n][j] * x[M + j] + k->kK[n][j] * quad * x[j];                                        \
            dx[M + n] = dv;                                                                                       \
        }                                                                                                         \
    }                                                                                                             \
    static inline void pg_eb_coupled##M##_lane_observe(const pg_eb_coupled_lane *k, const double *x, double *obs) \
    {                                                                                                             \
        double tip = 0.0, tipd = 0.0;                                                                             \
        PG_LANE_UNROLL                                                                                            \
        for (int n = 0; n < M; ++n) {                                                                             \
            obs[n] = x[n];                                                                                        \
            tip += k->tipn[n] * x[n];                                                                             \
            tipd += k->tipn[n] * x[M + n];                                                                        \
        }                                                                                                         \
        obs[M] = tip;                                                                                             \
        obs[M + 1] = tipd;                                                                                        \
    }
PG_EB_COUPLED_LANE(2)
PG_EB_COUPLED_LANE(3)
PG_EB_COUPLED_LANE(4)
PG_EB_COUPLED_LANE(5)

static inline void pg_eb_single_lane_observe(const pg_eb_single_lane *k, const double *x, double *obs)
{
    obs[0] = x[0];
    obs[1] = x[1];
    obs[2] = k->tip * x[0];
}

#endif
