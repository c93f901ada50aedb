/* Helper of tests/physics/test_normals.py (built by tests/CMakeLists.txt next to the
 * binary, in build/tests): the statistics of one normal generator of core/rng.c, or the
 * inverse-CDF transform of given uniforms. The exact references (the normal's moments, its
 * tails, the Kolmogorov distribution, mpmath's quantiles) are in the Python test.
 *
 *   normal_stats stats METHOD DRAWS
 *     draws DRAWS normals through pg_rng_normals exactly as run/block.c does (256 lanes,
 *     4 normals per step, successive steps) and prints, one "name value" a line:
 *     n; m1..m8 (sample means of z^k); tail4 tail5 tail6 (counts of |z| > 4, 5, 6); pair (sum of
 *     products of the two normals of one Philox block); ks_lo ks_hi (bounds on the
 *     Kolmogorov-Smirnov statistic sup|F_n - Phi|, from a histogram of Phi(z) in 2^22
 *     equal bins: the exact statistic lies between them).
 *   normal_stats quantiles
 *     reads x in (-1, 1) from stdin (C99 hex floats, one a line; padded to a multiple of
 *     16 with 0) and prints pg_normal_inverse_cdf_row's normal for each, as a hex float.
 *   normal_stats circle
 *     reads 64-bit Philox words from stdin (hexadecimal, one a line) and prints Box-Muller's
 *     circle point of each, "cos sin" as hex floats (pg_normal_unit_circle_row). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/normal.h"
#include "core/rng.h"

enum { LANES = 256, PER_STEP = 4 };
/* The Kolmogorov-Smirnov histogram: bins of width 2^-16 in z over [-ZMAX, ZMAX]; none of
 * the generators reaches 8.3 */
#define ZMAX 9.0
#define BIN_SCALE 65536.0
#define BINS ((long)(2 * ZMAX * BIN_SCALE))

static int method_named(const char *name)
{
    for (int m = 0; m < PG_RNG_NORMAL_COUNT; ++m)
        if (strcmp(name, pg_rng_normal_name((pg_rng_normal)m)) == 0)
            return m;
    return -1;
}

static int stats(int method, long draws)
{
    unsigned *hist = calloc(BINS, sizeof *hist);
    double *z = malloc(sizeof(double) * LANES * PER_STEP);
    if (!hist || !z) {
        fprintf(stderr, "normal_stats: out of memory\n");
        free(hist); free(z);
        return 2;
    }
    pg_rng rng;
    pg_rng_init(&rng, 20261220u, 0);
    rng.normal = (pg_rng_normal)method;
    /* sums per step first, then into the totals: keeps the rounding of 1e8 terms small */
    double total[9] = {0}, pair = 0;
    long tail[3] = {0}, n = 0;
    const long steps = (draws + LANES * PER_STEP - 1) / (LANES * PER_STEP);
    for (long step = 0; step < steps; ++step) {
        pg_rng_normals(&rng, (uint32_t)step, 0u, LANES, PER_STEP, LANES, z);
        double sum[9] = {0};
        for (int i = 0; i < LANES * PER_STEP; ++i) {
            const double x = z[i];
            double p = 1.0;
            for (int k = 1; k <= 8; ++k) {
                p *= x;
                sum[k] += p;
            }
            const double a = fabs(x);
            tail[0] += a > 4.0;
            tail[1] += a > 5.0;
            tail[2] += a > 6.0;
            const long bin = (long)((x + ZMAX) * BIN_SCALE);
            hist[bin < 0 ? 0 : bin >= BINS ? BINS - 1 : bin]++;
        }
        for (int k = 1; k <= 8; ++k)
            total[k] += sum[k];
        for (int p2 = 0; p2 < PER_STEP / 2; ++p2)
            for (int l = 0; l < LANES; ++l)
                pair += z[(2 * p2) * LANES + l] * z[(2 * p2 + 1) * LANES + l];
        n += LANES * PER_STEP;
    }
    printf("n %ld\n", n);
    for (int k = 1; k <= 8; ++k)
        printf("m%d %.17g\n", k, total[k] / (double)n);
    printf("tail4 %ld\ntail5 %ld\ntail6 %ld\npair %.17g\n", tail[0], tail[1], tail[2], pair);
    /* Within bin [e0, e1] both F_n and Phi are non-decreasing, so sup |F_n - Phi| there is
     * at least the edges' |F_n - Phi| and at most max(F_n(e1) - Phi(e0), Phi(e1) - F_n(e0)). */
    double ks_lo = 0, ks_hi = 0, cdf0 = 0.5 * erfc(ZMAX / M_SQRT2);
    long below = 0;
    for (long b = 0; b < BINS; ++b) {
        const double e1 = -ZMAX + (double)(b + 1) / BIN_SCALE;
        const double cdf1 = e1 < 0 ? 0.5 * erfc(-e1 / M_SQRT2) : 1.0 - 0.5 * erfc(e1 / M_SQRT2);
        const double f0 = (double)below / (double)n;
        below += hist[b];
        const double f1 = (double)below / (double)n;
        ks_lo = fmax(ks_lo, fmax(fabs(f0 - cdf0), fabs(f1 - cdf1)));
        ks_hi = fmax(ks_hi, fmax(f1 - cdf0, cdf1 - f0));
        cdf0 = cdf1;
    }
    printf("ks_lo %.17g\nks_hi %.17g\n", ks_lo, ks_hi);
    free(hist);
    free(z);
    return 0;
}

static int quantiles(void)
{
    size_t cap = 1024, n = 0;
    double *v = malloc(cap * sizeof *v);
    char line[128];
    while (v && fgets(line, sizeof line, stdin)) {
        if (n + PG_RNG_LANE_QUANTUM >= cap) {
            double *grown = realloc(v, 2 * cap * sizeof *v);
            if (!grown) {
                free(v);
                v = NULL;
                break;
            }
            v = grown;
            cap *= 2;
        }
        v[n++] = strtod(line, NULL);
    }
    if (!v) {
        fprintf(stderr, "normal_stats: out of memory\n");
        return 2;
    }
    const size_t rows = n;
    while (n % PG_RNG_LANE_QUANTUM)
        v[n++] = 0.0;
    double *keep = malloc((n ? n : 1) * sizeof *keep);
    if (!keep) {
        fprintf(stderr, "normal_stats: out of memory\n");
        free(v);
        return 2;
    }
    pg_normal_inverse_cdf_row(v, keep, (int)n);
    for (size_t i = 0; i < rows; ++i)
        printf("%a\n", v[i]);
    free(keep);
    free(v);
    return 0;
}

static int circle(void)
{
    size_t cap = 1024, n = 0;
    uint64_t *w = malloc(cap * sizeof *w);
    char line[128];
    while (w && fgets(line, sizeof line, stdin)) {
        if (n + PG_RNG_LANE_QUANTUM >= cap) {
            uint64_t *grown = realloc(w, 2 * cap * sizeof *w);
            if (!grown) {
                free(w);
                w = NULL;
                break;
            }
            w = grown;
            cap *= 2;
        }
        w[n++] = strtoull(line, NULL, 16);
    }
    if (!w) {
        fprintf(stderr, "normal_stats: out of memory\n");
        return 2;
    }
    const size_t rows = n;
    while (n % PG_RNG_LANE_QUANTUM)
        w[n++] = 0;
    double *c = malloc((n ? n : 1) * sizeof *c), *s = malloc((n ? n : 1) * sizeof *s);
    if (!c || !s) {
        fprintf(stderr, "normal_stats: out of memory\n");
        free(w); free(c); free(s);
        return 2;
    }
    pg_normal_unit_circle_row(w, c, s, (int)n);
    for (size_t i = 0; i < rows; ++i)
        printf("%a %a\n", c[i], s[i]);
    free(w); free(c); free(s);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc == 4 && strcmp(argv[1], "stats") == 0 && method_named(argv[2]) >= 0 && atol(argv[3]) > 0)
        return stats(method_named(argv[2]), atol(argv[3]));
    if (argc == 2 && strcmp(argv[1], "quantiles") == 0)
        return quantiles();
    if (argc == 2 && strcmp(argv[1], "circle") == 0)
        return circle();
    fprintf(stderr, "usage: normal_stats stats box_muller|inverse_cdf|ziggurat DRAWS | normal_stats quantiles | normal_stats circle\n");
    return 1;
}
