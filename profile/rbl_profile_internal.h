/* profile/: the speed profile's workspace and the functions its files share (not installed).
 *
 * The inner stage is split by responsibility:
 *   rbl_profile_bounds.c    the bounds on A at (s, V) and the speed limit V_lim (docs/model.md §3.5, §5.1)
 *   rbl_profile_grid.c      the station-grid curves and the optimiser's local re-evaluation
 *   rbl_profile_cvode.c     the CVODE curves: Level 0 on u = V^2, Levels 1-2 on (u, A) in two modes (§5.5-5.6)
 *   rbl_profile_merge.c     the jerk-limited joins of the curves: braking onsets and apex exits (§5.5)
 *   rbl_profile_launch.c    the lap from a given speed at s = 0 (a standing start), joined to the flying profile
 *   rbl_profile_channels.c  the output channels, their dictionary and the CSV writer
 *   rbl_profile_adjoint.c   the gradient of the grid lap time with respect to the path (the optimiser's)
 *   rbl_profile.c           the workspace and the lap: speed limits, passes, merge, outputs */
#ifndef RBL_PROFILE_INTERNAL_H
#define RBL_PROFILE_INTERNAL_H

#include <math.h>
#include <stdint.h>
#include <string.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_nonlinearsolver.h>

#include "rbl_profile.h"

/* functions shared between the module's files are not exported from the shared library */
#if defined(__GNUC__)
#define PROF_HIDDEN __attribute__((visibility("hidden")))
#else
#define PROF_HIDDEN
#endif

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
    double *ul, *al;       /* the launch curve from s = 0 at v_start (rbl_profile_launch.c) */
    int *lim_l;
    int launching;         /* 1 while the launch stage joins its curve: the merges do not wrap at the line */
    double u_end;          /* u at s = L, the end of a closed lap (the flying lap: u at station 0) */
    double *lam_base;      /* lambda of the last full run (local re-evaluation) */
    double *save_d;        /* scratch: saved values of a local re-evaluation */
    int *save_i;
    int base_valid;
    double *block;
    int *iblock;
    /* Design: the coefficients of every station, gathered from the path's arrays once at the start of a run
     * (coefs_live while it runs): the passes, merges and channels read a station's coefficients several times
     * per run (about seven times at Level 0, at every step of a braking ramp at Levels 1-2), and each gather
     * was 13 loads and stores. Outside a run (local re-evaluations, the gradient) the path is read, since the
     * caller may have changed it since. */
    coef *coefs;
    int coefs_live;
    /* Design: V_lim of a station depends only on its coefficients, the vehicle and the options' speed-limit
     * class (vlim_class), so a run keeps the speed limit (u_lim, lim_v, lap.v_lim, a_vlo, a_vhi) of every
     * station whose gathered coefficients are bit for bit those of the run that computed it: the optimiser runs
     * each line at its Level and at Level 0 with the lateral-jerk cap (the same V_lim), and its local
     * re-evaluations leave most stations as they were. vlim_same[i] = 1 where station i kept its coefficients at
     * this run's gather; vlim_key the class they were computed for (-1: none, e.g. after a failed run). */
    int *vlim_same;
    int vlim_key;
    const rbl_vehicle *vlim_veh;
    double vlim_cap;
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
    char cv_msg[240];        /* the last message CVODE reported through its error handler ("" none this run): the
                              * library never prints, so it goes into the run's error detail instead */
};

/* ---- small inline helpers (hot paths) ---- */

/* The apparent-acceleration coefficients without the CoG-height terms (ax~ = A - gt, ay~ = u kg - gb). */
static inline void coef_no_cog(coef *c) {
    c->ayu = c->kg;
    c->aya = c->axu = 0.0;
    c->axa = 1.0;
}

static inline void station_coef(const rbl_path_stations *st, size_t i, coef *c) {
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

/* The coefficients of station i: the run's gathered copy while it runs, else gathered into tmp. */
static inline const coef *prof_coef(const rbl_profile *p, const rbl_path_stations *st, size_t i, coef *tmp) {
    if (p->coefs_live) return p->coefs + i;
    station_coef(st, i, tmp);
    return tmp;
}

/* The options' class of V_lim (prof_speed_limit_coef and the bounds it asks): the lateral-jerk cap V_jy (Levels
 * 1-2 or the Level-0 cap) and Level 2's coupling; the integrator, tolerance, start speed and channels do not
 * enter it. */
static inline int vlim_class(const rbl_profile_options *o) {
    return o->jerk == RBL_JERK_FULL ? 2 : (o->jerk != RBL_JERK_NONE || o->lateral_cap ? 1 : 0);
}
/* 1 where the speed limits stored in the workspace were computed for the current vehicle and options */
static inline int vlim_reusable(const rbl_profile *p) {
    return p->vlim_key == vlim_class(&p->opt) && p->vlim_veh == p->veh && p->vlim_cap == p->opt.v_cap;
}

/* the next and previous station (closed: periodic; open: held at the ends), without integer division */
static inline size_t next_station(const rbl_path_stations *st, size_t i) {
    return i + 1 < st->count ? i + 1 : (st->closed ? 0 : i);
}
static inline size_t prev_station(const rbl_path_stations *st, size_t i) {
    return i > 0 ? i - 1 : (st->closed ? st->count - 1 : i);
}

/* count a warning at station i (each station once per run), remembering the lowest station and the worst
 * value (sense +1: larger is worse, -1: smaller is worse, 0: no value, the first station stands for it) */
static inline void prof_warn_at(rbl_lap *lap, rbl_warning w, size_t i, double value, int sense) {
    long k = (long)i;
    int first = lap->warning_count[w]++ == 0;
    if (first || k < lap->warning_first[w]) lap->warning_first[w] = k;
    if (sense == 0) {
        if (first || k < lap->warning_worst[w]) lap->warning_worst[w] = k;
        return;
    }
    if (first || sense * (value - lap->warning_value[w]) > 0.0) {
        lap->warning_worst[w] = k;
        lap->warning_value[w] = value;
    }
}
static inline void prof_warn(rbl_lap *lap, rbl_warning w, size_t i) { prof_warn_at(lap, w, i, NAN, 0); }

/* A re-run curve has rejoined the stored one when its u (and, where A is a state, its A) equal the stored
 * values: from there on the recursion is the same. */
static inline int rejoined(double u, double u_old, double A, double a_old, int match_a) {
    return fabs(u - u_old) <= 1e-10 * u && (!match_a || fabs(A - a_old) <= 1e-9);
}

/* ---- rbl_profile_bounds.c ---- */

/* linear interpolation of the coefficients at arc length s (unwrapped on a closed path) */
PROF_HIDDEN void prof_interp_coef(const rbl_path_stations *st, double s, coef *c);
/* the same by cubic Hermite (Catmull-Rom) interpolation, C1 across the stations (Level-0 CVODE curves) */
PROF_HIDDEN void prof_interp_coef_smooth(const rbl_path_stations *st, double s, coef *c);
/* the bounds on A at (c, V) (lo or hi may be NULL), their active limits, feasibility and table clamping */
PROF_HIDDEN void prof_a_bounds(const rbl_profile *p, const coef *c, double V, double guess, double *lo, double *hi,
                               rbl_limit *lhi, rbl_limit *llo, int *feasible, int *clamped);
/* the bound a curve of direction dir follows: A_hi forward, A_lo backward */
PROF_HIDDEN double prof_a_side_general(const rbl_profile *p, const coef *c, double V, double guess, int dir,
                                       rbl_limit *lim);
/* 1 where A enters neither g~ nor ay~ and ax~ = A - g_t (no CoG-height terms): the envelope's bounds are then one
 * evaluation each, A = b + g_t, which the fast paths compute directly */
static inline int coef_plain(const coef *c) {
    /* on the bit patterns (the same test as c_ax == 0, ay_a == 0, ax_u == 0, ax_a == 1: shifted left, the
     * patterns of +0 and -0 are 0 and a NaN's is not), in half the instructions of four double compares */
    uint64_t cax, aya, axu, axa;
    memcpy(&cax, &c->cax, 8);
    memcpy(&aya, &c->aya, 8);
    memcpy(&axu, &c->axu, 8);
    memcpy(&axa, &c->axa, 8);
    return ((cax | aya | axu) << 1) == 0 && axa == 0x3ff0000000000000ull;
}
/* 1 where A enters g~ (the ẇ term, c_ax) but not ay~, and ax~ = A - g_t (no CoG-height terms): a 3D road's
 * stations with the ẇ term, where env_bounds iterates twice on one side (the same bit tests as coef_plain) */
static inline int coef_wdot_only(const coef *c) {
    uint64_t aya, axu, axa;
    memcpy(&aya, &c->aya, 8);
    memcpy(&axu, &c->axu, 8);
    memcpy(&axa, &c->axa, 8);
    return ((aya | axu) << 1) == 0 && axa == 0x3ff0000000000000ull;
}
static inline double prof_a_side(const rbl_profile *p, const coef *c, double V, double guess, int dir, rbl_limit *lim) {
    if (p->opt.jerk != RBL_JERK_FULL && !coef_plain(c) && coef_wdot_only(c)) {
        /* env_bounds' two iterations of one side on such a station (the common case of a 3D road: every pass
         * step, re-run and adjoint partial), without its bookkeeping and the calls around it; the same
         * expressions, so the same numbers */
        double u = V * V;
        double ay = u * c->ayu - c->gb, A = guess;
        for (int it = 0; it < 2; ++it)
            A = rbl_vehicle_ax_bound(p->veh, dir > 0 ? 1 : -1, V, c->gnu + u * c->kn + c->cax * A, ay + c->aya * A, lim,
                                     NULL, NULL) +
                c->gt;
        return A;
    }
    if (p->opt.jerk != RBL_JERK_FULL && coef_plain(c)) {
        /* env_bounds' one iteration without its bookkeeping (about a third of an evaluation; the passes and the
         * channels evaluate one side about three times per station), inline in the passes: the same
         * expressions, so the same numbers */
        double u = V * V;
        double ay = u * c->ayu - c->gb;
        double b = rbl_vehicle_ax_bound(p->veh, dir > 0 ? 1 : -1, V, c->gnu + u * c->kn + c->cax * guess,
                                        ay + c->aya * guess, lim, NULL, NULL);
        return b + c->gt;
    }
    return prof_a_side_general(p, c, V, guess, dir, lim);
}
/* the apex (coasting) acceleration at V, the middle of the envelope there, with both bounds */
PROF_HIDDEN double prof_apex_bounds(const rbl_profile *p, const coef *c, double V, double *lo, double *hi,
                                    int *feasible);
PROF_HIDDEN double prof_apex_a(const rbl_profile *p, const coef *c, double V, int *feasible);
/* V_lim at station i, its limit, and the bounds on A there when they were computed (else NaN) */
PROF_HIDDEN double prof_speed_limit(rbl_profile *p, size_t i, rbl_limit *lim, double *lo_out, double *hi_out);
/* the same at given coefficients */
PROF_HIDDEN double prof_speed_limit_coef(const rbl_profile *p, const coef *c, rbl_limit *lim, double *lo_out,
                                         double *hi_out);
/* the state A of a curve on V_lim at station i (dir +1 forward, -1 backward, 0 the profile's own) */
PROF_HIDDEN double prof_vlim_state(rbl_profile *p, size_t i, int dir);

/* ---- rbl_profile_grid.c ---- */

PROF_HIDDEN void prof_grid_pass(rbl_profile *p, int dir, size_t i0, double u0, double a0, double *u_out,
                                double *a_out, int *lim_out);
/* a curve from the state already stored at station i0, over steps stations (wrapping on a closed path) */
PROF_HIDDEN void prof_grid_curve(rbl_profile *p, int dir, size_t i0, size_t steps, double *u_out, double *a_out,
                                 int *lim_out);
PROF_HIDDEN void prof_grid_pass_both(rbl_profile *p, size_t f0, double uf0, double af0, size_t b0, double ub0,
                                     double ab0);
PROF_HIDDEN size_t prof_rerun_curve(rbl_profile *p, int dir, size_t i0, size_t min_steps, size_t max_steps,
                                    int match_a, double *su, double *sa, int *sl);

/* ---- rbl_profile_cvode.c ---- */

/* create the two CVODE instances (and the SUNDIALS context); 0 on success */
PROF_HIDDEN int prof_cv_setup(rbl_profile *p);
PROF_HIDDEN void prof_cv_free(rbl_profile *p);
PROF_HIDDEN void prof_cv_set_tolerance(rbl_profile *p, double rtol);
/* a CVODE failure (flag) at s as RBL_ERR_NUMERIC, with CVODE's own message when it gave one */
PROF_HIDDEN rbl_status prof_cv_fail(rbl_profile *p, rbl_error *err, const char *call, int flag, double s);
/* one Level-0 curve from station i0 (steps stations, 0: the whole lap or road); with rejoin, a re-run that stops
 * where it reaches V_lim at a station where the curve stored in u_out is on it too */
PROF_HIDDEN rbl_status prof_cv_pass(rbl_profile *p, int dir, size_t i0, double u0, double *u_out, size_t steps,
                                    int rejoin, rbl_error *err);
/* re-run a grid curve from a new start state at i0 until its state equals the stored one exactly (from there on
 * the recursion is the same) */
PROF_HIDDEN void prof_grid_repeat(rbl_profile *p, int dir, size_t i0, double u0, double a0, double *u_out,
                                  double *a_out, int *lim_out);
/* one (u, A) curve of Levels 1-2 from station i0 (steps stations, 0: the whole lap or road; rejoin: until it
 * meets the curve stored in u_out, a_out) */
PROF_HIDDEN rbl_status prof_cvj_pass(rbl_profile *p, int dir, size_t i0, double u0, double a0, double *u_out,
                                     double *a_out, int *lim_out, int rejoin, size_t steps, rbl_error *err);

/* ---- rbl_profile_merge.c ---- */

PROF_HIDDEN void prof_onset_merge(rbl_profile *p, double *u, double *a, int *lim);
/* splice a J_xd onset ramp from the curve (su, sa), which crosses the profile (u, a) between stations c and
 * c + 1, onto the profile; the return value of onset_splice (1 spliced, 0 a milder kink kept, -1 none) */
PROF_HIDDEN int prof_onset_onto(rbl_profile *p, size_t c, const double *su, const double *sa, double *u, double *a,
                                int *lim);

/* ---- rbl_profile_launch.c ---- */

/* the lap from v_start at s = 0 (options.v_start >= 0): its curve spliced into the merged profile u, A */
PROF_HIDDEN rbl_status prof_launch(rbl_profile *p, double *u, rbl_error *err);
/* 1 where the profile is periodic across the line (a flying lap on a closed path) */
static inline int prof_periodic(const rbl_profile *p) {
    return rbl_path_get(p->path)->closed && p->opt.v_start < 0.0;
}
PROF_HIDDEN rbl_status prof_exit_merge(rbl_profile *p, rbl_error *err);

/* ---- rbl_profile_channels.c ---- */

/* the channels of the lap from its speeds and accelerations: apparent accelerations, loads, lean, gear,
 * jerks, and the jerk violations they show */
PROF_HIDDEN void prof_fill_channels(rbl_profile *p);

#endif
