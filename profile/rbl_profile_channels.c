/* The output channels of a lap: their values, dictionary and CSV writer. */
#include "rbl_profile_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_csv.h"

#include "rbl_math.h"

static const rbl_channel_info channels[] = {
    {"s_m", "m", "", "spine arc length of the station"},
    {"distance_m", "m", "", "elapsed distance along the path (integral of lambda ds)"},
    {"t_s", "s", "", "time since the start line"},
    {"v_mps", "m/s", "", "speed"},
    {"v_lim_mps", "m/s", "", "cornering speed limit V_lim (incl. contact and jerk caps)"},
    {"ax_mps2", "m/s^2", "+ accelerating", "longitudinal acceleration dV/dt"},
    {"ay_mps2", "m/s^2", "+ left", "lateral acceleration V^2 kappa_g"},
    {"ax_tilde_mps2", "m/s^2", "+ forward", "apparent longitudinal acceleration (tyres + aero)"},
    {"ay_tilde_mps2", "m/s^2", "+ left", "apparent lateral acceleration"},
    {"g_tilde_mps2", "m/s^2", "+ into the road", "apparent vertical acceleration"},
    {"n_front_n", "N", "", "front vertical load"},
    {"n_rear_n", "N", "", "rear vertical load"},
    {"n_total_n", "N", "", "total vertical load m g~"},
    {"lean_rad", "rad", "+ leaning left", "lean relative to the road normal, atan(ay~/g~)"},
    {"radius_m", "m", "", "radius of curvature of the path in the road plane (1/|kappa_g|)"},
    {"gear", "-", "", "gear giving the engine force"},
    {"engine_rpm", "rpm", "", "engine speed in that gear"},
    {"n_m", "m", "+ left", "lateral offset of the path from the spine"},
    {"chi_rad", "rad", "+ left", "heading of the path relative to the spine tangent"},
    {"x_m", "m", "east", "world position"},
    {"y_m", "m", "north", "world position"},
    {"z_m", "m", "up", "world position"},
    {"limit", "-", "", "active limit code: 0 none, 1 grip, 2 engine, 3 wheelie, 4 stoppie, 5 jerk, 6 top speed, 7 contact"},
    {"jerk_x_pm", "1/s^2", "", "dA/ds, longitudinal jerk per metre of s"},
    {"jerk_y_pm", "1/s^2", "+ left", "d(ay)/ds, lateral jerk per metre of s"},
    {"dn_ds", "-", "+ left", "n', the path's offset rate (with n_m and ddn_ds2: rebuilds the path exactly)"},
    {"ddn_ds2", "1/m", "+ left", "n'', the second derivative of the offset"},
};

size_t rbl_channel_count(void) { return sizeof channels / sizeof channels[0]; }
const rbl_channel_info *rbl_channel(size_t k) { return k < rbl_channel_count() ? &channels[k] : NULL; }


void rbl_lap_channel_row(const rbl_lap *lap, const rbl_path *path, size_t i, double *row) {
    const rbl_path_stations *st = rbl_path_get(path);
    double kg = st->kappa_g[i];
    /* in the order of the dictionary, the lateral quantities turned to the file signs (+ left) */
    double r[] = {
        st->s[i],        st->sigma[i],      lap->t[i],         lap->v[i],      lap->v_lim[i],
        lap->ax[i],      -lap->ay[i],       lap->ax_tilde[i],  -lap->ay_tilde[i], lap->g_tilde[i],
        lap->n_front[i], lap->n_rear[i],    lap->n_front[i] + lap->n_rear[i], -lap->lean[i],
        fabs(kg) > 1e-9 ? 1.0 / fabs(kg) : 1e9, lap->gear[i], lap->rpm[i], -st->n[i], -st->chi[i],
        st->x[i],        st->y[i],          st->z[i],          (double)lap->limit[i], lap->jerk_x[i],
        -lap->jerk_y[i], -st->dn[i],        -st->ddn[i],
    };
    _Static_assert(sizeof r / sizeof r[0] == sizeof channels / sizeof channels[0], "one value per channel");
    memcpy(row, r, sizeof r);
}

rbl_status rbl_lap_write_channels(const rbl_lap *lap, const rbl_path *path, const char *file, rbl_error *err) {
    size_t nc = rbl_channel_count();
    const char *names[32];
    for (size_t k = 0; k < nc; ++k) names[k] = channels[k].name;
    rbl_csv_writer w;
    rbl_status s = rbl_csv_writer_open(&w, file, names, nc, err);
    if (s) return s;
    for (size_t i = 0; i < lap->count; ++i) {
        double row[32];
        rbl_lap_channel_row(lap, path, i, row);
        rbl_csv_writer_row(&w, row, 0);
    }
    return rbl_csv_writer_commit(&w, err);
}

rbl_status rbl_path_round_to_channels(rbl_path *path, rbl_error *err) {
    const rbl_path_stations *st = rbl_path_get(path);
    size_t N = st->count;
    double *buf = malloc(4 * N * sizeof *buf);
    if (!buf) return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    double *s = buf, *n = buf + N, *dn = buf + 2 * N, *ddn = buf + 3 * N;
    /* (the file's offsets are positive to the left: the sign flips on the way out and back, exactly) */
    for (size_t i = 0; i < N; ++i) {
        s[i] = rbl_csv_as_written(st->s[i]);
        n[i] = -rbl_csv_as_written(-st->n[i]);
        dn[i] = -rbl_csv_as_written(-st->dn[i]);
        ddn[i] = -rbl_csv_as_written(-st->ddn[i]);
    }
    rbl_path_set_hermite(path, s, n, dn, ddn, N);
    free(buf);
    return RBL_OK;
}

/* The channels of the lap from its speeds and accelerations (docs/model.md §5.5 item 4), after a run: the
 * merged u is still in lap.jerk_y, which the lateral jerk overwrites last. */
void prof_fill_channels(rbl_profile *p) {
    const rbl_path_stations *st = rbl_path_get(p->path);
    size_t N = st->count;
    double ds = st->ds;
    rbl_lap *lap = &p->lap;
    const double *u = lap->jerk_y;
    /* A and the active limit on the governing curve */
    for (size_t i = 0; i < N; ++i) {
        /* Level 0: A is algebraic on the governing curve: A_hi forward-limited, A_lo backward-limited, the
         * apex point on V_lim (§5.4); the active limit likewise */
        coef tmp;
        const coef *c = prof_coef(p, st, i, &tmp);
        double V = sqrt(u[i]);
        rbl_limit lh, ll;
        int on_lim = u[i] >= p->u_lim[i] * (1.0 - 1e-9);
        int fwd = p->uf[i] <= p->ub[i];
        if (p->opt.jerk == RBL_JERK_NONE) {
            double A;
            if (on_lim)
                A = prof_vlim_state(p, i, 0);
            else
                A = prof_a_side(p, c, V, fwd ? p->af[i] : p->ab[i], fwd ? 1 : -1, fwd ? &lh : &ll);
            lap->ax[i] = A;
            lap->limit[i] = on_lim ? p->lim_v[i] : (int)(fwd ? lh : ll);
        } else if (lap->limit[i] != RBL_LIMIT_JERK) {
            /* the active limit of the governing curve's bound (one side is enough) */
            if (on_lim) {
                lap->limit[i] = p->lim_v[i];
            } else {
                prof_a_side(p, c, V, lap->ax[i], fwd ? 1 : -1, fwd ? &lh : &ll);
                lap->limit[i] = (int)(fwd ? lh : ll);
            }
        }
    }
    for (size_t i = 0; i < N; ++i) {
        coef tmp;
        const coef *c = prof_coef(p, st, i, &tmp);
        double V = lap->v[i], uu = V * V, A = lap->ax[i];
        lap->ay[i] = uu * c->kg;
        lap->ax_tilde[i] = c->axa * A - c->gt - uu * c->axu;
        lap->ay_tilde[i] = uu * c->ayu + c->aya * A - c->gb;
        lap->g_tilde[i] = c->gnu + uu * c->kn + c->cax * A;
        rbl_vehicle_loads(p->veh, V, lap->g_tilde[i], lap->ax_tilde[i], lap->ay_tilde[i], &lap->n_front[i],
                          &lap->n_rear[i]);
        lap->lean[i] = atan2(lap->ay_tilde[i], lap->g_tilde[i]);
        int gear = 0;
        double rpm = 0.0;
        rbl_vehicle_engine_force(p->veh, V, &gear, &rpm);
        lap->gear[i] = gear;
        lap->rpm[i] = rpm;
        if (rbl_vehicle_get_def(p->veh)->kind == RBL_VEHICLE_GG_TABLE) {
            int cl = 0;
            double lo, hi;
            prof_a_bounds(p, c, V, A, &lo, &hi, NULL, NULL, NULL, &cl);
            if (cl) prof_warn_at(lap, RBL_WARN_TABLE_CLAMP, i, V, +1);
        }
        if (lap->g_tilde[i] < p->opt.low_load) prof_warn_at(lap, RBL_WARN_LOW_LOAD, i, lap->g_tilde[i], -1);
    }
    /* the jerks by central differences, one-sided at the ends of a lap that is not periodic (an open road, a
     * launch on a closed circuit); the lateral jerk goes to scratch first (jerk_y held the merged u above),
     * so that the passes' curves stay intact for rbl_profile_local_time */
    int wrap = prof_periodic(p);
    double *jy = p->save_d;
    for (size_t i = 0; i < N; ++i) {
        size_t ip = next_station(st, i), im = prev_station(st, i);
        if (!wrap && i == 0) im = 0;
        if (!wrap && i + 1 == N) ip = N - 1;
        double span = (ip == i || im == i) ? ds : 2.0 * ds;
        lap->jerk_x[i] = (lap->ax[ip] - lap->ax[im]) / span;
        jy[i] = (lap->ay[ip] - lap->ay[im]) / span;
    }
    memcpy(lap->jerk_y, jy, N * sizeof(double));
    for (size_t i = 0; i < N; ++i) {
        lap->violation[i] = 0;
        if (p->opt.jerk == RBL_JERK_NONE) continue;
        double xa, xd, jyl;
        rbl_vehicle_jerk(p->veh, lap->v[i], &xa, &xd, &jyl);
        /* longitudinal at Levels 1-2, lateral (the coupling's d ay/ds) at Level 2 */
        int lat = p->opt.jerk == RBL_JERK_FULL && fabs(lap->jerk_y[i]) > jyl * 1.05 + 1e-3;
        if (lap->jerk_x[i] < xd * 1.05 - 1e-3 || lap->jerk_x[i] > xa * 1.05 + 1e-3 || lat) {
            /* the excess as the ratio of the jerk to the limit it exceeds */
            double ratio = lap->jerk_x[i] > 0.0 ? lap->jerk_x[i] / xa : lap->jerk_x[i] / xd;
            if (p->opt.jerk == RBL_JERK_FULL) ratio = fmax(ratio, fabs(lap->jerk_y[i]) / jyl);
            prof_warn_at(lap, RBL_WARN_JERK, i, ratio, +1);
            lap->violation[i] = 1;
        }
    }
}
