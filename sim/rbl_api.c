/* The public C API (<ribbonlap/ribbonlap.h>): the CLI's commands as calls, in the file conventions.
 *
 * Every call goes through the same functions as the CLI's command (rbl_sim_make_path, rbl_sim_run_lap,
 * rbl_sim_summary_json, rbl_optimize, rbl_boundary_check), so a lap through the facade is the CLI's lap on
 * the same inputs. The only conversion is the sign of the lateral quantities at the boundary: a path's n, n'
 * and n'' are turned from the file's "+ left" into the model's "+ right" on the way in, and the channels
 * into the file's signs on the way out (rbl_lap_channel_row, shared with the channel CSV writer). */
#include "rbl_api_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_fcl.h"
#include "rbl_math.h"
#include "rbl_optimize.h"
#include "rbl_road_build.h"
#include "rbl_road_input.h"
#include "rbl_time.h"
#include "rbl_vehicle_keys.h"

/* Clear a caller's error (may be NULL) at the start of a call. */
static void clear(ribbonlap_error *e) {
    if (e) memset(e, 0, sizeof *e);
}

static ribbonlap_status fail_nomem(ribbonlap_error *e) {
    rbl_error err;
    rbl_error_set(&err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    return rbl_api_fail(e, &err);
}

/* ---- roads ---- */

static ribbonlap_status wrap_road(rbl_road *road, const char *file, ribbonlap_road **out, ribbonlap_error *e) {
    ribbonlap_road *r = calloc(1, sizeof *r);
    if (!r) {
        rbl_road_destroy(road);
        return fail_nomem(e);
    }
    r->road = road;
    snprintf(r->file, sizeof r->file, "%s", file ? file : "");
    *out = r;
    return RIBBONLAP_OK;
}

ribbonlap_status ribbonlap_road_read(const char *file, ribbonlap_road **out, ribbonlap_error *e) {
    *out = NULL;
    clear(e);
    rbl_error err;
    rbl_road *road = NULL;
    if (rbl_road_read(file, -1, &road, &err)) return rbl_api_fail(e, &err);
    return wrap_road(road, file, out, e);
}

ribbonlap_road_build_options ribbonlap_road_build_options_default(void) {
    ribbonlap_road_build_options o;
    memset(&o, 0, sizeof o);
    o.step = rbl_road_build_options_default().step;
    return o;
}

ribbonlap_status ribbonlap_road_build(const char *const *files, size_t file_count,
                                      const ribbonlap_road_build_options *options, ribbonlap_road **out,
                                      ribbonlap_error *e) {
    *out = NULL;
    clear(e);
    ribbonlap_road_build_options o = options ? *options : ribbonlap_road_build_options_default();
    rbl_error err;
    if (file_count < 1 || file_count > 2) {
        rbl_error_set(&err, RBL_ERR_USAGE, NULL, -1, "one or two input files", "%zu files", file_count);
        return rbl_api_fail(e, &err);
    }
    /* the flags of 'road build' into the modules' options */
    rbl_input_options in = rbl_input_options_default();
    in.width = o.width;
    in.has_origin = o.has_origin;
    in.origin_lat = o.origin_lat;
    in.origin_lon = o.origin_lon;
    in.dem = o.dem;
    in.flat = o.flat;
    in.layer = o.layer;
    in.features[0] = o.feature[0];
    in.features[1] = o.feature[1];
    rbl_road_build_options bo = rbl_road_build_options_default();
    bo.step = o.step;
    bo.flat = o.flat;
    bo.open = o.open;
    bo.allow_crossing = o.allow_crossing;
    if (!(o.step >= 0.1 && o.step <= 50.0)) {
        rbl_error_set(&err, RBL_ERR_USAGE, NULL, -1, "a step in [0.1, 50] m", "step = %g", o.step);
        return rbl_api_fail(e, &err);
    }
    if (o.flat && o.dem) {
        rbl_error_set(&err, RBL_ERR_USAGE, NULL, -1, NULL, "flat and dem exclude each other");
        return rbl_api_fail(e, &err);
    }
    /* edges -> fitted ribbon, as the CLI builds it */
    rbl_edges edges;
    if (rbl_edges_read(files, file_count, &in, &edges, &err)) return rbl_api_fail(e, &err);
    rbl_road *road = NULL;
    rbl_road_build_report rep;
    rbl_status st = rbl_road_build(&edges, &bo, &road, &rep, &err);
    rbl_edges_free(&edges);
    if (st) return rbl_api_fail(e, &err);
    return wrap_road(road, NULL, out, e);
}

ribbonlap_status ribbonlap_road_write(const ribbonlap_road *road, const char *file, ribbonlap_error *e) {
    clear(e);
    rbl_error err;
    return rbl_road_write(road->road, file, 0.0, &err) ? rbl_api_fail(e, &err) : RIBBONLAP_OK;
}

void ribbonlap_road_destroy(ribbonlap_road *road) {
    if (!road) return;
    rbl_road_destroy(road->road);
    free(road);
}

double ribbonlap_road_length(const ribbonlap_road *road) { return rbl_road_length(road->road); }
int ribbonlap_road_closed(const ribbonlap_road *road) { return rbl_road_closed(road->road); }
size_t ribbonlap_road_node_count(const ribbonlap_road *road) { return rbl_road_node_count(road->road); }

void ribbonlap_road_eval(const ribbonlap_road *road, const double *s, size_t count, ribbonlap_road_sample *out) {
    size_t hint = 0;
    for (size_t i = 0; i < count; ++i) {
        /* the internal NED frame and yaw into ENU and the file's angles (rbl_road_read's inverse) */
        rbl_road_point p;
        rbl_road_eval(road->road, s[i], &p, &hint);
        double enu[3];
        rbl_ned_to_enu(p.pos, enu);
        ribbonlap_road_sample *o = &out[i];
        o->s = p.s;
        o->x = enu[0];
        o->y = enu[1];
        o->z = enu[2];
        o->theta = RBL_PI / 2 - p.theta;
        o->mu = -p.mu;
        o->phi = p.phi;
        o->w_left = p.w_left;
        o->w_right = p.w_right;
    }
}

/* ---- vehicles ---- */

ribbonlap_status ribbonlap_vehicle_load(const char *file, const char *const *set, size_t set_count,
                                        ribbonlap_vehicle **out, ribbonlap_error *e) {
    *out = NULL;
    clear(e);
    rbl_error err;
    rbl_vehicle_def def;
    rbl_status st = rbl_vehicle_def_load(file, &def, &err);
    if (st) return rbl_api_fail(e, &err);
    if (set_count) st = rbl_sim_apply_set(&def, set, (int)set_count, file, &err);
    rbl_vehicle *veh = st ? NULL : rbl_vehicle_create(&def);
    rbl_vehicle_def_free(&def);
    if (st) return rbl_api_fail(e, &err);
    ribbonlap_vehicle *v = veh ? calloc(1, sizeof *v) : NULL;
    if (!v) {
        rbl_vehicle_destroy(veh);
        return fail_nomem(e);
    }
    v->vehicle = veh;
    snprintf(v->file, sizeof v->file, "%s", file);
    *out = v;
    return RIBBONLAP_OK;
}

void ribbonlap_vehicle_destroy(ribbonlap_vehicle *vehicle) {
    if (!vehicle) return;
    rbl_vehicle_destroy(vehicle->vehicle);
    free(vehicle);
}

void ribbonlap_envelope_query(const ribbonlap_vehicle *vehicle, double v, double g_tilde, double ay_tilde,
                              ribbonlap_envelope_point *out) {
    /* the model's ay~ is + right */
    rbl_bounds b;
    rbl_vehicle_bounds(vehicle->vehicle, v, g_tilde, -ay_tilde, &b);
    out->ax_max = b.ax_max;
    out->ax_min = b.ax_min;
    out->limit_max = rbl_limit_name(b.limit_max);
    out->limit_min = rbl_limit_name(b.limit_min);
    out->feasible = b.feasible;
    out->gear = b.gear;
    out->engine_rpm = b.engine_rpm;
    out->n_front = b.n_front;
    out->n_rear = b.n_rear;
}

/* ---- runs: a road and vehicle held by the caller, a path and workspace of the call's (or session's) own ---- */

ribbonlap_lap_options ribbonlap_lap_options_default(void) {
    ribbonlap_lap_options o;
    memset(&o, 0, sizeof o);
    o.step = 1.0;
    o.v_start = -1.0;
    return o;
}

/* The options of a lap as rbl_sim_load's inputs (the CLI's flags); RBL_ERR_USAGE for values the CLI refuses. */
static rbl_status lap_inputs(const ribbonlap_road *road, const ribbonlap_vehicle *vehicle,
                             const ribbonlap_lap_options *o, rbl_sim_inputs *in, rbl_error *err) {
    rbl_sim_inputs_default(in);
    in->road_path = road->file[0] ? road->file : NULL;
    in->vehicle_path = vehicle->file;
    in->profile.jerk = (rbl_jerk_level)o->jerk;
    in->profile.integrator = o->integrator == RIBBONLAP_INTEGRATOR_GRID       ? RBL_INTEGRATOR_GRID
                             : o->integrator == RIBBONLAP_INTEGRATOR_EXPLICIT ? RBL_INTEGRATOR_EXPLICIT
                                                                              : RBL_INTEGRATOR_CVODE;
    in->profile.v_start = o->v_start < 0.0 ? -1.0 : o->v_start;
    in->path.step = o->step;
    in->path.wdot = !o->no_wdot;
    in->path.geometry = o->exact_geometry ? RBL_GEOMETRY_EXACT : RBL_GEOMETRY_PAPER;
    in->path.omega_rate = o->omega_rate_nodes ? RBL_OMEGA_RATE_NODES : RBL_OMEGA_RATE_SPLINE;
    in->cog_terms = o->cog_terms;
    in->off_road = o->off_road_warn ? RBL_SIM_OFF_ROAD_WARN : RBL_SIM_OFF_ROAD_ERROR;
    if ((unsigned)o->jerk > RIBBONLAP_JERK_FULL || (unsigned)o->integrator > RIBBONLAP_INTEGRATOR_EXPLICIT)
        return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "jerk 0..2 and integrator 0..2", "jerk %d, integrator %d",
                             (int)o->jerk, (int)o->integrator);
    if (!(o->step >= 0.05 && o->step <= 20.0))
        return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "a step in [0.05, 20] m", "step = %g", o->step);
    if (o->v_start > 150.0)
        return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "v_start in [0, 150] m/s", "v_start = %g", o->v_start);
    if (o->exact_geometry && o->no_wdot)
        return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, NULL,
                             "no_wdot with exact_geometry: the exact form contains the w-dot term");
    if (o->cog_terms && rbl_vehicle_get_def(vehicle->vehicle)->kind != RBL_VEHICLE_MOTORCYCLE)
        return rbl_error_set(err, RBL_ERR_USAGE, vehicle->file, -1, "kind: motorcycle (the CoG height h)",
                             "cog_terms with a vehicle that has no CoG height");
    return RBL_OK;
}

/* Release what a facade run owns (its path and workspace; the road and vehicle are the caller's). */
static void run_release(rbl_sim_run *run) {
    rbl_profile_destroy(run->profile);
    rbl_path_destroy(run->path);
    run->profile = NULL;
    run->path = NULL;
}

/* The path (NULL or count 0: the centreline) on run, n, n' and n'' turned to the model's sign in *buf (grown to
 * 3 count doubles as needed, *cap its size): a new path and workspace, or, when run holds them (a session's),
 * the same ones with the new line (rbl_sim_make_path). */
static rbl_status run_path(rbl_sim_run *run, const ribbonlap_path *path, double **buf, size_t *cap, rbl_error *err) {
    size_t N = path ? path->count : 0;
    if (!N) return rbl_sim_make_path(run, NULL, NULL, NULL, NULL, 0, NULL, err);
    if (3 * N > *cap) {
        double *b = realloc(*buf, 3 * N * sizeof *b);
        if (!b) return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
        *buf = b;
        *cap = 3 * N;
    }
    /* n, n', n'' from "+ left" to the model's "+ right" */
    double *n = *buf, *dn = path->dn ? *buf + N : NULL, *ddn = path->dn ? *buf + 2 * N : NULL;
    for (size_t i = 0; i < N; ++i) {
        n[i] = -path->n[i];
        if (dn) {
            dn[i] = -path->dn[i];
            ddn[i] = path->ddn ? -path->ddn[i] : 0.0;
        }
    }
    return rbl_sim_make_path(run, path->s, n, dn, ddn, N, "path", err);
}

/* A run of road and vehicle with inputs, without a path yet. */
static void run_init(const ribbonlap_road *road, const ribbonlap_vehicle *vehicle, const rbl_sim_inputs *in,
                     rbl_sim_run *run) {
    memset(run, 0, sizeof *run);
    run->road = road->road;
    run->vehicle = vehicle->vehicle;
    run->inputs = *in;
}

/* The run of road and vehicle along path (NULL or count 0: the centreline), with a path and workspace of its own. */
static rbl_status run_make(const ribbonlap_road *road, const ribbonlap_vehicle *vehicle, const ribbonlap_path *path,
                           const rbl_sim_inputs *in, rbl_sim_run *run, rbl_error *err) {
    run_init(road, vehicle, in, run);
    double *buf = NULL;
    size_t cap = 0;
    rbl_status st = run_path(run, path, &buf, &cap, err);
    free(buf);
    if (st) run_release(run);
    return st;
}

/* The summary of a run's lap as the CLI's --summary members, with the version and the evaluator. */
static void lap_summary(rbl_text *t, const rbl_sim_run *run, const rbl_lap *lap, const char *evaluator, double sec) {
    rbl_json_begin(t);
    rbl_sim_summary_json(t, run, lap);
    rbl_json_number(t, "run_seconds", sec);
    rbl_json_string(t, "lap_time_evaluator", evaluator);
    rbl_json_string(t, "ribbonlap_version", rbl_version());
}

/* A result from a run's lap and a finished summary text. */
static ribbonlap_status finish(const rbl_sim_run *run, rbl_text *t, size_t extra_count, const char *const *names,
                               const char *const *units, const double *const *extra, ribbonlap_result **out,
                               ribbonlap_error *e) {
    rbl_json_end(t);
    *out = t->failed ? NULL
                     : rbl_api_result_make(rbl_profile_lap(run->profile), run->path, extra_count, names, units, extra,
                                           t->data);
    rbl_text_free(t);
    return *out ? RIBBONLAP_OK : fail_nomem(e);
}

/* ---- sessions: one workspace for many laps ---- */

/* A session: the run of its road, vehicle and inputs, whose path and workspace (NULL until the first lap)
 * every lap reuses, and the buffer of a path's offsets in the model's sign. */
struct ribbonlap_session {
    rbl_sim_run run; /* road and vehicle borrowed; path and profile owned */
    double *buf;     /* cap doubles: n, n', n'' of the last path */
    size_t cap;
};

ribbonlap_status ribbonlap_session_create(const ribbonlap_road *road, const ribbonlap_vehicle *vehicle,
                                          const ribbonlap_lap_options *options, ribbonlap_session **out,
                                          ribbonlap_error *e) {
    *out = NULL;
    clear(e);
    ribbonlap_lap_options o = options ? *options : ribbonlap_lap_options_default();
    rbl_error err;
    rbl_sim_inputs in;
    if (lap_inputs(road, vehicle, &o, &in, &err)) return rbl_api_fail(e, &err);
    ribbonlap_session *s = calloc(1, sizeof *s);
    if (!s) return fail_nomem(e);
    /* the workspace is built by the first lap, on its path (a one-shot lap builds it once, as before) */
    run_init(road, vehicle, &in, &s->run);
    *out = s;
    return RIBBONLAP_OK;
}

void ribbonlap_session_destroy(ribbonlap_session *s) {
    if (!s) return;
    run_release(&s->run);
    free(s->buf);
    free(s);
}

ribbonlap_status ribbonlap_session_lap(ribbonlap_session *s, const ribbonlap_path *path, ribbonlap_result **out,
                                       ribbonlap_error *e) {
    *out = NULL;
    clear(e);
    rbl_error err;
    rbl_sim_run *run = &s->run;
    if (run_path(run, path, &s->buf, &s->cap, &err)) {
        /* a path made without its workspace is not kept (the next lap makes both) */
        if (!run->profile) run_release(run);
        return rbl_api_fail(e, &err);
    }
    /* the lap with the CLI's fallback where CVODE fails, silently (the evaluator is in the summary) */
    double t0 = rbl_seconds();
    const char *evaluator;
    rbl_status st = rbl_sim_run_lap(run, "lap", NULL, &evaluator, &err);
    double sec = rbl_seconds() - t0;
    if (st) return rbl_api_fail(e, &err);
    rbl_text t;
    rbl_text_init(&t);
    lap_summary(&t, run, rbl_profile_lap(run->profile), evaluator, sec);
    return finish(run, &t, 0, NULL, NULL, NULL, out, e);
}

ribbonlap_status ribbonlap_lap(const ribbonlap_road *road, const ribbonlap_vehicle *vehicle,
                               const ribbonlap_path *path, const ribbonlap_lap_options *options,
                               ribbonlap_result **out, ribbonlap_error *e) {
    /* a session of one lap: the same code path as every session's lap */
    ribbonlap_session *s = NULL;
    *out = NULL;
    ribbonlap_status rs = ribbonlap_session_create(road, vehicle, options, &s, e);
    if (!rs) rs = ribbonlap_session_lap(s, path, out, e);
    ribbonlap_session_destroy(s);
    return rs;
}

/* ---- the optimiser ---- */

ribbonlap_optimize_options ribbonlap_optimize_options_default(void) {
    rbl_optimize_options d = rbl_optimize_options_default();
    ribbonlap_optimize_options o;
    memset(&o, 0, sizeof o);
    o.jerk = RIBBONLAP_JERK_NONE;
    o.margin = -1.0;
    o.knot_spacing = d.knot_spacing;
    o.max_iterations = d.max_iterations;
    o.tolerance = d.tolerance;
    o.step = 1.0;
    o.init = RIBBONLAP_INIT_MINCURV;
    /* (the CLI's two coarse stages: with 0 here the library's default was one stage, 126.290 against the CLI's
     * 126.039 s on Mugello at Level 0, 127.690 against 126.719 s at Level 1) */
    o.coarse_to_fine = d.coarse_to_fine;
    o.multi_start = d.multi_start;
    return o;
}

/* The given start's offsets at the stations of run's path (model sign), malloc'd into *init_n. */
static rbl_status start_offsets(const ribbonlap_road *road, const ribbonlap_vehicle *vehicle,
                                const ribbonlap_path *init, const rbl_sim_inputs *in, const rbl_sim_run *run,
                                double **init_n, rbl_error *err) {
    if (!init || !init->count)
        return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "a start line with init = RIBBONLAP_INIT_GIVEN",
                             "no start line given");
    rbl_sim_run r2;
    rbl_status st = run_make(road, vehicle, init, in, &r2, err);
    if (st) return st;
    size_t N = rbl_path_get(run->path)->count;
    *init_n = malloc(N * sizeof **init_n);
    if (!*init_n) st = rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    else memcpy(*init_n, rbl_path_get(r2.path)->n, N * sizeof **init_n);
    run_release(&r2);
    return st;
}

ribbonlap_status ribbonlap_optimize(const ribbonlap_road *road, const ribbonlap_vehicle *vehicle,
                                    const ribbonlap_optimize_options *options, const ribbonlap_path *init,
                                    ribbonlap_result **out, ribbonlap_error *e) {
    *out = NULL;
    clear(e);
    ribbonlap_optimize_options o = options ? *options : ribbonlap_optimize_options_default();
    ribbonlap_lap_options lo = ribbonlap_lap_options_default();
    lo.jerk = o.jerk;
    lo.step = o.step;
    /* the options of 'ribbonlap optimize' */
    rbl_optimize_options oo = rbl_optimize_options_default();
    oo.jerk = (rbl_jerk_level)o.jerk;
    oo.margin = o.margin;
    oo.knot_spacing = o.knot_spacing;
    oo.max_iterations = o.max_iterations;
    oo.tolerance = o.tolerance;
    oo.adaptive_knots = o.adaptive_knots;
    oo.coarse_to_fine = o.coarse_to_fine;
    oo.multi_start = o.multi_start;
    oo.init = o.init == RIBBONLAP_INIT_CENTRE ? RBL_INIT_CENTRE : (o.init == RIBBONLAP_INIT_GIVEN ? RBL_INIT_GIVEN : RBL_INIT_MINCURV);
    rbl_error err;
    rbl_sim_inputs in;
    rbl_sim_run run;
    if (lap_inputs(road, vehicle, &lo, &in, &err) || run_make(road, vehicle, NULL, &in, &run, &err))
        return rbl_api_fail(e, &err);
    double *init_n = NULL;
    rbl_status st = RBL_OK;
    if (oo.init == RBL_INIT_GIVEN) st = start_offsets(road, vehicle, init, &in, &run, &init_n, &err);
    /* the descent, then the evaluation as 'lap --path' runs it on the written line, and the boundaries */
    rbl_optimize_result res;
    if (!st) st = rbl_optimize(run.road, run.vehicle, run.path, init_n, &oo, NULL, &res, &err);
    free(init_n);
    const char *evaluator = "CVODE";
    if (!st) st = rbl_path_round_to_channels(run.path, &err);
    if (!st) st = rbl_sim_run_lap(&run, "optimize", NULL, &evaluator, &err);
    rbl_boundary_report br;
    if (!st) st = rbl_boundary_check(run.road, run.path, rbl_profile_lap(run.profile), run.vehicle, &br, &err);
    if (!st && br.interval_count > 0)
        st = rbl_error_set(&err, RBL_ERR_GEOMETRY, NULL, -1, "a line inside the track boundaries",
                           "the optimised line touches or crosses the boundary on %zu interval(s), first at s = %.1f m",
                           br.interval_count, br.intervals[0].s_start);
    ribbonlap_status rs;
    if (st) {
        rs = rbl_api_fail(e, &err);
    } else {
        rbl_text t;
        rbl_text_init(&t);
        lap_summary(&t, &run, rbl_profile_lap(run.profile), evaluator, res.seconds);
        rbl_sim_optimize_json(&t, &res, &br);
        rs = finish(&run, &t, 0, NULL, NULL, NULL, out, e);
    }
    run_release(&run);
    return rs;
}

/* ---- the boundary check ---- */

ribbonlap_status ribbonlap_check(const ribbonlap_road *road, const ribbonlap_vehicle *vehicle,
                                 const ribbonlap_path *path, const ribbonlap_lap_options *options,
                                 ribbonlap_check_report *out, ribbonlap_error *e) {
    memset(out, 0, sizeof *out);
    clear(e);
    ribbonlap_lap_options o = options ? *options : ribbonlap_lap_options_default();
    rbl_error err;
    rbl_sim_inputs in;
    rbl_sim_run run;
    if (lap_inputs(road, vehicle, &o, &in, &err)) return rbl_api_fail(e, &err);
    in.off_road = RBL_SIM_OFF_ROAD_ALLOW; /* the check reports where the path leaves the road itself */
    if (run_make(road, vehicle, path, &in, &run, &err)) return rbl_api_fail(e, &err);
    /* the lean of the lap when it runs (as 'ribbonlap check'), else upright */
    const rbl_lap *lap = NULL;
    const char *evaluator;
    if (rbl_sim_run_lap(&run, "check", NULL, &evaluator, &err) == RBL_OK) lap = rbl_profile_lap(run.profile);
    rbl_boundary_report br;
    rbl_status st = rbl_boundary_check(run.road, run.path, lap, run.vehicle, &br, &err);
    run_release(&run);
    if (st) return rbl_api_fail(e, &err);
    out->stations = br.stations;
    out->min_clearance = br.min_clearance;
    out->s_min_clearance = br.s_min_clearance;
    out->interval_count = br.interval_count;
    if (br.interval_count) {
        out->first_s_start = br.intervals[0].s_start;
        out->first_s_end = br.intervals[0].s_end;
        out->first_side = -br.intervals[0].side; /* the model's -1 left wall is the file's +1 */
    }
    return RIBBONLAP_OK;
}

/* ---- the cross-check of an OCP ---- */

/* The OCP's speeds at the stations, their difference from the QSS lap and the summary's statistics. */
static void ocp_compare(const rbl_path_stations *st, const rbl_lap *lap, const ribbonlap_ocp *o, double *v_ocp,
                        double *dv, rbl_text *t) {
    size_t N = st->count, hint = 0;
    double rms = 0.0, dmax = -INFINITY, dmin = INFINITY, T = 0.0;
    for (size_t i = 0; i < N; ++i) {
        v_ocp[i] = rbl_sim_ocp_speed_at(o->s, o->v, o->count, st->s[i], st->length, st->closed, &hint);
        dv[i] = v_ocp[i] - lap->v[i];
        rms += dv[i] * dv[i];
        dmax = fmax(dmax, dv[i]);
        dmin = fmin(dmin, dv[i]);
    }
    /* the OCP's time along the same stations: dt = dsigma / mean speed, closed laps back to the line */
    size_t last = st->closed ? N : N - 1;
    for (size_t i = 0; i < last; ++i) {
        size_t j = i + 1 < N ? i + 1 : 0;
        T += st->ds * (st->lambda[i] + st->lambda[j]) / (v_ocp[i] + v_ocp[j]);
    }
    rbl_json_number(t, "qss_lap_time_s", lap->lap_time);
    rbl_json_number(t, "ocp_lap_time_s", T);
    rbl_json_number(t, "dv_rms_mps", sqrt(rms / (double)N));
    rbl_json_number(t, "dv_max_mps", dmax);
    rbl_json_number(t, "dv_min_mps", dmin);
}

ribbonlap_status ribbonlap_crosscheck(const ribbonlap_road *road, const ribbonlap_vehicle *vehicle,
                                      const ribbonlap_ocp *ocp, const ribbonlap_lap_options *options,
                                      ribbonlap_result **out, ribbonlap_error *e) {
    *out = NULL;
    clear(e);
    ribbonlap_lap_options o = options ? *options : ribbonlap_lap_options_default();
    rbl_error err;
    if (ocp->count < 4) {
        rbl_error_set(&err, RBL_ERR_VALUE, NULL, -1, "an OCP result of at least 4 points", "%zu points", ocp->count);
        return rbl_api_fail(e, &err);
    }
    for (size_t i = 0; i < ocp->count; ++i)
        if (!(ocp->v[i] > 0.0 && ocp->v[i] < 200.0)) {
            rbl_error_set(&err, RBL_ERR_VALUE, NULL, (long)i, "0 < v < 200 m/s", "v = %g", ocp->v[i]);
            return rbl_api_fail(e, &err);
        }
    rbl_sim_inputs in;
    rbl_sim_run run;
    ribbonlap_path path = {ocp->s, ocp->n, NULL, NULL, ocp->count};
    if (lap_inputs(road, vehicle, &o, &in, &err)) return rbl_api_fail(e, &err);
    in.off_road = RBL_SIM_OFF_ROAD_WARN; /* the OCP's line is reported, not refused */
    if (run_make(road, vehicle, &path, &in, &run, &err)) return rbl_api_fail(e, &err);
    /* the inner stage on the OCP's path (no fallback, as 'ribbonlap crosscheck'), then the comparison */
    double t0 = rbl_seconds();
    rbl_status st = rbl_profile_run(run.profile, &err);
    double sec = rbl_seconds() - t0;
    size_t N = rbl_path_get(run.path)->count;
    double *buf = st ? NULL : malloc(2 * N * sizeof *buf);
    ribbonlap_status rs;
    if (st) {
        rs = rbl_api_fail(e, &err);
    } else if (!buf) {
        rs = fail_nomem(e);
    } else {
        rbl_text t;
        rbl_text_init(&t);
        const rbl_lap *lap = rbl_profile_lap(run.profile);
        lap_summary(&t, &run, lap, in.profile.integrator == RBL_INTEGRATOR_GRID ? "station grid" : "CVODE", sec);
        ocp_compare(rbl_path_get(run.path), lap, ocp, buf, buf + N, &t);
        static const char *const names[] = {"v_ocp_mps", "dv_mps"}, *const units[] = {"m/s", "m/s"};
        const double *cols[] = {buf, buf + N};
        rs = finish(&run, &t, 2, names, units, cols, out, e);
    }
    free(buf);
    run_release(&run);
    return rs;
}
