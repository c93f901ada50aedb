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

#define PG_MAX_OUTRIGGERS 5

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

/* The model's settings (schema below). */
typedef struct eb_params {
    int form;                          /* 0 single_mode, 1 coupled */
    int modes, mode;
    double positions[PG_MAX_OUTRIGGERS];
    int n_positions;
    int n_outriggers;                  /* optional cross-check of positions */
    double L, m, E, I, S, gamma, C_d, r;
    double initial[2 * MMAX];
    int n_initial;
    double ov_gamma, ov_H, ov_beta, ov_V, ov_kappa;
} eb_params;

enum { FORM_SINGLE_MODE, FORM_COUPLED };

enum { S_FORM, S_MODES, S_MODE, S_POSITIONS, S_N_OUTRIGGERS, S_L, S_M, S_E, S_I, S_S, S_GAMMA,
       S_C_D, S_R, S_INITIAL, S_OV_GAMMA, S_OV_H, S_OV_BETA, S_OV_V, S_OV_KAPPA, S_COUNT };

#define REAL(id, key, field, fl, low, def_, unit_, doc_)                                       \
    [id] = {.name = key, .kind = PG_SET_REAL, .offset = offsetof(eb_params, field), .flags = fl, \
            .lo = low, .hi = NAN, .def = def_, .unit = unit_, .doc = doc_}

static const pg_setting eb_settings[S_COUNT] = {
    [S_FORM] = {.name = "form", .kind = PG_SET_CHOICE, .offset = offsetof(eb_params, form),
                .flags = PG_GROUPING, .choices = "single_mode|coupled", .def = 0, .unit = "",
                .doc = "single_mode: Eq. 3.9 for one mode at a time; coupled: Galerkin system of `modes` modes"},
    [S_MODES] = {.name = "modes", .kind = PG_SET_INT, .offset = offsetof(eb_params, modes),
                 .flags = PG_GROUPING, .lo = 1, .hi = MMAX, .def = 5, .unit = "1",
                 .doc = "modes available (single_mode) or integrated together (coupled)"},
    [S_MODE] = {.name = "mode", .kind = PG_SET_INT, .offset = offsetof(eb_params, mode),
                .flags = PG_GROUPING, .lo = 1, .hi = MMAX, .def = 1, .unit = "1",
                .doc = "the mode analysed in the single_mode form (1..modes)"},
    [S_POSITIONS] = {.name = "positions", .kind = PG_SET_REALS, .offset = offsetof(eb_params, positions),
                     .count_offset = offsetof(eb_params, n_positions), .max_count = PG_MAX_OUTRIGGERS,
                     .flags = PG_LO_OPEN, .lo = 0.0, .hi = 1.0, .unit = "x/L",
                     .doc = "outrigger levels x_i/L in (0, 1], 1 to 5 of them (a sweep value may be one number)"},
    [S_N_OUTRIGGERS] = {.name = "n_outriggers", .kind = PG_SET_INT, .offset = offsetof(eb_params, n_outriggers),
                        .lo = 1, .hi = PG_MAX_OUTRIGGERS, .def = 0, .unit = "1",
                        .doc = "optional: the number of outriggers, checked against every point's positions"},
    REAL(S_L, "L", L, PG_LO_OPEN, 0.0, 20.78, "m", "core height (thesis Table 3.1)"),
    REAL(S_M, "m", m, PG_LO_OPEN, 0.0, 760.0, "kg/m", "mass per unit length (Table 3.1)"),
    REAL(S_E, "E", E, PG_LO_OPEN, 0.0, 12.0e6, "Pa", "Young's modulus (Table 3.1 prints 12 MPa)"),
    REAL(S_I, "I", I, PG_LO_OPEN, 0.0, 0.667, "m^4", "second moment of area (Table 3.1)"),
    REAL(S_S, "S", S, PG_LO_OPEN, 0.0, 2.9, "m^2", "cross-section area (Table 3.1)"),
    REAL(S_GAMMA, "gamma", gamma, 0, 0.0, 0.009, "1", "structural damping gamma of Eq. 3.9 (2 zeta_n)"),
    REAL(S_C_D, "C_d", C_d, 0, 0.0, 5000.0, "N s/m", "damper coefficient of each outrigger damper"),
    REAL(S_R, "r", r, PG_LO_OPEN, 0.0, 2.0, "m", "damper arm: distance of the dampers from the core axis"),
    [S_INITIAL] = {.name = "initial", .kind = PG_SET_REALS, .offset = offsetof(eb_params, initial),
                   .count_offset = offsetof(eb_params, n_initial), .max_count = 2 * MMAX,
                   .flags = PG_NOT_SWEPT, .lo = NAN, .hi = NAN, .unit = "1",
                   .doc = "initial state: theta, theta_dot (single_mode) or theta_1..theta_M then their rates (coupled)"},
    REAL(S_OV_GAMMA, "override.gamma", ov_gamma, PG_UNSET, 0.0, NAN, "1",
         "replaces gamma (structural damping)"),
    REAL(S_OV_H, "override.H", ov_H, PG_UNSET, 0.0, NAN, "1",
         "single_mode: replaces the computed outrigger damping H"),
    REAL(S_OV_BETA, "override.beta", ov_beta, PG_UNSET, NAN, NAN, "1",
         "single_mode: replaces the computed cubic coefficient beta"),
    REAL(S_OV_V, "override.V", ov_V, PG_UNSET, NAN, NAN, "1",
         "single_mode: replaces the computed participation V"),
    REAL(S_OV_KAPPA, "override.kappa", ov_kappa, PG_UNSET, NAN, NAN, "1",
         "coupled: replaces the computed stretching coefficient kappa"),
};

static int eb_check(const void *params, const unsigned char *given, int *bad, char *msg, size_t n)
{
    const eb_params *p = params;
    const int coupled = p->form == FORM_COUPLED;
    if (p->n_positions < 1) {
        *bad = S_POSITIONS;
        snprintf(msg, n, "sweep.position, sweep.positions or model.positions must give the outrigger positions");
        return 1;
    }
    if (given[S_N_OUTRIGGERS] && p->n_outriggers != p->n_positions) {
        *bad = S_N_OUTRIGGERS;
        snprintf(msg, n, "N = %d, but a design point has %d outrigger position%s", p->n_outriggers,
                 p->n_positions, p->n_positions == 1 ? "" : "s");
        return 1;
    }
    if (!coupled && p->mode > p->modes) {
        *bad = S_MODE;
        snprintf(msg, n, "mode %d is outside 1..model.modes = %d", p->mode, p->modes);
        return 1;
    }
    if (coupled && given[S_MODE]) {
        *bad = S_MODE;
        snprintf(msg, n, "a mode sweep needs model.form = \"single_mode\"");
        return 1;
    }
    const int n_state = coupled ? 2 * p->modes : 2;
    if (given[S_INITIAL] && p->n_initial != n_state) {
        *bad = S_INITIAL;
        snprintf(msg, n, "needs %d values (%s) for form = \"%s\", got %d", n_state,
                 coupled ? "theta_1..theta_M, then their rates" : "theta, theta_dot",
                 coupled ? "coupled" : "single_mode", p->n_initial);
        return 1;
    }
    static const int single_only[] = {S_OV_H, S_OV_BETA, S_OV_V};
    for (int i = 0; i < 3; ++i)
        if (coupled && given[single_only[i]]) {
            *bad = single_only[i];
            snprintf(msg, n, "unknown setting for form = \"coupled\" (allowed here: gamma, kappa)");
            return 1;
        }
    if (!coupled && given[S_OV_KAPPA]) {
        *bad = S_OV_KAPPA;
        snprintf(msg, n, "unknown setting for form = \"single_mode\" (allowed here: gamma, H, beta, V)");
        return 1;
    }
    return 0;
}

/* The value of an override, or the computed one when it is not given. */
static double or_computed(double override, double computed)
{
    return isnan(override) ? computed : override;
}

/* Outrigger damping matrix h_nk = 2 C_d r^2 sum_i X_n'(xi_i) X_k'(xi_i) / (L lam_ref^2 sqrt(m E I)),
 * the dimensionless form (time tau = omega_ref t) of the damper moments' virtual work. */
static void outrigger_damping(const eb_params *b, const double *lam, int M, double lam_ref, double *h)
{
    const double scale = 2.0 * b->C_d * b->r * b->r / (b->L * lam_ref * lam_ref * sqrt(b->m * b->E * b->I));
    for (int n = 0; n < M; ++n)
        for (int k = 0; k < M; ++k) {
            double s = 0.0;
            for (int i = 0; i < b->n_positions; ++i)
                s += pg_cantilever_shape(lam[n], 1, b->positions[i]) *
                     pg_cantilever_shape(lam[k], 1, b->positions[i]);
            h[n * M + k] = scale * s;
        }
}

static int eb_setup(const void *params, pg_model *m, pg_error *err)
{
    const eb_params *b = params;
    const int coupled = b->form == FORM_COUPLED;
    const int M = coupled ? b->modes : 1;
    const int first = coupled ? 1 : b->mode;

    eb_coefficients *co = pg_calloc(1, sizeof *co, err);
    if (!co)
        return err->code;
    m->impl = co;
    if (pg_model_alloc(m, 2 * M, coupled ? M + 2 : 3, 0, err))
        return err->code;
    m->input = PG_CHANNEL_GROUND_ACCEL;
    m->n_input = 1;
    double lam[MMAX], mass[MMAX], part[MMAX], A[MMAX * MMAX], B[MMAX * MMAX], h[MMAX * MMAX];
    double omega[MMAX], tip[MMAX];
    for (int n = 0; n < M; ++n) {
        if (pg_cantilever_lambda(first + n, &lam[n], err))
            return err->code;
        omega[n] = lam[n] * lam[n] * sqrt(b->E * b->I / (b->m * pow(b->L, 4)));
        tip[n] = b->L * pg_cantilever_shape(lam[n], 0, 1.0);
    }
    if (pg_cantilever_integrals(M, lam, mass, part, A, B, err))
        return err->code;
    outrigger_damping(b, lam, M, lam[0], h);
    /* kappa = S L^2 / (2 I lambda_ref^4): the stretching force ES/(2L^3) (q^T A q)(B q)
     * divided by m L^2 omega_ref^2, with q = L theta */
    const double kappa = b->S * b->L * b->L / (2.0 * b->I * pow(lam[0], 4));

    m->scratch_rows = 1; /* coupled drift: the quadratic form per lane */
    m->time_scale = omega[0];
    m->accel_unit = b->L * omega[0] * omega[0];
    for (int i = 0; i < b->n_initial && i < m->n_state; ++i)
        m->initial[i] = b->initial[i];

    const double gamma = or_computed(b->ov_gamma, b->gamma);
    if (!coupled) {
        double H = or_computed(b->ov_H, h[0] / mass[0]);
        double beta = or_computed(b->ov_beta, kappa * A[0] * B[0] / mass[0]);
        double V = or_computed(b->ov_V, part[0] / mass[0]);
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
        if (pg_model_add_scalar(m, "lambda", lam[0], err) || pg_model_add_scalar(m, "omega", omega[0], err) ||
            pg_model_add_scalar(m, "gamma", gamma, err) || pg_model_add_scalar(m, "H", H, err) ||
            pg_model_add_scalar(m, "beta", beta, err) || pg_model_add_scalar(m, "V", V, err) ||
            pg_model_add_scalar(m, "tip_factor", tip[0], err))
            return err->code;
        pg_model_set_obs(m, 0, "theta", "1", "modal amplitude q_n/L", PG_REDUCE_DEFAULT);
        pg_model_set_obs(m, 1, "theta_dot", "1/tau", "d theta / d tau, tau = omega_n t", PG_REDUCE_DEFAULT);
        pg_model_set_obs(m, 2, "tip", "m", "tip displacement L X_n(1) theta", PG_REDUCE_DEFAULT);
        return PG_OK;
    }

    const double kap = or_computed(b->ov_kappa, kappa);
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
    if (pg_model_add_vector(m, "lambda", lam, M, err) || pg_model_add_vector(m, "omega", omega, M, err) ||
        pg_model_add_vector(m, "mass", mass, M, err) || pg_model_add_vector(m, "participation", part, M, err) ||
        pg_model_add_matrix(m, "damping", h, M, M, err) || pg_model_add_matrix(m, "A", A, M, M, err) ||
        pg_model_add_matrix(m, "B", B, M, M, err) || pg_model_add_scalar(m, "gamma", gamma, err) ||
        pg_model_add_scalar(m, "kappa", kap, err) || pg_model_add_vector(m, "tip_factor", tip, M, err))
        return err->code;
    for (int n = 0; n < M; ++n) {
        char name[16], desc[64];
        snprintf(name, sizeof name, "q%d", n + 1);
        snprintf(desc, sizeof desc, "modal amplitude q_%d/L", n + 1);
        pg_model_set_obs(m, n, name, "1", desc, PG_REDUCE_DEFAULT);
    }
    pg_model_set_obs(m, M, "tip", "m", "tip displacement L sum_n X_n(1) theta_n", PG_REDUCE_DEFAULT);
    pg_model_set_obs(m, M + 1, "tip_dot", "m/tau", "tip velocity per unit tau = omega_1 t", PG_REDUCE_DEFAULT);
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

static void eb_drift(const pg_model *m, double t, const double *x, const double *aux,
                     const double *acc, double *dx, double *scratch, int lanes, int stride)
{
    (void)t;
    (void)aux;
    if (!coefficients_of(m)->coupled)
        single_drift(m, x, acc, dx, lanes, stride);
    else
        coupled_drift(m, x, acc, dx, scratch, lanes, stride);
}

static void eb_observe(const pg_model *m, const double *x, const double *aux, double *obs, int lanes,
                       int stride)
{
    (void)aux;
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
    .schema = {.name = "eb_outrigger",
               .doc = "Euler-Bernoulli cantilever core with N viscous damped outriggers (thesis Eq. 3.1)",
               .settings = eb_settings, .n_settings = S_COUNT, .params_size = sizeof(eb_params),
               .check = eb_check},
    .sweep_aliases = (const char *const[]){"position", "positions", NULL},
    .setup = eb_setup,
    .release = eb_release,
    .drift = eb_drift,
    .observe = eb_observe,
};
