/* The jerk-limited joins of the forward and backward curves: braking onsets and apex exits (docs/model.md §5.5). */
#include "rbl_profile_internal.h"

#include <math.h>

#include "rbl_math.h"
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
        if ((!st->closed || p->launching) && m + 1 >= N) return 0;
        size_t m1 = next_station(st, m);
        coef tmp;
        const coef *cm1 = prof_coef(p, st, m1, &tmp);
        double lam_m = st->lambda[m];
        double V = sqrt(rbl_max(uu, 1e-6)), jxd, lo, h = steps == 1 ? (1.0 - theta) * ds : ds;
        rbl_vehicle_jerk(p->veh, V, NULL, &jxd, NULL);
        double A1 = AA + jxd * h;
        double u1 = uu + h * (lam_m * AA + cm1->lam * A1);
        if (u1 <= 1e-6) return 0;
        lo = prof_a_side(p, cm1, sqrt(u1), A1, -1, NULL);
        int r2 = A1 <= lo;
        if (r2) {
            A1 = lo;
            u1 = uu + h * (lam_m * AA + cm1->lam * A1);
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

/* The onset `back` stations before c: the ramp's Phi there (0 if it never lands, else 1). */
static int onset_try(rbl_profile *p, size_t c, size_t back, const double *su, const double *sa, const double *tu,
                     const double *ta, int past_c, double *phi) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    size_t N = st->count, land;
    long ks = (long)c - (long)back;
    if ((!st->closed || p->launching) && ks < 0) return 0;
    size_t k = (size_t)(((ks % (long)N) + (long)N) % (long)N);
    return onset_ramp(p, k, 0.0, su, sa, tu, ta, past_c ? back + 1 : 1, 0, NULL, NULL, NULL, &land, phi) != 0;
}

/* Shoot for the latest onset station k <= c whose J_xd ramp from (su, sa) lands on the target (tu, ta) at
 * or below it (Phi <= 0; Phi increases with k), past c with past_c, and splice it into u, a. Returns 0 when
 * even an onset at c lands below the target (a kink milder than a full ramp: kept, and logged as a jerk
 * excess), 1 when spliced, -1 when no onset lands within 3000 stations. Phi is monotone in k, so the
 * latest onset is bracketed by doubling the distance back from c and then bisected (a dozen ramps instead of
 * one per station back). */
static int onset_splice(rbl_profile *p, size_t c, const double *su, const double *sa, const double *tu,
                        const double *ta, int past_c, double *u, double *a, int *lim) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    size_t N = st->count;
    enum { MAX_BACK = 3000 };
    double phi;
    int landed = onset_try(p, c, 0, su, sa, tu, ta, past_c, &phi);
    if (landed && phi <= 0.0) return 0;
    /* bracket: back_lo does not land at or below the target, back_hi does */
    size_t lo = 0, hi = 0;
    double phi_hi = NAN, phi_lo = landed ? phi : NAN; /* Phi at back_lo where it landed (above the target) */
    for (size_t b = 1; b < MAX_BACK; b = b * 2 < MAX_BACK ? b * 2 : MAX_BACK - 1) {
        double ph;
        int l = onset_try(p, c, b, su, sa, tu, ta, past_c, &ph);
        if (l && ph <= 0.0) {
            hi = b;
            phi_hi = ph;
            break;
        }
        lo = b;
        phi_lo = l ? ph : NAN;
        if (b == MAX_BACK - 1) break;
        long ks = (long)c - (long)b;
        if ((!st->closed || p->launching) && ks <= 0) break;
    }
    if (hi == 0) return -1;
    while (hi - lo > 1) {
        size_t mid = lo + (hi - lo) / 2;
        double ph;
        int l = onset_try(p, c, mid, su, sa, tu, ta, past_c, &ph);
        if (l && ph <= 0.0) {
            hi = mid;
            phi_hi = ph;
        } else {
            lo = mid;
            phi_lo = l ? ph : NAN;
        }
    }
    size_t back = hi, land;
    size_t k = (size_t)((((long)c - (long)back) % (long)N + (long)N) % (long)N), min_steps = past_c ? back + 1 : 1;
    /* Phi of the onset one station later (> 0), when it landed: back - 1 = back_lo, tried above */
    double phi_next = phi_lo;
    /* Phi(k) <= 0 < Phi(k + 1): the onset between the two stations where the ramp lands on the target
     * (Phi = 0, regula falsi on the fraction theta, Illinois), so that the profile has no step there */
    double t0 = 0.0, f0 = phi_hi, t1 = 1.0, f1 = phi_next, th = 0.0;
    if (isfinite(f1)) {
        int side = 0;
        for (int it = 0; it < 24; ++it) {
            double tm = (t0 * f1 - t1 * f0) / (f1 - f0), fm;
            size_t lm;
            if (!onset_ramp(p, k, tm, su, sa, tu, ta, min_steps, 0, NULL, NULL, NULL, &lm, &fm)) break;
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
            /* |Phi| in u: about 1e-6 m/s of V. Converged from above (Phi > 0 by less than that: the ramp lands
             * tangentially, a hair above the target), the root itself is the onset: keeping the last theta with
             * Phi <= 0 would keep theta = 0 when every iterate lands above, i.e. brake up to a station early and
             * leave the profile below the target with a step up onto it (Silverstone, Level 1: 0.046 m/s, and
             * Level 2 came out faster than Level 1) */
            if (fabs(fm) < 1e-8) {
                th = tm;
                break;
            }
            if (t1 - t0 < 1e-10) break;
        }
    }
    onset_ramp(p, k, th, su, sa, tu, ta, min_steps, 1, u, a, lim, &land, &phi);
    return 1;
}

int prof_onset_onto(rbl_profile *p, size_t c, const double *su, const double *sa, double *u, double *a, int *lim) {
    return onset_splice(p, c, su, sa, u, a, 1, u, a, lim);
}

/* Braking-onset merge at Level >= 1 (§5.5): where the forward curve F meets the braking curve B, the
 * deceleration must ramp down at J_xd. Shoot from F's state at an onset station k* (one-dimensional in k*);
 * Phi(k*) = V - V_B at the landing increases with k*; take the latest onset with Phi <= 0 and splice
 * F | ramp | B. */
void prof_onset_merge(rbl_profile *p, double *u, double *a, int *lim) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    size_t N = st->count;
    size_t limit_n = st->closed ? N : N - 1;
    for (size_t c = 0; c < limit_n; ++c) {
        size_t c1 = next_station(st, c);
        /* a switch from forward-limited to backward-limited */
        if (!(p->uf[c] < p->ub[c] && p->uf[c1] >= p->ub[c1])) continue;
        /* (a kink milder than a full ramp, r == 0, stays: the channels log it as a jerk excess) */
        int r = onset_splice(p, c, p->uf, p->af, p->ub, p->ab, 0, u, a, lim);
        if (r < 0) prof_warn(&p->lap, RBL_WARN_ONSET, c);
    }
    /* drops of A steeper than J_xd left on the merged profile (a curve that followed a bound falling faster
     * than the jerk allows, e.g. Level 2's lateral-jerk bound entering a corner): brake earlier, on a J_xd
     * ramp that lands on the profile itself */
    for (size_t c = 0; c < limit_n; ++c) {
        size_t c1 = next_station(st, c);
        /* (J_xd < 0: where A does not fall the test below holds whatever J_xd is, so it is not evaluated) */
        if (a[c1] >= a[c]) continue;
        double jxd;
        rbl_vehicle_jerk(p->veh, sqrt(rbl_max(u[c], 1e-6)), NULL, &jxd, NULL);
        if (a[c1] >= a[c] + 1.02 * jxd * st->ds - 1e-6) continue;
        onset_splice(p, c, u, a, u, a, 1, u, a, lim);
    }
}


/* Apex exits at Levels 1-2. Where the merged profile passes from the braking curve B to a forward curve F
 * below it, F's state there is not the vehicle's: F got there along its own history (e.g. it rode a
 * falling speed cap and left it decelerating), while the vehicle was on B, and the acceleration would drop
 * at the switch. Re-run F from B's state at the switch until it rejoins the stored F. From B's state F
 * stays at or above B until B's own start on V_lim, so the profile follows B to V_lim and leaves it with a
 * continuous acceleration. (At Level 0 A is algebraic and F >= B wherever they meet off V_lim.) */
rbl_status prof_exit_merge(rbl_profile *p, rbl_error *err) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    size_t N = st->count;
    size_t limit_n = st->closed ? N : N - 1;
    for (size_t c = 0; c < limit_n; ++c) {
        size_t c1 = next_station(st, c);
        if (!(p->ub[c] < p->uf[c] && p->uf[c1] < p->ub[c1] && p->af[c1] < p->ab[c] - 1e-3)) continue;
        if (p->opt.integrator == RBL_INTEGRATOR_CVODE) {
            rbl_status s = prof_cvj_pass(p, +1, c, p->ub[c], p->ab[c], p->uf, p->af, p->lim_f, 1, 0, err);
            if (s) return s;
            continue;
        }
        p->uf[c] = p->ub[c];
        p->af[c] = p->ab[c];
        p->lim_f[c] = p->lim_b[c];
        prof_rerun_curve(p, +1, c, 0, st->closed ? N : N - 1 - c, 1, NULL, NULL, NULL);
    }
    return RBL_OK;
}
