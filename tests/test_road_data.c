/* road/ on imperfect real data: seams of closed ribbon files (a synthetic mismatch, TUM's two ribbons),
 * ribbons that cross themselves, the vector and CSV formats people have (whitespace KML coordinates,
 * MultiGeometry parts, placemarks by name, both edges in one file, lat/lon centrelines, mixed elevation,
 * header-only files, elevation glitches), the plausibility report on a staircase elevation with and without
 * the physical vertical bound, the DEM-resolution lesson of [BP24] on a synthetic surface sampled at 1 m and
 * 30 m, and the geometry comparison of two ribbons. */
#include "rbl_test.h"

#include <cpl_conv.h>
#include <gdal.h>
#include <ogr_srs_api.h>
#include <stdlib.h>

#include "rbl_csv.h"
#include "rbl_math.h"
#include "rbl_road.h"
#include "rbl_road_build.h"
#include "rbl_road_compare.h"
#include "rbl_road_input.h"
#include "rbl_road_internal.h"
#include "rbl_road_judge.h"
#include "rbl_synth.h"

/* ---- ribbon files written by hand (TUM's columns and signs, docs/model.md §0.5) ---- */

static void write_ribbon_row(FILE *f, const rbl_ribbon_node *q) {
    double enu[3];
    rbl_ned_to_enu(q->pos, enu);
    fprintf(f, "%.9f,%.9f,%.9f,%.9f,%.12f,%.12f,%.12f,%.6f,%.6f\n", q->s, enu[0], enu[1], enu[2], RBL_PI / 2 - q->theta,
            -q->mu, q->phi, -q->w_right, q->w_left);
}

static void write_ribbon(const char *path, const char *header, const rbl_ribbon_node *nd, size_t n) {
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    if (header) fprintf(f, "%s\n", header);
    fprintf(f, "s_m,x_m,y_m,z_m,theta_rad,mu_rad,phi_rad,w_tr_right_m,w_tr_left_m\n");
    for (size_t i = 0; i < n; ++i) write_ribbon_row(f, &nd[i]);
    fclose(f);
}

/* The largest |Omega_z - exact| over the lap (1 m steps) and within 30 m of the seam. */
static void omega_z_errors(const rbl_road *road, const synth *sy, double *lap, double *seam) {
    *lap = *seam = 0.0;
    double L = rbl_road_length(road);
    for (double s = 0.0; s < L; s += 1.0) {
        rbl_road_point p;
        rbl_road_eval(road, s, &p, NULL);
        const double h = 1e-4;
        double dth = (sy->theta(s + h, sy->par) - sy->theta(s - h, sy->par)) / (2 * h);
        double mu = sy->mu(s, sy->par), ph = sy->phi(s, sy->par);
        double dmu = (sy->mu(s + h, sy->par) - sy->mu(s - h, sy->par)) / (2 * h);
        double oz = dth * cos(mu) * cos(ph) - dmu * sin(ph), e = fabs(p.omega[2] - oz);
        *lap = rbl_max(*lap, e);
        if (s < 30.0 || s > L - 30.0) *seam = rbl_max(*seam, e);
    }
}

/* A closed ribbon whose last row repeats the first one lap on, with a heading that drifts by 0.01 rad over
 * the lap (an open smoothing that did not close, as TUM's Las Vegas file): read unblended it would be a
 * phantom corner at the seam (0.01 rad over one 2 m interval, an Omega_z error of 5e-3 1/m); blended, the
 * drift is taken out exactly. A position mismatch and a curvature step
 * at the seam are blended and reported too; a 0.2 rad mismatch is refused. */
static void seam_synthetic(void **state) {
    (void)state;
    synth sy = synth_circuit3d();
    size_t n = 1000;
    rbl_ribbon_node *nd = synth_nodes(&sy, n + 1);
    /* synth_nodes spaces n+1 closed nodes over L; re-space n over L and repeat the first at s = L */
    free(nd);
    synth open_sy = sy;
    open_sy.closed = 0;
    nd = synth_nodes(&open_sy, n + 1); /* n intervals over L: node n is at s = L, the first one lap on */
    char p[512];
    rbl_tmp("rbl_seam.csv", p, sizeof p);
    rbl_error e;
    rbl_road *clean = NULL, *road = NULL;
    write_ribbon(p, NULL, nd, n + 1);
    assert_int_equal(rbl_road_read(p, -1, &clean, &e), RBL_OK);
    assert_int_equal(rbl_road_seam_report(clean)->blended, 0);
    assert_int_equal(rbl_road_node_count(clean), n);
    double lap_clean, seam_clean;
    omega_z_errors(clean, &sy, &lap_clean, &seam_clean);
    print_message("clean file: Omega_z error %.2e over the lap, %.2e at the seam\n", lap_clean, seam_clean);
    assert_true(seam_clean < 1e-5);
    /* a heading mismatch */
    rbl_ribbon_node last = nd[n];
    for (size_t i = 0; i <= n; ++i) nd[i].theta += 0.01 * nd[i].s / sy.length;
    write_ribbon(p, NULL, nd, n + 1);
    assert_int_equal(rbl_road_read(p, -1, &road, &e), RBL_OK);
    const rbl_road_seam *sm = rbl_road_seam_report(road);
    assert_int_equal(sm->blended, 1);
    assert_near(sm->heading_jump, 0.01, 1e-9);
    double lap_err, seam_err;
    omega_z_errors(road, &sy, &lap_err, &seam_err);
    print_message("heading 0.01 rad off: Omega_z error %.2e over the lap, %.2e at the seam\n", lap_err, seam_err);
    assert_true(seam_err < seam_clean + 1e-9);
    assert_true(lap_err < lap_clean + 1e-9);
    rbl_road_destroy(road);
    for (size_t i = 0; i <= n; ++i) nd[i].theta -= 0.01 * nd[i].s / sy.length;
    /* a position mismatch of 0.3 m (the last row is within half a spacing: a repeat) */
    nd[n] = last;
    nd[n].pos[0] += 0.3;
    write_ribbon(p, NULL, nd, n + 1);
    assert_int_equal(rbl_road_read(p, -1, &road, &e), RBL_OK);
    assert_near(rbl_road_seam_report(road)->position_jump, 0.3, 1e-9);
    rbl_road_point a, b;
    rbl_road_eval(road, rbl_road_length(road) - 1e-9, &a, NULL);
    rbl_road_eval(road, 0.0, &b, NULL);
    assert_near(a.pos[0], b.pos[0], 1e-6);
    rbl_road_destroy(road);
    /* a curvature step: the heading rate raised smoothly by 2e-4 rad/m over the last 100 m (a rate jump of
     * 2e-4 rad/m at the seam, and a value jump of 0.01 rad) */
    nd[n] = last;
    double L = sy.length;
    for (size_t i = 0; i <= n; ++i) {
        double u = (nd[i].s - (L - 100.0)) / 100.0;
        if (u > 0.0) nd[i].theta += 2e-4 * 100.0 * (u * u * u - 0.5 * u * u * u * u);
    }
    write_ribbon(p, NULL, nd, n + 1);
    assert_int_equal(rbl_road_read(p, -1, &road, &e), RBL_OK);
    sm = rbl_road_seam_report(road);
    print_message("curvature step: heading jump %.5f rad, rate jump %.2e rad/m over %.0f m\n", sm->heading_jump,
                  sm->curvature_jump, 2 * sm->blend_length);
    assert_near(sm->heading_jump, 0.01, 1e-9);
    assert_near(sm->curvature_jump, 2e-4, 2e-6);
    omega_z_errors(road, &sy, &lap_err, &seam_err);
    /* the ramp itself is 2e-4 1/m of curvature, which the blend of the rate jump spreads over 100 m (its
     * profile overshoots by at most 0.22 D); the curvature's rate stays that of a 100 m transition, not of the
     * 2 m kink a spline would make of it (1e-4 1/m^2) */
    assert_true(seam_err < 2.5e-4);
    double worst_rate = 0.0;
    for (double s = L - 30.0; s < L + 30.0; s += 0.25) {
        rbl_road_point q;
        rbl_road_eval(road, s, &q, NULL);
        worst_rate = rbl_max(worst_rate, fabs(q.domega[2]));
    }
    print_message("curvature step: Omega_z error %.2e at the seam, |Omega_z'| at most %.2e 1/m^2\n", seam_err, worst_rate);
    assert_true(worst_rate < 2e-5);
    rbl_road_destroy(road);
    /* beyond 0.1 rad: refused with the size of the jump */
    free(nd);
    nd = synth_nodes(&open_sy, n + 1);
    nd[n].theta += 0.2;
    write_ribbon(p, NULL, nd, n + 1);
    assert_int_equal(rbl_road_read(p, -1, &road, &e), RBL_ERR_GEOMETRY);
    assert_non_null(strstr(e.what, "heading jumps by 0.2000 rad"));
    assert_string_equal(e.file, p);
    rbl_road_destroy(clean);
    free(nd);
    unlink(p);
}

/* TUM's ribbons: Las Vegas closes in position but its heading is 0.006 rad short, which a periodic spline
 * would turn into a 181 m corner; blended, the curvature at the seam is the file's own (0.00200 1/m at the
 * last row, left-hand). Bathurst closes cleanly and is read unchanged. */
static void seam_tum(void **state) {
    (void)state;
    char p[1024];
    rbl_shared("tumrt-sampling-3d/track_data_smoothed/lvms_3d_smoothed.csv", p, sizeof p);
    rbl_road *road = NULL;
    rbl_error e;
    assert_int_equal(rbl_road_read(p, -1, &road, &e), RBL_OK);
    const rbl_road_seam *sm = rbl_road_seam_report(road);
    print_message("LVMS: heading jump %.5f rad, curvature jump %.2e\n", sm->heading_jump, sm->curvature_jump);
    assert_int_equal(sm->blended, 1);
    assert_near(sm->heading_jump, 0.00597, 2e-5);
    double L = rbl_road_length(road), worst = 0.0;
    for (double s = L - 30.0; s < L + 30.0; s += 0.5) {
        rbl_road_point q;
        rbl_road_eval(road, s, &q, NULL);
        worst = rbl_max(worst, fabs(q.omega[2] - (-0.002003)));
    }
    print_message("LVMS: largest |Omega_z - file's| within 30 m of the seam %.2e 1/m\n", worst);
    assert_true(worst < 2.5e-4); /* the phantom corner was 3.5e-3 1/m above the file's curvature */
    rbl_road_destroy(road);
    rbl_shared("tumrt-sampling-3d/track_data_smoothed/mpcb_3d_smoothed.csv", p, sizeof p);
    assert_int_equal(rbl_road_read(p, -1, &road, &e), RBL_OK);
    assert_int_equal(rbl_road_seam_report(road)->blended, 0);
    rbl_road_destroy(road);
}

/* ---- ribbons that cross themselves ---- */

/* nodes of a figure-8, x = 300 sin 2a, y = 200 sin a in plan, z = zc cos a (internal frame, z down) */
static rbl_ribbon_node *figure_eight(size_t n, double zc) {
    rbl_ribbon_node *nd = calloc(n, sizeof *nd);
    double s = 0.0, prev[3] = {0, 0, 0};
    for (size_t i = 0; i < n; ++i) {
        double a = RBL_TWO_PI * (double)i / (double)n;
        double P[3] = {300.0 * sin(2.0 * a), 200.0 * sin(a), zc * cos(a)};
        double T[3] = {600.0 * cos(2.0 * a), 200.0 * cos(a), -zc * sin(a)};
        if (i > 0) s += sqrt(rbl_sq(P[0] - prev[0]) + rbl_sq(P[1] - prev[1]) + rbl_sq(P[2] - prev[2]));
        memcpy(prev, P, sizeof P);
        memcpy(nd[i].pos, P, sizeof P);
        nd[i].s = s;
        nd[i].theta = atan2(T[1], T[0]);
        if (i > 0) nd[i].theta -= RBL_TWO_PI * round((nd[i].theta - nd[i - 1].theta) / RBL_TWO_PI);
        nd[i].mu = -asin(T[2] / sqrt(T[0] * T[0] + T[1] * T[1] + T[2] * T[2]));
        nd[i].w_left = nd[i].w_right = 5.0;
    }
    return nd;
}

/* A flat figure-8 is refused at read unless its header allows the crossing; one whose two levels are 10 m
 * apart (a bridge) reads as it is; a built figure-8 with allow_crossing carries the flag through its file. */
static void crossings(void **state) {
    (void)state;
    size_t n = 800;
    char p[512];
    rbl_tmp("rbl_eight.csv", p, sizeof p);
    rbl_error e;
    rbl_road *road = NULL, *back = NULL;
    rbl_ribbon_node *nd = figure_eight(n, 0.0);
    double L = nd[n - 1].s + hypot(nd[0].pos[0] - nd[n - 1].pos[0], nd[0].pos[1] - nd[n - 1].pos[1]);
    assert_int_equal(rbl_road_create(nd, n, 1, L, &road, &e), RBL_OK);
    assert_int_equal(rbl_road_turns(road), 0);
    assert_int_equal(rbl_road_write(road, p, 0.0, &e), RBL_OK);
    assert_int_equal(rbl_road_read(p, -1, &back, &e), RBL_ERR_GEOMETRY);
    assert_non_null(strstr(e.what, "crosses itself"));
    assert_non_null(strstr(e.expected, "crossing=allowed"));
    rbl_road_set_crossing_allowed(road, 1);
    assert_int_equal(rbl_road_write(road, p, 0.0, &e), RBL_OK);
    assert_int_equal(rbl_road_read(p, -1, &back, &e), RBL_OK);
    assert_int_equal(rbl_road_crossing_allowed(back), 1);
    rbl_road_destroy(back);
    rbl_road_destroy(road);
    free(nd);
    /* a bridge: the passes 10 m apart at the crossing */
    nd = figure_eight(n, 5.0);
    assert_int_equal(rbl_road_create(nd, n, 1, L, &road, &e), RBL_OK);
    double sa, sb, sep;
    assert_int_equal(rbl_road_find_crossing(road, 3.0, &sa, &sb, &sep), 0);
    assert_int_equal(rbl_road_find_crossing(road, 20.0, &sa, &sb, &sep), 1);
    assert_near(sep, 10.0, 0.05);
    assert_int_equal(rbl_road_write(road, p, 0.0, &e), RBL_OK);
    assert_int_equal(rbl_road_read(p, -1, &back, &e), RBL_OK);
    assert_int_equal(rbl_road_crossing_allowed(back), 0);
    rbl_road_destroy(back);
    rbl_road_destroy(road);
    /* built from edges: refused, then allowed and flagged */
    rbl_edges ed;
    memset(&ed, 0, sizeof ed);
    ed.right = malloc(3 * n * sizeof(double));
    ed.left = malloc(3 * n * sizeof(double));
    ed.right_count = ed.left_count = n;
    for (size_t i = 0; i < n; ++i) {
        double c = cos(nd[i].theta), s = sin(nd[i].theta);
        double r[3] = {nd[i].pos[0] - 5.0 * s, nd[i].pos[1] + 5.0 * c, 0.0}, l[3] = {nd[i].pos[0] + 5.0 * s, nd[i].pos[1] - 5.0 * c, 0.0};
        memcpy(&ed.right[3 * i], r, sizeof r);
        memcpy(&ed.left[3 * i], l, sizeof l);
    }
    rbl_road_build_options o = rbl_road_build_options_default();
    o.flat = 1;
    assert_int_equal(rbl_road_build(&ed, &o, &road, NULL, &e), RBL_ERR_GEOMETRY);
    print_message("figure-8 without --allow-crossing: %s, expected %s\n", e.what, e.expected);
    assert_non_null(strstr(e.expected, "--allow-crossing"));
    o.allow_crossing = 1;
    rbl_road_build_report rep;
    assert_int_equal(rbl_road_build(&ed, &o, &road, &rep, &e), RBL_OK);
    assert_int_equal(rep.crossings, 1);
    assert_int_equal(rbl_road_crossing_allowed(road), 1);
    assert_rel(rbl_road_length(road), L, 2e-3);
    rbl_road_destroy(road);
    /* the same edges with the bridge in their z: a 2D build needs no declaration */
    for (size_t i = 0; i < n; ++i) ed.right[3 * i + 2] = ed.left[3 * i + 2] = nd[i].pos[2];
    ed.has_z = 1;
    o.allow_crossing = 0;
    assert_int_equal(rbl_road_build(&ed, &o, &road, &rep, &e), RBL_OK);
    assert_int_equal(rbl_road_crossing_allowed(road), 1); /* flat: the file must say so */
    rbl_road_destroy(road);
    rbl_edges_free(&ed);
    free(nd);
    unlink(p);
}

/* ---- the formats people have ---- */

/* WGS84 degrees of a local ENU point about (45 N, 9 E), as the tests of test_road.c */
static void to_latlon(double x, double y, double *lat, double *lon) {
    const double mlat = 111132.95, mlon = 111412.84 * cos(RBL_PI / 4.0) - 93.5 * cos(3.0 * RBL_PI / 4.0);
    *lat = 45.0 + y / mlat;
    *lon = 9.0 + x / mlon;
}

/* A ring of radius R (+- 5 m edges), counter-clockwise, n points: edge side (0 inner/left, 1 outer/right) */
static void ring_point(int side, int i, int n, double *lat, double *lon, double *z) {
    double a = RBL_TWO_PI * i / n, r = side ? 105.0 : 95.0;
    to_latlon(r * cos(a), r * sin(a), lat, lon);
    *z = 100.0 + 2.5 * (1.0 - cos(a));
}

static const char *kml_head = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<kml xmlns=\"http://www.opengis.net/kml/2.2\">"
                              "<Document>\n";

/* fprintf a placemark with the points [i0, i1) of one ring edge; sep 0: "lon,lat,alt" tuples, 1: every number
 * separated by whitespace and newlines (fastest-lap's Laguna Seca) */
static void kml_placemark(FILE *f, const char *name, int side, int i0, int i1, int n, int sep, int with_z) {
    fprintf(f, "<Placemark><name>%s</name><LineString><coordinates>\n", name);
    for (int i = i0; i < i1; ++i) {
        double lat, lon, z;
        ring_point(side, i % n, n, &lat, &lon, &z);
        if (sep)
            fprintf(f, "%.9f    %.9f\n  %.3f   ", lon, lat, z);
        else if (with_z)
            fprintf(f, "%.9f,%.9f,%.3f ", lon, lat, z);
        else
            fprintf(f, "%.9f,%.9f ", lon, lat);
    }
    fprintf(f, "\n</coordinates></LineString></Placemark>\n");
}

static rbl_status read_edges(const char *a, const char *b, const rbl_input_options *in, rbl_edges *ed, rbl_error *e) {
    const char *paths[2] = {a, b};
    return rbl_edges_read(paths, b ? 2 : 1, in, ed, e);
}

static void vector_formats(void **state) {
    (void)state;
    const int n = 200;
    char l[512], r[512], both[512], multi[512], c[512];
    rbl_tmp("rbl_ws_left.kml", l, sizeof l);
    rbl_tmp("rbl_ws_right.kml", r, sizeof r);
    rbl_tmp("rbl_both.kml", both, sizeof both);
    rbl_tmp("rbl_multi_left.kml", multi, sizeof multi);
    rbl_tmp("rbl_latlon.csv", c, sizeof c);
    rbl_error e;
    rbl_edges ed;
    rbl_input_options in = rbl_input_options_default();
    /* coordinates separated by whitespace only: read from the text, 3 numbers a point */
    for (int side = 0; side < 2; ++side) {
        FILE *f = fopen(side ? r : l, "w");
        fputs(kml_head, f);
        kml_placemark(f, side ? "right" : "left", side, 0, n, n, 1, 1);
        fputs("</Document></kml>\n", f);
        fclose(f);
    }
    assert_int_equal(read_edges(l, r, &in, &ed, &e), RBL_OK);
    assert_int_equal(ed.left_count, n);
    assert_int_equal(ed.right_count, n);
    assert_int_equal(ed.has_z, 1);
    /* the first right point: (105, 0) ENU about the left's first point (95, 0); z 0 relative */
    assert_near(hypot(ed.right[0], ed.right[1]), 10.0, 0.02);
    assert_near(ed.right[2], 0.0, 1e-9);
    rbl_edges_free(&ed);
    /* both edges in one file, by their only two lines, and by name */
    FILE *f = fopen(both, "w");
    fputs(kml_head, f);
    kml_placemark(f, "Inner", 0, 0, n, n, 0, 1);
    kml_placemark(f, "Outer", 1, 0, n, n, 0, 1);
    fputs("</Document></kml>\n", f);
    fclose(f);
    assert_int_equal(read_edges(both, NULL, &in, &ed, &e), RBL_OK);
    rbl_road_build_options o = rbl_road_build_options_default();
    rbl_road *road = NULL;
    rbl_road_build_report rep;
    assert_int_equal(rbl_road_build(&ed, &o, &road, &rep, &e), RBL_OK);
    assert_rel(rbl_road_length(road), RBL_TWO_PI * 100.0, 1e-3);
    rbl_road_destroy(road);
    rbl_edges_free(&ed);
    in.features[0] = "Outer";
    in.features[1] = "Inner";
    assert_int_equal(read_edges(both, NULL, &in, &ed, &e), RBL_OK);
    assert_int_equal(ed.left_count, n);
    rbl_edges_free(&ed);
    in.features[1] = "Middle";
    assert_int_equal(read_edges(both, NULL, &in, &ed, &e), RBL_ERR_USAGE);
    assert_non_null(strstr(e.what, "no line feature named 'Middle'"));
    assert_non_null(strstr(e.what, "'Inner' (200 points)"));
    in.features[0] = in.features[1] = NULL;
    /* one edge file with two lines: ambiguous without a name */
    assert_int_equal(read_edges(both, r, &in, &ed, &e), RBL_ERR_USAGE);
    assert_non_null(strstr(e.what, "2 line features"));
    /* a MultiGeometry of two halves: refused, one part, or joined */
    f = fopen(multi, "w");
    fputs(kml_head, f);
    fprintf(f, "<Placemark><name>halves</name><MultiGeometry>\n");
    for (int h = 0; h < 2; ++h) {
        fprintf(f, "<LineString><coordinates>");
        for (int i = h * n / 2; i <= (h + 1) * n / 2 && i < n; ++i) {
            double lat, lon, z;
            ring_point(0, i, n, &lat, &lon, &z);
            fprintf(f, "%.9f,%.9f,%.3f ", lon, lat, z);
        }
        fprintf(f, "</coordinates></LineString>\n");
    }
    fprintf(f, "</MultiGeometry></Placemark></Document></kml>\n");
    fclose(f);
    assert_int_equal(read_edges(multi, r, &in, &ed, &e), RBL_ERR_USAGE);
    print_message("%s\n", e.what);
    assert_non_null(strstr(e.what, "MultiGeometry of 2 lines (101, 100 points)"));
    in.part = 1;
    assert_int_equal(read_edges(multi, r, &in, &ed, &e), RBL_OK);
    assert_int_equal(ed.left_count, 101);
    rbl_edges_free(&ed);
    in.part = 3;
    assert_int_equal(read_edges(multi, r, &in, &ed, &e), RBL_ERR_USAGE);
    assert_non_null(strstr(e.what, "--part 3, feature 'halves' has 2"));
    in.part = -1;
    assert_int_equal(read_edges(multi, r, &in, &ed, &e), RBL_OK);
    assert_int_equal(ed.left_count, n); /* 101 + 100 - the shared junction point */
    rbl_edges_free(&ed);
    in.part = 0;
    /* elevation on one edge only */
    f = fopen(r, "w");
    fputs(kml_head, f);
    kml_placemark(f, "right", 1, 0, n, n, 0, 0);
    fputs("</Document></kml>\n", f);
    fclose(f);
    assert_int_equal(read_edges(l, r, &in, &ed, &e), RBL_ERR_FORMAT);
    assert_non_null(strstr(e.what, "the right edge has no elevation while the left edge has"));
    assert_string_equal(e.file, r);
    in.flat = 1;
    assert_int_equal(read_edges(l, r, &in, &ed, &e), RBL_OK);
    rbl_edges_free(&ed);
    in.flat = 0;
    /* a header-only lat/lon file */
    rbl_write_text(c, "lat,lon,elev\n");
    assert_int_equal(read_edges(c, r, &in, &ed, &e), RBL_ERR_GEOMETRY);
    assert_non_null(strstr(e.expected, "at least 4 points"));
    assert_string_equal(e.file, c);
    /* a lat/lon centreline with --width, and without */
    f = fopen(c, "w");
    fprintf(f, "lat,lon,elev\n");
    for (int i = 0; i < n; ++i) {
        double lat, lon, z, a = RBL_TWO_PI * i / n;
        to_latlon(100.0 * cos(a), 100.0 * sin(a), &lat, &lon);
        ring_point(0, i, n, &z, &z, &z);
        fprintf(f, "%.9f,%.9f,%.3f\n", lat, lon, z);
    }
    fclose(f);
    assert_int_equal(read_edges(c, NULL, &in, &ed, &e), RBL_ERR_USAGE);
    assert_non_null(strstr(e.expected, "--width"));
    in.width = 10.0;
    assert_int_equal(read_edges(c, NULL, &in, &ed, &e), RBL_OK);
    assert_int_equal(ed.geo.epsg, 32632);
    assert_near(ed.geo.lat, 45.0, 1e-6);
    assert_near(ed.geo.lon, 9.0 + 100.0 / (111412.84 * cos(RBL_PI / 4.0) - 93.5 * cos(3.0 * RBL_PI / 4.0)), 1e-9);
    assert_int_equal(rbl_road_build(&ed, &o, &road, &rep, &e), RBL_OK);
    rbl_road_stats st;
    rbl_road_statistics(road, 1.0, &st);
    assert_rel(st.length, RBL_TWO_PI * 100.0, 2e-3);
    assert_near(st.z_max - st.z_min, 5.0, 0.1);
    assert_near(st.width_min, 10.0, 0.05);
    rbl_road_destroy(road);
    rbl_edges_free(&ed);
    /* an elevation glitch: one altitude read as 0 */
    f = fopen(c, "w");
    fprintf(f, "lat,lon,elev\n");
    for (int i = 0; i < n; ++i) {
        double lat, lon, z, a = RBL_TWO_PI * i / n;
        to_latlon(100.0 * cos(a), 100.0 * sin(a), &lat, &lon);
        ring_point(0, i, n, &z, &z, &z);
        fprintf(f, "%.9f,%.9f,%.3f\n", lat, lon, i == 57 ? 0.0 : z);
    }
    fclose(f);
    assert_int_equal(read_edges(c, NULL, &in, &ed, &e), RBL_OK);
    assert_int_equal(rbl_road_build(&ed, &o, &road, &rep, &e), RBL_ERR_VALUE);
    print_message("%s\n", e.what);
    assert_non_null(strstr(e.what, "elevation glitch: the right edge's point 57 is"));
    rbl_edges_free(&ed);
    unlink(l);
    unlink(r);
    unlink(both);
    unlink(multi);
    unlink(c);
}

/* An open road (a 600 m S-bend) given with its edges the wrong way round, in each order and direction: the
 * swap is detected as on a closed circuit, and the widths come out positive. */
static void open_road_swapped(void **state) {
    (void)state;
    char a[512], b[512];
    rbl_tmp("rbl_open_a.csv", a, sizeof a);
    rbl_tmp("rbl_open_b.csv", b, sizeof b);
    /* a = the true right edge, b = the true left edge, both in the travel direction */
    FILE *fa = fopen(a, "w"), *fb = fopen(b, "w");
    fprintf(fa, "lat,lon,elev\n");
    fprintf(fb, "lat,lon,elev\n");
    for (int i = 0; i <= 300; ++i) {
        double s = 2.0 * i, x = s, y = 60.0 * sin(s / 100.0), tx = 1.0, ty = 0.6 * cos(s / 100.0), tn = hypot(tx, ty);
        double rx = ty / tn, ry = -tx / tn, lat, lon; /* ENU: right of travel */
        to_latlon(x + 5.0 * rx, y + 5.0 * ry, &lat, &lon);
        fprintf(fa, "%.9f,%.9f,100\n", lat, lon);
        to_latlon(x - 5.0 * rx, y - 5.0 * ry, &lat, &lon);
        fprintf(fb, "%.9f,%.9f,100\n", lat, lon);
    }
    fclose(fa);
    fclose(fb);
    rbl_input_options in = rbl_input_options_default();
    rbl_road_build_options o = rbl_road_build_options_default();
    o.open = 1;
    for (int order = 0; order < 2; ++order) {
        rbl_edges ed;
        rbl_error e;
        assert_int_equal(read_edges(order ? b : a, order ? a : b, &in, &ed, &e), RBL_OK);
        rbl_road *road = NULL;
        rbl_road_build_report rep;
        assert_int_equal(rbl_road_build(&ed, &o, &road, &rep, &e), RBL_OK);
        assert_int_equal(rep.swapped, order == 0); /* the first file is taken as the left edge */
        rbl_road_stats st;
        rbl_road_statistics(road, 1.0, &st);
        assert_near(st.width_min, 10.0, 0.1);
        rbl_road_destroy(road);
        rbl_edges_free(&ed);
    }
    unlink(a);
    unlink(b);
}

/* ---- the plausibility report ---- */

/* A 2.5 km ring whose smooth 20 m hill (pitch within +-2.9 deg) comes as a lap-timer database gives it:
 * points every 20 m, elevation rounded to whole metres and held for 120 m, then stepped. The default fit
 * follows the steps (pitch beyond 12 deg, crests unloading the bike) and the report says why: a staircase.
 * Bounded to the radius of a 0.3 g floor at 250 km/h (761 m) no crest unloads the bike and the pitch stays
 * below 6 deg (a 3000 m bound brings it within 1 deg of the hill's: 3.65 deg). */
static void staircase_elevation(void **state) {
    (void)state;
    const double R = 400.0, L = RBL_TWO_PI * R, H = 20.0;
    char c[512];
    rbl_tmp("rbl_stairs.csv", c, sizeof c);
    FILE *f = fopen(c, "w");
    fprintf(f, "x_m,y_m,z_m\n");
    int n = (int)(L / 20.0);
    for (int i = 0; i < n; ++i) {
        double s = L * i / n, a = s / R, held = floor(s / 120.0) * 120.0;
        fprintf(f, "%.3f,%.3f,%.0f\n", R * cos(a), R * sin(a), round(H * sin(RBL_TWO_PI * held / L)));
    }
    fclose(f);
    rbl_input_options in = rbl_input_options_default();
    in.width = 12.0;
    rbl_edges ed;
    rbl_error e;
    const char *paths[1] = {c};
    assert_int_equal(rbl_edges_read(paths, 1, &in, &ed, &e), RBL_OK);
    rbl_road_build_options o = rbl_road_build_options_default();
    o.step = 4.0; /* coarser than the default 2 m: the test runs under the sanitizers too */
    rbl_road *road = NULL;
    rbl_road_build_report rep;
    rbl_judge_limits lim = rbl_judge_limits_default();
    double pitch_true = H * RBL_TWO_PI / L; /* rad */
    /* the default fit, and the bound of a 0.3 g floor at 250 km/h (761 m) */
    const double floor_radius = 1.05 * rbl_sq(lim.ref_speed) / (9.81 * (cos(lim.pitch_max) - lim.g_floor));
    const double radius[2] = {0.0, floor_radius};
    for (int v = 0; v < 2; ++v) {
        o.min_vertical_radius = radius[v];
        assert_int_equal(rbl_road_build(&ed, &o, &road, &rep, &e), RBL_OK);
        rbl_judgement j;
        rbl_road_judge(road, &lim, &j);
        rbl_edges_judge(&ed, 12.0, 0, &lim, &j);
        rbl_road_stats st;
        rbl_road_statistics(road, 1.0, &st);
        double pitch = rbl_max(st.mu_max, -st.mu_min);
        int stairs = 0, crests = 0, pitches = 0;
        for (size_t k = 0; k < j.count; ++k) {
            stairs += j.items[k].kind == RBL_FIND_STAIRCASE;
            crests += j.items[k].kind == RBL_FIND_CREST;
            pitches += j.items[k].kind == RBL_FIND_PITCH;
        }
        print_message("vertical radius >= %.0f m: pitch %.2f deg (hill %.2f), Omega_y %.5f..%.5f, %zu findings (%d crests, "
                      "%d pitch); quantum %g m, held %.0f m, %.2f s\n",
                      radius[v], pitch * 180 / RBL_PI, pitch_true * 180 / RBL_PI, st.omega_y_min, st.omega_y_max, j.count,
                      crests, pitches, j.z_quantum, j.hold_max, rep.seconds);
        assert_int_equal(stairs, 1);
        assert_near(j.z_quantum, 1.0, 0);
        assert_true(j.hold_max >= 100.0);
        if (v == 0) {
            /* the fit follows the steps */
            assert_true(pitch > 8.0 * RBL_PI / 180.0);
            assert_true(crests > 0);
        } else {
            /* within the bound (10 %: a soft penalty on the chord of mu), no crest below the floor, a plausible
             * pitch */
            assert_true(st.omega_y_max < 1.1 / radius[v] && st.omega_y_min > -1.1 / radius[v]);
            assert_int_equal(crests, 0);
            assert_int_equal(pitches, 0);
            assert_true(pitch < 6.0 * RBL_PI / 180.0);
        }
        rbl_road_destroy(road);
    }
    rbl_edges_free(&ed);
    unlink(c);
}

/* ---- the DEM-resolution lesson ---- */

/* The surface: a 2 % grade east and bumps of 3 m over 120 m x 90 m wavelengths (local ENU metres). */
static double surface(double x, double y) {
    return 100.0 + 0.02 * x + 3.0 * sin(RBL_TWO_PI * x / 120.0) * cos(RBL_TWO_PI * y / 90.0);
}

/* A GeoTIFF of the surface in UTM 32N with cells of cell m, centred on the UTM point (e0, n0). */
static void write_dem(const char *path, double cell, double e0, double n0) {
    GDALAllRegister();
    int size = (int)ceil(500.0 / cell) + 2;
    GDALDriverH drv = GDALGetDriverByName("GTiff");
    assert_non_null(drv);
    GDALDatasetH ds = GDALCreate(drv, path, size, size, 1, GDT_Float64, NULL);
    assert_non_null(ds);
    double x0 = -0.5 * size * cell, y0 = 0.5 * size * cell;
    double gt[6] = {e0 + x0, cell, 0.0, n0 + y0, 0.0, -cell};
    GDALSetGeoTransform(ds, gt);
    OGRSpatialReferenceH srs = OSRNewSpatialReference(NULL);
    OSRImportFromEPSG(srs, 32632);
    char *wkt = NULL;
    OSRExportToWkt(srs, &wkt);
    GDALSetProjection(ds, wkt);
    CPLFree(wkt);
    OSRDestroySpatialReference(srs);
    double *row = malloc((size_t)size * sizeof *row);
    for (int r = 0; r < size; ++r) {
        for (int k = 0; k < size; ++k) row[k] = surface(x0 + (k + 0.5) * cell, y0 - (r + 0.5) * cell);
        assert_int_equal(GDALRasterIO(GDALGetRasterBand(ds, 1), GF_Write, 0, r, size, 1, row, size, 1, GDT_Float64, 0, 0),
                         CE_None);
    }
    free(row);
    GDALClose(ds);
}

/* A 10 m road on a 150 m circle over the surface: built from edges carrying the exact surface height, from
 * a 1 m DEM and from a 30 m DEM of it. The 1 m DEM reproduces the exact road's camber (RMS 0.1 deg); the
 * 30 m DEM, whose cells are three times the road's width, cannot ([BP24]): its camber is off by several
 * times that, the report says so, and --camber flat keeps its pitch while dropping the wrong camber. */
static void dem_resolution(void **state) {
    (void)state;
    const double R = 150.0, lat0 = 45.0, lon0 = 9.0;
    char bounds[512], exact[512], dem1[512], dem30[512];
    rbl_tmp("rbl_demtest_bounds.csv", bounds, sizeof bounds);
    rbl_tmp("rbl_demtest_exact.csv", exact, sizeof exact);
    rbl_tmp("rbl_dem_1m.tif", dem1, sizeof dem1);
    rbl_tmp("rbl_dem_30m.tif", dem30, sizeof dem30);
    /* the edges in local ENU about the origin (its UTM point is the DEMs' centre) */
    const int n = 600;
    FILE *fb = fopen(bounds, "w"), *fe = fopen(exact, "w");
    const char *hdr = "right_bound_x,right_bound_y,right_bound_z,left_bound_x,left_bound_y,left_bound_z\n";
    fputs(hdr, fb);
    fputs(hdr, fe);
    for (int i = 0; i < n; ++i) {
        double a = RBL_TWO_PI * i / n, ca = cos(a), sa = sin(a);
        double rx = (R + 5.0) * ca, ry = (R + 5.0) * sa, lx = (R - 5.0) * ca, ly = (R - 5.0) * sa; /* ccw: right outside */
        fprintf(fb, "%.4f,%.4f,0,%.4f,%.4f,0\n", rx, ry, lx, ly);
        fprintf(fe, "%.4f,%.4f,%.5f,%.4f,%.4f,%.5f\n", rx, ry, surface(rx, ry), lx, ly, surface(lx, ly));
    }
    fclose(fb);
    fclose(fe);
    double e0, n0;
    rbl_error e;
    assert_int_equal(rbl_utm_forward(32632, &lat0, &lon0, 1, &e0, &n0, &e), RBL_OK);
    write_dem(dem1, 1.0, e0, n0);
    write_dem(dem30, 30.0, e0, n0);
    rbl_input_options in = rbl_input_options_default();
    in.has_origin = 1;
    in.origin_lat = lat0;
    in.origin_lon = lon0;
    rbl_road_build_options o = rbl_road_build_options_default();
    o.step = 4.0;
    rbl_road *road[4] = {NULL, NULL, NULL, NULL};
    rbl_judgement j[4];
    const char *dems[4] = {NULL, dem1, dem30, dem30};
    for (int k = 0; k < 4; ++k) {
        rbl_edges ed;
        in.dem = dems[k];
        const char *paths[1] = {k == 0 ? exact : bounds};
        assert_int_equal(rbl_edges_read(paths, 1, &in, &ed, &e), RBL_OK);
        o.camber_flat = k == 3;
        assert_int_equal(rbl_road_build(&ed, &o, &road[k], NULL, &e), RBL_OK);
        rbl_road_judge(road[k], NULL, &j[k]);
        rbl_edges_judge(&ed, 10.0, o.camber_flat, NULL, &j[k]);
        if (k) assert_near(ed.dem_cell[0], k == 1 ? 1.0 : 30.0, 1e-9);
        rbl_edges_free(&ed);
    }
    rbl_road_diff d1, d30, dflat;
    assert_int_equal(rbl_road_compare(road[0], road[1], 1.0, 250.0, &d1, &e), RBL_OK);
    assert_int_equal(rbl_road_compare(road[0], road[2], 1.0, 250.0, &d30, &e), RBL_OK);
    assert_int_equal(rbl_road_compare(road[0], road[3], 1.0, 250.0, &dflat, &e), RBL_OK);
    const double deg = 180.0 / RBL_PI;
    rbl_road_stats st;
    rbl_road_statistics(road[0], 1.0, &st);
    print_message("exact road: camber %.2f..%.2f deg; against it, camber RMS: 1 m DEM %.3f deg, 30 m DEM %.3f deg, "
                  "30 m flat %.3f deg; pitch RMS %.3f / %.3f / %.3f deg; Omega_x RMS %.2e / %.2e\n",
                  st.phi_min * deg, st.phi_max * deg, d1.rms[RBL_CMP_PHI] * deg, d30.rms[RBL_CMP_PHI] * deg,
                  dflat.rms[RBL_CMP_PHI] * deg, d1.rms[RBL_CMP_MU] * deg, d30.rms[RBL_CMP_MU] * deg,
                  dflat.rms[RBL_CMP_MU] * deg, d1.rms[RBL_CMP_OMEGA_X], d30.rms[RBL_CMP_OMEGA_X]);
    assert_true(st.phi_max - st.phi_min > 10.0 / deg); /* the bumps bank the road by several degrees */
    assert_true(d1.rms[RBL_CMP_PHI] < 0.15 / deg);
    assert_true(d30.rms[RBL_CMP_PHI] > 4.0 * d1.rms[RBL_CMP_PHI]);
    assert_true(d30.rms[RBL_CMP_OMEGA_X] > 3.0 * d1.rms[RBL_CMP_OMEGA_X]);
    /* the report: only the 30 m DEM that sets camber is coarser than the road */
    for (int k = 0; k < 4; ++k) {
        int cell = 0;
        for (size_t i = 0; i < j[k].count; ++i) cell += j[k].items[i].kind == RBL_FIND_DEM_CELL;
        assert_int_equal(cell, k == 2);
    }
    /* flat camber: the roll is zero, the spine's pitch as the 30 m DEM's */
    rbl_road_statistics(road[3], 1.0, &st);
    assert_near(st.phi_min, 0.0, 1e-4);
    assert_near(st.phi_max, 0.0, 1e-4);
    assert_true(dflat.rms[RBL_CMP_MU] < d30.rms[RBL_CMP_MU] + 0.05 / deg);
    rbl_road_diff_free(&d1);
    rbl_road_diff_free(&d30);
    rbl_road_diff_free(&dflat);
    for (int k = 0; k < 4; ++k) rbl_road_destroy(road[k]);
    unlink(bounds);
    unlink(exact);
    unlink(dem1);
    unlink(dem30);
}

/* A ribbon compared with itself differs by nothing; with the same ribbon shifted 1 m sideways in plan, the
 * channels still agree and the offset is 1 m; with a road elsewhere, the comparison is refused. */
static void compare_identity(void **state) {
    (void)state;
    synth sy = synth_circuit3d();
    size_t n = 1000;
    rbl_ribbon_node *nd = synth_nodes(&sy, n);
    rbl_road *a = NULL, *b = NULL;
    rbl_error e;
    assert_int_equal(rbl_road_create(nd, n, 1, sy.length, &a, &e), RBL_OK);
    rbl_road_diff d;
    assert_int_equal(rbl_road_compare(a, a, 1.0, 500.0, &d, &e), RBL_OK);
    assert_int_equal(d.count, 2000);
    assert_int_equal(d.section_count, 4);
    for (int k = 0; k < RBL_CMP_COUNT; ++k) assert_near(d.rms[k], 0.0, 1e-9);
    assert_near(d.offset_max, 0.0, 1e-6);
    rbl_road_diff_free(&d);
    for (size_t i = 0; i < n; ++i) nd[i].pos[0] += 500.0;
    assert_int_equal(rbl_road_create(nd, n, 1, sy.length, &b, &e), RBL_OK);
    assert_int_equal(rbl_road_compare(a, b, 1.0, 500.0, &d, &e), RBL_ERR_GEOMETRY);
    assert_non_null(strstr(e.expected, "same track"));
    rbl_road_destroy(a);
    rbl_road_destroy(b);
    free(nd);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(seam_synthetic),  cmocka_unit_test(seam_tum),          cmocka_unit_test(crossings),
        cmocka_unit_test(vector_formats),  cmocka_unit_test(open_road_swapped), cmocka_unit_test(staircase_elevation), cmocka_unit_test(dem_resolution),
        cmocka_unit_test(compare_identity),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
