/* The normal transforms behind pg_rng_normals (core/rng.c), one file each (normal_*.c).
 * Every transform fills the same counters the same way: normal k of realization r0 + l at
 * `step` comes from the Philox block with counter (r0 + l, step, k/2, point tag), the even
 * normal from its words (0, 1) and the odd one from (2, 3), so a realization's normals
 * depend on (seed, realization, step, k, point tag) alone, whichever method. */
#ifndef PG_NORMAL_H
#define PG_NORMAL_H

#include <stdint.h>
#include <string.h>

struct pg_rng; /* core/rng.h, which includes this file's users, not this file */

/* Lanes are drawn in chunks of this many (a multiple of PG_RNG_LANE_QUANTUM): the Philox
 * words and scratch rows of one chunk stay in L1 and on a small stack. */
#define PG_NORMAL_CHUNK 256

/* out[k*stride + l] for k < count, l < padded (a multiple of PG_RNG_LANE_QUANTUM). */
void pg_normals_box_muller(const struct pg_rng *rng, uint32_t step, uint32_t r0, int padded, int count,
                           int stride, double *out);
void pg_normals_inverse_cdf(const struct pg_rng *rng, uint32_t step, uint32_t r0, int padded, int count,
                            int stride, double *out);
void pg_normals_ziggurat(const struct pg_rng *rng, uint32_t step, uint32_t r0, int padded, int count,
                         int stride, double *out);

/* The inverse-CDF transform of one row in place: v[l] holds x in (-1, 1) on entry and
 * sqrt(2) erfinv(x), the standard normal quantile of (1 + x)/2, on return; `keep` is n
 * doubles of scratch. Exposed for the accuracy test (tests/physics/test_normals.py), which
 * feeds it chosen x (n a multiple of PG_RNG_LANE_QUANTUM: the path pg_rng_normals takes). */
void pg_normal_inverse_cdf_row(double *v, double *keep, int n);

/* Box-Muller's circle point of each Philox word, c[l] = cos 2 pi u, s[l] = sin 2 pi u with
 * u = (i + 1/2) 2^-53, i the word's top 53 bits (core/normal_box_muller.c). Exposed for the
 * accuracy test (tests/physics/test_normals.py), which feeds it chosen words. */
void pg_normal_unit_circle_row(const uint64_t *words, double *c, double *s, int n);

/* The uniform x in (-1, 1) of the 64-bit word (hi, lo): |x| = (2j + 1)/2^53 with j its top
 * 52 bits, and the next bit its sign. x is exact, never 0 or +-1, and its law symmetric
 * about 0 (odd moments vanish exactly). Built with integer and exact floating-point
 * operations only (the exponent trick 1 + j 2^-52), because AVX2 has no 64-bit integer to
 * double conversion and GCC would not vectorise the lane loop around one. */
static inline double pg_normal_centred(uint32_t hi, uint32_t lo)
{
    const uint64_t word = ((uint64_t)hi << 32) | lo;
    const uint64_t one_plus = 0x3FF0000000000000ull | (word >> 12);
    double a;
    memcpy(&a, &one_plus, sizeof a);
    const double magnitude = (a - 1.0) + 0x1.0p-53; /* exact: (2j + 1) 2^-53 */
    uint64_t bits;
    memcpy(&bits, &magnitude, sizeof bits);
    bits |= (word << 52) & 0x8000000000000000ull;
    double x;
    memcpy(&x, &bits, sizeof x);
    return x;
}

#endif
