/* ribbonlap telemetry: logged laps aligned to the track and compared with each other or a simulated lap. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_cli.h"
#include "rbl_csv.h"
#include "rbl_plot.h"
#include "rbl_sim.h"
#include "rbl_telemetry.h"

static const char *const help =
    "usage: ribbonlap telemetry --log LOG [--log LOG2]... [--road ROAD.csv] [--against CHANNELS.csv] -o DIR\n\n"
    "Align logged laps to the track and compare them with the first log (or with a simulated lap): the time\n"
    "difference along the lap, the segments where most time is lost or gained (start, end, seconds, entry /\n"
    "apex / exit speeds), speed overlays, sector times, and the lap time recovered by closing each lap at the\n"
    "line. Logs: CSV with time, speed and x/y positions (metres, in the ribbon's ENU frame when --road is\n"
    "given), or FastF1 JSON exports (telemetry.Time/Speed, position_data.X/Y). Without --road the track\n"
    "reference is the first log's own position trace.\n\n"
    "  --columns SPEC     CSV column names: time=COL,speed=COL[:kph],x=COL,y=COL\n"
    "  --sectors D1,D2    sector boundaries as distances from the line (m); default: from the first log's\n"
    "                     logged sector times when the file has them\n"
    "  --against FILE     a simulated lap (ribbonlap lap -o channels: t_s, v_mps, x_m, y_m) as one more log\n"
    "  --plot-format F    png (default), svg or pdf\n";

#define MAX_LOGS 24

int rbl_cmd_telemetry(int argc, char **argv) {
    static const char *const vals[] = {"log", "road", "against", "columns", "sectors", "o", "plot-format", NULL};
    static const char *const flags[] = {"help", NULL};
    rbl_args a;
    rbl_error err;
    int done = rbl_cli_begin(argc, argv, vals, flags, help, &a, &err);
    if (done >= 0) return done;
    const char *paths[MAX_LOGS];
    int n = rbl_args_all(&a, "log", paths, MAX_LOGS - 1);
    const char *against = rbl_args_get(&a, "against"), *dir = rbl_args_get(&a, "o");
    if (against) paths[n++] = against;
    if (n < 1) return rbl_cli_usage("telemetry", "expected at least one --log");
    if (!dir) return rbl_cli_usage("telemetry", "missing -o DIR");
    rbl_plot_format pf = RBL_PLOT_PNG;
    if (rbl_cli_plot_format(&a, "telemetry", &pf)) return 2;
    rbl_log logs[MAX_LOGS];
    memset(logs, 0, sizeof logs);
    int code = 0;
    for (int k = 0; k < n && !code; ++k)
        if (rbl_log_read(paths[k], k == n - 1 && against ? "time=t_s,speed=v_mps,x=x_m,y=y_m" : rbl_args_get(&a, "columns"),
                         &logs[k], &err))
            code = rbl_cli_fail(&err);
    if (against && !code) snprintf(logs[n - 1].name, sizeof logs[n - 1].name, "simulated");
    rbl_track_ref ref;
    memset(&ref, 0, sizeof ref);
    const char *road_path = rbl_args_get(&a, "road");
    if (!code) {
        if (road_path) {
            rbl_road *road;
            if (rbl_road_read(road_path, -1, &road, &err)) code = rbl_cli_fail(&err);
            else {
                if (rbl_track_ref_from_road(road, &ref, &err)) code = rbl_cli_fail(&err);
                rbl_road_destroy(road);
            }
        } else if (rbl_track_ref_from_log(&logs[0], &ref, &err)) {
            code = rbl_cli_fail(&err);
        }
    }
    if (!code && rbl_sim_mkdir(dir, &err)) code = rbl_cli_fail(&err);
    if (code) {
        for (int k = 0; k < n; ++k) rbl_log_free(&logs[k]);
        rbl_track_ref_free(&ref);
        return code;
    }
    /* the line: where the logged times are zero (a simulated lap starts at the ribbon's line by definition) */
    double s_line = road_path ? 0.0 : rbl_track_line(logs, (size_t)(against ? n - 1 : n), &ref);
    rbl_aligned al[MAX_LOGS];
    memset(al, 0, sizeof al);
    for (int k = 0; k < n && !code; ++k)
        if (rbl_align(&logs[k], &ref, s_line, &al[k], &err)) code = rbl_cli_fail(&err);
    if (code) goto done;
    printf("track reference %.1f m (%s), line at s = %.1f m of the reference\n", ref.length,
           road_path ? road_path : "from the first log", s_line);
    printf("%-16s %10s %10s %9s\n", "log", "lap [s]", "logged", "error");
    for (int k = 0; k < n; ++k) {
        if (isfinite(logs[k].logged_lap_time))
            printf("%-16s %10.3f %10.3f %+9.3f\n", logs[k].name, al[k].lap_time, logs[k].logged_lap_time,
                   al[k].lap_time - logs[k].logged_lap_time);
        else
            printf("%-16s %10.3f %10s %9s\n", logs[k].name, al[k].lap_time, "-", "-");
    }
    /* sectors */
    double sec[2] = {NAN, NAN};
    const char *ss = rbl_args_get(&a, "sectors");
    if (ss) {
        if (sscanf(ss, "%lf,%lf", &sec[0], &sec[1]) != 2 || !(sec[0] > 0 && sec[1] > sec[0] && sec[1] < ref.length)) {
            code = rbl_cli_usage("telemetry", "--sectors %s: expected D1,D2 with 0 < D1 < D2 < %.0f m", ss, ref.length);
            goto done;
        }
    } else if (logs[0].logged_sectors[0] > 0.0) {
        double c1 = logs[0].logged_sectors[0], c2 = c1 + logs[0].logged_sectors[1];
        for (double s = 0.0; s < ref.length && !isfinite(sec[1]); s += 0.05) {
            double t = rbl_aligned_time_at(&al[0], s);
            if (!isfinite(sec[0]) && t >= c1) sec[0] = s;
            if (t >= c2) sec[1] = s;
        }
    }
    if (isfinite(sec[0]) && isfinite(sec[1])) {
        printf("\nsectors at %.1f m and %.1f m:\n%-16s %9s %9s %9s   %s\n", sec[0], sec[1], "log", "S1", "S2", "S3",
               "logged errors");
        for (int k = 0; k < n; ++k) {
            double t1 = rbl_aligned_time_at(&al[k], sec[0]), t2 = rbl_aligned_time_at(&al[k], sec[1]);
            double v[3] = {t1, t2 - t1, al[k].lap_time - t2};
            printf("%-16s %9.3f %9.3f %9.3f", logs[k].name, v[0], v[1], v[2]);
            if (logs[k].logged_sectors[0] > 0.0)
                printf("   %+.3f %+.3f %+.3f", v[0] - logs[k].logged_sectors[0], v[1] - logs[k].logged_sectors[1],
                       v[2] - logs[k].logged_sectors[2]);
            printf("\n");
        }
    }
    /* comparison with the first log: time difference and segments between the reference's speed maxima */
    size_t m = al[0].grid;
    for (int k = 1; k < n; ++k) m = m < al[k].grid ? m : al[k].grid;
    double *grid = malloc(m * sizeof *grid), *dts[MAX_LOGS];
    for (size_t i = 0; i < m; ++i) grid[i] = (double)i;
    for (int k = 0; k < n; ++k) {
        dts[k] = malloc(m * sizeof(double));
        for (size_t i = 0; i < m; ++i) dts[k][i] = al[k].t_grid[i] - al[0].t_grid[i];
    }
    /* segment anchors: local maxima of the reference speed, smoothed over 50 m, at least 150 m apart */
    size_t anchors[256], na = 0;
    anchors[na++] = 0;
    for (size_t i = 25; i + 25 < m && na < 255; ++i) {
        int peak = 1;
        for (size_t j = i - 25; j <= i + 25 && peak; ++j) peak = al[0].v_grid[j] <= al[0].v_grid[i];
        if (peak && i - anchors[na - 1] >= 150) anchors[na++] = i;
    }
    anchors[na++] = m - 1;
    for (int k = 1; k < n; ++k) {
        printf("\n%s against %s: %+.3f s at the line; biggest losses (+) and gains (-) by segment:\n", logs[k].name,
               logs[0].name, dts[k][m - 1]);
        printf("  %7s %7s %9s   %-22s %-22s\n", "start", "end", "dt [s]", "entry/apex/exit [km/h]", logs[0].name);
        double d[256];
        for (size_t q = 0; q + 1 < na; ++q) d[q] = dts[k][anchors[q + 1]] - dts[k][anchors[q]];
        int order[256];
        for (size_t q = 0; q + 1 < na; ++q) order[q] = (int)q;
        for (size_t q = 0; q + 1 < na; ++q) /* by loss, descending */
            for (size_t r = q + 1; r + 1 < na; ++r)
                if (d[order[r]] > d[order[q]]) {
                    int tmp = order[q];
                    order[q] = order[r];
                    order[r] = tmp;
                }
        for (size_t q = 0; q + 1 < na && q < 5; ++q) {
            size_t i0 = anchors[order[q]], i1 = anchors[order[q] + 1], ia = i0;
            for (size_t i = i0; i <= i1; ++i)
                if (al[k].v_grid[i] < al[k].v_grid[ia]) ia = i;
            size_t ib = i0;
            for (size_t i = i0; i <= i1; ++i)
                if (al[0].v_grid[i] < al[0].v_grid[ib]) ib = i;
            printf("  %7.0f %7.0f %+9.3f   %5.1f/%5.1f/%5.1f      %5.1f/%5.1f/%5.1f\n", grid[i0], grid[i1], d[order[q]],
                   3.6 * al[k].v_grid[i0], 3.6 * al[k].v_grid[ia], 3.6 * al[k].v_grid[i1], 3.6 * al[0].v_grid[i0],
                   3.6 * al[0].v_grid[ib], 3.6 * al[0].v_grid[i1]);
        }
    }
    /* telemetry.csv and plots */
    {
        char path[1200];
        snprintf(path, sizeof path, "%s/telemetry.csv", dir);
        rbl_csv_writer w;
        if (rbl_csv_writer_open(&w, path, NULL, 0, &err)) {
            code = rbl_cli_fail(&err);
        } else {
            char header[8192];
            size_t hl = (size_t)snprintf(header, sizeof header, "distance_m");
            for (int k = 0; k < n; ++k)
                hl += (size_t)snprintf(header + hl, sizeof header - hl, ",t_s_%s,v_mps_%s,dt_s_%s", logs[k].name,
                                       logs[k].name, logs[k].name);
            rbl_csv_writer_line(&w, header);
            w.column_count = 1 + 3 * (size_t)n;
            double *row = malloc(w.column_count * sizeof *row);
            for (size_t i = 0; i < m; ++i) {
                size_t c = 0;
                row[c++] = grid[i];
                for (int k = 0; k < n; ++k) {
                    row[c++] = al[k].t_grid[i];
                    row[c++] = al[k].v_grid[i];
                    row[c++] = dts[k][i];
                }
                rbl_csv_writer_row(&w, row, 0);
            }
            free(row);
            if (rbl_csv_writer_commit(&w, &err)) code = rbl_cli_fail(&err);
        }
        int np = n < 8 ? n : 8;
        rbl_series s[8];
        for (int k = 0; k < np && !code; ++k) s[k] = (rbl_series){grid, dts[k], m, logs[k].name, 0};
        snprintf(path, sizeof path, "%s/telemetry_time_difference.%s", dir, rbl_plot_extension(pf));
        if (!code && rbl_plot_lines(path, pf, "Time difference to the first log", "distance from the line [m]",
                                    "dt [s]", s, (size_t)np, &err))
            code = rbl_cli_fail(&err);
        for (int k = 0; k < np && !code; ++k) s[k] = (rbl_series){grid, al[k].v_grid, m, logs[k].name, 0};
        snprintf(path, sizeof path, "%s/telemetry_speed.%s", dir, rbl_plot_extension(pf));
        if (!code && rbl_plot_lines(path, pf, "Speed", "distance from the line [m]", "speed [m/s]", s, (size_t)np, &err))
            code = rbl_cli_fail(&err);
    }
    for (int k = 0; k < n; ++k) free(dts[k]);
    free(grid);
done:
    for (int k = 0; k < n; ++k) {
        rbl_aligned_free(&al[k]);
        rbl_log_free(&logs[k]);
    }
    rbl_track_ref_free(&ref);
    return code;
}
