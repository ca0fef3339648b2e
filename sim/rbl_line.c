/* The racing line n(s) as a periodic uniform B-spline (docs/model.md §5.8): evaluation, the knot coordinate,
 * the constraint points that keep it in the band, and the fit to given offsets. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_math.h"
#include "rbl_optimize_internal.h"
#include "rbl_sparse.h"

/* Uniform B-spline basis of degree 3 (C2) or 4 (C3) on t in [0, 1) and its first two derivatives (per unit
 * t): entries k = 0..degree belong to control points m - 2 + k (cubic: m - 1 + k) of interval m. Control
 * point j peaks at u = j (cubic) or j + 1/2 (quartic). */
void line_basis(int degree, double t, double *b, double *d1, double *d2) {
    double t2 = t * t, t3 = t2 * t, u = 1.0 - t;
    if (degree == 3) {
        b[0] = u * u * u / 6.0;
        b[1] = (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0;
        b[2] = (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0;
        b[3] = t3 / 6.0;
        d1[0] = -u * u / 2.0;
        d1[1] = (9.0 * t2 - 12.0 * t) / 6.0;
        d1[2] = (-9.0 * t2 + 6.0 * t + 3.0) / 6.0;
        d1[3] = t2 / 2.0;
        d2[0] = u;
        d2[1] = 3.0 * t - 2.0;
        d2[2] = -3.0 * t + 1.0;
        d2[3] = t;
        return;
    }
    double t4 = t3 * t;
    b[0] = u * u * u * u / 24.0;
    b[1] = (-4.0 * t4 + 12.0 * t3 - 6.0 * t2 - 12.0 * t + 11.0) / 24.0;
    b[2] = (6.0 * t4 - 12.0 * t3 - 6.0 * t2 + 12.0 * t + 11.0) / 24.0;
    b[3] = (-4.0 * t4 + 4.0 * t3 + 6.0 * t2 + 4.0 * t + 1.0) / 24.0;
    b[4] = t4 / 24.0;
    d1[0] = -u * u * u / 6.0;
    d1[1] = (-16.0 * t3 + 36.0 * t2 - 12.0 * t - 12.0) / 24.0;
    d1[2] = (24.0 * t3 - 36.0 * t2 - 12.0 * t + 12.0) / 24.0;
    d1[3] = (-16.0 * t3 + 12.0 * t2 + 12.0 * t + 4.0) / 24.0;
    d1[4] = t3 / 6.0;
    d2[0] = u * u / 2.0;
    d2[1] = (-48.0 * t2 + 72.0 * t - 12.0) / 24.0;
    d2[2] = (72.0 * t2 - 72.0 * t - 12.0) / 24.0;
    d2[3] = (-48.0 * t2 + 24.0 * t + 12.0) / 24.0;
    d2[4] = t2 / 2.0;
}

void line_locate_u(const rbl_line *L, double x, size_t *idx, double *t) {
    double fl = floor(x);
    *t = x - fl;
    long m = (long)fl, K = (long)L->knot_count, first = L->degree == 3 ? m - 1 : m - 2;
    for (int k = 0; k <= L->degree; ++k) idx[k] = (size_t)((((first + k) % K) + K) % K);
}

double line_u_at(const rbl_line *L, const rbl_path_stations *st, size_t i) {
    return L->u ? L->u[i] : st->s[i] / L->spacing;
}

/* the basis at station i (rbl_line_eval's) */
static void station_basis(const rbl_line *L, const rbl_path_stations *st, size_t i, rbl_line_basis *q) {
    double t;
    line_locate_u(L, line_u_at(L, st, i), q->idx, &t);
    line_basis(L->degree, t, q->b, q->d1, q->d2);
    q->du = L->u ? L->du[i] : 1.0 / L->spacing;
    q->ddu = L->u ? L->ddu[i] : 0.0;
}

void rbl_line_basis_cache(const rbl_line *L, const rbl_path_stations *st, rbl_line_basis *out) {
    for (size_t i = 0; i < st->count; ++i) station_basis(L, st, i, &out[i]);
}

void rbl_line_eval(const rbl_line *L, const rbl_path_stations *st, size_t i, double *n, double *dn, double *ddn) {
    /* the station's basis from the cache where there is one (the optimiser evaluates the line at every change
     * of a control point: the same numbers as computing it here) */
    rbl_line_basis tmp;
    const rbl_line_basis *q = L->basis ? &L->basis[i] : &tmp;
    if (!L->basis) station_basis(L, st, i, &tmp);
    double v = 0, v1 = 0, v2 = 0;
    for (int k = 0; k <= L->degree; ++k) {
        double c = L->c[q->idx[k]];
        v += q->b[k] * c;
        v1 += q->d1[k] * c;
        v2 += q->d2[k] * c;
    }
    /* chain rule through u(s) */
    double du = q->du, ddu = q->ddu;
    *n = v;
    *dn = v1 * du;
    *ddn = v2 * du * du + v1 * ddu;
}

double line_s_of_u(const rbl_line *L, const rbl_path_stations *st, double x) {
    if (!L->u) return x * L->spacing;
    size_t lo = 0, hi = st->count; /* u[lo] <= x < u[hi], u[count] = K at s = L */
    while (hi - lo > 1) {
        size_t mid = (lo + hi) / 2;
        if (L->u[mid] <= x)
            lo = mid;
        else
            hi = mid;
    }
    double u1 = hi < st->count ? L->u[hi] : (double)L->knot_count, s1 = hi < st->count ? st->s[hi] : st->length;
    return st->s[lo] + (x - L->u[lo]) / (u1 - L->u[lo]) * (s1 - st->s[lo]);
}

double line_peak_s(const rbl_line *L, const rbl_path_stations *st, size_t j) {
    return line_s_of_u(L, st, (double)j + (L->degree == 4 ? 0.5 : 0.0));
}

double line_constraint_value(const rbl_line *L, const line_constraint *k) {
    double v = 0.0;
    for (int q = 0; q <= L->degree; ++q) v += k->w[q] * L->c[k->idx[q]];
    return v;
}

/* Constraint 2 j at control point j's peak, 2 j + 1 half-way to the next peak. */
void line_constraints_build(const rbl_line *L, const rbl_path_stations *st, const rbl_road *road, int per,
                            line_constraint *k) {
    size_t K = L->knot_count;
    double off = L->degree == 4 ? 0.5 : 0.0;
    for (size_t p = 0; p < (size_t)per * K; ++p) {
        line_constraint *c = &k[p];
        double x = fmod((double)p / (double)per + off, (double)K), t, d1[5], d2[5];
        line_locate_u(L, x, c->idx, &t);
        line_basis(L->degree, t, c->w, d1, d2);
        c->w2 = 0.0;
        for (int q = 0; q <= L->degree; ++q) c->w2 += c->w[q] * c->w[q];
        c->s = line_s_of_u(L, st, x);
        c->station = (size_t)lround(c->s / st->ds) % st->count;
        rbl_road_point rp;
        rbl_road_eval(road, c->s, &rp, NULL);
        c->w_left = rp.w_left;
        c->w_right = rp.w_right;
        c->lo = -rp.w_left;
        c->hi = rp.w_right;
    }
}

double line_project(rbl_line *L, const line_constraint *k, size_t count) {
    double worst = 0.0;
    for (int sweep = 0; sweep < 400; ++sweep) {
        worst = 0.0;
        for (size_t p = 0; p < count; ++p) {
            double v = line_constraint_value(L, &k[p]), d = 0.0;
            if (v > k[p].hi)
                d = k[p].hi - v;
            else if (v < k[p].lo)
                d = k[p].lo - v;
            if (d == 0.0) continue;
            worst = rbl_max(worst, fabs(d));
            /* a hair past the bound, so that round-off leaves it inside */
            d += d > 0.0 ? 1e-12 : -1e-12;
            for (int q = 0; q <= L->degree; ++q) L->c[k[p].idx[q]] += k[p].w[q] * d / k[p].w2;
        }
        if (worst <= 1e-10) break;
    }
    return worst;
}

/* cyclic moving average over 2 r + 1 stations, three times (close to a Gaussian: smooth enough for u'') */
static void smooth_cyclic(double *x, double *tmp, size_t n, size_t r) {
    if (r == 0 || 2 * r + 1 > n) return;
    for (int pass = 0; pass < 3; ++pass) {
        double acc = 0.0;
        for (size_t k = 0; k <= 2 * r; ++k) acc += x[(k + n - r) % n];
        for (size_t i = 0; i < n; ++i) {
            tmp[i] = acc / (double)(2 * r + 1);
            acc += x[(i + r + 1) % n] - x[(i + n - r) % n];
        }
        memcpy(x, tmp, n * sizeof *x);
    }
}

/* The knot coordinate u(s): du/ds is the knot density, in the ratio 1 : 1.5 between straights and where the
 * road's curvature reaches 1/50 m or changes by 5e-4 1/m^2 (|Omega_z| / 0.02 + |Omega_z'| / 5e-4, smoothed over
 * about 2 h, capped at 1), smoothed again over about h, scaled so that u(L) = K, the number of control points
 * of a uniform spacing h. */
size_t line_knot_map(const rbl_path_stations *st, double h, double *u, double *du, double *ddu, double *tmp) {
    size_t N = st->count;
    double ds = st->ds;
    const double rate_ref = 5e-4, curv_ref = 0.02, ratio = 1.5;
    for (size_t i = 0; i < N; ++i)
        du[i] = fabs(st->omega_z[(i + 1) % N] - st->omega_z[(i + N - 1) % N]) / (2.0 * ds) / rate_ref +
                fabs(st->omega_z[i]) / curv_ref;
    smooth_cyclic(du, tmp, N, (size_t)lround(h / ds));
    for (size_t i = 0; i < N; ++i) du[i] = 1.0 + (ratio - 1.0) * rbl_min(du[i], 1.0);
    smooth_cyclic(du, tmp, N, (size_t)lround(0.5 * h / ds));
    double total = 0.0;
    for (size_t i = 0; i < N; ++i) total += du[i] * ds;
    size_t K = (size_t)lround(st->length / h);
    if (K < 8) K = 8;
    double scale = (double)K / total;
    double acc = 0.0;
    for (size_t i = 0; i < N; ++i) {
        du[i] *= scale;
        u[i] = acc;
        acc += 0.5 * ds * (du[i] + du[(i + 1) % N]);
    }
    /* close exactly at K (round-off of the sum) */
    for (size_t i = 0; i < N; ++i) u[i] *= (double)K / acc;
    for (size_t i = 0; i < N; ++i) ddu[i] = (du[(i + 1) % N] - du[(i + N - 1) % N]) / (2.0 * ds);
    return K;
}

/* Least squares on the stations: the normal equations B^T B c = B^T n (cyclic band of half-width degree,
 * duplicate triplets summed by the solver) solved with Eigen's sparse LDL^T. */
rbl_status line_fit(rbl_line *L, const rbl_path_stations *st, const double *n, rbl_error *err) {
    size_t K = L->knot_count, N = st->count, P = (size_t)L->degree + 1;
    size_t nnz = N * P * P;
    int *ri = malloc(nnz * sizeof *ri), *ci = malloc(nnz * sizeof *ci);
    double *val = malloc(nnz * sizeof *val), *rhs = calloc(K, sizeof *rhs);
    rbl_sparse_solver *solver = rbl_sparse_create();
    rbl_status stt = RBL_OK;
    if (!ri || !ci || !val || !rhs || !solver) stt = rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    for (size_t i = 0, q = 0; i < N && !stt; ++i) {
        size_t idx[5];
        double t, b[5], d1[5], d2[5];
        line_locate_u(L, line_u_at(L, st, i), idx, &t);
        line_basis(L->degree, t, b, d1, d2);
        for (size_t j = 0; j < P; ++j) {
            rhs[idx[j]] += b[j] * n[i];
            for (size_t k = 0; k < P; ++k, ++q) {
                ri[q] = (int)idx[j];
                ci[q] = (int)idx[k];
                val[q] = b[j] * b[k];
            }
        }
    }
    if (!stt) stt = rbl_sparse_solve_spd(solver, K, nnz, ri, ci, val, rhs, L->c, err);
    rbl_sparse_destroy(solver);
    free(ri);
    free(ci);
    free(val);
    free(rhs);
    return stt;
}
