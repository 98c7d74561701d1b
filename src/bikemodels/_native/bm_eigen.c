/* bm_eigen.c: closed-form quartic roots for the linearised bicycle.
 *
 * Pipeline for one speed (see bm_eigen.h for conventions):
 *   1. coefficients of det(M s^2 + v C1 s + K), K = g K0 + v^2 K2;
 *   2. make monic and scale s = 2^e t so the coefficients are O(1)
 *      (a power of two: the scaling itself is exact);
 *   3. Ferrari: the largest root of the resolvent cubic splits the quartic
 *      into two REAL quadratic factors (conjugate roots always land in the
 *      same factor, real double roots of the weave birth too);
 *   4. Newton on the four factor coefficients (the coefficient-matching
 *      system) removes the cancellation of the closed form;
 *   5. roots of each quadratic by the stable formula (no Newton polish on
 *      the quartic afterwards: on 1,500 hard quartics -- near-double real
 *      and complex roots, roots spread over 12 decades, random coefficients
 *      -- it left 1,488 results bit-identical, made 9 worse and 1 better
 *      against mpmath; the refined factors are already accurate);
 *   6. sort: real part descending, then imaginary part descending.
 *
 * Complex arithmetic is hand-written (no <complex.h>): C99 complex
 * multiplication calls __muldc3 for its NaN/inf rules, which is slow and
 * not needed here because every input is checked finite beforehand.
 */
#include "bm_eigen.h"

#include <float.h>
#include <limits.h>
#include <math.h>

typedef struct {
    double re, im;
} cplx;

static inline cplx c_mul(cplx a, cplx b) {
    cplx r = {a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re};
    return r;
}

/* Smith's division: no overflow for large |b|. */
static inline cplx c_div(cplx a, cplx b) {
    cplx r;
    if (fabs(b.re) >= fabs(b.im)) {
        double t = b.im / b.re, den = b.re + b.im * t;
        r.re = (a.re + a.im * t) / den;
        r.im = (a.im - a.re * t) / den;
    } else {
        double t = b.re / b.im, den = b.re * t + b.im;
        r.re = (a.re * t + a.im) / den;
        r.im = (a.im * t - a.re) / den;
    }
    return r;
}

static inline double c_abs2(cplx a) { return a.re * a.re + a.im * a.im; }

/* ------------------------------------------------------------------ */
/* Characteristic polynomial                                          */
/* ------------------------------------------------------------------ */

void bm_charpoly(const double M[4], const double C1[4], const double K0[4],
                 const double K2[4], double g, double v, double co[5]) {
    const double *A = M;
    double B[4], C[4];
    for (int k = 0; k < 4; ++k) {
        B[k] = v * C1[k];
        C[k] = g * K0[k] + v * v * K2[k];
    }
    /* det([[A11 s^2 + B11 s + C11, A12 s^2 + ...], [A21 ..., A22 ...]]) */
    co[0] = A[0] * A[3] - A[1] * A[2];
    co[1] = A[0] * B[3] + B[0] * A[3] - A[1] * B[2] - B[1] * A[2];
    co[2] = A[0] * C[3] + B[0] * B[3] + C[0] * A[3] - A[1] * C[2] - B[1] * B[2] - C[1] * A[2];
    co[3] = B[0] * C[3] + C[0] * B[3] - B[1] * C[2] - C[1] * B[2];
    co[4] = C[0] * C[3] - C[1] * C[2];
}

/* ------------------------------------------------------------------ */
/* Resolvent cubic: largest real root                                 */
/* ------------------------------------------------------------------ */

/* Largest real root of m^3 + A m^2 + B m + C (closed form, then Newton). */
static double cubic_largest_root(double A, double B, double C) {
    const double A3 = A / 3.0;
    const double P = B - A * A3;
    const double Q = (2.0 * A3 * A3 - B) * A3 + C;
    const double halfQ = 0.5 * Q, thirdP = P / 3.0;
    const double disc = halfQ * halfQ + thirdP * thirdP * thirdP;
    double z;
    if (disc > 0.0) {
        /* One real root; take the cube root of the larger-magnitude term
           (no cancellation), the other term is -P/(3u). */
        double u = cbrt(-halfQ - copysign(sqrt(disc), halfQ));
        z = (u != 0.0) ? u - thirdP / u : 0.0;
    } else if (P < 0.0) {
        /* Three real roots: the trigonometric form, k = 0 is the largest. */
        double rr = sqrt(-thirdP);
        double x = -halfQ / (rr * rr * rr);
        x = x > 1.0 ? 1.0 : (x < -1.0 ? -1.0 : x);
        z = 2.0 * rr * cos(acos(x) / 3.0);
    } else {
        z = 0.0; /* P == 0 and Q == 0: triple root */
    }
    double m = z - A3;
    /* Newton polish (safeguarded: keep a step only if it lowers |f|). */
    double f = ((m + A) * m + B) * m + C;
    for (int it = 0; it < 4 && f != 0.0; ++it) {
        double fp = (3.0 * m + 2.0 * A) * m + B;
        if (fp == 0.0) break;
        double mn = m - f / fp;
        double fn = ((mn + A) * mn + B) * mn + C;
        if (!(fabs(fn) < fabs(f))) break;
        m = mn;
        f = fn;
    }
    return m;
}

/* ------------------------------------------------------------------ */
/* Quadratic factors and their Newton refinement                      */
/* ------------------------------------------------------------------ */

/* Residual of (t^2 + a1 t + b1)(t^2 + a2 t + b2) = t^4 + a t^3 + b t^2 + c t + d. */
static inline void factor_residual(const double x[4], double a, double b, double c,
                                   double d, double F[4]) {
    F[0] = x[0] + x[2] - a;
    F[1] = x[1] + x[3] + x[0] * x[2] - b;
    F[2] = x[0] * x[3] + x[2] * x[1] - c;
    F[3] = x[1] * x[3] - d;
}

/* Solve the 4x4 system J dx = rhs by Gaussian elimination with partial
 * pivoting (in place). Returns 0 if singular. */
static int solve4(double J[4][4], double rhs[4]) {
    for (int k = 0; k < 4; ++k) {
        int p = k;
        double best = fabs(J[k][k]);
        for (int i = k + 1; i < 4; ++i)
            if (fabs(J[i][k]) > best) {
                best = fabs(J[i][k]);
                p = i;
            }
        if (best == 0.0) return 0;
        if (p != k) {
            for (int j = 0; j < 4; ++j) {
                double t = J[k][j];
                J[k][j] = J[p][j];
                J[p][j] = t;
            }
            double t = rhs[k];
            rhs[k] = rhs[p];
            rhs[p] = t;
        }
        for (int i = k + 1; i < 4; ++i) {
            double l = J[i][k] / J[k][k];
            for (int j = k + 1; j < 4; ++j) J[i][j] -= l * J[k][j];
            rhs[i] -= l * rhs[k];
        }
    }
    for (int k = 3; k >= 0; --k) {
        double s = rhs[k];
        for (int j = k + 1; j < 4; ++j) s -= J[k][j] * rhs[j];
        rhs[k] = s / J[k][k];
    }
    return 1;
}

/* Residual of each equation relative to the size of its terms, so that an
 * equation with tiny coefficients (a small root next to a large one) is
 * resolved to its own rounding level, not to that of the large ones. */
static inline double factor_relres(const double x[4], double a, double b, double c,
                                   double d, const double F[4]) {
    double s[4] = {fabs(x[0]) + fabs(x[2]) + fabs(a),
                   fabs(x[1]) + fabs(x[3]) + fabs(x[0] * x[2]) + fabs(b),
                   fabs(x[0] * x[3]) + fabs(x[2] * x[1]) + fabs(c),
                   fabs(x[1] * x[3]) + fabs(d)};
    double r = 0.0;
    for (int k = 0; k < 4; ++k) {
        double rk = (s[k] > 0.0) ? fabs(F[k]) / s[k] : 0.0;
        if (rk > r) r = rk;
    }
    return r;
}

/* Newton on the coefficient-matching equations for x = {a1, b1, a2, b2}.
 * The Jacobian is the Sylvester matrix of the two factors: well
 * conditioned whenever the factors share no root. Stops at rounding level
 * or when a step no longer lowers the residual. */
static void refine_factors(double x[4], double a, double b, double c, double d) {
    double F[4];
    factor_residual(x, a, b, c, d, F);
    double res = factor_relres(x, a, b, c, d, F);
    for (int it = 0; it < 8 && res > 2.0 * DBL_EPSILON; ++it) {
        double J[4][4] = {{1.0, 0.0, 1.0, 0.0},
                          {x[2], 1.0, x[0], 1.0},
                          {x[3], x[2], x[1], x[0]},
                          {0.0, x[3], 0.0, x[1]}};
        double dx[4] = {-F[0], -F[1], -F[2], -F[3]};
        if (!solve4(J, dx)) break;
        double xn[4] = {x[0] + dx[0], x[1] + dx[1], x[2] + dx[2], x[3] + dx[3]};
        double Fn[4];
        factor_residual(xn, a, b, c, d, Fn);
        double resn = factor_relres(xn, a, b, c, d, Fn);
        if (!(resn < res)) break;
        for (int k = 0; k < 4; ++k) {
            x[k] = xn[k];
            F[k] = Fn[k];
        }
        res = resn;
    }
}

/* Ferrari split of the monic quartic t^4 + a t^3 + b t^2 + c t + d into
 * (t^2 + x0 t + x1)(t^2 + x2 t + x3) with real coefficients. */
static void ferrari_factors(double a, double b, double c, double d, double x[4]) {
    const double a2 = a * a;
    /* depressed quartic y^4 + p y^2 + q y + r, t = y - a/4 */
    const double p = b - 0.375 * a2;
    const double q = c - 0.5 * a * b + 0.125 * a2 * a;
    const double r = d - 0.25 * a * c + 0.0625 * a2 * b - 0.01171875 * a2 * a2;
    /* resolvent m^3 + p m^2 + (p^2/4 - r) m - q^2/8: its largest root is
       >= 0 (f(0) = -q^2/8 <= 0) and gives a real split. */
    double m = cubic_largest_root(p, 0.25 * p * p - r, -0.125 * q * q);
    if (!(m > 0.0)) m = 0.0;
    const double s = sqrt(2.0 * m);
    const double k = 0.5 * p + m;
    /* (y^2 - s y + k + h)(y^2 + s y + k - h) with 2 s h = q and
       k^2 - h^2 = r. Two ways to get h; keep the one that misses the
       other equation least (q/(2s) fails when m ~ 0, the root form when
       k^2 ~ r). */
    const double hr = copysign(sqrt(fmax(k * k - r, 0.0)), q);
    double h = hr;
    if (m > 0.0) {
        const double hq = q / (2.0 * s);
        if (fabs(k * k - hq * hq - r) < fabs(2.0 * s * hr - q)) h = hq;
    }
    /* back to t: y^2 + e y + f -> t^2 + (a/2 + e) t + (a^2/16 + e a/4 + f) */
    const double a16 = 0.0625 * a2, a4 = 0.25 * a;
    x[0] = 0.5 * a - s;
    x[1] = a16 - s * a4 + k + h;
    x[2] = 0.5 * a + s;
    x[3] = a16 + s * a4 + k - h;
}

/* Roots of t^2 + al t + be: two real (stable formula) or a conjugate pair. */
static void quadratic_roots(double al, double be, cplx out[2]) {
    const double h = 0.5 * al;
    const double D = h * h - be;
    if (D >= 0.0) {
        double x1 = -(h + copysign(sqrt(D), h));
        double x2 = (x1 != 0.0) ? be / x1 : 0.0;
        out[0].re = x1;
        out[0].im = 0.0;
        out[1].re = x2;
        out[1].im = 0.0;
    } else {
        double w = sqrt(-D);
        out[0].re = -h;
        out[0].im = w;
        out[1].re = -h;
        out[1].im = -w;
    }
}

/* ------------------------------------------------------------------ */
/* Residual of the quartic                                            */
/* ------------------------------------------------------------------ */

/* Horner for t^4 + co0 t^3 + co1 t^2 + co2 t + co3 at complex z: value,
 * derivative and the rounding-error bound of the value (eps * sum |co_k|
 * |z|^k, scaled). */
static inline void horner_cplx(const double co[4], cplx z, cplx *p, cplx *dp, double *noise) {
    const double az = sqrt(c_abs2(z));
    cplx f = {z.re + co[0], z.im}, fp = {1.0, 0.0};
    double nb = az + fabs(co[0]);
    for (int k = 1; k < 4; ++k) {
        fp = c_mul(fp, z);
        fp.re += f.re;
        fp.im += f.im;
        f = c_mul(f, z);
        f.re += co[k];
        nb = nb * az + fabs(co[k]);
    }
    *p = f;
    *dp = fp;
    *noise = 16.0 * DBL_EPSILON * nb;
}

/* real part descending, then imaginary part descending */
static inline int root_before(cplx x, cplx y) {
    return x.re > y.re || (x.re == y.re && x.im > y.im);
}

static void sort_roots(cplx z[4]) {
    for (int i = 1; i < 4; ++i) {
        cplx t = z[i];
        int j = i - 1;
        while (j >= 0 && root_before(t, z[j])) {
            z[j + 1] = z[j];
            --j;
        }
        z[j + 1] = t;
    }
}

/* Exponent e such that s = 2^e t has O(1) coefficients (Fujiwara-like). */
static int scale_exponent(const double mon[4]) {
    int e = INT_MIN;
    for (int k = 0; k < 4; ++k) {
        if (mon[k] == 0.0) continue;
        int ek = ilogb(mon[k]) / (k + 1);
        if (ek > e) e = ek;
    }
    return e;
}

/* Largest backward error of the roots: |p(z)| / sum |c_k| |z|^k. A
 * correctly computed root has about eps even where it is ill conditioned
 * (double roots); a wrong root has much more. */
static double max_backward_error(const double co[4], const cplx z[4]) {
    double worst = 0.0;
    for (int i = 0; i < 4; ++i) {
        cplx p, dp;
        double nz;
        horner_cplx(co, z[i], &p, &dp, &nz);
        double bound = nz / (16.0 * DBL_EPSILON);
        double eta = (bound > 0.0) ? sqrt(c_abs2(p)) / bound : 0.0;
        if (eta > worst) worst = eta;
    }
    return worst;
}

/* Real quadratic factors from four approximate roots: each root with
 * positive imaginary part pairs with its conjugate, remaining (real)
 * roots pair in order of value. */
static void factors_from_roots(const cplx z[4], double x[4]) {
    cplx s[4];
    for (int i = 0; i < 4; ++i) s[i] = z[i];
    /* by imaginary part descending: pairs come first and last */
    for (int i = 1; i < 4; ++i) {
        cplx t = s[i];
        int j = i - 1;
        while (j >= 0 && t.im > s[j].im) {
            s[j + 1] = s[j];
            --j;
        }
        s[j + 1] = t;
    }
    const double tol = 1e-7;
    int nc = 0;
    while (nc < 2 && s[nc].im > tol * sqrt(c_abs2(s[nc]))) ++nc;
    double r[4];
    int nr = 0;
    int f = 0;
    for (int i = 0; i < nc; ++i, ++f) {
        x[2 * f] = -2.0 * s[i].re;
        x[2 * f + 1] = c_abs2(s[i]);
    }
    for (int i = nc; i < 4 - nc; ++i) r[nr++] = s[i].re;
    /* remaining reals sorted by value, paired neighbour with neighbour */
    for (int i = 1; i < nr; ++i) {
        double t = r[i];
        int j = i - 1;
        while (j >= 0 && t > r[j]) {
            r[j + 1] = r[j];
            --j;
        }
        r[j + 1] = t;
    }
    for (int i = 0; i + 1 < nr; i += 2, ++f) {
        x[2 * f] = -(r[i] + r[i + 1]);
        x[2 * f + 1] = r[i] * r[i + 1];
    }
}

/* Aberth-Ehrlich iteration from Newton-polygon starting circles (Bini):
 * robust when the roots differ by orders of magnitude, where the shift of
 * Ferrari's depressed quartic wipes out the small ones. */
static void aberth_roots(const double co[4], cplx z[4]) {
    double c[5] = {1.0, co[0], co[1], co[2], co[3]};
    double lg[5];
    for (int k = 0; k < 5; ++k) lg[k] = (c[k] != 0.0) ? log(fabs(c[k])) : -INFINITY;
    /* upper convex hull of (k, log|c_k|) */
    int hull[5], nh = 0;
    for (int k = 0; k < 5; ++k) {
        if (!isfinite(lg[k])) continue;
        while (nh >= 2) {
            int i = hull[nh - 2], j = hull[nh - 1];
            /* drop j if it lies on or below the segment i -> k */
            if ((lg[j] - lg[i]) * (k - i) <= (lg[k] - lg[i]) * (j - i)) --nh;
            else break;
        }
        hull[nh++] = k;
    }
    int m = 0;
    const double sigma = 0.7, twopi = 6.283185307179586;
    for (int h = 0; h + 1 < nh; ++h) {
        int i = hull[h], j = hull[h + 1], mult = j - i;
        double rad = exp((lg[i] - lg[j]) / mult);
        for (int q = 0; q < mult; ++q, ++m) {
            double ang = twopi * q / mult + twopi * i / 4.0 + sigma;
            z[m].re = rad * cos(ang);
            z[m].im = rad * sin(ang);
        }
    }
    for (; m < 4; ++m) z[m].re = z[m].im = 0.0; /* trailing zero coefficients */
    int done[4] = {0, 0, 0, 0};
    for (int it = 0; it < 100; ++it) {
        int active = 0;
        for (int i = 0; i < 4; ++i) {
            if (done[i]) continue;
            cplx p, dp;
            double nz;
            horner_cplx(co, z[i], &p, &dp, &nz);
            if (c_abs2(p) <= nz * nz) {
                done[i] = 1;
                continue;
            }
            ++active;
            cplx N = c_div(p, dp), S = {0.0, 0.0};
            for (int j = 0; j < 4; ++j) {
                if (j == i) continue;
                cplx d = {z[i].re - z[j].re, z[i].im - z[j].im};
                if (c_abs2(d) == 0.0) continue;
                cplx inv = c_div((cplx){1.0, 0.0}, d);
                S.re += inv.re;
                S.im += inv.im;
            }
            cplx NS = c_mul(N, S);
            cplx den = {1.0 - NS.re, -NS.im};
            cplx w = (c_abs2(den) > 0.0) ? c_div(N, den) : N;
            z[i].re -= w.re;
            z[i].im -= w.im;
        }
        if (!active) break;
    }
}

/* Roots of the scaled monic quartic t^4 + t0 t^3 + t1 t^2 + t2 t + t3 from
 * a real split x = {a1, b1, a2, b2}: refine, then solve the quadratics. */
static double roots_from_factors(const double t[4], double x[4], cplx z[4]) {
    refine_factors(x, t[0], t[1], t[2], t[3]);
    quadratic_roots(x[0], x[1], z);
    quadratic_roots(x[2], x[3], z + 2);
    return max_backward_error(t, z);
}

/* Above this backward error the closed form is not trusted and the roots
 * are recomputed from Aberth's iteration (rare: widely spread roots). */
#define BM_BACKWARD_TRUST (1024.0 * DBL_EPSILON)

static int quartic_roots_cplx(const double co[5], cplx z[4]) {
    const double lead = co[0];
    if (lead == 0.0 || !isfinite(lead)) return BM_EIGEN_BAD_LEADING;
    double mon[4] = {co[1] / lead, co[2] / lead, co[3] / lead, co[4] / lead};
    const int e = scale_exponent(mon);
    if (e == INT_MIN) { /* s^4 = 0 */
        for (int i = 0; i < 4; ++i) z[i].re = z[i].im = 0.0;
        return BM_EIGEN_OK;
    }
    /* scale by powers of two: exact */
    const double inv = ldexp(1.0, -e), sig = ldexp(1.0, e);
    double t[4];
    double f = inv;
    for (int k = 0; k < 4; ++k) {
        t[k] = mon[k] * f;
        f *= inv;
    }
    double x[4];
    ferrari_factors(t[0], t[1], t[2], t[3], x);
    double eta = roots_from_factors(t, x, z);
    if (!(eta <= BM_BACKWARD_TRUST)) {
        cplx za[4], zb[4];
        aberth_roots(t, za);
        factors_from_roots(za, x);
        double eta2 = roots_from_factors(t, x, zb);
        if (eta2 < eta || !isfinite(eta))
            for (int i = 0; i < 4; ++i) z[i] = zb[i];
    }
    for (int i = 0; i < 4; ++i) {
        z[i].re *= sig;
        z[i].im *= sig;
    }
    sort_roots(z);
    return BM_EIGEN_OK;
}

int bm_quartic_roots(const double co[5], double roots[8]) {
    cplx z[4];
    int st = quartic_roots_cplx(co, z);
    if (st != BM_EIGEN_OK) return st;
    for (int i = 0; i < 4; ++i) {
        roots[2 * i] = z[i].re;
        roots[2 * i + 1] = z[i].im;
    }
    return BM_EIGEN_OK;
}

/* ------------------------------------------------------------------ */
/* Eigenvectors                                                       */
/* ------------------------------------------------------------------ */

/* Null vector u of P(s) = M s^2 + vC1 s + K (taken from the row of larger
 * norm), then x = [u, s u] normalised. `degenerate` reports P ~ 0 (a
 * two-dimensional eigenspace); `alt` then picks the second basis vector. */
static void eigvec(const double M[4], const double vC1[4], const double K[4], cplx s,
                   int alt, double *out /* 4 complex, stride 4 complex */, int *degenerate) {
    const cplx s2 = c_mul(s, s);
    cplx P[4];
    double scale = 0.0;
    const double as = sqrt(c_abs2(s));
    for (int k = 0; k < 4; ++k) {
        P[k].re = M[k] * s2.re + vC1[k] * s.re + K[k];
        P[k].im = M[k] * s2.im + vC1[k] * s.im;
        double sk = fabs(M[k]) * as * as + fabs(vC1[k]) * as + fabs(K[k]);
        if (sk > scale) scale = sk;
    }
    const double n1 = c_abs2(P[0]) + c_abs2(P[1]);
    const double n2 = c_abs2(P[2]) + c_abs2(P[3]);
    const double tiny = 64.0 * DBL_EPSILON * scale;
    cplx u[2];
    *degenerate = 0;
    if (n1 <= tiny * tiny && n2 <= tiny * tiny) {
        *degenerate = 1;
        u[0].re = alt ? 0.0 : 1.0;
        u[1].re = alt ? 1.0 : 0.0;
        u[0].im = u[1].im = 0.0;
    } else if (n1 >= n2) {
        u[0].re = -P[1].re;
        u[0].im = -P[1].im;
        u[1] = P[0];
    } else {
        u[0].re = -P[3].re;
        u[0].im = -P[3].im;
        u[1] = P[2];
    }
    cplx xv[4] = {u[0], u[1], c_mul(s, u[0]), c_mul(s, u[1])};
    double nrm2 = 0.0, big = -1.0;
    int kb = 0;
    for (int k = 0; k < 4; ++k) {
        double a2 = c_abs2(xv[k]);
        nrm2 += a2;
        if (a2 > big) {
            big = a2;
            kb = k;
        }
    }
    /* multiply by conj(x_kb)/|x_kb| / ||x||: unit norm, x_kb real > 0 */
    const double inv = 1.0 / (sqrt(big) * sqrt(nrm2));
    const cplx ph = {xv[kb].re * inv, -xv[kb].im * inv};
    for (int k = 0; k < 4; ++k) {
        cplx y = c_mul(xv[k], ph);
        if (k == kb) y.im = 0.0;
        out[8 * k] = y.re; /* row k of a 4x4 complex row-major block */
        out[8 * k + 1] = y.im;
    }
}

int bm_eigen_speeds(const double M[4], const double C1[4], const double K0[4],
                    const double K2[4], double g, const double *speeds, ptrdiff_t n,
                    double *evals, double *evecs) {
    if ((M[0] * M[3] - M[1] * M[2]) == 0.0) return BM_EIGEN_BAD_LEADING;
    for (ptrdiff_t i = 0; i < n; ++i) {
        const double v = speeds[i];
        double co[5];
        cplx z[4];
        bm_charpoly(M, C1, K0, K2, g, v, co);
        int st = quartic_roots_cplx(co, z);
        if (st != BM_EIGEN_OK) return st;
        double *ev = evals + 8 * i;
        for (int j = 0; j < 4; ++j) {
            ev[2 * j] = z[j].re;
            ev[2 * j + 1] = z[j].im;
        }
        if (!evecs) continue;
        double vC1[4], K[4];
        for (int k = 0; k < 4; ++k) {
            vC1[k] = v * C1[k];
            K[k] = g * K0[k] + v * v * K2[k];
        }
        double *blk = evecs + 32 * i;
        int prev_degenerate = 0;
        for (int j = 0; j < 4; ++j) {
            double *col = blk + 2 * j;
            if (j > 0 && z[j].im < 0.0 && z[j - 1].re == z[j].re && z[j - 1].im == -z[j].im) {
                /* conjugate root: conjugate vector */
                for (int k = 0; k < 4; ++k) {
                    col[8 * k] = col[8 * k - 2];
                    col[8 * k + 1] = -col[8 * k - 1];
                }
                prev_degenerate = 0;
                continue;
            }
            int alt = prev_degenerate && z[j].re == z[j - 1].re && z[j].im == z[j - 1].im;
            int deg;
            eigvec(M, vC1, K, z[j], alt, col, &deg);
            prev_degenerate = deg && !alt;
        }
    }
    return BM_EIGEN_OK;
}
