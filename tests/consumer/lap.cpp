// A downstream C++17 program, built against the installed library (tests/install_check.sh: with CMake's
// find_package(ribbonlap) and with pkg-config): the same lap as lap.c, with the C handles owned by
// std::unique_ptr and the library's errors turned into exceptions, as a C++ caller would wrap them.
// usage: lap_cpp LEFT.kml RIGHT.kml VEHICLE.yaml
#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <memory>
#include <stdexcept>
#include <string>

#include <ribbonlap/ribbonlap.h>

namespace {

// Each handle with its destroy function.
struct road_deleter {
    void operator()(ribbonlap_road *r) const { ribbonlap_road_destroy(r); }
};
struct vehicle_deleter {
    void operator()(ribbonlap_vehicle *v) const { ribbonlap_vehicle_destroy(v); }
};
struct result_deleter {
    void operator()(ribbonlap_result *r) const { ribbonlap_result_destroy(r); }
};
using road_ptr = std::unique_ptr<ribbonlap_road, road_deleter>;
using vehicle_ptr = std::unique_ptr<ribbonlap_vehicle, vehicle_deleter>;
using result_ptr = std::unique_ptr<ribbonlap_result, result_deleter>;

// A failed call as an exception carrying the library's one-line message and exit code.
struct ribbonlap_exception : std::runtime_error {
    int exit_code;
    ribbonlap_exception(const std::string &stage, const ribbonlap_error &err)
        : std::runtime_error(stage + ": " + err.message), exit_code(err.exit_code) {}
};

void check(ribbonlap_status st, const char *stage, const ribbonlap_error &err) {
    if (st != RIBBONLAP_OK) throw ribbonlap_exception(stage, err);
}

road_ptr build_road(const char *left, const char *right) {
    ribbonlap_error err;
    const char *files[2] = {left, right};
    ribbonlap_road *road = nullptr;
    check(ribbonlap_road_build(files, 2, nullptr, &road, &err), "road", err);
    return road_ptr(road);
}

vehicle_ptr load_vehicle(const char *file) {
    ribbonlap_error err;
    ribbonlap_vehicle *vehicle = nullptr;
    check(ribbonlap_vehicle_load(file, nullptr, 0, &vehicle, &err), "vehicle", err);
    return vehicle_ptr(vehicle);
}

} // namespace

int main(int argc, char **argv) {
    if (argc != 4) {
        std::fprintf(stderr, "usage: %s LEFT.kml RIGHT.kml VEHICLE.yaml\n", argv[0]);
        return 2;
    }
    std::printf("ribbonlap %s (headers %s)\n", rbl_version(), RBL_VERSION_STRING);
    if (rbl_version_number() != RBL_VERSION_NUMBER) {
        std::fprintf(stderr, "lap_cpp: library %d, headers %d\n", rbl_version_number(), RBL_VERSION_NUMBER);
        return 1;
    }
    try {
        road_ptr road = build_road(argv[1], argv[2]);
        vehicle_ptr vehicle = load_vehicle(argv[3]);

        // a Level-1 lap on the centreline
        ribbonlap_error err;
        ribbonlap_lap_options options = ribbonlap_lap_options_default();
        options.jerk = RIBBONLAP_JERK_LONG;
        ribbonlap_result *raw = nullptr;
        check(ribbonlap_lap(road.get(), vehicle.get(), nullptr, &options, &raw, &err), "lap", err);
        result_ptr lap(raw);

        // the channels are plain arrays owned by the result: read them with the standard algorithms
        const std::size_t N = ribbonlap_result_station_count(lap.get());
        const double *v = ribbonlap_result_channel_by_name(lap.get(), "v_mps");
        const double *s = ribbonlap_result_channel_by_name(lap.get(), "s_m");
        const auto [lo, hi] = std::minmax_element(v, v + N);
        double distance = 0.0;
        const char *at = std::strstr(ribbonlap_result_summary_json(lap.get()), "\"distance_m\": ");
        if (at) distance = std::strtod(at + 14, nullptr);
        std::printf("lap: Level 1, centreline, %zu stations, %.3f m, %.9f s, v %.3f..%.3f m/s\n", N, distance,
                    ribbonlap_result_lap_time(lap.get()), *lo, *hi);
        const auto slowest = static_cast<std::size_t>(std::distance(v, lo));
        std::printf("slowest: %.3f m/s at s = %.1f m\n", v[slowest], s[slowest]);
        ribbonlap_optimize_options optimize = ribbonlap_optimize_options_default();
        std::printf("optimiser defaults: knots every %.0f m, tolerance %g\n", optimize.knot_spacing,
                    optimize.tolerance);
    } catch (const ribbonlap_exception &e) {
        std::fprintf(stderr, "lap_cpp: %s\n", e.what());
        return e.exit_code;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "lap_cpp: %s\n", e.what());
        return 1;
    }
    return 0;
}
