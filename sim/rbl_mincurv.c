/* The minimum-curvature start of the racing line (docs/model.md §5.8): a sparse bound-constrained QP in the
 * control points, relinearised about the current line. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_math.h"
#include "rbl_optimize_internal.h"
#include "rbl_sparse.h"

/* The QP scratch: the band H[j * BW + d + P] (couples j and j + d), the linear term b0, and the sparse
 * solve's arrays. */
typedef struct qp {
    int P, BW;
    double *H, *b0, *val, *rhs, *cs, *x;
    int *ri, *ci, *fixed, *map;
    rbl_sparse_solver *solver;
} qp;

#define JJ(j, d) ((size_t)((((long)(j) + (d)) % (long)K + (long)K) % (long)K))

/* The quadratic model about the current line: kappa_i ~ (kappa_i(c0) - a_i . c0) + a_i . c, so that
 * sum_i kappa_i^2 ds = 1/2 c^T H c + b0^T c + const, in one of two forms (opt_mincurv says when each):
 *   straight: a_i = B''_i, the curvature's change as on a straightened road (n'' alone: the form of the
 *             minimum-curvature QP of Heilmeier et al. that TUM's GRTO solves), which cuts a hairpin's inside;
 *   spine:    a_i = (Omega_z^2/q^2) B_i + B''_i, the first-order change in n about the spine too, which pushes
 *             each pass away from a corner's inside (where q = 1 - n Omega_z is small the curvature grows
 *             fastest) and on a wide road settles on the outside of the hairpins (on GRTO's Berlin, margin
 *             1.7 m, a line 97 m longer and 2.7 % slower than GRTO's iterated minimum-curvature line; the full
 *             Jacobian of kappa_g in n, n', n'' found the same outside line). */
static void assemble(opt_work *w, qp *m, int straight) {
    const rbl_path_stations *st = rbl_path_get(w->path);
    size_t K = w->line.knot_count, N = w->N;
    double h = w->line.spacing, *H = m->H, *b0 = m->b0;
    const int P = m->P, BW = m->BW;
    memset(H, 0, K * (size_t)BW * sizeof *H);
    memset(b0, 0, K * sizeof *b0);
    for (size_t i = 0; i < N; ++i) {
        size_t idx[5];
        double t, b[5], d1[5], d2[5];
        line_locate_u(&w->line, line_u_at(&w->line, st, i), idx, &t);
        line_basis(P, t, b, d1, d2);
        double du = w->line.u ? w->line.du[i] : 1.0 / h, ddu = w->line.u ? w->line.ddu[i] : 0.0;
        double q = 1.0 - st->n[i] * st->omega_z[i];
        double dk = straight ? 0.0 : rbl_sq(st->omega_z[i] / q);
        double a[5], ac = 0.0;
        for (int k = 0; k <= P; ++k) {
            a[k] = dk * b[k] + d2[k] * du * du + d1[k] * ddu;
            ac += a[k] * w->line.c[idx[k]];
        }
        /* kappa ~ (kappa0 - a.c0) + a.c: f = 1/2 c^T H c + b0^T c */
        double k0 = st->kappa_g[i] - ac;
        for (int k = 0; k <= P; ++k) {
            b0[idx[k]] += a[k] * k0 * st->ds;
            for (int l = 0; l <= P; ++l) H[idx[k] * (size_t)BW + (size_t)(l - k + P)] += a[k] * a[l] * st->ds;
        }
    }
    double dmax = 0.0;
    for (size_t j = 0; j < K; ++j) dmax = rbl_max(dmax, H[j * (size_t)BW + (size_t)P]);
    for (size_t j = 0; j < K; ++j) H[j * (size_t)BW + (size_t)P] += 1e-9 * dmax; /* tiny ridge against a flat direction */
}

/* The bound-constrained QP by a primal active-set method from the (feasible) current line: solve on the free
 * set with Eigen's sparse LDL^T, step toward that solution up to the first blocking bound, and release bounds
 * whose multipliers have the wrong sign. */
static rbl_status active_set(opt_work *w, qp *q, rbl_error *err) {
    size_t K = w->line.knot_count;
    const int P = q->P, BW = q->BW;
    double *H = q->H, *b0 = q->b0, *val = q->val, *rhs = q->rhs, *cs = q->cs, *x = q->x;
    int *ri = q->ri, *ci = q->ci, *fixed = q->fixed, *map = q->map;
    rbl_sparse_solver *solver = q->solver;
    rbl_status stt = RBL_OK;
    /* the current line is feasible; mark the variables sitting on a bound */
    for (size_t j = 0; j < K; ++j)
        fixed[j] = w->line.c[j] <= w->line.lo[j] ? -1 : (w->line.c[j] >= w->line.hi[j] ? 1 : 0);
    for (int it = 0; it < 4 * (int)K + 20 && !stt; ++it) {
        /* solve on the free set */
        size_t nfree = 0;
        for (size_t j = 0; j < K; ++j) map[j] = fixed[j] ? -1 : (int)nfree++;
        size_t nnz = 0;
        for (size_t j = 0; j < K; ++j) {
            if (fixed[j]) continue;
            double r = -b0[j];
            for (int d = -P; d <= P; ++d) {
                size_t jj = JJ(j, d);
                double hv = H[j * (size_t)BW + (size_t)(d + P)];
                if (hv == 0.0) continue;
                if (fixed[jj]) {
                    r -= hv * w->line.c[jj];
                } else {
                    ri[nnz] = map[j];
                    ci[nnz] = map[jj];
                    val[nnz] = hv;
                    ++nnz;
                }
            }
            rhs[map[j]] = r;
        }
        if (nfree > 0) stt = rbl_sparse_solve_spd(solver, nfree, nnz, ri, ci, val, rhs, x, err);
        if (stt) break;
        for (size_t j = 0; j < K; ++j) cs[j] = fixed[j] ? w->line.c[j] : x[map[j]];
        /* step toward cs up to the first blocking bound */
        double tmax = 1.0;
        size_t block = K;
        for (size_t j = 0; j < K; ++j) {
            if (fixed[j]) continue;
            double d = cs[j] - w->line.c[j];
            if (d > 0.0 && w->line.c[j] + d > w->line.hi[j]) {
                double t = (w->line.hi[j] - w->line.c[j]) / d;
                if (t < tmax) tmax = t, block = j;
            } else if (d < 0.0 && w->line.c[j] + d < w->line.lo[j]) {
                double t = (w->line.lo[j] - w->line.c[j]) / d;
                if (t < tmax) tmax = t, block = j;
            }
        }
        for (size_t j = 0; j < K; ++j)
            if (!fixed[j]) w->line.c[j] = rbl_clamp(w->line.c[j] + tmax * (cs[j] - w->line.c[j]), w->line.lo[j], w->line.hi[j]);
        if (block < K) {
            fixed[block] = cs[block] > w->line.c[block] ? 1 : -1;
            w->line.c[block] = fixed[block] > 0 ? w->line.hi[block] : w->line.lo[block];
            continue;
        }
        /* at the free-set optimum: release the bound with the most negative multiplier */
        size_t rel = K;
        double worst = 0.0;
        for (size_t j = 0; j < K; ++j) {
            if (!fixed[j]) continue;
            double g = b0[j];
            for (int d = -P; d <= P; ++d) g += H[j * (size_t)BW + (size_t)(d + P)] * w->line.c[JJ(j, d)];
            double m = fixed[j] < 0 ? g : -g; /* >= 0 at a true optimum */
            if (m < worst) {
                worst = m;
                rel = j;
            }
        }
        if (rel == K) break;
        fixed[rel] = 0;
    }
    return stt;
}

/* The objective at the current line: sum_i kappa_i^2 ds with the path's own kappa_g (after opt_apply_line). */
static double curvature_energy(const opt_work *w) {
    const rbl_path_stations *st = rbl_path_get(w->path);
    double f = 0.0;
    for (size_t i = 0; i < w->N; ++i) f += st->kappa_g[i] * st->kappa_g[i];
    return f * st->ds;
}

/* Minimum curvature: minimise sum_i kappa_i^2 ds with kappa_i linearised about the current line (the straight or
 * the spine form of assemble), subject to the box on c (the bounds at the peaks); relinearised up to `passes`
 * times. Each pass is kept only where the
 * true objective falls (halving the step toward it up to four times; a convex combination of lines in the box
 * stays in it), and the passes stop when one gains less than 1e-4: undamped, the passes of the straightened
 * model diverged on Berlin at 8 m control points (sum kappa^2 ds 0.826 after the first, 1.07 after ten; the
 * start's lap time spread 80.9-81.9 s over control-point spacings of 8-13 m). */
rbl_status opt_mincurv(opt_work *w, int passes, int straight, rbl_error *err) {
    size_t K = w->line.knot_count;
    qp q;
    q.P = w->line.degree;
    q.BW = 2 * q.P + 1;
    size_t cap = K * (size_t)q.BW;
    q.ri = malloc(cap * sizeof *q.ri);
    q.ci = malloc(cap * sizeof *q.ci);
    q.fixed = calloc(K, sizeof *q.fixed);
    q.val = malloc(cap * sizeof *q.val);
    q.rhs = malloc(K * sizeof *q.rhs);
    q.b0 = malloc(K * sizeof *q.b0);
    q.H = calloc(cap, sizeof *q.H);
    q.cs = malloc(K * sizeof *q.cs);
    q.x = malloc(K * sizeof *q.x);
    q.map = malloc(K * sizeof *q.map);
    q.solver = rbl_sparse_create();
    rbl_status stt = RBL_OK;
    if (!q.ri || !q.ci || !q.fixed || !q.val || !q.rhs || !q.b0 || !q.H || !q.cs || !q.x || !q.map || !q.solver)
        stt = rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    double *c_old = stt ? NULL : malloc(2 * K * sizeof *c_old), *c_new = c_old ? c_old + K : NULL;
    if (!stt && !c_old) stt = rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    if (!stt) opt_apply_line(w);
    double f = stt ? 0.0 : curvature_energy(w);
    for (int pass = 0; pass < passes && !stt; ++pass) {
        memcpy(c_old, w->line.c, K * sizeof *c_old);
        assemble(w, &q, straight);
        stt = active_set(w, &q, err);
        if (stt) break;
        memcpy(c_new, w->line.c, K * sizeof *c_new);
        double f_new = INFINITY, step = 1.0;
        for (int half = 0; half < 5; ++half, step *= 0.5) {
            for (size_t j = 0; j < K; ++j) w->line.c[j] = c_old[j] + step * (c_new[j] - c_old[j]);
            opt_apply_line(w);
            f_new = curvature_energy(w);
            if (f_new < f) break;
        }
        if (!(f_new < f)) {
            memcpy(w->line.c, c_old, K * sizeof *c_old);
            break;
        }
        double gain = (f - f_new) / f;
        f = f_new;
        if (gain < 1e-4) break;
    }
    free(c_old);
    rbl_sparse_destroy(q.solver);
    free(q.ri);
    free(q.ci);
    free(q.fixed);
    free(q.val);
    free(q.rhs);
    free(q.b0);
    free(q.H);
    free(q.cs);
    free(q.x);
    free(q.map);
    if (!stt) opt_apply_line(w);
    return stt;
}
#undef JJ
