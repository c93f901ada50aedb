/* Euler-Bernoulli cantilever core with N viscous damped outriggers and the geometric
 * (axial-stretching) cubic nonlinearity: thesis Eq. 3.1, projected on the clamped-free
 * modes. Derivation and departures from the printed Eq. 3.9: docs/models.md.
 *
 * single_mode (Eq. 3.9, tau = omega_n t, theta = q_n/L), states [theta, theta']:
 *   theta'' + (gamma + H) theta' + theta - beta theta^3 = -V a
 * coupled (tau = omega_1 t), states [theta_1..theta_M, theta_1'..theta_M']:
 *   theta_n'' + gamma r_n theta_n' + sum_k h_nk theta_k'/M_n + r_n^2 theta_n
 *       - (kappa/M_n) (theta^T A theta) (B theta)_n = -(P_n/M_n) a,   r_n = (lambda_n/lambda_1)^2
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "modal/cantilever.h"
#include "models/model.h"

#define MMAX PG_CANTILEVER_MAX_MODES

/* What drift and observe need, prepared by setup (m->impl). */
typedef struct eb_coefficients {
    int coupled;
    int M;                    /* modes integrated: 1 in the single-mode form */
    /* single mode */
    double damping;           /* gamma + H */
    double beta, V, tip;
    /* coupled */
    double gamma;
    double rate[MMAX];        /* r_n = (lambda_n / lambda_1)^2 */
    double hM[MMAX][MMAX];    /* h_nk / M_n */
    double A[MMAX][MMAX];
    double kB[MMAX][MMAX];    /* kappa B_nk / M_n */
    double Vn[MMAX];          /* P_n / M_n */
    double tipn[MMAX];        /* L X_n(1) */
} eb_coefficients;

static const eb_coefficients *coefficients_of(const pg_model *m)
{
    return m->impl;
}

typedef struct beam {
    double L, m, E, I, S, gamma, C_d, r;
} beam;

/* The add_* helpers return 1 when the coefficient table is full (a programming error
 * that setup reports rather than dropping a coefficient). */
static int add_scalar(pg_model *m, const char *name, double v)
{
    pg_coefficient *c = pg_model_add_coefficient(m, name, 0, 0, 0);
    if (c)
        c->values[0] = v;
    return c == NULL;
}

static int add_vector(pg_model *m, const char *name, const double *v, int n)
{
    pg_coefficient *c = pg_model_add_coefficient(m, name, 1, n, 0);
    if (c)
        memcpy(c->values, v, (size_t)n * sizeof *v);
    return c == NULL;
}

static int add_matrix(pg_model *m, const char *name, const double *v, int n)
{
    pg_coefficient *c = pg_model_add_coefficient(m, name, 2, n, n);
    if (c)
        memcpy(c->values, v, (size_t)n * n * sizeof *v);
    return c == NULL;
}

static void set_obs(pg_model *m, int k, const char *name, const char *units, const char *desc)
{
    snprintf(m->obs[k].name, sizeof m->obs[k].name, "%s", name);
    snprintf(m->obs[k].units, sizeof m->obs[k].units, "%s", units);
    snprintf(m->obs[k].description, sizeof m->obs[k].description, "%s", desc);
}

/* Outrigger damping matrix h_nk = 2 C_d r^2 sum_i X_n'(xi_i) X_k'(xi_i) / (L lam_ref^2 sqrt(m E I)),
 * the dimensionless form (time tau = omega_ref t) of the damper moments' virtual work. */
static void outrigger_damping(const beam *b, const pg_point *pt, const double *lam, int M,
                              double lam_ref, double *h)
{
    const double scale = 2.0 * b->C_d * b->r * b->r / (b->L * lam_ref * lam_ref * sqrt(b->m * b->E * b->I));
    for (int n = 0; n < M; ++n)
        for (int k = 0; k < M; ++k) {
            double s = 0.0;
            for (int i = 0; i < pt->n_outriggers; ++i)
                s += pg_cantilever_shape(lam[n], 1, pt->position[i]) *
                     pg_cantilever_shape(lam[k], 1, pt->position[i]);
            h[n * M + k] = scale * s;
        }
}

static int eb_setup(const pg_params *prm, const pg_point *pt, pg_model *m, pg_error *err)
{
    const beam b = {
        .L = pg_params_number(prm, "L", 20.78), .m = pg_params_number(prm, "m", 760.0),
        .E = pg_params_number(prm, "E", 12.0e6), .I = pg_params_number(prm, "I", 0.667),
        .S = pg_params_number(prm, "S", 2.9), .gamma = pg_params_number(prm, "gamma", 0.009),
        .C_d = pg_params_number(prm, "C_d", 5000.0), .r = pg_params_number(prm, "r", 2.0),
    };
    const char *form = pg_params_string(prm, "form", "single_mode");
    const int coupled = strcmp(form, "coupled") == 0;
    const int modes = (int)pg_params_number(prm, "modes", 5);
    const int M = coupled ? modes : 1;
    const int first = coupled ? 1 : pt->mode;

    memset(m, 0, sizeof *m);
    m->type = &pg_model_eb_outrigger;
    eb_coefficients *co = pg_calloc(1, sizeof *co, err);
    if (!co)
        return err->code;
    m->impl = co;
    double lam[MMAX], mass[MMAX], part[MMAX], A[MMAX * MMAX], B[MMAX * MMAX], h[MMAX * MMAX];
    double omega[MMAX], tip[MMAX];
    for (int n = 0; n < M; ++n) {
        if (pg_cantilever_lambda(first + n, &lam[n], err))
            return err->code;
        omega[n] = lam[n] * lam[n] * sqrt(b.E * b.I / (b.m * pow(b.L, 4)));
        tip[n] = b.L * pg_cantilever_shape(lam[n], 0, 1.0);
    }
    if (pg_cantilever_integrals(M, lam, mass, part, A, B, err))
        return err->code;
    outrigger_damping(&b, pt, lam, M, lam[0], h);
    /* kappa = S L^2 / (2 I lambda_ref^4): the stretching force ES/(2L^3) (q^T A q)(B q)
     * divided by m L^2 omega_ref^2, with q = L theta */
    const double kappa = b.S * b.L * b.L / (2.0 * b.I * pow(lam[0], 4));

    m->scratch_rows = 1; /* coupled drift: the quadratic form per lane */
    m->time_scale = omega[0];
    m->accel_unit = b.L * omega[0] * omega[0];
    const pg_param *init = pg_params_find(prm, "initial");
    m->n_state = 2 * M;
    for (int i = 0; init && i < init->n && i < m->n_state; ++i)
        m->initial[i] = init->v[i];

    if (!coupled) {
        double gamma = pg_params_number(prm, "override.gamma", b.gamma);
        double H = pg_params_number(prm, "override.H", h[0] / mass[0]);
        double beta = pg_params_number(prm, "override.beta", kappa * A[0] * B[0] / mass[0]);
        double V = pg_params_number(prm, "override.V", part[0] / mass[0]);
        co->coupled = 0;
        co->M = 1;
        co->damping = gamma + H;
        co->beta = beta;
        co->V = V;
        co->tip = tip[0];
        /* fastest rate of theta'' + c theta' + theta: 1 if underdamped, else the larger
         * root (c + sqrt(c^2 - 4))/2 ~ c, so strong dampers tighten the step guard */
        const double c = gamma + H;
        m->max_rate = c > 2.0 ? 0.5 * (c + sqrt(c * c - 4.0)) : 1.0;
        if (add_scalar(m, "lambda", lam[0]) | add_scalar(m, "omega", omega[0]) |
            add_scalar(m, "gamma", gamma) | add_scalar(m, "H", H) | add_scalar(m, "beta", beta) |
            add_scalar(m, "V", V) | add_scalar(m, "tip_factor", tip[0]))
            return PG_FAIL(err, PG_ERUNTIME, "coefficient table full");
        m->n_obs = 3;
        set_obs(m, 0, "theta", "1", "modal amplitude q_n/L");
        set_obs(m, 1, "theta_dot", "1/tau", "d theta / d tau, tau = omega_n t");
        set_obs(m, 2, "tip", "m", "tip displacement L X_n(1) theta");
        return PG_OK;
    }

    const double gamma = pg_params_number(prm, "override.gamma", b.gamma);
    const double kap = pg_params_number(prm, "override.kappa", kappa);
    co->coupled = 1;
    co->M = M;
    co->gamma = gamma;
    for (int n = 0; n < M; ++n) {
        co->rate[n] = (lam[n] / lam[0]) * (lam[n] / lam[0]);
        co->Vn[n] = part[n] / mass[n];
        co->tipn[n] = tip[n];
        for (int k = 0; k < M; ++k) {
            co->hM[n][k] = h[n * M + k] / mass[n];
            co->A[n][k] = A[n * M + k];
            co->kB[n][k] = kap * B[n * M + k] / mass[n];
        }
    }
    /* the fastest natural rate, or a Gershgorin bound of the damping rows if larger */
    m->max_rate = co->rate[M - 1];
    for (int n = 0; n < M; ++n) {
        double row = gamma * co->rate[n];
        for (int k = 0; k < M; ++k)
            row += fabs(co->hM[n][k]);
        if (row > m->max_rate)
            m->max_rate = row;
    }
    if (add_vector(m, "lambda", lam, M) | add_vector(m, "omega", omega, M) |
        add_vector(m, "mass", mass, M) | add_vector(m, "participation", part, M) |
        add_matrix(m, "damping", h, M) | add_matrix(m, "A", A, M) | add_matrix(m, "B", B, M) |
        add_scalar(m, "gamma", gamma) | add_scalar(m, "kappa", kap) |
        add_vector(m, "tip_factor", tip, M))
        return PG_FAIL(err, PG_ERUNTIME, "coefficient table full");
    m->n_obs = M + 2;
    for (int n = 0; n < M; ++n) {
        char name[16], desc[64];
        snprintf(name, sizeof name, "q%d", n + 1);
        snprintf(desc, sizeof desc, "modal amplitude q_%d/L", n + 1);
        set_obs(m, n, name, "1", desc);
    }
    set_obs(m, M, "tip", "m", "tip displacement L sum_n X_n(1) theta_n");
    set_obs(m, M + 1, "tip_dot", "m/tau", "tip velocity per unit tau = omega_1 t");
    return PG_OK;
}

static void single_drift(const pg_model *m, const double *x, const double *acc, double *dx,
                         int lanes, int stride)
{
    const eb_coefficients *co = coefficients_of(m);
    const double c = co->damping, beta = co->beta, V = co->V;
    const double *restrict th = x, *restrict om = x + stride;
    double *restrict dth = dx, *restrict dom = dx + stride;
    for (int l = 0; l < lanes; ++l) {
        const double q = th[l];
        dth[l] = om[l];
        dom[l] = -c * om[l] - q + beta * q * q * q - V * acc[l];
    }
}

/* O(M^2) per lane: the cubic term factorises as (theta^T A theta)(B theta). */
static void coupled_drift(const pg_model *m, const double *x, const double *acc, double *dx,
                          double *scratch, int lanes, int stride)
{
    const eb_coefficients *co = coefficients_of(m);
    const int M = co->M;
    const double gamma = co->gamma;
    double *restrict quad = scratch;
    for (int l = 0; l < lanes; ++l)
        quad[l] = 0.0;
    for (int n = 0; n < M; ++n)
        for (int k = 0; k < M; ++k) {
            const double a = co->A[n][k];
            const double *restrict tn = x + (size_t)n * stride, *restrict tk = x + (size_t)k * stride;
            for (int l = 0; l < lanes; ++l)
                quad[l] += a * tn[l] * tk[l];
        }
    for (int n = 0; n < M; ++n) {
        const double rn = co->rate[n], Vn = co->Vn[n];
        const double *restrict tn = x + (size_t)n * stride, *restrict vn = x + (size_t)(M + n) * stride;
        double *restrict dtn = dx + (size_t)n * stride, *restrict dvn = dx + (size_t)(M + n) * stride;
        for (int l = 0; l < lanes; ++l) {
            dtn[l] = vn[l];
            dvn[l] = -gamma * rn * vn[l] - rn * rn * tn[l] - Vn * acc[l];
        }
        for (int k = 0; k < M; ++k) {
            const double hk = co->hM[n][k], bk = co->kB[n][k];
            const double *restrict tk = x + (size_t)k * stride, *restrict vk = x + (size_t)(M + k) * stride;
            for (int l = 0; l < lanes; ++l)
                dvn[l] += -hk * vk[l] + bk * quad[l] * tk[l];
        }
    }
}

static void eb_drift(const pg_model *m, double t, const double *x, const double *acc, double *dx,
                     double *scratch, int lanes, int stride)
{
    (void)t;
    if (!coefficients_of(m)->coupled)
        single_drift(m, x, acc, dx, lanes, stride);
    else
        coupled_drift(m, x, acc, dx, scratch, lanes, stride);
}

static void eb_observe(const pg_model *m, const double *x, double *obs, int lanes, int stride)
{
    const eb_coefficients *co = coefficients_of(m);
    if (!co->coupled) {
        const double tipf = co->tip;
        for (int l = 0; l < lanes; ++l) {
            obs[l] = x[l];
            obs[stride + l] = x[stride + l];
            obs[2 * stride + l] = tipf * x[l];
        }
        return;
    }
    const int M = co->M;
    double *restrict tip = obs + (size_t)M * stride, *restrict tipd = obs + (size_t)(M + 1) * stride;
    for (int l = 0; l < lanes; ++l)
        tip[l] = tipd[l] = 0.0;
    for (int n = 0; n < M; ++n) {
        const double f = co->tipn[n];
        const double *restrict tn = x + (size_t)n * stride, *restrict vn = x + (size_t)(M + n) * stride;
        double *restrict on = obs + (size_t)n * stride;
        for (int l = 0; l < lanes; ++l) {
            on[l] = tn[l];
            tip[l] += f * tn[l];
            tipd[l] += f * vn[l];
        }
    }
}

static void eb_release(pg_model *m)
{
    free(m->impl);
    m->impl = NULL;
}

const pg_model_type pg_model_eb_outrigger = {
    .name = "eb_outrigger",
    .setup = eb_setup,
    .release = eb_release,
    .drift = eb_drift,
    .observe = eb_observe,
};
