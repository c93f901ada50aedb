/* The MR damper (src/models/mr_damper.c) under a prescribed sinusoidal stroke
 * x = X sin(2 pi f t), integrated with the scheme the model uses: y1 and u by classical RK4
 * with z held over the step, then z advanced exactly by the step's relative stroke.
 *
 * Without arguments: the checks below. With arguments `V H [gamma_beta] [amplitude] [freq]`
 * it prints the peak |f| and the energy per cycle of the third cycle, for
 * tests/physics/test_timoshenko_mr.py to compare with the tight-tolerance integration of
 * tests/physics/timoshenko_reference.py (peak within 1 %).
 *
 * Checks: the closed-form z update against a fine RK4 integration of dz/ds through a sign
 * change of z and a reversal of the stroke; |z| <= z_max; MF is an exact force multiplier;
 * energy per cycle positive and growing with voltage; halving the step changes the peak
 * force by < 0.1 % and the energy per cycle by < 0.5 %. The power split f x' = dS/dt + loss
 * (pg_mr_stored, pg_mr_loss) at states on both branches of z, with the filter's rate, against
 * dS/dt by central differences of S along the model's rates (z' from the Bouc-Wen ODE). */
#include <stdlib.h>

#include "check.h"
#include "models/mr_damper.h"

typedef struct loop_result {
    double peak, energy, zmax;
} loop_result;

static loop_result run(const pg_mr_params *p, double X, double freq, double v, double h, int cycles)
{
    const double w = 2.0 * M_PI * freq, period = 1.0 / freq;
    const long n = (long)llround(cycles * period / h), n_last = (long)llround((cycles - 1) * period / h);
    double y1 = 0.0, z = 0.0, u = v;
    loop_result r = {0.0, 0.0, 0.0};
    double p_prev = 0.0;
    for (long i = 0; i < n; ++i) {
        const double t = i * h;
        double ky[4], ku[4], yy = y1, uu = u;
        for (int s = 0; s < 4; ++s) {
            const double ts = t + (s == 0 ? 0.0 : s == 3 ? h : 0.5 * h);
            if (s > 0) {
                const double a = s == 3 ? h : 0.5 * h;
                yy = y1 + a * ky[s - 1];
                uu = u + a * ku[s - 1];
            }
            pg_mr_force(p, X * sin(w * ts), X * w * cos(w * ts), yy, z, uu, &ky[s]);
            ku[s] = -p->eta * (uu - v);
        }
        const double s_old = X * sin(w * t) - y1;
        y1 += h / 6.0 * (ky[0] + 2 * ky[1] + 2 * ky[2] + ky[3]);
        u += h / 6.0 * (ku[0] + 2 * ku[1] + 2 * ku[2] + ku[3]);
        const double t1 = t + h, x1 = X * sin(w * t1), xd1 = X * w * cos(w * t1);
        z = pg_mr_z_advance(p, z, (x1 - y1) - s_old);
        if (fabs(z) > r.zmax)
            r.zmax = fabs(z);
        const double f = pg_mr_force(p, x1, xd1, y1, z, u, NULL), power = f * xd1;
        if (i + 1 > n_last) {
            r.peak = fmax(r.peak, fabs(f));
            r.energy += 0.5 * h * (power + p_prev);
        }
        p_prev = power;
    }
    return r;
}

/* |f x' - dS/dt - loss| relative to the largest of |f x'|, |dS/dt|, |loss|, at one state: dS/dt
 * by central differences of pg_mr_stored along (x', y1', z', u'), z' from the Bouc-Wen ODE
 * z' = -gamma |r'| z |z| - beta r' z^2 + A r' (mr_damper.h), written out here. */
static double split_residual(const pg_mr_params *p, double x, double xd, double y1, double z, double u, double udot)
{
    double yd;
    const double f = pg_mr_force(p, x, xd, y1, z, u, &yd), rd = xd - yd;
    const double zd = -p->gamma * fabs(rd) * z * fabs(z) - p->beta * rd * z * z + p->A * rd;
    const double e = 1e-6;
    const double dS = (pg_mr_stored(p, x + e * xd, y1 + e * yd, z + e * zd, u + e * udot) -
                       pg_mr_stored(p, x - e * xd, y1 - e * yd, z - e * zd, u - e * udot)) / (2.0 * e);
    const double loss = pg_mr_loss(p, x, xd, y1, z, u, udot);
    const double scale = fmax(fabs(f * xd), fmax(fabs(dS), fabs(loss)));
    return fabs(f * xd - dS - loss) / scale;
}

/* dz/ds = A - (beta + gamma sgn(z ds)) z^2 by RK4 in s with tiny steps */
static double z_fine(const pg_mr_params *p, double z, double ds)
{
    const int n = 200000;
    const double hs = ds / n, sg = ds > 0 ? 1.0 : -1.0;
    for (int i = 0; i < n; ++i) {
        double k[4], zz = z;
        for (int s = 0; s < 4; ++s) {
            if (s > 0)
                zz = z + (s == 3 ? hs : 0.5 * hs) * k[s - 1];
            /* n = 2: z' / r = A - gamma sgn(r) z |z| - beta z^2 */
            k[s] = p->A - p->gamma * sg * zz * fabs(zz) - p->beta * zz * zz;
        }
        z += hs / 6.0 * (k[0] + 2 * k[1] + 2 * k[2] + k[3]);
    }
    return z;
}

int main(int argc, char **argv)
{
    pg_mr_params p = pg_mr_table_3_4;
    if (argc >= 3) {
        const double v = atof(argv[1]), h = atof(argv[2]);
        if (argc >= 4 && atof(argv[3]) > 0)
            p.gamma = p.beta = atof(argv[3]);
        const double X = argc >= 5 ? atof(argv[4]) : 0.02, f = argc >= 6 ? atof(argv[5]) : 1.0;
        loop_result r = run(&p, X, f, v, h, 3);
        printf("%.10g %.10g %.10g\n", r.peak, r.energy, r.zmax);
        return 0;
    }
    const double zm = pg_mr_z_max(&p);
    /* the closed form against a fine integration, printed and an alternative gamma != beta */
    for (int variant = 0; variant < 3; ++variant) {
        pg_mr_params q = p;
        if (variant == 1)
            q.beta = 0.5 * q.gamma;  /* beta - gamma < 0: the tan branch */
        if (variant == 2)
            q.beta = 2.0 * q.gamma;  /* beta - gamma > 0: the tanh branch against the motion */
        const double zq = pg_mr_z_max(&q);
        const double starts[3] = {-0.9 * zq, 0.0, 0.5 * zq};
        const double incs[3] = {4e-5, -2e-5, 1e-6};
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) {
                const double exact = pg_mr_z_advance(&q, starts[a], incs[b]), fine = z_fine(&q, starts[a], incs[b]);
                CHECK(fabs(exact - fine) < 1e-9 * zq, "variant %d z0 %g ds %g: %.12g vs %.12g", variant, starts[a],
                      incs[b], exact, fine);
            }
    }
    {
        /* states of a 20 mm stroke: z on and off its loading branch, both signs of r', with the
         * filter rising and falling, on both presets and at MF = 1 and 30000 */
        const pg_mr_params sets[] = {p, pg_mr_table_3_4, pg_mr_scaled(&p, 30000.0), {.A = 1107.2, .gamma = 300.0,
                                     .beta = 100.0, .eta = 190.0, .x0 = 0.01, .k0 = 2.0, .k1 = 9.7, .alpha_a = 46.2e3,
                                     .alpha_b = 41.2e3, .c0a = 11.0e4, .c0b = 114.3e3, .c1a = 8359.2e3, .c1b = 7482.9e3}};
        double worst = 0.0;
        for (int k = 0; k < 4; ++k) {
            const double zm_k = pg_mr_z_max(&sets[k]);
            for (int a = -2; a <= 2; ++a)
                for (int b = -1; b <= 1; b += 2)
                    for (int c = -1; c <= 1; c += 2) {
                        const double z = 0.4 * a * zm_k, xd = 0.13 * b, x = 0.02 * c, y1 = 0.005;
                        const double u = 3.0, udot = -190.0 * (u - (c > 0 ? 10.0 : 0.0));
                        worst = fmax(worst, split_residual(&sets[k], x, xd, y1, z, u, udot));
                    }
        }
        CHECK(worst < 1e-6, "f x' = dS/dt + loss: worst relative residual %.2e", worst);
        printf("power split: worst relative residual %.2e\n", worst);
    }
    const double h = 1e-3;
    loop_result r0 = run(&p, 0.02, 1.0, 0.0, h, 3), r10 = run(&p, 0.02, 1.0, 10.0, h, 3);
    CHECK(r0.zmax <= zm * (1 + 1e-12) && r10.zmax <= zm * (1 + 1e-12), "z within z_max %g: %g %g", zm, r0.zmax, r10.zmax);
    CHECK(r0.zmax > 0.99 * zm, "z saturates: %g of %g", r0.zmax, zm);
    pg_mr_params big = pg_mr_scaled(&p, 9000.0);
    loop_result rb = run(&big, 0.02, 1.0, 0.0, h, 3);
    CHECK_CLOSE(rb.peak / r0.peak, 9000.0, 1e-9);
    double prev = 0.0;
    for (int k = 0; k <= 4; ++k) {
        loop_result r = run(&p, 0.02, 1.0, 2.5 * k, h, 3);
        CHECK(r.energy > prev, "energy per cycle at %g V: %g J, not above %g J", 2.5 * k, r.energy, prev);
        prev = r.energy;
    }
    for (int k = 0; k < 2; ++k) {
        const double v = k ? 10.0 : 0.0, hs = 5e-3;
        loop_result a = run(&p, 0.02, 1.0, v, hs, 3), b = run(&p, 0.02, 1.0, v, hs / 2, 3);
        CHECK(fabs(a.peak - b.peak) < 1e-3 * b.peak, "peak at %g V, h = %g vs h/2: %g vs %g", v, hs, a.peak, b.peak);
        CHECK(fabs(a.energy - b.energy) < 5e-3 * b.energy, "energy at %g V: %g vs %g", v, a.energy, b.energy);
    }
    printf("0 V: peak %.6g N, %.6g J/cycle; 10 V: peak %.6g N, %.6g J/cycle\n", r0.peak, r0.energy, r10.peak,
           r10.energy);
    return check_report("test_mr_damper");
}
