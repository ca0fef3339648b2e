/* Tests of the preview server's session and API (sim/rbl_serve*.c) without the HTTP transport, and of the
 * vehicle parameters it changes (vehicle/rbl_vehicle_param.c): every answer against the CLI's own path
 * through the library, bit for bit; every error path; a deterministic fuzz of request bodies (run under
 * ASan + UBSan in the sanitizer build). The HTTP layer and the page are tested by serve_api.py and
 * serve_browser.py. */
#define _POSIX_C_SOURCE 200809L
#include <jansson.h>
#include <stdlib.h>
#include <time.h>

#include "rbl_serve.h"
#include "rbl_sim.h"
#include "rbl_synth.h"
#include "rbl_test.h"
#include "rbl_vehicle_param.h"

static char road_file[600], road2_file[600], vehicle_file[600];

/* ---- helpers ---- */

/* the 2 km closed 3D test circuit as a ribbon file (and a flat copy of it as a second road model) */
static void write_roads(void) {
    synth sy = synth_circuit3d();
    rbl_ribbon_node *nd = synth_nodes(&sy, 1000);
    rbl_road *road = NULL;
    rbl_error err;
    assert_int_equal(rbl_road_create(nd, 1000, 1, sy.length, &road, &err), RBL_OK);
    snprintf(road_file, sizeof road_file, "%s/serve_circuit.csv", RBL_TEST_TMP);
    assert_int_equal(rbl_road_write(road, road_file, 0.0, &err), RBL_OK);
    rbl_road_destroy(road);
    for (size_t i = 0; i < 1000; ++i) {
        nd[i].mu = nd[i].phi = 0.0;
        nd[i].pos[2] = 0.0;
    }
    assert_int_equal(rbl_road_create(nd, 1000, 1, sy.length, &road, &err), RBL_OK);
    snprintf(road2_file, sizeof road2_file, "%s/serve_circuit_flat.csv", RBL_TEST_TMP);
    assert_int_equal(rbl_road_write(road, road2_file, 0.0, &err), RBL_OK);
    rbl_road_destroy(road);
    free(nd);
    snprintf(vehicle_file, sizeof vehicle_file, "%s/examples/vehicles/supersport.yaml", RBL_SOURCE_DIR);
}

static rbl_serve *session(const char *path_file) {
    rbl_serve_config cfg;
    rbl_serve_config_default(&cfg);
    cfg.road_path[0] = road_file;
    cfg.road_path[1] = road2_file;
    cfg.road_label[1] = "flat";
    cfg.road_count = 2;
    cfg.vehicle_path = vehicle_file;
    cfg.path_path = path_file;
    rbl_serve *s = NULL;
    rbl_error err;
    rbl_status st = rbl_serve_create(&cfg, &s, &err);
    if (st) {
        char line[1600];
        rbl_error_format(&err, line, sizeof line);
        print_error("rbl_serve_create: %s\n", line);
    }
    assert_int_equal(st, RBL_OK);
    return s;
}

/* One request; returns the status, and the parsed JSON body when json is non-NULL (caller decrefs). */
static int request(rbl_serve *s, const char *method, const char *url, const char *body, json_t **json) {
    rbl_serve_reply r;
    rbl_serve_handle(s, method, url, body, body ? strlen(body) : 0, &r);
    assert_non_null(r.body);
    assert_non_null(r.content_type);
    if (json) {
        json_error_t je;
        *json = json_loadb(r.body, r.length, 0, &je);
        if (!*json) print_error("%s %s: not JSON: %.200s\n", method, url, r.body);
        assert_non_null(*json);
    }
    free(r.allocated);
    return r.status;
}

static double number(json_t *obj, const char *key) {
    json_t *v = json_object_get(obj, key);
    assert_true(json_is_number(v));
    return json_number_value(v);
}

/* the lap time of the current lap */
static double lap_time(rbl_serve *s) {
    json_t *j = NULL;
    assert_int_equal(request(s, "GET", "/api/lap", NULL, &j), 200);
    double t = number(j, "lap_time_s");
    json_decref(j);
    return t;
}

/* `ribbonlap lap --integrator grid --jerk long` through the CLI's loader, with a mass and a path file */
static double cli_lap(const char *path_file, double mass) {
    rbl_sim_inputs in;
    rbl_sim_inputs_default(&in);
    in.road_path = road_file;
    in.vehicle_path = vehicle_file;
    in.path_path = path_file;
    in.profile.integrator = RBL_INTEGRATOR_GRID;
    in.profile.jerk = RBL_JERK_LONG;
    rbl_sim_run run;
    rbl_error err;
    assert_int_equal(rbl_sim_load(&in, &run, &err), RBL_OK);
    if (mass > 0.0) {
        /* the vehicle with its mass changed, as an edited file would give */
        rbl_vehicle_def def;
        assert_int_equal(rbl_vehicle_def_load(vehicle_file, &def, &err), RBL_OK);
        def.mass = mass;
        rbl_profile_destroy(run.profile);
        rbl_vehicle_destroy(run.vehicle);
        run.vehicle = rbl_vehicle_create(&def);
        run.profile = rbl_profile_create(run.path, run.vehicle, &in.profile);
        rbl_vehicle_def_free(&def);
    }
    assert_int_equal(rbl_profile_run(run.profile, &err), RBL_OK);
    double t = rbl_profile_lap(run.profile)->lap_time;
    rbl_sim_free(&run);
    return t;
}

/* GET /api/line.csv into a file */
static void save_line(rbl_serve *s, const char *file) {
    rbl_serve_reply r;
    rbl_serve_handle(s, "GET", "/api/line.csv", NULL, 0, &r);
    assert_int_equal(r.status, 200);
    assert_string_equal(r.content_type, "text/csv");
    FILE *f = fopen(file, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(r.body, 1, r.length, f), r.length);
    fclose(f);
    free(r.allocated);
}

/* ---- vehicle parameters ---- */

static void vehicle_params(void **state) {
    (void)state;
    rbl_vehicle_def d = rbl_vehicle_def_default();
    rbl_error err;
    /* a valid change sets the field the name says */
    assert_int_equal(rbl_vehicle_param_set(&d, "chassis.mass", 260.5, "v.yaml", &err), RBL_OK);
    assert_true(d.mass == 260.5);
    assert_int_equal(rbl_vehicle_param_set(&d, "transmission.final_ratio", 3.1, "v.yaml", &err), RBL_OK);
    assert_true(d.final_ratio == 3.1);
    const rbl_vehicle_param_info *p = rbl_vehicle_param_find(RBL_VEHICLE_MOTORCYCLE, "tyres.mu_y");
    assert_non_null(p);
    assert_true(rbl_vehicle_param_get(&d, p) == d.mu_y);
    /* rejected: the validator's message names the key and value, and the definition is unchanged */
    assert_int_equal(rbl_vehicle_param_set(&d, "chassis.mass", -3.0, "v.yaml", &err), RBL_ERR_VALUE);
    assert_non_null(strstr(err.what, "chassis.mass = -3"));
    assert_string_equal(err.file, "v.yaml");
    assert_true(d.mass == 260.5);
    assert_int_equal(rbl_vehicle_param_set(&d, "tyres.mu_x", 7.0, NULL, &err), RBL_ERR_VALUE);
    assert_true(d.mu_x == rbl_vehicle_def_default().mu_x);
    assert_int_equal(rbl_vehicle_param_set(&d, "chassis.mass", NAN, NULL, &err), RBL_ERR_VALUE);
    assert_int_equal(rbl_vehicle_param_set(&d, "chassis.wings", 1.0, NULL, &err), RBL_ERR_VALUE);
    assert_non_null(strstr(err.what, "chassis.wings"));
    /* a parameter of another kind */
    assert_int_equal(rbl_vehicle_param_set(&d, "ggv.drag_coeff", 1.0, NULL, &err), RBL_ERR_VALUE);
    /* every listed parameter's range passes the validator at both ends */
    for (size_t k = 0; k < rbl_vehicle_param_count(); ++k) {
        const rbl_vehicle_param_info *q = rbl_vehicle_param(k);
        if (q->kind != RBL_VEHICLE_MOTORCYCLE) continue;
        rbl_vehicle_def e = rbl_vehicle_def_default();
        assert_int_equal(rbl_vehicle_param_set(&e, q->name, q->lo, NULL, &err), RBL_OK);
        assert_int_equal(rbl_vehicle_param_set(&e, q->name, q->hi, NULL, &err), RBL_OK);
    }
    assert_null(rbl_vehicle_param(rbl_vehicle_param_count()));
    /* outside the accepted range, which the validator alone would let through */
    assert_int_equal(rbl_vehicle_param_set(&d, "chassis.mass", 1e308, "v.yaml", &err), RBL_ERR_VALUE);
    assert_non_null(strstr(err.expected, "20 <= mass <= 5000 kg"));
    assert_true(d.mass == 260.5);
}

/* every parameter at both ends of its accepted range: the lap ends (a time, or a 422 for an infeasible bike) */
static void param_extremes(void **state) {
    (void)state;
    rbl_serve *s = session(NULL);
    for (size_t k = 0; k < rbl_vehicle_param_count(); ++k) {
        const rbl_vehicle_param_info *p = rbl_vehicle_param(k);
        if (p->kind != RBL_VEHICLE_MOTORCYCLE) continue;
        for (int end = 0; end < 2; ++end) {
            char body[200];
            snprintf(body, sizeof body, "{\"params\": {\"%s\": %.17g}}", p->name, end ? p->max : p->min);
            json_t *j = NULL;
            int status = request(s, "POST", "/api/lap", body, &j);
            print_message("%s = %g: status %d, lap %.3f s\n", p->name, end ? p->max : p->min, status,
                          status == 200 ? number(j, "lap_time_s") : -1.0);
            assert_true(status == 200 || status == 422);
            json_decref(j);
        }
        /* back to the file's value */
        char body[200];
        json_t *st = NULL;
        assert_int_equal(request(s, "GET", "/api/state", NULL, &st), 200);
        json_t *params = json_object_get(st, "params");
        for (size_t q = 0; q < json_array_size(params); ++q) {
            json_t *row = json_array_get(params, q);
            if (strcmp(json_string_value(json_object_get(row, "name")), p->name) != 0) continue;
            snprintf(body, sizeof body, "{\"params\": {\"%s\": %.17g}}", p->name, number(row, "file_value"));
        }
        json_decref(st);
        assert_int_equal(request(s, "POST", "/api/lap", body, NULL), 200);
    }
    assert_true(lap_time(s) == cli_lap(NULL, -1.0));
    rbl_serve_destroy(s);
}

/* ---- laps: the same numbers as the CLI ---- */

static void laps_match_cli(void **state) {
    (void)state;
    rbl_serve *s = session(NULL);
    /* the first lap is `lap --integrator grid --jerk long` on the centreline */
    double t0 = lap_time(s);
    assert_true(t0 == cli_lap(NULL, -1.0));
    /* a mass change is the vehicle file edited */
    json_t *j = NULL;
    assert_int_equal(request(s, "POST", "/api/lap", "{\"params\": {\"chassis.mass\": 270}}", &j), 200);
    double t1 = number(j, "lap_time_s");
    assert_true(t1 == cli_lap(NULL, 270.0));
    assert_true(t1 > t0);
    /* the sectors add up to the lap */
    json_t *sec = json_object_get(j, "sector_times_s");
    assert_int_equal(json_array_size(sec), 3);
    double sum = 0.0;
    for (size_t k = 0; k < 3; ++k)
        sum += json_number_value(json_array_get(sec, k));
    assert_near(sum, t1, 1e-9);
    json_decref(j);
    /* the exported centreline reproduces the lap through a path file */
    char file[700];
    snprintf(file, sizeof file, "%s/serve_line_centre.csv", RBL_TEST_TMP);
    save_line(s, file);
    assert_true(cli_lap(file, 270.0) == t1);
    rbl_serve_destroy(s);
}

static void drag_and_export(void **state) {
    (void)state;
    rbl_serve *s = session(NULL);
    double t0 = lap_time(s);
    json_t *j = NULL;
    /* move the line 2 m left at s = 500 m */
    assert_int_equal(request(s, "POST", "/api/lap", "{\"drag\": {\"s\": 500, \"n\": 2.0, \"width\": 80}}", &j), 200);
    double t1 = number(j, "lap_time_s");
    assert_true(t1 != t0);
    /* the line moved there, by the bump only: n(500) = 2, n = 0 beyond the half-width */
    json_t *n = json_object_get(json_object_get(j, "channels"), "n");
    assert_near(json_number_value(json_array_get(n, 500)), 2.0, 1e-4);
    assert_near(json_number_value(json_array_get(n, 540)), 2.0 * pow(1.0 - 0.25, 3), 1e-4);
    assert_near(json_number_value(json_array_get(n, 581)), 0.0, 1e-12);
    assert_near(json_number_value(json_array_get(n, 419)), 0.0, 1e-12);
    json_decref(j);
    /* the exported line gives the CLI the same lap, bit for bit */
    char file[700];
    snprintf(file, sizeof file, "%s/serve_line_drag.csv", RBL_TEST_TMP);
    save_line(s, file);
    assert_true(cli_lap(file, -1.0) == t1);
    /* a start line from that file is the same lap again, and reset goes back to it */
    rbl_serve *s2 = session(file);
    assert_true(lap_time(s2) == t1);
    assert_int_equal(request(s2, "POST", "/api/lap", "{\"line\": \"centre\"}", NULL), 200);
    assert_true(lap_time(s2) == t0);
    assert_int_equal(request(s2, "POST", "/api/lap", "{\"line\": \"initial\"}", NULL), 200);
    assert_true(lap_time(s2) == t1);
    rbl_serve_destroy(s2);
    /* a drag beyond the edge is kept inside the edges less the margin (half width 0.375 + 0.5 m) */
    assert_int_equal(request(s, "POST", "/api/lap", "{\"drag\": {\"s\": 1000, \"n\": 90}}", &j), 200);
    n = json_object_get(json_object_get(j, "channels"), "n");
    json_t *tr = NULL;
    assert_int_equal(request(s, "GET", "/api/track", NULL, &tr), 200);
    double wl = json_number_value(json_array_get(json_object_get(tr, "w_left"), 1000));
    assert_near(json_number_value(json_array_get(n, 1000)), wl - 0.875, 2e-3);
    json_decref(tr);
    json_decref(j);
    rbl_serve_destroy(s);
}

static void settings(void **state) {
    (void)state;
    rbl_serve *s = session(NULL);
    double t1 = lap_time(s);
    json_t *j = NULL;
    /* the Levels: T(2) >= T(1) >= T(0) */
    assert_int_equal(request(s, "POST", "/api/lap", "{\"jerk\": \"none\"}", &j), 200);
    double t0 = number(j, "lap_time_s");
    assert_int_equal((int)number(j, "level"), 0);
    json_decref(j);
    assert_int_equal(request(s, "POST", "/api/lap", "{\"jerk\": \"full\"}", &j), 200);
    double t2 = number(j, "lap_time_s");
    json_decref(j);
    print_message("test circuit, centreline, grid: Level 0 %.9f s, Level 1 %.9f s, Level 2 %.9f s\n", t0, t1, t2);
    /* (Level 2 may come out a few ns below Level 1 here: the grid's round-off where no lateral-jerk bound is active) */
    assert_true(t0 < t1 && t2 >= t1 - 1e-8);
    /* the other road model: its own stations (a new track revision) */
    assert_int_equal(request(s, "POST", "/api/lap", "{\"jerk\": \"long\", \"road\": 1}", &j), 200);
    assert_int_equal((int)number(j, "road"), 1);
    assert_int_equal((int)number(j, "track_revision"), 2);
    double flat = number(j, "lap_time_s");
    assert_true(flat != t1);
    json_decref(j);
    assert_int_equal(request(s, "POST", "/api/lap", "{\"road\": 0}", NULL), 200);
    assert_true(lap_time(s) == t1);
    /* the exact geometry reduces to the paper's on the centreline (w = n Omega_x = 0), and differs off it */
    assert_int_equal(request(s, "POST", "/api/lap", "{\"geometry\": \"exact\"}", NULL), 200);
    assert_rel(lap_time(s), t1, 1e-9);
    assert_int_equal(request(s, "POST", "/api/lap", "{\"drag\": {\"s\": 600, \"n\": 3, \"width\": 300}}", NULL), 200);
    double exact = lap_time(s);
    assert_int_equal(request(s, "POST", "/api/lap", "{\"geometry\": \"paper\"}", NULL), 200);
    assert_true(fabs(lap_time(s) - exact) > 1e-6);
    assert_int_equal(request(s, "POST", "/api/lap", "{\"geometry\": \"exact\"}", NULL), 200);
    assert_int_equal(request(s, "GET", "/api/state", NULL, &j), 200);
    assert_string_equal(json_string_value(json_object_get(j, "geometry")), "exact");
    assert_int_equal(json_array_size(json_object_get(j, "roads")), 2);
    json_decref(j);
    rbl_serve_destroy(s);
}

/* ---- errors: 4xx, a JSON message, and the session unchanged ---- */

static void expect_error(rbl_serve *s, const char *method, const char *url, const char *body, int status,
                         const char *field, const char *text) {
    json_t *j = NULL;
    int got = request(s, method, url, body, &j);
    if (got != status) print_error("%s %s %s: status %d, expected %d\n", method, url, body ? body : "", got, status);
    assert_int_equal(got, status);
    const char *msg = json_string_value(json_object_get(j, "error"));
    assert_non_null(msg);
    if (text && !strstr(msg, text)) print_error("message '%s' lacks '%s'\n", msg, text);
    if (text) assert_non_null(strstr(msg, text));
    if (field) assert_string_equal(json_string_value(json_object_get(j, "field")), field);
    json_decref(j);
}

static void bad_requests(void **state) {
    (void)state;
    rbl_serve *s = session(NULL);
    double t = lap_time(s);
    /* malformed or wrong JSON */
    expect_error(s, "POST", "/api/lap", "{\"params\": ", 400, NULL, "malformed JSON");
    expect_error(s, "POST", "/api/lap", "", 400, NULL, "malformed JSON");
    expect_error(s, "POST", "/api/lap", "[1, 2]", 400, NULL, "expected a JSON object");
    expect_error(s, "POST", "/api/lap", "{\"jerk\": \"long\", \"jerk\": \"none\"}", 400, NULL, "duplicate");
    expect_error(s, "POST", "/api/lap", "{\"mass\": 3}", 400, "mass", "unknown key");
    expect_error(s, "POST", "/api/lap", "{\"params\": [1]}", 400, "params", NULL);
    expect_error(s, "POST", "/api/lap", "{\"params\": {\"chassis.mass\": \"heavy\"}}", 400, "chassis.mass", NULL);
    expect_error(s, "POST", "/api/lap", "{\"params\": {\"chassis.mass\": 1e999}}", 400, NULL, "malformed JSON");
    /* bad values: the validator's message */
    expect_error(s, "POST", "/api/lap", "{\"params\": {\"chassis.mass\": -1}}", 422, "chassis.mass",
                 "chassis.mass = -1");
    expect_error(s, "POST", "/api/lap", "{\"params\": {\"tyres.mu_x\": 0}}", 422, "tyres.mu_x", "mu_x");
    expect_error(s, "POST", "/api/lap", "{\"params\": {\"ggv.mass\": 900}}", 422, "ggv.mass",
                 "unknown vehicle parameter");
    expect_error(s, "POST", "/api/lap", "{\"jerk\": \"max\"}", 422, "jerk", "expected one of");
    expect_error(s, "POST", "/api/lap", "{\"jerk\": 1}", 400, "jerk", NULL);
    expect_error(s, "POST", "/api/lap", "{\"road\": 2}", 422, "road", "expected a number in [0, 1]");
    expect_error(s, "POST", "/api/lap", "{\"road\": 0.5}", 422, "road", NULL);
    expect_error(s, "POST", "/api/lap", "{\"geometry\": \"curved\"}", 422, "geometry", NULL);
    expect_error(s, "POST", "/api/lap", "{\"line\": \"best\"}", 422, "line", NULL);
    expect_error(s, "POST", "/api/lap", "{\"drag\": {\"s\": 10}}", 400, "n", "required");
    expect_error(s, "POST", "/api/lap", "{\"drag\": {\"s\": -1, \"n\": 0}}", 422, "s", NULL);
    expect_error(s, "POST", "/api/lap", "{\"drag\": {\"s\": 10, \"n\": 1000}}", 422, "n", NULL);
    expect_error(s, "POST", "/api/lap", "{\"drag\": {\"s\": 10, \"n\": 1, \"width\": 1}}", 422, "width", NULL);
    expect_error(s, "POST", "/api/lap", "{\"drag\": {\"s\": 10, \"n\": 1, \"depth\": 1}}", 400, "depth", NULL);
    expect_error(s, "POST", "/api/lap", "{\"drag\": {\"s\": 10, \"n\": 1}, \"line\": \"centre\"}", 422, "drag", NULL);
    /* a change of several fields is all or nothing */
    expect_error(s, "POST", "/api/lap", "{\"params\": {\"chassis.mass\": 300}, \"jerk\": \"max\"}", 422, "jerk", NULL);
    assert_true(lap_time(s) == t);
    json_t *j = NULL;
    assert_int_equal(request(s, "GET", "/api/state", NULL, &j), 200);
    assert_int_equal((int)number(j, "revision"), 1);
    json_decref(j);
    /* paths and methods */
    expect_error(s, "GET", "/api/nothing", NULL, 404, NULL, "not found");
    expect_error(s, "GET", "/../../etc/passwd", NULL, 404, NULL, NULL);
    expect_error(s, "GET", "/web/index.html", NULL, 404, NULL, NULL);
    expect_error(s, "GET", "/index.html/", NULL, 404, NULL, NULL);
    expect_error(s, "GET", "/api/", NULL, 404, NULL, NULL);
    expect_error(s, "DELETE", "/api/lap", NULL, 405, NULL, "method");
    expect_error(s, "POST", "/api/state", "{}", 405, NULL, NULL);
    expect_error(s, "GET", "/api/optimize/load", NULL, 405, NULL, NULL);
    expect_error(s, "POST", "/index.html", "{}", 405, NULL, NULL);
    expect_error(s, "POST", "/api/optimize/load", NULL, 409, NULL, "no finished optimisation");
    expect_error(s, "POST", "/api/optimize", "{\"max_iterations\": 0}", 422, "max_iterations", NULL);
    expect_error(s, "POST", "/api/optimize", "{\"init\": \"best\"}", 422, "init", NULL);
    /* the page's own files, and only those */
    rbl_serve_reply r;
    rbl_serve_handle(s, "GET", "/", NULL, 0, &r);
    assert_int_equal(r.status, 200);
    assert_null(r.allocated);
    assert_non_null(strstr(r.content_type, "text/html"));
    assert_non_null(r.etag);
    rbl_serve_handle(s, "HEAD", "/app.js", NULL, 0, &r);
    assert_int_equal(r.status, 200);
    assert_non_null(strstr(r.content_type, "javascript"));
    assert_true(lap_time(s) == t);
    rbl_serve_destroy(s);
}

/* Bad session configurations: the CLI's messages. */
static void bad_config(void **state) {
    (void)state;
    rbl_serve_config cfg;
    rbl_serve_config_default(&cfg);
    cfg.road_path[0] = road_file;
    cfg.road_count = 1;
    cfg.vehicle_path = "/nonexistent/v.yaml";
    rbl_serve *s = NULL;
    rbl_error err;
    assert_int_equal(rbl_serve_create(&cfg, &s, &err), RBL_ERR_IO);
    assert_null(s);
    cfg.vehicle_path = vehicle_file;
    cfg.sectors[0] = 1500.0;
    cfg.sectors[1] = 900.0;
    assert_int_equal(rbl_serve_create(&cfg, &s, &err), RBL_ERR_USAGE);
    assert_non_null(strstr(err.what, "--sectors"));
    cfg.sectors[0] = cfg.sectors[1] = 0.0;
    cfg.road_count = 0;
    assert_int_equal(rbl_serve_create(&cfg, &s, &err), RBL_ERR_USAGE);
}

/* ---- the optimiser in the background ---- */

static void optimiser(void **state) {
    (void)state;
    rbl_serve *s = session(NULL);
    double t0 = lap_time(s);
    json_t *j = NULL;
    assert_int_equal(request(s, "POST", "/api/optimize", "{\"init\": \"current\", \"max_iterations\": 3}", &j), 202);
    json_decref(j);
    /* laps go on while it runs; a second start is refused */
    int refused = 0;
    for (int k = 0; k < 20000; ++k) {
        assert_int_equal(request(s, "GET", "/api/optimize", NULL, &j), 200);
        const char *st = json_string_value(json_object_get(j, "state"));
        int running = strcmp(st, "running") == 0;
        if (!running) assert_string_equal(st, "done");
        json_decref(j);
        if (!running) break;
        if (!refused) {
            expect_error(s, "POST", "/api/optimize", "{}", 409, NULL, "already running");
            refused = 1;
            assert_true(lap_time(s) == t0);
        }
        struct timespec ts = {0, 5000000};
        nanosleep(&ts, NULL);
    }
    assert_int_equal(request(s, "GET", "/api/optimize", NULL, &j), 200);
    json_t *res = json_object_get(j, "result");
    double topt = number(res, "lap_time_s");
    assert_true((int)number(res, "iterations") <= 3);
    assert_true(json_array_size(json_object_get(j, "history")) >= 1);
    json_decref(j);
    /* loaded: the optimised line's lap, better than the centreline, reproduced by its export */
    assert_int_equal(request(s, "POST", "/api/optimize/load", NULL, &j), 200);
    double t1 = number(j, "lap_time_s");
    json_decref(j);
    print_message("optimiser: centreline %.4f s, objective %.4f s, loaded line %.4f s\n", t0, topt, t1);
    assert_true(t1 < t0);
    assert_rel(t1, topt, 2e-3);
    char file[700];
    snprintf(file, sizeof file, "%s/serve_line_opt.csv", RBL_TEST_TMP);
    save_line(s, file);
    assert_true(cli_lap(file, -1.0) == t1);
    expect_error(s, "POST", "/api/optimize/load", "{}", 409, NULL, NULL);
    /* a job left running is waited for at destroy */
    assert_int_equal(request(s, "POST", "/api/optimize", "{\"max_iterations\": 1}", NULL), 202);
    rbl_serve_destroy(s);
}

/* ---- fuzz: mutated bodies never break the session ---- */

static unsigned long lcg(unsigned long *x) {
    *x = *x * 6364136223846793005UL + 1442695040888963407UL;
    return *x >> 33;
}

static void fuzz_bodies(void **state) {
    (void)state;
    static const char *const seeds[] = {
        "{\"params\": {\"chassis.mass\": 260, \"tyres.mu_x\": 1.2}, \"jerk\": \"long\"}",
        "{\"drag\": {\"s\": 700.5, \"n\": -1.5, \"width\": 40}}",
        "{\"road\": 1, \"geometry\": \"exact\", \"line\": \"centre\"}",
    };
    static const char alphabet[] = "{}[]\":,.-+e0123456789 \\tnul\x01\xff";
    rbl_serve *s = session(NULL);
    unsigned long x = 12345;
    char body[512];
    int counts[6] = {0};
    for (int it = 0; it < 600; ++it) {
        const char *seed = seeds[lcg(&x) % (sizeof seeds / sizeof seeds[0])];
        size_t len = strlen(seed);
        memcpy(body, seed, len);
        /* a few byte replacements, insertions or a truncation */
        int edits = 1 + (int)(lcg(&x) % 2);
        for (int e = 0; e < edits && len > 0; ++e) {
            size_t at = lcg(&x) % len;
            unsigned long kind = lcg(&x) % 10;
            switch (kind < 5 ? 0 : (kind < 9 ? 1 : 2)) {
            case 0: body[at] = alphabet[lcg(&x) % (sizeof alphabet - 1)]; break;
            case 1:
                if (len < sizeof body - 1) {
                    memmove(body + at + 1, body + at, len - at);
                    body[at] = alphabet[lcg(&x) % (sizeof alphabet - 1)];
                    ++len;
                }
                break;
            default: len = at; break;
            }
        }
        rbl_serve_reply r;
        rbl_serve_handle(s, "POST", "/api/lap", body, len, &r);
        assert_non_null(r.body);
        assert_true(r.status == 200 || r.status == 400 || r.status == 422);
        json_error_t je;
        json_t *j = json_loadb(r.body, r.length, 0, &je);
        assert_non_null(j);
        json_decref(j);
        free(r.allocated);
        counts[r.status == 200 ? 0 : (r.status == 400 ? 1 : 2)] += 1;
    }
    print_message("fuzz: 600 bodies: %d accepted, %d malformed (400), %d bad values (422)\n", counts[0], counts[1],
                  counts[2]);
    assert_true(counts[0] > 0 && counts[1] > 0 && counts[2] > 0);
    /* the session still answers the CLI's numbers */
    assert_int_equal(
        request(s, "POST", "/api/lap",
                "{\"params\": {\"chassis.mass\": 255, \"tyres.mu_x\": 1.18, \"tyres.mu_y\": 1.13, "
                "\"engine.torque_scale\": 1, \"transmission.final_ratio\": 2.88, \"aero.drag_area\": 0.28},"
                " \"jerk\": \"long\", \"road\": 0, \"geometry\": \"paper\", \"line\": \"centre\"}",
                NULL),
        200);
    assert_true(lap_time(s) == cli_lap(NULL, -1.0));
    rbl_serve_destroy(s);
}

static int setup(void **state) {
    (void)state;
    write_roads();
    return 0;
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(vehicle_params),  cmocka_unit_test(param_extremes), cmocka_unit_test(laps_match_cli),
        cmocka_unit_test(drag_and_export), cmocka_unit_test(settings),       cmocka_unit_test(bad_requests),
        cmocka_unit_test(bad_config),      cmocka_unit_test(optimiser),      cmocka_unit_test(fuzz_bodies),
    };
    return cmocka_run_group_tests(tests, setup, NULL);
}
