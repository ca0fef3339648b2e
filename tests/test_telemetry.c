/* sim/ telemetry: a logged lap generated from a simulated one is recovered (lap time, time difference);
 * the real 2024 Hungaroring qualifying laps (../shared, not copied: no license) come back near their logged lap
 * and sector times. */
#include "rbl_test.h"

#include <stdlib.h>

#include "rbl_math.h"
#include "rbl_telemetry.h"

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

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(synthetic_recovery),
        cmocka_unit_test(hungaroring_quali),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
