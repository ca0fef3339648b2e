/* road/: the 3D ribbon road (docs/model.md §1) and the flat 2D road (§1.6).
 *
 * Inside, the ribbon follows docs/model.md's z-down convention (§0.1-0.3): X north, Y east, Z down; yaw theta
 * clockwise from north, pitch mu > 0 uphill, roll phi > 0 with the right edge lower; n to the right.
 * Files use ENU and TUM's signs (§0.5); the conversion lives in rbl_road_io.c (rbl_enu_to_ned and the
 * column mapping) and nowhere else.
 *
 * A road is built once (from a ribbon file or by rbl_road_build from edge data) and then only read:
 * rbl_road_eval gives the frame, angles, curvatures and their derivatives at any s, from C2 cubic splines
 * (periodic on a closed circuit). */
#ifndef RBL_ROAD_H
#define RBL_ROAD_H

#include <stddef.h>

#include "rbl_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* One station of a ribbon, on nodes, in the internal (z-down) convention. */
typedef struct rbl_ribbon_node {
    double s;                 /* m, spine arc length */
    double pos[3];            /* m, (X north, Y east, Z down) */
    double theta, mu, phi;    /* rad: yaw (unwrapped), pitch, roll */
    double w_right, w_left;   /* m, distances from the spine to the right and left edges (>= 0) */
} rbl_ribbon_node;

/* Georeference of the ENU frame: the origin's WGS84 coordinates and the projected CRS the track was
 * built in (0 when unknown). */
typedef struct rbl_georef {
    int valid;        /* 1: the fields below hold a georeference; 0: a local frame without one */
    double lat, lon;  /* deg */
    double height;    /* m, elevation of the origin */
    int epsg;         /* projected CRS, e.g. 32632 for UTM 32N; 0 if local */
    double easting, northing; /* m, origin in that CRS */
} rbl_georef;

/* Evaluated ribbon at one s (internal convention). */
typedef struct rbl_road_point {
    double s;                      /* m, the s evaluated (wrapped into [0, L) or clamped to [0, L]) */
    double pos[3];                 /* spine point p(s) */
    double t[3], n[3], m[3];       /* frame: tangent, right normal, down normal (inertial components) */
    double theta, mu, phi;         /* rad */
    double dtheta, dmu, dphi;      /* rad/m */
    double ddtheta, ddmu, ddphi;   /* rad/m^2 */
    double omega[3];               /* Omega_x, Omega_y, Omega_z, rad/m (§1.2) */
    double domega[3];              /* their derivatives d/ds, rad/m^2 */
    double w_right, w_left;        /* m */
    double dw_right, dw_left;      /* d/ds */
} rbl_road_point;

/* A road: the ribbon as splines through its nodes (opaque). Made by rbl_road_create, rbl_road_read,
 * rbl_road_build or rbl_road_from_line, released by rbl_road_destroy; immutable after creation (except
 * rbl_road_set_georef), so one road may be read by many threads and paths at once. */
typedef struct rbl_road rbl_road;

/* What reading a closed ribbon did at its seam (the closing interval from the last station to the first):
 * the jumps found there and blended away (0 when none); see road/rbl_road_seam.c. */
typedef struct rbl_road_seam {
    int blended;             /* 1 if any jump was blended */
    double heading_jump;     /* rad, theta at the end of the lap minus (theta at the start + 2 pi turns) */
    double pitch_jump, camber_jump; /* rad */
    double position_jump;    /* m, when the last row repeats the first one */
    double width_jump;       /* m */
    double curvature_jump;   /* rad/m, of theta' across the seam */
    double pitch_rate_jump, camber_rate_jump; /* rad/m */
    double blend_length;     /* m, half-length of the blend of rate jumps */
} rbl_road_seam;

/* The vertical separation (m) at which a plan crossing of a ribbon with itself is a bridge (docs/model.md has no
 * number; a road over a road needs about 5 m of headroom plus the deck, so 3 m between the two spines is a
 * conservative floor that no DEM or survey error of a level crossing reaches). */
#define RBL_ROAD_BRIDGE_CLEARANCE 3.0

/* Create a road from count nodes (copied; s is shifted so that the first node is at 0). closed != 0: a
 * circuit whose last node connects back to the first (the first node is not repeated) and whose lap length
 * is length (m, > the last node's s - the first's); theta must be unwrapped, and the whole turns it makes
 * per lap (+1 clockwise, -1 counter-clockwise) are taken from its rise over the nodes. closed = 0: an open
 * road from the first to the last node (length is ignored). Needs count >= 4, strictly increasing s,
 * finite values and half-widths >= 0 with a positive sum (RBL_ERR_VALUE, RBL_ERR_GEOMETRY otherwise). On
 * success *out is the new road, which the caller destroys; on failure NULL. */
rbl_status rbl_road_create(const rbl_ribbon_node *nodes, size_t count, int closed, double length,
                           rbl_road **out, rbl_error *err);
/* Free a road; road may be NULL. Paths built on it must be destroyed first. */
void rbl_road_destroy(rbl_road *road);

/* 1 for a closed circuit, 0 for an open road. */
int rbl_road_closed(const rbl_road *road);
/* m, spine length (one lap of a closed road; first to last node of an open one). */
double rbl_road_length(const rbl_road *road);
/* The number of nodes the road was made from. */
size_t rbl_road_node_count(const rbl_road *road);
/* The nodes (rbl_road_node_count of them, s from 0), owned by the road and valid while it lives. */
const rbl_ribbon_node *rbl_road_nodes(const rbl_road *road);
/* Whole turns of theta per lap: +1 for a clockwise circuit, -1 counter-clockwise, 0 for an open road. */
int rbl_road_turns(const rbl_road *road);
/* The georeference (valid = 0 when the road has none), owned by the road. */
const rbl_georef *rbl_road_georef(const rbl_road *road);
/* Replace the georeference (copied). The one mutation of a road: do it before the road is shared. */
void rbl_road_set_georef(rbl_road *road, const rbl_georef *geo);
/* The seam report of a ribbon read from a file (all zero otherwise). */
const rbl_road_seam *rbl_road_seam_report(const rbl_road *road);
/* 1 when the ribbon may cross itself in plan without a bridge (a figure-8 built as a flat road, declared
 * with road build --allow-crossing and recorded in the file's header as crossing=allowed). */
int rbl_road_crossing_allowed(const rbl_road *road);
/* Declare (allowed = 1) or withdraw (0) that road may cross itself in plan; like rbl_road_set_georef, before
 * the road is shared. */
void rbl_road_set_crossing_allowed(rbl_road *road, int allowed);

/* Evaluate at s (m; wrapped on a closed road, clamped on an open one) into *out. hint (may be NULL) caches
 * the spline segment between calls: one variable per caller and thread, starting at 0. */
void rbl_road_eval(const rbl_road *road, double s, rbl_road_point *out, size_t *hint);

/* The surface point P(s, n) = p(s) + n n^(s) (internal frame). */
void rbl_road_point_at(const rbl_road *road, double s, double n, double out[3]);

/* Project a world point (internal frame, m) to (s, n): the nearest spine point (Newton from the nearest
 * node, so meant for points on or near the road), then n along n^ (m, > 0 right). Returns the distance
 * along m (> 0 below the road plane) in *height (may be NULL). */
void rbl_road_project(const rbl_road *road, const double p[3], double *s, double *n, double *height);

/* ---- conventions at the boundary (§0.4/§0.5) ---- */

/* ENU (x east, y north, z up) -> internal NED (X = y, Y = x, Z = -z). enu and ned may be the same array. */
void rbl_enu_to_ned(const double enu[3], double ned[3]);
/* Internal NED -> ENU, the inverse (and the same map). ned and enu may be the same array. */
void rbl_ned_to_enu(const double ned[3], double enu[3]);

/* ---- files ---- */

/* Read a ribbon in TUM's 3D track columns (s_m, x_m, y_m, z_m, theta_rad, mu_rad, phi_rad, ...,
 * w_tr_right_m, w_tr_left_m, ...), ribbonlap's own or TUM's, converting ENU and file signs to the internal
 * frame. closed = -1 decides from the file (ribbonlap's "closed=" header tag, else whether the last point
 * comes back to the first); 1 forces a circuit (an RBL_ERR_GEOMETRY when the gap exceeds 5 % of the
 * length); 0 forces an open road. A last row less than half a spacing from the first repeats it. On a
 * closed ribbon, jumps at the seam are blended (rbl_road_seam_report tells which) or, above 0.1 rad,
 * refused. A ribbon whose spine crosses itself in plan is refused unless the two levels are
 * RBL_ROAD_BRIDGE_CLEARANCE apart or the header says crossing=allowed. Errors name the file and line. On
 * success *out is a new road that the caller destroys (with the file's georeference); on failure NULL. */
rbl_status rbl_road_read(const char *path, int closed, rbl_road **out, rbl_error *err);

/* Write the ribbon at the given step (m, <= 0: at the nodes) in TUM's columns (ENU, TUM signs), with
 * the closure and the georeference in "# ribbonlap" header comments. Atomic (no half-written file on
 * failure); RBL_ERR_IO when path cannot be written. */
rbl_status rbl_road_write(const rbl_road *road, const char *path, double step, rbl_error *err);

/* Summary statistics (docs/model.md §6 style) of a road. */
typedef struct rbl_road_stats {
    double length;               /* m */
    double plan_length;          /* m, length of the horizontal projection */
    double z_min, z_max;         /* m, elevation (up) range, relative to the ENU origin */
    double s_z_min, s_z_max;     /* m, s of the lowest and the highest point */
    double phi_min, phi_max, s_phi_min, s_phi_max;  /* rad, camber (> 0 right edge lower), and their s in m */
    double mu_min, mu_max, s_mu_min, s_mu_max;      /* rad, pitch (> 0 uphill), and their s in m */
    double width_min, width_max, s_width_min, s_width_max; /* m, full width, and their s in m */
    double omega_z_max_abs;      /* 1/m, largest |Omega_z| (geodesic curvature of the spine) */
    double omega_y_min, omega_y_max; /* 1/m, Omega_y range (< 0 crests, > 0 sags) */
} rbl_road_stats;

/* Statistics of road sampled every step metres (<= 0: 1 m) into *stats. */
void rbl_road_statistics(const rbl_road *road, double step, rbl_road_stats *stats);

#ifdef __cplusplus
}
#endif
#endif
