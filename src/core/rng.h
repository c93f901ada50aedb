/* Counter-based random streams (Philox4x32-10, Random123's algorithm).
 *
 * No state is carried: a normal is a pure function of (seed, realization, step,
 * index within the step, point tag). A realization's noise therefore does not depend
 * on which rank or thread integrates it, nor on the lanes it shares a block with. */
#ifndef PG_RNG_H
#define PG_RNG_H

#include <stdint.h>

/* How uniforms become normals (job.normal; docs/models.md §5). The order is the setting's
 * choice list, PG_RNG_NORMAL_CHOICES. Box-Muller is the default: the fastest of the three
 * on every vector path since its circle point lost libmvec's two sines (bench/run_normals.py,
 * BENCHMARKS.md, 2026-12-20 session 3), and the generator of every result before 2026-12-20
 * (to rounding: the circle point then moved its angle by 2^-54 of a turn). */
typedef enum pg_rng_normal {
    PG_RNG_BOX_MULLER,  /* sqrt(-2 ln u1) (cos, sin)(2 pi u2), two normals per Philox block */
    PG_RNG_INVERSE_CDF, /* Giles' erfinv polynomial, one normal per 53-bit uniform */
    PG_RNG_ZIGGURAT,    /* Marsaglia-Tsang, 256 layers; the rare slow draws from a sub-stream */
    PG_RNG_NORMAL_COUNT
} pg_rng_normal;
#define PG_RNG_NORMAL_CHOICES "box_muller|inverse_cdf|ziggurat"
#define PG_RNG_NORMAL_DEFAULT PG_RNG_BOX_MULLER

typedef struct pg_rng {
    uint32_t key[2];   /* the job seed, low and high 32 bits */
    uint32_t point_tag; /* 0 under common random numbers, else point index + 1 */
    pg_rng_normal normal; /* pg_rng_init sets PG_RNG_NORMAL_DEFAULT */
} pg_rng;

void pg_rng_init(pg_rng *rng, uint64_t seed, uint32_t point_tag);
/* The name of a method ("inverse_cdf", "box_muller"), as the job file and the result
 * file's root attribute `normal` spell it. */
const char *pg_rng_normal_name(pg_rng_normal normal);

/* Lanes are processed in groups of this many; buffers passed to pg_rng_normals must
 * hold a multiple of it, so every lane goes through the same (vector) code path. */
#define PG_RNG_LANE_QUANTUM 16
/* The most lanes one call serves (job.block is at most 4096). */
#define PG_RNG_MAX_LANES (4096 + PG_RNG_LANE_QUANTUM)

/* out[k*stride + l] = normal number k (0 <= k < count) of realization r0 + l at `step`,
 * for l < lanes rounded up to PG_RNG_LANE_QUANTUM (stride >= that rounded value). */
void pg_rng_normals(const pg_rng *rng, uint32_t step, uint32_t r0, int lanes, int count,
                    int stride, double *out);

/* The step counter of a realization's random start (an excitation's random phases or
 * initial state): no integration step reaches it, as a point has at most 2^32 - 1 steps
 * (0 .. 2^32 - 2). */
#define PG_RNG_START_STEP 0xFFFFFFFFu

/* One Philox4x32-10 block, for tests against Random123. */
void pg_rng_philox_block(const uint32_t key[2], const uint32_t ctr[4], uint32_t out[4]);

#endif
