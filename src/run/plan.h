/* What a run needs per design point, prepared once before any integration: the model's
 * coefficients, the excitation restated in the model's time, the step, the work items and
 * the layout of the statistics. */
#ifndef PG_PLAN_H
#define PG_PLAN_H

#include "core/srk.h"
#include "core/stats.h"
#include "job/job.h"

typedef struct pg_plan_point {
    pg_model model;
    pg_excitation ex;   /* in the model's time and units */
    double h;           /* step in the model's time */
    int substeps;       /* steps per job.dt (job.steps_per_period) */
    long n_steps;       /* the point's steps: job n_steps x substeps */
    long output_every;  /* the point's steps between output times */
    double dt_job;      /* the step in the job's time unit */
    /* a white ground acceleration (ex.white_input > 0) on the model's rows, noise 0
     * (run/white_input.c); NULL otherwise */
    pg_noise_entry *input_entry;
    int n_input_entry;
} pg_plan_point;

/* Which stepper a point takes (PAGODA_STEPPER): auto, a fused one where run/fused.def has
 * the point's pair and pg_srk_step elsewhere; generic, pg_srk_step everywhere (the reference
 * the fused ones are compared with); fused, a fused one or the block fails (the tests' way
 * to know that a fused stepper ran). */
typedef enum pg_stepper_choice { PG_STEPPER_AUTO, PG_STEPPER_GENERIC, PG_STEPPER_FUSED } pg_stepper_choice;

typedef struct pg_plan {
    const pg_job *job;
    const pg_srk_table *table;
    int n_points;
    pg_plan_point *pt;
    int n_blocks;       /* blocks per point */
    long n_items;       /* n_points * n_blocks, item i = (point i / n_blocks, block i % n_blocks) */
    int n_obs;          /* the same observables at every point of a job */
    pg_stats_layout layout;
    int *exceed_field;  /* [job->n_exceed]: the layout field of each exceedance's peak */
    int max_state;      /* model + excitation states */
    int max_aux, max_input, max_feedback, max_noise, max_scratch_rows;
    int stride;         /* lanes rounded up for the random-number quantum */
    char warning[1200]; /* the accuracy warning, empty when none */
    pg_stepper_choice stepper; /* PAGODA_STEPPER (run/fused.h) */
} pg_plan;

int pg_plan_build(pg_plan *plan, const pg_job *job, pg_error *err);
void pg_plan_free(pg_plan *plan);

/* Realizations in block b. */
int pg_plan_block_lanes(const pg_plan *plan, int b);

#endif
