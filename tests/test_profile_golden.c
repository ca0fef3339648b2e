/* profile/: golden answers of the station-grid lap, so that work on its speed cannot change them unnoticed.
 *
 * The optimiser's adjoint differentiates Level 0's exact grid step, so Level 0 is held bitwise: its lap time
 * exactly and a hash (FNV-1a, 64 bit) of every channel, limit code, violation flag and warning, of the
 * gradient and of the local re-evaluations. Levels 1-2 are held to 1e-9 relative in the lap time and, as
 * long as nothing changes them, by the same hash. The cases: a synthetic 3D circuit (pitch, banking, width
 * varying), on its centreline and on a weaving path (so kappa_g' and the Level-1 cap V_jy vary), with and
 * without the CoG-height terms, for the default motorcycle and the TUM ggv car. The values were produced by
 * main before the speed work (commit 890adb7); when a change of the model is meant to move them, the test
 * prints the new values to paste here, and the commit says why. */
#define _POSIX_C_SOURCE 200809L
#include "rbl_test.h"

#include <inttypes.h>
#include <stdint.h>
#include <stdlib.h>

#include "rbl_math.h"
#include "rbl_path.h"
#include "rbl_profile.h"
#include "rbl_road.h"
#include "rbl_synth.h"
#include "rbl_vehicle.h"

/* FNV-1a over bytes */
static uint64_t fnv(uint64_t h, const void *data, size_t n) {
    const unsigned char *c = data;
    for (size_t i = 0; i < n; ++i) {
        h ^= c[i];
        h *= 1099511628211ull;
    }
    return h;
}
static const uint64_t FNV0 = 1469598103934665603ull;

static uint64_t lap_hash(const rbl_lap *l) {
    size_t n = l->count;
    uint64_t h = FNV0;
    double scal[4] = {l->lap_time, l->distance, l->v_min, l->v_max};
    h = fnv(h, scal, sizeof scal);
    const double *arr[] = {l->v,     l->v_lim, l->ax,   l->ay,      l->ax_tilde, l->ay_tilde, l->g_tilde, l->t,
                           l->n_front, l->n_rear, l->lean, l->gear, l->rpm,      l->jerk_x,   l->jerk_y};
    for (size_t k = 0; k < sizeof arr / sizeof arr[0]; ++k) h = fnv(h, arr[k], n * sizeof(double));
    h = fnv(h, l->limit, n * sizeof(int));
    h = fnv(h, l->violation, n * sizeof(int));
    h = fnv(h, l->warning_count, sizeof l->warning_count);
    h = fnv(h, l->warning_first, sizeof l->warning_first);
    h = fnv(h, l->warning_worst, sizeof l->warning_worst);
    h = fnv(h, l->warning_value, sizeof l->warning_value);
    h = fnv(h, &l->apex_count, sizeof l->apex_count);
    return h;
}

/* one golden lap: the case's label, the lap time and the hash */
typedef struct golden {
    const char *label;
    double lap_time;
    uint64_t hash;
} golden;

/* the cases, in the order run_cases produces them (the label says which) */
static const golden goldens[] = {
#include "golden_grid.inc"
};

static int failures;

static void check(size_t *k, const char *label, double lap_time, uint64_t hash, int level) {
    size_t n = sizeof goldens / sizeof goldens[0];
    print_message("    {\"%s\", %a, 0x%016" PRIx64 "ull}, /* %.12f s */\n", label, lap_time, hash, lap_time);
    if (*k >= n || strcmp(goldens[*k].label, label) != 0) {
        print_error("golden case %zu: expected %s, got %s\n", *k, *k < n ? goldens[*k].label : "(none)", label);
        ++failures;
        ++*k;
        return;
    }
    const golden *g = &goldens[(*k)++];
    double rel = fabs(lap_time - g->lap_time) / g->lap_time;
    int ok = hash == g->hash && (level == 0 ? lap_time == g->lap_time : rel <= 1e-9);
    if (!ok) {
        print_error("%s: lap %.17g s (golden %.17g, relative %.3g, tolerance %s), hash %016" PRIx64 " (golden %016" PRIx64
                    ")\n",
                    label, lap_time, g->lap_time, rel, level == 0 ? "0" : "1e-9", hash, g->hash);
        ++failures;
    }
}

/* a weaving path: two harmonics of n(s) within a 10 m wide road */
static rbl_path *weave_path(const rbl_road *road, const rbl_path_options *po) {
    enum { M = 400 };
    double L = rbl_road_length(road), s[M], n[M];
    for (size_t k = 0; k < M; ++k) {
        s[k] = L * (double)k / M;
        n[k] = 1.5 * sin(RBL_TWO_PI * 5.0 * s[k] / L) + 0.5 * sin(RBL_TWO_PI * 17.0 * s[k] / L);
    }
    rbl_path *p = NULL;
    rbl_error e;
    assert_int_equal(rbl_path_create(road, s, n, M, po, &p, &e), RBL_OK);
    return p;
}

/* Level 0: the gradient of the lap time (the adjoint) and local re-evaluations of small offsets */
static void check_level0_extras(size_t *k, const char *label, rbl_profile *prof, rbl_path *path) {
    const rbl_path_stations *st = rbl_path_get(path);
    size_t N = st->count;
    double *g = malloc(3 * N * sizeof(double));
    assert_non_null(g);
    rbl_error e;
    uint64_t h = FNV0;
    if (rbl_profile_gradient(prof, g, g + N, g + 2 * N, &e) == RBL_OK) h = fnv(h, g, 3 * N * sizeof(double));
    free(g);
    double sum = 0.0;
    for (size_t f = 0; f + 5 < N; f += 97) {
        double on[5], od[5], o2[5], nn[5];
        for (int q = 0; q < 5; ++q) {
            on[q] = st->n[f + q];
            od[q] = st->dn[f + q];
            o2[q] = st->ddn[f + q];
            nn[q] = on[q] + 0.05 * sin((double)q);
        }
        rbl_path_update_range(path, f, 5, nn, od, o2);
        sum += rbl_profile_local_time(prof, f, 5);
        rbl_path_update_range(path, f, 5, on, od, o2);
    }
    char lab[96];
    snprintf(lab, sizeof lab, "%s gradient+local", label);
    check(k, lab, sum, h, 0);
}

static void grid_golden(void **state) {
    (void)state;
    synth sy = synth_circuit3d();
    rbl_ribbon_node *nd = synth_nodes(&sy, 2000);
    rbl_road *road;
    rbl_error e;
    assert_int_equal(rbl_road_create(nd, 2000, sy.closed, sy.length, &road, &e), RBL_OK);
    free(nd);
    rbl_vehicle_def dm = rbl_vehicle_def_default(), dg;
    assert_int_equal(rbl_vehicle_def_load(RBL_SOURCE_DIR "/examples/vehicles/grto_ggv.yaml", &dg, &e), RBL_OK);
    rbl_vehicle *vehs[2] = {rbl_vehicle_create(&dm), rbl_vehicle_create(&dg)};
    rbl_vehicle_def_free(&dg);
    static const char *const vnames[2] = {"moto", "ggv"}, *const pnames[3] = {"centre", "weave", "weave+cog"};
    size_t k = 0;
    print_message("golden values of this build (tests/golden_grid.inc):\n");
    for (int v = 0; v < 2; ++v)
        for (int pc = 0; pc < 3; ++pc) {
            rbl_path_options po = rbl_path_options_default();
            if (pc == 2) po.cog_height = 0.6;
            rbl_path *path = NULL;
            if (pc == 0)
                assert_int_equal(rbl_path_create(road, NULL, NULL, 0, &po, &path, &e), RBL_OK);
            else
                path = weave_path(road, &po);
            /* Levels 0-2, and Level 0 with the lateral-jerk cap (the optimiser's surrogate) */
            for (int c = 0; c < 4; ++c) {
                rbl_profile_options o = rbl_profile_options_default();
                o.integrator = RBL_INTEGRATOR_GRID;
                o.jerk = c < 3 ? (rbl_jerk_level)c : RBL_JERK_NONE;
                o.lateral_cap = c == 3;
                rbl_profile *prof = rbl_profile_create(path, vehs[v], &o);
                assert_non_null(prof);
                assert_int_equal(rbl_profile_run(prof, &e), RBL_OK);
                char label[64];
                snprintf(label, sizeof label, "%s %s L%d%s", vnames[v], pnames[pc], c < 3 ? c : 0, c == 3 ? "+cap" : "");
                check(&k, label, rbl_profile_lap(prof)->lap_time, lap_hash(rbl_profile_lap(prof)), c < 3 ? c : 0);
                if (c == 0 && pc < 2) check_level0_extras(&k, label, prof, path);
                rbl_profile_destroy(prof);
            }
            rbl_path_destroy(path);
        }
    assert_int_equal(k, sizeof goldens / sizeof goldens[0]);
    rbl_vehicle_destroy(vehs[0]);
    rbl_vehicle_destroy(vehs[1]);
    rbl_road_destroy(road);
    assert_int_equal(failures, 0);
}

int main(void) {
    const struct CMUnitTest tests[] = {cmocka_unit_test(grid_golden)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
