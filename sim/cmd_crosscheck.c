/* ribbonlap crosscheck: a full optimal-control (OCP) result against the QSS inner stage on the OCP's own path.
 *
 * The QSS profile at Level 0 is the fastest a vehicle with the given envelope can go along a fixed path, so an
 * OCP that reports higher speeds somewhere either violates a constraint there or uses another model (tyres,
 * load, the ẇ term, Ω' differences); one that is slower is penalised (jerk, smoothing) or conservative. The
 * command runs the inner stage on the OCP's path and reports both lap times, the speed difference along the
 * lap (RMS, worst, by 100 m section), the intervals above and below the QSS, the apex speeds and a plot. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_cli.h"
#include "rbl_csv.h"
#include "rbl_range.h"
#include "rbl_json.h"
#include "rbl_plot.h"
#include "rbl_sim.h"

static const char *const help =
    "usage: ribbonlap crosscheck --road ROAD.csv --ocp RESULT.csv --vehicle V.yaml [options]\n\n"
    "Compare a full optimal-control result with the QSS inner stage on the OCP's own path: both lap times, the\n"
    "speed difference along the lap (RMS, worst, by 100 m section), where the OCP is above the QSS (a constraint\n"
    "it violates, or a model mismatch) and below it (penalised or conservative), apex speeds, and a plot.\n\n"
    "  --ocp RESULT.csv       TUM's racing line (s_opt, n_opt, v_opt[, t_opt]), ribbonlap's channel CSV (s_m, n_m,\n"
    "                         v_mps[, t_s]) or a generic s,n,v[,t] CSV (n positive to the left, metres, m/s, s)\n"
    "  --jerk none|long|full  the QSS Level (default none: the envelope, an upper bound on any lap on that path)\n"
    "  --integrator cvode|grid, --step M, --omega-rate spline|nodes, --no-wdot   as for 'ribbonlap lap'\n"
    "  --tol V                speed difference counted as above or below the QSS (default 0.1 m/s)\n"
    "  -o CROSSCHECK.csv      per station: s_m, distance_m, v_ocp_mps, v_qss_mps, v_lim_mps, dv_mps (OCP - QSS)\n"
    "  --summary SUMMARY.json both lap times, the statistics, sections, intervals and apexes\n"
    "  --plot-dir DIR         crosscheck_speed (both speeds and V_lim) and crosscheck_dv, --plot-format png|svg|pdf\n";

/* The OCP's speeds (and times, when given) from its file, by row. */
typedef struct ocp_data {
    size_t count;
    double *s, *v, *t; /* t NULL when the file has no time column */
} ocp_data;

static void ocp_free(ocp_data *o) {
    free(o->s);
    free(o->v);
    free(o->t);
}

static rbl_status ocp_read(const char *file, ocp_data *o, rbl_error *err) {
    memset(o, 0, sizeof *o);
    rbl_csv csv;
    rbl_status st = rbl_csv_read(file, &csv, err);
    if (st) return st;
    static const char *const s_names[] = {"s_opt", "s_m", "s", NULL};
    static const char *const v_names[] = {"v_opt", "v_mps", "v", NULL};
    static const char *const t_names[] = {"t_opt", "t_s", "t", NULL};
    int cs = rbl_csv_column_any(&csv, s_names), cv = rbl_csv_column_any(&csv, v_names);
    int ct = rbl_csv_column_any(&csv, t_names);
    size_t n = csv.row_count;
    if (cs < 0 || cv < 0) {
        st = rbl_error_set(err, RBL_ERR_FORMAT, file, -1, "an OCP result with s and v columns (s_opt,v_opt; s_m,v_mps; s,v)",
                           "missing the %s column", cs < 0 ? "s" : "v");
    } else {
        o->count = n;
        o->s = malloc((n + 1) * sizeof *o->s);
        o->v = malloc((n + 1) * sizeof *o->v);
        o->t = ct >= 0 ? malloc((n + 1) * sizeof *o->t) : NULL;
        if (!o->s || !o->v || (ct >= 0 && !o->t)) st = rbl_error_set(err, RBL_ERR_NOMEM, file, -1, NULL, "out of memory");
    }
    for (size_t r = 0; r < n && !st; ++r) {
        /* the plausible ranges (docs/input-ranges.md), at the file's line */
        st = rbl_csv_number_in(&csv, r, (size_t)cs, -RBL_RANGE_S_M, RBL_RANGE_S_M, "m", &o->s[r], err);
        if (!st) st = rbl_csv_number_in(&csv, r, (size_t)cv, 0.0, RBL_RANGE_SPEED_MPS, "m/s", &o->v[r], err);
        if (!st && o->t) st = rbl_csv_number_in(&csv, r, (size_t)ct, -RBL_RANGE_TIME_S, RBL_RANGE_TIME_S, "s", &o->t[r], err);
        if (!st && !(o->v[r] > 0.0 && o->v[r] < 200.0))
            st = rbl_error_set(err, RBL_ERR_VALUE, file, csv.lines[r], "0 < v < 200 m/s", "v = %g", o->v[r]);
    }
    rbl_csv_free(&csv);
    if (st) ocp_free(o);
    return st;
}

/* The comparison, station by station, and its statistics. */
typedef struct cmp {
    size_t n;
    double *v_ocp, *dv;
    double t_ocp_file, t_ocp_path, t_qss; /* s: the OCP's own time (NAN without t), its speeds on our path */
    double rms, worst;
    size_t i_worst;
    long above, below, above_vlim;        /* stations */
} cmp;

/* Time of speeds v along the path's stations: dt = 2 dsigma / (v_i + v_j), closed laps back to the line. */
static double path_time(const rbl_path_stations *st, const double *v) {
    double T = 0.0;
    size_t N = st->count, last = st->closed ? N : N - 1;
    for (size_t i = 0; i < last; ++i) {
        size_t j = i + 1 < N ? i + 1 : 0;
        T += st->ds * (st->lambda[i] + st->lambda[j]) / (v[i] + v[j]);
    }
    return T;
}

static void compare(const rbl_path_stations *st, const rbl_lap *lap, const ocp_data *o, double tol, cmp *c) {
    size_t N = st->count, hint = 0;
    c->rms = c->worst = 0.0;
    c->i_worst = 0;
    c->above = c->below = c->above_vlim = 0;
    for (size_t i = 0; i < N; ++i) {
        c->v_ocp[i] = rbl_sim_ocp_speed_at(o->s, o->v, o->count, st->s[i], st->length, st->closed, &hint);
        c->dv[i] = c->v_ocp[i] - lap->v[i];
        c->rms += c->dv[i] * c->dv[i];
        if (fabs(c->dv[i]) > fabs(c->worst)) {
            c->worst = c->dv[i];
            c->i_worst = i;
        }
        c->above += c->dv[i] > tol;
        c->below += c->dv[i] < -tol;
        c->above_vlim += c->v_ocp[i] > lap->v_lim[i] + tol;
    }
    c->rms = sqrt(c->rms / (double)N);
    c->t_qss = lap->lap_time;
    c->t_ocp_path = path_time(st, c->v_ocp);
    c->t_ocp_file = NAN;
    if (o->t) {
        c->t_ocp_file = o->t[o->count - 1] - o->t[0];
        /* a closed lap without its closing row: the last segment from the speeds */
        double gap = o->s[0] + st->length - o->s[o->count - 1];
        if (st->closed && gap > 1e-3)
            c->t_ocp_file += 2.0 * gap / (o->v[o->count - 1] + o->v[0]);
    }
}

/* Contiguous intervals of stations where sign * dv > tol: the five with the largest |dv|, printed and in JSON. */
static void intervals(FILE *f, rbl_text *js, const char *key, const rbl_path_stations *st, const rbl_lap *lap,
                      const cmp *c, int sign, double tol) {
    enum { KEEP = 5 };
    size_t a0[KEEP], a1[KEEP];
    double peak[KEEP];
    int kept = 0;
    long total = 0;
    size_t N = st->count;
    for (size_t i = 0; i < N;) {
        if (!(sign * c->dv[i] > tol)) {
            ++i;
            continue;
        }
        size_t j = i;
        double pk = 0.0;
        while (j < N && sign * c->dv[j] > tol) pk = fmax(pk, fabs(c->dv[j++]));
        ++total;
        /* keep the five largest peaks, sorted */
        int at = kept < KEEP ? kept++ : KEEP;
        if (at == KEEP && pk <= peak[KEEP - 1]) {
            i = j;
            continue;
        }
        if (at == KEEP) at = KEEP - 1;
        while (at > 0 && peak[at - 1] < pk) {
            a0[at] = a0[at - 1];
            a1[at] = a1[at - 1];
            peak[at] = peak[at - 1];
            --at;
        }
        a0[at] = i;
        a1[at] = j - 1;
        peak[at] = pk;
        i = j;
    }
    fprintf(f, "%s  %ld interval(s)%s\n", sign > 0 ? "OCP above the QSS" : "OCP below the QSS", total,
            total ? ", largest:" : "");
    rbl_text_printf(js, ",\n  \"%s\": {\"intervals\": %ld, \"largest\": [", key, total);
    for (int k = 0; k < kept; ++k) {
        int over = 0;
        for (size_t i = a0[k]; i <= a1[k]; ++i) over |= c->v_ocp[i] > lap->v_lim[i] + tol;
        fprintf(f, "    s = %7.1f .. %7.1f m   %+.2f m/s%s\n", st->s[a0[k]], st->s[a1[k]], sign * peak[k],
                over ? "   (above V_lim: the OCP exceeds the corner's speed limit)" : "");
        rbl_text_printf(js, "%s{\"s0_m\": %.2f, \"s1_m\": %.2f, \"peak_mps\": %.4f, \"above_v_lim\": %s}", k ? ", " : "",
                        st->s[a0[k]], st->s[a1[k]], sign * peak[k], over ? "true" : "false");
    }
    rbl_text_printf(js, "]}");
}

/* 100 m sections of s: the mean speed difference and the time the OCP loses (+) or gains there. */
static void sections(FILE *f, rbl_text *js, const rbl_path_stations *st, const rbl_lap *lap, const cmp *c) {
    size_t N = st->count, last = st->closed ? N : N - 1;
    int nsec = (int)ceil(st->length / 100.0);
    int worst[3] = {-1, -1, -1};
    double dts[3] = {0, 0, 0};
    rbl_text_printf(js, ",\n  \"sections\": [");
    for (int k = 0; k < nsec; ++k) {
        double dt = 0.0, dvs = 0.0;
        long cnt = 0;
        for (size_t i = 0; i < last; ++i) {
            if (!(st->s[i] >= 100.0 * k && st->s[i] < 100.0 * (k + 1))) continue;
            size_t j = i + 1 < N ? i + 1 : 0;
            double dsig = 0.5 * st->ds * (st->lambda[i] + st->lambda[j]);
            dt += 2.0 * dsig / (c->v_ocp[i] + c->v_ocp[j]) - 2.0 * dsig / (lap->v[i] + lap->v[j]);
            dvs += c->dv[i];
            ++cnt;
        }
        rbl_text_printf(js, "%s{\"s0_m\": %d, \"dv_mean_mps\": %.4f, \"dt_s\": %.4f}", k ? ", " : "", 100 * k,
                        cnt ? dvs / (double)cnt : 0.0, dt);
        for (int q = 0; q < 3; ++q) {
            if (worst[q] >= 0 && fabs(dt) <= fabs(dts[q])) continue;
            for (int r = 2; r > q; --r) {
                worst[r] = worst[r - 1];
                dts[r] = dts[r - 1];
            }
            worst[q] = k;
            dts[q] = dt;
            break;
        }
    }
    rbl_text_printf(js, "]");
    fprintf(f, "sections    the largest time differences (OCP - QSS) by 100 m:");
    for (int q = 0; q < 3 && worst[q] >= 0; ++q) fprintf(f, " %d-%d m %+.3f s%s", 100 * worst[q], 100 * worst[q] + 100, dts[q], q < 2 ? "," : "");
    fprintf(f, "\n");
}

/* Apexes: the strict local minima of the OCP's speed along its rows, with the QSS speed and V_lim there. */
static void apexes(FILE *f, rbl_text *js, const rbl_path_stations *st, const rbl_lap *lap, const ocp_data *o) {
    fprintf(f, "apexes      s [m]     OCP    QSS    V_lim   OCP-QSS [m/s]\n");
    rbl_text_printf(js, ",\n  \"apexes\": [");
    int first = 1;
    for (size_t k = 1; k + 1 < o->count; ++k) {
        if (!(o->v[k] < o->v[k - 1] && o->v[k] <= o->v[k + 1])) continue;
        double x = o->s[k] / st->ds;
        if (st->closed) x = fmod(fmod(x, (double)st->count) + (double)st->count, (double)st->count);
        size_t a = (size_t)floor(x), b = a + 1;
        if (a >= st->count) a = st->count - 1;
        if (b >= st->count) b = st->closed ? 0 : a;
        double w = x - floor(x), vq = lap->v[a] + w * (lap->v[b] - lap->v[a]);
        double vl = lap->v_lim[a] + w * (lap->v_lim[b] - lap->v_lim[a]);
        fprintf(f, "        %9.1f  %6.2f %6.2f %7.2f   %+.3f\n", o->s[k], o->v[k], vq, vl, o->v[k] - vq);
        rbl_text_printf(js, "%s{\"s_m\": %.2f, \"v_ocp_mps\": %.4f, \"v_qss_mps\": %.4f, \"v_lim_mps\": %.4f}",
                        first ? "" : ", ", o->s[k], o->v[k], vq, vl);
        first = 0;
    }
    rbl_text_printf(js, "]");
}

static rbl_status write_csv(const char *file, const rbl_path_stations *st, const rbl_lap *lap, const cmp *c,
                            rbl_error *err) {
    static const char *const names[] = {"s_m", "distance_m", "v_ocp_mps", "v_qss_mps", "v_lim_mps", "dv_mps"};
    rbl_csv_writer w;
    rbl_status s = rbl_csv_writer_open(&w, file, names, 6, err);
    if (s) return s;
    for (size_t i = 0; i < st->count; ++i) {
        double row[6] = {st->s[i], st->sigma[i], c->v_ocp[i], lap->v[i], lap->v_lim[i], c->dv[i]};
        rbl_csv_writer_row(&w, row, 0);
    }
    return rbl_csv_writer_commit(&w, err);
}

/* Both speeds and V_lim along the lap (km/h; V_lim clipped above the fastest speed), and their difference. */
static rbl_status plots(const char *dir, rbl_plot_format f, const rbl_path_stations *st, const rbl_lap *lap,
                        const cmp *c, rbl_error *err) {
    rbl_status s = rbl_sim_mkdir(dir, err);
    if (s) return s;
    size_t n = st->count;
    double *a = malloc(3 * n * sizeof *a);
    if (!a) return rbl_error_set(err, RBL_ERR_NOMEM, dir, -1, NULL, "out of memory");
    double *b = a + n, *d = a + 2 * n, vtop = 0.0;
    for (size_t i = 0; i < n; ++i) vtop = fmax(vtop, fmax(c->v_ocp[i], lap->v[i]));
    for (size_t i = 0; i < n; ++i) {
        a[i] = c->v_ocp[i] * 3.6;
        b[i] = lap->v[i] * 3.6;
        d[i] = fmin(lap->v_lim[i], 1.08 * vtop) * 3.6;
    }
    /* the lap figures' look (docs/plots.md): V_lim dashed grey, the QSS lap as the lap's speed, the OCP third */
    char path[1200];
    rbl_series s1[3] = {{st->sigma, d, n, "QSS speed limit V_lim", 0}, {st->sigma, b, n, "QSS lap (this tool)", 0},
                        {st->sigma, a, n, "OCP result", 0}};
    rbl_series_look l1[3] = {{8, RBL_STYLE_LINE, 1}, {1, RBL_STYLE_LINE, 0}, {2, RBL_STYLE_LINE, 0}};
    rbl_chart c1 = {.title = "OCP against the QSS on its own path", .xlabel = "distance [m]",
                    .ylabel = "speed [km/h]", .series = s1, .series_count = 3, .looks = l1};
    rbl_plot_options po = rbl_plot_options_default();
    po.format = f;
    snprintf(path, sizeof path, "%s/crosscheck_speed.%s", dir, rbl_plot_extension(f));
    s = rbl_plot_chart(path, &po, &c1, err);
    if (!s) {
        /* the difference around a zero line: above it the OCP is faster than the QSS envelope allows */
        rbl_series s2[1] = {{st->sigma, c->dv, n, NULL, 0}}; /* one series: its meaning in the title, no legend */
        rbl_chart c2 = {.title = "OCP - QSS speed (> 0: the OCP above the QSS envelope)", .xlabel = "distance [m]",
                        .ylabel = "OCP - QSS [m/s]", .series = s2, .series_count = 1, .zero_line = 1};
        snprintf(path, sizeof path, "%s/crosscheck_dv.%s", dir, rbl_plot_extension(f));
        s = rbl_plot_chart(path, &po, &c2, err);
    }
    free(a);
    return s;
}

/* The report on stdout and the summary JSON (both built in one pass over the comparison). */
static void report(FILE *f, rbl_text *js, const rbl_sim_run *run, const rbl_lap *lap, const ocp_data *o,
                   const cmp *c, double tol) {
    const rbl_path_stations *st = rbl_path_get(run->path);
    fprintf(f, "lap time    QSS %.3f s (jerk %s) | OCP ", c->t_qss, rbl_sim_jerk_name(run->inputs.profile.jerk));
    if (isfinite(c->t_ocp_file)) fprintf(f, "%.3f s (its own t; %.3f s from its speeds on this path)\n", c->t_ocp_file, c->t_ocp_path);
    else fprintf(f, "%.3f s (from its speeds on this path; the file has no time column)\n", c->t_ocp_path);
    fprintf(f, "speed       OCP - QSS: RMS %.3f m/s, worst %+.2f m/s at s = %.1f m; %ld stations above the QSS by "
               "more than %.2f m/s (%ld above V_lim), %ld below\n",
            c->rms, c->worst, st->s[c->i_worst], c->above, tol, c->above_vlim, c->below);
    rbl_json_number(js, "lap_time_qss_s", c->t_qss);
    if (isfinite(c->t_ocp_file)) rbl_json_number(js, "lap_time_ocp_s", c->t_ocp_file);
    rbl_json_number(js, "lap_time_ocp_on_path_s", c->t_ocp_path);
    rbl_json_string(js, "jerk_level", rbl_sim_jerk_name(run->inputs.profile.jerk));
    rbl_json_number(js, "dv_rms_mps", c->rms);
    rbl_json_number(js, "dv_worst_mps", c->worst);
    rbl_json_number(js, "dv_worst_s_m", st->s[c->i_worst]);
    rbl_json_number(js, "tol_mps", tol);
    rbl_json_int(js, "stations", (long)st->count);
    rbl_json_int(js, "stations_above", c->above);
    rbl_json_int(js, "stations_above_v_lim", c->above_vlim);
    rbl_json_int(js, "stations_below", c->below);
    sections(f, js, st, lap, c);
    intervals(f, js, "above", st, lap, c, +1, tol);
    intervals(f, js, "below", st, lap, c, -1, tol);
    apexes(f, js, st, lap, o);
}

static int parse_inputs(const rbl_args *a, rbl_sim_inputs *in, double *tol, rbl_error *err) {
    rbl_sim_inputs_default(in);
    in->road_path = rbl_args_get(a, "road");
    in->vehicle_path = rbl_args_get(a, "vehicle");
    in->path_path = rbl_args_get(a, "ocp");
    in->off_road = RBL_SIM_OFF_ROAD_WARN; /* the OCP's line is reported, not refused */
    if (!in->road_path || !in->vehicle_path || !in->path_path)
        return rbl_cli_usage("crosscheck", "needs --road, --ocp and --vehicle");
    if (rbl_sim_parse_jerk(rbl_args_get(a, "jerk"), &in->profile.jerk) != 0)
        return rbl_cli_usage("crosscheck", "--jerk %s: expected none, long or full", rbl_args_get(a, "jerk"));
    const char *integ = rbl_args_get(a, "integrator");
    if (integ && strcmp(integ, "grid") == 0) in->profile.integrator = RBL_INTEGRATOR_GRID;
    else if (integ && strcmp(integ, "cvode") != 0)
        return rbl_cli_usage("crosscheck", "--integrator %s: expected cvode or grid", integ);
    const char *rate = rbl_args_get(a, "omega-rate");
    if (rate && strcmp(rate, "nodes") == 0) in->path.omega_rate = RBL_OMEGA_RATE_NODES;
    else if (rate && strcmp(rate, "spline") != 0)
        return rbl_cli_usage("crosscheck", "--omega-rate %s: expected spline or nodes", rate);
    in->path.wdot = !rbl_args_flag(a, "no-wdot");
    if (rbl_args_double(a, "step", 1.0, 0.05, 20.0, &in->path.step, err) ||
        rbl_args_double(a, "tol", 0.1, 0.0, 10.0, tol, err))
        return rbl_cli_fail(err);
    return -1;
}

int rbl_cmd_crosscheck(int argc, char **argv) {
    static const char *const vals[] = {"road", "vehicle", "ocp", "jerk", "integrator", "step", "omega-rate", "tol", "o",
                                       "summary", "plot-dir", "plot-format", NULL};
    static const char *const flags[] = {"help", "no-wdot", NULL};
    rbl_args a;
    rbl_error err;
    int done = rbl_cli_begin(argc, argv, vals, flags, help, &a, &err);
    if (done >= 0) return done;
    if ((done = rbl_cli_no_positional(&a, "crosscheck")) >= 0) return done;
    /* every input and output registered, and the outputs checked, before any work */
    static const char *const io_in[] = {"road", "vehicle", "ocp", NULL}, *const io_out[] = {"o", "summary", NULL}, *const io_dir[] = {"plot-dir", NULL};
    static const rbl_cli_files io_files = {io_in, io_out, io_dir, 0};
    int io = rbl_cli_io(&a, &io_files);
    if (io >= 0) return io;
    rbl_plot_format pf = RBL_PLOT_PNG;
    if (rbl_cli_plot_format(&a, "crosscheck", &pf)) return 2;
    rbl_sim_inputs in;
    double tol = 0.1;
    int code = parse_inputs(&a, &in, &tol, &err);
    if (code >= 0) return code;
    /* the OCP's speeds, then the inner stage on its path */
    ocp_data o;
    if (ocp_read(in.path_path, &o, &err)) return rbl_cli_fail(&err);
    rbl_sim_run run;
    if (rbl_sim_load(&in, &run, &err) || rbl_sim_check_lap(&run, rbl_profile_run(run.profile, &err), &err)) {
        ocp_free(&o);
        rbl_sim_free(&run);
        return rbl_cli_fail(&err);
    }
    const rbl_path_stations *st = rbl_path_get(run.path);
    const rbl_lap *lap = rbl_profile_lap(run.profile);
    cmp c;
    c.n = st->count;
    c.v_ocp = malloc(2 * st->count * sizeof *c.v_ocp);
    code = 0;
    if (!c.v_ocp) {
        rbl_error_set(&err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
        code = rbl_cli_fail(&err);
    } else {
        c.dv = c.v_ocp + st->count;
        compare(st, lap, &o, tol, &c);
        rbl_text js;
        rbl_text_init(&js);
        rbl_json_begin(&js);
        if (run.off_road.count)
            printf("warning     the OCP's path leaves the road at %ld stations, worst %.3f m beyond the edge at s = %.1f m\n",
                   run.off_road.count, run.off_road.distance, st->s[run.off_road.worst]);
        report(stdout, &js, &run, lap, &o, &c, tol);
        rbl_json_end(&js);
        const char *out = rbl_args_get(&a, "o"), *sum = rbl_args_get(&a, "summary"), *pdir = rbl_args_get(&a, "plot-dir");
        if (out && write_csv(out, st, lap, &c, &err)) code = rbl_cli_fail(&err);
        if (!code && sum && rbl_text_write(&js, sum, &err)) code = rbl_cli_fail(&err);
        if (!code && pdir && plots(pdir, pf, st, lap, &c, &err)) code = rbl_cli_fail(&err);
        rbl_text_free(&js);
        free(c.v_ocp);
    }
    rbl_sim_free(&run);
    ocp_free(&o);
    return code;
}
