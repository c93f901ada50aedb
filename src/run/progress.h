/* Progress lines on stderr for long runs: fraction of work items handed out, elapsed
 * time and an estimate of what is left, at most every few seconds. */
#ifndef PG_PROGRESS_H
#define PG_PROGRESS_H

typedef struct pg_progress {
    int enabled;
    long total;
    double start, last;
} pg_progress;

double pg_wall_seconds(void);
void pg_progress_start(pg_progress *pr, long total, int enabled);
/* Called with the number of items handed out so far. */
void pg_progress_update(pg_progress *pr, long done);
void pg_progress_finish(pg_progress *pr);

#endif
