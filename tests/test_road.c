/* road/: ribbon evaluation and file conventions, the identification fit on synthetic exact ribbons (with and
 * without noise), invariances, real data (TUM Bathurst, Las Vegas, Indianapolis, fastest-lap Mugello, Monza +
 * SRTM), and every bad-input error. */
#include "rbl_test.h"

#include <stdlib.h>

#include "rbl_csv.h"
#include "rbl_math.h"
#include "rbl_road.h"
#include "rbl_road_build.h"
#include "rbl_road_input.h"
#include "rbl_synth.h"

/* exact curvatures of a synthetic ribbon at s (§1.2) by central differences of the analytic angles */
static void exact_omega(const synth *sy, double s, double om[3], double ang[3]) {
    const double h = 1e-4;
    double th = sy->theta(s, sy->par), mu = sy->mu(s, sy->par), ph = sy->phi(s, sy->par);
    double dth = (sy->theta(s + h, sy->par) - sy->theta(s - h, sy->par)) / (2 * h);
    double dmu = (sy->mu(s + h, sy->par) - sy->mu(s - h, sy->par)) / (2 * h);
    double dph = (sy->phi(s + h, sy->par) - sy->phi(s - h, sy->par)) / (2 * h);
    om[0] = dph - dth * sin(mu);
    om[1] = dmu * cos(ph) + dth * cos(mu) * sin(ph);
    om[2] = dth * cos(mu) * cos(ph) - dmu * sin(ph);
    ang[0] = th;
    ang[1] = mu;
    ang[2] = ph;
}

typedef struct fit_errors {
    double length_rel, omega_rms[3], mu_rms, phi_rms, width_rms;
} fit_errors;

static void compare(const synth *sy, const rbl_road *road, fit_errors *fe) {
    double L = rbl_road_length(road);
    fe->length_rel = L / sy->length - 1.0;
    double acc[6] = {0};
    int n = 0;
    for (double s = 5.0; s < sy->length - 5.0; s += 2.0, ++n) {
        double om[3], ang[3];
        exact_omega(sy, s, om, ang);
        rbl_road_point p;
        rbl_road_eval(road, s * L / sy->length, &p, NULL);
        for (int k = 0; k < 3; ++k) acc[k] += rbl_sq(p.omega[k] - om[k]);
        acc[3] += rbl_sq(p.mu - ang[1]);
        acc[4] += rbl_sq(p.phi - ang[2]);
        acc[5] += rbl_sq(p.w_left + p.w_right - sy->width(s, sy->par));
    }
    for (int k = 0; k < 3; ++k) fe->omega_rms[k] = sqrt(acc[k] / n);
    fe->mu_rms = sqrt(acc[3] / n);
    fe->phi_rms = sqrt(acc[4] / n);
    fe->width_rms = sqrt(acc[5] / n);
}

static rbl_road *fit_synth(const synth *sy, size_t points, double noise, int flat, rbl_road_build_report *rep) {
    rbl_edges e;
    memset(&e, 0, sizeof e);
    synth_edges(sy, points, noise, &e.right, &e.left);
    e.right_count = e.left_count = points;
    e.has_z = 1;
    rbl_road_build_options o = rbl_road_build_options_default();
    o.open = !sy->closed;
    o.flat = flat;
    rbl_road *road = NULL;
    rbl_error err;
    rbl_status st = rbl_road_build(&e, &o, &road, rep, &err);
    if (st) fail_msg("fit failed: %s", err.what);
    rbl_edges_free(&e);
    return road;
}

/* a ribbon made from exact nodes reproduces the analytic curvatures (banked circle, §5.7-2) */
static void ribbon_eval_circle(void **state) {
    (void)state;
    double R = 40.0, phi = 5.3 * RBL_PI / 180.0;
    synth sy = synth_circle(R, phi);
    size_t n = 400;
    rbl_ribbon_node *nd = synth_nodes(&sy, n);
    rbl_road *road;
    rbl_error e;
    assert_int_equal(rbl_road_create(nd, n, 1, sy.length, &road, &e), RBL_OK);
    assert_int_equal(rbl_road_turns(road), 1);
    for (double s = 0.0; s < sy.length; s += 7.3) {
        rbl_road_point p;
        rbl_road_eval(road, s, &p, NULL);
        assert_near(p.omega[2], cos(phi) / R, 1e-9);
        assert_near(p.omega[1], sin(phi) / R, 1e-9);
        assert_near(p.omega[0], 0.0, 1e-9);
        /* the frame is orthonormal and right-handed: m = t x n */
        double m[3] = {p.t[1] * p.n[2] - p.t[2] * p.n[1], p.t[2] * p.n[0] - p.t[0] * p.n[2],
                       p.t[0] * p.n[1] - p.t[1] * p.n[0]};
        for (int k = 0; k < 3; ++k) assert_near(m[k], p.m[k], 1e-12);
    }
    /* projection of a surface point comes back to (s, n) */
    double P[3], s, nn, hgt;
    rbl_road_point_at(road, 100.0, 3.0, P);
    rbl_road_project(road, P, &s, &nn, &hgt);
    assert_near(s, 100.0, 1e-6);
    assert_near(nn, 3.0, 1e-6);
    assert_near(hgt, 0.0, 1e-6);
    rbl_road_destroy(road);
    free(nd);
}

/* files use TUM's signs: a banked right-hander, a crest and an uphill round-trip with the right signs */
static void file_conventions(void **state) {
    (void)state;
    synth sy = synth_circuit3d();
    size_t n = 1000;
    rbl_ribbon_node *nd = synth_nodes(&sy, n);
    rbl_road *road, *back;
    rbl_error e;
    assert_int_equal(rbl_road_create(nd, n, 1, sy.length, &road, &e), RBL_OK);
    char p[512];
    rbl_tmp("rbl_ribbon.csv", p, sizeof p);
    assert_int_equal(rbl_road_write(road, p, 0.0, &e), RBL_OK);
    assert_int_equal(rbl_road_read(p, -1, &back, &e), RBL_OK);
    assert_int_equal(rbl_road_closed(back), 1);
    /* the file closes the lap with the chord from the last to the first station: 1e-5 relative */
    assert_rel(rbl_road_length(back), rbl_road_length(road), 1e-5);
    for (double s = 0.0; s < sy.length; s += 13.7) {
        rbl_road_point a, b;
        rbl_road_eval(road, s, &a, NULL);
        rbl_road_eval(back, s, &b, NULL);
        for (int k = 0; k < 3; ++k) {
            assert_near(b.pos[k], a.pos[k], 1e-6);
            assert_near(b.omega[k], a.omega[k], 1e-6); /* the chord-closed period differs by 1e-5 relative */
        }
        assert_near(b.mu, a.mu, 1e-12);
        assert_near(b.phi, a.phi, 1e-12);
    }
    /* one known case per sign, read off the file: this circuit turns right (clockwise) with phi > 0
     * (banked for the right-hander) and climbs (mu > 0) over its first quarter */
    rbl_csv csv;
    assert_int_equal(rbl_csv_read(p, &csv, &e), RBL_OK);
    double *oz = malloc(csv.row_count * sizeof *oz), *ph = malloc(csv.row_count * sizeof *ph),
           *mu = malloc(csv.row_count * sizeof *mu), *z = malloc(csv.row_count * sizeof *z),
           *wr = malloc(csv.row_count * sizeof *wr);
    assert_int_equal(rbl_csv_column_numbers(&csv, "omega_z_radpm", oz, &e), RBL_OK);
    assert_int_equal(rbl_csv_column_numbers(&csv, "phi_rad", ph, &e), RBL_OK);
    assert_int_equal(rbl_csv_column_numbers(&csv, "mu_rad", mu, &e), RBL_OK);
    assert_int_equal(rbl_csv_column_numbers(&csv, "z_m", z, &e), RBL_OK);
    assert_int_equal(rbl_csv_column_numbers(&csv, "w_tr_right_m", wr, &e), RBL_OK);
    assert_true(oz[10] < 0.0);  /* TUM: omega_z > 0 for left turns; a right-hander is negative */
    assert_true(ph[10] > 0.0);  /* phi unchanged: right edge lower */
    assert_true(mu[100] < 0.0); /* TUM: mu > 0 downhill; uphill is negative */
    assert_true(z[100] > z[0]); /* z up: climbing */
    assert_true(wr[10] < 0.0);  /* the right edge at negative n */
    rbl_csv_free(&csv);
    free(oz);
    free(ph);
    free(mu);
    free(z);
    free(wr);
    /* ENU <-> NED is its own inverse */
    double enu[3] = {1.0, 2.0, 3.0}, ned[3], e2[3];
    rbl_enu_to_ned(enu, ned);
    assert_near(ned[0], 2.0, 0);
    assert_near(ned[1], 1.0, 0);
    assert_near(ned[2], -3.0, 0);
    rbl_ned_to_enu(ned, e2);
    for (int k = 0; k < 3; ++k) assert_near(e2[k], enu[k], 0);
    rbl_road_destroy(road);
    rbl_road_destroy(back);
    free(nd);
    unlink(p);
}

/* The fit on exact edges of a closed 3D circuit (1 m edge spacing). Tolerances: without noise the fit error
 * is the discretisation of the 2 m grid and the smoothing penalty: length 1e-4, curvatures a few 1e-5 1/m
 * against peaks of 7e-3 (Omega_z) and 1.3e-4 (Omega_y), angles 2e-3 rad, width 2 cm. With 5 cm noise
 * per coordinate (0.6 % of the half-width), the smoothing keeps curvature errors below about 10 % of the
 * smallest feature (Omega_y) and angle errors below 0.3 degree. */
static void fit_circuit_exact_and_noisy(void **state) {
    (void)state;
    synth sy = synth_circuit3d();
    rbl_road_build_report rep;
    fit_errors fe;
    rbl_road *road = fit_synth(&sy, 2000, 0.0, 0, &rep);
    compare(&sy, road, &fe);
    print_message("exact: length %.2e, Omega rms %.2e %.2e %.2e, mu %.2e, phi %.2e, width %.3f, %.3f s\n",
                  fe.length_rel, fe.omega_rms[0], fe.omega_rms[1], fe.omega_rms[2], fe.mu_rms, fe.phi_rms,
                  fe.width_rms, rep.seconds);
    assert_near(fe.length_rel, 0.0, 1e-4);
    assert_near(fe.omega_rms[2], 0.0, 5e-5);
    assert_near(fe.omega_rms[1], 0.0, 2e-5);
    assert_near(fe.omega_rms[0], 0.0, 2e-5);
    assert_near(fe.mu_rms, 0.0, 2e-3);
    assert_near(fe.phi_rms, 0.0, 2e-3);
    assert_near(fe.width_rms, 0.0, 0.02);
    assert_true(rep.rms_error < 0.02);
    rbl_road_destroy(road);
    road = fit_synth(&sy, 2000, 0.05, 0, &rep);
    compare(&sy, road, &fe);
    print_message("noisy: length %.2e, Omega rms %.2e %.2e %.2e, mu %.2e, phi %.2e, width %.3f, edge rms %.3f\n",
                  fe.length_rel, fe.omega_rms[0], fe.omega_rms[1], fe.omega_rms[2], fe.mu_rms, fe.phi_rms,
                  fe.width_rms, rep.rms_error);
    assert_near(fe.length_rel, 0.0, 3e-4);
    assert_near(fe.omega_rms[2], 0.0, 3e-4);
    assert_near(fe.omega_rms[1], 0.0, 5e-5);
    assert_near(fe.omega_rms[0], 0.0, 1e-4);
    assert_near(fe.mu_rms, 0.0, 5e-3);
    assert_near(fe.phi_rms, 0.0, 5e-3);
    assert_near(fe.width_rms, 0.0, 0.05);
    rbl_road_destroy(road);
}

/* banked constant-radius turn, crest and sag with S-bends (open road) */
static void fit_banked_turn_and_crest(void **state) {
    (void)state;
    synth sy = synth_circle(60.0, 5.3 * RBL_PI / 180.0);
    rbl_road_build_report rep;
    fit_errors fe;
    rbl_road *road = fit_synth(&sy, 400, 0.0, 0, &rep);
    compare(&sy, road, &fe);
    assert_near(fe.length_rel, 0.0, 1e-4);
    assert_near(fe.omega_rms[2], 0.0, 2e-5);
    assert_near(fe.omega_rms[1], 0.0, 1e-5);
    assert_near(fe.phi_rms, 0.0, 1e-3);
    rbl_road_destroy(road);
    /* open road: crest (mu from +0.05 to -0.05) and S-bends, free ends */
    synth cs = synth_crest_sbend(0.05, 400.0, 0.3);
    road = fit_synth(&cs, 801, 0.0, 0, &rep);
    assert_int_equal(rbl_road_closed(road), 0);
    compare(&cs, road, &fe);
    print_message("crest/S: length %.2e, Omega rms %.2e %.2e %.2e, mu %.2e\n", fe.length_rel, fe.omega_rms[0],
                  fe.omega_rms[1], fe.omega_rms[2], fe.mu_rms);
    assert_near(fe.length_rel, 0.0, 1e-3);
    assert_near(fe.omega_rms[2], 0.0, 2e-4);
    assert_near(fe.omega_rms[1], 0.0, 5e-5);
    assert_near(fe.mu_rms, 0.0, 3e-3);
    /* the crest at s = P/4 (mu' < 0): Omega_y < 0 */
    rbl_road_point p;
    rbl_road_eval(road, 100.0 * rbl_road_length(road) / cs.length, &p, NULL);
    assert_true(p.omega[1] < 0.0);
    rbl_road_destroy(road);
}

/* translating or rotating the input leaves length and curvatures unchanged; reversing the direction flips
 * Omega_z, mu and phi and keeps Omega_y and Omega_x (§0.3) */
static void fit_invariances(void **state) {
    (void)state;
    synth sy = synth_circuit3d();
    size_t n = 2000;
    rbl_edges e;
    memset(&e, 0, sizeof e);
    synth_edges(&sy, n, 0.0, &e.right, &e.left);
    e.right_count = e.left_count = n;
    e.has_z = 1;
    rbl_road_build_options o = rbl_road_build_options_default();
    rbl_road *ref, *moved, *rev;
    rbl_error err;
    assert_int_equal(rbl_road_build(&e, &o, &ref, NULL, &err), RBL_OK);
    /* rotate by 0.7 rad about the vertical and translate */
    rbl_edges m = e;
    m.right = malloc(3 * n * sizeof(double));
    m.left = malloc(3 * n * sizeof(double));
    double c = cos(0.7), s = sin(0.7);
    for (size_t i = 0; i < n; ++i)
        for (int side = 0; side < 2; ++side) {
            const double *a = side ? &e.left[3 * i] : &e.right[3 * i];
            double *b = side ? &m.left[3 * i] : &m.right[3 * i];
            b[0] = c * a[0] - s * a[1] + 1234.5;
            b[1] = s * a[0] + c * a[1] - 987.0;
            b[2] = a[2] + 55.0;
        }
    assert_int_equal(rbl_road_build(&m, &o, &moved, NULL, &err), RBL_OK);
    assert_rel(rbl_road_length(moved), rbl_road_length(ref), 1e-6);
    for (double ss = 0.0; ss < rbl_road_length(ref); ss += 50.0) {
        rbl_road_point a, b;
        rbl_road_eval(ref, ss, &a, NULL);
        rbl_road_eval(moved, ss, &b, NULL);
        for (int k = 0; k < 3; ++k) assert_near(b.omega[k], a.omega[k], 1e-6);
        assert_near(b.phi, a.phi, 1e-6);
    }
    /* reverse: run the track the other way (edges swap sides) */
    rbl_edges r = e;
    r.right = malloc(3 * n * sizeof(double));
    r.left = malloc(3 * n * sizeof(double));
    for (size_t i = 0; i < n; ++i) {
        size_t j = (n - i) % n;
        memcpy(&r.right[3 * i], &e.left[3 * j], 3 * sizeof(double));
        memcpy(&r.left[3 * i], &e.right[3 * j], 3 * sizeof(double));
    }
    assert_int_equal(rbl_road_build(&r, &o, &rev, NULL, &err), RBL_OK);
    double L = rbl_road_length(ref);
    assert_rel(rbl_road_length(rev), L, 1e-5);
    for (double ss = 20.0; ss < L - 20.0; ss += 50.0) {
        rbl_road_point a, b;
        rbl_road_eval(ref, ss, &a, NULL);
        rbl_road_eval(rev, L - ss, &b, NULL);
        assert_near(b.omega[2], -a.omega[2], 5e-5);
        assert_near(b.omega[1], a.omega[1], 2e-5);
        assert_near(b.omega[0], a.omega[0], 2e-5);
        assert_near(b.mu, -a.mu, 2e-3);
        assert_near(b.phi, -a.phi, 2e-3);
    }
    assert_int_equal(rbl_road_turns(rev), -rbl_road_turns(ref));
    rbl_road_destroy(ref);
    rbl_road_destroy(moved);
    rbl_road_destroy(rev);
    rbl_edges_free(&m);
    rbl_edges_free(&r);
    rbl_edges_free(&e);
}

/* the flat road of §1.6: no z, mu, phi; width is the horizontal projection */
static void fit_flat(void **state) {
    (void)state;
    synth sy = synth_circle(80.0, 0.1);
    rbl_road_build_report rep;
    rbl_road *road = fit_synth(&sy, 500, 0.0, 1, &rep);
    rbl_road_point p;
    rbl_road_eval(road, 100.0, &p, NULL);
    assert_near(p.mu, 0.0, 1e-6);
    assert_near(p.phi, 0.0, 1e-6);
    assert_near(p.omega[1], 0.0, 1e-6);
    assert_near(p.w_left + p.w_right, 10.0 * cos(0.1), 0.01);
    assert_near(p.omega[2], 1.0 / 80.0, 2e-5);
    rbl_road_destroy(road);
}

/* ---- real data ---- */

static rbl_road *build_files(const char *a, const char *b, const rbl_input_options *in, int flat,
                             rbl_road_build_report *rep) {
    const char *paths[2] = {a, b};
    rbl_edges e;
    rbl_error err;
    rbl_status st = rbl_edges_read(paths, b ? 2 : 1, in, &e, &err);
    if (st) fail_msg("read: %s", err.what);
    rbl_road_build_options o = rbl_road_build_options_default();
    o.flat = flat;
    rbl_road *road = NULL;
    st = rbl_road_build(&e, &o, &road, rep, &err);
    if (st) fail_msg("build: %s", err.what);
    rbl_edges_free(&e);
    return road;
}

/* fastest-lap's Mugello 3D KML edges (bundled, MIT): length within 0.3 % of fastest-lap's 5253 m */
static void mugello_kml(void **state) {
    (void)state;
    rbl_road_build_report rep;
    rbl_road *road = build_files(RBL_SOURCE_DIR "/examples/data/mugello/mugello_left_3d.kml",
                                 RBL_SOURCE_DIR "/examples/data/mugello/mugello_right_3d.kml", NULL, 0, &rep);
    rbl_road_stats st;
    rbl_road_statistics(road, 1.0, &st);
    const rbl_georef *g = rbl_road_georef(road);
    print_message("Mugello: %.1f m, elevation %.1f..%.1f m, %.3f s\n", st.length, st.z_min + g->height,
                  st.z_max + g->height, rep.seconds);
    assert_rel(st.length, 5253.0, 0.003);
    assert_int_equal(g->epsg, 32632);
    assert_near(st.z_min + g->height, 245.0, 3.0);
    assert_near(st.z_max + g->height, 287.0, 3.0);
    rbl_road_destroy(road);
}

/* TUM's raw Bathurst bounds against TUM's own smoothed ribbon */
static void bathurst_raw_vs_smoothed(void **state) {
    (void)state;
    char raw[512], smooth[512];
    rbl_shared("tumrt-sampling-3d/track_bounds/mpcb_bounds_3d.csv", raw, sizeof raw);
    rbl_shared("tumrt-sampling-3d/track_data_smoothed/mpcb_3d_smoothed.csv", smooth, sizeof smooth);
    rbl_road_build_report rep;
    rbl_road *road = build_files(raw, NULL, NULL, 0, &rep);
    rbl_road *ref;
    rbl_error e;
    assert_int_equal(rbl_road_read(smooth, -1, &ref, &e), RBL_OK);
    rbl_road_stats a, b;
    rbl_road_statistics(road, 1.0, &a);
    rbl_road_statistics(ref, 1.0, &b);
    /* pitch and camber differences along the lap (at the nearest point of the other ribbon) */
    double dmu = 0, dphi = 0;
    int n = 0;
    for (double s = 0; s < a.length; s += 5.0, ++n) {
        rbl_road_point p, q;
        rbl_road_eval(road, s, &p, NULL);
        double ss, nn;
        rbl_road_project(ref, p.pos, &ss, &nn, NULL);
        rbl_road_eval(ref, ss, &q, NULL);
        dmu += rbl_sq(p.mu - q.mu);
        dphi += rbl_sq(p.phi - q.phi);
    }
    print_message("Bathurst: length %.2f vs %.2f m (%.3f %%), elevation range %.2f vs %.2f m, pitch rms %.2f deg, "
                  "camber rms %.2f deg, fit %.2f s\n",
                  a.length, b.length, 100 * (a.length / b.length - 1), a.z_max - a.z_min, b.z_max - b.z_min,
                  sqrt(dmu / n) * 180 / RBL_PI, sqrt(dphi / n) * 180 / RBL_PI, rep.seconds);
    assert_rel(a.length, b.length, 0.002);
    assert_near(a.z_max - a.z_min, b.z_max - b.z_min, 1.0);
    assert_true(sqrt(dmu / n) < 0.02);
    assert_true(sqrt(dphi / n) < 0.03);
    rbl_road_destroy(road);
    rbl_road_destroy(ref);
}

/* banking from TUM's Las Vegas and Indianapolis centreline + banking files comes back in phi */
static void banking_las_vegas_indianapolis(void **state) {
    (void)state;
    static const char *const files[2] = {"tumrt-online-3d/LVMS_2d_centerline_banking.csv",
                                         "tumrt-online-3d/IMS_2d_centerline_banking.csv"};
    for (int f = 0; f < 2; ++f) {
        char p[512];
        rbl_shared(files[f], p, sizeof p);
        rbl_road_build_report rep;
        rbl_road *road = build_files(p, NULL, NULL, 0, &rep);
        /* compare phi at the nearest road point of every 10th input point with banking_rad */
        rbl_csv csv;
        rbl_error e;
        assert_int_equal(rbl_csv_read(p, &csv, &e), RBL_OK);
        double sum = 0.0, maxb = 0.0;
        int n = 0;
        for (size_t r = 0; r < csv.row_count; r += 10, ++n) {
            double x, y, b;
            rbl_csv_number(&csv, r, (size_t)rbl_csv_column(&csv, "x_m"), &x, &e);
            rbl_csv_number(&csv, r, (size_t)rbl_csv_column(&csv, "y_m"), &y, &e);
            rbl_csv_number(&csv, r, (size_t)rbl_csv_column(&csv, "banking_rad"), &b, &e);
            double enu[3] = {x, y, 0.0}, ned[3], s, nn;
            rbl_enu_to_ned(enu, ned);
            rbl_road_project(road, ned, &s, &nn, NULL);
            rbl_road_point q;
            rbl_road_eval(road, s, &q, NULL);
            sum += rbl_sq(q.phi - b);
            maxb = fmax(maxb, fabs(b));
        }
        double rms = sqrt(sum / n);
        print_message("%s: banking rms error %.4f rad (max banking %.3f rad)\n", files[f], rms, maxb);
        assert_true(rms < 0.01);
        rbl_csv_free(&csv);
        rbl_road_destroy(road);
    }
}

/* TUM's 2D Monza centreline draped on the SRTM tile: elevation about 179-198 m */
static void monza_srtm(void **state) {
    (void)state;
    char p[512], dem[512];
    rbl_shared("tumftm-racetrack-database/tracks/Monza.csv", p, sizeof p);
    rbl_shared("srtm-n45e009-monza/N45E009.hgt", dem, sizeof dem);
    rbl_input_options in = rbl_input_options_default();
    in.dem = dem;
    in.has_origin = 1;
    in.origin_lat = 45.6161726;
    in.origin_lon = 9.2807968;
    rbl_road_build_report rep;
    rbl_road *road = build_files(p, NULL, &in, 0, &rep);
    rbl_road_stats st;
    rbl_road_statistics(road, 1.0, &st);
    double h = rbl_road_georef(road)->height;
    print_message("Monza: elevation %.1f..%.1f m\n", st.z_min + h, st.z_max + h);
    assert_near(st.z_min + h, 179.0, 3.0);
    assert_near(st.z_max + h, 198.0, 3.0);
    rbl_road_destroy(road);
}


/* WGS84 edges as GeoJSON and GPX (through GDAL/OGR) and as CSV lat,lon,elev: a 100 m-radius ring near
 * 45 N 9 E, 10 m wide, climbing 5 m and back; the length comes back within 0.1 % */
static void geo_formats(void **state) {
    (void)state;
    /* metres per degree at 45 N (WGS84 series); the UTM scale factor near the central meridian is 0.9996 */
    const double lat0 = 45.0, lon0 = 9.0, R = 100.0, mlat = 111132.95,
                 mlon = 111412.84 * cos(RBL_PI / 4.0) - 93.5 * cos(3.0 * RBL_PI / 4.0);
    const int n = 200;
    char gl[512], gr[512], xl[512], xr[512], cl[512], cr[512];
    rbl_tmp("ring_left.geojson", gl, sizeof gl);
    rbl_tmp("ring_right.geojson", gr, sizeof gr);
    rbl_tmp("ring_left.gpx", xl, sizeof xl);
    rbl_tmp("ring_right.gpx", xr, sizeof xr);
    rbl_tmp("ring_left.csv", cl, sizeof cl);
    rbl_tmp("ring_right.csv", cr, sizeof cr);
    const char *files[6] = {gl, gr, xl, xr, cl, cr};
    FILE *f[6];
    for (int k = 0; k < 6; ++k) f[k] = fopen(files[k], "w");
    for (int k = 0; k < 2; ++k) fprintf(f[k], "{\"type\": \"FeatureCollection\", \"features\": [{\"type\": \"Feature\", "
                                        "\"properties\": {}, \"geometry\": {\"type\": \"LineString\", \"coordinates\": [");
    for (int k = 2; k < 4; ++k) fprintf(f[k], "<?xml version=\"1.0\"?>\n<gpx version=\"1.1\" creator=\"ribbonlap test\" "
                                        "xmlns=\"http://www.topografix.com/GPX/1/1\"><trk><trkseg>\n");
    for (int k = 4; k < 6; ++k) fprintf(f[k], "lat,lon,elev\n");
    for (int i = 0; i < n; ++i) {
        /* counter-clockwise in plan (ENU): the right edge is the outer one */
        double a = RBL_TWO_PI * i / n, z = 100.0 + 2.5 * (1.0 - cos(a));
        for (int side = 0; side < 2; ++side) {
            double r = side ? R + 5.0 : R - 5.0;
            double lat = lat0 + r * sin(a) / mlat, lon = lon0 + r * cos(a) / mlon;
            fprintf(f[side], "%s[%.9f, %.9f, %.3f]", i ? ", " : "", lon, lat, z);
            fprintf(f[2 + side], "<trkpt lat=\"%.9f\" lon=\"%.9f\"><ele>%.3f</ele></trkpt>\n", lat, lon, z);
            fprintf(f[4 + side], "%.9f,%.9f,%.3f\n", lat, lon, z);
        }
    }
    for (int k = 0; k < 2; ++k) fprintf(f[k], "]}}]}\n");
    for (int k = 2; k < 4; ++k) fprintf(f[k], "</trkseg></trk></gpx>\n");
    for (int k = 0; k < 6; ++k) fclose(f[k]);
    for (int fmt = 0; fmt < 3; ++fmt) {
        rbl_road_build_report rep;
        rbl_road *road = build_files(files[2 * fmt], files[2 * fmt + 1], NULL, 0, &rep);
        rbl_road_stats st;
        rbl_road_statistics(road, 1.0, &st);
        print_message("%s: length %.2f m, elevation range %.2f m\n", files[2 * fmt], st.length, st.z_max - st.z_min);
        assert_rel(st.length, RBL_TWO_PI * R, 1e-3);
        assert_near(st.z_max - st.z_min, 5.0, 0.1);
        assert_int_equal(rbl_road_georef(road)->epsg, 32632);
        rbl_road_destroy(road);
    }
    for (int k = 0; k < 6; ++k) unlink(files[k]);
}


/* edges given the wrong way round are swapped back (and said so); a figure-eight centreline is rejected */
static void swapped_and_self_crossing(void **state) {
    (void)state;
    synth sy = synth_circle(80.0, 0.0);
    rbl_edges e;
    memset(&e, 0, sizeof e);
    synth_edges(&sy, 400, 0.0, &e.left, &e.right); /* right and left exchanged */
    e.right_count = e.left_count = 400;
    e.has_z = 1;
    rbl_road_build_options o = rbl_road_build_options_default();
    rbl_road *road = NULL;
    rbl_road_build_report rep;
    rbl_error err;
    assert_int_equal(rbl_road_build(&e, &o, &road, &rep, &err), RBL_OK);
    assert_int_equal(rep.swapped, 1);
    rbl_road_point p;
    rbl_road_eval(road, 50.0, &p, NULL);
    assert_near(p.omega[2], 1.0 / 80.0, 1e-4); /* still the clockwise circle */
    rbl_road_destroy(road);
    rbl_edges_free(&e);
    /* a figure eight: x = 300 sin(2a), y = 200 sin(a) (no bridge: flat) */
    size_t n = 600;
    e.right = malloc(3 * n * sizeof(double));
    e.left = malloc(3 * n * sizeof(double));
    e.right_count = e.left_count = n;
    e.has_z = 0;
    for (size_t i = 0; i < n; ++i) {
        double a = RBL_TWO_PI * (double)i / (double)n;
        double x = 300.0 * sin(2.0 * a), y = 200.0 * sin(a), tx = 600.0 * cos(2.0 * a), ty = 200.0 * cos(a);
        double tn = hypot(tx, ty), nx = ty / tn, ny = -tx / tn; /* right of travel in the NED plan (X, Y) */
        e.right[3 * i] = x + 5.0 * nx, e.right[3 * i + 1] = y + 5.0 * ny, e.right[3 * i + 2] = 0.0;
        e.left[3 * i] = x - 5.0 * nx, e.left[3 * i + 1] = y - 5.0 * ny, e.left[3 * i + 2] = 0.0;
    }
    rbl_status st = rbl_road_build(&e, &o, &road, NULL, &err);
    assert_int_equal(st, RBL_ERR_GEOMETRY);
    assert_non_null(strstr(err.what, "cross"));
    rbl_edges_free(&e);
}

/* ---- bad input: every error path names the file and what was expected ---- */

static rbl_status try_build(const char *a, const char *b, const rbl_input_options *in, int open, rbl_error *e) {
    const char *paths[2] = {a, b};
    rbl_edges edges;
    rbl_status st = rbl_edges_read(paths, b ? 2 : 1, in, &edges, e);
    if (st) return st;
    rbl_road_build_options o = rbl_road_build_options_default();
    o.open = open;
    rbl_road *road = NULL;
    st = rbl_road_build(&edges, &o, &road, NULL, e);
    rbl_edges_free(&edges);
    rbl_road_destroy(road);
    return st;
}

static void write_bounds(const char *path, size_t n, double scale_left, int crossed, int nan_row) {
    FILE *f = fopen(path, "w");
    fprintf(f, "right_bound_x,right_bound_y,right_bound_z,left_bound_x,left_bound_y,left_bound_z\n");
    for (size_t i = 0; i < n; ++i) {
        double a = RBL_TWO_PI * (double)i / (double)n, R = 100.0;
        /* counter-clockwise in ENU: the right edge is outside */
        double rr = R + 5.0, rl = (R - 5.0) * scale_left;
        if (crossed && i > n / 3 && i < n / 3 + 8) {
            rr = R - 6.0;
            rl = R + 6.0;
        }
        if ((long)i == nan_row)
            fprintf(f, "nan,0,0,0,0,0\n");
        else
            fprintf(f, "%.6f,%.6f,0,%.6f,%.6f,0\n", rr * cos(a), rr * sin(a), rl * cos(a), rl * sin(a));
    }
    fclose(f);
}

static void bad_inputs(void **state) {
    (void)state;
    char p[512], q[512];
    rbl_tmp("rbl_bad_bounds.csv", p, sizeof p);
    rbl_tmp("rbl_bad_other.txt", q, sizeof q);
    rbl_error e;
    char line[1024];
    /* a good file builds */
    write_bounds(p, 300, 1.0, 0, -1);
    assert_int_equal(try_build(p, NULL, NULL, 0, &e), RBL_OK);
    /* missing file */
    assert_int_equal(try_build("/nonexistent/bounds.csv", NULL, NULL, 0, &e), RBL_ERR_IO);
    assert_string_equal(e.file, "/nonexistent/bounds.csv");
    /* unknown format */
    rbl_write_text(q, "hello\n");
    assert_int_equal(try_build(q, NULL, NULL, 0, &e), RBL_ERR_USAGE);
    rbl_write_text(p, "foo,bar\n1,2\n");
    assert_int_equal(try_build(p, NULL, NULL, 0, &e), RBL_ERR_FORMAT);
    /* malformed row: the row number */
    rbl_write_text(p, "right_bound_x,right_bound_y,right_bound_z,left_bound_x,left_bound_y,left_bound_z\n"
                      "0,0,0,0,10,0\n1,0,0,1,10,0\n2,zero,0,2,10,0\n");
    assert_int_equal(try_build(p, NULL, NULL, 0, &e), RBL_ERR_FORMAT);
    assert_int_equal(e.row, 4);
    rbl_error_format(&e, line, sizeof line);
    assert_non_null(strstr(line, "right_bound_y = 'zero'"));
    /* NaN on line 12 */
    write_bounds(p, 300, 1.0, 0, 10);
    assert_int_equal(try_build(p, NULL, NULL, 0, &e), RBL_ERR_FORMAT);
    assert_int_equal(e.row, 12);
    /* fewer than 4 points */
    rbl_write_text(p, "right_bound_x,right_bound_y,right_bound_z,left_bound_x,left_bound_y,left_bound_z\n"
                      "0,0,0,0,10,0\n1,0,0,1,10,0\n2,0,0,2,10,0\n");
    assert_int_equal(try_build(p, NULL, NULL, 0, &e), RBL_ERR_GEOMETRY);
    assert_non_null(strstr(e.what, "3 points"));
    /* edges of wildly different lengths */
    write_bounds(p, 300, 0.3, 0, -1);
    assert_int_equal(try_build(p, NULL, NULL, 0, &e), RBL_ERR_GEOMETRY);
    assert_non_null(strstr(e.expected, "similar length"));
    /* crossed edges */
    write_bounds(p, 300, 1.0, 1, -1);
    assert_int_equal(try_build(p, NULL, NULL, 0, &e), RBL_ERR_GEOMETRY);
    assert_non_null(strstr(e.what, "cross"));
    /* an open track given as closed: half a circle */
    {
        FILE *f = fopen(p, "w");
        fprintf(f, "right_bound_x,right_bound_y,right_bound_z,left_bound_x,left_bound_y,left_bound_z\n");
        for (int i = 0; i < 200; ++i) {
            double a = RBL_PI * i / 199.0;
            fprintf(f, "%.6f,%.6f,0,%.6f,%.6f,0\n", 105 * cos(a), 105 * sin(a), 95 * cos(a), 95 * sin(a));
        }
        fclose(f);
    }
    assert_int_equal(try_build(p, NULL, NULL, 0, &e), RBL_ERR_GEOMETRY);
    assert_non_null(strstr(e.expected, "--open"));
    assert_int_equal(try_build(p, NULL, NULL, 1, &e), RBL_OK);
    /* a DEM that does not cover the track: the Mugello KML against the Monza SRTM tile */
    char dem[512];
    snprintf(dem, sizeof dem, "%s/srtm-n45e009-monza/N45E009.hgt", RBL_SHARED_DATA);
    if (access(dem, R_OK) == 0) {
        rbl_input_options in = rbl_input_options_default();
        in.dem = dem;
        assert_int_equal(try_build(RBL_SOURCE_DIR "/examples/data/mugello/mugello_left_3d.kml",
                                   RBL_SOURCE_DIR "/examples/data/mugello/mugello_right_3d.kml", &in, 0, &e),
                         RBL_ERR_GEOMETRY);
        assert_non_null(strstr(e.what, "outside the raster"));
        assert_non_null(strstr(e.what, "edge point 0"));
    }
    /* a DEM that is not a raster */
    rbl_input_options in = rbl_input_options_default();
    in.dem = q;
    assert_int_equal(try_build(RBL_SOURCE_DIR "/examples/data/mugello/mugello_left_3d.kml",
                               RBL_SOURCE_DIR "/examples/data/mugello/mugello_right_3d.kml", &in, 0, &e),
                     RBL_ERR_FORMAT);
    /* a ribbon file that is not closed when forced closed */
    rbl_write_text(p, "s_m,x_m,y_m,z_m,theta_rad,mu_rad,phi_rad,w_tr_right_m,w_tr_left_m\n"
                      "0,0,0,0,0,0,0,-5,5\n10,10,0,0,0,0,0,-5,5\n20,20,0,0,0,0,0,-5,5\n30,30,0,0,0,0,0,-5,5\n"
                      "40,40,0,0,0,0,0,-5,5\n");
    rbl_road *road;
    assert_int_equal(rbl_road_read(p, 1, &road, &e), RBL_ERR_GEOMETRY);
    assert_int_equal(rbl_road_read(p, -1, &road, &e), RBL_OK);
    assert_int_equal(rbl_road_closed(road), 0);
    rbl_road_destroy(road);
    unlink(p);
    unlink(q);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(ribbon_eval_circle),
        cmocka_unit_test(file_conventions),
        cmocka_unit_test(fit_circuit_exact_and_noisy),
        cmocka_unit_test(fit_banked_turn_and_crest),
        cmocka_unit_test(fit_invariances),
        cmocka_unit_test(fit_flat),
        cmocka_unit_test(mugello_kml),
        cmocka_unit_test(bathurst_raw_vs_smoothed),
        cmocka_unit_test(banking_las_vegas_indianapolis),
        cmocka_unit_test(monza_srtm),
        cmocka_unit_test(geo_formats),
        cmocka_unit_test(swapped_and_self_crossing),
        cmocka_unit_test(bad_inputs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
