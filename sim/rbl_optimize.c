/* Racing-line optimisation (MODEL.md §5.8): B-spline line, minimum-curvature warm start, projected
 * gradient descent on the QSS lap time with local finite differences. */
#include "rbl_optimize.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_math.h"
#include "rbl_fcl.h"
#include "rbl_sparse.h"
#include "rbl_time.h"

rbl_optimize_options rbl_optimize_options_default(void) {
    rbl_optimize_options o;
    memset(&o, 0, sizeof o);
    o.knot_spacing = 12.0;
    o.adaptive_knots = 0;
    o.margin = -1.0;
    o.init = RBL_INIT_MINCURV;
    o.max_iterations = 200;
    o.tolerance = 1e-5;
    o.fd_step = 0.05;
    o.jerk = RBL_JERK_NONE;
    o.mincurv_passes = 4;
    o.momentum = 0.6;
    o.hessian_every = 5;
    return o;
}

/* Uniform B-spline basis of degree 3 (C2) or 4 (C3) on t in [0, 1) and its first two derivatives (per unit
 * t): entries k = 0..degree belong to control points m - 2 + k (cubic: m - 1 + k) of interval m. Control
 * point j peaks at s = j h (cubic) or (j + 1/2) h (quartic). */
static void basis(int degree, double t, double *b, double *d1, double *d2) {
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

/* interval m and parameter t of station i, and the degree + 1 control-point indices */
static void locate(const rbl_line *L, const rbl_path_stations *st, size_t i, size_t *idx, double *t) {
    double x = L->u ? L->u[i] : st->s[i] / L->spacing;
    double fl = floor(x);
    *t = x - fl;
    long m = (long)fl, K = (long)L->knot_count, first = L->degree == 3 ? m - 1 : m - 2;
    for (int k = 0; k <= L->degree; ++k) idx[k] = (size_t)((((first + k) % K) + K) % K);
}

void rbl_line_eval(const rbl_line *L, const rbl_path_stations *st, size_t i, double *n, double *dn, double *ddn) {
    size_t idx[5];
    double t, b[5], d1[5], d2[5];
    locate(L, st, i, idx, &t);
    basis(L->degree, t, b, d1, d2);
    double v = 0, v1 = 0, v2 = 0;
    for (int k = 0; k <= L->degree; ++k) {
        double c = L->c[idx[k]];
        v += b[k] * c;
        v1 += d1[k] * c;
        v2 += d2[k] * c;
    }
    /* chain rule through u(s) */
    double du = L->u ? L->du[i] : 1.0 / L->spacing, ddu = L->u ? L->ddu[i] : 0.0;
    *n = v;
    *dn = v1 * du;
    *ddn = v2 * du * du + v1 * ddu;
}

/* the arc length where u(s) = x (0 <= x < K), between stations */
static double s_of_u(const rbl_line *L, const rbl_path_stations *st, double x) {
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

/* where control point j peaks (its bounds hold there) */
static double peak_s(const rbl_line *L, const rbl_path_stations *st, size_t j) {
    return s_of_u(L, st, (double)j + (L->degree == 4 ? 0.5 : 0.0));
}

/* The line's value where control point j peaks: cubic (c_{j-1} + 4 c_j + c_{j+1}) / 6, quartic
 * (c_{j-2} + 76 c_{j-1} + 230 c_j + 76 c_{j+1} + c_{j+2}) / 384 (cyclic). */
static double knot_value(const rbl_line *L, size_t j) {
    size_t K = L->knot_count;
    const double *c = L->c;
    if (L->degree == 3) return (c[(j + K - 1) % K] + 4.0 * c[j] + c[(j + 1) % K]) / 6.0;
    return (c[(j + K - 2) % K] + 76.0 * c[(j + K - 1) % K] + 230.0 * c[j] + 76.0 * c[(j + 1) % K] + c[(j + 2) % K]) /
           384.0;
}

static int at_lo(const rbl_line *L, size_t j) { return knot_value(L, j) <= L->lo[j] + 1e-9; }
static int at_hi(const rbl_line *L, size_t j) { return knot_value(L, j) >= L->hi[j] - 1e-9; }

/* The bounds hold the line's values at the knots, not its control points: at an apex the curve runs at the
 * margin while its control point lies beyond it (a box on the control points pulls every apex in; TUM's
 * Bathurst line, which runs at its 1.465 m margin, lost 1.1 s that way). Made feasible by Gauss-Seidel
 * sweeps that move each offending control point (4/6 of its knot value) until every knot is inside. */
static void project(rbl_line *L) {
    size_t K = L->knot_count;
    for (int sweep = 0; sweep < 100; ++sweep) {
        double worst = 0.0;
        double gain = L->degree == 3 ? 1.5 : 384.0 / 230.0; /* 1 / the centre weight */
        for (size_t j = 0; j < K; ++j) {
            double v = knot_value(L, j);
            if (v > L->hi[j]) {
                L->c[j] -= gain * (v - L->hi[j]);
                worst = rbl_max(worst, v - L->hi[j]);
            } else if (v < L->lo[j]) {
                L->c[j] += gain * (L->lo[j] - v);
                worst = rbl_max(worst, L->lo[j] - v);
            }
        }
        if (worst <= 1e-11) break;
    }
}

typedef struct work {
    rbl_path *path;
    rbl_profile *prof;
    rbl_line line;
    size_t N;
    double *n, *dn, *ddn; /* station arrays */
    double *tn, *tdn, *tddn; /* scratch for a window */
    double *g, *curv, *dir, *dir2;
    double *c_try;
    long laps, locals;
    int cap; /* the objective is a jerk Level: Level-0 baselines with the lateral-jerk cap */
} work;

static void apply_line(work *w) {
    const rbl_path_stations *st = rbl_path_get(w->path);
    for (size_t i = 0; i < w->N; ++i) rbl_line_eval(&w->line, st, i, &w->n[i], &w->dn[i], &w->ddn[i]);
    rbl_path_set_offsets(w->path, w->n, w->dn, w->ddn);
}

/* A full lap at level; the Level-0 baselines of the local differences carry the lateral-jerk speed cap
 * when the objective is a jerk Level (w->cap): the longitudinal jerk changes the time of every transition
 * much the same whatever the line, the lateral-jerk cap is what the line's shape decides. */
static rbl_status lap_run(work *w, rbl_jerk_level level, int channels, rbl_integrator integ, double *T,
                          rbl_error *err) {
    rbl_profile_options po = rbl_profile_options_default();
    po.jerk = level;
    po.lateral_cap = level == RBL_JERK_NONE && w->cap;
    po.channels = channels;
    po.integrator = integ;
    rbl_profile_set_options(w->prof, &po);
    rbl_status st = rbl_profile_run(w->prof, err);
    ++w->laps;
    if (!st) *T = rbl_profile_lap(w->prof)->lap_time;
    return st;
}

/* the lap time alone (the objective) */
static rbl_status lap_time(work *w, rbl_jerk_level level, double *T, rbl_error *err) {
    return lap_run(w, level, 0, RBL_INTEGRATOR_GRID, T, err);
}

/* stations covered by control point j's support: u in [j-2, j+2) (quartic: [j-2, j+3)), cyclic */
static void support(const work *w, size_t j, size_t *first, size_t *count) {
    const rbl_path_stations *st = rbl_path_get(w->path);
    double ds = st->ds, K = (double)w->line.knot_count;
    double a = (double)j - 2.0, b = a + (double)(w->line.degree + 1);
    /* the arc lengths of the ends, unwrapped so that b's is after a's */
    double sa = s_of_u(&w->line, st, fmod(a + K, K)), sb = s_of_u(&w->line, st, fmod(b + K, K));
    if (sb <= sa) sb += st->length;
    long f = (long)ceil(sa / ds - 1e-9);
    long e = (long)ceil(sb / ds - 1e-9);
    long N = (long)w->N;
    *first = (size_t)(((f % N) + N) % N);
    *count = (size_t)(e - f);
    if (*count > w->N - 2) *count = w->N - 2;
}

/* The window's offsets with control points j[0..nj) shifted by delta. */
static void window_offsets(work *w, const size_t *j, int nj, double delta, size_t first, size_t count) {
    const rbl_path_stations *st = rbl_path_get(w->path);
    for (int k = 0; k < nj; ++k) w->line.c[j[k]] += delta;
    for (size_t k = 0; k < count; ++k) {
        size_t i = (first + k) % w->N;
        rbl_line_eval(&w->line, st, i, &w->tn[k], &w->tdn[k], &w->tddn[k]);
    }
    for (int k = 0; k < nj; ++k) w->line.c[j[k]] -= delta;
}

/* The Level-0 lap time with control point a (and b, when b != a: a pair within a few spacings) shifted by
 * delta, against the baseline run: each control point moves only the stations of its support, and
 * rbl_profile_local_time re-runs only what they change. */
static double local_shift2(work *w, size_t a, size_t b, double delta) {
    size_t first, count;
    support(w, a, &first, &count);
    if (b != a) {
        size_t fb, cb;
        support(w, b, &fb, &cb);
        size_t end = (fb + cb + w->N - first) % w->N; /* b's window ends d spacings after a's */
        if (end > count) count = end;
        if (count > w->N - 2) count = w->N - 2;
    }
    size_t js[2] = {a, b};
    window_offsets(w, js, b != a ? 2 : 1, delta, first, count);
    rbl_path_update_range(w->path, first, count, w->tn, w->tdn, w->tddn);
    double T = rbl_profile_local_time(w->prof, first, count);
    ++w->locals;
    for (size_t k = 0; k < count; ++k) {
        size_t i = (first + k) % w->N;
        w->tn[k] = w->n[i];
        w->tdn[k] = w->dn[i];
        w->tddn[k] = w->ddn[i];
    }
    rbl_path_update_range(w->path, first, count, w->tn, w->tdn, w->tddn);
    return T;
}

static double local_shift(work *w, size_t j, double delta) { return local_shift2(w, j, j, delta); }

/* dT/dc_j and d2T/dc_j^2 by local central differences; tp[j] = T(c + h e_j) is kept for the Hessian. */
static void gradient(work *w, double h, double T0, double *curv, double *tp) {
    for (size_t j = 0; j < w->line.knot_count; ++j) {
        double p = local_shift(w, j, h), m = local_shift(w, j, -h);
        w->g[j] = (p - m) / (2.0 * h);
        curv[j] = (p - 2.0 * T0 + m) / (h * h);
        tp[j] = p;
    }
}

/* The band of the Hessian within 3 control points (cyclic, H[j * 7 + d + 3] couples j and j + d): the
 * diagonal from the central differences, the rest from T(c + h e_j + h e_k). Made positive definite by
 * diagonal dominance (Gershgorin), which keeps the coupling that matters: neighbours moving together
 * shift the line sideways at little curvature, alternating moves bend it. */
static void hessian_band(work *w, double h, double T0, const double *curv, const double *tp, double *H) {
    size_t K = w->line.knot_count;
    memset(H, 0, K * 7 * sizeof *H);
    for (size_t j = 0; j < K; ++j) H[j * 7 + 3] = curv[j];
    for (int d = 1; d <= 3; ++d)
        for (size_t j = 0; j < K; ++j) {
            size_t k = (j + (size_t)d) % K;
            double hjk = (local_shift2(w, j, k, h) - tp[j] - tp[k] + T0) / (h * h);
            H[j * 7 + (size_t)(3 + d)] = hjk;
            H[k * 7 + (size_t)(3 - d)] = hjk;
        }
    double dmax = 0.0;
    for (size_t j = 0; j < K; ++j) dmax = rbl_max(dmax, fabs(H[j * 7 + 3]));
    for (size_t j = 0; j < K; ++j) {
        double off = 0.0;
        for (int d = -3; d <= 3; ++d)
            if (d) off += fabs(H[j * 7 + (size_t)(d + 3)]);
        H[j * 7 + 3] = rbl_max(H[j * 7 + 3], rbl_max(1.02 * off, 1e-3 * dmax + 1e-12));
    }
}

/* The Newton direction on the free control points: H_FF d_F = -g_F, d = 0 on the others. */
static rbl_status newton_direction(work *w, const double *H, const int *freev, rbl_sparse_solver *solver, int *ri,
                                   int *ci, double *val, double *rhs, double *x, int *map, double *dir,
                                   rbl_error *err) {
    size_t K = w->line.knot_count, nfree = 0, nnz = 0;
    for (size_t j = 0; j < K; ++j) map[j] = freev[j] ? (int)nfree++ : -1;
    for (size_t j = 0; j < K; ++j) {
        if (!freev[j]) continue;
        for (int d = -3; d <= 3; ++d) {
            size_t k = (size_t)((((long)j + d) % (long)K + (long)K) % (long)K);
            double hv = H[j * 7 + (size_t)(d + 3)];
            if (hv == 0.0 || !freev[k]) continue;
            ri[nnz] = map[j];
            ci[nnz] = map[k];
            val[nnz] = hv;
            ++nnz;
        }
        rhs[map[j]] = -w->g[j];
    }
    if (nfree > 0) {
        rbl_status stt = rbl_sparse_solve_spd(solver, nfree, nnz, ri, ci, val, rhs, x, err);
        if (stt) return stt;
    }
    for (size_t j = 0; j < K; ++j) dir[j] = freev[j] ? x[map[j]] : 0.0;
    return RBL_OK;
}

/* Minimum curvature: minimise sum_i kappa_i^2 ds with kappa_i linearised about the current line,
 * kappa_i(c) ~ kappa_i(c0) + a_i . (c - c0), a_i = (Omega_z^2/q^2) B_i + B''_i, subject to the box on c.
 * The bound-constrained QP is solved by a primal active-set method from the (feasible) current line: solve
 * on the free set with Eigen's sparse LDL^T, step toward that solution up to the first blocking bound, and
 * release bounds whose multipliers have the wrong sign. Relinearised `passes` times. */
static rbl_status mincurv(work *w, int passes, rbl_error *err) {
    const rbl_path_stations *st = rbl_path_get(w->path);
    size_t K = w->line.knot_count, N = w->N;
    double h = w->line.spacing;
    const int P = w->line.degree, BW = 2 * P + 1; /* band: H[j * BW + d + P] couples j and j + d */
    size_t cap = K * (size_t)BW;
    int *ri = malloc(cap * sizeof *ri), *ci = malloc(cap * sizeof *ci), *fixed = calloc(K, sizeof *fixed);
    double *val = malloc(cap * sizeof *val), *rhs = malloc(K * sizeof *rhs), *b0 = malloc(K * sizeof *b0);
    double *H = calloc(K * (size_t)BW, sizeof *H);
    double *cs = malloc(K * sizeof *cs), *x = malloc(K * sizeof *x);
    int *map = malloc(K * sizeof *map);
    rbl_sparse_solver *solver = rbl_sparse_create();
    rbl_status stt = RBL_OK;
    if (!ri || !ci || !fixed || !val || !rhs || !b0 || !H || !cs || !x || !map || !solver)
        stt = rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
#define JJ(j, d) ((size_t)((((long)(j) + (d)) % (long)K + (long)K) % (long)K))
    for (int pass = 0; pass < passes && !stt; ++pass) {
        apply_line(w);
        memset(H, 0, K * (size_t)BW * sizeof *H);
        memset(b0, 0, K * sizeof *b0);
        for (size_t i = 0; i < N; ++i) {
            size_t idx[5];
            double t, b[5], d1[5], d2[5];
            locate(&w->line, st, i, idx, &t);
            basis(P, t, b, d1, d2);
            double du = w->line.u ? w->line.du[i] : 1.0 / h, ddu = w->line.u ? w->line.ddu[i] : 0.0;
            double q = 1.0 - st->n[i] * st->omega_z[i];
            double dk = rbl_sq(st->omega_z[i] / q);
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
    }
#undef JJ
    rbl_sparse_destroy(solver);
    free(ri);
    free(ci);
    free(fixed);
    free(val);
    free(rhs);
    free(b0);
    free(H);
    free(cs);
    free(x);
    free(map);
    if (!stt) apply_line(w);
    return stt;
}

/* Backtracking line search from c0 along dir on the projected path (steps 1, 0.3, 0.09, ...; after a unit
 * step that improved, 2, 4, 8 while they keep improving). *T_new is the best lap time found (T if none
 * improved); the line is left at c0 + alpha dir, *alpha = 0 when no step improved. */
static rbl_status line_search(work *w, const double *c0, const double *dir, double T, rbl_jerk_level level,
                              double *T_new, double *alpha_out, rbl_error *err) {
    size_t K = w->line.knot_count;
    double alpha = 1.0, Tn = T;
    int accepted = 0;
    rbl_status stt = RBL_OK;
#define SET_LINE(a)                                                                                            \
    do {                                                                                                       \
        for (size_t j = 0; j < K; ++j) w->line.c[j] = c0[j] + (a) * dir[j];                                     \
        project(&w->line);                                                                                     \
        apply_line(w);                                                                                         \
    } while (0)
    for (int bt = 0; bt < 8 && !stt; ++bt) {
        SET_LINE(alpha);
        stt = lap_time(w, level, &Tn, err);
        if (!stt && Tn < T) {
            accepted = 1;
            break;
        }
        alpha *= 0.3;
    }
    for (int ex = 0; !stt && accepted && alpha >= 1.0 && ex < 3; ++ex) {
        double T2;
        SET_LINE(2.0 * alpha);
        stt = lap_time(w, level, &T2, err);
        if (stt || !(T2 < Tn)) break;
        Tn = T2;
        alpha *= 2.0;
    }
    if (!accepted) alpha = 0.0;
    if (!stt) SET_LINE(alpha);
#undef SET_LINE
    *T_new = accepted ? Tn : T;
    *alpha_out = alpha;
    return stt;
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
 * of a uniform spacing h. Returns K. */
static size_t knot_map(const rbl_path_stations *st, double h, double *u, double *du, double *ddu, double *tmp) {
    size_t N = st->count;
    double ds = st->ds;
    const double rate_ref = 5e-4, curv_ref = 0.02, ratio = 1.5;
    for (size_t i = 0; i < N; ++i)
        du[i] = fabs(st->omega_z[(i + 1) % N] - st->omega_z[(i + N - 1) % N]) / (2.0 * ds) / rate_ref +
                fabs(st->omega_z[i]) / curv_ref;
    smooth_cyclic(du, tmp, N, (size_t)lround(h / ds));
    const double lo = 1.0, hi = ratio;
    for (size_t i = 0; i < N; ++i) du[i] = lo + (hi - lo) * rbl_min(du[i], 1.0);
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

rbl_status rbl_optimize(const rbl_road *road, const rbl_vehicle *veh, rbl_path *path, const double *init_n,
                        const rbl_optimize_options *opt_in, double *n_out, rbl_optimize_result *res,
                        rbl_error *err) {
    double t0 = rbl_seconds();
    rbl_optimize_options o = opt_in ? *opt_in : rbl_optimize_options_default();
    memset(res, 0, sizeof *res);
    const rbl_path_stations *st = rbl_path_get(path);
    if (!st->closed)
        return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "a closed circuit", "the optimiser handles closed roads only");
    if (!(o.knot_spacing >= 2.0 * st->ds && o.knot_spacing <= 100.0))
        return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "a knot spacing of at least two stations, at most 100 m",
                             "knot spacing %g m", o.knot_spacing);
    const rbl_vehicle_def *vd = rbl_vehicle_get_def(veh);
    double margin = o.margin >= 0.0 ? o.margin : 0.5 * vd->body_width + vd->safety_margin;
    res->margin = margin;
    work w;
    memset(&w, 0, sizeof w);
    w.path = path;
    w.N = st->count;
    w.cap = o.jerk != RBL_JERK_NONE;
    size_t K = (size_t)lround(st->length / o.knot_spacing);
    if (K < 8) K = 8;
    double *umap = NULL;
    if (o.adaptive_knots) {
        umap = malloc(4 * st->count * sizeof(double));
        if (!umap) return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
        K = knot_map(st, o.knot_spacing, umap, umap + st->count, umap + 2 * st->count, umap + 3 * st->count);
        w.line.u = umap;
        w.line.du = umap + st->count;
        w.line.ddu = umap + 2 * st->count;
    }
    w.line.knot_count = K;
    w.line.degree = o.jerk == RBL_JERK_FULL ? 4 : 3;
    res->spline_degree = w.line.degree;
    w.line.spacing = st->length / (double)K;
    res->knot_count = K;
    size_t N = w.N;
    w.line.c = calloc(K, sizeof(double));
    w.line.lo = malloc(K * sizeof(double));
    w.line.hi = malloc(K * sizeof(double));
    w.n = malloc(N * sizeof(double));
    w.dn = malloc(N * sizeof(double));
    w.ddn = malloc(N * sizeof(double));
    w.tn = malloc(N * sizeof(double));
    w.tdn = malloc(N * sizeof(double));
    w.tddn = malloc(N * sizeof(double));
    w.g = malloc(K * sizeof(double));
    w.curv = malloc(K * sizeof(double));
    w.dir = malloc(K * sizeof(double));
    w.dir2 = malloc(K * sizeof(double));
    w.c_try = malloc(K * sizeof(double));
    rbl_profile_options po = rbl_profile_options_default();
    po.integrator = RBL_INTEGRATOR_GRID;
    w.prof = rbl_profile_create(path, veh, &po);
    rbl_status stt = RBL_OK;
    if (!w.line.c || !w.line.lo || !w.line.hi || !w.n || !w.dn || !w.ddn || !w.tn || !w.tdn || !w.tddn || !w.g || !w.dir || !w.dir2 ||
        !w.c_try || !w.prof)
        stt = rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    /* bounds: the line where each control point peaks within the edges minus the margin there (a convex-hull
     * box over the whole support would keep the line well off the margin at every apex and wherever the
     * width changes; the FCL check below catches what happens between the peaks) */
    for (size_t j = 0; j < K && !stt; ++j) {
        rbl_road_point p;
        double sp = peak_s(&w.line, st, j);
        rbl_road_eval(road, sp, &p, NULL);
        double lo = -(p.w_left - margin), hi = p.w_right - margin;
        if (lo > hi)
            stt = rbl_error_set(err, RBL_ERR_INFEASIBLE, NULL, -1, "a track wider than twice the margin",
                                "the track is narrower than 2 x %.2f m near s = %.0f m", margin, sp);
        w.line.lo[j] = lo;
        w.line.hi[j] = hi;
    }
    double T = 0.0;
    /* the centreline (n = 0 clamped into the bounds) */
    if (!stt) {
        for (size_t j = 0; j < K; ++j) w.line.c[j] = rbl_clamp(0.0, w.line.lo[j], w.line.hi[j]);
        project(&w.line);
        apply_line(&w);
        stt = lap_time(&w, o.jerk, &res->centreline_lap_time, err);
    }
    if (!stt) {
        double *c_centre = w.c_try;
        memcpy(c_centre, w.line.c, K * sizeof(double));
        stt = mincurv(&w, o.mincurv_passes, err);
        if (!stt) {
            /* (the QP boxes the control points; the knot values are what is bounded) */
            project(&w.line);
            apply_line(&w);
            stt = lap_time(&w, o.jerk, &res->mincurv_lap_time, err);
        }
        if (!stt && o.init == RBL_INIT_CENTRE) {
            memcpy(w.line.c, c_centre, K * sizeof(double));
            apply_line(&w);
        }
    }
    if (!stt && o.init == RBL_INIT_GIVEN && init_n) {
        /* least-squares fit of the control points to the given offsets (a few Jacobi sweeps on the
         * interpolation at the knots, then made feasible) */
        double gain = w.line.degree == 3 ? 1.5 : 384.0 / 230.0;
        for (size_t j = 0; j < K; ++j) w.line.c[j] = init_n[(size_t)lround(peak_s(&w.line, st, j) / st->ds) % N];
        for (int sweep = 0; sweep < 30; ++sweep)
            for (size_t j = 0; j < K; ++j) {
                size_t i = (size_t)lround(peak_s(&w.line, st, j) / st->ds) % N;
                double n, dn, ddn;
                rbl_line_eval(&w.line, st, i, &n, &dn, &ddn);
                w.line.c[j] += gain * (init_n[i] - n);
            }
        project(&w.line);
        apply_line(&w);
    }
    if (!stt) stt = lap_time(&w, o.jerk, &T, err);
    res->init_lap_time = T;
    /* Projected Newton descent: the direction solves the banded finite-difference Hessian (within 3 control
     * points; refreshed every few iterations, the gradient every iteration) on the free control points
     * (those not held by a bound the gradient pushes against), with a backtracking line search on the
     * projected path and longer steps while they keep improving; where the Newton step fails, the diagonal
     * step plus momentum. A boundary check after convergence: where the body touches a wall, the bounds of
     * the control points there are tightened by the body's overhang and the descent resumes, so that the
     * result always passes the check. */
    double *tp = malloc(K * sizeof(double)), *H = malloc(7 * K * sizeof(double)), *c_prev = calloc(K, sizeof(double));
    double *val = malloc(7 * K * sizeof(double)), *rhs = malloc(K * sizeof(double)), *x = malloc(K * sizeof(double));
    int *ri = malloc(7 * K * sizeof(int)), *ci = malloc(7 * K * sizeof(int)), *map = malloc(K * sizeof(int));
    int *freev = malloc(K * sizeof(int));
    rbl_sparse_solver *solver = rbl_sparse_create();
    if (!tp || !H || !c_prev || !val || !rhs || !x || !ri || !ci || !map || !freev || !solver)
        stt = rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    const double bl = vd->body_length > 0.0 ? vd->body_length : 1.0, bw = vd->body_width > 0.0 ? vd->body_width : 0.5;
    const double bh = vd->body_height > 0.0 ? vd->body_height : 1.0;
    const int leans = vd->kind == RBL_VEHICLE_MOTORCYCLE;
    int it = 0, slow = 0;
    double hist[4] = {0, 0, 0, 0};
    rbl_boundary_walls *walls = NULL;
    snprintf(res->stop_reason, sizeof res->stop_reason, "iteration cap (%d)", o.max_iterations);
    /* up to 10 rounds of descent and check; beyond them (or past the iteration cap) tightening alone, until the
     * line passes or 30 rounds have failed */
    int passed = 0;
    for (int round = 0; round < 30 && !stt; ++round) {
        slow = 0;
        int have_prev = 0, hess_age = 1 << 20, newton_ok = 1;
        while (!stt && it < o.max_iterations && round < 10) {
            /* baseline at Level 0 for the local differences */
            double T0;
            stt = lap_time(&w, RBL_JERK_NONE, &T0, err);
            if (stt) break;
            gradient(&w, o.fd_step, T0, w.curv, tp);
            double gmax = 0.0;
            for (size_t j = 0; j < K; ++j) {
                freev[j] = !((at_lo(&w.line, j) && w.g[j] > 0.0) || (at_hi(&w.line, j) && w.g[j] < 0.0));
                if (freev[j]) gmax = rbl_max(gmax, fabs(w.g[j]));
            }
            if (gmax == 0.0) {
                res->converged = 1;
                snprintf(res->stop_reason, sizeof res->stop_reason, "projected gradient is zero");
                break;
            }
            /* two candidate directions, each tried with a unit step (a lap costs little next to a gradient):
             * the Newton step on the banded Hessian, and the diagonal Newton step plus momentum (part of the
             * last move, which carries the coupling the diagonal model does not see); the better one goes on
             * to the line search */
            double *dirs[2] = {w.dir, w.dir2};
            int ndir = 0;
            if (o.hessian_every > 0 && newton_ok) {
                if (hess_age >= o.hessian_every) {
                    hessian_band(&w, o.fd_step, T0, w.curv, tp, H);
                    hess_age = 0;
                }
                ++hess_age;
                stt = newton_direction(&w, H, freev, solver, ri, ci, val, rhs, x, map, w.dir, err);
                if (stt) break;
                double gd = 0.0;
                for (size_t j = 0; j < K; ++j) gd += w.g[j] * w.dir[j];
                if (gd < 0.0) ndir = 1;
            }
            {
                double *d2 = dirs[ndir];
                for (size_t j = 0; j < K; ++j) {
                    double hj = w.curv[j], gj = w.g[j];
                    double d = hj > 1e-9 ? -gj / hj : -0.5 * gj / gmax;
                    d2[j] = freev[j] ? rbl_clamp(d, -1.0, 1.0) : 0.0;
                    if (have_prev && freev[j]) d2[j] += o.momentum * c_prev[j];
                }
                ++ndir;
            }
            /* no move through an active bound; at most 2 m on any control point */
            for (int k = 0; k < ndir; ++k) {
                double dmax = 0.0, *d = dirs[k];
                for (size_t j = 0; j < K; ++j) {
                    if ((at_lo(&w.line, j) && d[j] < 0.0) || (at_hi(&w.line, j) && d[j] > 0.0))
                        d[j] = 0.0;
                    dmax = rbl_max(dmax, fabs(d[j]));
                }
                if (dmax > 2.0)
                    for (size_t j = 0; j < K; ++j) d[j] *= 2.0 / dmax;
            }
            /* each candidate gets its own line search; the lower lap time wins */
            memcpy(w.c_try, w.line.c, K * sizeof(double));
            double Tn = T, Tk[2], ak[2];
            for (int k = 0; k < ndir && !stt; ++k) {
                stt = line_search(&w, w.c_try, dirs[k], T, o.jerk, &Tk[k], &ak[k], err);
                if (!stt && ndir == 2 && k == 0) memcpy(c_prev, w.line.c, K * sizeof(double)); /* park it */
            }
            if (stt) break;
            int best = ndir - 1, use_newton = 0;
            if (ndir == 2 && Tk[0] < Tk[1]) {
                best = 0;
                use_newton = 1;
                memcpy(w.line.c, c_prev, K * sizeof(double));
                apply_line(&w);
            }
            int accepted = ak[best] > 0.0;
            Tn = Tk[best];
            if (!accepted && ndir == 2) use_newton = 1; /* neither: treat as a failed Newton step */
            if (!accepted) {
                memcpy(w.line.c, w.c_try, K * sizeof(double));
                apply_line(&w);
                int had_momentum = have_prev;
                have_prev = 0;
                if (use_newton) {
                    /* a stale or poor Hessian: refresh it, and if the fresh one fails too, go diagonal */
                    if (hess_age > 1)
                        hess_age = 1 << 20;
                    else
                        newton_ok = 0;
                    continue;
                }
                if (had_momentum) continue; /* once more, the plain diagonal step */
                res->converged = 1;
                snprintf(res->stop_reason, sizeof res->stop_reason, "no descent step along the projected gradient");
                break;
            }
            ++it;
            newton_ok = 1;
            for (size_t j = 0; j < K; ++j) c_prev[j] = w.line.c[j] - w.c_try[j];
            have_prev = 1;
            double rel = (T - Tn) / T;
            T = Tn;
            double mv = 0.0;
            for (size_t j = 0; j < K; ++j) mv = rbl_max(mv, fabs(c_prev[j]));
            if (o.progress) o.progress(o.progress_ctx, it, T, mv, rbl_seconds() - t0);
            /* stop when the relative improvement per iteration, averaged over the last 4 (a nonsmooth lap
             * time makes single iterations erratic), falls below the tolerance */
            hist[slow % 4] = rel;
            ++slow;
            double avg = 0.0;
            for (int k = 0; k < 4; ++k) avg += 0.25 * hist[k];
            if (slow >= 4 && avg < o.tolerance) {
                res->converged = 1;
                snprintf(res->stop_reason, sizeof res->stop_reason,
                         "relative improvement %.2g per iteration (last 4) below %.2g", avg, o.tolerance);
                break;
            }
        }
        if (stt) break;
        /* the boundary check on the current line, with the lean of the lap the caller will report (the default
         * integrator: CVODE) */
        double Tc;
        stt = lap_run(&w, o.jerk, 1, RBL_INTEGRATOR_CVODE, &Tc, err);
        if (stt) break;
        rbl_boundary_report br;
        if (!walls) walls = rbl_boundary_walls_create(road, path);
        if (!walls) {
            stt = rbl_error_set(err, RBL_ERR_INTERNAL, NULL, -1, NULL, "cannot build the FCL wall meshes");
            break;
        }
        stt = rbl_boundary_check_walls(walls, road, path, rbl_profile_lap(w.prof), veh, &br, err);
        if (!stt && br.interval_count == 0) passed = 1;
        if (stt || passed) break;
        res->boundary_rounds = round + 1;
        /* tighten the control points within two spacings of each interval by the body's overhang there: the
         * leaned box reaches H |sin lean| + W/2 cos lean (+ L/2 |sin chi|) toward a wall, which the lateral
         * gap to the edge must exceed; at least 5 cm, more every round */
        const rbl_lap *lap = rbl_profile_lap(w.prof);
        for (size_t k = 0; k < br.interval_count; ++k) {
            const rbl_boundary_interval *iv = &br.intervals[k];
            double deficit = 0.0;
            long i0 = (long)floor(iv->s_start / st->ds), i1 = (long)ceil(iv->s_end / st->ds);
            for (long ii = i0; ii <= i1; ++ii) {
                size_t i = (size_t)(((ii % (long)N) + (long)N) % (long)N);
                double lean = leans ? lap->lean[i] : 0.0;
                double reach = (iv->side * lean > 0.0 ? bh * fabs(sin(lean)) : 0.0) + 0.5 * bw * cos(lean) +
                               0.5 * bl * fabs(sin(st->chi[i]));
                double gap = iv->side > 0 ? st->w_right[i] - st->n[i] : st->w_left[i] + st->n[i];
                deficit = rbl_max(deficit, reach + 0.02 - gap);
            }
            double shift = rbl_max(0.5 * deficit, 0.05 * (double)(round + 1));
            for (size_t j = 0; j < K; ++j) {
                double sj = peak_s(&w.line, st, j);
                double d1 = fmod(sj - (iv->s_start - 2.0 * w.line.spacing) + 2.0 * st->length, st->length);
                double span = iv->s_end - iv->s_start + 4.0 * w.line.spacing;
                if (d1 > span) continue;
                double v = knot_value(&w.line, j);
                if (iv->side > 0)
                    w.line.hi[j] = rbl_max(w.line.lo[j], rbl_min(w.line.hi[j], v - shift));
                else
                    w.line.lo[j] = rbl_min(w.line.hi[j], rbl_max(w.line.lo[j], v + shift));
            }
        }
        project(&w.line);
        apply_line(&w);
        stt = lap_time(&w, o.jerk, &T, err);
        res->converged = 0;
    }
    free(tp);
    free(H);
    free(c_prev);
    free(val);
    free(rhs);
    free(x);
    free(ri);
    free(ci);
    free(map);
    free(freev);
    rbl_sparse_destroy(solver);
    rbl_boundary_walls_destroy(walls);
    if (!stt && !passed)
        stt = rbl_error_set(err, RBL_ERR_INFEASIBLE, NULL, -1, "a line that keeps the body inside the walls",
                            "the line still touches a wall after %d tightening rounds (control points every %.1f m, "
                            "margin %.2f m; try denser --knots)", res->boundary_rounds, w.line.spacing, margin);
    if (!stt) {
        apply_line(&w);
        res->lap_time = T;
        res->iterations = it;
        if (n_out) memcpy(n_out, w.n, N * sizeof(double));
    }
    res->laps_evaluated = w.laps;
    res->local_evaluations = w.locals;
    res->seconds = rbl_seconds() - t0;
    rbl_profile_destroy(w.prof);
    free(w.line.c);
    free(w.line.lo);
    free(w.line.hi);
    free(umap);
    free(w.n);
    free(w.dn);
    free(w.ddn);
    free(w.tn);
    free(w.tdn);
    free(w.tddn);
    free(w.g);
    free(w.curv);
    free(w.dir);
    free(w.dir2);
    free(w.c_try);
    return stt;
}
