#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "job/sweep.h"

#define MAX_AXIS_VALUES 4096
#define MAX_AXES 4

typedef enum { AXIS_POSITION, AXIS_POSITIONS, AXIS_MODE } axis_kind;

typedef struct axis {
    axis_kind kind;
    int count;
    /* AXIS_POSITION / AXIS_MODE: value[i]; AXIS_POSITIONS: n[i] positions in pos[i][] */
    double *value;
    int *n;
    double (*pos)[PG_MAX_OUTRIGGERS];
} axis;

static int check_position(const pg_cfg *c, const config_setting_t *s, double x, pg_error *err)
{
    if (!(x > 0.0 && x <= 1.0))
        return pg_setting_fail(c, s, err, "outrigger position x/L = %g is outside (0, 1]", x);
    return PG_OK;
}

/* A numeric axis: an array of values or a { from; to; step; } range (inclusive). */
static int numeric_axis(const pg_cfg *c, const config_setting_t *s, int integer, axis *ax,
                        pg_error *err)
{
    ax->value = pg_calloc(MAX_AXIS_VALUES, sizeof(double), err);
    if (!ax->value)
        return err->code;
    if (config_setting_type(s) == CONFIG_TYPE_GROUP) {
        static const char *const keys[] = {"from", "to", "step", NULL};
        double from = 0, to = 0, step = 0;
        if (pg_settings_only(c, s, keys, err) ||
            pg_get_double(c, s, "from", 1, NAN, 0, NAN, &from, err) ||
            pg_get_double(c, s, "to", 1, from, 0, NAN, &to, err) ||
            pg_get_double(c, s, "step", 1, 0.0, 1, NAN, &step, err))
            return err->code;
        double span = (to - from) / step;
        if (span + 1 > MAX_AXIS_VALUES)
            return pg_setting_fail(c, s, err, "range has more than %d values", MAX_AXIS_VALUES);
        ax->count = (int)floor(span + 1e-9) + 1;
        for (int i = 0; i < ax->count; ++i)
            ax->value[i] = from + i * step;
        /* from + n*step can overshoot `to` by an ulp (0.09 + 13*0.07 > 1.0): the last value
         * is `to` itself when the range ends there */
        if (fabs(ax->value[ax->count - 1] - to) <= 1e-9 * step)
            ax->value[ax->count - 1] = to;
    } else {
        int n = 0;
        if (config_setting_type(s) != CONFIG_TYPE_ARRAY && config_setting_type(s) != CONFIG_TYPE_LIST)
            return pg_setting_fail(c, s, err, "must be an array [a, b, ...] or a range { from; to; step; }");
        if (config_setting_length(s) == 0)
            return pg_setting_fail(c, s, err, "is empty");
        if (pg_get_numbers(c, s, ax->value, MAX_AXIS_VALUES, &n, err))
            return err->code;
        ax->count = n;
    }
    for (int i = 0; integer && i < ax->count; ++i)
        if (ax->value[i] != floor(ax->value[i]))
            return pg_setting_fail(c, s, err, "must hold integers (got %g)", ax->value[i]);
    return PG_OK;
}

static int positions_axis(const pg_cfg *c, const config_setting_t *s, axis *ax, pg_error *err)
{
    int t = config_setting_type(s);
    if (t != CONFIG_TYPE_LIST && t != CONFIG_TYPE_ARRAY)
        return pg_setting_fail(c, s, err, "must be a list of arrays, e.g. ([0.277, 0.379], [0.9])");
    int len = config_setting_length(s);
    if (len == 0 || len > MAX_AXIS_VALUES)
        return pg_setting_fail(c, s, err, "must hold 1..%d position arrays", MAX_AXIS_VALUES);
    ax->count = len;
    ax->n = pg_calloc((size_t)len, sizeof *ax->n, err);
    ax->pos = ax->n ? pg_calloc((size_t)len, sizeof *ax->pos, err) : NULL;
    if (!ax->pos)
        return err->code;
    for (int i = 0; i < len; ++i) {
        const config_setting_t *e = config_setting_get_elem(s, (unsigned)i);
        if (config_setting_type(e) != CONFIG_TYPE_ARRAY && config_setting_type(e) != CONFIG_TYPE_LIST)
            return pg_setting_fail(c, e, err, "must be an array of positions [x1, x2, ...]");
        int n = config_setting_length(e);
        if (n < 1 || n > PG_MAX_OUTRIGGERS)
            return pg_setting_fail(c, e, err, "N = %d outriggers; N must be 1..%d", n, PG_MAX_OUTRIGGERS);
        if (pg_get_numbers(c, e, ax->pos[i], PG_MAX_OUTRIGGERS, &ax->n[i], err))
            return err->code;
        for (int k = 0; k < n; ++k)
            if (check_position(c, config_setting_get_elem(e, (unsigned)k), ax->pos[i][k], err))
                return err->code;
    }
    return PG_OK;
}

static void free_axes(axis *axes, int n)
{
    for (int i = 0; i < n; ++i) {
        free(axes[i].value);
        free(axes[i].n);
        free(axes[i].pos);
    }
}

static int build_axes(const pg_cfg *c, const config_setting_t *sweep, const pg_job *job,
                      axis *axes, int *n_axes, pg_error *err)
{
    *n_axes = 0;
    int have_positions = 0;
    for (int i = 0; sweep && i < config_setting_length(sweep); ++i) {
        const config_setting_t *s = config_setting_get_elem(sweep, (unsigned)i);
        const char *name = config_setting_name(s);
        axis *ax = &axes[(*n_axes)++];
        memset(ax, 0, sizeof *ax);
        if (strcmp(name, "position") == 0 || strcmp(name, "positions") == 0) {
            if (have_positions)
                return pg_setting_fail(c, s, err, "position and positions cannot both be swept");
            have_positions = 1;
            if (strcmp(name, "position") == 0) {
                ax->kind = AXIS_POSITION;
                if (numeric_axis(c, s, 0, ax, err))
                    return err->code;
                for (int k = 0; k < ax->count; ++k)
                    if (check_position(c, s, ax->value[k], err))
                        return err->code;
            } else {
                ax->kind = AXIS_POSITIONS;
                if (positions_axis(c, s, ax, err))
                    return err->code;
            }
        } else if (strcmp(name, "mode") == 0) {
            ax->kind = AXIS_MODE;
            if (strcmp(job->form, "single_mode") != 0)
                return pg_setting_fail(c, s, err, "a mode sweep needs model.form = \"single_mode\"");
            if (numeric_axis(c, s, 1, ax, err))
                return err->code;
            for (int k = 0; k < ax->count; ++k)
                if (ax->value[k] < 1 || ax->value[k] > job->modes)
                    return pg_setting_fail(c, s, err, "mode %g is outside 1..model.modes = %d",
                                           ax->value[k], job->modes);
        } else {
            return pg_setting_fail(c, s, err, "unknown sweep axis (allowed: position, positions, mode)");
        }
    }
    return PG_OK;
}

/* Fixed settings for what is not swept: model.positions, model.mode. */
static int base_point(const pg_cfg *c, const config_setting_t *model, const pg_job *job,
                      int need_positions, pg_point *base, pg_error *err)
{
    memset(base, 0, sizeof *base);
    base->mode = 1;
    long mode = 1;
    if (pg_get_long(c, model, "mode", 0, 1, job->modes, &mode, err))
        return err->code;
    base->mode = strcmp(job->form, "single_mode") == 0 ? (int)mode : 0;
    if (!need_positions)
        return PG_OK;
    const config_setting_t *s = model ? config_setting_get_member(model, "positions") : NULL;
    if (!s)
        return PG_FAIL(err, PG_EINPUT, "%s: sweep.position, sweep.positions or model.positions must "
                       "give the outrigger positions", c->file);
    int t = config_setting_type(s);
    int n = config_setting_length(s);
    if ((t == CONFIG_TYPE_ARRAY || t == CONFIG_TYPE_LIST) && (n < 1 || n > PG_MAX_OUTRIGGERS))
        return pg_setting_fail(c, s, err, "N = %d outriggers; N must be 1..%d", n, PG_MAX_OUTRIGGERS);
    if (pg_get_numbers(c, s, base->position, PG_MAX_OUTRIGGERS, &base->n_outriggers, err))
        return err->code;
    for (int k = 0; k < base->n_outriggers; ++k)
        if (check_position(c, s, base->position[k], err))
            return err->code;
    return PG_OK;
}

int pg_sweep_expand(const pg_cfg *c, pg_job *job, pg_error *err)
{
    const config_setting_t *sweep = config_lookup(&c->cfg, "sweep");
    const config_setting_t *model = config_lookup(&c->cfg, "model");
    if (sweep && config_setting_type(sweep) != CONFIG_TYPE_GROUP)
        return pg_setting_fail(c, sweep, err, "must be a group { ... }");
    axis axes[MAX_AXES];
    int n_axes = 0, rc;
    if (sweep && config_setting_length(sweep) > MAX_AXES)
        return pg_setting_fail(c, sweep, err, "at most %d axes", MAX_AXES);
    rc = build_axes(c, sweep, job, axes, &n_axes, err);
    int need_positions = 1;
    for (int a = 0; a < n_axes; ++a)
        if (axes[a].kind != AXIS_MODE)
            need_positions = 0;
    pg_point base;
    if (rc == PG_OK)
        rc = base_point(c, model, job, need_positions, &base, err);
    long total = 1;
    for (int a = 0; rc == PG_OK && a < n_axes; ++a) {
        total *= axes[a].count;
        if (total > 1000000)
            rc = PG_FAIL(err, PG_EINPUT, "%s: sweep: more than 10^6 design points", c->file);
    }
    if (rc == PG_OK) {
        job->points = pg_calloc((size_t)total, sizeof *job->points, err);
        rc = job->points ? PG_OK : err->code;
    }
    for (long p = 0; rc == PG_OK && p < total; ++p) {
        pg_point *pt = &job->points[p];
        *pt = base;
        pt->index = (int)p;
        long rest = p;
        for (int a = n_axes - 1; a >= 0; --a) {
            int i = (int)(rest % axes[a].count);
            rest /= axes[a].count;
            switch (axes[a].kind) {
            case AXIS_POSITION:
                pt->n_outriggers = 1;
                pt->position[0] = axes[a].value[i];
                break;
            case AXIS_POSITIONS:
                pt->n_outriggers = axes[a].n[i];
                memcpy(pt->position, axes[a].pos[i], sizeof pt->position);
                break;
            case AXIS_MODE:
                pt->mode = (int)axes[a].value[i];
                break;
            }
        }
        if (pt->n_outriggers > job->max_outriggers)
            job->max_outriggers = pt->n_outriggers;
    }
    for (int a = 0; a < n_axes; ++a)
        if (axes[a].kind == AXIS_MODE)
            job->has_mode_axis = 1;
    if (rc == PG_OK)
        job->n_points = (int)total;
    free_axes(axes, n_axes);
    return rc;
}
