/* vehicle/: docs/model.md §5.7 items 1-5 and the §3.5 properties, polar table, imported tables, vehicle files. */
#include "rbl_test.h"

#include <stdlib.h>

#include "rbl_math.h"
#include "rbl_vehicle.h"

static const double G = 9.81;

static rbl_vehicle *make(rbl_vehicle_def d) {
    rbl_error e;
    assert_int_equal(rbl_vehicle_def_validate(&d, NULL, &e), RBL_OK);
    rbl_vehicle *v = rbl_vehicle_create(&d);
    assert_non_null(v);
    return v;
}

/* §5.7-1: flat circle: V_lim = sqrt(mu_y g R), lean atan(mu_y), the envelope shrinks to the coasting point */
static void flat_circle(void **state) {
    (void)state;
    rbl_vehicle *v = make(rbl_vehicle_def_default());
    for (int k = 0; k < 2; ++k) {
        double R = k ? 50.0 : 40.0;
        rbl_path_point pt = {1.0 / R, 0.0, 0.0, G};
        rbl_limit lim;
        double vl = rbl_vehicle_speed_limit(v, &pt, 200.0, &lim);
        assert_rel(vl, sqrt(1.13 * G * R), 1e-12);
        assert_near(vl, k ? 23.54 : 21.06, 0.005);
        assert_int_equal(lim, RBL_LIMIT_GRIP);
        rbl_bounds b;
        rbl_vehicle_bounds(v, vl, G, vl * vl / R, &b);
        double coast = -rbl_vehicle_resistance(v, vl, G);
        assert_int_equal(b.feasible, 1);
        /* k = sqrt(1 - r^2) at r = 1 - O(1e-16) amplifies round-off to O(1e-8): tolerance 1e-6 */
        assert_rel(b.ax_max, coast, 1e-6);
        assert_rel(b.ax_min, coast, 1e-6);
    }
    assert_near(atan(1.13) * 180.0 / RBL_PI, 48.5, 0.05);
    rbl_vehicle_destroy(v);
    /* without drag and rolling resistance the steady speed equals V_lim: ax_max(V_lim) = 0 */
    rbl_vehicle_def d = rbl_vehicle_def_default();
    d.drag_area = 0.0;
    d.rolling_coeff = 0.0;
    v = make(d);
    rbl_path_point pt = {1.0 / 40.0, 0.0, 0.0, G};
    double vl = rbl_vehicle_speed_limit(v, &pt, 200.0, NULL);
    rbl_bounds b;
    rbl_vehicle_bounds(v, vl, G, vl * vl / 40.0, &b);
    assert_near(b.ax_max, 0.0, 1e-6); /* the same sqrt(1 - r^2) round-off as above */
    rbl_vehicle_destroy(v);
}

/* §5.7-2: banked horizontal circle: V^2 = g R (mu_y + tan phi)/(1 - mu_y tan phi) */
static void banked_circle(void **state) {
    (void)state;
    rbl_vehicle *v = make(rbl_vehicle_def_default());
    static const double cases[3][3] = {{5.3, 40.0, 23.15}, {5.3, 50.0, 25.88}, {10.0, 40.0, 25.30}};
    for (int c = 0; c < 3; ++c) {
        double phi = cases[c][0] * RBL_PI / 180.0, R = cases[c][1];
        /* on the spine, chi = 0: kappa_g = Omega_z = c_phi/R, kappa_n = Omega_y = s_phi/R,
         * g_b = g s_phi, g_nu = g c_phi */
        rbl_path_point pt = {cos(phi) / R, sin(phi) / R, G * sin(phi), G * cos(phi)};
        double vl = rbl_vehicle_speed_limit(v, &pt, 200.0, NULL);
        double exact = sqrt(G * R * (1.13 + tan(phi)) / (1.0 - 1.13 * tan(phi)));
        assert_rel(vl, exact, 1e-12);
        assert_near(vl, cases[c][2], 0.005);
        /* apparent accelerations at V_lim sit on the cornering limit |ay~| = mu_y g~ */
        double gt = G * cos(phi) + vl * vl * sin(phi) / R, ay = vl * vl * cos(phi) / R - G * sin(phi);
        assert_rel(ay, 1.13 * gt, 1e-12);
    }
    rbl_vehicle_destroy(v);
}

/* §5.7-3: straight-line acceleration: wheelie b g / h, rear traction mu_x (w-b) g/(w - mu_x h) */
static void straight_acceleration(void **state) {
    (void)state;
    rbl_vehicle_def d = rbl_vehicle_def_default();
    d.torque_scale = 1e3;
    d.drag_area = 0.0;
    rbl_vehicle *v = make(d);
    rbl_bounds b;
    rbl_vehicle_bounds(v, 20.0, G, 0.0, &b);
    assert_rel(b.ax_max, 0.69 * G / 0.66, 1e-12);
    assert_near(b.ax_max, 10.26, 0.005);
    assert_int_equal(b.limit_max, RBL_LIMIT_WHEELIE);
    assert_near(b.n_front, 0.0, 1e-9 * 255 * G);
    assert_rel(b.n_front + b.n_rear, 255.0 * G, 1e-12);
    rbl_vehicle_destroy(v);
    /* wheelie impossible (h small), no rolling resistance: the rear-traction limit */
    d.cog_height = 0.3;
    d.rolling_coeff = 0.0;
    v = make(d);
    rbl_vehicle_bounds(v, 20.0, G, 0.0, &b);
    assert_rel(b.ax_max, 1.18 * 0.71 * G / (1.40 - 1.18 * 0.3), 1e-12);
    assert_int_equal(b.limit_max, RBL_LIMIT_GRIP);
    rbl_vehicle_destroy(v);
    /* with the Table 1 values the traction formula gives 13.23 m/s^2 */
    assert_near(1.18 * 0.71 * G / (1.40 - 1.18 * 0.66), 13.23, 0.005);
    /* power-limited: the engine through the best gear */
    v = make(rbl_vehicle_def_default());
    rbl_vehicle_bounds(v, 60.0, G, 0.0, &b);
    assert_int_equal(b.limit_max, RBL_LIMIT_ENGINE);
    int gear;
    double rpm;
    double f = rbl_vehicle_engine_force(v, 60.0, &gear, &rpm);
    assert_rel(b.ax_max, (f - 0.5 * 1.2 * 0.28 * 3600.0 - 0.02 * 255 * G) / 255.0, 1e-12);
    /* §3.4: 2nd gear at 20 m/s runs 6900 rpm; 6th at 73.2 m/s 14520 rpm */
    rbl_vehicle_engine_force(v, 20.0, &gear, &rpm);
    assert_int_equal(gear, 2);
    assert_near(rpm, 6900.0, 5.0);
    double ik6 = 2.07 * 1.15 * 2.88;
    assert_near(73.2 * ik6 / 0.33 * 30.0 / RBL_PI, 14520.0, 10.0);
    /* above the limiter in top gear: no drive force */
    assert_near(rbl_vehicle_engine_force(v, 90.0, &gear, &rpm), 0.0, 0.0);
    rbl_vehicle_destroy(v);
}

/* §5.7-4: stoppie-limited braking -(w-b) g/h - F_d h_p/(m h); N_r = 0 there; friction when w - b > mu_x h */
static void straight_braking(void **state) {
    (void)state;
    rbl_vehicle *v = make(rbl_vehicle_def_default());
    static const double speeds[5] = {0.0, 20.0, 40.0, 60.0, 70.0};
    static const double expect_g[5] = {-1.076, -1.103, -1.183, -1.318, -1.405};
    for (int k = 0; k < 5; ++k) {
        double V = speeds[k], fd = 0.5 * 1.2 * 0.28 * V * V;
        rbl_bounds b;
        rbl_vehicle_bounds(v, V, G, 0.0, &b);
        assert_rel(b.ax_min, -(0.71 * G / 0.66 + fd * 0.66 / (255.0 * 0.66)), 1e-12);
        assert_near(b.ax_min / G, expect_g[k], 0.0005);
        assert_int_equal(b.limit_min, RBL_LIMIT_STOPPIE);
        double nf, nr;
        rbl_vehicle_loads(v, V, G, b.ax_min, 0.0, &nf, &nr);
        assert_near(nr, 0.0, 1e-9 * 255 * G);
    }
    rbl_vehicle_destroy(v);
    rbl_vehicle_def d = rbl_vehicle_def_default();
    d.cog_height = 0.4; /* (w - b)/h = 1.775 > mu_x */
    v = make(d);
    rbl_bounds b;
    rbl_vehicle_bounds(v, 30.0, G, 0.0, &b);
    assert_rel(b.ax_min, -1.18 * G - rbl_vehicle_resistance(v, 30.0, G), 1e-12);
    assert_int_equal(b.limit_min, RBL_LIMIT_GRIP);
    rbl_vehicle_destroy(v);
}

/* §5.7-5: crest: contact lost at V = sqrt(g R_v); N_f + N_r = m g~; the wheelie limit scales with g~ */
static void crest_and_valley(void **state) {
    (void)state;
    rbl_vehicle_def d = rbl_vehicle_def_default();
    d.contact_min = 1e-12;
    rbl_vehicle *v = make(d);
    double Rv = 100.0;
    rbl_path_point crest = {0.0, -1.0 / Rv, 0.0, G};
    rbl_limit lim;
    double vl = rbl_vehicle_speed_limit(v, &crest, 200.0, &lim);
    assert_rel(vl, sqrt(G * Rv), 1e-9);
    assert_int_equal(lim, RBL_LIMIT_CONTACT);
    rbl_vehicle_destroy(v);
    /* with the default g~_min = 0.05 g */
    v = make(rbl_vehicle_def_default());
    vl = rbl_vehicle_speed_limit(v, &crest, 200.0, &lim);
    assert_rel(vl, sqrt(0.95 * G * Rv), 1e-12);
    rbl_bounds b;
    rbl_vehicle_bounds(v, 40.0, 0.04 * G, 0.0, &b);
    assert_int_equal(b.feasible, 0);
    assert_int_equal(b.limit_max, RBL_LIMIT_CONTACT);
    /* loads sum to m g~ on crest and valley */
    for (int k = -1; k <= 1; k += 2) {
        double V = 30.0, gt = G + k * V * V / Rv;
        double nf, nr;
        rbl_vehicle_loads(v, V, gt, 3.0, 2.0, &nf, &nr);
        assert_rel(nf + nr, 255.0 * gt, 1e-12);
    }
    rbl_vehicle_destroy(v);
    d = rbl_vehicle_def_default();
    d.drag_area = 0.0;
    d.torque_scale = 1e3;
    v = make(d);
    rbl_bounds b1, b2;
    rbl_vehicle_bounds(v, 30.0, G, 0.0, &b1);
    rbl_vehicle_bounds(v, 30.0, 0.6 * G, 0.0, &b2);
    assert_rel(b2.ax_max / b1.ax_max, 0.6, 1e-12);
    rbl_vehicle_destroy(v);
}

/* §3.5 "Properties", to the digits given there */
static void model_properties(void **state) {
    (void)state;
    rbl_vehicle_def d = rbl_vehicle_def_default();
    d.drag_area = 0.0;
    d.rolling_coeff = 0.0;
    d.torque_scale = 1e3;
    rbl_vehicle *v = make(d);
    rbl_bounds b;
    rbl_vehicle_bounds(v, 0.0, G, 0.0, &b);
    assert_near(b.ax_max / G, 1.045, 0.0005);  /* wheelie */
    assert_near(b.ax_min / G, -1.076, 0.0005); /* stoppie */
    rbl_vehicle_destroy(v);
    /* lean effect, flat, 20 m/s, engine unlimited, drag and rolling resistance on */
    d = rbl_vehicle_def_default();
    d.torque_scale = 1e3;
    v = make(d);
    static const double ay_g[3] = {0.0, 0.2, 0.4}, expect[3] = {1.019, 1.039, 1.017};
    for (int k = 0; k < 3; ++k) {
        rbl_vehicle_bounds(v, 20.0, G, ay_g[k] * G, &b);
        assert_near(b.ax_max / G, expect[k], 0.0005);
    }
    double best = 0.0, at = 0.0;
    for (double ay = 0.0; ay <= 0.6; ay += 0.0005) {
        rbl_vehicle_bounds(v, 20.0, G, ay * G, &b);
        if (b.ax_max > best) {
            best = b.ax_max;
            at = ay;
        }
    }
    assert_near(best / G, 1.077, 0.001);
    assert_near(at, 0.34, 0.005);
    rbl_vehicle_destroy(v);
    /* crest g~ = 0.54 g at 35 m/s: A_wh = 0.48 g below A_eng = 0.74 g: wheelie-limited */
    v = make(rbl_vehicle_def_default());
    rbl_vehicle_bounds(v, 35.0, 0.54 * G, 0.0, &b);
    assert_near(b.ax_max / G, 0.48, 0.005);
    assert_int_equal(b.limit_max, RBL_LIMIT_WHEELIE);
    assert_near((b.engine_force - b.drag_force - b.rolling_force) / 255.0 / G, 0.74, 0.005);
    /* the coasting point lies in the envelope for every |r| <= 1 */
    for (double r = 0.0; r <= 1.0; r += 0.05) {
        rbl_vehicle_bounds(v, 30.0, G, r * 1.13 * G, &b);
        double coast = -rbl_vehicle_resistance(v, 30.0, G);
        assert_true(b.ax_min <= coast + 1e-12 && b.ax_max >= coast - 1e-12);
    }
    /* 2D: the largest lateral acceleration is mu_y g */
    rbl_path_point pt = {1.0 / 60.0, 0.0, 0.0, G};
    double vl = rbl_vehicle_speed_limit(v, &pt, 200.0, NULL);
    assert_rel(vl * vl / 60.0, 1.13 * G, 1e-12);
    rbl_vehicle_destroy(v);
}

/* §3.6: the polar table is symmetric in ay~ and agrees with the direct bounds on every ray */
static void polar_table(void **state) {
    (void)state;
    rbl_vehicle *v = make(rbl_vehicle_def_default());
    enum { N = 73 };
    double alpha[N], rho[N];
    for (int k = 0; k < N; ++k) alpha[k] = -RBL_PI + 2.0 * RBL_PI * k / (N - 1);
    static const double cases[3][2] = {{20.0, 1.0}, {45.0, 1.3}, {30.0, 0.6}};
    for (int c = 0; c < 3; ++c) {
        double V = cases[c][0], gt = cases[c][1] * G;
        rbl_vehicle_polar(v, V, gt, alpha, N, rho);
        for (int k = 0; k < N; ++k) {
            /* symmetry: alpha and -alpha */
            assert_near(rho[k], rho[N - 1 - k], 1e-9);
            /* the ray's end point lies on the envelope boundary */
            double ax = rho[k] * G * cos(alpha[k]), ay = rho[k] * G * sin(alpha[k]);
            rbl_bounds b;
            rbl_vehicle_bounds(v, V, gt, ay, &b);
            double on_max = fabs(ax - b.ax_max), on_min = fabs(ax - b.ax_min);
            double lat = fabs(fabs(ay) - 1.13 * gt);
            assert_true(fmin(fmin(on_max, on_min), lat) < 1e-6 || !b.feasible);
        }
    }
    /* above the top speed the origin is outside: rho = 0 */
    rbl_vehicle_polar(v, 90.0, G, alpha, N, rho);
    for (int k = 0; k < N; ++k) assert_near(rho[k], 0.0, 0.0);
    rbl_vehicle_destroy(v);
}

/* §4: jerk limits and their clamps */
static void jerk_limits(void **state) {
    (void)state;
    rbl_vehicle *v = make(rbl_vehicle_def_default());
    double xa, xd, y;
    rbl_vehicle_jerk(v, 20.0, &xa, &xd, &y);
    assert_near(xa, 0.624, 0.0005);
    assert_near(xd, -1.274, 0.0005);
    assert_near(y, 1.250, 0.0005);
    rbl_vehicle_jerk(v, 60.0, &xa, &xd, &y);
    assert_near(xa * 60.0, 6.6, 0.05);
    assert_near(y, 0.165, 0.0005);
    /* below 5 m/s: evaluated at 5 m/s; far above the zero crossing: floored */
    double xa5;
    rbl_vehicle_jerk(v, 5.0, &xa5, NULL, NULL);
    rbl_vehicle_jerk(v, 1.0, &xa, NULL, NULL);
    assert_near(xa, xa5, 0.0);
    rbl_vehicle_jerk(v, 120.0, &xa, &xd, &y);
    assert_near(xa, 0.02, 0.0);
    assert_near(y, 0.02, 0.0);
    /* the Level-1 lateral-jerk speed cap V^2 a = J_y(V), on every branch of J_y (below v_min, hyperbolic,
     * floor), against a bisection written here */
    for (double a = 1e-6; a < 10.0; a *= 1.7) {
        double V = rbl_vehicle_lateral_jerk_speed(v, a, 150.0);
        double lo = 0.0, hi = 150.0, j;
        rbl_vehicle_jerk(v, hi, NULL, NULL, &j);
        if (hi * hi * a <= j) {
            assert_near(V, 150.0, 0.0);
            continue;
        }
        for (int it = 0; it < 200; ++it) {
            double mid = 0.5 * (lo + hi);
            rbl_vehicle_jerk(v, mid, NULL, NULL, &j);
            if (mid * mid * a > j)
                hi = mid;
            else
                lo = mid;
        }
        assert_rel(V, lo, 1e-10);
        rbl_vehicle_jerk(v, V, NULL, NULL, &j);
        assert_true(V * V * a <= j); /* on the feasible side */
    }
    assert_near(rbl_vehicle_lateral_jerk_speed(v, 0.0, 150.0), 150.0, 0.0);
    rbl_vehicle_destroy(v);
}

/* the bundled YAML file holds exactly the default Supersport */
static void yaml_supersport(void **state) {
    (void)state;
    rbl_vehicle_def d, ref = rbl_vehicle_def_default();
    rbl_error e;
    assert_int_equal(rbl_vehicle_def_load(RBL_SOURCE_DIR "/examples/vehicles/supersport.yaml", &d, &e), RBL_OK);
    assert_int_equal(d.kind, RBL_VEHICLE_MOTORCYCLE);
    assert_near(d.mass, ref.mass, 0.0);
    assert_near(d.wheelbase, ref.wheelbase, 0.0);
    assert_near(d.cog_rear, ref.cog_rear, 0.0);
    assert_near(d.cog_height, ref.cog_height, 0.0);
    assert_near(d.drag_area, ref.drag_area, 0.0);
    assert_near(d.mu_x, ref.mu_x, 0.0);
    assert_near(d.mu_y, ref.mu_y, 0.0);
    assert_int_equal(d.gear_count, ref.gear_count);
    for (size_t k = 0; k < d.gear_count; ++k) assert_near(d.gear_ratio[k], ref.gear_ratio[k], 0.0);
    assert_int_equal(d.torque_count, ref.torque_count);
    for (size_t k = 0; k < d.torque_count; ++k) assert_near(d.torque_nm[k], ref.torque_nm[k], 0.0);
    assert_near(d.jerk_beta0_y, ref.jerk_beta0_y, 0.0);
    assert_near(d.jerk_beta1_xd, ref.jerk_beta1_xd, 0.0);
    assert_near(d.contact_min, ref.contact_min, 1e-15);
    rbl_vehicle_def_free(&d);
}

/* every validation message has a test: the error names the field and the value */
static void yaml_errors(void **state) {
    (void)state;
    char p[512];
    rbl_tmp("rbl_vehicle_bad.yaml", p, sizeof p);
    char *base = NULL;
    {
        FILE *f = fopen(RBL_SOURCE_DIR "/examples/vehicles/supersport.yaml", "r");
        assert_non_null(f);
        base = calloc(1, 1 << 16);
        fread(base, 1, (1 << 16) - 1, f);
        fclose(f);
    }
    struct {
        const char *from, *to;
        rbl_status status;
        const char *needle;
    } cases[] = {
        {"  mass: 255 ", "  mass: 255\n  colour: red", RBL_ERR_FORMAT, "colour"},       /* unknown key */
        {"  mu_y: 1.13 ", "  # mu_y missing", RBL_ERR_FORMAT, "mu_y"},                 /* missing key */
        {"  mass: 255 ", "  mass: heavy ", RBL_ERR_FORMAT, "heavy"},                    /* wrong type */
        {"  mass: 255 ", "  mass: -5 ", RBL_ERR_VALUE, "chassis.mass = -5"},           /* negative mass */
        {"[4000, 6000, 7000", "[4000, 7000, 6000", RBL_ERR_VALUE, "engine.torque_rpm[2]"}, /* unsorted */
        {"  cog_rear: 0.69 ", "  cog_rear: 1.5 ", RBL_ERR_VALUE, "chassis.cog_rear = 1.5"}, /* b >= w */
        {"[30, 42, 45", "[30, -12, 45", RBL_ERR_VALUE, "engine.torque_nm[1] = -12"},
        {"[2.00, 1.67", "[1.67, 2.00", RBL_ERR_VALUE, "transmission.gear_ratios[1]"},
        {"  beta0_y: 32.559", "  beta0_y: -32.559", RBL_ERR_VALUE, "jerk.beta*_y"},
        {"kind: motorcycle", "kind: rocket", RBL_ERR_VALUE, "rocket"},
        {"  mu_x: 1.18 ", "  mu_x: .nan ", RBL_ERR_FORMAT, "mu_x"}, /* libcyaml rejects NaN */
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; ++c) {
        const char *at = strstr(base, cases[c].from);
        assert_non_null(at);
        FILE *f = fopen(p, "w");
        fwrite(base, 1, (size_t)(at - base), f);
        fputs(cases[c].to, f);
        fputs(at + strlen(cases[c].from), f);
        fclose(f);
        rbl_vehicle_def d;
        rbl_error e;
        rbl_error_clear(&e);
        rbl_status st = rbl_vehicle_def_load(p, &d, &e);
        char line[1024];
        rbl_error_format(&e, line, sizeof line);
        if (st != cases[c].status || !strstr(line, cases[c].needle))
            fail_msg("case %zu: status %s, message '%s', expected %s with '%s'", c, rbl_status_name(st), line,
                     rbl_status_name(cases[c].status), cases[c].needle);
        assert_non_null(strstr(line, p));
    }
    rbl_vehicle_def d;
    rbl_error e;
    assert_int_equal(rbl_vehicle_def_load("/nonexistent/v.yaml", &d, &e), RBL_ERR_IO);
    /* NaN through the API is caught by validation */
    d = rbl_vehicle_def_default();
    d.mu_x = NAN;
    assert_int_equal(rbl_vehicle_def_validate(&d, "api", &e), RBL_ERR_VALUE);
    assert_non_null(strstr(e.what, "tyres.mu_x"));
    free(base);
    unlink(p);
}

/* ggv point mass: diamond with machines cap and drag outside the tyres */
static void ggv_point_mass(void **state) {
    (void)state;
    rbl_vehicle_def d;
    rbl_error e;
    assert_int_equal(rbl_vehicle_def_load(RBL_SOURCE_DIR "/examples/vehicles/grto_ggv.yaml", &d, &e), RBL_OK);
    rbl_vehicle *v = rbl_vehicle_create(&d);
    rbl_bounds b;
    double V = 30.0, drag = 0.75 * V * V / 1200.0;
    rbl_vehicle_bounds(v, V, G, 6.0, &b); /* half the lateral capacity: tyre 12 (1 - 0.5) = 6 */
    assert_rel(b.ax_max, 5.3 - drag, 1e-12);
    assert_int_equal(b.limit_max, RBL_LIMIT_ENGINE);
    assert_rel(b.ax_min, -6.0 - drag, 1e-12);
    rbl_vehicle_bounds(v, V, G, 9.0, &b);
    assert_rel(b.ax_max, 3.0 - drag, 1e-12);
    rbl_path_point pt = {1.0 / 50.0, 0.0, 0.0, G};
    double vl = rbl_vehicle_speed_limit(v, &pt, 200.0, NULL);
    assert_rel(vl, sqrt(12.0 * 50.0), 1e-9);
    pt.kappa_g = 0.0;
    rbl_limit lim;
    assert_near(rbl_vehicle_speed_limit(v, &pt, 200.0, &lim), 70.0, 0.0);
    assert_int_equal(lim, RBL_LIMIT_TOP_SPEED);
    rbl_vehicle_destroy(v);
    rbl_vehicle_def_free(&d);
}

/* an imported TUM table reproduces its grid values exactly and interpolates between them */
static void tum_table(void **state) {
    (void)state;
    char dir[512], csv[512];
    rbl_shared("tumrt-sampling-3d/gg_diagrams/dallaraAV21/velocity_frame/ax_max.npy", dir, sizeof dir);
    snprintf(dir, sizeof dir, "%s/tumrt-sampling-3d/gg_diagrams/dallaraAV21/velocity_frame", RBL_SHARED_DATA);
    rbl_shared("tumrt-sampling-3d/gg_diagrams/dallaraAV21/DERIVED_velocity_frame_limits.csv", csv, sizeof csv);
    rbl_gg_table t, tc;
    rbl_error e;
    assert_int_equal(rbl_gg_table_load(dir, RBL_TABLE_DIAMOND, &t, &e), RBL_OK);
    assert_int_equal(rbl_gg_table_load(csv, RBL_TABLE_DIAMOND, &tc, &e), RBL_OK);
    assert_int_equal(t.v_count, 20);
    assert_int_equal(t.g_count, 20);
    assert_int_equal(tc.v_count, 20);
    /* the derived CSV carries 6 decimals */
    for (size_t i = 0; i < 400; ++i) assert_near(tc.ax_max[i], t.ax_max[i], 1e-6);
    rbl_vehicle_def d = rbl_vehicle_def_default();
    d.kind = RBL_VEHICLE_GG_TABLE;
    d.table = t;
    d.table_margin = 0.0;
    assert_int_equal(rbl_vehicle_def_validate(&d, dir, &e), RBL_OK);
    rbl_vehicle *v = rbl_vehicle_create(&d);
    rbl_bounds b;
    /* grid point (i, j), pure longitudinal: ax_max and -|ax_min| exactly */
    size_t i = 7, j = 11;
    rbl_vehicle_bounds(v, t.v[i], t.g[j], 0.0, &b);
    assert_rel(b.ax_max, fmin(t.ax_max[i * 20 + j], fabs(t.ax_min[i * 20 + j])), 1e-14);
    assert_rel(b.ax_min, -fabs(t.ax_min[i * 20 + j]), 1e-14);
    /* halfway between grid points: the bilinear mean */
    double vm = 0.5 * (t.v[i] + t.v[i + 1]), gm = 0.5 * (t.g[j] + t.g[j + 1]);
    double mean = 0.25 * (t.ax_min[i * 20 + j] + t.ax_min[(i + 1) * 20 + j] + t.ax_min[i * 20 + j + 1] +
                          t.ax_min[(i + 1) * 20 + j + 1]);
    rbl_vehicle_bounds(v, vm, gm, 0.0, &b);
    assert_rel(b.ax_min, -fabs(mean), 1e-12);
    /* lateral limit: beyond ay_max the envelope is empty */
    rbl_vehicle_bounds(v, t.v[i], t.g[j], 1.01 * t.ay_max[i * 20 + j], &b);
    assert_int_equal(b.feasible, 0);
    rbl_vehicle_destroy(v);
    rbl_gg_table_free(&t);
    rbl_gg_table_free(&tc);
    /* a table with NaN is rejected naming the element */
    char bad[512];
    rbl_tmp("rbl_nan_table.csv", bad, sizeof bad);
    rbl_write_text(bad, "v_mps,g_tilde_mps2,ax_max_mps2,ax_min_mps2,ay_max_mps2,gg_exponent\n"
                        "10,9.81,5,-10,10,2\n10,19.62,nan,-10,10,2\n");
    assert_int_equal(rbl_gg_table_load(bad, RBL_TABLE_DIAMOND, &t, &e), RBL_ERR_FORMAT);
    assert_int_equal(e.row, 3);
    unlink(bad);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(flat_circle),      cmocka_unit_test(banked_circle),   cmocka_unit_test(straight_acceleration),
        cmocka_unit_test(straight_braking), cmocka_unit_test(crest_and_valley), cmocka_unit_test(model_properties),
        cmocka_unit_test(polar_table),      cmocka_unit_test(jerk_limits),     cmocka_unit_test(yaml_supersport),
        cmocka_unit_test(yaml_errors),      cmocka_unit_test(ggv_point_mass),  cmocka_unit_test(tum_table),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
