/* Job file sections: job, model, excitation, sweep, output (docs/job-file.md). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/srk.h"
#include "job/job.h"
#include "job/settings.h"
#include "job/sweep.h"

/* Output times are held per point and observable in memory: a bound keeps sizes in int. */
#define PG_MAX_OUTPUT_TIMES 10000000

static const char *const top_keys[] = {"job", "model", "excitation", "sweep", "output", NULL};
static const char *const job_keys[] = {"name", "model", "seed", "realizations", "dt", "duration",
                                       "output_every", "integrator", "block",
                                       "common_random_numbers", NULL};
static const char *const eb_keys[] = {"form", "modes", "mode", "positions", "n_outriggers", "L", "m",
                                      "E", "I", "S", "gamma", "C_d", "r", "initial", "override", NULL};
static const char *const override_single[] = {"gamma", "H", "beta", "V", NULL};
static const char *const override_coupled[] = {"gamma", "kappa", NULL};
static const char *const excitation_keys[] = {"type", "units", "S0", "omega_g", "zeta_g",
                                              "envelope", NULL};
static const char *const envelope_keys[] = {"type", "beta1", "beta2", NULL};
static const char *const output_keys[] = {"per_realization", "samples", "divergence_bound", NULL};

static int group_or_fail(const pg_cfg *c, const char *path, int required, config_setting_t **out,
                         pg_error *err)
{
    *out = config_lookup(&c->cfg, path);
    if (!*out)
        return required ? PG_FAIL(err, PG_EINPUT, "%s: %s: required group is missing", c->file, path)
                        : PG_OK;
    if (config_setting_type(*out) != CONFIG_TYPE_GROUP)
        return pg_setting_fail(c, *out, err, "must be a group { ... }");
    return PG_OK;
}

static int load_job_section(const pg_cfg *c, pg_job *job, pg_error *err)
{
    config_setting_t *g;
    long seed = 0, out_every = 1, block = 256;
    static const char *const integrators[] = {"kasdin_srk4", "euler_maruyama", "rk4", NULL};
    static const char *const models[] = {"eb_outrigger", NULL};
    snprintf(job->integrator, sizeof job->integrator, "kasdin_srk4");
    job->common_random_numbers = 1;
    if (group_or_fail(c, "job", 1, &g, err) || pg_settings_only(c, g, job_keys, err) ||
        pg_get_string(c, g, "name", 1, job->name, sizeof job->name, err) ||
        pg_get_choice(c, g, "model", 1, models, job->model, sizeof job->model, err) ||
        pg_get_long(c, g, "seed", 1, 0, 0x7FFFFFFFFFFFFFFFL, &seed, err) ||
        pg_get_long(c, g, "realizations", 1, 1, 0x7FFFFFFFL, &job->realizations, err) ||
        pg_get_double(c, g, "dt", 1, 0.0, 1, NAN, &job->dt, err) ||
        pg_get_double(c, g, "duration", 1, job->dt, 0, NAN, &job->duration, err) ||
        pg_get_long(c, g, "output_every", 0, 1, 0x7FFFFFFFL, &out_every, err) ||
        pg_get_choice(c, g, "integrator", 0, integrators, job->integrator, sizeof job->integrator, err) ||
        pg_get_long(c, g, "block", 0, 1, 4096, &block, err) ||
        pg_get_bool(c, g, "common_random_numbers", &job->common_random_numbers, err))
        return err->code;
    pg_setting_where(c, config_setting_get_member(g, "dt"), job->dt_where, sizeof job->dt_where);
    job->seed = (uint64_t)seed;
    job->output_every = (int)out_every;
    job->block = (int)block;
    double steps = round(job->duration / job->dt);
    if (steps >= 4294967295.0)
        return pg_setting_fail(c, config_setting_get_member(g, "duration"), err,
                               "duration/dt = %.3g steps; at most 2^32 - 1", steps);
    job->n_steps = (long)steps;
    if (job->output_every > job->n_steps)
        return pg_setting_fail(c, config_setting_get_member(g, "output_every"), err,
                               "%d is more than the %ld steps of duration/dt", job->output_every,
                               job->n_steps);
    if (job->n_steps / job->output_every + 1 > PG_MAX_OUTPUT_TIMES)
        return pg_setting_fail(c, config_setting_get_member(g, "duration"), err,
                               "%ld output times (duration/dt/output_every); at most %d: raise "
                               "job.output_every", job->n_steps / job->output_every + 1,
                               PG_MAX_OUTPUT_TIMES);
    job->n_out = (int)(job->n_steps / job->output_every) + 1;
    return PG_OK;
}

static int copy_number(const pg_cfg *c, const config_setting_t *g, const char *key, double fallback,
                       double lo, int lo_open, pg_params *prm, const char *name, pg_error *err)
{
    double v = fallback;
    if (pg_get_double(c, g, key, 0, lo, lo_open, NAN, &v, err))
        return err->code;
    if (pg_params_set_numbers(prm, name, &v, 1))
        return PG_FAIL(err, PG_ERUNTIME, "too many model parameters");
    return PG_OK;
}

static int load_model_section(const pg_cfg *c, pg_job *job, pg_error *err)
{
    config_setting_t *g;
    static const char *const forms[] = {"single_mode", "coupled", NULL};
    long modes = 5;
    snprintf(job->form, sizeof job->form, "single_mode");
    if (group_or_fail(c, "model", 1, &g, err) || pg_settings_only(c, g, eb_keys, err) ||
        pg_get_choice(c, g, "form", 0, forms, job->form, sizeof job->form, err) ||
        pg_get_long(c, g, "modes", 0, 1, 5, &modes, err))
        return err->code;
    job->modes = (int)modes;
    pg_params *prm = &job->model_params;
    double dmodes = (double)modes;
    if (pg_params_set_string(prm, "form", job->form) || pg_params_set_numbers(prm, "modes", &dmodes, 1))
        return PG_FAIL(err, PG_ERUNTIME, "too many model parameters");
    /* beam data: thesis Table 3.1; C_d and r are this project's documented choice */
    if (copy_number(c, g, "L", 20.78, 0.0, 1, prm, "L", err) ||
        copy_number(c, g, "m", 760.0, 0.0, 1, prm, "m", err) ||
        copy_number(c, g, "E", 12.0e6, 0.0, 1, prm, "E", err) ||
        copy_number(c, g, "I", 0.667, 0.0, 1, prm, "I", err) ||
        copy_number(c, g, "S", 2.9, 0.0, 1, prm, "S", err) ||
        copy_number(c, g, "gamma", 0.009, 0.0, 0, prm, "gamma", err) ||
        copy_number(c, g, "C_d", 5000.0, 0.0, 0, prm, "C_d", err) ||
        copy_number(c, g, "r", 2.0, 0.0, 1, prm, "r", err))
        return err->code;

    const int coupled = strcmp(job->form, "coupled") == 0;
    const int n_state = coupled ? 2 * job->modes : 2;
    config_setting_t *init = config_setting_get_member(g, "initial");
    if (init) {
        double v[PG_PARAM_MAX_VALUES];
        int n = 0;
        if (pg_get_numbers(c, init, v, PG_PARAM_MAX_VALUES, &n, err))
            return err->code;
        if (n != n_state)
            return pg_setting_fail(c, init, err, "needs %d values (%s) for form = \"%s\", got %d", n_state,
                                   coupled ? "theta_1..theta_M, then their rates" : "theta, theta_dot",
                                   job->form, n);
        if (pg_params_set_numbers(prm, "initial", v, n))
            return pg_setting_fail(c, init, err, "at most %d values", PG_PARAM_MAX_VALUES);
    }
    config_setting_t *ov;
    if (group_or_fail(c, "model.override", 0, &ov, err))
        return err->code;
    if (ov) {
        const char *const *allowed = coupled ? override_coupled : override_single;
        if (pg_settings_only(c, ov, allowed, err))
            return err->code;
        for (int i = 0; allowed[i]; ++i) {
            if (!config_setting_get_member(ov, allowed[i]))
                continue;
            char name[48];
            snprintf(name, sizeof name, "override.%s", allowed[i]);
            int nonneg = strcmp(allowed[i], "gamma") == 0 || strcmp(allowed[i], "H") == 0;
            if (copy_number(c, ov, allowed[i], 0.0, nonneg ? 0.0 : NAN, 0, prm, name, err))
                return err->code;
        }
    }
    return PG_OK;
}

static int load_excitation_section(const pg_cfg *c, pg_job *job, pg_error *err)
{
    config_setting_t *g, *env;
    static const char *const types[] = {"kanai_tajimi", "none", NULL};
    static const char *const units[] = {"SI", "dimensionless", NULL};
    static const char *const envelopes[] = {"shinozuka_sato", "none", NULL};
    char type[32] = "", unit[32] = "SI", env_type[32] = "none";
    pg_excitation *ex = &job->excitation;
    memset(ex, 0, sizeof *ex);
    pg_envelope_none(&ex->envelope);
    if (group_or_fail(c, "excitation", 1, &g, err) || pg_settings_only(c, g, excitation_keys, err) ||
        pg_get_choice(c, g, "type", 1, types, type, sizeof type, err) ||
        pg_get_choice(c, g, "units", 0, units, unit, sizeof unit, err))
        return err->code;
    job->units_si = strcmp(unit, "SI") == 0;
    if (strcmp(type, "none") == 0) {
        ex->kind = PG_EXCITATION_NONE;
        static const char *const none_keys[] = {"type", "units", NULL};
        return pg_settings_only(c, g, none_keys, err);
    }
    ex->kind = PG_EXCITATION_KANAI_TAJIMI;
    if (pg_get_double(c, g, "S0", 1, 0.0, 0, NAN, &ex->S0, err) ||
        pg_get_double(c, g, "omega_g", 1, 0.0, 1, NAN, &ex->omega_g, err) ||
        pg_get_double(c, g, "zeta_g", 1, 0.0, 1, NAN, &ex->zeta_g, err) ||
        group_or_fail(c, "excitation.envelope", 0, &env, err))
        return err->code;
    if (env) {
        double b1 = 0, b2 = 0;
        if (pg_settings_only(c, env, envelope_keys, err) ||
            pg_get_choice(c, env, "type", 1, envelopes, env_type, sizeof env_type, err))
            return err->code;
        if (strcmp(env_type, "shinozuka_sato") == 0) {
            if (pg_get_double(c, env, "beta1", 1, 0.0, 1, NAN, &b1, err) ||
                pg_get_double(c, env, "beta2", 1, 0.0, 1, NAN, &b2, err))
                return err->code;
            if (!(b2 > b1))
                return pg_setting_fail(c, config_setting_get_member(env, "beta2"), err,
                                       "must be > beta1 = %g (got %g)", b1, b2);
            pg_envelope_shinozuka_sato(&ex->envelope, b1, b2);
        } else {
            static const char *const none_keys[] = {"type", NULL};
            if (pg_settings_only(c, env, none_keys, err))
                return err->code;
        }
    }
    return PG_OK;
}

static int load_output_section(const pg_cfg *c, pg_job *job, pg_error *err)
{
    config_setting_t *g;
    long samples = 0;
    job->per_realization = 1;
    job->divergence_bound = 1.0e3;
    if (group_or_fail(c, "output", 0, &g, err))
        return err->code;
    if (!g)
        return PG_OK;
    if (pg_settings_only(c, g, output_keys, err) ||
        pg_get_bool(c, g, "per_realization", &job->per_realization, err) ||
        pg_get_long(c, g, "samples", 0, 0, job->realizations, &samples, err) ||
        pg_get_double(c, g, "divergence_bound", 0, 0.0, 1, NAN, &job->divergence_bound, err))
        return err->code;
    job->samples = (int)samples;
    return PG_OK;
}

static int check_outrigger_count(const pg_cfg *c, const pg_job *job, pg_error *err)
{
    config_setting_t *s = config_lookup(&c->cfg, "model.n_outriggers");
    long n = 0;
    if (!s)
        return PG_OK;
    if (pg_get_long(c, config_setting_parent(s), "n_outriggers", 1, 1, PG_MAX_OUTRIGGERS, &n, err))
        return err->code;
    for (int p = 0; p < job->n_points; ++p)
        if (job->points[p].n_outriggers != n)
            return pg_setting_fail(c, s, err, "N = %ld, but design point %d has %d outrigger position%s",
                                   n, p, job->points[p].n_outriggers,
                                   job->points[p].n_outriggers == 1 ? "" : "s");
    return PG_OK;
}

static int check_integrator(const pg_cfg *c, const pg_job *job, pg_error *err)
{
    const pg_srk_table *tab = pg_srk_table_find(job->integrator);
    if (!tab->stochastic && pg_excitation_n_noise(&job->excitation) > 0)
        return pg_setting_fail(c, config_lookup(&c->cfg, "job.integrator"), err,
                               "%s is deterministic; use it with excitation.type = \"none\" or S0 = 0",
                               job->integrator);
    return PG_OK;
}

int pg_job_load(pg_job *job, const char *path, int n_set, char *const *set, pg_error *err)
{
    memset(job, 0, sizeof *job);
    snprintf(job->file, sizeof job->file, "%s", path);
    pg_cfg c = {.file = job->file};
    config_init(&c.cfg);
    int rc = PG_OK;
    if (config_read_file(&c.cfg, path) != CONFIG_TRUE) {
        if (config_error_type(&c.cfg) == CONFIG_ERR_FILE_IO)
            rc = PG_FAIL(err, PG_EINPUT, "%s: cannot read the job file", path);
        else
            rc = PG_FAIL(err, PG_EINPUT, "%s:%d: syntax error: %s", path, config_error_line(&c.cfg),
                         config_error_text(&c.cfg));
    }
    for (int i = 0; rc == PG_OK && i < n_set; ++i)
        rc = pg_settings_override(&c, set[i], err);
    if (rc == PG_OK)
        rc = pg_settings_only(&c, config_root_setting(&c.cfg), top_keys, err);
    if (rc == PG_OK)
        rc = load_job_section(&c, job, err);
    if (rc == PG_OK)
        rc = load_model_section(&c, job, err);
    if (rc == PG_OK)
        rc = load_excitation_section(&c, job, err);
    if (rc == PG_OK)
        rc = load_output_section(&c, job, err);
    if (rc == PG_OK)
        rc = pg_sweep_expand(&c, job, err);
    if (rc == PG_OK)
        rc = check_outrigger_count(&c, job, err);
    if (rc == PG_OK)
        rc = check_integrator(&c, job, err);
    if (rc == PG_OK) {
        job->job_text = pg_settings_text(&c, err);
        if (!job->job_text)
            rc = err->code;
    }
    config_destroy(&c.cfg);
    if (rc != PG_OK)
        pg_job_free(job);
    return rc;
}

void pg_job_free(pg_job *job)
{
    free(job->points);
    free(job->job_text);
    job->points = NULL;
    job->job_text = NULL;
}
