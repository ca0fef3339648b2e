/* The public API <ribbonlap/ribbonlap.h> through the shared library, against the CLI and against geometry:
 * a flat counter-clockwise ring of radius R (a left-hand bend all the way), where a path at n > 0 (left, in
 * the file convention) lies inside, on radius R - n, and the lateral channels are positive. */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include <ribbonlap/ribbonlap.h>

#define TEST_PI 3.14159265358979323846
#define RING_R 100.0
#define HALF_W 5.0
static const char *const vehicle_file = RBL_SOURCE_DIR "/examples/vehicles/supersport.yaml";

/* A ribbon CSV of the ring, counter-clockwise from (R, 0), in the file's ENU columns. */
static void write_ring(const char *file) {
    FILE *f = fopen(file, "w");
    assert_non_null(f);
    fprintf(f, "s_m,x_m,y_m,z_m,theta_rad,mu_rad,phi_rad,w_tr_right_m,w_tr_left_m\n");
    const int n = 400;
    double L = 2.0 * TEST_PI * RING_R;
    for (int i = 0; i < n; ++i) {
        double s = L * i / n, a = s / RING_R;
        fprintf(f, "%.9f,%.9f,%.9f,0,%.12f,0,0,%.1f,%.1f\n", s, RING_R * cos(a), RING_R * sin(a), a + TEST_PI / 2, -HALF_W,
                HALF_W);
    }
    fclose(f);
}

/* A path file s_m,n_m at constant n (file sign). */
static void write_path(const char *file, double n) {
    FILE *f = fopen(file, "w");
    assert_non_null(f);
    fprintf(f, "s_m,n_m\n");
    for (int i = 0; i < 64; ++i) fprintf(f, "%.9f,%.6f\n", 2.0 * TEST_PI * RING_R * i / 64, n);
    fclose(f);
}

/* A number of a JSON object by key ("key": value), NAN when absent. */
static double json_number(const char *json, const char *key) {
    char pat[80];
    snprintf(pat, sizeof pat, "\"%s\": ", key);
    const char *at = strstr(json, pat);
    return at ? strtod(at + strlen(pat), NULL) : NAN;
}

/* The CLI's lap time on road with the given extra arguments (its --summary), and its exit code. */
static double cli_lap(const char *road, const char *args, int *code) {
    char cmd[2048], sum[512], buf[8192];
    snprintf(sum, sizeof sum, "%s/api_cli.json", RBL_TEST_TMP);
    remove(sum);
    snprintf(cmd, sizeof cmd, "%s lap --road %s --vehicle %s %s --summary %s > /dev/null 2> %s/api_cli.err", RBL_CLI,
             road, vehicle_file, args, sum, RBL_TEST_TMP);
    int rc = system(cmd);
    *code = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
    FILE *f = fopen(sum, "r");
    if (!f) return NAN;
    size_t k = fread(buf, 1, sizeof buf - 1, f);
    buf[k] = '\0';
    fclose(f);
    return json_number(buf, "lap_time_s");
}

typedef struct fixture {
    char road_file[512];
    ribbonlap_road *road;
    ribbonlap_vehicle *vehicle;
} fixture;

static int setup(void **state) {
    fixture *f = calloc(1, sizeof *f);
    snprintf(f->road_file, sizeof f->road_file, "%s/api_ring.csv", RBL_TEST_TMP);
    write_ring(f->road_file);
    ribbonlap_error e;
    if (ribbonlap_road_read(f->road_file, &f->road, &e) || ribbonlap_vehicle_load(vehicle_file, NULL, 0, &f->vehicle, &e)) {
        fprintf(stderr, "setup: %s\n", e.message);
        return -1;
    }
    *state = f;
    return 0;
}

static int teardown(void **state) {
    fixture *f = *state;
    ribbonlap_road_destroy(f->road);
    ribbonlap_vehicle_destroy(f->vehicle);
    free(f);
    return 0;
}

static void test_version(void **state) {
    (void)state;
    assert_string_equal(rbl_version(), RBL_VERSION_STRING);
    assert_int_equal(rbl_version_number(), RBL_VERSION_NUMBER);
    assert_string_equal(ribbonlap_status_name(RIBBONLAP_ERR_GEOMETRY), "RIBBONLAP_ERR_GEOMETRY");
}

/* The road in the file conventions: ENU positions on the ring, heading CCW from east, the read-back widths. */
static void test_road(void **state) {
    fixture *f = *state;
    assert_true(ribbonlap_road_closed(f->road));
    assert_float_equal(ribbonlap_road_length(f->road), 2.0 * TEST_PI * RING_R, 0.05);
    double s[2] = {0.0, 0.25 * 2.0 * TEST_PI * RING_R};
    ribbonlap_road_sample p[2];
    ribbonlap_road_eval(f->road, s, 2, p);
    assert_float_equal(p[1].x, 0.0, 1e-3);
    assert_float_equal(p[1].y, RING_R, 1e-3);
    assert_float_equal(p[1].z, 0.0, 1e-9);
    assert_float_equal(fmod(p[1].theta, 2.0 * TEST_PI), TEST_PI, 1e-4);
    assert_float_equal(p[0].w_left, HALF_W, 1e-9);
    assert_float_equal(p[0].w_right, HALF_W, 1e-9);
}

/* The sign round trip: n = +2 m (left) is inside the CCW ring: radius R - 2, n_m = +2 and a_y > 0 in the
 * channels, and the same lap time as the CLI on a path file with n_m = 2. */
static void test_left_offset(void **state) {
    fixture *f = *state;
    double s[64], n[64];
    for (int i = 0; i < 64; ++i) {
        s[i] = 2.0 * TEST_PI * RING_R * i / 64;
        n[i] = 2.0;
    }
    ribbonlap_path path = {s, n, NULL, NULL, 64};
    ribbonlap_result *r = NULL;
    ribbonlap_error e;
    assert_int_equal(ribbonlap_lap(f->road, f->vehicle, &path, NULL, &r, &e), RIBBONLAP_OK);
    const char *sum = ribbonlap_result_summary_json(r);
    assert_float_equal(json_number(sum, "distance_m"), 2.0 * TEST_PI * (RING_R - 2.0), 0.05);
    const double *nm = ribbonlap_result_channel_by_name(r, "n_m"), *ay = ribbonlap_result_channel_by_name(r, "ay_mps2");
    const double *lean = ribbonlap_result_channel_by_name(r, "lean_rad"), *z = ribbonlap_result_channel_by_name(r, "z_m");
    size_t N = ribbonlap_result_station_count(r);
    assert_true(N > 600);
    for (size_t i = 0; i < N; i += 37) {
        assert_float_equal(nm[i], 2.0, 1e-9);
        assert_true(ay[i] > 1.0);
        assert_true(lean[i] > 0.05);
        assert_float_equal(z[i], 0.0, 1e-9);
    }
    /* the CLI on the written line */
    char pf[512];
    snprintf(pf, sizeof pf, "%s/api_path_left.csv", RBL_TEST_TMP);
    write_path(pf, 2.0);
    char args[700];
    snprintf(args, sizeof args, "--path %s", pf);
    int code;
    double t_cli = cli_lap(f->road_file, args, &code);
    assert_int_equal(code, 0);
    assert_float_equal(ribbonlap_result_lap_time(r), t_cli, 1e-6 * t_cli);
    /* and on the other side: outside, radius R + 2, a longer lap */
    for (int i = 0; i < 64; ++i) n[i] = -2.0;
    ribbonlap_result *r2 = NULL;
    assert_int_equal(ribbonlap_lap(f->road, f->vehicle, &path, NULL, &r2, &e), RIBBONLAP_OK);
    assert_float_equal(json_number(ribbonlap_result_summary_json(r2), "distance_m"), 2.0 * TEST_PI * (RING_R + 2.0), 0.05);
    assert_true(ribbonlap_result_lap_time(r2) != ribbonlap_result_lap_time(r));
    ribbonlap_result_destroy(r);
    ribbonlap_result_destroy(r2);
}

/* A result's channel CSV read back by the CLI as its path (n, n', n'' rebuild the line exactly) gives the
 * same lap; the facade's centreline lap is the CLI's. */
static void test_channels_round_trip(void **state) {
    fixture *f = *state;
    ribbonlap_lap_options o = ribbonlap_lap_options_default();
    o.jerk = RIBBONLAP_JERK_LONG;
    ribbonlap_result *r = NULL;
    ribbonlap_error e;
    assert_int_equal(ribbonlap_lap(f->road, f->vehicle, NULL, &o, &r, &e), RIBBONLAP_OK);
    int code;
    double t_cli = cli_lap(f->road_file, "--jerk long", &code);
    assert_int_equal(code, 0);
    assert_float_equal(ribbonlap_result_lap_time(r), t_cli, 1e-6 * t_cli);
    char cf[512], args[700];
    snprintf(cf, sizeof cf, "%s/api_channels.csv", RBL_TEST_TMP);
    assert_int_equal(ribbonlap_result_write_channels(r, cf, &e), RIBBONLAP_OK);
    snprintf(args, sizeof args, "--jerk long --path %s", cf);
    assert_float_equal(cli_lap(f->road_file, args, &code), t_cli, 1e-6 * t_cli);
    const double *s, *n, *dn, *ddn;
    assert_int_equal(ribbonlap_result_line(r, &s, &n, &dn, &ddn), ribbonlap_result_station_count(r));
    assert_float_equal(n[10], 0.0, 1e-12);
    assert_string_equal(ribbonlap_result_channel_name(r, 3), "v_mps");
    assert_string_equal(ribbonlap_result_channel_unit(r, 3), "m/s");
    assert_null(ribbonlap_result_channel(r, 1000));
    ribbonlap_result_destroy(r);
}

/* Errors carry the CLI's status, exit code and one-line message. */
static void test_errors(void **state) {
    fixture *f = *state;
    ribbonlap_error e;
    ribbonlap_road *road = (ribbonlap_road *)f;
    assert_int_equal(ribbonlap_road_read("/nonexistent/ring.csv", &road, &e), RIBBONLAP_ERR_IO);
    assert_null(road);
    assert_int_equal(e.exit_code, 2);
    assert_non_null(strstr(e.message, "/nonexistent/ring.csv"));
    /* a path off the road, as the CLI refuses it: the same message after "ribbonlap: " */
    double s[4] = {0, 100, 300, 500}, n[4] = {6.0, 6.0, 6.0, 6.0};
    ribbonlap_path path = {s, n, NULL, NULL, 4};
    ribbonlap_result *r = NULL;
    assert_int_equal(ribbonlap_lap(f->road, f->vehicle, &path, NULL, &r, &e), RIBBONLAP_ERR_GEOMETRY);
    assert_null(r);
    assert_int_equal(e.exit_code, 2);
    assert_non_null(strstr(e.message, "n_m = 6.000 at s = 0.0 m is off the road"));
    /* a bad --set key */
    ribbonlap_vehicle *v = NULL;
    const char *set[1] = {"chassis.nope=3"};
    assert_int_not_equal(ribbonlap_vehicle_load(vehicle_file, set, 1, &v, &e), RIBBONLAP_OK);
    assert_null(v);
    assert_int_equal(e.exit_code, 2);
    assert_non_null(strstr(e.message, "chassis.nope"));
    /* options the CLI refuses */
    ribbonlap_lap_options o = ribbonlap_lap_options_default();
    o.step = 0.0;
    assert_int_equal(ribbonlap_lap(f->road, f->vehicle, NULL, &o, &r, &e), RIBBONLAP_ERR_USAGE);
    assert_non_null(strstr(e.message, "step"));
}

/* The envelope is symmetric in a_y~, and its straight-line braking is the CLI's (install_check: -1.1026 g). */
static void test_envelope(void **state) {
    fixture *f = *state;
    ribbonlap_envelope_point a, b, c;
    ribbonlap_envelope_query(f->vehicle, 30.0, 9.81, 4.0, &a);
    ribbonlap_envelope_query(f->vehicle, 30.0, 9.81, -4.0, &b);
    assert_float_equal(a.ax_max, b.ax_max, 1e-12);
    assert_float_equal(a.ax_min, b.ax_min, 1e-12);
    ribbonlap_envelope_query(f->vehicle, 20.0, 9.81, 0.0, &c);
    assert_float_equal(c.ax_min / 9.81, -1.1026, 5e-5);
    assert_string_equal(c.limit_min, "stoppie");
    assert_true(c.feasible);
}

/* The boundary check: the centreline is clear; a path 4.9 m to the left touches the left edge (+1). */
static void test_check(void **state) {
    fixture *f = *state;
    ribbonlap_check_report rep;
    ribbonlap_error e;
    assert_int_equal(ribbonlap_check(f->road, f->vehicle, NULL, NULL, &rep, &e), RIBBONLAP_OK);
    assert_int_equal(rep.interval_count, 0);
    assert_true(rep.min_clearance > 1.0);
    double s[4] = {0, 150, 300, 450}, n[4] = {4.9, 4.9, 4.9, 4.9};
    ribbonlap_path path = {s, n, NULL, NULL, 4};
    assert_int_equal(ribbonlap_check(f->road, f->vehicle, &path, NULL, &rep, &e), RIBBONLAP_OK);
    assert_true(rep.interval_count > 0);
    assert_int_equal(rep.first_side, +1);
}

/* The CLI's 'optimize' summary JSON on road with the given extra arguments, into buf (empty on failure). */
static void cli_optimize(const char *road, const char *args, char *buf, size_t size) {
    char cmd[2048], sum[512], line[512];
    snprintf(sum, sizeof sum, "%s/api_opt.json", RBL_TEST_TMP);
    snprintf(line, sizeof line, "%s/api_opt.csv", RBL_TEST_TMP);
    remove(sum);
    snprintf(cmd, sizeof cmd, "%s optimize --road %s --vehicle %s %s --quiet -o %s --summary %s > /dev/null 2> %s/api_opt.err",
             RBL_CLI, road, vehicle_file, args, line, sum, RBL_TEST_TMP);
    buf[0] = '\0';
    if (system(cmd) != 0) return;
    FILE *f = fopen(sum, "r");
    if (!f) return;
    size_t k = fread(buf, 1, size - 1, f);
    buf[k] = '\0';
    fclose(f);
}

/* ribbonlap_optimize with the default options is 'ribbonlap optimize' without flags: the same coarse stages
 * (the library's default was one stage: 126.290 against the CLI's 126.039 s on Mugello), the same lap time;
 * multi_start as --multi-start */
static void test_optimize_defaults(void **state) {
    fixture *f = *state;
    static char cli[16384];
    for (int multi = 0; multi < 2; ++multi) {
        ribbonlap_optimize_options o = ribbonlap_optimize_options_default();
        o.step = 2.0;
        o.max_iterations = 10;
        o.multi_start = multi;
        ribbonlap_result *r = NULL;
        ribbonlap_error e;
        assert_int_equal(ribbonlap_optimize(f->road, f->vehicle, &o, NULL, &r, &e), RIBBONLAP_OK);
        const char *sum = ribbonlap_result_summary_json(r);
        cli_optimize(f->road_file, multi ? "--step 2 --max-iter 10 --multi-start" : "--step 2 --max-iter 10", cli,
                     sizeof cli);
        assert_true(cli[0] != '\0');
        assert_true(fabs(json_number(sum, "coarse_station_step_m") - 4.0) < 0.01); /* (the lap in whole stations) */
        assert_true(json_number(sum, "coarse_station_step_m") == json_number(cli, "coarse_station_step_m"));
        assert_true(json_number(sum, "lap_time_s") == json_number(cli, "lap_time_s"));
        assert_true(json_number(sum, "optimizer_lap_time_s") == json_number(cli, "optimizer_lap_time_s"));
        assert_int_equal(strstr(sum, "\"optimisations\": []") == NULL, multi);
        ribbonlap_result_destroy(r);
    }
}

/* The cross-check against the QSS lap itself: no difference, the same lap time. */
static void test_crosscheck(void **state) {
    fixture *f = *state;
    ribbonlap_result *q = NULL, *c = NULL;
    ribbonlap_error e;
    assert_int_equal(ribbonlap_lap(f->road, f->vehicle, NULL, NULL, &q, &e), RIBBONLAP_OK);
    size_t N = ribbonlap_result_station_count(q);
    const double *s = ribbonlap_result_channel_by_name(q, "s_m"), *v = ribbonlap_result_channel_by_name(q, "v_mps");
    double *zero = calloc(N, sizeof *zero);
    ribbonlap_ocp ocp = {s, zero, v, N};
    assert_int_equal(ribbonlap_crosscheck(f->road, f->vehicle, &ocp, NULL, &c, &e), RIBBONLAP_OK);
    const char *sum = ribbonlap_result_summary_json(c);
    assert_float_equal(json_number(sum, "dv_rms_mps"), 0.0, 1e-9);
    assert_float_equal(json_number(sum, "ocp_lap_time_s"), ribbonlap_result_lap_time(q), 1e-3);
    assert_non_null(ribbonlap_result_channel_by_name(c, "dv_mps"));
    free(zero);
    ribbonlap_result_destroy(q);
    ribbonlap_result_destroy(c);
}

/* Two results equal bit for bit: lap time, channel names and values, and the summary but its run_seconds. */
static void assert_same_result(const ribbonlap_result *a, const ribbonlap_result *b) {
    double ta = ribbonlap_result_lap_time(a), tb = ribbonlap_result_lap_time(b);
    assert_memory_equal(&ta, &tb, sizeof ta);
    size_t N = ribbonlap_result_station_count(a), nc = ribbonlap_result_channel_count(a);
    assert_int_equal(ribbonlap_result_station_count(b), N);
    assert_int_equal(ribbonlap_result_channel_count(b), nc);
    for (size_t k = 0; k < nc; ++k) {
        assert_string_equal(ribbonlap_result_channel_name(a, k), ribbonlap_result_channel_name(b, k));
        assert_memory_equal(ribbonlap_result_channel(a, k), ribbonlap_result_channel(b, k), N * sizeof(double));
    }
    /* the summaries with the run time cut out (the only member that differs between two runs) */
    char sa[8192], sb[8192];
    const char *src[2] = {ribbonlap_result_summary_json(a), ribbonlap_result_summary_json(b)};
    char *dst[2] = {sa, sb};
    for (int k = 0; k < 2; ++k) {
        const char *at = strstr(src[k], "\"run_seconds\": ");
        assert_non_null(at);
        const char *end = at + strcspn(at, ",}");
        assert_true(strlen(src[k]) < sizeof sa);
        snprintf(dst[k], sizeof sa, "%.*s%s", (int)(at - src[k]), src[k], end);
    }
    assert_string_equal(sa, sb);
}

/* A session's laps are the one-shot laps bit for bit, in any order of paths (centreline, a spline line, a
 * Hermite line, a line off the road, the centreline again), at Levels 0-2, CVODE and the grid, flying and from
 * a standing start; a failed lap leaves the session usable; bad options fail at creation as ribbonlap_lap. */
static void test_session(void **state) {
    fixture *f = *state;
    enum { P = 90 };
    double s[P], n[P], dn[P], ddn[P], off[P], L = ribbonlap_road_length(f->road);
    for (int i = 0; i < P; ++i) {
        /* n = 2 sin(3 s / R) m: the curvature swings between the ring's and its neighbours' */
        s[i] = L * i / P;
        n[i] = 2.0 * sin(3.0 * s[i] / RING_R);
        dn[i] = 6.0 / RING_R * cos(3.0 * s[i] / RING_R);
        ddn[i] = -18.0 / (RING_R * RING_R) * sin(3.0 * s[i] / RING_R);
        off[i] = 5.5;
    }
    const ribbonlap_path spline = {s, n, NULL, NULL, P}, hermite = {s, n, dn, ddn, P}, off_road = {s, off, NULL, NULL, P};
    const ribbonlap_path *order[] = {NULL, &spline, &hermite, &off_road, NULL, &hermite, &spline};
    enum { O = 5 };
    ribbonlap_lap_options opts[O];
    for (int k = 0; k < O; ++k) opts[k] = ribbonlap_lap_options_default();
    opts[1].jerk = RIBBONLAP_JERK_LONG;
    opts[1].integrator = RIBBONLAP_INTEGRATOR_GRID;
    opts[2].jerk = RIBBONLAP_JERK_FULL;
    opts[3].jerk = RIBBONLAP_JERK_LONG;
    opts[3].v_start = 10.0;
    opts[4].off_road_warn = 1;
    opts[4].integrator = RIBBONLAP_INTEGRATOR_GRID;
    for (int k = 0; k < O; ++k) {
        ribbonlap_session *ses = NULL;
        ribbonlap_error e, e1;
        assert_int_equal(ribbonlap_session_create(f->road, f->vehicle, &opts[k], &ses, &e), RIBBONLAP_OK);
        for (size_t j = 0; j < sizeof order / sizeof order[0]; ++j) {
            ribbonlap_result *one = NULL, *again = NULL;
            ribbonlap_status st1 = ribbonlap_lap(f->road, f->vehicle, order[j], &opts[k], &one, &e1);
            ribbonlap_status st = ribbonlap_session_lap(ses, order[j], &again, &e);
            assert_int_equal(st, st1);
            if (order[j] == &off_road) {
                /* points off the road fail (with --off-road warn too): the one-shot lap's error, no result */
                assert_int_equal(st, RIBBONLAP_ERR_GEOMETRY);
                assert_string_equal(e.message, e1.message);
                assert_null(again);
                continue;
            }
            assert_int_equal(st, RIBBONLAP_OK);
            assert_same_result(one, again);
            ribbonlap_result_destroy(one);
            ribbonlap_result_destroy(again);
        }
        ribbonlap_session_destroy(ses);
    }
    /* options are checked when the session is made */
    ribbonlap_lap_options bad = ribbonlap_lap_options_default();
    bad.step = 0.0;
    ribbonlap_session *ses = (ribbonlap_session *)1;
    ribbonlap_error e;
    assert_int_equal(ribbonlap_session_create(f->road, f->vehicle, &bad, &ses, &e), RIBBONLAP_ERR_USAGE);
    assert_null(ses);
    assert_non_null(strstr(e.message, "step"));
    ribbonlap_session_destroy(NULL);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_version),          cmocka_unit_test(test_road),
        cmocka_unit_test(test_left_offset),      cmocka_unit_test(test_channels_round_trip),
        cmocka_unit_test(test_errors),           cmocka_unit_test(test_envelope),
        cmocka_unit_test(test_check),            cmocka_unit_test(test_crosscheck),
        cmocka_unit_test(test_optimize_defaults),
        cmocka_unit_test(test_session),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
