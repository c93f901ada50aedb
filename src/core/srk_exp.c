/* The exponential-stage form of the table-driven step (srk_exp.h). It repeats
 * pg_srk_step's stage loop, with the two calls to the linear part between them, so that the
 * plain stepper stays as it is for every model without a stiff linear part; the stage noise
 * is pg_srk_add_stage_noise, shared with pg_srk_step. */
#include <math.h>

#include "core/srk_exp.h"

void pg_srk_step_exponential(const pg_srk_table *tab, const pg_sde *sde, const pg_srk_linear *lin, double t,
                             double h, double *x, const double *z, pg_srk_work *w, int lanes)
{
    const int n = sde->n_state, stride = w->stride;
    const size_t stage_size = (size_t)n * stride;
    const int noisy = pg_srk_normals_per_step(tab, sde) > 0;
    if (noisy && w->path_table != tab) {
        for (int e = 0; e < sde->n_entries; ++e)
            if (sde->entry[e].path) {
                w->path_ok = pg_srk_path_transform(tab, w->path) == PG_OK;
                w->path_table = tab;
                break;
            }
    }
    double *restrict xs = w->xs;
    for (int s = 0; s <= tab->stages; ++s) {
        /* xs = x_n + sum_j a_sj K~_j (the last pass: the weights b), then phi1 on the stiff rows */
        const int last = s == tab->stages;
        for (int i = 0; i < n; ++i) {
            const double *restrict xi = x + (size_t)i * stride;
            double *restrict xsi = xs + (size_t)i * stride;
            for (int l = 0; l < lanes; ++l)
                xsi[l] = xi[l];
            for (int j = 0; j < s; ++j) {
                const double a = last ? tab->b[j] : tab->a[s][j];
                if (a == 0.0)
                    continue;
                const double *restrict kj = w->k + j * stage_size + (size_t)i * stride;
                for (int l = 0; l < lanes; ++l)
                    xsi[l] += a * kj[l];
            }
        }
        const double c = last ? 1.0 : pg_srk_node(tab, s);
        if (s > 0)
            lin->phi1(lin->ctx, x, c * h, xs, lanes, stride);
        if (last) {
            if (lin->phi2 && tab->stages > 1) {
                int m = 1;
                for (int j = 2; j < tab->stages; ++j)
                    if (pg_srk_node(tab, j) > pg_srk_node(tab, m))
                        m = j;
                const double cm = pg_srk_node(tab, m);
                if (cm > 0.0)
                    lin->phi2(lin->ctx, x, h, w->k, w->k + m * stage_size, 1.0 / cm, xs, lanes, stride);
            }
            break;
        }
        double *restrict ks = w->k + s * stage_size;
        sde->drift(sde->ctx, t + c * h, xs, ks, lanes, stride);
        for (int i = 0; i < n; ++i) {
            double *restrict ki = ks + (size_t)i * stride;
            for (int l = 0; l < lanes; ++l)
                ki[l] *= h;
        }
        if (noisy && tab->q[s] != 0.0)
            pg_srk_add_stage_noise(tab, sde, s, h, z, w, ks, lanes);
        if (s > 0)   /* X_0 = x_n: nothing to remove */
            lin->remove(lin->ctx, x, h, xs, ks, lanes, stride);
    }
    for (int i = 0; i < n; ++i) {
        double *restrict xi = x + (size_t)i * stride;
        const double *restrict xsi = xs + (size_t)i * stride;
        for (int l = 0; l < lanes; ++l)
            xi[l] = xsi[l];
    }
}
