/* The model interface: a const table of functions per model (like GSL's step types).
 * A model turns a design point into coefficients (setup) and evaluates its drift and
 * observables for a batch of lanes (x[i*stride + l]). It knows nothing of MPI, HDF5
 * or the job file's syntax. */
#ifndef PG_MODEL_H
#define PG_MODEL_H

#include "core/error.h"
#include "models/params.h"

#define PG_MAX_OUTRIGGERS 5
#define PG_MODEL_MAX_STATE 16
#define PG_MODEL_MAX_OBS 8
#define PG_MODEL_MAX_COEF 12

/* One design point: the values of the swept settings. */
typedef struct pg_point {
    int index;
    int n_outriggers;
    double position[PG_MAX_OUTRIGGERS]; /* x_i / L */
    int mode;                           /* 0 when not applicable */
} pg_point;

/* A named coefficient block written to /coefficients/<name> ([P] + dims). */
typedef struct pg_coefficient {
    char name[24];
    int rank;    /* 0: scalar per point; 1: [d0]; 2: [d0][d1] */
    int dims[2];
    double values[PG_MODEL_MAX_STATE * PG_MODEL_MAX_STATE / 4 + 1]; /* up to 5x5 */
} pg_coefficient;

typedef struct pg_observable {
    char name[16];
    char units[16];
    char description[96];
} pg_observable;

typedef struct pg_model pg_model;

typedef struct pg_model_type {
    const char *name;
    int (*setup)(const pg_params *prm, const pg_point *pt, pg_model *m, pg_error *err);
    /* dx = f(t, x) for the structural states; acc[l] is the ground acceleration in the
     * model's units; scratch holds m->scratch_rows * stride doubles. */
    void (*drift)(const pg_model *m, double t, const double *x, const double *acc, double *dx,
                  double *scratch, int lanes, int stride);
    void (*observe)(const pg_model *m, const double *x, double *obs, int lanes, int stride);
    /* frees what setup allocated in m->impl (also after a failed setup) */
    void (*release)(pg_model *m);
} pg_model_type;

struct pg_model {
    const pg_model_type *type;
    int n_state;                 /* structural states */
    int n_obs;
    pg_observable obs[PG_MODEL_MAX_OBS];
    double initial[PG_MODEL_MAX_STATE];
    /* The model integrates in tau = time_scale * t. SI excitation is restated for tau and
     * its acceleration divided by accel_unit (L omega^2 for the beam). */
    double time_scale;
    double accel_unit;
    double max_rate;             /* fastest natural rate in tau units, for step guards */
    int scratch_rows;            /* per-lane work space drift needs, in rows of stride */
    int n_coef;
    pg_coefficient coef[PG_MODEL_MAX_COEF];
    void *impl;                  /* model-specific coefficients used by drift/observe */
};

const pg_model_type *pg_model_type_find(const char *name);

/* Helpers for setup functions. */
pg_coefficient *pg_model_add_coefficient(pg_model *m, const char *name, int rank, int d0, int d1);

extern const pg_model_type pg_model_eb_outrigger;

#endif
