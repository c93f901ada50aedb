/* Box-Muller: one Philox block gives two 53-bit uniforms u1 in (0, 1], u2 in (0, 1) and the
 * two normals sqrt(-2 ln u1) (cos 2 pi u2, sin 2 pi u2) (normals 2p and 2p + 1).
 *
 * The circle point (cos, sin)(2 pi u2) is computed without a general range reduction: the
 * top 3 bits of u2's word name the octant, the octant's own fraction (folded so that the
 * angle lies in [0, pi/4]) is exact, and on [0, pi/4] sine and cosine are the short
 * polynomials of fdlibm's __kernel_sin / __kernel_cos; the octant then swaps and signs the
 * pair. It replaces two calls of glibc's vector sin (libmvec) per pair, cos written as
 * sin(a + pi/2), whose rounded argument also cost cos up to 4e-16 absolute; GCC 12 has no
 * vector sincos to call instead (it calls the scalar sincos per lane). Cost:
 * BENCHMARKS.md, 2026-12-20 (session 3). Accuracy: below 2 ulp of each of cos and sin over
 * the whole circle against mpmath (1.72 ulp measured; tests/physics/test_normals.py). */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "core/normal.h"
#include "core/rng.h"
#include "core/philox.h"

/* The 53-bit uniform (b + 1) 2^-53 in (0, 1] of the word's top 53 bits b (never 0, so log()
 * is finite), as hi 2^-32 + ((lo >> 11) + 1) 2^-53: AVX2 converts only signed 32-bit
 * integers to double, and GCC does not vectorise the lane loop around a 64-bit conversion.
 * Every partial sum is a multiple of 2^-53 below 1 in magnitude, so the value is exact in
 * any order -ffast-math may choose: bit for bit the ((double)b + 1) 2^-53 of before. */
static inline double uniform_open0(uint32_t hi, uint32_t lo)
{
    const double high = ((double)(int32_t)(hi ^ 0x80000000u) + 2147483648.0) * 0x1.0p-32;
    return high + (double)(int32_t)((lo >> 11) + 1u) * 0x1.0p-53;
}

static inline uint64_t bits_of(double x)
{
    uint64_t bits;
    memcpy(&bits, &x, sizeof bits);
    return bits;
}

static inline double double_of(uint64_t bits)
{
    double x;
    memcpy(&x, &bits, sizeof x);
    return x;
}

/* (cos, sin)(2 pi u) with u = (i + 1/2) 2^-53, i the word's top 53 bits. With k = i >> 50
 * the octant and j its low 50 bits, 8u = k + t, t = (j + 1/2) 2^-50 in (0, 1); an odd
 * octant uses 1 - t (j complemented: exact), so the angle theta = (pi/4) t' lies in
 * (0, pi/4), where theta is the angle's distance from the octant's even edge. t' is built
 * exactly by the exponent trick (1 + (4j + 2) 2^-52) - 1, with no 64-bit integer to double
 * conversion (AVX2 has none and GCC would not vectorise the loop around one). */
static inline void unit_circle(uint64_t word, double *c_out, double *s_out)
{
    const uint64_t octant = word >> 61, low50 = (1ull << 50) - 1;
    const uint64_t j = ((word >> 11) & low50) ^ (low50 & (0 - (octant & 1u)));
    const uint64_t one_plus = 0x3FF0000000000000ull | (j << 2) | 2u;
    double a;
    memcpy(&a, &one_plus, sizeof a);
    const double x = 0.78539816339744830961566084581988 * (a - 1.0), z = x * x;
    /* fdlibm k_sin.c / k_cos.c (Sun, 1993): |sin x / x - (1 + z S(z))| < 2^-58 and
     * |cos x - (1 - z/2 + z^2 C(z))| < 2^-58 on |x| <= pi/4 */
    const double s = x + x * z * (-1.66666666666666324348e-01 + z * (8.33333333332248946124e-03 +
                     z * (-1.98412698298579493134e-04 + z * (2.75573137070700676789e-06 +
                     z * (-2.50507602534068634195e-08 + z * 1.58969099521155010221e-10)))));
    const double c = 1.0 - 0.5 * z + z * z * (4.16666666666666019037e-02 + z * (-1.38888888888741095749e-03 +
                     z * (2.48015872894767294178e-05 + z * (-2.75573143513906633035e-07 +
                     z * (2.08757232129817482790e-09 + z * -1.13596475577881948265e-11)))));
    /* octants 1, 2, 5, 6 exchange the pair; sin < 0 on octants 4-7, cos < 0 on 2-5. On the
     * bits, with 64-bit masks: a condition of another width keeps SSE2 from vectorising */
    const uint64_t swap = 0 - (((octant + 1u) >> 1) & 1u), sb = bits_of(s), cb = bits_of(c);
    *s_out = double_of(((cb & swap) | (sb & ~swap)) ^ ((octant >> 2) << 63));
    *c_out = double_of(((sb & swap) | (cb & ~swap)) ^ ((((octant + 2u) >> 2) & 1u) << 63));
}

void pg_normal_unit_circle_row(const uint64_t *restrict words, double *restrict c, double *restrict s, int n)
{
    for (int l = 0; l < n; ++l)
        unit_circle(words[l], &c[l], &s[l]);
}

void pg_normals_box_muller(const pg_rng *rng, uint32_t step, uint32_t r0, int padded, int count,
                           int stride, double *out)
{
    uint64_t w0[PG_NORMAL_CHUNK], w1[PG_NORMAL_CHUNK];
    double spill[PG_NORMAL_CHUNK];
    for (int pair = 0; pair < (count + 1) / 2; ++pair)
        for (int c = 0; c < padded; c += PG_NORMAL_CHUNK) {
            const int n = padded - c < PG_NORMAL_CHUNK ? padded - c : PG_NORMAL_CHUNK;
            double *restrict z0 = out + (size_t)(2 * pair) * stride + c;
            /* an odd count still computes the pair's second normal, into a scratch row */
            double *restrict z1 = 2 * pair + 1 < count ? out + (size_t)(2 * pair + 1) * stride + c : spill;
            pg_philox_lanes(rng->key, r0 + (uint32_t)c, step, (uint32_t)pair, rng->point_tag, n, w0, w1);
            /* loops over all lanes, so GCC vectorises them (the radius with glibc's vector log) */
            for (int l = 0; l < n; ++l)
                z0[l] = sqrt(-2.0 * log(uniform_open0((uint32_t)(w0[l] >> 32), (uint32_t)w0[l])));
            for (int l = 0; l < n; ++l) {
                double cosine, sine;
                unit_circle(w1[l], &cosine, &sine);
                z1[l] = z0[l] * sine;
                z0[l] *= cosine;
            }
        }
}
