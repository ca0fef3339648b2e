/* Comparing aligned laps: time differences, gains and losses by corner and sector, tables, plots and report. */
#define _POSIX_C_SOURCE 200809L
#include "rbl_telemetry_compare.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_csv.h"
#include "rbl_report.h"
#include "rbl_sim.h"

static double wrap(double x, double L) {
    double r = fmod(x, L);
    return r < 0 ? r + L : r;
}

/* ---- corners on the laps' distance from the line ---- */

/* the corridor's curvature re-indexed from the line (s_line on the corridor) */
static void find_corners(rbl_compare *cmp, const rbl_corridor *c, double s_line) {
    size_t n = c->count;
    double *kappa = malloc(n * sizeof *kappa), *x = malloc(n * sizeof *x), *k2 = malloc(n * sizeof *k2);
    if (!kappa || !x || !k2) {
        free(kappa), free(x), free(k2);
        return;
    }
    rbl_corridor_curvature(c, kappa);
    size_t i0 = 0;
    while (i0 < n && c->s[i0] < s_line) ++i0;
    for (size_t j = 0; j < n; ++j) {
        size_t i = (i0 + j) % n;
        x[j] = wrap(c->s[i] - s_line, c->length);
        k2[j] = kappa[i];
    }
    /* x must increase: the first point can sit a fraction of a metre past the line's wrap */
    for (size_t j = 1; j < n; ++j)
        if (x[j] <= x[j - 1]) x[j] = x[j - 1] + 1e-6;
    cmp->corner_count = rbl_corners_detect(x, k2, n, c->length, NULL, cmp->corner, RBL_CMP_MAX_CORNERS);
    if (cmp->corner_count > RBL_CMP_MAX_CORNERS) cmp->corner_count = RBL_CMP_MAX_CORNERS;
    free(kappa), free(x), free(k2);
}

static void corner_gains(rbl_compare *cmp, const double *L) {
    double end = (double)(cmp->m - 1);
    for (int k = 0; k < cmp->count; ++k) {
        rbl_corner_gains(cmp->corner, cmp->corner_count, *L, cmp->dt[k], cmp->m, 1.0, cmp->gain[k]);
        for (size_t q = 0; q < cmp->corner_count; ++q) {
            double a, b;
            rbl_corner_zone(cmp->corner, cmp->corner_count, q, *L, end, &a, &b);
            cmp->entry[k][q] = rbl_grid_span(cmp->dt[k], cmp->m, 1.0, a, cmp->corner[q].apex);
            /* the slowest point inside the corner */
            double vmin = INFINITY;
            for (double s = cmp->corner[q].start; s <= cmp->corner[q].end; s += 1.0)
                vmin = fmin(vmin, rbl_grid_at(cmp->v[k], cmp->m, 1.0, wrap(s, *L)));
            cmp->vmin[k][q] = vmin;
        }
    }
}

/* ---- sectors ---- */

static double time_at(const rbl_aligned *a, double s) { return rbl_aligned_time_at(a, s); }

static void find_sectors(rbl_compare *cmp, const rbl_log *logs, const rbl_aligned *al, const double *given, size_t ng,
                         double L) {
    size_t n = 0;
    if (given && ng) {
        for (; n < ng && n < RBL_CMP_MAX_SECTORS - 1; ++n) cmp->sector_at[n] = given[n];
    } else if (logs[0].logged_sectors[0] > 0.0 && logs[0].logged_sectors[1] > 0.0) {
        /* where the first log's clock shows its logged sector times */
        double c1 = logs[0].logged_sectors[0], c2 = c1 + logs[0].logged_sectors[1], b[2] = {NAN, NAN};
        for (double s = 0.0; s < L && !isfinite(b[1]); s += 0.05) {
            double t = time_at(&al[0], s);
            if (!isfinite(b[0]) && t >= c1) b[0] = s;
            if (t >= c2) b[1] = s;
        }
        if (isfinite(b[0]) && isfinite(b[1])) {
            cmp->sector_at[0] = b[0], cmp->sector_at[1] = b[1];
            n = 2;
            cmp->sectors_logged = 1;
        }
    }
    if (n == 0) {
        cmp->sector_at[0] = L / 3.0, cmp->sector_at[1] = 2.0 * L / 3.0;
        n = 2;
    }
    cmp->sector_at[n++] = L;
    cmp->sector_count = n;
    for (int k = 0; k < cmp->count; ++k) {
        double prev = 0.0;
        for (size_t j = 0; j < n; ++j) {
            double t = j + 1 == n ? al[k].lap_time : time_at(&al[k], cmp->sector_at[j]);
            cmp->sector[k][j] = t - prev;
            prev = t;
        }
    }
}

/* ---- tables ---- */

static void build_tables(rbl_compare *cmp) {
    static const char *const sh[] = {"log", "lap [s]", "logged [s]", "error [s]", "vs first [s]", NULL};
    rbl_table_init(&cmp->summary, "Laps (closed at the line)", sh);
    for (int k = 0; k < cmp->count && k + 1 < RBL_TABLE_ROWS; ++k) {
        rbl_table_set(&cmp->summary, k + 1, 0, "%.24s", cmp->name[k]);
        rbl_table_set(&cmp->summary, k + 1, 1, "%.3f", cmp->lap_time[k]);
        if (isfinite(cmp->logged[k])) {
            rbl_table_set(&cmp->summary, k + 1, 2, "%.3f", cmp->logged[k]);
            rbl_table_set(&cmp->summary, k + 1, 3, "%+.3f", cmp->lap_time[k] - cmp->logged[k]);
        } else {
            rbl_table_set(&cmp->summary, k + 1, 2, "-");
            rbl_table_set(&cmp->summary, k + 1, 3, "-");
        }
        rbl_table_set(&cmp->summary, k + 1, 4, "%+.3f", cmp->lap_time[k] - cmp->lap_time[0]);
    }
    /* by corner: the detail for two logs, one column per log for more */
    char title[128];
    if (cmp->count == 2) {
        static const char *const ch[] = {"corner", "apex [m]", "dt [s]", "entry", "exit", "v min", "v min ref", NULL};
        snprintf(title, sizeof title, "By corner: %.24s against %.24s (+ lost, - gained)", cmp->name[1], cmp->name[0]);
        rbl_table_init(&cmp->corners, title, ch);
    } else {
        static const char *const ch[] = {"corner", "apex [m]", NULL};
        snprintf(title, sizeof title, "By corner, against %.24s (s, + lost, - gained)", cmp->name[0]);
        rbl_table_init(&cmp->corners, title, ch);
        for (int k = 1; k < cmp->count && k + 1 < RBL_TABLE_COLS; ++k) rbl_table_set(&cmp->corners, 0, k + 1, "%.12s", cmp->name[k]);
    }
    for (size_t q = 0; q < cmp->corner_count && q + 2 < RBL_TABLE_ROWS; ++q) {
        int row = (int)q + 1;
        rbl_table_set(&cmp->corners, row, 0, "T%d %s", cmp->corner[q].number, cmp->corner[q].direction > 0 ? "L" : "R");
        rbl_table_set(&cmp->corners, row, 1, "%.0f", cmp->corner[q].apex);
        if (cmp->count == 2) {
            rbl_table_set(&cmp->corners, row, 2, "%+.3f", cmp->gain[1][q]);
            rbl_table_set(&cmp->corners, row, 3, "%+.3f", cmp->entry[1][q]);
            rbl_table_set(&cmp->corners, row, 4, "%+.3f", cmp->gain[1][q] - cmp->entry[1][q]);
            rbl_table_set(&cmp->corners, row, 5, "%.1f", cmp->vmin[1][q]);
            rbl_table_set(&cmp->corners, row, 6, "%.1f", cmp->vmin[0][q]);
        } else {
            for (int k = 1; k < cmp->count && k + 1 < RBL_TABLE_COLS; ++k) rbl_table_set(&cmp->corners, row, k + 1, "%+.3f", cmp->gain[k][q]);
        }
    }
    static const char *const sech[] = {"log", NULL};
    snprintf(title, sizeof title, "Sectors [s]%s", cmp->sectors_logged ? " (boundaries from the first log's logged times)" : "");
    rbl_table_init(&cmp->sectors, title, sech);
    for (size_t j = 0; j < cmp->sector_count && j + 1 < RBL_TABLE_COLS; ++j)
        rbl_table_set(&cmp->sectors, 0, (int)j + 1, "S%zu to %.0f m", j + 1, cmp->sector_at[j]);
    for (int k = 0; k < cmp->count && k + 1 < RBL_TABLE_ROWS; ++k) {
        rbl_table_set(&cmp->sectors, k + 1, 0, "%.24s", cmp->name[k]);
        for (size_t j = 0; j < cmp->sector_count && j + 1 < RBL_TABLE_COLS; ++j) {
            double d = cmp->sector[k][j] - cmp->sector[0][j];
            if (k == 0) rbl_table_set(&cmp->sectors, k + 1, (int)j + 1, "%.3f", cmp->sector[k][j]);
            else rbl_table_set(&cmp->sectors, k + 1, (int)j + 1, "%.3f (%+.3f)", cmp->sector[k][j], d);
        }
    }
}

/* ---- figures ---- */

static void build_map(rbl_compare *cmp, const rbl_corridor *c, double s_line) {
    size_t n = c->count;
    double *arr[7];
    for (int k = 0; k < 7; ++k) arr[k] = malloc(n * sizeof(double));
    cmp->map_value = arr[0], cmp->lx = arr[1], cmp->ly = arr[2], cmp->rx = arr[3], cmp->ry = arr[4];
    cmp->label_x = malloc(RBL_CMP_MAX_CORNERS * sizeof(double));
    cmp->label_y = malloc(RBL_CMP_MAX_CORNERS * sizeof(double));
    free(arr[5]), free(arr[6]);
    if (!cmp->map_value || !cmp->lx || !cmp->ly || !cmp->rx || !cmp->ry || !cmp->label_x || !cmp->label_y) return;
    double L = c->length, big = 0.0;
    const double *dt = cmp->dt[cmp->count > 1 ? 1 : 0];
    for (size_t i = 0; i < n; ++i) {
        /* the edges along the left normal of the line */
        size_t a = (i + n - 1) % n, b = (i + 1) % n;
        double tx = c->x[b] - c->x[a], ty = c->y[b] - c->y[a], tl = hypot(tx, ty);
        double nx = tl > 0 ? -ty / tl : 0.0, ny = tl > 0 ? tx / tl : 0.0;
        cmp->lx[i] = c->x[i] + c->w_left[i] * nx, cmp->ly[i] = c->y[i] + c->w_left[i] * ny;
        cmp->rx[i] = c->x[i] - c->w_right[i] * nx, cmp->ry[i] = c->y[i] - c->w_right[i] * ny;
        /* time lost per 100 m: the change of dt over 50 m around the point */
        double p = wrap(c->s[i] - s_line, L);
        cmp->map_value[i] = cmp->count > 1 ? 2.0 * rbl_grid_span(dt, cmp->m, 1.0, p - 25.0, p + 25.0) : cmp->v[0][(size_t)fmin(p, (double)(cmp->m - 1))];
        if (cmp->count > 1) big = fmax(big, fabs(cmp->map_value[i]));
    }
    /* corner numbers outside each corner */
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (size_t i = 0; i < n; ++i) x0 = fmin(x0, c->x[i]), x1 = fmax(x1, c->x[i]), y0 = fmin(y0, c->y[i]), y1 = fmax(y1, c->y[i]);
    double off = 0.035 * fmax(x1 - x0, y1 - y0);
    for (size_t q = 0; q < cmp->corner_count; ++q) {
        size_t i = (size_t)floor(wrap(cmp->corner[q].apex + s_line, L) * (double)n / L) % n;
        size_t a = (i + n - 1) % n, b = (i + 1) % n;
        double tx = c->x[b] - c->x[a], ty = c->y[b] - c->y[a], tl = hypot(tx, ty);
        double nx = tl > 0 ? -ty / tl : 0.0, ny = tl > 0 ? tx / tl : 0.0;
        double w = cmp->corner[q].direction > 0 ? -(c->w_right[i] + off) : c->w_left[i] + off;
        cmp->label_x[q] = c->x[i] + w * nx;
        cmp->label_y[q] = c->y[i] + w * ny;
    }
    size_t i0 = (size_t)floor(wrap(s_line, L) * (double)n / L) % n;
    if (cmp->count > 1)
        snprintf(cmp->map_label, sizeof cmp->map_label, "%.16s - %.16s [s/100 m]", cmp->name[1], cmp->name[0]);
    else
        snprintf(cmp->map_label, sizeof cmp->map_label, "speed [%s]", rbl_units_speed_label(cmp->units));
    cmp->map = (rbl_map){.title = cmp->count > 1 ? "Where the time goes (+ lost, - gained)" : "Track map: speed",
                         .x = c->x, .y = c->y, .count = n, .value = cmp->map_value, .value_label = cmp->map_label,
                         .value_lo = cmp->count > 1 ? -big : 0.0, .value_hi = cmp->count > 1 ? big : 0.0,
                         .diverging = cmp->count > 1, .left_x = c->from_road ? cmp->lx : NULL, .left_y = cmp->ly,
                         .right_x = c->from_road ? cmp->rx : NULL, .right_y = cmp->ry, .edge_count = n, .has_start = 1,
                         .start_x = {cmp->lx[i0], cmp->rx[i0]}, .start_y = {cmp->ly[i0], cmp->ry[i0]},
                         .label_x = cmp->label_x, .label_y = cmp->label_y, .labels = cmp->markers,
                         .label_count = cmp->corner_count};
}

static void build_charts(rbl_compare *cmp) {
    int np = cmp->count < RBL_CMP_PLOTTED ? cmp->count : RBL_CMP_PLOTTED;
    for (size_t q = 0; q < cmp->corner_count; ++q) {
        cmp->markers[q].x = cmp->corner[q].apex;
        snprintf(cmp->markers[q].label, sizeof cmp->markers[q].label, "%d", cmp->corner[q].number);
    }
    snprintf(cmp->speed_label, sizeof cmp->speed_label, "speed [%s]", rbl_units_speed_label(cmp->units));
    for (int k = 0; k < np; ++k) {
        cmp->s_speed[k] = (rbl_series){cmp->grid, cmp->v[k], cmp->m, cmp->name[k], 0};
        cmp->s_dt[k] = (rbl_series){cmp->grid, cmp->dt[k], cmp->m, cmp->name[k], 0};
    }
    cmp->speed = (rbl_chart){.title = "Speed, corners numbered", .xlabel = "distance from the line [m]",
                             .ylabel = cmp->speed_label, .series = cmp->s_speed, .series_count = (size_t)np,
                             .markers = cmp->markers, .marker_count = cmp->corner_count};
    cmp->dt_chart = (rbl_chart){.title = "Time difference to the first log, corners numbered", .xlabel = "distance from the line [m]",
                                .ylabel = "dt [s] (+ behind)", .series = cmp->s_dt, .series_count = (size_t)np,
                                .markers = cmp->markers, .marker_count = cmp->corner_count, .zero_line = 1};
    cmp->stack[0] = cmp->speed;
    cmp->stack[1] = cmp->dt_chart;
    cmp->stack[1].title = NULL;
    /* gains by corner of the second log */
    cmp->bar_x = malloc((cmp->corner_count + 1) * sizeof(double));
    cmp->bar_y = malloc((cmp->corner_count + 1) * sizeof(double));
    if (!cmp->bar_x || !cmp->bar_y) return;
    for (size_t q = 0; q < cmp->corner_count; ++q) {
        cmp->bar_x[q] = cmp->corner[q].number;
        cmp->bar_y[q] = cmp->count > 1 ? cmp->gain[1][q] : 0.0;
    }
    cmp->s_bar[0] = (rbl_series){cmp->bar_x, cmp->bar_y, cmp->corner_count, NULL, 0};
    cmp->bar_look[0] = (rbl_series_look){1, RBL_STYLE_BARS, 0};
    if (cmp->count > 1)
        snprintf(cmp->bars_title, sizeof cmp->bars_title, "%.24s against %.24s: time lost (+) or gained (-) by corner",
                 cmp->name[1], cmp->name[0]);
    cmp->bars = (rbl_chart){.title = cmp->bars_title, .xlabel = "corner", .ylabel = "dt [s]",
                            .series = cmp->s_bar, .series_count = 1, .looks = cmp->bar_look, .zero_line = 1,
                            .bar_sign_colours = 1};
}

rbl_status rbl_compare_build(const rbl_log *logs, const rbl_aligned *al, int count, const rbl_corridor *c, double s_line,
                             const double *sectors, size_t ns, rbl_units units, rbl_compare *cmp, rbl_error *err) {
    memset(cmp, 0, sizeof *cmp);
    cmp->count = count < RBL_CMP_MAX_LOGS ? count : RBL_CMP_MAX_LOGS;
    cmp->units = units;
    size_t m = al[0].grid;
    for (int k = 1; k < cmp->count; ++k) m = m < al[k].grid ? m : al[k].grid;
    cmp->m = m;
    cmp->grid = malloc(m * sizeof(double));
    int ok = cmp->grid != NULL;
    for (int k = 0; k < cmp->count && ok; ++k) {
        cmp->dt[k] = malloc(m * sizeof(double));
        cmp->v[k] = malloc(m * sizeof(double));
        ok = cmp->dt[k] && cmp->v[k];
    }
    if (!ok) {
        rbl_compare_free(cmp);
        return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory for the comparison");
    }
    /* the differences on the common grid, every metre from the line */
    for (size_t i = 0; i < m; ++i) cmp->grid[i] = (double)i;
    for (int k = 0; k < cmp->count; ++k) {
        cmp->name[k] = logs[k].name;
        cmp->lap_time[k] = al[k].lap_time;
        cmp->logged[k] = logs[k].logged_lap_time;
        for (size_t i = 0; i < m; ++i) {
            cmp->dt[k][i] = al[k].t_grid[i] - al[0].t_grid[i];
            cmp->v[k][i] = rbl_units_speed(units, al[k].v_grid[i]);
        }
    }
    double L = c->length;
    find_corners(cmp, c, s_line);
    corner_gains(cmp, &L);
    find_sectors(cmp, logs, al, sectors, ns, (double)(m - 1));
    build_tables(cmp);
    build_charts(cmp);
    build_map(cmp, c, s_line);
    return RBL_OK;
}

void rbl_compare_free(rbl_compare *cmp) {
    free(cmp->grid);
    for (int k = 0; k < RBL_CMP_MAX_LOGS; ++k) free(cmp->dt[k]), free(cmp->v[k]);
    free(cmp->bar_x), free(cmp->bar_y), free(cmp->map_value), free(cmp->lx), free(cmp->ly), free(cmp->rx), free(cmp->ry);
    free(cmp->label_x), free(cmp->label_y);
    memset(cmp, 0, sizeof *cmp);
}

/* ---- text and files ---- */

void rbl_compare_print(const rbl_compare *cmp, int k, FILE *out) {
    const char *su = rbl_units_speed_label(cmp->units);
    fprintf(out, "\n%s against %s: %+.3f s at the line; gains and losses by corner (+ lost, - gained):\n", cmp->name[k],
            cmp->name[0], cmp->lap_time[k] - cmp->lap_time[0]);
    fprintf(out, "  %-7s %7s %7s %7s %9s %8s %8s   v min [%s] %-10s %s\n", "corner", "from", "apex", "to", "dt [s]", "entry",
            "exit", su, cmp->name[k], cmp->name[0]);
    double end = (double)(cmp->m - 1), sum = 0.0;
    int worst = -1, best = -1;
    for (size_t q = 0; q < cmp->corner_count; ++q) {
        double a, b;
        rbl_corner_zone(cmp->corner, cmp->corner_count, q, end, end, &a, &b);
        double g = cmp->gain[k][q];
        sum += g;
        if (worst < 0 || g > cmp->gain[k][worst]) worst = (int)q;
        if (best < 0 || g < cmp->gain[k][best]) best = (int)q;
        fprintf(out, "  T%-2d %-3s %7.0f %7.0f %7.0f %+9.3f %+8.3f %+8.3f   %6.1f %10s %6.1f\n", cmp->corner[q].number,
                cmp->corner[q].direction > 0 ? "L" : "R", wrap(a, end), cmp->corner[q].apex, wrap(b, end), g,
                cmp->entry[k][q], g - cmp->entry[k][q], cmp->vmin[k][q], "", cmp->vmin[0][q]);
    }
    fprintf(out, "  %-31s %+9.3f\n", "all corners (the lap)", sum);
    if (worst >= 0 && cmp->gain[k][worst] > 0)
        fprintf(out, "  most time lost at T%d (%+.3f s), ", cmp->corner[worst].number, cmp->gain[k][worst]);
    if (best >= 0 && cmp->gain[k][best] < 0)
        fprintf(out, "most gained at T%d (%+.3f s)", cmp->corner[best].number, cmp->gain[k][best]);
    fprintf(out, "\n  by sector:");
    for (size_t j = 0; j < cmp->sector_count; ++j) fprintf(out, "  S%zu %+.3f s", j + 1, cmp->sector[k][j] - cmp->sector[0][j]);
    fprintf(out, "\n");
}

rbl_status rbl_compare_write_tables(const rbl_compare *cmp, const char *dir, rbl_error *err) {
    char path[1200];
    snprintf(path, sizeof path, "%s/telemetry_corners.csv", dir);
    rbl_csv_writer w;
    rbl_status st = rbl_csv_writer_open(&w, path, NULL, 0, err);
    if (st) return st;
    rbl_csv_writer_line(&w, "log,corner,direction,zone_from_m,apex_m,zone_to_m,dt_s,dt_entry_s,dt_exit_s,v_min_mps,v_min_first_mps");
    double end = (double)(cmp->m - 1);
    double to_mps = rbl_units_speed(cmp->units, 1.0);
    for (int k = 1; k < cmp->count; ++k)
        for (size_t q = 0; q < cmp->corner_count; ++q) {
            double a, b;
            rbl_corner_zone(cmp->corner, cmp->corner_count, q, end, end, &a, &b);
            char line[512];
            snprintf(line, sizeof line, "%s,%d,%s,%.1f,%.1f,%.1f,%.4f,%.4f,%.4f,%.3f,%.3f", cmp->name[k], cmp->corner[q].number,
                     cmp->corner[q].direction > 0 ? "left" : "right", wrap(a, end), cmp->corner[q].apex, wrap(b, end),
                     cmp->gain[k][q], cmp->entry[k][q], cmp->gain[k][q] - cmp->entry[k][q], cmp->vmin[k][q] / to_mps,
                     cmp->vmin[0][q] / to_mps);
            rbl_csv_writer_line(&w, line);
        }
    st = rbl_csv_writer_commit(&w, err);
    if (st) return st;
    snprintf(path, sizeof path, "%s/telemetry_sectors.csv", dir);
    st = rbl_csv_writer_open(&w, path, NULL, 0, err);
    if (st) return st;
    rbl_csv_writer_line(&w, "log,sector,to_m,time_s,dt_s,boundaries");
    for (int k = 0; k < cmp->count; ++k)
        for (size_t j = 0; j < cmp->sector_count; ++j) {
            char line[256];
            snprintf(line, sizeof line, "%s,%zu,%.2f,%.4f,%.4f,%s", cmp->name[k], j + 1, cmp->sector_at[j], cmp->sector[k][j],
                     cmp->sector[k][j] - cmp->sector[0][j], cmp->sectors_logged ? "logged" : "given");
            rbl_csv_writer_line(&w, line);
        }
    return rbl_csv_writer_commit(&w, err);
}

rbl_status rbl_compare_write_plots(const rbl_compare *cmp, const char *dir, const rbl_plot_options *o, rbl_error *err) {
    char path[1200];
    const char *ext = rbl_plot_extension(o->format);
    snprintf(path, sizeof path, "%s/telemetry_speed.%s", dir, ext);
    rbl_status st = rbl_plot_chart(path, o, &cmp->speed, err);
    if (!st) {
        snprintf(path, sizeof path, "%s/telemetry_time_difference.%s", dir, ext);
        st = rbl_plot_chart(path, o, &cmp->dt_chart, err);
    }
    if (!st && cmp->count > 1 && cmp->corner_count) {
        snprintf(path, sizeof path, "%s/telemetry_gains.%s", dir, ext);
        st = rbl_plot_chart(path, o, &cmp->bars, err);
    }
    if (!st && cmp->map_value) {
        rbl_plot_options om = *o;
        om.height = 800;
        snprintf(path, sizeof path, "%s/telemetry_map.%s", dir, ext);
        rbl_panel p = {RBL_PANEL_MAP, NULL, 0, NULL, &cmp->map, NULL};
        st = rbl_plot_panel(path, &om, &p, err);
    }
    return st;
}

rbl_status rbl_compare_report(const rbl_compare *cmp, const char *path, const char *subtitle, const char *const *warnings,
                              const rbl_plot_options *o, rbl_error *err) {
    rbl_report *r = malloc(sizeof *r);
    if (!r) return rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory for the report");
    char title[160];
    if (cmp->count > 1)
        snprintf(title, sizeof title, "ribbonlap telemetry: %.24s %+.3f s against %.24s", cmp->name[1],
                 cmp->lap_time[1] - cmp->lap_time[0], cmp->name[0]);
    else
        snprintf(title, sizeof title, "ribbonlap telemetry: %.24s %.3f s", cmp->name[0], cmp->lap_time[0]);
    rbl_report_init(r, title, subtitle);
    rbl_report_table(r, &cmp->summary);
    rbl_report_table(r, &cmp->sectors);
    rbl_report_table(r, &cmp->corners);
    for (size_t k = 0; warnings && warnings[k]; ++k) rbl_report_warning(r, "%s", warnings[k]);
    rbl_report_panel(r, (rbl_panel){RBL_PANEL_STACK, cmp->stack, 2, NULL, NULL, NULL});
    rbl_report_panel(r, (rbl_panel){RBL_PANEL_MAP, NULL, 0, NULL, &cmp->map, NULL});
    if (cmp->count > 1 && cmp->corner_count) rbl_report_panel(r, (rbl_panel){RBL_PANEL_CHART, &cmp->bars, 1, NULL, NULL, NULL});
    rbl_status st = rbl_report_write(path, r, o, err);
    free(r);
    return st;
}
