/* The QSS speed profile (docs/model.md §5): the workspace and the lap (speed limits, passes, merge, time).
 * The stages live in their own files (rbl_profile_internal.h lists them). */
#include "rbl_profile.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_math.h"
#include "rbl_profile_internal.h"

static const char *const warning_names[RBL_WARN_COUNT] = {
    "contact_cap", "speed_cap", "table_clamped", "jerk_violation", "extreme_banking", "onset_unbracketed", "low_load",
};
static const char *const warning_units[RBL_WARN_COUNT] = {"m/s", "m/s", "m/s", "x limit", "", "", "m/s^2"};

const char *rbl_warning_name(rbl_warning w) {
    if ((int)w < 0 || w >= RBL_WARN_COUNT) return "unknown";
    return warning_names[w];
}

const char *rbl_warning_unit(rbl_warning w) {
    if ((int)w < 0 || w >= RBL_WARN_COUNT) return "";
    return warning_units[w];
}

rbl_profile_options rbl_profile_options_default(void) {
    rbl_profile_options o;
    o.jerk = RBL_JERK_NONE;
    o.lateral_cap = 0;
    o.channels = 1;
    o.integrator = RBL_INTEGRATOR_CVODE;
    o.v_start = -1.0;
    o.v_cap = 150.0;
    o.rtol = 1e-7;
    o.low_load = 0.3 * 9.81;
    return o;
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
    enum { D = 32, I = 10 };
    p->block = calloc(D * n, sizeof(double));
    p->iblock = calloc(I * n, sizeof(int));
    p->coefs = calloc(n, sizeof(coef));
    if (!p->block || !p->iblock || !p->coefs) {
        rbl_profile_destroy(p);
        return NULL;
    }
    double *b = p->block;
    double **arr[D] = {&p->u_lim,        &p->uf,        &p->ub,          &p->af,          &p->ab,
                       &p->lap.v,        &p->lap.v_lim, &p->lap.ax,      &p->lap.ay,      &p->lap.ax_tilde,
                       &p->lap.ay_tilde, &p->lap.g_tilde, &p->lap.t,     &p->lap.n_front, &p->lap.n_rear,
                       &p->lap.lean,     &p->lap.gear,  &p->lap.rpm,     &p->lap.jerk_x,  &p->lap.jerk_y,
                       &p->lam_base,     NULL,          NULL,            NULL,            NULL,
                       NULL,             NULL,          NULL,            &p->a_vlo,       &p->a_vhi,
                       &p->ul,           &p->al};
    for (size_t k = 0; k < D; ++k)
        if (arr[k]) *arr[k] = b + k * n;
    p->lim_v = p->iblock;
    p->lim_f = p->iblock + n;
    p->lim_b = p->iblock + 2 * n;
    p->lap.limit = p->iblock + 3 * n;
    p->lap.violation = p->iblock + 4 * n;
    p->save_i = p->iblock + 5 * n; /* 3 n ints */
    p->save_d = b + 21 * n;        /* 7 n doubles */
    p->lim_l = p->iblock + 8 * n;
    p->vlim_same = p->iblock + 9 * n;
    p->vlim_key = -1;
    p->lap.count = n;
    if (prof_cv_setup(p) != 0) {
        rbl_profile_destroy(p);
        return NULL;
    }
    return p;
}

void rbl_profile_destroy(rbl_profile *p) {
    if (!p) return;
    prof_cv_free(p);
    free(p->block);
    free(p->iblock);
    free(p->coefs);
    free(p);
}

void rbl_profile_set_options(rbl_profile *p, const rbl_profile_options *o) {
    p->opt = *o;
    prof_cv_set_tolerance(p, o->rtol);
}

void rbl_profile_set_vehicle(rbl_profile *p, const rbl_vehicle *veh) {
    /* nothing in the workspace depends on the vehicle between runs but the stored baseline of the local
     * re-evaluations: every per-run array is rewritten by the run */
    p->veh = veh;
    p->base_valid = 0;
    p->vlim_key = -1;
}

const rbl_lap *rbl_profile_lap(const rbl_profile *p) { return &p->lap; }

/* ---- the lap, stage by stage ---- */

/* Clear the warnings and solver statistics of the previous run. */
static void reset_run(rbl_profile *p) {
    rbl_lap *lap = &p->lap;
    for (int w = 0; w < RBL_WARN_COUNT; ++w) {
        lap->warning_count[w] = 0;
        lap->warning_first[w] = lap->warning_worst[w] = -1;
        lap->warning_value[w] = NAN;
    }
    lap->cvode_steps = lap->cvode_rhs = lap->cvode_roots = 0;
    p->rhs_calls = 0;
    p->cv_msg[0] = '\0';
}

/* V_lim at every station and its minimum (*imin), and the apexes counted for the report. An infeasible
 * vehicle (no admissible speed somewhere) is an error. */
static rbl_status speed_limits(rbl_profile *p, size_t *imin_out, rbl_error *err) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    size_t N = st->count;
    rbl_lap *lap = &p->lap;
    size_t imin = 0;
    double umin = 0.0; /* u_lim[imin], in a register: reloaded, it chained every station to the previous one */
    for (size_t i = 0; i < N; ++i) {
        rbl_limit l;
        double V;
        if (p->vlim_same[i]) {
            /* the coefficients of the run that computed it: the same V_lim, its limit and bounds */
            V = lap->v_lim[i];
            l = (rbl_limit)p->lim_v[i];
        } else {
            V = prof_speed_limit(p, i, &l, &p->a_vlo[i], &p->a_vhi[i]); /* NaN: computed when needed */
            if (!(V > 0.05)) {
                p->vlim_key = -1; /* the stations after i keep the limits of other coefficients */
                return rbl_error_set(err, RBL_ERR_INFEASIBLE, NULL, (long)i, "a vehicle that can take every station",
                                     "no admissible speed at s = %.1f m (station %zu)", st->s[i], i);
            }
            p->u_lim[i] = V * V;
            p->lim_v[i] = (int)l;
            lap->v_lim[i] = V;
        }
        if (l == RBL_LIMIT_CONTACT) prof_warn_at(lap, RBL_WARN_CONTACT, i, V, -1);
        if (i == 0 || p->u_lim[i] < umin) {
            umin = p->u_lim[i];
            imin = i;
        }
    }
    /* apexes: strict local minima of V_lim (counted for the report) */
    lap->apex_count = 0;
    for (size_t i = 0; i < N; ++i) {
        size_t ip = next_station(st, i), im = prev_station(st, i);
        if (p->u_lim[i] < p->u_lim[ip] && p->u_lim[i] <= p->u_lim[im] && lap->v_lim[i] < p->opt.v_cap) ++lap->apex_count;
    }
    *imin_out = imin;
    return RBL_OK;
}

/* Where the two curves of the flying profile start: both at the slowest station of a closed lap (its state
 * on V_lim); on an open road forward from the first station and backward from the last, both on V_lim (a
 * given start speed is the launch stage's, rbl_profile_launch.c). */
typedef struct pass_start {
    size_t fwd0, bwd0;
    double uf0, ub0, a_f0, a_b0;
} pass_start;

static pass_start pass_starts(rbl_profile *p, size_t imin) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    size_t N = st->count;
    pass_start ps;
    ps.fwd0 = st->closed ? imin : 0;
    ps.bwd0 = st->closed ? imin : N - 1;
    ps.uf0 = p->u_lim[ps.fwd0];
    ps.ub0 = p->u_lim[ps.bwd0];
    ps.a_f0 = prof_vlim_state(p, ps.fwd0, st->closed ? 0 : +1);
    ps.a_b0 = prof_vlim_state(p, ps.bwd0, st->closed ? 0 : -1);
    return ps;
}

/* The forward and backward curves. A closed lap's passes end where they started (the last step lands on
 * the start station again). When the start apex is not active (e.g. a constant-radius circle with drag),
 * the curve arrives below its start value: repeat the pass from the arrival state until it is periodic. */
static rbl_status cvode_passes(rbl_profile *p, pass_start ps, rbl_error *err) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    size_t N = st->count;
    rbl_status sstat = RBL_OK;
    if (p->opt.jerk == RBL_JERK_NONE) {
        /* (the repeats re-run only up to where they rejoin the stored curve on V_lim) */
        for (int rep = 0; rep < 6 && !sstat; ++rep) {
            sstat = prof_cv_pass(p, +1, ps.fwd0, ps.uf0, p->uf, 0, rep > 0, err);
            if (sstat || !st->closed || p->uf[ps.fwd0] >= ps.uf0 * (1.0 - 1e-12)) break;
            ps.uf0 = p->uf[ps.fwd0];
        }
        for (int rep = 0; rep < 6 && !sstat; ++rep) {
            sstat = prof_cv_pass(p, -1, ps.bwd0, ps.ub0, p->ub, 0, rep > 0, err);
            if (sstat || !st->closed || p->ub[ps.bwd0] >= ps.ub0 * (1.0 - 1e-12)) break;
            ps.ub0 = p->ub[ps.bwd0];
        }
        if (sstat) return sstat;
        p->lap.cvode_rhs = p->rhs_calls;
        for (size_t i = 0; i < N; ++i) {
            p->lim_f[i] = p->uf[i] >= p->u_lim[i] ? p->lim_v[i] : RBL_LIMIT_NONE;
            p->lim_b[i] = p->ub[i] >= p->u_lim[i] ? p->lim_v[i] : RBL_LIMIT_NONE;
        }
        return RBL_OK;
    }
    for (int rep = 0; rep < 6 && !sstat; ++rep) {
        sstat = prof_cvj_pass(p, +1, ps.fwd0, ps.uf0, ps.a_f0, p->uf, p->af, p->lim_f, 0, 0, err);
        if (sstat || !st->closed || p->uf[ps.fwd0] >= ps.uf0 * (1.0 - 1e-12)) break;
        ps.uf0 = p->uf[ps.fwd0];
        ps.a_f0 = p->af[ps.fwd0];
    }
    for (int rep = 0; rep < 6 && !sstat; ++rep) {
        sstat = prof_cvj_pass(p, -1, ps.bwd0, ps.ub0, ps.a_b0, p->ub, p->ab, p->lim_b, 0, 0, err);
        if (sstat || !st->closed || p->ub[ps.bwd0] >= ps.ub0 * (1.0 - 1e-12)) break;
        ps.ub0 = p->ub[ps.bwd0];
        ps.a_b0 = p->ab[ps.bwd0];
    }
    if (sstat) return sstat;
    p->lap.cvode_rhs = p->rhs_calls;
    return RBL_OK;
}

/* The same on the station grid (both curves stepped together; repeated until periodic as above, each repeat
 * only up to where it rejoins the stored curve exactly: the same numbers as a whole lap). */
static void grid_passes(rbl_profile *p, pass_start ps) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    prof_grid_pass_both(p, ps.fwd0, ps.uf0, ps.a_f0, ps.bwd0, ps.ub0, ps.a_b0);
    for (int rep = 0; rep < 5 && st->closed && p->uf[ps.fwd0] < ps.uf0 * (1.0 - 1e-12); ++rep) {
        ps.uf0 = p->uf[ps.fwd0];
        ps.a_f0 = p->af[ps.fwd0];
        prof_grid_repeat(p, +1, ps.fwd0, ps.uf0, ps.a_f0, p->uf, p->af, p->lim_f);
    }
    for (int rep = 0; rep < 5 && st->closed && p->ub[ps.bwd0] < ps.ub0 * (1.0 - 1e-12); ++rep) {
        ps.ub0 = p->ub[ps.bwd0];
        ps.a_b0 = p->ab[ps.bwd0];
        prof_grid_repeat(p, -1, ps.bwd0, ps.ub0, ps.a_b0, p->ub, p->ab, p->lim_b);
    }
}

/* The profile: the slower of the two curves at every station, into u (with A and the active limit); at
 * Levels 1-2 the profile's own A on V_lim and the jerk-limited braking onsets. */
static void merge_curves(rbl_profile *p, double *u) {
    size_t N = rbl_path_get(p->path)->count;
    rbl_lap *lap = &p->lap;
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
    if (p->opt.jerk == RBL_JERK_NONE) return;
    /* on V_lim the profile's own A is the one that keeps it there (the curves' states are bounds) */
    for (size_t i = 0; i < N; ++i)
        if (u[i] >= p->u_lim[i]) lap->ax[i] = prof_vlim_state(p, i, 0);
    prof_onset_merge(p, u, lap->ax, lap->limit);
}

/* Speeds, their extremes, the time at every station and the lap time from the merged u. Time is exact for
 * constant acceleration along the path: dt = 2 dsigma / (V_i + V_j). */
static void speeds_and_time(rbl_profile *p, const double *u) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    size_t N = st->count;
    double ds = st->ds;
    rbl_lap *lap = &p->lap;
    lap->v_min = INFINITY;
    lap->v_max = 0.0;
    for (size_t i = 0; i < N; ++i) {
        lap->v[i] = sqrt(u[i]);
        if (lap->v[i] >= p->opt.v_cap * (1.0 - 1e-9)) prof_warn_at(lap, RBL_WARN_SPEED_CAP, i, lap->v[i], +1);
        lap->v_min = rbl_min(lap->v_min, lap->v[i]);
        lap->v_max = rbl_max(lap->v_max, lap->v[i]);
    }
    lap->t[0] = 0.0;
    double sigma = 0.0;
    for (size_t i = 1; i < N; ++i) {
        double dsig = 0.5 * ds * (st->lambda[i - 1] + st->lambda[i]);
        lap->t[i] = lap->t[i - 1] + 2.0 * dsig / (lap->v[i - 1] + lap->v[i]);
        sigma += dsig;
    }
    if (st->closed) {
        /* the last step ends on the line, at the lap's end speed (a flying lap: the speed at station 0) */
        double dsig = 0.5 * ds * (st->lambda[N - 1] + st->lambda[0]);
        lap->lap_time = lap->t[N - 1] + 2.0 * dsig / (lap->v[N - 1] + sqrt(p->u_end));
        sigma += dsig;
    } else {
        lap->lap_time = lap->t[N - 1];
    }
    lap->distance = sigma;
}

/* The lap's stages, with the station coefficients gathered (rbl_profile_run). */
static rbl_status run_stages(rbl_profile *p, rbl_error *err) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    /* speed limit, then the forward and backward curves from its minimum */
    size_t imin = 0;
    rbl_status s = speed_limits(p, &imin, err);
    if (s) return s;
    pass_start ps = pass_starts(p, imin);
    if (p->opt.integrator == RBL_INTEGRATOR_CVODE) {
        s = cvode_passes(p, ps, err);
        if (s) return s;
    } else {
        grid_passes(p, ps);
    }
    /* jerk Levels: the exits from the braking curves, re-run from the vehicle's state */
    if (p->opt.jerk != RBL_JERK_NONE) {
        s = prof_exit_merge(p, err);
        if (s) return s;
    }
    /* the merged profile (u in lap.jerk_y as scratch until the channels overwrite it) and its time */
    double *u = p->lap.jerk_y;
    merge_curves(p, u);
    p->u_end = u[0];
    /* a lap from a given speed at s = 0: the launch curve joined to the flying profile */
    if (p->opt.v_start >= 0.0) {
        s = prof_launch(p, u, err);
        if (s) return s;
    }
    speeds_and_time(p, u);
    /* the baseline of the optimiser's local re-evaluations (flying laps only) */
    memcpy(p->lam_base, st->lambda, st->count * sizeof(double));
    p->base_valid = p->opt.jerk == RBL_JERK_NONE && p->opt.integrator == RBL_INTEGRATOR_GRID && p->opt.v_start < 0.0;
    if (p->opt.channels) prof_fill_channels(p);
    return RBL_OK;
}

rbl_status rbl_profile_run(rbl_profile *p, rbl_error *err) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    if (p->opt.integrator == RBL_INTEGRATOR_EXPLICIT && p->opt.jerk != RBL_JERK_NONE)
        return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "Level 0 (--jerk none)",
                             "the explicit integrator is for Level 0 only");
    if (p->opt.integrator == RBL_INTEGRATOR_CVODE && !(p->opt.rtol >= 1e-14 && p->opt.rtol < 1.0))
        return rbl_error_set(err, RBL_ERR_VALUE, NULL, -1, "1e-14 <= rtol < 1", "CVODE's relative tolerance rtol = %g",
                             p->opt.rtol);
    reset_run(p);
    /* the station coefficients, gathered once for the run (the path does not change while it runs), marking the
     * stations whose stored speed limit was computed at the same ones (vlim_same) */
    int reuse = vlim_reusable(p);
    for (size_t i = 0; i < st->count; ++i) {
        coef c;
        station_coef(st, i, &c);
        p->vlim_same[i] = reuse && memcmp(&c, &p->coefs[i], sizeof c) == 0;
        if (!p->vlim_same[i]) p->coefs[i] = c;
    }
    p->vlim_key = vlim_class(&p->opt);
    p->vlim_veh = p->veh;
    p->vlim_cap = p->opt.v_cap;
    p->coefs_live = 1;
    rbl_status s = run_stages(p, err);
    p->coefs_live = 0;
    return s;
}
