#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/stats.h"

/* The functions and type structs of every reducer... */
#define PG_REDUCER_BODIES
#define PG_REDUCER(ID, name, in_default)
#include "core/reducers.def"
#undef PG_REDUCER
#undef PG_REDUCER_BODIES

/* ... and their table, in the order of reducers.def. */
static const pg_reducer_type *const reducers[PG_REDUCE_COUNT] = {
#define PG_REDUCER(ID, name, in_default) [PG_REDUCE_##ID] = &name##_reducer,
#include "core/reducers.def"
#undef PG_REDUCER
};

const pg_reducer_type *pg_reducer_type_of(pg_reducer r)
{
    return r >= 0 && r < PG_REDUCE_COUNT ? reducers[r] : NULL;
}

int pg_reducer_by_name(const char *name)
{
    for (int r = 0; r < PG_REDUCE_COUNT; ++r)
        if (strcmp(reducers[r]->name, name) == 0)
            return r;
    return -1;
}

const char *pg_reducer_units_rule(pg_reducer_units u)
{
    switch (u) {
    case PG_UNITS_OBSERVABLE: return "as the observable";
    case PG_UNITS_OBSERVABLE_SQUARED: return "the observable's units squared";
    case PG_UNITS_TIME: return "the job's time unit";
    case PG_UNITS_OBSERVABLE_TIME: return "the observable's units times the job's time unit";
    case PG_UNITS_DIMENSIONLESS: return "dimensionless";
    case PG_UNITS_COUNT: break;
    }
    return "unknown";
}

void pg_reducer_units_of(const pg_reducer_type *r, const char *obs_units, const char *time_unit,
                         char *out, size_t size)
{
    /* "1" is how observables say dimensionless (docs/hdf5-schema.md) */
    const int plain = obs_units[0] == '\0' || strcmp(obs_units, "1") == 0;
    switch (r->units) {
    case PG_UNITS_OBSERVABLE: snprintf(out, size, "%s", obs_units); return;
    case PG_UNITS_OBSERVABLE_SQUARED:
        if (plain)
            snprintf(out, size, "1");
        else
            snprintf(out, size, "(%s)^2", obs_units);
        return;
    case PG_UNITS_TIME: snprintf(out, size, "%s", time_unit); return;
    case PG_UNITS_OBSERVABLE_TIME:
        if (plain)
            snprintf(out, size, "%s", time_unit);
        else
            snprintf(out, size, "%s %s", obs_units, time_unit);
        return;
    case PG_UNITS_DIMENSIONLESS:
    case PG_UNITS_COUNT: break;
    }
    snprintf(out, size, "1");
}

int pg_stats_layout_init(pg_stats_layout *lay, int n_obs, const unsigned *masks, int n_out,
                         pg_error *err)
{
    memset(lay, 0, sizeof *lay);
    lay->n_obs = n_obs;
    lay->n_out = n_out;
    int n = 0;
    for (int k = 0; k < n_obs; ++k)
        for (int r = 0; r < PG_REDUCE_COUNT; ++r)
            n += (masks[k] & PG_REDUCE_BIT(r)) != 0;
    lay->field_obs = pg_calloc((size_t)(n > 0 ? n : 1), sizeof(int), err);
    lay->field_red = lay->field_obs ? pg_calloc((size_t)(n > 0 ? n : 1), sizeof(int), err) : NULL;
    lay->acc_row = lay->field_red ? pg_calloc((size_t)(n > 0 ? n : 1), sizeof(int), err) : NULL;
    lay->shared = lay->acc_row ? pg_calloc((size_t)(n > 0 ? n : 1), sizeof(int), err) : NULL;
    if (!lay->shared) {
        pg_stats_layout_free(lay);
        return PG_ERUNTIME;
    }
    for (int k = 0; k < n_obs; ++k)
        for (int r = 0; r < PG_REDUCE_COUNT; ++r)
            if (masks[k] & PG_REDUCE_BIT(r)) {
                const char *of = reducers[r]->slot0_of;
                const int host = of ? pg_reducer_by_name(of) : -1;
                lay->field_obs[lay->n_fields] = k;
                lay->field_red[lay->n_fields] = r;
                lay->shared[lay->n_fields] = host >= 0 && (masks[k] & PG_REDUCE_BIT(host)) != 0;
                if (!lay->shared[lay->n_fields]) {
                    lay->acc_row[lay->n_fields] = lay->acc_rows;
                    lay->acc_rows += reducers[r]->slots;
                }
                ++lay->n_fields;
            }
    /* a shared field reads its host's first row (the host is kept for the same observable) */
    for (int f = 0; f < lay->n_fields; ++f)
        if (lay->shared[f])
            lay->acc_row[f] = lay->acc_row[pg_stats_layout_field(lay, lay->field_obs[f],
                                                                 (pg_reducer)pg_reducer_by_name(
                                                                     reducers[lay->field_red[f]]->slot0_of))];
    return PG_OK;
}

void pg_stats_layout_free(pg_stats_layout *lay)
{
    free(lay->field_obs);
    free(lay->field_red);
    free(lay->acc_row);
    free(lay->shared);
    memset(lay, 0, sizeof *lay);
}

int pg_stats_layout_field(const pg_stats_layout *lay, int obs, pg_reducer r)
{
    for (int f = 0; f < lay->n_fields; ++f)
        if (lay->field_obs[f] == obs && lay->field_red[f] == (int)r)
            return f;
    return -1;
}

size_t pg_block_stats_size(int n_obs, int n_out, int n_fields, int lanes, int n_samples)
{
    return PG_BLOCK_HEADER + 2 * (size_t)n_obs * n_out + (size_t)n_fields * lanes +
           (size_t)n_samples * n_obs * n_out;
}

static void attach(pg_block_stats *b)
{
    const size_t field = (size_t)b->n_obs * b->n_out;
    b->sum = b->buf + PG_BLOCK_HEADER;
    b->sumsq = b->sum + field;
    b->lane = b->sumsq + field;
    b->samples = b->lane + (size_t)b->n_fields * b->lanes;
}

static void write_header(pg_block_stats *b)
{
    double *h = b->buf;
    h[0] = b->point; h[1] = b->block; h[2] = b->lanes; h[3] = b->n_valid;
    h[4] = b->n_samples; h[5] = b->n_obs; h[6] = b->n_out; h[7] = b->n_fields;
}

int pg_block_stats_alloc(pg_block_stats *b, int point, int block, int lanes, int n_obs, int n_out,
                         int n_fields, int n_samples, pg_error *err)
{
    memset(b, 0, sizeof *b);
    b->buf_len = pg_block_stats_size(n_obs, n_out, n_fields, lanes, n_samples);
    b->buf = pg_calloc(b->buf_len, sizeof(double), err);
    if (!b->buf)
        return err->code;
    b->point = point; b->block = block; b->lanes = lanes;
    b->n_obs = n_obs; b->n_out = n_out; b->n_fields = n_fields; b->n_samples = n_samples;
    attach(b);
    write_header(b);
    return PG_OK;
}

int pg_block_stats_adopt(pg_block_stats *b, double *buf, size_t len, pg_error *err)
{
    memset(b, 0, sizeof *b);
    if (len < PG_BLOCK_HEADER)
        return PG_FAIL(err, PG_ERUNTIME, "short block message (%zu doubles)", len);
    b->buf = buf;
    b->buf_len = len;
    b->point = (int)buf[0]; b->block = (int)buf[1]; b->lanes = (int)buf[2];
    b->n_valid = (int)buf[3]; b->n_samples = (int)buf[4];
    b->n_obs = (int)buf[5]; b->n_out = (int)buf[6]; b->n_fields = (int)buf[7];
    if (pg_block_stats_size(b->n_obs, b->n_out, b->n_fields, b->lanes, b->n_samples) != len)
        return PG_FAIL(err, PG_ERUNTIME, "block message of %zu doubles does not match its header", len);
    attach(b);
    return PG_OK;
}

void pg_block_stats_set_valid(pg_block_stats *b, int n_valid)
{
    b->n_valid = n_valid;
    write_header(b);
}

void pg_block_stats_free(pg_block_stats *b)
{
    free(b->buf);
    b->buf = NULL;
}

int pg_point_stats_init(pg_point_stats *s, int n_obs, int n_out, int n_fields, long realizations,
                        int n_samples, pg_error *err)
{
    memset(s, 0, sizeof *s);
    s->n_obs = n_obs; s->n_out = n_out; s->n_fields = n_fields; s->n_samples = n_samples;
    s->realizations = realizations;
    const size_t field = (size_t)n_obs * n_out;
    s->sum = pg_calloc(field ? field : 1, sizeof(double), err);
    s->sumsq = s->sum ? pg_calloc(field ? field : 1, sizeof(double), err) : NULL;
    s->lane = s->sumsq ? pg_calloc((size_t)(n_fields > 0 ? n_fields : 1) * realizations, sizeof(double), err) : NULL;
    s->samples = s->lane ? pg_calloc((size_t)n_samples * field + 1, sizeof(double), err) : NULL;
    if (!s->samples) {
        pg_point_stats_free(s);
        return PG_ERUNTIME;
    }
    return PG_OK;
}

void pg_point_stats_free(pg_point_stats *s)
{
    free(s->sum); free(s->sumsq); free(s->lane); free(s->samples);
    memset(s, 0, sizeof *s);
}

void pg_point_stats_add(pg_point_stats *s, const pg_block_stats *b, long r0)
{
    const size_t field = (size_t)s->n_obs * s->n_out;
    for (size_t i = 0; i < field; ++i) {
        s->sum[i] += b->sum[i];
        s->sumsq[i] += b->sumsq[i];
    }
    for (int f = 0; f < s->n_fields; ++f)
        memcpy(s->lane + (size_t)f * s->realizations + r0, b->lane + (size_t)f * b->lanes,
               (size_t)b->lanes * sizeof(double));
    for (int j = 0; j < b->n_samples; ++j)
        memcpy(s->samples + (size_t)(r0 + j) * field, b->samples + (size_t)j * field,
               field * sizeof(double));
    s->n_valid += b->n_valid;
    s->next_block = b->block + 1;
}

void pg_point_stats_ensemble(const pg_point_stats *s, int k, double *rms, double *mean,
                             double *peak_rms, int *i_peak_rms)
{
    const double n = (double)s->n_valid;
    *peak_rms = NAN;
    *i_peak_rms = -1;
    for (int t = 0; t < s->n_out; ++t) {
        const size_t i = (size_t)k * s->n_out + t;
        rms[t] = n > 0 ? sqrt(s->sumsq[i] / n) : NAN;
        mean[t] = n > 0 ? s->sum[i] / n : NAN;
        if (n > 0 && (*i_peak_rms < 0 || rms[t] > *peak_rms)) {
            *peak_rms = rms[t];
            *i_peak_rms = t;
        }
    }
}

void pg_point_stats_field_mean(const pg_point_stats *s, int f, double *mean, double *se)
{
    const double *v = s->lane + (size_t)f * s->realizations;
    double sum = 0.0;
    long n = 0;
    for (long r = 0; r < s->realizations; ++r)
        if (!isnan(v[r])) {
            sum += v[r];
            ++n;
        }
    *mean = n > 0 ? sum / (double)n : NAN;
    double ss = 0.0;
    for (long r = 0; r < s->realizations; ++r)
        if (!isnan(v[r]))
            ss += (v[r] - *mean) * (v[r] - *mean);
    *se = n > 1 ? sqrt(ss / ((double)n - 1.0) / (double)n) : NAN;
}

long pg_point_stats_exceed_count(const pg_point_stats *s, int f, double threshold)
{
    const double *v = s->lane + (size_t)f * s->realizations;
    long k = 0;
    for (long r = 0; r < s->realizations; ++r)
        k += isnan(v[r]) || v[r] > threshold;
    return k;
}
