/* Small dense linear algebra for the native machinery (row-major, no BLAS).
 * The systems solved per right-hand-side call are tens of unknowns: a plain
 * LU with partial pivoting beats a LAPACK call's overhead at that size. The
 * routines are static inline so that a caller with compile-time sizes (see
 * BM_N in bm_constrained.c) gets them unrolled.
 *
 *   bm_lu_factor(a, piv, n): LU in place with partial pivoting; 0 on
 *       success, k+1 if the k-th pivot is (numerically) zero.
 *   bm_lu_solve(lu, piv, n, b): b <- a^-1 b.
 *   bm_lu_solve_transposed(lu, piv, n, b): b <- a^-T b.
 *   bm_lu_solve_many(lu, piv, n, b, nrhs): nrhs right-hand sides one after another.
 *   bm_lu_solve_columns(lu, piv, n, B, nrhs): B (n x nrhs, row-major) <- a^-1 B,
 *       all columns at once (the inner loops run along a row of B: no chain
 *       of dependent divisions per column, and they vectorise).
 */
#ifndef BM_LINALG_H
#define BM_LINALG_H

#include <math.h>
#include <stddef.h>


static inline int bm_lu_factor(double *a, int *piv, int n)
{
    double scale = 0.0;
    for (int i = 0; i < n * n; i++) {
        const double v = fabs(a[i]);
        if (v > scale) scale = v;  /* not fmax: a libm call per entry */
    }
    const double tiny = 1e-300 + 1e-14 * scale;
    for (int k = 0; k < n; k++) {
        int p = k;
        double best = fabs(a[k * n + k]);
        for (int i = k + 1; i < n; i++) {
            double v = fabs(a[i * n + k]);
            if (v > best) { best = v; p = i; }
        }
        piv[k] = p;
        if (!(best > tiny)) return k + 1;  /* also catches NaN */
        if (p != k) {
            for (int j = 0; j < n; j++) {
                double t = a[k * n + j]; a[k * n + j] = a[p * n + j]; a[p * n + j] = t;
            }
        }
        const double inv = 1.0 / a[k * n + k];
        for (int i = k + 1; i < n; i++) {
            double f = a[i * n + k] * inv;
            a[i * n + k] = f;
            if (f != 0.0)
                for (int j = k + 1; j < n; j++) a[i * n + j] -= f * a[k * n + j];
        }
    }
    return 0;
}

static inline void bm_lu_solve(const double *lu, const int *piv, int n, double *b)
{
    /* Whole rows were swapped while factorising (LAPACK's convention), so
     * all swaps apply to b before the unit-lower forward substitution. */
    for (int k = 0; k < n; k++) {
        int p = piv[k];
        if (p != k) { double t = b[k]; b[k] = b[p]; b[p] = t; }
    }
    for (int k = 0; k < n; k++)
        for (int i = k + 1; i < n; i++) b[i] -= lu[i * n + k] * b[k];
    for (int i = n - 1; i >= 0; i--) {
        double s = b[i];
        for (int j = i + 1; j < n; j++) s -= lu[i * n + j] * b[j];
        b[i] = s / lu[i * n + i];
    }
}

static inline void bm_lu_solve_transposed(const double *lu, const int *piv, int n, double *b)
{
    /* P a = L U, so a^T = U^T L^T P: solve U^T y = b, L^T z = y, x = P^T z. */
    for (int i = 0; i < n; i++) {
        double s = b[i];
        for (int j = 0; j < i; j++) s -= lu[j * n + i] * b[j];
        b[i] = s / lu[i * n + i];
    }
    for (int i = n - 1; i >= 0; i--) {
        double s = b[i];
        for (int j = i + 1; j < n; j++) s -= lu[j * n + i] * b[j];
        b[i] = s;
    }
    for (int k = n - 1; k >= 0; k--) {
        int p = piv[k];
        if (p != k) { double t = b[k]; b[k] = b[p]; b[p] = t; }
    }
}

static inline void bm_lu_solve_many(const double *lu, const int *piv, int n, double *b, int nrhs)
{
    for (int k = 0; k < nrhs; k++) bm_lu_solve(lu, piv, n, b + (size_t)k * n);
}

static inline void bm_lu_solve_columns(const double *lu, const int *piv, int n, double *B,
                                       int nrhs)
{
    for (int k = 0; k < n; k++) {
        int p = piv[k];
        if (p != k)
            for (int c = 0; c < nrhs; c++) {
                double t = B[k * nrhs + c]; B[k * nrhs + c] = B[p * nrhs + c]; B[p * nrhs + c] = t;
            }
    }
    for (int k = 0; k < n; k++) {
        const double *bk = B + k * nrhs;
        for (int i = k + 1; i < n; i++) {
            const double f = lu[i * n + k];
            double *bi = B + i * nrhs;
            for (int c = 0; c < nrhs; c++) bi[c] -= f * bk[c];
        }
    }
    for (int i = n - 1; i >= 0; i--) {
        double *bi = B + i * nrhs;
        for (int j = i + 1; j < n; j++) {
            const double f = lu[i * n + j], *bj = B + j * nrhs;
            for (int c = 0; c < nrhs; c++) bi[c] -= f * bj[c];
        }
        const double inv = 1.0 / lu[i * n + i];
        for (int c = 0; c < nrhs; c++) bi[c] *= inv;
    }
}

#endif
