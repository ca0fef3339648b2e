#define _POSIX_C_SOURCE 200809L
#include "rbl_sim.h"

#include "rbl_lap_figures.h"

#include <errno.h>
#include <sys/stat.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_csv.h"
#include "rbl_fcl.h"
#include "rbl_optimize.h"
#include "rbl_vehicle_keys.h"

void rbl_sim_inputs_default(rbl_sim_inputs *in) {
    memset(in, 0, sizeof *in);
    in->path = rbl_path_options_default();
    in->profile = rbl_profile_options_default();
}

int rbl_sim_parse_jerk(const char *s, rbl_jerk_level *out) {
    if (!s) return 0;
    if (strcmp(s, "none") == 0) *out = RBL_JERK_NONE;
    else if (strcmp(s, "long") == 0) *out = RBL_JERK_LONG;
    else if (strcmp(s, "full") == 0) *out = RBL_JERK_FULL;
    else return -1;
    return 0;
}

const char *rbl_sim_jerk_name(rbl_jerk_level j) {
    return j == RBL_JERK_FULL ? "full" : (j == RBL_JERK_LONG ? "long" : "none");
}

void rbl_sim_free(rbl_sim_run *run) {
    rbl_profile_destroy(run->profile);
    rbl_path_destroy(run->path);
    rbl_vehicle_destroy(run->vehicle);
    rbl_road_destroy(run->road);
    memset(run, 0, sizeof *run);
}

/* A path file's points: inside the edges, and not past one lap (closed) or the road's end (open). */
static rbl_status check_path_points(const rbl_sim_run *run, const char *file, const double *s, const double *n,
                                    size_t count, rbl_error *err) {
    double L = rbl_road_length(run->road), step = run->inputs.path.step;
    int closed = rbl_road_closed(run->road);
    double s_end = (closed ? s[0] : 0.0) + L + 0.5 * step;
    for (size_t k = 0; k < count; ++k) {
        if (s[k] > s_end)
            return rbl_error_set(err, RBL_ERR_VALUE, file, rbl_path_file_line(file, k),
                                 closed ? "one lap of the path (s within one road length of its first row)"
                                        : "a path within the road (s up to its length)",
                                 "s = %.1f m is past %s (%.1f m; the file covers %.2f road lengths)", s[k],
                                 closed ? "one lap" : "the road's end", L, (s[count - 1] - s[0]) / L);
        if (run->inputs.off_road == RBL_SIM_OFF_ROAD_ALLOW) continue;
        rbl_road_point p;
        rbl_road_eval(run->road, s[k], &p, NULL);
        if (n[k] > p.w_right + 1e-6 || -n[k] > p.w_left + 1e-6)
            return rbl_error_set(err, RBL_ERR_GEOMETRY, file, rbl_path_file_line(file, k), "a path inside the track edges",
                                 "n_m = %.3f at s = %.1f m is off the road (edges at %.3f and %.3f)", -n[k], s[k],
                                 p.w_left, -p.w_right);
    }
    return RBL_OK;
}

/* The path at every station of the lap, not only at its file's points (a spline through few points can
 * swing off the road between them): the stations beyond an edge, the first and the worst. */
static rbl_status check_path_stations(rbl_sim_run *run, const char *file, rbl_error *err) {
    const rbl_path_stations *st = rbl_path_get(run->path);
    rbl_sim_off_road *o = &run->off_road;
    o->count = 0;
    o->first = o->worst = -1;
    o->distance = 0.0;
    for (size_t i = 0; i < st->count; ++i) {
        double beyond = fmax(st->n[i] - st->w_right[i], -st->n[i] - st->w_left[i]);
        if (!(beyond > 1e-6)) continue;
        if (o->count++ == 0) o->first = (long)i;
        if (beyond > o->distance) {
            o->distance = beyond;
            o->worst = (long)i;
        }
    }
    if (o->count == 0 || run->inputs.off_road != RBL_SIM_OFF_ROAD_ERROR) return RBL_OK;
    return rbl_error_set(err, RBL_ERR_GEOMETRY, file, -1, "a path inside the track edges at every station (or lap --off-road warn)",
                         "the path leaves the road at %ld of %zu stations: first at s = %.1f m, worst %.3f m beyond "
                         "the edge at s = %.1f m", o->count, st->count, st->s[o->first], o->distance, st->s[o->worst]);
}

rbl_status rbl_sim_load(const rbl_sim_inputs *in, rbl_sim_run *run, rbl_error *err) {
    memset(run, 0, sizeof *run);
    run->inputs = *in;
    rbl_status st = rbl_road_read(in->road_path, -1, &run->road, err);
    if (st) return st;
    rbl_vehicle_def def;
    st = rbl_vehicle_def_load(in->vehicle_path, &def, err);
    if (!st && in->set_count) {
        st = rbl_sim_apply_set(&def, in->set, in->set_count, in->vehicle_path, err);
        if (st) rbl_vehicle_def_free(&def);
    }
    if (st) {
        rbl_sim_free(run);
        return st;
    }
    if (in->cog_terms && def.kind != RBL_VEHICLE_MOTORCYCLE) {
        rbl_vehicle_def_free(&def);
        rbl_sim_free(run);
        return rbl_error_set(err, RBL_ERR_USAGE, in->vehicle_path, -1, "kind: motorcycle (the CoG height h)",
                             "--cog-terms with a vehicle that has no CoG height");
    }
    run->vehicle = rbl_vehicle_create(&def);
    rbl_vehicle_def_free(&def);
    if (!run->vehicle) {
        rbl_sim_free(run);
        return rbl_error_set(err, RBL_ERR_NOMEM, in->vehicle_path, -1, NULL, "out of memory");
    }
    double *s = NULL, *n = NULL, *dn = NULL, *ddn = NULL;
    size_t count = 0;
    if (in->path_path) {
        /* a line of plan positions (x_m, y_m) is expressed over this road; otherwise n(s) as written */
        if (rbl_path_file_is_xy(in->path_path))
            st = rbl_path_read_xy(in->path_path, run->road, in->path.step, &s, &n, &dn, &ddn, &count, err);
        else
            st = rbl_path_read_derivatives(in->path_path, &s, &n, &dn, &ddn, &count, err);
        if (st) {
            rbl_sim_free(run);
            return st;
        }
    }
    st = rbl_sim_make_path(run, s, n, dn, ddn, count, in->path_path, err);
    free(s);
    free(n);
    free(dn);
    free(ddn);
    if (st) rbl_sim_free(run);
    return st;
}

rbl_status rbl_sim_make_path(rbl_sim_run *run, const double *s, const double *n, const double *dn,
                             const double *ddn, size_t count, const char *label, rbl_error *err) {
    const rbl_sim_inputs *in = &run->inputs;
    const rbl_vehicle_def *def = rbl_vehicle_get_def(run->vehicle);
    rbl_status st = RBL_OK;
    /* the path must stay on the road, within one lap */
    if (count) st = check_path_points(run, label, s, n, count, err);
    rbl_path_options po = in->path;
    if (in->cog_terms) po.cog_height = def->cog_height;
    po.gravity = def->gravity;
    /* a file with n' and n'' (written by lap and optimize) is rebuilt exactly: quintic Hermite, the given
     * values at coinciding stations; a file with n alone through a periodic cubic spline. A run that holds
     * a path and workspace already (a session's) keeps them: the new line replaces the old one in place */
    int reuse = run->path && run->profile;
    if (!st && reuse && !dn) st = rbl_path_set_line(run->path, s, n, count, err);
    if (!st && !reuse) st = rbl_path_create(run->road, s, n, dn ? 0 : count, &po, &run->path, err);
    if (!st && dn) rbl_path_set_hermite(run->path, s, n, dn, ddn, count);
    if (st) {
        if (err && !err->file[0] && label) snprintf(err->file, sizeof err->file, "%s", label);
        return st;
    }
    if (count) {
        st = check_path_stations(run, label, err);
        if (st) return st;
    } else {
        run->off_road.count = 0;
        run->off_road.first = run->off_road.worst = -1;
        run->off_road.distance = 0.0;
    }
    if (reuse) return RBL_OK;
    run->profile = rbl_profile_create(run->path, run->vehicle, &in->profile);
    if (!run->profile)
        return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory for the profile workspace");
    return RBL_OK;
}

rbl_status rbl_sim_apply_set(rbl_vehicle_def *def, const char *const *set, int count, const char *file, rbl_error *err) {
    for (int k = 0; k < count; ++k) {
        /* KEY=VALUE, the value a number in the vehicle file's units */
        const char *eq = strchr(set[k], '=');
        char key[64];
        double v;
        if (!eq || eq == set[k] || (size_t)(eq - set[k]) >= sizeof key || rbl_parse_double(eq + 1, &v) != 0)
            return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "KEY=NUMBER, e.g. chassis.mass=260", "--set %s", set[k]);
        snprintf(key, sizeof key, "%.*s", (int)(eq - set[k]), set[k]);
        /* (errors name the option, not the file: the file was valid as it was) */
        char label[600];
        snprintf(label, sizeof label, "--set %s", set[k]);
        rbl_status st = rbl_vehicle_key_set(def, key, v, label, err);
        if (st) return st;
    }
    char label[600];
    snprintf(label, sizeof label, count == 1 ? "--set %s" : "%s with its --set values", count == 1 ? set[0] : file);
    return rbl_vehicle_def_validate(def, label, err);
}

double rbl_sim_ocp_speed_at(const double *s, const double *v, size_t n, double at, double L, int closed, size_t *hint) {
    size_t k = *hint < n ? *hint : 0;
    if (closed) at = s[0] + fmod(fmod(at - s[0], L) + L, L);
    if (at <= s[0]) return v[0];
    while (k > 0 && s[k] > at) --k;
    while (k + 1 < n && s[k + 1] <= at) ++k;
    *hint = k;
    if (k + 1 < n) return v[k] + (at - s[k]) / (s[k + 1] - s[k]) * (v[k + 1] - v[k]);
    if (!closed) return v[n - 1];
    double s1 = s[0] + L; /* between the last row and the first one a lap on */
    return s1 > s[k] ? v[k] + (at - s[k]) / (s1 - s[k]) * (v[0] - v[k]) : v[k];
}

static void print_step_check(FILE *f, const rbl_sim_run *run, const rbl_lap *lap);
static double step_change_percent(const rbl_sim_run *run, const rbl_lap *lap);
static int step_unconverged(const rbl_sim_run *run, const rbl_lap *lap);

void rbl_sim_print_summary(FILE *f, const rbl_sim_run *run, const rbl_lap *lap, double seconds) {
    const rbl_path_stations *st = rbl_path_get(run->path);
    fprintf(f, "lap time    %.3f s  (jerk %s, %zu stations every %.3f m, %.2f ms)\n", lap->lap_time,
            rbl_sim_jerk_name(run->inputs.profile.jerk), st->count, st->ds, 1e3 * seconds);
    fprintf(f, "length      %.1f m spine, %.1f m driven\n", st->length, lap->distance);
    size_t imin = 0, imax = 0;
    for (size_t i = 0; i < lap->count; ++i) {
        if (lap->v[i] < lap->v[imin]) imin = i;
        if (lap->v[i] > lap->v[imax]) imax = i;
    }
    fprintf(f, "speed       min %.2f m/s (%.1f km/h) at s = %.0f m, max %.2f m/s (%.1f km/h) at s = %.0f m\n",
            lap->v_min, lap->v_min * 3.6, st->s[imin], lap->v_max, lap->v_max * 3.6, st->s[imax]);
    double aymax = 0.0, gmin = INFINITY, gmax = -INFINITY;
    for (size_t i = 0; i < lap->count; ++i) {
        aymax = fmax(aymax, fabs(lap->ay[i]));
        gmin = fmin(gmin, lap->g_tilde[i]);
        gmax = fmax(gmax, lap->g_tilde[i]);
    }
    fprintf(f, "lateral     max |ay| %.2f g; g~ %.2f .. %.2f g\n", aymax / 9.81, gmin / 9.81, gmax / 9.81);
    if (lap->cvode_steps) fprintf(f, "cvode       %ld steps, %ld rhs evaluations, %ld roots\n", lap->cvode_steps, lap->cvode_rhs, lap->cvode_roots);
    if (run->off_road.count)
        fprintf(f, "warning     path_off_road: %ld stations, first at s = %.1f m, worst %.3f m beyond the edge at s = %.1f m\n",
                run->off_road.count, st->s[run->off_road.first], run->off_road.distance, st->s[run->off_road.worst]);
    for (int w = 0; w < RBL_WARN_COUNT; ++w) {
        if (!lap->warning_count[w]) continue;
        fprintf(f, "warning     %s: %ld stations, first at s = %.1f m", rbl_warning_name((rbl_warning)w),
                lap->warning_count[w], st->s[lap->warning_first[w]]);
        if (w == RBL_WARN_LOW_LOAD)
            fprintf(f, " (g~ below %.2f g), minimum %.2f g at s = %.1f m", run->inputs.profile.low_load / 9.81,
                    lap->warning_value[w] / 9.81, st->s[lap->warning_worst[w]]);
        else if (w == RBL_WARN_JERK && isfinite(lap->warning_value[w]))
            /* the value is the jerk over its limit: say so, a bare number reads as a jerk */
            fprintf(f, ", worst %.2f times the limit at s = %.1f m", lap->warning_value[w], st->s[lap->warning_worst[w]]);
        else if (isfinite(lap->warning_value[w]))
            fprintf(f, ", worst %.3g %s at s = %.1f m", lap->warning_value[w], rbl_warning_unit((rbl_warning)w),
                    st->s[lap->warning_worst[w]]);
        fprintf(f, "\n");
    }
    print_step_check(f, run, lap);
}

void rbl_sim_summary_json(rbl_text *t, const rbl_sim_run *run, const rbl_lap *lap) {
    const rbl_path_stations *st = rbl_path_get(run->path);
    rbl_json_number(t, "lap_time_s", lap->lap_time);
    rbl_json_number(t, "length_m", st->length);
    rbl_json_number(t, "distance_m", lap->distance);
    rbl_json_number(t, "v_min_mps", lap->v_min);
    rbl_json_number(t, "v_max_mps", lap->v_max);
    rbl_json_string(t, "jerk_level", rbl_sim_jerk_name(run->inputs.profile.jerk));
    rbl_json_int(t, "stations", (long)st->count);
    rbl_json_number(t, "station_step_m", st->ds);
    rbl_json_int(t, "apexes", lap->apex_count);
    rbl_json_int(t, "cvode_steps", lap->cvode_steps);
    rbl_json_int(t, "cvode_rhs", lap->cvode_rhs);
    rbl_text_printf(t, ",\n  \"warnings\": {");
    int first = 1;
    if (run->off_road.count) {
        rbl_text_printf(t, "\"path_off_road\": {\"count\": %ld, \"first_s_m\": %.2f, \"worst_s_m\": %.2f, "
                           "\"worst_value\": %.6g, \"unit\": \"m\"}", run->off_road.count, st->s[run->off_road.first],
                        st->s[run->off_road.worst], run->off_road.distance);
        first = 0;
    }
    for (int w = 0; w < RBL_WARN_COUNT; ++w) {
        if (!lap->warning_count[w]) continue;
        /* count, first (lowest s) and worst station with the value there and its unit */
        rbl_text_printf(t, "%s\"%s\": {\"count\": %ld, \"first_s_m\": %.2f, \"worst_s_m\": %.2f", first ? "" : ", ",
                        rbl_warning_name((rbl_warning)w), lap->warning_count[w], st->s[lap->warning_first[w]],
                        st->s[lap->warning_worst[w]]);
        if (isfinite(lap->warning_value[w]))
            rbl_text_printf(t, ", \"worst_value\": %.6g, \"unit\": \"%s\"", lap->warning_value[w],
                            rbl_warning_unit((rbl_warning)w));
        rbl_text_printf(t, "}");
        first = 0;
    }
    if (step_unconverged(run, lap))
        rbl_text_printf(t, "%s\"step_convergence\": {\"half_step_lap_time_s\": %.7f, \"half_step_m\": %.6g, "
                           "\"change_percent\": %.4f}", first ? "" : ", ", run->step_check.lap_time, run->step_check.step,
                        step_change_percent(run, lap));
    rbl_text_printf(t, "}");
    if (run->step_check.state > 0) {
        /* the station-spacing check: the lap at half the spacing, its spacing, the change in per cent */
        rbl_json_number(t, "half_step_lap_time_s", run->step_check.lap_time);
        rbl_json_number(t, "half_step_m", run->step_check.step);
        rbl_json_number(t, "half_step_change_percent", step_change_percent(run, lap));
        rbl_json_bool(t, "step_converged", !step_unconverged(run, lap));
    }
}

void rbl_sim_optimize_json(rbl_text *t, const rbl_optimize_result *res, const rbl_boundary_report *br) {
    rbl_json_number(t, "optimizer_lap_time_s", res->lap_time);
    rbl_json_string(t, "optimizer_evaluator", "station grid"); /* (also the starts' and the optimisations' figures) */
    rbl_json_number(t, "centreline_lap_time_s", res->centreline_lap_time);
    rbl_json_number(t, "mincurv_lap_time_s", res->mincurv_lap_time);
    rbl_json_string(t, "starts_evaluator", "station grid");
    rbl_text_printf(t, ",\n  \"starts\": [");
    for (int k = 0; k < res->start_count; ++k)
        rbl_text_printf(t, "%s{\"name\": \"%s\", \"lap_time_s\": %.6f, \"min_clearance_m\": %.4f, \"feasible\": %s}",
                        k ? ", " : "", res->starts[k].name, res->starts[k].lap_time, res->starts[k].min_clearance,
                        res->starts[k].feasible ? "true" : "false");
    rbl_text_printf(t, "]");
    rbl_text_printf(t, ",\n  \"optimisations\": [");
    for (int k = 0; k < res->descent_count; ++k)
        rbl_text_printf(t, "%s{\"start\": \"%s\", \"optimizer_lap_time_s\": %.6f, \"returned\": %s}", k ? ", " : "",
                        res->descent_start[k], res->descent_lap_time[k], k == res->descent_returned ? "true" : "false");
    rbl_text_printf(t, "]");
    rbl_json_string(t, "start_used", res->start_index >= 0 ? res->starts[res->start_index].name : "");
    rbl_json_string(t, "returned", res->returned_start >= 0 ? res->starts[res->returned_start].name : "descent");
    rbl_json_int(t, "iterations", res->iterations);
    rbl_json_int(t, "laps_evaluated", res->laps_evaluated);
    rbl_json_int(t, "local_evaluations", res->local_evaluations);
    rbl_json_number(t, "min_clearance_m", br->min_clearance);
    rbl_json_int(t, "boundary_violations", (long)br->interval_count);
    rbl_json_bool(t, "converged", res->converged);
    rbl_json_string(t, "stop_reason", res->stop_reason);
    rbl_json_number(t, "margin_m", res->margin);
    rbl_json_int(t, "control_points", (long)res->knot_count);
    rbl_json_number(t, "control_point_spacing_m", res->line_spacing);
    rbl_json_int(t, "spline_degree", res->spline_degree);
    rbl_json_int(t, "boundary_tightening_rounds", res->boundary_rounds);
    rbl_json_number(t, "coarse_station_step_m", res->coarse_step);
    rbl_json_string(t, "warning", res->warning);
    rbl_json_number(t, "seconds", res->seconds);
}

rbl_status rbl_sim_mkdir(const char *dir, rbl_error *err) {
    char buf[1024];
    snprintf(buf, sizeof buf, "%s", dir);
    for (char *p = buf + 1; *p; ++p) {
        if (*p != '/') continue;
        *p = '\0';
        mkdir(buf, 0755);
        *p = '/';
    }
    if (mkdir(buf, 0755) != 0 && errno != EEXIST)
        return rbl_error_set(err, RBL_ERR_IO, dir, -1, "a folder that can be created", "cannot create: %s",
                             strerror(errno));
    return RBL_OK;
}

rbl_status rbl_sim_plot_lap(const rbl_sim_run *run, const rbl_lap *lap, const char *dir, rbl_plot_format f,
                            const char *prefix, rbl_error *err) {
    rbl_plot_options o = rbl_plot_options_default();
    o.format = f;
    return rbl_sim_plots(run, lap, dir, prefix, &o, NULL, 0, err);
}

rbl_status rbl_sim_plots(const rbl_sim_run *run, const rbl_lap *lap, const char *dir, const char *prefix,
                         const rbl_plot_options *options, const double *sector_at, size_t sector_count, rbl_error *err) {
    rbl_lap_figures *fig = malloc(sizeof *fig);
    if (!fig) return rbl_error_set(err, RBL_ERR_NOMEM, dir, -1, NULL, "out of memory");
    rbl_status st = rbl_lap_figures_build(run, lap, options, sector_at, sector_count, fig, err);
    if (!st) st = rbl_lap_figures_write(fig, dir, prefix, options, err);
    rbl_lap_figures_free(fig);
    free(fig);
    return st;
}

rbl_status rbl_sim_run_lap(rbl_sim_run *run, const char *cmd, FILE *warn, const char **evaluator, rbl_error *err) {
    rbl_profile_options po = run->inputs.profile;
    *evaluator = po.integrator == RBL_INTEGRATOR_CVODE ? "CVODE" : (po.integrator == RBL_INTEGRATOR_GRID ? "station grid" : "explicit");
    rbl_profile_set_options(run->profile, &po);
    rbl_status stt = rbl_profile_run(run->profile, err);
    if (!stt || po.integrator != RBL_INTEGRATOR_CVODE || stt == RBL_ERR_INFEASIBLE) return rbl_sim_check_lap(run, stt, err);
    /* degrade: a looser tolerance, then the grid */
    if (warn) fprintf(warn, "ribbonlap %s: warning: %s; retrying CVODE with rtol 1e-6\n", cmd, err->what);
    po.rtol = 1e-6;
    rbl_profile_set_options(run->profile, &po);
    *evaluator = "CVODE (rtol 1e-6)";
    stt = rbl_profile_run(run->profile, err);
    if (!stt) return rbl_sim_check_lap(run, stt, err);
    if (warn)
        fprintf(warn, "ribbonlap %s: warning: %s; the lap below is the station grid's (--integrator grid)\n", cmd,
                err->what);
    po.integrator = RBL_INTEGRATOR_GRID;
    rbl_profile_set_options(run->profile, &po);
    *evaluator = "station grid";
    return rbl_sim_check_lap(run, rbl_profile_run(run->profile, err), err);
}

/* ---- the station-spacing check ---- */

void rbl_sim_step_check(rbl_sim_run *run, const char *path_file) {
    rbl_sim_inputs half = run->inputs;
    half.path_path = path_file;
    half.path.step = 0.5 * run->inputs.path.step;
    run->step_check.state = 0;
    if (!rbl_path_get(run->path)->closed) return; /* (a lap of an open road has no loop to compare: not asked) */
    run->step_check.state = -1;
    if (half.path.step < 0.05) {
        snprintf(run->step_check.note, sizeof run->step_check.note,
                 "half the station spacing, %.3g m, is below the finest the commands take (0.05 m)", half.path.step);
        return;
    }
    rbl_sim_run hr;
    rbl_error err;
    const char *evaluator;
    rbl_status stt = rbl_sim_load(&half, &hr, &err);
    if (!stt) stt = rbl_sim_run_lap(&hr, "lap", NULL, &evaluator, &err);
    if (stt) {
        snprintf(run->step_check.note, sizeof run->step_check.note, "%.150s", err.what);
    } else {
        run->step_check.state = 1;
        run->step_check.lap_time = rbl_profile_lap(hr.profile)->lap_time;
        run->step_check.step = rbl_path_get(hr.path)->ds;
    }
    rbl_sim_free(&hr);
}

/* The check's relative change in per cent (0 where it rounds to 0 at the printed digits: no "-0.000 %") */
static double step_change_percent(const rbl_sim_run *run, const rbl_lap *lap) {
    double pc = 100.0 * (run->step_check.lap_time - lap->lap_time) / lap->lap_time;
    return fabs(pc) < 5e-4 ? 0.0 : pc;
}

/* 1 where the check ran and the lap at half the spacing differs by more than RBL_SIM_STEP_TOL */
static int step_unconverged(const rbl_sim_run *run, const rbl_lap *lap) {
    return run->step_check.state > 0 && fabs(step_change_percent(run, lap)) > 100.0 * RBL_SIM_STEP_TOL;
}

static void print_step_check(FILE *f, const rbl_sim_run *run, const rbl_lap *lap) {
    if (run->step_check.state < 0) fprintf(f, "half step   not run: %s\n", run->step_check.note);
    if (run->step_check.state <= 0) return;
    double pc = step_change_percent(run, lap), h = run->step_check.step;
    if (step_unconverged(run, lap))
        fprintf(f, "warning     step_convergence: at stations %.3f m apart the same line takes %.3f s (%+.3f %%): the lap "
                "time above has not converged in the station spacing; for a finer figure run the lap (or optimise) "
                "with --step %.3g\n", h, run->step_check.lap_time, pc, 0.5 * run->inputs.path.step);
    else
        fprintf(f, "half step   %.3f s at stations %.3f m apart (%+.3f %%)\n", run->step_check.lap_time, h, pc);
}

/* ---- an infeasible vehicle: the key most likely responsible ---- */

/* One suspect: how far the value lies from the Supersport's in the direction that slows a lap (dir +1: larger is
 * slower, -1: smaller is slower, 0: either way), as |log| of the ratio. */
typedef struct suspect {
    const char *key;
    double value, reference;
    int dir;
} suspect;

static double slowness(const suspect *s) {
    double eps = 1e-3 * fabs(s->reference) + 1e-9;
    double r = log((fabs(s->value) + eps) / (fabs(s->reference) + eps));
    return s->dir == 0 ? fabs(r) : (double)s->dir * r;
}

/* The key of def most likely responsible for a lap it cannot drive. A motorcycle that no gear drives at the
 * minimum speed is its gearing; otherwise the value furthest from the reference bike's, slower-wise. */
static const char *suspect_key(const rbl_vehicle *veh) {
    const rbl_vehicle_def *d = rbl_vehicle_get_def(veh);
    if (d->kind == RBL_VEHICLE_GG_TABLE) return d->table_margin > 0.5 ? "table.margin" : "table.path";
    if (d->kind == RBL_VEHICLE_GGV) {
        if (d->machines_count) return "ggv.machines_ax_max";
        return d->ggv_drag_coeff * 25.0 / d->mass > 1.0 ? "ggv.drag_coeff" : "ggv.ax_max";
    }
    rbl_vehicle_def ref = rbl_vehicle_def_default();
    double torque = 0.0, torque_ref = 0.0;
    for (size_t i = 0; i < d->torque_count; ++i) torque = fmax(torque, d->torque_nm[i]);
    for (size_t i = 0; i < ref.torque_count; ++i) torque_ref = fmax(torque_ref, ref.torque_nm[i]);
    const suspect all[] = {
        {"chassis.mass", d->mass, ref.mass, 1},
        {"engine.torque_scale", d->torque_scale, ref.torque_scale, -1},
        {"engine.torque_nm", torque, torque_ref, -1},
        {"engine.efficiency", d->efficiency, ref.efficiency, -1},
        {"aero.drag_area", d->drag_area, ref.drag_area, 1},
        {"tyres.rolling_coeff", d->rolling_coeff, ref.rolling_coeff, 1},
        {"tyres.mu_x", d->mu_x, ref.mu_x, -1},
        {"tyres.mu_y", d->mu_y, ref.mu_y, -1},
        {"transmission.primary_ratio", d->primary_ratio, ref.primary_ratio, 0},
        {"transmission.final_ratio", d->final_ratio, ref.final_ratio, 0},
        {"transmission.gear_ratios", d->gear_ratio[0], ref.gear_ratio[0], 0},
        {"transmission.wheel_radius", d->wheel_radius, ref.wheel_radius, 0},
    };
    size_t n = sizeof all / sizeof all[0], best = 0;
    /* no gear drives at the minimum speed: the gearing (the ratio furthest from the reference) */
    int gear = 0;
    rbl_vehicle_engine_force(veh, RBL_SIM_LAP_MIN_SPEED, &gear, NULL);
    size_t from = gear == 0 ? 8 : 0;
    best = from;
    for (size_t k = from; k < n; ++k)
        if (slowness(&all[k]) > slowness(&all[best])) best = k;
    return all[best].key;
}

rbl_status rbl_sim_check_lap(const rbl_sim_run *run, rbl_status st, rbl_error *err) {
    const char *file = run->inputs.vehicle_path ? run->inputs.vehicle_path : "the vehicle";
    if (st == RBL_ERR_INFEASIBLE) {
        char what[300];
        snprintf(what, sizeof what, "%.200s", err ? err->what : "no admissible speed");
        const char *key = suspect_key(run->vehicle);
        return rbl_error_set(err, RBL_ERR_INFEASIBLE, file, -1,
                             "a vehicle that can drive the lap (docs/input-ranges.md: infeasible vehicles)",
                             "the vehicle cannot lap %s (%s); most likely %s", run->inputs.road_path ? run->inputs.road_path : "the road",
                             what, key);
    }
    if (st) return st;
    const rbl_lap *lap = rbl_profile_lap(run->profile);
    double L = rbl_road_length(run->road);
    int slow = !(lap->v_max >= RBL_SIM_LAP_MIN_SPEED);
    int long_lap = !(lap->lap_time <= RBL_SIM_LAP_TIME_FACTOR * L / RBL_SIM_LAP_MIN_SPEED);
    if (!slow && !long_lap) return RBL_OK;
    const char *key = suspect_key(run->vehicle);
    return rbl_error_set(err, RBL_ERR_INFEASIBLE, file, -1,
                         "a vehicle that reaches 5 m/s and laps at an average of 1.25 m/s or more (docs/input-ranges.md)",
                         "the vehicle cannot lap %s: %s; most likely %s",
                         run->inputs.road_path ? run->inputs.road_path : "the road",
                         slow ? "its top speed stays under 5 m/s" : "the lap would take more than 4 L / (5 m/s)", key);
}
