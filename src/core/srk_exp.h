/* Exponential stages for a stiff linear part of the drift (docs/models.md 10, "the stiff
 * damper"). For dx = f(t, x) dt + G dW whose drift has a stiff linear part L (frozen at the
 * step's start x_n, acting on rows without noise), the step of any table (a_ij, b_i, q_i)
 * becomes
 *     K~_j = h f(t + c_j h, X_j) + noise_j - h L (X_j - x_n),
 *     X_i  = x_n + phi1(c_i h L) sum_{j<i} a_ij K~_j,     x_{n+1} = x_n + phi1(h L) sum_i b_i K~_i,
 * phi1(z) = (e^z - 1)/z. This is the exponential Runge-Kutta method whose stages are
 * X_i = e^{c_i h L} x_n + h phi1(c_i h L) sum_j a_ij N_j, N = f - L x the non-stiff rest:
 * the linear part is integrated exactly, so h |L| sets no stability limit, and a row slaved
 * by a large L (x' = -D x + g, D h >> 1) relaxes to g/D as it should. With L = 0 it is the
 * table's own step, bit for bit in exact arithmetic.
 *
 * Its stiff order is 1: with weights b_i phi1(hL), sum_i b_i(hL) c_i = phi1(hL)/2 instead of
 * phi2(hL) (Hochbruck & Ostermann's second condition), so a row slaved by a large L ends the
 * step at the slaved value's average over the step, g(t + h/2)/D, not at g(t + h)/D: a lag of
 * h/2, first order in h wherever g moves fast (the MR damper under a switching command:
 * docs/models.md 10). With lin->phi2 the final combination gets
 *     + (phi2(hL) - phi1(hL)/2) (K~_m - K~_1) / c_m,    c_m the table's largest node,
 * which makes sum_i b_i(hL) c_i = phi2(hL) hold (the weights on stages 1 and m change by
 * -+ (phi2 - phi1/2)/c_m: their sum, and so consistency, is kept), and vanishes as hL -> 0,
 * so that the table's step, its order and its noise are unchanged where L is small. */
#ifndef PG_SRK_EXP_H
#define PG_SRK_EXP_H

#include "core/srk.h"

typedef struct pg_srk_linear {
    /* on the stiff rows: xs <- x0 + phi1(ch L(x0)) (xs - x0); every other row untouched */
    void (*phi1)(const void *ctx, const double *x0, double ch, double *xs, int lanes, int stride);
    /* on the stiff rows: k <- k - h L(x0) (xj - x0); every other row untouched */
    void (*remove)(const void *ctx, const double *x0, double h, const double *xj, double *k, int lanes,
                   int stride);
    /* optional (NULL: none): on the stiff rows, xs <- xs + scale (phi2(hL) - phi1(hL)/2)(km - k0)
     * with L = L(x0), every other row untouched; phi2(z) = (e^z - 1 - z)/z^2 (below) */
    void (*phi2)(const void *ctx, const double *x0, double h, const double *k0, const double *km, double scale,
                 double *xs, int lanes, int stride);
    const void *ctx;
} pg_srk_linear;

/* One step as pg_srk_step, with lin's rows integrated exponentially. */
void pg_srk_step_exponential(const pg_srk_table *tab, const pg_sde *sde, const pg_srk_linear *lin, double t,
                             double h, double *x, const double *z, pg_srk_work *w, int lanes);

#endif
