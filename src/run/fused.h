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
#include "models/sdof_lane.h"
#include "run/plan.h"

/* The most observables a fused stepper reduces (a model with more keeps its observe). */
#define PG_FUSED_MAX_OBS 8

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
#define PG_FUSED(id, model_t, model_of, model_drift, n_model, model_observe, n_obs, ex_t, ...) ex_t id;
#include "run/fused.def"
#undef PG_FUSED
    } ex;
    /* with reducers bound (pg_fused_bind_reducers): observable k's running max |y| (the
     * t_peak slot 0 that peak shares), its time, and its sum of y^2 (time_rms), rows of acc */
    int reduce;
    double *peak[PG_FUSED_MAX_OBS], *t_peak[PG_FUSED_MAX_OBS], *sum_sq[PG_FUSED_MAX_OBS];
} pg_fused;

/* 1 and fu ready when point pp, integrated with table tab as the system sde, has a fused
 * stepper; 0 when it takes pg_srk_step. */
int pg_fused_prepare(const pg_plan_point *pp, const pg_srk_table *tab, const pg_sde *sde, pg_fused *fu);

/* 1 when the point's observables and their reducers can be folded into the step as well:
 * the model's lane form has them (every observable of the model), and the layout keeps
 * exactly t_peak and time_rms of each, peak sharing t_peak's slot (the default reducers);
 * fu then updates the accumulators of acc (rows of stride lanes) in the step, as
 * run/block.c's observe + track would. 0: the step alone is fused. */
int pg_fused_bind_reducers(pg_fused *fu, const pg_plan_point *pp, const pg_stats_layout *lay, double *acc,
                           int stride);

/* One step of size h from t, as pg_srk_step(tab, sde, t, h, x, z, ...) would make it; with
 * reducers bound, the new state's observables then enter them as the sample at time
 * t_sample (the reducers' time, in the job's unit). */
void pg_fused_step(const pg_fused *fu, double t, double h, double *x, const double *z, int lanes, int stride,
                   double t_sample);

#endif
