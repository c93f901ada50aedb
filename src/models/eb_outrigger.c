/* Euler-Bernoulli cantilever core with N viscous damped outriggers (thesis Eq. 3.1),
 * projected on the clamped-free modes, with a choice of cubic nonlinearity
 * (model.cubic; derivations and departures from the printed Eq. 3.9: docs/models.md):
 *
 * single_mode (tau = omega_n t, theta = q_n/L), states [theta, theta']:
 *   (1 + b theta^2) theta'' + (gamma + H) theta' + theta - beta theta^3 + b theta theta'^2 = -V a
 *   energy:       beta = -kappa A_nn^2 / M_n (hardening), b = 0
 *   strong_form:  beta = +kappa A_nn B_nn / M_n (the thesis' projection), b = 0
 *   inextensible: beta = -alpha_n = -2 C_nnnn / (lambda_n^4 M_n), b = N_nnnn / M_n
 *   none:         beta = b = 0
 * coupled (tau = omega_1 t), states [theta_1..theta_M, theta_1'..theta_M']:
 *   M_n theta_n'' + gamma r_n M_n theta_n' + sum_k h_nk theta_k' + r_n^2 M_n theta_n
 *       + f_n(theta, theta', theta'') = -P_n a,   r_n = (lambda_n/lambda_1)^2
 *   energy:       f_n = kappa (theta^T A theta) (A theta)_n
 *   strong_form:  f_n = -kappa (theta^T A theta) (B theta)_n   (not a gradient: no energy)
 *   inextensible: f_n = sum N[n,k,l,i] theta_k theta_i theta_l'' + sum N[n,k,i,j] theta_k
 *                 theta_i' theta_j' + sum Gamma[n,j,k,l] theta_j theta_k theta_l
 *                 (a state-dependent mass matrix: solved per lane by Cholesky)
 * A load f(x, t) (N/m) along the core (wind_lift) replaces the ground acceleration: it is
 * sampled at LOAD_NODES Gauss-Legendre nodes xi_g on [0, 1], whose lateral velocities the
 * model exposes, and enters mode n as (1/M_n) sum_g w_g X_n(xi_g) f_g / (m L omega_ref^2)
 * in place of -V_n a (docs/models.md 3.7). */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "modal/cantilever.h"
#include "models/eb_outrigger_lane.h"
#include "models/model.h"

#define PG_MAX_OUTRIGGERS 5
#define MMAX PG_CANTILEVER_MAX_MODES
/* Load points: 20 Gauss-Legendre nodes integrate int X_n f for f polynomial in the modal
 * velocities exactly enough for 5 modes: int X_n and int X_n X_k to round-off (the A0 and
 * A1 terms of the wind), int X_5^4 (the cubic A3 term in the fastest mode) to 4e-5;
 * 16 nodes would leave 2e-2 there, 8 nodes 0.14 in int X_5^2. */
#define LOAD_NODES 20

enum { FORM_SINGLE_MODE, FORM_COUPLED };
enum { CUBIC_ENERGY, CUBIC_STRONG_FORM, CUBIC_INEXTENSIBLE, CUBIC_NONE };
enum { PRESET_TIMBER, PRESET_THESIS };

/* Beam data of the presets: the thesis' Table 3.1 column (L, m, I, S, gamma) with its
 * printed E = 12 MPa, and the same column as timber with E = 12 GPa (docs/models.md 3.6:
 * the printed column would buckle under its own weight, m g L^3 / EI = 8.4 > 7.84). */
typedef struct beam_preset {
    double L, m, E, I, S, gamma;
} beam_preset;

static const beam_preset presets[] = {
    [PRESET_TIMBER] = {20.78, 760.0, 12.0e9, 0.667, 2.9, 0.009},
    [PRESET_THESIS] = {20.78, 760.0, 12.0e6, 0.667, 2.9, 0.009},
};

/* What drift and observe need, prepared by setup (m->impl). */
typedef struct eb_coefficients {
    int coupled, cubic, energy;
    int M;                    /* modes integrated: 1 in the single-mode form */
    /* single mode */
    double damping;           /* gamma + H */
    double beta, b_inertia, V, tip;
    /* coupled, rows multiplied back by M_n (the inextensible mass matrix couples them) */
    double gamma;
    double mass[MMAX];        /* M_n */
    double rate[MMAX];        /* r_n = (lambda_n / lambda_1)^2 */
    double h[MMAX][MMAX];     /* h_nk */
    double hM[MMAX][MMAX];    /* h_nk / M_n */
    double kK[MMAX][MMAX];    /* cubic row factor / M_n: kappa B_nk (strong form), -kappa A_nk (energy) */
    double A[MMAX][MMAX];
    double B[MMAX][MMAX];
    double kappa;
    double P[MMAX];           /* P_n */
    double tipn[MMAX];        /* L X_n(1) */
    double *N, *Gamma;        /* [M^4] inextensible tensors (NULL otherwise) */
    /* loads along the core: X_n at the nodes (velocity), w_g X_n(xi_g) / M_n (projection) */
    double shape[MMAX][LOAD_NODES];
    double proj[MMAX][LOAD_NODES];
} eb_coefficients;

static const eb_coefficients *coefficients_of(const pg_model *m)
{
    return m->impl;
}

/* The model's settings (schema below). */
typedef struct eb_params {
    int form;
    int cubic;
    int preset;
    int modes, mode;
    double positions[PG_MAX_OUTRIGGERS];
    int n_positions;
    int n_outriggers;                  /* optional cross-check of positions */
    double L, m, E, I, S, gamma, C_d, r;
    double initial[2 * MMAX];
    int n_initial;
    double ov_gamma, ov_H, ov_beta, ov_V, ov_kappa;
    int energy;                        /* add the observable `energy` */
} eb_params;

enum { S_FORM, S_CUBIC, S_PRESET, S_MODES, S_MODE, S_POSITIONS, S_N_OUTRIGGERS, S_L, S_M, S_E, S_I,
       S_S, S_GAMMA, S_C_D, S_R, S_INITIAL, S_OV_GAMMA, S_OV_H, S_OV_BETA, S_OV_V, S_OV_KAPPA,
       S_ENERGY, S_COUNT };

#define REAL(id, key, field, fl, low, def_, unit_, doc_)                                       \
    [id] = {.name = key, .kind = PG_SET_REAL, .offset = offsetof(eb_params, field), .flags = fl, \
            .lo = low, .hi = NAN, .def = def_, .unit = unit_, .doc = doc_}

static const pg_setting eb_settings[S_COUNT] = {
    [S_FORM] = {.name = "form", .kind = PG_SET_CHOICE, .offset = offsetof(eb_params, form),
                .flags = PG_GROUPING, .choices = "single_mode|coupled", .def = 0, .unit = "",
                .doc = "single_mode: one mode at a time (Eq. 3.9); coupled: Galerkin system of `modes` modes"},
    [S_CUBIC] = {.name = "cubic", .kind = PG_SET_CHOICE, .offset = offsetof(eb_params, cubic),
                 .flags = PG_GROUPING, .choices = "energy|strong_form|inextensible|none", .def = 0,
                 .unit = "", .doc = "the nonlinearity: energy-consistent stretching (default), the thesis' "
                                    "strong-form projection, the inextensible free-top beam, or linear"},
    [S_PRESET] = {.name = "preset", .kind = PG_SET_CHOICE, .offset = offsetof(eb_params, preset),
                  .flags = PG_GROUPING, .choices = "timber|thesis_table_3_1", .def = 0, .unit = "",
                  .doc = "beam data L, m, E, I, S, gamma not given: Table 3.1 with E = 12 GPa (timber), or as printed (E = 12 MPa)"},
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
    REAL(S_L, "L", L, PG_LO_OPEN | PG_UNSET, 0.0, NAN, "m", "core height (preset: 20.78, Table 3.1)"),
    REAL(S_M, "m", m, PG_LO_OPEN | PG_UNSET, 0.0, NAN, "kg/m", "mass per unit length (preset: 760, Table 3.1)"),
    REAL(S_E, "E", E, PG_LO_OPEN | PG_UNSET, 0.0, NAN, "Pa", "Young's modulus (preset: 12e9 timber, 12e6 as printed)"),
    REAL(S_I, "I", I, PG_LO_OPEN | PG_UNSET, 0.0, NAN, "m^4", "second moment of area (preset: 0.667, Table 3.1)"),
    REAL(S_S, "S", S, PG_LO_OPEN | PG_UNSET, 0.0, NAN, "m^2", "cross-section area (preset: 2.9, Table 3.1)"),
    REAL(S_GAMMA, "gamma", gamma, PG_UNSET, 0.0, NAN, "1",
         "structural damping gamma of Eq. 3.9 = 2 zeta in every mode (preset: 0.009)"),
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
         "single_mode: replaces the computed cubic stiffness coefficient beta (term -beta theta^3)"),
    REAL(S_OV_V, "override.V", ov_V, PG_UNSET, NAN, NAN, "1",
         "single_mode: replaces the computed participation V"),
    REAL(S_OV_KAPPA, "override.kappa", ov_kappa, PG_UNSET, NAN, NAN, "1",
         "coupled: replaces the computed stretching coefficient kappa"),
    [S_ENERGY] = {.name = "energy", .kind = PG_SET_BOOL, .offset = offsetof(eb_params, energy),
                  .flags = PG_NOT_SWEPT, .def = 0, .unit = "",
                  .doc = "add the observable `energy` (mechanical energy; costs about 10 % of single-mode speed)"},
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
    if (p->cubic == CUBIC_INEXTENSIBLE && (given[S_OV_KAPPA] || given[S_OV_BETA])) {
        *bad = given[S_OV_KAPPA] ? S_OV_KAPPA : S_OV_BETA;
        snprintf(msg, n, "the stretching coefficient does not apply to cubic = \"inextensible\"");
        return 1;
    }
    return 0;
}

/* The value of a setting, or the preset's / the computed one when it is not given. */
static double or_default(double given, double fallback)
{
    return isnan(given) ? fallback : given;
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

/* The beam data actually used: given values, else the preset's. */
static eb_params resolved(const eb_params *p)
{
    eb_params b = *p;
    const beam_preset *pr = &presets[p->preset];
    b.L = or_default(p->L, pr->L);
    b.m = or_default(p->m, pr->m);
    b.E = or_default(p->E, pr->E);
    b.I = or_default(p->I, pr->I);
    b.S = or_default(p->S, pr->S);
    b.gamma = or_default(p->gamma, pr->gamma);
    return b;
}

static void set_observables(pg_model *m, int coupled, int M, int energy)
{
    const unsigned energy_red = PG_REDUCE_BIT(PG_REDUCE_PEAK) | PG_REDUCE_BIT(PG_REDUCE_FINAL) |
                                PG_REDUCE_BIT(PG_REDUCE_TIME_MEAN);
    if (!coupled) {
        pg_model_set_obs(m, 0, "theta", "1", "modal amplitude q_n/L", PG_REDUCE_DEFAULT);
        pg_model_set_obs(m, 1, "theta_dot", "1/tau", "d theta / d tau, tau = omega_n t", PG_REDUCE_DEFAULT);
        pg_model_set_obs(m, 2, "tip", "m", "tip displacement L X_n(1) theta", PG_REDUCE_DEFAULT);
        if (energy)
            pg_model_set_obs(m, 3, "energy", "m L^3 omega_n^2 M_n",
                             "mechanical energy of the mode (docs/models.md 3.4)", energy_red);
        return;
    }
    for (int n = 0; n < M; ++n) {
        char name[16], desc[64];
        snprintf(name, sizeof name, "q%d", n + 1);
        snprintf(desc, sizeof desc, "modal amplitude q_%d/L", n + 1);
        pg_model_set_obs(m, n, name, "1", desc, PG_REDUCE_DEFAULT);
    }
    pg_model_set_obs(m, M, "tip", "m", "tip displacement L sum_n X_n(1) theta_n", PG_REDUCE_DEFAULT);
    pg_model_set_obs(m, M + 1, "tip_dot", "m/tau", "tip velocity per unit tau = omega_1 t", PG_REDUCE_DEFAULT);
    if (energy)
        pg_model_set_obs(m, M + 2, "energy", "m L^3 omega_1^2",
                         "mechanical energy (strong_form: its quadratic part only; docs/models.md 3.5)", energy_red);
}

/* The symmetrised curvature tensor Gamma = (2/lam_ref^4) sym(C), so V4 = Gamma theta^4 / 4. */
static void symmetrise_curvature(int M, const double *C, double lam_ref, double *Gamma)
{
    const double scale = 2.0 / pow(lam_ref, 4);
    for (int i = 0; i < M; ++i)
        for (int j = 0; j < M; ++j)
            for (int k = 0; k < M; ++k)
                for (int l = 0; l < M; ++l) {
                    const int idx[4] = {i, j, k, l};
                    double s = 0.0;
                    /* all 24 orderings of (i, j, k, l) */
                    for (int a = 0; a < 4; ++a)
                        for (int b = 0; b < 4; ++b)
                            for (int c = 0; c < 4; ++c) {
                                const int d = 6 - a - b - c;
                                if (a == b || a == c || b == c || d < 0 || d > 3 || d == a || d == b || d == c)
                                    continue;
                                s += C[((idx[a] * M + idx[b]) * M + idx[c]) * M + idx[d]];
                            }
                    Gamma[((i * M + j) * M + k) * M + l] = scale * s / 24.0;
                }
}

static int eb_setup(const void *params, pg_model *m, pg_error *err)
{
    const eb_params b = resolved(params);
    const int coupled = b.form == FORM_COUPLED;
    const int M = coupled ? b.modes : 1;
    const int first = coupled ? 1 : b.mode;

    eb_coefficients *co = pg_calloc(1, sizeof *co, err);
    if (!co)
        return err->code;
    m->impl = co;
    if (pg_model_alloc(m, 2 * M, (coupled ? M + 2 : 3) + (b.energy ? 1 : 0), 0, err) ||
        pg_model_alloc_modal(m, M, err))
        return err->code;
    m->input = PG_CHANNEL_GROUND_ACCEL;
    m->n_input = 1;
    co->cubic = b.cubic;
    co->energy = b.energy;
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
    outrigger_damping(&b, lam, M, lam[0], h);
    /* kappa = S L^2 / (2 I lambda_ref^4): the stretching force ES/(2L^3) (q^T A q)(. q)
     * divided by m L^2 omega_ref^2, with q = L theta */
    const double kappa = b.S * b.L * b.L / (2.0 * b.I * pow(lam[0], 4));
    double *C4 = NULL, *N4 = NULL;
    const size_t M4 = (size_t)M * M * M * M;
    if (b.cubic == CUBIC_INEXTENSIBLE) {
        C4 = pg_calloc(M4, sizeof(double), err);
        N4 = C4 ? pg_calloc(M4, sizeof(double), err) : NULL;
        if (!N4 || pg_cantilever_inextensible_tensors(M, lam, C4, N4, err)) {
            free(C4);
            free(N4);
            return err->code ? err->code : PG_ERUNTIME;
        }
    }

    m->scratch_rows = 1 + M; /* coupled drift: the quadratic form per lane; under a load the M modal forces */
    m->time_scale = omega[0];
    m->accel_unit = b.L * omega[0] * omega[0];
    /* a distributed load f (N/m) is read as f / (m L omega_ref^2), so that a uniform load
     * f = -m a is exactly the ground acceleration a; the exposed velocities are in L per
     * unit tau (docs/models.md 3.7) */
    double xg[LOAD_NODES], wg[LOAD_NODES];
    if (pg_cantilever_gauss_nodes(LOAD_NODES, xg, wg, err)) {
        free(C4);
        free(N4);
        return err->code;
    }
    for (int n = 0; n < M; ++n)
        for (int g = 0; g < LOAD_NODES; ++g) {
            co->shape[n][g] = pg_cantilever_shape(lam[n], 0, xg[g]);
            co->proj[n][g] = wg[g] * co->shape[n][g] / mass[n];
        }
    m->n_load = LOAD_NODES;
    m->n_expose = LOAD_NODES;
    m->load_position = pg_calloc(LOAD_NODES, sizeof(double), err);
    if (!m->load_position) {
        free(C4);
        free(N4);
        return err->code;
    }
    for (int g = 0; g < LOAD_NODES; ++g)
        m->load_position[g] = xg[g]; /* x/L of the Gauss node; length_unit is L */
    m->length_unit = b.L;
    m->load_unit = b.m * m->accel_unit;
    for (int i = 0; i < b.n_initial && i < m->n_state; ++i)
        m->initial[i] = b.initial[i];
    const double gamma = or_default(b.ov_gamma, b.gamma);
    int rc = PG_OK;

    if (!coupled) {
        const double H = or_default(b.ov_H, h[0] / mass[0]);
        double beta = 0.0, b_in = 0.0;
        switch (b.cubic) {
        case CUBIC_ENERGY: beta = -kappa * A[0] * A[0] / mass[0]; break;
        case CUBIC_STRONG_FORM: beta = kappa * A[0] * B[0] / mass[0]; break;
        case CUBIC_INEXTENSIBLE:
            beta = -2.0 * C4[0] / (pow(lam[0], 4) * mass[0]);
            b_in = N4[0] / mass[0];
            break;
        default: break;
        }
        beta = or_default(b.ov_beta, beta);
        const double V = or_default(b.ov_V, part[0] / mass[0]);
        co->coupled = 0;
        co->M = 1;
        co->damping = gamma + H;
        co->beta = beta;
        co->b_inertia = b_in;
        co->V = V;
        co->tip = tip[0];
        /* fastest rate of theta'' + c theta' + theta: 1 if underdamped, else the larger
         * root (c + sqrt(c^2 - 4))/2 ~ c, so strong dampers tighten the step guard */
        const double c = gamma + H;
        m->max_rate = c > 2.0 ? 0.5 * (c + sqrt(c * c - 4.0)) : 1.0;
        m->omega_max = 1.0;
        m->ref_period = 2.0 * M_PI;
        m->period_s[0] = 2.0 * M_PI / omega[0];
        m->damping_ratio[0] = 0.5 * c;
        if (pg_model_add_scalar(m, "lambda", lam[0], err) || pg_model_add_scalar(m, "omega", omega[0], err) ||
            pg_model_add_scalar(m, "gamma", gamma, err) || pg_model_add_scalar(m, "H", H, err) ||
            pg_model_add_scalar(m, "beta", beta, err) || pg_model_add_scalar(m, "inertia_beta", b_in, err) ||
            pg_model_add_scalar(m, "V", V, err) || pg_model_add_scalar(m, "tip_factor", tip[0], err) ||
            pg_model_add_scalar(m, "A", A[0], err) || pg_model_add_scalar(m, "mass", mass[0], err) ||
            pg_model_add_scalar(m, "height", b.L, err)) /* for drift ratios in analysis */
            rc = err->code;
        set_observables(m, 0, 1, b.energy);
        free(C4);
        free(N4);
        return rc;
    }

    const double kap = or_default(b.ov_kappa, kappa);
    co->coupled = 1;
    co->M = M;
    co->gamma = gamma;
    co->kappa = kap;
    for (int n = 0; n < M; ++n) {
        co->rate[n] = (lam[n] / lam[0]) * (lam[n] / lam[0]);
        co->mass[n] = mass[n];
        co->P[n] = part[n];
        co->tipn[n] = tip[n];
        for (int k = 0; k < M; ++k) {
            co->h[n][k] = h[n * M + k];
            co->A[n][k] = A[n * M + k];
            co->B[n][k] = B[n * M + k];
            co->hM[n][k] = h[n * M + k] / mass[n];
            co->kK[n][k] = b.cubic == CUBIC_STRONG_FORM ? kap * B[n * M + k] / mass[n]
                           : b.cubic == CUBIC_ENERGY    ? -kap * A[n * M + k] / mass[n]
                                                        : 0.0;
        }
    }
    if (b.cubic == CUBIC_INEXTENSIBLE) {
        co->N = N4;
        co->Gamma = pg_calloc(M4, sizeof(double), err);
        if (!co->Gamma) {
            free(C4);
            return err->code;
        }
        symmetrise_curvature(M, C4, lam[0], co->Gamma);
    }
    free(C4);
    /* the fastest natural rate, or a Gershgorin bound of the damping rows if larger */
    m->max_rate = co->rate[M - 1];
    m->omega_max = co->rate[M - 1];
    m->ref_period = 2.0 * M_PI / co->rate[M - 1];
    for (int n = 0; n < M; ++n) {
        double row = gamma * co->rate[n];
        for (int k = 0; k < M; ++k)
            row += fabs(co->hM[n][k]);
        if (row > m->max_rate)
            m->max_rate = row;
        m->period_s[n] = 2.0 * M_PI / omega[n];
        /* modal damping ratio from the diagonal: (gamma r_n + h_nn/M_n) / (2 r_n) */
        m->damping_ratio[n] = (gamma * co->rate[n] + co->hM[n][n]) / (2.0 * co->rate[n]);
    }
    if (pg_model_add_vector(m, "lambda", lam, M, err) || pg_model_add_vector(m, "omega", omega, M, err) ||
        pg_model_add_vector(m, "mass", mass, M, err) || pg_model_add_vector(m, "participation", part, M, err) ||
        pg_model_add_matrix(m, "damping", h, M, M, err) || pg_model_add_matrix(m, "A", A, M, M, err) ||
        pg_model_add_matrix(m, "B", B, M, M, err) || pg_model_add_scalar(m, "gamma", gamma, err) ||
        pg_model_add_scalar(m, "kappa", kap, err) || pg_model_add_vector(m, "tip_factor", tip, M, err) ||
        pg_model_add_scalar(m, "height", b.L, err)) /* for drift ratios in analysis */
        return err->code;
    set_observables(m, 1, M, b.energy);
    return PG_OK;
}

/* acc: the ground acceleration; or, when load is not NULL, the modal load (one row) that
 * replaces -V acc. The ground-motion loops are kept as they were, so that its results stay
 * bitwise the same. */
static void single_drift(const pg_model *m, const double *x, const double *acc, const double *load,
                         double *dx, int lanes, int stride)
{
    const eb_coefficients *co = coefficients_of(m);
    const double c = co->damping, beta = co->beta, V = co->V;
    const double *restrict th = x, *restrict om = x + stride;
    double *restrict dth = dx, *restrict dom = dx + stride;
    if (co->b_inertia != 0.0) {
        /* (1 + b theta^2) theta'' = -c theta' - theta + beta theta^3 - b theta theta'^2 - V a */
        const double bi = co->b_inertia;
        for (int l = 0; load && l < lanes; ++l) {
            const double q = th[l], v = om[l];
            dth[l] = v;
            dom[l] = (-c * v - q + beta * q * q * q - bi * q * v * v + load[l]) / (1.0 + bi * q * q);
        }
        for (int l = 0; !load && l < lanes; ++l) {
            const double q = th[l], v = om[l];
            dth[l] = v;
            dom[l] = (-c * v - q + beta * q * q * q - bi * q * v * v - V * acc[l]) / (1.0 + bi * q * q);
        }
        return;
    }
    if (load) {
        for (int l = 0; l < lanes; ++l) {
            const double q = th[l];
            dth[l] = om[l];
            dom[l] = -c * om[l] - q + beta * q * q * q + load[l];
        }
        return;
    }
    for (int l = 0; l < lanes; ++l) {
        const double q = th[l];
        dth[l] = om[l];
        dom[l] = -c * om[l] - q + beta * q * q * q - V * acc[l];
    }
}

/* The linear part and the stretching forms, O(M^2) per lane: the cubic term factorises as
 * (theta^T A theta)(K theta)_n with K = -B (strong form) or A (energy form). */
static void coupled_drift(const pg_model *m, const double *x, const double *acc, const double *load,
                          double *dx, double *scratch, int lanes, int stride)
{
    const eb_coefficients *co = coefficients_of(m);
    const int M = co->M;
    const double gamma = co->gamma;
    const int stretching = co->cubic == CUBIC_ENERGY || co->cubic == CUBIC_STRONG_FORM;
    double *restrict quad = scratch;
    for (int l = 0; l < lanes; ++l)
        quad[l] = 0.0;
    for (int n = 0; stretching && n < M; ++n)
        for (int k = 0; k < M; ++k) {
            const double a = co->A[n][k];
            const double *restrict tn = x + (size_t)n * stride, *restrict tk = x + (size_t)k * stride;
            for (int l = 0; l < lanes; ++l)
                quad[l] += a * tn[l] * tk[l];
        }
    for (int n = 0; n < M; ++n) {
        const double rn = co->rate[n], Vn = co->P[n] / co->mass[n];
        const double *restrict tn = x + (size_t)n * stride, *restrict vn = x + (size_t)(M + n) * stride;
        double *restrict dtn = dx + (size_t)n * stride, *restrict dvn = dx + (size_t)(M + n) * stride;
        if (load) {
            const double *restrict gn = load + (size_t)n * stride;
            for (int l = 0; l < lanes; ++l) {
                dtn[l] = vn[l];
                dvn[l] = -gamma * rn * vn[l] - rn * rn * tn[l] + gn[l];
            }
        } else {
            for (int l = 0; l < lanes; ++l) {
                dtn[l] = vn[l];
                dvn[l] = -gamma * rn * vn[l] - rn * rn * tn[l] - Vn * acc[l];
            }
        }
        for (int k = 0; k < M; ++k) {
            const double hk = co->hM[n][k], kk = co->kK[n][k];
            const double *restrict tk = x + (size_t)k * stride, *restrict vk = x + (size_t)(M + k) * stride;
            for (int l = 0; l < lanes; ++l)
                dvn[l] += -hk * vk[l] + kk * quad[l] * tk[l];
        }
    }
}

/* Solve the SPD system a x = y in place (n <= MMAX) by Cholesky; a is overwritten. */
static void cholesky_solve(int n, double a[MMAX][MMAX], double *y)
{
    for (int j = 0; j < n; ++j) {
        double d = a[j][j];
        for (int k = 0; k < j; ++k)
            d -= a[j][k] * a[j][k];
        a[j][j] = sqrt(d);
        for (int i = j + 1; i < n; ++i) {
            double s = a[i][j];
            for (int k = 0; k < j; ++k)
                s -= a[i][k] * a[j][k];
            a[i][j] = s / a[j][j];
        }
    }
    for (int i = 0; i < n; ++i) {
        double s = y[i];
        for (int k = 0; k < i; ++k)
            s -= a[i][k] * y[k];
        y[i] = s / a[i][i];
    }
    for (int i = n - 1; i >= 0; --i) {
        double s = y[i];
        for (int k = i + 1; k < n; ++k)
            s -= a[k][i] * y[k];
        y[i] = s / a[i][i];
    }
}

/* The mass matrix diag(M) + A(theta), A_nl = sum_ki N[n,k,l,i] theta_k theta_i, and the
 * right-hand side of the inextensible coupled form for one lane. */
static void inextensible_system(const eb_coefficients *co, const double *th, const double *v, double a,
                                const double *load, double mat[MMAX][MMAX], double *rhs)
{
    const int M = co->M;
    const double *N = co->N, *G = co->Gamma;
    for (int n = 0; n < M; ++n) {
        /* the rows are multiplied by M_n: the modal load g_n (per unit M_n) enters as M_n g_n */
        double r = load ? -co->rate[n] * co->rate[n] * co->mass[n] * th[n] -
                              co->gamma * co->rate[n] * co->mass[n] * v[n] + co->mass[n] * load[n]
                        : -co->rate[n] * co->rate[n] * co->mass[n] * th[n] -
                              co->gamma * co->rate[n] * co->mass[n] * v[n] - co->P[n] * a;
        for (int k = 0; k < M; ++k)
            r -= co->h[n][k] * v[k];
        for (int l = 0; l < M; ++l)
            mat[n][l] = n == l ? co->mass[n] : 0.0;
        for (int k = 0; k < M; ++k)
            for (int i = 0; i < M; ++i) {
                const double tki = th[k] * th[i];
                const double *Nnk = N + ((size_t)(n * M + k) * M) * M; /* N[n][k][.][.] */
                double vel = 0.0;
                for (int j = 0; j < M; ++j)
                    vel += Nnk[i * M + j] * v[j];
                r -= th[k] * v[i] * vel;                 /* sum_ij N[n,k,i,j] th_k v_i v_j */
                for (int l = 0; l < M; ++l)
                    mat[n][l] += Nnk[l * M + i] * tki;   /* N[n,k,l,i] th_k th_i */
                double cub = 0.0;
                const double *Gnk = G + ((size_t)(n * M + k) * M) * M;
                for (int l = 0; l < M; ++l)
                    cub += Gnk[i * M + l] * th[l];
                r -= tki * cub;                          /* sum_jkl Gamma[n,j,k,l] th_j th_k th_l */
            }
        rhs[n] = r;
    }
}

static void inextensible_drift(const pg_model *m, const double *x, const double *acc, const double *load,
                               double *dx, int lanes, int stride)
{
    const eb_coefficients *co = coefficients_of(m);
    const int M = co->M;
    for (int l = 0; l < lanes; ++l) {
        double th[MMAX], v[MMAX], mat[MMAX][MMAX], rhs[MMAX], gl[MMAX];
        for (int n = 0; n < M; ++n) {
            th[n] = x[(size_t)n * stride + l];
            v[n] = x[(size_t)(M + n) * stride + l];
            gl[n] = load ? load[(size_t)n * stride + l] : 0.0;
        }
        inextensible_system(co, th, v, load ? 0.0 : acc[l], load ? gl : NULL, mat, rhs);
        cholesky_solve(M, mat, rhs);
        for (int n = 0; n < M; ++n) {
            dx[(size_t)n * stride + l] = v[n];
            dx[(size_t)(M + n) * stride + l] = rhs[n];
        }
    }
}

/* The modal loads g_n = sum_g w_g X_n(xi_g) f_g / M_n, M rows, from the LOAD_NODES rows of f. */
static void project_load(const eb_coefficients *co, const double *f, double *g, int lanes, int stride)
{
    for (int n = 0; n < co->M; ++n) {
        double *restrict gn = g + (size_t)n * stride;
        for (int l = 0; l < lanes; ++l)
            gn[l] = 0.0;
        for (int k = 0; k < LOAD_NODES; ++k) {
            const double c = co->proj[n][k];
            const double *restrict fk = f + (size_t)k * stride;
            for (int l = 0; l < lanes; ++l)
                gn[l] += c * fk[l];
        }
    }
}

static void eb_drift(const pg_model *m, double t, const double *x, const double *aux,
                     const double *input, double *dx, double *scratch, int lanes, int stride)
{
    (void)t;
    (void)aux;
    const eb_coefficients *co = coefficients_of(m);
    /* under a load the input is the load density at the nodes; scratch row 0 stays the
     * coupled drift's, rows 1..M take the modal loads */
    double *load = NULL;
    if (m->input == PG_CHANNEL_LOAD) {
        load = scratch + stride;
        project_load(co, input, load, lanes, stride);
    }
    if (!co->coupled)
        single_drift(m, x, input, load, dx, lanes, stride);
    else if (co->cubic == CUBIC_INEXTENSIBLE)
        inextensible_drift(m, x, input, load, dx, lanes, stride);
    else
        coupled_drift(m, x, input, load, dx, scratch, lanes, stride);
}

extern const pg_model_type pg_model_eb_outrigger;

int pg_eb_single_lane_of(const pg_model *m, pg_eb_single_lane *k)
{
    if (m->type != &pg_model_eb_outrigger || m->input != PG_CHANNEL_GROUND_ACCEL)
        return 0;
    const eb_coefficients *co = coefficients_of(m);
    if (co->coupled || co->b_inertia != 0.0)
        return 0;
    *k = (pg_eb_single_lane){.damping = co->damping, .beta = co->beta, .V = co->V, .tip = co->tip};
    return 1;
}

int pg_eb_coupled_lane_of(const pg_model *m, int M, pg_eb_coupled_lane *k)
{
    if (m->type != &pg_model_eb_outrigger || m->input != PG_CHANNEL_GROUND_ACCEL || M > PG_EB_LANE_MAX_MODES)
        return 0;
    const eb_coefficients *co = coefficients_of(m);
    /* with the energy observable the model has one more than the lane form observes: the
     * fused stepper then leaves the observables to eb_observe (run/fused.c) */
    if (!co->coupled || co->M != M || co->cubic == CUBIC_INEXTENSIBLE)
        return 0;
    memset(k, 0, sizeof *k);
    k->stretching = co->cubic == CUBIC_ENERGY || co->cubic == CUBIC_STRONG_FORM;
    k->gamma = co->gamma;
    for (int n = 0; n < M; ++n) {
        k->rate[n] = co->rate[n];
        k->V[n] = co->P[n] / co->mass[n];   /* as coupled_drift divides */
        k->tipn[n] = co->tipn[n];
        for (int j = 0; j < M; ++j) {
            k->hM[n][j] = co->hM[n][j];
            k->kK[n][j] = co->kK[n][j];
            k->A[n][j] = co->A[n][j];
        }
    }
    return 1;
}

/* The lateral velocity at each load point, sum_n X_n(xi_g) theta_n' (L per unit tau). */
static void eb_expose(const pg_model *m, const double *x, double *out, int lanes, int stride)
{
    const eb_coefficients *co = coefficients_of(m);
    const int M = co->M;
    for (int k = 0; k < LOAD_NODES; ++k) {
        double *restrict o = out + (size_t)k * stride;
        for (int l = 0; l < lanes; ++l)
            o[l] = 0.0;
        for (int n = 0; n < M; ++n) {
            const double c = co->shape[n][k];
            const double *restrict vn = x + (size_t)(M + n) * stride;
            for (int l = 0; l < lanes; ++l)
                o[l] += c * vn[l];
        }
    }
}

/* The mechanical energy of one coupled lane (docs/models.md 3.5). */
static double coupled_energy(const eb_coefficients *co, const double *th, const double *v)
{
    const int M = co->M;
    double e = 0.0, quad = 0.0;
    for (int n = 0; n < M; ++n)
        e += 0.5 * co->mass[n] * (v[n] * v[n] + co->rate[n] * co->rate[n] * th[n] * th[n]);
    if (co->cubic == CUBIC_ENERGY) {
        for (int n = 0; n < M; ++n)
            for (int k = 0; k < M; ++k)
                quad += co->A[n][k] * th[n] * th[k];
        e += 0.25 * co->kappa * quad * quad;
    } else if (co->cubic == CUBIC_INEXTENSIBLE) {
        const double *N = co->N, *G = co->Gamma;
        for (int i = 0; i < M; ++i)
            for (int j = 0; j < M; ++j)
                for (int k = 0; k < M; ++k)
                    for (int l = 0; l < M; ++l) {
                        const size_t at = ((size_t)(i * M + j) * M + k) * M + l;
                        e += 0.5 * N[at] * th[i] * v[j] * th[k] * v[l] + 0.25 * G[at] * th[i] * th[j] * th[k] * th[l];
                    }
    }
    return e;
}

static void eb_observe(const pg_model *m, const double *x, const double *aux, double *obs, int lanes,
                       int stride)
{
    (void)aux;
    const eb_coefficients *co = coefficients_of(m);
    if (!co->coupled) {
        const double tipf = co->tip, beta = co->beta, bi = co->b_inertia;
        for (int l = 0; l < lanes; ++l) {
            obs[l] = x[l];
            obs[stride + l] = x[stride + l];
            obs[2 * stride + l] = tipf * x[l];
        }
        for (int l = 0; co->energy && l < lanes; ++l) {
            const double q = x[l], v = x[stride + l];
            obs[3 * stride + l] = 0.5 * (1.0 + bi * q * q) * v * v + 0.5 * q * q - 0.25 * beta * q * q * q * q;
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
    if (!co->energy)
        return;
    double *restrict energy = obs + (size_t)(M + 2) * stride;
    if (co->cubic == CUBIC_INEXTENSIBLE) {
        for (int l = 0; l < lanes; ++l) {
            double th[MMAX], v[MMAX];
            for (int n = 0; n < M; ++n) {
                th[n] = x[(size_t)n * stride + l];
                v[n] = x[(size_t)(M + n) * stride + l];
            }
            energy[l] = coupled_energy(co, th, v);
        }
        return;
    }
    /* the stretching forms, lane-vectorised: E2 (+ kappa (theta^T A theta)^2 / 4) */
    for (int l = 0; l < lanes; ++l)
        energy[l] = 0.0;
    for (int n = 0; n < M; ++n) {
        const double hm = 0.5 * co->mass[n], k = hm * co->rate[n] * co->rate[n];
        const double *restrict tn = x + (size_t)n * stride, *restrict vn = x + (size_t)(M + n) * stride;
        for (int l = 0; l < lanes; ++l)
            energy[l] += hm * vn[l] * vn[l] + k * tn[l] * tn[l];
    }
    if (co->cubic != CUBIC_ENERGY)
        return;
    const double qk = 0.25 * co->kappa;
    for (int l = 0; l < lanes; ++l) {
        double quad = 0.0;
        for (int n = 0; n < M; ++n)
            for (int k = 0; k < M; ++k)
                quad += co->A[n][k] * x[(size_t)n * stride + l] * x[(size_t)k * stride + l];
        energy[l] += qk * quad * quad;
    }
}

static void eb_release(pg_model *m)
{
    eb_coefficients *co = m->impl;
    if (co) {
        free(co->N);
        free(co->Gamma);
    }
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
    .expose = eb_expose,
};
