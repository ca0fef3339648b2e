/* The lap from a given speed at s = 0 (options.v_start >= 0; a standing start at 0), on open roads and closed
 * circuits alike: one lap from the line, not a flying lap.
 *
 * The flying profile (periodic on a closed circuit; on an open road the one that enters at V_lim) is an upper
 * bound on every lap. The launch adds one more forward curve: from (s = 0, v_start) with the acceleration
 * on the envelope's upper bound (a launch: the rider is on the throttle at the line; with A = 0 a jerk ramp
 * from rest would never get going, since t = integral ds / V diverges like log s). It runs below the
 * flying profile until it meets it, where the braking curve governs (a forward curve cannot cross another
 * forward curve of the same bounds); there, at Levels 1-2, a J_xd onset ramp joins it to the profile, and
 * from there on the lap is the flying one. Its value at s = L (a closed lap's end) is kept for the lap time.
 * The merges do not wrap across the line while the launch joins (p->launching). */
#include "rbl_profile_internal.h"

#include <math.h>

#include "rbl_math.h"

/* The launch curve from station 0 into p->ul, p->al, p->lim_l, with either integrator; on a closed path its
 * value one lap on (s = L) goes to *u_end and station 0 keeps the start. */
static rbl_status launch_curve(rbl_profile *p, double *u_end, rbl_error *err) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    size_t N = st->count, steps = st->closed ? N : N - 1;
    double u0 = rbl_min(p->opt.v_start * p->opt.v_start, p->u_lim[0]);
    coef c0;
    station_coef(st, 0, &c0);
    double a0 = prof_a_side(p, &c0, rbl_max(sqrt(u0), 1e-3), c0.gt, +1, NULL);
    rbl_status s = RBL_OK;
    if (p->opt.integrator != RBL_INTEGRATOR_CVODE) {
        p->ul[0] = u0;
        p->al[0] = a0;
        p->lim_l[0] = RBL_LIMIT_NONE;
        prof_grid_curve(p, +1, 0, steps, p->ul, p->al, p->lim_l);
    } else if (p->opt.jerk == RBL_JERK_NONE) {
        s = prof_cv_pass(p, +1, 0, u0, p->ul, steps, 0, err);
        /* Level 0: A is algebraic, the bound the curve follows (the channels take it from there) */
        for (size_t i = 0; i < N; ++i) {
            p->al[i] = a0;
            p->lim_l[i] = RBL_LIMIT_NONE;
        }
    } else {
        s = prof_cvj_pass(p, +1, 0, u0, a0, p->ul, p->al, p->lim_l, 0, steps, err);
    }
    if (s) return s;
    *u_end = st->closed ? p->ul[0] : NAN;
    p->ul[0] = u0;
    p->al[0] = a0;
    p->lim_l[0] = RBL_LIMIT_NONE;
    return RBL_OK;
}

rbl_status prof_launch(rbl_profile *p, double *u, rbl_error *err) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    size_t N = st->count;
    rbl_lap *lap = &p->lap;
    double u_end = NAN;
    rbl_status s = launch_curve(p, &u_end, err);
    if (s) return s;
    /* the lap's end at s = L: the slower of the launch curve there and the flying profile */
    if (st->closed) p->u_end = rbl_min(u_end, p->u_end);
    /* the launch curve wherever it is below the flying profile, up to where it meets it; at Level 0 the
     * forward curve takes its values too (the channels' A follows the governing curve) */
    size_t i = 0;
    for (; i < N && p->ul[i] < u[i]; ++i) {
        u[i] = p->ul[i];
        lap->ax[i] = p->al[i];
        lap->limit[i] = p->lim_l[i];
        if (p->opt.jerk == RBL_JERK_NONE) {
            p->uf[i] = p->ul[i];
            p->af[i] = p->al[i];
            p->lim_f[i] = p->lim_l[i];
        }
    }
    /* jerk Levels: brake onto the profile where the launch curve meets it, without wrapping at the line */
    if (p->opt.jerk != RBL_JERK_NONE && i > 0 && i < N) {
        p->launching = 1;
        int r = prof_onset_onto(p, i - 1, p->ul, p->al, u, lap->ax, lap->limit);
        p->launching = 0;
        if (r < 0) prof_warn(lap, RBL_WARN_ONSET, i - 1);
    }
    return RBL_OK;
}
