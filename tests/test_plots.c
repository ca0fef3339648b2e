/* sim/ plots and reports: corners from the curvature of an exact circuit (count, direction, apexes, angles),
 * zone gains that sum to the lap's difference, the units, and every lap figure checked through the record of
 * what it drew (axes, labels with units and signs, ranges against the lap's own numbers, non-empty series,
 * legends outside the box), in both unit systems; the one-page report as PDF (one page) and HTML (self-contained). */
#include "rbl_test.h"

#include <stdlib.h>

#include "rbl_corners.h"
#include "rbl_csv.h"
#include "rbl_lap_figures.h"
#include "rbl_math.h"
#include "rbl_plot.h"
#include "rbl_report.h"
#include "rbl_synth.h"

/* the exact rounded rectangle of rbl_synth.h: four 90-degree right-handers of 90 m */
static void corners_of_the_rounded_rectangle(void **state) {
    (void)state;
    synth sy = synth_circuit_tight();
    size_t n = (size_t)sy.length;
    double *x = malloc(n * sizeof *x), *k = malloc(n * sizeof *k);
    for (size_t i = 0; i < n; ++i) {
        x[i] = (double)i;
        double h = 0.01;
        k[i] = -(sy.theta(x[i] + h, sy.par) - sy.theta(x[i] - h, sy.par)) / (2 * h); /* left + */
    }
    rbl_corner c[8];
    size_t nc = rbl_corners_detect(x, k, n, sy.length, NULL, c, 8);
    assert_int_equal(nc, 4);
    /* apexes in the middle of each arc: A + l/2, A + l + B + l/2, ... */
    const double A = 250.0, B = 120.0, l = 90.0, apex[4] = {A + l / 2, A + l + B + l / 2, 2 * A + B + 2.5 * l, 2 * A + 2 * B + 3.5 * l};
    for (int q = 0; q < 4; ++q) {
        assert_int_equal(c[q].number, q + 1);
        assert_int_equal(c[q].direction, -1);
        assert_near(c[q].apex, apex[q], 1.5);
        /* the heading change inside the corner: all of the 90 degrees but the tails below the threshold */
        assert_true(c[q].angle > 0.95 * 0.5 * RBL_PI && c[q].angle < 0.5 * RBL_PI + 1e-3);
        /* smoothstep heading: the peak curvature is 1.5 times the mean (pi/2)/l, a little less after smoothing */
        assert_near(c[q].min_radius, l / (0.75 * RBL_PI), 4.0);
    }
    /* the zones tile the lap, and the gains of any dt sum to its change over the lap */
    double dt[1101], gain[4], sum = 0.0;
    for (int i = 0; i <= 1100; ++i) dt[i] = 0.3 * sin(0.02 * i) + 1e-4 * i;
    rbl_corner_gains(c, 4, sy.length, dt, 1101, 1.0, gain);
    for (int q = 0; q < 4; ++q) sum += gain[q];
    assert_near(sum, dt[1100] - dt[0], 1e-9);
    double from, to, prev_to = 0.0;
    for (size_t q = 0; q < 4; ++q) {
        rbl_corner_zone(c, 4, q, sy.length, sy.length, &from, &to);
        if (q) assert_near(from, prev_to, 1e-9);
        prev_to = to;
    }
    rbl_corner_zone(c, 4, 0, sy.length, sy.length, &from, &to);
    assert_near(prev_to - sy.length, from, 1e-9);
    /* mirrored: the same corners, left-handers */
    for (size_t i = 0; i < n; ++i) k[i] = -k[i];
    assert_int_equal(rbl_corners_detect(x, k, n, sy.length, NULL, c, 8), 4);
    for (int q = 0; q < 4; ++q) assert_int_equal(c[q].direction, 1);
    /* a fast kink (R 200 m, 20 degrees) is not a corner; a long sweeper (R 400 m, 60 degrees) is */
    for (size_t i = 0; i < n; ++i) k[i] = (x[i] > 100 && x[i] < 100 + 200 * 0.349) ? 1.0 / 200.0 : 0.0;
    assert_int_equal(rbl_corners_detect(x, k, n, sy.length, NULL, c, 8), 0);
    for (size_t i = 0; i < n; ++i) k[i] = (x[i] > 100 && x[i] < 100 + 400 * 1.047) ? 1.0 / 400.0 : 0.0;
    rbl_corner_options o = rbl_corner_options_default();
    o.kappa_min = 1.0 / 500.0;
    assert_int_equal(rbl_corners_detect(x, k, n, sy.length, &o, c, 8), 1);
    free(x);
    free(k);
}

static void units_and_signs(void **state) {
    (void)state;
    rbl_units u;
    assert_int_equal(rbl_units_parse("kmh", &u), 0);
    assert_int_equal(u, RBL_UNITS_KMH);
    assert_near(rbl_units_speed(u, 10.0), 36.0, 1e-12);
    assert_near(rbl_units_accel(u, 9.80665), 1.0, 1e-12);
    assert_string_equal(rbl_units_speed_label(u), "km/h");
    assert_int_equal(rbl_units_parse("si", &u), 0);
    assert_near(rbl_units_speed(u, 10.0), 10.0, 0.0);
    assert_string_equal(rbl_units_accel_label(u), "m/s^2");
    assert_int_not_equal(rbl_units_parse("mph", &u), 0);
    assert_non_null(strstr(RBL_PLOT_LEFT, "left +"));
}

/* ---- the lap figures on the exact circuit ---- */

typedef struct lapfix {
    rbl_sim_run run;
    char vehicle_path[600];
} lapfix;

static void lap_setup(lapfix *f) {
    memset(f, 0, sizeof *f);
    synth sy = synth_circuit_tight();
    rbl_ribbon_node *nd = synth_nodes(&sy, 1000);
    rbl_error e;
    assert_int_equal(rbl_road_create(nd, 1000, 1, sy.length, &f->run.road, &e), RBL_OK);
    free(nd);
    char *p = f->vehicle_path;
    snprintf(p, sizeof f->vehicle_path, "%s/examples/vehicles/supersport.yaml", RBL_SOURCE_DIR);
    rbl_vehicle_def d;
    assert_int_equal(rbl_vehicle_def_load(p, &d, &e), RBL_OK);
    f->run.vehicle = rbl_vehicle_create(&d);
    rbl_vehicle_def_free(&d);
    rbl_path_options po = rbl_path_options_default();
    assert_int_equal(rbl_path_create(f->run.road, NULL, NULL, 0, &po, &f->run.path, &e), RBL_OK);
    rbl_profile_options o = rbl_profile_options_default();
    o.integrator = RBL_INTEGRATOR_GRID;
    f->run.profile = rbl_profile_create(f->run.path, f->run.vehicle, &o);
    rbl_sim_inputs_default(&f->run.inputs);
    f->run.inputs.road_path = "synthetic.csv";
    f->run.inputs.vehicle_path = p;
    assert_int_equal(rbl_profile_run(f->run.profile, &e), RBL_OK);
}

static const rbl_plot_record *find(const rbl_plot_log *log, const char *file_part, const char *kind, int nth) {
    for (size_t i = 0; i < log->count; ++i)
        if (strstr(log->record[i].file, file_part) && strcmp(log->record[i].kind, kind) == 0 && nth-- == 0) return &log->record[i];
    print_error("no %s record #%d in a file named *%s*\n", kind, nth, file_part);
    fail();
    return &log->record[0]; /* not reached */
}

static void check_figures(rbl_units units) {
    lapfix f;
    lap_setup(&f);
    const rbl_lap *lap = rbl_profile_lap(f.run.profile);
    rbl_plot_log *log = calloc(1, sizeof *log);
    rbl_plot_options o = rbl_plot_options_default();
    o.units = units;
    o.format = RBL_PLOT_SVG;
    o.log = log;
    char dir[600];
    rbl_tmp(units == RBL_UNITS_SI ? "plots_si" : "plots_kmh", dir, sizeof dir);
    rbl_error e;
    assert_int_equal(rbl_sim_plots(&f.run, lap, dir, "lap", &o, NULL, 0, &e), RBL_OK);
    const char *su = units == RBL_UNITS_SI ? "[m/s]" : "[km/h]", *au = units == RBL_UNITS_SI ? "[m/s^2]" : "[g]";
    double vk = rbl_units_speed(units, 1.0), ak = rbl_units_accel(units, 1.0);
    /* the speed stack: speed and V_lim with the 4 corners marked, lean (left +), gear, engine speed, limit band */
    const rbl_plot_record *r = find(log, "lap_speed", "chart", 0);
    assert_non_null(strstr(r->ylabel, su));
    assert_int_equal(r->series_count, 2);
    assert_int_equal((int)r->points[0], (int)lap->count);
    assert_int_equal(r->marker_count, 4);
    assert_true(r->legend_outside);
    assert_true(r->y1 >= vk * lap->v_max && r->y0 <= vk * lap->v_min);
    assert_true(r->y1 < 1.5 * vk * lap->v_max);
    r = find(log, "lap_speed", "chart", 1);
    assert_non_null(strstr(r->ylabel, "lean [deg] (left +)"));
    assert_true(r->points[0] == lap->count && r->y0 < -30.0 && r->y1 < 10.0); /* right-handers: leaning right */
    r = find(log, "lap_speed", "chart", 2);
    assert_string_equal(r->ylabel, "gear");
    r = find(log, "lap_speed", "chart", 3);
    assert_non_null(strstr(r->ylabel, "krpm"));
    r = find(log, "lap_speed", "band", 0);
    assert_true(r->series_count >= 2 && r->legend_outside);
    size_t covered = 0;
    for (int k = 0; k < r->series_count; ++k) covered += r->points[k];
    assert_int_equal((int)covered, (int)lap->count);
    /* the maps: the line, both edges, the start line and direction, the four corner numbers */
    static const char *const maps[3] = {"lap_map.", "lap_map_gear", "lap_map_limit"};
    for (int m = 0; m < 3; ++m) {
        r = find(log, maps[m], "map", 0);
        assert_string_equal(r->xlabel, "x east [m]");
        assert_true(r->series_count >= 4);
        assert_int_equal((int)r->points[0], (int)lap->count);
        assert_string_equal(r->labels[1], "left edge");
        assert_string_equal(r->labels[2], "right edge");
        assert_string_equal(r->labels[3], "start line and direction");
        assert_int_equal(r->marker_count, 4);
        assert_true(r->legend_outside);
        /* the box holds the whole circuit: straights of 250 m (north) and 120 m (east) joined by arcs of about
         * 57 m radius, 364 m x 234 m, with the edges 5 m out */
        assert_true(r->y1 - r->y0 > 374.0 && r->x1 - r->x0 > 244.0);
    }
    /* g-g-g: three speed bands, each with its points and two envelope outlines */
    r = find(log, "lap_gg", "chart", 0);
    assert_int_equal(r->series_count, 9);
    assert_non_null(strstr(r->xlabel, au));
    assert_non_null(strstr(r->xlabel, "(left +)"));
    size_t pts = 0;
    for (int k = 0; k < 9; k += 3) {
        pts += r->points[k];
        assert_int_equal((int)r->points[k + 1], 181);
        assert_non_null(strstr(r->labels[k + 1], "envelope"));
    }
    assert_int_equal((int)pts, (int)lap->count);
    double aymax = 0.0;
    for (size_t i = 0; i < lap->count; ++i) aymax = fmax(aymax, fabs(lap->ay_tilde[i]));
    /* right-handers: the lap's points to the right (negative), the envelope as far to the left */
    assert_true(r->x0 <= -ak * aymax && r->x1 >= 0.5 * ak * aymax);
    /* loads, road, the sector table (three sectors and the lap) */
    r = find(log, "lap_loads", "chart", 0);
    assert_string_equal(r->ylabel, "load [N]");
    assert_true(r->points[0] == lap->count && r->points[1] == lap->count);
    r = find(log, "lap_road", "chart", 1);
    assert_string_equal(r->ylabel, "angle [deg]");
    r = find(log, "lap_sectors", "table", 0);
    assert_int_equal((int)r->points[0], 4);
    /* the sector CSV: the sectors' times sum to the lap */
    char p[700];
    snprintf(p, sizeof p, "%s/lap_sectors.csv", dir);
    rbl_csv csv;
    assert_int_equal(rbl_csv_read(p, &csv, &e), RBL_OK);
    double sum = 0.0, v;
    int ic = rbl_csv_column(&csv, "time [s]");
    for (size_t row = 0; row < 3; ++row) {
        assert_int_equal(rbl_csv_number(&csv, row, (size_t)ic, &v, &e), RBL_OK);
        sum += v;
    }
    assert_near(sum, lap->lap_time, 3e-3);
    rbl_csv_free(&csv);
    free(log);
    rbl_sim_free(&f.run);
}

static void lap_figures_kmh(void **state) {
    (void)state;
    check_figures(RBL_UNITS_KMH);
}

static void lap_figures_si(void **state) {
    (void)state;
    check_figures(RBL_UNITS_SI);
}

/* count occurrences of needle in a file */
static int count_in(const char *path, const char *needle) {
    char *text = NULL;
    size_t len = 0;
    rbl_error e;
    if (rbl_read_file(path, &text, &len, &e)) return -1;
    int k = 0;
    size_t nl = strlen(needle);
    for (size_t i = 0; i + nl <= len; ++i) k += memcmp(text + i, needle, nl) == 0;
    free(text);
    return k;
}

static void one_page_report(void **state) {
    (void)state;
    lapfix f;
    lap_setup(&f);
    const rbl_lap *lap = rbl_profile_lap(f.run.profile);
    rbl_plot_log *log = calloc(1, sizeof *log);
    rbl_plot_options o = rbl_plot_options_default();
    o.log = log;
    rbl_table t;
    rbl_sim_summary_table(&f.run, lap, o.units, &t);
    char pdf[600], html[600];
    rbl_tmp("report.pdf", pdf, sizeof pdf);
    rbl_tmp("report.html", html, sizeof html);
    rbl_error e;
    const char *extra[] = {"a warning of the caller", NULL};
    assert_int_equal(rbl_sim_report(pdf, "test", &f.run, lap, &t, extra, &o, NULL, 0, &e), RBL_OK);
    /* one page, with the four panels and the three tables drawn on it */
    assert_int_equal(count_in(pdf, "/Type /Page\n") + count_in(pdf, "/Type /Page "), 1);
    size_t tables = 0, panels = 0;
    for (size_t i = 0; i < log->count; ++i) {
        tables += strcmp(log->record[i].kind, "table") == 0;
        panels += strcmp(log->record[i].kind, "map") == 0;
    }
    assert_int_equal((int)tables, 3);
    assert_int_equal((int)panels, 2);
    /* HTML: self-contained, the four panels embedded, the tables and the warning as text */
    assert_int_equal(rbl_sim_report(html, "test", &f.run, lap, &t, extra, &o, NULL, 0, &e), RBL_OK);
    assert_int_equal(count_in(html, "data:image/png;base64,"), 4);
    assert_int_equal(count_in(html, "<table>"), 3);
    assert_int_equal(count_in(html, "a warning of the caller"), 1);
    assert_int_equal(count_in(html, "src=\"http"), 0);
    char bad[600];
    rbl_tmp("report.docx", bad, sizeof bad);
    assert_int_equal(rbl_sim_report(bad, "test", &f.run, lap, &t, NULL, &o, NULL, 0, &e), RBL_ERR_USAGE);
    assert_int_equal(access(bad, F_OK), -1);
    free(log);
    rbl_sim_free(&f.run);
}

/* the first API still draws, with its legend outside the box */
static void first_api(void **state) {
    (void)state;
    double x[3] = {0, 1, 2}, y[3] = {1, 2, 1};
    rbl_series s[1] = {{x, y, 3, "a series", 0}};
    char p[600];
    rbl_tmp("first_api.png", p, sizeof p);
    rbl_error e;
    assert_int_equal(rbl_plot_lines(p, RBL_PLOT_PNG, "t", "x [m]", "y [m]", s, 1, &e), RBL_OK);
    assert_true(count_in(p, "PNG") >= 1);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(corners_of_the_rounded_rectangle),
        cmocka_unit_test(units_and_signs),
        cmocka_unit_test(lap_figures_kmh),
        cmocka_unit_test(lap_figures_si),
        cmocka_unit_test(one_page_report),
        cmocka_unit_test(first_api),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
