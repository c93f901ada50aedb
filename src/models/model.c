#include <stdio.h>
#include <string.h>

#include "models/model.h"

static const pg_model_type *const registry[] = {&pg_model_eb_outrigger, NULL};

const pg_model_type *pg_model_type_find(const char *name)
{
    for (int i = 0; registry[i]; ++i)
        if (strcmp(registry[i]->name, name) == 0)
            return registry[i];
    return NULL;
}

pg_coefficient *pg_model_add_coefficient(pg_model *m, const char *name, int rank, int d0, int d1)
{
    if (m->n_coef == PG_MODEL_MAX_COEF)
        return NULL;
    pg_coefficient *c = &m->coef[m->n_coef++];
    memset(c, 0, sizeof *c);
    snprintf(c->name, sizeof c->name, "%s", name);
    c->rank = rank;
    c->dims[0] = rank >= 1 ? d0 : 1;
    c->dims[1] = rank >= 2 ? d1 : 1;
    return c;
}
