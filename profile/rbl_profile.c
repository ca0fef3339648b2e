/* The QSS speed profile (MODEL.md §5): speed limit, forward/backward passes, jerk levels, merge, outputs. */
#include "rbl_profile.h"

#include <cvode/cvode.h>
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdlib.h>
#include <string.h>
#include <sundials/sundials_context.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "rbl_math.h"

static const char *const warning_names[RBL_WARN_COUNT] = {
    "contact_loss", "speed_cap", "table_clamped", "jerk_violation", "extreme_banking", "onset_unbracketed",
};

const char *rbl_warning_name(rbl_warning w) {
    if ((int)w < 0 || w >= RBL_WARN_COUNT) return "unknown";
    return warning_names[w];
}

rbl_profile_options rbl_profile_options_default(void) {
    rbl_profile_options o;
    o.jerk = RBL_JERK_NONE;
    o.lateral_cap = 0;
    o.channels = 1;
    o.integrator = RBL_INTEGRATOR_CVODE;
    o.v_start = -1.0;
    o.v_cap = 150.0;
    o.rtol = 1e-8;
    return o;
}

/* Path coefficients at one point (a station, or interpolated between two). */
typedef struct coef {
    double kg, dkg, kn, cax, gt, gb, gnu, lam, zeta;
    double ayu, aya, axa, axu; /* ay~ = u ayu + aya A - gb, ax~ = axa A - gt - u axu (CoG-height terms) */
} coef;

/* Design: every per-lap array lives in one block allocated at creation, so that an optimiser can run
 * thousands of laps without allocating; CVODE's memory is likewise created once and re-initialised at
 * every curve restart (CVodeReInit). */
struct rbl_profile {
    const rbl_path *path;
    const rbl_vehicle *veh;
    rbl_profile_options opt;
    rbl_lap lap;
    size_t n;
    double *u_lim, *uf, *ub, *af, *ab;
    double *a_vlo, *a_vhi; /* the envelope's bounds on A at V_lim of each station (NaN: not computed yet) */
    int *lim_v, *lim_f, *lim_b;
    double *lam_base;      /* lambda of the last full run (local re-evaluation) */
    double *save_d;        /* scratch: saved values of a local re-evaluation */
    int *save_i;
    int base_valid;
    double *block;
    int *iblock;
    /* CVODE */
    SUNContext sun;
    void *cv;
    N_Vector y;
    SUNNonlinearSolver nls;
    void *cv2;       /* the (u, A) curves of Levels 1-2 */
    N_Vector y2;
    SUNNonlinearSolver nls2;
    int jmode;       /* CVJ_RAMP or CVJ_RIDE */
    int pass_dir;    /* +1 forward (A_hi), -1 backward (A_lo) */
    long rhs_calls;
    long counted1, counted2; /* steps of cv, cv2 since their last re-initialisation already counted */
};

/* The apparent-acceleration coefficients without the CoG-height terms (ax~ = A - gt, ay~ = u kg - gb). */
static inline void coef_no_cog(coef *c) {
    c->ayu = c->kg;
    c->aya = c->axu = 0.0;
    c->axa = 1.0;
}

static void station_coef(const rbl_path_stations *st, size_t i, coef *c) {
    c->kg = st->kappa_g[i];
    c->dkg = st->dkappa_g[i];
    c->kn = st->kappa_n[i];
    c->cax = st->c_ax[i];
    c->gt = st->g_t[i];
    c->gb = st->g_b[i];
    c->gnu = st->g_nu[i];
    c->lam = st->lambda[i];
    c->zeta = st->zeta[i];
    if (st->cog) {
        c->ayu = st->ay_u[i];
        c->aya = st->ay_a[i];
        c->axa = st->ax_a[i];
        c->axu = st->ax_u[i];
    } else {
        coef_no_cog(c);
    }
}

/* Linear interpolation of the coefficients at arc length s (unwrapped on a closed path). */
static void interp_coef(const rbl_path_stations *st, double s, coef *c) {
    size_t N = st->count;
    double x = s / st->ds;
    double fl = floor(x);
    double f = x - fl;
    long i = (long)fl;
    size_t a, b;
    if (st->closed) {
        long m = ((i % (long)N) + (long)N) % (long)N;
        a = (size_t)m;
        b = (a + 1) % N;
    } else {
        if (i < 0) {
            i = 0;
            f = 0.0;
        }
        if ((size_t)i >= N - 1) {
            i = (long)N - 2;
            f = 1.0;
        }
        a = (size_t)i;
        b = a + 1;
    }
    coef ca, cb;
    station_coef(st, a, &ca);
    station_coef(st, b, &cb);
    const double *pa = &ca.kg, *pb = &cb.kg;
    double *pc = &c->kg;
    for (int k = 0; k < (st->cog ? 13 : 9); ++k) pc[k] = pa[k] + f * (pb[k] - pa[k]);
    if (!st->cog) coef_no_cog(c);
}

/* The bounds on A at (coefficients, V), §5.1: the envelope through the apparent accelerations, with a
 * short fixed-point iteration for g~'s dependence on A (the ẇ term), plus at Level 2 the lateral-jerk
 * coupling |2 kappa_g A/zeta + V^2 kappa_g'| <= J_y. */
static void a_bounds(const rbl_profile *p, const coef *c, double V, double guess, double *lo, double *hi,
                     rbl_limit *lhi, rbl_limit *llo, int *feasible, int *clamped) {
    /* lo or hi may be NULL when only the other bound is needed (the passes); feasibility needs both */
    double lo_s, hi_s;
    if (p->opt.jerk == RBL_JERK_FULL) {
        /* the lateral-jerk coupling is clipped to the envelope: it needs both bounds */
        if (!lo) lo = &lo_s;
        if (!hi) hi = &hi_s;
    }
    double u = V * V;
    double ay = u * c->ayu - c->gb;
    double ah = guess, al = guess;
    int iters = c->cax != 0.0 || c->aya != 0.0 ? 2 : 1;
    int feas = 1, cl = 0, f1 = 1, c1 = 0;
    rbl_limit l1 = RBL_LIMIT_NONE;
    /* ax~ = axa A - gt - u axu: A from a bound b on ax~ (the CoG-height terms; otherwise A = b + gt) */
    int cog = c->axa != 1.0 || c->axu != 0.0;
    double ax_off = cog ? c->gt + u * c->axu : 0.0, ax_inv = cog ? 1.0 / c->axa : 1.0;
    if (hi) {
        for (int it = 0; it < iters; ++it) {
            double b = rbl_vehicle_ax_bound(p->veh, 1, V, c->gnu + u * c->kn + c->cax * ah, ay + c->aya * ah, &l1, &f1, &c1);
            ah = cog ? (b + ax_off) * ax_inv : b + c->gt;
        }
        if (lhi) *lhi = l1;
        feas = f1;
        cl = c1;
    }
    if (lo) {
        for (int it = 0; it < iters; ++it) {
            double b = rbl_vehicle_ax_bound(p->veh, -1, V, c->gnu + u * c->kn + c->cax * al, ay + c->aya * al, &l1, &f1, &c1);
            al = cog ? (b + ax_off) * ax_inv : b + c->gt;
        }
        if (llo) *llo = l1;
        feas = feas && f1;
        cl = cl || c1;
    }
    if (p->opt.jerk == RBL_JERK_FULL) {
        double jy;
        rbl_vehicle_jerk(p->veh, V, NULL, NULL, &jy);
        if (fabs(c->kg) > 1e-9) {
            double x1 = c->zeta * (jy - u * c->dkg) / (2.0 * c->kg), x2 = c->zeta * (-jy - u * c->dkg) / (2.0 * c->kg);
            double jl = rbl_min(x1, x2), jh = rbl_max(x1, x2);
            /* where the coupling cannot be met (jh < al or jl > ah) the path is not jerk-feasible at V:
             * flag it and clip to the envelope, which is the hard physical limit (§5.5) */
            if (hi && lo && (jh < al || jl > ah)) feas = 0;
            double env_lo = lo ? al : -INFINITY, env_hi = hi ? ah : INFINITY;
            if (hi && jh < ah) {
                ah = lo ? rbl_max(jh, env_lo) : jh;
                if (lhi) *lhi = RBL_LIMIT_JERK;
            }
            if (lo && jl > al) {
                al = hi ? rbl_min(jl, env_hi) : jl;
                if (llo) *llo = RBL_LIMIT_JERK;
            }
            if (hi && lo && al > ah) al = ah;
        } else if (u * fabs(c->dkg) > jy) {
            feas = 0;
        }
    }
    if (hi) *hi = ah;
    if (lo) *lo = al;
    if (feasible) *feasible = feas && (!hi || !lo || al <= ah + 1e-12);
    if (clamped) *clamped = cl;
}

/* The bound a curve of direction dir follows: A_hi forward, A_lo backward. */
static double a_side(const rbl_profile *p, const coef *c, double V, double guess, int dir, rbl_limit *lim) {
    double A;
    if (dir > 0)
        a_bounds(p, c, V, guess, NULL, &A, lim, NULL, NULL, NULL);
    else
        a_bounds(p, c, V, guess, &A, NULL, NULL, lim, NULL, NULL);
    return A;
}

/* The apex (coasting) acceleration A at speed V: the middle of the envelope at V_lim (the single point of
 * §7 item 10 for the motorcycle). */
static double apex_bounds(const rbl_profile *p, const coef *c, double V, double *lo, double *hi, int *feasible) {
    a_bounds(p, c, V, c->gt - rbl_vehicle_resistance(p->veh, V, c->gnu + V * V * c->kn), lo, hi, NULL, NULL, feasible,
             NULL);
    return 0.5 * (*lo + *hi);
}

static double apex_a(const rbl_profile *p, const coef *c, double V, int *feasible) {
    double lo, hi;
    return apex_bounds(p, c, V, &lo, &hi, feasible);
}

/* V_lim at a station: the §3.5 closed form with g_nu corrected for the ẇ term at the apex acceleration,
 * iterated; Level 1 caps by V_jy; Level 2 bisects down to a non-empty A interval. */
static double speed_limit(rbl_profile *p, size_t i, rbl_limit *lim, double *lo_out, double *hi_out) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    coef c;
    station_coef(st, i, &c);
    double cap = p->opt.v_cap;
    double A = c.gt;
    double V = cap;
    rbl_limit l = RBL_LIMIT_NONE;
    for (int it = 0; it < (c.cax != 0.0 ? 4 : 1); ++it) {
        rbl_path_point pt = {c.ayu, c.kn, c.gb, c.gnu + c.cax * A};
        V = rbl_vehicle_speed_limit(p->veh, &pt, cap, &l);
        /* the coasting point at V, with the g~ it sees itself (rolling resistance, ẇ) */
        A = (c.gt + V * V * c.axu - rbl_vehicle_resistance(p->veh, V, c.gnu + V * V * c.kn + c.cax * A)) / c.axa;
    }
    if (p->opt.jerk != RBL_JERK_NONE || p->opt.lateral_cap) {
        double vj = rbl_vehicle_lateral_jerk_speed(p->veh, fabs(c.dkg), cap); /* V_jy, Level 1 cap (§5.5) */
        if (vj < V) {
            V = vj;
            l = RBL_LIMIT_JERK;
        }
    }
    /* any kind of envelope: make sure the interval is non-empty at V (tables, Level 2, wdot); for the
     * motorcycle without the ẇ coupling and the lateral-jerk bound the closed form is exact */
    int feas = 1;
    int check = c.cax != 0.0 || c.aya != 0.0 || c.axa != 1.0 || c.axu != 0.0 || p->opt.jerk == RBL_JERK_FULL ||
                rbl_vehicle_get_def(p->veh)->kind != RBL_VEHICLE_MOTORCYCLE;
    /* the apex acceleration is needed for the check; otherwise it is computed when a curve first touches
     * V_lim here (apex_at) */
    /* (1e-12 below the closed form: at V_lim the envelope is a single point, which round-off can miss) */
    if (check) V *= 1.0 - 1e-12;
    *lo_out = *hi_out = NAN; /* the bounds at V_lim, kept for vlim_state when they are computed here */
    if (check) apex_bounds(p, &c, V, lo_out, hi_out, &feas);
    if (!feas) {
        /* bisect down to a non-empty interval, to about 1e-9 V. The excess is usually tiny (the closed
         * form's fixed point in the ẇ coupling converges to about 1e-8), so try narrow brackets first: the
         * optimiser's local re-evaluations land here at one station in ten */
        static const double rel[4] = {1e-9, 1e-7, 1e-4, 1e-2};
        static const int rel_its[4] = {0, 7, 17, 24};
        double a = 0.0, b = V;
        int its = 50;
        for (int t = 0; t < 4; ++t) {
            double a_try = V * (1.0 - rel[t]);
            apex_a(p, &c, a_try, &feas);
            if (feas) {
                a = a_try;
                its = rel_its[t];
                if (t >= 2) {
                    /* the interval's width w closes like sqrt(V_lim - V), so w^2 is nearly linear there:
                     * extrapolate its root from two feasible speeds, and take it where it is feasible and
                     * 2e-8 V above it is not (three evaluations against a 17-24-step bisection) */
                    double lo1, hi1, lo2, hi2;
                    int f2 = 0;
                    double a2 = V * (1.0 - 2.0 * rel[t]);
                    apex_bounds(p, &c, a, &lo1, &hi1, NULL);
                    apex_bounds(p, &c, a2, &lo2, &hi2, &f2);
                    double g1 = (hi1 - lo1) * (hi1 - lo1), g2 = (hi2 - lo2) * (hi2 - lo2);
                    if (f2 && hi1 > lo1 && g2 > g1) {
                        double vt = (a + (a - a2) * g1 / (g2 - g1)) * (1.0 - 1e-9);
                        if (vt > a && vt < b) {
                            apex_a(p, &c, vt, &feas);
                            if (feas) {
                                /* accepted when 2e-8 above it is infeasible; else bisect up from it */
                                a = vt;
                                int f3 = 0;
                                apex_a(p, &c, vt * (1.0 + 2e-8), &f3);
                                if (!f3) {
                                    its = 0;
                                } else {
                                    its = (int)ceil(log2((b - a) / (1e-9 * V)));
                                }
                            }
                        }
                    }
                }
                break;
            }
            b = a_try;
        }
        for (int it = 0; it < its; ++it) {
            double mid = 0.5 * (a + b);
            apex_a(p, &c, mid, &feas);
            if (feas)
                a = mid;
            else
                b = mid;
        }
        V = a;
        apex_bounds(p, &c, V, lo_out, hi_out, NULL);
        if (p->opt.jerk == RBL_JERK_FULL) l = RBL_LIMIT_JERK;
    }
    if (l == RBL_LIMIT_NONE) l = RBL_LIMIT_TOP_SPEED;
    *lim = l;
    return V;
}

/* the next and previous station (closed: periodic; open: held at the ends), without integer division */
static inline size_t next_station(const rbl_path_stations *st, size_t i) {
    return i + 1 < st->count ? i + 1 : (st->closed ? 0 : i);
}
static inline size_t prev_station(const rbl_path_stations *st, size_t i) {
    return i > 0 ? i - 1 : (st->closed ? st->count - 1 : i);
}

/* The state A of a curve on V_lim at station i (dir +1 forward, -1 backward, 0 the profile's own).
 * Where V_lim is the envelope's own limit the envelope's bounds meet there and A is their single point (the
 * coasting point, §7 item 10). Where V_lim is a pure speed cap (V_jy at Level 1, the top speed) the
 * envelope is wide, and:
 *  - at a local minimum of V_lim (an apex) every curve passes tangentially, A = 0 (within the bounds),
 *    the one state that the braking and the accelerating curve share: the coasting point of MODEL §5.5
 *    would brake on the cap, and Level 1 would then lose to Level 2, whose own V_lim there is the
 *    envelope's single point;
 *  - elsewhere the profile rides V_lim with its central slope, while a forward curve keeps the most A the
 *    envelope allows and a backward curve the least, so that each stays an upper bound on the speeds
 *    reachable from its side (exit_merge and onset_merge then join them jerk-limited).
 * A fixed value on a cap, e.g. the middle of a wide envelope, would brake hard there and then leave the
 * cap on a slow jerk ramp. */
static double vlim_state(rbl_profile *p, size_t i, int dir) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    double V2 = p->u_lim[i];
    if (isnan(p->a_vlo[i])) {
        coef c;
        station_coef(st, i, &c);
        apex_bounds(p, &c, sqrt(V2), &p->a_vlo[i], &p->a_vhi[i], NULL);
    }
    double lo = p->a_vlo[i], hi = p->a_vhi[i];
    /* the envelope's own limit: a single point, up to the 1e-12 V below the closed form that round-off needs */
    if (!(hi > lo + 1e-6 * (1.0 + fabs(lo)))) return 0.5 * (lo + hi);
    size_t ip = next_station(st, i), im = prev_station(st, i);
    double k = 1.0 / (2.0 * st->lambda[i] * st->ds);
    double left = im != i ? (V2 - p->u_lim[im]) * k : -INFINITY, right = ip != i ? (p->u_lim[ip] - V2) * k : INFINITY;
    if (left <= 0.0 && right >= 0.0) return rbl_clamp(0.0, lo, hi);
    if (dir != 0) return dir > 0 ? hi : lo;
    double slope = isfinite(left) && isfinite(right) ? 0.5 * (left + right) : (isfinite(left) ? left : right);
    return rbl_clamp(slope, lo, hi);
}

static void warn(rbl_lap *lap, rbl_warning w, size_t i) {
    if (lap->warning_count[w]++ == 0) lap->warning_first[w] = (long)i;
}

/* CVodeReInit after adding the steps since the last (re)start to the lap's count */
static void cv_count_steps(rbl_profile *p, void *cv) {
    long nst = 0, *counted = cv == p->cv ? &p->counted1 : &p->counted2;
    CVodeGetNumSteps(cv, &nst);
    p->lap.cvode_steps += nst - *counted;
    *counted = nst;
}

static int cv_reinit(rbl_profile *p, void *cv, double s, N_Vector y) {
    cv_count_steps(p, cv);
    if (cv == p->cv)
        p->counted1 = 0;
    else
        p->counted2 = 0;
    return CVodeReInit(cv, s, y);
}

/* ---- CVODE curves (Level 0) ---- */

static int cv_rhs(sunrealtype s, N_Vector y, N_Vector ydot, void *user) {
    rbl_profile *p = user;
    const rbl_path_stations *st = rbl_path_get(p->path);
    double u = NV_Ith_S(y, 0);
    double V = sqrt(rbl_max(u, 1e-6));
    coef c;
    interp_coef(st, s, &c);
    NV_Ith_S(ydot, 0) = 2.0 * c.lam * a_side(p, &c, V, c.gt, p->pass_dir, NULL);
    ++p->rhs_calls;
    return 0;
}

static double u_lim_at(const rbl_profile *p, double s) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    size_t N = st->count;
    double x = s / st->ds, fl = floor(x), f = x - fl;
    long i = (long)fl;
    size_t a, b;
    if (st->closed) {
        a = (size_t)(((i % (long)N) + (long)N) % (long)N);
        b = (a + 1) % N;
    } else {
        if (i < 0) i = 0, f = 0.0;
        if ((size_t)i >= N - 1) i = (long)N - 2, f = 1.0;
        a = (size_t)i;
        b = a + 1;
    }
    return p->u_lim[a] + f * (p->u_lim[b] - p->u_lim[a]);
}

static int cv_root(sunrealtype s, N_Vector y, sunrealtype *g, void *user) {
    rbl_profile *p = user;
    g[0] = NV_Ith_S(y, 0) - u_lim_at(p, s);
    return 0;
}

/* One CVODE instance (Adams, fixed-point nonlinear solver, rtol of the options) of dim states with nroots
 * root functions; the workspace is its user data. */
static int cv_make(rbl_profile *p, int dim, CVRhsFn rhs, int nroots, CVRootFn root, void **cv, N_Vector *y,
                   SUNNonlinearSolver *nls) {
    N_Vector v = N_VNew_Serial(dim, p->sun);
    *y = v;
    if (!v) return -1;
    N_VConst(0.0, v);
    NV_Ith_S(v, 0) = 1.0;
    *cv = CVodeCreate(CV_ADAMS, p->sun);
    if (!*cv) return -1;
    if (CVodeInit(*cv, rhs, 0.0, *y) != CV_SUCCESS) return -1;
    if (CVodeSStolerances(*cv, p->opt.rtol, 1e-8) != CV_SUCCESS) return -1;
    CVodeSetUserData(*cv, p);
    *nls = SUNNonlinSol_FixedPoint(*y, 0, p->sun);
    if (!*nls || CVodeSetNonlinearSolver(*cv, *nls) != CV_SUCCESS) return -1;
    if (CVodeRootInit(*cv, nroots, root) != CV_SUCCESS) return -1;
    CVodeSetMaxNumSteps(*cv, 200000);
    CVodeSetNoInactiveRootWarn(*cv);
    return 0;
}

static int cv_setup(rbl_profile *p) {
    if (SUNContext_Create(NULL, &p->sun) != 0) return -1;
    return cv_make(p, 1, cv_rhs, 1, cv_root, &p->cv, &p->y, &p->nls);
}

/* One CVODE pass (dir +1 forward on A_hi, -1 backward on A_lo) from station i0 over the lap (closed) or
 * from one end (open), into u_out; the curve restarts at V_lim wherever V_lim rises (forward) or falls
 * (backward) faster than the envelope allows. */
static rbl_status cv_pass(rbl_profile *p, int dir, size_t i0, double u0, double *u_out, rbl_error *err) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    size_t N = st->count;
    size_t steps = st->closed ? N : (dir > 0 ? N - 1 - i0 : i0);
    double ds = st->ds;
    p->pass_dir = dir;
    double s0 = (double)i0 * ds;
    u_out[i0] = rbl_min(u0, p->u_lim[i0]);
    int riding = 0;
    NV_Ith_S(p->y, 0) = u_out[i0] * (1.0 - 1e-10);
    if (cv_reinit(p, p->cv, s0, p->y) != CV_SUCCESS)
        return rbl_error_set(err, RBL_ERR_NUMERIC, NULL, -1, NULL, "CVodeReInit failed");
    CVodeSetStopTime(p->cv, s0 + dir * (double)steps * ds);
    for (size_t k = 1; k <= steps; ++k) {
        long jl = (long)i0 + dir * (long)k;
        size_t j = st->closed ? (size_t)(((jl % (long)N) + (long)N) % (long)N) : (size_t)jl;
        size_t prev = st->closed ? (size_t)((((jl - dir) % (long)N) + (long)N) % (long)N) : (size_t)(jl - dir);
        double s_target = s0 + dir * (double)k * ds;
        if (riding) {
            /* leave V_lim where it rises faster than the envelope can follow */
            coef c;
            station_coef(st, prev, &c);
            double A = a_side(p, &c, sqrt(p->u_lim[prev]), c.gt, dir, NULL);
            double du_env = 2.0 * ds * c.lam * (dir > 0 ? A : -A);
            if (p->u_lim[j] - p->u_lim[prev] > du_env) {
                NV_Ith_S(p->y, 0) = p->u_lim[prev] * (1.0 - 1e-10);
                if (cv_reinit(p, p->cv, s_target - dir * ds, p->y) != CV_SUCCESS)
                    return rbl_error_set(err, RBL_ERR_NUMERIC, NULL, -1, NULL, "CVodeReInit failed");
                riding = 0;
            } else {
                u_out[j] = p->u_lim[j];
                continue;
            }
        }
        sunrealtype tret;
        CVodeSetStopTime(p->cv, s_target); /* the coefficients kink at every station: do not step across */
        int flag = CVode(p->cv, s_target, p->y, &tret, CV_NORMAL);
        if (flag == CV_ROOT_RETURN) {
            ++p->lap.cvode_roots;
            riding = 1;
            u_out[j] = p->u_lim[j];
            continue;
        }
        if (flag < 0) return rbl_error_set(err, RBL_ERR_NUMERIC, NULL, -1, NULL, "CVODE failed (flag %d) at s = %.1f m", flag, tret);
        double u = NV_Ith_S(p->y, 0);
        if (u >= p->u_lim[j]) {
            riding = 1;
            u = p->u_lim[j];
        }
        if (u < 1e-6) u = 1e-6;
        u_out[j] = u;
    }
    cv_count_steps(p, p->cv);
    return RBL_OK;
}

/* ---- grid curves (all levels) ----
 * Heun on u = V^2 between stations: du/ds = 2 lambda A. At Level >= 1 A is a state: forward it may rise at
 * most J_xa ds per step; backward (brake release seen in reverse) likewise. */
/* One Heun step of a curve from station i to its neighbour j in direction dir. */
static inline void grid_step(rbl_profile *p, const rbl_path_stations *st, int dir, size_t i, size_t j, double *u_out,
                             double *a_out, int *lim_out) {
    double ds = st->ds;
    int jerk = p->opt.jerk != RBL_JERK_NONE;
    coef ci, cj;
    station_coef(st, i, &ci);
    station_coef(st, j, &cj);
    /* A at i: at Levels 1-2 the curve's state; at Level 0 the bound evaluated at the end of the previous
     * step (at its predicted speed; the apex point on V_lim): the predictor-corrector in PEC mode, second
     * order like Heun's PECE with one envelope evaluation per step instead of two */
    double ui = u_out[i];
    double Ai = a_out[i], Aj;
    rbl_limit lj;
    double uj;
    if (p->opt.integrator == RBL_INTEGRATOR_EXPLICIT) {
        /* explicit Euler in u with the bound at (i, u_i) */
        Ai = a_side(p, &ci, sqrt(rbl_max(ui, 1e-6)), Ai, dir, &lj);
        Aj = Ai;
        uj = ui + dir * 2.0 * ds * ci.lam * Ai;
    } else {
        /* predictor */
        double up = ui + dir * 2.0 * ds * ci.lam * Ai;
        Aj = a_side(p, &cj, sqrt(rbl_max(up, 1e-6)), Ai, dir, &lj);
        if (jerk) {
            double jxa;
            rbl_vehicle_jerk(p->veh, sqrt(rbl_max(ui, 1e-6)), &jxa, NULL, NULL);
            if (dir > 0) {
                if (Aj > Ai + jxa * ds) {
                    Aj = Ai + jxa * ds;
                    lj = RBL_LIMIT_JERK;
                }
            } else if (Aj < Ai - jxa * ds) {
                Aj = Ai - jxa * ds;
                lj = RBL_LIMIT_JERK;
            }
        }
        uj = ui + dir * ds * (ci.lam * Ai + cj.lam * Aj);
    }
    if (uj >= p->u_lim[j]) {
        /* on V_lim the envelope is the single apex point (§7 item 10): the curve restarts from the
         * apex state (V_lim, A_apex) */
        uj = p->u_lim[j];
        lj = (rbl_limit)p->lim_v[j];
        Aj = vlim_state(p, j, dir);
    }
    if (uj < 1e-6) uj = 1e-6;
    u_out[j] = uj;
    a_out[j] = Aj;
    lim_out[j] = (int)lj;
}


/* One curve (dir +1 forward on A_hi, -1 backward on A_lo) from station i0 over the lap (closed) or to the
 * far end (open). */
static void grid_pass(rbl_profile *p, int dir, size_t i0, double u0, double a0, double *u_out, double *a_out,
                      int *lim_out) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    size_t steps = st->closed ? st->count : st->count - 1;
    u_out[i0] = rbl_min(u0, p->u_lim[i0]);
    a_out[i0] = a0;
    lim_out[i0] = p->lim_v[i0];
    for (size_t k = 1, i = i0; k <= steps; ++k) {
        size_t j = dir > 0 ? next_station(st, i) : prev_station(st, i);
        grid_step(p, st, dir, i, j, u_out, a_out, lim_out);
        i = j;
    }
}

/* Both curves in one loop: they are independent, and each is a chain of dependent divisions and square
 * roots, so stepping them together lets the processor overlap the two chains (same numbers as two
 * grid_pass calls). */
static void grid_pass_both(rbl_profile *p, size_t f0, double uf0, double af0, size_t b0, double ub0, double ab0) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    size_t steps = st->closed ? st->count : st->count - 1;
    p->uf[f0] = rbl_min(uf0, p->u_lim[f0]);
    p->af[f0] = af0;
    p->lim_f[f0] = p->lim_v[f0];
    p->ub[b0] = rbl_min(ub0, p->u_lim[b0]);
    p->ab[b0] = ab0;
    p->lim_b[b0] = p->lim_v[b0];
    size_t N = st->count, fi = f0, bi = b0;
    for (size_t k = 1; k <= steps; ++k) {
        /* neighbours without integer division: the curves wrap at most once per lap */
        size_t fj = fi + 1 == N ? 0 : fi + 1, bj = bi == 0 ? N - 1 : bi - 1;
        grid_step(p, st, 1, fi, fj, p->uf, p->af, p->lim_f);
        grid_step(p, st, -1, bi, bj, p->ub, p->ab, p->lim_b);
        fi = fj;
        bi = bj;
    }
}

/* ---- CVODE curves with jerk limits (Levels 1 and 2, §5.5) ----
 * State (u, A) in two modes. RAMP (M+ forward, its mirror backward): du/ds = 2 lambda A, dA/ds = J_xa(V)
 * (forward the acceleration rises at most J_xa per metre; backward, seen in reverse, the braking deepens at
 * most J_xa per metre: the brake release); RIDE: A on the envelope (A_hi forward, A_lo backward),
 * du/ds = 2 lambda A_env. Root functions: u - u_lim (the curve reaches V_lim), and per mode
 * dir (A_env - A) (RAMP: the acceleration reaches the envelope) or J_xa - dA_env/ds (RIDE: the envelope
 * rises faster than the jerk allows). Every event re-initialises CVODE (CVodeReInit) in the new mode; on
 * V_lim the curve restarts from the apex state where V_lim rises faster than it can follow. */
enum { CVJ_RAMP = 0, CVJ_RIDE = 1 };

static double cvj_env(rbl_profile *p, const coef *c, double V, double guess, rbl_limit *lim) {
    return a_side(p, c, V, guess, p->pass_dir, lim);
}

static int cvj_rhs(sunrealtype s, N_Vector y, N_Vector ydot, void *user) {
    rbl_profile *p = user;
    double u = NV_Ith_S(y, 0), A = NV_Ith_S(y, 1);
    double V = sqrt(rbl_max(u, 1e-6));
    coef c;
    interp_coef(rbl_path_get(p->path), s, &c);
    if (p->jmode == CVJ_RIDE) {
        NV_Ith_S(ydot, 0) = 2.0 * c.lam * cvj_env(p, &c, V, A, NULL);
        NV_Ith_S(ydot, 1) = 0.0;
    } else {
        double jxa;
        rbl_vehicle_jerk(p->veh, V, &jxa, NULL, NULL);
        NV_Ith_S(ydot, 0) = 2.0 * c.lam * A;
        NV_Ith_S(ydot, 1) = jxa;
    }
    ++p->rhs_calls;
    return 0;
}

/* dA_env/ds along the curve ahead of it (a one-sided difference in the direction of travel, over 5 cm or
 * up to the next station, where the interpolated path coefficients have their kinks; the curve's u carried
 * along) */
static double cvj_env_slope(rbl_profile *p, double s, double u, double A_env) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    int dir = p->pass_dir;
    double x = s / st->ds;
    double to_node = dir > 0 ? (ceil(x + 1e-9) - x) * st->ds : (x - floor(x - 1e-9)) * st->ds;
    double h = rbl_clamp(to_node, 1e-3, 0.05);
    coef c, c1;
    interp_coef(st, s, &c);
    interp_coef(st, s + dir * h, &c1);
    double du = 2.0 * c.lam * A_env * h * dir;
    double a1 = cvj_env(p, &c1, sqrt(rbl_max(u + du, 1e-6)), A_env, NULL);
    return (a1 - A_env) / (dir * h);
}

static int cvj_root(sunrealtype s, N_Vector y, sunrealtype *g, void *user) {
    rbl_profile *p = user;
    double u = NV_Ith_S(y, 0), A = NV_Ith_S(y, 1);
    double V = sqrt(rbl_max(u, 1e-6));
    coef c;
    interp_coef(rbl_path_get(p->path), s, &c);
    g[0] = u - u_lim_at(p, s);
    double env = cvj_env(p, &c, V, A, NULL);
    if (p->jmode == CVJ_RAMP) {
        g[1] = p->pass_dir * (env - A);
    } else {
        double jxa;
        rbl_vehicle_jerk(p->veh, V, &jxa, NULL, NULL);
        g[1] = jxa - cvj_env_slope(p, s, u, env);
    }
    return 0;
}

static int cvj_setup(rbl_profile *p) { return cv_make(p, 2, cvj_rhs, 2, cvj_root, &p->cv2, &p->y2, &p->nls2); }

/* (re)start the curve at s in the mode its state calls for */
static rbl_status cvj_start(rbl_profile *p, double s, double u, double A, rbl_error *err) {
    coef c;
    interp_coef(rbl_path_get(p->path), s, &c);
    double V = sqrt(rbl_max(u, 1e-6));
    double env = cvj_env(p, &c, V, A, NULL);
    p->jmode = CVJ_RAMP;
    if (p->pass_dir * (env - A) <= 1e-9) {
        /* on the bound: ride it only where it does not rise faster than the jerk allows (the RIDE root
         * J_xa - dA_env/ds would not fire if it started negative); otherwise ramp away from it */
        double jxa;
        rbl_vehicle_jerk(p->veh, V, &jxa, NULL, NULL);
        if (jxa - cvj_env_slope(p, s, u, env) >= 1e-3 * jxa) {
            p->jmode = CVJ_RIDE;
            A = env;
        } else {
            A = env - p->pass_dir * 1e-5;
        }
    }
    NV_Ith_S(p->y2, 0) = u;
    NV_Ith_S(p->y2, 1) = A;
    if (cv_reinit(p, p->cv2, s, p->y2) != CV_SUCCESS)
        return rbl_error_set(err, RBL_ERR_NUMERIC, NULL, -1, NULL, "CVodeReInit failed at s = %.1f m", s);
    ++p->lap.cvode_roots;
    return RBL_OK;
}

/* A re-run curve has rejoined the stored one when its u (and, where A is a state, its A) equal the stored
 * values: from there on the recursion is the same. */
static inline int rejoined(double u, double u_old, double A, double a_old, int match_a) {
    return fabs(u - u_old) <= 1e-10 * u && (!match_a || fabs(A - a_old) <= 1e-9);
}

/* Store a curve's state at station j; with rejoin, stop instead (return 1) where it equals the stored
 * curve already there. */
static inline int store_state(double *u_out, double *a_out, int *lim_out, size_t j, double u, double A, int lim,
                              int rejoin) {
    if (rejoin && rejoined(u, u_out[j], A, a_out[j], 1)) return 1;
    u_out[j] = u;
    a_out[j] = A;
    lim_out[j] = lim;
    return 0;
}

/* One (u, A) curve from station i0 over the lap (closed) or to the far end (open); with rejoin, only until
 * it meets the curve stored in u_out, a_out (the exit re-runs of exit_merge). */
static rbl_status cvj_pass(rbl_profile *p, int dir, size_t i0, double u0, double a0, double *u_out, double *a_out,
                           int *lim_out, int rejoin, rbl_error *err) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    size_t N = st->count;
    size_t steps = st->closed ? N : (dir > 0 ? N - 1 - i0 : i0);
    double ds = st->ds;
    p->pass_dir = dir;
    double s0 = (double)i0 * ds;
    u_out[i0] = rbl_min(u0, p->u_lim[i0]);
    a_out[i0] = a0;
    lim_out[i0] = p->lim_v[i0];
    int on_vlim = 0;
    rbl_status stt = cvj_start(p, s0, u_out[i0] * (1.0 - 1e-10), a0, err);
    if (stt) return stt;
    --p->lap.cvode_roots;
    CVodeSetStopTime(p->cv2, s0 + dir * (double)steps * ds);
    size_t j = i0;
    for (size_t k = 1; k <= steps; ++k) {
        size_t prev = j;
        j = dir > 0 ? next_station(st, j) : prev_station(st, j);
        double s_target = s0 + dir * (double)k * ds;
        if (on_vlim) {
            /* leave V_lim where it rises faster than a curve from the apex state can follow */
            double A_ap = vlim_state(p, prev, dir);
            if (p->u_lim[j] - p->u_lim[prev] > 2.0 * ds * st->lambda[prev] * dir * A_ap) {
                stt = cvj_start(p, s_target - dir * ds, p->u_lim[prev] * (1.0 - 1e-10), A_ap, err);
                if (stt) return stt;
                on_vlim = 0;
            } else {
                if (store_state(u_out, a_out, lim_out, j, p->u_lim[j], vlim_state(p, j, dir), p->lim_v[j], rejoin)) break;
                continue;
            }
        }
        int events = 0;
        for (;;) {
            sunrealtype tret;
            CVodeSetStopTime(p->cv2, s_target); /* the coefficients kink at every station */
            int flag = CVode(p->cv2, s_target, p->y2, &tret, CV_NORMAL);
            if (flag < 0)
                return rbl_error_set(err, RBL_ERR_NUMERIC, NULL, -1, NULL, "CVODE failed (flag %d) at s = %.1f m", flag,
                                     tret);
            if (flag != CV_ROOT_RETURN) break;
            int info[2] = {0, 0};
            CVodeGetRootInfo(p->cv2, info);
            if (info[0] > 0 || (info[0] != 0 && NV_Ith_S(p->y2, 0) >= u_lim_at(p, tret))) {
                on_vlim = 1;
                ++p->lap.cvode_roots;
                break;
            }
            if (info[1] != 0) {
                /* mode switch: ride from the envelope value, or ramp from it */
                coef c;
                interp_coef(st, tret, &c);
                double u = NV_Ith_S(p->y2, 0);
                double env = cvj_env(p, &c, sqrt(rbl_max(u, 1e-6)), NV_Ith_S(p->y2, 1), NULL);
                int to_ride = p->jmode == CVJ_RAMP;
                if (to_ride) {
                    /* the ramp met the bound: ride it only if it does not rise faster than the jerk allows
                     * (else the RIDE root J_xa - dA_env/ds would start negative and never fire) */
                    double jxa;
                    rbl_vehicle_jerk(p->veh, sqrt(rbl_max(u, 1e-6)), &jxa, NULL, NULL);
                    if (jxa - cvj_env_slope(p, tret, u, env) < 1e-3 * jxa) to_ride = 0;
                }
                if (++events > 50) to_ride = 1; /* chattering on a noisy envelope: ride it */
                p->jmode = to_ride ? CVJ_RIDE : CVJ_RAMP;
                NV_Ith_S(p->y2, 1) = to_ride ? env : env - dir * 1e-5;
                if (cv_reinit(p, p->cv2, tret, p->y2) != CV_SUCCESS)
                    return rbl_error_set(err, RBL_ERR_NUMERIC, NULL, -1, NULL, "CVodeReInit failed at s = %.1f m", tret);
                ++p->lap.cvode_roots;
            }
        }
        double u = NV_Ith_S(p->y2, 0);
        if (on_vlim || u >= p->u_lim[j]) {
            on_vlim = 1;
            if (store_state(u_out, a_out, lim_out, j, p->u_lim[j], vlim_state(p, j, dir), p->lim_v[j], rejoin)) break;
            continue;
        }
        if (u < 1e-6) u = 1e-6;
        coef cj;
        station_coef(st, j, &cj);
        rbl_limit l = RBL_LIMIT_JERK;
        double A = NV_Ith_S(p->y2, 1);
        if (p->jmode == CVJ_RIDE) A = cvj_env(p, &cj, sqrt(u), A, &l);
        if (store_state(u_out, a_out, lim_out, j, u, A, (int)l, rejoin)) break;
    }
    cv_count_steps(p, p->cv2);
    return RBL_OK;
}

/* One braking-onset ramp in mode M- (dA/ds = J_xd) from station k with the state (su, sa) there: it lands
 * at the first station, min_steps or more ahead, where A reaches the target curve's acceleration ta (r1) or
 * the envelope's A_lo (r2).
 * Returns the number of steps (0: never landed), the landing station and Phi = u - tu there. With write,
 * the ramp is spliced into u, a wherever it is slower. */
static size_t onset_ramp(rbl_profile *p, size_t k, double theta, const double *su, const double *sa, const double *tu,
                         const double *ta, size_t min_steps, int write, double *u, double *a, int *lim, size_t *land,
                         double *phi) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    size_t N = st->count;
    double ds = st->ds;
    /* the onset theta of the way from station k to the next, with the start state interpolated there */
    size_t k1 = next_station(st, k);
    double uu = su[k] + theta * (su[k1] - su[k]), AA = sa[k] + theta * (sa[k1] - sa[k]);
    size_t m = k;
    for (size_t steps = 1; steps < 4000; ++steps) {
        if (!st->closed && m + 1 >= N) return 0;
        size_t m1 = next_station(st, m);
        coef cm, cm1;
        station_coef(st, m, &cm);
        station_coef(st, m1, &cm1);
        double V = sqrt(rbl_max(uu, 1e-6)), jxd, lo, h = steps == 1 ? (1.0 - theta) * ds : ds;
        rbl_vehicle_jerk(p->veh, V, NULL, &jxd, NULL);
        double A1 = AA + jxd * h;
        double u1 = uu + h * (cm.lam * AA + cm1.lam * A1);
        if (u1 <= 1e-6) return 0;
        a_bounds(p, &cm1, sqrt(u1), A1, &lo, NULL, NULL, NULL, NULL, NULL);
        int r2 = A1 <= lo;
        if (r2) {
            A1 = lo;
            u1 = uu + h * (cm.lam * AA + cm1.lam * A1);
        }
        int r1 = A1 <= ta[m1];
        double ph = u1 - tu[m1];
        if (write && u1 < u[m1]) {
            u[m1] = u1;
            /* landing on the target (r1): take its A there, which is within one J_xd step of the ramp's,
             * so that A meets the target without a rise at the next station */
            a[m1] = r1 && !r2 && steps >= min_steps ? ta[m1] : A1;
            lim[m1] = RBL_LIMIT_JERK;
        }
        uu = u1;
        AA = A1;
        m = m1;
        if ((r1 || r2) && steps >= min_steps) {
            *land = m;
            *phi = ph;
            return steps;
        }
    }
    return 0;
}

/* Shoot for the latest onset station k <= c whose J_xd ramp from (su, sa) lands on the target (tu, ta) at
 * or below it (Phi <= 0; Phi increases with k), past c with past_c, and splice it into u, a. Returns 0 when even an onset at c
 * lands below the target (a kink milder than a full ramp: kept, and logged as a jerk excess), 1 when
 * spliced, -1 when no onset lands within 3000 stations. */
static int onset_splice(rbl_profile *p, size_t c, const double *su, const double *sa, const double *tu,
                        const double *ta, int past_c, double *u, double *a, int *lim) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    size_t N = st->count;
    double phi_next = NAN; /* Phi of the onset one station later (> 0), when it landed */
    for (size_t back = 0; back < 3000; ++back) {
        long ks = (long)c - (long)back;
        if (!st->closed && ks < 0) break;
        size_t k = (size_t)(((ks % (long)N) + (long)N) % (long)N);
        size_t land;
        double phi;
        size_t min_steps = past_c ? back + 1 : 1;
        if (!onset_ramp(p, k, 0.0, su, sa, tu, ta, min_steps, 0, u, a, lim, &land, &phi)) {
            phi_next = NAN;
            continue;
        }
        if (phi <= 0.0 && back == 0) return 0;
        if (phi > 0.0) {
            phi_next = phi;
            continue;
        }
        /* Phi(k) <= 0 < Phi(k + 1): the onset between the two stations where the ramp lands on the target
         * (Phi = 0, regula falsi on the fraction theta, Illinois), so that the profile has no step there */
        double t0 = 0.0, f0 = phi, t1 = 1.0, f1 = phi_next, th = 0.0;
        if (isfinite(f1)) {
            int side = 0;
            for (int it = 0; it < 12; ++it) {
                double tm = (t0 * f1 - t1 * f0) / (f1 - f0), fm;
                size_t lm;
                if (!onset_ramp(p, k, tm, su, sa, tu, ta, min_steps, 0, u, a, lim, &lm, &fm)) break;
                if (fm <= 0.0) {
                    t0 = tm;
                    f0 = fm;
                    th = tm;
                    if (side == -1) f1 *= 0.5;
                    side = -1;
                } else {
                    t1 = tm;
                    f1 = fm;
                    if (side == 1) f0 *= 0.5;
                    side = 1;
                }
                if (fabs(fm) < 1e-4 || t1 - t0 < 1e-6) break; /* |Phi| in u: about 1e-6 m/s of V */
            }
        }
        onset_ramp(p, k, th, su, sa, tu, ta, min_steps, 1, u, a, lim, &land, &phi);
        return 1;
    }
    return -1;
}

/* Braking-onset merge at Level >= 1 (§5.5): where the forward curve F meets the braking curve B, the
 * deceleration must ramp down at J_xd. Shoot from F's state at an onset station k* (one-dimensional in k*);
 * Phi(k*) = V - V_B at the landing increases with k*; take the latest onset with Phi <= 0 and splice
 * F | ramp | B. */
static void onset_merge(rbl_profile *p, double *u, double *a, int *lim) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    size_t N = st->count;
    size_t limit_n = st->closed ? N : N - 1;
    for (size_t c = 0; c < limit_n; ++c) {
        size_t c1 = next_station(st, c);
        /* a switch from forward-limited to backward-limited */
        if (!(p->uf[c] < p->ub[c] && p->uf[c1] >= p->ub[c1])) continue;
        int r = onset_splice(p, c, p->uf, p->af, p->ub, p->ab, 0, u, a, lim);
        if (r == 0) warn(&p->lap, RBL_WARN_JERK, c1);
        if (r < 0) warn(&p->lap, RBL_WARN_ONSET, c);
    }
    /* drops of A steeper than J_xd left on the merged profile (a curve that followed a bound falling faster
     * than the jerk allows, e.g. Level 2's lateral-jerk bound entering a corner): brake earlier, on a J_xd
     * ramp that lands on the profile itself */
    for (size_t c = 0; c < limit_n; ++c) {
        size_t c1 = next_station(st, c);
        double jxd;
        rbl_vehicle_jerk(p->veh, sqrt(rbl_max(u[c], 1e-6)), NULL, &jxd, NULL);
        if (a[c1] >= a[c] + 1.02 * jxd * st->ds - 1e-6) continue;
        int rr = onset_splice(p, c, u, a, u, a, 1, u, a, lim);
        if (rr == 0) warn(&p->lap, RBL_WARN_JERK, c1);
    }
}

/* Re-run the stored curve of direction dir from station i0 with the same steps as the full run (grid_step),
 * for at most max_steps, until, after more than min_steps, it rejoins the stored curve (match_a: A as well).
 * The overwritten states go to su, sa, sl when they are given; returns how many stations changed. */
static size_t rerun_curve(rbl_profile *p, int dir, size_t i0, size_t min_steps, size_t max_steps, int match_a,
                          double *su, double *sa, int *sl) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    double *u = dir > 0 ? p->uf : p->ub, *a = dir > 0 ? p->af : p->ab;
    int *lim = dir > 0 ? p->lim_f : p->lim_b;
    size_t n = 0, i = i0;
    for (size_t step = 1; step <= max_steps; ++step) {
        size_t j = dir > 0 ? next_station(st, i) : prev_station(st, i);
        double uo = u[j], ao = a[j];
        int lo = lim[j];
        grid_step(p, st, dir, i, j, u, a, lim);
        if (step > min_steps && rejoined(u[j], uo, a[j], ao, match_a)) {
            u[j] = uo;
            a[j] = ao;
            lim[j] = lo;
            break;
        }
        if (su) {
            su[n] = uo;
            sa[n] = ao;
            sl[n] = lo;
        }
        ++n;
        i = j;
    }
    return n;
}

/* Apex exits at Levels 1-2. Where the merged profile passes from the braking curve B to a forward curve F
 * below it, F's state there is not the vehicle's: F got there along its own history (e.g. it rode a
 * falling speed cap and left it decelerating), while the vehicle was on B, and the acceleration would drop
 * at the switch. Re-run F from B's state at the switch until it rejoins the stored F. From B's state F
 * stays at or above B until B's own start on V_lim, so the profile follows B to V_lim and leaves it with a
 * continuous acceleration. (At Level 0 A is algebraic and F >= B wherever they meet off V_lim.) */
static rbl_status exit_merge(rbl_profile *p, rbl_error *err) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    size_t N = st->count;
    size_t limit_n = st->closed ? N : N - 1;
    for (size_t c = 0; c < limit_n; ++c) {
        size_t c1 = next_station(st, c);
        if (!(p->ub[c] < p->uf[c] && p->uf[c1] < p->ub[c1] && p->af[c1] < p->ab[c] - 1e-3)) continue;
        if (p->opt.integrator == RBL_INTEGRATOR_CVODE) {
            rbl_status s = cvj_pass(p, +1, c, p->ub[c], p->ab[c], p->uf, p->af, p->lim_f, 1, err);
            if (s) return s;
            continue;
        }
        p->uf[c] = p->ub[c];
        p->af[c] = p->ab[c];
        p->lim_f[c] = p->lim_b[c];
        rerun_curve(p, +1, c, 0, st->closed ? N : N - 1 - c, 1, NULL, NULL, NULL);
    }
    return RBL_OK;
}

/* ---- workspace ---- */

rbl_profile *rbl_profile_create(const rbl_path *path, const rbl_vehicle *veh, const rbl_profile_options *opt) {
    rbl_profile *p = calloc(1, sizeof *p);
    if (!p) return NULL;
    p->path = path;
    p->veh = veh;
    p->opt = opt ? *opt : rbl_profile_options_default();
    size_t n = rbl_path_get(path)->count;
    p->n = n;
    enum { D = 30, I = 8 };
    p->block = calloc(D * n, sizeof(double));
    p->iblock = calloc(I * n, sizeof(int));
    if (!p->block || !p->iblock) {
        rbl_profile_destroy(p);
        return NULL;
    }
    double *b = p->block;
    double **arr[D] = {&p->u_lim,        &p->uf,        &p->ub,          &p->af,          &p->ab,
                       &p->lap.v,        &p->lap.v_lim, &p->lap.ax,      &p->lap.ay,      &p->lap.ax_tilde,
                       &p->lap.ay_tilde, &p->lap.g_tilde, &p->lap.t,     &p->lap.n_front, &p->lap.n_rear,
                       &p->lap.lean,     &p->lap.gear,  &p->lap.rpm,     &p->lap.jerk_x,  &p->lap.jerk_y,
                       &p->lam_base,     NULL,          NULL,            NULL,            NULL,
                       NULL,             NULL,          NULL,            &p->a_vlo,       &p->a_vhi};
    for (size_t k = 0; k < D; ++k)
        if (arr[k]) *arr[k] = b + k * n;
    p->lim_v = p->iblock;
    p->lim_f = p->iblock + n;
    p->lim_b = p->iblock + 2 * n;
    p->lap.limit = p->iblock + 3 * n;
    p->lap.violation = p->iblock + 4 * n;
    p->save_i = p->iblock + 5 * n; /* 3 n ints */
    p->save_d = b + 21 * n;        /* 7 n doubles */
    p->lap.count = n;
    if (cv_setup(p) != 0 || cvj_setup(p) != 0) {
        rbl_profile_destroy(p);
        return NULL;
    }
    return p;
}

void rbl_profile_destroy(rbl_profile *p) {
    if (!p) return;
    if (p->cv) CVodeFree(&p->cv);
    if (p->cv2) CVodeFree(&p->cv2);
    if (p->nls2) SUNNonlinSolFree(p->nls2);
    if (p->y2) N_VDestroy(p->y2);
    if (p->nls) SUNNonlinSolFree(p->nls);
    if (p->y) N_VDestroy(p->y);
    if (p->sun) SUNContext_Free(&p->sun);
    free(p->block);
    free(p->iblock);
    free(p);
}

void rbl_profile_set_options(rbl_profile *p, const rbl_profile_options *o) {
    p->opt = *o;
    CVodeSStolerances(p->cv, o->rtol, 1e-8);
    CVodeSStolerances(p->cv2, o->rtol, 1e-8);
}

const rbl_lap *rbl_profile_lap(const rbl_profile *p) { return &p->lap; }

rbl_status rbl_profile_run(rbl_profile *p, rbl_error *err) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    if (p->opt.integrator == RBL_INTEGRATOR_EXPLICIT && p->opt.jerk != RBL_JERK_NONE)
        return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "Level 0 (--jerk none)",
                             "the explicit integrator is for Level 0 only");
    size_t N = st->count;
    rbl_lap *lap = &p->lap;
    for (int w = 0; w < RBL_WARN_COUNT; ++w) {
        lap->warning_count[w] = 0;
        lap->warning_first[w] = -1;
    }
    lap->cvode_steps = lap->cvode_rhs = lap->cvode_roots = 0;
    p->rhs_calls = 0;
    /* speed limit and its minimum */
    size_t imin = 0;
    for (size_t i = 0; i < N; ++i) {
        rbl_limit l;
        double V = speed_limit(p, i, &l, &p->a_vlo[i], &p->a_vhi[i]); /* NaN: computed when needed (vlim_state) */
        if (!(V > 0.05))
            return rbl_error_set(err, RBL_ERR_INFEASIBLE, NULL, (long)i, "a vehicle that can take every station",
                                 "no admissible speed at s = %.1f m (station %zu)", st->s[i], i);
        p->u_lim[i] = V * V;
        p->lim_v[i] = (int)l;
        lap->v_lim[i] = V;
        if (l == RBL_LIMIT_CONTACT) warn(lap, RBL_WARN_CONTACT, i);
        if (p->u_lim[i] < p->u_lim[imin]) imin = i;
    }
    /* apexes: strict local minima of V_lim (counted for the report) */
    lap->apex_count = 0;
    for (size_t i = 0; i < N; ++i) {
        size_t ip = next_station(st, i), im = prev_station(st, i);
        if (p->u_lim[i] < p->u_lim[ip] && p->u_lim[i] <= p->u_lim[im] && lap->v_lim[i] < p->opt.v_cap) ++lap->apex_count;
    }
    size_t fwd0 = st->closed ? imin : 0, bwd0 = st->closed ? imin : N - 1;
    double uf0 = st->closed ? p->u_lim[imin] : (p->opt.v_start >= 0 ? rbl_max(p->opt.v_start, 0.5) : 0.5);
    uf0 *= st->closed ? 1.0 : uf0;
    double ub0 = p->u_lim[bwd0];
    coef c0;
    station_coef(st, fwd0, &c0);
    double a_f0 = st->closed ? vlim_state(p, fwd0, 0) : apex_a(p, &c0, sqrt(uf0), NULL);
    double a_b0 = vlim_state(p, bwd0, 0);
    rbl_status sstat = RBL_OK;
    /* A closed lap's passes end where they started (the last step lands on the start station again). When
     * the start apex is not active (e.g. a constant-radius circle with drag), the curve arrives below its
     * start value: repeat the pass from the arrival state until it is periodic. */
    if (p->opt.integrator == RBL_INTEGRATOR_CVODE && p->opt.jerk == RBL_JERK_NONE) {
        for (int rep = 0; rep < 6 && !sstat; ++rep) {
            sstat = cv_pass(p, +1, fwd0, uf0, p->uf, err);
            if (sstat || !st->closed || p->uf[fwd0] >= uf0 * (1.0 - 1e-12)) break;
            uf0 = p->uf[fwd0];
        }
        for (int rep = 0; rep < 6 && !sstat; ++rep) {
            sstat = cv_pass(p, -1, bwd0, ub0, p->ub, err);
            if (sstat || !st->closed || p->ub[bwd0] >= ub0 * (1.0 - 1e-12)) break;
            ub0 = p->ub[bwd0];
        }
        if (sstat) return sstat;
        lap->cvode_rhs = p->rhs_calls;
        for (size_t i = 0; i < N; ++i) {
            p->lim_f[i] = p->uf[i] >= p->u_lim[i] ? p->lim_v[i] : RBL_LIMIT_NONE;
            p->lim_b[i] = p->ub[i] >= p->u_lim[i] ? p->lim_v[i] : RBL_LIMIT_NONE;
        }
    } else if (p->opt.integrator == RBL_INTEGRATOR_CVODE) {
        for (int rep = 0; rep < 6 && !sstat; ++rep) {
            sstat = cvj_pass(p, +1, fwd0, uf0, a_f0, p->uf, p->af, p->lim_f, 0, err);
            if (sstat || !st->closed || p->uf[fwd0] >= uf0 * (1.0 - 1e-12)) break;
            uf0 = p->uf[fwd0];
            a_f0 = p->af[fwd0];
        }
        for (int rep = 0; rep < 6 && !sstat; ++rep) {
            sstat = cvj_pass(p, -1, bwd0, ub0, a_b0, p->ub, p->ab, p->lim_b, 0, err);
            if (sstat || !st->closed || p->ub[bwd0] >= ub0 * (1.0 - 1e-12)) break;
            ub0 = p->ub[bwd0];
            a_b0 = p->ab[bwd0];
        }
        if (sstat) return sstat;
        lap->cvode_rhs = p->rhs_calls;
    } else {
        grid_pass_both(p, fwd0, uf0, a_f0, bwd0, ub0, a_b0);
        /* a closed lap whose curve arrived below its start value is repeated from there (see above) */
        for (int rep = 0; rep < 5 && st->closed && p->uf[fwd0] < uf0 * (1.0 - 1e-12); ++rep) {
            uf0 = p->uf[fwd0];
            a_f0 = p->af[fwd0];
            grid_pass(p, +1, fwd0, uf0, a_f0, p->uf, p->af, p->lim_f);
        }
        for (int rep = 0; rep < 5 && st->closed && p->ub[bwd0] < ub0 * (1.0 - 1e-12); ++rep) {
            ub0 = p->ub[bwd0];
            a_b0 = p->ab[bwd0];
            grid_pass(p, -1, bwd0, ub0, a_b0, p->ub, p->ab, p->lim_b);
        }
    }
    if (p->opt.jerk != RBL_JERK_NONE) {
        sstat = exit_merge(p, err);
        if (sstat) return sstat;
    }
    /* merge: the slower of the two curves */
    double *u = p->lap.jerk_y; /* scratch: u on the merged profile (overwritten below) */
    for (size_t i = 0; i < N; ++i) {
        if (p->uf[i] <= p->ub[i]) {
            u[i] = p->uf[i];
            lap->limit[i] = p->lim_f[i];
            lap->ax[i] = p->af[i];
        } else {
            u[i] = p->ub[i];
            lap->limit[i] = p->lim_b[i];
            lap->ax[i] = p->ab[i];
        }
    }
    if (p->opt.jerk != RBL_JERK_NONE) {
        /* on V_lim the profile's own A is the one that keeps it there (the curves' states are bounds) */
        for (size_t i = 0; i < N; ++i)
            if (u[i] >= p->u_lim[i]) {
                lap->ax[i] = vlim_state(p, i, 0);
            }
        onset_merge(p, u, lap->ax, lap->limit);
    }
    /* outputs */
    double ds = st->ds;
    lap->v_min = INFINITY;
    lap->v_max = 0.0;
    for (size_t i = 0; i < N; ++i) {
        lap->v[i] = sqrt(u[i]);
        if (lap->v[i] >= p->opt.v_cap * (1.0 - 1e-9)) warn(lap, RBL_WARN_SPEED_CAP, i);
        lap->v_min = rbl_min(lap->v_min, lap->v[i]);
        lap->v_max = rbl_max(lap->v_max, lap->v[i]);
    }
    /* A and the active limit on the governing curve */
    for (size_t i = 0; i < N && p->opt.channels; ++i) {
        /* Level 0: A is algebraic on the governing curve: A_hi forward-limited, A_lo backward-limited, the
         * apex point on V_lim (§5.4); the active limit likewise */
        coef c;
        station_coef(st, i, &c);
        double V = sqrt(u[i]), lo, hi;
        rbl_limit lh, ll;
        int on_lim = u[i] >= p->u_lim[i] * (1.0 - 1e-9);
        int fwd = p->uf[i] <= p->ub[i];
        if (p->opt.jerk == RBL_JERK_NONE) {
            double A;
            if (on_lim)
                A = vlim_state(p, i, 0);
            else
                A = a_side(p, &c, V, fwd ? p->af[i] : p->ab[i], fwd ? 1 : -1, fwd ? &lh : &ll);
            lap->ax[i] = A;
            lap->limit[i] = on_lim ? p->lim_v[i] : (int)(fwd ? lh : ll);
        } else if (lap->limit[i] != RBL_LIMIT_JERK) {
            a_bounds(p, &c, V, lap->ax[i], &lo, &hi, &lh, &ll, NULL, NULL);
            lap->limit[i] = on_lim ? p->lim_v[i] : (int)(fwd ? lh : ll);
        }
    }
    /* time: exact for constant acceleration along the path, dt = 2 dsigma / (V_i + V_j) */
    lap->t[0] = 0.0;
    double sigma = 0.0;
    for (size_t i = 1; i < N; ++i) {
        double dsig = 0.5 * ds * (st->lambda[i - 1] + st->lambda[i]);
        lap->t[i] = lap->t[i - 1] + 2.0 * dsig / (lap->v[i - 1] + lap->v[i]);
        sigma += dsig;
    }
    if (st->closed) {
        double dsig = 0.5 * ds * (st->lambda[N - 1] + st->lambda[0]);
        lap->lap_time = lap->t[N - 1] + 2.0 * dsig / (lap->v[N - 1] + lap->v[0]);
        sigma += dsig;
    } else {
        lap->lap_time = lap->t[N - 1];
    }
    lap->distance = sigma;
    memcpy(p->lam_base, st->lambda, N * sizeof(double));
    p->base_valid = p->opt.jerk == RBL_JERK_NONE && p->opt.integrator == RBL_INTEGRATOR_GRID;
    if (!p->opt.channels) return RBL_OK;
    for (size_t i = 0; i < N; ++i) {
        coef c;
        station_coef(st, i, &c);
        double V = lap->v[i], uu = V * V, A = lap->ax[i];
        lap->ay[i] = uu * c.kg;
        lap->ax_tilde[i] = c.axa * A - c.gt - uu * c.axu;
        lap->ay_tilde[i] = uu * c.ayu + c.aya * A - c.gb;
        lap->g_tilde[i] = c.gnu + uu * c.kn + c.cax * A;
        rbl_vehicle_loads(p->veh, V, lap->g_tilde[i], lap->ax_tilde[i], lap->ay_tilde[i], &lap->n_front[i],
                          &lap->n_rear[i]);
        lap->lean[i] = atan2(lap->ay_tilde[i], lap->g_tilde[i]);
        int gear = 0;
        double rpm = 0.0;
        rbl_vehicle_engine_force(p->veh, V, &gear, &rpm);
        lap->gear[i] = gear;
        lap->rpm[i] = rpm;
        if (rbl_vehicle_get_def(p->veh)->kind == RBL_VEHICLE_GG_TABLE) {
            int cl = 0;
            double lo, hi;
            a_bounds(p, &c, V, A, &lo, &hi, NULL, NULL, NULL, &cl);
            if (cl) warn(lap, RBL_WARN_TABLE_CLAMP, i);
        }
    }
    for (size_t i = 0; i < N; ++i) {
        size_t ip = next_station(st, i), im = prev_station(st, i);
        double span = st->closed ? 2.0 * ds : (double)(ip - im) * ds;
        lap->jerk_x[i] = (lap->ax[ip] - lap->ax[im]) / span;
    }
    /* the lateral jerk (jerk_y held the merged u above; use scratch so the passes' curves stay intact for
     * rbl_profile_local_time) */
    double *jy = p->save_d;
    for (size_t i = 0; i < N; ++i) {
        size_t ip = next_station(st, i), im = prev_station(st, i);
        double span = st->closed ? 2.0 * ds : (double)(ip - im) * ds;
        jy[i] = (lap->ay[ip] - lap->ay[im]) / span;
    }
    memcpy(lap->jerk_y, jy, N * sizeof(double));
    for (size_t i = 0; i < N; ++i) {
        lap->violation[i] = 0;
        if (p->opt.jerk == RBL_JERK_NONE) continue;
        double xa, xd, jyl;
        rbl_vehicle_jerk(p->veh, lap->v[i], &xa, &xd, &jyl);
        /* longitudinal at Levels 1-2, lateral (the coupling's d ay/ds) at Level 2 */
        int lat = p->opt.jerk == RBL_JERK_FULL && fabs(lap->jerk_y[i]) > jyl * 1.05 + 1e-3;
        if (lap->jerk_x[i] < xd * 1.05 - 1e-3 || lap->jerk_x[i] > xa * 1.05 + 1e-3 || lat) {
            warn(lap, RBL_WARN_JERK, i);
            lap->violation[i] = 1;
        }
    }
    return RBL_OK;
}

/* ---- channels ---- */

static const rbl_channel_info channels[] = {
    {"s_m", "m", "", "spine arc length of the station"},
    {"distance_m", "m", "", "elapsed distance along the path (integral of lambda ds)"},
    {"t_s", "s", "", "time since the start line"},
    {"v_mps", "m/s", "", "speed"},
    {"v_lim_mps", "m/s", "", "cornering speed limit V_lim (incl. contact and jerk caps)"},
    {"ax_mps2", "m/s^2", "+ accelerating", "longitudinal acceleration dV/dt"},
    {"ay_mps2", "m/s^2", "+ left", "lateral acceleration V^2 kappa_g"},
    {"ax_tilde_mps2", "m/s^2", "+ forward", "apparent longitudinal acceleration (tyres + aero)"},
    {"ay_tilde_mps2", "m/s^2", "+ left", "apparent lateral acceleration"},
    {"g_tilde_mps2", "m/s^2", "+ into the road", "apparent vertical acceleration"},
    {"n_front_n", "N", "", "front vertical load"},
    {"n_rear_n", "N", "", "rear vertical load"},
    {"n_total_n", "N", "", "total vertical load m g~"},
    {"lean_rad", "rad", "+ leaning left", "lean relative to the road normal, atan(ay~/g~)"},
    {"radius_m", "m", "", "radius of curvature of the path in the road plane (1/|kappa_g|)"},
    {"gear", "-", "", "gear giving the engine force"},
    {"engine_rpm", "rpm", "", "engine speed in that gear"},
    {"n_m", "m", "+ left", "lateral offset of the path from the spine"},
    {"chi_rad", "rad", "+ left", "heading of the path relative to the spine tangent"},
    {"x_m", "m", "east", "world position"},
    {"y_m", "m", "north", "world position"},
    {"z_m", "m", "up", "world position"},
    {"limit", "-", "", "active limit code: 0 none, 1 grip, 2 engine, 3 wheelie, 4 stoppie, 5 jerk, 6 top speed, 7 contact"},
    {"jerk_x_pm", "1/s^2", "", "dA/ds, longitudinal jerk per metre of s"},
    {"jerk_y_pm", "1/s^2", "+ left", "d(ay)/ds, lateral jerk per metre of s"},
};

size_t rbl_channel_count(void) { return sizeof channels / sizeof channels[0]; }
const rbl_channel_info *rbl_channel(size_t k) { return k < rbl_channel_count() ? &channels[k] : NULL; }

#include "rbl_csv.h"

rbl_status rbl_lap_write_channels(const rbl_lap *lap, const rbl_path *path, const char *file, rbl_error *err) {
    const rbl_path_stations *st = rbl_path_get(path);
    size_t nc = rbl_channel_count();
    const char *names[32];
    for (size_t k = 0; k < nc; ++k) names[k] = channels[k].name;
    rbl_csv_writer w;
    rbl_status s = rbl_csv_writer_open(&w, file, names, nc, err);
    if (s) return s;
    for (size_t i = 0; i < lap->count; ++i) {
        double kg = st->kappa_g[i];
        double row[32] = {
            st->s[i],        st->sigma[i],      lap->t[i],         lap->v[i],      lap->v_lim[i],
            lap->ax[i],      -lap->ay[i],       lap->ax_tilde[i],  -lap->ay_tilde[i], lap->g_tilde[i],
            lap->n_front[i], lap->n_rear[i],    lap->n_front[i] + lap->n_rear[i], -lap->lean[i],
            fabs(kg) > 1e-9 ? 1.0 / fabs(kg) : 1e9, lap->gear[i], lap->rpm[i], -st->n[i], -st->chi[i],
            st->x[i],        st->y[i],          st->z[i],          (double)lap->limit[i], lap->jerk_x[i],
            -lap->jerk_y[i],
        };
        rbl_csv_writer_row(&w, row, 0);
    }
    return rbl_csv_writer_commit(&w, err);
}

/* ---- local re-evaluation (Level 0, grid) ----
 * After a full run, stations [first, first + count) of the path changed (rbl_path_update_range). The
 * forward pass is re-run from the station before the window with its stored state, the backward pass from
 * the station after it, each until it rejoins the stored curve (the same u at a station outside the window:
 * from there on the recursion is identical); the lap time changes only on the stations touched. The stored
 * curves are restored, so many windows can be tried against one baseline. */
static double seg_time(double ds, double la, double lb, double va, double vb) {
    return 2.0 * 0.5 * ds * (la + lb) / (va + vb);
}

double rbl_profile_local_time(rbl_profile *p, size_t first, size_t count) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    size_t N = st->count;
    if (!p->base_valid || !st->closed || count == 0 || count >= N) return NAN;
    double ds = st->ds;
    double *save_ulim = p->save_d, *save_u = p->save_d + N, *save_a = p->save_d + 2 * N;
    double *save_ub = p->save_d + 3 * N, *save_ab = p->save_d + 4 * N;
    double *save_vlo = p->save_d + 5 * N, *save_vhi = p->save_d + 6 * N;
    int *save_lim = p->save_i;
    /* new speed limits in the window */
    for (size_t k = 0; k < count; ++k) {
        size_t i = (first + k) % N;
        rbl_limit l;
        save_vlo[k] = p->a_vlo[i];
        save_vhi[k] = p->a_vhi[i];
        double V = speed_limit(p, i, &l, &p->a_vlo[i], &p->a_vhi[i]);
        save_ulim[k] = p->u_lim[i];
        save_lim[k] = p->lim_v[i];
        p->u_lim[i] = V * V;
        p->lim_v[i] = (int)l;
    }
    /* forward from first - 1, backward from first + count, each until it rejoins the stored curve */
    int *save_lf = p->save_i + N, *save_lb = p->save_i + 2 * N;
    size_t nf = rerun_curve(p, +1, (first + N - 1) % N, count, N - 1, 0, save_u, save_a, save_lf);
    size_t nb = rerun_curve(p, -1, (first + count) % N, count, N - 1, 0, save_ub, save_ab, save_lb);
    /* touched stations, unwrapped offsets from first: [lo, hi] */
    long lo = rbl_min(0.0, (double)count - (double)nb), hi = rbl_max((double)nf - 1.0, (double)count - 1.0);
    double T = p->lap.lap_time;
    for (long o = lo - 1; o <= hi; ++o) {
        size_t a = (size_t)((((long)first + o) % (long)N + (long)N) % (long)N), b = (a + 1) % N;
        double va_old = p->lap.v[a], vb_old = p->lap.v[b];
        double va = sqrt(rbl_min(p->uf[a], p->ub[a])), vb = sqrt(rbl_min(p->uf[b], p->ub[b]));
        T += seg_time(ds, st->lambda[a], st->lambda[b], va, vb) - seg_time(ds, p->lam_base[a], p->lam_base[b], va_old, vb_old);
    }
    /* restore */
    for (size_t k = 0; k < nf; ++k) {
        size_t j = (first + k) % N;
        p->uf[j] = save_u[k];
        p->af[j] = save_a[k];
        p->lim_f[j] = save_lf[k];
    }
    for (size_t k = 0; k < nb; ++k) {
        size_t j = (first + count + N - 1 - k) % N;
        p->ub[j] = save_ub[k];
        p->ab[j] = save_ab[k];
        p->lim_b[j] = save_lb[k];
    }
    for (size_t k = 0; k < count; ++k) {
        size_t i = (first + k) % N;
        p->u_lim[i] = save_ulim[k];
        p->lim_v[i] = save_lim[k];
        p->a_vlo[i] = save_vlo[k];
        p->a_vhi[i] = save_vhi[k];
    }
    return T;
}
