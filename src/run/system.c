#include "run/system.h"

int pg_system_n_state(const pg_model *m, const pg_excitation *ex)
{
    return m->n_state + ex->n_state;
}

static void system_drift(const void *ctx, double t, const double *x, double *dx, int lanes,
                         int stride)
{
    const pg_system *sys = ctx;
    const pg_model *m = sys->model;
    const pg_excitation *ex = sys->ex;
    const int ns = m->n_state;
    const double *xe = x + (size_t)ns * stride;
    const double *fb = NULL;
    if (ex->n_feedback > 0) {
        m->type->expose(m, x, sys->feedback, lanes, stride);
        fb = sys->feedback;
    }
    pg_excitation_output(ex, t, xe, sys->ex_lane, fb, sys->input, lanes, stride);
    m->type->drift(m, t, x, sys->aux, sys->input, dx, sys->scratch, lanes, stride);
    pg_excitation_drift(ex, t, xe, sys->ex_lane, fb, dx + (size_t)ns * stride, lanes, stride);
}

void pg_system_input(const pg_system *sys, double t, const double *x, int lanes, int stride)
{
    const pg_model *m = sys->model;
    const pg_excitation *ex = sys->ex;
    const double *fb = NULL;
    if (ex->n_feedback > 0) {
        m->type->expose(m, x, sys->feedback, lanes, stride);
        fb = sys->feedback;
    }
    pg_excitation_output(ex, t, x + (size_t)m->n_state * stride, sys->ex_lane, fb, sys->input, lanes, stride);
}

void pg_system_sde(pg_system *sys, pg_sde *sde)
{
    sde->n_state = pg_system_n_state(sys->model, sys->ex);
    sde->n_noise = sys->ex->n_noise;
    sde->drift = system_drift;
    sde->ctx = sys;
    sde->n_entries = sys->ex->n_entries + sys->n_input_entry;
    for (int e = 0; e < sys->ex->n_entries; ++e) {
        sys->entry[e] = sys->ex->entry[e];
        sys->entry[e].row += sys->model->n_state;
    }
    for (int e = 0; e < sys->n_input_entry; ++e)
        sys->entry[sys->ex->n_entries + e] = sys->input_entry[e];
    sde->entry = sys->entry;
}

/* The excitation's rows follow the model's and are not stiff: the model's callbacks see the
 * whole state and touch their own rows only. */
static void system_phi1(const void *ctx, const double *x0, double ch, double *xs, int lanes, int stride)
{
    const pg_model *m = ((const pg_system *)ctx)->model;
    m->type->stiff_phi1(m, x0, ch, xs, lanes, stride);
}

static void system_remove(const void *ctx, const double *x0, double h, const double *xj, double *k, int lanes,
                          int stride)
{
    const pg_model *m = ((const pg_system *)ctx)->model;
    m->type->stiff_remove(m, x0, h, xj, k, lanes, stride);
}

static void system_phi2(const void *ctx, const double *x0, double h, const double *k0, const double *km,
                        double scale, double *xs, int lanes, int stride)
{
    const pg_model *m = ((const pg_system *)ctx)->model;
    m->type->stiff_phi2(m, x0, h, k0, km, scale, xs, lanes, stride);
}

void pg_system_linear(const pg_system *sys, pg_srk_linear *lin)
{
    lin->phi1 = system_phi1;
    lin->remove = system_remove;
    lin->phi2 = sys->model->type->stiff_phi2 ? system_phi2 : NULL;
    lin->ctx = sys;
}
