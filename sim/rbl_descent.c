/* The descent of the racing-line optimiser (docs/model.md §5.8): local finite differences of the Level-0 lap
 * time, a Newton candidate on a banded Hessian and a diagonal one with momentum, each with a line search on
 * full laps at the objective's Level, and the stopping rule. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "rbl_math.h"
#include "rbl_optimize_internal.h"
#include "rbl_sparse.h"
#include "rbl_time.h"

/* control point j at the lower (upper) bound where it peaks */
static int at_lo(const opt_work *w, size_t j) {
    const line_constraint *k = &w->cons[(size_t)w->cons_per * j];
    return line_constraint_value(&w->line, k) <= k->lo + 1e-9;
}
static int at_hi(const opt_work *w, size_t j) {
    const line_constraint *k = &w->cons[(size_t)w->cons_per * j];
    return line_constraint_value(&w->line, k) >= k->hi - 1e-9;
}

/* stations covered by control point j's support: u in [j-2, j+2) (quartic: [j-2, j+3)), cyclic */
static void support(const opt_work *w, size_t j, size_t *first, size_t *count) {
    const rbl_path_stations *st = rbl_path_get(w->path);
    double ds = st->ds, K = (double)w->line.knot_count;
    double a = (double)j - 2.0, b = a + (double)(w->line.degree + 1);
    /* the arc lengths of the ends, unwrapped so that b's is after a's */
    double sa = line_s_of_u(&w->line, st, fmod(a + K, K)), sb = line_s_of_u(&w->line, st, fmod(b + K, K));
    if (sb <= sa) sb += st->length;
    long f = (long)ceil(sa / ds - 1e-9);
    long e = (long)ceil(sb / ds - 1e-9);
    long N = (long)w->N;
    *first = (size_t)(((f % N) + N) % N);
    *count = (size_t)(e - f);
    if (*count > w->N - 2) *count = w->N - 2;
}

/* The window's offsets with control points j[0..nj) shifted by delta. */
static void window_offsets(opt_work *w, const size_t *j, int nj, double delta, size_t first, size_t count) {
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
static double local_shift2(opt_work *w, size_t a, size_t b, double delta) {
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
    w->lap_valid = 0; /* (the local re-run may have used the workspace) */
    return T;
}

static double local_shift(opt_work *w, size_t j, double delta) { return local_shift2(w, j, j, delta); }

/* dT/dc_j and d2T/dc_j^2 by local central differences; tp[j] = T(c + h e_j) is kept for the Hessian. */
static void gradient(opt_work *w, double h, double T0, double *curv, double *tp) {
    for (size_t j = 0; j < w->line.knot_count; ++j) {
        double p = local_shift(w, j, h), m = local_shift(w, j, -h);
        w->g[j] = (p - m) / (2.0 * h);
        curv[j] = (p - 2.0 * T0 + m) / (h * h);
        tp[j] = p;
    }
}

/* dT/dc from the adjoint of the baseline lap (rbl_profile_gradient: dT/dn, dn', dn'' at the stations, here
 * in tn, tdn, tddn) chained onto the control points: n = B c, n' = B' c u', n'' = (B'' u'^2 + B' u'') c.
 * 0 when the adjoint is not available for this path (the CoG-height terms). */
static int adjoint_gradient(opt_work *w) {
    const rbl_path_stations *st = rbl_path_get(w->path);
    if (rbl_profile_gradient(w->prof, w->tn, w->tdn, w->tddn, NULL) != RBL_OK) return 0;
    const rbl_line *L = &w->line;
    memset(w->g, 0, L->knot_count * sizeof *w->g);
    for (size_t i = 0; i < w->N; ++i) {
        size_t idx[5];
        double t, b[5], d1[5], d2[5];
        line_locate_u(L, line_u_at(L, st, i), idx, &t);
        line_basis(L->degree, t, b, d1, d2);
        double du = L->u ? L->du[i] : 1.0 / L->spacing, ddu = L->u ? L->ddu[i] : 0.0;
        for (int k = 0; k <= L->degree; ++k)
            w->g[idx[k]] += w->tn[i] * b[k] + w->tdn[i] * d1[k] * du + w->tddn[i] * (d2[k] * du * du + d1[k] * ddu);
    }
    ++w->gradients;
    return 1;
}

/* The band of the Hessian within 3 control points (cyclic, H[j * 7 + d + 3] couples j and j + d): the
 * diagonal from the central differences, the rest from T(c + h e_j + h e_k). Made positive definite by
 * diagonal dominance (Gershgorin), which keeps the coupling that matters: neighbours moving together
 * shift the line sideways at little curvature, alternating moves bend it. */
static void hessian_band(opt_work *w, double h, double T0, const double *curv, const double *tp, double *H) {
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
static rbl_status newton_direction(opt_work *w, const double *H, const int *freev, rbl_sparse_solver *solver, int *ri,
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

/* Backtracking line search from c0 along dir on the projected path (steps 1, 0.3, 0.09, ...; after a unit
 * step that improved, 2, 4, 8 while they keep improving). *T_new is the best lap time found (T if none
 * improved); the line is left at c0 + alpha dir, *alpha = 0 when no step improved. */
static rbl_status line_search(opt_work *w, const double *c0, const double *dir, double T, rbl_jerk_level level,
                              double *T_new, double *alpha_out, rbl_error *err) {
    size_t K = w->line.knot_count;
    double alpha = 1.0, Tn = T, a_last = NAN; /* a_last: the step of the line the path holds */
    int accepted = 0;
    rbl_status stt = RBL_OK;
#define SET_LINE(a)                                                                                            \
    do {                                                                                                       \
        for (size_t j = 0; j < K; ++j) w->line.c[j] = c0[j] + (a) * dir[j];                                     \
        line_project(&w->line, w->cons, w->cons_count);                                                                                     \
        opt_apply_line(w);                                                                                         \
        a_last = (a);                                                                                          \
    } while (0)
    for (int bt = 0; bt < 8 && !stt; ++bt) {
        SET_LINE(alpha);
        stt = opt_lap_time(w, level, &Tn, err);
        if (!stt && Tn < T) {
            accepted = 1;
            break;
        }
        alpha *= 0.3;
    }
    for (int ex = 0; !stt && accepted && alpha >= 1.0 && ex < 3; ++ex) {
        /* the trial in the spare workspace: where it is rejected, the accepted line's lap is still there */
        double T2;
        opt_swap_workspace(w);
        SET_LINE(2.0 * alpha);
        stt = opt_lap_time(w, level, &T2, err);
        if (stt || !(T2 < Tn)) {
            opt_swap_workspace(w);
            if (!stt) {
                SET_LINE(alpha); /* the same offsets, bit for bit, as when its lap ran */
                w->lap_gen = w->line_gen;
            }
            break;
        }
        Tn = T2;
        alpha *= 2.0;
    }
    if (!accepted) alpha = 0.0;
    /* (the path already holds the accepted line when it was the last one tried: its lap stays in the
     * workspace for the next baseline) */
    if (!stt && !(alpha == a_last)) SET_LINE(alpha);
#undef SET_LINE
    *T_new = accepted ? Tn : T;
    *alpha_out = alpha;
    return stt;
}


/* The free control points (those not held by a bound the gradient pushes against) and the largest
 * gradient among them. */
static double free_set(opt_work *w) {
    double gmax = 0.0;
    for (size_t j = 0; j < w->line.knot_count; ++j) {
        w->freev[j] = !((at_lo(w, j) && w->g[j] > 0.0) || (at_hi(w, j) && w->g[j] < 0.0));
        if (w->freev[j]) gmax = rbl_max(gmax, fabs(w->g[j]));
    }
    return gmax;
}

/* The diagonal Newton step, clipped to 1 m, plus momentum (part of the last move, which carries the
 * coupling the diagonal model does not see). */
static void diagonal_direction(opt_work *w, double gmax, int have_prev, double *d) {
    for (size_t j = 0; j < w->line.knot_count; ++j) {
        double hj = w->curv[j], gj = w->g[j];
        double v = hj > 1e-9 ? -gj / hj : -0.5 * gj / gmax;
        d[j] = w->freev[j] ? rbl_clamp(v, -1.0, 1.0) : 0.0;
        if (have_prev && w->freev[j]) d[j] += w->o.momentum * w->c_prev[j];
    }
}

/* no move through an active bound; at most 2 m on any control point */
static void limit_direction(opt_work *w, double *d) {
    size_t K = w->line.knot_count;
    double dmax = 0.0;
    for (size_t j = 0; j < K; ++j) {
        if ((at_lo(w, j) && d[j] < 0.0) || (at_hi(w, j) && d[j] > 0.0)) d[j] = 0.0;
        dmax = rbl_max(dmax, fabs(d[j]));
    }
    if (dmax > 2.0)
        for (size_t j = 0; j < K; ++j) d[j] *= 2.0 / dmax;
}

/* The L-BFGS memory after a new gradient at the current line: the pair (s, y) from the last gradient, kept
 * when it has positive curvature (s . y > 1e-10 |s| |y|). */
static void lbfgs_update(opt_work *w) {
    size_t K = w->line.knot_count, m = (size_t)w->o.lbfgs_memory;
    if (w->have_last) {
        double *s = w->lb_s + (size_t)w->lb_head * K, *y = w->lb_y + (size_t)w->lb_head * K;
        double sy = 0.0, ss = 0.0, yy = 0.0;
        for (size_t j = 0; j < K; ++j) {
            s[j] = w->line.c[j] - w->c_last[j];
            y[j] = w->g[j] - w->g_last[j];
            sy += s[j] * y[j];
            ss += s[j] * s[j];
            yy += y[j] * y[j];
        }
        if (sy > 1e-10 * sqrt(ss * yy)) {
            w->lb_rho[w->lb_head] = 1.0 / sy;
            w->lb_head = (int)(((size_t)w->lb_head + 1) % m);
            if ((size_t)w->lb_count < m) ++w->lb_count;
        }
    }
    memcpy(w->c_last, w->line.c, K * sizeof(double));
    memcpy(w->g_last, w->g, K * sizeof(double));
    w->have_last = 1;
}

/* The L-BFGS direction on the free control points (two-loop recursion, initial scaling s.y / y.y of the
 * newest pair); 0 when there is no pair yet. */
static int lbfgs_direction(opt_work *w, double *d) {
    size_t K = w->line.knot_count, m = (size_t)w->o.lbfgs_memory;
    if (w->lb_count == 0) return 0;
    double alpha[64];
    for (size_t j = 0; j < K; ++j) d[j] = w->freev[j] ? w->g[j] : 0.0;
    for (int k = 0; k < w->lb_count; ++k) {
        size_t idx = ((size_t)w->lb_head + m - 1 - (size_t)k) % m;
        const double *s = w->lb_s + idx * K, *y = w->lb_y + idx * K;
        double a = 0.0;
        for (size_t j = 0; j < K; ++j) a += s[j] * d[j];
        a *= w->lb_rho[idx];
        alpha[k] = a;
        for (size_t j = 0; j < K; ++j) d[j] -= a * y[j];
    }
    size_t newest = ((size_t)w->lb_head + m - 1) % m;
    const double *yn = w->lb_y + newest * K;
    double yy = 0.0;
    for (size_t j = 0; j < K; ++j) yy += yn[j] * yn[j];
    double gamma = 1.0 / (w->lb_rho[newest] * yy);
    for (size_t j = 0; j < K; ++j) d[j] *= gamma;
    for (int k = w->lb_count - 1; k >= 0; --k) {
        size_t idx = ((size_t)w->lb_head + m - 1 - (size_t)k) % m;
        const double *s = w->lb_s + idx * K, *y = w->lb_y + idx * K;
        double b = 0.0;
        for (size_t j = 0; j < K; ++j) b += y[j] * d[j];
        b *= w->lb_rho[idx];
        for (size_t j = 0; j < K; ++j) d[j] += s[j] * (alpha[k] - b);
    }
    for (size_t j = 0; j < K; ++j) d[j] = w->freev[j] ? -d[j] : 0.0;
    return 1;
}

/* The state of the descent between iterations. */
typedef struct descent {
    int have_prev;   /* c_prev holds the last move */
    int hess_age;    /* iterations since the banded Hessian was estimated */
    int newton_ok;   /* 0: the fresh Hessian failed too, diagonal steps until one is accepted */
    int slow;        /* iterations counted by the stopping rule */
    double hist[4];  /* their relative improvements */
    rbl_jerk_level level; /* the Level of this phase's lap times (the line search's) */
    int adjoint;     /* 1: the adjoint gradient and the L-BFGS candidate alone */
    int polish;      /* 1: the second phase at a jerk Level (local differences, banded Newton and diagonal) */
    int between;     /* 1 (phase 2 with the adjoint available): the adjoint gradient between Hessian estimates */
} descent;

/* One iteration: the gradient on a Level-0 baseline, the candidates, their line searches. *accepted = 1
 * when the line moved to a lower lap time *T; *stop = 1 when no candidate can improve. */
/* The baseline lap at Level 0 (the local differences' and the adjoint's), and the footprint bounds at its
 * lean: a line that no longer fits them (its lean changed with the last step) is moved back inside first,
 * and *T is then its lap time at the phase's Level. */
static rbl_status baseline(opt_work *w, const descent *ds, double *T, double *T0, rbl_error *err) {
    rbl_status stt = opt_lap_time(w, RBL_JERK_NONE, T0, err);
    if (stt || opt_update_bounds(w) <= 1e-6) return stt;
    line_project(&w->line, w->cons, w->cons_count);
    opt_apply_line(w);
    if (ds->level == RBL_JERK_NONE) {
        stt = opt_lap_time(w, RBL_JERK_NONE, T0, err);
        *T = *T0;
        return stt;
    }
    stt = opt_lap_time(w, ds->level, T, err);
    return stt ? stt : opt_lap_time(w, RBL_JERK_NONE, T0, err);
}

/* 1 when d is a descent direction for the current gradient */
static int descends(const opt_work *w, const double *d) {
    double gd = 0.0;
    for (size_t j = 0; j < w->line.knot_count; ++j) gd += w->g[j] * d[j];
    return gd < 0.0;
}

/* The candidate directions into dirs[0..*ndir): the L-BFGS step (phase 1; the steepest descent, at most
 * 0.5 m, without a model), or the Newton step on the banded Hessian (when it descends) and the diagonal
 * step with momentum (phase 2). */
static rbl_status directions(opt_work *w, descent *ds, int adjoint, double gmax, double T0, double **dirs, int *ndir,
                             rbl_error *err) {
    size_t K = w->line.knot_count;
    const rbl_optimize_options *o = &w->o;
    *ndir = 0;
    if (ds->adjoint || (o->lbfgs_memory > 0 && !ds->polish)) {
        lbfgs_update(w);
        if (lbfgs_direction(w, dirs[0]) && descends(w, dirs[0])) *ndir = 1;
    } else if (o->hessian_every > 0 && ds->newton_ok) {
        if (ds->hess_age >= o->hessian_every) {
            hessian_band(w, o->fd_step, T0, w->curv, w->tp, w->H);
            ds->hess_age = 0;
        }
        ++ds->hess_age;
        rbl_status stt =
            newton_direction(w, w->H, w->freev, w->solver, w->ri, w->ci, w->val, w->rhs, w->x, w->map, dirs[0], err);
        if (stt) return stt;
        if (descends(w, dirs[0])) *ndir = 1;
    }
    if (adjoint && *ndir == 0) {
        for (size_t j = 0; j < K; ++j) dirs[0][j] = w->freev[j] ? -0.5 * w->g[j] / gmax : 0.0;
        *ndir = 1;
    } else if (!adjoint) {
        diagonal_direction(w, gmax, ds->have_prev, dirs[*ndir]);
        ++*ndir;
    }
    for (int k = 0; k < *ndir; ++k) limit_direction(w, dirs[k]);
    return RBL_OK;
}

/* No candidate improved (the line is back at the iteration's start): what to try next, or *stop. */
static void on_failure(opt_work *w, descent *ds, int use_newton, int *stop, rbl_optimize_result *res) {
    const rbl_optimize_options *o = &w->o;
    int had_momentum = ds->have_prev;
    ds->have_prev = 0;
    if (ds->adjoint && w->lb_count > 0) {
        /* a poor quasi-Newton model: forget it, start again from the steepest descent */
        w->lb_count = w->lb_head = w->have_last = 0;
        return;
    }
    if (ds->adjoint) {
        /* the steepest descent fails too: a kink of the lap time, which the local differences (5 cm) step
         * across; the second phase takes over */
        *stop = 1;
        snprintf(res->stop_reason, sizeof res->stop_reason, "no descent step along the adjoint gradient");
        return;
    }
    if (use_newton && o->lbfgs_memory > 0 && !ds->polish) {
        w->lb_count = w->lb_head = w->have_last = 0;
        return;
    }
    if (use_newton) {
        /* a stale or poor Hessian: refresh it, and if the fresh one fails too, go diagonal */
        if (ds->hess_age > 1)
            ds->hess_age = 1 << 20;
        else
            ds->newton_ok = 0;
        return;
    }
    if (had_momentum) return; /* once more, the plain diagonal step */
    *stop = 1;
    res->converged = 0;
    snprintf(res->stop_reason, sizeof res->stop_reason, "no descent step along the projected gradient");
}

/* One iteration: the baseline, the gradient, the candidates and their line searches. *accepted = 1 when the
 * line moved to a lower lap time *T (*T_start: the lap time it started from, after the projection); *stop = 1
 * when no candidate can improve. */
static rbl_status iterate(opt_work *w, descent *ds, double *T, double *T_start, int *accepted, int *stop,
                          rbl_optimize_result *res, rbl_error *err) {
    size_t K = w->line.knot_count;
    *accepted = *stop = 0;
    double T0;
    rbl_status stt = baseline(w, ds, T, &T0, err);
    if (stt) return stt;
    *T_start = *T;
    /* the gradient: the adjoint in phase 1, else local central differences (which also give the diagonal
     * curvature for the diagonal candidate, and the Hessian's diagonal). In phase 2 the local differences run
     * where the banded Hessian is estimated (every hessian_every iterations, and after a step that failed),
     * the adjoint gradient of the same Level-0 lap between them, with the curvature of the last estimate:
     * 2K local re-evaluations saved per iteration between (Mugello Level 1 126.719 s in 4.4 s of CPU against
     * 126.800 s in 7.4 s, Catalunya 121.073 s in 4.7 s against 121.281 s in 7.1 s, Laguna Seca 93.186
     * against 93.231 s in the same time) */
    int adjoint = ds->adjoint && adjoint_gradient(w);
    int between = !adjoint && ds->between && ds->newton_ok && ds->hess_age > 0 && ds->hess_age < w->o.hessian_every &&
                  adjoint_gradient(w);
    if (!adjoint && !between) gradient(w, w->o.fd_step, T0, w->curv, w->tp);
    double gmax = free_set(w);
    if (gmax == 0.0) {
        *stop = 1;
        res->converged = 1;
        snprintf(res->stop_reason, sizeof res->stop_reason, "projected gradient is zero");
        return RBL_OK;
    }
    /* each candidate gets its own line search, the lower lap time wins */
    double *dirs[2] = {w->dir, w->dir2};
    int ndir;
    stt = directions(w, ds, adjoint, gmax, T0, dirs, &ndir, err);
    if (stt) return stt;
    memcpy(w->c_try, w->line.c, K * sizeof(double));
    double Tk[2], ak[2];
    for (int k = 0; k < ndir; ++k) {
        stt = line_search(w, w->c_try, dirs[k], *T, ds->level, &Tk[k], &ak[k], err);
        if (stt) return stt;
        if (ndir == 2 && k == 0) memcpy(w->c_prev, w->line.c, K * sizeof(double)); /* park the first line */
    }
    int best = ndir - 1, use_newton = ndir == 2;
    if (ndir == 2 && Tk[0] < Tk[1]) {
        best = 0;
        memcpy(w->line.c, w->c_prev, K * sizeof(double));
        opt_apply_line(w);
    } else if (ndir == 2 && ak[best] > 0.0) {
        use_newton = 0;
    }
    if (!(ak[best] > 0.0)) {
        /* neither improved: back to the start of the iteration */
        memcpy(w->line.c, w->c_try, K * sizeof(double));
        opt_apply_line(w);
        on_failure(w, ds, use_newton, stop, res);
        return RBL_OK;
    }
    *accepted = 1;
    ds->newton_ok = 1;
    for (size_t j = 0; j < K; ++j) w->c_prev[j] = w->line.c[j] - w->c_try[j];
    ds->have_prev = 1;
    *T = Tk[best];
    return RBL_OK;
}

/* One phase of the descent: iterations at ds->level until the stopping rule, the iteration cap or no step. */
static rbl_status phase(opt_work *w, descent *ds, double *T, int *iterations, rbl_optimize_result *res,
                        rbl_error *err) {
    const rbl_optimize_options *o = &w->o;
    size_t K = w->line.knot_count;
    snprintf(res->stop_reason, sizeof res->stop_reason, "iteration cap (%d)", o->max_iterations);
    res->converged = 0;
    ds->slow = 0;
    while (*iterations < o->max_iterations) {
        double T_start = *T;
        int accepted, stop;
        rbl_status stt = iterate(w, ds, T, &T_start, &accepted, &stop, res, err);
        if (stt) return stt;
        if (stop) break;
        if (!accepted) continue;
        ++*iterations;
        /* (from the lap time after the footprint projection, which may have raised it) */
        double rel = (T_start - *T) / T_start, mv = 0.0;
        for (size_t j = 0; j < K; ++j) mv = rbl_max(mv, fabs(w->c_prev[j]));
        if (o->progress) o->progress(o->progress_ctx, *iterations, *T, mv, rbl_seconds() - w->t0);
        /* stop when the relative improvement per iteration, averaged over the last 4 (a nonsmooth lap time
         * makes single iterations erratic), falls below the tolerance */
        ds->hist[ds->slow % 4] = rel;
        ++ds->slow;
        double avg = 0.25 * (ds->hist[0] + ds->hist[1] + ds->hist[2] + ds->hist[3]);
        if (ds->slow >= 4 && avg < o->tolerance) {
            res->converged = 1;
            snprintf(res->stop_reason, sizeof res->stop_reason,
                     "relative improvement %.2g per iteration (last 4) below %.2g", avg, o->tolerance);
            break;
        }
    }
    return RBL_OK;
}

/* A fresh descent state for a phase at level: phase 1 (adjoint), or phase 2 with the adjoint gradient between
 * its Hessian estimates (between) or local differences throughout. */
static void phase_init(descent *ds, opt_work *w, rbl_jerk_level level, int adjoint, int between) {
    memset(ds, 0, sizeof *ds);
    ds->between = between;
    ds->hess_age = 1 << 20;
    ds->newton_ok = 1;
    ds->level = level;
    ds->adjoint = adjoint;
    ds->polish = !adjoint;
    w->lb_count = w->lb_head = w->have_last = 0;
}

/* phase 1's stop reason says it met a kink (not the tolerance, not the cap) */
static int stalled(const rbl_optimize_result *res) { return strstr(res->stop_reason, "adjoint gradient") != NULL; }

/* With the adjoint: phase 1, L-BFGS on the Level-0 lap (with the lateral-jerk cap when the objective is a jerk
 * Level: the surrogate whose gradient the adjoint gives, so that the quasi-Newton model and the line search
 * see the same function); then phase 2, local differences (banded Newton and diagonal candidates) at the
 * objective's Level from its line: they step across the kinks of the lap time (a curve meeting V_lim, the
 * governing curve changing) where the exact gradient stalls, and see the jerk Levels. At a jerk Level phase 2
 * runs in rounds with phase 1 while they gain. At Level 0 it runs only after a stall on a kink in the finest
 * stage, for at most 10 iterations (with polish also 5 after phase 1 met its tolerance; one costs about 2K local re-evaluations: 3 s
 * on Bathurst's table vehicle), and phase 1 resumes after it while it gains, up to 20 times. Without the
 * adjoint, phase 2 alone. */
rbl_status opt_descend(opt_work *w, double *T, int *iterations, rbl_optimize_result *res, rbl_error *err) {
    const rbl_optimize_options *o = &w->o;
    descent ds;
    /* iteration 0: where the descent starts (the progress display's reference) */
    if (o->progress && *iterations == 0) o->progress(o->progress_ctx, 0, *T, 0.0, rbl_seconds() - w->t0);
    int adjoint = o->lbfgs_memory > 0 && o->gradient == RBL_GRADIENT_ADJOINT && !rbl_path_get(w->path)->cog;
    if (!adjoint) {
        phase_init(&ds, w, o->jerk, 0, 0); /* (no adjoint: local differences throughout) */
        return phase(w, &ds, T, iterations, res, err);
    }
    rbl_status stt = RBL_OK;
    double Ts = *T, T_best = INFINITY;
    if (o->jerk != RBL_JERK_NONE) stt = opt_lap_time(w, RBL_JERK_NONE, &Ts, err);
    for (int round = 0; round < 20 && !stt; ++round) {
        phase_init(&ds, w, RBL_JERK_NONE, 1, 0);
        stt = phase(w, &ds, &Ts, iterations, res, err);
        if (stt) return stt;
        *T = Ts;
        if (o->jerk != RBL_JERK_NONE) stt = opt_lap_time(w, o->jerk, T, err);
        if (stt) return stt;
        if (o->message) {
            char text[320];
            snprintf(text, sizeof text, "phase 1 (adjoint L-BFGS on the Level-0 lap%s): %d iterations to %.4f s (%s)%s",
                     w->cap ? " with the lateral-jerk cap" : "", *iterations, Ts, res->stop_reason,
                     o->jerk != RBL_JERK_NONE ? "; phase 2 at the objective's Level" : "");
            o->message(o->progress_ctx, text);
        }
        if (o->jerk != RBL_JERK_NONE) {
            /* phase 2 at the jerk Level; where it ends (its tolerance, or no descent step), phase 1 and 2 again
             * from its line while a round gains more than the tolerance, up to 20 rounds (the surrogate's
             * landscape leads elsewhere: restarting from the line it returned gained 0.08 s on Mugello at Level 1
             * when it stopped at the first converged round), keeping the fastest line at the Level; phase 2
             * goes on from phase 1's line even where that is slower at the Level for now (going back to the
             * best line there made the next round repeat the last one: the test circuit's Level-1 line stopped
             * 2.5 ms above the Level-2 line's time at Level 1) */
            phase_init(&ds, w, o->jerk, 0, 1);
            stt = phase(w, &ds, T, iterations, res, err);
            if (stt) return stt;
            int gained = *T < T_best * (1.0 - o->tolerance);
            if (*T < T_best) {
                T_best = *T;
                memcpy(w->c_round, w->line.c, w->line.knot_count * sizeof(double));
            }
            if (!gained || round >= 19 || *iterations >= o->max_iterations) {
                if (*T > T_best) {
                    memcpy(w->line.c, w->c_round, w->line.knot_count * sizeof(double));
                    opt_apply_line(w);
                    *T = T_best;
                }
                return opt_lap_time(w, o->jerk, T, err);
            }
            stt = opt_lap_time(w, RBL_JERK_NONE, &Ts, err);
            continue;
        }
        if (*iterations >= o->max_iterations) break;
        /* phase 1 met its tolerance (not a kink): done, unless asked to polish (the local differences gain
         * little for much: Bathurst 124.948 s in 17 s of CPU, polished 124.575 s in 100 s) */
        if (!stalled(res) && !o->polish) break;
        /* a coarse stage's line is only the next stage's start, and that stage crosses its own kinks: the
         * local differences there cost more than they gain (Bathurst, after the minimum-curvature start became
         * the faster of two forms: 124.657 s in 35 s of CPU with them, 124.779 s in 18 s without) */
        if (w->cons_per > 2 && !o->polish) break;
        /* Level 0: a few iterations of local differences (across the kink where phase 1 stalled, or out of the
         * slow region where its steps became too small to count), then phase 1 again while they gain */
        phase_init(&ds, w, RBL_JERK_NONE, 0, 1);
        double T_before = *T;
        int cap = o->max_iterations, it0 = *iterations;
        w->o.max_iterations = rbl_min(cap, it0 + (stalled(res) ? 10 : 5));
        stt = phase(w, &ds, T, iterations, res, err);
        w->o.max_iterations = cap;
        Ts = *T;
        if (*iterations < cap && strncmp(res->stop_reason, "iteration cap", 13) == 0) {
            /* (the few iterations of phase 2 ran out, not the optimiser's cap) */
            res->converged = !((T_before - *T) > o->tolerance * T_before);
            snprintf(res->stop_reason, sizeof res->stop_reason, "%s %d local-difference iterations after phase 1",
                     res->converged ? "less than the tolerance gained in" : "20 rounds of phase 1 and", *iterations - it0);
        }
        if (stt || !((T_before - *T) > o->tolerance * T_before) || *iterations >= cap) break;
    }
    return stt;
}
