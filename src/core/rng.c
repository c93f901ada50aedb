/* Philox4x32-10 (Salmon et al., SC'11) written out as 32x32->64 multiplies so that
 * GCC vectorises it across lanes, followed by the Box-Muller transform.
 * Counter words: (realization, step, pair index k/2, point tag); one block of four
 * 32-bit words gives two 53-bit uniforms and hence two normals.
 * Bit-identity with Random123's philox4x32 is checked in tests/unit/test_rng.c. */
#include <math.h>
#include <stddef.h>

#include "core/rng.h"

#define PHILOX_M0 0xD2511F53u
#define PHILOX_M1 0xCD9E8D57u
#define PHILOX_W0 0x9E3779B9u
#define PHILOX_W1 0xBB67AE85u

void pg_rng_init(pg_rng *rng, uint64_t seed, uint32_t point_tag)
{
    rng->key[0] = (uint32_t)(seed & 0xFFFFFFFFu);
    rng->key[1] = (uint32_t)(seed >> 32);
    rng->point_tag = point_tag;
}

/* Ten rounds on four scalars (no array: GCC vectorises the lane loop around it). */
#define PHILOX_10(c0, c1, c2, c3, key0, key1)                                    \
    do {                                                                        \
        uint32_t k0_ = (key0), k1_ = (key1);                                    \
        _Pragma("GCC unroll 10")                                                \
        for (int round_ = 0; round_ < 10; ++round_) {                           \
            const uint64_t p0_ = (uint64_t)PHILOX_M0 * (c0);                    \
            const uint64_t p1_ = (uint64_t)PHILOX_M1 * (c2);                    \
            const uint32_t n0_ = (uint32_t)(p1_ >> 32) ^ (c1) ^ k0_;            \
            const uint32_t n2_ = (uint32_t)(p0_ >> 32) ^ (c3) ^ k1_;            \
            (c1) = (uint32_t)p1_;                                               \
            (c3) = (uint32_t)p0_;                                               \
            (c0) = n0_;                                                         \
            (c2) = n2_;                                                         \
            k0_ += PHILOX_W0;                                                   \
            k1_ += PHILOX_W1;                                                   \
        }                                                                       \
    } while (0)

void pg_rng_philox_block(const uint32_t key[2], const uint32_t ctr[4], uint32_t out[4])
{
    uint32_t c0 = ctr[0], c1 = ctr[1], c2 = ctr[2], c3 = ctr[3];
    PHILOX_10(c0, c1, c2, c3, key[0], key[1]);
    out[0] = c0; out[1] = c1; out[2] = c2; out[3] = c3;
}

/* 53-bit uniform in (0, 1]: never 0, so log() is finite. */
static inline double uniform_open0(uint32_t hi, uint32_t lo)
{
    uint64_t bits = (((uint64_t)hi << 32) | lo) >> 11;
    return ((double)bits + 1.0) * 0x1.0p-53;
}

void pg_rng_normals(const pg_rng *rng, uint32_t step, uint32_t r0, int lanes, int count,
                    int stride, double *out)
{
    const int padded = (lanes + PG_RNG_LANE_QUANTUM - 1) / PG_RNG_LANE_QUANTUM * PG_RNG_LANE_QUANTUM;
    const uint32_t k0 = rng->key[0], k1 = rng->key[1], tag = rng->point_tag;
    const double two_pi = 6.283185307179586476925286766559, half_pi = 1.5707963267948966192313216916398;
    for (int pair = 0; pair < (count + 1) / 2; ++pair) {
        double *restrict z0 = out + (size_t)(2 * pair) * stride;
        /* an odd count still computes the pair's second normal, into a scratch row */
        double spill[PG_RNG_MAX_LANES];
        double *restrict z1 = 2 * pair + 1 < count ? out + (size_t)(2 * pair + 1) * stride : spill;
        /* first the uniforms (z0 <- u1, z1 <- angle), then the transform: loops over all
         * lanes, so GCC vectorises them with glibc's vector log and sin */
        for (int l = 0; l < padded; ++l) {
            uint32_t c0 = r0 + (uint32_t)l, c1 = step, c2 = (uint32_t)pair, c3 = tag;
            PHILOX_10(c0, c1, c2, c3, k0, k1);
            z0[l] = uniform_open0(c0, c1);
            z1[l] = two_pi * uniform_open0(c2, c3);
        }
        /* cos(a) is written sin(a + pi/2): GCC fuses sin(a) and cos(a) of one argument
         * into sincos(), which has no vector version */
        for (int l = 0; l < padded; ++l) {
            const double radius = sqrt(-2.0 * log(z0[l])), angle = z1[l];
            z0[l] = radius * sin(angle + half_pi);
            z1[l] = radius * sin(angle);
        }
    }
}
