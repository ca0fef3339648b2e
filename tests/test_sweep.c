/* Sweeps: vehicle keys by path (and every error), concurrent laps bitwise equal to serial ones, sweep rows
 * independent of the worker count and equal to laps run by hand, Latin-hypercube strata, and the spec's
 * error paths. */
#define _POSIX_C_SOURCE 200809L
#include "rbl_test.h"

#include <pthread.h>
#include <stdlib.h>

#include "rbl_path.h"
#include "rbl_profile.h"
#include "rbl_road.h"
#include "rbl_sweep.h"
#include "rbl_synth.h"
#include "rbl_vehicle.h"
#include "rbl_vehicle_keys.h"

/* ---- keys ---- */

static void keys_set_get(void **state) {
    (void)state;
    rbl_vehicle_def d = rbl_vehicle_def_default();
    rbl_error e;
    double v;
    assert_int_equal(rbl_vehicle_key_set(&d, "chassis.mass", 262.5, NULL, &e), RBL_OK);
    assert_true(d.mass == 262.5);
    assert_int_equal(rbl_vehicle_key_get(&d, "chassis.mass", &v, NULL, &e), RBL_OK);
    assert_true(v == 262.5);
    assert_int_equal(rbl_vehicle_key_set(&d, "transmission.gear_ratios[2]", 1.5, NULL, &e), RBL_OK);
    assert_true(d.gear_ratio[2] == 1.5);
    /* contact_min_g is in g in the file, m/s^2 inside */
    assert_int_equal(rbl_vehicle_key_set(&d, "envelope.contact_min_g", 0.1, NULL, &e), RBL_OK);
    assert_near(d.contact_min, 0.1 * d.gravity, 1e-15);
    assert_int_equal(rbl_vehicle_key_get(&d, "envelope.contact_min_g", &v, NULL, &e), RBL_OK);
    assert_near(v, 0.1, 1e-15);
    /* every error names the key */
    static const char *const bad[][2] = {{"chassis.mas", "unknown vehicle key 'chassis.mas'"},
                                         {"transmission.gear_ratios", "is a list of 5 entries"},
                                         {"transmission.gear_ratios[5]", "the list has 5 entries"},
                                         {"chassis.mass[0]", "is not a list"},
                                         {"gravity", "'gravity' cannot change alone"},
                                         {"ggv.mass", "is not a key of a motorcycle vehicle"}};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; ++k) {
        assert_int_equal(rbl_vehicle_key_set(&d, bad[k][0], 1.0, "v.yaml", &e), RBL_ERR_VALUE);
        if (!strstr(e.what, bad[k][1])) fail_msg("key %s: '%s' lacks '%s'", bad[k][0], e.what, bad[k][1]);
        assert_string_equal(e.file, "v.yaml");
    }
    assert_int_equal(rbl_vehicle_key_set(&d, "chassis.mass", NAN, NULL, &e), RBL_ERR_VALUE);
    /* the parameters of the Supersport: 30, 34 with the body; the documented steps */
    char names[64][RBL_VEHICLE_KEY_LEN];
    rbl_vehicle_def s = rbl_vehicle_def_default();
    assert_int_equal(rbl_vehicle_key_parameters(&s, 0, names, 64), 30);
    assert_int_equal(rbl_vehicle_key_parameters(&s, 1, names, 64), 34);
    assert_string_equal(names[0], "chassis.mass");
    assert_true(rbl_vehicle_key_step(&s, "chassis.mass") == 5.0);
    assert_true(rbl_vehicle_key_step(&s, "tyres.mu_y") == 0.05);
    assert_near(rbl_vehicle_key_step(&s, "jerk.beta0_xa"), 0.05 * fabs(s.jerk_beta0_xa), 1e-15);
    assert_string_equal(rbl_vehicle_key_unit("transmission.gear_ratios[1]"), "-");
}

/* ---- concurrent laps ---- */

#define THREADS 4
#define LAPS 6

typedef struct lap_job {
    const rbl_road *road;
    int first;                 /* laps first, first + THREADS, ... of the LAPS x 3 Levels x 2 integrators */
    double lap_time[LAPS * 6];
    double *v[LAPS * 6];       /* copies of the speed arrays */
    size_t count;
} lap_job;

/* Lap j: vehicle mass 230 + 10 (j % LAPS), Level (j / LAPS) % 3, integrator grid or CVODE (j / 3 LAPS). */
static void run_lap(const rbl_road *road, int j, double *lap_time, double **v, size_t *count) {
    rbl_vehicle_def d = rbl_vehicle_def_default();
    d.mass = 230.0 + 10.0 * (j % LAPS);
    rbl_vehicle *veh = rbl_vehicle_create(&d);
    rbl_path_options po = rbl_path_options_default();
    po.step = 2.0;
    rbl_path *path = NULL;
    rbl_error e;
    assert_int_equal(rbl_path_create(road, NULL, NULL, 0, &po, &path, &e), RBL_OK);
    rbl_profile_options o = rbl_profile_options_default();
    o.jerk = (rbl_jerk_level)((j / LAPS) % 3);
    o.integrator = j / (3 * LAPS) ? RBL_INTEGRATOR_CVODE : RBL_INTEGRATOR_GRID;
    rbl_profile *prof = rbl_profile_create(path, veh, &o);
    assert_non_null(prof);
    assert_int_equal(rbl_profile_run(prof, &e), RBL_OK);
    const rbl_lap *lap = rbl_profile_lap(prof);
    *lap_time = lap->lap_time;
    *count = lap->count;
    *v = malloc(lap->count * sizeof **v);
    memcpy(*v, lap->v, lap->count * sizeof **v);
    rbl_profile_destroy(prof);
    rbl_path_destroy(path);
    rbl_vehicle_destroy(veh);
}

static void *lap_thread(void *arg) {
    lap_job *job = arg;
    for (int j = job->first; j < LAPS * 6; j += THREADS)
        run_lap(job->road, j, &job->lap_time[j], &job->v[j], &job->count);
    return NULL;
}

static rbl_road *test_road(void) {
    synth sy = synth_circuit3d();
    rbl_ribbon_node *nd = synth_nodes(&sy, 500);
    rbl_road *road = NULL;
    rbl_error e;
    assert_int_equal(rbl_road_create(nd, 500, 1, sy.length, &road, &e), RBL_OK);
    free(nd);
    return road;
}

/* laps on 4 threads at once (one road shared, own vehicle, path and profile each) are bitwise the laps run
 * one after the other */
static void concurrent_laps_bitwise(void **state) {
    (void)state;
    rbl_road *road = test_road();
    static lap_job jobs[THREADS];
    pthread_t th[THREADS];
    for (int k = 0; k < THREADS; ++k) {
        memset(&jobs[k], 0, sizeof jobs[k]);
        jobs[k].road = road;
        jobs[k].first = k;
        assert_int_equal(pthread_create(&th[k], NULL, lap_thread, &jobs[k]), 0);
    }
    for (int k = 0; k < THREADS; ++k) pthread_join(th[k], NULL);
    int compared = 0;
    for (int j = 0; j < LAPS * 6; ++j) {
        double t;
        double *v;
        size_t n;
        run_lap(road, j, &t, &v, &n);
        const lap_job *job = &jobs[j % THREADS];
        if (memcmp(&t, &job->lap_time[j], sizeof t) != 0)
            fail_msg("lap %d: concurrent %.17g, serial %.17g", j, job->lap_time[j], t);
        assert_int_equal(memcmp(v, job->v[j], n * sizeof *v), 0);
        free(v);
        free(job->v[j]);
        ++compared;
    }
    assert_int_equal(compared, LAPS * 6);
    /* and the laps differ from each other (a heavier bike is slower), so the comparison means something */
    assert_true(jobs[1].lap_time[1] > jobs[0].lap_time[0]);
    rbl_road_destroy(road);
}

/* ---- sweeps ---- */

static const char *test_ribbon(char *buf, size_t size) {
    rbl_road *road = test_road();
    rbl_error e;
    rbl_tmp("sweep_road.csv", buf, size);
    assert_int_equal(rbl_road_write(road, buf, 0.0, &e), RBL_OK);
    rbl_road_destroy(road);
    return buf;
}

static void base_def(rbl_sweep_def *d, const char *ribbon) {
    rbl_sweep_def_init(d);
    snprintf(d->circuits[0].name, sizeof d->circuits[0].name, "c3d");
    snprintf(d->circuits[0].ribbon, sizeof d->circuits[0].ribbon, "%s", ribbon);
    d->circuits[0].build = rbl_road_build_options_default();
    d->circuit_count = 1;
    snprintf(d->vehicles[0].name, sizeof d->vehicles[0].name, "ss");
    snprintf(d->vehicles[0].file, sizeof d->vehicles[0].file, "%s/examples/vehicles/supersport.yaml", RBL_SOURCE_DIR);
    d->vehicle_count = 1;
    d->step = 2.0;
}

typedef struct collected {
    size_t count;
    char **rows;
} collected;

static void collect(void *ctx, size_t id, const char *line) {
    collected *c = ctx;
    assert_true(id < c->count);
    assert_null(c->rows[id]);
    c->rows[id] = strdup(line);
}

static collected run_all(const rbl_sweep *sw, int jobs) {
    collected c = {rbl_sweep_case_count(sw), NULL};
    c.rows = calloc(c.count, sizeof *c.rows);
    size_t *ids = malloc(c.count * sizeof *ids);
    /* in reverse order: the order must not matter either */
    for (size_t k = 0; k < c.count; ++k) ids[k] = c.count - 1 - k;
    rbl_sweep_hooks h = {collect, NULL, &c, 0.01};
    rbl_error e;
    assert_int_equal(rbl_sweep_run(sw, ids, c.count, jobs, NULL, &h, &e), RBL_OK);
    free(ids);
    return c;
}

/* a row without its last column (the run time) */
static size_t row_body(const char *row) { return (size_t)(strrchr(row, ',') - row); }

static double column(const char *row, int col) {
    const char *p = row;
    for (int k = 0; k < col; ++k) p = strchr(p, ',') + 1;
    return strtod(p, NULL);
}

/* rows on 1 and 3 workers (cases taken in reverse) are identical but for the run time; a row's lap time is
 * bitwise the lap run by hand; the sectors add up to the lap */
static void sweep_rows(void **state) {
    (void)state;
    char ribbon[512];
    test_ribbon(ribbon, sizeof ribbon);
    rbl_sweep_def d;
    base_def(&d, ribbon);
    d.axis_count = 2;
    snprintf(d.axes[0].key, sizeof d.axes[0].key, "chassis.mass");
    d.axes[0].value_count = 3;
    d.axes[0].values[0] = 245;
    d.axes[0].values[1] = 255;
    d.axes[0].values[2] = 265;
    snprintf(d.axes[1].key, sizeof d.axes[1].key, "tyres.mu_y");
    d.axes[1].value_count = 2;
    d.axes[1].values[0] = 1.08;
    d.axes[1].values[1] = 1.18;
    d.level_count = 2;
    d.levels[1] = RBL_JERK_LONG;
    rbl_sweep *sw = NULL;
    rbl_error e;
    assert_int_equal(rbl_sweep_create(&d, "test", &sw, &e), RBL_OK);
    assert_int_equal(rbl_sweep_case_count(sw), 12);
    collected a = run_all(sw, 1), b = run_all(sw, 3);
    for (size_t k = 0; k < a.count; ++k) {
        assert_non_null(a.rows[k]);
        assert_non_null(b.rows[k]);
        assert_int_equal(row_body(a.rows[k]), row_body(b.rows[k]));
        assert_memory_equal(a.rows[k], b.rows[k], row_body(a.rows[k]));
    }
    /* case 9: Level 1 (the second level), mass 265 (point 4 of 6: mass index 2, mu index 0) */
    rbl_sweep_case c;
    rbl_sweep_case_get(sw, 10, &c);
    assert_int_equal(c.level, 1);
    assert_int_equal(c.point, 4);
    assert_true(rbl_sweep_case_value(sw, 10, 0) == 265.0);
    assert_true(rbl_sweep_case_value(sw, 10, 1) == 1.08);
    rbl_vehicle_def vd;
    assert_int_equal(rbl_vehicle_def_load(d.vehicles[0].file, &vd, &e), RBL_OK);
    vd.mass = 265.0;
    vd.mu_y = 1.08;
    rbl_vehicle *veh = rbl_vehicle_create(&vd);
    rbl_road *road = NULL;
    assert_int_equal(rbl_road_read(ribbon, -1, &road, &e), RBL_OK);
    rbl_path_options po = rbl_path_options_default();
    po.step = 2.0;
    rbl_path *path = NULL;
    assert_int_equal(rbl_path_create(road, NULL, NULL, 0, &po, &path, &e), RBL_OK);
    rbl_profile_options o = rbl_profile_options_default();
    o.jerk = RBL_JERK_LONG;
    o.integrator = RBL_INTEGRATOR_GRID;
    rbl_profile *prof = rbl_profile_create(path, veh, &o);
    assert_int_equal(rbl_profile_run(prof, &e), RBL_OK);
    double T = rbl_profile_lap(prof)->lap_time;
    double row_T = column(a.rows[10], 8);
    if (T != row_T) fail_msg("case 10: row %.17g, by hand %.17g", row_T, T);
    double sum = column(a.rows[10], 9) + column(a.rows[10], 10) + column(a.rows[10], 11);
    assert_rel(sum, T, 1e-13);
    /* a heavier bike is slower, more grip faster */
    assert_true(column(a.rows[4], 8) > column(a.rows[0], 8));
    assert_true(column(a.rows[1], 8) < column(a.rows[0], 8));
    for (size_t k = 0; k < a.count; ++k) {
        free(a.rows[k]);
        free(b.rows[k]);
    }
    free(a.rows);
    free(b.rows);
    rbl_profile_destroy(prof);
    rbl_path_destroy(path);
    rbl_road_destroy(road);
    rbl_vehicle_destroy(veh);
    rbl_vehicle_def_free(&vd);
    rbl_sweep_destroy(sw);
}

/* Latin hypercube: every stratum of every axis used exactly once; the same seed gives the same points */
static void lhs_strata(void **state) {
    (void)state;
    char ribbon[512];
    test_ribbon(ribbon, sizeof ribbon);
    rbl_sweep_def d;
    base_def(&d, ribbon);
    d.sampling = RBL_SAMPLING_LHS;
    d.sample_count = 10;
    d.seed = 7;
    d.axis_count = 2;
    snprintf(d.axes[0].key, sizeof d.axes[0].key, "chassis.mass");
    d.axes[0].from = 240;
    d.axes[0].to = 270;
    snprintf(d.axes[1].key, sizeof d.axes[1].key, "engine.torque_scale");
    d.axes[1].from = 0.9;
    d.axes[1].to = 1.1;
    rbl_sweep *s1 = NULL, *s2 = NULL, *s3 = NULL;
    rbl_error e;
    assert_int_equal(rbl_sweep_create(&d, "lhs", &s1, &e), RBL_OK);
    assert_int_equal(rbl_sweep_create(&d, "lhs", &s2, &e), RBL_OK);
    d.seed = 8;
    assert_int_equal(rbl_sweep_create(&d, "lhs", &s3, &e), RBL_OK);
    assert_int_equal(rbl_sweep_case_count(s1), 10);
    for (size_t a = 0; a < 2; ++a) {
        int used[10] = {0};
        double lo = d.axes[a].from, hi = d.axes[a].to;
        for (size_t id = 0; id < 10; ++id) {
            double x = rbl_sweep_case_value(s1, id, a);
            assert_true(x >= lo && x < hi);
            used[(int)floor((x - lo) / (hi - lo) * 10.0)]++;
            assert_true(x == rbl_sweep_case_value(s2, id, a));
        }
        for (int k = 0; k < 10; ++k) assert_int_equal(used[k], 1);
    }
    assert_true(rbl_sweep_case_value(s1, 0, 0) != rbl_sweep_case_value(s3, 0, 0));
    assert_true(rbl_sweep_hash(s1) == rbl_sweep_hash(s2));
    assert_true(rbl_sweep_hash(s1) != rbl_sweep_hash(s3));
    rbl_sweep_destroy(s1);
    rbl_sweep_destroy(s2);
    rbl_sweep_destroy(s3);
}

/* ---- spec errors ---- */

static void expect_spec_error(const char *name, const char *yaml, rbl_status status, const char *text) {
    char path[512], ribbon[512];
    test_ribbon(ribbon, sizeof ribbon);
    rbl_tmp(name, path, sizeof path);
    char full[4096];
    snprintf(full, sizeof full, yaml, ribbon, RBL_SOURCE_DIR);
    rbl_write_text(path, full);
    rbl_sweep_def d;
    rbl_error e;
    rbl_error_clear(&e);
    rbl_sweep *sw = NULL;
    rbl_status st = rbl_sweep_def_load(path, &d, &e);
    if (!st) st = rbl_sweep_create(&d, path, &sw, &e);
    rbl_sweep_def_free(&d);
    rbl_sweep_destroy(sw);
    char line[2048];
    rbl_error_format(&e, line, sizeof line);
    if (st != status || !strstr(line, text) || ((status == RBL_ERR_VALUE || status == RBL_ERR_FORMAT) && !strstr(line, path)))
        fail_msg("%s: status %d, message '%s', expected status %d with '%s'", name, st, line, status, text);
}

#define HEAD "circuits:\n  - name: c\n    ribbon: %s\nvehicles:\n  - file: %s/examples/vehicles/supersport.yaml\n"
static void spec_errors(void **state) {
    (void)state;
    expect_spec_error("e_key.yaml", HEAD "axes:\n  - key: chassis.mas\n    values: [1]\n", RBL_ERR_VALUE,
                      "unknown vehicle key 'chassis.mas'");
    expect_spec_error("e_value.yaml", HEAD "axes:\n  - key: chassis.mass\n    values: [250, -3]\n", RBL_ERR_VALUE,
                      "point 1 (chassis.mass = -3) of vehicle supersport: chassis.mass = -3, expected 20 <= chassis.mass <= 5000 kg");
    expect_spec_error("e_level.yaml", HEAD "levels: [1, 3]\n", RBL_ERR_VALUE, "levels[1] = '3'");
    expect_spec_error("e_model.yaml", HEAD "road_models: [3D]\n", RBL_ERR_VALUE, "road_models[0] = '3D'");
    expect_spec_error("e_line.yaml", HEAD "lines: [fixed, fixed]\n", RBL_ERR_VALUE, "lines[1] = 'fixed' repeats");
    expect_spec_error("e_unknown.yaml", HEAD "colour: red\n", RBL_ERR_FORMAT, "colour");
    expect_spec_error("e_range.yaml", HEAD "axes:\n  - key: chassis.mass\n    values: [1]\n    from: 2\n", RBL_ERR_VALUE,
                      "axes[0] (chassis.mass): values with from/to/count/step");
    expect_spec_error("e_count.yaml", HEAD "axes:\n  - key: chassis.mass\n    from: 250\n    to: 260\n    count: 0\n",
                      RBL_ERR_VALUE, "axes[0].count = 0");
    expect_spec_error("e_lhs.yaml", HEAD "sampling: lhs\naxes:\n  - key: chassis.mass\n    from: 250\n    to: 260\n",
                      RBL_ERR_VALUE, "samples missing");
    expect_spec_error("e_lhs_values.yaml", HEAD "sampling: lhs\nsamples: 4\naxes:\n  - key: chassis.mass\n    values: [1]\n",
                      RBL_ERR_VALUE, "axes[0] (chassis.mass) with lhs/random sampling");
    expect_spec_error("e_sectors.yaml", HEAD "step: 2\n", RBL_OK, "");
    expect_spec_error("e_step.yaml", HEAD "step: 0\n", RBL_ERR_VALUE, "step = 0");
    expect_spec_error("e_sector_far.yaml",
                      "circuits:\n  - name: c\n    ribbon: %s\n    sectors: [500, 90000]\nvehicles:\n  - file: "
                      "%s/examples/vehicles/supersport.yaml\n",
                      RBL_ERR_VALUE, "circuits[0].sectors[1] = 90000 m");
    expect_spec_error("e_both.yaml",
                      "circuits:\n  - name: c\n    ribbon: %s\n    edges: [a.kml, b.kml]\nvehicles:\n  - file: "
                      "%s/examples/vehicles/supersport.yaml\n",
                      RBL_ERR_VALUE, "circuits[0] (c): both ribbon and edges");
    expect_spec_error("e_no_vehicles.yaml", "circuits:\n  - name: c\n    ribbon: %s\n# %s\n", RBL_ERR_VALUE,
                      "vehicles has 0 entries");
    expect_spec_error("e_missing_file.yaml",
                      "circuits:\n  - name: c\n    ribbon: %s.missing\nvehicles:\n  - file: %s/examples/vehicles/supersport.yaml\n",
                      RBL_ERR_IO, "sweep_road.csv.missing: cannot open");
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(keys_set_get),
        cmocka_unit_test(concurrent_laps_bitwise),
        cmocka_unit_test(sweep_rows),
        cmocka_unit_test(lhs_strata),
        cmocka_unit_test(spec_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
