/* The CVODE curves of the inner stage: Level 0 on u = V^2, Levels 1-2 on (u, A) in two modes (docs/model.md §5.5-5.6). */
#include "rbl_profile_internal.h"

#include <cvode/cvode.h>
#include <math.h>
#include <stdio.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "rbl_math.h"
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
    prof_interp_coef_smooth(st, s, &c);
    NV_Ith_S(ydot, 0) = 2.0 * c.lam * prof_a_side(p, &c, V, c.gt, p->pass_dir, NULL);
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

/* CVODE's error handler: SUNDIALS would print "[CVODE ERROR] ..." on stderr, and the library never prints. The
 * message (errors and warnings alike, e.g. "t + h = t on the next step") is kept in the workspace; a failing
 * call then puts it into the run's error detail (prof_cv_fail). */
static void cv_error_handler(int code, const char *module, const char *function, char *msg, void *user) {
    rbl_profile *p = user;
    (void)code;
    snprintf(p->cv_msg, sizeof p->cv_msg, "%s %s: %s", module ? module : "CVODE", function ? function : "",
             msg ? msg : "");
}

rbl_status prof_cv_fail(rbl_profile *p, rbl_error *err, const char *call, int flag, double s) {
    if (p->cv_msg[0])
        return rbl_error_set(err, RBL_ERR_NUMERIC, NULL, -1, NULL, "%s failed (flag %d) at s = %.1f m (%s)", call, flag,
                             s, p->cv_msg);
    return rbl_error_set(err, RBL_ERR_NUMERIC, NULL, -1, NULL, "%s failed (flag %d) at s = %.1f m", call, flag, s);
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
    /* before anything else can fail: CVODE's messages go to the workspace, never to stderr */
    if (CVodeSetErrHandlerFn(*cv, cv_error_handler, p) != CV_SUCCESS) return -1;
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


/* One CVODE pass (dir +1 forward on A_hi, -1 backward on A_lo) from station i0 over the lap (closed) or
 * from one end (open), into u_out; the curve restarts at V_lim wherever V_lim rises (forward) or falls
 * (backward) faster than the envelope allows. */
rbl_status prof_cv_pass(rbl_profile *p, int dir, size_t i0, double u0, double *u_out, size_t steps, int rejoin,
                        rbl_error *err) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    size_t N = st->count;
    if (steps == 0) steps = st->closed ? N : (dir > 0 ? N - 1 - i0 : i0);
    double ds = st->ds;
    p->pass_dir = dir;
    double s0 = (double)i0 * ds;
    u_out[i0] = rbl_min(u0, p->u_lim[i0]);
    int riding = 0;
    NV_Ith_S(p->y, 0) = u_out[i0] * (1.0 - 1e-10);
    int rf = cv_reinit(p, p->cv, s0, p->y);
    if (rf != CV_SUCCESS) return prof_cv_fail(p, err, "CVodeReInit", rf, s0);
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
            double A = prof_a_side(p, &c, sqrt(p->u_lim[prev]), c.gt, dir, NULL);
            double du_env = 2.0 * ds * c.lam * (dir > 0 ? A : -A);
            if (p->u_lim[j] - p->u_lim[prev] > du_env) {
                NV_Ith_S(p->y, 0) = p->u_lim[prev] * (1.0 - 1e-10);
                rf = cv_reinit(p, p->cv, s_target - dir * ds, p->y);
                if (rf != CV_SUCCESS) return prof_cv_fail(p, err, "CVodeReInit", rf, s_target - dir * ds);
                riding = 0;
            } else {
                u_out[j] = p->u_lim[j];
                continue;
            }
        }
        sunrealtype tret;
        int flag = CVode(p->cv, s_target, p->y, &tret, CV_NORMAL); /* smooth coefficients: no stop at stations */
        if (flag == CV_ROOT_RETURN) {
            ++p->lap.cvode_roots;
            /* a re-run onto V_lim where the stored curve was on it too: from here on both are the same (the
             * state on V_lim is the station's alone), so the stored values stand */
            if (rejoin && u_out[j] == p->u_lim[j]) break;
            riding = 1;
            u_out[j] = p->u_lim[j];
            continue;
        }
        if (flag < 0) return prof_cv_fail(p, err, "CVODE", flag, tret);
        double u = NV_Ith_S(p->y, 0);
        if (u >= p->u_lim[j]) {
            if (rejoin && u_out[j] == p->u_lim[j]) break;
            riding = 1;
            u = p->u_lim[j];
        }
        if (u < 1e-6) u = 1e-6;
        u_out[j] = u;
    }
    cv_count_steps(p, p->cv);
    return RBL_OK;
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
    return prof_a_side(p, c, V, guess, p->pass_dir, lim);
}

static int cvj_rhs(sunrealtype s, N_Vector y, N_Vector ydot, void *user) {
    rbl_profile *p = user;
    double u = NV_Ith_S(y, 0), A = NV_Ith_S(y, 1);
    double V = sqrt(rbl_max(u, 1e-6));
    coef c;
    prof_interp_coef(rbl_path_get(p->path), s, &c);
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
    prof_interp_coef(st, s, &c);
    prof_interp_coef(st, s + dir * h, &c1);
    double du = 2.0 * c.lam * A_env * h * dir;
    double a1 = cvj_env(p, &c1, sqrt(rbl_max(u + du, 1e-6)), A_env, NULL);
    return (a1 - A_env) / (dir * h);
}

static int cvj_root(sunrealtype s, N_Vector y, sunrealtype *g, void *user) {
    rbl_profile *p = user;
    double u = NV_Ith_S(y, 0), A = NV_Ith_S(y, 1);
    double V = sqrt(rbl_max(u, 1e-6));
    coef c;
    prof_interp_coef(rbl_path_get(p->path), s, &c);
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


/* (re)start the curve at s in the mode its state calls for */
static rbl_status cvj_start(rbl_profile *p, double s, double u, double A, rbl_error *err) {
    coef c;
    prof_interp_coef(rbl_path_get(p->path), s, &c);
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
    int rf = cv_reinit(p, p->cv2, s, p->y2);
    if (rf != CV_SUCCESS) return prof_cv_fail(p, err, "CVodeReInit", rf, s);
    ++p->lap.cvode_roots;
    return RBL_OK;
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

/* Switch modes at a root of the mode function at s: ride the envelope from its value, or ramp from it. */
static rbl_status cvj_switch(rbl_profile *p, double s, int *events, rbl_error *err) {
    coef c;
    prof_interp_coef(rbl_path_get(p->path), s, &c);
    int dir = p->pass_dir;
    double u = NV_Ith_S(p->y2, 0);
    double env = cvj_env(p, &c, sqrt(rbl_max(u, 1e-6)), NV_Ith_S(p->y2, 1), NULL);
    int to_ride = p->jmode == CVJ_RAMP;
    if (to_ride) {
        /* the ramp met the bound: ride it only if it does not rise faster than the jerk allows (else the
         * RIDE root J_xa - dA_env/ds would start negative and never fire) */
        double jxa;
        rbl_vehicle_jerk(p->veh, sqrt(rbl_max(u, 1e-6)), &jxa, NULL, NULL);
        if (jxa - cvj_env_slope(p, s, u, env) < 1e-3 * jxa) to_ride = 0;
    }
    if (++*events > 50) to_ride = 1; /* chattering on a noisy envelope: ride it */
    p->jmode = to_ride ? CVJ_RIDE : CVJ_RAMP;
    NV_Ith_S(p->y2, 1) = to_ride ? env : env - dir * 1e-5;
    int rf = cv_reinit(p, p->cv2, s, p->y2);
    if (rf != CV_SUCCESS) return prof_cv_fail(p, err, "CVodeReInit", rf, s);
    ++p->lap.cvode_roots;
    return RBL_OK;
}

/* Integrate the (u, A) curve to the station at s_target (the coefficients kink at every station: CVODE stops
 * there), switching modes at every root; *on_vlim is set where the curve reaches V_lim. */
static rbl_status cvj_advance(rbl_profile *p, double s_target, int *on_vlim, rbl_error *err) {
    int events = 0;
    for (;;) {
        sunrealtype tret;
        CVodeSetStopTime(p->cv2, s_target);
        int flag = CVode(p->cv2, s_target, p->y2, &tret, CV_NORMAL);
        if (flag < 0) return prof_cv_fail(p, err, "CVODE", flag, tret);
        if (flag != CV_ROOT_RETURN) return RBL_OK;
        int info[2] = {0, 0};
        CVodeGetRootInfo(p->cv2, info);
        if (info[0] > 0 || (info[0] != 0 && NV_Ith_S(p->y2, 0) >= u_lim_at(p, tret))) {
            *on_vlim = 1;
            ++p->lap.cvode_roots;
            return RBL_OK;
        }
        if (info[1] != 0) {
            rbl_status s = cvj_switch(p, tret, &events, err);
            if (s) return s;
        }
    }
}

/* One (u, A) curve from station i0 over the lap (closed) or to the far end (open), or over steps stations
 * when steps > 0; with rejoin, only until it meets the curve stored in u_out, a_out (the exit re-runs of
 * prof_exit_merge). */
rbl_status prof_cvj_pass(rbl_profile *p, int dir, size_t i0, double u0, double a0, double *u_out, double *a_out,
                           int *lim_out, int rejoin, size_t steps, rbl_error *err) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    size_t N = st->count;
    if (steps == 0) steps = st->closed ? N : (dir > 0 ? N - 1 - i0 : i0);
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
    double a_last = a0; /* the curve's A at the previous station */
    for (size_t k = 1; k <= steps; ++k) {
        size_t prev = j;
        j = dir > 0 ? next_station(st, j) : prev_station(st, j);
        double s_target = s0 + dir * (double)k * ds;
        if (on_vlim) {
            /* leave V_lim where it rises faster than a curve from the apex state can follow */
            double A_ap = prof_vlim_state(p, prev, dir);
            if (p->u_lim[j] - p->u_lim[prev] > 2.0 * ds * st->lambda[prev] * dir * A_ap) {
                stt = cvj_start(p, s_target - dir * ds, p->u_lim[prev] * (1.0 - 1e-10), A_ap, err);
                if (stt) return stt;
                on_vlim = 0;
                a_last = A_ap;
            } else {
                a_last = prof_vlim_state(p, j, dir);
                if (store_state(u_out, a_out, lim_out, j, p->u_lim[j], a_last, p->lim_v[j], rejoin)) break;
                continue;
            }
        }
        double u_prev = NV_Ith_S(p->y2, 0);
        stt = cvj_advance(p, s_target, &on_vlim, err);
        if (stt) return stt;
        double u = NV_Ith_S(p->y2, 0);
        if (on_vlim || u >= p->u_lim[j]) {
            on_vlim = 1;
            a_last = prof_vlim_state(p, j, dir);
            if (store_state(u_out, a_out, lim_out, j, p->u_lim[j], a_last, p->lim_v[j], rejoin)) break;
            continue;
        }
        if (u < 1e-6) u = 1e-6;
        coef cj;
        station_coef(st, j, &cj);
        rbl_limit l = RBL_LIMIT_JERK;
        double A = NV_Ith_S(p->y2, 1);
        if (p->jmode == CVJ_RIDE) {
            A = cvj_env(p, &cj, sqrt(u), A, &l);
            /* the station's safety net: a ride whose bound rose faster than J_xa over the station (a root of
             * J_xa - dA_env/ds missed between steps, or a bound that jumps) is redone from the previous station
             * as a jerk ramp, as the station grid does */
            double jxa;
            rbl_vehicle_jerk(p->veh, sqrt(rbl_max(u_prev, 1e-6)), &jxa, NULL, NULL);
            if (dir * (A - a_last) > 1.02 * jxa * ds + 1e-9) {
                NV_Ith_S(p->y2, 0) = u_prev;
                NV_Ith_S(p->y2, 1) = a_last;
                p->jmode = CVJ_RAMP;
                int rf = cv_reinit(p, p->cv2, s_target - dir * ds, p->y2);
                if (rf != CV_SUCCESS) return prof_cv_fail(p, err, "CVodeReInit", rf, s_target - dir * ds);
                ++p->lap.cvode_roots;
                stt = cvj_advance(p, s_target, &on_vlim, err);
                if (stt) return stt;
                u = rbl_max(NV_Ith_S(p->y2, 0), 1e-6);
                if (on_vlim || u >= p->u_lim[j]) {
                    on_vlim = 1;
                    a_last = prof_vlim_state(p, j, dir);
                    if (store_state(u_out, a_out, lim_out, j, p->u_lim[j], a_last, p->lim_v[j], rejoin)) break;
                    continue;
                }
                l = RBL_LIMIT_JERK;
                A = p->jmode == CVJ_RIDE ? cvj_env(p, &cj, sqrt(u), NV_Ith_S(p->y2, 1), &l) : NV_Ith_S(p->y2, 1);
            }
        }
        a_last = A;
        if (store_state(u_out, a_out, lim_out, j, u, A, (int)l, rejoin)) break;
    }
    cv_count_steps(p, p->cv2);
    return RBL_OK;
}

/* ---- the workspace's CVODE instances ---- */

int prof_cv_setup(rbl_profile *p) {
    if (SUNContext_Create(NULL, &p->sun) != 0) return -1;
    if (cv_make(p, 1, cv_rhs, 1, cv_root, &p->cv, &p->y, &p->nls) != 0) return -1;
    return cv_make(p, 2, cvj_rhs, 2, cvj_root, &p->cv2, &p->y2, &p->nls2);
}

void prof_cv_free(rbl_profile *p) {
    if (p->cv) CVodeFree(&p->cv);
    if (p->cv2) CVodeFree(&p->cv2);
    if (p->nls2) SUNNonlinSolFree(p->nls2);
    if (p->y2) N_VDestroy(p->y2);
    if (p->nls) SUNNonlinSolFree(p->nls);
    if (p->y) N_VDestroy(p->y);
    if (p->sun) SUNContext_Free(&p->sun);
}

void prof_cv_set_tolerance(rbl_profile *p, double rtol) {
    CVodeSStolerances(p->cv, rtol, 1e-8);
    CVodeSStolerances(p->cv2, rtol, 1e-8);
}
