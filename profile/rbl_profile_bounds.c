/* The bounds on A at (s, V) and the speed limit V_lim of the inner stage (docs/model.md §3.5, §5.1). */
#include "rbl_profile_internal.h"

#include <math.h>

#include "rbl_math.h"

/* Linear interpolation of the coefficients at arc length s (unwrapped on a closed path). */
void prof_interp_coef(const rbl_path_stations *st, double s, coef *c) {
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

/* Cubic Hermite (Catmull-Rom) interpolation of the coefficients at arc length s: through the station values
 * with the central-difference slopes there (one-sided at an open path's ends), so C1 across the stations.
 * The Level-0 CVODE curves use it: with the linear interpolant the right-hand side kinks at every station and
 * CVODE's Adams steps shrink to a fraction of a station there. */
void prof_interp_coef_smooth(const rbl_path_stations *st, double s, coef *c) {
    size_t N = st->count;
    double x = s / st->ds, fl = floor(x), f = x - fl;
    long i = (long)fl;
    size_t a, b, am, bp;
    if (st->closed) {
        a = (size_t)(((i % (long)N) + (long)N) % (long)N);
        b = a + 1 < N ? a + 1 : 0;
        am = a > 0 ? a - 1 : N - 1;
        bp = b + 1 < N ? b + 1 : 0;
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
        am = a > 0 ? a - 1 : a;
        bp = b + 1 < N ? b + 1 : b;
    }
    coef cam, ca, cb, cbp;
    station_coef(st, am, &cam);
    station_coef(st, a, &ca);
    station_coef(st, b, &cb);
    station_coef(st, bp, &cbp);
    /* Hermite basis on [0, 1] with slopes per station step (halved central differences; one-sided at ends) */
    double f2 = f * f, f3 = f2 * f;
    double h00 = 2.0 * f3 - 3.0 * f2 + 1.0, h10 = f3 - 2.0 * f2 + f, h01 = -2.0 * f3 + 3.0 * f2, h11 = f3 - f2;
    double wa = am == a ? 1.0 : 0.5, wb = bp == b ? 1.0 : 0.5;
    const double *pm = &cam.kg, *pa = &ca.kg, *pb = &cb.kg, *pp = &cbp.kg;
    double *pc = &c->kg;
    for (int k = 0; k < (st->cog ? 13 : 9); ++k) {
        double ma = wa * (pb[k] - pm[k]), mb = wb * (pp[k] - pa[k]);
        pc[k] = h00 * pa[k] + h10 * ma + h01 * pb[k] + h11 * mb;
    }
    if (!st->cog) coef_no_cog(c);
}

/* The envelope's bounds on A at (coefficients, V) (lo or hi may be NULL): the vehicle's bounds on ax~ with a
 * short fixed-point iteration for the A inside g~ (the ẇ term) and ay~ (the CoG-height terms), from guess;
 * their active limits, feasibility and table clamping. */
static inline void env_bounds(const rbl_profile *p, const coef *c, double V, double guess, double *lo, double *hi,
                              rbl_limit *lhi, rbl_limit *llo, int *feasible, int *clamped) {
    if (coef_plain(c)) {
        /* one evaluation, A = b + g_t: the general code's numbers and flags without its bookkeeping */
        double u = V * V, ay = u * c->ayu - c->gb;
        double g = c->gnu + u * c->kn + c->cax * guess, y = ay + c->aya * guess;
        if (hi && lo) {
            double bl, bh;
            rbl_vehicle_ax_range(p->veh, V, g, y, &bl, &bh, llo, lhi, feasible, clamped);
            *hi = bh + c->gt;
            *lo = bl + c->gt;
        } else if (hi) {
            *hi = rbl_vehicle_ax_bound(p->veh, 1, V, g, y, lhi, feasible, clamped) + c->gt;
        } else if (lo) {
            int f1 = 1, c1 = 0;
            *lo = rbl_vehicle_ax_bound(p->veh, -1, V, g, y, llo, &f1, &c1) + c->gt;
            *feasible = f1 != 0;
            *clamped = c1 != 0;
        } else {
            *feasible = 1;
            *clamped = 0;
        }
        return;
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
    if (hi && lo && iters == 1) {
        /* both sides at the same state (no A inside g~ or ay~ to iterate on): one evaluation, the same numbers */
        double bh, bl;
        rbl_limit l0 = RBL_LIMIT_NONE;
        rbl_vehicle_ax_range(p->veh, V, c->gnu + u * c->kn + c->cax * guess, ay + c->aya * guess, &bl, &bh, &l0, &l1,
                             &feas, &cl);
        if (lhi) *lhi = l1;
        if (llo) *llo = l0;
        *hi = cog ? (bh + ax_off) * ax_inv : bh + c->gt;
        *lo = cog ? (bl + ax_off) * ax_inv : bl + c->gt;
        *feasible = feas;
        *clamped = cl;
        return;
    }
    if (hi) {
        for (int it = 0; it < iters; ++it) {
            double b = rbl_vehicle_ax_bound(p->veh, 1, V, c->gnu + u * c->kn + c->cax * ah, ay + c->aya * ah, &l1, &f1, &c1);
            ah = cog ? (b + ax_off) * ax_inv : b + c->gt;
        }
        if (lhi) *lhi = l1;
        feas = f1;
        cl = c1;
        *hi = ah;
    }
    if (lo) {
        for (int it = 0; it < iters; ++it) {
            double b = rbl_vehicle_ax_bound(p->veh, -1, V, c->gnu + u * c->kn + c->cax * al, ay + c->aya * al, &l1, &f1, &c1);
            al = cog ? (b + ax_off) * ax_inv : b + c->gt;
        }
        if (llo) *llo = l1;
        feas = feas && f1;
        cl = cl || c1;
        *lo = al;
    }
    *feasible = feas;
    *clamped = cl;
}

/* Level 2's lateral-jerk coupling |2 kappa_g A/zeta + V^2 kappa_g'| <= J_y as a window [*jl, *jh] on A; 0 when
 * it is a pure speed condition (kappa_g = 0), with *ok saying whether it holds. */
static inline int coupling_window(const rbl_profile *p, const coef *c, double V, double *jl, double *jh, int *ok) {
    double jy, u = V * V;
    rbl_vehicle_jerk(p->veh, V, NULL, NULL, &jy);
    *ok = 1;
    if (fabs(c->kg) > 1e-9) {
        double x1 = c->zeta * (jy - u * c->dkg) / (2.0 * c->kg), x2 = c->zeta * (-jy - u * c->dkg) / (2.0 * c->kg);
        *jl = rbl_min(x1, x2);
        *jh = rbl_max(x1, x2);
        return 1;
    }
    *ok = !(u * fabs(c->dkg) > jy);
    return 0;
}

/* 1 where the envelope's bounds at one state are ordered, A_lo <= A_hi, by construction, so that A_lo alone
 * decides the coupling's clip where J_lo does not bind: the motorcycle (moto_sides keeps ax_max >= ax_min)
 * with both bounds from the same state (no A inside g~ or ay~ to iterate on) and A increasing in ax~. */
static inline int lo_alone_exact(const rbl_profile *p, const coef *c) {
    return c->cax == 0.0 && c->aya == 0.0 && c->axa > 0.0 &&
           rbl_vehicle_get_def(p->veh)->kind == RBL_VEHICLE_MOTORCYCLE;
}

/* The bounds on A at (coefficients, V), §5.1: the envelope through the apparent accelerations, plus at Level 2
 * the lateral-jerk coupling, clipped to the envelope where it cannot be met. */
void prof_a_bounds(const rbl_profile *p, const coef *c, double V, double guess, double *lo, double *hi,
                     rbl_limit *lhi, rbl_limit *llo, int *feasible, int *clamped) {
    /* lo or hi may be NULL when only the other bound is needed (the passes); feasibility needs both */
    double lo_s, hi_s;
    if (p->opt.jerk == RBL_JERK_FULL && !lo && hi && !feasible && !clamped) {
        /* A_hi alone: the envelope's A_lo is needed only where the coupling's upper side binds */
        int feas, cl, ok;
        double jl, jh;
        env_bounds(p, c, V, guess, NULL, hi, lhi, NULL, &feas, &cl);
        if (coupling_window(p, c, V, &jl, &jh, &ok) && jh < *hi) {
            env_bounds(p, c, V, guess, &lo_s, NULL, NULL, NULL, &feas, &cl);
            *hi = rbl_max(jh, lo_s);
            if (lhi) *lhi = RBL_LIMIT_JERK;
        }
        return;
    }
    if (p->opt.jerk == RBL_JERK_FULL && lo && !hi && !feasible && !clamped && lo_alone_exact(p, c)) {
        /* A_lo alone (the backward pass, the braking onsets): the envelope's A_hi is needed only where the
         * coupling's lower side binds, max(A_lo, J_lo) = J_lo. Elsewhere the result below is A_lo itself: its
         * last clip, A_lo <= A_hi', holds since A_hi' = max(J_hi, A_lo) or A_hi >= A_lo (the motorcycle's
         * sides are ordered at one state). The two one-sided evaluations give the numbers of the two-sided one. */
        int feas, cl, ok;
        double jl, jh;
        env_bounds(p, c, V, guess, lo, NULL, NULL, llo, &feas, &cl);
        if (coupling_window(p, c, V, &jl, &jh, &ok) && jl > *lo) {
            double env_lo = *lo, env_hi;
            env_bounds(p, c, V, guess, NULL, &env_hi, NULL, NULL, &feas, &cl);
            double ah = jh < env_hi ? rbl_max(jh, env_lo) : env_hi, al = rbl_min(jl, env_hi);
            if (llo) *llo = RBL_LIMIT_JERK;
            if (al > ah) al = ah;
            *lo = al;
        }
        return;
    }
    if (p->opt.jerk == RBL_JERK_FULL) {
        /* the lateral-jerk coupling is clipped to the envelope: it needs both bounds */
        if (!lo) lo = &lo_s;
        if (!hi) hi = &hi_s;
    }
    int feas, cl;
    env_bounds(p, c, V, guess, lo, hi, lhi, llo, &feas, &cl);
    if (p->opt.jerk == RBL_JERK_FULL) {
        double jl, jh, al = *lo, ah = *hi;
        int ok;
        if (coupling_window(p, c, V, &jl, &jh, &ok)) {
            /* where the coupling cannot be met (jh < al or jl > ah) the path is not jerk-feasible at V:
             * flag it and clip to the envelope, which is the hard physical limit (§5.5) */
            if (jh < al || jl > ah) feas = 0;
            double env_lo = al, env_hi = ah;
            if (jh < ah) {
                ah = rbl_max(jh, env_lo);
                if (lhi) *lhi = RBL_LIMIT_JERK;
            }
            if (jl > al) {
                al = rbl_min(jl, env_hi);
                if (llo) *llo = RBL_LIMIT_JERK;
            }
            if (al > ah) al = ah;
        } else if (!ok) {
            feas = 0;
        }
        *lo = al;
        *hi = ah;
    }
    if (feasible) *feasible = feas && (!hi || !lo || *lo <= *hi + 1e-12);
    if (clamped) *clamped = cl;
}

/* The bound a curve of direction dir follows: A_hi forward, A_lo backward. */
double prof_a_side_general(const rbl_profile *p, const coef *c, double V, double guess, int dir, rbl_limit *lim) {
    double A;
    if (p->opt.jerk != RBL_JERK_FULL) {
        /* without Level 2's coupling the bound is the envelope's own side (prof_a_bounds' path, inlined) */
        int feas, cl;
        env_bounds(p, c, V, guess, dir > 0 ? NULL : &A, dir > 0 ? &A : NULL, dir > 0 ? lim : NULL,
                   dir > 0 ? NULL : lim, &feas, &cl);
        return A;
    }
    if (dir > 0)
        prof_a_bounds(p, c, V, guess, NULL, &A, lim, NULL, NULL, NULL);
    else
        prof_a_bounds(p, c, V, guess, &A, NULL, NULL, lim, NULL, NULL);
    return A;
}

/* env_bounds' two sides on a station with the ẇ term alone (coef_wdot_only, not coef_plain: two iterations of
 * each side, A = b + g_t), without its bookkeeping: the same expressions, so the same numbers; returns its
 * feasibility (both sides' last evaluations). The V_lim check, its search and the curves' restarts on V_lim ask it
 * at most stations of a 3D road. */
static inline int wdot_bounds(const rbl_profile *p, const coef *c, double V, double guess, double *lo, double *hi) {
    double u = V * V, ay = u * c->ayu - c->gb, ah, al, bl, bh;
    int fh = 1, fl = 1;
    /* both sides' first iterations are at the same state (A = guess): one two-sided evaluation gives both
     * (rbl_vehicle_ax_range's sides are rbl_vehicle_ax_bound's numbers) */
    rbl_vehicle_ax_range(p->veh, V, c->gnu + u * c->kn + c->cax * guess, ay + c->aya * guess, &bl, &bh, NULL, NULL,
                         NULL, NULL);
    ah = bh + c->gt;
    al = bl + c->gt;
    ah = rbl_vehicle_ax_bound(p->veh, 1, V, c->gnu + u * c->kn + c->cax * ah, ay + c->aya * ah, NULL, &fh, NULL) + c->gt;
    al = rbl_vehicle_ax_bound(p->veh, -1, V, c->gnu + u * c->kn + c->cax * al, ay + c->aya * al, NULL, &fl, NULL) + c->gt;
    *hi = ah;
    *lo = al;
    return fh && fl;
}

/* The apex (coasting) acceleration A at speed V: the middle of the envelope at V_lim (the single point of
 * §7 item 10 for the motorcycle). */
static inline double apex_bounds_at(const rbl_profile *p, const coef *c, double V, double *lo, double *hi,
                                    int *feasible) {
    double guess = c->gt - rbl_vehicle_resistance(p->veh, V, c->gnu + V * V * c->kn);
    if (p->opt.jerk != RBL_JERK_FULL && coef_plain(c)) {
        /* prof_a_bounds' path through env_bounds' two-sided evaluation, without its bookkeeping (the curves ask
         * it at every station they reach V_lim at); the same expressions, so the same numbers */
        double u = V * V, ay = u * c->ayu - c->gb, bl, bh;
        int feas;
        rbl_vehicle_ax_range(p->veh, V, c->gnu + u * c->kn + c->cax * guess, ay + c->aya * guess, &bl, &bh, NULL, NULL,
                             &feas, NULL);
        *hi = bh + c->gt;
        *lo = bl + c->gt;
        if (feasible) *feasible = feas && *lo <= *hi + 1e-12;
        return 0.5 * (*lo + *hi);
    }
    if (p->opt.jerk != RBL_JERK_FULL && coef_wdot_only(c)) {
        int feas = wdot_bounds(p, c, V, guess, lo, hi);
        if (feasible) *feasible = feas && *lo <= *hi + 1e-12;
        return 0.5 * (*lo + *hi);
    }
    prof_a_bounds(p, c, V, guess, lo, hi, NULL, NULL, feasible, NULL);
    return 0.5 * (*lo + *hi);
}

double prof_apex_bounds(const rbl_profile *p, const coef *c, double V, double *lo, double *hi, int *feasible) {
    return apex_bounds_at(p, c, V, lo, hi, feasible);
}

double prof_apex_a(const rbl_profile *p, const coef *c, double V, int *feasible) {
    double lo, hi;
    return prof_apex_bounds(p, c, V, &lo, &hi, feasible);
}

/* The signed width of the interval of A at the coasting guess and speed V, min(A_hi, J_hi) - max(A_lo, J_lo)
 * with Level 2's coupling window J (none at Levels 0-1): >= 0 where the state is feasible, NAN where the
 * envelope itself is empty (over the grip limit, no contact), so not a measure of distance. */
static double apex_margin(const rbl_profile *p, const coef *c, double V) {
    double lo, hi, jl = -INFINITY, jh = INFINITY;
    int feas, cl, ok = 1;
    double guess = c->gt - rbl_vehicle_resistance(p->veh, V, c->gnu + V * V * c->kn);
    if (p->opt.jerk != RBL_JERK_FULL && !coef_plain(c) && coef_wdot_only(c))
        feas = wdot_bounds(p, c, V, guess, &lo, &hi);
    else
        env_bounds(p, c, V, guess, &lo, &hi, NULL, NULL, &feas, &cl);
    if (p->opt.jerk == RBL_JERK_FULL) coupling_window(p, c, V, &jl, &jh, &ok);
    if (!feas || !ok) return NAN;
    return rbl_min(hi, jh) - rbl_max(lo, jl);
}

/* The next point of an Illinois search on [a, b] with the margins ma >= 0 > mb at its ends: regula falsi where
 * both say something, else the midpoint; strictly inside, never closer than 1e-10 V to an end, so that the
 * bracket shrinks. */
static inline double illinois_point(double a, double b, double ma, double mb, double V) {
    double x = 0.5 * (a + b);
    if (isfinite(ma) && isfinite(mb) && ma >= 0.0 && mb < 0.0) x = a + (b - a) * ma / (ma - mb);
    return rbl_clamp(x, a + 1e-10 * V, b - 1e-10 * V);
}

/* The bracket after the margin mx at x: x becomes the feasible end a (returns 1) or the other end b; the end
 * that stays twice in a row has its margin halved (Illinois). */
static inline int illinois_update(double x, double mx, double *a, double *ma, double *b, double *mb, int *side) {
    if (isfinite(mx) && mx >= 0.0) {
        *a = x;
        *ma = mx;
        if (*side == +1) *mb *= 0.5;
        *side = +1;
        return 1;
    }
    *b = x;
    if (isfinite(mx)) *mb = mx;
    if (*side == -1) *ma *= 0.5;
    *side = -1;
    return 0;
}

/* The largest feasible speed below V (infeasible) to about 1e-9 V. The excess is usually tiny (the closed
 * form's fixed point in the ẇ coupling converges to about 1e-8), so narrow brackets are tried first: the
 * optimiser's local re-evaluations land here at one station in ten. Wider ones (Level 2's coupling, which
 * can lower V_lim by several per cent) are closed by regula falsi (Illinois) on the interval's signed width,
 * which is smooth across the root, falling back to bisection where the width says nothing: 5-8 evaluations
 * against the 17-24 of a bisection. */
static double feasible_below(const rbl_profile *p, const coef *c, double V) {
    static const double rel[4] = {1e-9, 1e-7, 1e-4, 1e-2};
    double a = 0.0, b = V;
    int feas = 0, t = 0;
    for (; t < 4; ++t) {
        double a_try = V * (1.0 - rel[t]);
        prof_apex_a(p, c, a_try, &feas);
        if (feas) {
            a = a_try;
            break;
        }
        b = a_try;
    }
    if (t == 0) return a;
    if (t == 1) {
        /* between 1e-9 and 1e-7 below: bisection to 1e-9 V */
        for (int it = 0; it < 7; ++it) {
            double mid = 0.5 * (a + b);
            prof_apex_a(p, c, mid, &feas);
            if (feas) a = mid;
            else b = mid;
        }
        return a;
    }
    /* Illinois on the signed width m (m(a) >= 0 > m(b)); a stays the feasible end */
    double ma = apex_margin(p, c, a), mb = apex_margin(p, c, b);
    int side = 0;
    for (int it = 0; it < 60 && b - a > 1e-9 * V; ++it) {
        double x = illinois_point(a, b, ma, mb, V);
        illinois_update(x, apex_margin(p, c, x), &a, &ma, &b, &mb, &side);
    }
    return a;
}

/* Without Level 2's coupling (the apex bounds are the envelope's own) the search keeps the bounds of every
 * speed it evaluates: apex_env gives prof_apex_bounds' bounds and feasibility at V with the envelope's own
 * feasibility in *env (apex_margin's), margin_of apex_margin's number from them, so that the search's margins at
 * its bracket's ends and the bounds at the speed it returns are not evaluated again (the same numbers). */
static inline int apex_env(const rbl_profile *p, const coef *c, double V, double *lo, double *hi, int *env) {
    double guess = c->gt - rbl_vehicle_resistance(p->veh, V, c->gnu + V * V * c->kn);
    int feas, cl;
    if (coef_plain(c)) {
        double u = V * V, ay = u * c->ayu - c->gb, bl, bh;
        rbl_vehicle_ax_range(p->veh, V, c->gnu + u * c->kn + c->cax * guess, ay + c->aya * guess, &bl, &bh, NULL, NULL,
                             &feas, NULL);
        *hi = bh + c->gt;
        *lo = bl + c->gt;
    } else if (coef_wdot_only(c)) {
        feas = wdot_bounds(p, c, V, guess, lo, hi);
    } else {
        env_bounds(p, c, V, guess, lo, hi, NULL, NULL, &feas, &cl);
    }
    *env = feas;
    return feas && *lo <= *hi + 1e-12;
}
static inline double margin_of(double lo, double hi, int env) {
    return env ? rbl_min(hi, INFINITY) - rbl_max(lo, -INFINITY) : NAN;
}

/* feasible_below without Level 2's coupling, with the bounds at the speed it returns in *lo_out, *hi_out */
static double feasible_below_env(const rbl_profile *p, const coef *c, double V, double *lo_out, double *hi_out) {
    static const double rel[4] = {1e-9, 1e-7, 1e-4, 1e-2};
    double a = 0.0, b = V, la = NAN, ha = NAN, lb = NAN, hb = NAN, l, h;
    int feas = 0, t = 0, ea = 0, eb = 0, e;
    for (; t < 4; ++t) {
        double a_try = V * (1.0 - rel[t]);
        feas = apex_env(p, c, a_try, &l, &h, &e);
        if (feas) {
            a = a_try;
            la = l;
            ha = h;
            ea = e;
            break;
        }
        b = a_try;
        lb = l;
        hb = h;
        eb = e;
    }
    int have = t < 4; /* (no speed tried was feasible: a = 0, not evaluated) */
    if (t == 1) {
        /* between 1e-9 and 1e-7 below: bisection to 1e-9 V */
        for (int it = 0; it < 7; ++it) {
            double mid = 0.5 * (a + b);
            if (apex_env(p, c, mid, &l, &h, &e)) {
                a = mid;
                la = l;
                ha = h;
            } else {
                b = mid;
            }
        }
    } else if (t > 1) {
        /* Illinois on the signed width m (m(a) >= 0 > m(b)); a stays the feasible end */
        double ma = have ? margin_of(la, ha, ea) : apex_margin(p, c, a), mb = margin_of(lb, hb, eb);
        int side = 0;
        for (int it = 0; it < 60 && b - a > 1e-9 * V; ++it) {
            double x = illinois_point(a, b, ma, mb, V);
            apex_env(p, c, x, &l, &h, &e);
            if (illinois_update(x, margin_of(l, h, e), &a, &ma, &b, &mb, &side)) {
                la = l;
                ha = h;
                have = 1;
            }
        }
    }
    if (have) {
        *lo_out = la;
        *hi_out = ha;
    } else {
        prof_apex_bounds(p, c, a, lo_out, hi_out, NULL);
    }
    return a;
}

/* V_lim at a station: the §3.5 closed form with g_nu corrected for the ẇ term at the apex acceleration,
 * iterated; Level 1 caps by V_jy; where the interval of A is empty there (tables, ẇ, Level 2's coupling),
 * the largest speed below it where it is not. The bounds at V_lim go to lo_out, hi_out when computed here. */
double prof_speed_limit(rbl_profile *p, size_t i, rbl_limit *lim, double *lo_out, double *hi_out) {
    coef tmp;
    return prof_speed_limit_coef(p, prof_coef(p, rbl_path_get(p->path), i, &tmp), lim, lo_out, hi_out);
}

double prof_speed_limit_coef(const rbl_profile *p, const coef *c, rbl_limit *lim, double *lo_out, double *hi_out) {
    double cap = p->opt.v_cap;
    double A = c->gt;
    double V = cap;
    rbl_limit l = RBL_LIMIT_NONE;
    /* (c is read in place: a copy of the coefficients station_coef has just stored field by field stalled on
     * the store forwarding of its wide loads, a third of this function's own time) */
    for (int it = 0, iters = c->cax != 0.0 ? 4 : 1; it < iters; ++it) {
        rbl_path_point pt = {c->ayu, c->kn, c->gb, c->gnu + c->cax * A};
        V = rbl_vehicle_speed_limit(p->veh, &pt, cap, &l);
        /* the coasting point at V, with the g~ it sees itself (rolling resistance, ẇ), for the next iteration */
        if (it + 1 < iters)
            A = (c->gt + V * V * c->axu - rbl_vehicle_resistance(p->veh, V, c->gnu + V * V * c->kn + c->cax * A)) /
                c->axa;
    }
    if (p->opt.jerk != RBL_JERK_NONE || p->opt.lateral_cap) {
        /* V_jy, the Level-1 cap (§5.5), solves f(V) = |kappa_g'| V^2 - J_y(V) = 0 with f increasing: where f(V) is
         * clearly negative at the grip limit, V_jy lies above it and the cap cannot bind (the closed form's
         * cubic, its Newton step and its feasible side are within 1e-12 of the root, far inside the 1e-6 margin:
         * the same V as solving it) */
        double jy, a = fabs(c->dkg);
        rbl_vehicle_jerk(p->veh, V, NULL, NULL, &jy);
        if (!(a * V * V <= jy * (1.0 - 1e-6))) {
            double vj = rbl_vehicle_lateral_jerk_speed(p->veh, a, cap);
            if (vj < V) {
                V = vj;
                l = RBL_LIMIT_JERK;
            }
        }
    }
    /* any kind of envelope: make sure the interval is non-empty at V (tables, Level 2, wdot); for the
     * motorcycle without the ẇ coupling and the lateral-jerk bound the closed form is exact */
    int feas = 1;
    int check = !coef_plain(c) || p->opt.jerk == RBL_JERK_FULL || rbl_vehicle_get_def(p->veh)->kind != RBL_VEHICLE_MOTORCYCLE;
    /* (1e-12 below the closed form: at V_lim the envelope is a single point, which round-off can miss); the
     * bounds at V_lim are kept for prof_vlim_state where they are computed here (else NaN: when needed) */
    if (check) V *= 1.0 - 1e-12;
    *lo_out = *hi_out = NAN;
    if (check) prof_apex_bounds(p, c, V, lo_out, hi_out, &feas);
    if (!feas && p->opt.jerk != RBL_JERK_FULL) {
        V = feasible_below_env(p, c, V, lo_out, hi_out);
    } else if (!feas) {
        V = feasible_below(p, c, V);
        prof_apex_bounds(p, c, V, lo_out, hi_out, NULL);
        l = RBL_LIMIT_JERK;
    }
    if (l == RBL_LIMIT_NONE) l = RBL_LIMIT_TOP_SPEED;
    *lim = l;
    return V;
}

/* The state A of a curve on V_lim at station i (dir +1 forward, -1 backward, 0 the profile's own).
 * Where V_lim is the envelope's own limit the envelope's bounds meet there and A is their single point (the
 * coasting point, §7 item 10). Where V_lim is a pure speed cap (V_jy at Level 1, the top speed) the
 * envelope is wide, and:
 *  - at a local minimum of V_lim (an apex) every curve passes tangentially, A = 0 (within the bounds),
 *    the one state that the braking and the accelerating curve share: the coasting point of docs/model.md §5.5
 *    would brake on the cap, and Level 1 would then lose to Level 2, whose own V_lim there is the
 *    envelope's single point;
 *  - elsewhere the profile rides V_lim with its central slope, while a forward curve keeps the most A the
 *    envelope allows and a backward curve the least, so that each stays an upper bound on the speeds
 *    reachable from its side (prof_exit_merge and prof_onset_merge then join them jerk-limited).
 * A fixed value on a cap, e.g. the middle of a wide envelope, would brake hard there and then leave the
 * cap on a slow jerk ramp. */
double prof_vlim_state(rbl_profile *p, size_t i, int dir) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    double V2 = p->u_lim[i];
    coef tmp;
    const coef *cp = NULL;
    if (isnan(p->a_vlo[i])) {
        cp = prof_coef(p, st, i, &tmp);
        /* (inline: the curves ask it at every station where they reach V_lim, ~60 % of a lap's stations) */
        apex_bounds_at(p, cp, sqrt(V2), &p->a_vlo[i], &p->a_vhi[i], NULL);
    }
    double lo = p->a_vlo[i], hi = p->a_vhi[i];
    /* at the jerk Levels, on the motorcycle's closed-form grip limit (no A inside g~ or ay~), the envelope is
     * exactly the coasting point (docs/model.md §7 item 10); evaluated at V_lim itself or 1e-12 below it (Level 2 checks
     * its coupling there) its two bounds differ by mu_x g sqrt(2e-12) ~ 1e-5 m/s^2 either side, so the apex
     * state, and every curve leaving it, differed between Levels 1 and 2 by that round-off (Sepang: Level 2
     * 1.6 us faster) */
    if (p->opt.jerk != RBL_JERK_NONE && p->lim_v[i] == RBL_LIMIT_GRIP && rbl_vehicle_get_def(p->veh)->kind == RBL_VEHICLE_MOTORCYCLE) {
        if (!cp) cp = prof_coef(p, st, i, &tmp);
        if (cp->cax == 0.0 && cp->aya == 0.0 && cp->axa == 1.0 && cp->axu == 0.0) {
            double V = sqrt(V2);
            return cp->gt - rbl_vehicle_resistance(p->veh, V, cp->gnu + V2 * cp->kn);
        }
    }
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
