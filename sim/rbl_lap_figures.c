/* The figures and tables of one simulated lap (rbl_lap_figures.h). */
#define _POSIX_C_SOURCE 200809L
#include "rbl_lap_figures.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_csv.h"
#include "rbl_math.h"

#define DEG (180.0 / RBL_PI)

static const char *const limit_names[RBL_LIMIT_COUNT] = {"none",   "grip", "engine",    "wheelie",
                                                          "stoppie", "jerk", "top speed", "contact"};
static const char *const gear_names[10] = {"no gear", "gear 1", "gear 2", "gear 3", "gear 4",
                                           "gear 5",  "gear 6", "gear 7", "gear 8", "gear 9"};

/* gears from dark (1) to light (top) */
static void gear_colour(int gear, int rgb[3]) {
    static const int c[10][3] = {{200, 200, 200}, {68, 1, 84},    {65, 68, 135},  {42, 120, 142}, {34, 168, 132},
                                 {122, 209, 81},  {253, 231, 37}, {250, 160, 30}, {230, 90, 20},  {180, 30, 20}};
    int g = gear >= 0 && gear < 10 ? gear : 0;
    for (int k = 0; k < 3; ++k) rgb[k] = c[g][k];
}

size_t rbl_sim_corners(const rbl_sim_run *run, rbl_corner *out, size_t max) {
    const rbl_path_stations *ps = rbl_path_get(run->path);
    size_t n = ps->count;
    double *kappa = malloc(n * sizeof *kappa);
    if (!kappa) return 0;
    /* the spine's plan curvature, left +: theta is clockwise (internal), so kappa = -dtheta/ds */
    size_t hint = 0;
    for (size_t i = 0; i < n; ++i) {
        rbl_road_point p;
        rbl_road_eval(run->road, ps->s[i], &p, &hint);
        kappa[i] = -p.dtheta;
    }
    /* positions in elapsed distance along the path */
    double length = ps->closed ? (n ? ps->sigma[n - 1] + ps->lambda[n - 1] * ps->ds : 0.0) : 0.0;
    size_t count = rbl_corners_detect(ps->sigma, kappa, n, length, NULL, out, max);
    free(kappa);
    return count < max ? count : max;
}

int rbl_sim_parse_sectors(const char *text, double length, double *at, size_t max, size_t *count) {
    *count = 0;
    const char *p = text;
    while (*p) {
        char *end;
        double v = strtod(p, &end);
        if (end == p || !isfinite(v) || v <= 0.0 || v >= length || (*count && v <= at[*count - 1]) || *count >= max)
            return -1;
        at[(*count)++] = v;
        if (*end == ',') p = end + 1;
        else if (*end == '\0') p = end;
        else return -1;
    }
    return *count ? 0 : -1;
}

/* spine s -> elapsed distance sigma, interpolated between stations */
static double sigma_at(const rbl_path_stations *ps, double s) {
    size_t n = ps->count;
    if (s <= ps->s[0]) return ps->sigma[0];
    if (s >= ps->s[n - 1]) return ps->sigma[n - 1] + (s - ps->s[n - 1]) * ps->lambda[n - 1];
    size_t i = (size_t)floor((s - ps->s[0]) / ps->ds);
    if (i + 1 >= n) i = n - 2;
    double f = (s - ps->s[i]) / ps->ds;
    return ps->sigma[i] + f * (ps->sigma[i + 1] - ps->sigma[i]);
}

static double time_at(const rbl_path_stations *ps, const rbl_lap *lap, double s) {
    size_t n = ps->count;
    if (s >= ps->length - 1e-9 && ps->closed) return lap->lap_time;
    size_t i = (size_t)floor(s / ps->ds);
    if (i + 1 >= n) return ps->closed ? lap->t[n - 1] + (lap->lap_time - lap->t[n - 1]) * (s - ps->s[n - 1]) / (ps->length - ps->s[n - 1]) : lap->t[n - 1];
    double f = (s - ps->s[i]) / ps->ds;
    return lap->t[i] + f * (lap->t[i + 1] - lap->t[i]);
}

/* ---- the speed stack ---- */

static void build_speed(rbl_lap_figures *f, const rbl_sim_run *run, const rbl_lap *lap, const rbl_plot_options *o) {
    rbl_units u = o->units;
    for (size_t i = 0; i < f->n; ++i) {
        f->speed[i] = rbl_units_speed(u, lap->v[i]);
        f->vlim[i] = rbl_units_speed(u, fmin(lap->v_lim[i], 1.1 * lap->v_max)); /* V_lim's spikes on straights cut */
        f->lean[i] = -lap->lean[i] * DEG;
        f->gear[i] = lap->gear[i];
        f->rpm[i] = lap->rpm[i] / 1000.0;
        f->gear_code[i] = (int)lap->gear[i];
        f->limit_code[i] = lap->limit[i];
        f->has_gear |= lap->gear[i] > 0.5;
    }
    /* a table or point-mass vehicle has no gearbox of its own (its gear channel is not its) */
    int bike = rbl_vehicle_get_def(run->vehicle)->kind == RBL_VEHICLE_MOTORCYCLE;
    f->has_gear &= bike;
    f->has_lean = bike;
    snprintf(f->speed_label, sizeof f->speed_label, "speed [%s]", rbl_units_speed_label(u));
    snprintf(f->lean_label, sizeof f->lean_label, "lean [deg]" RBL_PLOT_LEFT);
    f->speed_series[0] = (rbl_series){f->dist, f->speed, f->n, "speed", 0};
    f->speed_looks[0] = (rbl_series_look){0, RBL_STYLE_LINE, 0};
    f->speed_series[1] = (rbl_series){f->dist, f->vlim, f->n, "speed limit V_lim", 0};
    f->speed_looks[1] = (rbl_series_look){8, RBL_STYLE_LINE, 1};
    f->lean_series[0] = (rbl_series){f->dist, f->lean, f->n, NULL, 0};
    f->lean_looks[0] = (rbl_series_look){5, RBL_STYLE_LINE, 0};
    f->gear_series[0] = (rbl_series){f->dist, f->gear, f->n, NULL, 0};
    f->gear_looks[0] = (rbl_series_look){6, RBL_STYLE_STEPS, 0};
    f->rpm_series[0] = (rbl_series){f->dist, f->rpm, f->n, NULL, 0};
    f->rpm_looks[0] = (rbl_series_look){4, RBL_STYLE_LINE, 0};
    rbl_chart *c = f->speed_charts;
    memset(c, 0, sizeof f->speed_charts);
    c[0] = (rbl_chart){.title = "Speed along the lap, corners numbered", .xlabel = "distance [m]", .ylabel = f->speed_label,
                       .series = f->speed_series, .series_count = 2, .looks = f->speed_looks, .markers = f->markers, .marker_count = f->corner_count};
    size_t k = 1;
    /* the lean angle is a motorcycle's; gear and engine speed where the vehicle has them */
    if (f->has_lean)
        c[k++] = (rbl_chart){.xlabel = "distance [m]", .ylabel = f->lean_label, .series = f->lean_series, .series_count = 1,
                             .looks = f->lean_looks, .markers = f->markers, .marker_count = f->corner_count, .zero_line = 1};
    if (f->has_gear) {
        c[k++] = (rbl_chart){.xlabel = "distance [m]", .ylabel = "gear", .series = f->gear_series, .series_count = 1, .looks = f->gear_looks,
                             .markers = f->markers, .marker_count = f->corner_count, .y_min = 0.0, .y_max = 7.0};
        c[k++] = (rbl_chart){.xlabel = "distance [m]", .ylabel = "engine [krpm]", .series = f->rpm_series, .series_count = 1,
                             .looks = f->rpm_looks, .markers = f->markers, .marker_count = f->corner_count};
    }
    f->speed_chart_count = k;
    f->limit_band = (rbl_band){"limit", f->dist, f->limit_code, f->n, limit_names, RBL_LIMIT_COUNT, rbl_plot_limit_colour};
}

/* ---- maps ---- */

void rbl_sim_edges(const rbl_sim_run *run, double *left_x, double *left_y, double *right_x, double *right_y) {
    const rbl_path_stations *ps = rbl_path_get(run->path);
    size_t hint = 0;
    /* the spine point plus or minus the half-widths along the right normal (ENU) */
    for (size_t i = 0; i < ps->count; ++i) {
        rbl_road_point p;
        rbl_road_eval(run->road, ps->s[i], &p, &hint);
        double l[3], r[3], le[3], re[3];
        for (int k = 0; k < 3; ++k) {
            l[k] = p.pos[k] - p.w_left * p.n[k];
            r[k] = p.pos[k] + p.w_right * p.n[k];
        }
        rbl_ned_to_enu(l, le);
        rbl_ned_to_enu(r, re);
        left_x[i] = le[0];
        left_y[i] = le[1];
        right_x[i] = re[0];
        right_y[i] = re[1];
    }
}

void rbl_sim_corner_labels(const rbl_sim_run *run, const rbl_corner *corners, size_t count, double offset, double *x,
                           double *y) {
    const rbl_path_stations *ps = rbl_path_get(run->path);
    for (size_t k = 0; k < count; ++k) {
        /* the apex's spine s: the last station at or before its distance */
        size_t lo = 0, hi = ps->count - 1;
        while (hi - lo > 1) {
            size_t mid = (lo + hi) / 2;
            if (ps->sigma[mid] <= corners[k].apex) lo = mid;
            else hi = mid;
        }
        rbl_road_point p;
        rbl_road_eval(run->road, ps->s[lo], &p, NULL);
        /* outside the corner: to the right of a left-hander */
        double w = corners[k].direction > 0 ? p.w_right + offset : -(p.w_left + offset), q[3], e[3];
        for (int c = 0; c < 3; ++c) q[c] = p.pos[c] + w * p.n[c];
        rbl_ned_to_enu(q, e);
        x[k] = e[0];
        y[k] = e[1];
    }
}

static void build_maps(rbl_lap_figures *f, const rbl_sim_run *run) {
    const rbl_path_stations *ps = rbl_path_get(run->path);
    rbl_sim_edges(run, f->left_x, f->left_y, f->right_x, f->right_y);
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (size_t i = 0; i < f->n; ++i) {
        x0 = fmin(x0, fmin(f->left_x[i], f->right_x[i]));
        x1 = fmax(x1, fmax(f->left_x[i], f->right_x[i]));
        y0 = fmin(y0, fmin(f->left_y[i], f->right_y[i]));
        y1 = fmax(y1, fmax(f->left_y[i], f->right_y[i]));
    }
    /* corner numbers 3.5 % of the map's size beyond the outer edge */
    rbl_sim_corner_labels(run, f->corners, f->corner_count, 0.035 * fmax(x1 - x0, y1 - y0), f->label_x, f->label_y);
    rbl_map base;
    memset(&base, 0, sizeof base);
    base.x = ps->x;
    base.y = ps->y;
    base.count = f->n;
    base.left_x = f->left_x;
    base.left_y = f->left_y;
    base.right_x = f->right_x;
    base.right_y = f->right_y;
    base.edge_count = f->n;
    base.has_start = 1;
    base.start_x[0] = f->left_x[0];
    base.start_y[0] = f->left_y[0];
    base.start_x[1] = f->right_x[0];
    base.start_y[1] = f->right_y[0];
    base.label_x = f->label_x;
    base.label_y = f->label_y;
    base.labels = f->markers;
    base.label_count = f->corner_count;
    f->map_speed = f->map_gear = f->map_limit = base;
    f->map_speed.title = "Track map: speed";
    f->map_speed.value = f->speed;
    f->map_speed.value_label = f->speed_label;
    f->map_gear.title = "Track map: gear";
    f->map_gear.category = f->gear_code;
    f->map_gear.category_names = gear_names;
    f->map_gear.category_count = 10;
    f->map_gear.category_colour = gear_colour;
    f->map_limit.title = "Track map: active limit";
    f->map_limit.category = f->limit_code;
    f->map_limit.category_names = limit_names;
    f->map_limit.category_count = RBL_LIMIT_COUNT;
    f->map_limit.category_colour = rbl_plot_limit_colour;
}

/* ---- the g-g diagram with the envelope at the lap's speeds ---- */

static int cmp_double(const void *a, const void *b) {
    double d = *(const double *)a - *(const double *)b;
    return d < 0 ? -1 : (d > 0 ? 1 : 0);
}

static double median(double *v, size_t n) {
    if (!n) return NAN;
    qsort(v, n, sizeof *v, cmp_double);
    return v[n / 2];
}

static void envelope_outline(const rbl_sim_run *run, double v, double g_tilde, rbl_units u, double *ex, double *ey) {
    double alpha[181], rho[181], g = rbl_vehicle_get_def(run->vehicle)->gravity;
    for (int k = 0; k < 181; ++k) alpha[k] = -RBL_PI + RBL_TWO_PI * k / 180.0;
    rbl_vehicle_polar(run->vehicle, v, g_tilde, alpha, 181, rho);
    /* rho in g at the angle alpha~ = atan2(ay~, ax~), internal ay~ to the right: plotted left + */
    for (int k = 0; k < 181; ++k) {
        ex[k] = rbl_units_accel(u, -rho[k] * sin(alpha[k]) * g);
        ey[k] = rbl_units_accel(u, rho[k] * cos(alpha[k]) * g);
    }
}

/* Three speed bands (the lap's speed terciles): the lap's points in each, and the envelope at the band's median
 * speed for its median g~ (solid) and its largest g~ (dashed): on a 3D road the points beyond the solid outline
 * are where the road presses the vehicle harder (sags, compressions). */
static void build_gg(rbl_lap_figures *f, const rbl_sim_run *run, const rbl_lap *lap, const rbl_plot_options *o) {
    rbl_units u = o->units;
    size_t n = f->n, ns = 0;
    double *sorted = f->ax, *scratch = f->ay; /* ax and ay are free until the loads */
    memcpy(sorted, lap->v, n * sizeof *sorted);
    qsort(sorted, n, sizeof *sorted, cmp_double);
    double edge[4] = {sorted[0], sorted[n / 3], sorted[(2 * n) / 3], sorted[n - 1] + 1e-9};
    const char *sl = rbl_units_speed_label(u);
    for (int b = 0; b < 3; ++b) {
        size_t m = 0;
        double gmax = 0.0;
        for (size_t i = 0; i < n; ++i)
            if (lap->v[i] >= edge[b] && lap->v[i] < edge[b + 1]) {
                f->band_x[b][m] = rbl_units_accel(u, -lap->ay_tilde[i]);
                f->band_y[b][m] = rbl_units_accel(u, lap->ax_tilde[i]);
                scratch[m++] = lap->v[i];
                gmax = fmax(gmax, lap->g_tilde[i]);
            }
        f->band_count[b] = m;
        if (!m) continue;
        double vmed = median(scratch, m);
        size_t mg = 0;
        for (size_t i = 0; i < n; ++i)
            if (lap->v[i] >= edge[b] && lap->v[i] < edge[b + 1]) scratch[mg++] = lap->g_tilde[i];
        double gmed = median(scratch, mg);
        envelope_outline(run, vmed, gmed, u, f->env_x[2 * b], f->env_y[2 * b]);
        envelope_outline(run, vmed, gmax, u, f->env_x[2 * b + 1], f->env_y[2 * b + 1]);
        snprintf(f->gg_label[3 * b], sizeof f->gg_label[0], "lap %.0f-%.0f %s", rbl_units_speed(u, edge[b]),
                 rbl_units_speed(u, edge[b + 1]), sl);
        const char *al = rbl_units_accel_label(u);
        snprintf(f->gg_label[3 * b + 1], sizeof f->gg_label[0], "envelope %.0f %s, g~ %.2f %s", rbl_units_speed(u, vmed), sl,
                 rbl_units_accel(u, gmed), al);
        snprintf(f->gg_label[3 * b + 2], sizeof f->gg_label[0], "envelope %.0f %s, g~ %.2f %s", rbl_units_speed(u, vmed), sl,
                 rbl_units_accel(u, gmax), al);
        f->gg_looks[ns] = (rbl_series_look){b + 1, RBL_STYLE_POINTS, 0};
        f->gg_series[ns++] = (rbl_series){f->band_x[b], f->band_y[b], m, f->gg_label[3 * b], 1};
        f->gg_looks[ns] = (rbl_series_look){b + 1, RBL_STYLE_LINE, 0};
        f->gg_series[ns++] = (rbl_series){f->env_x[2 * b], f->env_y[2 * b], 181, f->gg_label[3 * b + 1], 0};
        f->gg_looks[ns] = (rbl_series_look){b + 1, RBL_STYLE_LINE, 1};
        f->gg_series[ns++] = (rbl_series){f->env_x[2 * b + 1], f->env_y[2 * b + 1], 181, f->gg_label[3 * b + 2], 0};
    }
    snprintf(f->ay_label, sizeof f->ay_label, "ay~ [%s]" RBL_PLOT_LEFT, rbl_units_accel_label(u));
    snprintf(f->ax_label, sizeof f->ax_label, "ax~ [%s] (+ forward)", rbl_units_accel_label(u));
    f->gg = (rbl_chart){.title = "g-g-g: the lap and the envelope at its speeds and g~", .xlabel = f->ay_label,
                        .ylabel = f->ax_label, .series = f->gg_series, .series_count = ns, .looks = f->gg_looks,
                        .equal_axes = 1};
}

/* ---- loads and road ---- */

static void build_loads_road(rbl_lap_figures *f, const rbl_sim_run *run, const rbl_lap *lap) {
    const rbl_path_stations *ps = rbl_path_get(run->path);
    for (size_t i = 0; i < f->n; ++i) {
        f->z[i] = ps->z[i] - ps->z[0];
        f->camber[i] = ps->phi[i] * DEG;
        f->pitch[i] = ps->mu[i] * DEG;
    }
    f->load_series[0] = (rbl_series){f->dist, lap->n_front, f->n, "front N_f", 0};
    f->load_looks[0] = (rbl_series_look){1, RBL_STYLE_LINE, 0};
    f->load_series[1] = (rbl_series){f->dist, lap->n_rear, f->n, "rear N_r", 0};
    f->load_looks[1] = (rbl_series_look){2, RBL_STYLE_LINE, 0};
    f->loads = (rbl_chart){.title = "Vertical tyre loads", .xlabel = "distance [m]", .ylabel = "load [N]",
                           .series = f->load_series, .series_count = 2, .looks = f->load_looks, .markers = f->markers,
                           .marker_count = f->corner_count, .zero_line = 1};
    f->elev_series[0] = (rbl_series){f->dist, f->z, f->n, NULL, 0};
    f->elev_looks[0] = (rbl_series_look){6, RBL_STYLE_LINE, 0};
    f->angle_series[0] = (rbl_series){f->dist, f->camber, f->n, "camber (> 0 right edge lower)", 0};
    f->angle_looks[0] = (rbl_series_look){3, RBL_STYLE_LINE, 0};
    f->angle_series[1] = (rbl_series){f->dist, f->pitch, f->n, "pitch (> 0 uphill)", 0};
    f->angle_looks[1] = (rbl_series_look){5, RBL_STYLE_LINE, 0};
    f->road[0] = (rbl_chart){.title = "Road profile along the line", .xlabel = "distance [m]", .ylabel = "elevation - start [m]",
                             .series = f->elev_series, .series_count = 1, .looks = f->elev_looks, .markers = f->markers, .marker_count = f->corner_count};
    f->road[1] = (rbl_chart){.xlabel = "distance [m]", .ylabel = "angle [deg]", .series = f->angle_series, .looks = f->angle_looks,
                             .series_count = 2, .markers = f->markers, .marker_count = f->corner_count, .zero_line = 1};
}

/* ---- tables ---- */

static void build_sector_table(rbl_lap_figures *f, const rbl_sim_run *run, const rbl_lap *lap, rbl_units u) {
    const rbl_path_stations *ps = rbl_path_get(run->path);
    static const char *const head[] = {"sector", "from [m]", "to [m]", "time [s]", "v min", "v max", "v mean", NULL};
    rbl_table_init(&f->sectors, "Sectors (distance along the spine from the line)", head);
    double t0 = 0.0, s0 = 0.0;
    for (size_t k = 0; k < f->sector_count; ++k) {
        double s1 = f->sector_at[k], t1 = time_at(ps, lap, s1);
        double vmin = INFINITY, vmax = 0.0;
        for (size_t i = 0; i < f->n; ++i)
            if (ps->s[i] >= s0 && ps->s[i] <= s1) vmin = fmin(vmin, lap->v[i]), vmax = fmax(vmax, lap->v[i]);
        double mean = (sigma_at(ps, s1) - sigma_at(ps, s0)) / (t1 - t0);
        int row = (int)k + 1;
        rbl_table_set(&f->sectors, row, 0, "S%zu", k + 1);
        rbl_table_set(&f->sectors, row, 1, "%.0f", s0);
        rbl_table_set(&f->sectors, row, 2, "%.0f", s1);
        rbl_table_set(&f->sectors, row, 3, "%.3f", t1 - t0);
        rbl_table_set(&f->sectors, row, 4, "%.1f", rbl_units_speed(u, vmin));
        rbl_table_set(&f->sectors, row, 5, "%.1f", rbl_units_speed(u, vmax));
        rbl_table_set(&f->sectors, row, 6, "%.1f", rbl_units_speed(u, mean));
        t0 = t1;
        s0 = s1;
    }
    rbl_table_set(&f->sectors, (int)f->sector_count + 1, 0, "lap");
    rbl_table_set(&f->sectors, (int)f->sector_count + 1, 3, "%.3f", lap->lap_time);
}

static void build_corner_table(rbl_lap_figures *f, const rbl_sim_run *run, const rbl_lap *lap, rbl_units u) {
    const rbl_path_stations *ps = rbl_path_get(run->path);
    static const char *const head[] = {"corner", "apex [m]", "R [m]", "v min", "lean max", "gear", "limit at v min", NULL};
    static const char *const head_car[] = {"corner", "apex [m]", "R [m]", "v min", "limit at v min", NULL};
    if (f->has_lean) rbl_table_init(&f->corner_table, "Corners (from the spine's curvature; lean left +)", head);
    else rbl_table_init(&f->corner_table, "Corners (from the spine's curvature)", head_car);
    for (size_t k = 0; k < f->corner_count && k + 1 < RBL_TABLE_ROWS; ++k) {
        const rbl_corner *c = &f->corners[k];
        /* the slowest station and the largest lean inside the corner */
        size_t imin = 0;
        double vmin = INFINITY, lean = 0.0;
        for (size_t i = 0; i < f->n; ++i) {
            double d = ps->sigma[i], a = c->start, b = c->end, lap_len = lap->distance;
            int in = (d >= a && d <= b) || (ps->closed && ((d + lap_len >= a && d + lap_len <= b) || (d - lap_len >= a && d - lap_len <= b)));
            if (!in) continue;
            if (lap->v[i] < vmin) vmin = lap->v[i], imin = i;
            if (fabs(lap->lean[i]) > fabs(lean)) lean = -lap->lean[i];
        }
        int row = (int)k + 1;
        rbl_table_set(&f->corner_table, row, 0, "T%d %s", c->number, c->direction > 0 ? "L" : "R");
        rbl_table_set(&f->corner_table, row, 1, "%.0f", c->apex);
        rbl_table_set(&f->corner_table, row, 2, "%.0f", c->min_radius);
        rbl_table_set(&f->corner_table, row, 3, "%.1f", rbl_units_speed(u, isfinite(vmin) ? vmin : 0.0));
        const char *lim = limit_names[lap->limit[imin] >= 0 && lap->limit[imin] < RBL_LIMIT_COUNT ? lap->limit[imin] : 0];
        if (f->has_lean) {
            rbl_table_set(&f->corner_table, row, 4, "%+.1f", lean * DEG);
            rbl_table_set(&f->corner_table, row, 5, "%.0f", lap->gear[imin]);
            rbl_table_set(&f->corner_table, row, 6, "%s", lim);
        } else {
            rbl_table_set(&f->corner_table, row, 4, "%s", lim);
        }
    }
}

/* ---- build and free ---- */

rbl_status rbl_lap_figures_build(const rbl_sim_run *run, const rbl_lap *lap, const rbl_plot_options *options,
                                 const double *sector_at, size_t sector_count, rbl_lap_figures *f, rbl_error *err) {
    memset(f, 0, sizeof *f);
    rbl_plot_options o = options ? *options : rbl_plot_options_default();
    const rbl_path_stations *ps = rbl_path_get(run->path);
    size_t n = lap->count;
    f->n = n;
    enum { DOUBLES = 23 };
    f->arena = malloc((size_t)DOUBLES * n * sizeof(double));
    int *codes = malloc(2 * n * sizeof(int));
    if (!f->arena || !codes) {
        free(f->arena);
        free(codes);
        f->arena = NULL;
        return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory for the plots");
    }
    double **arrays[DOUBLES] = {&f->dist, &f->speed, &f->vlim, &f->lean, &f->gear, &f->rpm, &f->z, &f->camber,
                                &f->pitch, &f->ay, &f->ax, &f->left_x, &f->left_y, &f->right_x, &f->right_y,
                                &f->band_x[0], &f->band_x[1], &f->band_x[2], &f->band_x[3], &f->band_y[0],
                                &f->band_y[1], &f->band_y[2], &f->band_y[3]};
    for (int k = 0; k < DOUBLES; ++k) *arrays[k] = f->arena + (size_t)k * n;
    f->gear_code = codes;
    f->limit_code = codes + n;
    memcpy(f->dist, ps->sigma, n * sizeof(double));
    /* corners, numbered along the lap */
    f->corner_count = rbl_sim_corners(run, f->corners, RBL_LAP_MAX_CORNERS);
    for (size_t k = 0; k < f->corner_count; ++k) {
        f->markers[k].x = f->corners[k].apex;
        snprintf(f->markers[k].label, sizeof f->markers[k].label, "%d", f->corners[k].number);
    }
    /* sectors: given, or three of equal length */
    if (sector_at && sector_count) {
        f->sector_count = sector_count < RBL_LAP_MAX_SECTORS ? sector_count : RBL_LAP_MAX_SECTORS;
        memcpy(f->sector_at, sector_at, f->sector_count * sizeof(double));
    } else {
        f->sector_count = 2;
        f->sector_at[0] = ps->length / 3.0;
        f->sector_at[1] = 2.0 * ps->length / 3.0;
    }
    f->sector_at[f->sector_count++] = ps->closed ? ps->length : ps->s[n - 1];
    build_speed(f, run, lap, &o);
    build_maps(f, run);
    build_gg(f, run, lap, &o);
    build_loads_road(f, run, lap);
    build_sector_table(f, run, lap, o.units);
    build_corner_table(f, run, lap, o.units);
    return RBL_OK;
}

void rbl_lap_figures_free(rbl_lap_figures *f) {
    if (!f) return;
    free(f->arena);
    free(f->gear_code);
    f->arena = NULL;
    f->gear_code = NULL;
}

/* ---- panels and files ---- */

rbl_panel rbl_lap_panel_speed(const rbl_lap_figures *f) {
    return (rbl_panel){RBL_PANEL_STACK, f->speed_charts, f->speed_chart_count, &f->limit_band, NULL, NULL};
}

rbl_panel rbl_lap_panel_map(const rbl_lap_figures *f, int colour_by) {
    const rbl_map *m = colour_by == 1 ? &f->map_gear : (colour_by == 2 ? &f->map_limit : &f->map_speed);
    return (rbl_panel){RBL_PANEL_MAP, NULL, 0, NULL, m, NULL};
}

rbl_panel rbl_lap_panel_gg(const rbl_lap_figures *f) { return (rbl_panel){RBL_PANEL_CHART, &f->gg, 1, NULL, NULL, NULL}; }
rbl_panel rbl_lap_panel_loads(const rbl_lap_figures *f) { return (rbl_panel){RBL_PANEL_CHART, &f->loads, 1, NULL, NULL, NULL}; }
rbl_panel rbl_lap_panel_road(const rbl_lap_figures *f) { return (rbl_panel){RBL_PANEL_STACK, f->road, 2, NULL, NULL, NULL}; }
rbl_panel rbl_lap_panel_sectors(const rbl_lap_figures *f) {
    return (rbl_panel){RBL_PANEL_TABLE, NULL, 0, NULL, NULL, &f->sectors};
}

rbl_status rbl_lap_figures_write(const rbl_lap_figures *f, const char *dir, const char *prefix, const rbl_plot_options *o,
                                 rbl_error *err) {
    rbl_status st = rbl_sim_mkdir(dir, err);
    if (st) return st;
    const char *ext = rbl_plot_extension(o->format);
    char path[1200];
    rbl_plot_options tall = *o;
    tall.height = tall.height > 0 ? tall.height : 950;
    rbl_plot_options square = *o;
    square.height = square.height > 0 ? square.height : 800;
    struct {
        const char *name;
        rbl_panel panel;
        const rbl_plot_options *opts;
    } figs[8] = {{"speed", rbl_lap_panel_speed(f), &tall},      {"map", rbl_lap_panel_map(f, 0), &square},
                 {"map_gear", rbl_lap_panel_map(f, 1), &square}, {"map_limit", rbl_lap_panel_map(f, 2), &square},
                 {"gg", rbl_lap_panel_gg(f), &square},          {"loads", rbl_lap_panel_loads(f), o},
                 {"road", rbl_lap_panel_road(f), o},            {"sectors", rbl_lap_panel_sectors(f), o}};
    for (int k = 0; k < 8 && !st; ++k) {
        if (k == 2 && !f->has_gear) continue;
        snprintf(path, sizeof path, "%s/%s_%s.%s", dir, prefix, figs[k].name, ext);
        st = rbl_plot_panel(path, figs[k].opts, &figs[k].panel, err);
    }
    if (!st) {
        snprintf(path, sizeof path, "%s/%s_sectors.csv", dir, prefix);
        st = rbl_table_write_csv(&f->sectors, path, err);
    }
    if (!st) {
        snprintf(path, sizeof path, "%s/%s_corners.csv", dir, prefix);
        st = rbl_table_write_csv(&f->corner_table, path, err);
    }
    return st;
}
