#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/rng.h"
#include "run/block.h"
#include "run/system.h"

int pg_block_work_init(pg_block_work *w, const pg_plan *plan, pg_error *err)
{
    memset(w, 0, sizeof *w);
    w->stride = plan->stride;
    w->max_state = plan->max_state;
    w->n_obs = plan->n_obs;
    w->n_normals = PG_SRK_MAX_STAGES * 2; /* at most 4 stages x the excitation's noises */
    const size_t s = (size_t)w->stride;
    const size_t scratch_rows = plan->max_scratch_rows > 0 ? (size_t)plan->max_scratch_rows : 1;
    int ok = (w->x = pg_calloc(s * w->max_state, sizeof(double), err)) &&
             (w->z = pg_calloc(s * w->n_normals, sizeof(double), err)) &&
             (w->obs = pg_calloc(s * w->n_obs, sizeof(double), err)) &&
             (w->peak = pg_calloc(s * w->n_obs, sizeof(double), err)) &&
             (w->sumsq_t = pg_calloc(s * w->n_obs, sizeof(double), err)) &&
             (w->acc = pg_calloc(s, sizeof(double), err)) &&
             (w->scratch = pg_calloc(s * scratch_rows, sizeof(double), err)) &&
             (w->valid = pg_calloc(s, 1, err)) &&
             pg_srk_work_init(&w->srk, w->max_state, w->stride, err) == PG_OK;
    if (!ok) {
        pg_block_work_free(w);
        return PG_ERUNTIME;
    }
    return PG_OK;
}

void pg_block_work_free(pg_block_work *w)
{
    free(w->x); free(w->z); free(w->obs); free(w->peak); free(w->sumsq_t);
    free(w->acc); free(w->scratch); free(w->valid);
    pg_srk_work_free(&w->srk);
    memset(w, 0, sizeof *w);
}

/* Per step: running max |y| and sum of y^2 of every observable and lane. */
static void track(pg_block_work *w, int n_obs, int lanes)
{
    const size_t s = (size_t)w->stride;
    for (int k = 0; k < n_obs; ++k) {
        const double *restrict y = w->obs + k * s;
        double *restrict pk = w->peak + k * s, *restrict ss = w->sumsq_t + k * s;
        for (int l = 0; l < lanes; ++l) {
            const double a = fabs(y[l]);
            pk[l] = a > pk[l] ? a : pk[l];
            ss[l] += y[l] * y[l];
        }
    }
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

/* At output time i: mark diverged lanes, then add the valid lanes to the ensemble sums
 * (lane order) and record samples. Returns lanes newly lost. */
static int record(pg_block_work *w, pg_block_stats *out, int i, int lanes, double bound,
                  const unsigned char *exclude)
{
    const size_t s = (size_t)w->stride;
    const int lost = mark_diverged(w, out->n_obs, lanes, bound);
    for (int k = 0; k < out->n_obs; ++k) {
        const double *y = w->obs + k * s;
        double sum = 0.0, sumsq = 0.0;
        for (int l = 0; l < lanes; ++l)
            if (w->valid[l] && !exclude[l]) {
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

/* Steps between polls of the stop flag: long blocks still stop within a fraction of a second. */
#define STOP_POLL_STEPS 4096

/* One pass over the time grid. Lanes in exclude[] are integrated (their noise is part of
 * the block's random stream) but kept out of the ensemble sums. Returns the lanes lost to
 * divergence, or -1 when stopped. */
static int integrate(const pg_plan *plan, int p, int b, pg_block_work *w, pg_block_stats *out,
                     const unsigned char *exclude)
{
    const pg_job *job = plan->job;
    const pg_plan_point *pp = &plan->pt[p];
    const int lanes = out->lanes, n_obs = out->n_obs;
    const size_t s = (size_t)w->stride;
    pg_system sys = {.model = &pp->model, .ex = &pp->ex, .acc = w->acc, .scratch = w->scratch};
    pg_sde sde;
    pg_system_sde(&sys, &sde);
    const int n_z = pg_srk_normals_per_step(plan->table, &sde);
    pg_rng rng;
    pg_rng_init(&rng, job->seed, job->common_random_numbers ? 0u : (uint32_t)p + 1u);
    const uint32_t r0 = (uint32_t)((long)b * job->block);

    memset(w->x, 0, s * sde.n_state * sizeof(double));
    for (int i = 0; i < pp->model.n_state; ++i)
        for (int l = 0; l < lanes; ++l)
            w->x[i * s + l] = pp->model.initial[i];
    memset(w->valid, 1, s);
    memset(w->peak, 0, s * n_obs * sizeof(double));
    memset(w->sumsq_t, 0, s * n_obs * sizeof(double));

    pp->model.type->observe(&pp->model, w->x, w->obs, lanes, w->stride);
    track(w, n_obs, lanes);
    memset(w->sumsq_t, 0, s * n_obs * sizeof(double)); /* time-RMS is over steps 1..n */
    int lost = record(w, out, 0, lanes, job->divergence_bound, exclude);

    for (long step = 0; step < job->n_steps; ++step) {
        if (step % STOP_POLL_STEPS == 0 && w->stop && *w->stop)
            return -1;
        if (n_z > 0)
            pg_rng_normals(&rng, (uint32_t)step, r0, lanes, n_z, w->stride, w->z);
        pg_srk_step(plan->table, &sde, (double)step * pp->h, pp->h, w->x, w->z, &w->srk, lanes);
        pp->model.type->observe(&pp->model, w->x, w->obs, lanes, w->stride);
        track(w, n_obs, lanes);
        if ((step + 1) % job->output_every == 0) {
            int i = (int)((step + 1) / job->output_every);
            lost += record(w, out, i, lanes, job->divergence_bound, exclude);
        }
    }
    /* steps after the last output time still count for the peaks and time-RMS */
    if (job->n_steps % job->output_every != 0)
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
    if (pg_block_stats_alloc(out, p, b, lanes, plan->n_obs, job->n_out, n_samples, err))
        return err->code;

    unsigned char exclude[4096] = {0};
    int lost = integrate(plan, p, b, w, out, exclude);
    if (lost < 0) {
        pg_block_stats_free(out);
        return PG_FAIL(err, PG_ERUNTIME, "interrupted by a signal; nothing was written "
                       "(checkpoint/resume is not implemented yet)");
    }
    if (lost > 0) {
        /* A lane diverged after it had entered the sums: integrate the block again with
         * it excluded from the start. The streams are counter-based, so the second pass
         * reproduces the first exactly for every other lane. */
        for (int l = 0; l < lanes; ++l)
            exclude[l] = !w->valid[l];
        if (integrate(plan, p, b, w, out, exclude) < 0) {
            pg_block_stats_free(out);
            return PG_FAIL(err, PG_ERUNTIME, "interrupted by a signal; nothing was written "
                           "(checkpoint/resume is not implemented yet)");
        }
        for (int l = 0; l < lanes; ++l)
            w->valid[l] = w->valid[l] && !exclude[l];
    }
    const double n_steps = (double)(job->n_steps > 0 ? job->n_steps : 1);
    int n_valid = 0;
    for (int l = 0; l < lanes; ++l)
        n_valid += w->valid[l];
    pg_block_stats_set_valid(out, n_valid);
    for (int k = 0; k < plan->n_obs; ++k)
        for (int l = 0; l < lanes; ++l) {
            const size_t i = (size_t)k * w->stride + l;
            out->peak[k * lanes + l] = w->valid[l] ? w->peak[i] : NAN;
            out->time_rms[k * lanes + l] = w->valid[l] ? sqrt(w->sumsq_t[i] / n_steps) : NAN;
        }
    return PG_OK;
}
