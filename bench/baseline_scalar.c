/* Baseline for BENCHMARKS.md: the single-mode outrigger problem (thesis Eq. 3.9 with the
 * Kanai-Tajimi filter and Shinozuka-Sato envelope) written the way one would write it
 * by hand: one realization at a time, state in a small array, Random123's philox4x32
 * per pair of normals and libm Box-Muller, Kasdin's SRK4 with the same table.
 * Usage: bench_baseline_scalar REALIZATIONS STEPS  -> prints realization-steps/s. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include <Random123/philox.h>

static const double A[4][4] = {{0, 0, 0, 0},
                               {0.66667754298442, 0, 0, 0},
                               {0.63493935027993, 0.00342761715422, 0, 0},
                               {-2.32428921184321, 2.69723745129487, 0.29093673271592, 0}};
static const double B[4] = {0.25001351164789, 0.67428574806272, -0.00831795169360, 0.08401868181222};
static const double Q[4] = {3.99956364361748, 1.64524970733585, 1.59330355118722, 0.26330006501868};

typedef struct { double c, beta, V, wg, zg, b1, b2, e0; } problem;

static void f(const problem *p, double t, const double *x, double *dx)
{
    double e = p->e0 * (exp(-p->b1 * t) - exp(-p->b2 * t));
    double a = e * (2 * p->zg * p->wg * x[3] + p->wg * p->wg * x[2]);
    dx[0] = x[1];
    dx[1] = -p->c * x[1] - x[0] + p->beta * x[0] * x[0] * x[0] - p->V * a;
    dx[2] = x[3];
    dx[3] = -2 * p->zg * p->wg * x[3] - p->wg * p->wg * x[2];
}

static void normals(uint32_t r, uint32_t step, double z[4])
{
    for (uint32_t pair = 0; pair < 2; ++pair) {
        philox4x32_ctr_t c = {{r, step, pair, 0}};
        philox4x32_key_t k = {{20191219u, 0}};
        philox4x32_ctr_t o = philox4x32(c, k);
        double u1 = ((double)((((uint64_t)o.v[0] << 32) | o.v[1]) >> 11) + 1.0) * 0x1.0p-53;
        double u2 = (double)((((uint64_t)o.v[2] << 32) | o.v[3]) >> 11) * 0x1.0p-53;
        double rad = sqrt(-2 * log(u1));
        z[2 * pair] = rad * cos(2 * M_PI * u2);
        z[2 * pair + 1] = rad * sin(2 * M_PI * u2);
    }
}

int main(int argc, char **argv)
{
    long R = argc > 1 ? atol(argv[1]) : 256, N = argc > 2 ? atol(argv[2]) : 6000;
    problem p = {.c = 0.05, .beta = 562.0, .V = 0.575, .wg = 9.42, .zg = 0.4, .b1 = 0.0075, .b2 = 0.015};
    double tm = log(p.b2 / p.b1) / (p.b2 - p.b1);
    p.e0 = 1 / (exp(-p.b1 * tm) - exp(-p.b2 * tm));
    const double h = 0.05, S0 = 1e-6, g = -sqrt(2 * M_PI * S0);
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    double checksum = 0;
    for (long r = 0; r < R; ++r) {
        double x[4] = {0}, peak = 0;
        for (long n = 0; n < N; ++n) {
            double z[4], k[4][4], xs[4];
            normals((uint32_t)r, (uint32_t)n, z);
            for (int s = 0; s < 4; ++s) {
                for (int i = 0; i < 4; ++i) {
                    xs[i] = x[i];
                    for (int j = 0; j < s; ++j)
                        xs[i] += A[s][j] * k[j][i];
                }
                double cs = 0;
                for (int j = 0; j < s; ++j)
                    cs += A[s][j];
                f(&p, (n + cs) * h, xs, k[s]);
                for (int i = 0; i < 4; ++i)
                    k[s][i] *= h;
                k[s][3] += g * sqrt(Q[s] * h) * z[s];
            }
            for (int i = 0; i < 4; ++i)
                for (int s = 0; s < 4; ++s)
                    x[i] += B[s] * k[s][i];
            if (fabs(x[0]) > peak)
                peak = fabs(x[0]);
        }
        checksum += peak;
    }
    clock_gettime(CLOCK_MONOTONIC, &t1);
    double sec = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    printf("%.6g realization-steps/s (%.3f s, mean peak %.6g)\n", R * (double)N / sec, sec, checksum / R);
    return 0;
}
