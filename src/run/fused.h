/* Fused steppers: Kasdin's four stages of a whole step in one loop over the lanes, for the
 * (model, excitation) pairs of run/fused.def, whose drifts are written for one lane
 * (static inline, in the model's and the excitation's *_lane.h). The generic pg_srk_step
 * makes one pass over the block's rows per drift function and per stage, loading and
 * storing every row each time; here a lane's stages stay in registers and only the state
 * is loaded and stored once per step (BENCHMARKS.md, 2026-12-20 session 4). The operations
 * are pg_srk_step's, in its order (-ffp-contract=off, as everywhere), so a fused step is
 * bitwise the generic one. */
#ifndef PG_FUSED_H
#define PG_FUSED_H

#include "core/srk.h"
#include "excite/kanai_tajimi_lane.h"
#include "models/eb_outrigger_lane.h"
#include "run/plan.h"

/* The tables a fused stepper runs: four stages, every a_rs (r > s) nonzero, noise at every
 * stage (q_s != 0): Kasdin's SRK4, the default. Others take pg_srk_step. */
#define PG_FUSED_STAGES 4

typedef enum pg_fused_kernel {
#define PG_FUSED(id, ...) PG_FUSED_##id,
#include "run/fused.def"
#undef PG_FUSED
    PG_FUSED_COUNT
} pg_fused_kernel;

typedef struct pg_fused {
    pg_fused_kernel kernel;
    double a[PG_FUSED_STAGES][PG_FUSED_STAGES], b[PG_FUSED_STAGES], node[PG_FUSED_STAGES];
    double q[PG_FUSED_STAGES];
    double gain;          /* the noise entry's gain (sqrt of its intensity included) */
    int z_row[PG_FUSED_STAGES]; /* stage s's normal: row z_row[s] of z */
    const pg_envelope *envelope;
    union {
#define PG_FUSED(id, model_t, ...) model_t id;
#include "run/fused.def"
#undef PG_FUSED
    } model;
    union {
#define PG_FUSED(id, model_t, model_of, model_drift, n_model, ex_t, ...) ex_t id;
#include "run/fused.def"
#undef PG_FUSED
    } ex;
} pg_fused;

/* 1 and fu ready when point pp, integrated with table tab as the system sde, has a fused
 * stepper; 0 when it takes pg_srk_step. */
int pg_fused_prepare(const pg_plan_point *pp, const pg_srk_table *tab, const pg_sde *sde, pg_fused *fu);

/* One step of size h from t, as pg_srk_step(tab, sde, t, h, x, z, ...) would make it. */
void pg_fused_step(const pg_fused *fu, double t, double h, double *x, const double *z, int lanes, int stride);

#endif
