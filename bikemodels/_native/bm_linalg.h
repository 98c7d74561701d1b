/* Small dense linear algebra for the native machinery (row-major, no BLAS).
 * The systems solved per right-hand-side call are tens of unknowns: a plain
 * LU with partial pivoting beats a LAPACK call's overhead at that size. */
#ifndef BM_LINALG_H
#define BM_LINALG_H

/* LU factorisation in place with partial pivoting, a is n x n.
 * Returns 0 on success, k+1 if the k-th pivot is (numerically) zero. */
int bm_lu_factor(double *a, int *piv, int n);

/* Solve with a factorised matrix; b (length n) is overwritten with x. */
void bm_lu_solve(const double *lu, const int *piv, int n, double *b);

/* Solve a^T x = b with a factorised a; b (length n) is overwritten with x. */
void bm_lu_solve_transposed(const double *lu, const int *piv, int n, double *b);

/* Solve for nrhs right-hand sides stored one after another (n each). */
void bm_lu_solve_many(const double *lu, const int *piv, int n, double *b, int nrhs);

#endif
