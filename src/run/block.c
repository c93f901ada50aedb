#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/rng.h"
#include "run/block.h"
#include "run/fused.h"
#include "run/system.h"

static size_t rows(int n)
{
    return (size_t)(n > 0 ? n : 1);
}

int pg_block_work_init(pg_block_work *w, const pg_plan *plan, pg_error *err)
{
    memset(w, 0, sizeof *w);
    w->stride = plan->stride;
    w->max_state = plan->max_state;
    w->n_obs = plan->n_obs;
    w->n_normals = PG_SRK_MAX_STAGES * (plan->max_noise > 0 ? plan->max_noise : 1);
    int max_entries = 1, max_lane = 1;
    for (int p = 0; p < plan->n_points; ++p) {
        const pg_excitation *ex = &plan->pt[p].ex;
        if (ex->n_entries + plan->pt[p].n_input_entry > max_entries)
            max_entries = ex->n_entries + plan->pt[p].n_input_entry;
        if (ex->n_lane > max_lane)
            max_lane = ex->n_lane;
        /* the random start draws into z too */
        if (ex->n_lane_normals > w->n_normals)
            w->n_normals = ex->n_lane_normals;
    }
    const size_t s = (size_t)w->stride, no = rows(w->n_obs);
    int ok = (w->x = pg_calloc(s * rows(w->max_state), sizeof(double), err)) &&
             (w->z = pg_calloc(s * (size_t)w->n_normals, sizeof(double), err)) &&
             (w->obs = pg_calloc(s * no, sizeof(double), err)) &&
             (w->aux = pg_calloc(s * rows(plan->max_aux), sizeof(double), err)) &&
             (w->input = pg_calloc(s * rows(plan->max_input), sizeof(double), err)) &&
             (w->feedback = pg_calloc(s * rows(plan->max_feedback), sizeof(double), err)) &&
             (w->scratch = pg_calloc(s * rows(plan->max_scratch_rows), sizeof(double), err)) &&
             (w->ex_lane = pg_calloc(s * (size_t)max_lane, sizeof(double), err)) &&
             (w->acc = pg_calloc(s * rows(plan->layout.acc_rows), sizeof(double), err)) &&
             (w->entry = pg_calloc((size_t)max_entries, sizeof *w->entry, err)) &&
             (w->valid = pg_calloc(s, 1, err)) && (w->exclude = pg_calloc(s, 1, err)) &&
             pg_srk_work_init(&w->srk, w->max_state, w->stride, err) == PG_OK;
    if (!ok) {
        pg_block_work_free(w);
        return PG_ERUNTIME;
    }
    return PG_OK;
}

void pg_block_work_free(pg_block_work *w)
{
    free(w->x); free(w->z); free(w->obs); free(w->aux); free(w->input); free(w->feedback);
    free(w->scratch); free(w->ex_lane); free(w->acc); free(w->entry); free(w->valid); free(w->exclude);
    pg_srk_work_free(&w->srk);
    memset(w, 0, sizeof *w);
}

/* Every reducer of the layout (core/reducers.def) at its identity. */
static void start_reducers(pg_block_work *w, const pg_stats_layout *lay, int lanes)
{
    const size_t s = (size_t)w->stride;
    for (int f = 0; f < lay->n_fields; ++f)
        if (!lay->shared[f])
            pg_reducer_type_of(lay->field_red[f])->init(w->acc + (size_t)lay->acc_row[f] * s, s, lanes);
}

/* Per step: fold the observables of this step into every reducer that applies to them. */
static void track(pg_block_work *w, const pg_stats_layout *lay, int lanes, long step, double t)
{
    const size_t s = (size_t)w->stride;
    const pg_reduce_sample at = {.step = step, .t = t};
    for (int f = 0; f < lay->n_fields; ++f)
        if (!lay->shared[f])   /* its host's update folds the sample into the slot it reads */
            pg_reducer_type_of(lay->field_red[f])->update(w->acc + (size_t)lay->acc_row[f] * s, s,
                                                          w->obs + (size_t)lay->field_obs[f] * s, lanes, at);
}

/* Mark lanes whose observables left the finite, bounded region; returns lanes newly lost. */
static int mark_diverged(pg_block_work *w, int n_obs, int lanes, double bound)
{
    const size_t s = (size_t)w->stride;
    int lost = 0;
    for (int l = 0; l < lanes; ++l) {
        if (!w->valid[l])
            continue;
        for (int k = 0; k < n_obs; ++k) {
            const double y = w->obs[k * s + l];
            if (!isfinite(y) || fabs(y) > bound) {
                w->valid[l] = 0;
                ++lost;
                break;
            }
        }
    }
    return lost;
}

/* Mark lanes whose state the model refused (a nonzero reason in its refusal row, written
 * by update: models/model.h); returns lanes newly lost. */
static int mark_refused(pg_block_work *w, const double *reason, int lanes)
{
    int lost = 0;
    for (int l = 0; l < lanes; ++l)
        if (w->valid[l] && reason[l] != 0.0) {
            w->valid[l] = 0;
            ++lost;
        }
    return lost;
}

/* At output time i: mark diverged lanes, then add the valid lanes to the ensemble sums
 * (lane order) and record samples. Returns lanes newly lost. */
static int record(pg_block_work *w, pg_block_stats *out, int i, int lanes, double bound)
{
    const size_t s = (size_t)w->stride;
    const int lost = mark_diverged(w, out->n_obs, lanes, bound);
    for (int k = 0; k < out->n_obs; ++k) {
        const double *y = w->obs + k * s;
        double sum = 0.0, sumsq = 0.0;
        for (int l = 0; l < lanes; ++l)
            if (w->valid[l] && !w->exclude[l]) {
                sum += y[l];
                sumsq += y[l] * y[l];
            }
        out->sum[(size_t)k * out->n_out + i] = sum;
        out->sumsq[(size_t)k * out->n_out + i] = sumsq;
        for (int j = 0; j < out->n_samples; ++j)
            out->samples[((size_t)j * out->n_obs + k) * out->n_out + i] = w->valid[j] ? y[j] : NAN;
    }
    return lost;
}

/* The observables of the state in w->x at model time t. */
static void observe_state(const pg_model *m, const pg_system *sys, pg_block_work *w, double t, int lanes)
{
    if (m->type->observe_input) {
        pg_system_input(sys, t, w->x, lanes, w->stride);
        m->type->observe_input(m, w->x, w->aux, sys->input, w->obs, lanes, w->stride);
    } else {
        m->type->observe(m, w->x, w->aux, w->obs, lanes, w->stride);
    }
}

/* Steps between polls of the stop flag: long blocks still stop within a fraction of a second. */
#define STOP_POLL_STEPS 4096

/* integrate's return when PAGODA_STEPPER=fused and the point has no fused stepper */
#define NO_FUSED_STEPPER (-2)

/* One pass over the time grid. Lanes in w->exclude are integrated (their noise is part of
 * the block's random stream) but kept out of the ensemble sums. Returns the lanes lost to
 * divergence, -1 when stopped, or NO_FUSED_STEPPER. */
static int integrate(const pg_plan *plan, int p, int b, pg_block_work *w, pg_block_stats *out)
{
    const pg_job *job = plan->job;
    const pg_plan_point *pp = &plan->pt[p];
    const pg_model *m = &pp->model;
    const int lanes = out->lanes, n_obs = out->n_obs;
    const size_t s = (size_t)w->stride;
    pg_system sys = {.model = m, .ex = &pp->ex, .aux = w->aux, .input = w->input,
                     .feedback = w->feedback, .scratch = w->scratch, .ex_lane = w->ex_lane,
                     .entry = w->entry, .input_entry = pp->input_entry, .n_input_entry = pp->n_input_entry};
    pg_sde sde;
    pg_system_sde(&sys, &sde);
    pg_srk_linear lin;
    if (m->stiff_linear)
        pg_system_linear(&sys, &lin);
    const int n_z = pg_srk_normals_per_step(plan->table, &sde);
    pg_fused fused;
    const int use_fused = plan->stepper != PG_STEPPER_GENERIC && pg_fused_prepare(pp, plan->table, &sde, &fused);
    if (plan->stepper == PG_STEPPER_FUSED && !use_fused)
        return NO_FUSED_STEPPER;
    pg_rng rng;
    pg_rng_init(&rng, job->seed, job->common_random_numbers ? 0u : (uint32_t)p + 1u);
    rng.normal = (pg_rng_normal)job->normal;
    const uint32_t r0 = (uint32_t)((long)b * job->block);

    memset(w->x, 0, s * sde.n_state * sizeof(double));
    for (int i = 0; i < m->n_state; ++i)
        for (int l = 0; l < lanes; ++l)
            w->x[i * s + l] = m->initial[i];
    pg_excitation_start(&pp->ex, &rng, r0, w->z, w->x + (size_t)m->n_state * s, w->ex_lane, lanes,
                        w->stride);
    for (int i = 0; i < m->n_aux; ++i)
        for (int l = 0; l < lanes; ++l)
            w->aux[i * s + l] = m->aux_initial[i];
    memset(w->valid, 1, s);
    start_reducers(w, &plan->layout, lanes);
    /* a fused step may fold the observables into the reducers as well: then the model's
     * observe runs only where the records (and the final divergence check) read them */
    const int fused_reduce = use_fused && pg_fused_bind_reducers(&fused, pp, &plan->layout, w->acc, w->stride);

    observe_state(m, &sys, w, 0.0, lanes);
    track(w, &plan->layout, lanes, 0, 0.0);
    int lost = record(w, out, 0, lanes, job->divergence_bound);

    for (long step = 0; step < pp->n_steps; ++step) {
        if (step % STOP_POLL_STEPS == 0 && w->stop && *w->stop)
            return -1;
        if (n_z > 0)
            pg_rng_normals(&rng, (uint32_t)step, r0, lanes, n_z, w->stride, w->z);
        if (m->stiff_linear)
            pg_srk_step_exponential(plan->table, &sde, &lin, (double)step * pp->h, pp->h, w->x, w->z, &w->srk,
                                    lanes);
        else if (use_fused)
            pg_fused_step(&fused, (double)step * pp->h, pp->h, w->x, w->z, lanes, w->stride,
                          (double)(step + 1) * pp->dt_job);
        else
            pg_srk_step(plan->table, &sde, (double)step * pp->h, pp->h, w->x, w->z, &w->srk, lanes);
        if (m->type->update)
            m->type->update(m, (double)(step + 1) * pp->h, w->x, w->aux, lanes, w->stride);
        if (m->refusal_row >= 0)
            lost += mark_refused(w, w->aux + (size_t)m->refusal_row * s, lanes);
        const int output_step = (step + 1) % pp->output_every == 0;
        if (!fused_reduce || output_step || step + 1 == pp->n_steps)
            observe_state(m, &sys, w, (double)(step + 1) * pp->h, lanes);
        if (!fused_reduce)
            track(w, &plan->layout, lanes, step + 1, (double)(step + 1) * pp->dt_job);
        if (output_step) {
            int i = (int)((step + 1) / pp->output_every);
            lost += record(w, out, i, lanes, job->divergence_bound);
        }
    }
    /* steps after the last output time still count for the peaks and time-RMS */
    if (pp->n_steps % pp->output_every != 0)
        lost += mark_diverged(w, n_obs, lanes, job->divergence_bound);
    return lost;
}

int pg_block_run(const pg_plan *plan, int p, int b, pg_block_work *w, pg_block_stats *out,
                 pg_error *err)
{
    const pg_job *job = plan->job;
    const int lanes = pg_plan_block_lanes(plan, b);
    const long r0 = (long)b * job->block;
    long k_left = job->samples - r0;
    const int n_samples = k_left <= 0 ? 0 : (int)(k_left < lanes ? k_left : lanes);
    if (pg_block_stats_alloc(out, p, b, lanes, plan->n_obs, job->n_out, plan->layout.n_fields,
                             n_samples, err))
        return err->code;

    memset(w->exclude, 0, (size_t)w->stride);
    int lost = integrate(plan, p, b, w, out);
    if (lost == NO_FUSED_STEPPER) {
        pg_block_stats_free(out);
        return PG_FAIL(err, PG_ERUNTIME, "PAGODA_STEPPER=fused: point %d (model %s, excitation %s) has no fused "
                       "stepper (run/fused.def)", p, plan->pt[p].model.type->schema.name,
                       plan->pt[p].ex.type->schema.name);
    }
    if (lost > 0) {
        /* A lane diverged after it had entered the sums: integrate the block again with
         * it excluded from the start. The streams are counter-based, so the second pass
         * reproduces the first exactly for every other lane. */
        for (int l = 0; l < lanes; ++l)
            w->exclude[l] = !w->valid[l];
        if (integrate(plan, p, b, w, out) < 0)
            lost = -1;
        for (int l = 0; l < lanes; ++l)
            w->valid[l] = w->valid[l] && !w->exclude[l];
    }
    if (lost < 0) {
        pg_block_stats_free(out);
        return PG_FAIL(err, PG_EINTERRUPTED, "stopped by a signal");
    }
    int n_valid = 0;
    for (int l = 0; l < lanes; ++l)
        n_valid += w->valid[l];
    pg_block_stats_set_valid(out, n_valid);
    const pg_stats_layout *lay = &plan->layout;
    const pg_plan_point *pp = &plan->pt[p];
    const pg_reduce_span span = {.n_steps = (double)(pp->n_steps > 0 ? pp->n_steps : 1), .dt = pp->dt_job};
    const size_t s = (size_t)w->stride;
    for (int f = 0; f < lay->n_fields; ++f) {
        double *value = out->lane + (size_t)f * lanes;
        pg_reducer_type_of(lay->field_red[f])->finalize(w->acc + (size_t)lay->acc_row[f] * s, s, lanes, span, value);
        for (int l = 0; l < lanes; ++l)
            value[l] = w->valid[l] ? value[l] : NAN;
    }
    return PG_OK;
}
