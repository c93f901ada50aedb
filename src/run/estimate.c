#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/isa.h"
#include "core/rng.h"
#include "run/estimate.h"

const char *pg_cost_isa_path(void)
{
    /* the vector path this copy of the engine was compiled for (core/isa.h): the one the
     * dispatcher chose, so the costs measured on it are the ones that apply */
    return pg_isa_name(pg_isa_this_path());
}

/* The installed file lies at <prefix>/share/pagoda/costs.txt beside <prefix>/bin/pagoda. */
static int installed_cost_file(char *buf, size_t n)
{
    char exe[PATH_MAX];
    const ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (len <= 0)
        return 0;
    exe[len] = '\0';
    char *slash = strrchr(exe, '/');
    if (!slash)
        return 0;
    *slash = '\0';
    const int w = snprintf(buf, n, "%s/../share/pagoda/costs.txt", exe);
    return w > 0 && (size_t)w < n && access(buf, R_OK) == 0;
}

static int add_entry(pg_cost_table *t, const char *key, double value, int *cap, pg_error *err)
{
    for (int i = 0; i < t->n_entry; ++i)
        if (strcmp(t->entry[i].key, key) == 0) { /* a later line wins: re-measured costs append */
            t->entry[i].value = value;
            return PG_OK;
        }
    if (t->n_entry == *cap) {
        const int c = *cap ? 2 * *cap : 32;
        pg_cost_entry *e = realloc(t->entry, (size_t)c * sizeof *e);
        if (!e)
            return PG_FAIL(err, PG_ERUNTIME, "out of memory reading the cost file %s", t->source);
        t->entry = e;
        *cap = c;
    }
    snprintf(t->entry[t->n_entry].key, sizeof t->entry[t->n_entry].key, "%s", key);
    t->entry[t->n_entry++].value = value;
    return PG_OK;
}

int pg_cost_table_load(pg_cost_table *t, pg_error *err)
{
    memset(t, 0, sizeof *t);
    snprintf(t->isa, sizeof t->isa, "%s", pg_cost_isa_path());
    const char *env = getenv("PAGODA_COST_FILE");
    char path[PATH_MAX + 64] = "";
    if (env && env[0]) {
        snprintf(path, sizeof path, "%s", env);
        if (access(path, R_OK) != 0)
            return PG_FAIL(err, PG_EINPUT, "PAGODA_COST_FILE=%s: cannot read it: %s", env, strerror(errno));
    } else if (!installed_cost_file(path, sizeof path)) {
#ifdef PAGODA_SOURCE_COST_FILE
        snprintf(path, sizeof path, "%s", PAGODA_SOURCE_COST_FILE);
        if (access(path, R_OK) != 0)
            path[0] = '\0';
#else
        path[0] = '\0';
#endif
    }
    if (!path[0])
        return PG_OK;
    snprintf(t->source, sizeof t->source, "%s", path);
    FILE *f = fopen(path, "r");
    if (!f)
        return PG_FAIL(err, PG_EINPUT, "%s: cannot open the cost file: %s", path, strerror(errno));
    char line[512];
    int line_no = 0, cap = 0, rc = PG_OK;
    while (rc == PG_OK && fgets(line, sizeof line, f)) {
        ++line_no;
        char *hash = strchr(line, '#');
        if (hash)
            *hash = '\0';
        char isa[64], key[160], value[64], extra[8];
        const int n = sscanf(line, "%63s %159s %63s %7s", isa, key, value, extra);
        if (n <= 0)
            continue;
        char *end = NULL;
        errno = 0;
        const double v = n == 3 ? strtod(value, &end) : NAN;
        if (n != 3 || errno || end == value || *end || !isfinite(v) || v < 0.0 || strlen(key) >= sizeof t->entry[0].key)
            rc = PG_FAIL(err, PG_EINPUT, "%s:%d: expected 'ISA_PATH KEY SECONDS' (KEY: startup, startup_mpirun, "
                         "point, output, or model/excitation), a number >= 0", path, line_no);
        else if (strcmp(isa, t->isa) == 0)
            rc = add_entry(t, key, v, &cap, err);
    }
    if (rc == PG_OK && ferror(f))
        rc = PG_FAIL(err, PG_ERUNTIME, "%s: read error", path);
    fclose(f);
    if (rc != PG_OK)
        pg_cost_table_free(t);
    return rc;
}

void pg_cost_table_free(pg_cost_table *t)
{
    free(t->entry);
    t->entry = NULL;
    t->n_entry = 0;
}

static int lookup(const pg_cost_table *t, const char *key, double *value)
{
    for (int i = 0; i < t->n_entry; ++i)
        if (strcmp(t->entry[i].key, key) == 0) {
            *value = t->entry[i].value;
            return 1;
        }
    return 0;
}

/* The cost per lane-step of a pair measured at two state dimensions: "KEY" the cost per
 * lane-step per state dimension at the smaller, "KEY/n_ref" that dimension and
 * "KEY/marginal" the cost per lane-step of each state dimension beyond it (the pendulum's
 * branches add states whose drift is dearer than the column's). Without them the cost is
 * proportional to the state dimension. */
static void lane_cost_terms(const pg_cost_table *t, const char *key, double cost, pg_lane_cost *lc)
{
    char k[160];
    lc->cost = cost;
    lc->n_ref = 0.0;
    lc->marginal = cost;
    snprintf(k, sizeof k, "%s/n_ref", key);
    if (!lookup(t, k, &lc->n_ref))
        return;
    snprintf(k, sizeof k, "%s/marginal", key);
    if (!lookup(t, k, &lc->marginal))
        lc->marginal = cost;
}

double pg_lane_step_cost(const pg_lane_cost *lc, int n_state)
{
    const double n = (double)n_state;
    if (n <= lc->n_ref || lc->n_ref <= 0.0)
        return lc->cost * n; /* at or below the measured dimension: proportional */
    return lc->cost * lc->n_ref + lc->marginal * (n - lc->n_ref);
}

/* Workers' finishing times as a binary min-heap: the next item goes to the worker free first. */
static void sift_down(double *h, int n, int i)
{
    for (;;) {
        int m = i;
        const int l = 2 * i + 1, r = l + 1;
        if (l < n && h[l] < h[m])
            m = l;
        if (r < n && h[r] < h[m])
            m = r;
        if (m == i)
            return;
        const double tmp = h[i];
        h[i] = h[m];
        h[m] = tmp;
        i = m;
    }
}

int pg_estimate_wall(const pg_plan *plan, const pg_cost_table *t, int ranks, int threads, pg_estimate *e,
                     pg_error *err)
{
    memset(e, 0, sizeof *e);
    e->factor = 1.0;
    if (ranks < 1 || threads < 1)
        return PG_FAIL(err, PG_EINPUT, "the estimate needs ranks >= 1 and threads >= 1 (got %d x %d)", ranks, threads);
    const pg_job *job = plan->job;
    double startup = PG_ESTIMATE_FALLBACK_STARTUP, per_point = PG_ESTIMATE_FALLBACK_POINT;
    int measured_overheads = lookup(t, ranks > 1 ? "startup_mpirun" : "startup", &startup);
    measured_overheads &= lookup(t, "point", &per_point);
    char key[128], any[128], key_step[160], any_step[160], key_point[160];
    snprintf(key, sizeof key, "%s/%s", job->model, job->excitation_type->schema.name);
    /* a model whose points cost more to set up than to integrate (a damping map of one
     * step: the complex modes of each point) has a per-point cost of its own */
    snprintf(key_point, sizeof key_point, "%s/point", key);
    lookup(t, key_point, &per_point);
    snprintf(any, sizeof any, "%s/any", job->model);
    snprintf(key_step, sizeof key_step, "%s/step", key);
    snprintf(any_step, sizeof any_step, "%s/step", any);
    /* a block's step costs per_step + cost x state dimension x lanes (padded to the noise
     * quantum, as the lane loops run them): the per-step part is what a block of few
     * realizations does not amortise (stage bookkeeping, the envelope, the reducers' calls) */
    double cost = 0.0, per_step = 0.0;
    pg_lane_cost lc = {0.0, 0.0, 0.0};
    int measured = lookup(t, key, &cost);
    if (measured) {
        lookup(t, key_step, &per_step);
        lane_cost_terms(t, key, cost, &lc);
    } else if ((measured = lookup(t, any, &cost))) {
        lookup(t, any_step, &per_step);
        lane_cost_terms(t, any, cost, &lc);
    }
    if (!measured) {
        cost = PG_ESTIMATE_FALLBACK_COST;
        lc.cost = cost;
        e->unmeasured_points = plan->n_points;
        snprintf(e->unmeasured_key, sizeof e->unmeasured_key, "%s", key);
    }
    /* the plan's set-up, which every rank repeats for every point before integrating (the
     * buffeting records' cross-spectra are factored at a number of frequencies that grows
     * with the duration): seconds per step of each point */
    double setup_step = 0.0;
    char key_setup[160];
    snprintf(key_setup, sizeof key_setup, "%s/setup_step", key);
    if (!lookup(t, key_setup, &setup_step)) {
        snprintf(key_setup, sizeof key_setup, "%s/setup_step", any);
        lookup(t, key_setup, &setup_step);
    }
    /* the record pass at each output time (core/stats: every lane's observables checked for
     * divergence and added to the ensemble sums), distinct from the per-step drift: seconds
     * per output time per lane per observable, the same for every pair (a loop over lanes and
     * observables whatever the model). A point stepping 306 times per output pays it once
     * where the calibration point of 6 steps per output paid it every 6 steps. */
    double output_cost = 0.0;
    lookup(t, "output", &output_cost);
    const double record_lane = output_cost * (double)plan->n_obs * (double)job->n_out;
    const long workers_l = (long)ranks * (long)threads;
    const int workers = workers_l > plan->n_items ? (int)(plan->n_items > 0 ? plan->n_items : 1)
                        : (int)workers_l; /* idle workers change nothing */
    double *finish = pg_calloc((size_t)workers, sizeof *finish, err);
    if (!finish)
        return err->code;
    /* the scheduler hands items out in order, point-major, each to whichever worker asks
     * first: the worker free first */
    for (int p = 0; p < plan->n_points; ++p) {
        const pg_plan_point *pp = &plan->pt[p];
        const double lane_step = pg_lane_step_cost(&lc, pp->model.n_state + pp->ex.n_state);
        e->setup += setup_step * (double)pp->n_steps;
        for (int b = 0; b < plan->n_blocks; ++b) {
            const long lanes = pg_plan_block_lanes(plan, b);
            const long padded = (lanes + PG_RNG_LANE_QUANTUM - 1) / PG_RNG_LANE_QUANTUM * PG_RNG_LANE_QUANTUM;
            const double c = (double)pp->n_steps * (per_step + lane_step * (double)padded) +
                             record_lane * (double)lanes;
            e->cpu_seconds += c;
            finish[0] += c;
            sift_down(finish, workers, 0);
        }
    }
    double makespan = 0.0;
    for (int w = 0; w < workers; ++w)
        if (finish[w] > makespan)
            makespan = finish[w];
    free(finish);
    e->integration = makespan;
    e->startup = startup;
    /* each rank writes the points it owns (point j on rank j mod ranks), one after another */
    e->writes = per_point * (double)((plan->n_points + ranks - 1) / ranks);
    e->seconds = e->startup + e->setup + e->integration + e->writes;
    if (!measured)
        e->factor = PG_ESTIMATE_FALLBACK_FACTOR;
    else if (!measured_overheads)
        e->factor = 1.5;
    else
        e->factor = 1.3; /* the target band; BENCHMARKS.md lists what bench/estimate_accuracy.py measured */
    return PG_OK;
}
