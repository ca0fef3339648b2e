// Eigen adapter behind rbl_sparse.h: sparse normal equations and SPD solves with SimplicialLDLT.
#include "rbl_sparse.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <exception>
#include <new>
#include <vector>

struct rbl_sparse_solver {
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
    bool analyzed = false;
    Eigen::Index size = 0;
};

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
        solver->ldlt.compute(A);
        solver->analyzed = false;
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
