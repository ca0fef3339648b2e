/* ribbonlap road compare: two ribbons of one track (the same edges with two elevation sources, a 2D and a 3D
 * road) compared geometry-wise as in [BP24] §5 (Figs. 6-8): camber, pitch, Omega_x, Omega_y, Omega_z side by
 * side, RMS differences over the lap and by section, and, with a vehicle, lap-wise. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_cli.h"
#include "rbl_csv.h"
#include "rbl_json.h"
#include "rbl_math.h"
#include "rbl_plot.h"
#include "rbl_road.h"
#include "rbl_road_compare.h"
#include "rbl_sim.h"

static const char *const help =
    "usage: ribbonlap road compare A.csv B.csv -o DIR [--label A --label B] [--section M] [--vehicle V.yaml]\n\n"
    "Two ribbons of one track compared geometry-wise ([BP24] §5, Figs. 6-8): every metre of A is matched with\n"
    "the same place on B (plan projection of the spines, so a 2D road compares with a 3D one), and camber,\n"
    "pitch, Omega_x, Omega_y and Omega_z are differenced. Prints the RMS and largest differences over the lap\n"
    "and by section; writes DIR/compare.csv (both roads' channels at every station, TUM's signs as in ribbon\n"
    "files), DIR/compare.json and side-by-side plots DIR/compare_{camber,pitch,omega_x,omega_y,omega_z}.png.\n"
    "With --vehicle, the centreline lap (Level 0, CVODE) on each road and the difference.\n\n"
    "  --section M         section length along A for the by-section RMS (default 250 m)\n"
    "  --plot-format F     png (default), svg or pdf\n";

/* File signs (docs/model.md §0.5, TUM): mu, Omega_y and Omega_z negated; phi and Omega_x unchanged. */
static const double file_sign[RBL_CMP_COUNT] = {1.0, -1.0, 1.0, -1.0, -1.0};
static const char *const names[RBL_CMP_COUNT] = {"phi_rad", "mu_rad", "omega_x_radpm", "omega_y_radpm", "omega_z_radpm"};
static const char *const plot_names[RBL_CMP_COUNT] = {"camber", "pitch", "omega_x", "omega_y", "omega_z"};
/* Plot signs: the file's, except pitch, shown > 0 uphill as 'road info' prints it and the lap's road plot draws it
 * (the internal sign); the CSV keeps the file signs. */
static const double plot_sign[RBL_CMP_COUNT] = {1.0, 1.0, 1.0, -1.0, -1.0};
static const char *const plot_units[RBL_CMP_COUNT] = {"camber [deg] (> 0: right edge lower)",
                                                      "pitch [deg] (> 0: uphill)", "Omega_x [rad/m]",
                                                      "Omega_y [rad/m] (TUM: > 0 crest)", "Omega_z [rad/m] (> 0 left)"};

/* The centreline lap at Level 0 on one ribbon: its time, or a failure. */
static rbl_status centre_lap(const char *road, const char *veh, double *time, rbl_error *err) {
    rbl_sim_inputs in;
    rbl_sim_inputs_default(&in);
    in.road_path = road;
    in.vehicle_path = veh;
    rbl_sim_run run;
    rbl_status st = rbl_sim_load(&in, &run, err);
    if (st) return st;
    st = rbl_sim_check_lap(&run, rbl_profile_run(run.profile, err), err);
    if (!st) *time = rbl_profile_lap(run.profile)->lap_time;
    rbl_sim_free(&run);
    return st;
}

static rbl_status write_csv(const char *path, const rbl_road_diff *d, rbl_error *err) {
    const char *cols[3 + 2 * RBL_CMP_COUNT];
    char buf[2 * RBL_CMP_COUNT][32];
    cols[0] = "s_a_m";
    cols[1] = "s_b_m";
    cols[2] = "offset_m";
    for (int k = 0; k < RBL_CMP_COUNT; ++k) {
        snprintf(buf[2 * k], sizeof buf[0], "a_%s", names[k]);
        snprintf(buf[2 * k + 1], sizeof buf[0], "b_%s", names[k]);
        cols[3 + 2 * k] = buf[2 * k];
        cols[4 + 2 * k] = buf[2 * k + 1];
    }
    rbl_csv_writer w;
    rbl_status st = rbl_csv_writer_open(&w, path, cols, 3 + 2 * RBL_CMP_COUNT, err);
    if (st) return st;
    for (size_t i = 0; i < d->count; ++i) {
        double row[3 + 2 * RBL_CMP_COUNT] = {d->s_a[i], d->s_b[i], d->offset[i]};
        for (int k = 0; k < RBL_CMP_COUNT; ++k) {
            row[3 + 2 * k] = file_sign[k] * d->a[k][i];
            row[4 + 2 * k] = file_sign[k] * d->b[k][i];
        }
        rbl_csv_writer_row(&w, row, 0);
    }
    return rbl_csv_writer_commit(&w, err);
}

static rbl_status write_plots(const char *dir, rbl_plot_format pf, const rbl_road_diff *d, const char *la,
                              const char *lb, rbl_error *err) {
    double *ya = malloc(d->count * sizeof *ya), *yb = malloc(d->count * sizeof *yb);
    rbl_status st = ya && yb ? RBL_OK : rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    for (int k = 0; k < RBL_CMP_COUNT && !st; ++k) {
        double scale = plot_sign[k] * (k <= RBL_CMP_MU ? 180.0 / RBL_PI : 1.0);
        for (size_t i = 0; i < d->count; ++i) {
            ya[i] = scale * d->a[k][i];
            yb[i] = scale * d->b[k][i];
        }
        rbl_series s[2] = {{d->s_a, ya, d->count, la, 0}, {d->s_a, yb, d->count, lb, 0}};
        char path[1024], title[128];
        snprintf(path, sizeof path, "%s/compare_%s.%s", dir, plot_names[k], rbl_plot_extension(pf));
        snprintf(title, sizeof title, "%s: %s against %s", plot_names[k], lb, la);
        st = rbl_plot_lines(path, pf, title, "s along A [m]", plot_units[k], s, 2, err);
    }
    free(ya);
    free(yb);
    return st;
}

static void write_json(rbl_text *t, const rbl_road_diff *d, const char *la, const char *lb, int laps, const double lap[2]) {
    rbl_json_begin(t);
    rbl_json_string(t, "a", la);
    rbl_json_string(t, "b", lb);
    rbl_json_int(t, "stations", (long)d->count);
    rbl_json_number(t, "spine_offset_max_m", d->offset_max);
    for (int k = 0; k < RBL_CMP_COUNT; ++k) {
        char key[64];
        snprintf(key, sizeof key, "rms_%s", names[k]);
        rbl_json_number(t, key, d->rms[k]);
        snprintf(key, sizeof key, "max_abs_%s", names[k]);
        rbl_json_number(t, key, d->max_abs[k]);
        snprintf(key, sizeof key, "s_max_%s", plot_names[k]);
        rbl_json_number(t, key, d->s_max[k]);
    }
    if (laps) {
        rbl_json_number(t, "lap_time_a_s", lap[0]);
        rbl_json_number(t, "lap_time_b_s", lap[1]);
        rbl_json_number(t, "lap_time_difference_s", lap[1] - lap[0]);
    }
    rbl_text_printf(t, ",\n  \"sections\": [");
    for (size_t j = 0; j < d->section_count; ++j) {
        const rbl_road_diff_section *sc = &d->sections[j];
        rbl_text_printf(t, "%s\n    {\"s_start_m\": %.1f, \"s_end_m\": %.1f", j ? "," : "", sc->s_start, sc->s_end);
        for (int k = 0; k < RBL_CMP_COUNT; ++k) rbl_text_printf(t, ", \"rms_%s\": %.6g", names[k], sc->rms[k]);
        rbl_text_printf(t, "}");
    }
    rbl_text_printf(t, "\n  ]");
    rbl_json_end(t);
}

static void print_table(const rbl_road_diff *d, const char *la, const char *lb) {
    const double deg = 180.0 / RBL_PI;
    printf("%s against %s: %zu stations, spines at most %.2f m apart in plan\n", lb, la, d->count, d->offset_max);
    printf("  RMS   camber %.3f deg, pitch %.3f deg, Omega_x %.2e, Omega_y %.2e, Omega_z %.2e rad/m\n", d->rms[0] * deg,
           d->rms[1] * deg, d->rms[2], d->rms[3], d->rms[4]);
    printf("  worst camber %.2f deg at s = %.0f m, pitch %.2f deg at s = %.0f m, Omega_y %.2e at s = %.0f m\n",
           d->max_abs[0] * deg, d->s_max[0], d->max_abs[1] * deg, d->s_max[1], d->max_abs[3], d->s_max[3]);
    printf("  section          camber   pitch  Omega_x  Omega_y  Omega_z (RMS; deg, rad/m)\n");
    for (size_t j = 0; j < d->section_count; ++j) {
        const rbl_road_diff_section *s = &d->sections[j];
        printf("  %6.0f-%6.0f m  %6.2f  %6.2f  %.1e  %.1e  %.1e\n", s->s_start, s->s_end, s->rms[0] * deg,
               s->rms[1] * deg, s->rms[2], s->rms[3], s->rms[4]);
    }
}

int rbl_cmd_road_compare(int argc, char **argv) {
    static const char *const vals[] = {"o", "label", "section", "vehicle", "plot-format", NULL};
    static const char *const flags[] = {"help", NULL};
    rbl_args a;
    rbl_error err;
    int done = rbl_cli_begin(argc, argv, vals, flags, help, &a, &err);
    if (done >= 0) return done;
    /* every input and output registered, and the outputs checked, before any work */
    static const char *const io_in[] = {"vehicle", NULL}, *const io_out[] = {NULL}, *const io_dir[] = {"o", NULL};
    static const rbl_cli_files io_files = {io_in, io_out, io_dir, 1};
    int io = rbl_cli_io(&a, &io_files);
    if (io >= 0) return io;
    const char *pos[4], *labels[3];
    int np = rbl_args_positional(&a, pos, 4), nl = rbl_args_all(&a, "label", labels, 3);
    const char *dir = rbl_args_get(&a, "o"), *veh = rbl_args_get(&a, "vehicle");
    if (np != 2) return rbl_cli_usage("road compare", "expected two ribbon files");
    if (!dir) return rbl_cli_usage("road compare", "missing -o DIR");
    if (nl > 2) return rbl_cli_usage("road compare", "--label given more than twice");
    double section = 250.0;
    if (rbl_args_double(&a, "section", 250.0, 1.0, 1e6, &section, &err)) return rbl_cli_fail(&err);
    rbl_plot_format pf = RBL_PLOT_PNG;
    if (rbl_cli_plot_format(&a, "road compare", &pf)) return 2;
    const char *la = nl > 0 ? labels[0] : pos[0], *lb = nl > 1 ? labels[1] : pos[1];
    rbl_road *ra = NULL, *rb = NULL;
    if (rbl_road_read(pos[0], -1, &ra, &err)) return rbl_cli_fail(&err);
    if (rbl_road_read(pos[1], -1, &rb, &err)) {
        rbl_road_destroy(ra);
        return rbl_cli_fail(&err);
    }
    rbl_road_diff d;
    rbl_status st = rbl_road_compare(ra, rb, 1.0, section, &d, &err);
    if (st && !err.file[0]) snprintf(err.file, sizeof err.file, "%s", pos[1]);
    rbl_road_destroy(ra);
    rbl_road_destroy(rb);
    if (st) return rbl_cli_fail(&err);
    /* lap-wise, then every output */
    double lap[2] = {0.0, 0.0};
    int code = 0;
    for (int k = 0; k < 2 && veh && !code; ++k)
        if (centre_lap(pos[k], veh, &lap[k], &err)) code = rbl_cli_fail(&err);
    char path[1024];
    if (!code && rbl_sim_mkdir(dir, &err)) code = rbl_cli_fail(&err);
    snprintf(path, sizeof path, "%s/compare.csv", dir);
    if (!code && write_csv(path, &d, &err)) code = rbl_cli_fail(&err);
    if (!code && write_plots(dir, pf, &d, la, lb, &err)) code = rbl_cli_fail(&err);
    if (!code) {
        rbl_text t;
        rbl_text_init(&t);
        write_json(&t, &d, la, lb, veh != NULL, lap);
        snprintf(path, sizeof path, "%s/compare.json", dir);
        if (rbl_text_write(&t, path, &err)) code = rbl_cli_fail(&err);
        rbl_text_free(&t);
    }
    if (!code) {
        print_table(&d, la, lb);
        if (veh) printf("  lap (centreline, Level 0): %s %.3f s, %s %.3f s, difference %+.3f s\n", la, lap[0], lb, lap[1],
                        lap[1] - lap[0]);
    }
    rbl_road_diff_free(&d);
    return code;
}
