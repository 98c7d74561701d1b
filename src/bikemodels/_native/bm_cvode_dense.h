/* CVODE's dense linear solver, ours: the Newton matrix I - gamma J of the
 * reduced ODE (tens of unknowns) factored with bm_linalg.h's row-major LU.
 *
 * SUNDIALS' own dense solver (SUNLinSol_Dense: SUNDlsMat_denseGETRF/GETRS,
 * column pointers) was measured at 3.2x the cost of bm_lu_factor and 2.2-3.4x
 * that of bm_lu_solve at 22 unknowns (the braking model), where its back
 * substitutions were 9 % of a whole braking integration (perf). Same pivoting
 * (partial, by rows), so the same solutions to rounding; bench/bench_braking.py
 * runs the two side by side (11-19 % less time per CVODE step with ours). */
#ifndef BM_CVODE_DENSE_H
#define BM_CVODE_DENSE_H

#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>

/* A direct SUNLinearSolver for an n x n SUNDenseMatrix; NULL if out of memory. */
SUNLinearSolver bm_dense_solver(int n, SUNContext ctx);

#endif
