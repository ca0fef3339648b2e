/* profile/: a fixed path n(s) on a ribbon and its geometry (MODEL.md §2.2, with the ẇ term of §2.3).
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

typedef struct rbl_path_options {
    double step;   /* m, station spacing (default 1) */
    int wdot;      /* 1: include the normal-acceleration term ẇ of §2.3 (default 1) */
    int omega_rate; /* how Omega_x' and Omega_z' are formed: RBL_OMEGA_RATE_SPLINE (default) or _NODES */
    int geometry;   /* RBL_GEOMETRY_PAPER (default: §2.2, plus ẇ with wdot) or RBL_GEOMETRY_EXACT */
    double cog_height; /* m: > 0 adds the rotational terms of the CoG height, MODEL §2.3 (iii) (default 0) */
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

rbl_path_options rbl_path_options_default(void);

/* Station arrays (structure of arrays, count entries each; owned by the path). */
typedef struct rbl_path_stations {
    size_t count;
    int closed;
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

typedef struct rbl_path rbl_path;

/* Build a path on road: n_s[k], n_val[k] (k < n_count, s in [0, L), increasing; internal sign, > 0 right)
 * give n(s) through a periodic (closed road) or natural cubic spline; n_count = 0 is the centreline. */
rbl_status rbl_path_create(const rbl_road *road, const double *n_s, const double *n_val, size_t n_count,
                           const rbl_path_options *options, rbl_path **out, rbl_error *err);
void rbl_path_destroy(rbl_path *path);

/* Replace n(s) by values at the stations (count = station count; internal sign) and its derivatives
 * (dn, ddn may be NULL: then finite differences are used). No allocation. */
void rbl_path_set_offsets(rbl_path *path, const double *n, const double *dn, const double *ddn);

/* Replace n, n', n'' at count stations from first (wrapping on a closed path) and recompute their geometry
 * (and kappa_g' next to them). For local changes, e.g. the optimiser's finite differences. */
void rbl_path_update_range(rbl_path *path, size_t first, size_t count, const double *n, const double *dn,
                           const double *ddn);

const rbl_path_stations *rbl_path_get(const rbl_path *path);

/* The coefficients the speed profile reads at station i for given n, n', n'' there (the path unchanged),
 * as compute_station forms them (paper or exact geometry, the ẇ term); without the CoG-height terms. For
 * derivatives of the lap time with respect to the line (rbl_profile_gradient). */
typedef struct rbl_path_coefs {
    double kappa_g, kappa_n, c_ax, g_t, g_b, g_nu, lambda, zeta;
} rbl_path_coefs;
void rbl_path_station_coefs(const rbl_path *path, size_t i, double n, double dn, double ddn, rbl_path_coefs *out);
const rbl_road *rbl_path_road(const rbl_path *path);

/* Read a path file: ribbonlap's own (s_m, n_m) or TUM's racing line (s_opt, n_opt); n in the file is
 * positive to the LEFT (§0.5) and is returned in the internal sign (> 0 right). *s and *n are malloc'd. */
rbl_status rbl_path_read(const char *path, double **s, double **n, size_t *count, rbl_error *err);

/* The same, with the derivatives n' and n'' when the file has them (columns dn_ds and ddn_ds2, + left, as
 * lap and optimize write them): *dn and *ddn are malloc'd (internal sign), or NULL when the file has
 * neither column. */
rbl_status rbl_path_read_derivatives(const char *path, double **s, double **n, double **dn, double **ddn,
                                     size_t *count, rbl_error *err);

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
