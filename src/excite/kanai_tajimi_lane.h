/* The Kanai-Tajimi filter for one lane, for the fused stepper (run/fused.c): the same
 * operations, in the same order, as kt_output and pg_excitation_filter_drift, so that a
 * fused step equals the generic one bit for bit. */
#ifndef PG_KANAI_TAJIMI_LANE_H
#define PG_KANAI_TAJIMI_LANE_H

#include "excite/excitation.h"

typedef struct pg_kanai_tajimi_lane {
    double omega_g, zeta_g;
} pg_kanai_tajimi_lane;

/* The output's coefficients at one stage, the envelope e folded in: a = c1 x_f' + c0 x_f. */
typedef struct pg_kanai_tajimi_stage {
    double c1, c0;
} pg_kanai_tajimi_stage;

/* 1 and k filled when ex is a Kanai-Tajimi filter driven by white noise into its velocity
 * row, reading no model feedback (the excitation this lane form is); 0 otherwise. */
int pg_kanai_tajimi_lane_of(const pg_excitation *ex, pg_kanai_tajimi_lane *k);

/* The filter row its noise enters (the generic path's entry row, within the filter). */
#define PG_KANAI_TAJIMI_LANE_NOISE_ROW 1

static inline pg_kanai_tajimi_stage pg_kanai_tajimi_lane_stage(const pg_kanai_tajimi_lane *k, double e)
{
    return (pg_kanai_tajimi_stage){.c1 = e * 2.0 * k->zeta_g * k->omega_g, .c0 = e * k->omega_g * k->omega_g};
}

static inline double pg_kanai_tajimi_lane_output(const pg_kanai_tajimi_stage *s, const double *xe)
{
    return s->c1 * xe[1] + s->c0 * xe[0];
}

static inline void pg_kanai_tajimi_lane_drift(const pg_kanai_tajimi_lane *k, const double *xe, double *dxe)
{
    const double k1 = 2.0 * k->zeta_g * k->omega_g, k0 = k->omega_g * k->omega_g;
    dxe[0] = xe[1];
    dxe[1] = -k1 * xe[1] - k0 * xe[0];
}

#endif
