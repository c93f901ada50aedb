/* Minimal assertion helpers for the C unit tests: report and count, never abort early,
 * so one run shows every failing check. */
#ifndef PG_TEST_CHECK_H
#define PG_TEST_CHECK_H

#include <math.h>
#include <stdio.h>

static int check_failures = 0;

#define CHECK(cond, ...)                                                      \
    do {                                                                      \
        if (!(cond)) {                                                        \
            ++check_failures;                                                 \
            fprintf(stderr, "%s:%d: check failed: %s: ", __FILE__, __LINE__, #cond); \
            fprintf(stderr, __VA_ARGS__);                                     \
            fprintf(stderr, "\n");                                            \
        }                                                                     \
    } while (0)

#define CHECK_CLOSE(a, b, rel)                                                \
    CHECK(fabs((a) - (b)) <= (rel) * fabs(b), "%.17g vs %.17g (rel tol %g)", (double)(a), (double)(b), (double)(rel))

static int check_report(const char *name)
{
    if (check_failures)
        fprintf(stderr, "%s: %d check(s) failed\n", name, check_failures);
    else
        printf("%s: all checks passed\n", name);
    return check_failures ? 1 : 0;
}

#endif
