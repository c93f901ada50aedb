/* The floor of bench/eb_single_mode.cfg's step without the RNG: the same problem as pagoda
 * runs it (single-mode Eq. 3.9 with the strong-form cubic term, Kanai-Tajimi filter,
 * Shinozuka-Sato envelope, Kasdin's SRK4, the default reducers peak / t_peak / time_rms of
 * theta, theta_dot and tip, and the ensemble sums every output_every steps), written by hand
 * as one loop over the lanes per step: every stage, the observables and the reducers of a
 * lane in registers, nothing stored but the state, the reducers' accumulators and, at output
 * steps, the observables. The normals come from pagoda's own generator (pg_rng_normals, the
 * engine's streams), so the statistics can be compared with pagoda's file to rounding
 * (bench/fused_floor.py does that and the timing).
 *
 * Not part of the engine: it answers "how fast can this step be, fused, with this RNG?".
 *
 * Usage: bench_fused_floor COEFFS check REALIZATIONS OUT.txt
 *        bench_fused_floor COEFFS time REALIZATIONS ROUNDS
 * COEFFS = damping,beta,V,tip (C99 hex floats, as pagoda's /coefficients hold them: damping
 * is gamma + H); the rest of the problem is bench/eb_single_mode.cfg's, fixed here. "time"
 * prints, per round, CPU ns per realization-step of: the normals alone (the RNG floor), the
 * normals + the fused step, and the fused step alone on normals cycled from a buffer of
 * CYCLE steps (what the step costs beyond its normals). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "core/rng.h"

enum { BLOCK = 256, N_OBS = 3, NORMALS = 4, STAGES = 4, CYCLE = 16 };

/* bench/eb_single_mode.cfg */
static const double DT = 0.05, DURATION = 300.0, S0 = 1.0e-6, OMEGA_G = 9.42, ZETA_G = 0.4, BETA1 = 0.0075,
                    BETA2 = 0.015;
static const long SEED = 20191219;
static const int OUTPUT_EVERY = 10;

/* Kasdin's table as src/core/srk_tables.c holds it */
static const double A[STAGES][STAGES] = {{0, 0, 0, 0},
                                         {0.66667754298442, 0, 0, 0},
                                         {0.63493935027993, 0.00342761715422, 0, 0},
                                         {-2.32428921184321, 2.69723745129487, 0.29093673271592, 0}};
static const double B[STAGES] = {0.25001351164789, 0.67428574806272, -0.00831795169360, 0.08401868181222};
static const double Q[STAGES] = {3.99956364361748, 1.64524970733585, 1.59330355118722, 0.26330006501868};

typedef struct problem {
    double damping, beta, V, tip;
    double env[3];              /* Shinozuka-Sato beta1, beta2, e0 */
    double node[STAGES];        /* c_s = sum_j a_sj */
    double g[STAGES];           /* the noise's gain times sqrt(q_s h) */
    long n_steps;
} problem;

/* The rows the step touches are one array, rows at multiples of BLOCK from one restrict
 * base: the compiler sees they cannot overlap without a run-time check per pointer pair. */
enum { ROW_X = 0, ROW_PEAK = 4, ROW_TPEAK = ROW_PEAK + N_OBS, ROW_SQ = ROW_TPEAK + N_OBS, ROWS = ROW_SQ + N_OBS };
typedef struct block {
    double st[ROWS * BLOCK];
    double obs[N_OBS][BLOCK];
    unsigned char valid[BLOCK];
} block;
#define ROW(bk, r) ((bk)->st + (size_t)(r) * BLOCK)

static double envelope(const problem *pb, double t)
{
    return t <= 0.0 ? 0.0 : pb->env[2] * (exp(-pb->env[0] * t) - exp(-pb->env[1] * t));
}

static void setup(problem *pb, const char *coeffs)
{
    if (sscanf(coeffs, "%la,%la,%la,%la", &pb->damping, &pb->beta, &pb->V, &pb->tip) != 4) {
        fprintf(stderr, "bench_fused_floor: COEFFS must be damping,beta,V,tip\n");
        exit(1);
    }
    const double t_max = log(BETA2 / BETA1) / (BETA2 - BETA1);
    pb->env[0] = BETA1;
    pb->env[1] = BETA2;
    pb->env[2] = 1.0 / (exp(-BETA1 * t_max) - exp(-BETA2 * t_max));
    const double gain = -1.0 * sqrt(2.0 * M_PI * S0);
    for (int s = 0; s < STAGES; ++s) {
        double c = 0.0;
        for (int j = 0; j < s; ++j)
            c += A[s][j];
        pb->node[s] = c;
        pb->g[s] = gain * sqrt(Q[s] * DT);
    }
    pb->n_steps = lround(DURATION / DT);
}

/* One step of every lane: Kasdin's four stages, then the observables into the reducers. The
 * operations are the engine's, in its order (core/srk.c: each K consumed where it is made,
 * x + a_r0 K_0 + a_r1 K_1 + ... for stage r's input, the end x + b_0 K_0 + ...). */
static void fused_step(const problem *pb, double *restrict st, long step, const double *restrict z, int lanes)
{
    const double h = DT, t = (double)step * h, c = pb->damping, beta = pb->beta, V = pb->V, tipf = pb->tip;
    const double k1 = 2.0 * ZETA_G * OMEGA_G, k0 = OMEGA_G * OMEGA_G;
    double e1[STAGES], e0[STAGES];
    for (int s = 0; s < STAGES; ++s) {
        const double e = envelope(pb, t + pb->node[s] * h);
        e1[s] = e * 2.0 * ZETA_G * OMEGA_G;
        e0[s] = e * OMEGA_G * OMEGA_G;
    }
    const double g0 = pb->g[0], g1 = pb->g[1], g2 = pb->g[2], g3 = pb->g[3];
    const double a10 = A[1][0], a20 = A[2][0], a21 = A[2][1], a30 = A[3][0], a31 = A[3][1], a32 = A[3][2];
    const double b0 = B[0], b1 = B[1], b2 = B[2], b3 = B[3];
    const double tn = (double)(step + 1) * DT;
    for (int l = 0; l < lanes; ++l) {
        const double x0 = st[l], x1 = st[BLOCK + l], x2 = st[2 * BLOCK + l], x3 = st[3 * BLOCK + l];
        /* stage 0 at x */
        double a = e1[0] * x3 + e0[0] * x2;
        double K0 = x1 * h, K1 = (-c * x1 - x0 + beta * x0 * x0 * x0 - V * a) * h, K2 = x3 * h,
               K3 = (-k1 * x3 - k0 * x2) * h + g0 * z[l];
        double i10 = x0 + a10 * K0, i11 = x1 + a10 * K1, i12 = x2 + a10 * K2, i13 = x3 + a10 * K3;
        double i20 = x0 + a20 * K0, i21 = x1 + a20 * K1, i22 = x2 + a20 * K2, i23 = x3 + a20 * K3;
        double i30 = x0 + a30 * K0, i31 = x1 + a30 * K1, i32 = x2 + a30 * K2, i33 = x3 + a30 * K3;
        double n0 = x0 + b0 * K0, n1 = x1 + b0 * K1, n2 = x2 + b0 * K2, n3 = x3 + b0 * K3;
        /* stage 1 */
        a = e1[1] * i13 + e0[1] * i12;
        K0 = i11 * h;
        K1 = (-c * i11 - i10 + beta * i10 * i10 * i10 - V * a) * h;
        K2 = i13 * h;
        K3 = (-k1 * i13 - k0 * i12) * h + g1 * z[BLOCK + l];
        i20 += a21 * K0; i21 += a21 * K1; i22 += a21 * K2; i23 += a21 * K3;
        i30 += a31 * K0; i31 += a31 * K1; i32 += a31 * K2; i33 += a31 * K3;
        n0 += b1 * K0; n1 += b1 * K1; n2 += b1 * K2; n3 += b1 * K3;
        /* stage 2 */
        a = e1[2] * i23 + e0[2] * i22;
        K0 = i21 * h;
        K1 = (-c * i21 - i20 + beta * i20 * i20 * i20 - V * a) * h;
        K2 = i23 * h;
        K3 = (-k1 * i23 - k0 * i22) * h + g2 * z[2 * BLOCK + l];
        i30 += a32 * K0; i31 += a32 * K1; i32 += a32 * K2; i33 += a32 * K3;
        n0 += b2 * K0; n1 += b2 * K1; n2 += b2 * K2; n3 += b2 * K3;
        /* stage 3: the step's end */
        a = e1[3] * i33 + e0[3] * i32;
        K0 = i31 * h;
        K1 = (-c * i31 - i30 + beta * i30 * i30 * i30 - V * a) * h;
        K2 = i33 * h;
        K3 = (-k1 * i33 - k0 * i32) * h + g3 * z[3 * BLOCK + l];
        const double y0 = n0 + b3 * K0, y1 = n1 + b3 * K1;
        st[l] = y0;
        st[BLOCK + l] = y1;
        st[2 * BLOCK + l] = n2 + b3 * K2;
        st[3 * BLOCK + l] = n3 + b3 * K3;
        /* the observables theta, theta', tip into t_peak (whose slot 0 is peak) and time_rms */
        const double y2 = tipf * y0;
        const double m0 = fabs(y0), m1 = fabs(y1), m2 = fabs(y2);
        const int h0 = m0 > st[(ROW_PEAK + 0) * BLOCK + l], h1 = m1 > st[(ROW_PEAK + 1) * BLOCK + l], h2 = m2 > st[(ROW_PEAK + 2) * BLOCK + l];
        st[(ROW_TPEAK + 0) * BLOCK + l] = h0 ? tn : st[(ROW_TPEAK + 0) * BLOCK + l]; st[(ROW_PEAK + 0) * BLOCK + l] = h0 ? m0 : st[(ROW_PEAK + 0) * BLOCK + l];
        st[(ROW_TPEAK + 1) * BLOCK + l] = h1 ? tn : st[(ROW_TPEAK + 1) * BLOCK + l]; st[(ROW_PEAK + 1) * BLOCK + l] = h1 ? m1 : st[(ROW_PEAK + 1) * BLOCK + l];
        st[(ROW_TPEAK + 2) * BLOCK + l] = h2 ? tn : st[(ROW_TPEAK + 2) * BLOCK + l]; st[(ROW_PEAK + 2) * BLOCK + l] = h2 ? m2 : st[(ROW_PEAK + 2) * BLOCK + l];
        st[(ROW_SQ + 0) * BLOCK + l] += y0 * y0;
        st[(ROW_SQ + 1) * BLOCK + l] += y1 * y1;
        st[(ROW_SQ + 2) * BLOCK + l] += y2 * y2;
    }
}

static void observe(const problem *pb, block *bk, int lanes)
{
    for (int l = 0; l < lanes; ++l) {
        bk->obs[0][l] = ROW(bk, 0)[l];
        bk->obs[1][l] = ROW(bk, 1)[l];
        bk->obs[2][l] = pb->tip * ROW(bk, 0)[l];
    }
}

/* run/block.c's record: the lanes still valid, summed in lane order */
static void record(block *bk, int lanes, double *sum, double *sumsq)
{
    for (int l = 0; l < lanes; ++l)
        for (int k = 0; k < N_OBS; ++k)
            if (!isfinite(bk->obs[k][l]) || fabs(bk->obs[k][l]) > 1.0e3) /* output.divergence_bound */
                bk->valid[l] = 0;
    for (int k = 0; k < N_OBS; ++k) {
        double s = 0.0, s2 = 0.0;
        for (int l = 0; l < lanes; ++l)
            if (bk->valid[l]) {
                s += bk->obs[k][l];
                s2 += bk->obs[k][l] * bk->obs[k][l];
            }
        sum[k] += s;
        sumsq[k] += s2;
    }
}

static void start(block *bk)
{
    memset(bk, 0, sizeof *bk);
    for (int k = 0; k < N_OBS; ++k)
        for (int l = 0; l < BLOCK; ++l) {
            ROW(bk, ROW_PEAK + k)[l] = 0.0; /* |y(0)| = 0: the step-0 sample of the zero start */
            ROW(bk, ROW_TPEAK + k)[l] = 0.0;
        }
    memset(bk->valid, 1, sizeof bk->valid);
}

static double cpu_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* check: every realization's reducers and the ensemble sums per output time, as text */
static int check(const problem *pb, long realizations, const char *path)
{
    FILE *out = fopen(path, "w");
    if (!out) {
        perror(path);
        return 2;
    }
    pg_rng rng;
    pg_rng_init(&rng, (uint64_t)SEED, 0u);
    const int n_out = (int)(pb->n_steps / OUTPUT_EVERY) + 1;
    double *sum = calloc((size_t)N_OBS * n_out, sizeof *sum), *sumsq = calloc((size_t)N_OBS * n_out, sizeof *sumsq);
    double *z = malloc(sizeof(double) * NORMALS * BLOCK);
    block *bk = malloc(sizeof *bk);
    if (!sum || !sumsq || !z || !bk) {
        fprintf(stderr, "bench_fused_floor: out of memory\n");
        return 2;
    }
    for (long r0 = 0; r0 < realizations; r0 += BLOCK) {
        const int lanes = realizations - r0 < BLOCK ? (int)(realizations - r0) : BLOCK;
        start(bk);
        observe(pb, bk, lanes);
        double s[N_OBS] = {0}, s2[N_OBS] = {0};
        record(bk, lanes, s, s2);
        for (int k = 0; k < N_OBS; ++k) {
            sum[k * n_out] += s[k];
            sumsq[k * n_out] += s2[k];
        }
        for (long step = 0; step < pb->n_steps; ++step) {
            pg_rng_normals(&rng, (uint32_t)step, (uint32_t)r0, lanes, NORMALS, BLOCK, z);
            fused_step(pb, bk->st, step, z, lanes);
            if ((step + 1) % OUTPUT_EVERY == 0) {
                const int i = (int)((step + 1) / OUTPUT_EVERY);
                observe(pb, bk, lanes);
                double a[N_OBS] = {0}, a2[N_OBS] = {0};
                record(bk, lanes, a, a2);
                for (int k = 0; k < N_OBS; ++k) {
                    sum[k * n_out + i] += a[k];
                    sumsq[k * n_out + i] += a2[k];
                }
            }
        }
        for (int l = 0; l < lanes; ++l)
            for (int k = 0; k < N_OBS; ++k)
                fprintf(out, "lane %ld %d %a %a %a\n", r0 + l, k, ROW(bk, ROW_PEAK + k)[l], ROW(bk, ROW_TPEAK + k)[l],
                        sqrt(ROW(bk, ROW_SQ + k)[l] / (double)pb->n_steps));
    }
    for (int k = 0; k < N_OBS; ++k)
        for (int i = 0; i < n_out; ++i)
            fprintf(out, "sum %d %d %a %a\n", k, i, sum[k * n_out + i], sumsq[k * n_out + i]);
    fclose(out);
    free(sum); free(sumsq); free(z); free(bk);
    return 0;
}

static int compare(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* One block of BLOCK lanes over the whole grid, `realizations / BLOCK` times; the three
 * variants alternate in every round. Output steps take their records as in check. */
static int timing(const problem *pb, long realizations, int rounds)
{
    pg_rng rng;
    pg_rng_init(&rng, (uint64_t)SEED, 0u);
    double *z = malloc(sizeof(double) * NORMALS * BLOCK * CYCLE);
    block *bk = malloc(sizeof *bk);
    double *ns = malloc(sizeof(double) * 3 * (size_t)rounds);
    if (!z || !bk || !ns)
        return 2;
    const long n_blocks = realizations / BLOCK;
    const double work = (double)n_blocks * BLOCK * (double)pb->n_steps;
    double sink = 0.0;
    for (int round = 0; round < rounds; ++round)
        for (int variant = 0; variant < 3; ++variant) {
            const double t0 = cpu_now();
            for (long b = 0; b < n_blocks; ++b) {
                const uint32_t r0 = (uint32_t)(b * BLOCK);
                start(bk);
                if (variant == 2)
                    for (int c = 0; c < CYCLE; ++c)
                        pg_rng_normals(&rng, (uint32_t)c, r0, BLOCK, NORMALS, BLOCK, z + (size_t)c * NORMALS * BLOCK);
                for (long step = 0; step < pb->n_steps; ++step) {
                    const double *zs = z;
                    if (variant < 2)
                        pg_rng_normals(&rng, (uint32_t)step, r0, BLOCK, NORMALS, BLOCK, z);
                    else
                        zs = z + (size_t)(step % CYCLE) * NORMALS * BLOCK;
                    if (variant > 0) {
                        fused_step(pb, bk->st, step, zs, BLOCK);
                        if ((step + 1) % OUTPUT_EVERY == 0) {
                            double a[N_OBS] = {0}, a2[N_OBS] = {0};
                            observe(pb, bk, BLOCK);
                            record(bk, BLOCK, a, a2);
                            sink += a[0];
                        }
                    }
                }
                sink += bk->st[b % BLOCK] + z[b % BLOCK];
            }
            ns[variant * rounds + round] = (cpu_now() - t0) / work * 1e9;
            printf("round %d %s %.3f\n", round, variant == 0 ? "rng" : variant == 1 ? "rng+fused" : "fused",
                   ns[variant * rounds + round]);
        }
    for (int variant = 0; variant < 3; ++variant) {
        qsort(ns + variant * rounds, (size_t)rounds, sizeof *ns, compare);
        printf("median %s %.3f\n", variant == 0 ? "rng" : variant == 1 ? "rng+fused" : "fused",
               ns[variant * rounds + rounds / 2]);
    }
    fprintf(stderr, "(sink %g)\n", sink);
    free(z); free(bk); free(ns);
    return 0;
}

int main(int argc, char **argv)
{
    if (argc != 5 || (strcmp(argv[2], "check") != 0 && strcmp(argv[2], "time") != 0)) {
        fprintf(stderr, "usage: bench_fused_floor COEFFS check|time REALIZATIONS OUT.txt|ROUNDS\n");
        return 1;
    }
    problem pb;
    setup(&pb, argv[1]);
    const long realizations = atol(argv[3]);
    if (realizations < 1) {
        fprintf(stderr, "bench_fused_floor: REALIZATIONS must be >= 1\n");
        return 1;
    }
    if (strcmp(argv[2], "check") == 0)
        return check(&pb, realizations, argv[4]);
    const int rounds = atoi(argv[4]);
    if (rounds < 1 || rounds > 99 || realizations < BLOCK) {
        fprintf(stderr, "bench_fused_floor: ROUNDS 1..99, REALIZATIONS >= %d\n", BLOCK);
        return 1;
    }
    return timing(&pb, realizations, rounds);
}
