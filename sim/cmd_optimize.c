/* ribbonlap optimize: the racing line over the ribbon (MODEL.md §5.8). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_cli.h"
#include "rbl_fcl.h"
#include "rbl_json.h"
#include "rbl_optimize.h"
#include "rbl_plot.h"
#include "rbl_lap_figures.h"
#include "rbl_sim.h"

static const char *const help =
    "usage: ribbonlap optimize --road ROAD.csv --vehicle V.yaml -o PATH.csv [options]\n\n"
    "Optimise the racing line n(s) (a periodic cubic B-spline over the ribbon) for the minimum lap time of the\n"
    "inner stage, starting from a minimum-curvature line; check the result against the track boundaries (FCL).\n\n"
    "  --jerk none|long|full  the Level of the objective (default none)\n"
    "  --margin M             distance kept from each edge (default: half the vehicle width + its safety margin)\n"
    "  --init centre|mincurv|PATH.csv   start line (default mincurv)\n"
    "  --knots M              control-point spacing (default 12 m)\n"
    "  --max-iter N           iteration cap (default 200); --tol T relative improvement to stop (1e-5)\n"
    "  --adaptive-knots       control points 1.5x denser in corners and where the curvature changes fast\n"
    "                         (default: evenly spaced)\n"
    "  --hessian-every N      iterations between banded-Hessian estimates for the Newton candidate (default 5;\n"
    "                         0: diagonal steps with momentum only)\n"
    "  --step M               station spacing (default 1 m)\n"
    "  -o PATH.csv            the line: s_m, n_m (+ left), x/y/z and every profile channel\n"
    "  --summary SUMMARY.json lap_time_s, centreline_lap_time_s, mincurv_lap_time_s, iterations, laps_evaluated,\n"
    "                         min_clearance_m, boundary_violations, converged\n"
    "  --plot-dir DIR, --plot-format F   plots of the optimised lap (as lap --plot-dir)\n"
    "  --units kmh|si         plot and report units: km/h and g (default) or m/s and m/s^2\n"
    "  --sectors D1,D2,...    sector boundaries along the spine from the line (m); default: thirds of the lap\n"
    "  --report FILE          a one-page report (.pdf or .html) of the optimised lap\n";

static void progress(void *ctx, int it, double T, double step, double sec) {
    (void)ctx;
    fprintf(stderr, "ribbonlap optimize: iteration %3d  lap %.4f s  step %.3f m  %.1f s\n", it, T, step, sec);
}

int rbl_cmd_optimize(int argc, char **argv) {
    static const char *const vals[] = {"road", "vehicle", "jerk", "margin", "init", "knots", "max-iter", "tol", "step",
                                       "hessian-every", "o", "summary", "plot-dir", "plot-format", "units", "sectors",
                                       "report", NULL};
    static const char *const flags[] = {"help", "quiet", "progress", "adaptive-knots", NULL};
    rbl_args a;
    rbl_error err;
    int done = rbl_cli_begin(argc, argv, vals, flags, help, &a, &err);
    if (done >= 0) return done;
    const char *out = rbl_args_get(&a, "o");
    rbl_sim_inputs in;
    rbl_sim_inputs_default(&in);
    in.road_path = rbl_args_get(&a, "road");
    in.vehicle_path = rbl_args_get(&a, "vehicle");
    if (!in.road_path) return rbl_cli_usage("optimize", "missing --road ROAD.csv");
    if (!in.vehicle_path) return rbl_cli_usage("optimize", "missing --vehicle V.yaml");
    if (!out) return rbl_cli_usage("optimize", "missing -o PATH.csv");
    rbl_optimize_options oo = rbl_optimize_options_default();
    if (rbl_sim_parse_jerk(rbl_args_get(&a, "jerk"), &oo.jerk) != 0)
        return rbl_cli_usage("optimize", "--jerk %s: expected none, long or full", rbl_args_get(&a, "jerk"));
    double maxit, hev;
    if (rbl_args_double(&a, "margin", -1.0, 0.0, 50.0, &oo.margin, &err) ||
        rbl_args_double(&a, "knots", 12.0, 2.0, 100.0, &oo.knot_spacing, &err) ||
        rbl_args_double(&a, "max-iter", 200, 0, 100000, &maxit, &err) ||
        rbl_args_double(&a, "tol", 1e-5, 0.0, 1.0, &oo.tolerance, &err) ||
        rbl_args_double(&a, "hessian-every", 5, 0, 1000, &hev, &err) ||
        rbl_args_double(&a, "step", 1.0, 0.1, 10.0, &in.path.step, &err))
        return rbl_cli_fail(&err);
    if (!rbl_args_get(&a, "margin")) oo.margin = -1.0;
    oo.max_iterations = (int)maxit;
    oo.hessian_every = (int)hev;
    oo.adaptive_knots = rbl_args_flag(&a, "adaptive-knots");
    rbl_plot_options plot = rbl_plot_options_default();
    const char *report = NULL;
    if (rbl_cli_plot_format(&a, "optimize", &plot.format) || rbl_cli_units(&a, "optimize", &plot.units) ||
        rbl_cli_report(&a, "optimize", &report))
        return 2;
    const char *init = rbl_args_get(&a, "init");
    const char *init_path = NULL;
    if (!init || strcmp(init, "mincurv") == 0) oo.init = RBL_INIT_MINCURV;
    else if (strcmp(init, "centre") == 0 || strcmp(init, "center") == 0) oo.init = RBL_INIT_CENTRE;
    else {
        oo.init = RBL_INIT_GIVEN;
        init_path = init;
    }
    if (rbl_args_flag(&a, "progress") || (!rbl_args_flag(&a, "quiet") && rbl_cli_tty())) oo.progress = progress;
    in.profile.jerk = oo.jerk;
    rbl_sim_run run;
    if (rbl_sim_load(&in, &run, &err)) return rbl_cli_fail(&err);
    double sectors[RBL_LAP_MAX_SECTORS];
    size_t nsec = 0;
    const char *sec = rbl_args_get(&a, "sectors");
    double length = rbl_road_length(run.road);
    if (sec && rbl_sim_parse_sectors(sec, length, sectors, RBL_LAP_MAX_SECTORS - 1, &nsec) != 0) {
        rbl_sim_free(&run);
        return rbl_cli_usage("optimize", "--sectors %s: expected up to %d increasing distances D1,D2,... inside (0, %.0f m)",
                             sec, RBL_LAP_MAX_SECTORS - 1, length);
    }
    const rbl_path_stations *st = rbl_path_get(run.path);
    double *init_n = NULL;
    if (init_path) {
        /* the start line's offsets at the stations */
        rbl_sim_inputs in2 = in;
        in2.path_path = init_path;
        rbl_sim_run r2;
        if (rbl_sim_load(&in2, &r2, &err)) {
            rbl_sim_free(&run);
            return rbl_cli_fail(&err);
        }
        init_n = malloc(st->count * sizeof *init_n);
        memcpy(init_n, rbl_path_get(r2.path)->n, st->count * sizeof *init_n);
        rbl_sim_free(&r2);
    }
    double *n = malloc(st->count * sizeof *n);
    rbl_optimize_result res;
    rbl_status stt = rbl_optimize(run.road, run.vehicle, run.path, init_n, &oo, n, &res, &err);
    free(init_n);
    if (stt) {
        free(n);
        rbl_sim_free(&run);
        return rbl_cli_fail(&err);
    }
    /* final evaluation at the chosen Level with the default integrator */
    rbl_profile_options po = rbl_profile_options_default();
    po.jerk = oo.jerk;
    rbl_profile_set_options(run.profile, &po);
    stt = rbl_profile_run(run.profile, &err);
    if (stt) {
        free(n);
        rbl_sim_free(&run);
        return rbl_cli_fail(&err);
    }
    const rbl_lap *lap = rbl_profile_lap(run.profile);
    /* the boundary check: a line that fails it is never reported as the result */
    rbl_boundary_report br;
    stt = rbl_boundary_check(run.road, run.path, lap, run.vehicle, &br, &err);
    if (stt) {
        free(n);
        rbl_sim_free(&run);
        return rbl_cli_fail(&err);
    }
    printf("optimised lap %.3f s (centreline %.3f s, minimum curvature %.3f s) in %d iterations, %ld laps + %ld local "
           "evaluations, %.2f s: %s\n",
           lap->lap_time, res.centreline_lap_time, res.mincurv_lap_time, res.iterations, res.laps_evaluated,
           res.local_evaluations, res.seconds, res.stop_reason);
    printf("boundaries  min clearance %.3f m, %zu violation interval(s); margin %.3f m, %zu control points (degree %d), "
           "%d tightening round(s)\n",
           br.min_clearance, br.interval_count, res.margin, res.knot_count, res.spline_degree, res.boundary_rounds);
    rbl_sim_print_summary(stdout, &run, lap, 0.0);
    int code = 0;
    if (br.interval_count > 0) {
        rbl_error_set(&err, RBL_ERR_GEOMETRY, out, -1, "a line inside the track boundaries",
                      "the optimised line touches or crosses the boundary on %zu interval(s), first at s = %.1f m; "
                      "not written", br.interval_count, br.intervals[0].s_start);
        code = rbl_cli_fail(&err);
    }
    if (!code && rbl_lap_write_channels(lap, run.path, out, &err)) code = rbl_cli_fail(&err);
    const char *sum = rbl_args_get(&a, "summary");
    if (!code && sum) {
        rbl_text t;
        rbl_text_init(&t);
        rbl_json_begin(&t);
        rbl_sim_summary_json(&t, &run, lap);
        rbl_json_number(&t, "centreline_lap_time_s", res.centreline_lap_time);
        rbl_json_number(&t, "mincurv_lap_time_s", res.mincurv_lap_time);
        rbl_json_number(&t, "optimizer_lap_time_s", res.lap_time);
        rbl_json_int(&t, "iterations", res.iterations);
        rbl_json_int(&t, "laps_evaluated", res.laps_evaluated);
        rbl_json_int(&t, "local_evaluations", res.local_evaluations);
        rbl_json_number(&t, "min_clearance_m", br.min_clearance);
        rbl_json_int(&t, "boundary_violations", (long)br.interval_count);
        rbl_json_bool(&t, "converged", res.converged);
        rbl_json_string(&t, "stop_reason", res.stop_reason);
        rbl_json_number(&t, "margin_m", res.margin);
        rbl_json_int(&t, "control_points", (long)res.knot_count);
        rbl_json_int(&t, "spline_degree", res.spline_degree);
        rbl_json_int(&t, "boundary_tightening_rounds", res.boundary_rounds);
        rbl_json_number(&t, "seconds", res.seconds);
        rbl_json_end(&t);
        if (rbl_text_write(&t, sum, &err)) code = rbl_cli_fail(&err);
        rbl_text_free(&t);
    }
    const char *pdir = rbl_args_get(&a, "plot-dir");
    if (!code && pdir && rbl_sim_plots(&run, lap, pdir, "optimized", &plot, sectors, nsec, &err)) code = rbl_cli_fail(&err);
    if (!code && report) {
        rbl_table t;
        rbl_sim_summary_table(&run, lap, plot.units, &t);
        char cell[2][RBL_TABLE_CELL];
        snprintf(cell[0], sizeof cell[0], "%.3f / %.3f s", res.centreline_lap_time, res.mincurv_lap_time);
        snprintf(cell[1], sizeof cell[1], "%d, %s", res.iterations, res.converged ? "converged" : "not converged");
        const char *r1[] = {"centreline / min. curv.", cell[0], NULL}, *r2[] = {"iterations", cell[1], NULL};
        rbl_table_add(&t, r1);
        rbl_table_add(&t, r2);
        char clear[RBL_TABLE_CELL];
        snprintf(clear, sizeof clear, "%.3f m", br.min_clearance);
        const char *r3[] = {"min. edge clearance", clear, NULL};
        rbl_table_add(&t, r3);
        char warn[240];
        snprintf(warn, sizeof warn, "optimiser stopped: %s after %d iterations", res.stop_reason, res.iterations);
        const char *extra[] = {res.converged ? NULL : warn, NULL};
        if (rbl_sim_report(report, "ribbonlap optimize", &run, lap, &t, extra, &plot, sectors, nsec, &err))
            code = rbl_cli_fail(&err);
    }
    free(n);
    rbl_sim_free(&run);
    return code;
}
