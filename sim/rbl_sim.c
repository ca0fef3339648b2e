#define _POSIX_C_SOURCE 200809L
#include "rbl_sim.h"

#include "rbl_lap_figures.h"

#include <errno.h>
#include <sys/stat.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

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

rbl_status rbl_sim_load(const rbl_sim_inputs *in, rbl_sim_run *run, rbl_error *err) {
    memset(run, 0, sizeof *run);
    run->inputs = *in;
    rbl_status st = rbl_road_read(in->road_path, -1, &run->road, err);
    if (st) return st;
    rbl_vehicle_def def;
    st = rbl_vehicle_def_load(in->vehicle_path, &def, err);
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
    double cog_h = in->cog_terms ? def.cog_height : 0.0;
    run->vehicle = rbl_vehicle_create(&def);
    double g = def.gravity;
    rbl_vehicle_def_free(&def);
    if (!run->vehicle) {
        rbl_sim_free(run);
        return rbl_error_set(err, RBL_ERR_NOMEM, in->vehicle_path, -1, NULL, "out of memory");
    }
    double *s = NULL, *n = NULL;
    size_t count = 0;
    if (in->path_path) {
        st = rbl_path_read(in->path_path, &s, &n, &count, err);
        if (st) {
            rbl_sim_free(run);
            return st;
        }
        /* the path must stay on the road */
        for (size_t k = 0; k < count && !st; ++k) {
            rbl_road_point p;
            rbl_road_eval(run->road, s[k], &p, NULL);
            if (n[k] > p.w_right + 1e-6 || -n[k] > p.w_left + 1e-6)
                st = rbl_error_set(err, RBL_ERR_GEOMETRY, in->path_path, (long)k + 2,
                                   "a path inside the track edges",
                                   "n_m = %.3f at s = %.1f m is off the road (edges at %.3f and %.3f)", -n[k], s[k],
                                   p.w_left, -p.w_right);
        }
    }
    rbl_path_options po = in->path;
    if (in->cog_terms) po.cog_height = cog_h;
    po.gravity = g;
    if (!st) st = rbl_path_create(run->road, s, n, count, &po, &run->path, err);
    free(s);
    free(n);
    if (st) {
        if (err && !err->file[0] && in->path_path) snprintf(err->file, sizeof err->file, "%s", in->path_path);
        rbl_sim_free(run);
        return st;
    }
    run->profile = rbl_profile_create(run->path, run->vehicle, &in->profile);
    if (!run->profile) {
        rbl_sim_free(run);
        return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory for the profile workspace");
    }
    return RBL_OK;
}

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
    for (int w = 0; w < RBL_WARN_COUNT; ++w)
        if (lap->warning_count[w])
            fprintf(f, "warning     %s: %ld stations, first at s = %.1f m\n", rbl_warning_name((rbl_warning)w),
                    lap->warning_count[w], st->s[lap->warning_first[w]]);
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
    for (int w = 0; w < RBL_WARN_COUNT; ++w) {
        if (!lap->warning_count[w]) continue;
        rbl_text_printf(t, "%s\"%s\": {\"count\": %ld, \"first_s_m\": %.2f}", first ? "" : ", ",
                        rbl_warning_name((rbl_warning)w), lap->warning_count[w], st->s[lap->warning_first[w]]);
        first = 0;
    }
    rbl_text_printf(t, "}");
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
