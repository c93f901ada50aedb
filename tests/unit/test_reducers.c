/* The reducer type table (core/reducers.def): every entry is complete and well named, init
 * is the identity of merge, update is merge with the accumulator of one sample, merge is
 * associative, a history cut into spans anywhere reduces to the same value as the whole, and
 * each finalized value equals the statistic computed here independently from the samples.
 *
 * Sample values are multiples of 1/4 of modest size, so every sum the reducers form is exact
 * and "equal" can mean bit for bit whatever the grouping: the checks then test the algebra,
 * not rounding. The engine itself folds each lane's samples in step order only, so its
 * results do not rely on floating-point associativity (docs/hdf5-schema.md, Reproducibility). */
#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "core/stats.h"

enum { LANES = 3, STRIDE = 5, STEPS = 41, MAX_SLOTS = 16 };
static const double DT = 0.125;

/* y[i][l]: lane l at step i; lane 2 is all zero but one negative zero (ties, signed zeros) */
static double y[STEPS][LANES];

static void make_samples(void)
{
    unsigned s = 12345u;
    for (int i = 0; i < STEPS; ++i)
        for (int l = 0; l < LANES; ++l) {
            s = s * 1103515245u + 12345u;
            y[i][l] = l == 2 ? (i == 7 ? -0.0 : 0.0) : (double)((int)((s >> 16) % 33u) - 16) / 4.0;
        }
}

typedef struct acc {
    double a[MAX_SLOTS * STRIDE];
} acc;

/* The accumulator of steps [i0, i1) of every lane, by update from the identity. */
static acc span(const pg_reducer_type *t, int i0, int i1)
{
    acc out;
    for (size_t k = 0; k < sizeof out.a / sizeof out.a[0]; ++k)
        out.a[k] = 12345.0; /* lanes beyond LANES and unused slots: never read or written */
    t->init(out.a, STRIDE, LANES);
    for (int i = i0; i < i1; ++i) {
        double row[STRIDE] = {0};
        for (int l = 0; l < LANES; ++l)
            row[l] = y[i][l];
        t->update(out.a, STRIDE, row, LANES, (pg_reduce_sample){.step = i, .t = i * DT});
    }
    return out;
}

static acc merged(const pg_reducer_type *t, acc a, const acc *b)
{
    t->merge(a.a, b->a, STRIDE, LANES);
    return a;
}

/* Bitwise equality of the slots of the first LANES lanes. */
static int same(const pg_reducer_type *t, const acc *a, const acc *b)
{
    for (int j = 0; j < t->slots; ++j)
        if (memcmp(a->a + (size_t)j * STRIDE, b->a + (size_t)j * STRIDE, LANES * sizeof(double)) != 0)
            return 0;
    return 1;
}

static void finalized(const pg_reducer_type *t, const acc *a, int n_steps, double *out)
{
    t->finalize(a->a, STRIDE, LANES, (pg_reduce_span){.n_steps = n_steps, .dt = DT}, out);
}

/* The statistic of lane l over steps 0..n, computed from its definition. */
static double reference(const char *name, int l, int n)
{
    if (strcmp(name, "peak") == 0 || strcmp(name, "t_peak") == 0) {
        int at = 0;
        for (int i = 1; i <= n; ++i)
            if (fabs(y[i][l]) > fabs(y[at][l]))
                at = i;
        return name[0] == 'p' ? fabs(y[at][l]) : at * DT;
    }
    double sum = 0.0, sumsq = 0.0, trapezoid = 0.0;
    for (int i = 1; i <= n; ++i) {
        sum += y[i][l];
        sumsq += y[i][l] * y[i][l];
        trapezoid += 0.5 * DT * (y[i - 1][l] + y[i][l]);
    }
    if (strcmp(name, "time_rms") == 0)
        return sqrt(sumsq / n);
    if (strcmp(name, "time_mean") == 0)
        return sum / n;
    if (strcmp(name, "final") == 0)
        return y[n][l];
    if (strcmp(name, "integral") == 0)
        return trapezoid;
    return NAN;
}

static void check_entries(void)
{
    for (int r = 0; r < PG_REDUCE_COUNT; ++r) {
        const pg_reducer_type *t = pg_reducer_type_of((pg_reducer)r);
        CHECK(t && t->name && t->name[0], "reducer %d has no name", r);
        if (!t || !t->name)
            continue;
        for (const char *c = t->name; *c; ++c)
            CHECK(islower((unsigned char)*c) || isdigit((unsigned char)*c) || *c == '_',
                  "%s: a dataset name is lower case, digits and _", t->name);
        CHECK(pg_reducer_by_name(t->name) == r, "%s is found by its name", t->name);
        /* its datasets mean_<name>, mean_<name>_se and <name> must not be taken for another's
         * or for an ensemble dataset of /results/<obs> (docs/hdf5-schema.md) */
        const size_t len = strlen(t->name);
        CHECK(strncmp(t->name, "mean_", 5) != 0 && (len < 3 || strcmp(t->name + len - 3, "_se") != 0),
              "%s: a name that reads as another reducer's dataset", t->name);
        static const char *const ensemble[] = {"mean", "rms", "peak_rms", "t_peak_rms", "p_exceed",
                                               "p_exceed_lo", "p_exceed_hi"};
        for (size_t k = 0; k < sizeof ensemble / sizeof ensemble[0]; ++k)
            CHECK(strcmp(t->name, ensemble[k]) != 0, "%s is an ensemble dataset's name", t->name);
        CHECK(t->doc && strlen(t->doc) > 10, "%s: a one-line doc", t->name);
        CHECK(t->init && t->update && t->merge && t->finalize, "%s: every function", t->name);
        CHECK(t->slots >= 1 && t->slots <= MAX_SLOTS, "%s: %d slots", t->name, t->slots);
        CHECK(t->units >= 0 && t->units < PG_UNITS_COUNT, "%s: units rule", t->name);
        CHECK(strcmp(pg_reducer_units_rule(t->units), "unknown") != 0, "%s: units rule has a text", t->name);
    }
    CHECK(pg_reducer_type_of(PG_REDUCE_COUNT) == NULL && pg_reducer_type_of((pg_reducer)-1) == NULL, "range");
    CHECK(pg_reducer_by_name("no_such_statistic") == -1, "unknown name");
    /* the structural-response default holds what the models and the rankings rely on
     * (docs/hdf5-schema.md); an entry may join it, none may leave it */
    const unsigned needed = PG_REDUCE_BIT(PG_REDUCE_PEAK) | PG_REDUCE_BIT(PG_REDUCE_T_PEAK) |
                            PG_REDUCE_BIT(PG_REDUCE_TIME_RMS);
    CHECK(((unsigned)PG_REDUCE_DEFAULT & needed) == needed, "default set %#x", (unsigned)PG_REDUCE_DEFAULT);
    CHECK(((unsigned)PG_REDUCE_DEFAULT & ~((1u << PG_REDUCE_COUNT) - 1u)) == 0, "default set within the table");
}

static void check_algebra(const pg_reducer_type *t)
{
    const int n = STEPS - 1;
    const acc e = span(t, 0, 0);
    /* identity on both sides, for spans that start at the initial state and after it */
    const int cuts[][2] = {{0, 1}, {0, STEPS}, {5, 6}, {5, 23}, {17, STEPS}};
    for (size_t c = 0; c < sizeof cuts / sizeof cuts[0]; ++c) {
        const acc x = span(t, cuts[c][0], cuts[c][1]);
        acc left = merged(t, e, &x), right = merged(t, x, &e);
        CHECK(same(t, &left, &x), "%s: init (+) x = x for steps [%d, %d)", t->name, cuts[c][0], cuts[c][1]);
        CHECK(same(t, &right, &x), "%s: x (+) init = x for steps [%d, %d)", t->name, cuts[c][0], cuts[c][1]);
    }
    /* update is merge with one sample's accumulator */
    for (int i = 1; i < STEPS; ++i) {
        const acc before = span(t, 0, i), one = span(t, i, i + 1), after = span(t, 0, i + 1);
        const acc via_merge = merged(t, before, &one);
        CHECK(same(t, &via_merge, &after), "%s: update at step %d = merge with its sample", t->name, i);
    }
    /* associativity over three consecutive spans, empty ones included */
    const int splits[][2] = {{1, 2}, {3, 20}, {20, 20}, {0, 30}, {12, 40}, {40, 41}, {0, 0}};
    for (size_t c = 0; c < sizeof splits / sizeof splits[0]; ++c) {
        const int i1 = splits[c][0], i2 = splits[c][1];
        const acc a = span(t, 0, i1), b = span(t, i1, i2), d = span(t, i2, STEPS);
        const acc ab = merged(t, a, &b), bd = merged(t, b, &d);
        const acc left = merged(t, ab, &d), right = merged(t, a, &bd);
        CHECK(same(t, &left, &right), "%s: (a (+) b) (+) c = a (+) (b (+) c), cuts %d %d", t->name, i1, i2);
        const acc whole = span(t, 0, STEPS);
        CHECK(same(t, &left, &whole), "%s: the spans merged = the history folded whole, cuts %d %d", t->name, i1, i2);
    }
    /* the value against its definition */
    double got[LANES];
    const acc whole = span(t, 0, STEPS);
    finalized(t, &whole, n, got);
    for (int l = 0; l < LANES; ++l) {
        const double want = reference(t->name, l, n);
        if (isnan(want))
            continue; /* a reducer this test does not know yet: the algebra above still holds */
        CHECK(fabs(got[l] - want) <= 1e-14 * (fabs(want) + 1.0), "%s lane %d: %.17g, by its definition %.17g",
              t->name, l, got[l], want);
    }
}

/* A reducer that reads another's slot 0 (slot0_of) must hold exactly that slot's value after
 * the identity and after every sample, bit for bit (signed zeros included: lane 2). */
static void check_shared_slot(const pg_reducer_type *t)
{
    if (!t->slot0_of)
        return;
    const int host = pg_reducer_by_name(t->slot0_of);
    CHECK(host >= 0, "%s: slot0_of names no reducer (%s)", t->name, t->slot0_of);
    CHECK(t->slots == 1, "%s: a reducer that reads another's slot 0 has that one slot (%d)", t->name, t->slots);
    if (host < 0)
        return;
    const pg_reducer_type *h = pg_reducer_type_of((pg_reducer)host);
    for (int i = 0; i <= STEPS; ++i) {
        const acc a = span(t, 0, i), b = span(h, 0, i);
        CHECK(memcmp(a.a, b.a, LANES * sizeof(double)) == 0, "%s = %s's slot 0 after %d samples", t->name, h->name, i);
    }
}

static void check_units(void)
{
    char u[64];
    pg_reducer_units_of(pg_reducer_type_of(PG_REDUCE_PEAK), "m", "s", u, sizeof u);
    CHECK(strcmp(u, "m") == 0, "peak of m: %s", u);
    pg_reducer_units_of(pg_reducer_type_of(PG_REDUCE_T_PEAK), "m", "tau", u, sizeof u);
    CHECK(strcmp(u, "tau") == 0, "t_peak: %s", u);
    pg_reducer_units_of(pg_reducer_type_of(PG_REDUCE_INTEGRAL), "MW", "s", u, sizeof u);
    CHECK(strcmp(u, "MW s") == 0, "integral of MW: %s", u);
    pg_reducer_units_of(pg_reducer_type_of(PG_REDUCE_INTEGRAL), "1", "tau", u, sizeof u);
    CHECK(strcmp(u, "tau") == 0, "integral of a dimensionless observable: %s", u);
}

static void check_layout(void)
{
    const unsigned masks[3] = {PG_REDUCE_DEFAULT, PG_REDUCE_BIT(PG_REDUCE_FINAL),
                               PG_REDUCE_BIT(PG_REDUCE_PEAK) | PG_REDUCE_BIT(PG_REDUCE_INTEGRAL)};
    pg_stats_layout lay;
    pg_error err = {0};
    CHECK(pg_stats_layout_init(&lay, 3, masks, 10, &err) == PG_OK, "layout");
    int rows = 0;
    for (int f = 0; f < lay.n_fields; ++f) {
        if (lay.shared[f])
            continue;   /* checked below */
        CHECK(lay.acc_row[f] == rows, "field %d starts at row %d (got %d)", f, rows, lay.acc_row[f]);
        rows += pg_reducer_type_of(lay.field_red[f])->slots;
    }
    /* observable 0 keeps peak and t_peak: peak reads t_peak's slot 0 and has no row of its own;
     * observable 2 keeps peak without t_peak: a row of its own */
    const int p0 = pg_stats_layout_field(&lay, 0, PG_REDUCE_PEAK), t0 = pg_stats_layout_field(&lay, 0, PG_REDUCE_T_PEAK);
    const int p2 = pg_stats_layout_field(&lay, 2, PG_REDUCE_PEAK);
    CHECK(p0 >= 0 && t0 >= 0 && lay.shared[p0] && !lay.shared[t0] && lay.acc_row[p0] == lay.acc_row[t0],
          "peak of observable 0 reads t_peak's slot 0 (rows %d, %d)", lay.acc_row[p0], lay.acc_row[t0]);
    CHECK(p2 >= 0 && !lay.shared[p2], "peak of observable 2 (no t_peak) keeps a row of its own");
    int n_default = 0;
    for (int r = 0; r < PG_REDUCE_COUNT; ++r)
        n_default += ((unsigned)PG_REDUCE_DEFAULT & PG_REDUCE_BIT(r)) != 0;
    CHECK(lay.n_fields == n_default + 3 && lay.acc_rows == rows, "%d fields, %d rows", lay.n_fields, lay.acc_rows);
    /* observable-major, each observable's reducers in the table's order (peak before integral) */
    CHECK(pg_stats_layout_field(&lay, 2, PG_REDUCE_INTEGRAL) == n_default + 2, "integral of observable 2 is field %d",
          pg_stats_layout_field(&lay, 2, PG_REDUCE_INTEGRAL));
    CHECK(pg_stats_layout_field(&lay, 1, PG_REDUCE_PEAK) == -1, "observable 1 has no peak");
    pg_stats_layout_free(&lay);
}

int main(void)
{
    make_samples();
    check_entries();
    for (int r = 0; r < PG_REDUCE_COUNT; ++r)
        check_algebra(pg_reducer_type_of((pg_reducer)r));
    for (int r = 0; r < PG_REDUCE_COUNT; ++r)
        check_shared_slot(pg_reducer_type_of((pg_reducer)r));
    check_units();
    check_layout();
    return check_report("test_reducers");
}
