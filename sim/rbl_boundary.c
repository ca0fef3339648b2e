/* The boundary check of docs/model.md §5.8 on top of the FCL adapter. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_fcl.h"
#include "rbl_math.h"
#include "rbl_time.h"

/* Walls: a vertical strip from 0.5 m below to 1 m above each edge, in ENU, one quad per station. */
static rbl_fcl_mesh *wall(const rbl_road *road, const rbl_path_stations *st, int side) {
    size_t N = st->count, nq = st->closed ? N : N - 1;
    double *v = malloc(6 * N * sizeof *v);
    int *t = malloc(6 * nq * sizeof *t);
    if (!v || !t) {
        free(v);
        free(t);
        return NULL;
    }
    for (size_t i = 0; i < N; ++i) {
        rbl_road_point p;
        rbl_road_eval(road, st->s[i], &p, NULL);
        double w = side > 0 ? p.w_right : -p.w_left, e[3], enu[3];
        for (int k = 0; k < 3; ++k) e[k] = p.pos[k] + w * p.n[k];
        rbl_ned_to_enu(e, enu);
        v[6 * i + 0] = enu[0];
        v[6 * i + 1] = enu[1];
        v[6 * i + 2] = enu[2] - 0.5;
        v[6 * i + 3] = enu[0];
        v[6 * i + 4] = enu[1];
        v[6 * i + 5] = enu[2] + 1.0;
    }
    for (size_t q = 0; q < nq; ++q) {
        int a = (int)(2 * q), b = (int)(2 * q + 1), c = (int)(2 * ((q + 1) % N)), d = (int)(2 * ((q + 1) % N) + 1);
        int *tt = &t[6 * q];
        tt[0] = a, tt[1] = c, tt[2] = b;
        tt[3] = b, tt[4] = c, tt[5] = d;
    }
    rbl_fcl_mesh *m = rbl_fcl_mesh_create(v, 2 * N, t, 2 * nq);
    free(v);
    free(t);
    return m;
}

/* The box pose at station i: x along the path tangent, z along the road normal (up) turned by the lean
 * about the tangent; the centre half the height above the contact point. ENU, rows of R = box axes. */
static void box_pose(const rbl_road *road, const rbl_path_stations *st, const rbl_lap *lap, int leans, size_t i,
                     double height, double R[9], double t[3]) {
    rbl_road_point p;
    rbl_road_eval(road, st->s[i], &p, NULL);
    double c = cos(st->chi[i]), s = sin(st->chi[i]);
    double tx[3], up[3], ny[3];
    for (int k = 0; k < 3; ++k) {
        tx[k] = c * p.t[k] + s * p.n[k]; /* NED */
        up[k] = -p.m[k];
    }
    double lean = lap && leans ? lap->lean[i] : 0.0; /* > 0: leaning right (internal); cars do not lean */
    /* y = up x tx points left; lean right turns up toward +n side: up' = cos(l) up + sin(l) (tx x up)... */
    double left[3] = {up[1] * tx[2] - up[2] * tx[1], up[2] * tx[0] - up[0] * tx[2], up[0] * tx[1] - up[1] * tx[0]};
    double cl = cos(lean), sl = sin(lean);
    double upl[3];
    for (int k = 0; k < 3; ++k) {
        upl[k] = cl * up[k] - sl * left[k];
        ny[k] = cl * left[k] + sl * up[k];
    }
    double P[3], pe[3], tx_e[3], ny_e[3], up_e[3];
    for (int k = 0; k < 3; ++k) P[k] = p.pos[k] + st->n[i] * p.n[k] + 0.5 * height * upl[k];
    rbl_ned_to_enu(P, pe);
    rbl_ned_to_enu(tx, tx_e);
    rbl_ned_to_enu(ny, ny_e);
    rbl_ned_to_enu(upl, up_e);
    /* FCL's rotation maps box coordinates to world: columns are the box axes */
    for (int k = 0; k < 3; ++k) {
        R[3 * k + 0] = tx_e[k];
        R[3 * k + 1] = ny_e[k];
        R[3 * k + 2] = up_e[k];
        t[k] = pe[k];
    }
}

struct rbl_boundary_walls {
    rbl_fcl_mesh *mesh[2]; /* left, right */
};

rbl_boundary_walls *rbl_boundary_walls_create(const rbl_road *road, const rbl_path *path) {
    /* FCL through its plugin (rbl_boundary_check reports why it would not load) */
    if (rbl_fcl_require(NULL)) return NULL;
    rbl_boundary_walls *w = calloc(1, sizeof *w);
    if (!w) return NULL;
    const rbl_path_stations *st = rbl_path_get(path);
    w->mesh[0] = wall(road, st, -1);
    w->mesh[1] = wall(road, st, +1);
    if (!w->mesh[0] || !w->mesh[1]) {
        rbl_boundary_walls_destroy(w);
        return NULL;
    }
    return w;
}

void rbl_boundary_walls_destroy(rbl_boundary_walls *w) {
    if (!w) return;
    rbl_fcl_mesh_destroy(w->mesh[0]);
    rbl_fcl_mesh_destroy(w->mesh[1]);
    free(w);
}

rbl_status rbl_boundary_check(const rbl_road *road, const rbl_path *path, const rbl_lap *lap, const rbl_vehicle *veh,
                              rbl_boundary_report *rep, rbl_error *err) {
    rbl_status ld = rbl_fcl_require(err);
    if (ld) return ld;
    rbl_boundary_walls *walls = rbl_boundary_walls_create(road, path);
    if (!walls) return rbl_error_set(err, RBL_ERR_INTERNAL, NULL, -1, NULL, "cannot build the FCL wall meshes");
    rbl_status stt = rbl_boundary_check_walls(walls, road, path, lap, veh, rep, err);
    rbl_boundary_walls_destroy(walls);
    return stt;
}

/* A lower bound on the distance from the box at station i to the wall on side (+1 right): the lateral gap
 * from the contact point to the edge less the box's reach toward it (leaned: H |sin lean| + W/2 cos lean;
 * heading: L/2 |sin chi|; banking tilts the body axis by phi: H |sin phi|) and 0.6 m for the edge's
 * curvature over the box length and the 3D offsets. Stations whose bound exceeds the smallest distance
 * found so far (and the sweep threshold) cannot matter and skip the FCL queries. */
static double distance_bound(const rbl_path_stations *st, const rbl_lap *lap, int leans, const double size[3], size_t i,
                             int side) {
    double lean = lap && leans ? lap->lean[i] : 0.0;
    double reach = size[2] * fabs(sin(lean)) + 0.5 * size[1] * cos(lean) + 0.5 * size[0] * fabs(sin(st->chi[i])) +
                   size[2] * fabs(sin(st->phi[i]));
    double gap = side > 0 ? st->w_right[i] - st->n[i] : st->w_left[i] + st->n[i];
    return gap - reach - 0.6;
}

rbl_status rbl_boundary_check_walls(const rbl_boundary_walls *wl, const rbl_road *road, const rbl_path *path,
                                    const rbl_lap *lap, const rbl_vehicle *veh, rbl_boundary_report *rep,
                                    rbl_error *err) {
    double t0 = rbl_seconds();
    memset(rep, 0, sizeof *rep);
    const rbl_path_stations *st = rbl_path_get(path);
    const rbl_vehicle_def *d = rbl_vehicle_get_def(veh);
    double size[3] = {d->body_length, d->body_width, d->body_height};
    if (size[0] <= 0.0) size[0] = 1.0;
    if (size[1] <= 0.0) size[1] = 0.5;
    if (size[2] <= 0.0) size[2] = 1.0;
    int leans = d->kind == RBL_VEHICLE_MOTORCYCLE;
    rbl_fcl_mesh *const *walls = wl->mesh;
    size_t N = st->count;
    rep->stations = N;
    rep->min_clearance = INFINITY;
    /* start the running minimum at the station closest to a wall by the bound */
    {
        size_t ib = 0;
        int wb = 0;
        double best = INFINITY;
        for (size_t i = 0; i < N; ++i)
            for (int w = 0; w < 2; ++w) {
                double b = distance_bound(st, lap, leans, size, i, w ? 1 : -1);
                if (b < best) best = b, ib = i, wb = w;
            }
        double R[9], t[3], dist;
        int col;
        box_pose(road, st, lap, leans, ib, size[2], R, t);
        if (rbl_fcl_box_distance(walls[wb], size, R, t, &dist, &col) != 0)
            return rbl_error_set(err, RBL_ERR_INTERNAL, NULL, -1, NULL, "FCL distance query failed");
        rep->min_clearance = dist;
        rep->s_min_clearance = st->s[ib];
    }
    double Rp[9], tp[3], dprev[2] = {INFINITY, INFINITY};
    int have_prev = 0;
    int open_iv = 0;
    rbl_boundary_interval cur = {0, 0, 0, 0};
    rbl_status stt = RBL_OK;
    for (size_t i = 0; i <= N && !stt; ++i) {
        int bad = 0, side = 0, crossed = 0;
        if (i < N) {
            double R[9], t[3];
            int have_pose = 0;
            /* fully or partly outside: n against the half-widths (FCL meshes are surfaces) */
            double half = 0.5 * size[1];
            if (st->n[i] + half > st->w_right[i]) bad = 1, side = 1, crossed = 1;
            if (-st->n[i] + half > st->w_left[i]) bad = 1, side = -1, crossed = 1;
            for (int w = 0; w < 2; ++w) {
                double dist;
                int col;
                double lb = distance_bound(st, lap, leans, size, i, w ? 1 : -1);
                if (lb > 0.1 && lb > rep->min_clearance) {
                    dprev[w] = lb;
                    continue;
                }
                if (!have_pose) {
                    box_pose(road, st, lap, leans, i, size[2], R, t);
                    have_pose = 1;
                }
                if (rbl_fcl_box_distance(walls[w], size, R, t, &dist, &col) != 0) {
                    stt = rbl_error_set(err, RBL_ERR_INTERNAL, NULL, -1, NULL, "FCL distance query failed");
                    break;
                }
                if (dist < rep->min_clearance) {
                    rep->min_clearance = dist;
                    rep->s_min_clearance = st->s[i];
                }
                if (col) bad = 1, side = w ? 1 : -1;
                /* swept between stations (FCL continuous collision) where the body is within 10 cm of a wall
                 * at either end: between stations 1 m apart on a smooth path it cannot come closer than that */
                if (!col && i > 0 && fmin(dist, dprev[w]) < 0.1) {
                    int sc;
                    double toc;
                    if (!have_prev) box_pose(road, st, lap, leans, i - 1, size[2], Rp, tp);
                    if (rbl_fcl_box_sweep(walls[w], size, Rp, tp, R, t, &sc, &toc) == 0 && sc) bad = 1, side = w ? 1 : -1;
                }
                dprev[w] = dist;
            }
            have_prev = have_pose;
            if (have_pose) {
                memcpy(Rp, R, sizeof R);
                memcpy(tp, t, sizeof t);
            }
        }
        if (bad && !open_iv) {
            open_iv = 1;
            cur.s_start = st->s[i];
            cur.side = side;
            cur.crossed = crossed;
        }
        if (bad) {
            cur.s_end = st->s[i];
            cur.crossed |= crossed;
        }
        if (!bad && open_iv) {
            open_iv = 0;
            if (rep->interval_count < RBL_MAX_INTERVALS) rep->intervals[rep->interval_count++] = cur;
        }
    }
    if (rep->min_clearance == INFINITY) rep->min_clearance = 0.0;
    rep->seconds = rbl_seconds() - t0;
    return stt;
}
