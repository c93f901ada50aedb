#include <math.h>
#include <stdlib.h>

#include "core/srk.h"

/* A diagonal entry of the normals-to-path map below this cannot be inverted with any
 * accuracy (Kasdin's smallest is a_21 sqrt(q_1) = 4.4e-3). */
#define PATH_MIN_PIVOT 1e-9

double pg_srk_node(const pg_srk_table *tab, int stage)
{
    double c = 0.0;
    for (int j = 0; j < stage; ++j)
        c += tab->a[stage][j];
    return c;
}

int pg_srk_path_transform(const pg_srk_table *tab, double T[PG_SRK_MAX_STAGES][PG_SRK_MAX_STAGES])
{
    const int S = tab->stages;
    if (!tab->stochastic || S < 1 || S > PG_SRK_MAX_STAGES)
        return PG_EINPUT;
    /* value r < S-1 is stage r+1's phase noise, value S-1 the step's end (in sqrt(h)) */
    double M[PG_SRK_MAX_STAGES][PG_SRK_MAX_STAGES] = {{0}}, node[PG_SRK_MAX_STAGES];
    for (int r = 0; r < S; ++r) {
        for (int j = 0; j <= r; ++j) {
            if (tab->q[j] < 0.0)
                return PG_EINPUT;
            M[r][j] = (r < S - 1 ? tab->a[r + 1][j] : tab->b[j]) * sqrt(tab->q[j]);
        }
        if (!(fabs(M[r][r]) >= PATH_MIN_PIVOT))
            return PG_EINPUT;
        node[r] = r < S - 1 ? pg_srk_node(tab, r + 1) : 1.0;
        if (!(node[r] >= 0.0))
            return PG_EINPUT;
    }
    /* L L^T = min(node_r, node_r'): column k is the k-th increment of the path at the
     * sorted nodes, shared by every value at or after it */
    int rank[PG_SRK_MAX_STAGES];
    for (int r = 0; r < S; ++r) {
        rank[r] = 0;
        for (int j = 0; j < S; ++j)
            rank[r] += node[j] < node[r] || (node[j] == node[r] && j < r);
    }
    double sorted[PG_SRK_MAX_STAGES];
    for (int r = 0; r < S; ++r)
        sorted[rank[r]] = node[r];
    double L[PG_SRK_MAX_STAGES][PG_SRK_MAX_STAGES] = {{0}};
    for (int r = 0; r < S; ++r)
        for (int k = 0; k <= rank[r]; ++k)
            L[r][k] = sqrt(sorted[k] - (k > 0 ? sorted[k - 1] : 0.0));
    /* M T = L by forward substitution, column by column */
    for (int k = 0; k < PG_SRK_MAX_STAGES; ++k)
        for (int r = 0; r < PG_SRK_MAX_STAGES; ++r) {
            if (r >= S || k >= S) {
                T[r][k] = 0.0;
                continue;
            }
            double v = L[r][k];
            for (int j = 0; j < r; ++j)
                v -= M[r][j] * T[j][k];
            T[r][k] = v / M[r][r];
        }
    return PG_OK;
}

int pg_srk_work_init(pg_srk_work *w, int n_state, int stride, pg_error *err)
{
    w->n_state = n_state;
    w->stride = stride;
    w->path_table = NULL;
    w->path_ok = 0;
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

/* Entry e's share of stage s's noise, added to its row's K (ki): g z, or for a path entry
 * row s of T z (the path's normal, not an independent one). */
static void add_entry_noise(const pg_srk_table *tab, const pg_sde *sde, int e, int s, double scale,
                            const double *z, const pg_srk_work *w, double *restrict ki, int lanes)
{
    const int stride = w->stride;
    const double g = sde->entry[e].gain * scale;
    if (sde->entry[e].path && w->path_ok && w->path_table == tab) {
        for (int k = 0; k < tab->stages; ++k) {
            const double gk = g * w->path[s][k];
            if (gk == 0.0)
                continue;
            const double *restrict zk = z + (size_t)(k * sde->n_noise + sde->entry[e].noise) * stride;
            for (int l = 0; l < lanes; ++l)
                ki[l] += gk * zk[l];
        }
        return;
    }
    const double *restrict ze = z + (size_t)(s * sde->n_noise + sde->entry[e].noise) * stride;
    for (int l = 0; l < lanes; ++l)
        ki[l] += g * ze[l];
}

void pg_srk_add_stage_noise(const pg_srk_table *tab, const pg_sde *sde, int s, double h, const double *z,
                            const pg_srk_work *w, double *ks, int lanes)
{
    const double scale = sqrt(tab->q[s] * h);
    for (int e = 0; e < sde->n_entries; ++e)
        add_entry_noise(tab, sde, e, s, scale, z, w, ks + (size_t)sde->entry[e].row * w->stride, lanes);
}

void pg_srk_add_stage_noise_row(const pg_srk_table *tab, const pg_sde *sde, int s, double h, const double *z,
                                const pg_srk_work *w, int row, double *ki, int lanes)
{
    const double scale = sqrt(tab->q[s] * h);
    for (int e = 0; e < sde->n_entries; ++e)
        if (sde->entry[e].row == row)
            add_entry_noise(tab, sde, e, s, scale, z, w, ki, lanes);
}

/* Where stage s's K goes once it is known: the input accumulators of the later stages r
 * with a_rs != 0 and the step's end (every b_s, zero too, as x + sum_s b_s K_s always had).
 * Stage 0 starts every accumulator from x (dst = x + c K_0, or a copy of x when c is zero);
 * later stages add in place (dst += c K_s); the last stage writes x = end + b K_last. */
typedef struct stage_targets {
    int n;
    double coef[PG_SRK_MAX_STAGES];
    double *dst[PG_SRK_MAX_STAGES];
    const double *src;  /* NULL: accumulate in place */
} stage_targets;

/* One loop over the lanes of one row: K is made in a register (h f, plus one noise term
 * g z when z is given) and added to every target, so no K is stored and read back. The
 * targets, x, f and z are distinct rows: restrict parameters, so that the compiler needs no
 * run-time overlap checks. */
#define PG_TARGET_LOOPS(KV, ASSIGN)                                                                  \
    switch (n) {                                                                                     \
    case 1:                                                                                          \
        for (int l = 0; l < lanes; ++l) {                                                            \
            const double kv = KV;                                                                    \
            ASSIGN(d0, c0);                                                                          \
        }                                                                                            \
        break;                                                                                       \
    case 2:                                                                                          \
        for (int l = 0; l < lanes; ++l) {                                                            \
            const double kv = KV;                                                                    \
            ASSIGN(d0, c0); ASSIGN(d1, c1);                                                          \
        }                                                                                            \
        break;                                                                                       \
    case 3:                                                                                          \
        for (int l = 0; l < lanes; ++l) {                                                            \
            const double kv = KV;                                                                    \
            ASSIGN(d0, c0); ASSIGN(d1, c1); ASSIGN(d2, c2);                                          \
        }                                                                                            \
        break;                                                                                       \
    default:                                                                                         \
        for (int l = 0; l < lanes; ++l) {                                                            \
            const double kv = KV;                                                                    \
            ASSIGN(d0, c0); ASSIGN(d1, c1); ASSIGN(d2, c2); ASSIGN(d3, c3);                          \
        }                                                                                            \
        break;                                                                                       \
    }
#define PG_ASSIGN_INTO(d, c) d[l] = src[l] + (c) * kv
#define PG_ASSIGN_IN_PLACE(d, c) d[l] += (c) * kv
#define PG_DEFINE_EMIT(NAME, KV, ASSIGN)                                                             \
    static void NAME(int n, double *restrict d0, double *restrict d1, double *restrict d2,           \
                     double *restrict d3, double c0, double c1, double c2, double c3,                \
                     const double *restrict src, const double *restrict f, double h,                 \
                     const double *restrict z, double g, int lanes)                                  \
    {                                                                                                \
        (void)src; (void)z; (void)g;                                                                 \
        PG_TARGET_LOOPS(KV, ASSIGN)                                                                  \
    }
PG_DEFINE_EMIT(emit_into_noisy, f[l] * h + g * z[l], PG_ASSIGN_INTO)
PG_DEFINE_EMIT(emit_into, f[l] * h, PG_ASSIGN_INTO)
PG_DEFINE_EMIT(emit_in_place_noisy, f[l] * h + g * z[l], PG_ASSIGN_IN_PLACE)
PG_DEFINE_EMIT(emit_in_place, f[l] * h, PG_ASSIGN_IN_PLACE)

static void emit_stage_row(const stage_targets *tg, size_t row, const double *f, double h, const double *z,
                           double g, int lanes)
{
    const int n = tg->n;
    double *d[PG_SRK_MAX_STAGES];
    for (int q = 0; q < PG_SRK_MAX_STAGES; ++q)
        d[q] = q < n ? tg->dst[q] + row : NULL;
    const double *c = tg->coef;
    const double *src = tg->src ? tg->src + row : NULL;
    if (src && z)
        emit_into_noisy(n, d[0], d[1], d[2], d[3], c[0], c[1], c[2], c[3], src, f, h, z, g, lanes);
    else if (src)
        emit_into(n, d[0], d[1], d[2], d[3], c[0], c[1], c[2], c[3], src, f, h, z, g, lanes);
    else if (z)
        emit_in_place_noisy(n, d[0], d[1], d[2], d[3], c[0], c[1], c[2], c[3], src, f, h, z, g, lanes);
    else
        emit_in_place(n, d[0], d[1], d[2], d[3], c[0], c[1], c[2], c[3], src, f, h, z, g, lanes);
}

/* Row i's stage noise when it is one plain entry (the loop above adds it): its z row and
 * gain; 0 when the row has no noise, -1 when it has more terms (paths, several entries). */
static int single_noise_term(const pg_srk_table *tab, const pg_sde *sde, int s, double h, const double *z,
                             const pg_srk_work *w, int i, const double **zr, double *g)
{
    int found = 0;
    for (int e = 0; e < sde->n_entries; ++e) {
        if (sde->entry[e].row != i)
            continue;
        if (found || (sde->entry[e].path && w->path_ok && w->path_table == tab))
            return -1;
        found = 1;
        *zr = z + (size_t)(s * sde->n_noise + sde->entry[e].noise) * w->stride;
        *g = sde->entry[e].gain * sqrt(tab->q[s] * h);
    }
    return found;
}

/* Every stage's K is consumed where it is made: instead of storing K_s and summing the
 * stored K_j for each later stage (a pass over every earlier K per stage and per row), the
 * inputs of the later stages and the step's end are accumulated as each K_s appears,
 * x + a_r0 K_0 + a_r1 K_1 + ... added in the same order as before (the zero a_rj left out,
 * every b_s in), so the result is bitwise the same. w->k holds those accumulators (slot
 * r-1: stage r's input; slot S-1: the step's end), w->xs the drift. */
void pg_srk_step(const pg_srk_table *tab, const pg_sde *sde, double t, double h, double *x,
                 const double *z, pg_srk_work *w, int lanes)
{
    const int n = sde->n_state, stride = w->stride, S = tab->stages;
    const size_t stage_size = (size_t)n * stride;
    const int noisy = pg_srk_normals_per_step(tab, sde) > 0;
    if (noisy && w->path_table != tab) {
        for (int e = 0; e < sde->n_entries; ++e)
            if (sde->entry[e].path) {
                /* every registered stochastic table has one (tests/unit/test_srk_path.c);
                 * without, the entry falls back to the independent stage noises */
                w->path_ok = pg_srk_path_transform(tab, w->path) == PG_OK;
                w->path_table = tab;
                break;
            }
    }
    double *const end_acc = w->k + (size_t)(S - 1) * stage_size;
    double *const f = w->xs;

    for (int s = 0; s < S; ++s) {
        /* stage r > 0 reads its accumulator, which stage 0 started from x */
        const double *xin = s > 0 ? w->k + (size_t)(s - 1) * stage_size : x;
        sde->drift(sde->ctx, t + pg_srk_node(tab, s) * h, xin, f, lanes, stride);

        stage_targets tg = {.n = 0, .src = s == 0 && S > 1 ? x : NULL};
        double *copies[PG_SRK_MAX_STAGES];
        int n_copies = 0;
        for (int r = s + 1; r < S; ++r) {
            double *acc = w->k + (size_t)(r - 1) * stage_size;
            if (tab->a[r][s] != 0.0) {
                tg.coef[tg.n] = tab->a[r][s];
                tg.dst[tg.n++] = acc;
            } else if (s == 0) {
                copies[n_copies++] = acc;   /* x + 0 K_0 is not x for every K_0: copy */
            }
        }
        tg.coef[tg.n] = tab->b[s];
        if (s == S - 1 && S > 1)
            tg.src = end_acc;               /* the last stage: x = end + b K, nothing else */
        tg.dst[tg.n++] = s == S - 1 ? x : end_acc;

        const int with_noise = noisy && tab->q[s] != 0.0;
        for (int i = 0; i < n; ++i) {
            const size_t row = (size_t)i * stride;
            for (int c = 0; c < n_copies; ++c)
                for (int l = 0; l < lanes; ++l)
                    copies[c][row + l] = x[row + l];
            const double *zr = NULL;
            double g = 0.0;
            const int terms = with_noise ? single_noise_term(tab, sde, s, h, z, w, i, &zr, &g) : 0;
            if (terms >= 0) {
                emit_stage_row(&tg, row, f + row, h, terms ? zr : NULL, g, lanes);
                continue;
            }
            /* several noise terms: K in f's row first, term by term as pg_srk_add_stage_noise
             * adds them (f h is exact to scale by 1 again) */
            double *restrict fi = f + row;
            for (int l = 0; l < lanes; ++l)
                fi[l] *= h;
            pg_srk_add_stage_noise_row(tab, sde, s, h, z, w, i, fi, lanes);
            emit_stage_row(&tg, row, fi, 1.0, NULL, 0.0, lanes);
        }
    }
}
