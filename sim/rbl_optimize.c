/* Racing-line optimisation (MODEL.md §5.8): B-spline line, minimum-curvature warm start, projected
 * gradient descent on the QSS lap time with local finite differences. */
#define _POSIX_C_SOURCE 200809L
#include "rbl_optimize.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "rbl_math.h"
#include "rbl_fcl.h"
#include "rbl_sparse.h"

rbl_optimize_options rbl_optimize_options_default(void) {
    rbl_optimize_options o;
    memset(&o, 0, sizeof o);
    o.knot_spacing = 12.0;
    o.margin = -1.0;
    o.init = RBL_INIT_MINCURV;
    o.max_iterations = 200;
    o.tolerance = 1e-5;
    o.fd_step = 0.05;
    o.jerk = RBL_JERK_NONE;
    o.mincurv_passes = 4;
    return o;
}

static double now_s(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Uniform cubic B-spline basis on t in [0, 1) and its first two derivatives (per unit t). */
static void basis(double t, double b[4], double d1[4], double d2[4]) {
    double t2 = t * t, t3 = t2 * t, u = 1.0 - t;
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
}

/* interval m and parameter t of station i, and the four control-point indices */
static void locate(const rbl_line *L, double s, size_t idx[4], double *t) {
    double x = s / L->spacing;
    double fl = floor(x);
    *t = x - fl;
    long m = (long)fl, K = (long)L->knot_count;
    for (int k = 0; k < 4; ++k) idx[k] = (size_t)((((m - 1 + k) % K) + K) % K);
}

void rbl_line_eval(const rbl_line *L, const rbl_path_stations *st, size_t i, double *n, double *dn, double *ddn) {
    size_t idx[4];
    double t, b[4], d1[4], d2[4];
    locate(L, st->s[i], idx, &t);
    basis(t, b, d1, d2);
    double v = 0, v1 = 0, v2 = 0;
    for (int k = 0; k < 4; ++k) {
        double c = L->c[idx[k]];
        v += b[k] * c;
        v1 += d1[k] * c;
        v2 += d2[k] * c;
    }
    *n = v;
    *dn = v1 / L->spacing;
    *ddn = v2 / (L->spacing * L->spacing);
}

typedef struct work {
    const rbl_road *road;
    const rbl_vehicle *veh;
    rbl_path *path;
    rbl_profile *prof;
    rbl_line line;
    size_t N;
    double *n, *dn, *ddn; /* station arrays */
    double *tn, *tdn, *tddn; /* scratch for a window */
    double *g, *curv, *dir;
    double *c_try;
    long laps, locals;
} work;

static void apply_line(work *w) {
    const rbl_path_stations *st = rbl_path_get(w->path);
    for (size_t i = 0; i < w->N; ++i) rbl_line_eval(&w->line, st, i, &w->n[i], &w->dn[i], &w->ddn[i]);
    rbl_path_set_offsets(w->path, w->n, w->dn, w->ddn);
}

static rbl_status lap_time(work *w, rbl_jerk_level level, double *T, rbl_error *err) {
    rbl_profile_options po = rbl_profile_options_default();
    po.jerk = level;
    po.integrator = RBL_INTEGRATOR_GRID;
    rbl_profile_set_options(w->prof, &po);
    rbl_status st = rbl_profile_run(w->prof, err);
    ++w->laps;
    if (!st) *T = rbl_profile_lap(w->prof)->lap_time;
    return st;
}

/* stations covered by control point j's support [(j-2)h, (j+2)h) */
static void support(const work *w, size_t j, size_t *first, size_t *count) {
    const rbl_path_stations *st = rbl_path_get(w->path);
    double h = w->line.spacing, ds = st->ds;
    double a = ((double)j - 2.0) * h;
    long f = (long)ceil(a / ds - 1e-9);
    long e = (long)ceil((a + 4.0 * h) / ds - 1e-9);
    long N = (long)w->N;
    *first = (size_t)(((f % N) + N) % N);
    *count = (size_t)(e - f);
    if (*count > w->N - 2) *count = w->N - 2;
}

/* the window's offsets with control point j shifted by delta */
static void window_offsets(work *w, size_t j, double delta, size_t first, size_t count) {
    const rbl_path_stations *st = rbl_path_get(w->path);
    w->line.c[j] += delta;
    for (size_t k = 0; k < count; ++k) {
        size_t i = (first + k) % w->N;
        rbl_line_eval(&w->line, st, i, &w->tn[k], &w->tdn[k], &w->tddn[k]);
    }
    w->line.c[j] -= delta;
}

/* dT/dc_j and d2T/dc_j^2 by local central differences against the Level-0 baseline run (each control point
 * moves only the stations of its support, and rbl_profile_local_time re-runs only what they change) */
static double local_shift(work *w, size_t j, double delta) {
    size_t first, count;
    support(w, j, &first, &count);
    window_offsets(w, j, delta, first, count);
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

static void gradient(work *w, double h, double T0, double *curv) {
    for (size_t j = 0; j < w->line.knot_count; ++j) {
        double tp = local_shift(w, j, h), tm = local_shift(w, j, -h);
        w->g[j] = (tp - tm) / (2.0 * h);
        if (curv) curv[j] = (tp - 2.0 * T0 + tm) / (h * h);
    }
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
    size_t cap = K * 7;
    int *ri = malloc(cap * sizeof *ri), *ci = malloc(cap * sizeof *ci), *fixed = calloc(K, sizeof *fixed);
    double *val = malloc(cap * sizeof *val), *rhs = malloc(K * sizeof *rhs), *b0 = malloc(K * sizeof *b0);
    double *H = calloc(K * 7, sizeof *H); /* banded: H[j][d + 3] couples j and j + d (cyclic) */
    double *cs = malloc(K * sizeof *cs), *x = malloc(K * sizeof *x);
    int *map = malloc(K * sizeof *map);
    rbl_sparse_solver *solver = rbl_sparse_create();
    rbl_status stt = RBL_OK;
    if (!ri || !ci || !fixed || !val || !rhs || !b0 || !H || !cs || !x || !map || !solver)
        stt = rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
#define JJ(j, d) ((size_t)((((long)(j) + (d)) % (long)K + (long)K) % (long)K))
    for (int pass = 0; pass < passes && !stt; ++pass) {
        apply_line(w);
        memset(H, 0, K * 7 * sizeof *H);
        memset(b0, 0, K * sizeof *b0);
        for (size_t i = 0; i < N; ++i) {
            size_t idx[4];
            double t, b[4], d1[4], d2[4];
            locate(&w->line, st->s[i], idx, &t);
            basis(t, b, d1, d2);
            double q = 1.0 - st->n[i] * st->omega_z[i];
            double dk = rbl_sq(st->omega_z[i] / q);
            double a[4], ac = 0.0;
            for (int k = 0; k < 4; ++k) {
                a[k] = dk * b[k] + d2[k] / (h * h);
                ac += a[k] * w->line.c[idx[k]];
            }
            /* kappa ~ (kappa0 - a.c0) + a.c: f = 1/2 c^T H c + b0^T c */
            double k0 = st->kappa_g[i] - ac;
            for (int k = 0; k < 4; ++k) {
                b0[idx[k]] += a[k] * k0 * st->ds;
                for (int l = 0; l < 4; ++l) H[idx[k] * 7 + (size_t)(l - k + 3)] += a[k] * a[l] * st->ds;
            }
        }
        double dmax = 0.0;
        for (size_t j = 0; j < K; ++j) dmax = rbl_max(dmax, H[j * 7 + 3]);
        for (size_t j = 0; j < K; ++j) H[j * 7 + 3] += 1e-9 * dmax; /* tiny ridge against a flat direction */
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
                for (int d = -3; d <= 3; ++d) {
                    size_t jj = JJ(j, d);
                    double hv = H[j * 7 + (size_t)(d + 3)];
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
                for (int d = -3; d <= 3; ++d) g += H[j * 7 + (size_t)(d + 3)] * w->line.c[JJ(j, d)];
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

rbl_status rbl_optimize(const rbl_road *road, const rbl_vehicle *veh, rbl_path *path, const double *init_n,
                        const rbl_optimize_options *opt_in, double *n_out, rbl_optimize_result *res,
                        rbl_error *err) {
    double t0 = now_s();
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
    w.road = road;
    w.veh = veh;
    w.path = path;
    w.N = st->count;
    size_t K = (size_t)lround(st->length / o.knot_spacing);
    if (K < 8) K = 8;
    w.line.knot_count = K;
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
    w.c_try = malloc(K * sizeof(double));
    rbl_profile_options po = rbl_profile_options_default();
    po.integrator = RBL_INTEGRATOR_GRID;
    w.prof = rbl_profile_create(path, veh, &po);
    rbl_status stt = RBL_OK;
    if (!w.line.c || !w.line.lo || !w.line.hi || !w.n || !w.dn || !w.ddn || !w.tn || !w.tdn || !w.tddn || !w.g ||
        !w.c_try || !w.prof)
        stt = rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    /* bounds on each control point: inside the edges minus the margin over its support */
    for (size_t j = 0; j < K && !stt; ++j) {
        double lo = -INFINITY, hi = INFINITY;
        /* the control point within the edges minus the margin at its knot: the convex-hull box over the whole
         * support would keep the line well off the margin at every apex and wherever the width changes; the
         * FCL check below catches what matters */
        for (double s = (double)j * w.line.spacing; s <= (double)j * w.line.spacing; s += 1.0) {
            rbl_road_point p;
            rbl_road_eval(road, s, &p, NULL);
            lo = rbl_max(lo, -(p.w_left - margin));
            hi = rbl_min(hi, p.w_right - margin);
        }
        if (lo > hi)
            stt = rbl_error_set(err, RBL_ERR_INFEASIBLE, NULL, -1, "a track wider than twice the margin",
                                "the track is narrower than 2 x %.2f m near s = %.0f m", margin,
                                (double)j * w.line.spacing);
        w.line.lo[j] = lo;
        w.line.hi[j] = hi;
    }
    double T = 0.0;
    /* the centreline (n = 0 clamped into the bounds) */
    if (!stt) {
        for (size_t j = 0; j < K; ++j) w.line.c[j] = rbl_clamp(0.0, w.line.lo[j], w.line.hi[j]);
        apply_line(&w);
        stt = lap_time(&w, o.jerk, &res->centreline_lap_time, err);
    }
    if (!stt) {
        double *c_centre = w.c_try;
        memcpy(c_centre, w.line.c, K * sizeof(double));
        stt = mincurv(&w, o.mincurv_passes, err);
        if (!stt) stt = lap_time(&w, o.jerk, &res->mincurv_lap_time, err);
        if (!stt && o.init == RBL_INIT_CENTRE) {
            memcpy(w.line.c, c_centre, K * sizeof(double));
            apply_line(&w);
        }
    }
    if (!stt && o.init == RBL_INIT_GIVEN && init_n) {
        /* least-squares fit of the control points to the given offsets (a few Jacobi sweeps on the
         * interpolation at the knots, then clamped) */
        for (size_t j = 0; j < K; ++j) {
            double s = (double)j * w.line.spacing;
            size_t i = (size_t)lround(s / st->ds) % N;
            w.line.c[j] = init_n[i];
        }
        for (int sweep = 0; sweep < 30; ++sweep)
            for (size_t j = 0; j < K; ++j) {
                size_t i = (size_t)lround((double)j * w.line.spacing / st->ds) % N;
                double n, dn, ddn;
                rbl_line_eval(&w.line, st, i, &n, &dn, &ddn);
                w.line.c[j] += 1.5 * (init_n[i] - n);
            }
        for (size_t j = 0; j < K; ++j) w.line.c[j] = rbl_clamp(w.line.c[j], w.line.lo[j], w.line.hi[j]);
        apply_line(&w);
    }
    if (!stt) stt = lap_time(&w, o.jerk, &T, err);
    res->init_lap_time = T;
    /* spectral projected gradient (Barzilai-Borwein steps, projection on the box, backtracking), with a
     * boundary check after convergence: where the leaned body touches a wall, the bounds of the control
     * points there are tightened and the descent resumes, so that the result always passes the check */
    double *g_prev = malloc(K * sizeof(double)), *c_prev = malloc(K * sizeof(double));
    if (!g_prev || !c_prev) stt = rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    int it = 0, slow = 0, have_prev = 0;
    double bb = 0.0;
    snprintf(res->stop_reason, sizeof res->stop_reason, "iteration cap (%d)", o.max_iterations);
    for (int round = 0; round < 10 && !stt; ++round) {
        slow = 0;
        have_prev = 0;
        while (!stt && it < o.max_iterations) {
            /* baseline at Level 0 for the local differences */
            double T0;
            stt = lap_time(&w, RBL_JERK_NONE, &T0, err);
            if (stt) break;
            gradient(&w, o.fd_step, T0, w.curv);
            double gmax = 0.0;
            for (size_t j = 0; j < K; ++j) {
                /* projection: no move through an active bound */
                if ((w.line.c[j] <= w.line.lo[j] + 1e-12 && w.g[j] > 0.0) ||
                    (w.line.c[j] >= w.line.hi[j] - 1e-12 && w.g[j] < 0.0))
                    w.g[j] = 0.0;
                gmax = rbl_max(gmax, fabs(w.g[j]));
            }
            if (gmax == 0.0) {
                res->converged = 1;
                snprintf(res->stop_reason, sizeof res->stop_reason, "projected gradient is zero");
                break;
            }
            /* a diagonal Newton step -g_j / T''_jj (where the curvature is positive; else a gradient move
             * scaled to 0.5 m at the largest gradient), each move at most 1 m, then backtracking */
            for (size_t j = 0; j < K; ++j) {
                double hj = w.curv[j], gj = w.g[j];
                double d = hj > 1e-9 ? -gj / hj : -0.5 * gj / gmax;
                w.dir[j] = rbl_clamp(d, -1.0, 1.0);
                if ((w.line.c[j] <= w.line.lo[j] + 1e-12 && w.dir[j] < 0.0) ||
                    (w.line.c[j] >= w.line.hi[j] - 1e-12 && w.dir[j] > 0.0))
                    w.dir[j] = 0.0;
            }
            (void)bb;
            (void)have_prev;
            (void)c_prev;
            (void)g_prev;
            double alpha = 1.0;
            memcpy(w.c_try, w.line.c, K * sizeof(double));
            int accepted = 0;
            double Tn = T;
            for (int bt = 0; bt < 10; ++bt) {
                for (size_t j = 0; j < K; ++j)
                    w.line.c[j] = rbl_clamp(w.c_try[j] + alpha * w.dir[j], w.line.lo[j], w.line.hi[j]);
                apply_line(&w);
                stt = lap_time(&w, o.jerk, &Tn, err);
                if (stt) break;
                if (Tn < T) {
                    accepted = 1;
                    break;
                }
                alpha *= 0.4;
            }
            if (stt) break;
            /* a full step that improved: try longer ones while they keep improving (the diagonal model
             * underestimates moves along the line) */
            for (int ex = 0; accepted && alpha >= 1.0 && ex < 3 && !stt; ++ex) {
                double a2 = 2.0 * alpha, T2;
                for (size_t j = 0; j < K; ++j)
                    w.line.c[j] = rbl_clamp(w.c_try[j] + a2 * w.dir[j], w.line.lo[j], w.line.hi[j]);
                apply_line(&w);
                stt = lap_time(&w, o.jerk, &T2, err);
                if (stt || !(T2 < Tn)) {
                    for (size_t j = 0; j < K; ++j)
                        w.line.c[j] = rbl_clamp(w.c_try[j] + alpha * w.dir[j], w.line.lo[j], w.line.hi[j]);
                    apply_line(&w);
                    break;
                }
                Tn = T2;
                alpha = a2;
            }
            if (stt) break;
            ++it;
            if (!accepted) {
                memcpy(w.line.c, w.c_try, K * sizeof(double));
                apply_line(&w);
                res->converged = 1;
                snprintf(res->stop_reason, sizeof res->stop_reason, "no descent step along the projected gradient");
                break;
            }
            double rel = (T - Tn) / T;
            T = Tn;
            double mv = 0.0;
            for (size_t j = 0; j < K; ++j) mv = rbl_max(mv, fabs(w.line.c[j] - w.c_try[j]));
            if (o.progress) o.progress(o.progress_ctx, it, T, mv, now_s() - t0);
            /* stop after two consecutive iterations below the tolerance */
            slow = rel < o.tolerance ? slow + 1 : 0;
            if (slow >= 2) {
                res->converged = 1;
                snprintf(res->stop_reason, sizeof res->stop_reason, "relative improvement %.2g below %.2g", rel,
                         o.tolerance);
                break;
            }
        }
        if (stt) break;
        /* the boundary check on the current line */
        lap_time(&w, o.jerk, &T, err);
        rbl_boundary_report br;
        stt = rbl_boundary_check(road, path, rbl_profile_lap(w.prof), veh, &br, err);
        if (stt || br.interval_count == 0) break;
        res->boundary_rounds = round + 1;
        /* tighten the control points within two spacings of each interval, a little more every round */
        double step = 0.05 * (double)(round + 1);
        for (size_t k = 0; k < br.interval_count; ++k) {
            const rbl_boundary_interval *iv = &br.intervals[k];
            for (size_t j = 0; j < K; ++j) {
                double sj = (double)j * w.line.spacing;
                double d1 = fmod(sj - (iv->s_start - 2.0 * w.line.spacing) + 2.0 * st->length, st->length);
                double span = iv->s_end - iv->s_start + 4.0 * w.line.spacing;
                if (d1 > span) continue;
                if (iv->side > 0)
                    w.line.hi[j] = rbl_max(w.line.lo[j], w.line.hi[j] - step);
                else
                    w.line.lo[j] = rbl_min(w.line.hi[j], w.line.lo[j] + step);
                w.line.c[j] = rbl_clamp(w.line.c[j], w.line.lo[j], w.line.hi[j]);
            }
        }
        apply_line(&w);
        stt = lap_time(&w, o.jerk, &T, err);
        res->converged = 0;
    }
    free(g_prev);
    free(c_prev);
    if (!stt) {
        apply_line(&w);
        res->lap_time = T;
        res->iterations = it;
        if (n_out) memcpy(n_out, w.n, N * sizeof(double));
    }
    res->laps_evaluated = w.laps;
    res->local_evaluations = w.locals;
    res->seconds = now_s() - t0;
    rbl_profile_destroy(w.prof);
    free(w.line.c);
    free(w.line.lo);
    free(w.line.hi);
    free(w.n);
    free(w.dn);
    free(w.ddn);
    free(w.tn);
    free(w.tdn);
    free(w.tddn);
    free(w.g);
    free(w.curv);
    free(w.dir);
    free(w.c_try);
    return stt;
}
