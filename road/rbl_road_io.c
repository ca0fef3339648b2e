/* Ribbon files in TUM's 3D track columns (docs/model.md §0.5), the one place where file signs become internal
 * signs (§0.4): ENU -> NED positions, theta_ned = pi/2 - theta_enu, mu_ned = -mu_tum, phi unchanged,
 * n and w_tr_right_m negated, Omega_y and Omega_z negated, Omega_x unchanged. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_csv.h"
#include "rbl_range.h"
#include "rbl_provenance.h"
#include "rbl_json.h"
#include "rbl_math.h"
#include "rbl_road.h"
#include "rbl_road_internal.h"

static const char *const ribbon_columns[] = {
    "s_m",           "x_m",           "y_m",           "z_m",           "theta_rad",
    "mu_rad",        "phi_rad",       "dtheta_radpm",  "dmu_radpm",     "dphi_radpm",
    "w_tr_right_m",  "w_tr_left_m",   "omega_x_radpm", "omega_y_radpm", "omega_z_radpm",
};
#define RIBBON_COLUMNS 15

/* The header comments ribbonlap writes: the georeference, closed=0|1, crossing=allowed. */
static void parse_header(const char *path, rbl_georef *geo, int *closed_tag, int *allow_crossing) {
    memset(geo, 0, sizeof *geo);
    *closed_tag = -1;
    *allow_crossing = 0;
    FILE *f = fopen(path, "r");
    if (!f) return;
    char line[1024];
    while (fgets(line, sizeof line, f)) {
        if (line[0] != '#') break;
        if (!strstr(line, "ribbonlap")) continue;
        const char *p;
        if ((p = strstr(line, "origin_lat="))) geo->lat = atof(p + 11), geo->valid = 1;
        if ((p = strstr(line, "origin_lon="))) geo->lon = atof(p + 11);
        if ((p = strstr(line, "origin_h="))) geo->height = atof(p + 9);
        if ((p = strstr(line, "epsg="))) geo->epsg = atoi(p + 5);
        if ((p = strstr(line, "origin_e="))) geo->easting = atof(p + 9);
        if ((p = strstr(line, "origin_n="))) geo->northing = atof(p + 9);
        if ((p = strstr(line, "closed="))) *closed_tag = atoi(p + 7);
        if (strstr(line, "crossing=allowed")) *allow_crossing = 1;
    }
    fclose(f);
}

rbl_status rbl_road_read(const char *path, int closed, rbl_road **out, rbl_error *err) {
    *out = NULL;
    rbl_csv csv;
    rbl_status st = rbl_csv_read(path, &csv, err);
    if (st) return st;
    static const char *const needed[] = {"s_m", "x_m", "y_m", "z_m", "theta_rad", "mu_rad", "phi_rad",
                                         "w_tr_right_m", "w_tr_left_m"};
    size_t n = csv.row_count;
    for (size_t k = 0; k < sizeof needed / sizeof needed[0]; ++k)
        if (rbl_csv_column(&csv, needed[k]) < 0) {
            st = rbl_error_set(err, RBL_ERR_FORMAT, path, -1,
                               "a ribbon in TUM's 3D columns (s_m,x_m,y_m,z_m,theta_rad,mu_rad,phi_rad,...,"
                               "w_tr_right_m,w_tr_left_m,...)",
                               "no column '%s'", needed[k]);
            rbl_csv_free(&csv);
            return st;
        }
    if (n < 4) {
        st = rbl_error_set(err, RBL_ERR_GEOMETRY, path, -1, "at least 4 stations", "%zu rows", n);
        rbl_csv_free(&csv);
        return st;
    }
    rbl_ribbon_node *nodes = calloc(n, sizeof *nodes);
    if (!nodes) {
        rbl_csv_free(&csv);
        return rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory");
    }
    int col[9];
    for (int k = 0; k < 9; ++k) col[k] = rbl_csv_column(&csv, needed[k]);
    /* the plausible range of each column (docs/input-ranges.md): a corrupt value is refused at its line */
    static const double lim[9] = {RBL_RANGE_S_M,     RBL_RANGE_XY_M,    RBL_RANGE_XY_M,
                                  RBL_RANGE_Z_M,     RBL_RANGE_YAW_RAD, RBL_RANGE_PITCH_RAD,
                                  RBL_RANGE_BANK_RAD, RBL_RANGE_WIDTH_M, RBL_RANGE_WIDTH_M};
    static const char *const unit[9] = {"m", "m", "m", "m", "rad", "rad", "rad", "m", "m"};
    for (size_t i = 0; i < n && !st; ++i) {
        double v[9];
        for (int k = 0; k < 9 && !st; ++k)
            st = rbl_csv_number_in(&csv, i, (size_t)col[k], -lim[k], lim[k], unit[k], &v[k], err);
        if (st) break;
        rbl_ribbon_node *q = &nodes[i];
        q->s = v[0];
        double enu[3] = {v[1], v[2], v[3]};
        rbl_enu_to_ned(enu, q->pos);
        q->theta = RBL_PI / 2 - v[4];
        q->mu = -v[5];
        q->phi = v[6];
        if (v[7] > 0.0 && v[8] > 0.0) {
            q->w_right = v[7]; /* 2D-database style: both distances positive */
        } else {
            q->w_right = -v[7];
        }
        q->w_left = v[8];
        if (i > 0 && !(q->s > nodes[i - 1].s)) {
            st = rbl_error_set(err, RBL_ERR_VALUE, path, csv.lines[i], "s_m strictly increasing",
                               "s_m = %g after %g", q->s, nodes[i - 1].s);
            break;
        }
        if (q->w_right + q->w_left <= 0.0) {
            st = rbl_error_set(err, RBL_ERR_VALUE, path, csv.lines[i], "w_tr_right_m < 0 < w_tr_left_m",
                               "w_tr_right_m = %g, w_tr_left_m = %g", v[7], v[8]);
            break;
        }
        /* unwrap yaw */
        if (i > 0) {
            double d = q->theta - nodes[i - 1].theta;
            q->theta -= RBL_TWO_PI * round(d / RBL_TWO_PI);
        }
    }
    long last_line = n ? csv.lines[n - 1] : -1;
    rbl_csv_free(&csv);
    if (st) {
        free(nodes);
        return st;
    }
    rbl_georef geo;
    int tag, allow_crossing;
    parse_header(path, &geo, &tag, &allow_crossing);
    /* closed or open: the gap between the last and the first station */
    double gap = sqrt(rbl_sq(nodes[n - 1].pos[0] - nodes[0].pos[0]) + rbl_sq(nodes[n - 1].pos[1] - nodes[0].pos[1]) +
                      rbl_sq(nodes[n - 1].pos[2] - nodes[0].pos[2]));
    double span = nodes[n - 1].s - nodes[0].s;
    double spacing = span / (double)(n - 1);
    if (closed < 0) closed = tag >= 0 ? tag : (gap <= 2.5 * spacing + 0.5 && gap < 0.05 * span);
    size_t count = n;
    double length;
    rbl_road_seam seam;
    memset(&seam, 0, sizeof seam);
    if (closed) {
        if (gap > 0.05 * span) {
            free(nodes);
            return rbl_error_set(err, RBL_ERR_GEOMETRY, path, last_line, "a closed track (last point near the first)",
                                 "gap of %.1f m between the last and the first station", gap);
        }
        /* a last row within half a spacing of the first repeats it, one lap on */
        int repeated = gap < 0.5 * spacing;
        length = repeated ? span : span + gap;
        int turns = (int)lround((nodes[n - 1].theta - nodes[0].theta) / RBL_TWO_PI);
        st = rbl_road_seam_blend(nodes, n, repeated, length, turns, &seam, path, err);
        if (st) {
            free(nodes);
            return st;
        }
        if (repeated) count = n - 1;
    } else {
        length = span;
    }
    rbl_road *road = NULL;
    st = rbl_road_create(nodes, count, closed, length, &road, err);
    free(nodes);
    if (st) {
        if (err && !err->file[0]) snprintf(err->file, sizeof err->file, "%s", path);
        return st;
    }
    rbl_road_set_georef(road, &geo);
    rbl_road_set_seam_report(road, &seam);
    rbl_road_set_crossing_allowed(road, allow_crossing);
    /* a spine that crosses itself in plan: a bridge, a declared figure-8, or an error */
    double sa, sb, sep;
    if (!allow_crossing && rbl_road_find_crossing(road, RBL_ROAD_BRIDGE_CLEARANCE, &sa, &sb, &sep)) {
        rbl_road_destroy(road);
        return rbl_error_set(err, RBL_ERR_GEOMETRY, path, -1,
                             "a ribbon that does not cross itself, a bridge (levels 3 m apart) or a header with "
                             "crossing=allowed (road build --allow-crossing)",
                             "the spine crosses itself at s = %.1f m and s = %.1f m, %.2f m apart in height", sa, sb, sep);
    }
    *out = road;
    return RBL_OK;
}

rbl_status rbl_road_write(const rbl_road *road, const char *path, double step, rbl_error *err) {
    rbl_csv_writer w;
    rbl_status st = rbl_csv_writer_open(&w, path, NULL, 0, err);
    if (st) return st;
    const rbl_georef *g = rbl_road_georef(road);
    char line[512];
    snprintf(line, sizeof line,
             "# ribbonlap ribbon: ENU metres (x east, y north, z up), TUM 3D track columns and signs; closed=%d%s",
             rbl_road_closed(road), rbl_road_crossing_allowed(road) ? "; crossing=allowed" : "");
    rbl_csv_writer_line(&w, line);
    if (g->valid) {
        snprintf(line, sizeof line,
                 "# ribbonlap georef: origin_lat=%.9f origin_lon=%.9f origin_h=%.3f epsg=%d origin_e=%.3f origin_n=%.3f",
                 g->lat, g->lon, g->height, g->epsg, g->easting, g->northing);
        rbl_csv_writer_line(&w, line);
    }
    /* the provenance (rbl_provenance.h), after the lines the reader parses */
    const char *prov = rbl_provenance_csv_comment();
    if (prov) fputs(prov, w.file);
    {
        size_t k = 0;
        for (int c = 0; c < RIBBON_COLUMNS; ++c) k += (size_t)snprintf(line + k, sizeof line - k, "%s%s", c ? "," : "", ribbon_columns[c]);
        rbl_csv_writer_line(&w, line);
        w.column_count = RIBBON_COLUMNS;
    }
    double L = rbl_road_length(road);
    size_t count;
    const rbl_ribbon_node *nodes = rbl_road_nodes(road);
    int at_nodes = step <= 0.0;
    if (at_nodes)
        count = rbl_road_node_count(road);
    else
        count = (size_t)ceil(L / step - 1e-9);
    double ds = at_nodes ? 0.0 : L / (double)count;
    if (!rbl_road_closed(road) && !at_nodes) ++count;
    rbl_road_point p;
    size_t hint = 0;
    double theta_prev = 0.0;
    for (size_t i = 0; i < count; ++i) {
        double s = at_nodes ? nodes[i].s : (double)i * ds;
        if (!rbl_road_closed(road) && s > L) s = L;
        rbl_road_eval(road, s, &p, &hint);
        double enu[3];
        rbl_ned_to_enu(p.pos, enu);
        double th = RBL_PI / 2 - p.theta;
        if (i == 0)
            th = remainder(th, RBL_TWO_PI);
        else
            th -= RBL_TWO_PI * round((th - theta_prev) / RBL_TWO_PI);
        theta_prev = th;
        double row[RIBBON_COLUMNS] = {s,          enu[0],       enu[1],     enu[2],     th,
                                      -p.mu,      p.phi,        -p.dtheta,  -p.dmu,     p.dphi,
                                      -p.w_right, p.w_left,     p.omega[0], -p.omega[1], -p.omega[2]};
        rbl_csv_writer_row(&w, row, 1);
    }
    return rbl_csv_writer_commit(&w, err);
}
