#include <math.h>
#include <stddef.h>

#include "run/fused.h"

/* The lane loop reads and writes rows of x at a run-time stride: without the promise that
 * its iterations are independent, GCC's vectoriser would check every pair of rows for
 * overlap at run time, more pairs than it is willing to check, and leave the loop scalar.
 * (OpenMP's "omp simd" would promise it too, but makes the per-lane arrays below "simd
 * arrays" in memory instead of registers, and is slower than the generic stepper.) */
#if defined(__GNUC__) && !defined(__clang__)
#define PG_FUSED_SIMD _Pragma("GCC ivdep")
#else
#define PG_FUSED_SIMD
#endif

/* K of row i at stage s (h f, plus the noise for the noise row), then the accumulators it
 * feeds, as pg_srk_step adds them: stage 0 starts stage r's input and the step's end from x,
 * the later stages add in place, the last writes x = end + b_3 K. The row loops have a
 * compile-time trip count and are unrolled, so that every value lives in a register. */
#define PG_FUSED_K(s, zrow)                                                                                   \
    for (int i = 0; i < N; ++i)                                                                                   \
        K[i] = f[i] * h;                                                                                          \
    K[noise_row] = f[noise_row] * h + g[s] * zrow[l];

#define PG_FUSED(id, model_t, model_of, model_drift, n_model, ex_t, stage_t, ex_of, ex_stage, ex_output,         \
                 ex_drift, n_ex, ex_noise_row)                                                                    \
    static void step_##id(const pg_fused *fu, double t, double h, double *restrict x, const double *restrict z,    \
                          int lanes, int stride)                                                                  \
    {                                                                                                             \
        enum { N = (n_model) + (n_ex), noise_row = (n_model) + (ex_noise_row) };                                  \
        const model_t mk = fu->model.id;                                                                          \
        const ex_t ek = fu->ex.id;                                                                                \
        stage_t st[PG_FUSED_STAGES];                                                                              \
        double g[PG_FUSED_STAGES];                                                                                \
        for (int s = 0; s < PG_FUSED_STAGES; ++s) {                                                               \
            st[s] = ex_stage(&ek, pg_envelope_value(fu->envelope, t + fu->node[s] * h));                          \
            g[s] = fu->gain * sqrt(fu->q[s] * h);                                                                 \
        }                                                                                                         \
        const double a10 = fu->a[1][0], a20 = fu->a[2][0], a21 = fu->a[2][1], a30 = fu->a[3][0],                  \
                     a31 = fu->a[3][1], a32 = fu->a[3][2];                                                        \
        const double b0 = fu->b[0], b1 = fu->b[1], b2 = fu->b[2], b3 = fu->b[3];                                  \
        const double *restrict z0 = z + (size_t)fu->z_row[0] * stride, *restrict z1 = z + (size_t)fu->z_row[1] * stride, \
                     *restrict z2 = z + (size_t)fu->z_row[2] * stride, *restrict z3 = z + (size_t)fu->z_row[3] * stride; \
        PG_FUSED_SIMD                                                                                             \
        for (int l = 0; l < lanes; ++l) {                                                                         \
            double x0[N], i1[N], i2[N], i3[N], end[N], f[N], K[N];                                                        \
            for (int i = 0; i < N; ++i)                                                                           \
                x0[i] = x[(size_t)i * stride + l];                                                                \
            model_drift(&mk, x0, ex_output(&st[0], x0 + (n_model)), f);                                           \
            ex_drift(&ek, x0 + (n_model), f + (n_model));                                                         \
            PG_FUSED_K(0, z0)                                                                                  \
            for (int i = 0; i < N; ++i) {                                                                         \
                const double kv = K[i];                                                                           \
                i1[i] = x0[i] + a10 * kv;                                                                         \
                i2[i] = x0[i] + a20 * kv;                                                                         \
                i3[i] = x0[i] + a30 * kv;                                                                         \
                end[i] = x0[i] + b0 * kv;                                                                         \
            }                                                                                                     \
            model_drift(&mk, i1, ex_output(&st[1], i1 + (n_model)), f);                                           \
            ex_drift(&ek, i1 + (n_model), f + (n_model));                                                         \
            PG_FUSED_K(1, z1)                                                                                  \
            for (int i = 0; i < N; ++i) {                                                                         \
                const double kv = K[i];                                                                           \
                i2[i] += a21 * kv;                                                                                \
                i3[i] += a31 * kv;                                                                                \
                end[i] += b1 * kv;                                                                                \
            }                                                                                                     \
            model_drift(&mk, i2, ex_output(&st[2], i2 + (n_model)), f);                                           \
            ex_drift(&ek, i2 + (n_model), f + (n_model));                                                         \
            PG_FUSED_K(2, z2)                                                                                  \
            for (int i = 0; i < N; ++i) {                                                                         \
                const double kv = K[i];                                                                           \
                i3[i] += a32 * kv;                                                                                \
                end[i] += b2 * kv;                                                                                \
            }                                                                                                     \
            model_drift(&mk, i3, ex_output(&st[3], i3 + (n_model)), f);                                           \
            ex_drift(&ek, i3 + (n_model), f + (n_model));                                                         \
            PG_FUSED_K(3, z3)                                                                                     \
            for (int i = 0; i < N; ++i)                                                                           \
                x[(size_t)i * stride + l] = end[i] + b3 * K[i];                                                   \
        }                                                                                                         \
    }
#include "run/fused.def"
#undef PG_FUSED

/* The table: four stages, all a_rs below the diagonal nonzero (pg_srk_step would skip a
 * zero one, and x + 0 K is not x for every K), noise at every stage. */
static int table_fits(const pg_srk_table *tab)
{
    if (!tab->stochastic || tab->stages != PG_FUSED_STAGES)
        return 0;
    for (int r = 0; r < PG_FUSED_STAGES; ++r) {
        if (tab->q[r] == 0.0)
            return 0;
        for (int s = 0; s < r; ++s)
            if (tab->a[r][s] == 0.0)
                return 0;
    }
    return 1;
}

int pg_fused_prepare(const pg_plan_point *pp, const pg_srk_table *tab, const pg_sde *sde, pg_fused *fu)
{
    const pg_model *m = &pp->model;
    /* one noise, one plain entry (no Brownian path), no white input on the model's rows,
     * the model's state plain (no stiff part, no state update after the step) */
    if (m->stiff_linear || m->type->update || pp->n_input_entry > 0 || !table_fits(tab) ||
        pg_srk_normals_per_step(tab, sde) == 0 || sde->n_entries != 1 || sde->entry[0].path)
        return 0;
    for (int s = 0; s < PG_FUSED_STAGES; ++s) {
        for (int j = 0; j < PG_FUSED_STAGES; ++j)
            fu->a[s][j] = tab->a[s][j];
        fu->b[s] = tab->b[s];
        fu->q[s] = tab->q[s];
        fu->node[s] = pg_srk_node(tab, s);
        fu->z_row[s] = s * sde->n_noise + sde->entry[0].noise;
    }
    fu->gain = sde->entry[0].gain;
    fu->envelope = &pp->ex.envelope;
#define PG_FUSED(id, model_t, model_of, model_drift, n_model, ex_t, stage_t, ex_of, ex_stage, ex_output, ex_drift,   \
                 n_ex, ex_noise_row)                                                                               \
    if (m->n_state == (n_model) && pp->ex.n_state == (n_ex) && sde->n_state == (n_model) + (n_ex) &&              \
        sde->entry[0].row == (n_model) + (ex_noise_row) && model_of(m, &fu->model.id) &&                          \
        ex_of(&pp->ex, &fu->ex.id)) {                                                                              \
        fu->kernel = PG_FUSED_##id;                                                                                \
        return 1;                                                                                                  \
    }
#include "run/fused.def"
#undef PG_FUSED
    return 0;
}

void pg_fused_step(const pg_fused *fu, double t, double h, double *x, const double *z, int lanes, int stride)
{
    switch (fu->kernel) {
#define PG_FUSED(id, ...)                                                                                          \
    case PG_FUSED_##id:                                                                                            \
        step_##id(fu, t, h, x, z, lanes, stride);                                                                  \
        break;
#include "run/fused.def"
#undef PG_FUSED
    case PG_FUSED_COUNT:
        break;
    }
}
