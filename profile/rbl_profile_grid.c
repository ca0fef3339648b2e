/* The station-grid curves (all Levels) and the optimiser's local re-evaluation (Level 0). */
#include "rbl_profile_internal.h"

#include <math.h>

#include "rbl_math.h"
/* ---- grid curves (all levels) ----
 * Heun on u = V^2 between stations: du/ds = 2 lambda A. At Level >= 1 A is a state: forward it may rise at
 * most J_xa ds per step; backward (brake release seen in reverse) likewise. */
/* One Heun step of a curve from station i to its neighbour j in direction dir. */
static inline void grid_step(rbl_profile *p, const rbl_path_stations *st, int dir, size_t i, size_t j, double *u_out,
                             double *a_out, int *lim_out) {
    double ds = st->ds;
    int jerk = p->opt.jerk != RBL_JERK_NONE;
    coef tmp;
    const coef *cj = prof_coef(p, st, j, &tmp);
    /* A at i: at Levels 1-2 the curve's state; at Level 0 the bound evaluated at the end of the previous
     * step (at its predicted speed; the apex point on V_lim): the predictor-corrector in PEC mode, second
     * order like Heun's PECE with one envelope evaluation per step instead of two */
    double ui = u_out[i];
    double Ai = a_out[i], Aj;
    rbl_limit lj;
    double uj;
    if (p->opt.integrator == RBL_INTEGRATOR_EXPLICIT) {
        /* explicit Euler in u with the bound at (i, u_i) */
        coef ci;
        station_coef(st, i, &ci);
        Ai = prof_a_side(p, &ci, sqrt(rbl_max(ui, 1e-6)), Ai, dir, &lj);
        Aj = Ai;
        uj = ui + dir * 2.0 * ds * st->lambda[i] * Ai;
    } else {
        /* predictor */
        double lam_i = st->lambda[i];
        double up = ui + dir * 2.0 * ds * lam_i * Ai;
        /* at Levels 1-2 A is a state, and the bound is taken at no more than V_lim: above it the envelope is empty
         * and Level 2's coupling collapses to the braking bound (where V_jy binds near a change of direction), so a
         * predictor overshooting V_lim made the curve brake hard for one station and then climb back at J_xa
         * (Road Atlanta, 2D centreline: 0.13 s slower than CVODE); the corrected step is clipped to V_lim anyway.
         * (Level 0 keeps the predictor itself: its A is algebraic, and the adjoint differentiates that step) */
        if (jerk && up > p->u_lim[j]) up = p->u_lim[j];
        Aj = prof_a_side(p, cj, sqrt(rbl_max(up, 1e-6)), Ai, dir, &lj);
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
        uj = ui + dir * ds * (lam_i * Ai + cj->lam * Aj);
    }
    if (uj >= p->u_lim[j]) {
        /* on V_lim the envelope is the single apex point (§7 item 10): the curve restarts from the
         * apex state (V_lim, A_apex) */
        uj = p->u_lim[j];
        lj = (rbl_limit)p->lim_v[j];
        Aj = prof_vlim_state(p, j, dir);
    }
    if (uj < 1e-6) uj = 1e-6;
    u_out[j] = uj;
    a_out[j] = Aj;
    lim_out[j] = (int)lj;
}


/* One curve (dir +1 forward on A_hi, -1 backward on A_lo) from station i0 over the lap (closed) or to the
 * far end (open). */
void prof_grid_pass(rbl_profile *p, int dir, size_t i0, double u0, double a0, double *u_out, double *a_out,
                      int *lim_out) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    u_out[i0] = rbl_min(u0, p->u_lim[i0]);
    a_out[i0] = a0;
    lim_out[i0] = p->lim_v[i0];
    prof_grid_curve(p, dir, i0, st->closed ? st->count : st->count - 1, u_out, a_out, lim_out);
}

void prof_grid_curve(rbl_profile *p, int dir, size_t i0, size_t steps, double *u_out, double *a_out, int *lim_out) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    for (size_t k = 1, i = i0; k <= steps; ++k) {
        size_t j = dir > 0 ? next_station(st, i) : prev_station(st, i);
        grid_step(p, st, dir, i, j, u_out, a_out, lim_out);
        i = j;
    }
}

void prof_grid_repeat(rbl_profile *p, int dir, size_t i0, double u0, double a0, double *u_out, double *a_out,
                      int *lim_out) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    size_t steps = st->closed ? st->count : st->count - 1;
    u_out[i0] = rbl_min(u0, p->u_lim[i0]);
    a_out[i0] = a0;
    lim_out[i0] = p->lim_v[i0];
    for (size_t k = 1, i = i0; k <= steps; ++k) {
        size_t j = dir > 0 ? next_station(st, i) : prev_station(st, i);
        double uo = u_out[j], ao = a_out[j];
        int lo = lim_out[j];
        grid_step(p, st, dir, i, j, u_out, a_out, lim_out);
        /* the step depends on the state at i only: from an equal state on, the stored curve stands */
        if (k < steps && u_out[j] == uo && a_out[j] == ao && lim_out[j] == lo) break;
        i = j;
    }
}

/* Both curves in one loop: they are independent, and each is a chain of dependent divisions and square
 * roots, so stepping them together lets the processor overlap the two chains (same numbers as two
 * prof_grid_pass calls). */
void prof_grid_pass_both(rbl_profile *p, size_t f0, double uf0, double af0, size_t b0, double ub0, double ab0) {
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

/* Re-run the stored curve of direction dir from station i0 with the same steps as the full run (grid_step),
 * for at most max_steps, until, after more than min_steps, it rejoins the stored curve (match_a: A as well).
 * The overwritten states go to su, sa, sl when they are given; returns how many stations changed. */
size_t prof_rerun_curve(rbl_profile *p, int dir, size_t i0, size_t min_steps, size_t max_steps, int match_a,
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
    /* new speed limits in the window (a station whose coefficients the change left as the baseline's keeps its
     * V_lim: the baseline's coefficients are the run's gathered copy) */
    int reuse = vlim_reusable(p);
    for (size_t k = 0; k < count; ++k) {
        size_t i = (first + k) % N;
        rbl_limit l;
        save_vlo[k] = p->a_vlo[i];
        save_vhi[k] = p->a_vhi[i];
        save_ulim[k] = p->u_lim[i];
        save_lim[k] = p->lim_v[i];
        coef c;
        station_coef(st, i, &c);
        if (reuse && memcmp(&c, &p->coefs[i], sizeof c) == 0) continue;
        double V = prof_speed_limit_coef(p, &c, &l, &p->a_vlo[i], &p->a_vhi[i]);
        p->u_lim[i] = V * V;
        p->lim_v[i] = (int)l;
    }
    /* forward from first - 1, backward from first + count, each until it rejoins the stored curve */
    int *save_lf = p->save_i + N, *save_lb = p->save_i + 2 * N;
    size_t nf = prof_rerun_curve(p, +1, (first + N - 1) % N, count, N - 1, 0, save_u, save_a, save_lf);
    size_t nb = prof_rerun_curve(p, -1, (first + count) % N, count, N - 1, 0, save_ub, save_ab, save_lb);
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
