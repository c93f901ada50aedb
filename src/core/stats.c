#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/stats.h"

size_t pg_block_stats_size(int n_obs, int n_out, int lanes, int n_samples)
{
    return PG_BLOCK_HEADER + 2 * (size_t)n_obs * n_out + 2 * (size_t)n_obs * lanes +
           (size_t)n_samples * n_obs * n_out;
}

static void attach(pg_block_stats *b)
{
    const size_t field = (size_t)b->n_obs * b->n_out, lane_field = (size_t)b->n_obs * b->lanes;
    b->sum = b->buf + PG_BLOCK_HEADER;
    b->sumsq = b->sum + field;
    b->peak = b->sumsq + field;
    b->time_rms = b->peak + lane_field;
    b->samples = b->time_rms + lane_field;
}

static void write_header(pg_block_stats *b)
{
    double *h = b->buf;
    h[0] = b->point; h[1] = b->block; h[2] = b->lanes; h[3] = b->n_valid;
    h[4] = b->n_samples; h[5] = b->n_obs; h[6] = b->n_out; h[7] = 0.0;
}

int pg_block_stats_alloc(pg_block_stats *b, int point, int block, int lanes, int n_obs, int n_out,
                         int n_samples, pg_error *err)
{
    memset(b, 0, sizeof *b);
    b->buf_len = pg_block_stats_size(n_obs, n_out, lanes, n_samples);
    b->buf = pg_calloc(b->buf_len, sizeof(double), err);
    if (!b->buf)
        return err->code;
    b->point = point; b->block = block; b->lanes = lanes;
    b->n_obs = n_obs; b->n_out = n_out; b->n_samples = n_samples;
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
    b->n_obs = (int)buf[5]; b->n_out = (int)buf[6];
    if (pg_block_stats_size(b->n_obs, b->n_out, b->lanes, b->n_samples) != len)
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

int pg_point_stats_init(pg_point_stats *s, int n_obs, int n_out, long realizations, int n_samples,
                        pg_error *err)
{
    memset(s, 0, sizeof *s);
    s->n_obs = n_obs; s->n_out = n_out; s->n_samples = n_samples;
    s->realizations = realizations;
    const size_t field = (size_t)n_obs * n_out, lane_field = (size_t)n_obs * realizations;
    s->sum = pg_calloc(field, sizeof(double), err);
    s->sumsq = s->sum ? pg_calloc(field, sizeof(double), err) : NULL;
    s->peak = s->sumsq ? pg_calloc(lane_field, sizeof(double), err) : NULL;
    s->time_rms = s->peak ? pg_calloc(lane_field, sizeof(double), err) : NULL;
    s->samples = s->time_rms ? pg_calloc((size_t)n_samples * field, sizeof(double), err) : NULL;
    if (!s->samples) {
        pg_point_stats_free(s);
        return PG_ERUNTIME;
    }
    return PG_OK;
}

void pg_point_stats_free(pg_point_stats *s)
{
    free(s->sum); free(s->sumsq); free(s->peak); free(s->time_rms); free(s->samples);
    memset(s, 0, sizeof *s);
}

void pg_point_stats_add(pg_point_stats *s, const pg_block_stats *b, long r0)
{
    const size_t field = (size_t)s->n_obs * s->n_out;
    for (size_t i = 0; i < field; ++i) {
        s->sum[i] += b->sum[i];
        s->sumsq[i] += b->sumsq[i];
    }
    for (int k = 0; k < s->n_obs; ++k)
        for (int l = 0; l < b->lanes; ++l) {
            s->peak[k * s->realizations + r0 + l] = b->peak[k * b->lanes + l];
            s->time_rms[k * s->realizations + r0 + l] = b->time_rms[k * b->lanes + l];
        }
    for (int j = 0; j < b->n_samples; ++j)
        memcpy(s->samples + (size_t)(r0 + j) * field, b->samples + (size_t)j * field,
               field * sizeof(double));
    s->n_valid += b->n_valid;
}

void pg_point_stats_summary(const pg_point_stats *s, int k, double *rms, double *mean,
                            pg_obs_summary *out)
{
    const double n = (double)s->n_valid;
    out->peak_rms = NAN;
    out->i_peak_rms = -1;
    for (int t = 0; t < s->n_out; ++t) {
        const size_t i = (size_t)k * s->n_out + t;
        rms[t] = n > 0 ? sqrt(s->sumsq[i] / n) : NAN;
        mean[t] = n > 0 ? s->sum[i] / n : NAN;
        if (n > 0 && (out->i_peak_rms < 0 || rms[t] > out->peak_rms)) {
            out->peak_rms = rms[t];
            out->i_peak_rms = t;
        }
    }
    /* two-pass mean and variance over the valid realizations, in realization order */
    double sp = 0.0, st = 0.0;
    const double *peak = s->peak + (size_t)k * s->realizations;
    const double *trms = s->time_rms + (size_t)k * s->realizations;
    for (long r = 0; r < s->realizations; ++r)
        if (!isnan(peak[r])) {
            sp += peak[r];
            st += trms[r];
        }
    out->mean_peak = n > 0 ? sp / n : NAN;
    out->mean_time_rms = n > 0 ? st / n : NAN;
    double ss = 0.0;
    for (long r = 0; r < s->realizations; ++r)
        if (!isnan(peak[r]))
            ss += (peak[r] - out->mean_peak) * (peak[r] - out->mean_peak);
    out->mean_peak_se = n > 1 ? sqrt(ss / (n - 1.0) / n) : NAN;
}
