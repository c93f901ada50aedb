#include <stddef.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/rng.h"
#include "excite/excitation.h"

#define PG_EXCITATION(id) extern const pg_excitation_type pg_excitation_##id;
#include "excite/registry.def"
#undef PG_EXCITATION

/* pg_registry_find reads each type through its first member */
_Static_assert(offsetof(pg_excitation_type, schema) == 0, "the schema must be the first member");

static const pg_excitation_type *const registry[] = {
#define PG_EXCITATION(id) &pg_excitation_##id,
#include "excite/registry.def"
#undef PG_EXCITATION
};

PG_REGISTRY_FUNCTIONS(pg_excitation_type, pg_excitation_type, registry)

int pg_excitation_setup(const pg_excitation_type *type, const void *params, const pg_excitation_parts *parts,
                        const pg_time_map *tm, pg_excitation *ex, pg_error *err)
{
    static const pg_excitation_parts defaults;
    if (!parts)
        parts = &defaults;
    memset(ex, 0, sizeof *ex);
    ex->type = type;
    if (type->setup(params, tm, ex, err))
        return err->code;
    if (ex->n_state > 0 && !type->drift)
        return PG_FAIL(err, PG_ERUNTIME, "excitation %s: %d filter states but no drift (only a stateless "
                       "excitation may leave drift NULL)", type->schema.name, ex->n_state);
    /* the source's states, lane rows and start normals follow the filter's */
    ex->source = parts->source ? parts->source : pg_source_white();
    char ok[256];
    if (pg_excitation_source_refused(type, ex->source, ok, sizeof ok))
        return PG_FAIL(err, PG_EINPUT, "excitation.noise.type = \"%s\": excitation.type = \"%s\" is the "
                       "driving noise itself and needs one of finite variance: %s", ex->source->schema.name,
                       type->schema.name, ok);
    ex->source_state = ex->n_state;
    ex->source_lane = ex->n_lane;
    ex->source_normal = ex->n_lane_normals;
    if (ex->n_drive > 0 && ex->source->setup(parts->source_params, tm, ex, err))
        return err->code;
    if (type->uses_envelope && parts->envelope) {
        ex->envelope.type = parts->envelope;
        if (parts->envelope->setup(parts->envelope_params, tm->si ? tm->time_scale : 1.0, &ex->envelope, err))
            return err->code;
    }
    ex->generator = parts->generator;
    if (ex->generator && ex->generator->setup &&
        ex->generator->setup(parts->generator_params, tm, ex, err))
        return err->code;
    return PG_OK;
}

void pg_excitation_free(pg_excitation *ex)
{
    if (ex->generator && ex->generator->release)
        ex->generator->release(ex);
    if (ex->source && ex->source->release)
        ex->source->release(ex);
    if (ex->type && ex->type->release)
        ex->type->release(ex);
    free(ex->entry);
    free(ex->drive);
    memset(ex, 0, sizeof *ex);
}

void pg_excitation_drift(const pg_excitation *ex, double t, const double *xe, const double *lane,
                         const double *feedback, double *dxe, int lanes, int stride)
{
    if (ex->generated)
        return; /* no states */
    if (ex->type->drift)
        ex->type->drift(ex, t, xe, lane, feedback, dxe, lanes, stride);
    if (ex->n_drive > 0 && ex->source->drift)
        ex->source->drift(ex, t, xe, lane, dxe, lanes, stride);
}

void pg_excitation_output(const pg_excitation *ex, double t, const double *xe, const double *lane,
                          const double *feedback, double *out, int lanes, int stride)
{
    /* the envelope is evaluated once per stage for all lanes */
    const double e = pg_envelope_value(&ex->envelope, t);
    if (ex->generated)
        ex->generator->output(ex, t, e, lane, out, lanes, stride);
    else
        ex->type->output(ex, t, e, xe, lane, feedback, out, lanes, stride);
}

int pg_excitation_has_psd(const pg_excitation *ex)
{
    return ex->type->psd && (ex->n_drive == 0 || ex->source->shape);
}

double pg_excitation_psd(const pg_excitation *ex, double omega)
{
    if (!pg_excitation_has_psd(ex))
        return 0.0;
    const double s = ex->type->psd(ex, omega);
    return ex->n_drive > 0 ? s * ex->source->shape(ex, omega) : s;
}

int pg_excitation_drive(pg_excitation *ex, int row, double S0, pg_error *err)
{
    if (!(S0 > 0.0))
        return PG_OK;
    pg_drive *d = realloc(ex->drive, (size_t)(ex->n_drive + 1) * sizeof *d);
    if (!d)
        return PG_FAIL(err, PG_ERUNTIME, "out of memory");
    ex->drive = d;
    ex->drive[ex->n_drive++] = (pg_drive){.row = row, .S0 = S0};
    return PG_OK;
}

void pg_excitation_drive_value(const pg_excitation *ex, int d, const double *xe, const double *lane,
                               double *out, int lanes, int stride)
{
    ex->source->value(ex, d, xe, lane + (size_t)ex->source_lane * stride, out, lanes, stride);
}

int pg_excitation_source_refused(const pg_excitation_type *type, const pg_source_type *source, char *ok,
                                 size_t n)
{
    if (!type->reads_drive || source->value)
        return 0;
    /* name the sources that would do, so the message can say what to write instead */
    size_t used = 0;
    int k = 0;
    ok[0] = '\0';
    for (int i = 0; i < pg_source_type_count() && used < n; ++i)
        if (pg_source_type_at(i)->value)
            used += (size_t)snprintf(ok + used, n - used, "%s\"%s\"", k++ ? " or " : "",
                                     pg_source_type_at(i)->schema.name);
    return 1;
}

int pg_excitation_alloc_entries(pg_excitation *ex, int n, pg_error *err)
{
    ex->entry = pg_calloc((size_t)(n > 0 ? n : 1), sizeof *ex->entry, err);
    if (!ex->entry)
        return err->code;
    ex->n_entries = n;
    return PG_OK;
}

void pg_excitation_white_noise(pg_excitation *ex, int e, int row, int noise, double S0)
{
    ex->entry[e].row = row;
    ex->entry[e].noise = noise;
    ex->entry[e].gain = -1.0 * sqrt(2.0 * M_PI * S0);
}

void pg_excitation_filter_drift(double omega, double zeta, const double *x, const double *v, double *dx,
                                double *dv, int lanes)
{
    const double k1 = 2.0 * zeta * omega, k0 = omega * omega;
    const double *restrict xf = x, *restrict vf = v;
    double *restrict dxf = dx, *restrict dvf = dv;
    for (int l = 0; l < lanes; ++l) {
        dxf[l] = vf[l];
        dvf[l] = -k1 * vf[l] - k0 * xf[l];
    }
}

void pg_excitation_release_impl(pg_excitation *ex)
{
    free(ex->impl);
    ex->impl = NULL;
}

void pg_excitation_start(const pg_excitation *ex, const pg_rng *rng, uint32_t r0, double *z,
                         double *xe, double *lane, int lanes, int stride)
{
    const int source_start = !ex->generated && ex->n_drive > 0 && ex->source->start;
    const int generator_start = ex->generated && ex->generator->start;
    if (!ex->type->start && !source_start && !generator_start)
        return;
    if (ex->n_lane_normals > 0)
        pg_rng_normals(rng, PG_RNG_START_STEP, r0, lanes, ex->n_lane_normals, stride, z);
    if (generator_start) {
        ex->generator->start(ex, z, lane, lanes, stride);
        return;
    }
    if (ex->type->start)
        ex->type->start(ex, z, xe, lane, lanes, stride);
    if (source_start)
        ex->source->start(ex, z + (size_t)ex->source_normal * stride, xe,
                          lane + (size_t)ex->source_lane * stride, lanes, stride);
}
