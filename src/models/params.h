/* Named model settings handed from the job layer to a model, so that models never see
 * the job file's syntax: a flat list of (name, numbers or a string). */
#ifndef PG_PARAMS_H
#define PG_PARAMS_H

#define PG_PARAMS_MAX 48
#define PG_PARAM_MAX_VALUES 16

typedef struct pg_param {
    char name[48];          /* e.g. "C_d", "override.beta" */
    int n;                  /* number of values; 0 for a string */
    double v[PG_PARAM_MAX_VALUES];
    char str[48];
} pg_param;

typedef struct pg_params {
    int count;
    pg_param item[PG_PARAMS_MAX];
} pg_params;

const pg_param *pg_params_find(const pg_params *p, const char *name);
/* The first value of a numeric setting, or fallback when it is absent. */
double pg_params_number(const pg_params *p, const char *name, double fallback);
const char *pg_params_string(const pg_params *p, const char *name, const char *fallback);
/* Add or replace; returns 0, or -1 when the list is full or the value too long. */
int pg_params_set_numbers(pg_params *p, const char *name, const double *v, int n);
int pg_params_set_string(pg_params *p, const char *name, const char *s);

#endif
