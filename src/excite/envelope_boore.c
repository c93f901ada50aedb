/* Boore envelope (thesis Eq. 2.7): e(t) = a t^b exp(-c t) H(t), a gamma-function shape
 * maximal at t = b/c with the value a (b/c)^b e^-b. The defaults are the Saragoni-Hart
 * values the thesis uses, a = 0.117, b = 1.825, c = 0.277/s; with them the maximum is
 * 0.589 at 6.59 s, not 1, and the thesis' a is kept as printed. normalise = true replaces
 * a by (c/b)^b e^b so that the maximum is 1, like the other envelopes. */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "excite/envelope.h"

typedef struct boore_params {
    double a, b, c;
    int normalise;
} boore_params;

static const pg_setting boore_settings[] = {
    {.name = "a", .kind = PG_SET_REAL, .offset = offsetof(boore_params, a), .flags = PG_LO_OPEN,
     .lo = 0.0, .hi = NAN, .def = 0.117, .unit = "time^-b",
     .doc = "amplitude (Saragoni-Hart 0.117: max e = 0.589 with the default b, c); ignored when normalise = true"},
    {.name = "b", .kind = PG_SET_REAL, .offset = offsetof(boore_params, b), .flags = PG_LO_OPEN,
     .lo = 0.0, .hi = NAN, .def = 1.825, .unit = "1",
     .doc = "power of the rise t^b"},
    {.name = "c", .kind = PG_SET_REAL, .offset = offsetof(boore_params, c), .flags = PG_LO_OPEN,
     .lo = 0.0, .hi = NAN, .def = 0.277, .unit = "1/time",
     .doc = "decay rate of exp(-c t), per unit of the job's time; the maximum is at t = b/c"},
    {.name = "normalise", .kind = PG_SET_BOOL, .offset = offsetof(boore_params, normalise),
     .def = 0, .unit = "",
     .doc = "rescale to a maximum of 1 at t = b/c (a is then ignored); false keeps the thesis' a"},
};

/* p = {a, b, c, t_max} in the model's time: with t = tau/s, a t^b e^{-ct} = (a s^-b) tau^b
 * e^{-(c/s) tau} */
static int boore_setup(const void *params, double time_scale, pg_envelope *env, pg_error *err)
{
    (void)err;
    const boore_params *p = params;
    const double b = p->b, c = p->c / time_scale;
    memset(env->p, 0, sizeof env->p);
    env->p[0] = p->normalise ? pow(c / b, b) * exp(b) : p->a * pow(time_scale, -b);
    env->p[1] = b;
    env->p[2] = c;
    env->p[3] = b / c;
    return PG_OK;
}

static double boore_value(const pg_envelope *env, double t)
{
    return t <= 0.0 ? 0.0 : env->p[0] * pow(t, env->p[1]) * exp(-env->p[2] * t);
}

const pg_envelope_type pg_envelope_boore = {
    .schema = {.name = "boore",
               .doc = "e(t) = a t^b exp(-c t) for t > 0 (Boore; thesis Eq. 2.7, Saragoni-Hart values)",
               .settings = boore_settings, .n_settings = PG_COUNT_OF(boore_settings),
               .params_size = sizeof(boore_params)},
    .setup = boore_setup,
    .value = boore_value,
};
