// A downstream C++17 program, built against the installed library (tests/install_check.sh: with CMake's
// find_package(ribbonlap) and with pkg-config): the same lap as lap.c, with the C handles owned by
// std::unique_ptr and the library's errors turned into exceptions, as a C++ caller would wrap them.
// usage: lap_cpp LEFT.kml RIGHT.kml VEHICLE.yaml
#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <iterator>
#include <memory>
#include <stdexcept>
#include <string>

#include <ribbonlap/ribbonlap.h>

namespace {

// Each handle with its destroy function.
struct road_deleter {
    void operator()(rbl_road *r) const { rbl_road_destroy(r); }
};
struct vehicle_deleter {
    void operator()(rbl_vehicle *v) const { rbl_vehicle_destroy(v); }
};
struct path_deleter {
    void operator()(rbl_path *p) const { rbl_path_destroy(p); }
};
struct profile_deleter {
    void operator()(rbl_profile *p) const { rbl_profile_destroy(p); }
};
using road_ptr = std::unique_ptr<rbl_road, road_deleter>;
using vehicle_ptr = std::unique_ptr<rbl_vehicle, vehicle_deleter>;
using path_ptr = std::unique_ptr<rbl_path, path_deleter>;
using profile_ptr = std::unique_ptr<rbl_profile, profile_deleter>;

// A failed call as an exception carrying the library's one-line message and exit code.
struct ribbonlap_error : std::runtime_error {
    int exit_code;
    ribbonlap_error(const std::string &stage, const rbl_error &err)
        : std::runtime_error(stage + ": " + format(err)), exit_code(rbl_status_exit_code(err.status)) {}
    static std::string format(const rbl_error &err) {
        char line[1400];
        rbl_error_format(&err, line, sizeof line);
        return line;
    }
};

void check(rbl_status st, const char *stage, const rbl_error &err) {
    if (st != RBL_OK) throw ribbonlap_error(stage, err);
}

road_ptr build_road(const char *left, const char *right) {
    rbl_error err;
    rbl_error_clear(&err);
    const char *files[2] = {left, right};
    rbl_input_options input = rbl_input_options_default();
    rbl_edges edges;
    check(rbl_edges_read(files, 2, &input, &edges, &err), "edges", err);
    rbl_road_build_options options = rbl_road_build_options_default();
    rbl_road_build_report report;
    rbl_road *road = nullptr;
    rbl_status st = rbl_road_build(&edges, &options, &road, &report, &err);
    rbl_edges_free(&edges);
    check(st, "road", err);
    return road_ptr(road);
}

vehicle_ptr load_vehicle(const char *file) {
    rbl_error err;
    rbl_error_clear(&err);
    rbl_vehicle_def def;
    check(rbl_vehicle_def_load(file, &def, &err), "vehicle", err);
    vehicle_ptr vehicle(rbl_vehicle_create(&def));
    rbl_vehicle_def_free(&def);
    if (!vehicle) throw std::bad_alloc();
    return vehicle;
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

        // the centreline path, and a Level-1 lap on it
        rbl_error err;
        rbl_error_clear(&err);
        rbl_path_options path_options = rbl_path_options_default();
        rbl_path *raw_path = nullptr;
        check(rbl_path_create(road.get(), nullptr, nullptr, 0, &path_options, &raw_path, &err), "path", err);
        path_ptr path(raw_path);
        rbl_profile_options profile_options = rbl_profile_options_default();
        profile_options.jerk = RBL_JERK_LONG;
        profile_ptr profile(rbl_profile_create(path.get(), vehicle.get(), &profile_options));
        if (!profile) throw std::bad_alloc();
        check(rbl_profile_run(profile.get(), &err), "lap", err);

        // the channels are plain arrays owned by the profile: read them with the standard algorithms
        const rbl_lap *lap = rbl_profile_lap(profile.get());
        std::printf("lap: Level 1, centreline, %zu stations, %.3f m, %.9f s, v %.3f..%.3f m/s\n", lap->count,
                    lap->distance, lap->lap_time, lap->v_min, lap->v_max);
        const double *v = lap->v;
        const auto slowest = static_cast<std::size_t>(std::distance(v, std::min_element(v, v + lap->count)));
        const rbl_path_stations *stations = rbl_path_get(path.get());
        std::printf("slowest: %.3f m/s at s = %.1f m (%s)\n", v[slowest], stations->s[slowest],
                    rbl_limit_name(static_cast<rbl_limit>(lap->limit[slowest])));
        // the optimiser's options, whose defaults a C++ program could not link before extern "C" was added
        rbl_optimize_options optimize = rbl_optimize_options_default();
        std::printf("optimiser defaults: knots every %.0f m, tolerance %g\n", optimize.knot_spacing,
                    optimize.tolerance);
    } catch (const ribbonlap_error &e) {
        std::fprintf(stderr, "lap_cpp: %s\n", e.what());
        return e.exit_code;
    } catch (const std::exception &e) {
        std::fprintf(stderr, "lap_cpp: %s\n", e.what());
        return 1;
    }
    return 0;
}
