#include <math.h>

#include "excite/excitation.h"

int pg_excitation_n_state(const pg_excitation *ex)
{
    return ex->kind == PG_EXCITATION_KANAI_TAJIMI ? 2 : 0;
}

int pg_excitation_n_noise(const pg_excitation *ex)
{
    return ex->kind == PG_EXCITATION_KANAI_TAJIMI && ex->S0 > 0.0 ? 1 : 0;
}

double pg_excitation_noise_intensity(const pg_excitation *ex)
{
    return 2.0 * M_PI * ex->S0;
}

int pg_excitation_noise_row(const pg_excitation *ex)
{
    (void)ex;
    return 1; /* the filter velocity */
}

double pg_excitation_noise_gain(const pg_excitation *ex)
{
    (void)ex;
    return -1.0;
}

void pg_excitation_rescale(pg_excitation *ex, double omega, double accel_unit)
{
    ex->S0 = ex->S0 * omega / (accel_unit * accel_unit);
    ex->omega_g /= omega;
    pg_envelope_rescale_time(&ex->envelope, omega);
}

void pg_excitation_acceleration(const pg_excitation *ex, double t, const double *xe,
                                double *acc, int lanes, int stride)
{
    if (ex->kind != PG_EXCITATION_KANAI_TAJIMI) {
        for (int l = 0; l < lanes; ++l)
            acc[l] = 0.0;
        return;
    }
    /* the envelope is evaluated once per stage for all lanes */
    const double e = pg_envelope_value(&ex->envelope, t);
    const double c1 = e * 2.0 * ex->zeta_g * ex->omega_g, c0 = e * ex->omega_g * ex->omega_g;
    const double *restrict xf = xe, *restrict vf = xe + stride;
    for (int l = 0; l < lanes; ++l)
        acc[l] = c1 * vf[l] + c0 * xf[l];
}

void pg_excitation_drift(const pg_excitation *ex, const double *xe, double *dxe, int lanes,
                         int stride)
{
    if (ex->kind != PG_EXCITATION_KANAI_TAJIMI)
        return;
    const double k1 = 2.0 * ex->zeta_g * ex->omega_g, k0 = ex->omega_g * ex->omega_g;
    const double *restrict xf = xe, *restrict vf = xe + stride;
    double *restrict dxf = dxe, *restrict dvf = dxe + stride;
    for (int l = 0; l < lanes; ++l) {
        dxf[l] = vf[l];
        dvf[l] = -k1 * vf[l] - k0 * xf[l];
    }
}
