/* ribbonlap bench: the timings the issues ask for, on the bundled data, as a table. Release builds only
 * give meaningful numbers; nothing here is asserted. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "rbl_cli.h"
#include "rbl_fcl.h"
#include "rbl_optimize.h"
#include "rbl_road_build.h"
#include "rbl_road_input.h"
#include "rbl_sim.h"

#ifndef RBL_EXAMPLES_DIR
#define RBL_EXAMPLES_DIR "examples"
#endif

static const char *const help =
    "usage: ribbonlap bench [--examples DIR] [--optimize] [--sweep] [--repeat N]\n\n"
    "Times, on the bundled Mugello KML edges and the Supersport bike: the road build (2 m grid), one envelope\n"
    "bounds evaluation, the default polar table, one lap per Level at 1 m stations with each integrator (the\n"
    "station grid, and CVODE with its step and event counts), the FCL boundary check,\n"
    "and with --optimize the racing-line optimisation at Levels 0 and 1 to convergence (and on TUM's Bathurst ribbon\n"
    "with the AV-21 table at Level 0, when ../shared is next to the examples). --sweep instead times a sweep of\n"
    "400 Level-1 cases (a vehicle each) on 1 and on 2 workers, interleaved: laps per second per core on a 4 km\n"
    "lap and the speed-up, with the load average around the runs.\n";

/* The optimiser on TUM's Bathurst ribbon with the AV-21 table at Level 0 from the default start (their
 * margin, 1.465 m), when ../shared is next to the examples; 0, or 1 after an error. */
static int bench_bathurst(const char *ex) {
    char road_p[1100], veh_p[1100];
    snprintf(road_p, sizeof road_p, "%s/../../shared/data/tumrt-sampling-3d/track_data_smoothed/mpcb_3d_smoothed.csv",
             ex);
    snprintf(veh_p, sizeof veh_p, "%s/vehicles/av21_ggg.yaml", ex);
    if (access(road_p, R_OK) != 0) {
        printf("%-44s %12s  ../shared not found next to %s\n", "optimisation Level 0, Bathurst (AV-21)", "skipped", ex);
        return 0;
    }
    rbl_error err;
    rbl_road *road = NULL;
    rbl_vehicle_def def;
    if (rbl_road_read(road_p, -1, &road, &err) || rbl_vehicle_def_load(veh_p, &def, &err)) {
        rbl_road_destroy(road);
        return rbl_cli_fail(&err);
    }
    rbl_vehicle *veh = rbl_vehicle_create(&def);
    rbl_vehicle_def_free(&def);
    rbl_path *path = NULL;
    rbl_path_options po = rbl_path_options_default();
    int code = 0;
    if (!veh || rbl_path_create(road, NULL, NULL, 0, &po, &path, &err)) {
        code = rbl_cli_fail(&err);
    } else {
        rbl_optimize_options o = rbl_optimize_options_default();
        rbl_optimize_result r;
        if (rbl_optimize(road, veh, path, NULL, &o, NULL, &r, &err)) {
            code = rbl_cli_fail(&err);
        } else {
            printf("%-44s %10.2f s  %d iterations, %ld laps + %ld local + %ld adjoint, %.3f s (grid; minimum curvature "
                   "%.3f s), %s\n",
                   "optimisation Level 0, Bathurst (AV-21)", r.seconds, r.iterations, r.laps_evaluated,
                   r.local_evaluations, r.adjoint_gradients, r.lap_time, r.mincurv_lap_time, r.stop_reason);
        }
    }
    rbl_path_destroy(path);
    rbl_vehicle_destroy(veh);
    rbl_road_destroy(road);
    return code;
}

int rbl_cmd_bench(int argc, char **argv) {
    static const char *const vals[] = {"examples", "repeat", NULL};
    static const char *const flags[] = {"help", "optimize", "sweep", NULL};
    rbl_args a;
    rbl_error err;
    int done = rbl_cli_begin(argc, argv, vals, flags, help, &a, &err);
    if (done >= 0) return done;
    if ((done = rbl_cli_no_positional(&a, "bench")) >= 0) return done;
    const char *ex = rbl_args_get(&a, "examples");
    if (!ex) ex = RBL_EXAMPLES_DIR;
    double rep_d;
    if (rbl_args_double(&a, "repeat", 5, 1, 1000, &rep_d, &err)) return rbl_cli_fail(&err);
    int rep = (int)rep_d;
    if (rbl_args_flag(&a, "sweep")) return rbl_bench_sweep(ex, rep < 3 ? rep : 3);
    char left[1024], right[1024], veh_path[1024];
    snprintf(left, sizeof left, "%s/data/mugello/mugello_left_3d.kml", ex);
    snprintf(right, sizeof right, "%s/data/mugello/mugello_right_3d.kml", ex);
    snprintf(veh_path, sizeof veh_path, "%s/vehicles/supersport.yaml", ex);
    printf("%-44s %12s  %s\n", "benchmark", "time", "notes");
    /* road build */
    const char *paths[2] = {left, right};
    rbl_edges edges;
    if (rbl_edges_read(paths, 2, NULL, &edges, &err)) return rbl_cli_fail(&err);
    rbl_road_build_options bo = rbl_road_build_options_default();
    rbl_road *road = NULL;
    rbl_road_build_report br;
    double best = INFINITY;
    for (int r = 0; r < rep; ++r) {
        rbl_road_destroy(road);
        road = NULL;
        double t0 = rbl_seconds();
        if (rbl_road_build(&edges, &bo, &road, &br, &err)) return rbl_cli_fail(&err);
        best = fmin(best, rbl_seconds() - t0);
    }
    printf("%-44s %10.3f s  %zu + %zu edge points, %zu nodes, %.0f m, %d iterations\n", "road build (Mugello KML, 2 m grid)",
           best, edges.left_count, edges.right_count, br.node_count, br.length, br.iterations);
    rbl_edges_free(&edges);
    /* envelope */
    rbl_vehicle_def def;
    if (rbl_vehicle_def_load(veh_path, &def, &err)) return rbl_cli_fail(&err);
    rbl_vehicle *veh = rbl_vehicle_create(&def);
    rbl_vehicle_def_free(&def);
    {
        const long n = 5000000;
        double acc = 0.0, t0 = rbl_seconds();
        rbl_bounds b;
        for (long i = 0; i < n; ++i) {
            rbl_vehicle_bounds(veh, 10.0 + (double)(i % 600) * 0.1, 9.81 * (0.6 + 0.001 * (double)(i % 800)),
                               (double)(i % 100) * 0.1, &b);
            acc += b.ax_max;
        }
        double dt = rbl_seconds() - t0;
        printf("%-44s %10.1f ns  average over %ld queries (checksum %.3g)\n", "envelope bounds, one evaluation", 1e9 * dt / (double)n, n, acc);
        size_t nv = 35, ng = 37, na = 361;
        double *alpha = malloc(na * sizeof *alpha), *rho = malloc(na * sizeof *rho);
        for (size_t k = 0; k < na; ++k) alpha[k] = -3.14159265358979 + 6.28318530717959 * (double)k / (double)(na - 1);
        t0 = rbl_seconds();
        for (size_t iv = 0; iv < nv; ++iv)
            for (size_t ig = 0; ig < ng; ++ig) rbl_vehicle_polar(veh, 5.0 + 2.5 * (double)iv, (0.2 + 0.05 * (double)ig) * 9.81, alpha, na, rho);
        printf("%-44s %10.3f s  %zu x %zu x %zu rays (no file output)\n", "default polar table", rbl_seconds() - t0, nv, ng, na);
        free(alpha);
        free(rho);
    }
    /* laps */
    rbl_path *path = NULL;
    rbl_path_options po = rbl_path_options_default();
    if (rbl_path_create(road, NULL, NULL, 0, &po, &path, &err)) return rbl_cli_fail(&err);
    const rbl_path_stations *st = rbl_path_get(path);
    static const char *const names[6] = {"lap Level 0 (grid), centreline, 1 m",  "lap Level 1 (grid), centreline, 1 m",
                                         "lap Level 2 (grid), centreline, 1 m",  "lap Level 0 (CVODE), centreline, 1 m",
                                         "lap Level 1 (CVODE), centreline, 1 m", "lap Level 2 (CVODE), centreline, 1 m"};
    for (int c = 0; c < 6; ++c) {
        rbl_profile_options o = rbl_profile_options_default();
        o.integrator = c >= 3 ? RBL_INTEGRATOR_CVODE : RBL_INTEGRATOR_GRID;
        o.jerk = (rbl_jerk_level)(c % 3);
        rbl_profile *prof = rbl_profile_create(path, veh, &o);
        best = INFINITY;
        for (int r = 0; r < rep; ++r) {
            double t0 = rbl_seconds();
            if (rbl_profile_run(prof, &err)) return rbl_cli_fail(&err);
            best = fmin(best, rbl_seconds() - t0);
        }
        const rbl_lap *lap = rbl_profile_lap(prof);
        printf("%-44s %10.2f ms  %.3f s lap, %zu stations (%.2f ms per 4 km)", names[c], 1e3 * best, lap->lap_time,
               st->count, 1e3 * best * 4000.0 / st->length);
        if (c >= 3) printf(", %ld steps, %ld rhs, %ld events", lap->cvode_steps, lap->cvode_rhs, lap->cvode_roots);
        printf("\n");
        rbl_profile_destroy(prof);
    }
    /* boundary check */
    {
        rbl_profile *prof = rbl_profile_create(path, veh, NULL);
        rbl_profile_run(prof, &err);
        rbl_boundary_report b;
        double t0 = rbl_seconds();
        if (rbl_boundary_check(road, path, rbl_profile_lap(prof), veh, &b, &err)) return rbl_cli_fail(&err);
        printf("%-44s %10.3f s  %zu stations, min clearance %.2f m\n", "FCL boundary check, centreline", rbl_seconds() - t0,
               b.stations, b.min_clearance);
        rbl_profile_destroy(prof);
    }
    /* the optimiser to convergence at Levels 0 and 1, from the minimum-curvature start */
    for (int level = 0; level <= 1 && rbl_args_flag(&a, "optimize"); ++level) {
        rbl_optimize_options o = rbl_optimize_options_default();
        o.jerk = level ? RBL_JERK_LONG : RBL_JERK_NONE;
        rbl_optimize_result r;
        if (rbl_optimize(road, veh, path, NULL, &o, NULL, &r, &err)) return rbl_cli_fail(&err);
        printf("%-44s %10.2f s  %d iterations, %ld laps + %ld local + %ld adjoint, %.3f s (centreline %.3f s), %s\n",
               level ? "optimisation Level 1, Mugello" : "optimisation Level 0, Mugello", r.seconds, r.iterations,
               r.laps_evaluated, r.local_evaluations, r.adjoint_gradients, r.lap_time, r.centreline_lap_time,
               r.stop_reason);
    }
    if (rbl_args_flag(&a, "optimize") && bench_bathurst(ex)) return 1;
    rbl_path_destroy(path);
    rbl_vehicle_destroy(veh);
    rbl_road_destroy(road);
    return 0;
}
