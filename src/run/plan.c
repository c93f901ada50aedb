#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/rng.h"
#include "run/plan.h"
#include "run/system.h"

/* Accuracy guard: a step longer than 1/rate of the fastest motion (structure or ground
 * filter) is refused rather than integrated into nonsense. */
#define PG_MAX_STEP_RATE 1.0

static int setup_point(const pg_job *job, const pg_point *p, pg_plan_point *pp, pg_error *err)
{
    const pg_model_type *type = pg_model_type_find(job->model);
    if (type->setup(&job->model_params, p, &pp->model, err)) {
        pp->model.type = type; /* so that pg_plan_free releases what setup allocated */
        return err->code;
    }
    pp->ex = job->excitation;
    pp->h = job->dt;
    if (job->units_si) {
        pp->h = job->dt * pp->model.time_scale;
        pg_excitation_rescale(&pp->ex, pp->model.time_scale, pp->model.accel_unit);
    }
    double rate = pp->model.max_rate;
    if (pp->ex.kind == PG_EXCITATION_KANAI_TAJIMI && pp->ex.omega_g > rate)
        rate = pp->ex.omega_g;
    if (rate * pp->h > PG_MAX_STEP_RATE)
        return PG_FAIL(err, PG_EINPUT,
                       "%s: the step is %.3g in the model's time at design point %d, times its "
                       "fastest rate %.3g gives %.3g > %g; use job.dt <= %.3g",
                       job->dt_where, pp->h, p->index, rate, rate * pp->h, PG_MAX_STEP_RATE,
                       job->dt * PG_MAX_STEP_RATE / (rate * pp->h));
    return PG_OK;
}

int pg_plan_build(pg_plan *plan, const pg_job *job, pg_error *err)
{
    memset(plan, 0, sizeof *plan);
    plan->job = job;
    plan->table = pg_srk_table_find(job->integrator);
    plan->n_points = job->n_points;
    plan->pt = pg_calloc((size_t)job->n_points, sizeof *plan->pt, err);
    if (!plan->pt)
        return err->code;
    for (int p = 0; p < job->n_points; ++p) {
        if (setup_point(job, &job->points[p], &plan->pt[p], err)) {
            pg_plan_free(plan);
            return err->code;
        }
        int ns = pg_system_n_state(&plan->pt[p].model, &plan->pt[p].ex);
        if (ns > plan->max_state)
            plan->max_state = ns;
        if (plan->pt[p].model.scratch_rows > plan->max_scratch_rows)
            plan->max_scratch_rows = plan->pt[p].model.scratch_rows;
    }
    plan->n_obs = plan->pt[0].model.n_obs;
    plan->n_blocks = (int)((job->realizations + job->block - 1) / job->block);
    plan->n_items = (long)plan->n_blocks * job->n_points;
    plan->stride = (job->block + PG_RNG_LANE_QUANTUM - 1) / PG_RNG_LANE_QUANTUM * PG_RNG_LANE_QUANTUM;
    return PG_OK;
}

void pg_plan_free(pg_plan *plan)
{
    for (int p = 0; plan->pt && p < plan->n_points; ++p)
        if (plan->pt[p].model.type && plan->pt[p].model.type->release)
            plan->pt[p].model.type->release(&plan->pt[p].model);
    free(plan->pt);
    plan->pt = NULL;
}

int pg_plan_block_lanes(const pg_plan *plan, int b)
{
    long r0 = (long)b * plan->job->block;
    long left = plan->job->realizations - r0;
    return (int)(left < plan->job->block ? left : plan->job->block);
}
