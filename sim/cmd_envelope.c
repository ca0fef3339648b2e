/* ribbonlap envelope: bounds queries, the polar table (docs/model.md §3.6), and a g-g diagram plot. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_cli.h"
#include "rbl_csv.h"
#include "rbl_math.h"
#include "rbl_plot.h"
#include "rbl_vehicle.h"

static const char *const help =
    "usage: ribbonlap envelope --vehicle V.yaml [--query V,GTILDE,AY]... [-o TABLE.csv] [--plot GG.png]\n\n"
    "Query the g-g-g envelope of a vehicle file (docs/vehicle-file.md).\n\n"
    "  --query V,GTILDE,AY   speed (m/s), apparent vertical and lateral acceleration (m/s^2); prints one JSON\n"
    "                        object per query: ax_max/ax_min, active limits, gear, rpm, loads at ax_max\n"
    "  -o TABLE.csv          the polar table rho~_max(alpha~, V, g~) of §3.6 (rho in g; alpha~ = atan2(ay, ax))\n"
    "  --plot GG.png         g-g diagrams for a few speeds and g~ values (ay~ left +)\n"
    "  --plot-format F       png (default), svg or pdf\n"
    "  --units kmh|si        plot units: km/h and g (default) or m/s and m/s^2\n"
    "  --v-step, --g-step    table steps (default 2.5 m/s and 0.05 g); --alpha-count N (default 361)\n"
    "Without --query, -o or --plot, the table goes to envelope.csv.\n";

static int parse3(const char *s, double v[3]) {
    char *end;
    const char *p = s;
    for (int k = 0; k < 3; ++k) {
        v[k] = strtod(p, &end);
        if (end == p || !isfinite(v[k])) return -1;
        if (k < 2) {
            if (*end != ',') return -1;
            p = end + 1;
        } else if (*end) {
            return -1;
        }
    }
    return 0;
}

int rbl_cmd_envelope(int argc, char **argv) {
    static const char *const vals[] = {"vehicle", "query", "o", "plot", "plot-format", "v-step", "g-step",
                                       "alpha-count", "units", NULL};
    static const char *const flags[] = {"help", NULL};
    rbl_args a;
    rbl_error err;
    int done = rbl_cli_begin(argc, argv, vals, flags, help, &a, &err);
    if (done >= 0) return done;
    if ((done = rbl_cli_no_positional(&a, "envelope")) >= 0) return done;
    /* every input and output registered, and the outputs checked, before any work */
    static const char *const io_in[] = {"vehicle", NULL}, *const io_out[] = {"o", "plot", NULL}, *const io_dir[] = {NULL};
    static const rbl_cli_files io_files = {io_in, io_out, io_dir, 0};
    int io = rbl_cli_io(&a, &io_files);
    if (io >= 0) return io;
    const char *vpath = rbl_args_get(&a, "vehicle");
    if (!vpath) return rbl_cli_usage("envelope", "missing --vehicle V.yaml");
    const char *queries[RBL_CLI_MAX];
    int nq = rbl_args_all(&a, "query", queries, RBL_CLI_MAX);
    double qv[RBL_CLI_MAX][3];
    for (int i = 0; i < nq; ++i)
        /* the plausible state of a vehicle (docs/input-ranges.md): the envelope is not defined at 1e308 m/s */
        if (parse3(queries[i], qv[i]) != 0 || !(qv[i][0] >= 0.0 && qv[i][0] <= 200.0) ||
            !(fabs(qv[i][1]) <= 300.0) || !(fabs(qv[i][2]) <= 300.0))
            return rbl_cli_usage("envelope", "--query %s: expected V,GTILDE,AY with 0 <= V <= 200 m/s and |GTILDE|, |AY| <= "
                                 "300 m/s^2", queries[i]);
    rbl_plot_options po = rbl_plot_options_default();
    if (rbl_cli_plot_format(&a, "envelope", &po.format) || rbl_cli_units(&a, "envelope", &po.units)) return 2;
    double v_step, g_step, na;
    if (rbl_args_double(&a, "v-step", 2.5, 0.1, 50, &v_step, &err) ||
        rbl_args_double(&a, "g-step", 0.05, 0.005, 1.0, &g_step, &err) ||
        rbl_args_double(&a, "alpha-count", 361, 8, 100000, &na, &err))
        return rbl_cli_fail(&err);
    rbl_vehicle_def def;
    if (rbl_vehicle_def_load(vpath, &def, &err)) return rbl_cli_fail(&err);
    rbl_vehicle *veh = rbl_vehicle_create(&def);
    rbl_vehicle_def_free(&def);
    if (!veh) {
        rbl_error_set(&err, RBL_ERR_NOMEM, vpath, -1, NULL, "out of memory");
        return rbl_cli_fail(&err);
    }
    const rbl_vehicle_def *d = rbl_vehicle_get_def(veh);
    int code = 0;
    for (int i = 0; i < nq; ++i) {
        rbl_bounds b;
        rbl_vehicle_bounds(veh, qv[i][0], qv[i][1], qv[i][2], &b);
        printf("{\"v_mps\": %.10g, \"g_tilde_mps2\": %.10g, \"ay_tilde_mps2\": %.10g, \"ax_max_mps2\": %.10g, "
               "\"ax_min_mps2\": %.10g, \"limit_max\": \"%s\", \"limit_min\": \"%s\", \"feasible\": %s, \"gear\": %d, "
               "\"engine_rpm\": %.6g, \"n_front_n\": %.8g, \"n_rear_n\": %.8g}\n",
               qv[i][0], qv[i][1], qv[i][2], b.ax_max, b.ax_min, rbl_limit_name(b.limit_max),
               rbl_limit_name(b.limit_min), b.feasible ? "true" : "false", b.gear, b.engine_rpm, b.n_front, b.n_rear);
    }
    const char *table = rbl_args_get(&a, "o");
    const char *plot = rbl_args_get(&a, "plot");
    if (!table && !plot && nq == 0) table = "envelope.csv";
    double g = d->gravity;
    if (table) {
        size_t n_alpha = (size_t)na;
        double *alpha = malloc(n_alpha * sizeof *alpha), *rho = malloc(n_alpha * sizeof *rho);
        static const char *const cols[] = {"v_mps", "g_tilde_mps2", "alpha_rad", "rho_g", "rho_mps2"};
        rbl_csv_writer w;
        if (!alpha || !rho) {
            rbl_error_set(&err, RBL_ERR_NOMEM, table, -1, NULL, "out of memory");
            code = rbl_cli_fail(&err);
        } else if (rbl_csv_writer_open(&w, table, cols, 5, &err)) {
            code = rbl_cli_fail(&err);
        } else {
            for (size_t k = 0; k < n_alpha; ++k) alpha[k] = -RBL_PI + 2.0 * RBL_PI * (double)k / (double)(n_alpha - 1);
            size_t nv = (size_t)floor((90.0 - 5.0) / v_step + 1e-9) + 1;
            size_t ng = (size_t)floor((2.0 - 0.2) / g_step + 1e-9) + 1;
            for (size_t iv = 0; iv < nv; ++iv)
                for (size_t ig = 0; ig < ng; ++ig) {
                    double v = 5.0 + v_step * (double)iv, gt = (0.2 + g_step * (double)ig) * g;
                    rbl_vehicle_polar(veh, v, gt, alpha, n_alpha, rho);
                    for (size_t k = 0; k < n_alpha; ++k) {
                        double row[5] = {v, gt, alpha[k], rho[k], rho[k] * g};
                        rbl_csv_writer_row(&w, row, 0);
                    }
                }
            if (rbl_csv_writer_commit(&w, &err)) code = rbl_cli_fail(&err);
            else fprintf(stderr, "ribbonlap: wrote %s (%zu speeds x %zu g~ x %zu angles)\n", rbl_cli_target(table), nv, ng, n_alpha);
        }
        free(alpha);
        free(rho);
    }
    if (plot && code == 0) {
        enum { NA = 181 };
        static const double cases[5][2] = {{20, 1.0}, {40, 1.0}, {60, 1.0}, {40, 0.6}, {40, 1.4}};
        rbl_units u = po.units;
        double alpha[NA], rho[NA], xs[5][NA], ys[5][NA];
        char labels[5][64], xl[64], yl[64];
        rbl_series s[5];
        for (int k = 0; k < NA; ++k) alpha[k] = -RBL_PI + 2.0 * RBL_PI * k / (NA - 1);
        for (int c = 0; c < 5; ++c) {
            rbl_vehicle_polar(veh, cases[c][0], cases[c][1] * g, alpha, NA, rho);
            /* rho (in g) at alpha~ = atan2(ay~, ax~) with ay~ to the right inside: plotted left + */
            for (int k = 0; k < NA; ++k) {
                xs[c][k] = rbl_units_accel(u, -rho[k] * sin(alpha[k]) * g);
                ys[c][k] = rbl_units_accel(u, rho[k] * cos(alpha[k]) * g);
            }
            snprintf(labels[c], sizeof labels[c], "%.0f %s, g~ = %.1f %s", rbl_units_speed(u, cases[c][0]),
                     rbl_units_speed_label(u), rbl_units_accel(u, cases[c][1] * 9.80665), rbl_units_accel_label(u));
            s[c] = (rbl_series){xs[c], ys[c], NA, labels[c], 0};
        }
        char title[128];
        snprintf(title, sizeof title, "g-g diagram: %s", d->name);
        snprintf(xl, sizeof xl, "ay~ [%s]" RBL_PLOT_LEFT, rbl_units_accel_label(u));
        snprintf(yl, sizeof yl, "ax~ [%s] (+ traction)", rbl_units_accel_label(u));
        rbl_chart chart = {.title = title, .xlabel = xl, .ylabel = yl, .series = s, .series_count = 5, .equal_axes = 1};
        po.height = 800;
        if (rbl_plot_chart(plot, &po, &chart, &err)) code = rbl_cli_fail(&err);
    }
    rbl_vehicle_destroy(veh);
    return code;
}
