#include <math.h>

#include "excite/envelope.h"

void pg_envelope_none(pg_envelope *env)
{
    env->kind = PG_ENVELOPE_NONE;
    env->beta1 = env->beta2 = 0.0;
    env->e0 = 1.0;
    env->t_max = 0.0;
}

void pg_envelope_shinozuka_sato(pg_envelope *env, double beta1, double beta2)
{
    env->kind = PG_ENVELOPE_SHINOZUKA_SATO;
    env->beta1 = beta1;
    env->beta2 = beta2;
    env->t_max = log(beta2 / beta1) / (beta2 - beta1);
    env->e0 = 1.0 / (exp(-beta1 * env->t_max) - exp(-beta2 * env->t_max));
}

void pg_envelope_rescale_time(pg_envelope *env, double omega)
{
    if (env->kind == PG_ENVELOPE_SHINOZUKA_SATO)
        pg_envelope_shinozuka_sato(env, env->beta1 / omega, env->beta2 / omega);
}

double pg_envelope_value(const pg_envelope *env, double t)
{
    switch (env->kind) {
    case PG_ENVELOPE_SHINOZUKA_SATO:
        return t <= 0.0 ? 0.0 : env->e0 * (exp(-env->beta1 * t) - exp(-env->beta2 * t));
    case PG_ENVELOPE_NONE:
    default:
        return 1.0;
    }
}
