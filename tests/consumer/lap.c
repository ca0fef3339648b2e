/* A downstream C11 program, built against the installed library (tests/install_check.sh: with CMake's
 * find_package(ribbonlap) and with pkg-config): the bundled Mugello edges become a ribbon, and the
 * Supersport runs a Level-1 lap on its centreline, through the public API only.
 * usage: lap_c LEFT.kml RIGHT.kml VEHICLE.yaml */
#include <stdio.h>

#include <ribbonlap/ribbonlap.h>

/* Print the library's one-line error and return its exit code (2 bad input, 1 internal). */
static int fail(const char *stage, const rbl_error *err) {
    char line[1400];
    rbl_error_format(err, line, sizeof line);
    fprintf(stderr, "lap_c: %s: %s\n", stage, line);
    return rbl_status_exit_code(err->status);
}

int main(int argc, char **argv) {
    if (argc != 4) {
        fprintf(stderr, "usage: %s LEFT.kml RIGHT.kml VEHICLE.yaml\n", argv[0]);
        return 2;
    }
    /* the headers compiled against and the library loaded must be the same release */
    printf("ribbonlap %s (headers %s)\n", rbl_version(), RBL_VERSION_STRING);
    if (rbl_version_number() != RBL_VERSION_NUMBER) {
        fprintf(stderr, "lap_c: library %d, headers %d\n", rbl_version_number(), RBL_VERSION_NUMBER);
        return 1;
    }
    rbl_error err;
    rbl_error_clear(&err);

    /* road: WGS84 edges -> ENU about the start line -> fitted ribbon */
    const char *edge_files[2] = {argv[1], argv[2]};
    rbl_input_options input = rbl_input_options_default();
    rbl_edges edges;
    if (rbl_edges_read(edge_files, 2, &input, &edges, &err)) return fail("edges", &err);
    rbl_road_build_options build = rbl_road_build_options_default();
    rbl_road_build_report report;
    rbl_road *road = NULL;
    rbl_status st = rbl_road_build(&edges, &build, &road, &report, &err);
    rbl_edges_free(&edges);
    if (st) return fail("road", &err);

    /* vehicle: the YAML definition, compiled once */
    rbl_vehicle_def def;
    if (rbl_vehicle_def_load(argv[3], &def, &err)) {
        rbl_road_destroy(road);
        return fail("vehicle", &err);
    }
    rbl_vehicle *vehicle = rbl_vehicle_create(&def);
    rbl_vehicle_def_free(&def);
    if (!vehicle) {
        rbl_road_destroy(road);
        fprintf(stderr, "lap_c: out of memory\n");
        return 1;
    }

    /* the envelope at one state: straight-line braking at 20 m/s on flat ground */
    rbl_bounds b;
    rbl_vehicle_bounds(vehicle, 20.0, 9.81, 0.0, &b);
    printf("envelope: ax_min at 20 m/s %.4f g (%s)\n", b.ax_min / 9.81, rbl_limit_name(b.limit_min));

    /* the centreline path and a Level-1 lap on it */
    rbl_path_options path_options = rbl_path_options_default();
    rbl_path *path = NULL;
    st = rbl_path_create(road, NULL, NULL, 0, &path_options, &path, &err);
    rbl_profile_options profile_options = rbl_profile_options_default();
    profile_options.jerk = RBL_JERK_LONG;
    rbl_profile *profile = st ? NULL : rbl_profile_create(path, vehicle, &profile_options);
    if (!st && !profile) st = rbl_error_set(&err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    if (!st) st = rbl_profile_run(profile, &err);
    int code = 0;
    if (st) {
        code = fail("lap", &err);
    } else {
        const rbl_lap *lap = rbl_profile_lap(profile);
        printf("lap: Level 1, centreline, %zu stations, %.3f m, %.9f s, v %.3f..%.3f m/s\n", lap->count,
               lap->distance, lap->lap_time, lap->v_min, lap->v_max);
    }
    rbl_profile_destroy(profile);
    rbl_path_destroy(path);
    rbl_vehicle_destroy(vehicle);
    rbl_road_destroy(road);
    return code;
}
