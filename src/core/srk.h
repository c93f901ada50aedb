/* Table-driven explicit (stochastic) Runge-Kutta stepping for SDEs with additive noise,
 *     dx = f(t, x) dt + G dW,   <dW_j dW_k> = Q_j delta_jk dt,
 * over a batch of lanes laid out structure-of-arrays: x[i*stride + l].
 *
 * Stage i evaluates K_i = h f(t + c_i h, x + sum_j a_ij K_j) + G sqrt(q_i Q h) z_i, with
 * z_i independent standard normals, and x <- x + sum_i b_i K_i (Kasdin 1995). Methods
 * differ only in their tables (srk_tables.c), as SUNDIALS' Butcher tables do. */
#ifndef PG_SRK_H
#define PG_SRK_H

#include "core/error.h"

#define PG_SRK_MAX_STAGES 4

typedef struct pg_srk_table {
    const char *name;
    const char *description;
    int stages;
    int stochastic;   /* 0: a deterministic method; running it with noise is an input error */
    double a[PG_SRK_MAX_STAGES][PG_SRK_MAX_STAGES];
    double b[PG_SRK_MAX_STAGES];
    double q[PG_SRK_MAX_STAGES]; /* noise variance multipliers */
    /* The orders the table is declared to have; tests/unit/test_srk_order.c derives each
     * from the order conditions of a, b, q and requires it to be exactly the declared one.
     * deterministic_order: Butcher's conditions hold for every rooted tree of at most this
     *   order (the order of the mean of a noise-free run).
     * strong_order: for additive noise (every model's class), the mean-square order of the
     *   path; 1 when sum b = 1 and sum b^2 q = 1 (the step's noise is the Brownian
     *   increment), 0 for a deterministic table.
     * weak_order: for linear SDEs with additive noise, the order of the mean and covariance
     *   after a fixed time, min(deterministic order, covariance order), the latter from
     *   sum_i q_i (b A^j)_i (b A^k)_i = 1/(j! k! (j+k+1)) for j + k < order (the Taylor
     *   coefficients of int_0^h e^{Fs} G G^T e^{F^T s} ds); 0 for a deterministic table.
     *   tests/unit/test_srk_convergence.c measures it. */
    int deterministic_order, strong_order, weak_order;
} pg_srk_table;

/* c_i = sum_j a_ij, derived rather than tabulated so the two cannot disagree. */
double pg_srk_node(const pg_srk_table *tab, int stage);

/* The registry of integrators, core/integrators.def: the number of tables, the i-th
 * (NULL outside 0 .. count-1) and the one called name (NULL when none is). */
int pg_srk_table_count(void);
const pg_srk_table *pg_srk_table_at(int i);
const pg_srk_table *pg_srk_table_find(const char *name);

typedef struct pg_noise_entry {
    int row;      /* state row the noise enters */
    int noise;    /* which independent noise source */
    double gain;  /* including sqrt of the source's intensity */
    /* Nonzero: the entry's stage noises follow one Brownian path (pg_srk_path_transform),
     * for a row whose drift does not depend on the state (a diffusing phase read by the
     * stages of other rows). All entries of one noise must agree. */
    int path;
} pg_noise_entry;

/* f for all lanes: dx[i*stride + l] = f_i(t, x[.. + l]). */
typedef void (*pg_drift_fn)(const void *ctx, double t, const double *x, double *dx,
                            int lanes, int stride);

typedef struct pg_sde {
    int n_state;
    int n_noise;
    pg_drift_fn drift;
    const void *ctx;
    /* Additive noise as a sparse constant gain: entry e adds
     * entry[e].gain * sqrt(q_i h) * z_i[entry[e].noise] to state entry[e].row; the gain
     * includes sqrt(Q). The entries belong to whoever built the SDE. */
    int n_entries;
    const pg_noise_entry *entry;
} pg_sde;

typedef struct pg_srk_work {
    int n_state, stride;
    /* scratch of the steppers: pg_srk_step keeps the later stages' input accumulators and
     * the step's end in k and the drift in xs; the exponential stepper its K and stage input */
    double *k;   /* [stages][n_state][stride] */
    double *xs;  /* [n_state][stride] */
    /* the path transform of path_table, computed at its first step with path entries */
    const pg_srk_table *path_table;
    int path_ok;
    double path[PG_SRK_MAX_STAGES][PG_SRK_MAX_STAGES];
} pg_srk_work;

int pg_srk_work_init(pg_srk_work *w, int n_state, int stride, pg_error *err);
void pg_srk_work_free(pg_srk_work *w);

/* Normals needed per lane per step: stages * n_noise for a stochastic table, else 0. */
int pg_srk_normals_per_step(const pg_srk_table *tab, const pg_sde *sde);

/* Stage noises along one Brownian path. For a row with deterministic drift and additive
 * noise, dpsi = Omega dt + g dW, stage i reads psi + c_i h Omega + g sqrt(h) u_i with
 * u_i = sum_{j<i} a_ij sqrt(q_j) z_j, and the step ends at g sqrt(h) sum_j b_j sqrt(q_j) z_j.
 * With independent z the u_i have variance sum_j a_ij^2 q_j, not the path's c_i (Kasdin's
 * table: 1.78, 1.61, 33.7 against 0.67, 0.64, 0.66): whatever the stages read from such a
 * row sees more phase noise than the path has. T recombines the step's normals, z -> T z,
 * so that (u_1 .. u_{S-1}, step end) / sqrt(h) has exactly the law of (W(c_1) .. W(c_{S-1}),
 * W(1)), W a standard Brownian motion: the stages read the path itself and the step's
 * increment keeps its law N(0, h). T = M^-1 L with M the (lower triangular) map from the
 * normals to those values and L L^T = min(c_i, c_j) built from the nodes' sorted
 * increments. Returns PG_OK, or PG_EINPUT when the table cannot (a zero on M's diagonal,
 * a negative node, fewer than one stage or a deterministic table): every registered
 * stochastic table can (tests/unit/test_srk_path.c). docs/models.md 2.1. */
int pg_srk_path_transform(const pg_srk_table *tab, double T[PG_SRK_MAX_STAGES][PG_SRK_MAX_STAGES]);

/* Add stage s's noise to its K (ks, already h times the drift): sqrt(q_s h) gain z, with path
 * entries reading their normals through the path transform. The one definition both
 * pg_srk_step and the exponential stepper (srk_exp.c) use. */
void pg_srk_add_stage_noise(const pg_srk_table *tab, const pg_sde *sde, int s, double h, const double *z,
                            const pg_srk_work *w, double *ks, int lanes);

/* The same for one state row: ki is row `row` of stage s's K (h times the drift), and the
 * row's entries are added in entry order, as pg_srk_add_stage_noise adds them. */
void pg_srk_add_stage_noise_row(const pg_srk_table *tab, const pg_sde *sde, int s, double h, const double *z,
                                const pg_srk_work *w, int row, double *ki, int lanes);

/* One step of size h from t. z[(stage*n_noise + j)*stride + l] are standard normals
 * (ignored, may be NULL, when the table or the SDE has no noise); entries with path set
 * read them through pg_srk_path_transform. */
void pg_srk_step(const pg_srk_table *tab, const pg_sde *sde, double t, double h, double *x,
                 const double *z, pg_srk_work *w, int lanes);

#endif
