#include <math.h>
#include <stdlib.h>

#include "core/srk.h"

double pg_srk_node(const pg_srk_table *tab, int stage)
{
    double c = 0.0;
    for (int j = 0; j < stage; ++j)
        c += tab->a[stage][j];
    return c;
}

int pg_srk_work_init(pg_srk_work *w, int n_state, int stride, pg_error *err)
{
    w->n_state = n_state;
    w->stride = stride;
    w->k = pg_calloc((size_t)PG_SRK_MAX_STAGES * n_state * stride, sizeof(double), err);
    w->xs = w->k ? pg_calloc((size_t)n_state * stride, sizeof(double), err) : NULL;
    if (!w->k || !w->xs) {
        pg_srk_work_free(w);
        return PG_ERUNTIME;
    }
    return PG_OK;
}

void pg_srk_work_free(pg_srk_work *w)
{
    free(w->k);
    free(w->xs);
    w->k = w->xs = NULL;
}

int pg_srk_normals_per_step(const pg_srk_table *tab, const pg_sde *sde)
{
    return (tab->stochastic && sde->n_entries > 0) ? tab->stages * sde->n_noise : 0;
}

void pg_srk_step(const pg_srk_table *tab, const pg_sde *sde, double t, double h, double *x,
                 const double *z, pg_srk_work *w, int lanes)
{
    const int n = sde->n_state, stride = w->stride;
    const size_t stage_size = (size_t)n * stride;
    const int noisy = pg_srk_normals_per_step(tab, sde) > 0;

    for (int s = 0; s < tab->stages; ++s) {
        double *restrict ks = w->k + s * stage_size;
        const double *xin = x;
        if (s > 0) {
            double *restrict xs = w->xs;
            for (int i = 0; i < n; ++i) {
                const double *restrict xi = x + (size_t)i * stride;
                double *restrict xsi = xs + (size_t)i * stride;
                for (int l = 0; l < lanes; ++l)
                    xsi[l] = xi[l];
                for (int j = 0; j < s; ++j) {
                    const double a = tab->a[s][j];
                    if (a == 0.0)
                        continue;
                    const double *restrict kj = w->k + j * stage_size + (size_t)i * stride;
                    for (int l = 0; l < lanes; ++l)
                        xsi[l] += a * kj[l];
                }
            }
            xin = xs;
        }
        sde->drift(sde->ctx, t + pg_srk_node(tab, s) * h, xin, ks, lanes, stride);
        for (int i = 0; i < n; ++i) {
            double *restrict ki = ks + (size_t)i * stride;
            for (int l = 0; l < lanes; ++l)
                ki[l] *= h;
        }
        if (noisy && tab->q[s] != 0.0) {
            const double scale = sqrt(tab->q[s] * h);
            for (int e = 0; e < sde->n_entries; ++e) {
                double *restrict ki = ks + (size_t)sde->entry[e].row * stride;
                const double *restrict ze = z + (size_t)(s * sde->n_noise + sde->entry[e].noise) * stride;
                const double g = sde->entry[e].gain * scale;
                for (int l = 0; l < lanes; ++l)
                    ki[l] += g * ze[l];
            }
        }
    }
    for (int i = 0; i < n; ++i) {
        double *restrict xi = x + (size_t)i * stride;
        for (int s = 0; s < tab->stages; ++s) {
            const double b = tab->b[s];
            const double *restrict ki = w->k + s * stage_size + (size_t)i * stride;
            for (int l = 0; l < lanes; ++l)
                xi[l] += b * ki[l];
        }
    }
}
