/* The gradient of the station-grid lap time (Level 0) with respect to the path: the adjoint of the passes,
 * for the racing-line optimiser (docs/model.md §5.8: gradients of the Level-0 profile, checked against finite
 * differences).
 *
 * The lap time of a run is T = sum over segments of ds (lambda_a + lambda_b) / (v_a + v_b) with v = sqrt(u),
 * u = min(u_F, u_B). Each curve is the recursion of grid_step (PEC on u = V^2): from station i to its
 * neighbour j in direction d,
 *   u_p = u_i + 2 d ds lambda_i A_i,   A_j = B_d(c_j, sqrt(u_p), A_i),   u_j = u_i + d ds (lambda_i A_i + lambda_j A_j)
 * unless u_j reaches the speed limit, where the curve restarts from (U(c_j), A_vlim(c_j)). The adjoint runs
 * each recursion backwards along the branches the run took, so it is the exact derivative of the computed
 * lap time wherever no branch switches (a curve meeting V_lim, the governing curve changing). The local
 * partials of the envelope B, the speed limit U and the restart state with respect to their inputs come
 * from central differences of those functions (the vehicle models are not differentiated by hand); the
 * coefficients c_j come from n, n', n'' at the station through rbl_path_station_coefs. */
#include "rbl_profile_internal.h"

#include <math.h>
#include <string.h>

#include "rbl_math.h"

/* central-difference steps on n (m), n' (-), n'' (1/m), and relative on V */
static const double step_p[3] = {1e-5, 1e-6, 1e-7};
static const double step_v = 1e-6;

/* the coefficients of station i with n, n', n'' moved by d[3] (kappa_g' kept: it is the neighbours') */
static void moved_coef(const rbl_profile *p, const rbl_path_stations *st, size_t i, const double d[3], coef *c) {
    rbl_path_coefs pc;
    rbl_path_station_coefs(p->path, i, st->n[i] + d[0], st->dn[i] + d[1], st->ddn[i] + d[2], &pc);
    c->kg = pc.kappa_g;
    c->dkg = st->dkappa_g[i];
    c->kn = pc.kappa_n;
    c->cax = pc.c_ax;
    c->gt = pc.g_t;
    c->gb = pc.g_b;
    c->gnu = pc.g_nu;
    c->lam = pc.lambda;
    c->zeta = pc.zeta;
    coef_no_cog(c);
}

/* The state A of a curve restarting on V_lim = sqrt(V2) at station i with coefficients c: prof_vlim_state
 * without its cache (the neighbours' speed limits as they are). */
static double vlim_state_at(const rbl_profile *p, const rbl_path_stations *st, size_t i, const coef *c, double V2,
                            int dir, double V_known, double lo_known, double hi_known) {
    double lo = lo_known, hi = hi_known, V = sqrt(V2);
    /* the bounds V_lim's search left at V_known are prof_apex_bounds' at V_known: kept where that is this V
     * (the same bits; sqrt(V^2) can differ from V in the last bit) and they were computed (not NaN) */
    if (isnan(lo) || isnan(hi) || memcmp(&V, &V_known, sizeof V) != 0) prof_apex_bounds(p, c, V, &lo, &hi, NULL);
    if (!(hi > lo + 1e-6 * (1.0 + fabs(lo)))) return 0.5 * (lo + hi);
    size_t ip = next_station(st, i), im = prev_station(st, i);
    double k = 1.0 / (2.0 * c->lam * st->ds);
    double left = im != i ? (V2 - p->u_lim[im]) * k : -INFINITY, right = ip != i ? (p->u_lim[ip] - V2) * k : INFINITY;
    if (left <= 0.0 && right >= 0.0) return rbl_clamp(0.0, lo, hi);
    if (dir != 0) return dir > 0 ? hi : lo;
    double slope = isfinite(left) && isfinite(right) ? 0.5 * (left + right) : (isfinite(left) ? left : right);
    return rbl_clamp(slope, lo, hi);
}

/* u_lim and the restart state at station i for coefficients c */
static void restart_at(const rbl_profile *p, const rbl_path_stations *st, size_t i, const coef *c, int dir, double *U,
                       double *A) {
    rbl_limit l;
    double lo, hi;
    double V = prof_speed_limit_coef(p, c, &l, &lo, &hi);
    *U = V * V;
    *A = vlim_state_at(p, st, i, c, *U, dir, V, lo, hi);
}

/* The adjoint (bu, ba) of a restart at station i onto n, n', n'' there (g[0..2][i]) and, through kappa_g' (the
 * lateral-jerk cap), onto kappa_g of its neighbours (bkg). */
static void restart_adjoint(const rbl_profile *p, const rbl_path_stations *st, size_t i, int dir, double bu,
                            double ba, double *const *g, double *bkg) {
    if (bu == 0.0 && ba == 0.0) return;
    for (int m = 0; m < 3; ++m) {
        double d[3] = {0, 0, 0}, Up, Ap, Um, Am;
        coef c;
        d[m] = step_p[m];
        moved_coef(p, st, i, d, &c);
        restart_at(p, st, i, &c, dir, &Up, &Ap);
        d[m] = -step_p[m];
        moved_coef(p, st, i, d, &c);
        restart_at(p, st, i, &c, dir, &Um, &Am);
        g[m][i] += (bu * (Up - Um) + ba * (Ap - Am)) / (2.0 * step_p[m]);
    }
    if (!(p->opt.lateral_cap || p->opt.jerk != RBL_JERK_NONE)) return;
    /* V_jy reads kappa_g' = (kappa_g[i+1] - kappa_g[i-1]) / (2 ds) */
    coef c;
    station_coef(st, i, &c);
    double h = 1e-9 + 1e-6 * fabs(c.dkg), Up, Ap, Um, Am;
    c.dkg += h;
    restart_at(p, st, i, &c, dir, &Up, &Ap);
    c.dkg -= 2.0 * h;
    restart_at(p, st, i, &c, dir, &Um, &Am);
    double bd = (bu * (Up - Um) + ba * (Ap - Am)) / (2.0 * h) / (2.0 * st->ds);
    bkg[next_station(st, i)] += bd;
    bkg[prev_station(st, i)] -= bd;
}

/* One sweep of a curve backwards from its adjoint (bu, ba: in, overwritten) at every station; u, a the stored
 * curve, starting at i0 from (u_init, a_init). Adds to g (g[0..2]: n, n', n'' of every station), blam
 * (lambda) and bkg (kappa_g); returns the adjoint of the initial state in *bu_init, *ba_init. */
static void curve_sweep(const rbl_profile *p, int dir, size_t i0, double u_init, double a_init, const double *u,
                        const double *a, double *bu, double *ba, double *const *g, double *blam, double *bkg,
                        double *bu_init, double *ba_init) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    size_t N = st->count;
    double ds = st->ds;
    *bu_init = *ba_init = 0.0;
    /* the steps backwards: step k goes from i (k - 1 stations after i0) to j */
    size_t j = i0;
    for (size_t k = N; k >= 1; --k) {
        size_t i = dir > 0 ? prev_station(st, j) : next_station(st, j);
        int first = k == 1;
        double ui = first ? u_init : u[i], Ai = first ? a_init : a[i];
        double bj_u = bu[j], bj_a = ba[j];
        if (bj_u != 0.0 || bj_a != 0.0) {
            if (u[j] >= p->u_lim[j]) {
                /* a restart on V_lim: the curve forgets where it came from */
                restart_adjoint(p, st, j, dir, bj_u, bj_a, g, bkg);
            } else {
                coef cj;
                station_coef(st, j, &cj);
                double lam_i = st->lambda[i], lam_j = cj.lam;
                double up = ui + dir * 2.0 * ds * lam_i * Ai, Vp = sqrt(rbl_max(up, 1e-6));
                double Aj = a[j];
                /* the envelope's partials: speed, guess, and n, n', n'' of station j */
                double hv = step_v * Vp, hg = 1e-6 * (1.0 + fabs(Ai));
                double dBdV = (prof_a_side(p, &cj, Vp + hv, Ai, dir, NULL) - prof_a_side(p, &cj, Vp - hv, Ai, dir, NULL)) /
                              (2.0 * hv);
                double dBdg = (prof_a_side(p, &cj, Vp, Ai + hg, dir, NULL) - prof_a_side(p, &cj, Vp, Ai - hg, dir, NULL)) /
                              (2.0 * hg);
                /* adjoints through u_j = u_i + d ds (lam_i A_i + lam_j A_j) and A_j = B(c_j, sqrt(u_p), A_i) */
                double bA = bj_a + bj_u * dir * ds * lam_j;
                double bup = up > 1e-6 ? bA * dBdV / (2.0 * Vp) : 0.0;
                double dbu = bj_u + bup;
                double dba = bj_u * dir * ds * lam_i + bup * dir * 2.0 * ds * lam_i + bA * dBdg;
                blam[i] += bj_u * dir * ds * Ai + bup * dir * 2.0 * ds * Ai;
                blam[j] += bj_u * dir * ds * Aj;
                for (int m = 0; m < 3 && bA != 0.0; ++m) {
                    double d[3] = {0, 0, 0};
                    coef c;
                    d[m] = step_p[m];
                    moved_coef(p, st, j, d, &c);
                    double Bp = prof_a_side(p, &c, Vp, Ai, dir, NULL);
                    d[m] = -step_p[m];
                    moved_coef(p, st, j, d, &c);
                    double Bm = prof_a_side(p, &c, Vp, Ai, dir, NULL);
                    g[m][j] += bA * (Bp - Bm) / (2.0 * step_p[m]);
                }
                if (first) {
                    *bu_init += dbu;
                    *ba_init += dba;
                } else {
                    bu[i] += dbu;
                    ba[i] += dba;
                }
            }
        }
        j = i;
    }
}

/* One curve backwards. It started at i0 on V_lim (u_lim there and its restart state), unless its arrival there
 * was slower: then the run repeated the pass from the arrival state until it was periodic, and the start is
 * the arrival, so the adjoint of the start feeds back into the arrival's, sweep after sweep (a contraction:
 * six sweeps, as the run's repeats). */
static void curve_adjoint(const rbl_profile *p, int dir, size_t i0, const double *u, const double *a, double *bu,
                          double *ba, double *const *g, double *blam, double *bkg) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    size_t N = st->count;
    int periodic = u[i0] < p->u_lim[i0] * (1.0 - 1e-12);
    double u_init = periodic ? u[i0] : p->u_lim[i0];
    double a_init = periodic ? a[i0] : prof_vlim_state((rbl_profile *)p, i0, 0);
    double bu_init, ba_init;
    memset(ba, 0, N * sizeof *ba);
    curve_sweep(p, dir, i0, u_init, a_init, u, a, bu, ba, g, blam, bkg, &bu_init, &ba_init);
    if (!periodic) {
        restart_adjoint(p, st, i0, 0, bu_init, ba_init, g, bkg);
        return;
    }
    for (int sweep = 0; sweep < 6 && (bu_init != 0.0 || ba_init != 0.0); ++sweep) {
        memset(bu, 0, N * sizeof *bu);
        memset(ba, 0, N * sizeof *ba);
        bu[i0] = bu_init;
        ba[i0] = ba_init;
        curve_sweep(p, dir, i0, u_init, a_init, u, a, bu, ba, g, blam, bkg, &bu_init, &ba_init);
    }
}

rbl_status rbl_profile_gradient(rbl_profile *p, double *g_n, double *g_dn, double *g_ddn, rbl_error *err) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    size_t N = st->count;
    if (!p->base_valid || !st->closed || st->cog)
        return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1,
                             "a Level-0 run on the station grid of a closed path without the CoG-height terms",
                             "no such run to differentiate");
    double ds = st->ds;
    const double *v = p->lap.v;
    /* scratch: the profile's save block (free after a run): bu_f, bu_b, ba, blam, bkg, g (3 N) */
    double *buf = p->save_d, *bub = buf + N, *ba = bub + N, *blam = ba + N, *bkg = blam + N;
    double *const G[3] = {g_n, g_dn, g_ddn};
    memset(buf, 0, 5 * N * sizeof *buf);
    for (int m = 0; m < 3; ++m) memset(G[m], 0, N * sizeof *G[m]);
    /* T and its direct partials: dT/dv of both ends of every segment, dT/dlambda */
    for (size_t a = 0; a < N; ++a) {
        size_t b = next_station(st, a);
        double vs = v[a] + v[b], w = ds * (st->lambda[a] + st->lambda[b]);
        double dv = -w / (vs * vs);
        blam[a] += ds / vs;
        blam[b] += ds / vs;
        /* u = min(u_F, u_B): the governing curve gets dT/du = dT/dv / (2 v) */
        double *ta = p->uf[a] <= p->ub[a] ? buf : bub, *tb = p->uf[b] <= p->ub[b] ? buf : bub;
        ta[a] += dv / (2.0 * v[a]);
        tb[b] += dv / (2.0 * v[b]);
    }
    /* the start station of both curves: the slowest V_lim (as speed_limits chose it) */
    size_t imin = 0;
    for (size_t i = 0; i < N; ++i)
        if (p->u_lim[i] < p->u_lim[imin]) imin = i;
    curve_adjoint(p, +1, imin, p->uf, p->af, buf, ba, G, blam, bkg);
    curve_adjoint(p, -1, imin, p->ub, p->ab, bub, ba, G, blam, bkg);
    /* lambda and kappa_g of every station onto its n, n', n'' */
    for (size_t i = 0; i < N; ++i) {
        if (blam[i] == 0.0 && bkg[i] == 0.0) continue;
        for (int m = 0; m < 3; ++m) {
            double d[3] = {0, 0, 0};
            rbl_path_coefs cp, cm;
            d[m] = step_p[m];
            rbl_path_station_coefs(p->path, i, st->n[i] + d[0], st->dn[i] + d[1], st->ddn[i] + d[2], &cp);
            d[m] = -step_p[m];
            rbl_path_station_coefs(p->path, i, st->n[i] + d[0], st->dn[i] + d[1], st->ddn[i] + d[2], &cm);
            G[m][i] += (blam[i] * (cp.lambda - cm.lambda) + bkg[i] * (cp.kappa_g - cm.kappa_g)) /
                                    (2.0 * step_p[m]);
        }
    }
    return RBL_OK;
}
