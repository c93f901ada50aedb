#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/schema.h"

int pg_schema_choice_count(const pg_setting *s)
{
    if (!s->choices || !s->choices[0])
        return 0;
    int n = 1;
    for (const char *p = s->choices; *p; ++p)
        n += *p == '|';
    return n;
}

const char *pg_schema_choice_name(const pg_setting *s, int i, char *buf, size_t n)
{
    const char *p = s->choices;
    for (int k = 0; k < i && p; ++k) {
        p = strchr(p, '|');
        if (p)
            ++p;
    }
    if (!p || n == 0)
        return NULL;
    size_t len = strcspn(p, "|");
    if (len >= n)
        len = n - 1;
    memcpy(buf, p, len);
    buf[len] = '\0';
    return buf;
}

int pg_schema_choice_index(const pg_setting *s, const char *name)
{
    char buf[64];
    for (int i = 0; i < pg_schema_choice_count(s); ++i)
        if (strcmp(pg_schema_choice_name(s, i, buf, sizeof buf), name) == 0)
            return i;
    return -1;
}

int pg_schema_find(const pg_schema *schema, const char *name)
{
    for (int i = 0; i < schema->n_settings; ++i)
        if (strcmp(schema->settings[i].name, name) == 0)
            return i;
    return -1;
}

void pg_schema_defaults(const pg_schema *schema, void *params)
{
    memset(params, 0, schema->params_size);
    char *base = params;
    for (int i = 0; i < schema->n_settings; ++i) {
        const pg_setting *s = &schema->settings[i];
        switch (s->kind) {
        case PG_SET_REAL: *(double *)(base + s->offset) = s->def; break;
        case PG_SET_INT:
        case PG_SET_BOOL:
        case PG_SET_CHOICE: *(int *)(base + s->offset) = (int)s->def; break;
        case PG_SET_LONG: *(long *)(base + s->offset) = (long)s->def; break;
        case PG_SET_STRING:
            snprintf(base + s->offset, (size_t)s->max_count, "%s", s->def_str ? s->def_str : "");
            break;
        case PG_SET_REALS: *(int *)(base + s->count_offset) = 0; break;
        }
    }
}

const void *pg_registry_find(const void *const *types, int n, const char *name)
{
    for (int i = 0; i < n; ++i)
        if (strcmp(((const pg_schema *)types[i])->name, name) == 0)
            return types[i];
    return NULL;
}

int pg_edit_distance(const char *a, const char *b)
{
    const size_t la = strlen(a), lb = strlen(b);
    if (la > 63 || lb > 63)
        return (int)(la > lb ? la : lb);
    int row[64];
    for (size_t j = 0; j <= lb; ++j)
        row[j] = (int)j;
    for (size_t i = 1; i <= la; ++i) {
        int diag = row[0];
        row[0] = (int)i;
        for (size_t j = 1; j <= lb; ++j) {
            const int up = row[j];
            const int cost = a[i - 1] == b[j - 1] ? 0 : 1;
            int best = diag + cost;
            if (up + 1 < best)
                best = up + 1;
            if (row[j - 1] + 1 < best)
                best = row[j - 1] + 1;
            row[j] = best;
            diag = up;
        }
    }
    return row[lb];
}
