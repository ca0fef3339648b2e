/* profile/: docs/model.md §5.7 items 1-6 through the full profile, an independent fine-step reference, constraint
 * satisfaction, level ordering, grid convergence, determinism, invariance, and the published cross-checks
 * (TUM Bathurst with the AV-21 table, TUM's Berlin minimum-curvature line with its ggv vehicle). */
#define _POSIX_C_SOURCE 200809L
#include "rbl_test.h"

#include <stdlib.h>

#include "rbl_csv.h"
#include "rbl_math.h"
#include "rbl_path.h"
#include "rbl_profile.h"
#include "rbl_road.h"
#include "rbl_road_build.h"
#include "rbl_road_input.h"
#include "rbl_synth.h"
#include "rbl_vehicle.h"

static const double G = 9.81;

typedef struct run {
    rbl_road *road;
    rbl_vehicle *veh;
    rbl_path *path;
    rbl_profile *prof;
    const rbl_lap *lap;
    const rbl_path_stations *st;
} run;

static rbl_road *road_from(const synth *sy, size_t nodes) {
    rbl_ribbon_node *nd = synth_nodes(sy, nodes);
    rbl_road *road;
    rbl_error e;
    assert_int_equal(rbl_road_create(nd, nodes, sy->closed, sy->length, &road, &e), RBL_OK);
    free(nd);
    return road;
}

/* The closed 3D test circuit (synth_circuit3d, 2000 nodes) and its centreline path at the default options, into
 * *road and *path (the caller destroys both) */
static void circuit3d_centreline(rbl_road **road, rbl_path **path) {
    synth sy = synth_circuit3d();
    *road = road_from(&sy, 2000);
    rbl_error e;
    assert_int_equal(rbl_path_create(*road, NULL, NULL, 0, NULL, path, &e), RBL_OK);
}

static void run_lap(run *r, rbl_road *road, const rbl_vehicle_def *d, double step, rbl_profile_options po) {
    memset(r, 0, sizeof *r);
    r->road = road;
    r->veh = rbl_vehicle_create(d);
    rbl_path_options o = rbl_path_options_default();
    o.step = step;
    rbl_error e;
    assert_int_equal(rbl_path_create(road, NULL, NULL, 0, &o, &r->path, &e), RBL_OK);
    r->prof = rbl_profile_create(r->path, r->veh, &po);
    assert_non_null(r->prof);
    rbl_status st = rbl_profile_run(r->prof, &e);
    if (st) fail_msg("profile: %s", e.what);
    r->lap = rbl_profile_lap(r->prof);
    r->st = rbl_path_get(r->path);
}

static void run_free(run *r, int keep_road) {
    rbl_profile_destroy(r->prof);
    rbl_path_destroy(r->path);
    rbl_vehicle_destroy(r->veh);
    if (!keep_road) rbl_road_destroy(r->road);
}

/* ---- straight roads with features, open ---- */

typedef struct feature {
    double s0, s1;    /* where the turn (or crest) is */
    double rate;      /* theta' (turn) or mu' (crest), constant inside */
    int vertical;     /* 1: the rate is on mu */
} feature;

static const feature *g_feature;
static double ramp(double s, const feature *f) {
    if (s <= f->s0) return 0.0;
    if (s >= f->s1) return f->rate * (f->s1 - f->s0);
    return f->rate * (s - f->s0);
}
static double ft_theta(double s, const double *p) { (void)p; return g_feature->vertical ? 0.0 : ramp(s, g_feature); }
static double ft_mu(double s, const double *p) {
    (void)p;
    /* a crest: mu from +a to -a, i.e. mu = a + ramp with a negative rate */
    return g_feature->vertical ? -0.5 * g_feature->rate * (g_feature->s1 - g_feature->s0) + ramp(s, g_feature) : 0.0;
}

static rbl_road *feature_road(const feature *f, double length) {
    g_feature = f;
    synth sy = {length, 0, ft_theta, ft_mu, zero_fn, width10, {0}};
    return road_from(&sy, (size_t)(length * 2.0) + 1);
}

/* §5.7-1/2: circles. Without drag and rolling resistance the steady speed is V_lim, so the lap time is
 * exactly 2 pi R / V_lim with V_lim^2 = g R (mu_y + tan phi)/(1 - mu_y tan phi); with drag the steady speed
 * solves ax_max(V, g~, ay~) = 0. */
static void circles(void **state) {
    (void)state;
    static const double cases[3][3] = {{40.0, 0.0, 21.06}, {50.0, 5.3, 25.88}, {40.0, 10.0, 25.30}};
    for (int c = 0; c < 3; ++c) {
        double R = cases[c][0], phi = cases[c][1] * RBL_PI / 180.0;
        double vl = sqrt(G * R * (1.13 + tan(phi)) / (1.0 - 1.13 * tan(phi)));
        assert_near(vl, cases[c][2], 0.005);
        for (int integ = 0; integ < 2; ++integ) {
            rbl_vehicle_def d = rbl_vehicle_def_default();
            d.drag_area = 0.0;
            d.rolling_coeff = 0.0;
            rbl_profile_options po = rbl_profile_options_default();
            po.integrator = integ ? RBL_INTEGRATOR_GRID : RBL_INTEGRATOR_CVODE;
            synth sy = synth_circle(R, phi);
            run r;
            run_lap(&r, road_from(&sy, 500), &d, 1.0, po);
            assert_rel(r.lap->lap_time, sy.length / vl, 1e-9);
            for (size_t i = 0; i < r.lap->count; ++i) assert_rel(r.lap->v[i], vl, 1e-9);
            /* lean atan(ay~/g~) = atan(mu_y) on the flat circle */
            if (c == 0) assert_near(fabs(r.lap->lean[3]), atan(1.13), 1e-6);
            run_free(&r, 0);
        }
        /* with drag: the steady speed, bisected on the envelope */
        rbl_vehicle_def d = rbl_vehicle_def_default();
        rbl_vehicle *v = rbl_vehicle_create(&d);
        double lo = 10.0, hi = vl;
        for (int it = 0; it < 80; ++it) {
            double m = 0.5 * (lo + hi), u = m * m;
            rbl_bounds b;
            double gt = G * cos(phi) + u * sin(phi) / R, ay = u * cos(phi) / R - G * sin(phi);
            rbl_vehicle_bounds(v, m, gt, ay, &b);
            if (b.feasible && b.ax_max >= 0.0)
                lo = m;
            else
                hi = m;
        }
        rbl_vehicle_destroy(v);
        synth sy = synth_circle(R, phi);
        run r;
        run_lap(&r, road_from(&sy, 500), &d, 1.0, rbl_profile_options_default());
        assert_rel(r.lap->v[r.lap->count / 2], lo, 1e-6);
        assert_true(r.lap->v[0] < vl);
        run_free(&r, 0);
    }
}

/* §5.7-3: straight-line acceleration from 5 m/s against an independent RK4 integration in time of
 * dV/dt = ax_max(V), ds/dt = V (the envelope itself is tested in test_vehicle) */
static void straight_acceleration(void **state) {
    (void)state;
    feature f = {2000.0, 2001.0, 0.0, 0};
    rbl_vehicle_def d = rbl_vehicle_def_default();
    rbl_profile_options po = rbl_profile_options_default();
    po.v_start = 5.0;
    run r;
    run_lap(&r, feature_road(&f, 1000.0), &d, 1.0, po);
    /* RK4 in time, dt = 1 ms, to s = 1000 m */
    double V = 5.0, s = 0.0, t = 0.0, dt = 1e-3;
    while (s < 1000.0) {
        double k1v, k2v, k3v, k4v;
        rbl_bounds b;
        rbl_vehicle_bounds(r.veh, V, G, 0.0, &b);
        k1v = b.ax_max;
        rbl_vehicle_bounds(r.veh, V + 0.5 * dt * k1v, G, 0.0, &b);
        k2v = b.ax_max;
        rbl_vehicle_bounds(r.veh, V + 0.5 * dt * k2v, G, 0.0, &b);
        k3v = b.ax_max;
        rbl_vehicle_bounds(r.veh, V + dt * k3v, G, 0.0, &b);
        k4v = b.ax_max;
        double k1s = V, k2s = V + 0.5 * dt * k1v, k3s = V + 0.5 * dt * k2v, k4s = V + dt * k3v;
        double ds = dt / 6.0 * (k1s + 2 * k2s + 2 * k3s + k4s);
        if (s + ds >= 1000.0) {
            t += dt * (1000.0 - s) / ds;
            V += (1000.0 - s) / ds * dt / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
            s = 1000.0;
            break;
        }
        V += dt / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
        s += ds;
        t += dt;
    }
    size_t last = r.lap->count - 1;
    print_message("straight: profile t = %.6f s, V = %.6f m/s; RK4 t = %.6f s, V = %.6f m/s\n", r.lap->t[last],
                  r.lap->v[last], t, V);
    assert_rel(r.lap->t[last], t, 2e-5);
    assert_rel(r.lap->v[last], V, 1e-5);
    /* wheelie-limited at the start, engine-limited later; N_f = 0 while wheelie-limited */
    /* with the §3.4 placeholder torque the flat straight is engine-limited from the start (clutch slip below
     * n_min gives 0.43 g < the 1.045 g wheelie limit) */
    assert_int_equal(r.lap->limit[5], RBL_LIMIT_ENGINE);
    assert_int_equal(r.lap->limit[600], RBL_LIMIT_ENGINE);
    run_free(&r, 0);
    /* three times the torque: wheelie-limited at low speed, with N_f = 0 there */
    d.torque_scale = 3.0;
    run_lap(&r, feature_road(&f, 1000.0), &d, 1.0, po);
    assert_int_equal(r.lap->limit[20], RBL_LIMIT_WHEELIE);
    assert_near(r.lap->n_front[20], 0.0, 1e-6 * 255 * G);
    assert_rel(r.lap->ax[20], (0.69 * G - 0.5 * 1.2 * 0.28 * rbl_sq(r.lap->v[20]) * 0.66 / 255.0) / 0.66, 1e-9);
    run_free(&r, 0);
}

/* A standing start (v_start = 0) on the open straight: the launch on the envelope's upper bound against an
 * independent RK4 integration in time from rest; on the closed test circuit a lap from the line at 0 and
 * 20 m/s, CVODE against the grid at every Level, slower than the flying lap and ordered by Level. */
static void standing_start(void **state) {
    (void)state;
    feature f = {2000.0, 2001.0, 0.0, 0};
    rbl_vehicle_def d = rbl_vehicle_def_default();
    for (int integ = 0; integ < 2; ++integ) {
        rbl_profile_options po = rbl_profile_options_default();
        po.v_start = 0.0;
        po.integrator = integ ? RBL_INTEGRATOR_GRID : RBL_INTEGRATOR_CVODE;
        run r;
        run_lap(&r, feature_road(&f, 600.0), &d, 1.0, po);
        double V = 0.0, s = 0.0, t = 0.0, dt = 1e-4;
        while (s < 600.0) {
            rbl_bounds b;
            double k[4], kv[4] = {0, 0, 0, 0};
            for (int q = 0; q < 4; ++q) {
                double Vq = V + (q == 0 ? 0.0 : (q == 3 ? dt : 0.5 * dt)) * (q ? kv[q - 1] : 0.0);
                rbl_vehicle_bounds(r.veh, fmax(Vq, 1e-3), G, 0.0, &b);
                kv[q] = b.ax_max;
                k[q] = Vq;
            }
            double ds = dt / 6.0 * (k[0] + 2 * k[1] + 2 * k[2] + k[3]);
            double dv = dt / 6.0 * (kv[0] + 2 * kv[1] + 2 * kv[2] + kv[3]);
            if (s + ds >= 600.0) {
                t += dt * (600.0 - s) / ds;
                V += dv * (600.0 - s) / ds;
                break;
            }
            s += ds;
            V += dv;
            t += dt;
        }
        size_t last = r.lap->count - 1;
        print_message("standing start (%s): t = %.6f s, V = %.6f m/s at 600 m; RK4 %.6f s, %.6f m/s\n",
                      integ ? "grid" : "CVODE", r.lap->t[last], r.lap->v[last], t, V);
        assert_true(r.lap->v[0] == 0.0);
        assert_rel(r.lap->t[last], t, 1e-4);
        assert_rel(r.lap->v[last], V, 1e-4);
        run_free(&r, 0);
    }
    synth sy = synth_circuit3d();
    rbl_road *road = road_from(&sy, 2000);
    double fly[3];
    for (int level = 0; level < 3; ++level) {
        rbl_profile_options po = rbl_profile_options_default();
        po.jerk = (rbl_jerk_level)level;
        run r;
        run_lap(&r, road, &d, 1.0, po);
        fly[level] = r.lap->lap_time;
        run_free(&r, 1);
    }
    for (int vs = 0; vs < 2; ++vs) {
        double T[2][3];
        for (int integ = 0; integ < 2; ++integ)
            for (int level = 0; level < 3; ++level) {
                rbl_profile_options po = rbl_profile_options_default();
                po.jerk = (rbl_jerk_level)level;
                po.integrator = integ ? RBL_INTEGRATOR_GRID : RBL_INTEGRATOR_CVODE;
                po.v_start = vs ? 20.0 : 0.0;
                run r;
                run_lap(&r, road, &d, 1.0, po);
                T[integ][level] = r.lap->lap_time;
                assert_near(r.lap->v[0], vs ? 20.0 : 0.0, 1e-12);
                run_free(&r, 1);
            }
        print_message("test circuit from %d m/s: CVODE %.8f / %.8f / %.8f s, grid %.8f / %.8f / %.8f s (flying %.5f s)\n",
                      vs ? 20 : 0, T[0][0], T[0][1], T[0][2], T[1][0], T[1][1], T[1][2], fly[0]);
        for (int level = 0; level < 3; ++level) {
            /* (measured 0.5-1.1e-6 at every Level; 1.1-1.4e-4 at Level 2 before the onsets' root was kept) */
            assert_rel(T[0][level], T[1][level], 1e-5);
            assert_true(T[0][level] > fly[level] + 0.5);
            /* (Levels 1 and 2 are equal here in exact arithmetic, as the grid shows: CVODE's rtol apart) */
            if (level) assert_true(T[0][level] >= T[0][level - 1] * (1.0 - 1e-7));
        }
    }
    rbl_road_destroy(road);
}

/* §5.7-4: braking into a hairpin is stoppie-limited: A = -(w-b) g/h - F_d h_p/(m h), N_r = 0 */
static void stoppie_braking(void **state) {
    (void)state;
    feature f = {600.0, 660.0, 3.0 / 60.0, 0}; /* R = 20 m hairpin */
    rbl_vehicle_def d = rbl_vehicle_def_default();
    rbl_profile_options po = rbl_profile_options_default();
    po.v_start = 20.0;
    run r;
    run_lap(&r, feature_road(&f, 800.0), &d, 0.5, po);
    int checked = 0;
    for (size_t i = 0; i < r.lap->count; ++i) {
        double s = r.st->s[i];
        if (s < 450.0 || s > 580.0 || r.lap->limit[i] != RBL_LIMIT_STOPPIE) continue;
        double V = r.lap->v[i], fd = 0.5 * 1.2 * 0.28 * V * V;
        assert_rel(r.lap->ax[i], -(0.71 * G / 0.66 + fd * 0.66 / (255.0 * 0.66)), 2e-3);
        assert_near(r.lap->n_rear[i], 0.0, 0.005 * 255 * G);
        ++checked;
    }
    assert_true(checked > 50);
    run_free(&r, 0);
}

/* §5.7-5: a crest of radius 100 m: contact loss caps V at sqrt(0.95 g R_v) and is flagged */
static void crest_contact(void **state) {
    (void)state;
    feature f = {500.0, 540.0, -0.01, 1}; /* mu' = -1/100 */
    rbl_vehicle_def d = rbl_vehicle_def_default();
    rbl_profile_options po = rbl_profile_options_default();
    po.v_start = 30.0;
    run r;
    run_lap(&r, feature_road(&f, 1200.0), &d, 1.0, po);
    assert_true(r.lap->warning_count[RBL_WARN_CONTACT] > 0);
    double s_first = r.st->s[r.lap->warning_first[RBL_WARN_CONTACT]];
    assert_true(s_first > 495.0 && s_first < 545.0);
    /* the lap's own low load is its own warning: every station below 0.3 g counted once, the worst one the
     * minimum of g~, the first the lowest s */
    long low = 0, first = -1;
    size_t imin = 0;
    for (size_t i = 0; i < r.lap->count; ++i) {
        if (r.lap->g_tilde[i] < r.lap->g_tilde[imin]) imin = i;
        if (r.lap->g_tilde[i] < 0.3 * 9.81) {
            ++low;
            if (first < 0) first = (long)i;
        }
    }
    assert_true(low > 0);
    assert_int_equal(r.lap->warning_count[RBL_WARN_LOW_LOAD], low);
    assert_int_equal(r.lap->warning_first[RBL_WARN_LOW_LOAD], first);
    assert_int_equal(r.lap->warning_worst[RBL_WARN_LOW_LOAD], (long)imin);
    assert_true(r.lap->warning_value[RBL_WARN_LOW_LOAD] == r.lap->g_tilde[imin]);
    assert_string_equal(rbl_warning_name(RBL_WARN_LOW_LOAD), "low_load");
    assert_string_equal(rbl_warning_name(RBL_WARN_CONTACT), "contact_cap");
    for (size_t i = 0; i < r.lap->count; ++i) {
        double s = r.st->s[i];
        if (s > 505.0 && s < 535.0) {
            assert_true(r.lap->v[i] <= sqrt(0.95 * G * 100.0) * (1 + 1e-6));
            /* total vertical load m g~ with g~ = g c_mu - V^2/R_v */
            assert_rel(r.lap->n_front[i] + r.lap->n_rear[i], 255.0 * r.lap->g_tilde[i], 1e-9);
        }
    }
    run_free(&r, 0);
}

/* §5.7-6: a straight ending in a hairpin at Level 1: the braking onset ramps at J_xd(V); the ramp length is
 * the integral of dA/J_xd(V) from the pre-braking A to A_lo; T(Level 1) >= T(Level 0) */
static void jerk_ramp(void **state) {
    (void)state;
    feature f = {700.0, 760.0, 3.0 / 60.0, 0};
    rbl_vehicle_def d = rbl_vehicle_def_default();
    rbl_profile_options po = rbl_profile_options_default();
    po.v_start = 30.0;
    po.integrator = RBL_INTEGRATOR_GRID;
    run r0, r1;
    rbl_road *road = feature_road(&f, 900.0);
    run_lap(&r0, road, &d, 0.5, po);
    po.jerk = RBL_JERK_LONG;
    run_lap(&r1, road, &d, 0.5, po);
    print_message("hairpin: Level 0 %.4f s, Level 1 %.4f s\n", r0.lap->lap_time, r1.lap->lap_time);
    assert_true(r1.lap->lap_time >= r0.lap->lap_time);
    /* the onset ramp: stations flagged jerk between the straight and the braking zone */
    size_t a = 0, b = 0;
    for (size_t i = 1; i < r1.lap->count; ++i) {
        if (r1.st->s[i] > 700.0) break;
        if (r1.lap->limit[i] == RBL_LIMIT_JERK && r1.lap->ax[i] < r1.lap->ax[i - 1]) {
            if (!a) a = i;
            b = i;
        }
    }
    assert_true(a > 0 && b > a);
    double expect = 0.0;
    for (size_t i = a; i < b; ++i) {
        double xd;
        rbl_vehicle_jerk(r1.veh, r1.lap->v[i], NULL, &xd, NULL);
        expect += (r1.lap->ax[i] - r1.lap->ax[i + 1]) / fabs(xd);
    }
    double got = r1.st->s[b] - r1.st->s[a];
    print_message("onset ramp %.2f m, integral of dA/J_xd %.2f m, from A = %.2f to %.2f m/s^2\n", got, expect,
                  r1.lap->ax[a], r1.lap->ax[b]);
    assert_near(got, expect, 2.0 * r1.st->ds);
    assert_true(r1.lap->ax[a] > 0.0 && r1.lap->ax[b] < -8.0);
    run_free(&r0, 1);
    run_free(&r1, 0);
}

/* an independent Level-0 reference written here: forward/backward passes with RK4 in u = V^2 on a 0.05 m
 * grid with the same path coefficients and envelope, time by Simpson; the profile (CVODE, 1 m stations) must
 * agree to 1e-5 relative on a closed 3D circuit */
static double ref_bound(const rbl_vehicle *veh, const rbl_path_stations *st, double s, double V, int hi) {
    double x = s / st->ds;
    size_t N = st->count;
    long i = (long)floor(x);
    double f = x - (double)i;
    size_t a = (size_t)(((i % (long)N) + (long)N) % (long)N), b = (a + 1) % N;
#define LI(arr) (st->arr[a] + f * (st->arr[b] - st->arr[a]))
    double kg = LI(kappa_g), kn = LI(kappa_n), cax = LI(c_ax), gt = LI(g_t), gb = LI(g_b), gnu = LI(g_nu),
           lam = LI(lambda);
#undef LI
    double u = V * V, A = gt;
    rbl_bounds bd;
    for (int it = 0; it < 3; ++it) {
        rbl_vehicle_bounds(veh, V, gnu + u * kn + cax * A, u * kg - gb, &bd);
        A = (hi ? bd.ax_max : bd.ax_min) + gt;
    }
    return 2.0 * lam * A; /* du/ds */
}

static double reference_lap(const rbl_vehicle *veh, const rbl_path_stations *st, const double *v_lim) {
    size_t N = st->count;
    double L = st->length;
    const int sub = 20; /* 0.05 m */
    size_t M = N * (size_t)sub;
    double h = L / (double)M;
    double *uf = malloc(M * sizeof *uf), *ub = malloc(M * sizeof *ub), *ul = malloc(M * sizeof *ul);
    size_t i0 = 0;
    double umin = INFINITY;
    for (size_t k = 0; k < M; ++k) {
        /* V_lim between stations: linear in u, like the profile */
        size_t a = k / (size_t)sub, b = (a + 1) % N;
        double f = (double)(k % (size_t)sub) / sub;
        ul[k] = v_lim[a] * v_lim[a] + f * (v_lim[b] * v_lim[b] - v_lim[a] * v_lim[a]);
        if (ul[k] < umin) {
            umin = ul[k];
            i0 = k;
        }
    }
    for (int dir = -1; dir <= 1; dir += 2) {
        double *u = dir > 0 ? uf : ub;
        double cur = ul[i0];
        u[i0] = cur;
        for (int lap = 0; lap < 2; ++lap)
            for (size_t k = 1; k <= M; ++k) {
                long idx = (long)i0 + dir * (long)k;
                size_t j = (size_t)(((idx % (long)M) + (long)M) % (long)M);
                double s = (double)(idx - dir) * h, hh = dir * h;
                double V = sqrt(cur);
                double k1 = ref_bound(veh, st, s, V, dir > 0);
                double k2 = ref_bound(veh, st, s + 0.5 * hh, sqrt(fmax(cur + 0.5 * hh * k1, 1e-6)), dir > 0);
                double k3 = ref_bound(veh, st, s + 0.5 * hh, sqrt(fmax(cur + 0.5 * hh * k2, 1e-6)), dir > 0);
                double k4 = ref_bound(veh, st, s + hh, sqrt(fmax(cur + hh * k3, 1e-6)), dir > 0);
                cur = fmin(cur + hh / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4), ul[j]);
                u[j] = cur;
            }
    }
    /* T = integral of lambda / V, Simpson on the 0.05 m grid */
    double T = 0.0;
    for (size_t k = 0; k < M; k += 2) {
        double w[3];
        for (int q = 0; q < 3; ++q) {
            size_t kk = (k + (size_t)q) % M;
            double s = (double)kk * h, x = s / st->ds;
            size_t a = (size_t)x % N, b = (a + 1) % N;
            double f = x - floor(x), lam = st->lambda[a] + f * (st->lambda[b] - st->lambda[a]);
            w[q] = lam / sqrt(fmin(uf[kk], ub[kk]));
        }
        T += h / 3.0 * (w[0] + 4 * w[1] + w[2]);
    }
    free(uf);
    free(ub);
    free(ul);
    return T;
}

static void level0_reference(void **state) {
    (void)state;
    synth sy = synth_circuit3d();
    rbl_vehicle_def d = rbl_vehicle_def_default();
    run r;
    run_lap(&r, road_from(&sy, 2000), &d, 1.0, rbl_profile_options_default());
    double T = reference_lap(r.veh, r.st, r.lap->v_lim);
    print_message("closed 3D circuit: profile %.7f s, reference %.7f s (%.2e), CVODE %ld rhs\n", r.lap->lap_time, T,
                  r.lap->lap_time / T - 1.0, r.lap->cvode_rhs);
    assert_rel(r.lap->lap_time, T, 1e-5);
    run_free(&r, 0);
}

/* every output station: V <= V_lim, ax~ inside the envelope (A from the speed profile's central differences:
 * 1 % of g), dA/ds within [J_xd, J_xa] at Levels 1-2 at every station (no logged violation on this circuit); T2 >= T1 >= T0; grid
 * convergence; determinism; translation/rotation invariance */
static void constraints_and_levels(void **state) {
    (void)state;
    synth sy = synth_circuit3d();
    rbl_road *road = road_from(&sy, 2000);
    rbl_vehicle_def d = rbl_vehicle_def_default();
    double T[3], Tc[3];
    /* Level 0 with CVODE, Levels 1-2 on the grid, then Levels 1-2 with CVODE (root-found mode switches) */
    for (int cfg = 0; cfg < 5; ++cfg) {
        int level = cfg < 3 ? cfg : cfg - 2, cv = cfg == 0 || cfg >= 3;
        rbl_profile_options po = rbl_profile_options_default();
        po.jerk = (rbl_jerk_level)level;
        po.integrator = cv ? RBL_INTEGRATOR_CVODE : RBL_INTEGRATOR_GRID;
        run r;
        run_lap(&r, road, &d, 1.0, po);
        if (cfg < 3)
            T[level] = r.lap->lap_time;
        else
            Tc[level] = r.lap->lap_time;
        for (size_t i = 0; i < r.lap->count; ++i) {
            assert_true(r.lap->v[i] <= r.lap->v_lim[i] * (1.0 + 1e-9));
            rbl_bounds b;
            rbl_vehicle_bounds(r.veh, r.lap->v[i], r.lap->g_tilde[i], r.lap->ay_tilde[i], &b);
            /* Level 0: A is algebraic (1 % of g for the ẇ fixed point); Levels 1-2 carry A as a state on the
             * station grid, which can lag the bound by one jerk step |J_xd| ds */
            double xd0;
            rbl_vehicle_jerk(r.veh, r.lap->v[i], NULL, &xd0, NULL);
            double tol = 0.01 * G + (level ? fabs(xd0) * r.st->ds : 0.0);
            if (!(r.lap->ax_tilde[i] <= b.ax_max + tol))
                fail_msg("level %d station %zu s %.1f: ax~ %.4f above ax_max %.4f (V %.3f, V_lim %.3f, limit %d)", level, i,
                         r.st->s[i], r.lap->ax_tilde[i], b.ax_max, r.lap->v[i], r.lap->v_lim[i], r.lap->limit[i]);
            if (!(r.lap->ax_tilde[i] >= b.ax_min - tol))
                fail_msg("level %d station %zu s %.1f: ax~ %.4f below ax_min %.4f (V %.3f, V_lim %.3f, limit %d)", level, i,
                         r.st->s[i], r.lap->ax_tilde[i], b.ax_min, r.lap->v[i], r.lap->v_lim[i], r.lap->limit[i]);
            if (level > 0) {
                /* every station: this circuit has no interval where a bound falls faster than the jerk allows */
                assert_int_equal(r.lap->violation[i], 0);
                double xa, xd;
                rbl_vehicle_jerk(r.veh, r.lap->v[i], &xa, &xd, NULL);
                assert_true(r.lap->jerk_x[i] <= xa * 1.05 + 1e-3);
                assert_true(r.lap->jerk_x[i] >= xd * 1.05 - 1e-3);
                if (level == 2) {
                    /* the lateral jerk d ay/ds = 2 kappa_g A/zeta + V^2 kappa_g' of the coupling bound */
                    double jy;
                    rbl_vehicle_jerk(r.veh, r.lap->v[i], NULL, NULL, &jy);
                    if (!(fabs(r.lap->jerk_y[i]) <= jy * 1.05 + 1e-3))
                        fail_msg("level 2 station %zu s %.1f: lateral jerk %.4f beyond J_y %.4f", i, r.st->s[i],
                                 r.lap->jerk_y[i], jy);
                }
            }
        }
        if (level > 0) assert_int_equal(r.lap->warning_count[RBL_WARN_JERK], 0);
        print_message("Level %d (%s): %.10f s, jerk warnings %ld, CVODE %ld steps %ld events\n", level, cv ? "CVODE" : "grid",
                      r.lap->lap_time, r.lap->warning_count[RBL_WARN_JERK], r.lap->cvode_steps, r.lap->cvode_roots);
        run_free(&r, 1);
    }
    /* Level 2 adds the lateral-jerk coupling to Level 1's constraints; where it never binds the two agree up
     * to round-off (their V_lim come from a bisection and a closed form) */
    assert_true(T[1] >= T[0]);
    assert_true(T[2] >= T[1] * (1.0 - 1e-9));
    assert_true(Tc[1] >= T[0]);
    /* (on this circuit the coupling never binds: Levels 1 and 2 are the same problem, equal on the grid to 1e-10
     * (their V_lim differ by the 1e-12 that Level 2's check takes off); CVODE integrates them with different
     * events, so they agree to its rtol of 1e-7: 2.5e-8 here) */
    assert_true(Tc[2] >= Tc[1] * (1.0 - 1e-7));
    /* the two integrators of the jerk Levels agree (3e-6 here; the grid's jerk ramps are first order in ds) */
    assert_rel(Tc[1], T[1], 3e-5);
    assert_rel(Tc[2], T[2], 3e-5);
    /* grid convergence 1 m vs 0.5 m: 0.05 % */
    run a, b;
    run_lap(&a, road, &d, 1.0, rbl_profile_options_default());
    run_lap(&b, road, &d, 0.5, rbl_profile_options_default());
    assert_rel(a.lap->lap_time, b.lap->lap_time, 5e-4);
    /* determinism: a second run on the same workspace is bitwise equal */
    double *v1 = malloc(a.lap->count * sizeof *v1);
    memcpy(v1, a.lap->v, a.lap->count * sizeof *v1);
    double t1 = a.lap->lap_time;
    rbl_error e;
    assert_int_equal(rbl_profile_run(a.prof, &e), RBL_OK);
    assert_memory_equal(v1, a.lap->v, a.lap->count * sizeof *v1);
    assert_true(t1 == a.lap->lap_time);
    /* without the output channels (the optimiser's objective) the same speeds and lap time, bitwise */
    rbl_profile_options pc = rbl_profile_options_default();
    pc.channels = 0;
    rbl_profile_set_options(a.prof, &pc);
    assert_int_equal(rbl_profile_run(a.prof, &e), RBL_OK);
    assert_memory_equal(v1, a.lap->v, a.lap->count * sizeof *v1);
    assert_true(t1 == a.lap->lap_time);
    pc = rbl_profile_options_default();
    rbl_profile_set_options(a.prof, &pc);
    free(v1);
    /* invariance: the same ribbon translated and rotated about the vertical */
    size_t n = rbl_road_node_count(road);
    rbl_ribbon_node *nd = malloc(n * sizeof *nd);
    memcpy(nd, rbl_road_nodes(road), n * sizeof *nd);
    double c = cos(1.1), s = sin(1.1);
    for (size_t i = 0; i < n; ++i) {
        double x = nd[i].pos[0], y = nd[i].pos[1];
        nd[i].pos[0] = c * x - s * y + 500.0;
        nd[i].pos[1] = s * x + c * y - 300.0;
        nd[i].pos[2] += 40.0;
        nd[i].theta += 1.1;
    }
    rbl_road *moved;
    assert_int_equal(rbl_road_create(nd, n, 1, rbl_road_length(road), &moved, &e), RBL_OK);
    run m;
    run_lap(&m, moved, &d, 1.0, rbl_profile_options_default());
    /* equal to CVODE's tolerance (rtol 1e-8): the rotated input takes other round-off paths */
    assert_rel(m.lap->lap_time, a.lap->lap_time, 1e-6);
    run_free(&m, 0);
    free(nd);
    run_free(&a, 1);
    run_free(&b, 0);
}

/* TUM Bathurst: their smoothed ribbon, their published time-optimal line, their AV-21 diamond table in the
 * velocity frame with gg_margin 0.1 and the ẇ term: the QSS (no jerk penalty) must be faster than their
 * 125.65 s. Like for like (their Omega' as forward differences between the 2 m nodes), the apex speeds
 * must agree with their v_opt: within 0.05 m/s wherever our lap rides V_lim, and at most of their other
 * speed minima (the rest are braking-to-throttle switches that their jerk penalty rounds off). */
static void bathurst_cross_check(void **state) {
    (void)state;
    char road_p[512], line_p[512], table_p[512];
    rbl_shared("tumrt-sampling-3d/track_data_smoothed/mpcb_3d_smoothed.csv", road_p, sizeof road_p);
    rbl_shared("tumrt-sampling-3d/global_racing_lines/mpcb_3d_dallaraAV21_gg_0.1.csv", line_p, sizeof line_p);
    rbl_shared("tumrt-sampling-3d/gg_diagrams/dallaraAV21/velocity_frame/rho.npy", table_p, sizeof table_p);
    rbl_road *road;
    rbl_error e;
    assert_int_equal(rbl_road_read(road_p, -1, &road, &e), RBL_OK);
    rbl_vehicle_def d;
    assert_int_equal(rbl_vehicle_def_load(RBL_SOURCE_DIR "/examples/vehicles/av21_ggg.yaml", &d, &e), RBL_OK);
    rbl_vehicle *veh = rbl_vehicle_create(&d);
    rbl_vehicle_def_free(&d);
    double *s, *n;
    size_t count;
    assert_int_equal(rbl_path_read(line_p, &s, &n, &count, &e), RBL_OK);
    rbl_csv csv;
    assert_int_equal(rbl_csv_read(line_p, &csv, &e), RBL_OK);
    double *vo = malloc(csv.row_count * sizeof *vo);
    assert_int_equal(rbl_csv_column_numbers(&csv, "v_opt", vo, &e), RBL_OK);
    double lap_time[2];
    for (int mode = 0; mode < 2; ++mode) {
        rbl_path_options po = rbl_path_options_default();
        po.omega_rate = mode ? RBL_OMEGA_RATE_NODES : RBL_OMEGA_RATE_SPLINE;
        rbl_path *path;
        assert_int_equal(rbl_path_create(road, s, n, count, &po, &path, &e), RBL_OK);
        rbl_profile *prof = rbl_profile_create(path, veh, NULL);
        assert_int_equal(rbl_profile_run(prof, &e), RBL_OK);
        const rbl_lap *lap = rbl_profile_lap(prof);
        lap_time[mode] = lap->lap_time;
        const rbl_path_stations *st = rbl_path_get(path);
        size_t N = st->count;
        double sum = 0.0, worst = 0.0, s_worst = 0.0, worst_ride = 0.0;
        int minima = 0, close = 0, riding = 0;
        for (size_t k = 0; k < csv.row_count; ++k) {
            double x = s[k] / st->ds;
            size_t a = (size_t)x % N, b = (a + 1) % N;
            double v = lap->v[a] + (x - floor(x)) * (lap->v[b] - lap->v[a]);
            double dv = v - vo[k];
            sum += dv * dv;
            if (fabs(dv) > fabs(worst)) {
                worst = dv;
                s_worst = s[k];
            }
            if (k == 0 || k + 1 >= csv.row_count || !(vo[k] < vo[k - 1] && vo[k] <= vo[k + 1] && vo[k] < 80.0))
                continue;
            ++minima;
            close += fabs(dv) < 0.05;
            /* does our lap ride V_lim within 2 m of their minimum? */
            double gap = INFINITY;
            for (long j = (long)a - 2; j <= (long)a + 3; ++j) {
                size_t i = (size_t)((j + (long)N) % (long)N);
                gap = fmin(gap, lap->v_lim[i] - lap->v[i]);
            }
            if (gap < 0.01) {
                ++riding;
                if (fabs(dv) > fabs(worst_ride)) worst_ride = dv;
            }
        }
        print_message("Bathurst (Omega' %s): QSS %.3f s (published 125.65 s), speed rms %.3f m/s, largest %+.2f m/s at "
                      "s = %.0f m; %d of %d speed minima within 0.05 m/s; %d ride V_lim, worst %+.3f m/s\n",
                      mode ? "nodes" : "spline", lap->lap_time, sqrt(sum / (double)csv.row_count), worst, s_worst,
                      close, minima, riding, worst_ride);
        assert_true(lap->lap_time < 125.65);
        assert_true(lap->lap_time > 124.0);
        if (mode) {
            assert_true(riding >= 3);
            assert_true(fabs(worst_ride) < 0.05);
            assert_true(close * 10 >= minima * 8);
        }
        rbl_profile_destroy(prof);
        rbl_path_destroy(path);
    }
    /* the formulations differ by the half-node shift of Omega_x' in ẇ: a few hundredths of a second */
    assert_true(fabs(lap_time[1] - lap_time[0]) < 0.05);
    rbl_csv_free(&csv);
    free(vo);
    free(s);
    free(n);
    rbl_vehicle_destroy(veh);
    rbl_road_destroy(road);
}

/* The exact fixed-path geometry of docs/model.md §2.3 against finite differences of the path itself on a twisted,
 * pitched ribbon: r(s) = p(s) + n(s) n_hat(s), with the spine p integrated from the frame's tangent
 * (Simpson, p' = t) so that it is consistent with the frame, and the surface normal from the cross product
 * of dP/ds and n_hat. lambda = |r'|, kappa_g = r''.B/lambda^2, kappa_n = -r''.nu/lambda^2, g_t, g_b, g_nu = G
 * along (T, B, nu). The paper-level geometry (§2.2 with ẇ) differs by about w g in g_t. */
static double exact_n(double s, int d) {
    const double A = 4.0, k = RBL_TWO_PI * 7.0 / 2000.0;
    return d == 0 ? A * sin(k * s) : (d == 1 ? A * k * cos(k * s) : -A * k * k * sin(k * s));
}

static void exact_point(const rbl_road *road, double s0, double s, double out[3]) {
    /* p(s) - p(s0) by Simpson on t over 8 panels, plus n(s) n_hat(s) */
    double acc[3] = {0, 0, 0};
    const int M = 8;
    for (int k = 0; k <= M; ++k) {
        rbl_road_point q;
        rbl_road_eval(road, s0 + (s - s0) * k / M, &q, NULL);
        double w = (k == 0 || k == M) ? 1.0 : (k % 2 ? 4.0 : 2.0);
        for (int c = 0; c < 3; ++c) acc[c] += w * q.t[c];
    }
    rbl_road_point q;
    rbl_road_eval(road, s, &q, NULL);
    for (int c = 0; c < 3; ++c) out[c] = acc[c] * (s - s0) / (3.0 * M) + exact_n(s, 0) * q.n[c];
}

static void exact_geometry(void **state) {
    (void)state;
    synth sy = synth_circuit3d();
    rbl_road *road = road_from(&sy, 2000);
    rbl_error e;
    rbl_path *path[2];
    for (int g = 0; g < 2; ++g) {
        rbl_path_options po = rbl_path_options_default();
        po.geometry = g ? RBL_GEOMETRY_EXACT : RBL_GEOMETRY_PAPER;
        assert_int_equal(rbl_path_create(road, NULL, NULL, 0, &po, &path[g], &e), RBL_OK);
        const rbl_path_stations *st = rbl_path_get(path[g]);
        double *nv = malloc(3 * st->count * sizeof *nv);
        for (size_t i = 0; i < st->count; ++i) {
            nv[i] = exact_n(st->s[i], 0);
            nv[st->count + i] = exact_n(st->s[i], 1);
            nv[2 * st->count + i] = exact_n(st->s[i], 2);
        }
        rbl_path_set_offsets(path[g], nv, nv + st->count, nv + 2 * st->count);
        free(nv);
    }
    const rbl_path_stations *ex = rbl_path_get(path[1]), *pa = rbl_path_get(path[0]);
    double worst[6] = {0}, diff_gt = 0.0, diff_kg = 0.0, wmax = 0.0;
    const double h = 1e-2;
    for (size_t i = 37; i < ex->count; i += 97) {
        double s = ex->s[i], rm[3], r0[3], rp[3];
        exact_point(road, s, s - h, rm);
        exact_point(road, s, s, r0);
        exact_point(road, s, s + h, rp);
        double r1[3], r2[3];
        for (int c = 0; c < 3; ++c) {
            r1[c] = (rp[c] - rm[c]) / (2.0 * h);
            r2[c] = (rp[c] - 2.0 * r0[c] + rm[c]) / (h * h);
        }
        rbl_road_point q;
        rbl_road_eval(road, s, &q, NULL);
        /* dP/ds at (s, n) = q t + n Omega_x m, numerically: the spine's t plus n dn_hat/ds */
        rbl_road_point qm, qp;
        rbl_road_eval(road, s - h, &qm, NULL);
        rbl_road_eval(road, s + h, &qp, NULL);
        double n0 = exact_n(s, 0), dPs[3], nu[3];
        for (int c = 0; c < 3; ++c) dPs[c] = q.t[c] + n0 * (qp.n[c] - qm.n[c]) / (2.0 * h);
        nu[0] = dPs[1] * q.n[2] - dPs[2] * q.n[1];
        nu[1] = dPs[2] * q.n[0] - dPs[0] * q.n[2];
        nu[2] = dPs[0] * q.n[1] - dPs[1] * q.n[0];
        double nn = sqrt(nu[0] * nu[0] + nu[1] * nu[1] + nu[2] * nu[2]);
        double lam = sqrt(r1[0] * r1[0] + r1[1] * r1[1] + r1[2] * r1[2]), T[3], B[3];
        for (int c = 0; c < 3; ++c) {
            nu[c] /= nn;
            T[c] = r1[c] / lam;
        }
        B[0] = nu[1] * T[2] - nu[2] * T[1];
        B[1] = nu[2] * T[0] - nu[0] * T[2];
        B[2] = nu[0] * T[1] - nu[1] * T[0];
        double Gw[3] = {0.0, 0.0, G}; /* NED: gravity along +z */
        double num[6] = {lam, (r2[0] * B[0] + r2[1] * B[1] + r2[2] * B[2]) / (lam * lam),
                         -(r2[0] * nu[0] + r2[1] * nu[1] + r2[2] * nu[2]) / (lam * lam), Gw[2] * T[2], Gw[2] * B[2],
                         Gw[2] * nu[2]};
        double got[6] = {ex->lambda[i], ex->kappa_g[i], ex->kappa_n[i], ex->g_t[i], ex->g_b[i], ex->g_nu[i]};
        double scale[6] = {1.0, 1e-3, 1e-3, G, G, G};
        for (int k = 0; k < 6; ++k) worst[k] = fmax(worst[k], fabs(got[k] - num[k]) / scale[k]);
        diff_gt = fmax(diff_gt, fabs(ex->g_t[i] - pa->g_t[i]));
        diff_kg = fmax(diff_kg, fabs(ex->kappa_g[i] / pa->kappa_g[i] - 1.0));
        wmax = fmax(wmax, fabs(n0 * ex->omega_x[i]));
    }
    print_message("exact geometry vs finite differences of r(s): lambda %.1e, kappa_g %.1e, kappa_n %.1e (of 1e-3/m), "
                  "g_t %.1e, g_b %.1e, g_nu %.1e (of g); against the paper form: |w| up to %.4f, g_t by %.3f m/s^2, "
                  "kappa_g by %.2f %%\n", worst[0], worst[1], worst[2], worst[3], worst[4], worst[5], wmax, diff_gt,
                  100.0 * diff_kg);
    for (int k = 0; k < 6; ++k) assert_true(worst[k] < 1e-6);
    /* the two forms differ, by about w g in g_t */
    assert_true(diff_gt > 0.5 * wmax * G && diff_gt < 2.0 * wmax * G);
    rbl_path_destroy(path[0]);
    rbl_path_destroy(path[1]);
    rbl_road_destroy(road);
}

/* The CoG-height terms of docs/model.md §2.3 (iii) on a banked circle, against rigid-body kinematics: the bike turns
 * about the vertical axis at Omega = V/R, the CoG sits h above the contact along the road normal, so it runs
 * on a circle Omega^2 h m_h closer in (m_h: the normal's horizontal part), and the apparent accelerations
 * change by that difference along the road's lateral axis and normal. The lap's speed must then sit on the
 * grip limit |ay~| = 1.13 g~ with those terms. */
static void cog_terms_banked_circle(void **state) {
    (void)state;
    const double R = 50.0, phi = 10.0 * RBL_PI / 180.0;
    rbl_vehicle_def d = rbl_vehicle_def_default();
    d.drag_area = 0.0;
    d.rolling_coeff = 0.0;
    double h = d.cog_height;
    synth sy = synth_circle(R, phi);
    rbl_road *road = road_from(&sy, 500);
    rbl_vehicle *veh = rbl_vehicle_create(&d);
    rbl_error e;
    double V[2];
    for (int cog = 0; cog < 2; ++cog) {
        rbl_path_options po = rbl_path_options_default();
        po.cog_height = cog ? h : 0.0;
        rbl_path *path;
        assert_int_equal(rbl_path_create(road, NULL, NULL, 0, &po, &path, &e), RBL_OK);
        rbl_profile *prof = rbl_profile_create(path, veh, NULL);
        assert_int_equal(rbl_profile_run(prof, &e), RBL_OK);
        const rbl_lap *lap = rbl_profile_lap(prof);
        const rbl_path_stations *st = rbl_path_get(path);
        size_t i = 17;
        V[cog] = lap->v[i];
        rbl_road_point q;
        rbl_road_eval(road, st->s[i], &q, NULL);
        double W = V[cog] / R, mh[3] = {q.m[0], q.m[1], 0.0};
        double da_n = 0.0, da_m = 0.0, da_t = 0.0;
        for (int c = 0; c < 3; ++c) {
            da_n += cog * W * W * h * mh[c] * q.n[c];
            da_m += cog * W * W * h * mh[c] * q.m[c];
            da_t += cog * W * W * h * mh[c] * q.t[c];
        }
        double u = V[cog] * V[cog];
        double ay = u * st->kappa_g[i] - st->g_b[i] + da_n, gn = st->g_nu[i] + u * st->kappa_n[i] - da_m;
        if (cog) {
            /* the path's kappa_n holds the CoG term already: take the plain one */
            gn = st->g_nu[i] + u * (st->kappa_n[i] + h * (st->fx[i] * st->fx[i] + st->fy[i] * st->fy[i])) - da_m;
        }
        print_message("banked circle, CoG terms %s: V %.6f m/s, ay~ %.6f (expected %.6f), g~ %.6f (expected %.6f), "
                      "ax~ %.2e (expected %.2e) m/s^2\n", cog ? "on " : "off", V[cog], lap->ay_tilde[i], ay,
                      lap->g_tilde[i], gn, lap->ax_tilde[i], -da_t);
        assert_near(lap->ay_tilde[i], ay, 1e-9);
        assert_near(lap->g_tilde[i], gn, 1e-9);
        assert_near(lap->ax_tilde[i], -da_t, 1e-9);
        assert_rel(fabs(ay), 1.13 * gn, 1e-9); /* on the grip limit */
        rbl_profile_destroy(prof);
        rbl_path_destroy(path);
    }
    /* the CoG runs on a circle of radius R - h sin(phi), and the limit is the same point of the envelope:
     * V grows by sqrt(R / (R - h sin phi)) (3 cm/s here) */
    print_message("banked circle: V ratio %.9f, rigid body %.9f\n", V[1] / V[0], sqrt(R / (R - h * sin(phi))));
    assert_rel(V[1] / V[0], sqrt(R / (R - h * sin(phi))), 1e-9);
    rbl_vehicle_destroy(veh);
    rbl_road_destroy(road);
}

/* T(Level 2) >= T(Level 1) >= T(Level 0) on real ribbons, with both integrators: the bundled Mugello KML
 * (Supersport, centreline) and TUM's Bathurst line (AV-21 table). On a speed cap (V_jy) the curves pass its
 * minima tangentially and leave the braking curve with a continuous acceleration (exit_merge); before
 * that, Level 2 came out up to 0.85 s faster than Level 1 on Bathurst. */
static void levels_on_real_ribbons(void **state) {
    (void)state;
    rbl_error e;
    const char *paths[2] = {RBL_SOURCE_DIR "/examples/data/mugello/mugello_left_3d.kml",
                            RBL_SOURCE_DIR "/examples/data/mugello/mugello_right_3d.kml"};
    rbl_edges ed;
    assert_int_equal(rbl_edges_read(paths, 2, NULL, &ed, &e), RBL_OK);
    rbl_road_build_options bo = rbl_road_build_options_default();
    rbl_road *mugello = NULL;
    rbl_road_build_report rep;
    assert_int_equal(rbl_road_build(&ed, &bo, &mugello, &rep, &e), RBL_OK);
    rbl_edges_free(&ed);
    char road_p[512], line_p[512];
    char probe[512];
    snprintf(probe, sizeof probe, "%s/tumrt-sampling-3d/track_data_smoothed/mpcb_3d_smoothed.csv", RBL_SHARED_DATA);
    int have_tum = access(probe, R_OK) == 0; /* Mugello is bundled: only the Bathurst half needs ../shared */
    for (int track = 0; track < 2; ++track) {
        rbl_road *road = mugello;
        double *s = NULL, *n = NULL;
        size_t count = 0;
        rbl_vehicle_def d;
        if (track == 1) {
            if (!have_tum) {
                print_message("Bathurst levels: SKIPPED (../shared absent)\n");
                break;
            }
            rbl_shared("tumrt-sampling-3d/track_data_smoothed/mpcb_3d_smoothed.csv", road_p, sizeof road_p);
            rbl_shared("tumrt-sampling-3d/global_racing_lines/mpcb_3d_dallaraAV21_gg_0.1.csv", line_p, sizeof line_p);
            assert_int_equal(rbl_road_read(road_p, -1, &road, &e), RBL_OK);
            assert_int_equal(rbl_path_read(line_p, &s, &n, &count, &e), RBL_OK);
            assert_int_equal(rbl_vehicle_def_load(RBL_SOURCE_DIR "/examples/vehicles/av21_ggg.yaml", &d, &e), RBL_OK);
        } else {
            assert_int_equal(rbl_vehicle_def_load(RBL_SOURCE_DIR "/examples/vehicles/supersport.yaml", &d, &e), RBL_OK);
        }
        rbl_vehicle *veh = rbl_vehicle_create(&d);
        rbl_vehicle_def_free(&d);
        rbl_path *path;
        assert_int_equal(rbl_path_create(road, s, n, count, NULL, &path, &e), RBL_OK);
        rbl_profile *prof = rbl_profile_create(path, veh, NULL);
        long viol_cv[2] = {0, 0};
        double T_int[2][3];
        for (int cv = 0; cv < 2; ++cv) {
            double *T = T_int[cv];
            long viol[3] = {0, 0, 0};
            for (int level = 0; level < 3; ++level) {
                rbl_profile_options po = rbl_profile_options_default();
                po.jerk = (rbl_jerk_level)level;
                po.integrator = cv ? RBL_INTEGRATOR_CVODE : RBL_INTEGRATOR_GRID;
                rbl_profile_set_options(prof, &po);
                assert_int_equal(rbl_profile_run(prof, &e), RBL_OK);
                T[level] = rbl_profile_lap(prof)->lap_time;
                viol[level] = rbl_profile_lap(prof)->warning_count[RBL_WARN_JERK];
            }
            size_t N = rbl_path_get(path)->count;
            print_message("%s (%s): Level 0 %.4f s, Level 1 %.4f s, Level 2 %.4f s; jerk violations at %ld and %ld of "
                          "%zu stations\n", track ? "Bathurst" : "Mugello", cv ? "CVODE" : "grid", T[0], T[1], T[2],
                          viol[1], viol[2], N);
            assert_true(T[1] >= T[0]);
            assert_true(T[2] >= T[1] * (1.0 - 1e-9));
            /* logged where a bound moves faster than the jerk allows (the envelope is the hard limit, §5.5): a
             * few on Mugello, more on Bathurst, whose V_jy cap is noisy on 2 m nodes */
            for (int level = 1; level < 3; ++level) assert_true((double)viol[level] < (track ? 0.02 : 0.004) * (double)N);
            viol_cv[cv] = viol[1];
        }
        /* the two integrators agree on Mugello at every Level (Level 2 was 1.25e-4 apart: the grid took the bound at
         * its predictor's speed above V_lim, where Level 2's coupling collapses, and braked for nothing) */
        if (track == 0)
            for (int level = 0; level < 3; ++level) assert_rel(T_int[0][level], T_int[1][level], 7e-5);
        /* CVODE redoes a station as a jerk ramp where its ride rose faster than J_xa, as the grid does: about as
         * many logged stations as the grid (Bathurst Level 1: 111 against 33 before, 23 against 15 now) */
        print_message("%s Level 1 jerk violations: CVODE %ld, grid %ld\n", track ? "Bathurst" : "Mugello", viol_cv[1],
                      viol_cv[0]);
        assert_true(viol_cv[1] <= 2 * viol_cv[0] + 5);
        rbl_profile_destroy(prof);
        rbl_path_destroy(path);
        rbl_vehicle_destroy(veh);
        free(s);
        free(n);
        if (track == 1) rbl_road_destroy(road);
    }
    rbl_road_destroy(mugello);
}

/* TUM's global_racetrajectory_optimization on Berlin: its minimum-curvature raceline taken as a flat road,
 * its ggv vehicle. Also the peer's own explicit scheme (v^2 steps with a at the station, 2 m grid) on the
 * same geometry, to show how much of the difference the integration explains. */
static double explicit_peer(const rbl_vehicle *veh, const rbl_path_stations *st, const double *v_lim) {
    size_t N = st->count;
    double *uf = malloc(N * sizeof *uf), *ub = malloc(N * sizeof *ub);
    for (int dir = -1; dir <= 1; dir += 2) {
        double *u = dir > 0 ? uf : ub;
        for (size_t i = 0; i < N; ++i) u[i] = v_lim[i] * v_lim[i];
        for (int lap = 0; lap < 2; ++lap)
            for (size_t k = 0; k < N; ++k) {
                size_t i = dir > 0 ? k : N - 1 - k, j = dir > 0 ? (i + 1) % N : (i + N - 1) % N;
                double V = sqrt(u[i]);
                rbl_bounds b;
                rbl_vehicle_bounds(veh, V, G, V * V * st->kappa_g[i], &b);
                double a = dir > 0 ? b.ax_max : -b.ax_min;
                double un = u[i] + 2.0 * a * st->ds;
                if (un < u[j]) u[j] = un;
            }
    }
    double T = 0.0;
    for (size_t i = 0; i < N; ++i) {
        size_t j = (i + 1) % N;
        T += 2.0 * st->ds / (sqrt(fmin(uf[i], ub[i])) + sqrt(fmin(uf[j], ub[j])));
    }
    free(uf);
    free(ub);
    return T;
}

static void berlin_peer(void **state) {
    (void)state;
    char line_p[512];
    rbl_shared("peer-results/grto-berlin-2018/grto_mincurv_berlin_2018.csv", line_p, sizeof line_p);
    rbl_road *road;
    rbl_error e;
    assert_int_equal(rbl_road_from_line(line_p, 6.0, &road, &e), RBL_OK);
    rbl_vehicle_def d;
    assert_int_equal(rbl_vehicle_def_load(RBL_SOURCE_DIR "/examples/vehicles/grto_ggv.yaml", &d, &e), RBL_OK);
    run r;
    rbl_profile_options po = rbl_profile_options_default();
    run_lap(&r, road, &d, 2.0, po);
    double Tq = r.lap->lap_time;
    double Te = explicit_peer(r.veh, r.st, r.lap->v_lim);
    /* the like-for-like mode: the explicit integrator reproduces the peer's scheme */
    rbl_profile_options px = rbl_profile_options_default();
    px.integrator = RBL_INTEGRATOR_EXPLICIT;
    rbl_profile_set_options(r.prof, &px);
    assert_int_equal(rbl_profile_run(r.prof, &e), RBL_OK);
    double Tx = r.lap->lap_time;
    print_message("Berlin mincurv: ribbonlap %.3f s, peer 82.46 s (%+.2f %%); the peer's explicit scheme on the same "
                  "geometry %.3f s (this test's replica), %.3f s (--integrator explicit, %+.2f %%)\n",
                  Tq, 100 * (Tq / 82.46 - 1), Te, Tx, 100 * (Tx / 82.46 - 1));
    assert_rel(Tq, 82.46, 0.01);
    assert_rel(Te, 82.46, 0.01);
    assert_rel(Tx, Te, 1e-4);
    assert_rel(Tx, 82.46, 3e-3);
    /* the explicit integrator is Level 0 only */
    px.jerk = RBL_JERK_LONG;
    rbl_profile_set_options(r.prof, &px);
    assert_int_equal(rbl_profile_run(r.prof, &e), RBL_ERR_USAGE);
    run_free(&r, 0);
}


/* rbl_profile_set_vehicle: a workspace that ran one vehicle and then gets another gives bitwise the lap of a
 * fresh workspace on that vehicle (every channel, the warnings), at every Level with both integrators, also for
 * another kind of vehicle; and the stored run of the local re-evaluation is dropped until the next run. */
static void lap_equal(const rbl_lap *a, const rbl_lap *b) {
    size_t n = a->count;
    assert_int_equal(n, b->count);
    assert_true(a->lap_time == b->lap_time && a->v_min == b->v_min && a->v_max == b->v_max);
    const double *da[] = {a->v, a->v_lim, a->ax, a->ay, a->ax_tilde, a->ay_tilde, a->g_tilde, a->t, a->n_front,
                          a->n_rear, a->lean, a->gear, a->rpm, a->jerk_x, a->jerk_y};
    const double *db[] = {b->v, b->v_lim, b->ax, b->ay, b->ax_tilde, b->ay_tilde, b->g_tilde, b->t, b->n_front,
                          b->n_rear, b->lean, b->gear, b->rpm, b->jerk_x, b->jerk_y};
    for (size_t k = 0; k < sizeof da / sizeof da[0]; ++k) assert_memory_equal(da[k], db[k], n * sizeof(double));
    assert_memory_equal(a->limit, b->limit, n * sizeof(int));
    assert_memory_equal(a->violation, b->violation, n * sizeof(int));
    for (int w = 0; w < RBL_WARN_COUNT; ++w) {
        assert_int_equal(a->warning_count[w], b->warning_count[w]);
        assert_int_equal(a->warning_first[w], b->warning_first[w]);
        assert_int_equal(a->warning_worst[w], b->warning_worst[w]);
        assert_memory_equal(&a->warning_value[w], &b->warning_value[w], sizeof(double));
    }
    assert_true(a->cvode_steps == b->cvode_steps && a->cvode_rhs == b->cvode_rhs && a->cvode_roots == b->cvode_roots);
}

static void set_vehicle_bitwise(void **state) {
    (void)state;
    rbl_road *road;
    rbl_path *path;
    circuit3d_centreline(&road, &path);
    rbl_error e;
    rbl_vehicle_def d1 = rbl_vehicle_def_default(), d2 = rbl_vehicle_def_default(), d3;
    d2.mass = 231.0;
    d2.mu_y = 1.05;
    d2.torque_scale = 1.1;
    assert_int_equal(rbl_vehicle_def_load(RBL_SOURCE_DIR "/examples/vehicles/grto_ggv.yaml", &d3, &e), RBL_OK);
    rbl_vehicle *v1 = rbl_vehicle_create(&d1), *v2 = rbl_vehicle_create(&d2), *v3 = rbl_vehicle_create(&d3);
    rbl_vehicle_def_free(&d3);
    rbl_vehicle *other[2] = {v2, v3};
    for (int integ = 0; integ < 2; ++integ)
        for (int level = 0; level < 3; ++level) {
            rbl_profile_options po = rbl_profile_options_default();
            po.jerk = (rbl_jerk_level)level;
            po.integrator = integ ? RBL_INTEGRATOR_GRID : RBL_INTEGRATOR_CVODE;
            rbl_profile *reused = rbl_profile_create(path, v1, &po);
            assert_int_equal(rbl_profile_run(reused, &e), RBL_OK);
            double t1 = rbl_profile_lap(reused)->lap_time;
            for (int k = 0; k < 2; ++k) {
                rbl_profile_set_vehicle(reused, other[k]);
                /* the stored run was the other vehicle's: no local re-evaluation against it */
                assert_true(isnan(rbl_profile_local_time(reused, 10, 5)));
                assert_int_equal(rbl_profile_run(reused, &e), RBL_OK);
                rbl_profile *fresh = rbl_profile_create(path, other[k], &po);
                assert_int_equal(rbl_profile_run(fresh, &e), RBL_OK);
                lap_equal(rbl_profile_lap(reused), rbl_profile_lap(fresh));
                assert_true(rbl_profile_lap(fresh)->lap_time != t1);
                rbl_profile_destroy(fresh);
            }
            /* and back to the first vehicle */
            rbl_profile_set_vehicle(reused, v1);
            assert_int_equal(rbl_profile_run(reused, &e), RBL_OK);
            assert_true(rbl_profile_lap(reused)->lap_time == t1);
            rbl_profile_destroy(reused);
        }
    rbl_vehicle_destroy(v1);
    rbl_vehicle_destroy(v2);
    rbl_vehicle_destroy(v3);
    rbl_path_destroy(path);
    rbl_road_destroy(road);
}


/* The library never prints: SUNDIALS's own messages ("[CVODE ERROR] CVodeSStolerances reltol < 0 illegal." on
 * stderr before) go to CVODE's error handler in the workspace, and a tolerance CVODE cannot take is refused by
 * the run, naming it. stderr is captured in a temporary file around the calls. */
static void cvode_never_prints(void **state) {
    (void)state;
    rbl_road *road;
    rbl_path *path;
    circuit3d_centreline(&road, &path);
    rbl_vehicle_def d = rbl_vehicle_def_default();
    rbl_vehicle *veh = rbl_vehicle_create(&d);
    rbl_error e;
    FILE *cap = tmpfile();
    assert_non_null(cap);
    fflush(stderr);
    int saved = dup(fileno(stderr));
    assert_true(saved >= 0 && dup2(fileno(cap), fileno(stderr)) >= 0);
    rbl_profile_options po = rbl_profile_options_default();
    rbl_profile *prof = rbl_profile_create(path, veh, &po);
    rbl_status st[4];
    for (int level = 0; level < 2; ++level) {
        po.jerk = (rbl_jerk_level)level;
        po.rtol = -1.0;
        rbl_profile_set_options(prof, &po);
        st[2 * level] = rbl_profile_run(prof, &e);
        po.rtol = 1e-7;
        rbl_profile_set_options(prof, &po);
        st[2 * level + 1] = rbl_profile_run(prof, &e);
    }
    fflush(stderr);
    dup2(saved, fileno(stderr));
    close(saved);
    long printed = ftell(cap);
    fclose(cap);
    print_message("stderr during the runs: %ld bytes\n", printed);
    assert_int_equal(printed, 0);
    for (int k = 0; k < 4; ++k) assert_int_equal(st[k], k % 2 ? RBL_OK : RBL_ERR_VALUE);
    po.rtol = -1.0;
    rbl_profile_set_options(prof, &po);
    assert_int_equal(rbl_profile_run(prof, &e), RBL_ERR_VALUE);
    assert_non_null(strstr(e.what, "rtol = -1"));
    rbl_profile_destroy(prof);
    rbl_path_destroy(path);
    rbl_vehicle_destroy(veh);
    rbl_road_destroy(road);
}

/* The work a workspace and a path keep between calls changes no number: a workspace that ran Level 0 with the
 * lateral-jerk cap and then runs Level 1 (the same V_lim, kept), then another top speed, then a line changed
 * over part of the lap, gives bitwise the lap of a fresh workspace; a path whose offsets changed over part of the
 * lap (its other stations kept) equals a fresh path with those offsets; a local re-evaluation's window put back
 * (its geometry from the path's memo) leaves the path as it was, and its lap time is a fresh baseline's. */
static void path_arrays_equal(const rbl_path_stations *a, const rbl_path_stations *b) {
    size_t n = a->count;
    assert_int_equal(n, b->count);
    const double *da[] = {a->n, a->dn, a->ddn, a->zeta, a->lambda, a->chi, a->kappa_g, a->dkappa_g, a->kappa_n,
                          a->c_ax, a->g_t, a->g_b, a->g_nu, a->x, a->y, a->z, a->sigma, a->fx, a->fy, a->ay_u};
    const double *db[] = {b->n, b->dn, b->ddn, b->zeta, b->lambda, b->chi, b->kappa_g, b->dkappa_g, b->kappa_n,
                          b->c_ax, b->g_t, b->g_b, b->g_nu, b->x, b->y, b->z, b->sigma, b->fx, b->fy, b->ay_u};
    for (size_t k = 0; k < sizeof da / sizeof da[0]; ++k) assert_memory_equal(da[k], db[k], n * sizeof(double));
}

/* n, n', n'' of a line three waves of 1 m across the lap, plus a bump of height h over stations [i0, i0 + w) */
static void bump_offsets(const rbl_path_stations *st, size_t i0, size_t w, double h, double *n, double *dn, double *ddn) {
    for (size_t i = 0; i < st->count; ++i) {
        double q = 6.0 * RBL_PI / st->length, y = q * st->s[i];
        n[i] = sin(y);
        dn[i] = q * cos(y);
        ddn[i] = -q * q * sin(y);
        if (i < i0 || i >= i0 + w) continue;
        double L = (double)w * st->ds, x = (double)(i - i0) * st->ds, k = 2.0 * RBL_PI / L;
        n[i] += 0.5 * h * (1.0 - cos(k * x));
        dn[i] += 0.5 * h * k * sin(k * x);
        ddn[i] += 0.5 * h * k * k * cos(k * x);
    }
}

static void reuse_bitwise(void **state) {
    (void)state;
    rbl_road *road;
    rbl_path *path;
    circuit3d_centreline(&road, &path);
    rbl_error e;
    const rbl_path_stations *st = rbl_path_get(path);
    size_t N = st->count;
    double *nv = malloc(6 * N * sizeof *nv);
    assert_non_null(nv);
    /* the line without the bump (a 3D circuit off the centreline: the ẇ term's c_ax is not zero, the common case
     * of the envelope) */
    bump_offsets(st, 0, 0, 0.0, nv, nv + N, nv + 2 * N);
    rbl_path_set_offsets(path, nv, nv + N, nv + 2 * N);
    int wdot = 0;
    for (size_t i = 0; i < N; ++i) wdot += st->c_ax[i] != 0.0;
    assert_true(wdot > (int)N / 2);
    rbl_vehicle_def d = rbl_vehicle_def_default();
    rbl_vehicle *veh = rbl_vehicle_create(&d);
    rbl_profile_options cap = rbl_profile_options_default(), l1 = cap;
    cap.integrator = l1.integrator = RBL_INTEGRATOR_GRID;
    cap.lateral_cap = 1;
    l1.jerk = RBL_JERK_LONG;
    rbl_profile *reused = rbl_profile_create(path, veh, &cap);
    /* Level 0 with the cap, then Level 1 on the same line; then another top speed */
    assert_int_equal(rbl_profile_run(reused, &e), RBL_OK);
    rbl_profile_options opts[2] = {l1, l1};
    opts[1].v_cap = 60.0;
    for (int k = 0; k < 2; ++k) {
        rbl_profile_set_options(reused, &opts[k]);
        assert_int_equal(rbl_profile_run(reused, &e), RBL_OK);
        rbl_profile *fresh = rbl_profile_create(path, veh, &opts[k]);
        assert_int_equal(rbl_profile_run(fresh, &e), RBL_OK);
        lap_equal(rbl_profile_lap(reused), rbl_profile_lap(fresh));
        rbl_profile_destroy(fresh);
    }
    /* a line changed over part of the lap: the path equals a fresh one, the lap a fresh workspace's */
    bump_offsets(st, N / 3, 150, 1.5, nv, nv + N, nv + 2 * N);
    rbl_path_set_offsets(path, nv, nv + N, nv + 2 * N);
    rbl_path *fpath;
    assert_int_equal(rbl_path_create(road, NULL, NULL, 0, NULL, &fpath, &e), RBL_OK);
    rbl_path_set_offsets(fpath, nv, nv + N, nv + 2 * N);
    path_arrays_equal(st, rbl_path_get(fpath));
    rbl_profile_set_options(reused, &cap);
    assert_int_equal(rbl_profile_run(reused, &e), RBL_OK);
    rbl_profile *fresh = rbl_profile_create(fpath, veh, &cap);
    assert_int_equal(rbl_profile_run(fresh, &e), RBL_OK);
    lap_equal(rbl_profile_lap(reused), rbl_profile_lap(fresh));
    /* a local re-evaluation on both (the same change of the same baseline), then the window put back */
    size_t first = N / 3 + 20, count = 60;
    double *w = nv + 3 * N;
    for (size_t k = 0; k < count; ++k) {
        w[k] = nv[first + k] + 0.05 * sin(RBL_PI * (double)k / (double)count);
        w[count + k] = nv[N + first + k];
        w[2 * count + k] = nv[2 * N + first + k];
    }
    rbl_path_update_range(path, first, count, w, w + count, w + 2 * count);
    rbl_path_update_range(fpath, first, count, w, w + count, w + 2 * count);
    double Tr = rbl_profile_local_time(reused, first, count), Tf = rbl_profile_local_time(fresh, first, count);
    assert_true(isfinite(Tr) && Tr == Tf && Tr != rbl_profile_lap(fresh)->lap_time);
    rbl_path_update_range(path, first, count, nv + first, nv + N + first, nv + 2 * N + first);
    rbl_path *bpath;
    assert_int_equal(rbl_path_create(road, NULL, NULL, 0, NULL, &bpath, &e), RBL_OK);
    rbl_path_set_offsets(bpath, nv, nv + N, nv + 2 * N);
    path_arrays_equal(st, rbl_path_get(bpath));
    rbl_profile_destroy(fresh);
    rbl_profile_destroy(reused);
    rbl_path_destroy(bpath);
    rbl_path_destroy(fpath);
    rbl_path_destroy(path);
    rbl_vehicle_destroy(veh);
    rbl_road_destroy(road);
    free(nv);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(circles),          cmocka_unit_test(straight_acceleration), cmocka_unit_test(stoppie_braking),
        cmocka_unit_test(crest_contact),    cmocka_unit_test(jerk_ramp),             cmocka_unit_test(standing_start),             cmocka_unit_test(level0_reference),
        cmocka_unit_test(constraints_and_levels), cmocka_unit_test(exact_geometry),
        cmocka_unit_test(cog_terms_banked_circle),
        cmocka_unit_test(levels_on_real_ribbons),
        cmocka_unit_test(bathurst_cross_check),
        cmocka_unit_test(berlin_peer),
        cmocka_unit_test(set_vehicle_bitwise),
        cmocka_unit_test(reuse_bitwise),
        cmocka_unit_test(cvode_never_prints),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
