/* The paired difference of two design points over common random numbers.
 *
 * With job.common_random_numbers, realization r of every point is driven by the same
 * noise, so peak_b[r] - peak_a[r] has most of the noise cancelled: its standard error is
 * far smaller than sqrt(se_a^2 + se_b^2) of the two separate means, and it is the one
 * that says whether two points can be told apart. */
#ifndef PG_PAIRED_H
#define PG_PAIRED_H

typedef struct pg_paired {
    long n;                /* realizations where both values are finite */
    double mean;           /* mean over them of b[r] - a[r] */
    double se;             /* sample standard deviation / sqrt(n); NaN when n <= 1 */
    double lo, hi;         /* mean -/+ z se */
} pg_paired;

/* Over r = 0..R-1, skipping r where a[r] or b[r] is NaN (two-pass, in realization order). */
void pg_paired_difference(const double *a, const double *b, long R, double z, pg_paired *out);

#endif
