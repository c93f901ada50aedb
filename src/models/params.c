#include <stdio.h>
#include <string.h>

#include "models/params.h"

const pg_param *pg_params_find(const pg_params *p, const char *name)
{
    for (int i = 0; i < p->count; ++i)
        if (strcmp(p->item[i].name, name) == 0)
            return &p->item[i];
    return NULL;
}

double pg_params_number(const pg_params *p, const char *name, double fallback)
{
    const pg_param *q = pg_params_find(p, name);
    return (q && q->n > 0) ? q->v[0] : fallback;
}

const char *pg_params_string(const pg_params *p, const char *name, const char *fallback)
{
    const pg_param *q = pg_params_find(p, name);
    return (q && q->n == 0) ? q->str : fallback;
}

static pg_param *slot(pg_params *p, const char *name)
{
    if (strlen(name) >= sizeof p->item[0].name)
        return NULL;
    pg_param *q = (pg_param *)pg_params_find(p, name);
    if (!q) {
        if (p->count == PG_PARAMS_MAX)
            return NULL;
        q = &p->item[p->count++];
        memset(q, 0, sizeof *q);
        snprintf(q->name, sizeof q->name, "%s", name);
    }
    return q;
}

int pg_params_set_numbers(pg_params *p, const char *name, const double *v, int n)
{
    pg_param *q = n <= PG_PARAM_MAX_VALUES ? slot(p, name) : NULL;
    if (!q)
        return -1;
    q->n = n;
    for (int i = 0; i < n; ++i)
        q->v[i] = v[i];
    q->str[0] = '\0';
    return 0;
}

int pg_params_set_string(pg_params *p, const char *name, const char *s)
{
    pg_param *q = strlen(s) < sizeof p->item[0].str ? slot(p, name) : NULL;
    if (!q)
        return -1;
    q->n = 0;
    snprintf(q->str, sizeof q->str, "%s", s);
    return 0;
}
