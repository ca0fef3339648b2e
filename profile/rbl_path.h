/* profile/: a fixed path n(s) on a ribbon and its geometry (docs/model.md §2.2, with the ẇ term of §2.3).
 *
 * The path is sampled on uniform stations s_i = i ds (closed: i < N, periodic; open: i <= N). At each
 * station it holds everything the speed profile needs, so that the apparent accelerations at (s_i, V, A)
 * are affine in V^2 and A (z-down convention, n and ay to the right):
 *   ax~ = A - g_t,   ay~ = V^2 kappa_g - g_b,   g~ = g_nu + V^2 kappa_n + c_ax A
 * where kappa_n already contains the ẇ term's V^2 part and c_ax its A part (§2.3 "revised choice"); with the
 * CoG-height terms (cog_height > 0) ax~ and ay~ take the general coefficients ax_a, ax_u, ay_u, ay_a. */
#ifndef RBL_PATH_H
#define RBL_PATH_H

#include <stddef.h>

#include "rbl_road.h"
#include "rbl_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Options of a path; start from rbl_path_options_default(). */
typedef struct rbl_path_options {
    double step;   /* m, station spacing, in (0.01, 20] (default 1); rounded so that a lap holds whole steps */
    int wdot;      /* 1: include the normal-acceleration term ẇ of §2.3 (default 1) */
    int omega_rate; /* how Omega_x' and Omega_z' are formed: RBL_OMEGA_RATE_SPLINE (default) or _NODES */
    int geometry;   /* RBL_GEOMETRY_PAPER (default: §2.2, plus ẇ with wdot) or RBL_GEOMETRY_EXACT */
    double cog_height; /* m: > 0 adds the rotational terms of the CoG height, docs/model.md §2.3 (iii) (default 0) */
    double gravity; /* m/s^2 (default 9.81) */
} rbl_path_options;

/* Omega_x' and Omega_z' enter the ẇ term and q' = -n' Oz - n Oz'. SPLINE differentiates the ribbon's
 * splines (exact for the ribbon). NODES takes forward differences of Omega between consecutive ribbon nodes,
 * interpolated linearly in s: the formulation of TUM's OCP (their src/track3D.py), for like-for-like
 * checks on their ribbons; on a 2 m grid it shifts Omega_x' by about half a node spacing. */
enum { RBL_OMEGA_RATE_SPLINE = 0, RBL_OMEGA_RATE_NODES = 1 };

/* PAPER: the in-plane forms of §2.2 ([BP24], "Omega_x and Omega_y small"), with the normal-acceleration
 * term ẇ of §2.3 when wdot is set. EXACT: the exact fixed-path form of §2.3: the path r(s) = p + n n_hat on
 * the ruled surface, r' = q t + n' n_hat + w m with w = n Omega_x (the surface tilts off the spine), its true
 * surface normal nu = (q m - w t)/sqrt(q^2 + w^2), lambda = |r'|, and kappa_g, kappa_n, g_t, g_b, g_nu from r''
 * in the frame (r'/lambda, nu x r'/lambda, nu). It contains the ẇ term and the products of w with Omega of
 * §2.3 (ii) (g~ has no A part then: c_ax = 0), and reduces to PAPER with ẇ where w = 0. */
enum { RBL_GEOMETRY_PAPER = 0, RBL_GEOMETRY_EXACT = 1 };

/* Step 1 m, the ẇ term on, Omega' from the splines, the paper geometry, no CoG-height terms, g = 9.81. */
rbl_path_options rbl_path_options_default(void);

/* Station arrays (structure of arrays, count entries each; owned by the path, valid while it lives and
 * rewritten by rbl_path_set_offsets and rbl_path_update_range). Internal signs (z down, n and kappa_g > 0
 * to the right) except x, y, z, which are ENU. */
typedef struct rbl_path_stations {
    size_t count;     /* stations: N on a closed road (s_i = i ds, i < N), N + 1 on an open one */
    int closed;       /* 1: periodic, the last station connects back to station 0 */
    double ds;        /* m */
    double length;    /* m, spine length of one lap */
    int cog;          /* 1: the CoG-height terms are on (ax_a, ax_u, ay_u, ay_a are not the trivial ones) */
    double *s, *n, *dn, *ddn;    /* m, -, 1/m */
    double *zeta, *lambda, *chi; /* ṡ/V, dsigma/ds, rad */
    double *kappa_g, *dkappa_g;  /* 1/m, 1/m^2 (> 0 right-hand) */
    double *kappa_n, *c_ax;      /* 1/m (incl. ẇ), - */
    double *g_t, *g_b, *g_nu;    /* m/s^2 */
    double *x, *y, *z;           /* m, world position of the path point, ENU */
    double *w_left, *w_right;    /* m, half-widths at the station */
    double *omega_x, *omega_y, *omega_z; /* 1/m, internal signs */
    double *mu, *phi;            /* rad */
    double *sigma;               /* m, elapsed distance along the path at the station */
    /* the apparent accelerations in full, with the CoG-height terms of §2.3 (iii) (without them ax_a = 1,
     * ax_u = ay_a = 0 and ay_u = kappa_g):
     *   ax~ = ax_a A - g_t - V^2 ax_u,   ay~ = V^2 ay_u + ay_a A - g_b */
    double *ax_a, *ax_u, *ay_u, *ay_a;
    double *fx, *fy;             /* 1/m, the vehicle's roll and pitch rates per unit speed, omega_x,y / V */
} rbl_path_stations;

/* A path n(s) on a road, sampled at stations (opaque): made by rbl_path_create, released by
 * rbl_path_destroy. It keeps a pointer to its road, which must outlive it. One thread at a time (the
 * offsets can change); a profile reads it. */
typedef struct rbl_path rbl_path;

/* The most stations of a path (length / step): a longer road is an RBL_ERR_GEOMETRY of rbl_path_create. */
#define RBL_PATH_MAX_STATIONS 1.0e7

/* Build a path on road: n_s[k], n_val[k] (k < n_count, s in m in [0, L), increasing; n in m, internal sign,
 * > 0 right; both copied) give n(s) through a periodic (closed road) or natural cubic spline; n_count = 0
 * (n_s, n_val may be NULL) is the centreline. options may be NULL (the defaults). Errors: bad options
 * (RBL_ERR_USAGE), fewer than 4 points or unsorted s (RBL_ERR_VALUE), more than RBL_PATH_MAX_STATIONS stations
 * (RBL_ERR_GEOMETRY). On success *out is a new path that
 * the caller destroys; on failure NULL. */
rbl_status rbl_path_create(const rbl_road *road, const double *n_s, const double *n_val, size_t n_count,
                           const rbl_path_options *options, rbl_path **out, rbl_error *err);
/* Replace the path's n(s) by the one rbl_path_create builds from the same points (n_count 0: the
 * centreline), keeping its stations and road cache: afterwards the path equals, bit for bit, a new path on
 * the same road with the same options and points, whatever line it held before (a workspace reused for many
 * lines). The errors of rbl_path_create for points (RBL_ERR_VALUE); on failure the offsets are unchanged or
 * partly rewritten, and the next successful call rewrites them all. No allocation but the spline's. */
rbl_status rbl_path_set_line(rbl_path *path, const double *n_s, const double *n_val, size_t n_count, rbl_error *err);
/* Free a path; path may be NULL. Profiles on it must be destroyed first. */
void rbl_path_destroy(rbl_path *path);

/* Replace n(s) by values at the stations (arrays of the station count, m, internal sign; copied) and its
 * derivatives n' and n'' (dn, ddn may be NULL: then central differences are used), and recompute every
 * station. No allocation. */
void rbl_path_set_offsets(rbl_path *path, const double *n, const double *dn, const double *ddn);

/* Replace n, n', n'' at count stations from first (arrays of count values; wrapping on a closed path) and
 * recompute their geometry (and kappa_g' next to them). For local changes, e.g. the optimiser's finite
 * differences. No allocation. */
void rbl_path_update_range(rbl_path *path, size_t first, size_t count, const double *n, const double *dn,
                           const double *ddn);

/* The station arrays, owned by the path. */
const rbl_path_stations *rbl_path_get(const rbl_path *path);
/* The coefficients the speed profile reads at a station (internal signs, as in rbl_path_stations). */
typedef struct rbl_path_coefs {
    double kappa_g;  /* 1/m, geodesic curvature of the path (> 0 right-hand) */
    double kappa_n;  /* 1/m, normal curvature, with the ẇ term's V^2 part */
    double c_ax;     /* -, the ẇ term's part of g~ per unit A */
    double g_t;      /* m/s^2, gravity along the path tangent (> 0 downhill) */
    double g_b;      /* m/s^2, gravity along the path's lateral direction (> 0 to the right) */
    double g_nu;     /* m/s^2, gravity along the road normal */
    double lambda;   /* -, dsigma/ds */
    double zeta;     /* -, 1/lambda (ṡ/V) */
} rbl_path_coefs;
/* The coefficients at station i of path (not NULL; i < station count) for given n, n', n'' there (m, -, 1/m,
 * internal sign), as the path forms them (paper or exact geometry, the ẇ term), without the CoG-height terms;
 * the path itself is unchanged. Into *out (not NULL). For the derivatives of the lap time with respect to the
 * line (rbl_profile_gradient). */
void rbl_path_station_coefs(const rbl_path *path, size_t i, double n, double dn, double ddn, rbl_path_coefs *out);
/* The road the path lies on (the pointer given to rbl_path_create). */
const rbl_road *rbl_path_road(const rbl_path *path);
/* The options the path was made with (its step as given, before the rounding to whole steps per lap). */
rbl_path_options rbl_path_get_options(const rbl_path *path);

/* Read a path file: ribbonlap's own (s_m, n_m), TUM's racing line (s_opt, n_opt) or a generic s,n; n in the
 * file is positive to the LEFT (§0.5) and is returned in the internal sign (> 0 right). On success *s and *n
 * are malloc'd arrays of *count values, which the caller frees with free(); on failure both are NULL. Errors
 * name the file and line (missing columns, bad numbers, unsorted s, fewer than 4 rows, points past one lap). */
rbl_status rbl_path_read(const char *path, double **s, double **n, size_t *count, rbl_error *err);

/* The line in the file path (from 1, comments and blank lines counted) of its data row k (from 0), for messages
 * about a path point; -1 when the file cannot be read or has no such row. */
long rbl_path_file_line(const char *path, size_t k);

/* The same, with the derivatives n' and n'' when the file has them (columns dn_ds and ddn_ds2, + left, as
 * lap and optimize write them): *dn and *ddn are malloc'd (internal sign), or NULL when the file has
 * neither column. */
rbl_status rbl_path_read_derivatives(const char *path, double **s, double **n, double **dn, double **ddn,
                                     size_t *count, rbl_error *err);

/* 1 when the file at path is a racing line given by its plan positions: x_m and y_m columns and no n column
 * (TUM GRTO's traj_race_cl, ';'-separated, is one); 0 otherwise or when it cannot be read. */
int rbl_path_file_is_xy(const char *path);

/* Read such a line (a closed lap, ENU metres) and express it over the closed road: its points splined by chord
 * length and met by the road's normals (in plan) at four points per station of a path at the given step (m, as
 * rbl_path_options.step), so that each station takes its values exactly, with the n' and n'' that give the path the line's own heading and plan curvature (docs/model.md §2.2: kappa_g = (chi' + Oz) /
 * lambda), so that its lap time depends on the line, not on the road it is written over (on a flat road
 * exactly; on a 3D one the plan heading is taken on the surface). Arrays as rbl_path_read_derivatives
 * (internal sign), for rbl_path_set_hermite. Errors: an open road (RBL_ERR_USAGE); a line the road's
 * coordinates cannot hold, at or beyond the spine's centre of curvature or across the road, naming the point
 * (RBL_ERR_GEOMETRY); the file's (missing columns, bad numbers, fewer than 4 points). */
rbl_status rbl_path_read_xy(const char *path, const rbl_road *road, double step, double **s, double **n, double **dn,
                            double **ddn, size_t *count, rbl_error *err);

/* Set the path's offsets from values and derivatives at points s[k] (count >= 2, increasing, within one lap
 * of a closed road): a quintic Hermite interpolant between consecutive points (C2, and exactly the given
 * n, n', n'' at a station that coincides with a point, to 1e-3 of a station spacing), so that a line
 * written at the stations is rebuilt exactly. */
void rbl_path_set_hermite(rbl_path *path, const double *s, const double *n, const double *dn, const double *ddn,
                          size_t count);

#ifdef __cplusplus
}
#endif
#endif
