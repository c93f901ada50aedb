/* Kanai-Tajimi filtered white noise (thesis Eqs. 2.2, 3.2-3.3): the bedrock white noise
 * n(t), <n(t) n(t')> = 2 pi S0 delta(t - t') (S0 the two-sided PSD), drives
 *     x_f'' + 2 zeta_g omega_g x_f' + omega_g^2 x_f = -n,
 * and the ground acceleration is a = e(t) (2 zeta_g omega_g x_f' + omega_g^2 x_f), whose
 * PSD is S0 (omega_g^4 + 4 zeta_g^2 omega_g^2 w^2)/((omega_g^2 - w^2)^2 + 4 zeta_g^2
 * omega_g^2 w^2) times e^2. docs/models.md section 2. */
#include <math.h>
#include <stddef.h>
#include <stdlib.h>

#include "excite/excitation.h"
#include "excite/kanai_tajimi_lane.h"
#include "excite/source.h"

typedef struct kt_params {
    double S0, omega_g, zeta_g;
} kt_params;

static const pg_setting kt_settings[] = {
    {.name = "S0", .kind = PG_SET_REAL, .offset = offsetof(kt_params, S0), .flags = PG_REQUIRED,
     .lo = 0.0, .hi = NAN, .unit = "m^2/s^3",
     .doc = "two-sided PSD of the bedrock white noise (intensity 2 pi S0); per unit tau when dimensionless"},
    {.name = "omega_g", .kind = PG_SET_REAL, .offset = offsetof(kt_params, omega_g),
     .flags = PG_REQUIRED | PG_LO_OPEN, .lo = 0.0, .hi = NAN, .unit = "rad/s",
     .doc = "ground filter frequency"},
    {.name = "zeta_g", .kind = PG_SET_REAL, .offset = offsetof(kt_params, zeta_g),
     .flags = PG_REQUIRED | PG_LO_OPEN, .lo = 0.0, .hi = NAN, .unit = "1",
     .doc = "ground filter damping ratio"},
};

typedef struct kt_state {
    double omega_g, zeta_g, S0;  /* in the model's time and units */
} kt_state;

static int kt_setup(const void *params, const pg_time_map *tm, pg_excitation *ex, pg_error *err)
{
    const kt_params *p = params;
    kt_state *k = pg_calloc(1, sizeof *k, err);
    if (!k)
        return err->code;
    ex->impl = k;
    double S0 = p->S0, omega_g = p->omega_g;
    if (tm->si) {
        /* tau = omega t, the model reads a/u: the PSD of a(tau/omega)/u is
         * omega S(omega w)/u^2, so S0 -> S0 omega / u^2 and omega_g -> omega_g/omega */
        S0 = S0 * tm->time_scale / (tm->accel_unit * tm->accel_unit);
        omega_g /= tm->time_scale;
    }
    k->omega_g = omega_g;
    k->zeta_g = p->zeta_g;
    k->S0 = S0;
    ex->n_state = 2;
    ex->output = PG_CHANNEL_GROUND_ACCEL;
    ex->n_output = 1;
    ex->max_rate = omega_g;
    return pg_excitation_drive(ex, 1, S0, err); /* into the filter velocity */
}

static void kt_drift(const pg_excitation *ex, double t, const double *xe, const double *lane,
                  const double *feedback, double *dxe, int lanes, int stride)
{
    (void)t; (void)feedback; (void)lane;
    const kt_state *k = ex->impl;
    pg_excitation_filter_drift(k->omega_g, k->zeta_g, xe, xe + stride, dxe, dxe + stride, lanes);
}

static void kt_output(const pg_excitation *ex, double t, double e, const double *xe,
                      const double *lane, const double *feedback, double *out, int lanes, int stride)
{
    (void)t; (void)feedback; (void)lane;
    const kt_state *k = ex->impl;
    const double c1 = e * 2.0 * k->zeta_g * k->omega_g, c0 = e * k->omega_g * k->omega_g;
    const double *restrict xf = xe, *restrict vf = xe + stride;
    for (int l = 0; l < lanes; ++l)
        out[l] = c1 * vf[l] + c0 * xf[l];
}

extern const pg_excitation_type pg_excitation_kanai_tajimi;

int pg_kanai_tajimi_lane_of(const pg_excitation *ex, pg_kanai_tajimi_lane *k)
{
    if (ex->type != &pg_excitation_kanai_tajimi || ex->generated || ex->n_feedback > 0 || ex->n_drive != 1 ||
        ex->drive[0].row != PG_KANAI_TAJIMI_LANE_NOISE_ROW || ex->source != pg_source_white() || ex->source->drift)
        return 0;
    const kt_state *s = ex->impl;
    *k = (pg_kanai_tajimi_lane){.omega_g = s->omega_g, .zeta_g = s->zeta_g};
    return 1;
}

/* Eq. 2.2: S0 (wg^4 + 4 zg^2 wg^2 w^2) / ((wg^2 - w^2)^2 + 4 zg^2 wg^2 w^2) */
static double kt_psd(const pg_excitation *ex, double w)
{
    const kt_state *k = ex->impl;
    const double wg2 = k->omega_g * k->omega_g, c = 4.0 * k->zeta_g * k->zeta_g * wg2 * w * w;
    return k->S0 * (wg2 * wg2 + c) / ((wg2 - w * w) * (wg2 - w * w) + c);
}

const pg_excitation_type pg_excitation_kanai_tajimi = {
    .schema = {.name = "kanai_tajimi",
               .doc = "Kanai-Tajimi filtered white noise ground acceleration (thesis Eq. 2.2)",
               .settings = kt_settings, .n_settings = PG_COUNT_OF(kt_settings),
               .params_size = sizeof(kt_params)},
    .uses_envelope = 1,
    .uses_noise = 1,
    .setup = kt_setup,
    .drift = kt_drift,
    .output = kt_output,
    .release = pg_excitation_release_impl,
    .psd = kt_psd,
};
