/* A downstream C11 program, built against the installed library (tests/install_check.sh: with CMake's
 * find_package(ribbonlap) and with pkg-config): the bundled Mugello edges become a ribbon, and the
 * Supersport runs a Level-1 lap on its centreline, through <ribbonlap/ribbonlap.h> only.
 * usage: lap_c LEFT.kml RIGHT.kml VEHICLE.yaml */
#include <stdio.h>
#include <string.h>

#include <ribbonlap/ribbonlap.h>

/* Print the library's one-line error and return its exit code (2 bad input, 1 internal). */
static int fail(const char *stage, const ribbonlap_error *err) {
    fprintf(stderr, "lap_c: %s: %s\n", stage, err->message);
    return err->exit_code;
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
    ribbonlap_error err;

    /* road: WGS84 edges -> ENU about the start line -> fitted ribbon */
    const char *edge_files[2] = {argv[1], argv[2]};
    ribbonlap_road *road = NULL;
    if (ribbonlap_road_build(edge_files, 2, NULL, &road, &err)) return fail("road", &err);

    /* vehicle: the YAML definition, compiled once */
    ribbonlap_vehicle *vehicle = NULL;
    if (ribbonlap_vehicle_load(argv[3], NULL, 0, &vehicle, &err)) {
        ribbonlap_road_destroy(road);
        return fail("vehicle", &err);
    }

    /* the envelope at one state: straight-line braking at 20 m/s on flat ground */
    ribbonlap_envelope_point b;
    ribbonlap_envelope_query(vehicle, 20.0, 9.81, 0.0, &b);
    printf("envelope: ax_min at 20 m/s %.4f g (%s)\n", b.ax_min / 9.81, b.limit_min);

    /* a Level-1 lap on the centreline */
    ribbonlap_lap_options options = ribbonlap_lap_options_default();
    options.jerk = RIBBONLAP_JERK_LONG;
    ribbonlap_result *lap = NULL;
    int code = 0;
    if (ribbonlap_lap(road, vehicle, NULL, &options, &lap, &err)) {
        code = fail("lap", &err);
    } else {
        /* the driven distance of one lap from the summary (the channel ends a station before the line) */
        double distance = 0.0;
        const char *at = strstr(ribbonlap_result_summary_json(lap), "\"distance_m\": ");
        if (at) sscanf(at + 14, "%lf", &distance);
        const double *v = ribbonlap_result_channel_by_name(lap, "v_mps");
        size_t N = ribbonlap_result_station_count(lap);
        double vmin = v[0], vmax = v[0];
        for (size_t i = 1; i < N; ++i) {
            vmin = v[i] < vmin ? v[i] : vmin;
            vmax = v[i] > vmax ? v[i] : vmax;
        }
        printf("lap: Level 1, centreline, %zu stations, %.3f m, %.9f s, v %.3f..%.3f m/s\n", N, distance,
               ribbonlap_result_lap_time(lap), vmin, vmax);
    }
    /* the result is independent of the road and vehicle: any order of destruction */
    ribbonlap_road_destroy(road);
    ribbonlap_vehicle_destroy(vehicle);
    ribbonlap_result_destroy(lap);
    return code;
}
