/* ribbonlap study: the same vehicle on several road models of one track, aligned by elapsed distance. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_cli.h"
#include "rbl_corners.h"
#include "rbl_csv.h"
#include "rbl_json.h"
#include "rbl_lap_figures.h"
#include "rbl_optimize.h"
#include "rbl_plot.h"
#include "rbl_report.h"
#include "rbl_sim.h"

static const char *const help =
    "usage: ribbonlap study --vehicle V.yaml --road A.csv --road B.csv [--road C.csv] -o DIR [options]\n\n"
    "The same vehicle on several road models of one track (2D, 3D from a coarse DEM, 3D from a fine DEM),\n"
    "aligned by elapsed distance: a lap-time table; speed, ax and ay overlays; the time difference along the\n"
    "lap with the corners marked; g-g diagrams; lateral position between the edges; total vertical load;\n"
    "front-wheel-lift zones; the corners and sections that explain the difference. Writes study.csv\n"
    "(everything plotted), study_corners.csv, report.txt, summary.json and plots.\n\n"
    "  --label NAME        a name per --road, in order (default: the file names)\n"
    "  --jerk none|long|full, --step M (default 1 m)\n"
    "  --optimize          optimise the line on each road (default: the centreline)\n"
    "  --plot-format F     png (default), svg or pdf\n"
    "  --units kmh|si      plot and report units: km/h and g (default) or m/s and m/s^2\n"
    "  --report FILE       a one-page report (.pdf or .html)\n";

#define MAX_ROADS 4
#define MAX_CORNERS 40

typedef struct lapdata {
    const char *label;
    size_t n;
    double *d, *t, *v, *ax, *ay, *nn, *radius, *load, *nf, *phi, *oy, *z, *wl, *wr, *x, *y, *lx, *ly, *rx, *ry;
    double lap_time, distance;
    double mass_g;
    rbl_corner corners[MAX_CORNERS];
    size_t corner_count;
    double label_x[MAX_CORNERS], label_y[MAX_CORNERS];
} lapdata;

enum { ARRAYS = 20 };

static double **arrays(lapdata *L, double **out[ARRAYS]) {
    double **a[ARRAYS] = {&L->d,  &L->t,   &L->v,  &L->ax,  &L->ay, &L->nn, &L->radius, &L->load,
                          &L->nf, &L->phi, &L->oy, &L->z,   &L->wl, &L->wr, &L->x,      &L->y, &L->lx, &L->ly, &L->rx, &L->ry};
    memcpy(out, a, sizeof a);
    return out[0];
}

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

/* the lap's channels, one row per station plus the closing one, in file signs (left +) */
static void copy_lap(const rbl_lap *lap, const rbl_path_stations *ps, lapdata *L) {
    for (size_t j = 0; j < L->n; ++j) {
        size_t i = j % lap->count;
        int wrap = j == lap->count;
        L->d[j] = wrap ? lap->distance : ps->sigma[i];
        L->t[j] = wrap ? lap->lap_time : lap->t[i];
        L->v[j] = lap->v[i];
        L->ax[j] = lap->ax[i];
        L->ay[j] = -lap->ay[i];
        L->nn[j] = -ps->n[i];
        L->radius[j] = fabs(ps->kappa_g[i]) > 1e-9 ? fmin(1.0 / fabs(ps->kappa_g[i]), 2000.0) : 2000.0;
        L->load[j] = lap->n_front[i] + lap->n_rear[i];
        L->nf[j] = lap->n_front[i];
        L->phi[j] = ps->phi[i];
        L->oy[j] = ps->omega_y[i];
        L->z[j] = ps->z[i];
        L->wl[j] = ps->w_left[i];
        L->wr[j] = -ps->w_right[i];
        L->x[j] = ps->x[i];
        L->y[j] = ps->y[i];
    }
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
    if (!st) st = rbl_sim_check_lap(&run, rbl_profile_run(run.profile, err), err);
    if (st) {
        if (err && !err->file[0]) snprintf(err->file, sizeof err->file, "%s", road);
        rbl_sim_free(&run);
        return st;
    }
    const rbl_lap *lap = rbl_profile_lap(run.profile);
    const rbl_path_stations *ps = rbl_path_get(run.path);
    L->n = lap->count + (ps->closed ? 1 : 0);
    double **a[ARRAYS];
    arrays(L, a);
    for (int k = 0; k < ARRAYS && !st; ++k)
        if (!(*a[k] = malloc(L->n * sizeof(double)))) st = rbl_error_set(err, RBL_ERR_NOMEM, road, -1, NULL, "out of memory");
    if (!st) copy_lap(lap, ps, L);
    L->lap_time = lap->lap_time;
    L->distance = lap->distance;
    L->mass_g = rbl_vehicle_get_def(run.vehicle)->mass * rbl_vehicle_get_def(run.vehicle)->gravity;
    L->corner_count = rbl_sim_corners(&run, L->corners, MAX_CORNERS);
    if (!st) {
        /* the edges (one station short of the closing row, which repeats the first) and the corner labels */
        rbl_sim_edges(&run, L->lx, L->ly, L->rx, L->ry);
        L->lx[L->n - 1] = L->lx[0], L->ly[L->n - 1] = L->ly[0], L->rx[L->n - 1] = L->rx[0], L->ry[L->n - 1] = L->ry[0];
        double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
        for (size_t i = 0; i < L->n; ++i) x0 = fmin(x0, L->x[i]), x1 = fmax(x1, L->x[i]), y0 = fmin(y0, L->y[i]), y1 = fmax(y1, L->y[i]);
        rbl_sim_corner_labels(&run, L->corners, L->corner_count, 0.035 * fmax(x1 - x0, y1 - y0), L->label_x, L->label_y);
    }
    rbl_sim_free(&run);
    return st;
}

static void free_lap(lapdata *L) {
    double **a[ARRAYS];
    arrays(L, a);
    for (int k = 0; k < ARRAYS; ++k) free(*a[k]);
}

/* Quantities on the common distance grid: interpolated in each lap's own distance, scaled so the ends meet. */
enum { Q = 11, QV = 0, QAX, QAY, QT, QN, QR, QLOAD, QNF, QZ, QWL, QWR };
static const char *const qn[Q] = {"v_mps",        "ax_mps2",      "ay_mps2", "t_s",  "n_m",      "radius_m",
                                  "load_total_n", "load_front_n", "z_m",     "w_left_m", "w_right_m"};

typedef struct study {
    int nr;
    lapdata L[MAX_ROADS];
    size_t m;
    double dmax, *grid;
    double *val[MAX_ROADS][Q], *dt[MAX_ROADS];
    rbl_units units;
} study;

static void resample(study *S) {
    S->dmax = INFINITY;
    for (int k = 0; k < S->nr; ++k) S->dmax = fmin(S->dmax, S->L[k].d[S->L[k].n - 1]);
    S->m = (size_t)floor(S->dmax) + 1;
    S->grid = malloc(S->m * sizeof *S->grid);
    for (size_t i = 0; i < S->m; ++i) S->grid[i] = (double)i;
    for (int k = 0; k < S->nr; ++k) {
        lapdata *L = &S->L[k];
        double scale = L->d[L->n - 1] / S->dmax;
        const double *src[Q] = {L->v, L->ax, L->ay, L->t, L->nn, L->radius, L->load, L->nf, L->z, L->wl, L->wr};
        for (int q = 0; q < Q; ++q) {
            S->val[k][q] = malloc(S->m * sizeof(double));
            for (size_t i = 0; i < S->m; ++i) S->val[k][q][i] = lerp(L->d, src[q], L->n, S->grid[i] * scale);
        }
        S->dt[k] = malloc(S->m * sizeof(double));
        for (size_t i = 0; i < S->m; ++i) S->dt[k][i] = S->val[k][QT][i] - S->val[0][QT][i];
    }
}

static void free_study(study *S) {
    for (int k = 0; k < S->nr; ++k) {
        for (int q = 0; q < Q; ++q) free(S->val[k][q]);
        free(S->dt[k]);
        free_lap(&S->L[k]);
    }
    free(S->grid);
}

static rbl_status write_csv(const study *S, const char *path, rbl_error *err) {
    char header[8192];
    size_t hl = (size_t)snprintf(header, sizeof header, "distance_m");
    for (int k = 0; k < S->nr; ++k) {
        for (int q = 0; q < Q; ++q) hl += (size_t)snprintf(header + hl, sizeof header - hl, ",%s_%d", qn[q], k);
        hl += (size_t)snprintf(header + hl, sizeof header - hl, ",dt_s_%d", k);
    }
    rbl_csv_writer w;
    rbl_status st = rbl_csv_writer_open(&w, path, NULL, 0, err);
    if (st) return st;
    rbl_csv_writer_line(&w, header);
    w.column_count = 1 + (size_t)S->nr * (Q + 1);
    double *row = malloc(w.column_count * sizeof *row);
    for (size_t i = 0; i < S->m && row; ++i) {
        size_t c = 0;
        row[c++] = S->grid[i];
        for (int k = 0; k < S->nr; ++k) {
            for (int q = 0; q < Q; ++q) row[c++] = S->val[k][q][i];
            row[c++] = S->dt[k][i];
        }
        rbl_csv_writer_row(&w, row, 0);
    }
    free(row);
    return rbl_csv_writer_commit(&w, err);
}

/* ---- figures ---- */

typedef struct study_figures {
    double *conv[MAX_ROADS][3]; /* speed, ax, ay in the plot units */
    double *dv;                 /* last road's speed minus the first's, on road 0's stations */
    char speed_label[64], ax_label[64], ay_label[64], dv_label[96];
    rbl_series s_speed[MAX_ROADS], s_ax[MAX_ROADS], s_ay[MAX_ROADS], s_n[MAX_ROADS + 2], s_load[MAX_ROADS],
        s_dt[MAX_ROADS], s_gg[MAX_ROADS];
    rbl_series_look edge_looks[MAX_ROADS + 2];
    rbl_marker markers[MAX_CORNERS];
    double label_x[MAX_CORNERS], label_y[MAX_CORNERS];
    rbl_chart speed, ax, ay, n, load, dt, gg, top[2];
    rbl_map map;
} study_figures;

static void build_figures(const study *S, study_figures *F) {
    memset(F, 0, sizeof *F);
    rbl_units u = S->units;
    size_t m = S->m;
    const lapdata *L0 = &S->L[0];
    for (size_t c = 0; c < L0->corner_count; ++c) {
        F->markers[c].x = L0->corners[c].apex;
        snprintf(F->markers[c].label, sizeof F->markers[c].label, "%d", L0->corners[c].number);
    }
    size_t nc = L0->corner_count;
    snprintf(F->speed_label, sizeof F->speed_label, "speed [%s]", rbl_units_speed_label(u));
    snprintf(F->ax_label, sizeof F->ax_label, "ax [%s] (+ accelerating)", rbl_units_accel_label(u));
    snprintf(F->ay_label, sizeof F->ay_label, "ay [%s]" RBL_PLOT_LEFT, rbl_units_accel_label(u));
    for (int k = 0; k < S->nr; ++k) {
        for (int q = 0; q < 3; ++q) F->conv[k][q] = malloc(m * sizeof(double));
        for (size_t i = 0; i < m; ++i) {
            F->conv[k][0][i] = rbl_units_speed(u, S->val[k][QV][i]);
            F->conv[k][1][i] = rbl_units_accel(u, S->val[k][QAX][i]);
            F->conv[k][2][i] = rbl_units_accel(u, S->val[k][QAY][i]);
        }
        const char *lab = S->L[k].label;
        F->s_speed[k] = (rbl_series){S->grid, F->conv[k][0], m, lab, 0};
        F->s_ax[k] = (rbl_series){S->grid, F->conv[k][1], m, lab, 0};
        F->s_ay[k] = (rbl_series){S->grid, F->conv[k][2], m, lab, 0};
        F->s_n[k] = (rbl_series){S->grid, S->val[k][QN], m, lab, 0};
        F->s_load[k] = (rbl_series){S->grid, S->val[k][QLOAD], m, lab, 0};
        F->s_dt[k] = (rbl_series){S->grid, S->dt[k], m, lab, 0};
        F->s_gg[k] = (rbl_series){F->conv[k][2], F->conv[k][1], m, lab, 1};
        F->edge_looks[k] = (rbl_series_look){k + 1, RBL_STYLE_LINE, 0};
    }
    /* the lateral position between the first road's edges */
    F->s_n[S->nr] = (rbl_series){S->grid, S->val[0][QWL], m, "left edge", 0};
    F->s_n[S->nr + 1] = (rbl_series){S->grid, S->val[0][QWR], m, "right edge", 0};
    F->edge_looks[S->nr] = F->edge_looks[S->nr + 1] = (rbl_series_look){8, RBL_STYLE_LINE, 1};
    size_t nr = (size_t)S->nr;
    F->speed = (rbl_chart){.title = "Speed", .xlabel = "elapsed distance [m]", .ylabel = F->speed_label, .series = F->s_speed,
                           .series_count = nr, .markers = F->markers, .marker_count = nc};
    F->ax = (rbl_chart){.title = "Longitudinal acceleration", .xlabel = "elapsed distance [m]", .ylabel = F->ax_label,
                        .series = F->s_ax, .series_count = nr, .markers = F->markers, .marker_count = nc, .zero_line = 1};
    F->ay = (rbl_chart){.title = "Lateral acceleration", .xlabel = "elapsed distance [m]", .ylabel = F->ay_label,
                        .series = F->s_ay, .series_count = nr, .markers = F->markers, .marker_count = nc, .zero_line = 1};
    F->n = (rbl_chart){.title = "Lateral position between the edges", .xlabel = "elapsed distance [m]",
                       .ylabel = "n [m]" RBL_PLOT_LEFT, .series = F->s_n, .series_count = nr + 2, .looks = F->edge_looks,
                       .markers = F->markers, .marker_count = nc, .zero_line = 1};
    F->load = (rbl_chart){.title = "Total vertical load", .xlabel = "elapsed distance [m]", .ylabel = "load [N]",
                          .series = F->s_load, .series_count = nr, .markers = F->markers, .marker_count = nc};
    F->dt = (rbl_chart){.title = "Time difference to the first road, corners numbered", .xlabel = "elapsed distance [m]",
                        .ylabel = "dt [s] (+ slower)", .series = F->s_dt, .series_count = nr, .markers = F->markers,
                        .marker_count = nc, .zero_line = 1};
    F->gg = (rbl_chart){.title = "g-g diagrams", .xlabel = F->ay_label, .ylabel = F->ax_label, .series = F->s_gg,
                        .series_count = nr, .equal_axes = 1};
    F->top[0] = F->speed;
    F->top[1] = F->dt;
    F->top[1].title = NULL;
    /* the first road's map coloured by the last road's speed minus the first's */
    F->dv = malloc(L0->n * sizeof(double));
    const lapdata *Lz = &S->L[S->nr - 1];
    double scale = Lz->d[Lz->n - 1] / L0->d[L0->n - 1];
    for (size_t j = 0; j < L0->n; ++j) F->dv[j] = rbl_units_speed(u, lerp(Lz->d, Lz->v, Lz->n, L0->d[j] * scale) - L0->v[j]);
    snprintf(F->dv_label, sizeof F->dv_label, "%.20s - %.20s [%s]", Lz->label, L0->label, rbl_units_speed_label(u));
    double big = 0.0;
    for (size_t j = 0; j < L0->n; ++j) big = fmax(big, fabs(F->dv[j]));
    F->map = (rbl_map){.title = "Speed difference on the track", .x = L0->x, .y = L0->y, .count = L0->n, .value = F->dv,
                       .value_label = F->dv_label, .value_lo = -big, .value_hi = big, .diverging = 1,
                       .left_x = L0->lx, .left_y = L0->ly, .right_x = L0->rx, .right_y = L0->ry, .edge_count = L0->n,
                       .has_start = 1, .start_x = {L0->lx[0], L0->rx[0]}, .start_y = {L0->ly[0], L0->ry[0]},
                       .label_x = L0->label_x, .label_y = L0->label_y, .labels = F->markers, .label_count = nc};
}

static void free_figures(study_figures *F) {
    for (int k = 0; k < MAX_ROADS; ++k)
        for (int q = 0; q < 3; ++q) free(F->conv[k][q]);
    free(F->dv);
}

static rbl_status write_plots(const study_figures *F, const char *dir, const rbl_plot_options *o, rbl_error *err) {
    static const char *const names[7] = {"speed", "ax", "ay", "n", "load", "time_difference", "gg"};
    const rbl_chart *charts[7] = {&F->speed, &F->ax, &F->ay, &F->n, &F->load, &F->dt, &F->gg};
    char path[1200];
    rbl_status st = RBL_OK;
    for (int k = 0; k < 7 && !st; ++k) {
        snprintf(path, sizeof path, "%s/study_%s.%s", dir, names[k], rbl_plot_extension(o->format));
        rbl_plot_options ok = *o;
        if (k == 6) ok.height = 800;
        st = rbl_plot_chart(path, &ok, charts[k], err);
    }
    if (!st) {
        snprintf(path, sizeof path, "%s/study_map.%s", dir, rbl_plot_extension(o->format));
        rbl_plot_options om = *o;
        om.height = 800;
        rbl_panel p = {RBL_PANEL_MAP, NULL, 0, NULL, &F->map, NULL};
        st = rbl_plot_panel(path, &om, &p, err);
    }
    return st;
}

/* ---- tables and the text report ---- */

static void corner_table(const study *S, rbl_table *t, double gain[MAX_ROADS][MAX_CORNERS]) {
    const lapdata *L0 = &S->L[0];
    static const char *const head[] = {"corner", "apex [m]", NULL};
    rbl_table_init(t, "Time gained (-) or lost (+) against the first road, by corner", head);
    for (int k = 1; k < S->nr && k < RBL_TABLE_COLS - 2; ++k) rbl_table_set(t, 0, 1 + k, "%.20s [s]", S->L[k].label);
    for (int k = 1; k < S->nr; ++k)
        rbl_corner_gains(L0->corners, L0->corner_count, S->dmax, S->dt[k], S->m, 1.0, gain[k]);
    for (size_t c = 0; c < L0->corner_count && c + 2 < RBL_TABLE_ROWS; ++c) {
        int row = (int)c + 1;
        rbl_table_set(t, row, 0, "T%d %s", L0->corners[c].number, L0->corners[c].direction > 0 ? "L" : "R");
        rbl_table_set(t, row, 1, "%.0f", L0->corners[c].apex);
        for (int k = 1; k < S->nr && k < RBL_TABLE_COLS - 2; ++k) rbl_table_set(t, row, 1 + k, "%+.3f", gain[k][c]);
    }
    int last = (int)(L0->corner_count < RBL_TABLE_ROWS - 2 ? L0->corner_count : RBL_TABLE_ROWS - 2) + 1;
    rbl_table_set(t, last, 0, "lap");
    for (int k = 1; k < S->nr && k < RBL_TABLE_COLS - 2; ++k) rbl_table_set(t, last, 1 + k, "%+.3f", S->dt[k][S->m - 1]);
}

static void lift_zones(const study *S, int k, rbl_text *t) {
    /* front-wheel-lift zones: N_f below 5 % of m g */
    rbl_text_printf(t, "\nfront-wheel lift (N_f < 5 %% of m g) on %s:", S->L[k].label);
    int zones = 0;
    double start = -1.0;
    for (size_t i = 0; i <= S->m; ++i) {
        int lift = i < S->m && S->val[k][QNF][i] < 0.05 * S->L[k].mass_g;
        if (lift && start < 0) start = S->grid[i];
        if (!lift && start >= 0) {
            rbl_text_printf(t, "\n  %.0f .. %.0f m (%.0f m)", start, S->grid[i - 1], S->grid[i - 1] - start);
            ++zones;
            start = -1.0;
        }
    }
    if (!zones) rbl_text_printf(t, " none");
    rbl_text_printf(t, "\n");
}

/* which 100 m sections explain the difference (largest |d(dt)| first), and the 3D features there */
static void sections(const study *S, int k, rbl_text *t) {
    const lapdata *L = S->L;
    rbl_units u = S->units;
    rbl_text_printf(t, "\nwhere %s gains or loses against %s (100 m sections, largest first):\n", L[k].label, L[0].label);
    size_t nb = S->m / 100;
    double *gain = malloc((nb ? nb : 1) * sizeof *gain);
    for (size_t b = 0; b < nb; ++b) gain[b] = S->dt[k][(b + 1) * 100 < S->m ? (b + 1) * 100 : S->m - 1] - S->dt[k][b * 100];
    for (int rank = 0; rank < 6 && nb; ++rank) {
        size_t best = 0;
        for (size_t b = 1; b < nb; ++b)
            if (fabs(gain[b]) > fabs(gain[best])) best = b;
        if (gain[best] == 0.0) break;
        double d0 = (double)best * 100.0, d1 = d0 + 100.0;
        double phimax[MAX_ROADS], oymin[MAX_ROADS], oymax[MAX_ROADS], vd = 0.0;
        for (int q = 0; q < S->nr; ++q) {
            phimax[q] = 0.0;
            oymin[q] = INFINITY;
            oymax[q] = -INFINITY;
            double sc = L[q].d[L[q].n - 1] / S->dmax;
            for (size_t j = 0; j < L[q].n; ++j) {
                if (L[q].d[j] < d0 * sc || L[q].d[j] > d1 * sc) continue;
                if (fabs(L[q].phi[j]) > fabs(phimax[q])) phimax[q] = L[q].phi[j];
                oymin[q] = fmin(oymin[q], L[q].oy[j]);
                oymax[q] = fmax(oymax[q], L[q].oy[j]);
            }
        }
        for (size_t i = (size_t)d0; i < (size_t)d1 && i < S->m; ++i) vd += (S->val[k][QV][i] - S->val[0][QV][i]) / 100.0;
        const char *why;
        if (oymin[k] < -0.002 || oymin[0] < -0.002) why = "crest (Omega_y < -0.002 1/m: less load)";
        else if (oymax[k] > 0.002 || oymax[0] > 0.002) why = "sag (Omega_y > 0.002 1/m: more load)";
        else if (fabs(phimax[k] - phimax[0]) > 0.03) why = "camber/banking";
        else why = "pitch and load transfer";
        rbl_text_printf(t, "  %5.0f .. %5.0f m  %+7.3f s  mean speed %+6.2f %s  camber %+5.1f vs %+5.1f deg  Omega_y %.4f..%.4f 1/m  %s\n",
                        d0, d1, gain[best], rbl_units_speed(u, vd), rbl_units_speed_label(u), phimax[k] * 57.2958,
                        phimax[0] * 57.2958, oymin[k], oymax[k], why);
        gain[best] = 0.0;
    }
    free(gain);
}

static void text_report(const study *S, const char *veh, rbl_jerk_level jerk, const rbl_table *corners, rbl_text *t) {
    rbl_text_printf(t, "ribbonlap study: %d road models, vehicle %s, jerk %s\n\n", S->nr, veh, rbl_sim_jerk_name(jerk));
    rbl_text_printf(t, "%-32s %12s %12s %12s\n", "road", "lap [s]", "diff [s]", "distance [m]");
    for (int k = 0; k < S->nr; ++k)
        rbl_text_printf(t, "%-32s %12.3f %+12.3f %12.1f\n", S->L[k].label, S->L[k].lap_time,
                        S->L[k].lap_time - S->L[0].lap_time, S->L[k].distance);
    for (int k = 0; k < S->nr; ++k) lift_zones(S, k, t);
    rbl_text_printf(t, "\n%s (corners from the first road's curvature):\n", corners->title);
    for (int r = 0; r < corners->rows; ++r) {
        for (int c = 0; c < corners->cols; ++c) rbl_text_printf(t, c ? " %14s" : "  %-8s", corners->cell[r][c]);
        rbl_text_printf(t, "\n");
    }
    for (int k = 1; k < S->nr; ++k) sections(S, k, t);
}

static rbl_status write_summary(const study *S, const char *path, rbl_error *err) {
    rbl_text t;
    rbl_text_init(&t);
    rbl_json_begin(&t);
    rbl_text_printf(&t, "\n  \"roads\": [");
    for (int k = 0; k < S->nr; ++k)
        rbl_text_printf(&t, "%s{\"label\": \"%s\", \"lap_time_s\": %.6f, \"distance_m\": %.3f}", k ? ", " : "",
                        S->L[k].label, S->L[k].lap_time, S->L[k].distance);
    rbl_text_printf(&t, "]");
    t.need_comma = 1;
    rbl_json_end(&t);
    rbl_status st = rbl_text_write(&t, path, err);
    rbl_text_free(&t);
    return st;
}

static rbl_status write_report(const study *S, const study_figures *F, const rbl_table *corners, const char *veh,
                               rbl_jerk_level jerk, const char *path, const rbl_plot_options *o, rbl_error *err) {
    rbl_report *r = malloc(sizeof *r);
    rbl_table *sum = malloc(sizeof *sum);
    if (!r || !sum) {
        free(r);
        free(sum);
        return rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory for the report");
    }
    char title[160], sub[400];
    snprintf(title, sizeof title, "ribbonlap study: %.30s %+.3f s against %.30s", S->L[S->nr - 1].label,
             S->L[S->nr - 1].lap_time - S->L[0].lap_time, S->L[0].label);
    const char *vb = strrchr(veh, '/');
    snprintf(sub, sizeof sub, "%d road models, vehicle %s, jerk %s, aligned by elapsed distance; %s; lateral left +",
             S->nr, vb ? vb + 1 : veh, rbl_sim_jerk_name(jerk), o->units == RBL_UNITS_SI ? "SI units" : "km/h and g");
    rbl_report_init(r, title, sub);
    static const char *const head[] = {"road", "lap [s]", "diff [s]", "distance [m]", NULL};
    rbl_table_init(sum, "Lap times", head);
    for (int k = 0; k < S->nr; ++k) {
        rbl_table_set(sum, k + 1, 0, "%.30s", S->L[k].label);
        rbl_table_set(sum, k + 1, 1, "%.3f", S->L[k].lap_time);
        rbl_table_set(sum, k + 1, 2, "%+.3f", S->L[k].lap_time - S->L[0].lap_time);
        rbl_table_set(sum, k + 1, 3, "%.1f", S->L[k].distance);
    }
    rbl_report_table(r, sum);
    rbl_report_table(r, corners);
    for (int k = 0; k < S->nr; ++k) {
        size_t lift = 0;
        for (size_t i = 0; i < S->m; ++i) lift += S->val[k][QNF][i] < 0.05 * S->L[k].mass_g;
        if (lift) rbl_report_warning(r, "%s: front wheel nearly unloaded (N_f < 5 %% of m g) over %zu m", S->L[k].label, lift);
    }
    rbl_report_panel(r, (rbl_panel){RBL_PANEL_STACK, F->top, 2, NULL, NULL, NULL});
    rbl_report_panel(r, (rbl_panel){RBL_PANEL_MAP, NULL, 0, NULL, &F->map, NULL});
    rbl_report_panel(r, (rbl_panel){RBL_PANEL_CHART, &F->gg, 1, NULL, NULL, NULL});
    rbl_report_panel(r, (rbl_panel){RBL_PANEL_CHART, &F->n, 1, NULL, NULL, NULL});
    rbl_status st = rbl_report_write(path, r, o, err);
    free(r);
    free(sum);
    return st;
}

int rbl_cmd_study(int argc, char **argv) {
    static const char *const vals[] = {"vehicle", "road", "label", "jerk", "step", "o", "plot-format", "units", "report", NULL};
    static const char *const flags[] = {"help", "optimize", NULL};
    rbl_args a;
    rbl_error err;
    int done = rbl_cli_begin(argc, argv, vals, flags, help, &a, &err);
    if (done >= 0) return done;
    if ((done = rbl_cli_no_positional(&a, "study")) >= 0) return done;
    /* every input and output registered, and the outputs checked, before any work */
    static const char *const io_in[] = {"vehicle", "road", NULL}, *const io_out[] = {"report", NULL}, *const io_dir[] = {"o", NULL};
    static const rbl_cli_files io_files = {io_in, io_out, io_dir, 0};
    int io = rbl_cli_io(&a, &io_files);
    if (io >= 0) return io;
    const char *veh = rbl_args_get(&a, "vehicle"), *dir = rbl_args_get(&a, "o"), *report = NULL;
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
    rbl_plot_options po = rbl_plot_options_default();
    if (rbl_cli_plot_format(&a, "study", &po.format) || rbl_cli_units(&a, "study", &po.units) ||
        rbl_cli_report(&a, "study", &report))
        return 2;
    study *S = calloc(1, sizeof *S);
    if (!S) return 1;
    S->nr = nr;
    S->units = po.units;
    int code = 0;
    for (int k = 0; k < nr && !code; ++k) {
        S->L[k].label = k < nl ? labels[k] : roads[k];
        if (run_one(roads[k], veh, &in, rbl_args_flag(&a, "optimize"), &S->L[k], &err)) code = rbl_cli_fail(&err);
    }
    if (!code && rbl_sim_mkdir(dir, &err)) code = rbl_cli_fail(&err);
    if (code) {
        for (int k = 0; k < nr; ++k) free_lap(&S->L[k]);
        free(S);
        return code;
    }
    resample(S);
    study_figures *F = malloc(sizeof *F);
    rbl_table *corners = malloc(sizeof *corners);
    double (*gain)[MAX_CORNERS] = calloc(MAX_ROADS, sizeof *gain);
    build_figures(S, F);
    corner_table(S, corners, gain);
    /* the outputs: study.csv, plots, the corner table, report.txt, summary.json, the one-page report */
    char path[1200];
    snprintf(path, sizeof path, "%s/study.csv", dir);
    if (write_csv(S, path, &err)) code = rbl_cli_fail(&err);
    if (!code && write_plots(F, dir, &po, &err)) code = rbl_cli_fail(&err);
    snprintf(path, sizeof path, "%s/study_corners.csv", dir);
    if (!code && rbl_table_write_csv(corners, path, &err)) code = rbl_cli_fail(&err);
    rbl_text t;
    rbl_text_init(&t);
    text_report(S, veh, in.profile.jerk, corners, &t);
    snprintf(path, sizeof path, "%s/report.txt", dir);
    if (!code && rbl_text_write(&t, path, &err)) code = rbl_cli_fail(&err);
    if (!code) fputs(t.data, stdout);
    rbl_text_free(&t);
    snprintf(path, sizeof path, "%s/summary.json", dir);
    if (!code && write_summary(S, path, &err)) code = rbl_cli_fail(&err);
    if (!code && report && write_report(S, F, corners, veh, in.profile.jerk, report, &po, &err)) code = rbl_cli_fail(&err);
    free_figures(F);
    free(F);
    free(corners);
    free(gain);
    free_study(S);
    free(S);
    return code;
}
