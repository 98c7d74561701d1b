/* bm_eigen: eigenvalues and eigenvectors of the linearised bicycle
 *
 *     M q'' + v C1 q' + (g K0 + v^2 K2) q = 0,     q = [phi, delta],
 *
 * at many speeds, from the closed-form roots of the characteristic quartic
 * det(M s^2 + v C1 s + g K0 + v^2 K2) = 0 (no LAPACK, no allocation, no
 * Python: safe to call without the GIL).
 *
 * Conventions
 * -----------
 * - 2x2 matrices are row-major: {m11, m12, m21, m22}.
 * - Complex numbers are stored interleaved: {re, im}.
 * - Quartic coefficients are highest power first: c[0] s^4 + ... + c[4].
 * - Roots at one speed are sorted by real part descending, then imaginary
 *   part descending (a conjugate pair: +imag first). Real roots have an
 *   imaginary part of exactly 0; a complex pair is exactly conjugate.
 * - Eigenvectors are of the first-order system with state
 *   x = [phi, delta, phidot, deltadot]; for root s the vector is
 *   [u, s u] with (M s^2 + v C1 s + K) u = 0, scaled to unit Euclidean norm
 *   with its largest-modulus component real and positive.
 *   Output layout per speed: 4x4 row-major, column j is the eigenvector of
 *   root j (as numpy.linalg.eig).
 * - Sizes are the caller's promise, not checked here: M, C1, K0, K2 point
 *   to 4 doubles each, speeds to n, evals to 8 n, evecs (if not NULL) to
 *   32 n. The Python face (eigen.pyx) checks every array's shape, size and
 *   dtype before calling, and copies strided or read-only input into
 *   contiguous buffers, so no call reads or writes past an array.
 */
#ifndef BM_EIGEN_H
#define BM_EIGEN_H

#include <stddef.h>

#define BM_EIGEN_OK 0
#define BM_EIGEN_BAD_LEADING 1 /* det(M) is zero or not finite */

/* Coefficients of det(M s^2 + v C1 s + g K0 + v^2 K2), highest power first. */
void bm_charpoly(const double M[4], const double C1[4], const double K0[4],
                 const double K2[4], double g, double v, double coeffs[5]);

/* Roots of c[0] s^4 + c[1] s^3 + c[2] s^2 + c[3] s + c[4], c[0] != 0,
 * sorted as above, written to roots[8] (interleaved). */
int bm_quartic_roots(const double coeffs[5], double roots[8]);

/* Eigenvalues (and eigenvectors if evecs != NULL) at n speeds.
 * evals: n*4 complex (n*8 doubles); evecs: n*16 complex (n*32 doubles).
 * Returns BM_EIGEN_OK, or BM_EIGEN_BAD_LEADING if det(M) == 0. */
int bm_eigen_speeds(const double M[4], const double C1[4], const double K0[4],
                    const double K2[4], double g, const double *speeds,
                    ptrdiff_t n, double *evals, double *evecs);

#endif
