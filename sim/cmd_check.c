/* ribbonlap check: the boundary check alone on any path. */
#include <stdio.h>
#include <string.h>

#include "rbl_cli.h"
#include "rbl_fcl.h"
#include "rbl_sim.h"

static const char *const help =
    "usage: ribbonlap check --road ROAD.csv --path PATH.csv --vehicle V.yaml [--jerk none|long|full] [--step M]\n"
    "                       [--summary CHECK.json]\n\n"
    "Check a path (ribbonlap's s_m,n_m or TUM's s_opt,n_opt) against the track boundaries with FCL: the edges as\n"
    "walls, the vehicle body as a box leaned by its lean angle at every station and swept between stations.\n"
    "Prints the minimum clearance and every interval where the body touches or crosses an edge; exits 3 when\n"
    "there is any. The lean comes from the lap at --jerk (default none; give the Level a line was optimised at to\n"
    "reproduce the clearance 'optimize' reported).\n";

int rbl_cmd_check(int argc, char **argv) {
    static const char *const vals[] = {"road", "path", "vehicle", "summary", "step", "jerk", NULL};
    static const char *const flags[] = {"help", NULL};
    rbl_args a;
    rbl_error err;
    int done = rbl_cli_begin(argc, argv, vals, flags, help, &a, &err);
    if (done >= 0) return done;
    if ((done = rbl_cli_no_positional(&a, "check")) >= 0) return done;
    /* every input and output registered, and the outputs checked, before any work */
    static const char *const io_in[] = {"road", "vehicle", "path", NULL}, *const io_out[] = {"summary", NULL}, *const io_dir[] = {NULL};
    static const rbl_cli_files io_files = {io_in, io_out, io_dir, 0};
    int io = rbl_cli_io(&a, &io_files);
    if (io >= 0) return io;
    rbl_sim_inputs in;
    rbl_sim_inputs_default(&in);
    in.road_path = rbl_args_get(&a, "road");
    in.vehicle_path = rbl_args_get(&a, "vehicle");
    in.path_path = rbl_args_get(&a, "path");
    in.off_road = RBL_SIM_OFF_ROAD_ALLOW; /* the check reports where the path leaves the road itself */
    if (!in.road_path || !in.vehicle_path || !in.path_path)
        return rbl_cli_usage("check", "needs --road, --path and --vehicle");
    if (rbl_args_double(&a, "step", 1.0, 0.1, 10.0, &in.path.step, &err)) return rbl_cli_fail(&err);
    if (rbl_sim_parse_jerk(rbl_args_get(&a, "jerk"), &in.profile.jerk) != 0)
        return rbl_cli_usage("check", "--jerk %s: expected none, long or full", rbl_args_get(&a, "jerk"));
    rbl_sim_run run;
    if (rbl_sim_load(&in, &run, &err)) return rbl_cli_fail(&err);
    const rbl_lap *lap = NULL;
    const char *evaluator;
    /* a lap that fails numerically leaves the geometric check (no lean); a vehicle that cannot lap is an error */
    rbl_status lst = rbl_sim_run_lap(&run, "check", stderr, &evaluator, &err);
    if (lst == RBL_OK) lap = rbl_profile_lap(run.profile);
    if (lst == RBL_ERR_INFEASIBLE) {
        rbl_sim_free(&run);
        return rbl_cli_fail(&err);
    }
    rbl_boundary_report br;
    if (rbl_boundary_check(run.road, run.path, lap, run.vehicle, &br, &err)) {
        rbl_sim_free(&run);
        return rbl_cli_fail(&err);
    }
    printf("checked %zu stations in %.3f s: min clearance %.3f m at s = %.1f m, %zu interval(s) touching or crossing\n",
           br.stations, br.seconds, br.min_clearance, br.s_min_clearance, br.interval_count);
    for (size_t k = 0; k < br.interval_count; ++k)
        printf("  s = %.1f .. %.1f m  %s edge  %s\n", br.intervals[k].s_start, br.intervals[k].s_end,
               br.intervals[k].side > 0 ? "right" : "left", br.intervals[k].crossed ? "crossed" : "touching");
    int code = br.interval_count ? 3 : 0;
    const char *sum = rbl_args_get(&a, "summary");
    if (sum) {
        rbl_text t;
        rbl_text_init(&t);
        rbl_json_begin(&t);
        rbl_json_number(&t, "min_clearance_m", br.min_clearance);
        rbl_json_number(&t, "s_min_clearance_m", br.s_min_clearance);
        rbl_json_int(&t, "boundary_violations", (long)br.interval_count);
        rbl_text_printf(&t, ",\n  \"intervals\": [");
        for (size_t k = 0; k < br.interval_count; ++k)
            rbl_text_printf(&t, "%s{\"s_start_m\": %.2f, \"s_end_m\": %.2f, \"side\": \"%s\", \"crossed\": %s}", k ? ", " : "",
                            br.intervals[k].s_start, br.intervals[k].s_end, br.intervals[k].side > 0 ? "right" : "left",
                            br.intervals[k].crossed ? "true" : "false");
        rbl_text_printf(&t, "]");
        rbl_json_end(&t);
        if (rbl_text_write(&t, sum, &err)) code = rbl_cli_fail(&err);
        rbl_text_free(&t);
    }
    rbl_sim_free(&run);
    return code;
}
