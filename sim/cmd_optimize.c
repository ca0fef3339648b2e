/* ribbonlap optimize: the racing line over the ribbon (docs/model.md §5.8). */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "rbl_cli.h"
#include "rbl_fcl.h"
#include "rbl_json.h"
#include "rbl_optimize.h"
#include "rbl_plot.h"
#include "rbl_lap_figures.h"
#include "rbl_sim.h"
#include "rbl_time.h"

/* (in two parts: one string literal may hold at most 4095 characters in ISO C) */
static const char help_options[] =
    "usage: ribbonlap optimize --road ROAD.csv --vehicle V.yaml -o PATH.csv [options]\n\n"
    "Optimise the racing line n(s) (a periodic quartic B-spline over the ribbon, in three stages from coarse to\n"
    "fine) for the minimum lap time of the inner stage. Every start (centreline, minimum curvature, --init) and\n"
    "every iterate keeps the vehicle's leaned body clear of the walls (the clearance model of 'check'); the\n"
    "result is never slower than the fastest such start. The lap time reported is the one 'lap --path PATH.csv'\n"
    "gives on the written line at the same options (CVODE at the chosen Level); the optimiser's own objective\n"
    "(the station grid) is reported beside it.\n\n"
    "  --jerk none|long|full  the Level of the objective (default none)\n"
    "  --margin M             distance kept from each edge (default: half the vehicle width + its safety margin);\n"
    "                         where the leaned body reaches further, that reach + 5 cm\n"
    "  --init centre|mincurv|PATH.csv   start line (default mincurv)\n"
    "  --multi-start          optimise from the centreline, mincurv and --init starts, keep the fastest (2-3x time)\n"
    "  --knots M              control-point spacing (default 12 m)\n"
    "  --max-iter N           iteration cap (default 200); --tol T relative improvement to stop (1e-5)\n"
    "  --adaptive-knots       control points 1.5x denser in corners and where the curvature changes fast\n"
    "                         (default: evenly spaced)\n"
    "  --polish               at Level 0, local-difference iterations also after the adjoint L-BFGS phase met its\n"
    "                         tolerance (default: only across a kink where it stalls; slower, a few 0.01 s faster)\n"
    "  --degree 3|4           the line's B-spline degree (default 4: quartic, C3, at every Level)\n"
    "  --coarse-stages N      coarse stages before the one at --knots (default 2: control points 4x, then 2x as far\n"
    "                         apart, half the iterations each, each stage from the line of the one before; an --init\n"
    "                         line goes through them too unless it is a line of the finest spline, e.g. one written\n"
    "                         at the same options, which is refined in one stage); --single-stage: 0;\n"
    "                         --coarse-to-fine: the default\n"
    "  --coarse-step M        station spacing of the coarse stages (default 4 m; their line is only the next stage's\n"
    "                         start; the finest stage runs on --step); 0: every stage on --step\n"
    "  --init-stages          an --init line through the coarse stages always; --init-warm: never (one stage)\n"
    "  --hessian-every N      iterations between banded-Hessian estimates for the Newton candidate (default 5;\n"
    "                         0: diagonal steps with momentum only)\n"
    "  --lbfgs M              L-BFGS pairs (default 10): the descent takes the adjoint gradient of the Level-0\n"
    "                         lap and projected L-BFGS steps, then, at a jerk Level, local differences at that\n"
    "                         Level; 0: local differences with banded-Newton and diagonal steps throughout\n"
    "  --step M               station spacing (default 1 m)\n"
    "  -o PATH.csv            the line: s_m, n_m (+ left), dn_ds, ddn_ds2 (which rebuild it exactly), x/y/z and\n"
    "                         every profile channel\n"
    "  --summary SUMMARY.json lap_time_s, every start with its lap time and feasibility, iterations, min_clearance_m,\n"
    "                         boundary_violations, converged, stop_reason, optimisations (--multi-start: each\n"
    "                         one's optimizer_lap_time_s, station grid), half_step_lap_time_s, step_converged\n"
    "  --plot-dir DIR, --plot-format F   plots of the optimised lap (as lap --plot-dir)\n"
    "  --units kmh|si         plot and report units: km/h and g (default) or m/s and m/s^2\n"
    "  --sectors D1,D2,...    sector boundaries along the spine from the line (m); default: thirds of the lap\n";
static const char help_output[] =
    "  --report FILE          a one-page report (.pdf or .html) of the optimised lap\n"
    "  --quiet                no progress on stderr (default: a bar on a terminal, one line per iteration\n"
    "                         otherwise)\n"
    "  --set KEY=VALUE        change one value of the vehicle file (repeatable), e.g. --set tyres.mu_y=1.08\n"
    "  --no-step-check        skip the lap of the written line at half the station spacing (default: run it; a\n"
    "                         step_convergence warning where it differs by more than 0.05 %)\n";

/* ---- progress on stderr ---- */

typedef struct progress_state {
    int tty;          /* 1: a bar redrawn in place */
    int bar_open;     /* a bar line is on screen (a message must start a new line) */
    int max_iterations;
    double last_T;    /* s, lap time of the previous report (NAN before the first) */
    double t0;        /* s (rbl_seconds), when the optimisation started: the elapsed time runs across its stages */
} progress_state;

static void progress(void *ctx, int it, double T, double step, double stage_sec) {
    progress_state *ps = ctx;
    (void)stage_sec; /* (the stage's own clock restarts with each stage) */
    double sec = rbl_seconds() - ps->t0;
    double gain = isnan(ps->last_T) ? 0.0 : ps->last_T - T;
    ps->last_T = T;
    if (!ps->tty) {
        fprintf(stderr, "ribbonlap optimize: iteration %3d  lap %.4f s  improvement %.4f s  step %.3f m  %.1f s\n", it,
                T, gain, step, sec);
        return;
    }
    int width = 24, filled = (int)lround(width * (double)it / (double)(ps->max_iterations > 0 ? ps->max_iterations : 1));
    char bar[32];
    for (int k = 0; k < width; ++k) bar[k] = k < filled ? '#' : '.';
    bar[width] = '\0';
    fprintf(stderr, "\r[%s] iteration %3d/%d  lap %.4f s  improvement %.4f s  %.1f s ", bar, it, ps->max_iterations,
            T, gain, sec);
    ps->bar_open = 1;
}

static void message(void *ctx, const char *text) {
    progress_state *ps = ctx;
    if (ps->bar_open) fputc('\n', stderr);
    ps->bar_open = 0;
    fprintf(stderr, "ribbonlap optimize: %s\n", text);
}

/* ---- the summary ---- */

static rbl_status write_summary(const char *file, const rbl_sim_run *run, const rbl_lap *lap,
                                const rbl_optimize_result *res, const rbl_boundary_report *br, const char *evaluator,
                                rbl_error *err) {
    rbl_text t;
    rbl_text_init(&t);
    rbl_json_begin(&t);
    rbl_sim_summary_json(&t, run, lap);
    rbl_json_string(&t, "lap_time_evaluator", evaluator);
    rbl_sim_optimize_json(&t, res, br);
    rbl_json_end(&t);
    rbl_status stt = rbl_text_write(&t, file, err);
    rbl_text_free(&t);
    return stt;
}

/* first_stage names the stage before the last; first_step > 0: the station spacing it ran on, when that is not
 * the lap's (the coarse stages' own stations; 0 for Level 2's first stage, the whole Level-1 optimisation) */
static void print_result(const rbl_lap *lap, const rbl_optimize_result *res, const rbl_boundary_report *br,
                         const char *evaluator, const char *first_stage, double first_step) {
    printf("optimised lap %.3f s (%s at the chosen Level, as 'lap --path' gives it); optimiser objective %.4f s "
           "(station grid)\n",
           lap->lap_time, evaluator, res->lap_time);
    for (int k = 0; k < res->start_count; ++k)
        printf("  start %-10s %.4f s (grid)  clearance %.3f m  %s%s\n", res->starts[k].name, res->starts[k].lap_time,
               res->starts[k].min_clearance, res->starts[k].feasible ? "feasible" : "touches a wall",
               k == res->start_index ? "  <- descent started here" : (k == res->returned_start ? "  <- returned" : ""));
    if (res->first_stage_iterations && first_step > 0.0)
        printf("coarse stages (%s, stations every %.2f m): %d iterations to %.4f s (grid, there); their line is the "
               "start \"given\" above\n",
               first_stage, first_step, res->first_stage_iterations, res->first_stage_lap_time);
    else if (res->first_stage_iterations)
        printf("first stage (%s): %d iterations to %.4f s (grid); its line is the start \"given\" above\n",
               first_stage, res->first_stage_iterations, res->first_stage_lap_time);
    for (int k = 0; k < res->descent_count; ++k)
        printf("  optimised from the %-10s %.4f s (grid)%s\n", res->descent_start[k], res->descent_lap_time[k],
               k == res->descent_returned ? "  <- returned (its stages and starts above)" : "");
    printf("%d iterations, %ld laps + %ld local evaluations, %.2f s: %s\n", res->iterations, res->laps_evaluated,
           res->local_evaluations, res->seconds, res->stop_reason);
    printf("boundaries  min clearance %.3f m, %zu violation interval(s); margin %.3f m, %zu control points every %.2f m "
           "(degree %d), %d tightening round(s)\n",
           br->min_clearance, br->interval_count, res->margin, res->knot_count, res->line_spacing, res->spline_degree,
           res->boundary_rounds);
    if (res->warning[0]) printf("warning: %s\n", res->warning);
}

/* ---- the command ---- */

/* The options of the optimiser from the command line; 0, or the exit code of a usage error. */
static int parse_options(const rbl_args *a, rbl_optimize_options *oo, rbl_sim_inputs *in, const char **init_path) {
    rbl_error err;
    if (rbl_sim_parse_jerk(rbl_args_get(a, "jerk"), &oo->jerk) != 0)
        return rbl_cli_usage("optimize", "--jerk %s: expected none, long or full", rbl_args_get(a, "jerk"));
    double maxit, hev, lbm, coarse, degree;
    if (rbl_args_double(a, "margin", -1.0, 0.0, 50.0, &oo->margin, &err) ||
        rbl_args_double(a, "knots", 12.0, 2.0, 100.0, &oo->knot_spacing, &err) ||
        rbl_args_double(a, "max-iter", 200, 0, 100000, &maxit, &err) ||
        rbl_args_double(a, "tol", 1e-5, 0.0, 1.0, &oo->tolerance, &err) ||
        rbl_args_double(a, "hessian-every", 5, 0, 1000, &hev, &err) ||
        rbl_args_double(a, "lbfgs", 10, 0, 64, &lbm, &err) ||
        rbl_args_double(a, "degree", 0, 0, 4, &degree, &err) ||
        rbl_args_double(a, "coarse-stages", rbl_optimize_options_default().coarse_to_fine, 0, 4, &coarse, &err) ||
        rbl_args_double(a, "coarse-step", rbl_optimize_options_default().coarse_step, 0.0, 20.0, &oo->coarse_step, &err) ||
        rbl_args_double(a, "step", 1.0, 0.1, 10.0, &in->path.step, &err))
        return rbl_cli_fail(&err);
    if (!rbl_args_get(a, "margin")) oo->margin = -1.0;
    oo->max_iterations = (int)maxit;
    oo->hessian_every = (int)hev;
    oo->lbfgs_memory = (int)lbm;
    oo->adaptive_knots = rbl_args_flag(a, "adaptive-knots");
    oo->polish = rbl_args_flag(a, "polish");
    oo->multi_start = rbl_args_flag(a, "multi-start");
    if (rbl_args_flag(a, "init-stages") && rbl_args_flag(a, "init-warm"))
        return rbl_cli_usage("optimize", "--init-stages and --init-warm: expected one of them, not both");
    oo->init_stages = rbl_args_flag(a, "init-stages") ? 1 : (rbl_args_flag(a, "init-warm") ? -1 : 0);
    oo->coarse_to_fine = rbl_args_flag(a, "single-stage") ? 0 : (int)coarse;
    oo->degree = (int)degree;
    if (oo->degree != 0 && oo->degree != 3 && oo->degree != 4)
        return rbl_cli_usage("optimize", "--degree %s: expected 3 (cubic) or 4 (quartic)", rbl_args_get(a, "degree"));
    const char *init = rbl_args_get(a, "init");
    *init_path = NULL;
    if (!init || strcmp(init, "mincurv") == 0) {
        oo->init = RBL_INIT_MINCURV;
    } else if (strcmp(init, "centre") == 0 || strcmp(init, "center") == 0) {
        oo->init = RBL_INIT_CENTRE;
    } else {
        oo->init = RBL_INIT_GIVEN;
        *init_path = init;
    }
    in->profile.jerk = oo->jerk;
    return 0;
}

/* The start line's offsets at the stations of run's path (malloc'd). */
static rbl_status load_init(const rbl_sim_inputs *in, const char *init_path, const rbl_sim_run *run, double **out,
                            rbl_error *err) {
    rbl_sim_inputs in2 = *in;
    in2.path_path = init_path;
    rbl_sim_run r2;
    rbl_status stt = rbl_sim_load(&in2, &r2, err);
    if (stt) return stt;
    size_t N = rbl_path_get(run->path)->count;
    *out = malloc(N * sizeof **out);
    if (!*out) stt = rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    else memcpy(*out, rbl_path_get(r2.path)->n, N * sizeof **out);
    rbl_sim_free(&r2);
    return stt;
}

/* The one-page report of the optimised lap: the lap's summary table with the starts, the iterations and the
 * clearance, and a warning when the optimiser did not converge. */
static rbl_status write_report(const char *report, const rbl_sim_run *run, const rbl_lap *lap,
                               const rbl_optimize_result *res, const rbl_boundary_report *br,
                               const rbl_plot_options *plot, const double *sectors, size_t nsec, rbl_error *err) {
    rbl_table t;
    rbl_sim_summary_table(run, lap, plot->units, &t);
    char cell[2][RBL_TABLE_CELL];
    snprintf(cell[0], sizeof cell[0], "%.3f / %.3f s", res->centreline_lap_time, res->mincurv_lap_time);
    snprintf(cell[1], sizeof cell[1], "%d, %s", res->iterations, res->converged ? "converged" : "not converged");
    const char *r1[] = {"centreline / min. curv.", cell[0], NULL}, *r2[] = {"iterations", cell[1], NULL};
    rbl_table_add(&t, r1);
    rbl_table_add(&t, r2);
    char clear[RBL_TABLE_CELL];
    snprintf(clear, sizeof clear, "%.3f m", br->min_clearance);
    const char *r3[] = {"min. edge clearance", clear, NULL};
    rbl_table_add(&t, r3);
    char warn[240];
    snprintf(warn, sizeof warn, "optimiser stopped: %s after %d iterations", res->stop_reason, res->iterations);
    const char *extra[] = {res->converged ? NULL : warn, NULL};
    return rbl_sim_report(report, "ribbonlap optimize", run, lap, &t, extra, plot, sectors, nsec, err);
}

int rbl_cmd_optimize(int argc, char **argv) {
    static const char *const vals[] = {"road", "vehicle", "jerk", "margin", "init", "knots", "max-iter", "tol", "step",
                                       "hessian-every", "lbfgs", "coarse-stages", "coarse-step", "degree", "o", "summary", "plot-dir", "plot-format", "set",
                                       "units", "sectors", "report", NULL};
    static const char *const flags[] = {"help", "quiet", "progress", "adaptive-knots", "coarse-to-fine", "single-stage", "polish", "init-stages", "init-warm", "multi-start", "no-step-check", NULL};
    rbl_args a;
    rbl_error err;
    static char help[sizeof help_options + sizeof help_output];
    snprintf(help, sizeof help, "%s%s", help_options, help_output);
    int done = rbl_cli_begin(argc, argv, vals, flags, help, &a, &err);
    if (done >= 0) return done;
    if ((done = rbl_cli_no_positional(&a, "optimize")) >= 0) return done;
    /* every input and output registered, and the outputs checked, before any work */
    static const char *const io_in[] = {"road", "vehicle", "init", NULL}, *const io_out[] = {"o", "summary", "report", NULL}, *const io_dir[] = {"plot-dir", NULL};
    static const rbl_cli_files io_files = {io_in, io_out, io_dir, 0};
    int io = rbl_cli_io(&a, &io_files);
    if (io >= 0) return io;
    const char *out = rbl_args_get(&a, "o"), *sum = rbl_args_get(&a, "summary"), *pdir = rbl_args_get(&a, "plot-dir");
    rbl_sim_inputs in;
    rbl_sim_inputs_default(&in);
    in.road_path = rbl_args_get(&a, "road");
    in.vehicle_path = rbl_args_get(&a, "vehicle");
    const char *set[RBL_CLI_MAX];
    in.set_count = rbl_args_all(&a, "set", set, RBL_CLI_MAX);
    in.set = set;
    if (!in.road_path) return rbl_cli_usage("optimize", "missing --road ROAD.csv");
    if (!in.vehicle_path) return rbl_cli_usage("optimize", "missing --vehicle V.yaml");
    if (!out) return rbl_cli_usage("optimize", "missing -o PATH.csv");
    rbl_optimize_options oo = rbl_optimize_options_default();
    const char *init_path = NULL;
    int code = parse_options(&a, &oo, &in, &init_path);
    if (code) return code;
    rbl_plot_options plot = rbl_plot_options_default();
    const char *report = NULL;
    if (rbl_cli_plot_format(&a, "optimize", &plot.format) || rbl_cli_units(&a, "optimize", &plot.units) ||
        rbl_cli_report(&a, "optimize", &report))
        return 2;
    progress_state ps = {rbl_cli_tty(), 0, oo.max_iterations, NAN, 0.0};
    if (!rbl_args_flag(&a, "quiet")) {
        oo.progress = progress;
        oo.message = message;
        oo.progress_ctx = &ps;
    }
    rbl_sim_run run;
    if (rbl_sim_load(&in, &run, &err)) return rbl_cli_fail(&err);
    /* the sectors of the plots and the report, checked against the road before the work starts */
    double sectors[RBL_LAP_MAX_SECTORS];
    size_t nsec = 0;
    const char *sec = rbl_args_get(&a, "sectors");
    double length = rbl_road_length(run.road);
    if (sec && rbl_sim_parse_sectors(sec, length, sectors, RBL_LAP_MAX_SECTORS - 1, &nsec) != 0) {
        rbl_sim_free(&run);
        return rbl_cli_usage("optimize", "--sectors %s: expected up to %d increasing distances D1,D2,... inside (0, %.0f m)",
                             sec, RBL_LAP_MAX_SECTORS - 1, length);
    }
    double *init_n = NULL;
    if (init_path && load_init(&in, init_path, &run, &init_n, &err)) {
        rbl_sim_free(&run);
        return rbl_cli_fail(&err);
    }
    /* a vehicle that cannot drive the start line cannot be optimised: say which key, before any work (one grid lap) */
    rbl_profile_options start_po = run.inputs.profile;
    start_po.integrator = RBL_INTEGRATOR_GRID;
    rbl_profile_set_options(run.profile, &start_po);
    if (rbl_sim_check_lap(&run, rbl_profile_run(run.profile, &err), &err)) {
        free(init_n);
        rbl_sim_free(&run);
        return rbl_cli_fail(&err);
    }
    rbl_profile_set_options(run.profile, &run.inputs.profile);
    rbl_optimize_result res;
    ps.t0 = rbl_seconds();
    /* the wall meshes of the path's stations, once for the optimiser's stages and the final check (NULL where
     * FCL does not load: the optimiser's first check reports why) */
    oo.walls = rbl_boundary_walls_create(run.road, run.path);
    rbl_status stt = rbl_optimize(run.road, run.vehicle, run.path, init_n, &oo, NULL, &res, &err);
    free(init_n);
    if (ps.bar_open) fputc('\n', stderr);
    /* the final evaluation, as 'lap --path' runs it on the written line, and the boundary check on it */
    const char *evaluator = "CVODE";
    double t_final = rbl_seconds();
    if (!stt) stt = rbl_path_round_to_channels(run.path, &err);
    if (!stt) stt = rbl_sim_run_lap(&run, "optimize", stderr, &evaluator, &err);
    t_final = rbl_seconds() - t_final; /* the summary's time: this final lap, as 'lap' reports its own */
    const rbl_lap *lap = rbl_profile_lap(run.profile);
    rbl_boundary_report br;
    if (!stt)
        stt = oo.walls ? rbl_boundary_check_walls(oo.walls, run.road, run.path, lap, run.vehicle, &br, &err)
                       : rbl_boundary_check(run.road, run.path, lap, run.vehicle, &br, &err);
    rbl_boundary_walls_destroy(oo.walls);
    oo.walls = NULL;
    if (stt) {
        rbl_sim_free(&run);
        return rbl_cli_fail(&err);
    }
    /* the coarse stages' control points: 2x (one stage), 4x then 2x (the default two), ... as far apart */
    char coarse_label[64];
    if (oo.coarse_to_fine <= 1)
        snprintf(coarse_label, sizeof coarse_label, "control points twice as far apart");
    else if (oo.coarse_to_fine == 2)
        snprintf(coarse_label, sizeof coarse_label, "control points 4x, then 2x as far apart");
    else
        snprintf(coarse_label, sizeof coarse_label, "control points %dx, ..., 2x as far apart", 1 << oo.coarse_to_fine);
    print_result(lap, &res, &br, evaluator, oo.jerk == RBL_JERK_FULL ? "the line at Level 1" : coarse_label,
                 oo.jerk == RBL_JERK_FULL || !(res.coarse_step > 1.5 * rbl_path_get(run.path)->ds) ? 0.0
                                              : res.coarse_step);
    /* the line written first: the station-spacing check reads it back, as 'lap --path' on it at half the spacing
     * does (unless --no-step-check), for the summaries */
    if (br.interval_count == 0 && rbl_lap_write_channels(lap, run.path, out, &err)) code = rbl_cli_fail(&err);
    if (!code && br.interval_count == 0 && !rbl_args_flag(&a, "no-step-check")) rbl_sim_step_check(&run, out);
    rbl_sim_print_summary(stdout, &run, lap, t_final);
    if (br.interval_count > 0) {
        rbl_error_set(&err, RBL_ERR_GEOMETRY, rbl_cli_target(out), -1, "a line inside the track boundaries",
                      "the optimised line touches or crosses the boundary on %zu interval(s), first at s = %.1f m; "
                      "not written", br.interval_count, br.intervals[0].s_start);
        code = rbl_cli_fail(&err);
    }
    if (!code && sum && write_summary(sum, &run, lap, &res, &br, evaluator, &err)) code = rbl_cli_fail(&err);
    if (!code && pdir && rbl_sim_plots(&run, lap, pdir, "optimized", &plot, sectors, nsec, &err)) code = rbl_cli_fail(&err);
    if (!code && report && write_report(report, &run, lap, &res, &br, &plot, sectors, nsec, &err)) code = rbl_cli_fail(&err);
    rbl_sim_free(&run);
    return code;
}
