/* The magnetorheological damper of Spencer, Dyke, Sain & Carlson (1997), the modified
 * Bouc-Wen model with exponent n = 2 (thesis Eqs. 3.15-3.19, Table 3.4; docs/timoshenko.md
 * section 9), driven by its stroke x:
 *   f     = c1 y1' + k1 (x - x0)
 *   y1'   = (alpha z + c0 x' + k0 (x - y1)) / (c0 + c1)
 *   z'    = -gamma |r| z |z| - beta r z^2 + A r,   r = x' - y1'
 *   alpha = alpha_a + alpha_b u, c0 = c0a + c0b u, c1 = c1a + c1b u
 *   u'    = -eta (u - v)          (the stable first-order filter of the command v)
 * The force-type parameters (k0, k1, alpha_*, c0*, c1*) are Table 3.4 times MF.
 *
 * How it is integrated (a reusable scheme, the same in the model and in the tests):
 * y1 and u are smooth and go with the structure's states (their rates are given by
 * pg_mr_rates); z is stiff (|dz'/dz| ~ 2 sqrt(A (gamma + beta)) |r| = 1.2e5 s^-1 per m/s)
 * but rate-independent: dz/ds = A - (beta + gamma sgn(z ds)) z^2 along the relative stroke
 * s = x - y1, whatever the speed. So z is advanced exactly (pg_mr_z_advance, closed-form
 * Riccati solution) by an increment of s: after every step by the step's, and (timoshenko_mr's
 * damper.integration = exponential) at every stage by the stage's from the step's start,
 * so that the hysteretic force acts within the step; damper.integration = explicit holds z
 * over the step (a lag of one step, first order in the step for alpha z). No step limit
 * from the Bouc-Wen stiffness either way. */
#ifndef PG_MR_DAMPER_H
#define PG_MR_DAMPER_H

typedef struct pg_mr_params {
    double A, gamma, beta, eta, x0;             /* 1, m^-2, m^-2, 1/s, m: not scaled by MF */
    double k0, k1, alpha_a, alpha_b, c0a, c0b, c1a, c1b; /* SI, times MF */
} pg_mr_params;

/* Table 3.4 (gamma = beta = 164e4 m^-2 as printed) at MF = 1. */
extern const pg_mr_params pg_mr_table_3_4;
/* The same 1000-kN-class damper with gamma = beta = 164 m^-2 (the default of timoshenko_mr):
 * the reading of Table 3.4's source under which the hysteretic force alpha z_max is the
 * damper's rated force; docs/timoshenko.md 9 and docs/models.md 10. */
extern const pg_mr_params pg_mr_large_scale;

/* p with its force-type parameters multiplied by MF. */
pg_mr_params pg_mr_scaled(const pg_mr_params *p, double MF);

/* y1' (m/s) and the force f (N) at stroke x, rate xd, internal y1, z and filtered voltage u. */
static inline double pg_mr_force(const pg_mr_params *p, double x, double xd, double y1, double z,
                                 double u, double *y1dot)
{
    const double alpha = p->alpha_a + p->alpha_b * u, c0 = p->c0a + p->c0b * u, c1 = p->c1a + p->c1b * u;
    const double yd = (alpha * z + c0 * xd + p->k0 * (x - y1)) / (c0 + c1);
    if (y1dot)
        *y1dot = yd;
    return c1 * yd + p->k1 * (x - p->x0);
}

/* The damper's power split into a stored part and a loss (docs/models.md 10, "The
 * dissipated energy"): with r = x - y1 and U(z) = z^2/(2A) the Bouc-Wen z's elastic energy
 * along an unloading branch,
 *     f x' = d/dt [ k0 r^2/2 + k1 (x - x0)^2/2 + alpha U(z) ] + loss,
 *     loss = c0 r'^2 + c1 y1'^2 + alpha (beta + gamma sgn(r' z)) z^3 r'/A - alpha' U(z),
 * an identity of the model's equations (c1 y1' = alpha z + c0 r' + k0 r, and
 * r' - z'/A = (beta + gamma sgn(r' z)) z^2 r'/A). pg_mr_stored is the bracket, pg_mr_loss the
 * rate loss (W), given the filter's rate u' (V/s) for alpha' = alpha_b u'. */
static inline double pg_mr_stored(const pg_mr_params *p, double x, double y1, double z, double u)
{
    const double alpha = p->alpha_a + p->alpha_b * u, r = x - y1, e = x - p->x0;
    return 0.5 * (p->k0 * r * r + p->k1 * e * e + alpha * z * z / p->A);
}

static inline double pg_mr_loss(const pg_mr_params *p, double x, double xd, double y1, double z, double u,
                                double udot)
{
    const double alpha = p->alpha_a + p->alpha_b * u, c0 = p->c0a + p->c0b * u, c1 = p->c1a + p->c1b * u;
    const double yd = (alpha * z + c0 * xd + p->k0 * (x - y1)) / (c0 + c1), rd = xd - yd;
    const double sgn = rd * z > 0.0 ? 1.0 : (rd * z < 0.0 ? -1.0 : 0.0);
    return c0 * rd * rd + c1 * yd * yd + alpha * (p->beta + p->gamma * sgn) * z * z * z * rd / p->A -
           p->alpha_b * udot * 0.5 * z * z / p->A;
}

/* z after the relative stroke s = x - y1 has moved by ds (exact for n = 2). */
double pg_mr_z_advance(const pg_mr_params *p, double z, double ds);

/* The damper's viscous coefficient c0 c1/(c0 + c1) at voltage u (N s/m). */
double pg_mr_viscous(const pg_mr_params *p, double u);

/* The saturation level of z, sqrt(A/(gamma + beta)) (m). */
double pg_mr_z_max(const pg_mr_params *p);

#endif
