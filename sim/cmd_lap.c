/* ribbonlap lap: the QSS lap on a fixed path. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_cli.h"
#include "rbl_json.h"
#include "rbl_path.h"
#include "rbl_profile.h"
#include "rbl_road.h"
#include "rbl_vehicle.h"
#include "rbl_plot.h"
#include "rbl_lap_figures.h"
#include "rbl_sim.h"

static const char *const help =
    "usage: ribbonlap lap --road ROAD.csv --vehicle V.yaml [options]\n\n"
    "Minimum lap time on a fixed path (docs/model.md §5): forward/backward apex-limited speed passes against the\n"
    "vehicle's g-g-g envelope, with the paper's jerk limits.\n\n"
    "  --path PATH.csv        path n(s): ribbonlap's s_m,n_m, or TUM's racing line s_opt,n_opt (default: centreline);\n"
    "                         a line of x_m,y_m (GRTO's traj_race_cl) is written over the road with its own curvature\n"
    "  --jerk none|long|full  Level 0 (default), 1 (longitudinal jerk; lateral jerk as a speed cap), 2 (full)\n"
    "  --integrator cvode|grid|explicit  curves by SUNDIALS CVODE with root-found mode switches (default), the\n"
    "                         fast station-grid predictor-corrector the optimiser uses, or (Level 0) the explicit\n"
    "                         first-order steps of TUM's calc_vel_profile, to reproduce its results\n"
    "  --step M               station spacing (default 1 m)\n"
    "  --no-wdot              drop the normal-acceleration term of docs/model.md §2.3 (reproduces [BP24])\n"
    "  --geometry paper|exact the path geometry: docs/model.md §2.2 with the ẇ term (default), or the exact fixed-path\n"
    "                         form of §2.3 (the ruled surface's tilt off the spine and its true normal)\n"
    "  --cog-terms            add the rotational terms of the CoG height (docs/model.md §2.3 iii; a motorcycle)\n"
    "  --omega-rate spline|nodes  dOmega_x/ds and dOmega_z/ds from the ribbon's splines (default), or as forward\n"
    "                         differences between the ribbon's nodes (TUM's OCP, for like-for-like checks)\n"
    "  --v-start V            a lap from speed V (m/s) at s = 0, on a closed circuit one lap from the line (0: a\n"
    "                         standing start, launched on the envelope's upper bound); default a flying lap (open\n"
    "                         roads: entering on the speed limit)\n"
    "  --off-road error|warn  a path that leaves the road at any station: exit 2 (default), or a warning and the lap\n"
    "  -o CHANNELS.csv        every channel at every station (docs/channels.md)\n"
    "  --summary SUMMARY.json lap_time_s, length_m, distance_m, v_min_mps, v_max_mps, jerk_level, warnings,\n"
    "                         half_step_lap_time_s, half_step_m, half_step_change_percent, step_converged (the\n"
    "                         check below; a step_convergence entry in warnings where it did not converge)\n"
    "  --plot-dir DIR         plots (docs/plots.md): speed over lean, gear, rpm and active limit; track maps by\n"
    "                         speed, gear and limit; g-g-g with the envelope; loads; road profile; sector table;\n"
    "                         and the sector and corner tables as CSV\n"
    "  --plot-format F        png (default), svg or pdf\n"
    "  --units kmh|si         plot and report units: km/h and g (default) or m/s and m/s^2\n"
    "  --sectors D1,D2,...    sector boundaries along the spine from the line (m); default: thirds of the lap\n"
    "  --report FILE          a one-page report (.pdf or .html): summary, sectors, corners, warnings, key plots\n"
    "  --no-step-check        skip the lap at half the station spacing (default: run on a closed road, a warning\n"
    "                         where it differs by more than 0.05 %)\n";

int rbl_cmd_lap(int argc, char **argv) {
    static const char *const vals[] = {"road", "vehicle", "path", "jerk", "integrator", "step", "v-start", "o",
                                       "omega-rate", "geometry", "summary", "plot-dir", "plot-format", "units",
                                       "sectors", "report", "off-road", "set", NULL};
    static const char *const flags[] = {"help", "no-wdot", "cog-terms", "no-step-check", NULL};
    rbl_args a;
    rbl_error err;
    int done = rbl_cli_begin(argc, argv, vals, flags, help, &a, &err);
    if (done >= 0) return done;
    if ((done = rbl_cli_no_positional(&a, "lap")) >= 0) return done;
    /* every input and output registered, and the outputs checked, before any work */
    static const char *const io_in[] = {"road", "vehicle", "path", NULL}, *const io_out[] = {"o", "summary", "report", NULL}, *const io_dir[] = {"plot-dir", NULL};
    static const rbl_cli_files io_files = {io_in, io_out, io_dir, 0};
    int io = rbl_cli_io(&a, &io_files);
    if (io >= 0) return io;
    rbl_plot_options po = rbl_plot_options_default();
    const char *report = NULL;
    if (rbl_cli_plot_format(&a, "lap", &po.format) || rbl_cli_units(&a, "lap", &po.units) ||
        rbl_cli_report(&a, "lap", &report))
        return 2;
    rbl_sim_inputs in;
    rbl_sim_inputs_default(&in);
    in.road_path = rbl_args_get(&a, "road");
    in.vehicle_path = rbl_args_get(&a, "vehicle");
    const char *set[RBL_CLI_MAX];
    in.set_count = rbl_args_all(&a, "set", set, RBL_CLI_MAX);
    in.set = set;
    in.path_path = rbl_args_get(&a, "path");
    if (!in.road_path) return rbl_cli_usage("lap", "missing --road ROAD.csv");
    if (!in.vehicle_path) return rbl_cli_usage("lap", "missing --vehicle V.yaml");
    if (rbl_sim_parse_jerk(rbl_args_get(&a, "jerk"), &in.profile.jerk) != 0)
        return rbl_cli_usage("lap", "--jerk %s: expected none, long or full", rbl_args_get(&a, "jerk"));
    const char *integ = rbl_args_get(&a, "integrator");
    if (integ && strcmp(integ, "cvode") == 0) in.profile.integrator = RBL_INTEGRATOR_CVODE;
    else if (integ && strcmp(integ, "grid") == 0) in.profile.integrator = RBL_INTEGRATOR_GRID;
    else if (integ && strcmp(integ, "explicit") == 0) in.profile.integrator = RBL_INTEGRATOR_EXPLICIT;
    else if (integ) return rbl_cli_usage("lap", "--integrator %s: expected cvode, grid or explicit", integ);
    if (rbl_args_double(&a, "step", 1.0, 0.05, 20.0, &in.path.step, &err) ||
        rbl_args_double(&a, "v-start", -1.0, 0.0, 150.0, &in.profile.v_start, &err))
        return rbl_cli_fail(&err);
    if (!rbl_args_get(&a, "v-start")) in.profile.v_start = -1.0;
    in.path.wdot = !rbl_args_flag(&a, "no-wdot");
    in.cog_terms = rbl_args_flag(&a, "cog-terms");
    const char *geo = rbl_args_get(&a, "geometry");
    if (geo && strcmp(geo, "exact") == 0) in.path.geometry = RBL_GEOMETRY_EXACT;
    else if (geo && strcmp(geo, "paper") != 0)
        return rbl_cli_usage("lap", "--geometry %s: expected paper or exact", geo);
    if (in.path.geometry == RBL_GEOMETRY_EXACT && !in.path.wdot)
        return rbl_cli_usage("lap", "--no-wdot with --geometry exact: the exact form contains the ẇ term");
    const char *rate = rbl_args_get(&a, "omega-rate");
    if (rate && strcmp(rate, "nodes") == 0) in.path.omega_rate = RBL_OMEGA_RATE_NODES;
    else if (rate && strcmp(rate, "spline") != 0)
        return rbl_cli_usage("lap", "--omega-rate %s: expected spline or nodes", rate);
    const char *off = rbl_args_get(&a, "off-road");
    if (off && strcmp(off, "warn") == 0) in.off_road = RBL_SIM_OFF_ROAD_WARN;
    else if (off && strcmp(off, "error") != 0)
        return rbl_cli_usage("lap", "--off-road %s: expected error or warn", off);
    rbl_sim_run run;
    if (rbl_sim_load(&in, &run, &err)) return rbl_cli_fail(&err);
    double sectors[RBL_LAP_MAX_SECTORS];
    size_t nsec = 0;
    const char *sec = rbl_args_get(&a, "sectors");
    double length = rbl_road_length(run.road);
    if (sec && rbl_sim_parse_sectors(sec, length, sectors, RBL_LAP_MAX_SECTORS - 1, &nsec) != 0) {
        rbl_sim_free(&run);
        return rbl_cli_usage("lap", "--sectors %s: expected up to %d increasing distances D1,D2,... inside (0, %.0f m)",
                             sec, RBL_LAP_MAX_SECTORS - 1, length);
    }
    double t0 = rbl_seconds();
    const char *evaluator;
    rbl_status st = rbl_sim_run_lap(&run, "lap", stderr, &evaluator, &err);
    double dt = rbl_seconds() - t0;
    if (st) {
        rbl_sim_free(&run);
        return rbl_cli_fail(&err);
    }
    /* the station-spacing check (unless --no-step-check): the same line at half the spacing, for the summaries */
    if (!rbl_args_flag(&a, "no-step-check")) rbl_sim_step_check(&run, in.path_path);
    const rbl_lap *lap = rbl_profile_lap(run.profile);
    rbl_sim_print_summary(stdout, &run, lap, dt);
    int code = 0;
    const char *out = rbl_args_get(&a, "o");
    if (out && rbl_lap_write_channels(lap, run.path, out, &err)) code = rbl_cli_fail(&err);
    const char *sum = rbl_args_get(&a, "summary");
    if (!code && sum) {
        rbl_text t;
        rbl_text_init(&t);
        rbl_json_begin(&t);
        rbl_sim_summary_json(&t, &run, lap);
        rbl_json_number(&t, "run_seconds", dt);
        rbl_json_string(&t, "lap_time_evaluator", evaluator);
        rbl_json_end(&t);
        if (rbl_text_write(&t, sum, &err)) code = rbl_cli_fail(&err);
        rbl_text_free(&t);
    }
    const char *pdir = rbl_args_get(&a, "plot-dir");
    if (!code && pdir && rbl_sim_plots(&run, lap, pdir, "lap", &po, sectors, nsec, &err)) code = rbl_cli_fail(&err);
    if (!code && report) {
        rbl_table t;
        rbl_sim_summary_table(&run, lap, po.units, &t);
        if (rbl_sim_report(report, "ribbonlap lap", &run, lap, &t, NULL, &po, sectors, nsec, &err)) code = rbl_cli_fail(&err);
    }
    rbl_sim_free(&run);
    return code;
}
