/* ribbonlap telemetry: logged laps aligned to the track and compared with each other or a simulated lap, only
 * when they lie on the same track in the same frame. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_cli.h"
#include "rbl_csv.h"
#include "rbl_json.h"
#include "rbl_lap_figures.h"
#include "rbl_plot.h"
#include "rbl_report.h"
#include "rbl_sim.h"
#include "rbl_spline.h"
#include "rbl_telemetry.h"
#include "rbl_telemetry_check.h"
#include "rbl_telemetry_compare.h"
#include "rbl_telemetry_gps.h"

static const char *const help =
    "usage: ribbonlap telemetry --log LOG [--log LOG2]... [--road ROAD.csv] [--against CHANNELS.csv] -o DIR\n\n"
    "Align logged laps to the track and compare them with the first log (or with a simulated lap): the time\n"
    "difference along the lap, the time gained and lost in every corner (corners found from the curvature and\n"
    "numbered from the line) and sector, speed overlays, and the lap time recovered by closing each lap at the\n"
    "line. A log is compared only when it lies on the track: at least 90 % of its samples within the edges plus\n"
    "--tolerance, running forward, covering the lap; otherwise the command stops (exit 2) with the distance\n"
    "found. Logs (docs/telemetry.md): CSV with time, speed and x/y (metres, in the ribbon's ENU frame) or lat/lon\n"
    "columns (RaceChrono CSV v3 and AiM CSV exports included), GPX tracks, VBOX .vbo files, FastF1 JSON exports.\n"
    "lat/lon logs are projected with the ribbon's georeference. Without --road the track is the first log's\n"
    "own trace, and every other log must lie within 12 m of it.\n\n"
    "  --road ROAD.csv    the ribbon the logs are compared on (needed for a simulated lap)\n"
    "  --against FILE     a simulated lap (ribbonlap lap -o channels: t_s, v_mps, x_m, y_m) as one more log\n"
    "  --register         fit logs in their own frame (FastF1, x/y) onto the road by a rotation and a translation\n"
    "  --tolerance M      how far beyond the edges a sample may lie (default 5 m)\n"
    "  --lap N|fastest    which complete lap of a session log (default fastest)\n"
    "  --columns SPEC     CSV column names: time=COL,speed=COL[:kph],x=COL,y=COL or lat=COL,lon=COL\n"
    "  --sectors D1,D2    sector boundaries as distances from the line (m); default: the first log's logged\n"
    "                     sector times when it has them, else thirds of the lap\n"
    "  --plot-format F    png (default), svg or pdf; --units kmh|si (default kmh)\n"
    "  --report FILE      a one-page report (.pdf or .html)\n";

#define MAX_LOGS RBL_CMP_MAX_LOGS

typedef struct session {
    int n;
    const char *path[MAX_LOGS];
    rbl_log log[MAX_LOGS];
    rbl_aligned al[MAX_LOGS];
    int simulated; /* 1: the last log is --against */
    const char *road_path;
    rbl_road *road;
    rbl_corridor corridor;
    rbl_track_ref ref;
    double s_line, tolerance;
    char notes[8][240];
    int note_count;
} session;

static void note(session *S, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* A remark for the output and the report's warnings. */
static void note(session *S, const char *fmt, ...) {
    if (S->note_count >= 8) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(S->notes[S->note_count++], sizeof S->notes[0], fmt, ap);
    va_end(ap);
}

static void free_session(session *S) {
    for (int k = 0; k < S->n; ++k) {
        rbl_aligned_free(&S->al[k]);
        rbl_log_free(&S->log[k]);
    }
    rbl_corridor_free(&S->corridor);
    rbl_track_ref_free(&S->ref);
    rbl_road_destroy(S->road);
}

static const char *base_name(const char *path) {
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

/* The hint at the end of an error for a log that does not lie where it is compared. */
static const char *hint_for(const session *S, const rbl_log *l, int registered) {
    if (!S->road) {
        if (l->frame == RBL_FRAME_RIBBON) return " (a simulated lap is in its ribbon's frame: give that ribbon with --road)";
        return " (without --road the track is the first log's trace: logs in other frames need --road, and --register)";
    }
    switch (l->frame) {
    case RBL_FRAME_FASTF1:
        return registered ? "" : " (FastF1 positions are in the F1 live-timing frame: add --register to fit them onto the road)";
    case RBL_FRAME_WGS84: return " (lat/lon logs are projected with the ribbon's georeference)";
    case RBL_FRAME_RIBBON: return " (was the simulation run on this ribbon?)";
    default:
        return registered ? "" : " (x/y logs must be in the ribbon's ENU frame; add --register for a log in its own frame)";
    }
}

/* ---- placing the logs ---- */

static rbl_status project_all(session *S, rbl_error *err) {
    const rbl_georef *geo = S->road ? rbl_road_georef(S->road) : NULL;
    rbl_georef shared;
    memset(&shared, 0, sizeof shared);
    for (int k = 0; k < S->n; ++k) {
        rbl_log *l = &S->log[k];
        if (l->frame != RBL_FRAME_WGS84) continue;
        if (S->road && !(geo && geo->valid && geo->epsg > 0))
            return rbl_error_set(err, RBL_ERR_USAGE, S->path[k], -1, "a ribbon with a georeference (# ribbonlap georef: ...)",
                                 "the log is in lat/lon and %s has no georeference (built from local ENU edges without "
                                 "--origin), so the log cannot be placed on it", base_name(S->road_path));
        rbl_status st = rbl_log_project(l, geo, &shared, err);
        if (st) return st;
    }
    return RBL_OK;
}

/* With a road: register (when asked) and check every log on the ribbon's corridor; cut session logs to a lap. */
static rbl_status place_on_road(session *S, int do_register, int lap, rbl_error *err) {
    for (int k = 0; k < S->n; ++k) {
        rbl_log *l = &S->log[k];
        int registered = 0;
        if (do_register && (l->frame == RBL_FRAME_FASTF1 || l->frame == RBL_FRAME_LOCAL)) {
            rbl_rigid m;
            rbl_status st = rbl_log_register(l, &S->corridor, &m, err);
            if (st) return st;
            rbl_log_move(l, &m);
            registered = 1;
            note(S, "%s: registered onto the road: rotation %.2f deg, shift (%.1f, %.1f) m, %.1f m RMS from the spine",
                 l->name, m.angle * 180.0 / 3.14159265358979, m.tx, m.ty, m.rms);
        }
        /* a session: keep one lap between two crossings of the line (out-laps and pit stops drop out) */
        double tc[256], lt;
        size_t nc = rbl_log_crossings(l, &S->corridor, S->tolerance, tc, 256);
        if (nc >= 2) {
            rbl_status st = rbl_log_pick_lap(l, tc, nc, lap, &lt, err);
            if (st) return st;
            if (lap > 0) note(S, "%s: lap %d of %zu complete laps (%.3f s between its line crossings)", l->name, lap, nc - 1, lt);
            else if (nc == 2) note(S, "%s: its one complete lap (%.3f s between its line crossings)", l->name, lt);
            else note(S, "%s: the fastest of %zu complete laps (%.3f s between its line crossings)", l->name, nc - 1, lt);
        }
        /* the (picked) lap must lie on the road */
        rbl_fit_report r;
        rbl_status st = rbl_log_fit(l, &S->corridor, S->tolerance, &r, NULL, err);
        char what[160];
        snprintf(what, sizeof what, "%s", base_name(S->road_path));
        if (!st) st = rbl_fit_accept(&r, S->path[k], what, S->tolerance, hint_for(S, l, registered), err);
        if (st) return st;
        if (r.inside < 0.98)
            note(S, "%s: %.0f %% of the samples on the road (median %.1f m beyond the edges, farthest %.1f m at t = %.1f s)",
                 l->name, 100.0 * r.inside, r.median_outside, r.max_outside, r.t_max);
        if (nc < 2) {
            /* one lap timed from its own zero: the log must start at the line */
            double s0 = remainder(r.s_first - rbl_interp1(l->tv, l->v, l->v_count, l->t[0]) * l->t[0], S->corridor.length);
            if (fabs(s0) > 60.0)
                return rbl_error_set(err, RBL_ERR_GEOMETRY, S->path[k], -1, "a log timed from the line, or a complete lap "
                                     "between two crossings", "at t = 0 it is %.0f m from the line and it crosses the line "
                                     "%zu time%s", s0, nc, nc == 1 ? "" : "s");
        }
    }
    return RBL_OK;
}

/* Without a road: the first log's trace is the track; every other log must lie on it. */
static rbl_status place_on_trace(session *S, rbl_error *err) {
    rbl_status st = rbl_track_ref_from_log(&S->log[0], &S->ref, err);
    if (!st) st = rbl_corridor_from_ref(&S->ref, RBL_TRACE_HALF_WIDTH, &S->corridor, err);
    if (st) {
        if (err) snprintf(err->file, sizeof err->file, "%s", S->path[0]); /* the trace is the first log's */
        return st;
    }
    for (int k = 1; k < S->n; ++k) {
        rbl_fit_report r;
        char what[160];
        snprintf(what, sizeof what, "the trace of %s", S->log[0].name);
        st = rbl_log_fit(&S->log[k], &S->corridor, S->tolerance, &r, NULL, err);
        if (!st) st = rbl_fit_accept(&r, S->path[k], what, S->tolerance, hint_for(S, &S->log[k], 0), err);
        if (st) return st;
    }
    return RBL_OK;
}

/* ---- outputs ---- */

static rbl_status write_channels(const session *S, const rbl_compare *cmp, const char *dir, rbl_error *err) {
    char path[1200], header[8192];
    snprintf(path, sizeof path, "%s/telemetry.csv", dir);
    size_t hl = (size_t)snprintf(header, sizeof header, "distance_m");
    for (int k = 0; k < S->n; ++k)
        hl += (size_t)snprintf(header + hl, sizeof header - hl, ",t_s_%s,v_mps_%s,dt_s_%s", S->log[k].name, S->log[k].name,
                               S->log[k].name);
    rbl_csv_writer w;
    rbl_status st = rbl_csv_writer_open(&w, path, NULL, 0, err);
    if (st) return st;
    rbl_csv_writer_line(&w, header);
    w.column_count = 1 + 3 * (size_t)S->n;
    double *row = malloc(w.column_count * sizeof *row);
    for (size_t i = 0; i < cmp->m && row; ++i) {
        size_t c = 0;
        row[c++] = (double)i;
        for (int k = 0; k < S->n; ++k) {
            row[c++] = S->al[k].t_grid[i];
            row[c++] = S->al[k].v_grid[i];
            row[c++] = S->al[k].t_grid[i] - S->al[0].t_grid[i];
        }
        rbl_csv_writer_row(&w, row, 0);
    }
    free(row);
    return rbl_csv_writer_commit(&w, err);
}

static rbl_status write_summary(const session *S, const rbl_compare *cmp, const char *dir, rbl_error *err) {
    rbl_text t;
    rbl_text_init(&t);
    rbl_json_begin(&t);
    rbl_json_number(&t, "reference_length_m", S->corridor.length);
    rbl_json_string(&t, "reference", S->road ? S->road_path : "the first log's trace");
    rbl_text_printf(&t, ",\n  \"laps\": [");
    for (int k = 0; k < S->n; ++k) {
        rbl_text_printf(&t, "%s{\"log\": \"%s\", \"lap_time_s\": %.6f, \"logged_lap_time_s\": ", k ? ", " : "", S->log[k].name,
                        S->al[k].lap_time);
        if (isfinite(S->log[k].logged_lap_time)) rbl_text_printf(&t, "%.6f", S->log[k].logged_lap_time);
        else rbl_text_printf(&t, "null");
        rbl_text_printf(&t, ", \"dt_s\": %.6f}", S->al[k].lap_time - S->al[0].lap_time);
    }
    rbl_text_printf(&t, "]");
    rbl_json_int(&t, "corners", (long)cmp->corner_count);
    rbl_json_end(&t);
    char path[1200];
    snprintf(path, sizeof path, "%s/summary.json", dir);
    rbl_status st = rbl_text_write(&t, path, err);
    rbl_text_free(&t);
    return st;
}

static void print_laps(const session *S, const rbl_compare *cmp) {
    printf("track reference %.1f m (%s), line at s = %.1f m of the reference\n", S->corridor.length,
           S->road ? S->road_path : "from the first log", S->s_line);
    for (int k = 0; k < S->note_count; ++k) printf("note: %s\n", S->notes[k]);
    printf("%-16s %10s %10s %9s\n", "log", "lap [s]", "logged", "error");
    for (int k = 0; k < S->n; ++k) {
        if (isfinite(S->log[k].logged_lap_time))
            printf("%-16s %10.3f %10.3f %+9.3f\n", S->log[k].name, S->al[k].lap_time, S->log[k].logged_lap_time,
                   S->al[k].lap_time - S->log[k].logged_lap_time);
        else
            printf("%-16s %10.3f %10s %9s\n", S->log[k].name, S->al[k].lap_time, "-", "-");
    }
    printf("\nsectors at");
    for (size_t j = 0; j + 1 < cmp->sector_count; ++j) printf(" %.1f m", cmp->sector_at[j]);
    printf(" (%s):\n%-16s", cmp->sectors_logged ? "from the first log's logged sector times" : "given or thirds", "log");
    for (size_t j = 0; j < cmp->sector_count; ++j) printf(" %8s%zu", "S", j + 1);
    printf("%s\n", cmp->sectors_logged ? "   against the logged sector times" : "");
    for (int k = 0; k < S->n; ++k) {
        printf("%-16s", S->log[k].name);
        for (size_t j = 0; j < cmp->sector_count; ++j) printf(" %9.3f", cmp->sector[k][j]);
        /* the logged sector times are comparable only at the boundaries they define */
        if (cmp->sectors_logged && S->log[k].logged_sectors[0] > 0.0)
            for (size_t j = 0; j < cmp->sector_count && j < 3; ++j) printf(" %+.3f", cmp->sector[k][j] - S->log[k].logged_sectors[j]);
        printf("\n");
    }
    for (int k = 1; k < S->n; ++k) rbl_compare_print(cmp, k, stdout);
}

/* ---- the command ---- */

/* The options: -1 to go on, else the exit code of a usage error. */
static int parse(session *S, const rbl_args *a, int *do_register, int *lap, rbl_error *err) {
    S->n = rbl_args_all(a, "log", S->path, MAX_LOGS - 1);
    const char *against = rbl_args_get(a, "against");
    if (against) S->path[S->n++] = against, S->simulated = 1;
    if (S->n < 1) return rbl_cli_usage("telemetry", "expected at least one --log");
    if (!rbl_args_get(a, "o")) return rbl_cli_usage("telemetry", "missing -o DIR");
    if (rbl_args_double(a, "tolerance", 5.0, 0.0, 100.0, &S->tolerance, err)) return rbl_cli_fail(err);
    *do_register = rbl_args_flag(a, "register");
    S->road_path = rbl_args_get(a, "road");
    if (*do_register && !S->road_path) return rbl_cli_usage("telemetry", "--register needs --road: logs are fitted onto a ribbon");
    const char *lp = rbl_args_get(a, "lap");
    *lap = 0;
    if (lp && strcmp(lp, "fastest") != 0) {
        char *end;
        long v = strtol(lp, &end, 10);
        if (*end || v < 1 || v > 10000) return rbl_cli_usage("telemetry", "--lap %s: expected a lap number from 1, or fastest", lp);
        *lap = (int)v;
    }
    return -1;
}

int rbl_cmd_telemetry(int argc, char **argv) {
    static const char *const vals[] = {"log", "road", "against", "columns", "sectors", "o", "plot-format", "units", "report",
                                       "tolerance", "lap", NULL};
    static const char *const flags[] = {"help", "register", NULL};
    rbl_args a;
    rbl_error err;
    int done = rbl_cli_begin(argc, argv, vals, flags, help, &a, &err);
    if (done >= 0) return done;
    if ((done = rbl_cli_no_positional(&a, "telemetry")) >= 0) return done;
    /* every input and output registered, and the outputs checked, before any work */
    static const char *const io_in[] = {"road", "log", "against", NULL}, *const io_out[] = {"report", NULL}, *const io_dir[] = {"o", NULL};
    static const rbl_cli_files io_files = {io_in, io_out, io_dir, 0};
    int io = rbl_cli_io(&a, &io_files);
    if (io >= 0) return io;
    rbl_plot_options po = rbl_plot_options_default();
    const char *report = NULL, *dir = rbl_args_get(&a, "o"), *sectors_text = rbl_args_get(&a, "sectors");
    if (rbl_cli_plot_format(&a, "telemetry", &po.format) || rbl_cli_units(&a, "telemetry", &po.units) ||
        rbl_cli_report(&a, "telemetry", &report))
        return 2;
    session *S = calloc(1, sizeof *S);
    if (!S) return 1;
    int do_register = 0, lap = 0, code;
    double sectors[RBL_CMP_MAX_SECTORS];
    size_t ns = 0;
    code = parse(S, &a, &do_register, &lap, &err);
    if (code >= 0) {
        free(S);
        return code;
    }
    code = 0;
    /* read every log; the simulated lap is in its ribbon's frame */
    for (int k = 0; k < S->n && !code; ++k) {
        int sim = S->simulated && k == S->n - 1;
        if (rbl_log_read_any(S->path[k], sim ? "time=t_s,speed=v_mps,x=x_m,y=y_m" : rbl_args_get(&a, "columns"), &S->log[k], &err))
            code = rbl_cli_fail(&err);
        else if (sim) {
            snprintf(S->log[k].name, sizeof S->log[k].name, "simulated");
            S->log[k].frame = RBL_FRAME_RIBBON;
        }
    }
    if (!code && S->road_path) {
        if (rbl_road_read(S->road_path, -1, &S->road, &err) || rbl_corridor_from_road(S->road, &S->corridor, &err) ||
            rbl_track_ref_from_road(S->road, &S->ref, &err))
            code = rbl_cli_fail(&err);
    }
    if (!code && project_all(S, &err)) code = rbl_cli_fail(&err);
    if (!code && (S->road ? place_on_road(S, do_register, lap, &err) : place_on_trace(S, &err))) code = rbl_cli_fail(&err);
    if (!code && sectors_text &&
        rbl_sim_parse_sectors(sectors_text, S->corridor.length, sectors, RBL_CMP_MAX_SECTORS - 1, &ns) != 0)
        code = rbl_cli_usage("telemetry", "--sectors %s: expected increasing distances D1,D2,... inside (0, %.0f m)", sectors_text,
                             S->corridor.length);
    if (!code && rbl_sim_mkdir(dir, &err)) code = rbl_cli_fail(&err);
    /* the line: the ribbon's start, or where the logged times are zero (a simulated lap starts at the line) */
    if (!code) S->s_line = S->road ? 0.0 : rbl_track_line(S->log, (size_t)(S->simulated ? S->n - 1 : S->n), &S->ref);
    for (int k = 0; k < S->n && !code; ++k)
        if (rbl_align(&S->log[k], &S->ref, S->s_line, &S->al[k], &err)) code = rbl_cli_fail(&err);
    rbl_compare *cmp = code ? NULL : calloc(1, sizeof *cmp);
    if (!code && (!cmp || rbl_compare_build(S->log, S->al, S->n, &S->corridor, S->s_line, ns ? sectors : NULL, ns, po.units, cmp,
                                            &err)))
        code = cmp ? rbl_cli_fail(&err) : 1;
    if (!code) {
        print_laps(S, cmp);
        if (write_channels(S, cmp, dir, &err) || rbl_compare_write_tables(cmp, dir, &err) ||
            rbl_compare_write_plots(cmp, dir, &po, &err) || write_summary(S, cmp, dir, &err))
            code = rbl_cli_fail(&err);
    }
    if (!code && report) {
        char sub[400];
        snprintf(sub, sizeof sub, "%d log%s on %s; distances from the line; %s; dt + behind the first log", S->n,
                 S->n == 1 ? "" : "s", S->road ? base_name(S->road_path) : "the first log's trace",
                 po.units == RBL_UNITS_SI ? "SI units" : "km/h");
        const char *warn[9];
        int nw = 0;
        for (int k = 0; k < S->note_count && nw < 8; ++k) warn[nw++] = S->notes[k];
        warn[nw] = NULL;
        if (rbl_compare_report(cmp, report, sub, warn, &po, &err)) code = rbl_cli_fail(&err);
    }
    if (cmp) rbl_compare_free(cmp);
    free(cmp);
    free_session(S);
    free(S);
    return code;
}
