/* Statistics: the reducers, declared once, and the statistics of a work item (a block of
 * realizations of one design point) merged into a point's statistics.
 *
 * Per-lane reducers reduce one realization's history of an observable to a number (its
 * peak, the time of the peak, its time-RMS, ...); each is one entry of the type table
 * core/reducers.def. Which apply to which observable is the model's choice
 * (pg_observable.reducers); the block layout, the HDF5 datasets and the file's list of
 * reducers, and so the analysis package, all follow from this table. Ensemble sums sum_l y and sum_l y^2 at
 * every output time are kept for every observable (rms(t), mean(t), peak RMS).
 *
 * Blocks are merged in block order, so a point's statistics are bitwise independent of
 * which rank or thread computed which block. Everything of a block lives in one
 * contiguous buffer so that it can be sent over MPI as it is. */
#ifndef PG_STATS_H
#define PG_STATS_H

#include <stddef.h>

#include "core/error.h"

/* The reducers, one entry each in core/reducers.def (which documents the contract). */
typedef enum pg_reducer {
#define PG_REDUCER(ID, name, in_default) PG_REDUCE_##ID,
#include "core/reducers.def"
#undef PG_REDUCER
    PG_REDUCE_COUNT
} pg_reducer;

_Static_assert(PG_REDUCE_COUNT <= 31, "reducer masks are unsigned bit sets");
#define PG_REDUCE_BIT(r) (1u << (r))
/* What a structural response observable gets unless its model says otherwise: the entries
 * of reducers.def with in_default = 1. */
enum {
    PG_REDUCE_DEFAULT = 0
#define PG_REDUCER(ID, name, in_default) | ((in_default) ? (int)PG_REDUCE_BIT(PG_REDUCE_##ID) : 0)
#include "core/reducers.def"
#undef PG_REDUCER
};

/* How a reducer's value relates to its observable's units u and the job's time unit. */
typedef enum pg_reducer_units {
    PG_UNITS_OBSERVABLE,       /* u: a peak, a mean, a final value */
    PG_UNITS_OBSERVABLE_SQUARED, /* u^2 */
    PG_UNITS_TIME,             /* the job's time unit (s or tau): the time of a peak */
    PG_UNITS_OBSERVABLE_TIME,  /* u times the time unit: an integral over time */
    PG_UNITS_DIMENSIONLESS,    /* 1: a count or a fraction */
    PG_UNITS_COUNT
} pg_reducer_units;

/* One sample as an update sees it: the integration step (0: the initial state) and its time
 * in the job's time unit. */
typedef struct pg_reduce_sample {
    long step;
    double t;
} pg_reduce_sample;

/* What finalize knows of the history reduced: its steps after the initial state (at least 1)
 * and the step in the job's time unit. */
typedef struct pg_reduce_span {
    double n_steps;
    double dt;
} pg_reduce_span;

/* A reducer type (reducers.def). Accumulators are structure-of-arrays like the state: slot j
 * of lane l at acc[j * stride + l]. */
typedef struct pg_reducer_type {
    const char *name;          /* dataset name of the per-realization values; mean_<name>, _se */
    pg_reducer_units units;
    int slots;                 /* accumulator doubles per lane */
    void (*init)(double *acc, size_t stride, int lanes);  /* the identity of merge */
    void (*update)(double *restrict acc, size_t stride, const double *restrict y, int lanes,
                   pg_reduce_sample at);
    /* acc := acc (+) later, two consecutive spans of one lane's history, acc's first */
    void (*merge)(double *restrict acc, const double *restrict later, size_t stride, int lanes);
    void (*finalize)(const double *restrict acc, size_t stride, int lanes, pg_reduce_span span,
                     double *restrict out);
    const char *doc;
    /* NULL, or the name of a reducer whose slot 0 this one's only slot always equals (the
     * same identity and the same fold of every sample: tests/unit/test_reducers.c checks it
     * bit for bit). Where a layout keeps both for one observable, this field reads the
     * other's slot 0 and is neither initialised nor updated: one pass over the samples
     * instead of two. */
    const char *slot0_of;
} pg_reducer_type;

/* The type of reducer r, NULL when r is out of range. */
const pg_reducer_type *pg_reducer_type_of(pg_reducer r);
/* The former name of pg_reducer_type_of, kept for its callers. */
#define pg_reducer_info_of pg_reducer_type_of
/* Reducer of that name, or -1. */
int pg_reducer_by_name(const char *name);
/* The rule of units u as one line ("as the observable", ...), for the file and the docs. */
const char *pg_reducer_units_rule(pg_reducer_units u);
/* The units of a reducer's values for an observable in `obs_units` and a job in `time_unit`:
 * e.g. "m", "s", "MW s" ("1" is dimensionless). */
void pg_reducer_units_of(const pg_reducer_type *r, const char *obs_units, const char *time_unit,
                         char *out, size_t size);

/* Which (observable, reducer) pairs a run keeps per lane, in observable-major order. */
typedef struct pg_stats_layout {
    int n_obs, n_out, n_fields;
    int *field_obs;   /* [n_fields] */
    int *field_red;   /* [n_fields] */
    int *acc_row;     /* [n_fields]: first accumulator row of the field (stride doubles each) */
    int *shared;      /* [n_fields]: nonzero when the field reads another's slot 0 (slot0_of):
                       * no init, no update of its own */
    int acc_rows;     /* accumulator rows of all fields together */
} pg_stats_layout;

int pg_stats_layout_init(pg_stats_layout *lay, int n_obs, const unsigned *reducers, int n_out,
                         pg_error *err);
void pg_stats_layout_free(pg_stats_layout *lay);
/* Field index of (obs, reducer), or -1 when not kept. */
int pg_stats_layout_field(const pg_stats_layout *lay, int obs, pg_reducer r);

typedef struct pg_block_stats {
    double *buf;      /* owns everything below */
    size_t buf_len;   /* doubles in buf */
    /* header, stored at the start of buf as doubles */
    int point, block, lanes, n_valid, n_samples;
    int n_obs, n_out, n_fields;
    double *sum;      /* [n_obs][n_out] */
    double *sumsq;    /* [n_obs][n_out] */
    double *lane;     /* [n_fields][lanes], NaN for an invalid lane */
    double *samples;  /* [n_samples][n_obs][n_out], lanes 0..n_samples-1 of the block */
} pg_block_stats;

enum { PG_BLOCK_HEADER = 8 };

size_t pg_block_stats_size(int n_obs, int n_out, int n_fields, int lanes, int n_samples);
int pg_block_stats_alloc(pg_block_stats *b, int point, int block, int lanes, int n_obs, int n_out,
                         int n_fields, int n_samples, pg_error *err);
/* Re-attach the pointers to a buffer received whole (takes ownership of buf). */
int pg_block_stats_adopt(pg_block_stats *b, double *buf, size_t len, pg_error *err);
void pg_block_stats_free(pg_block_stats *b);
/* Set the number of valid lanes (field and header). */
void pg_block_stats_set_valid(pg_block_stats *b, int n_valid);

/* A point's merged statistics over R realizations. */
typedef struct pg_point_stats {
    int n_obs, n_out, n_fields, n_samples;
    long realizations, n_valid;
    int next_block;            /* blocks merged so far */
    double *sum, *sumsq;       /* [n_obs][n_out] */
    double *lane;              /* [n_fields][R] */
    double *samples;           /* [n_samples][n_obs][n_out] */
} pg_point_stats;

int pg_point_stats_init(pg_point_stats *s, int n_obs, int n_out, int n_fields, long realizations,
                        int n_samples, pg_error *err);
void pg_point_stats_free(pg_point_stats *s);
/* Add block b, whose first realization is r0; call in block order. */
void pg_point_stats_add(pg_point_stats *s, const pg_block_stats *b, long r0);

/* Ensemble figures of observable k: rms[t], mean[t], and the peak of rms with the output
 * index where it occurs (-1 when no realization is valid). */
void pg_point_stats_ensemble(const pg_point_stats *s, int k, double *rms, double *mean,
                             double *peak_rms, int *i_peak_rms);
/* Mean and standard error of field f over the valid realizations (two-pass, in
 * realization order). */
void pg_point_stats_field_mean(const pg_point_stats *s, int f, double *mean, double *se);
/* Realizations whose field f exceeds threshold, counting every diverged one (NaN) as an
 * exceedance: a runaway has left the bounded region, and leaving it out would make a
 * design that runs away more often look safer. */
long pg_point_stats_exceed_count(const pg_point_stats *s, int f, double threshold);

#endif
