#include <math.h>
#include <stdio.h>
#include <string.h>

#include "job/exceedance.h"

int pg_exceedance_load(const pg_cfg *c, const config_setting_t *output, pg_job *job, pg_error *err)
{
    config_setting_t *g = output ? config_setting_get_member(output, "exceedance") : NULL;
    if (!g)
        return PG_OK;
    if (config_setting_type(g) != CONFIG_TYPE_GROUP)
        return pg_setting_fail(c, g, err, "must be a group { OBSERVABLE = THRESHOLD; ... }");
    const int n = config_setting_length(g);
    if (n == 0)
        return PG_OK;
    job->exceed = pg_calloc((size_t)n, sizeof *job->exceed, err);
    if (!job->exceed)
        return err->code;
    for (int i = 0; i < n; ++i) {
        const config_setting_t *s = config_setting_get_elem(g, (unsigned)i);
        const char *name = config_setting_name(s);
        const int type = config_setting_type(s);
        if (type != CONFIG_TYPE_INT && type != CONFIG_TYPE_INT64 && type != CONFIG_TYPE_FLOAT)
            return pg_setting_fail(c, s, err, "must be a number: the threshold of max_t |%s|, in its units",
                                   name ? name : "y");
        const double v = type == CONFIG_TYPE_FLOAT ? config_setting_get_float(s)
                                                   : (double)config_setting_get_int64(s);
        if (!isfinite(v) || !(v > 0.0))
            return pg_setting_fail(c, s, err, "must be a finite number > 0 (got %g)", v);
        pg_exceedance *e = &job->exceed[job->n_exceed];
        if (!name || strlen(name) >= sizeof e->name)
            return pg_setting_fail(c, s, err, "observable name longer than %zu characters", sizeof e->name - 1);
        snprintf(e->name, sizeof e->name, "%s", name);
        e->threshold = v;
        pg_setting_where(c, s, e->where, sizeof e->where);
        ++job->n_exceed;
    }
    return PG_OK;
}
