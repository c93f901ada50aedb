/* The wall time a job will take on N ranks x T threads, estimated before running (`pagoda
 * check`): the plan's work items (point, block) each cost steps x (the measured cost per
 * block-step + lanes x the cost per lane-step at the point's state dimension, pg_lane_cost)
 * plus output times x lanes x observables x the cost of recording one ("output": the
 * divergence check and the ensemble sums, which run at output times only), and are handed
 * to the N x T workers in the scheduler's order (each to the worker free
 * first, as the shared work counter does); the process start-up, the plan's set-up of every
 * point (which every rank repeats) and the per-point write are added.
 *
 * The costs are measured on the machine by bench/calibrate_costs.py (scripts/calibrate-costs)
 * and kept in a small text file per ISA path, read from $PAGODA_COST_FILE, else
 * <prefix>/share/pagoda/costs.txt beside the installed binary, else the source tree's
 * bench/costs.txt. Without a measured cost for a point's model and excitation on this ISA
 * path, a stated fallback is used and the estimate says how uncertain it is. */
#ifndef PG_ESTIMATE_H
#define PG_ESTIMATE_H

#include "core/error.h"
#include "run/plan.h"

/* Without a measured cost for a point's model and excitation: a generic cost per lane-step
 * per state dimension, the median of the pairs measured on the 2-core AMD EPYC of
 * BENCHMARKS.md (2026-12-20: 11 model/excitation pairs from 3.0e-9 to 3.4e-7, median
 * 1.2e-8), and a band of a factor PG_ESTIMATE_FALLBACK_FACTOR, which holds 9 of those 11
 * (the two buffeting pairs, whose gust records cost 23-28 times the median, are outside). */
#define PG_ESTIMATE_FALLBACK_FACTOR 4.0
#define PG_ESTIMATE_FALLBACK_COST 1.2e-8
#define PG_ESTIMATE_FALLBACK_STARTUP 0.5   /* s: a singleton MPI process on a quiet machine */
#define PG_ESTIMATE_FALLBACK_POINT 5e-4    /* s per design point */

typedef struct pg_cost_entry {
    /* "model/excitation" (seconds per lane-step per state dimension, lanes padded to the
     * noise quantum), "model/excitation/step" (seconds per block-step besides),
     * "model/excitation/n_ref" and "model/excitation/marginal" (pg_lane_cost),
     * "model/excitation/setup_step" (seconds of the plan's set-up per step of each point,
     * paid on every rank: the buffeting records' cross-spectra), "model/any"
     * and "model/any/step" for any excitation, "model/excitation/point" (seconds per design
     * point, for models whose setup outweighs a short integration), or "startup",
     * "startup_mpirun", "point", "output" (seconds per output time per lane per observable,
     * any pair) */
    char key[128];
    double value;    /* seconds */
} pg_cost_entry;

/* A pair's cost per lane-step as a function of the state dimension n: cost x n up to
 * n_ref, then cost x n_ref + marginal x (n - n_ref) (n_ref 0: cost x n throughout). */
typedef struct pg_lane_cost {
    double cost;      /* seconds per lane-step per state dimension, up to n_ref */
    double n_ref;     /* the smaller of the two state dimensions measured */
    double marginal;  /* seconds per lane-step per state dimension beyond n_ref */
} pg_lane_cost;

double pg_lane_step_cost(const pg_lane_cost *lc, int n_state);

typedef struct pg_cost_table {
    char isa[32];        /* the ISA path the binary runs */
    char source[1024];   /* the file read ("" when none was found) */
    pg_cost_entry *entry;  /* this ISA path's lines only */
    int n_entry;
} pg_cost_table;

typedef struct pg_estimate {
    double seconds;          /* wall time of the whole process */
    double integration;      /* of which: the integration (the scheduled items) */
    double startup, writes;  /* of which: process start-up, the points' writes */
    double setup;            /* of which: the plan's set-up of every point (on every rank) */
    double cpu_seconds;      /* integration summed over the workers' items */
    double factor;           /* uncertainty: truth expected within [seconds/f, seconds*f] */
    int unmeasured_points;   /* points whose model/excitation had no measured cost */
    char unmeasured_key[128];/* the first such key */
} pg_estimate;

/* The vector path that runs ("baseline", "avx2", "avx512": core/isa.h, the result file's
 * isa_path): the cost file's key, so each path is calibrated on its own. */
const char *pg_cost_isa_path(void);

/* Find and read the cost file; no file is not an error (t->source is then empty and the
 * fallbacks apply). A malformed line is PG_EINPUT naming file and line. */
int pg_cost_table_load(pg_cost_table *t, pg_error *err);
void pg_cost_table_free(pg_cost_table *t);

/* Estimate the run of every point of the plan on ranks x threads workers. */
int pg_estimate_wall(const pg_plan *plan, const pg_cost_table *t, int ranks, int threads, pg_estimate *e,
                     pg_error *err);

#endif
