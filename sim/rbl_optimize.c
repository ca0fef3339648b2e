/* Racing-line optimisation (docs/model.md §5.8): the entry point and its stages: set-up, the starts, the
 * footprint bounds, the boundary check after the descent, the result (rbl_optimize_internal.h lists the
 * other files). */
#include "rbl_optimize.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_fcl.h"
#include "rbl_math.h"
#include "rbl_optimize_internal.h"
#include "rbl_sparse.h"
#include "rbl_time.h"

/* m: a given line farther than this from its fit by the finest stage's spline is not one of its lines */
#define RBL_SPLINE_GAP 1e-5

rbl_optimize_options rbl_optimize_options_default(void) {
    rbl_optimize_options o;
    memset(&o, 0, sizeof o);
    o.knot_spacing = 12.0;
    o.adaptive_knots = 0;
    o.margin = -1.0;
    o.init = RBL_INIT_MINCURV;
    o.max_iterations = 200;
    o.tolerance = 1e-5;
    o.fd_step = 0.05;
    o.jerk = RBL_JERK_NONE;
    o.mincurv_passes = 4;
    o.momentum = 0.6;
    o.hessian_every = 5;
    o.degree = 0;
    o.clearance = 0.05;
    o.coarse_to_fine = 2;
    o.lbfgs_memory = 10;
    o.gradient = RBL_GRADIENT_ADJOINT;
    o.coarse_step = 4.0;
    return o;
}

/* a stage message to the caller, when it listens */
static void say(const opt_work *w, const char *fmt, ...) {
    if (!w->o.message) return;
    char text[200];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    w->o.message(w->o.progress_ctx, text);
}

void opt_apply_line(opt_work *w) {
    const rbl_path_stations *st = rbl_path_get(w->path);
    for (size_t i = 0; i < w->N; ++i) rbl_line_eval(&w->line, st, i, &w->n[i], &w->dn[i], &w->ddn[i]);
    rbl_path_set_offsets(w->path, w->n, w->dn, w->ddn);
    ++w->line_gen;
}

/* A full lap at level; the Level-0 baselines of the local differences carry the lateral-jerk speed cap
 * when the objective is a jerk Level (w->cap): the longitudinal jerk changes the time of every transition
 * much the same whatever the line, the lateral-jerk cap is what the line's shape decides. */
static rbl_status lap_run(opt_work *w, rbl_jerk_level level, int channels, rbl_integrator integ, double *T,
                          rbl_error *err) {
    rbl_profile_options po = rbl_profile_options_default();
    po.jerk = level;
    po.lateral_cap = level == RBL_JERK_NONE && w->cap;
    po.channels = channels;
    po.integrator = integ;
    rbl_profile_set_options(w->prof, &po);
    rbl_status st = rbl_profile_run(w->prof, err);
    ++w->laps;
    if (!st) *T = rbl_profile_lap(w->prof)->lap_time;
    /* the workspace now holds this lap (the cache of opt_lap_time: grid laps without channels only) */
    w->lap_valid = !st && !channels && integ == RBL_INTEGRATOR_GRID;
    w->lap_gen = w->line_gen;
    w->lap_level = (int)level;
    w->lap_cap = po.lateral_cap;
    w->lap_T = st ? 0.0 : *T;
    return st;
}

void opt_swap_workspace(opt_work *w) {
    rbl_profile *p = w->prof;
    w->prof = w->spare;
    w->spare = p;
    unsigned long g = w->lap_gen;
    w->lap_gen = w->spare_gen;
    w->spare_gen = g;
    int v = w->lap_valid, l = w->lap_level, c = w->lap_cap;
    w->lap_valid = w->spare_valid;
    w->lap_level = w->spare_level;
    w->lap_cap = w->spare_cap;
    w->spare_valid = v;
    w->spare_level = l;
    w->spare_cap = c;
    double T = w->lap_T;
    w->lap_T = w->spare_T;
    w->spare_T = T;
}

/* A grid lap at level; where the workspace already holds that lap of the current line (the line search's
 * last trial, which the next iteration's baseline asks for again), its time without re-running it: the run
 * is deterministic, so the workspace is the one a re-run would leave. */
rbl_status opt_lap_time(opt_work *w, rbl_jerk_level level, double *T, rbl_error *err) {
    if (w->lap_valid && w->lap_gen == w->line_gen && w->lap_level == (int)level &&
        w->lap_cap == (level == RBL_JERK_NONE && w->cap)) {
        *T = w->lap_T;
        return RBL_OK;
    }
    return lap_run(w, level, 0, RBL_INTEGRATOR_GRID, T, err);
}

/* ---- footprint bounds ---- */

/* How far the body box reaches across the road toward side (+1 right) from the contact point at station
 * i, the clearance model of the boundary check (sim/rbl_boundary.c): the box, centred half its height
 * above the contact point, is turned by the heading chi and leaned by the lean plus the banking phi about
 * the path tangent, so its extent toward a wall is H max(side sin(lean + phi), 0) cos chi (the top leaning
 * toward it) + W/2 cos(lean + phi) cos chi + L/2 |sin chi|. */
static double reach(const opt_work *w, const rbl_path_stations *st, double lean, size_t i, int side) {
    double tilt = lean + st->phi[i], c = cos(st->chi[i]);
    return w->body[2] * rbl_max(side * sin(tilt), 0.0) * c + 0.5 * w->body[1] * fabs(cos(tilt)) * c +
           0.5 * w->body[0] * fabs(sin(st->chi[i]));
}

/* The lean of the current lap at station i: atan(ay~/g~) (cars do not lean). */
static double lean_at(const opt_work *w, const rbl_path_stations *st, const rbl_lap *lap, size_t i) {
    if (!w->leans) return 0.0;
    double V = lap->v[i], u = V * V, A = lap->ax[i];
    double ayt = u * (st->cog ? st->ay_u[i] : st->kappa_g[i]) + (st->cog ? st->ay_a[i] * A : 0.0) - st->g_b[i];
    double gt = st->g_nu[i] + u * st->kappa_n[i] + st->c_ax[i] * A;
    return atan2(ayt, gt);
}

/* Each constraint point's band: inside each edge by the larger of the margin and the body's reach toward
 * it (over the stations within a quarter spacing, at the current lap's lean) plus the clearance, plus what
 * a failed boundary check added there. */
double opt_update_bounds(opt_work *w) {
    const rbl_path_stations *st = rbl_path_get(w->path);
    const rbl_lap *lap = rbl_profile_lap(w->prof);
    long half = (long)ceil(0.5 * w->line.spacing / (double)w->cons_per / st->ds), N = (long)w->N;
    double worst = 0.0;
    for (size_t p = 0; p < w->cons_count; ++p) {
        line_constraint *k = &w->cons[p];
        double rl = 0.0, rr = 0.0;
        for (long d = -half; d <= half; ++d) {
            size_t i = (size_t)((((long)k->station + d) % N + N) % N);
            double lean = lean_at(w, st, lap, i);
            rl = rbl_max(rl, reach(w, st, lean, i, -1));
            rr = rbl_max(rr, reach(w, st, lean, i, +1));
        }
        double ml = rbl_max(w->margin, rl + w->o.clearance) + w->tight[2 * p];
        double mr = rbl_max(w->margin, rr + w->o.clearance) + w->tight[2 * p + 1];
        double lo = -(k->w_left - ml), hi = k->w_right - mr;
        if (lo > hi) lo = hi = 0.5 * (lo + hi); /* narrower than the body: its middle */
        k->lo = lo;
        k->hi = hi;
        double v = line_constraint_value(&w->line, k);
        worst = rbl_max(worst, rbl_max(v - hi, lo - v));
    }
    /* the minimum-curvature QP boxes the control points with the bounds at their peaks */
    for (size_t j = 0; j < w->line.knot_count; ++j) {
        w->line.lo[j] = w->cons[(size_t)w->cons_per * j].lo;
        w->line.hi[j] = w->cons[(size_t)w->cons_per * j].hi;
    }
    return worst;
}

/* The band from the margin alone (before any lap); an error where the road is narrower than twice it. */
static rbl_status margin_bounds(opt_work *w, rbl_error *err) {
    for (size_t p = 0; p < w->cons_count; ++p) {
        line_constraint *k = &w->cons[p];
        k->lo = -(k->w_left - w->margin);
        k->hi = k->w_right - w->margin;
        if (k->lo > k->hi)
            return rbl_error_set(err, RBL_ERR_INFEASIBLE, NULL, -1, "a track wider than twice the margin",
                                 "the track is narrower than 2 x %.2f m near s = %.0f m", w->margin, k->s);
    }
    for (size_t j = 0; j < w->line.knot_count; ++j) {
        w->line.lo[j] = w->cons[(size_t)w->cons_per * j].lo;
        w->line.hi[j] = w->cons[(size_t)w->cons_per * j].hi;
    }
    return RBL_OK;
}

/* Bring the current line inside the band at its own lean: lap, bounds from its lean, projection, a few
 * times (the lean moves little with the line); *T is the lap time at the objective's Level after. */
static rbl_status settle(opt_work *w, double *T, rbl_error *err) {
    line_project(&w->line, w->cons, w->cons_count);
    opt_apply_line(w);
    for (int pass = 0; pass < 4; ++pass) {
        rbl_status stt = opt_lap_time(w, w->o.jerk, T, err);
        if (stt) return stt;
        if (opt_update_bounds(w) <= 1e-6) return RBL_OK;
        line_project(&w->line, w->cons, w->cons_count);
        opt_apply_line(w);
    }
    return opt_lap_time(w, w->o.jerk, T, err);
}

/* ---- the boundary check ---- */

/* A lap at the objective's Level with its channels (for the lean) by integ; where CVODE fails (a noisy
 * road), the station grid instead, with a warning. */
static rbl_status checked_lap(opt_work *w, rbl_integrator integ, rbl_optimize_result *res, rbl_error *err) {
    double T;
    rbl_status stt = lap_run(w, w->o.jerk, 1, integ, &T, err);
    if (stt && integ == RBL_INTEGRATOR_CVODE) {
        snprintf(res->warning, sizeof res->warning, "CVODE failed in the boundary check (%.90s); checked on the "
                 "station grid", err ? err->what : "");
        say(w, "warning: %s", res->warning);
        stt = lap_run(w, w->o.jerk, 1, RBL_INTEGRATOR_GRID, &T, err);
    }
    return stt;
}

/* The FCL check of the current line at its lean. */
static rbl_status check_line(opt_work *w, rbl_integrator integ, rbl_boundary_report *br, rbl_optimize_result *res,
                             rbl_error *err) {
    rbl_status stt = checked_lap(w, integ, res, err);
    if (stt) return stt;
    if (!w->walls) {
        rbl_status ld = rbl_fcl_require(err); /* the plugin, with its reason when it will not load */
        if (ld) return ld;
        w->walls = rbl_boundary_walls_create(w->road, w->path);
        w->walls_own = 1;
    }
    if (!w->walls) return rbl_error_set(err, RBL_ERR_INTERNAL, NULL, -1, NULL, "cannot build the FCL wall meshes");
    return rbl_boundary_check_walls(w->walls, w->road, w->path, rbl_profile_lap(w->prof), w->veh, br, err);
}

/* Where the body touched a wall (the band missed it: between constraint points, or a lean that moved),
 * tighten the constraint points within two spacings of each interval by the deficit there (at least 5 cm,
 * more every round). */
static void tighten(opt_work *w, const rbl_boundary_report *br, int round) {
    const rbl_path_stations *st = rbl_path_get(w->path);
    const rbl_lap *lap = rbl_profile_lap(w->prof);
    long N = (long)w->N;
    for (size_t k = 0; k < br->interval_count; ++k) {
        const rbl_boundary_interval *iv = &br->intervals[k];
        double deficit = 0.0;
        long i0 = (long)floor(iv->s_start / st->ds), i1 = (long)ceil(iv->s_end / st->ds);
        for (long ii = i0; ii <= i1; ++ii) {
            size_t i = (size_t)(((ii % N) + N) % N);
            double gap = iv->side > 0 ? st->w_right[i] - st->n[i] : st->w_left[i] + st->n[i];
            deficit = rbl_max(deficit, reach(w, st, lean_at(w, st, lap, i), i, iv->side) + 0.02 - gap);
        }
        double shift = rbl_max(deficit, 0.05 * (double)(round + 1));
        for (size_t p = 0; p < w->cons_count; ++p) {
            double d1 = fmod(w->cons[p].s - (iv->s_start - 2.0 * w->line.spacing) + 2.0 * st->length, st->length);
            if (d1 > iv->s_end - iv->s_start + 4.0 * w->line.spacing) continue;
            w->tight[2 * p + (iv->side > 0)] += shift;
        }
    }
}

/* ---- set-up ---- */

static void work_free(opt_work *w) {
    rbl_profile_destroy(w->prof);
    rbl_profile_destroy(w->spare);
    rbl_sparse_destroy(w->solver);
    if (w->walls_own) rbl_boundary_walls_destroy(w->walls);
    free(w->block);
    free(w->iblock);
    free(w->cons);
    free(w->umap);
    free(w->basis);
}

static rbl_status work_create(opt_work *w, const rbl_road *road, const rbl_vehicle *veh, rbl_path *path,
                              const rbl_optimize_options *o, int cons_per, rbl_error *err) {
    memset(w, 0, sizeof *w);
    w->cons_per = cons_per;
    const rbl_path_stations *st = rbl_path_get(path);
    const rbl_vehicle_def *vd = rbl_vehicle_get_def(veh);
    w->road = road;
    w->veh = veh;
    w->path = path;
    w->o = *o;
    w->walls = o->walls; /* (the path's walls when the caller built them: borrowed, walls_own 0) */
    w->N = st->count;
    w->cap = o->jerk != RBL_JERK_NONE;
    w->margin = o->margin >= 0.0 ? o->margin : 0.5 * vd->body_width + vd->safety_margin;
    w->body[0] = vd->body_length > 0.0 ? vd->body_length : 1.0;
    w->body[1] = vd->body_width > 0.0 ? vd->body_width : 0.5;
    w->body[2] = vd->body_height > 0.0 ? vd->body_height : 1.0;
    w->leans = vd->kind == RBL_VEHICLE_MOTORCYCLE;
    w->t0 = rbl_seconds();
    size_t N = w->N, K = (size_t)lround(st->length / o->knot_spacing);
    if (K < 8) K = 8;
    if (o->adaptive_knots) {
        w->umap = malloc(4 * N * sizeof(double));
        if (!w->umap) return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
        K = line_knot_map(st, o->knot_spacing, w->umap, w->umap + N, w->umap + 2 * N, w->umap + 3 * N);
        w->line.u = w->umap;
        w->line.du = w->umap + N;
        w->line.ddu = w->umap + 2 * N;
    }
    w->line.knot_count = K;
    w->line.degree = o->degree ? o->degree : 4;
    w->line.spacing = st->length / (double)K;
    w->basis = malloc(N * sizeof *w->basis);
    if (!w->basis) return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    rbl_line_basis_cache(&w->line, st, w->basis);
    w->line.basis = w->basis;
    /* every array in two blocks: 6 N station arrays, 16 K + 7 K (Hessian) + 7 K (sparse values) + 2 cons_per K
     * (tightening) + (2 m + 2) K + m (L-BFGS) doubles; 2 x 7 K + 2 K ints */
    size_t m = o->lbfgs_memory > 0 ? (size_t)o->lbfgs_memory : 0;
    size_t nd = 6 * N + 30 * K + 2 * (size_t)cons_per * K + (2 * m + 2) * K + m, ni = 16 * K;
    w->block = calloc(nd, sizeof(double));
    w->iblock = calloc(ni, sizeof(int));
    w->cons_count = (size_t)cons_per * K;
    w->cons = calloc(w->cons_count, sizeof *w->cons);
    w->solver = rbl_sparse_create();
    rbl_profile_options po = rbl_profile_options_default();
    po.integrator = RBL_INTEGRATOR_GRID;
    w->prof = rbl_profile_create(path, veh, &po);
    w->spare = rbl_profile_create(path, veh, &po);
    if (!w->block || !w->iblock || !w->cons || !w->solver || !w->prof || !w->spare)
        return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    double *b = w->block;
    double **station_arrays[6] = {&w->n, &w->dn, &w->ddn, &w->tn, &w->tdn, &w->tddn};
    for (int k = 0; k < 6; ++k) *station_arrays[k] = b + (size_t)k * N;
    b += 6 * N;
    double **knot_arrays[12] = {&w->line.c, &w->line.lo, &w->line.hi, &w->g,      &w->curv,  &w->tp,
                                &w->dir,    &w->dir2,    &w->c_try,   &w->c_prev, &w->c_best, &w->c_round};
    for (int k = 0; k < 12; ++k) *knot_arrays[k] = b + (size_t)k * K;
    b += 12 * K;
    w->rhs = b;
    w->x = b + K;
    w->H = b + 2 * K;
    w->val = b + 9 * K;
    w->tight = b + 16 * K; /* 2 per constraint point: left, right */
    b += 16 * K + 2 * w->cons_count;
    w->lb_s = b;
    w->lb_y = b + m * K;
    w->g_last = b + 2 * m * K;
    w->c_last = b + (2 * m + 1) * K;
    w->lb_rho = b + (2 * m + 2) * K;
    w->ri = w->iblock;
    w->ci = w->iblock + 7 * K;
    w->map = w->iblock + 14 * K;
    w->freev = w->iblock + 15 * K;
    line_constraints_build(&w->line, st, road, cons_per, w->cons);
    return margin_bounds(w, err);
}

/* ---- the starts ---- */

/* Record the current line as a start: its lap time (grid, the objective's Level) and its boundary check. */
static rbl_status record_start(opt_work *w, const char *name, double T, rbl_optimize_result *res, rbl_error *err) {
    rbl_boundary_report br;
    rbl_status stt = check_line(w, RBL_INTEGRATOR_GRID, &br, res, err);
    if (stt) return stt;
    rbl_optimize_start *s = &res->starts[res->start_count++];
    snprintf(s->name, sizeof s->name, "%s", name);
    s->lap_time = T;
    s->min_clearance = br.min_clearance;
    s->feasible = br.interval_count == 0;
    say(w, "start %-10s %.4f s (grid, stations every %.2f m), clearance %.3f m, %s", name, T, rbl_path_get(w->path)->ds,
        br.min_clearance, s->feasible ? "feasible" : "touches a wall");
    return RBL_OK;
}

/* The minimum-curvature start from the centreline's band (the bounds as the centreline start left them): the
 * faster, settled into the band at the objective's Level, of two minimum-curvature lines: GRTO's form (one QP
 * about the centreline with kappa ~ kappa0 + dn'', which cuts a hairpin's inside) and the spine-relative form
 * relinearised mincurv_passes times (which keeps to a wide hairpin's outside). Neither is the faster start
 * everywhere: GRTO's Berlin (margin 1.7 m) 80.86 against 83.13 s, Mugello 128.96 against 130.40 s, Bathurst
 * 130.21 against 130.15 s. *T: its lap time; the line and the band are left as settle left them. */
static rbl_status mincurv_start(opt_work *w, double *T, rbl_error *err) {
    size_t K = w->line.knot_count, C = w->cons_count;
    double *band = malloc((2 * K + 2 * C) * sizeof *band);
    if (!band) return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    /* the centreline's band, to start both lines from it */
    memcpy(band, w->line.lo, K * sizeof *band);
    memcpy(band + K, w->line.hi, K * sizeof *band);
    for (size_t p = 0; p < C; ++p) {
        band[2 * K + 2 * p] = w->cons[p].lo;
        band[2 * K + 2 * p + 1] = w->cons[p].hi;
    }
    double T_form[2] = {INFINITY, INFINITY};
    rbl_status stt = RBL_OK;
    for (int form = 0; form < 3 && !stt; ++form) {
        /* form 0: GRTO's, 1: spine-relative, 2: GRTO's again when it was the faster (the same steps, so the
         * same line, lap time and band) */
        if (form == 2 && !(T_form[0] <= T_form[1])) break;
        memcpy(w->line.lo, band, K * sizeof *band);
        memcpy(w->line.hi, band + K, K * sizeof *band);
        for (size_t p = 0; p < C; ++p) {
            w->cons[p].lo = band[2 * K + 2 * p];
            w->cons[p].hi = band[2 * K + 2 * p + 1];
        }
        memset(w->line.c, 0, K * sizeof(double));
        int straight = form != 1;
        stt = opt_mincurv(w, straight ? 1 : w->o.mincurv_passes, straight, err);
        if (!stt) stt = margin_bounds(w, err);
        double Tk = INFINITY;
        if (!stt) stt = settle(w, &Tk, err);
        if (form < 2) T_form[form] = Tk;
        *T = Tk;
    }
    free(band);
    return stt;
}

/* The centreline, the minimum-curvature line and the given line, each settled into the band at its own
 * lean, evaluated and checked; the line is left at the start the options chose, c_best at the fastest
 * feasible start (*T_best, or INFINITY if none is). */
static rbl_status run_starts(opt_work *w, const double *init_n, const double *extra_n, rbl_optimize_result *res,
                             double *T, double *T_best, rbl_error *err) {
    size_t K = w->line.knot_count;
    const rbl_path_stations *st = rbl_path_get(w->path);
    double *c_start = w->c_try; /* the chosen start, parked */
    double Ts[4] = {NAN, NAN, NAN, NAN};
    int chosen = -1;
    *T_best = INFINITY;
    static const char *const names[4] = {"centreline", "mincurv", "given", "init"};
    /* a coarse stage from the line of the stage before (cons_per > 2): its line is only the next stage's start,
     * and the finest stage tries the centreline and the minimum-curvature line itself, so they are not run
     * here (two settled laps, two minimum-curvature solves and two boundary checks) */
    int from_given = w->cons_per > 2 && init_n && w->o.init == RBL_INIT_GIVEN;
    for (int k = from_given ? 2 : 0; k < 4; ++k) {
        rbl_status stt = RBL_OK;
        if (k == 0) {
            memset(w->line.c, 0, K * sizeof(double));
        } else if (k == 1) {
            stt = mincurv_start(w, &Ts[k], err); /* settled already */
        } else if (k == 2) {
            if (!init_n) break;
            stt = line_fit(&w->line, st, init_n, err);
        } else {
            /* the user's start itself, when it went through the coarse stages (init_n is then their line): a
             * candidate, so that the result is never slower than it */
            if (!extra_n) break;
            stt = line_fit(&w->line, st, extra_n, err);
        }
        /* into the margin's band first, not the band the previous start's lean left: that one moved a given
         * line that fits its own lean (a coarse stage's or a written line: 0.08 s on Mugello) */
        if (!stt && k != 1) stt = margin_bounds(w, err);
        if (!stt && k != 1) stt = settle(w, &Ts[k], err);
        if (!stt) stt = record_start(w, names[k], Ts[k], res, err);
        if (stt) return stt;
        int want = (k == 0 && w->o.init == RBL_INIT_CENTRE) || (k == 1 && w->o.init == RBL_INIT_MINCURV) ||
                   (k == 2 && w->o.init == RBL_INIT_GIVEN);
        if (want || (chosen < 0 && k == 1)) {
            chosen = k;
            memcpy(c_start, w->line.c, K * sizeof(double));
        }
        if (res->starts[res->start_count - 1].feasible && Ts[k] < *T_best) {
            *T_best = Ts[k];
            memcpy(w->c_best, w->line.c, K * sizeof(double));
        }
    }
    res->centreline_lap_time = Ts[0];
    res->mincurv_lap_time = Ts[1];
    res->start_index = chosen;
    memcpy(w->line.c, c_start, K * sizeof(double));
    opt_apply_line(w);
    rbl_status stt = opt_lap_time(w, w->o.jerk, T, err);
    opt_update_bounds(w);
    res->init_lap_time = *T;
    return stt;
}

/* ---- descent and the boundary check ---- */

/* Descent, then the FCL check on the lap the caller will report (CVODE, the grid where it fails): where
 * the body touches a wall, the band is tightened there and the descent resumes (up to 10 rounds; beyond
 * them, or past the iteration cap, tightening alone, until the line passes or 30 rounds have failed). */
static rbl_status descend_and_check(opt_work *w, double *T, rbl_optimize_result *res, int *passed, rbl_error *err) {
    int it = 0;
    *passed = 0;
    for (int round = 0; round < 30; ++round) {
        rbl_status stt = RBL_OK;
        if (round < 10) stt = opt_descend(w, T, &it, res, err);
        rbl_boundary_report br;
        if (!stt) stt = check_line(w, RBL_INTEGRATOR_CVODE, &br, res, err);
        if (stt) return stt;
        if (br.interval_count == 0) {
            *passed = 1;
            break;
        }
        res->boundary_rounds = round + 1;
        say(w, "boundary check: %zu interval(s) touching, first at s = %.1f m; tightening there (round %d)",
            br.interval_count, br.intervals[0].s_start, round + 1);
        tighten(w, &br, round);
        stt = settle(w, T, err);
        if (stt) return stt;
    }
    res->iterations = it;
    return RBL_OK;
}

/* The returned line: the descent's, unless a feasible start is faster (on the objective). */
static rbl_status choose_result(opt_work *w, double T, int passed, double T_best, rbl_optimize_result *res,
                                rbl_error *err) {
    size_t K = w->line.knot_count;
    res->returned_start = -1;
    res->lap_time = T;
    int start_better = T_best < INFINITY && (!passed || T_best < T);
    if (!start_better) {
        if (!passed)
            return rbl_error_set(err, RBL_ERR_INFEASIBLE, NULL, -1, "a line that keeps the body inside the walls",
                                 "the line still touches a wall after %d tightening rounds and no start is clear "
                                 "of both walls (control points every %.1f m, margin %.2f m; try denser --knots)",
                                 res->boundary_rounds, w->line.spacing, w->margin);
        return RBL_OK;
    }
    memcpy(w->line.c, w->c_best, K * sizeof(double));
    opt_apply_line(w);
    for (int k = 0; k < res->start_count; ++k)
        if (res->starts[k].feasible && res->starts[k].lap_time == T_best) res->returned_start = k;
    res->lap_time = T_best;
    snprintf(res->stop_reason, sizeof res->stop_reason, "descent (%.4f s%s) did not beat the %s start; returned it",
             T, passed ? "" : ", touching a wall", res->starts[res->returned_start].name);
    res->converged = 0;
    say(w, "%s", res->stop_reason);
    return RBL_OK;
}

/* One optimisation at the options' spacing with cons_per constraint points per control point (2; a coarse
 * stage has the finest stage's, so that its line is feasible there). */
static rbl_status optimize_at(const rbl_road *road, const rbl_vehicle *veh, rbl_path *path, const double *init_n,
                              const double *extra_n, const rbl_optimize_options *opt_in, int cons_per, double *n_out,
                              rbl_optimize_result *res, rbl_error *err) {
    rbl_optimize_options o = *opt_in;
    memset(res, 0, sizeof *res);
    const rbl_path_stations *st = rbl_path_get(path);
    if (!st->closed)
        return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "a closed circuit", "the optimiser handles closed roads only");
    if (!(o.knot_spacing >= 2.0 * st->ds && o.knot_spacing <= 100.0))
        return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "a knot spacing of at least two stations, at most 100 m",
                             "knot spacing %g m", o.knot_spacing);
    if (o.degree != 0 && o.degree != 3 && o.degree != 4)
        return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "degree 3 or 4 (0: 4)", "degree %d", o.degree);
    if (o.lbfgs_memory < 0 || o.lbfgs_memory > 64)
        return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "0 to 64 L-BFGS pairs", "lbfgs_memory %d", o.lbfgs_memory);
    if (o.init == RBL_INIT_GIVEN && !init_n)
        return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "the offsets of the given start", "init_n is NULL");
    opt_work w;
    rbl_status stt = work_create(&w, road, veh, path, &o, cons_per, err);
    res->margin = w.margin;
    res->knot_count = w.line.knot_count;
    res->spline_degree = w.line.degree;
    res->line_spacing = w.line.spacing;
    double T = 0.0, T_best = INFINITY;
    int passed = 0;
    if (!stt) stt = run_starts(&w, init_n, extra_n, res, &T, &T_best, err);
    if (!stt) stt = descend_and_check(&w, &T, res, &passed, err);
    if (!stt) stt = choose_result(&w, T, passed, T_best, res, err);
    if (!stt && n_out) memcpy(n_out, w.n, w.N * sizeof(double));
    res->laps_evaluated = w.laps;
    res->local_evaluations = w.locals;
    res->adjoint_gradients = w.gradients;
    res->seconds = rbl_seconds() - w.t0;
    work_free(&w);
    return stt;
}


/* The result of a stage started from an earlier stage's line r1: that stage's iterations and lap time, and the
 * work of both (laps, local evaluations, gradients) and the wall time since t0. */
static void add_first_stage(rbl_optimize_result *res, const rbl_optimize_result *r1, int first_iterations,
                            double t0) {
    res->first_stage_iterations = first_iterations;
    res->first_stage_lap_time = r1->lap_time;
    res->laps_evaluated += r1->laps_evaluated;
    res->local_evaluations += r1->local_evaluations;
    res->adjoint_gradients += r1->adjoint_gradients;
    res->seconds = rbl_seconds() - t0;
}
/* Two stages, the first one's line the second one's given start (the second still tries the centreline and
 * the minimum-curvature line, so the result is never slower than those): at Level 2 always Level 1 first. Level 2's lap time is
 * rough in the line (its lateral-jerk coupling switches bounds along the whole lap), so its descent stalls
 * early: on Catalunya it stopped at 125.594 s while the Level-1 line ran at Level 2 in 125.165 s. */
static rbl_status two_stages(const rbl_road *road, const rbl_vehicle *veh, rbl_path *path, const double *init_n,
                             const rbl_optimize_options *first, const rbl_optimize_options *second, double *n_out,
                             rbl_optimize_result *res, rbl_error *err) {
    double t0 = rbl_seconds();
    const rbl_path_stations *st = rbl_path_get(path);
    double *line = malloc(st->count * sizeof *line);
    if (!line) return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    rbl_optimize_result r1;
    /* (a whole optimisation, coarse to fine itself) */
    rbl_status stt = rbl_optimize(road, veh, path, init_n, first, line, &r1, err);
    if (!stt) {
        rbl_optimize_options o2 = *second;
        o2.init = RBL_INIT_GIVEN;
        stt = optimize_at(road, veh, path, line, NULL, &o2, 2, n_out, res, err);
        add_first_stage(res, &r1, r1.iterations, t0);
        res->coarse_step = r1.coarse_step;
    }
    free(line);
    return stt;
}

static rbl_status chain(const rbl_road *road, const rbl_vehicle *veh, rbl_path *path, const double *init_n,
                        const double *extra_n, const rbl_optimize_options *o, int cons_per, int levels,
                        double *n_out, rbl_optimize_result *res, rbl_error *err);

/* n at dst's stations (into out, dst's station count) from n_src at src's, through the periodic cubic spline
 * that rbl_path_set_line builds; dst is left holding that line. */
static rbl_status resample(const rbl_path *src, const double *n_src, rbl_path *dst, double *out, rbl_error *err) {
    const rbl_path_stations *a = rbl_path_get(src);
    rbl_status stt = rbl_path_set_line(dst, a->s, n_src, a->count, err);
    if (!stt) memcpy(out, rbl_path_get(dst)->n, rbl_path_get(dst)->count * sizeof *out);
    return stt;
}

/* The coarse stages (chain at o, levels of them) on stations o->coarse_step apart: a path of their own over
 * the same road with the caller's path options but the step, the start resampled onto it and their line
 * resampled back into n_out (path's stations). */
static rbl_status coarse_on_own_stations(const rbl_road *road, const rbl_vehicle *veh, rbl_path *path,
                                         const double *init_n, const rbl_optimize_options *o, int cons_per,
                                         int levels, double *n_out, rbl_optimize_result *res, rbl_error *err) {
    rbl_path_options po = rbl_path_get_options(path);
    po.step = o->coarse_step;
    rbl_path *cp = NULL;
    rbl_status stt = rbl_path_create(road, NULL, NULL, 0, &po, &cp, err);
    if (stt) return stt;
    size_t Nc = rbl_path_get(cp)->count;
    double *buf = malloc(2 * Nc * sizeof *buf);
    if (!buf) stt = rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    if (!stt && init_n) stt = resample(path, init_n, cp, buf, err);
    /* the stages on these stations share their walls (o's are the caller's path's) */
    rbl_optimize_options oc = *o;
    oc.walls = stt ? NULL : rbl_boundary_walls_create(road, cp);
    if (!stt) stt = chain(road, veh, cp, init_n ? buf : NULL, NULL, &oc, cons_per, levels, buf + Nc, res, err);
    rbl_boundary_walls_destroy(oc.walls);
    if (!stt) stt = resample(cp, buf + Nc, path, n_out, err);
    if (!stt) res->coarse_step = rbl_path_get(cp)->ds;
    free(buf);
    rbl_path_destroy(cp);
    return stt;
}

/* Coarse to fine: the optimisation at o's spacing (cons_per constraint points per control point) from the
 * line of the same chain at twice the spacing (half the iterations, twice the constraint points per control
 * point) while levels remain. o's spacing is length / K with K divisible by 2^(levels - 1): nested knots.
 * extra_n (or NULL): a line that the last stage also tries as a start (the user's, when init_n went through
 * the coarse stages). */
static rbl_status chain(const rbl_road *road, const rbl_vehicle *veh, rbl_path *path, const double *init_n,
                        const double *extra_n, const rbl_optimize_options *o, int cons_per, int levels,
                        double *n_out, rbl_optimize_result *res, rbl_error *err) {
    if (levels <= 1) return optimize_at(road, veh, path, init_n, extra_n, o, cons_per, n_out, res, err);
    double t0 = rbl_seconds();
    const rbl_path_stations *st = rbl_path_get(path);
    double *line = malloc(st->count * sizeof *line);
    if (!line) return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    rbl_optimize_options oc = *o;
    oc.knot_spacing = 2.0 * o->knot_spacing;
    oc.max_iterations = o->max_iterations / 2;
    rbl_optimize_result r1;
    /* (on stations of their own when they are coarser than the path's: a coarse stage's line is only the next
     * stage's start) */
    rbl_status stt = o->coarse_step >= 1.5 * st->ds
                         ? coarse_on_own_stations(road, veh, path, init_n, &oc, 2 * cons_per, levels - 1, line, &r1, err)
                         : chain(road, veh, path, init_n, NULL, &oc, 2 * cons_per, levels - 1, line, &r1, err);
    if (!stt) {
        rbl_optimize_options o2 = *o;
        o2.init = RBL_INIT_GIVEN;
        stt = optimize_at(road, veh, path, line, extra_n, &o2, cons_per, n_out, res, err);
        add_first_stage(res, &r1, r1.iterations + r1.first_stage_iterations, t0);
        res->coarse_step = r1.coarse_step > 0.0 ? r1.coarse_step : st->ds;
    }
    free(line);
    return stt;
}

/* The largest distance (m) between the given offsets and their fit by the spline of o (its spacing, degree
 * and knot density), in *gap: 0 for a line this optimiser wrote at these options. */
static rbl_status spline_gap(const rbl_path_stations *st, const rbl_optimize_options *o, const double *init_n,
                             double *gap, rbl_error *err) {
    size_t N = st->count, K = (size_t)lround(st->length / o->knot_spacing);
    rbl_line L;
    memset(&L, 0, sizeof L);
    L.degree = o->degree ? o->degree : 4;
    double *umap = o->adaptive_knots ? malloc(4 * N * sizeof *umap) : NULL;
    if (o->adaptive_knots && umap) {
        K = line_knot_map(st, o->knot_spacing, umap, umap + N, umap + 2 * N, umap + 3 * N);
        L.u = umap;
        L.du = umap + N;
        L.ddu = umap + 2 * N;
    }
    if (K < 8) K = 8;
    L.knot_count = K;
    L.spacing = st->length / (double)K;
    L.c = malloc(K * sizeof *L.c);
    rbl_status stt = (!L.c || (o->adaptive_knots && !umap))
                         ? rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory")
                         : line_fit(&L, st, init_n, err);
    *gap = 0.0;
    for (size_t i = 0; i < N && !stt; ++i) {
        double n, dn, ddn;
        rbl_line_eval(&L, st, i, &n, &dn, &ddn);
        *gap = rbl_max(*gap, fabs(n - init_n[i]));
    }
    free(L.c);
    free(umap);
    return stt;
}

/* multi_start: the whole optimisation (rbl_optimize without multi_start) from the centreline, the
 * minimum-curvature line and the given line when there is one, each from scratch; the fastest on the objective
 * is returned, its line put back on the path (n, n', n'' as its optimisation left them) and in n_out, and its
 * result in *res with the work of all and every optimisation's lap time. */
static rbl_status several_starts(const rbl_road *road, const rbl_vehicle *veh, rbl_path *path, const double *init_n,
                                 const rbl_optimize_options *o, double *n_out, rbl_optimize_result *res,
                                 rbl_error *err) {
    static const rbl_init inits[3] = {RBL_INIT_CENTRE, RBL_INIT_MINCURV, RBL_INIT_GIVEN};
    static const char *const names[3] = {"centreline", "mincurv", "given"};
    const rbl_path_stations *st = rbl_path_get(path);
    size_t N = st->count;
    double t0 = rbl_seconds(), *best = malloc(3 * N * sizeof *best);
    if (!best) return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    int count = init_n ? 3 : 2, ib = -1;
    double times[3] = {NAN, NAN, NAN};
    long laps = 0, locals = 0, grads = 0;
    rbl_status stt = RBL_OK;
    for (int k = 0; k < count && !stt; ++k) {
        rbl_optimize_options ok = *o;
        ok.multi_start = 0;
        ok.init = inits[k];
        if (o->message) {
            char text[96];
            snprintf(text, sizeof text, "optimisation %d of %d: from the %s start", k + 1, count, names[k]);
            o->message(o->progress_ctx, text);
        }
        rbl_optimize_result r;
        stt = rbl_optimize(road, veh, path, k == 2 ? init_n : NULL, &ok, NULL, &r, err);
        if (stt) break;
        times[k] = r.lap_time;
        laps += r.laps_evaluated;
        locals += r.local_evaluations;
        grads += r.adjoint_gradients;
        if (ib < 0 || r.lap_time < times[ib]) {
            ib = k;
            *res = r;
            memcpy(best, st->n, N * sizeof *best);
            memcpy(best + N, st->dn, N * sizeof *best);
            memcpy(best + 2 * N, st->ddn, N * sizeof *best);
        }
    }
    if (!stt) {
        rbl_path_set_offsets(path, best, best + N, best + 2 * N);
        if (n_out) memcpy(n_out, best, N * sizeof *n_out);
        res->laps_evaluated = laps;
        res->local_evaluations = locals;
        res->adjoint_gradients = grads;
        res->seconds = rbl_seconds() - t0;
        res->descent_count = count;
        res->descent_returned = ib;
        for (int k = 0; k < count; ++k) {
            snprintf(res->descent_start[k], sizeof res->descent_start[k], "%s", names[k]);
            res->descent_lap_time[k] = times[k];
        }
        if (o->message) {
            char text[200];
            int n = snprintf(text, sizeof text, "optimisations:");
            for (int k = 0; k < count && n < (int)sizeof text; ++k)
                n += snprintf(text + n, sizeof text - (size_t)n, " from the %s %.4f s%s", names[k], times[k],
                              k + 1 < count ? "," : "");
            if (n < (int)sizeof text) snprintf(text + n, sizeof text - (size_t)n, "; returned the %s one", names[ib]);
            o->message(o->progress_ctx, text);
        }
    }
    free(best);
    return stt;
}

static rbl_status optimize_stages(const rbl_road *road, const rbl_vehicle *veh, rbl_path *path,
                                  const double *init_n, rbl_optimize_options o, double *n_out,
                                  rbl_optimize_result *res, rbl_error *err);

rbl_status rbl_optimize(const rbl_road *road, const rbl_vehicle *veh, rbl_path *path, const double *init_n,
                        const rbl_optimize_options *opt_in, double *n_out, rbl_optimize_result *res,
                        rbl_error *err) {
    rbl_optimize_options o = opt_in ? *opt_in : rbl_optimize_options_default();
    /* the wall meshes of the path's stations, once for every stage and start on them (the caller's when given) */
    rbl_boundary_walls *own = o.walls ? NULL : rbl_boundary_walls_create(road, path);
    if (own) o.walls = own;
    rbl_status stt = optimize_stages(road, veh, path, init_n, o, n_out, res, err);
    rbl_boundary_walls_destroy(own);
    return stt;
}

/* rbl_optimize with the path's walls in o */
static rbl_status optimize_stages(const rbl_road *road, const rbl_vehicle *veh, rbl_path *path,
                                  const double *init_n, rbl_optimize_options o, double *n_out,
                                  rbl_optimize_result *res, rbl_error *err) {
    if (o.multi_start) return several_starts(road, veh, path, init_n, &o, n_out, res, err);
    const rbl_path_stations *st = rbl_path_get(path);
    if (!st->closed) return optimize_at(road, veh, path, init_n, NULL, &o, 2, n_out, res, err);
    /* Coarse to fine: up to coarse_to_fine + 1 stages, the coarsest at most 100 m apart and at least 8 control
     * points, with nested knots (each stage has exactly twice the control points of the one before, spacing
     * length / K), so that a coarse line is one of the next stage's lines: the fit is exact and the stage starts
     * where the coarse one ended. The knot count follows that rule whatever the start, so that a written line
     * given back as the start (a restart, Level 2's Level-1 stage) is fitted exactly too. */
    int levels = 1;
    if (o.coarse_to_fine > 0 && o.knot_spacing >= 2.2 * st->ds) {
        while (levels <= o.coarse_to_fine && ldexp(o.knot_spacing, levels) <= 100.0 &&
               st->length / ldexp(o.knot_spacing, levels) >= 8.0)
            ++levels;
        long Kc = lround(st->length / ldexp(o.knot_spacing, levels - 1));
        if (Kc < 8) Kc = 8;
        o.knot_spacing = st->length / (double)(Kc << (levels - 1));
    }
    if (o.jerk == RBL_JERK_FULL) {
        rbl_optimize_options o1 = o;
        o1.jerk = RBL_JERK_LONG;
        return two_stages(road, veh, path, init_n, &o1, &o, n_out, res, err);
    }
    /* A given start goes through the coarse stages too (fitted to the coarsest spline; the last stage tries it
     * as it is as well) when asked, or, by default, when it is not a line of the finest stage's spline (a
     * perturbed or foreign line): coarse stages have fewer kinks to stall on. A line of that spline (one this
     * optimiser wrote at these options: a restart) is refined in one stage, a warm start. */
    int through = o.init != RBL_INIT_GIVEN;
    if (levels > 1 && !through && init_n && o.init_stages >= 0) {
        double gap = 0.0;
        if (o.init_stages == 0) {
            rbl_status sg = spline_gap(st, &o, init_n, &gap, err);
            if (sg) return sg;
        }
        through = o.init_stages > 0 || gap > RBL_SPLINE_GAP;
        if (o.message) {
            char text[160];
            if (o.init_stages > 0)
                snprintf(text, sizeof text, "given start: through the coarse stages (asked)");
            else
                snprintf(text, sizeof text, "given start: %.2g m from its fit by the finest spline: %s", gap,
                         through ? "through the coarse stages" : "refined in one stage");
            o.message(o.progress_ctx, text);
        }
    }
    if (levels > 1 && through)
        return chain(road, veh, path, init_n, o.init == RBL_INIT_GIVEN ? init_n : NULL, &o, 2, levels, n_out, res,
                     err);
    return optimize_at(road, veh, path, init_n, NULL, &o, 2, n_out, res, err);
}
