/* Jennings envelope (the Amin-Ang form as generalised by Jennings et al., thesis Eq. 2.6):
 *     e(t) = 0 (t <= 0),  (t/t1)^2 (0 < t < t1),  1 (t1 <= t <= t2),  exp(-c (t - t2)) (t > t2).
 * The thesis prints the rise as t^2/4, i.e. t1 = 2, with t2 = 4 and c = 0.268/s, the
 * defaults here, and stops its formula at t = 12; the exponential is simply continued
 * beyond (e(12) = 0.117 with those values: a cut to zero would be a step in the ground
 * acceleration). e is continuous at t1 and t2 and its maximum, 1, is the plateau. */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "excite/envelope.h"

typedef struct jennings_params {
    double t1, t2, c;
} jennings_params;

enum { J_T1, J_T2, J_C, J_COUNT };

static const pg_setting jennings_settings[J_COUNT] = {
    [J_T1] = {.name = "t1", .kind = PG_SET_REAL, .offset = offsetof(jennings_params, t1),
              .flags = PG_LO_OPEN, .lo = 0.0, .hi = NAN, .def = 2.0, .unit = "time",
              .doc = "end of the quadratic rise (t/t1)^2, in the job's time (thesis: t^2/4, t1 = 2 s)"},
    [J_T2] = {.name = "t2", .kind = PG_SET_REAL, .offset = offsetof(jennings_params, t2),
              .flags = PG_LO_OPEN, .lo = 0.0, .hi = NAN, .def = 4.0, .unit = "time",
              .doc = "end of the plateau e = 1, t2 >= t1 (thesis: 4 s)"},
    [J_C] = {.name = "c", .kind = PG_SET_REAL, .offset = offsetof(jennings_params, c),
             .lo = 0.0, .hi = NAN, .def = 0.268, .unit = "1/time",
             .doc = "decay rate of exp(-c (t - t2)) after t2, continued past the thesis' t = 12 (0: no decay)"},
};

static int jennings_check(const void *params, const unsigned char *given, int *bad, char *msg, size_t n)
{
    (void)given;
    const jennings_params *p = params;
    if (!(p->t2 >= p->t1)) {
        *bad = J_T2;
        snprintf(msg, n, "must be >= t1 = %g (got %g)", p->t1, p->t2);
        return 1;
    }
    return 0;
}

/* p = {t1, t2, c} in the model's time: times scale with tau = time_scale t, rates inversely */
static int jennings_setup(const void *params, double time_scale, pg_envelope *env, pg_error *err)
{
    (void)err;
    const jennings_params *p = params;
    memset(env->p, 0, sizeof env->p);
    env->p[0] = p->t1 * time_scale;
    env->p[1] = p->t2 * time_scale;
    env->p[2] = p->c / time_scale;
    return PG_OK;
}

static double jennings_value(const pg_envelope *env, double t)
{
    const double t1 = env->p[0], t2 = env->p[1];
    if (t <= 0.0)
        return 0.0;
    if (t < t1) {
        const double r = t / t1;
        return r * r;
    }
    if (t <= t2)
        return 1.0;
    return exp(-env->p[2] * (t - t2));
}

const pg_envelope_type pg_envelope_jennings = {
    .schema = {.name = "jennings",
               .doc = "e(t) = (t/t1)^2, then 1 on [t1, t2], then exp(-c (t - t2)) (Jennings; thesis Eq. 2.6)",
               .settings = jennings_settings, .n_settings = J_COUNT,
               .params_size = sizeof(jennings_params), .check = jennings_check},
    .setup = jennings_setup,
    .value = jennings_value,
};
