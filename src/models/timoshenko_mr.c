/* Timoshenko core with one rigid outrigger carrying two vertical MR dampers (thesis
 * section 3.3, Ndemanou et al. 2017), with semi-active control. Derivation and every
 * departure from the printed equations: docs/timoshenko.md; what is implemented:
 * docs/models.md section 9.
 *
 * Two-field Galerkin projection on the clamped-free modes (Phi_j, Psi_j) of the core
 * (src/modal/timoshenko.c), time tau = t/T, T = L sqrt(rho/(k_s G)):
 *   chi_j'' + zeta_j chi_j' + varsigma_j chi_j = -sigma_j yg'' - zeta_a eta_j F_d
 *   varsigma_j = Omega_j^2, sigma_j = b4/M_j, eta_j = Psi_j(X0)/M_j, zeta_j = 2 xi Omega_j,
 *   F_d = f T^2/(m L^2), f the force of one damper, driven by the stroke
 *   x_d = r psi(a) = (zeta_a L/2) sum_j Psi_j(X0) chi_j.
 * single_mode keeps mode `mode`; coupled keeps modes 1..`modes`, which share F_d.
 *
 * States [chi_1..chi_M, chi_1'..chi_M', y1 (m), u (V), E_d (J)]: the damper's internal
 * displacement and filtered voltage go with the structure, E_d integrates the loss part of the
 * power 2 f x_d' the pair absorbs (the stored part, a function of the state, is added in
 * observe: mr_damper.h, pg_mr_stored/pg_mr_loss). Aux rows [v, z, s]: the command voltage, the Bouc-Wen z (advanced
 * exactly after every step along the relative stroke s = x_d - y1, models/mr_damper.h)
 * and s at the end of the last step. The update hook runs once per step, after it:
 * it advances z and then applies the control law, so a switching command never breaks
 * the SRK stages. */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_linalg.h>

#include "modal/timoshenko.h"
#include "models/model.h"
#include "models/mr_damper.h"

#define MMAX PG_TIMO_MAX_MODES

enum { FORM_SINGLE_MODE, FORM_COUPLED };
enum { CONTROL_PASSIVE_OFF, CONTROL_PASSIVE_ON, CONTROL_LYAPUNOV, CONTROL_CLIPPED };
enum { AUX_V, AUX_Z, AUX_S, AUX_NEXT, AUX_COUNT };  /* AUX_NEXT: the controller's next sample time */
enum { OBS_Y_TOP, OBS_A_TOP, OBS_FORCE, OBS_VOLTAGE, OBS_ENERGY, OBS_DISSIPATED, OBS_STROKE, OBS_COUNT };

typedef struct tm_params {
    int form, modes, mode;
    double height, width, wall, mass, E, nu;
    int dispersion;
    double xi, zeta_a, position;
    double MF, V_max, A, gamma, beta, eta, x0, k0, k1, alpha_a, alpha_b, c0a, c0b, c1a, c1b;
    int damper_preset;
    int control;
    double Q_p[2];
    int n_Q_p;
    double R;
    double control_period;
    int integration;
} tm_params;

enum { S_FORM, S_MODES, S_MODE, S_HEIGHT, S_WIDTH, S_WALL, S_MASS, S_E, S_NU, S_DISPERSION, S_XI,
       S_ZETA_A, S_POSITION, S_MF, S_VMAX, S_A, S_GAMMA, S_BETA, S_ETA, S_X0, S_K0, S_K1, S_ALPHA_A,
       S_ALPHA_B, S_C0A, S_C0B, S_C1A, S_C1B, S_DAMPER_PRESET, S_CONTROL, S_Q_P, S_R, S_CONTROL_PERIOD,
       S_INTEGRATION, S_COUNT };

#define REAL(id, key, field, fl, low, high, def_, unit_, doc_)                                     \
    [id] = {.name = key, .kind = PG_SET_REAL, .offset = offsetof(tm_params, field), .flags = fl,     \
            .lo = low, .hi = high, .def = def_, .unit = unit_, .doc = doc_}

static const pg_setting tm_settings[S_COUNT] = {
    [S_FORM] = {.name = "form", .kind = PG_SET_CHOICE, .offset = offsetof(tm_params, form),
                .flags = PG_GROUPING, .choices = "single_mode|coupled", .def = 0, .unit = "",
                .doc = "single_mode: mode `mode` alone (the thesis' analysis); coupled: modes 1..`modes` sharing the damper force"},
    [S_MODES] = {.name = "modes", .kind = PG_SET_INT, .offset = offsetof(tm_params, modes),
                 .flags = PG_GROUPING, .lo = 1, .hi = MMAX, .def = 3, .unit = "1",
                 .doc = "modes computed (coefficients) and, in the coupled form, integrated"},
    [S_MODE] = {.name = "mode", .kind = PG_SET_INT, .offset = offsetof(tm_params, mode),
                .flags = PG_GROUPING, .lo = 1, .hi = MMAX, .def = 1, .unit = "1",
                .doc = "the mode analysed in the single_mode form (1..modes)"},
    REAL(S_HEIGHT, "core.height", height, PG_LO_OPEN, 0.0, NAN, 210.0, "m", "height L of the core"),
    REAL(S_WIDTH, "core.width", width, PG_LO_OPEN, 0.0, NAN, 12.0, "m",
         "inner side b of the square tube (A = (b + 2 wall)^2 - b^2 = 25 m^2 by default; docs/timoshenko.md 6)"),
    REAL(S_WALL, "core.wall", wall, PG_LO_OPEN, 0.0, NAN, 0.5, "m", "wall thickness of the tube"),
    REAL(S_MASS, "core.mass_per_length", mass, PG_LO_OPEN, 0.0, NAN, 62500.0, "kg/m", "mass per unit height m"),
    REAL(S_E, "core.E", E, PG_LO_OPEN, 0.0, NAN, 30.0e9, "Pa",
         "Young's modulus (not given in the thesis; it sets only the time unit T, not Table 3.3)"),
    REAL(S_NU, "core.nu", nu, PG_LO_OPEN | PG_HI_OPEN, -1.0, 0.5, 0.2, "1",
         "Poisson's ratio (0.2 reproduces Table 3.3); G = E/(2(1 + nu)), Cowper's k_s (Eq. 3.12)"),
    [S_DISPERSION] = {.name = "core.dispersion", .kind = PG_SET_CHOICE, .offset = offsetof(tm_params, dispersion),
                      .flags = PG_GROUPING, .choices = "thesis|full", .def = 0, .unit = "",
                      .doc = "thesis: Eq. 3.10 without the rotary-inertia x shear term (Table 3.3); full: complete Timoshenko"},
    REAL(S_XI, "xi", xi, 0, 0.0, 1.0, 0.02, "1",
         "structural damping ratio of every mode, zeta_j = 2 xi Omega_j (not given in the thesis)"),
    REAL(S_ZETA_A, "zeta_a", zeta_a, PG_LO_OPEN | PG_GROUPING, 0.0, NAN, 0.762, "1",
         "lever arm ratio 2r/L of the dampers (thesis presets 0.762: r = 80 m, and 0.095: r = 9.975 m)"),
    REAL(S_POSITION, "position", position, PG_LO_OPEN, 0.0, 1.0, 0.9, "x/L", "outrigger level a/L in (0, 1]"),
    REAL(S_MF, "damper.MF", MF, PG_LO_OPEN, 0.0, NAN, 1.0, "1",
         "scale factor of the force-type damper parameters (k0, k1, alpha, c0, c1)"),
    REAL(S_VMAX, "damper.V_max", V_max, 0, 0.0, NAN, 10.0, "V", "largest command voltage (not given in the thesis)"),
    REAL(S_A, "damper.A", A, PG_LO_OPEN, 0.0, NAN, 1107.2, "1", "Bouc-Wen A (Table 3.4's delta_a)"),
    REAL(S_GAMMA, "damper.gamma", gamma, PG_UNSET, 0.0, NAN, NAN, "m^-2",
         "Bouc-Wen gamma (not given: damper.preset's, 164 for large_scale, 164e4 as printed in Table 3.4)"),
    REAL(S_BETA, "damper.beta", beta, PG_UNSET, 0.0, NAN, NAN, "m^-2",
         "Bouc-Wen beta (not given: damper.preset's, as gamma)"),
    REAL(S_ETA, "damper.eta", eta, PG_LO_OPEN, 0.0, NAN, 190.0, "1/s", "rate of the voltage filter u' = -eta (u - v)"),
    REAL(S_X0, "damper.x0", x0, 0, NAN, NAN, 0.0, "m", "initial displacement of the accumulator spring k1"),
    REAL(S_K0, "damper.k0", k0, 0, 0.0, NAN, 2.0, "N/m", "stiffness k0 at MF = 1 (Table 3.4)"),
    REAL(S_K1, "damper.k1", k1, 0, 0.0, NAN, 9.7, "N/m", "accumulator stiffness k1 at MF = 1"),
    REAL(S_ALPHA_A, "damper.alpha_a", alpha_a, 0, 0.0, NAN, 46.2e3, "N/m", "alpha at 0 V, MF = 1"),
    REAL(S_ALPHA_B, "damper.alpha_b", alpha_b, 0, 0.0, NAN, 41.2e3, "N/(m V)", "alpha per volt, MF = 1"),
    REAL(S_C0A, "damper.c0a", c0a, PG_LO_OPEN, 0.0, NAN, 11.0e4, "N s/m", "c0 at 0 V, MF = 1"),
    REAL(S_C0B, "damper.c0b", c0b, 0, 0.0, NAN, 114.3e3, "N s/(m V)", "c0 per volt, MF = 1"),
    REAL(S_C1A, "damper.c1a", c1a, PG_LO_OPEN, 0.0, NAN, 8359.2e3, "N s/m", "c1 at 0 V, MF = 1"),
    REAL(S_C1B, "damper.c1b", c1b, 0, 0.0, NAN, 7482.9e3, "N s/(m V)", "c1 per volt, MF = 1"),
    [S_DAMPER_PRESET] = {.name = "damper.preset", .kind = PG_SET_CHOICE, .offset = offsetof(tm_params, damper_preset),
                         .choices = "large_scale|thesis_table_3_4", .def = 0, .unit = "",
                         .doc = "Bouc-Wen gamma = beta when not given: 164 m^-2 (large_scale: the 1000-kN damper's "
                                "hysteretic force, docs/models.md 10) or 164e4 m^-2 as Table 3.4 prints it"},
    [S_CONTROL] = {.name = "control", .kind = PG_SET_CHOICE, .offset = offsetof(tm_params, control),
                   .choices = "passive_off|passive_on|lyapunov|clipped_optimal", .def = 2, .unit = "",
                   .doc = "command voltage: 0, V_max, the Lyapunov law (Eq. 3.36) or clipped-optimal (Dyke et al. 1996, LQR)"},
    [S_Q_P] = {.name = "Q_p", .kind = PG_SET_REALS, .offset = offsetof(tm_params, Q_p),
               .count_offset = offsetof(tm_params, n_Q_p), .max_count = 2, .flags = PG_LO_OPEN, .lo = 0.0,
               .hi = NAN, .unit = "1",
               .doc = "lyapunov: Q_p = diag(q1, q2) of Sigma' P_L + P_L Sigma = -Q_p in every mode (default [1, 1])"},
    REAL(S_R, "R", R, PG_LO_OPEN, 0.0, NAN, 1.0, "1",
         "clipped_optimal: LQR weight of F_d^2 against W' diag(Omega_j^2, 1) W (dimensionless units)"),
    REAL(S_CONTROL_PERIOD, "control_period", control_period, 0, 0.0, NAN, 0.0, "s",
         "sampling period of the semi-active controller (a digital controller's, e.g. 0.001 s); 0: every step"),
    [S_INTEGRATION] = {.name = "damper.integration", .kind = PG_SET_CHOICE, .offset = offsetof(tm_params, integration),
                       .choices = "exponential|explicit", .def = 0, .unit = "",
                       .doc = "exponential: the damper's viscous coupling integrated exactly over each stage and z "
                              "advanced along each stage's stroke, so large MF sets no step limit (docs/models.md 10); "
                              "explicit: both explicit, z held over the step (the earlier scheme, step ~ 1/MF)"},
};

typedef struct tm_coefficients {
    int M;                    /* modes integrated */
    int control;
    double L, T;
    double zeta[MMAX], vs[MMAX], sigma[MMAX], eta[MMAX], psi[MMAX], tip[MMAX], mass[MMAX];
    double stroke_unit;       /* x_d per unit sum Psi chi: zeta_a L / 2 */
    double zeta_a;
    double force_unit;        /* F_d per N: T^2/(m L^2) */
    double energy_unit;       /* J per unit of the modal energy: m L^3 / T^2 */
    double V_max, etaT;
    double control_period;    /* in the model's time; 0: the law is evaluated every step */
    int exponential;          /* damper.integration = exponential */
    double visc_unit;         /* d per N s/m: L w = -d(u) eta (Psi' w) on the velocity rows */
    double psi_eta;           /* sum_j Psi_j eta_j: the one nonzero eigenvalue of L is -d psi_eta */
    double stored0;           /* the damper's stored energy at rest, k1 x0^2/2 (pg_mr_stored) */
    pg_mr_params mr;
    double p12[MMAX], p22[MMAX];  /* Lyapunov P_L per mode */
    double K[2 * MMAX];       /* LQR gain on W = [chi, chi'] */
} tm_coefficients;

static int tm_check(const void *params, const unsigned char *given, int *bad, char *msg, size_t n)
{
    const tm_params *p = params;
    if (p->form == FORM_SINGLE_MODE && p->mode > p->modes) {
        *bad = S_MODE;
        snprintf(msg, n, "mode %d is outside 1..model.modes = %d", p->mode, p->modes);
        return 1;
    }
    if (p->form == FORM_COUPLED && given[S_MODE]) {
        *bad = S_MODE;
        snprintf(msg, n, "model.mode (also as a sweep axis) applies to form = \"single_mode\" only");
        return 1;
    }
    if (given[S_Q_P] && p->n_Q_p != 2) {
        *bad = S_Q_P;
        snprintf(msg, n, "needs two values [q1, q2], got %d", p->n_Q_p);
        return 1;
    }
    if (p->control == CONTROL_LYAPUNOV && !(p->xi > 0.0)) {
        *bad = S_XI;
        snprintf(msg, n, "control = \"lyapunov\" needs xi > 0 (P_L exists only for a damped mode)");
        return 1;
    }
    return 0;
}

/* Continuous algebraic Riccati equation A'P + PA - P B R^-1 B' P + Q = 0 for one input, by
 * Kleinman's Newton iteration from K = 0 (A is Hurwitz: every mode is damped), each step a
 * Lyapunov equation (A - B K)' P + P (A - B K) = -(Q + K' R K) solved through its Kronecker
 * form with GSL's LU. N <= 2 MMAX. Converges quadratically; returns K = R^-1 B' P. */
static int lqr_gain(int N, const double *A, const double *B, const double *Q, double R, double *K, pg_error *err)
{
    const int NN = N * N;
    gsl_matrix *Kr = gsl_matrix_alloc((size_t)NN, (size_t)NN);
    gsl_vector *rhs = gsl_vector_alloc((size_t)NN), *sol = gsl_vector_alloc((size_t)NN);
    gsl_permutation *perm = gsl_permutation_alloc((size_t)NN);
    if (!Kr || !rhs || !sol || !perm) {
        gsl_matrix_free(Kr), gsl_vector_free(rhs), gsl_vector_free(sol), gsl_permutation_free(perm);
        return PG_FAIL(err, PG_ERUNTIME, "out of memory for the LQR gain");
    }
    double Ac[4 * MMAX * MMAX], P[4 * MMAX * MMAX];
    for (int i = 0; i < N; ++i)
        K[i] = 0.0;
    int rc = PG_OK, done = 0;
    double last = INFINITY;
    for (int it = 0; it < 100 && !done && rc == PG_OK; ++it) {
        for (int i = 0; i < N; ++i)
            for (int j = 0; j < N; ++j)
                Ac[i * N + j] = A[i * N + j] - B[i] * K[j];
        /* vec(P) row-major: (Ac' P + P Ac)[i][j] = sum_k Ac[k][i] P[k][j] + P[i][k] Ac[k][j] */
        gsl_matrix_set_zero(Kr);
        for (int i = 0; i < N; ++i)
            for (int j = 0; j < N; ++j) {
                const int row = i * N + j;
                for (int k = 0; k < N; ++k) {
                    *gsl_matrix_ptr(Kr, (size_t)row, (size_t)(k * N + j)) += Ac[k * N + i];
                    *gsl_matrix_ptr(Kr, (size_t)row, (size_t)(i * N + k)) += Ac[k * N + j];
                }
                gsl_vector_set(rhs, (size_t)row, -(Q[i * N + j] + R * K[i] * K[j]));
            }
        int sign;
        if (gsl_linalg_LU_decomp(Kr, perm, &sign) || gsl_linalg_LU_solve(Kr, perm, rhs, sol)) {
            rc = PG_FAIL(err, PG_ERUNTIME, "LQR: singular Lyapunov equation");
            break;
        }
        double change = 0.0, size = 0.0;
        for (int i = 0; i < NN; ++i)
            P[i] = gsl_vector_get(sol, (size_t)i);
        for (int j = 0; j < N; ++j) {
            double k = 0.0;
            for (int i = 0; i < N; ++i)
                k += B[i] * 0.5 * (P[i * N + j] + P[j * N + i]);
            k /= R;
            change = fmax(change, fabs(k - K[j]));
            size = fmax(size, fabs(k));
            K[j] = k;
        }
        /* quadratic convergence ends at the round-off of the Kronecker solve */
        done = change <= 1e-12 * size || (change <= 1e-8 * size && change >= 0.5 * last);
        last = change;
    }
    if (rc == PG_OK && !done)
        rc = PG_FAIL(err, PG_ERUNTIME, "LQR: the Kleinman iteration did not converge");
    gsl_matrix_free(Kr), gsl_vector_free(rhs), gsl_vector_free(sol), gsl_permutation_free(perm);
    return rc;
}

static int tm_setup(const void *params, pg_model *m, pg_error *err)
{
    const tm_params *p = params;
    tm_coefficients *co = pg_calloc(1, sizeof *co, err);
    if (!co)
        return err->code;
    m->impl = co;
    const int coupled = p->form == FORM_COUPLED;
    const int M = coupled ? p->modes : 1, first = coupled ? 0 : p->mode - 1, nm = p->modes;
    if (pg_model_alloc(m, 2 * M + 3, OBS_COUNT, AUX_COUNT, err) || pg_model_alloc_modal(m, M, err))
        return err->code;

    pg_timo_core core = {.L = p->height, .b = p->width, .h = p->wall, .m = p->mass, .E = p->E, .nu = p->nu,
                         .dispersion = p->dispersion == 1 ? PG_TIMO_FULL : PG_TIMO_THESIS};
    pg_timo_groups g;
    pg_timo_mode md[MMAX];
    if (pg_timo_groups_of(&core, &g, err) || pg_timo_modes(&g, nm, md, err))
        return err->code;
    const double L = p->height, T = g.T, X0 = p->position;
    double delta[MMAX], eps[MMAX], d1[MMAX], d3[MMAX], vs[MMAX], vsp[MMAX], sig[MMAX], eta[MMAX], psi[MMAX],
        dphi[MMAX], tip[MMAX], omega[MMAX], zeta[MMAX], b[4][MMAX], mass[MMAX];
    for (int j = 0; j < nm; ++j) {
        delta[j] = md[j].delta, eps[j] = md[j].epsilon, d1[j] = md[j].d1, d3[j] = md[j].d3;
        vs[j] = md[j].Omega2;
        vsp[j] = pg_timo_varsigma_printed(&g, &md[j]);
        mass[j] = md[j].M;
        sig[j] = md[j].b4 / md[j].M;
        psi[j] = pg_timo_psi(&md[j], 0, X0);
        dphi[j] = pg_timo_phi(&md[j], 1, X0);
        eta[j] = psi[j] / md[j].M;
        tip[j] = pg_timo_phi(&md[j], 0, 1.0);
        omega[j] = md[j].omega;
        zeta[j] = 2.0 * p->xi * sqrt(md[j].Omega2);
        b[0][j] = md[j].b1, b[1][j] = md[j].b2, b[2][j] = md[j].b3, b[3][j] = md[j].b4;
    }

    co->M = M;
    co->control = p->control;
    co->L = L;
    co->T = T;
    co->zeta_a = p->zeta_a;
    co->stroke_unit = 0.5 * p->zeta_a * L;
    co->force_unit = T * T / (p->mass * L * L);
    co->energy_unit = p->mass * L * L * L / (T * T);
    co->V_max = p->V_max;
    co->etaT = p->eta * T;
    co->control_period = p->control_period / T;
    /* gamma and beta not given: the preset's (the other damper settings default to Table 3.4) */
    const pg_mr_params *preset = p->damper_preset == 0 ? &pg_mr_large_scale : &pg_mr_table_3_4;
    const double gamma = isnan(p->gamma) ? preset->gamma : p->gamma;
    const double beta = isnan(p->beta) ? preset->beta : p->beta;
    const pg_mr_params base = {.A = p->A, .gamma = gamma, .beta = beta, .eta = p->eta, .x0 = p->x0,
                               .k0 = p->k0, .k1 = p->k1, .alpha_a = p->alpha_a, .alpha_b = p->alpha_b,
                               .c0a = p->c0a, .c0b = p->c0b, .c1a = p->c1a, .c1b = p->c1b};
    co->mr = pg_mr_scaled(&base, p->MF);
    co->stored0 = pg_mr_stored(&co->mr, 0.0, 0.0, 0.0, p->control == CONTROL_PASSIVE_ON ? p->V_max : 0.0);
    const double q1 = p->n_Q_p == 2 ? p->Q_p[0] : 1.0, q2 = p->n_Q_p == 2 ? p->Q_p[1] : 1.0;
    double Pl[3 * MMAX];
    for (int i = 0; i < M; ++i) {
        const int j = first + i;
        co->zeta[i] = zeta[j], co->vs[i] = vs[j], co->sigma[i] = sig[j], co->eta[i] = eta[j];
        co->psi[i] = psi[j], co->tip[i] = tip[j], co->mass[i] = mass[j];
        /* Sigma' P + P Sigma = -diag(q1, q2), Sigma = [[0, 1], [-varsigma, -zeta]]
         * (docs/timoshenko.md 10); P_L does not exist for an undamped mode */
        const double p12 = q1 / (2.0 * vs[j]);
        const double p22 = zeta[j] > 0.0 ? (p12 + 0.5 * q2) / zeta[j] : 0.0;
        co->p12[i] = p12, co->p22[i] = p22;
        Pl[3 * i] = vs[j] * p22 + zeta[j] * p12, Pl[3 * i + 1] = p12, Pl[3 * i + 2] = p22;
        m->period_s[i] = 2.0 * M_PI / omega[j];
        m->damping_ratio[i] = p->xi;
    }
    /* LQR on W = [chi_1..chi_M, chi_1'..chi_M'] with the damper force F_d as input */
    const int N = 2 * M;
    double A[4 * MMAX * MMAX] = {0}, B[2 * MMAX] = {0}, Q[4 * MMAX * MMAX] = {0};
    for (int i = 0; i < M; ++i) {
        A[i * N + M + i] = 1.0;
        A[(M + i) * N + i] = -co->vs[i];
        A[(M + i) * N + M + i] = -co->zeta[i];
        B[M + i] = -p->zeta_a * co->eta[i];
        Q[i * N + i] = co->vs[i];
        Q[(M + i) * N + M + i] = 1.0;
    }
    if (p->control == CONTROL_CLIPPED) {
        if (!(p->xi > 0.0))
            return PG_FAIL(err, PG_EINPUT, "model.xi: clipped_optimal needs xi > 0");
        if (lqr_gain(N, A, B, Q, p->R, co->K, err))
            return err->code;
    }

    m->input = PG_CHANNEL_GROUND_ACCEL;
    m->n_input = 1;
    m->length_unit = L;
    m->time_scale = 1.0 / T;
    m->accel_unit = L / (T * T);
    const double v0 = p->control == CONTROL_PASSIVE_ON ? p->V_max : 0.0;
    m->initial[2 * M + 1] = v0;       /* the filter has settled on the initial command */
    m->aux_initial[AUX_V] = v0;
    /* a sampled controller's instants are k control_period, k >= 1; its decision at t = 0 on
     * the state at rest is the initial command v0. (Starting from 0 made the first decision
     * fall on the first step's end, t = h: a switch-on time that moved with the step, the
     * first-order term of the MF sweep's step halving; docs/models.md 10.) */
    m->aux_initial[AUX_NEXT] = co->control_period;
    co->exponential = p->integration == 0;
    m->stiff_linear = co->exponential;
    co->visc_unit = p->zeta_a * co->force_unit * co->stroke_unit / T;
    co->psi_eta = 0.0;
    for (int i = 0; i < M; ++i)
        co->psi_eta += co->psi[i] * co->eta[i];
    /* the fastest rates: the filter eta T; the modes themselves; the damper's viscous
     * coupling at the largest voltage it may see, zeta_a^2 eta_j Psi_k c T/(2 m L)
     * (Gershgorin rows) plus zeta_j. Integrated exponentially (damper.integration), the
     * viscous coupling leaves to the explicit stages only the slow root of
     * lambda^2 + D lambda + K = 0 per row, K the mode's stiffness plus the damper's
     * hysteretic spring at its stiffest (dz/ds at most A + max(0, gamma - beta) z_max^2,
     * through alpha c1/(c0 + c1)), and k0, k1: 2K/(D + sqrt(D^2 - 4K)) when overdamped,
     * sqrt(K) otherwise (docs/models.md 10). */
    const double vmax_seen = p->control == CONTROL_PASSIVE_OFF ? 0.0 : p->V_max;
    const double c = fmax(pg_mr_viscous(&co->mr, 0.0), pg_mr_viscous(&co->mr, vmax_seen));
    const pg_mr_params *mr = &co->mr;
    const double zmax = pg_mr_z_max(mr), dzds = mr->A + fmax(0.0, mr->gamma - mr->beta) * zmax * zmax;
    double kspring = 0.0;
    for (int side = 0; side < 2; ++side) {
        const double u = side ? vmax_seen : 0.0;
        const double alpha = mr->alpha_a + mr->alpha_b * u, c0 = mr->c0a + mr->c0b * u, c1 = mr->c1a + mr->c1b * u;
        kspring = fmax(kspring, (alpha * dzds + mr->k0) * c1 / (c0 + c1) + mr->k1);
    }
    double rate = co->etaT, wmax = 0.0;
    for (int i = 0; i < M; ++i) {
        double row = co->zeta[i], K = co->vs[i];
        for (int k = 0; k < M; ++k) {
            row += p->zeta_a * fabs(co->eta[i]) * co->stroke_unit / L * fabs(co->psi[k]) * c * T / (p->mass * L) ;
            K += p->zeta_a * fabs(co->eta[i]) * fabs(co->psi[k]) * co->force_unit * co->stroke_unit * kspring;
        }
        if (co->exponential)
            row = row * row >= 4.0 * K ? 2.0 * K / (row + sqrt(row * row - 4.0 * K)) : sqrt(K);
        rate = fmax(rate, row);
        wmax = fmax(wmax, sqrt(co->vs[i]));
    }
    m->max_rate = fmax(rate, wmax);
    m->omega_max = wmax;
    m->ref_period = 2.0 * M_PI / wmax;

    pg_model_set_obs(m, OBS_Y_TOP, "y_top", "m", "top displacement relative to the ground, L sum_j Phi_j(1) chi_j",
                     PG_REDUCE_DEFAULT);
    pg_model_set_obs(m, OBS_A_TOP, "a_top", "m/s^2",
                     "absolute top acceleration of the retained modes (restoring and damper terms)", PG_REDUCE_DEFAULT);
    pg_model_set_obs(m, OBS_FORCE, "force", "MN", "force of one damper, positive against a positive stroke",
                     PG_REDUCE_DEFAULT);
    pg_model_set_obs(m, OBS_VOLTAGE, "voltage", "V", "command voltage v (the damper sees the filtered u)",
                     PG_REDUCE_BIT(PG_REDUCE_PEAK) | PG_REDUCE_BIT(PG_REDUCE_TIME_MEAN) | PG_REDUCE_BIT(PG_REDUCE_TIME_RMS));
    pg_model_set_obs(m, OBS_ENERGY, "energy", "MJ", "mechanical energy of the structure (kinetic + strain, retained modes)",
                     PG_REDUCE_BIT(PG_REDUCE_PEAK) | PG_REDUCE_BIT(PG_REDUCE_FINAL) | PG_REDUCE_BIT(PG_REDUCE_TIME_MEAN));
    pg_model_set_obs(m, OBS_DISSIPATED, "dissipated", "MJ", "energy absorbed by the two dampers so far, int 2 f x_d' dt",
                     PG_REDUCE_BIT(PG_REDUCE_PEAK) | PG_REDUCE_BIT(PG_REDUCE_FINAL));
    pg_model_set_obs(m, OBS_STROKE, "stroke", "m", "damper stroke x_d = r psi(a)", PG_REDUCE_DEFAULT);

    double Pc[3 * MMAX];
    memcpy(Pc, Pl, sizeof Pc);
    if (pg_model_add_vector(m, "delta", delta, nm, err) || pg_model_add_vector(m, "epsilon", eps, nm, err) ||
        pg_model_add_vector(m, "d1", d1, nm, err) || pg_model_add_vector(m, "d3", d3, nm, err) ||
        pg_model_add_vector(m, "varsigma", vs, nm, err) || pg_model_add_vector(m, "varsigma_printed", vsp, nm, err) ||
        pg_model_add_vector(m, "sigma", sig, nm, err) || pg_model_add_vector(m, "eta", eta, nm, err) ||
        pg_model_add_vector(m, "zeta", zeta, nm, err) || pg_model_add_vector(m, "omega", omega, nm, err) ||
        pg_model_add_vector(m, "b1", b[0], nm, err) || pg_model_add_vector(m, "b2", b[1], nm, err) ||
        pg_model_add_vector(m, "b3", b[2], nm, err) || pg_model_add_vector(m, "b4", b[3], nm, err) ||
        pg_model_add_vector(m, "M", mass, nm, err) || pg_model_add_vector(m, "Psi_X0", psi, nm, err) ||
        pg_model_add_vector(m, "dPhi_X0", dphi, nm, err) || pg_model_add_vector(m, "Phi_top", tip, nm, err) ||
        pg_model_add_scalar(m, "T", T, err) || pg_model_add_scalar(m, "height", p->height, err) ||
        pg_model_add_scalar(m, "a1", g.a1, err) ||
        pg_model_add_scalar(m, "a2", g.a2, err) || pg_model_add_scalar(m, "r2", g.r2, err) ||
        pg_model_add_scalar(m, "s2", g.s2, err) || pg_model_add_scalar(m, "Gamma1", g.Gamma1, err) ||
        pg_model_add_scalar(m, "Gamma2", g.Gamma2, err) || pg_model_add_scalar(m, "k_s", g.ks, err) ||
        pg_model_add_scalar(m, "zeta_a", p->zeta_a, err) ||
        pg_model_add_matrix(m, "lyapunov_P", Pc, M, 3, err) || pg_model_add_vector(m, "lqr_gain", co->K, N, err))
        return err->code;
    return PG_OK;
}

/* the stroke (m) and its rate (m/s) of one lane */
static inline void stroke_of(const tm_coefficients *co, const double *x, int l, int stride, double *xd,
                             double *xdot)
{
    double s = 0.0, v = 0.0;
    for (int i = 0; i < co->M; ++i) {
        s += co->psi[i] * x[(size_t)i * stride + l];
        v += co->psi[i] * x[(size_t)(co->M + i) * stride + l];
    }
    *xd = co->stroke_unit * s;
    *xdot = co->stroke_unit * v / co->T;
}

static void tm_drift(const pg_model *m, double t, const double *x, const double *aux, const double *acc,
                     double *dx, double *scratch, int lanes, int stride)
{
    (void)t;
    (void)scratch;
    const tm_coefficients *co = m->impl;
    const int M = co->M;
    const double *restrict y1 = x + (size_t)(2 * M) * stride, *restrict u = x + (size_t)(2 * M + 1) * stride;
    const double *restrict v = aux + (size_t)AUX_V * stride, *restrict z = aux + (size_t)AUX_Z * stride;
    const double *restrict s0 = aux + (size_t)AUX_S * stride;
    double *restrict dy1 = dx + (size_t)(2 * M) * stride, *restrict du = dx + (size_t)(2 * M + 1) * stride;
    double *restrict dE = dx + (size_t)(2 * M + 2) * stride;
    for (int l = 0; l < lanes; ++l) {
        double xd, xdot, y1dot;
        stroke_of(co, x, l, stride, &xd, &xdot);
        /* exponential: z where the stage's relative stroke has taken it from the step's
         * start (exact along a monotone stroke, as the update below), so that the hysteretic
         * spring acts within the step; explicit: z held at the step's start */
        const double zs = co->exponential ? pg_mr_z_advance(&co->mr, z[l], xd - y1[l] - s0[l]) : z[l];
        const double f = pg_mr_force(&co->mr, xd, xdot, y1[l], zs, u[l], &y1dot);
        const double F = co->zeta_a * f * co->force_unit;
        for (int i = 0; i < M; ++i) {
            const double q = x[(size_t)i * stride + l], w = x[(size_t)(M + i) * stride + l];
            dx[(size_t)i * stride + l] = w;
            dx[(size_t)(M + i) * stride + l] =
                -co->zeta[i] * w - co->vs[i] * q - co->sigma[i] * acc[l] - co->eta[i] * F;
        }
        dy1[l] = co->T * y1dot;
        du[l] = -co->etaT * (u[l] - v[l]);
        /* only the loss is integrated; the stored part is a function of the state (observe) */
        dE[l] = co->T * 2.0 * pg_mr_loss(&co->mr, xd, xdot, y1[l], zs, u[l], -co->mr.eta * (u[l] - v[l]));
    }
}

/* The damper's viscous coupling as the stiff linear part of the drift (core/srk_exp.h):
 * on the velocity rows chi_j', L w = -d(u) eta (Psi' w), d(u) = visc_unit c(u),
 * c = c0 c1/(c0 + c1) the damper's viscous coefficient, u frozen at the step's start. L has
 * rank one, L^2 = -sigma L with sigma = d psi_eta, so any function of it is
 * g(L) = g(0) I + (g(0) - g(-sigma))/sigma L: phi1(ch L) v = v - ch d phi2(-ch sigma) eta (Psi' v),
 * phi2(z) = (e^z - 1 - z)/z^2. */
static double phi2_of_minus(double x)
{
    if (x < 1e-2)   /* the series: (x + expm1(-x))/x^2 loses digits as x -> 0 */
        return 0.5 - x / 6.0 + x * x / 24.0 - x * x * x / 120.0;
    return (x + expm1(-x)) / (x * x);
}

/* Psi' (a - b) on the velocity rows M .. 2M-1 of lane l: the rank-one coupling's projection,
 * which the stiff callbacks below apply to different differences. */
static inline double psi_dot_difference(const tm_coefficients *co, const double *a, const double *b, int l,
                                        int stride)
{
    double sum = 0.0;
    for (int k = 0; k < co->M; ++k) {
        const size_t r = (size_t)(co->M + k) * stride + l;
        sum += co->psi[k] * (a[r] - b[r]);
    }
    return sum;
}

static void tm_stiff_phi1(const pg_model *m, const double *x0, double ch, double *xs, int lanes, int stride)
{
    const tm_coefficients *co = m->impl;
    const int M = co->M;
    const double *restrict u = x0 + (size_t)(2 * M + 1) * stride;
    for (int l = 0; l < lanes; ++l) {
        const double d = co->visc_unit * pg_mr_viscous(&co->mr, u[l]);
        const double a = psi_dot_difference(co, xs, x0, l, stride);
        const double g = ch * d * phi2_of_minus(ch * d * co->psi_eta) * a;
        for (int i = 0; i < M; ++i)
            xs[(size_t)(M + i) * stride + l] -= g * co->eta[i];
    }
}

static void tm_stiff_remove(const pg_model *m, const double *x0, double h, const double *xj, double *k, int lanes,
                            int stride)
{
    const tm_coefficients *co = m->impl;
    const int M = co->M;
    const double *restrict u = x0 + (size_t)(2 * M + 1) * stride;
    for (int l = 0; l < lanes; ++l) {
        const double d = co->visc_unit * pg_mr_viscous(&co->mr, u[l]);
        const double a = psi_dot_difference(co, xj, x0, l, stride);
        for (int i = 0; i < M; ++i)
            k[(size_t)(M + i) * stride + l] += h * d * a * co->eta[i];
    }
}

/* (phi2(-x) - phi1(-x)/2)/x, x >= 0: 1/12 at 0, 1/(2 x^2) for large x */
static double phi2_correction_of_minus(double x)
{
    if (x < 1e-2)   /* the series: phi2 and phi1/2 cancel to O(x) */
        return 1.0 / 12.0 - x / 24.0 + x * x / 80.0 - x * x * x / 360.0;
    const double em = expm1(-x);
    return ((x + em) / (x * x) + 0.5 * em / x) / x;
}

/* The final combination's stiff order 2 (core/srk_exp.h): on the velocity rows,
 * (phi2(hL) - phi1(hL)/2) v = G(h sigma) h d eta (Psi' v), G(x) = (phi2(-x) - phi1(-x)/2)/x,
 * by the rank-one rule above, v = scale (km - k0). */
static void tm_stiff_phi2(const pg_model *m, const double *x0, double h, const double *k0, const double *km,
                          double scale, double *xs, int lanes, int stride)
{
    const tm_coefficients *co = m->impl;
    const int M = co->M;
    const double *restrict u = x0 + (size_t)(2 * M + 1) * stride;
    for (int l = 0; l < lanes; ++l) {
        const double d = co->visc_unit * pg_mr_viscous(&co->mr, u[l]);
        const double a = psi_dot_difference(co, km, k0, l, stride);
        const double g = scale * h * d * phi2_correction_of_minus(h * d * co->psi_eta) * a;
        for (int i = 0; i < M; ++i)
            xs[(size_t)(M + i) * stride + l] += g * co->eta[i];
    }
}

/* After every step: z along the step's relative stroke, then the command for the next step. */
static void tm_update(const pg_model *m, double t, const double *x, double *aux, int lanes, int stride)
{
    const tm_coefficients *co = m->impl;
    const int M = co->M;
    const double *restrict y1 = x + (size_t)(2 * M) * stride, *restrict u = x + (size_t)(2 * M + 1) * stride;
    double *restrict v = aux + (size_t)AUX_V * stride, *restrict z = aux + (size_t)AUX_Z * stride;
    double *restrict s = aux + (size_t)AUX_S * stride, *restrict next = aux + (size_t)AUX_NEXT * stride;
    for (int l = 0; l < lanes; ++l) {
        double xd, xdot;
        stroke_of(co, x, l, stride, &xd, &xdot);
        const double sn = xd - y1[l];
        z[l] = pg_mr_z_advance(&co->mr, z[l], sn - s[l]);
        s[l] = sn;
        if (co->control == CONTROL_PASSIVE_OFF || co->control == CONTROL_PASSIVE_ON)
            continue;
        /* a sampled controller decides at its own instants (the first step end at or after
         * each), so that its switching does not follow the integration step */
        if (co->control_period > 0.0) {
            if (t < next[l] * (1.0 - 1e-12))
                continue;
            while (next[l] <= t * (1.0 + 1e-12))
                next[l] += co->control_period;
        }
        const double f = pg_mr_force(&co->mr, xd, xdot, y1[l], z[l], u[l], NULL);
        const double F = f * co->force_unit;
        int on;
        if (co->control == CONTROL_LYAPUNOV) {
            /* v = V_max H(-W' P_L B1 F_d), B1 = (0, -zeta_a eta_j) per mode */
            double w = 0.0;
            for (int i = 0; i < M; ++i)
                w += co->eta[i] * (co->p12[i] * x[(size_t)i * stride + l] + co->p22[i] * x[(size_t)(M + i) * stride + l]);
            on = co->zeta_a * w * F > 0.0;
        } else {
            /* clipped optimal: v = V_max H((F_c - F_d) F_d), F_c = -K W */
            double Fc = 0.0;
            for (int i = 0; i < 2 * M; ++i)
                Fc -= co->K[i] * x[(size_t)i * stride + l];
            on = (Fc - F) * F > 0.0;
        }
        v[l] = on ? co->V_max : 0.0;
    }
}

static void tm_observe(const pg_model *m, const double *x, const double *aux, double *obs, int lanes, int stride)
{
    const tm_coefficients *co = m->impl;
    const int M = co->M;
    const double *restrict y1 = x + (size_t)(2 * M) * stride, *restrict u = x + (size_t)(2 * M + 1) * stride;
    const double *restrict E = x + (size_t)(2 * M + 2) * stride;
    const double *restrict v = aux + (size_t)AUX_V * stride, *restrict z = aux + (size_t)AUX_Z * stride;
    const double aunit = co->L / (co->T * co->T);
    for (int l = 0; l < lanes; ++l) {
        double xd, xdot;
        stroke_of(co, x, l, stride, &xd, &xdot);
        const double f = pg_mr_force(&co->mr, xd, xdot, y1[l], z[l], u[l], NULL);
        const double F = co->zeta_a * f * co->force_unit;
        double y = 0.0, a = 0.0, e = 0.0;
        for (int i = 0; i < M; ++i) {
            const double q = x[(size_t)i * stride + l], w = x[(size_t)(M + i) * stride + l];
            y += co->tip[i] * q;
            a -= co->tip[i] * (co->zeta[i] * w + co->vs[i] * q + co->eta[i] * F);
            e += 0.5 * co->mass[i] * (w * w + co->vs[i] * q * q);
        }
        obs[(size_t)OBS_Y_TOP * stride + l] = co->L * y;
        obs[(size_t)OBS_A_TOP * stride + l] = aunit * a;
        obs[(size_t)OBS_FORCE * stride + l] = 1e-6 * f;
        obs[(size_t)OBS_VOLTAGE * stride + l] = v[l];
        obs[(size_t)OBS_ENERGY * stride + l] = 1e-6 * co->energy_unit * e;
        obs[(size_t)OBS_DISSIPATED * stride + l] =
            1e-6 * (E[l] + 2.0 * (pg_mr_stored(&co->mr, xd, y1[l], z[l], u[l]) - co->stored0));
        obs[(size_t)OBS_STROKE * stride + l] = xd;
    }
}

const pg_model_type pg_model_timoshenko_mr = {
    .schema = {.name = "timoshenko_mr",
               .doc = "Timoshenko core with an outrigger carrying two MR dampers, semi-active control (thesis 3.3)",
               .settings = tm_settings, .n_settings = S_COUNT, .params_size = sizeof(tm_params),
               .check = tm_check},
    .sweep_aliases = (const char *const[]){"MF", "damper.MF", NULL},
    .setup = tm_setup,
    .drift = tm_drift,
    .observe = tm_observe,
    .update = tm_update,
    .release = pg_model_release_impl,
    .stiff_phi1 = tm_stiff_phi1,
    .stiff_remove = tm_stiff_remove,
    .stiff_phi2 = tm_stiff_phi2,
};
