#include <math.h>
#include <stddef.h>
#include <string.h>

#include "run/fused.h"

/* The lane loop reads and writes rows of x at a run-time stride: without the promise that
 * its iterations are independent, GCC's vectoriser would check every pair of rows for
 * overlap at run time, more pairs than it is willing to check, and leave the loop scalar.
 * (OpenMP's "omp simd" would promise it too, but makes the per-lane arrays below "simd
 * arrays" in memory instead of registers, and is slower than the generic stepper.) */
/* The loops over a lane's rows (and observables) must be unrolled completely before the
 * vectoriser sees the lane loop: left as loops (GCC stops peeling at its size limits for
 * the 12 rows of the coupled form), the per-lane arrays stay in memory and the lane loop
 * scalar. */
#if defined(__GNUC__) && !defined(__clang__)
#define PG_FUSED_SIMD _Pragma("GCC ivdep")
#define PG_FUSED_UNROLL _Pragma("GCC unroll 32")
#else
#define PG_FUSED_SIMD
#define PG_FUSED_UNROLL
#endif

/* The avx512 path (32 vector registers): the pairs marked wide in run/fused.def run fused
 * there only. */
#if defined(__AVX512F__)
#define PG_FUSED_WIDE_PATH 1
#else
#define PG_FUSED_WIDE_PATH 0
#endif

/* K of every row at stage s: h f, plus the noise for the noise row (pg_srk_step's
 * f h + g z, the same two products and sum). */
#define PG_FUSED_K(s, zrow)                                                                                   \
    PG_FUSED_UNROLL                                                                                           \
    for (int i = 0; i < N; ++i)                                                                               \
        K[i] = f[i] * h;                                                                                      \
    K[noise_row] = f[noise_row] * h + g[s] * zrow[l];

/* One lane's step: stage 0 starts stage r's input and the step's end from x, the later
 * stages add in place, the last writes x = end + b_3 K (pg_srk_step's accumulators, each K
 * consumed where it is made, x + a_r0 K_0 + a_r1 K_1 + ... in that order). The row loops
 * have a compile-time trip count and are unrolled, so that every value lives in a register.
 * REDUCE: the new state's observables then enter t_peak (slot 0 the running max |y|, ties
 * keep the earlier time) and time_rms, as those reducers' update (core/reducers.def). */
#define PG_FUSED_LANE(REDUCE, model_drift, model_observe, ex_output, ex_drift)                                    \
    PG_FUSED_SIMD                                                                                             \
    for (int l = 0; l < lanes; ++l) {                                                                         \
        double x0[N], i1[N], i2[N], i3[N], end[N], f[N], K[N];                                                \
        PG_FUSED_UNROLL                                                                                       \
        for (int i = 0; i < N; ++i)                                                                           \
            x0[i] = x[(size_t)i * stride + l];                                                                \
        model_drift(&mk, x0, ex_output(&st[0], x0 + n_model), f);                                             \
        ex_drift(&ek, x0 + n_model, f + n_model);                                                             \
        PG_FUSED_K(0, z0)                                                                                     \
        PG_FUSED_UNROLL                                                                                       \
        for (int i = 0; i < N; ++i) {                                                                         \
            i1[i] = x0[i] + a10 * K[i];                                                                       \
            i2[i] = x0[i] + a20 * K[i];                                                                       \
            i3[i] = x0[i] + a30 * K[i];                                                                       \
            end[i] = x0[i] + b0 * K[i];                                                                       \
        }                                                                                                     \
        model_drift(&mk, i1, ex_output(&st[1], i1 + n_model), f);                                             \
        ex_drift(&ek, i1 + n_model, f + n_model);                                                             \
        PG_FUSED_K(1, z1)                                                                                     \
        PG_FUSED_UNROLL                                                                                       \
        for (int i = 0; i < N; ++i) {                                                                         \
            i2[i] += a21 * K[i];                                                                              \
            i3[i] += a31 * K[i];                                                                              \
            end[i] += b1 * K[i];                                                                              \
        }                                                                                                     \
        model_drift(&mk, i2, ex_output(&st[2], i2 + n_model), f);                                             \
        ex_drift(&ek, i2 + n_model, f + n_model);                                                             \
        PG_FUSED_K(2, z2)                                                                                     \
        PG_FUSED_UNROLL                                                                                       \
        for (int i = 0; i < N; ++i) {                                                                         \
            i3[i] += a32 * K[i];                                                                              \
            end[i] += b2 * K[i];                                                                              \
        }                                                                                                     \
        model_drift(&mk, i3, ex_output(&st[3], i3 + n_model), f);                                             \
        ex_drift(&ek, i3 + n_model, f + n_model);                                                             \
        PG_FUSED_K(3, z3)                                                                                     \
        PG_FUSED_UNROLL                                                                                       \
        for (int i = 0; i < N; ++i) {                                                                         \
            end[i] += b3 * K[i];                                                                              \
            x[(size_t)i * stride + l] = end[i];                                                               \
        }                                                                                                     \
        if (REDUCE) {                                                                                         \
            double y[n_obs];                                                                                  \
            model_observe(&mk, end, y);                                                                       \
            PG_FUSED_UNROLL                                                                                   \
            for (int k = 0; k < n_obs; ++k) {                                                                 \
                const double a = fabs(y[k]);                                                                  \
                const int higher = a > pk[k][l];                                                              \
                tp[k][l] = higher ? t_sample : tp[k][l];                                                      \
                pk[k][l] = higher ? a : pk[k][l];                                                             \
                sq[k][l] += y[k] * y[k];                                                                      \
            }                                                                                                 \
        }                                                                                                     \
    }

#define PG_FUSED(id, model_t, model_of, model_drift, n_model_, model_observe, n_obs_, ex_t, stage_t, ex_of, ex_stage, \
                 ex_output, ex_drift, n_ex, ex_noise_row, wide)                                                   \
    static void step_##id(const pg_fused *fu, double t, double h, double *restrict x, const double *restrict z,    \
                          int lanes, int stride, double t_sample)                                                 \
    {                                                                                                             \
        enum { n_model = (n_model_), N = (n_model_) + (n_ex), noise_row = (n_model_) + (ex_noise_row),            \
               n_obs = (n_obs_) };                                                                                \
        if ((wide) && !PG_FUSED_WIDE_PATH)                                                                        \
            return; /* never taken (pg_fused_prepare): the dead kernel costs no code */                          \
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
        const double *restrict z0 = z + (size_t)fu->z_row[0] * stride,                                            \
                     *restrict z1 = z + (size_t)fu->z_row[1] * stride,                                            \
                     *restrict z2 = z + (size_t)fu->z_row[2] * stride,                                            \
                     *restrict z3 = z + (size_t)fu->z_row[3] * stride;                                            \
        /* the accumulator rows as locals: no store through them can change them, so they are    \
         * loop-invariant (read through fu, AVX2 would need a scatter for every update) */        \
        double *pk[n_obs], *tp[n_obs], *sq[n_obs];                                                                \
        PG_FUSED_UNROLL                                                                                           \
        for (int k = 0; k < n_obs; ++k) {                                                                         \
            pk[k] = fu->peak[k];                                                                                  \
            tp[k] = fu->t_peak[k];                                                                                \
            sq[k] = fu->sum_sq[k];                                                                                \
        }                                                                                                         \
        if (fu->reduce) {                                                                                         \
            PG_FUSED_LANE(1, model_drift, model_observe, ex_output, ex_drift)                                     \
        } else {                                                                                                  \
            PG_FUSED_LANE(0, model_drift, model_observe, ex_output, ex_drift)                                     \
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
    memset(fu, 0, sizeof *fu);   /* no reducers bound, no row pointer left indeterminate */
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
#define PG_FUSED(id, model_t, model_of, model_drift, n_model, model_observe, n_obs, ex_t, stage_t, ex_of, ex_stage, \
                 ex_output, ex_drift, n_ex, ex_noise_row, wide)                                                   \
    if ((!(wide) || PG_FUSED_WIDE_PATH) && m->n_state == (n_model) && pp->ex.n_state == (n_ex) &&             \
        sde->n_state == (n_model) + (n_ex) &&                                                                      \
        sde->entry[0].row == (n_model) + (ex_noise_row) && model_of(m, &fu->model.id) &&                          \
        ex_of(&pp->ex, &fu->ex.id)) {                                                                              \
        fu->kernel = PG_FUSED_##id;                                                                                \
        return 1;                                                                                                  \
    }
#include "run/fused.def"
#undef PG_FUSED
    return 0;
}

/* The observables of the kernel's model lane form. */
static int kernel_observables(pg_fused_kernel kernel)
{
    switch (kernel) {
#define PG_FUSED(id, model_t, model_of, model_drift, n_model, model_observe, n_obs, ...)                          \
    case PG_FUSED_##id:                                                                                            \
        return (n_obs);
#include "run/fused.def"
#undef PG_FUSED
    case PG_FUSED_COUNT:
        break;
    }
    return 0;
}

int pg_fused_bind_reducers(pg_fused *fu, const pg_plan_point *pp, const pg_stats_layout *lay, double *acc,
                           int stride)
{
    const pg_model *m = &pp->model;
    fu->reduce = 0;
#if !defined(__AVX__)
    /* t_peak's select is a conditional store to GCC, which it vectorises with AVX's masked
     * stores only: on the baseline path (SSE2) the whole folded loop would stay scalar and
     * be slower than the step alone plus the reducers' own loops */
    (void)pp; (void)lay; (void)acc; (void)stride;
    return 0;
#endif
    const int n_obs = kernel_observables(fu->kernel);
    if (m->type->observe_input || m->n_obs != n_obs || lay->n_obs != n_obs || n_obs > PG_FUSED_MAX_OBS)
        return 0;
    int have_t_peak[PG_FUSED_MAX_OBS] = {0}, have_rms[PG_FUSED_MAX_OBS] = {0};
    for (int f = 0; f < lay->n_fields; ++f) {
        const int k = lay->field_obs[f];
        double *row = acc + (size_t)lay->acc_row[f] * stride;
        if (lay->field_red[f] == PG_REDUCE_T_PEAK) {
            fu->peak[k] = row;
            fu->t_peak[k] = row + stride;
            ++have_t_peak[k];
        } else if (lay->field_red[f] == PG_REDUCE_TIME_RMS) {
            fu->sum_sq[k] = row;
            ++have_rms[k];
        } else if (!(lay->field_red[f] == PG_REDUCE_PEAK && lay->shared[f])) {
            return 0;   /* a reducer the fused step does not fold */
        }
    }
    for (int k = 0; k < n_obs; ++k)
        if (have_t_peak[k] != 1 || have_rms[k] != 1)
            return 0;
    fu->reduce = 1;
    return 1;
}

void pg_fused_step(const pg_fused *fu, double t, double h, double *x, const double *z, int lanes, int stride,
                   double t_sample)
{
    switch (fu->kernel) {
#define PG_FUSED(id, ...)                                                                                          \
    case PG_FUSED_##id:                                                                                            \
        step_##id(fu, t, h, x, z, lanes, stride, t_sample);                                                        \
        break;
#include "run/fused.def"
#undef PG_FUSED
    case PG_FUSED_COUNT:
        break;
    }
}
