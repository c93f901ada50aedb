/* Clamped-free beam modes: eigenvalues against the published constants, the thesis'
 * normalisation int X_n^2 = s_n^2 in closed form, and the integration-by-parts identity
 * int X_n X_k'' = X_n(1) X_k'(1) - int X_n' X_k' (X_n(0) = 0) linking the B and A integrals. */
#include "check.h"
#include "modal/cantilever.h"

int main(void)
{
    /* lambda_n of cos l cosh l = -1 (e.g. Blevins, Formulas for natural frequency) */
    const double published[5] = {1.87510406871196, 4.69409113297418, 7.85475743823761,
                                 10.9955407348755, 14.1371683910465};
    double lam[5], mass[5], part[5], A[25], B[25];
    pg_error err;
    for (int n = 0; n < 5; ++n) {
        CHECK(pg_cantilever_lambda(n + 1, &lam[n], &err) == PG_OK, "lambda %d: %s", n + 1, err.msg);
        CHECK_CLOSE(lam[n], published[n], 1e-13);
    }
    CHECK(pg_cantilever_integrals(5, lam, mass, part, A, B, &err) == PG_OK, "integrals: %s", err.msg);
    for (int n = 0; n < 5; ++n) {
        double s = (sin(lam[n]) + sinh(lam[n])) / (cos(lam[n]) + cosh(lam[n]));
        CHECK_CLOSE(mass[n], s * s, 1e-9);
        /* boundary conditions of the mode shape */
        CHECK(fabs(pg_cantilever_shape(lam[n], 0, 0.0)) < 1e-12, "X(0)");
        CHECK(fabs(pg_cantilever_shape(lam[n], 1, 0.0)) < 1e-12, "X'(0)");
        CHECK(fabs(pg_cantilever_shape(lam[n], 2, 1.0)) < 1e-6 * lam[n] * lam[n], "X''(1) = %g",
              pg_cantilever_shape(lam[n], 2, 1.0));
        for (int k = 0; k < 5; ++k) {
            double ibp = pg_cantilever_shape(lam[n], 0, 1.0) * pg_cantilever_shape(lam[k], 1, 1.0) - A[n * 5 + k];
            CHECK(fabs(B[n * 5 + k] - ibp) < 1e-8 * (1 + fabs(ibp)), "B[%d][%d] %.12g vs %.12g", n, k,
                  B[n * 5 + k], ibp);
            CHECK(fabs(A[n * 5 + k] - A[k * 5 + n]) < 1e-9 * (1 + fabs(A[n * 5 + k])), "A symmetric");
        }
    }
    return check_report("test_cantilever");
}
