/* ribbonlap study: the same vehicle on several road models of one track, aligned by elapsed distance. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_cli.h"
#include "rbl_csv.h"
#include "rbl_json.h"
#include "rbl_optimize.h"
#include "rbl_plot.h"
#include "rbl_sim.h"

static const char *const help =
    "usage: ribbonlap study --vehicle V.yaml --road A.csv --road B.csv [--road C.csv] -o DIR [options]\n\n"
    "The same vehicle on several road models of one track (2D, 3D from a coarse DEM, 3D from a fine DEM),\n"
    "aligned by elapsed distance: a lap-time table; speed, ax and ay overlays; the time difference along the\n"
    "lap; g-g diagrams; lateral position and radius; total vertical load; front-wheel-lift zones; the sections\n"
    "that explain the difference. Writes study.csv (everything plotted), report.txt, summary.json and plots.\n\n"
    "  --label NAME        a name per --road, in order (default: the file names)\n"
    "  --jerk none|long|full, --step M (default 1 m)\n"
    "  --optimize          optimise the line on each road (default: the centreline)\n"
    "  --plot-format F     png (default), svg or pdf\n";

#define MAX_ROADS 4

typedef struct lapdata {
    const char *label;
    size_t n;
    double *d, *t, *v, *ax, *ay, *nn, *radius, *load, *nf, *phi, *oy, *z;
    double lap_time, distance;
    double mass_g;
} lapdata;

static double lerp(const double *x, const double *y, size_t n, double q) {
    if (q <= x[0]) return y[0];
    if (q >= x[n - 1]) return y[n - 1];
    size_t lo = 0, hi = n - 1;
    while (hi - lo > 1) {
        size_t m = (lo + hi) / 2;
        if (x[m] <= q) lo = m;
        else hi = m;
    }
    double f = (q - x[lo]) / (x[hi] - x[lo]);
    return y[lo] + f * (y[hi] - y[lo]);
}

static rbl_status run_one(const char *road, const char *veh, const rbl_sim_inputs *base, int optimize, lapdata *L,
                          rbl_error *err) {
    rbl_sim_inputs in = *base;
    in.road_path = road;
    in.vehicle_path = veh;
    rbl_sim_run run;
    rbl_status st = rbl_sim_load(&in, &run, err);
    if (st) return st;
    if (optimize) {
        rbl_optimize_options o = rbl_optimize_options_default();
        o.jerk = in.profile.jerk;
        rbl_optimize_result r;
        st = rbl_optimize(run.road, run.vehicle, run.path, NULL, &o, NULL, &r, err);
    }
    if (!st) st = rbl_profile_run(run.profile, err);
    if (st) {
        if (err && !err->file[0]) snprintf(err->file, sizeof err->file, "%s", road);
        rbl_sim_free(&run);
        return st;
    }
    const rbl_lap *lap = rbl_profile_lap(run.profile);
    const rbl_path_stations *ps = rbl_path_get(run.path);
    size_t n = lap->count + (ps->closed ? 1 : 0);
    L->n = n;
    double **arr[12] = {&L->d, &L->t, &L->v, &L->ax, &L->ay, &L->nn, &L->radius, &L->load, &L->nf, &L->phi, &L->oy, &L->z};
    for (int k = 0; k < 12; ++k) *arr[k] = malloc(n * sizeof(double));
    for (size_t j = 0; j < n; ++j) {
        size_t i = j % lap->count;
        int wrap = j == lap->count;
        L->d[j] = wrap ? lap->distance : ps->sigma[i];
        L->t[j] = wrap ? lap->lap_time : lap->t[i];
        L->v[j] = lap->v[i];
        L->ax[j] = lap->ax[i];
        L->ay[j] = -lap->ay[i]; /* file sign: left + */
        L->nn[j] = -ps->n[i];
        L->radius[j] = fabs(ps->kappa_g[i]) > 1e-9 ? fmin(1.0 / fabs(ps->kappa_g[i]), 2000.0) : 2000.0;
        L->load[j] = lap->n_front[i] + lap->n_rear[i];
        L->nf[j] = lap->n_front[i];
        L->phi[j] = ps->phi[i];
        L->oy[j] = ps->omega_y[i];
        L->z[j] = ps->z[i];
    }
    L->lap_time = lap->lap_time;
    L->distance = lap->distance;
    L->mass_g = rbl_vehicle_get_def(run.vehicle)->mass * rbl_vehicle_get_def(run.vehicle)->gravity;
    rbl_sim_free(&run);
    return RBL_OK;
}

static void free_lap(lapdata *L) {
    double *arr[12] = {L->d, L->t, L->v, L->ax, L->ay, L->nn, L->radius, L->load, L->nf, L->phi, L->oy, L->z};
    for (int k = 0; k < 12; ++k) free(arr[k]);
}

int rbl_cmd_study(int argc, char **argv) {
    static const char *const vals[] = {"vehicle", "road", "label", "jerk", "step", "o", "plot-format", NULL};
    static const char *const flags[] = {"help", "optimize", NULL};
    rbl_args a;
    rbl_error err;
    int done = rbl_cli_begin(argc, argv, vals, flags, help, &a, &err);
    if (done >= 0) return done;
    const char *veh = rbl_args_get(&a, "vehicle"), *dir = rbl_args_get(&a, "o");
    const char *roads[MAX_ROADS + 1], *labels[MAX_ROADS + 1];
    int nr = rbl_args_all(&a, "road", roads, MAX_ROADS + 1), nl = rbl_args_all(&a, "label", labels, MAX_ROADS + 1);
    if (!veh) return rbl_cli_usage("study", "missing --vehicle V.yaml");
    if (!dir) return rbl_cli_usage("study", "missing -o DIR");
    if (nr < 2 || nr > MAX_ROADS) return rbl_cli_usage("study", "expected 2 to %d --road files, got %d", MAX_ROADS, nr);
    rbl_sim_inputs in;
    rbl_sim_inputs_default(&in);
    if (rbl_sim_parse_jerk(rbl_args_get(&a, "jerk"), &in.profile.jerk) != 0)
        return rbl_cli_usage("study", "--jerk %s: expected none, long or full", rbl_args_get(&a, "jerk"));
    if (rbl_args_double(&a, "step", 1.0, 0.1, 10.0, &in.path.step, &err)) return rbl_cli_fail(&err);
    rbl_plot_format pf = RBL_PLOT_PNG;
    if (rbl_cli_plot_format(&a, "study", &pf)) return 2;
    lapdata L[MAX_ROADS];
    memset(L, 0, sizeof L);
    int code = 0;
    for (int k = 0; k < nr && !code; ++k) {
        L[k].label = k < nl ? labels[k] : roads[k];
        if (run_one(roads[k], veh, &in, rbl_args_flag(&a, "optimize"), &L[k], &err)) code = rbl_cli_fail(&err);
    }
    if (!code && rbl_sim_mkdir(dir, &err)) code = rbl_cli_fail(&err);
    if (code) {
        for (int k = 0; k < nr; ++k) free_lap(&L[k]);
        return code;
    }
    /* a common distance grid, the shortest lap's, every metre; quantities interpolated in each lap's distance */
    double dmax = INFINITY;
    for (int k = 0; k < nr; ++k) dmax = fmin(dmax, L[k].d[L[k].n - 1]);
    size_t m = (size_t)floor(dmax) + 1;
    double *grid = malloc(m * sizeof *grid);
    enum { Q = 9 };
    double *val[MAX_ROADS][Q];
    for (size_t i = 0; i < m; ++i) grid[i] = (double)i;
    for (int k = 0; k < nr; ++k) {
        /* distance fraction: each lap is mapped onto its own full length, so the ends meet */
        double scale = L[k].d[L[k].n - 1] / dmax;
        const double *src[Q] = {L[k].v, L[k].ax, L[k].ay, L[k].t, L[k].nn, L[k].radius, L[k].load, L[k].nf, L[k].z};
        for (int q = 0; q < Q; ++q) {
            val[k][q] = malloc(m * sizeof(double));
            for (size_t i = 0; i < m; ++i) val[k][q][i] = lerp(L[k].d, src[q], L[k].n, grid[i] * scale);
        }
    }
    /* time difference against the first road */
    double *dt[MAX_ROADS];
    for (int k = 0; k < nr; ++k) {
        dt[k] = malloc(m * sizeof(double));
        for (size_t i = 0; i < m; ++i) dt[k][i] = val[k][3][i] - val[0][3][i];
    }
    /* study.csv: everything plotted */
    char path[1200];
    snprintf(path, sizeof path, "%s/study.csv", dir);
    {
        static const char *const qn[Q] = {"v_mps", "ax_mps2", "ay_mps2", "t_s", "n_m", "radius_m", "load_total_n",
                                          "load_front_n", "z_m"};
        char header[4096];
        size_t hl = (size_t)snprintf(header, sizeof header, "distance_m");
        for (int k = 0; k < nr; ++k) {
            for (int q = 0; q < Q; ++q) hl += (size_t)snprintf(header + hl, sizeof header - hl, ",%s_%d", qn[q], k);
            hl += (size_t)snprintf(header + hl, sizeof header - hl, ",dt_s_%d", k);
        }
        rbl_csv_writer w;
        if (rbl_csv_writer_open(&w, path, NULL, 0, &err)) {
            code = rbl_cli_fail(&err);
        } else {
            rbl_csv_writer_line(&w, header);
            w.column_count = 1 + (size_t)nr * (Q + 1);
            double *row = malloc(w.column_count * sizeof *row);
            for (size_t i = 0; i < m; ++i) {
                size_t c = 0;
                row[c++] = grid[i];
                for (int k = 0; k < nr; ++k) {
                    for (int q = 0; q < Q; ++q) row[c++] = val[k][q][i];
                    row[c++] = dt[k][i];
                }
                rbl_csv_writer_row(&w, row, 0);
            }
            free(row);
            if (rbl_csv_writer_commit(&w, &err)) code = rbl_cli_fail(&err);
        }
    }
    /* plots */
    static const char *const pn[5] = {"speed", "ax", "ay", "n", "load"};
    static const char *const py[5] = {"speed [m/s]", "ax [m/s^2]", "ay [m/s^2] (left +)", "n [m] (left +)",
                                      "total vertical load [N]"};
    static const int pq[5] = {0, 1, 2, 4, 6};
    for (int pl = 0; pl < 5 && !code; ++pl) {
        rbl_series s[MAX_ROADS];
        for (int k = 0; k < nr; ++k) s[k] = (rbl_series){grid, val[k][pq[pl]], m, L[k].label, 0};
        snprintf(path, sizeof path, "%s/study_%s.%s", dir, pn[pl], rbl_plot_extension(pf));
        if (rbl_plot_lines(path, pf, py[pl], "elapsed distance [m]", py[pl], s, (size_t)nr, &err)) code = rbl_cli_fail(&err);
    }
    if (!code) {
        rbl_series s[MAX_ROADS];
        for (int k = 0; k < nr; ++k) s[k] = (rbl_series){grid, dt[k], m, L[k].label, 0};
        snprintf(path, sizeof path, "%s/study_time_difference.%s", dir, rbl_plot_extension(pf));
        if (rbl_plot_lines(path, pf, "Time difference to the first road", "elapsed distance [m]", "dt [s]", s,
                           (size_t)nr, &err))
            code = rbl_cli_fail(&err);
    }
    if (!code) {
        rbl_series s[MAX_ROADS];
        double *gx[MAX_ROADS], *gy[MAX_ROADS];
        for (int k = 0; k < nr; ++k) {
            gx[k] = malloc(m * sizeof(double));
            gy[k] = malloc(m * sizeof(double));
            for (size_t i = 0; i < m; ++i) {
                gx[k][i] = val[k][2][i] / 9.81;
                gy[k][i] = val[k][1][i] / 9.81;
            }
            s[k] = (rbl_series){gx[k], gy[k], m, L[k].label, 1};
        }
        snprintf(path, sizeof path, "%s/study_gg.%s", dir, rbl_plot_extension(pf));
        if (rbl_plot_lines(path, pf, "g-g diagrams (ay, ax in g)", "ay / g (left +)", "ax / g", s, (size_t)nr, &err))
            code = rbl_cli_fail(&err);
        for (int k = 0; k < nr; ++k) {
            free(gx[k]);
            free(gy[k]);
        }
    }
    /* report */
    rbl_text t;
    rbl_text_init(&t);
    rbl_text_printf(&t, "ribbonlap study: %d road models, vehicle %s, jerk %s\n\n", nr, veh, rbl_sim_jerk_name(in.profile.jerk));
    rbl_text_printf(&t, "%-32s %12s %12s %12s\n", "road", "lap [s]", "diff [s]", "distance [m]");
    for (int k = 0; k < nr; ++k)
        rbl_text_printf(&t, "%-32s %12.3f %+12.3f %12.1f\n", L[k].label, L[k].lap_time, L[k].lap_time - L[0].lap_time, L[k].distance);
    for (int k = 0; k < nr; ++k) {
        /* front-wheel-lift zones: N_f below 5 % of m g */
        rbl_text_printf(&t, "\nfront-wheel lift (N_f < 5 %% of m g) on %s:", L[k].label);
        int zones = 0;
        double start = -1.0;
        for (size_t i = 0; i <= m; ++i) {
            int lift = i < m && val[k][7][i] < 0.05 * L[k].mass_g;
            if (lift && start < 0) start = grid[i];
            if (!lift && start >= 0) {
                rbl_text_printf(&t, "\n  %.0f .. %.0f m (%.0f m)", start, grid[i - 1], grid[i - 1] - start);
                ++zones;
                start = -1.0;
            }
        }
        if (!zones) rbl_text_printf(&t, " none");
        rbl_text_printf(&t, "\n");
    }
    /* which sections explain the difference: 100 m bins with the largest |d(dt)|, and the 3D features there */
    for (int k = 1; k < nr; ++k) {
        rbl_text_printf(&t, "\nwhere %s gains or loses against %s (100 m sections, largest first):\n", L[k].label, L[0].label);
        size_t nb = m / 100;
        double *gain = malloc((nb ? nb : 1) * sizeof *gain);
        for (size_t b = 0; b < nb; ++b) gain[b] = dt[k][(b + 1) * 100 < m ? (b + 1) * 100 : m - 1] - dt[k][b * 100];
        for (int rank = 0; rank < 6 && nb; ++rank) {
            size_t best = 0;
            for (size_t b = 1; b < nb; ++b)
                if (fabs(gain[b]) > fabs(gain[best])) best = b;
            if (gain[best] == 0.0) break;
            /* features of the road models there: camber, crest/sag (Omega_y), elevation change */
            double d0 = (double)best * 100.0, d1 = d0 + 100.0;
            double phimax[MAX_ROADS], oymin[MAX_ROADS], oymax[MAX_ROADS], vd = 0.0;
            for (int q = 0; q < nr; ++q) {
                phimax[q] = 0.0;
                oymin[q] = INFINITY;
                oymax[q] = -INFINITY;
                double sc = L[q].d[L[q].n - 1] / dmax;
                for (size_t j = 0; j < L[q].n; ++j) {
                    if (L[q].d[j] < d0 * sc || L[q].d[j] > d1 * sc) continue;
                    if (fabs(L[q].phi[j]) > fabs(phimax[q])) phimax[q] = L[q].phi[j];
                    oymin[q] = fmin(oymin[q], L[q].oy[j]);
                    oymax[q] = fmax(oymax[q], L[q].oy[j]);
                }
            }
            for (size_t i = (size_t)d0; i < (size_t)d1 && i < m; ++i) vd += (val[k][0][i] - val[0][0][i]) / 100.0;
            const char *why = "";
            if (oymin[k] < -0.002 || oymin[0] < -0.002) why = "crest (Omega_y < -0.002 1/m: less load)";
            else if (oymax[k] > 0.002 || oymax[0] > 0.002) why = "sag (Omega_y > 0.002 1/m: more load)";
            else if (fabs(phimax[k] - phimax[0]) > 0.03) why = "camber/banking";
            else why = "pitch and load transfer";
            rbl_text_printf(&t, "  %5.0f .. %5.0f m  %+7.3f s  mean speed %+6.2f m/s  camber %+5.1f vs %+5.1f deg  Omega_y %.4f..%.4f 1/m  %s\n",
                            d0, d1, gain[best], vd, phimax[k] * 57.2958, phimax[0] * 57.2958, oymin[k], oymax[k], why);
            gain[best] = 0.0;
        }
        free(gain);
    }
    snprintf(path, sizeof path, "%s/report.txt", dir);
    if (!code && rbl_text_write(&t, path, &err)) code = rbl_cli_fail(&err);
    if (!code) fputs(t.data, stdout);
    rbl_text_free(&t);
    /* summary */
    rbl_text_init(&t);
    rbl_json_begin(&t);
    rbl_text_printf(&t, "\n  \"roads\": [");
    for (int k = 0; k < nr; ++k)
        rbl_text_printf(&t, "%s{\"label\": \"%s\", \"lap_time_s\": %.6f, \"distance_m\": %.3f}", k ? ", " : "", L[k].label,
                        L[k].lap_time, L[k].distance);
    rbl_text_printf(&t, "]");
    t.need_comma = 1;
    rbl_json_end(&t);
    snprintf(path, sizeof path, "%s/summary.json", dir);
    if (!code && rbl_text_write(&t, path, &err)) code = rbl_cli_fail(&err);
    rbl_text_free(&t);
    for (int k = 0; k < nr; ++k) {
        for (int q = 0; q < Q; ++q) free(val[k][q]);
        free(dt[k]);
        free_lap(&L[k]);
    }
    free(grid);
    return code;
}
