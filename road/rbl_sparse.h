/* A thin C interface to Eigen's sparse Cholesky (LDL^T) for least-squares and quadratic problems.
 * The matrix is given as triplets (row, column, value); duplicates are summed. Implemented in
 * rbl_sparse.cpp; no Eigen type crosses this header, and every entry point catches exceptions. */
#ifndef RBL_SPARSE_H
#define RBL_SPARSE_H

#include <stddef.h>

#include "rbl_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A sparse LDL^T solver (opaque; one thread at a time). */
typedef struct rbl_sparse_solver rbl_sparse_solver;

/* An empty solver; it keeps the symbolic analysis of the last pattern for reuse. Returns the new solver,
 * which the caller destroys, or NULL when out of memory. */
rbl_sparse_solver *rbl_sparse_create(void);
/* Free a solver; solver may be NULL. */
void rbl_sparse_destroy(rbl_sparse_solver *solver);

/* Gauss-Newton / Levenberg-Marquardt step: solve (J^T J + lambda diag(J^T J) + tiny I) dx = -J^T r for
 * J (rows x cols, nnz triplets) and residual r[rows]. same_pattern != 0 reuses the previous analysis.
 * Also returns g = J^T r in grad (may be NULL). */
rbl_status rbl_sparse_gauss_newton(rbl_sparse_solver *solver, size_t rows, size_t cols, size_t nnz, const int *row_index,
                                   const int *col_index, const double *values, const double *residual, double lambda,
                                   int same_pattern, double *dx, double *grad, rbl_error *err);

/* Solve the symmetric positive (semi)definite system A x = b with A given as triplets of its full
 * (both triangles) pattern, n x n. */
rbl_status rbl_sparse_solve_spd(rbl_sparse_solver *solver, size_t n, size_t nnz, const int *row_index,
                                const int *col_index, const double *values, const double *rhs, double *x,
                                rbl_error *err);

#ifdef __cplusplus
}
#endif
#endif
