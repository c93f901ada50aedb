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

static inline void philox_rounds(uint32_t k0, uint32_t k1, uint32_t c[4])
{
    for (int round = 0; round < 10; ++round) {
        uint64_t p0 = (uint64_t)PHILOX_M0 * c[0];
        uint64_t p1 = (uint64_t)PHILOX_M1 * c[2];
        uint32_t n0 = (uint32_t)(p1 >> 32) ^ c[1] ^ k0;
        uint32_t n1 = (uint32_t)p1;
        uint32_t n2 = (uint32_t)(p0 >> 32) ^ c[3] ^ k1;
        uint32_t n3 = (uint32_t)p0;
        c[0] = n0; c[1] = n1; c[2] = n2; c[3] = n3;
        k0 += PHILOX_W0;
        k1 += PHILOX_W1;
    }
}

void pg_rng_philox_block(const uint32_t key[2], const uint32_t ctr[4], uint32_t out[4])
{
    uint32_t c[4] = {ctr[0], ctr[1], ctr[2], ctr[3]};
    philox_rounds(key[0], key[1], c);
    for (int i = 0; i < 4; ++i)
        out[i] = c[i];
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
    const double two_pi = 6.283185307179586476925286766559;
    for (int pair = 0; pair < (count + 1) / 2; ++pair) {
        double *restrict z0 = out + (size_t)(2 * pair) * stride;
        /* an odd count still computes the pair's second normal, into a scratch row */
        double z1_spill[PG_RNG_LANE_QUANTUM];
        const int has_second = 2 * pair + 1 < count;
        for (int base = 0; base < padded; base += PG_RNG_LANE_QUANTUM) {
            double *restrict z1 = has_second ? out + (size_t)(2 * pair + 1) * stride + base : z1_spill;
#pragma omp simd
            for (int l = 0; l < PG_RNG_LANE_QUANTUM; ++l) {
                uint32_t c[4] = {r0 + (uint32_t)(base + l), step, (uint32_t)pair, tag};
                philox_rounds(k0, k1, c);
                double u1 = uniform_open0(c[0], c[1]);
                double u2 = uniform_open0(c[2], c[3]);
                double radius = sqrt(-2.0 * log(u1));
                double angle = two_pi * u2;
                z0[base + l] = radius * cos(angle);
                z1[l] = radius * sin(angle);
            }
        }
    }
}
