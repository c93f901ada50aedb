#include <math.h>

#include "core/paired.h"

void pg_paired_difference(const double *a, const double *b, long R, double z, pg_paired *out)
{
    double sum = 0.0;
    long n = 0;
    for (long r = 0; r < R; ++r)
        if (!isnan(a[r]) && !isnan(b[r])) {
            sum += b[r] - a[r];
            ++n;
        }
    out->n = n;
    out->mean = n > 0 ? sum / (double)n : NAN;
    double ss = 0.0;
    for (long r = 0; r < R; ++r)
        if (!isnan(a[r]) && !isnan(b[r])) {
            const double d = b[r] - a[r] - out->mean;
            ss += d * d;
        }
    out->se = n > 1 ? sqrt(ss / ((double)n - 1.0) / (double)n) : NAN;
    out->lo = out->mean - z * out->se;
    out->hi = out->mean + z * out->se;
}
