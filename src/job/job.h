/* A job: the parsed, validated job file (after --set overrides) and its expanded
 * design space. Everything a run needs, nothing of libconfig's syntax leaks past here. */
#ifndef PG_JOB_H
#define PG_JOB_H

#include <stdint.h>

#include "core/error.h"
#include "excite/excitation.h"
#include "models/model.h"
#include "models/params.h"

typedef struct pg_job {
    char file[512];
    char name[128];
    char model[32];
    uint64_t seed;
    long realizations;
    double dt, duration;       /* in the job's time unit (s or tau) */
    char dt_where[320];        /* "file:line: job.dt" or "--set job.dt", for later checks */
    long n_steps;
    int output_every;
    int n_out;                 /* output times, t = 0 included */
    char integrator[32];
    int block;
    int common_random_numbers;

    pg_params model_params;    /* model.* settings, defaults filled in */
    char form[16];
    int modes;

    pg_excitation excitation;  /* as given (SI or dimensionless) */
    int units_si;

    int per_realization;
    int samples;
    double divergence_bound;

    int n_points;
    pg_point *points;
    int max_outriggers;
    int has_mode_axis;

    char *job_text;            /* the job as run, libconfig syntax */
} pg_job;

/* Read, override (each set[i] is "path=value"), validate, expand. Input errors are
 * PG_EINPUT with a one-line message naming file, line and setting. */
int pg_job_load(pg_job *job, const char *path, int n_set, char *const *set, pg_error *err);
void pg_job_free(pg_job *job);

#endif
