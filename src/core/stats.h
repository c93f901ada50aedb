/* Statistics of a work item (a block of realizations of one design point) and their
 * merge into a point's statistics.
 *
 * A block keeps, per observable, the ensemble sums sum_l y and sum_l y^2 at each output
 * time over its valid lanes (summed in lane order), and per lane max |y| and the time-RMS.
 * Blocks are merged in block order, so a point's statistics are bitwise independent of
 * which rank or thread computed which block. Everything of a block lives in one
 * contiguous buffer so that it can be sent over MPI as it is. */
#ifndef PG_STATS_H
#define PG_STATS_H

#include <stddef.h>

#include "core/error.h"

typedef struct pg_block_stats {
    double *buf;      /* owns everything below */
    size_t buf_len;   /* doubles in buf */
    /* header, stored at the start of buf as doubles */
    int point, block, lanes, n_valid, n_samples;
    int n_obs, n_out;
    double *sum;      /* [n_obs][n_out] */
    double *sumsq;    /* [n_obs][n_out] */
    double *peak;     /* [n_obs][lanes], NaN for an invalid lane */
    double *time_rms; /* [n_obs][lanes], NaN for an invalid lane */
    double *samples;  /* [n_samples][n_obs][n_out], lanes 0..n_samples-1 of the block */
} pg_block_stats;

enum { PG_BLOCK_HEADER = 8 };

size_t pg_block_stats_size(int n_obs, int n_out, int lanes, int n_samples);
int pg_block_stats_alloc(pg_block_stats *b, int point, int block, int lanes, int n_obs, int n_out,
                         int n_samples, pg_error *err);
/* Re-attach the pointers to a buffer received whole (takes ownership of buf). */
int pg_block_stats_adopt(pg_block_stats *b, double *buf, size_t len, pg_error *err);
void pg_block_stats_free(pg_block_stats *b);
/* Set the number of valid lanes (field and header). */
void pg_block_stats_set_valid(pg_block_stats *b, int n_valid);

/* A point's merged statistics over R realizations. */
typedef struct pg_point_stats {
    int n_obs, n_out, n_samples;
    long realizations, n_valid;
    double *sum, *sumsq;       /* [n_obs][n_out] */
    double *peak, *time_rms;   /* [n_obs][R] */
    double *samples;           /* [n_samples][n_obs][n_out] */
} pg_point_stats;

int pg_point_stats_init(pg_point_stats *s, int n_obs, int n_out, long realizations, int n_samples,
                        pg_error *err);
void pg_point_stats_free(pg_point_stats *s);
/* Add block b, whose first realization is r0; call in block order. */
void pg_point_stats_add(pg_point_stats *s, const pg_block_stats *b, long r0);

/* Derived figures of observable k: rms[t], mean[t], mean peak and its standard error,
 * peak RMS and the output index where it occurs, mean time-RMS. */
typedef struct pg_obs_summary {
    double mean_peak, mean_peak_se, peak_rms, mean_time_rms;
    int i_peak_rms;
} pg_obs_summary;

void pg_point_stats_summary(const pg_point_stats *s, int k, double *rms, double *mean,
                            pg_obs_summary *out);

#endif
