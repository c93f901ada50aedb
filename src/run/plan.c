#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/rng.h"
#include "run/plan.h"
#include "run/white_input.h"

/* A band-limited excitation (the spectral representation) must be resolved by the step: its
 * highest frequency times the step at most PG_MAX_STEP_RATE, as for the fastest rate. */
static int check_band_limits(const pg_plan *plan, const pg_job *job, pg_error *err);
static int check_lane_memory(const pg_plan *plan, const pg_job *job, pg_error *err);

/* Stability guard: a step longer than 1/rate of the fastest motion (structure or ground
 * filter) is refused rather than integrated into nonsense. */
#define PG_MAX_STEP_RATE 1.0
/* Accuracy guard: above h omega = 0.1 the stochastic schemes' stationary variance of an
 * oscillator is biased by more than about a percent (docs/validation.md): warn. */
#define PG_ACCURATE_STEP_RATE 0.1

/* A component's set-up knows its settings, not the job file: name the file in front. */
static int in_file(const pg_job *job, pg_error *err)
{
    const size_t n = strlen(job->file);
    if (err->code == PG_EINPUT && strncmp(err->msg, job->file, n) != 0) {
        char msg[sizeof err->msg];
        memcpy(msg, err->msg, sizeof msg);
        /* truncation is acceptable: the message stays one line */
        const int w = snprintf(err->msg, sizeof err->msg, "%.*s: ", (int)(sizeof err->msg / 2), job->file);
        if (w > 0 && (size_t)w < sizeof err->msg)
            snprintf(err->msg + w, sizeof err->msg - (size_t)w, "%.*s", (int)(sizeof err->msg / 2 - 1), msg);
    }
    return err->code;
}

static int setup_point(const pg_job *job, int p, void *model_params, void *ex_params, void *env_params,
                       void *source_params, void *generator_params,
                       pg_plan_point *pp, pg_error *err)
{
    pg_job_point_params(job, p, PG_SECTION_MODEL, model_params);
    pg_model_init(&pp->model, job->model_type); /* type set: pg_plan_free releases what setup allocated */
    if (job->model_type->setup(model_params, &pp->model, err))
        return in_file(job, err);
    if (pg_model_validate(&pp->model, err))
        return err->code;
    pg_job_point_params(job, p, PG_SECTION_EXCITATION, ex_params);
    if (job->envelope_type)
        pg_job_point_params(job, p, PG_SECTION_ENVELOPE, env_params);
    if (job->source_type)
        pg_job_point_params(job, p, PG_SECTION_NOISE, source_params);
    if (job->generator_type)
        pg_job_point_params(job, p, PG_SECTION_GENERATOR, generator_params);
    const pg_excitation_parts parts = {.envelope = job->envelope_type, .envelope_params = env_params,
                                       .source = job->source_type, .source_params = source_params,
                                       .generator = job->generator_type, .generator_params = generator_params};
    const pg_time_map tm = {.si = job->units_si, .time_scale = pp->model.time_scale,
                            .accel_unit = pp->model.accel_unit, .n_load = pp->model.n_load,
                            .length_unit = pp->model.length_unit, .load_unit = pp->model.load_unit,
                            .load_position = pp->model.load_position,
                            .load_length = pp->model.load_length,
                            .duration = job->units_si ? job->duration * pp->model.time_scale : job->duration};
    if (pg_excitation_setup(job->excitation_type, ex_params, &parts, &tm, &pp->ex, err))
        return in_file(job, err);
    if (pp->ex.output == PG_CHANNEL_LOAD) {
        /* a load on the structure (wind) replaces the ground motion the model reads otherwise */
        if (pp->model.n_load <= 0)
            return PG_FAIL(err, PG_EINPUT, "%s: excitation %s loads the structure, and model %s takes no "
                           "loads", job->file, job->excitation_type->schema.name, job->model_type->schema.name);
        pp->model.input = PG_CHANNEL_LOAD;
        pp->model.n_input = pp->model.n_load;
    }
    if (pp->ex.output != pp->model.input || pp->ex.n_output != pp->model.n_input)
        return PG_FAIL(err, PG_EINPUT, "%s: excitation %s does not produce what model %s reads",
                       job->file, job->excitation_type->schema.name, job->model_type->schema.name);
    if (pp->ex.n_feedback > pp->model.n_expose)
        return PG_FAIL(err, PG_EINPUT, "%s: excitation %s reads the structure's motion, which model %s "
                       "does not expose", job->file, job->excitation_type->schema.name,
                       job->model_type->schema.name);
    if (pp->ex.white_input > 0.0 &&
        pg_white_input_entries(job->file, job->model_type->schema.name, &pp->model, pp->ex.white_input,
                               &pp->input_entry, &pp->n_input_entry, err))
        return err->code;
    pp->h = job->units_si ? job->dt * pp->model.time_scale : job->dt;
    pp->substeps = 1;
    if (job->steps_per_period > 0 && pp->model.ref_period > 0.0) {
        /* resolve the model's reference period and the excitation's fastest one (a soft
         * structure under a stiff soil filter is limited by the filter) */
        double wanted = pp->model.ref_period / (double)job->steps_per_period;
        if (pp->ex.max_rate > 0.0)
            wanted = fmin(wanted, 2.0 * M_PI / (pp->ex.max_rate * (double)job->steps_per_period));
        const double k = ceil(pp->h / wanted * (1.0 - 1e-12));
        if (k > 1e9)
            return PG_FAIL(err, PG_EINPUT, "%s: job.steps_per_period = %ld needs %.3g steps per job.dt at "
                           "design point %d", job->file, job->steps_per_period, k, p);
        pp->substeps = k > 1.0 ? (int)k : 1;
        pp->h /= pp->substeps;
    }
    pp->n_steps = job->n_steps * pp->substeps;
    pp->output_every = (long)job->output_every * pp->substeps;
    pp->dt_job = job->dt / pp->substeps;
    if ((double)pp->n_steps >= 4294967295.0)
        return PG_FAIL(err, PG_EINPUT, "%s: design point %d needs %ld steps (job.duration / job.dt x %d "
                       "substeps); at most 2^32 - 1", job->file, p, pp->n_steps, pp->substeps);
    double rate = pp->model.max_rate;
    if (pp->ex.max_rate > rate)
        rate = pp->ex.max_rate;
    if (rate * pp->h > PG_MAX_STEP_RATE)
        return PG_FAIL(err, PG_EINPUT,
                       "%s: the step is %.3g in the model's time at design point %d, times its "
                       "fastest rate %.3g gives %.3g > %g; use job.dt <= %.3g",
                       job->dt_where, pp->h, p, rate, rate * pp->h, PG_MAX_STEP_RATE,
                       job->dt * PG_MAX_STEP_RATE / (rate * pp->h));
    return PG_OK;
}

/* Points are written to one file: they must share observables and coefficient shapes. */
static int same_shape(const pg_job *job, const pg_model *a, const pg_model *b, int p, pg_error *err)
{
    int same = a->n_obs == b->n_obs && a->n_coef == b->n_coef;
    for (int k = 0; same && k < a->n_obs; ++k)
        same = strcmp(a->obs[k].name, b->obs[k].name) == 0 && a->obs[k].reducers == b->obs[k].reducers;
    for (int c = 0; same && c < a->n_coef; ++c)
        same = strcmp(a->coef[c].name, b->coef[c].name) == 0 && a->coef[c].rank == b->coef[c].rank &&
               a->coef[c].dims[0] == b->coef[c].dims[0] && a->coef[c].dims[1] == b->coef[c].dims[1];
    if (!same) {
        /* name the first axis on which the two points differ */
        for (int ax = 0; ax < job->n_axes; ++ax)
            if (pg_job_axis_index(job, 0, ax) != pg_job_axis_index(job, p, ax))
                return PG_FAIL(err, PG_EINPUT, "%s: %s changes the model's observables or coefficients "
                               "(design point %d against point 0): run such variants as separate jobs",
                               job->axes[ax].where, job->axes[ax].path, p);
        return PG_FAIL(err, PG_EINPUT, "%s: sweep: design point %d has other observables or coefficients "
                       "than point 0: run such points as separate jobs", job->file, p);
    }
    return PG_OK;
}

/* The point with the largest h omega (the model's fastest natural frequency or the
 * excitation's), named in one warning line when it exceeds the accuracy threshold. */
/* A band-limited load (buffeting's f_max) that stops below the structure's first natural
 * frequency leaves its resonance unexcited: legal, but rarely what was meant. Appended to
 * the accuracy warning as a line of its own. */
static void load_band_warning(pg_plan *plan, const pg_job *job)
{
    for (int p = 0; p < plan->n_points; ++p) {
        const pg_plan_point *pp = &plan->pt[p];
        if (pp->ex.output != PG_CHANNEL_LOAD || !(pp->ex.band_limit > 0.0) || pp->model.n_modal < 1 ||
            !(pp->model.period_s[0] > 0.0) || !isfinite(pp->model.period_s[0]))
            continue;
        const double band_hz = pp->ex.band_limit * (job->units_si ? pp->model.time_scale : 1.0) / (2.0 * M_PI);
        const double f1 = 1.0 / pp->model.period_s[0];
        if (f1 <= band_hz)
            continue;
        const size_t used = strlen(plan->warning);
        snprintf(plan->warning + used, sizeof plan->warning - used,
                 "%s%s: the load is band-limited to %.3g Hz (excitation.f_max), below the first natural "
                 "frequency %.3g Hz at design point %d: the structure's resonance is not excited",
                 used ? "\npagoda: warning: " : "", job->file, band_hz, f1, p);
        return;
    }
}

static void accuracy_warning(pg_plan *plan, const pg_job *job)
{
    double worst = 0.0;
    int at = -1;
    for (int p = 0; p < plan->n_points; ++p) {
        const pg_plan_point *pp = &plan->pt[p];
        const double w = pp->model.omega_max > pp->ex.max_rate ? pp->model.omega_max : pp->ex.max_rate;
        if (w * pp->h > worst) {
            worst = w * pp->h;
            at = p;
        }
    }
    if (at < 0 || worst <= PG_ACCURATE_STEP_RATE)
        return;
    char desc[300];
    pg_job_describe_point(job, at, desc, sizeof desc);
    /* with steps_per_period the step follows the period, so only that setting helps */
    const double spp = job->steps_per_period > 0 ? ceil((double)job->steps_per_period * worst / PG_ACCURATE_STEP_RATE)
                                                 : ceil(2.0 * M_PI / PG_ACCURATE_STEP_RATE);
    char advice[160];
    if (job->steps_per_period > 0)
        snprintf(advice, sizeof advice, "use job.steps_per_period >= %.0f", spp);
    else
        snprintf(advice, sizeof advice, "use job.dt <= %.3g or job.steps_per_period >= %.0f",
                 job->dt * PG_ACCURATE_STEP_RATE / worst, spp);
    snprintf(plan->warning, sizeof plan->warning,
             "%s: h omega = %.3g in the model's time at design point %d%s%s%s is above %g: the discrete "
             "response is biased there; %s",
             job->dt_where, worst, at, desc[0] ? " (" : "", desc, desc[0] ? ")" : "", PG_ACCURATE_STEP_RATE,
             advice);
}

/* output.exceedance names observables, which exist only now that the model is set up:
 * each must be one, and have the peak reducer that P(max_t |y| > threshold) is made of. */
static int bind_exceedances(pg_plan *plan, const pg_job *job, pg_error *err)
{
    const pg_model *m0 = &plan->pt[0].model;
    plan->exceed_field = pg_calloc((size_t)(job->n_exceed > 0 ? job->n_exceed : 1), sizeof(int), err);
    if (!plan->exceed_field)
        return err->code;
    for (int i = 0; i < job->n_exceed; ++i) {
        const pg_exceedance *e = &job->exceed[i];
        int k = 0;
        while (k < m0->n_obs && strcmp(m0->obs[k].name, e->name) != 0)
            ++k;
        if (k == m0->n_obs) {
            char list[400] = "";
            for (int j = 0; j < m0->n_obs; ++j) {
                strncat(list, j ? ", " : "", sizeof list - strlen(list) - 1);
                strncat(list, m0->obs[j].name, sizeof list - strlen(list) - 1);
            }
            return PG_FAIL(err, PG_EINPUT, "%s: \"%s\" is not an observable of model %s (observables: %s)",
                           e->where, e->name, job->model_type->schema.name, list);
        }
        plan->exceed_field[i] = pg_stats_layout_field(&plan->layout, k, PG_REDUCE_PEAK);
        if (plan->exceed_field[i] < 0)
            return PG_FAIL(err, PG_EINPUT, "%s: observable %s has no peak reducer, so no exceedance "
                           "probability", e->where, e->name);
    }
    return PG_OK;
}

/* The group of point p: its indices along the grouping axes (e.g. the analysed mode). */
static long group_of(const pg_job *job, int p)
{
    long id = 0;
    for (int a = 0; a < job->n_axes; ++a) {
        const pg_axis *ax = &job->axes[a];
        if (job->section[ax->section].schema->settings[ax->setting].flags & PG_GROUPING)
            id = id * ax->count + pg_job_axis_index(job, p, a);
    }
    return id;
}

/* Points compared with each other (one group) must draw the same noise sample by sample,
 * which counter-based streams give only on the same step grid: every point of a group
 * takes the finest substep any of them needs (job.steps_per_period). */
static int share_substeps(pg_plan *plan, const pg_job *job, pg_error *err)
{
    long groups = 1;
    for (int a = 0; a < job->n_axes; ++a)
        if (job->section[job->axes[a].section].schema->settings[job->axes[a].setting].flags & PG_GROUPING)
            groups *= job->axes[a].count;
    int *finest = pg_calloc((size_t)groups, sizeof *finest, err);
    if (!finest)
        return err->code;
    for (int p = 0; p < plan->n_points; ++p) {
        const long g = group_of(job, p);
        if (plan->pt[p].substeps > finest[g])
            finest[g] = plan->pt[p].substeps;
    }
    int rc = PG_OK;
    for (int p = 0; rc == PG_OK && p < plan->n_points; ++p) {
        pg_plan_point *pp = &plan->pt[p];
        const int k = finest[group_of(job, p)];
        if (k == pp->substeps)
            continue;
        pp->h = pp->h * pp->substeps / k;
        pp->substeps = k;
        pp->n_steps = job->n_steps * k;
        pp->output_every = (long)job->output_every * k;
        pp->dt_job = job->dt / k;
        if ((double)pp->n_steps >= 4294967295.0)
            rc = PG_FAIL(err, PG_EINPUT, "%s: design point %d needs %ld steps (job.duration / job.dt x %d "
                         "substeps); at most 2^32 - 1", job->file, p, pp->n_steps, k);
    }
    free(finest);
    return rc;
}

int pg_plan_build(pg_plan *plan, const pg_job *job, pg_error *err)
{
    memset(plan, 0, sizeof *plan);
    plan->job = job;
    const char *stepper = getenv("PAGODA_STEPPER");
    if (stepper && stepper[0] && strcmp(stepper, "auto") != 0) {
        if (strcmp(stepper, "generic") == 0)
            plan->stepper = PG_STEPPER_GENERIC;
        else if (strcmp(stepper, "fused") == 0)
            plan->stepper = PG_STEPPER_FUSED;
        else
            return PG_FAIL(err, PG_EINPUT, "PAGODA_STEPPER=%s: unknown stepper (auto, generic or fused)", stepper);
    }
    plan->table = pg_srk_table_find(job->integrator);
    plan->n_points = job->n_points;
    plan->pt = pg_calloc((size_t)job->n_points, sizeof *plan->pt, err);
    size_t size = 1;
    for (int s = 0; s < PG_SECTION_COUNT; ++s)
        if (job->section[s].schema && job->section[s].schema->params_size > size)
            size = job->section[s].schema->params_size;
    size = (size + 15) / 16 * 16; /* each struct aligned */
    void *params = plan->pt ? pg_calloc(5 * size, 1, err) : NULL;
    if (!params) {
        pg_plan_free(plan);
        return PG_ERUNTIME;
    }
    char *buf = params;
    int rc = PG_OK;
    for (int p = 0; rc == PG_OK && p < job->n_points; ++p) {
        pg_plan_point *pp = &plan->pt[p];
        rc = setup_point(job, p, buf, buf + size, buf + 2 * size, buf + 3 * size, buf + 4 * size, pp, err);
        if (rc == PG_OK && p > 0)
            rc = same_shape(job, &plan->pt[0].model, &pp->model, p, err);
        if (rc != PG_OK)
            break;
        const int ns = pp->model.n_state + pp->ex.n_state;
#define KEEP_MAX(field, v) if ((v) > plan->field) plan->field = (v)
        KEEP_MAX(max_state, ns);
        KEEP_MAX(max_aux, pp->model.n_aux);
        KEEP_MAX(max_input, pp->model.n_input);
        KEEP_MAX(max_feedback, pp->model.n_expose);
        KEEP_MAX(max_noise, pp->ex.n_noise);
        KEEP_MAX(max_scratch_rows, pp->model.scratch_rows);
#undef KEEP_MAX
    }
    free(params);
    if (rc == PG_OK && job->steps_per_period > 0)
        rc = share_substeps(plan, job, err);
    if (rc == PG_OK)
        rc = check_band_limits(plan, job, err);
    if (rc != PG_OK) {
        pg_plan_free(plan);
        return rc;
    }
    accuracy_warning(plan, job);
    load_band_warning(plan, job);
    const pg_model *m0 = &plan->pt[0].model;
    plan->n_obs = m0->n_obs;
    unsigned *masks = pg_calloc((size_t)(m0->n_obs > 0 ? m0->n_obs : 1), sizeof *masks, err);
    if (!masks) {
        pg_plan_free(plan);
        return PG_ERUNTIME;
    }
    for (int k = 0; k < m0->n_obs; ++k)
        masks[k] = m0->obs[k].reducers;
    rc = pg_stats_layout_init(&plan->layout, m0->n_obs, masks, job->n_out, err);
    free(masks);
    if (rc == PG_OK)
        rc = bind_exceedances(plan, job, err);
    if (rc != PG_OK) {
        pg_plan_free(plan);
        return rc;
    }
    plan->n_blocks = (int)((job->realizations + job->block - 1) / job->block);
    plan->n_items = (long)plan->n_blocks * job->n_points;
    /* a block never holds more lanes than there are realizations */
    const long lanes = job->block < job->realizations ? job->block : job->realizations;
    plan->stride = (int)((lanes + PG_RNG_LANE_QUANTUM - 1) / PG_RNG_LANE_QUANTUM * PG_RNG_LANE_QUANTUM);
    rc = check_lane_memory(plan, job, err);
    if (rc != PG_OK)
        pg_plan_free(plan);
    return rc;
}

void pg_plan_free(pg_plan *plan)
{
    for (int p = 0; plan->pt && p < plan->n_points; ++p) {
        pg_model_free(&plan->pt[p].model);
        pg_excitation_free(&plan->pt[p].ex);
        free(plan->pt[p].input_entry);
    }
    free(plan->pt);
    pg_stats_layout_free(&plan->layout);
    free(plan->exceed_field);
    plan->exceed_field = NULL;
    plan->pt = NULL;
}

int pg_plan_block_lanes(const pg_plan *plan, int b)
{
    long r0 = (long)b * plan->job->block;
    long left = plan->job->realizations - r0;
    return (int)(left < plan->job->block ? left : plan->job->block);
}

/* Per-realization rows an excitation keeps (buffeting's records, a spectral generator's
 * cosines) and the normals its start draws, times the lanes of a block: what every thread
 * holds. Refused above PG_MAX_LANE_BYTES, naming job.block, rather than failing to allocate. */
#define PG_MAX_LANE_BYTES (2.0 * 1024 * 1024 * 1024)

static int check_lane_memory(const pg_plan *plan, const pg_job *job, pg_error *err)
{
    for (int p = 0; p < plan->n_points; ++p) {
        const pg_excitation *ex = &plan->pt[p].ex;
        const double per_lane = 8.0 * ((double)ex->n_lane + (double)ex->n_lane_normals);
        if (per_lane * plan->stride > PG_MAX_LANE_BYTES) {
            const double fit = floor(PG_MAX_LANE_BYTES / per_lane / PG_RNG_LANE_QUANTUM) * PG_RNG_LANE_QUANTUM;
            return PG_FAIL(err, PG_EINPUT, "%s: job.block = %d: excitation %s keeps %.3g MB per realization, "
                           "%.3g GB per thread for a block of %d lanes (at most %.3g GB): use job.block <= %.0f",
                           job->file, job->block, ex->type->schema.name, per_lane / 1e6,
                           per_lane * plan->stride / 1e9, plan->stride, PG_MAX_LANE_BYTES / 1e9,
                           fit > 0 ? fit : 1.0);
        }
    }
    return PG_OK;
}

static int check_band_limits(const pg_plan *plan, const pg_job *job, pg_error *err)
{
    for (int p = 0; p < plan->n_points; ++p) {
        const pg_plan_point *pp = &plan->pt[p];
        const double wh = pp->ex.band_limit * pp->h;
        if (wh > PG_MAX_STEP_RATE) {
            const double unit = job->units_si ? pp->model.time_scale : 1.0;
            return PG_FAIL(err, PG_EINPUT, "%s: the excitation's cut-off %.4g rad/s times the step %.3g gives "
                           "%.3g > %g at design point %d: use job.dt <= %.3g, or lower "
                           "excitation.generator.band or omega_max (buffeting: excitation.f_max)", job->dt_where, pp->ex.band_limit * unit,
                           pp->h / unit, wh, PG_MAX_STEP_RATE, p, job->dt * PG_MAX_STEP_RATE / wh);
        }
    }
    return PG_OK;
}
