/* The summary table and the one-page report of a simulated lap. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_lap_figures.h"
#include "rbl_report.h"

static const char *base_name(const char *path) {
    const char *s = path ? strrchr(path, '/') : NULL;
    return s ? s + 1 : (path ? path : "");
}

static void row(rbl_table *t, const char *key, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

static void row(rbl_table *t, const char *key, const char *fmt, ...) {
    char value[RBL_TABLE_CELL];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(value, sizeof value, fmt, ap);
    va_end(ap);
    const char *cells[3] = {key, value, NULL};
    rbl_table_add(t, cells);
}

void rbl_sim_summary_table(const rbl_sim_run *run, const rbl_lap *lap, rbl_units u, rbl_table *t) {
    static const char *const head[] = {"quantity", "value", NULL};
    rbl_table_init(t, "Summary", head);
    const rbl_path_stations *ps = rbl_path_get(run->path);
    const char *su = rbl_units_speed_label(u), *au = rbl_units_accel_label(u);
    double lean = 0.0, ay = 0.0, gmin = INFINITY, gmax = -INFINITY;
    for (size_t i = 0; i < lap->count; ++i) {
        lean = fmax(lean, fabs(lap->lean[i]));
        ay = fmax(ay, fabs(lap->ay_tilde[i]));
        gmin = fmin(gmin, lap->g_tilde[i]);
        gmax = fmax(gmax, lap->g_tilde[i]);
    }
    row(t, "lap time", "%.3f s", lap->lap_time);
    row(t, "track length (spine)", "%.1f m", ps->length);
    row(t, "distance driven", "%.1f m", lap->distance);
    row(t, "speed min / max", "%.1f / %.1f %s", rbl_units_speed(u, lap->v_min), rbl_units_speed(u, lap->v_max), su);
    row(t, "mean speed", "%.1f %s", rbl_units_speed(u, lap->distance / lap->lap_time), su);
    if (rbl_vehicle_get_def(run->vehicle)->kind == RBL_VEHICLE_MOTORCYCLE)
        row(t, "max lean", "%.1f deg", lean * 180.0 / 3.14159265358979323846);
    row(t, "max |ay~|", "%.2f %s", rbl_units_accel(u, ay), au);
    row(t, "g~ range", "%.2f .. %.2f %s", rbl_units_accel(u, gmin), rbl_units_accel(u, gmax), au);
    row(t, "vehicle", "%.39s", rbl_vehicle_get_def(run->vehicle)->name);
    row(t, "jerk level", "%s", rbl_sim_jerk_name(run->inputs.profile.jerk));
    row(t, "stations", "%zu every %.2f m", ps->count, ps->ds);
}

rbl_status rbl_sim_report(const char *path, const char *title, const rbl_sim_run *run, const rbl_lap *lap,
                          const rbl_table *summary, const char *const *extra, const rbl_plot_options *o,
                          const double *sector_at, size_t sector_count, rbl_error *err) {
    rbl_lap_figures *f = malloc(sizeof *f);
    rbl_report *r = malloc(sizeof *r);
    if (!f || !r) {
        free(f);
        free(r);
        return rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory for the report");
    }
    rbl_status st = rbl_lap_figures_build(run, lap, o, sector_at, sector_count, f, err);
    if (st) {
        free(f);
        free(r);
        return st;
    }
    char sub[400];
    snprintf(sub, sizeof sub, "road %s, vehicle %s, path %s; jerk %s; %s; lateral quantities left +",
             base_name(run->inputs.road_path), base_name(run->inputs.vehicle_path),
             run->inputs.path_path ? base_name(run->inputs.path_path) : "centreline",
             rbl_sim_jerk_name(run->inputs.profile.jerk), o->units == RBL_UNITS_SI ? "SI units" : "km/h and g");
    char head[160];
    snprintf(head, sizeof head, "%s: %.3f s on %.60s", title, lap->lap_time, base_name(run->inputs.road_path));
    rbl_report_init(r, head, sub);
    rbl_report_table(r, summary);
    rbl_report_table(r, &f->sectors);
    rbl_report_table(r, &f->corner_table);
    const rbl_path_stations *ps = rbl_path_get(run->path);
    for (int w = 0; w < RBL_WARN_COUNT; ++w)
        if (lap->warning_count[w])
            rbl_report_warning(r, "%s: %ld stations, first at s = %.1f m", rbl_warning_name((rbl_warning)w),
                               lap->warning_count[w], ps->s[lap->warning_first[w]]);
    for (size_t k = 0; extra && extra[k]; ++k) rbl_report_warning(r, "%s", extra[k]);
    rbl_report_panel(r, rbl_lap_panel_speed(f));
    rbl_report_panel(r, rbl_lap_panel_map(f, 0));
    rbl_report_panel(r, rbl_lap_panel_gg(f));
    rbl_report_panel(r, rbl_lap_panel_map(f, 2));
    st = rbl_report_write(path, r, o, err);
    rbl_lap_figures_free(f);
    free(f);
    free(r);
    return st;
}
