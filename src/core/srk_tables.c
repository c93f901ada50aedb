/* The integrators as coefficient tables. */
#include <stddef.h>
#include <string.h>

#include "core/srk.h"

/* Kasdin (1995), 4-stage time-varying SRK4 for additive noise; thesis Table 3.2
 * (a51..a54 are the final weights b). sum b = 1, sum b c = 1/2, sum b^2 q = 1. */
static const pg_srk_table kasdin_srk4 = {
    .name = "kasdin_srk4",
    .description = "Kasdin's 4-stage time-varying stochastic Runge-Kutta (default)",
    .stages = 4,
    .stochastic = 1,
    .a = {{0, 0, 0, 0},
          {0.66667754298442, 0, 0, 0},
          {0.63493935027993, 0.00342761715422, 0, 0},
          {-2.32428921184321, 2.69723745129487, 0.29093673271592, 0}},
    .b = {0.25001351164789, 0.67428574806272, -0.00831795169360, 0.08401868181222},
    .q = {3.99956364361748, 1.64524970733585, 1.59330355118722, 0.26330006501868},
};

static const pg_srk_table euler_maruyama = {
    .name = "euler_maruyama",
    .description = "Euler-Maruyama (strong order 1/2, weak order 1)",
    .stages = 1,
    .stochastic = 1,
    .a = {{0}},
    .b = {1.0},
    .q = {1.0},
};

static const pg_srk_table rk4 = {
    .name = "rk4",
    .description = "classical 4th-order Runge-Kutta, deterministic runs only",
    .stages = 4,
    .stochastic = 0,
    .a = {{0, 0, 0, 0}, {0.5, 0, 0, 0}, {0, 0.5, 0, 0}, {0, 0, 1.0, 0}},
    .b = {1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0},
    .q = {0, 0, 0, 0},
};

static const pg_srk_table *const all_tables[] = {&kasdin_srk4, &euler_maruyama, &rk4, NULL};

const pg_srk_table *pg_srk_table_find(const char *name)
{
    for (int i = 0; all_tables[i]; ++i)
        if (strcmp(all_tables[i]->name, name) == 0)
            return all_tables[i];
    return NULL;
}

const pg_srk_table *pg_srk_table_at(int i)
{
    for (int k = 0; all_tables[k]; ++k)
        if (k == i)
            return all_tables[k];
    return NULL;
}
