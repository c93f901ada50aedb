/* The model interface: a const table of functions per model (like GSL's step types) and
 * the schema of its settings. A model turns its typed settings (one design point) into
 * coefficients (setup) and evaluates its drift and observables for a batch of lanes laid
 * out structure-of-arrays, x[i*stride + l]. It knows nothing of MPI, HDF5 or the job
 * file's syntax. Every size is the model's own choice at setup; nothing is capped here.
 *
 * Adding a model: one source file defining `const pg_model_type pg_model_<name>` and one
 * line in models/registry.def. */
#ifndef PG_MODEL_H
#define PG_MODEL_H

#include "core/error.h"
#include "core/schema.h"
#include "core/stats.h"

/* What an excitation hands a model, and what a model reads: they must agree. */
typedef enum pg_channel {
    PG_CHANNEL_NONE = 0,
    PG_CHANNEL_GROUND_ACCEL, /* one row: the ground acceleration, in the model's units */
    /* n_load rows: the load at each of the model's load points (in the model's units), which
     * the model projects on its degrees of freedom; expose gives those points' velocities */
    PG_CHANNEL_LOAD
} pg_channel;

/* A named coefficient block written to /coefficients/<name> ([P] + dims). */
typedef struct pg_coefficient {
    char name[32];
    int rank;    /* 0: scalar per point; 1: [d0]; 2: [d0][d1] */
    int dims[2];
    double *values;
} pg_coefficient;

typedef struct pg_observable {
    char name[32];
    char units[24];
    char description[128];
    unsigned reducers;  /* PG_REDUCE_* bits (core/stats.h): the statistics that apply */
    /* optional, 0 by default: set by setup when this design point lacks the part the
     * observable describes (branch 3 of a column with 2 branches), whose value is then a
     * placeholder 0 -- such a point is no candidate in the observable's rankings */
    int absent;
} pg_observable;

typedef struct pg_model pg_model;

typedef struct pg_model_type {
    pg_schema schema;
    /* sweep shorthands: pairs (name in the sweep group, setting), NULL-terminated; any other
     * top-level sweep name X means model.X */
    const char *const *sweep_aliases;
    /* params is the model's typed settings struct for one design point */
    int (*setup)(const void *params, pg_model *m, pg_error *err);
    /* dx = f(t, x) for the structural states. input holds n_input rows of the excitation's
     * output (e.g. the ground acceleration), aux the per-lane auxiliary state, scratch
     * scratch_rows rows; every row is `stride` long. */
    void (*drift)(const pg_model *m, double t, const double *x, const double *aux,
                  const double *input, double *dx, double *scratch, int lanes, int stride);
    void (*observe)(const pg_model *m, const double *x, const double *aux, double *obs,
                    int lanes, int stride);
    /* optional: observe with the excitation's output at the same instant in `input` (n_input
     * rows), for observables that contain the load itself (the absolute acceleration of a
     * loaded floor); when set, the run calls it instead of observe after every step */
    void (*observe_input)(const pg_model *m, const double *x, const double *aux, const double *input,
                          double *obs, int lanes, int stride);
    /* optional: once per step, after the step, e.g. a control command (aux rows). It is also
     * where a model refuses a state (a collapse, a state outside the model's validity): it
     * writes reason k (1-based, refusal_reasons[k-1]) into lane l of aux row
     * m->refusal_row, and the run leaves the realization out from that step on, counted in
     * /results/diverged, as it does a non-finite one -- instead of the model writing NaN.
     * Refusal belongs here, not in drift or observe: drift also runs on the stages of a
     * step, which are not states of the realization, and observe runs on the state update
     * has just seen. A reason once written stays (the row is the model's; the run only reads
     * it); drift may read it to freeze a refused lane. */
    void (*update)(const pg_model *m, double t, const double *x, double *aux, int lanes,
                   int stride);
    /* the reasons update may give, NULL-terminated (NULL: the model refuses nothing);
     * `pagoda settings MODEL` lists them */
    const char *const *refusal_reasons;
    /* optional: n_expose rows an excitation may read (e.g. the velocity for wind lift) */
    void (*expose)(const pg_model *m, const double *x, double *out, int lanes, int stride);
    /* frees what setup allocated in m->impl (also after a failed setup) */
    void (*release)(pg_model *m);
    /* optional: a stiff linear part L of the drift, frozen at the step's start x0 and
     * integrated exponentially (core/srk_exp.h) when setup sets m->stiff_linear; on the
     * model's stiff rows, stiff_phi1: xs <- x0 + phi1(ch L) (xs - x0), stiff_remove:
     * k <- k - h L (xj - x0). Rows of x are the model's states (the excitation's follow). */
    void (*stiff_phi1)(const pg_model *m, const double *x0, double ch, double *xs, int lanes, int stride);
    void (*stiff_remove)(const pg_model *m, const double *x0, double h, const double *xj, double *k,
                         int lanes, int stride);
    /* optional, with them: xs <- xs + scale (phi2(hL) - phi1(hL)/2)(km - k0) on the stiff rows
     * (core/srk_exp.h: the final combination's stiff order 2) */
    void (*stiff_phi2)(const pg_model *m, const double *x0, double h, const double *k0, const double *km,
                       double scale, double *xs, int lanes, int stride);
} pg_model_type;

struct pg_model {
    const pg_model_type *type;
    int n_state;                 /* structural states */
    double *initial;             /* [n_state] */
    int n_aux;                   /* per-lane auxiliary rows, not integrated */
    double *aux_initial;         /* [n_aux] */
    /* the aux row where update writes a lane's refusal reason (0: accepted), or -1 (the
     * default of pg_model_init) when the model refuses nothing; see pg_model_type.update */
    int refusal_row;
    pg_channel input;            /* what the model reads from the excitation */
    int n_input;
    int n_expose;
    /* Loads that act on the structure (wind): a model that takes them has n_load > 0 load
     * points, exposes their velocities (n_expose = n_load rows, model units) and reads
     * PG_CHANNEL_LOAD when the excitation produces it (the plan switches input then). */
    int n_load;
    double length_unit;          /* metres per model length unit */
    double load_unit;            /* physical load per model load unit (N or N/m) */
    /* [n_load] height of each load point above the base, in model length units (so metres =
     * length_unit * load_position); NULL when the model does not state them. Loads that vary
     * with height (along-wind buffeting) need them; allocated by the model, freed with it. */
    double *load_position;
    /* [n_load] the height each load point stands for, in model length units, when the model
     * takes point forces (load_unit in N: a floor's tributary storey); NULL when the load is
     * a density along the height (N/m, e.g. eb_outrigger's Gauss nodes). Loads given per unit
     * height (buffeting) are multiplied by it. Allocated by the model, freed with it. */
    double *load_length;
    int n_obs;
    pg_observable *obs;          /* [n_obs] */
    /* The model integrates in tau = time_scale * t. SI excitation is restated for tau and
     * its acceleration divided by accel_unit (L omega^2 for the beam). */
    double time_scale;
    double accel_unit;
    double max_rate;             /* fastest rate in tau units (incl. damping), for the stability guard */
    double omega_max;            /* fastest natural angular frequency in tau units, for accuracy */
    double ref_period;           /* the period (tau units) job.steps_per_period resolves */
    int n_modal;                 /* natural modes described below, for `pagoda check` */
    double *period_s;            /* [n_modal] natural periods in seconds (NaN if not physical) */
    double *damping_ratio;       /* [n_modal] modal damping ratios */
    int scratch_rows;            /* per-lane work space drift needs, in rows of stride */
    int stiff_linear;            /* nonzero: step with the type's stiff_phi1/stiff_remove */
    int n_coef, cap_coef;
    pg_coefficient *coef;
    void *impl;                  /* model-specific coefficients used by drift/observe */
};

/* The contract of setup (models/model_contract.c). The caller prepares m with pg_model_init,
 * which gives the optional fields their defaults (accel_unit, length_unit, load_unit = 1;
 * omega_max, ref_period = NaN, "not stated") and the required ones NaN or zero. Setup must
 * state: n_state > 0 and initial; n_obs > 0 named observables with their reducers; input and
 * n_input; time_scale > 0; max_rate > 0 (the fastest rate, for the stability guard); with
 * load points n_load > 0 also length_unit, load_unit and n_expose >= n_load; period_s and
 * damping_ratio for its n_modal modes. Optional: aux rows, omega_max and ref_period (the
 * accuracy guard and job.steps_per_period), load_position, coefficients, scratch rows,
 * refusal_row (then the type needs update and refusal_reasons, and the row starts at 0); the
 * type's update, expose and release may be NULL (expose is needed once n_expose > 0).
 * pg_model_validate runs after every setup and refuses, naming the model and the field, what
 * setup left unset, non-finite or inconsistent. */
void pg_model_init(pg_model *m, const pg_model_type *type);
int pg_model_validate(const pg_model *m, pg_error *err);

/* The registry (models/registry.def). */
int pg_model_type_count(void);
const pg_model_type *pg_model_type_at(int i);
const pg_model_type *pg_model_type_find(const char *name);

/* Helpers for setup functions: allocate the state, observables and aux arrays (zeroed). */
int pg_model_alloc(pg_model *m, int n_state, int n_obs, int n_aux, pg_error *err);
void pg_model_set_obs(pg_model *m, int k, const char *name, const char *units, const char *desc,
                      unsigned reducers);
int pg_model_add_scalar(pg_model *m, const char *name, double v, pg_error *err);
int pg_model_add_vector(pg_model *m, const char *name, const double *v, int n, pg_error *err);
int pg_model_add_matrix(pg_model *m, const char *name, const double *v, int n0, int n1,
                        pg_error *err);
/* For setup functions: room for n modes' periods and damping ratios. */
int pg_model_alloc_modal(pg_model *m, int n, pg_error *err);
/* A release for models whose impl is one allocation. */
void pg_model_release_impl(pg_model *m);
/* Release everything: the type's own data, then the common arrays. */
void pg_model_free(pg_model *m);

#endif
