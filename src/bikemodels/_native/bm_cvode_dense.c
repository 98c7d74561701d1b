/* The dense SUNLinearSolver of bm_cvode_dense.h (SUNDIALS 6 and 7). */
#include <stdlib.h>
#include <string.h>

#include <sunmatrix/sunmatrix_dense.h>
#include <nvector/nvector_serial.h>

#include "bm_cvode_dense.h"
#include "bm_linalg.h"

typedef struct {
    int n;
    double *lu;       /* row-major LU of the last matrix set up */
    int *piv;
    long last_flag;
} dense_content;

#define CONTENT(S) ((dense_content *)(S)->content)

static SUNLinearSolver_Type dense_type(SUNLinearSolver S)
{
    (void)S;
    return SUNLINEARSOLVER_DIRECT;
}

static SUNLinearSolver_ID dense_id(SUNLinearSolver S)
{
    (void)S;
    return SUNLINEARSOLVER_CUSTOM;
}

static int dense_initialize(SUNLinearSolver S)
{
    CONTENT(S)->last_flag = SUNLS_SUCCESS;
    return SUNLS_SUCCESS;
}

/* A is column-major (SUNDenseMatrix): transposed into the row-major buffer. */
static int dense_setup(SUNLinearSolver S, SUNMatrix A)
{
    dense_content *c = CONTENT(S);
    const int n = c->n;
    const sunrealtype *a = SM_DATA_D(A);
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) c->lu[i * n + j] = a[(size_t)j * n + i];
    /* a zero pivot is recoverable: CVODE retries with a smaller step */
    c->last_flag = bm_lu_factor(c->lu, c->piv, n) ? SUNLS_LUFACT_FAIL : SUNLS_SUCCESS;
    return (int)c->last_flag;
}

static int dense_solve(SUNLinearSolver S, SUNMatrix A, N_Vector x, N_Vector b, sunrealtype tol)
{
    (void)A; (void)tol;
    dense_content *c = CONTENT(S);
    double *xv = N_VGetArrayPointer(x);
    if (xv != N_VGetArrayPointer(b)) memcpy(xv, N_VGetArrayPointer(b), sizeof(double) * (size_t)c->n);
    bm_lu_solve(c->lu, c->piv, c->n, xv);
    c->last_flag = SUNLS_SUCCESS;
    return SUNLS_SUCCESS;
}

static sunindextype dense_last_flag(SUNLinearSolver S)
{
    return (sunindextype)CONTENT(S)->last_flag;
}

static int dense_free(SUNLinearSolver S)
{
    if (!S) return SUNLS_SUCCESS;
    if (S->content) {
        free(CONTENT(S)->lu);
        free(CONTENT(S)->piv);
        free(S->content);
        S->content = NULL;
    }
    SUNLinSolFreeEmpty(S);
    return SUNLS_SUCCESS;
}

SUNLinearSolver bm_dense_solver(int n, SUNContext ctx)
{
    SUNLinearSolver S = SUNLinSolNewEmpty(ctx);
    if (!S) return NULL;
    S->ops->gettype = dense_type;
    S->ops->getid = dense_id;
    S->ops->initialize = dense_initialize;
    S->ops->setup = dense_setup;
    S->ops->solve = dense_solve;
    S->ops->lastflag = dense_last_flag;
    S->ops->free = dense_free;
    dense_content *c = calloc(1, sizeof(dense_content));
    S->content = c;
    if (c) {
        c->n = n;
        c->lu = malloc(sizeof(double) * (size_t)n * (size_t)n);
        c->piv = malloc(sizeof(int) * (size_t)n);
    }
    if (!c || !c->lu || !c->piv) {
        dense_free(S);
        return NULL;
    }
    return S;
}
