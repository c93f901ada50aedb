#include <stdio.h>
#include <time.h>

#include "run/progress.h"

#define PROGRESS_INTERVAL_SECONDS 2.0

double pg_wall_seconds(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void pg_progress_start(pg_progress *pr, long total, int enabled)
{
    pr->enabled = enabled;
    pr->total = total;
    pr->start = pr->last = pg_wall_seconds();
}

void pg_progress_update(pg_progress *pr, long done)
{
    if (!pr->enabled || done <= 0)
        return;
    double now = pg_wall_seconds();
    if (now - pr->last < PROGRESS_INTERVAL_SECONDS)
        return;
    pr->last = now;
    double elapsed = now - pr->start, frac = (double)done / (double)pr->total;
    fprintf(stderr, "pagoda: %5.1f%% of %ld work items started, %.0f s elapsed, about %.0f s left\n",
            100.0 * frac, pr->total, elapsed, elapsed * (1.0 - frac) / frac);
}

void pg_progress_finish(pg_progress *pr)
{
    if (pr->enabled)
        fprintf(stderr, "pagoda: integration done in %.1f s\n", pg_wall_seconds() - pr->start);
}
