// Eigen adapter behind rbl_sparse.h: sparse normal equations and SPD solves with SimplicialLDLT.
#include "rbl_sparse.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <exception>
#include <new>
#include <vector>

struct rbl_sparse_solver {
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
    bool analyzed = false;     // the Gauss-Newton solve's pattern is the one analysed
    bool spd_analyzed = false; // the SPD solve's pattern (spd_outer, spd_inner) is the one analysed
    Eigen::Index size = 0;
    // the pattern rbl_sparse_solve_spd last analysed (its compressed column starts and row indices)
    std::vector<int> spd_outer, spd_inner;
};

// 1 when A has the pattern the SPD solve analysed last: the ordering (AMD) and the symbolic factorisation are
// then reused, the same numbers as computing them again (the optimiser's Newton steps keep their free set for
// many iterations, and AMD was a third of the solve)
static bool same_spd_pattern(const rbl_sparse_solver *solver, const Eigen::SparseMatrix<double> &A) {
    Eigen::Index n = A.cols(), nnz = A.nonZeros();
    if (!solver->spd_analyzed || solver->size != n || (Eigen::Index)solver->spd_inner.size() != nnz) return false;
    for (Eigen::Index j = 0; j <= n; ++j)
        if (solver->spd_outer[(size_t)j] != A.outerIndexPtr()[j]) return false;
    for (Eigen::Index k = 0; k < nnz; ++k)
        if (solver->spd_inner[(size_t)k] != A.innerIndexPtr()[k]) return false;
    return true;
}

extern "C" rbl_sparse_solver *rbl_sparse_create(void) {
    try {
        return new rbl_sparse_solver();
    } catch (...) {
        return nullptr;
    }
}

extern "C" void rbl_sparse_destroy(rbl_sparse_solver *solver) { delete solver; }

extern "C" rbl_status rbl_sparse_gauss_newton(rbl_sparse_solver *solver, size_t rows, size_t cols, size_t nnz,
                                              const int *row_index, const int *col_index, const double *values,
                                              const double *residual, double lambda, int same_pattern, double *dx,
                                              double *grad, rbl_error *err) {
    try {
        using SpMat = Eigen::SparseMatrix<double>;
        std::vector<Eigen::Triplet<double>> trip;
        trip.reserve(nnz);
        for (size_t k = 0; k < nnz; ++k) trip.emplace_back(row_index[k], col_index[k], values[k]);
        SpMat J((Eigen::Index)rows, (Eigen::Index)cols);
        J.setFromTriplets(trip.begin(), trip.end());
        Eigen::Map<const Eigen::VectorXd> r(residual, (Eigen::Index)rows);
        SpMat A = SpMat(J.transpose()) * J;
        Eigen::VectorXd g = J.transpose() * r;
        // Levenberg-Marquardt damping on the diagonal, plus a tiny floor against singular directions
        double dmax = 0.0;
        for (Eigen::Index i = 0; i < A.rows(); ++i) dmax = std::max(dmax, A.coeff(i, i));
        for (Eigen::Index i = 0; i < A.rows(); ++i) A.coeffRef(i, i) += lambda * A.coeff(i, i) + 1e-14 * dmax;
        if (!same_pattern || !solver->analyzed || solver->size != A.rows()) {
            solver->ldlt.analyzePattern(A);
            solver->analyzed = true;
            solver->spd_analyzed = false;
            solver->size = A.rows();
        }
        solver->ldlt.factorize(A);
        if (solver->ldlt.info() != Eigen::Success)
            return rbl_error_set(err, RBL_ERR_NUMERIC, nullptr, -1, "a well-posed fit", "sparse factorisation failed");
        Eigen::VectorXd x = solver->ldlt.solve(-g);
        if (solver->ldlt.info() != Eigen::Success)
            return rbl_error_set(err, RBL_ERR_NUMERIC, nullptr, -1, "a well-posed fit", "sparse solve failed");
        for (Eigen::Index i = 0; i < x.size(); ++i) dx[i] = x[i];
        if (grad)
            for (Eigen::Index i = 0; i < g.size(); ++i) grad[i] = g[i];
        return RBL_OK;
    } catch (const std::bad_alloc &) {
        return rbl_error_set(err, RBL_ERR_NOMEM, nullptr, -1, nullptr, "out of memory in the sparse solver");
    } catch (const std::exception &e) {
        return rbl_error_set(err, RBL_ERR_INTERNAL, nullptr, -1, nullptr, "sparse solver: %s", e.what());
    } catch (...) {
        return rbl_error_set(err, RBL_ERR_INTERNAL, nullptr, -1, nullptr, "sparse solver: unknown exception");
    }
}

extern "C" rbl_status rbl_sparse_solve_spd(rbl_sparse_solver *solver, size_t n, size_t nnz, const int *row_index,
                                           const int *col_index, const double *values, const double *rhs, double *x,
                                           rbl_error *err) {
    try {
        using SpMat = Eigen::SparseMatrix<double>;
        std::vector<Eigen::Triplet<double>> trip;
        trip.reserve(nnz);
        for (size_t k = 0; k < nnz; ++k) trip.emplace_back(row_index[k], col_index[k], values[k]);
        SpMat A((Eigen::Index)n, (Eigen::Index)n);
        A.setFromTriplets(trip.begin(), trip.end());
        A.makeCompressed();
        if (!same_spd_pattern(solver, A)) {
            solver->ldlt.analyzePattern(A);
            solver->spd_analyzed = true;
            solver->size = A.rows();
            solver->spd_outer.assign(A.outerIndexPtr(), A.outerIndexPtr() + A.cols() + 1);
            solver->spd_inner.assign(A.innerIndexPtr(), A.innerIndexPtr() + A.nonZeros());
        }
        solver->analyzed = false;
        solver->ldlt.factorize(A);
        if (solver->ldlt.info() != Eigen::Success)
            return rbl_error_set(err, RBL_ERR_NUMERIC, nullptr, -1, "a positive definite system",
                                 "sparse factorisation failed");
        Eigen::Map<const Eigen::VectorXd> b(rhs, (Eigen::Index)n);
        Eigen::VectorXd sol = solver->ldlt.solve(b);
        for (size_t i = 0; i < n; ++i) x[i] = sol[(Eigen::Index)i];
        return RBL_OK;
    } catch (const std::bad_alloc &) {
        return rbl_error_set(err, RBL_ERR_NOMEM, nullptr, -1, nullptr, "out of memory in the sparse solver");
    } catch (const std::exception &e) {
        return rbl_error_set(err, RBL_ERR_INTERNAL, nullptr, -1, nullptr, "sparse solver: %s", e.what());
    } catch (...) {
        return rbl_error_set(err, RBL_ERR_INTERNAL, nullptr, -1, nullptr, "sparse solver: unknown exception");
    }
}
