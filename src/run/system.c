#include <math.h>

#include "run/system.h"

int pg_system_n_state(const pg_model *m, const pg_excitation *ex)
{
    return m->n_state + pg_excitation_n_state(ex);
}

static void system_drift(const void *ctx, double t, const double *x, double *dx, int lanes,
                         int stride)
{
    const pg_system *sys = ctx;
    const int ns = sys->model->n_state;
    const double *xe = x + (size_t)ns * stride;
    pg_excitation_acceleration(sys->ex, t, xe, sys->acc, lanes, stride);
    sys->model->type->drift(sys->model, t, x, sys->acc, dx, sys->scratch, lanes, stride);
    pg_excitation_drift(sys->ex, xe, dx + (size_t)ns * stride, lanes, stride);
}

void pg_system_sde(const pg_system *sys, pg_sde *sde)
{
    sde->n_state = pg_system_n_state(sys->model, sys->ex);
    sde->n_noise = pg_excitation_n_noise(sys->ex);
    sde->drift = system_drift;
    sde->ctx = sys;
    sde->n_entries = 0;
    if (sde->n_noise > 0) {
        sde->row[0] = sys->model->n_state + pg_excitation_noise_row(sys->ex);
        sde->noise[0] = 0;
        sde->gain[0] = pg_excitation_noise_gain(sys->ex) * sqrt(pg_excitation_noise_intensity(sys->ex));
        sde->n_entries = 1;
    }
}
