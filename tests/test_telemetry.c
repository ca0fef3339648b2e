/* sim/ telemetry: a logged lap generated from a simulated one is recovered (lap time, time difference);
 * the real 2024 Hungaroring qualifying laps (../shared, not copied: no license) come back near their logged lap
 * and sector times. */
#include "rbl_test.h"

#include <stdlib.h>

#include "rbl_csv.h"
#include "rbl_math.h"
#include "rbl_plot.h"
#include "rbl_sim.h"
#include "rbl_road_input.h"
#include "rbl_spline.h"
#include "rbl_synth.h"
#include "rbl_telemetry.h"
#include "rbl_telemetry_check.h"
#include "rbl_telemetry_compare.h"
#include "rbl_telemetry_gps.h"

static const char *const drivers[20] = {"NOR", "PIA", "VER", "SAI", "HAM", "LEC", "PER", "RUS", "ALO", "STR",
                                        "RIC", "TSU", "HUL", "BOT", "ALB", "MAG", "OCO", "SAR", "GAS", "ZHO"};

/* a log along a known closed path (a 300 m x 150 m stadium at a known speed law), sampled at 4 Hz with noise */
static void synthetic_log(rbl_log *l, double noise, double t0) {
    memset(l, 0, sizeof *l);
    snprintf(l->name, sizeof l->name, "synthetic");
    const double R = 50.0, A = 300.0, L = 2.0 * A + RBL_TWO_PI * R;
    /* constant speed 40 m/s: t(s) = s / 40 */
    size_t n = (size_t)(L / 40.0 / 0.25);
    l->count = l->v_count = n;
    l->t = malloc(n * sizeof(double));
    l->x = malloc(n * sizeof(double));
    l->y = malloc(n * sizeof(double));
    l->tv = malloc(n * sizeof(double));
    l->v = malloc(n * sizeof(double));
    unsigned long long seed = 99;
    for (size_t i = 0; i < n; ++i) {
        double t = t0 + 0.25 * (double)i, s = 40.0 * t, x, y;
        if (s < A) x = s, y = 0.0;
        else if (s < A + RBL_PI * R) x = A + R * sin((s - A) / R), y = R - R * cos((s - A) / R);
        else if (s < 2 * A + RBL_PI * R) x = A - (s - A - RBL_PI * R), y = 2 * R;
        else x = -R * sin((s - 2 * A - RBL_PI * R) / R), y = R + R * cos((s - 2 * A - RBL_PI * R) / R);
        double r[2];
        for (int k = 0; k < 2; ++k) {
            seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
            r[k] = ((double)(seed >> 11) / 9007199254740992.0 - 0.5) * 2.0 * sqrt(3.0) * noise;
        }
        l->t[i] = l->tv[i] = t;
        l->x[i] = x + r[0];
        l->y[i] = y + r[1];
        l->v[i] = 40.0;
    }
    l->has_positions = 1;
    l->logged_lap_time = L / 40.0;
}

static void synthetic_recovery(void **state) {
    (void)state;
    rbl_log logs[2];
    synthetic_log(&logs[0], 0.0, 0.1);
    synthetic_log(&logs[1], 0.3, 0.17);
    rbl_track_ref ref;
    rbl_error e;
    assert_int_equal(rbl_track_ref_from_log(&logs[0], &ref, &e), RBL_OK);
    assert_rel(ref.length, 600.0 + RBL_TWO_PI * 50.0, 2e-3);
    double line = rbl_track_line(logs, 2, &ref);
    for (int k = 0; k < 2; ++k) {
        rbl_aligned a;
        assert_int_equal(rbl_align(&logs[k], &ref, line, &a, &e), RBL_OK);
        print_message("synthetic %d: lap %.4f s (exact %.4f s)\n", k, a.lap_time, logs[k].logged_lap_time);
        /* 0.3 m position noise at 40 m/s: about 0.01 s */
        assert_near(a.lap_time, logs[k].logged_lap_time, 0.02);
        /* halfway: t = L/2 / 40 */
        assert_near(rbl_aligned_time_at(&a, 0.5 * ref.length), 0.5 * ref.length / 40.0, 0.02);
        rbl_aligned_free(&a);
    }
    rbl_track_ref_free(&ref);
    rbl_log_free(&logs[0]);
    rbl_log_free(&logs[1]);
}

static void hungaroring_quali(void **state) {
    (void)state;
    char p[600];
    rbl_shared("f1-hungary-2024-quali-telemetry/2024_Hungarian_GP_Qualifying_telemetry/NOR_telemetry.json", p, sizeof p);
    rbl_log logs[20];
    rbl_error e;
    for (int k = 0; k < 20; ++k) {
        snprintf(p, sizeof p, "%s/f1-hungary-2024-quali-telemetry/2024_Hungarian_GP_Qualifying_telemetry/%s_telemetry.json",
                 RBL_SHARED_DATA, drivers[k]);
        assert_int_equal(rbl_log_read(p, NULL, &logs[k], &e), RBL_OK);
    }
    rbl_track_ref ref;
    assert_int_equal(rbl_track_ref_from_log(&logs[0], &ref, &e), RBL_OK);
    double line = rbl_track_line(logs, 20, &ref);
    rbl_aligned al[20];
    double worst = 0.0, worst_sector = 0.0, sum = 0.0;
    /* sector boundaries from the pole lap's logged sector times */
    double s1 = NAN, s2 = NAN;
    for (int k = 0; k < 20; ++k) assert_int_equal(rbl_align(&logs[k], &ref, line, &al[k], &e), RBL_OK);
    for (double s = 0.0; s < ref.length && !isfinite(s2); s += 0.05) {
        double t = rbl_aligned_time_at(&al[0], s);
        if (!isfinite(s1) && t >= logs[0].logged_sectors[0]) s1 = s;
        if (t >= logs[0].logged_sectors[0] + logs[0].logged_sectors[1]) s2 = s;
    }
    for (int k = 0; k < 20; ++k) {
        double err = al[k].lap_time - logs[k].logged_lap_time;
        double t1 = rbl_aligned_time_at(&al[k], s1), t2 = rbl_aligned_time_at(&al[k], s2);
        double es[3] = {t1 - logs[k].logged_sectors[0], t2 - t1 - logs[k].logged_sectors[1],
                        al[k].lap_time - t2 - logs[k].logged_sectors[2]};
        print_message("%s: lap %.3f s, logged %.3f s, error %+.3f s; sector errors %+.3f %+.3f %+.3f s\n", drivers[k],
                      al[k].lap_time, logs[k].logged_lap_time, err, es[0], es[1], es[2]);
        worst = fmax(worst, fabs(err));
        sum += err * err;
        for (int q = 0; q < 3; ++q) worst_sector = fmax(worst_sector, fabs(es[q]));
    }
    double nor_ver = al[2].lap_time - al[0].lap_time;
    print_message("Hungaroring: lap-time error rms %.3f s, largest %.3f s; sectors largest %.3f s; NOR-VER %.3f s "
                  "(logged 0.046 s)\n", sqrt(sum / 20.0), worst, worst_sector, nor_ver);
    /* the targets: every lap within 0.1 s, every sector within 0.15 s, NOR-VER within 0.05 s of the logged
     * 0.046 s */
    assert_true(worst < 0.1);
    assert_true(worst_sector < 0.15);
    assert_near(nor_ver, 0.046, 0.05);
    for (int k = 0; k < 20; ++k) {
        rbl_aligned_free(&al[k]);
        rbl_log_free(&logs[k]);
    }
    rbl_track_ref_free(&ref);
}


/* ---- logs in lat/lon, on the exact rounded rectangle of rbl_synth.h placed at Mugello ---- */

typedef struct track {
    rbl_road *road;
    rbl_corridor corridor;
    rbl_georef geo;
} track;

static void track_setup(track *t) {
    synth sy = synth_circuit_tight();
    rbl_ribbon_node *nd = synth_nodes(&sy, 1000);
    rbl_error e;
    assert_int_equal(rbl_road_create(nd, 1000, 1, sy.length, &t->road, &e), RBL_OK);
    free(nd);
    memset(&t->geo, 0, sizeof t->geo);
    t->geo.valid = 1;
    t->geo.lat = 43.9976;
    t->geo.lon = 11.3714;
    t->geo.epsg = 32632;
    assert_int_equal(rbl_utm_forward(32632, &t->geo.lat, &t->geo.lon, 1, &t->geo.easting, &t->geo.northing, &e), RBL_OK);
    rbl_road_set_georef(t->road, &t->geo);
    assert_int_equal(rbl_corridor_from_road(t->road, &t->corridor, &e), RBL_OK);
}

static void track_free(track *t) {
    rbl_corridor_free(&t->corridor);
    rbl_road_destroy(t->road);
}

/* A lap along the spine at offset n (left +) from spine s0, speed v(s) (m/s), sampled every dt from t0, for
 * the distance `laps` laps; positions in the ribbon's ENU frame. */
static void spine_log(const track *t, double s0, double n_off, double (*v)(double s, const double *p), const double *par,
                      double t0, double dt, double laps, rbl_log *l) {
    memset(l, 0, sizeof *l);
    snprintf(l->name, sizeof l->name, "spine");
    double L = rbl_road_length(t->road), s = s0, tt = t0;
    size_t cap = (size_t)(laps * L / 5.0 / dt) + 16, n = 0;
    l->t = malloc(cap * sizeof(double)), l->x = malloc(cap * sizeof(double)), l->y = malloc(cap * sizeof(double));
    l->tv = malloc(cap * sizeof(double)), l->v = malloc(cap * sizeof(double));
    while (s < s0 + laps * L && n < cap) {
        rbl_road_point p;
        rbl_road_eval(t->road, fmod(s, L), &p, NULL);
        double q[3], enu[3];
        for (int c = 0; c < 3; ++c) q[c] = p.pos[c] - n_off * p.n[c];
        rbl_ned_to_enu(q, enu);
        double vv = v(fmod(s, L), par);
        l->t[n] = l->tv[n] = tt, l->x[n] = enu[0], l->y[n] = enu[1], l->v[n] = vv;
        ++n;
        /* midpoint step of ds/dt = v(s) */
        double vm = v(fmod(s + 0.5 * dt * vv, L), par);
        s += dt * vm;
        tt += dt;
    }
    l->count = l->v_count = n;
    l->has_positions = 1;
    l->logged_lap_time = NAN;
}

static double v_const(double s, const double *p) {
    (void)s;
    return p[0];
}

/* p = {v, a1, b1, v1, a2, b2, v2}: v, but v1 on [a1, b1) and v2 on [a2, b2) */
static double v_zones(double s, const double *p) {
    if (s >= p[1] && s < p[2]) return p[3];
    if (s >= p[4] && s < p[5]) return p[6];
    return p[0];
}

static void to_latlon(const track *t, const rbl_log *l, double *lat, double *lon) {
    double *e = malloc(l->count * sizeof *e), *no = malloc(l->count * sizeof *no);
    for (size_t i = 0; i < l->count; ++i) e[i] = l->x[i] + t->geo.easting, no[i] = l->y[i] + t->geo.northing;
    rbl_error err;
    assert_int_equal(rbl_utm_inverse(t->geo.epsg, e, no, l->count, lat, lon, &err), RBL_OK);
    free(e);
    free(no);
}

/* Every lat/lon format reads back to the same positions, times and speeds, projected into the ribbon's frame. */
static void gps_formats(void **state) {
    (void)state;
    track t;
    track_setup(&t);
    const double par[1] = {30.0};
    rbl_log ref;
    spine_log(&t, 0.5, 2.0, v_const, par, 0.0, 0.1, 1.0, &ref);
    double *lat = malloc(ref.count * sizeof *lat), *lon = malloc(ref.count * sizeof *lon);
    to_latlon(&t, &ref, lat, lon);
    char path[5][600];
    rbl_tmp("log_latlon.csv", path[0], sizeof path[0]);
    rbl_tmp("log_racechrono.csv", path[1], sizeof path[1]);
    rbl_tmp("log_aim.csv", path[2], sizeof path[2]);
    rbl_tmp("log.vbo", path[3], sizeof path[3]);
    rbl_tmp("log.gpx", path[4], sizeof path[4]);
    FILE *f[5];
    for (int k = 0; k < 5; ++k) assert_non_null(f[k] = fopen(path[k], "w"));
    fprintf(f[0], "time_s,lat,lon,speed_kph\n");
    fprintf(f[1], "This file is created using RaceChrono v8\nFormat,3\nSession title,\"test, one\"\nTrack name,synthetic\n\n"
                  "timestamp,fragment_id,lap_number,elapsed_time,distance_traveled,latitude,longitude,speed,speed\n"
                  "unix time,,,s,m,deg,deg,m/s,km/h\n,,,,,100: gps,100: gps,100: gps,calc\n");
    fprintf(f[2], "\"Format\",\"AiM CSV File\"\n\"Session\",\"test\"\n\n\"Time\",\"GPS Speed\",\"GPS Latitude\",\"GPS Longitude\"\n"
                  "\"s\",\"km/h\",\"deg\",\"deg\"\n");
    fprintf(f[3], "File created on 20/07/2024 @ 12:34\n[header]\nsatellites\ntime\nlatitude\nlongitude\nvelocity kmh\n\n"
                  "[comments]\nsynthetic\n\n[column names]\nsats time lat long velocity heading height\n\n[data]\n");
    fprintf(f[4], "<?xml version=\"1.0\"?>\n<gpx version=\"1.1\" creator=\"test\" xmlns=\"http://www.topografix.com/GPX/1/1\">"
                  "<trk><name>t</name><trkseg>\n");
    for (size_t i = 0; i < ref.count; ++i) {
        double tt = ref.t[i], v = ref.v[i];
        fprintf(f[0], "%.3f,%.10f,%.10f,%.4f\n", tt, lat[i], lon[i], 3.6 * v);
        fprintf(f[1], "%.3f,1,1,%.3f,0,%.10f,%.10f,%.4f,%.4f\n", 1721470000.0 + tt, tt, lat[i], lon[i], v, 3.6 * v);
        if (i % 3 == 1) fprintf(f[1], "%.3f,1,1,%.3f,0,,,,\n", 1721470000.05 + tt, tt); /* another channel's row */
        fprintf(f[2], "%.3f,%.4f,%.10f,%.10f\n", tt, 3.6 * v, lat[i], lon[i]);
        double hms = 12 * 10000 + 34 * 100 + 56.0 + tt;
        double hh = 12, mm = 34 + floor((56.0 + tt) / 60.0), ss = fmod(56.0 + tt, 60.0);
        hms = hh * 10000 + mm * 100 + ss;
        fprintf(f[3], "011 %09.3f %+.8f %+.8f %07.3f 000.00 +00100.00\n", hms, 60.0 * lat[i], -60.0 * lon[i], 3.6 * v);
        fprintf(f[4], "<trkpt lat=\"%.10f\" lon=\"%.10f\"><time>2024-07-20T12:%02d:%06.3fZ</time></trkpt>\n", lat[i], lon[i],
                34 + (int)floor((56.0 + tt) / 60.0), fmod(56.0 + tt, 60.0));
    }
    fprintf(f[4], "</trkseg></trk></gpx>\n");
    for (int k = 0; k < 5; ++k) fclose(f[k]);
    for (int k = 0; k < 5; ++k) {
        rbl_log l;
        rbl_error e;
        if (rbl_log_read_any(path[k], NULL, &l, &e) != RBL_OK) print_error("%s: %s\n", path[k], e.what);
        assert_int_equal(l.frame, RBL_FRAME_WGS84);
        assert_int_equal((int)l.count, (int)ref.count);
        assert_int_equal(rbl_log_project(&l, rbl_road_georef(t.road), NULL, &e), RBL_OK);
        double dx = 0.0, dt = 0.0, dv = 0.0;
        for (size_t i = 0; i < l.count; ++i) {
            dx = fmax(dx, hypot(l.x[i] - ref.x[i], l.y[i] - ref.y[i]));
            dt = fmax(dt, fabs(l.t[i] - ref.t[i]));
            /* the GPX log has no speed: it comes from the positions, which run 2 m outside the spine and so move up
             * to v n / R = 30 * 2 / 38 = 1.6 m/s faster in the corners than the spine speed they were laid with */
            dv = fmax(dv, fabs(rbl_interp1(l.tv, l.v, l.v_count, l.t[i]) - ref.v[i]));
        }
        print_message("%s: positions within %.2g m, times %.2g s, speeds %.2g m/s\n", path[k], dx, dt, dv);
        assert_true(dx < 0.01);
        assert_true(dt < 2e-3);
        assert_true(dv < (k == 4 ? 1.7 : 1e-3));
        /* it lies on the ribbon, forward, around the whole lap */
        rbl_fit_report r;
        assert_int_equal(rbl_log_fit(&l, &t.corridor, 1.0, &r, NULL, &e), RBL_OK);
        assert_int_equal(rbl_fit_accept(&r, path[k], "synthetic", 1.0, NULL, &e), RBL_OK);
        assert_near(r.inside, 1.0, 0.0);
        assert_near(r.median_offset, 2.0, 0.05);
        rbl_log_free(&l);
    }
    /* the VBOX log names its longitude positive to the west: read as east, it lands 1700 km away */
    rbl_log l;
    rbl_error e;
    assert_int_equal(rbl_log_read_any(path[3], NULL, &l, &e), RBL_OK);
    assert_true(l.lon[0] > 11.0 && l.lon[0] < 12.0);
    rbl_log_free(&l);
    free(lat);
    free(lon);
    rbl_log_free(&ref);
    track_free(&t);
}

/* Logs that do not lie on the track are refused with the distance found; a log in its own frame is put on it by a
 * rigid motion. */
static void refused_and_registered(void **state) {
    (void)state;
    track t;
    track_setup(&t);
    const double par[1] = {30.0};
    rbl_log l;
    rbl_error e;
    rbl_fit_report r;
    /* 10 km east */
    spine_log(&t, 0.5, 0.0, v_const, par, 0.0, 0.2, 1.0, &l);
    for (size_t i = 0; i < l.count; ++i) l.x[i] += 10000.0;
    assert_int_equal(rbl_log_fit(&l, &t.corridor, 5.0, &r, NULL, &e), RBL_OK);
    assert_int_equal(rbl_fit_accept(&r, "far.csv", "road.csv", 5.0, NULL, &e), RBL_ERR_GEOMETRY);
    print_message("10 km away: %s\n", e.what);
    assert_true(r.inside == 0.0 && r.median_outside > 9000.0);
    assert_non_null(strstr(e.what, " km beyond the edges"));
    /* in a frame rotated by 50 degrees about a far origin (FastF1-like): refused, then registered */
    const double a = 50.0 * RBL_PI / 180.0;
    for (size_t i = 0; i < l.count; ++i) {
        double x = l.x[i] - 10000.0, y = l.y[i];
        l.x[i] = cos(a) * x - sin(a) * y + 1234.0;
        l.y[i] = sin(a) * x + cos(a) * y - 567.0;
    }
    assert_int_equal(rbl_log_fit(&l, &t.corridor, 5.0, &r, NULL, &e), RBL_OK);
    assert_int_equal(rbl_fit_accept(&r, "rotated.csv", "road.csv", 5.0, NULL, &e), RBL_ERR_GEOMETRY);
    rbl_rigid m;
    assert_int_equal(rbl_log_register(&l, &t.corridor, &m, &e), RBL_OK);
    print_message("registered: %.4f deg, (%.3f, %.3f) m, rms %.3f m\n", m.angle * 180 / RBL_PI, m.tx, m.ty, m.rms);
    /* the rounded rectangle has a half-lap symmetry: a rotation by pi maps it onto itself */
    assert_near(remainder(m.angle + a, RBL_PI), 0.0, 1e-3);
    rbl_log_move(&l, &m);
    assert_true(m.rms < 0.5);
    assert_int_equal(rbl_log_fit(&l, &t.corridor, 5.0, &r, NULL, &e), RBL_OK);
    assert_int_equal(rbl_fit_accept(&r, "rotated.csv", "road.csv", 5.0, NULL, &e), RBL_OK);
    rbl_log_free(&l);
    /* backwards: the same positions in reverse order */
    spine_log(&t, 0.5, 0.0, v_const, par, 0.0, 0.2, 1.0, &l);
    for (size_t i = 0; i < l.count / 2; ++i) {
        size_t j = l.count - 1 - i;
        double x = l.x[i], y = l.y[i];
        l.x[i] = l.x[j], l.y[i] = l.y[j], l.x[j] = x, l.y[j] = y;
    }
    assert_int_equal(rbl_log_fit(&l, &t.corridor, 5.0, &r, NULL, &e), RBL_OK);
    assert_int_equal(rbl_fit_accept(&r, "reversed.csv", "road.csv", 5.0, NULL, &e), RBL_ERR_GEOMETRY);
    assert_non_null(strstr(e.what, "backwards"));
    rbl_log_free(&l);
    /* half a lap */
    spine_log(&t, 0.5, 0.0, v_const, par, 0.0, 0.2, 0.5, &l);
    assert_int_equal(rbl_log_fit(&l, &t.corridor, 5.0, &r, NULL, &e), RBL_OK);
    assert_int_equal(rbl_fit_accept(&r, "half.csv", "road.csv", 5.0, NULL, &e), RBL_ERR_GEOMETRY);
    assert_non_null(strstr(e.what, "covers only part"));
    rbl_log_free(&l);
    /* standing at one point on the road */
    spine_log(&t, 0.5, 0.0, v_const, par, 0.0, 0.2, 1.0, &l);
    for (size_t i = 0; i < l.count; ++i) l.x[i] = l.x[0], l.y[i] = l.y[0], l.v[i] = 0.0;
    assert_int_equal(rbl_log_fit(&l, &t.corridor, 5.0, &r, NULL, &e), RBL_OK);
    assert_int_equal(rbl_fit_accept(&r, "still.csv", "road.csv", 5.0, NULL, &e), RBL_ERR_GEOMETRY);
    rbl_log_free(&l);
    /* a speed in km/h taken for m/s */
    spine_log(&t, 0.5, 0.0, v_const, par, 0.0, 0.2, 1.0, &l);
    for (size_t i = 0; i < l.v_count; ++i) l.v[i] *= 3.6;
    assert_int_equal(rbl_log_fit(&l, &t.corridor, 5.0, &r, NULL, &e), RBL_OK);
    assert_int_equal(rbl_fit_accept(&r, "kmh.csv", "road.csv", 5.0, NULL, &e), RBL_ERR_VALUE);
    assert_non_null(strstr(e.what, "km/h read as m/s"));
    assert_near(r.speed_ratio, 3.6, 0.01);
    rbl_log_free(&l);
    track_free(&t);
}

/* A session of laps at 30, 32 and 31 m/s is cut at the line: the fastest lap, or the one asked for. */
static void session_laps(void **state) {
    (void)state;
    track t;
    track_setup(&t);
    double L = rbl_road_length(t.road);
    /* speeds by lap, from 100 m before the line */
    rbl_log l;
    const double par[1] = {30.0};
    spine_log(&t, L - 100.0, 0.0, v_const, par, 0.0, 0.1, 3.3, &l);
    /* re-time: lap k (from the line) at v_k */
    const double v[4] = {30.0, 30.0, 32.0, 31.0};
    double tt = 0.0, prev_d = -100.0;
    for (size_t i = 0; i < l.count; ++i) {
        double d = -100.0 + 30.0 * 0.1 * (double)i; /* the positions were laid at 30 m/s */
        int lap = d < 0 ? 0 : 1 + (int)floor(d / L);
        if (i) tt += (d - prev_d) / v[lap > 3 ? 3 : lap];
        l.t[i] = l.tv[i] = tt;
        l.v[i] = v[lap > 3 ? 3 : lap];
        prev_d = d;
    }
    double tc[8], lt;
    size_t nc = rbl_log_crossings(&l, &t.corridor, 5.0, tc, 8);
    assert_int_equal((int)nc, 4);
    rbl_error e;
    assert_int_equal(rbl_log_pick_lap(&l, tc, nc, 0, &lt, &e), RBL_OK);
    print_message("fastest lap %.4f s (exact %.4f s)\n", lt, L / 32.0);
    assert_near(lt, L / 32.0, 5e-3); /* the crossing interpolated between samples 3 m apart */
    assert_true(l.t[0] < 0.0 && l.t[0] > -2.1); /* re-timed from the line, two seconds before it kept */
    rbl_track_ref ref;
    assert_int_equal(rbl_track_ref_from_road(t.road, &ref, &e), RBL_OK);
    rbl_aligned al;
    assert_int_equal(rbl_align(&l, &ref, 0.0, &al, &e), RBL_OK);
    double path = 0.0;
    for (size_t i = 1; i < l.count; ++i)
        if (l.t[i] > 0 && l.t[i] <= lt) path += hypot(l.x[i] - l.x[i - 1], l.y[i] - l.y[i - 1]);
    print_message("aligned %.4f s; path %.3f m over the lap, ref %.3f m\n", al.lap_time, path, ref.length);
    /* the alignment closes the lap within 0.1 % (0.07 % here: its speed integral against the ribbon's reference) */
    assert_rel(al.lap_time, L / 32.0, 1e-3);
    rbl_aligned_free(&al);
    rbl_track_ref_free(&ref);
    rbl_log_free(&l);
    /* asking for a lap it does not have */
    spine_log(&t, L - 100.0, 0.0, v_const, par, 0.0, 0.1, 1.5, &l);
    nc = rbl_log_crossings(&l, &t.corridor, 5.0, tc, 8);
    assert_int_equal((int)nc, 2);
    assert_int_equal(rbl_log_pick_lap(&l, tc, nc, 2, &lt, &e), RBL_ERR_USAGE);
    rbl_log_free(&l);
    track_free(&t);
}

/* Gains and losses by corner: a log slower in corner 2 and faster in corner 4 than the first shows both signs,
 * in the right corners, of the right size, and the corners sum to the lap. */
static void gains_both_signs(void **state) {
    (void)state;
    track t;
    track_setup(&t);
    rbl_log logs[2];
    const double par0[1] = {30.0};
    /* corner apexes at 295, 505, 845, 1055 m (test_plots); slower on [470, 540), faster on [1020, 1090) */
    const double par1[7] = {30.0, 470.0, 540.0, 25.0, 1020.0, 1090.0, 36.0};
    spine_log(&t, 0.05, 0.0, v_const, par0, 0.05 / 30.0, 0.1, 1.05, &logs[0]);
    spine_log(&t, 0.05, 0.0, v_zones, par1, 0.05 / 30.0, 0.1, 1.05, &logs[1]);
    rbl_track_ref ref;
    rbl_error e;
    assert_int_equal(rbl_track_ref_from_road(t.road, &ref, &e), RBL_OK);
    rbl_aligned al[2];
    for (int k = 0; k < 2; ++k) assert_int_equal(rbl_align(&logs[k], &ref, 0.0, &al[k], &e), RBL_OK);
    /* the alignment on a ribbon's reference: within 0.05 % of the exact lap */
    print_message("constant 30 m/s: aligned %.4f s, exact %.4f s\n", al[0].lap_time, rbl_road_length(t.road) / 30.0);
    assert_rel(al[0].lap_time, rbl_road_length(t.road) / 30.0, 5e-4);
    rbl_compare *cmp = calloc(1, sizeof *cmp);
    assert_int_equal(rbl_compare_build(logs, al, 2, &t.corridor, 0.0, NULL, 0, RBL_UNITS_KMH, cmp, &e), RBL_OK);
    assert_int_equal((int)cmp->corner_count, 4);
    double lost = 70.0 * (1.0 / 25.0 - 1.0 / 30.0), won = 70.0 * (1.0 / 36.0 - 1.0 / 30.0), sum = 0.0;
    for (size_t q = 0; q < 4; ++q) {
        print_message("T%d at %.0f [%.0f, %.0f]: %+.4f s (entry %+.4f)\n", cmp->corner[q].number, cmp->corner[q].apex,
                      cmp->corner[q].start, cmp->corner[q].end, cmp->gain[1][q], cmp->entry[1][q]);
        sum += cmp->gain[1][q];
    }
    assert_near(cmp->gain[1][1], lost, 0.01);
    assert_near(cmp->gain[1][3], won, 0.01);
    assert_near(cmp->gain[1][0], 0.0, 0.01);
    assert_near(cmp->gain[1][2], 0.0, 0.01);
    assert_near(sum, al[1].lap_time - al[0].lap_time, 0.01);
    assert_near(al[1].lap_time - al[0].lap_time, lost + won, 0.02);
    /* the corner table shows both signs */
    int plus = 0, minus = 0;
    for (int row = 1; row < cmp->corners.rows; ++row) {
        plus += cmp->corners.cell[row][2][0] == '+' && strcmp(cmp->corners.cell[row][2], "+0.000") != 0;
        minus += cmp->corners.cell[row][2][0] == '-';
    }
    assert_true(plus >= 1 && minus >= 1);
    /* the plots: what they drew */
    rbl_plot_log *log = calloc(1, sizeof *log);
    rbl_plot_options o = rbl_plot_options_default();
    o.format = RBL_PLOT_SVG;
    o.log = log;
    char dir[600];
    rbl_tmp("tele_plots", dir, sizeof dir);
    assert_int_equal(rbl_sim_mkdir(dir, &e), RBL_OK);
    assert_int_equal(rbl_compare_write_plots(cmp, dir, &o, &e), RBL_OK);
    assert_int_equal((int)log->count, 4);
    const rbl_plot_record *r = &log->record[0];
    assert_non_null(strstr(r->file, "telemetry_speed"));
    assert_string_equal(r->ylabel, "speed [km/h]");
    assert_true(r->series_count == 2 && r->points[0] == cmp->m && r->points[1] == cmp->m && r->marker_count == 4);
    assert_true(r->y1 >= 36.0 * 3.6 && r->y0 <= 25.0 * 3.6 && r->legend_outside);
    r = &log->record[1];
    assert_non_null(strstr(r->file, "telemetry_time_difference"));
    assert_true(r->marker_count == 4 && r->y1 >= lost && r->y0 <= 0.0);
    r = &log->record[2];
    assert_non_null(strstr(r->file, "telemetry_gains"));
    assert_true(r->points[0] == 4 && r->y1 >= lost - 0.01 && r->y0 <= won + 0.01 && r->legend_outside);
    r = &log->record[3];
    assert_string_equal(r->kind, "map");
    assert_true(r->marker_count == 4 && r->series_count >= 4);
    free(log);
    /* custom sectors: their times, no logged comparison */
    rbl_compare_free(cmp);
    const double sec[2] = {400.0, 950.0};
    assert_int_equal(rbl_compare_build(logs, al, 2, &t.corridor, 0.0, sec, 2, RBL_UNITS_KMH, cmp, &e), RBL_OK);
    assert_int_equal(cmp->sectors_logged, 0);
    assert_near(cmp->sector[1][1] - cmp->sector[0][1], lost, 0.01);
    assert_near(cmp->sector[1][2] - cmp->sector[0][2], won, 0.01);
    rbl_compare_free(cmp);
    free(cmp);
    for (int k = 0; k < 2; ++k) {
        rbl_aligned_free(&al[k]);
        rbl_log_free(&logs[k]);
    }
    rbl_track_ref_free(&ref);
    track_free(&t);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(synthetic_recovery),
        cmocka_unit_test(hungaroring_quali),
        cmocka_unit_test(gps_formats),
        cmocka_unit_test(refused_and_registered),
        cmocka_unit_test(session_laps),
        cmocka_unit_test(gains_both_signs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
