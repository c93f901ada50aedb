/* Deterministic time-modulating envelopes of non-stationary ground motion, as component
 * types with their own settings (excitation.envelope.type and its keys). An envelope is
 * set up in the model's time and evaluated once per stage for all lanes. */
#ifndef PG_ENVELOPE_H
#define PG_ENVELOPE_H

#include "core/error.h"
#include "core/schema.h"

typedef struct pg_envelope pg_envelope;

typedef struct pg_envelope_type {
    pg_schema schema;
    /* params: the type's settings, rates per unit of the job's time; time_scale: the
     * model's tau = time_scale * t (1 when the job is in the model's time already) */
    int (*setup)(const void *params, double time_scale, pg_envelope *env, pg_error *err);
    double (*value)(const pg_envelope *env, double t);
} pg_envelope_type;

struct pg_envelope {
    const pg_envelope_type *type;
    double p[8];    /* the type's constants in the model's time */
};

int pg_envelope_type_count(void);
const pg_envelope_type *pg_envelope_type_at(int i);
const pg_envelope_type *pg_envelope_type_find(const char *name);

static inline double pg_envelope_value(const pg_envelope *env, double t)
{
    return env->type ? env->type->value(env, t) : 1.0;
}

/* Shinozuka-Sato constants for 0 < beta1 < beta2 (thesis Eqs. 2.4-2.5):
 * p = {beta1, beta2, e0, t_max}. Exposed for tests and the excitation tools. */
void pg_envelope_shinozuka_sato(pg_envelope *env, double beta1, double beta2);

#endif
