/* A linear single-degree-of-freedom oscillator under base excitation, the engineer's
 * reference case:  x'' + 2 zeta omega x' + omega^2 x = -a_g(t),
 * with x the displacement relative to the ground; or, under a load that acts on the mass
 * (wind_lift), x'' + 2 zeta omega x' + omega^2 x = F(t)/m with F in N at one load point
 * whose velocity is x'. It integrates in the job's own time
 * (SI seconds, or whatever unit a dimensionless job uses), so omega is per unit of that
 * time. Its stationary response to filtered white noise is an exact Lyapunov covariance
 * (tests/physics/test_sdof.py). */
#include <math.h>
#include <stddef.h>
#include <stdlib.h>

#include "models/model.h"
#include "models/sdof_lane.h"

typedef struct sdof_params {
    double omega, zeta, mass;
    double initial[2];
    int n_initial;
} sdof_params;

enum { SDOF_OMEGA, SDOF_ZETA, SDOF_MASS, SDOF_INITIAL, SDOF_COUNT };

static const pg_setting sdof_settings[SDOF_COUNT] = {
    [SDOF_OMEGA] = {.name = "omega", .kind = PG_SET_REAL, .offset = offsetof(sdof_params, omega),
                    .flags = PG_LO_OPEN, .lo = 0.0, .hi = NAN, .def = 2.0 * M_PI, .unit = "rad/s",
                    .doc = "natural circular frequency (per unit of the job's time)"},
    [SDOF_ZETA] = {.name = "zeta", .kind = PG_SET_REAL, .offset = offsetof(sdof_params, zeta),
                   .lo = 0.0, .hi = NAN, .def = 0.05, .unit = "1", .doc = "damping ratio"},
    [SDOF_MASS] = {.name = "mass", .kind = PG_SET_REAL, .offset = offsetof(sdof_params, mass),
                   .flags = PG_LO_OPEN, .lo = 0.0, .hi = NAN, .def = 1.0, .unit = "kg",
                   .doc = "a load F accelerates it by F/mass (wind_lift: N/m on a section, so kg/m); unused under ground motion"},
    [SDOF_INITIAL] = {.name = "initial", .kind = PG_SET_REALS, .offset = offsetof(sdof_params, initial),
                      .count_offset = offsetof(sdof_params, n_initial), .max_count = 2,
                      .flags = PG_NOT_SWEPT, .lo = NAN, .hi = NAN, .unit = "m, m/s",
                      .doc = "initial displacement and velocity"},
};

typedef struct sdof_coefficients {
    double k, c; /* omega^2, 2 zeta omega */
} sdof_coefficients;

static int sdof_setup(const void *params, pg_model *m, pg_error *err)
{
    const sdof_params *p = params;
    sdof_coefficients *co = pg_calloc(1, sizeof *co, err);
    if (!co)
        return err->code;
    m->impl = co;
    if (pg_model_alloc(m, 2, 3, 0, err))
        return err->code;
    co->k = p->omega * p->omega;
    co->c = 2.0 * p->zeta * p->omega;
    for (int i = 0; i < p->n_initial; ++i)
        m->initial[i] = p->initial[i];
    m->input = PG_CHANNEL_GROUND_ACCEL;
    m->n_input = 1;
    /* one load point, the mass itself: the model reads F/mass, in m/s^2 */
    m->n_load = 1;
    m->n_expose = 1;
    m->length_unit = 1.0;
    m->load_unit = p->mass;
    m->time_scale = 1.0;
    m->accel_unit = 1.0;
    m->max_rate = p->zeta > 1.0 ? p->omega * (p->zeta + sqrt(p->zeta * p->zeta - 1.0)) : p->omega;
    pg_model_set_obs(m, 0, "x", "m", "displacement relative to the ground", PG_REDUCE_DEFAULT);
    pg_model_set_obs(m, 1, "v", "m/s", "velocity relative to the ground", PG_REDUCE_DEFAULT);
    pg_model_set_obs(m, 2, "a_abs", "m/s^2", "-(c x' + k x): absolute acceleration x'' + a_g under ground motion, restoring force per mass under a load",
                     PG_REDUCE_DEFAULT);
    return pg_model_add_scalar(m, "omega", p->omega, err) || pg_model_add_scalar(m, "zeta", p->zeta, err)
               ? err->code : PG_OK;
}

static void sdof_drift(const pg_model *m, double t, const double *x, const double *aux, const double *acc,
                       double *dx, double *scratch, int lanes, int stride)
{
    (void)t; (void)aux; (void)scratch;
    const sdof_coefficients *co = m->impl;
    const double k = co->k, c = co->c;
    const double *restrict q = x, *restrict v = x + stride;
    double *restrict dq = dx, *restrict dv = dx + stride;
    if (m->input == PG_CHANNEL_LOAD) {
        /* acc holds F/m, which acts on the mass (not on the ground): its sign is +F */
        for (int l = 0; l < lanes; ++l) {
            dq[l] = v[l];
            dv[l] = -c * v[l] - k * q[l] + acc[l];
        }
        return;
    }
    for (int l = 0; l < lanes; ++l) {
        dq[l] = v[l];
        dv[l] = -c * v[l] - k * q[l] - acc[l];
    }
}

/* The load point's velocity: the mass's, x'. */
static void sdof_expose(const pg_model *m, const double *x, double *out, int lanes, int stride)
{
    (void)m;
    for (int l = 0; l < lanes; ++l)
        out[l] = x[stride + l];
}

static void sdof_observe(const pg_model *m, const double *x, const double *aux, double *obs, int lanes,
                         int stride)
{
    (void)aux;
    const sdof_coefficients *co = m->impl;
    for (int l = 0; l < lanes; ++l) {
        obs[l] = x[l];
        obs[stride + l] = x[stride + l];
        obs[2 * stride + l] = -(co->c * x[stride + l] + co->k * x[l]);
    }
}

extern const pg_model_type pg_model_sdof;

int pg_sdof_lane_of(const pg_model *m, pg_sdof_lane *k)
{
    if (m->type != &pg_model_sdof || m->input != PG_CHANNEL_GROUND_ACCEL)
        return 0;
    const sdof_coefficients *co = m->impl;
    *k = (pg_sdof_lane){.k = co->k, .c = co->c};
    return 1;
}

const pg_model_type pg_model_sdof = {
    .schema = {.name = "sdof",
               .doc = "linear single-degree-of-freedom oscillator under base excitation (reference case)",
               .settings = sdof_settings, .n_settings = SDOF_COUNT, .params_size = sizeof(sdof_params)},
    .setup = sdof_setup,
    .drift = sdof_drift,
    .observe = sdof_observe,
    .expose = sdof_expose,
    .release = pg_model_release_impl,
};
