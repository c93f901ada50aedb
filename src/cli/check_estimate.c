/* `pagoda check`'s wall-time line: the run's ranks and threads (options, else the launcher's
 * and OpenMP's), the measured costs (run/estimate.h) and how sure the estimate is. */
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "cli/cli.h"
#include "run/estimate.h"

/* The ranks of the launcher this check runs under (mpirun, srun), else 1. */
static int launcher_ranks(void)
{
    static const char *const vars[] = {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "SLURM_NTASKS"};
    for (size_t i = 0; i < sizeof vars / sizeof vars[0]; ++i) {
        const char *v = getenv(vars[i]);
        if (v && atoi(v) > 0)
            return atoi(v);
    }
    return 1;
}

int pg_cli_estimate_text(const pg_cli *c, const pg_plan *plan, char *text, size_t n, pg_error *err)
{
    text[0] = '\0';
    const int ranks = c->ranks ? c->ranks : launcher_ranks();
#ifdef _OPENMP
    const int threads = c->threads ? c->threads : omp_get_max_threads();
#else
    const int threads = c->threads ? c->threads : 1;
#endif
    pg_cost_table t;
    if (pg_cost_table_load(&t, err))
        return err->code;
    pg_estimate e;
    int rc = pg_estimate_wall(plan, &t, ranks, threads, &e, err);
    if (rc == PG_OK) {
        size_t used = 0;
#define APPEND(...) (used += (size_t)snprintf(text + used, used < n ? n - used : 0, __VA_ARGS__))
        APPEND("  estimated wall time on %d rank%s x %d thread%s: about %.3g s (integration %.3g s, start-up %.2g s, "
               "set-up %.2g s, writes %.2g s), expected within [%.3g, %.3g] s\n", ranks, ranks == 1 ? "" : "s",
               threads, threads == 1 ? "" : "s", e.seconds, e.integration, e.startup, e.setup, e.writes,
               e.seconds / e.factor, e.seconds * e.factor);
        APPEND("    cost key %s/%s; state dimension %d, %d steps per job.dt at point 0; %d observables at %d "
               "output times; ISA path %s\n", plan->job->model, plan->job->excitation_type->schema.name,
               plan->pt[0].model.n_state + plan->pt[0].ex.n_state, plan->pt[0].substeps, plan->n_obs,
               plan->job->n_out, t.isa);
        /* the points' extreme state dimensions: where scripts/calibrate-costs measures a
         * pair's cost per lane-step as a function of the state dimension */
        int lo = 0, hi = 0;
        for (int p = 1; p < plan->n_points; ++p) {
            const int ns = plan->pt[p].model.n_state + plan->pt[p].ex.n_state;
            if (ns < plan->pt[lo].model.n_state + plan->pt[lo].ex.n_state)
                lo = p;
            if (ns > plan->pt[hi].model.n_state + plan->pt[hi].ex.n_state)
                hi = p;
        }
        APPEND("    state dimension over the points: %d (point %d) to %d (point %d)\n",
               plan->pt[lo].model.n_state + plan->pt[lo].ex.n_state, lo,
               plan->pt[hi].model.n_state + plan->pt[hi].ex.n_state, hi);
        if (!t.source[0])
            APPEND("    no cost file (PAGODA_COST_FILE, share/pagoda/costs.txt): a generic cost, uncertain by a "
                   "factor of %.0f; scripts/calibrate-costs measures this machine\n", e.factor);
        else if (e.unmeasured_points)
            APPEND("    costs from %s (ISA path %s) have no %s: a generic cost, uncertain by a factor of %.0f; "
                   "scripts/calibrate-costs measures it\n", t.source, t.isa, e.unmeasured_key, e.factor);
        else
            APPEND("    costs measured on this machine: %s (ISA path %s)\n", t.source, t.isa);
    }
#undef APPEND
    pg_cost_table_free(&t);
    return rc;
}
