/* sim/: the racing-line optimiser's stages and the state they share (not installed).
 *
 *   rbl_line.c      the periodic B-spline line: basis, evaluation, the knot coordinate, the constraint
 *                   points and their projection, the fit of a line to given offsets
 *   rbl_mincurv.c   the minimum-curvature start (a bound-constrained QP, relinearised)
 *   rbl_descent.c   the objective and its local finite differences, the two candidate directions, the line
 *                   search and the descent loop
 *   rbl_optimize.c  the public entry point: set-up, the starts, the footprint bounds, the boundary check,
 *                   the result */
#ifndef RBL_OPTIMIZE_INTERNAL_H
#define RBL_OPTIMIZE_INTERNAL_H

#include <stddef.h>

#include "rbl_fcl.h"
#include "rbl_optimize.h"
#include "rbl_sparse.h"

/* A point of the line where it must stay inside the band: the line's value there is w . c[idx] (the
 * B-spline basis at that point), bounded by [lo, hi] (internal sign, > 0 right). Two per control point:
 * where it peaks and half-way to the next one (between peaks a convex apex bulges past both). */
typedef struct line_constraint {
    size_t idx[5];
    double w[5];
    double w2;           /* sum of w^2 (the minimal-norm correction) */
    double s;            /* m, arc length of the point */
    size_t station;      /* the nearest station */
    double w_left, w_right; /* m, the half-widths there */
    double lo, hi;       /* m */
} line_constraint;

/* ---- rbl_line.c ---- */

/* interval parameter and the degree + 1 control-point indices at knot coordinate x */
void line_locate_u(const rbl_line *L, double x, size_t *idx, double *t);
/* the basis of the line's degree at t in [0, 1) and its first two derivatives per unit t */
void line_basis(int degree, double t, double *b, double *d1, double *d2);
/* the knot coordinate u at station i (uniform: s / spacing) */
double line_u_at(const rbl_line *L, const rbl_path_stations *st, size_t i);
/* the arc length where u(s) = x (0 <= x < K) */
double line_s_of_u(const rbl_line *L, const rbl_path_stations *st, double x);
/* where control point j peaks */
double line_peak_s(const rbl_line *L, const rbl_path_stations *st, size_t j);
/* the line's value at a constraint point */
double line_constraint_value(const rbl_line *L, const line_constraint *k);
/* the per K constraint points of the line, per per control point (where it peaks, then evenly to the next one;
 * positions, weights, half-widths; bounds left to the caller) */
void line_constraints_build(const rbl_line *L, const rbl_path_stations *st, const rbl_road *road, int per,
                            line_constraint *k);
/* Move the control points, by the minimal-norm correction of one violated constraint at a time
 * (Gauss-Seidel sweeps, i.e. alternating projections onto the half-spaces), until every constraint holds
 * to 1e-10 m; returns the worst violation left. */
double line_project(rbl_line *L, const line_constraint *k, size_t count);
/* The knot coordinate u(s) of the adaptive density (rbl_optimize_options.adaptive_knots); returns K. */
size_t line_knot_map(const rbl_path_stations *st, double h, double *u, double *du, double *ddu, double *tmp);
/* Fit the control points to offsets at the stations (least squares on the stations). */
rbl_status line_fit(rbl_line *L, const rbl_path_stations *st, const double *n, rbl_error *err);

/* ---- the optimiser's state ---- */

typedef struct opt_work {
    const rbl_road *road;
    const rbl_vehicle *veh;
    rbl_path *path;
    rbl_profile *prof;
    rbl_optimize_options o;
    rbl_line line;
    size_t N;                /* stations */
    line_constraint *cons;   /* cons_per K */
    size_t cons_count;
    int cons_per;            /* constraint points per control point: 2, or 4 in a coarse first stage (the points of
                              * the fine stage's band, so that its line stays feasible there) */
    double margin;           /* m, the user's distance from each edge */
    double body[3];          /* m, length, width, height of the body box */
    int leans;               /* 1: a motorcycle (the body leans) */
    double *n, *dn, *ddn;    /* station arrays of the line */
    double *tn, *tdn, *tddn; /* scratch for a window */
    double *g, *curv, *tp, *dir, *dir2, *c_try, *c_prev, *c_best, *c_round;
    double *H;               /* the band of the Hessian, 7 per control point */
    double *val, *rhs, *x;   /* sparse solve */
    int *ri, *ci, *map, *freev;
    /* L-BFGS memory: the last pairs s = c_{k+1} - c_k, y = g_{k+1} - g_k (lbfgs_memory of them, cyclic) */
    double *lb_s, *lb_y, *lb_rho, *g_last, *c_last;
    int lb_count, lb_head, have_last;
    double *tight;           /* m, 2 per constraint point (left, right): added by failed boundary checks */
    double *umap;            /* adaptive knot coordinate (4 N) or NULL */
    rbl_line_basis *basis;   /* the line's basis at every station (N), line.basis */
    double *block;           /* the double arrays above, one allocation */
    int *iblock;             /* the int arrays */
    rbl_sparse_solver *solver;
    rbl_boundary_walls *walls; /* FCL wall meshes: the options' (borrowed), else built at the first check */
    int walls_own;             /* 1: walls built here (destroyed with the work) */
    long laps, locals, gradients;
    /* the lap in the profile's workspace: the line's generation (every change of the path's offsets bumps
     * line_gen) and the options it ran with, so that a lap asked again on the same line is not re-run */
    unsigned long line_gen, lap_gen;
    int lap_valid, lap_level, lap_cap;
    double lap_T;
    /* a second workspace on the same path (and its lap's tags): the line search's extrapolation trial runs
     * there, so that the accepted line's lap survives a rejected trial for the next baseline */
    rbl_profile *spare;
    unsigned long spare_gen;
    int spare_valid, spare_level, spare_cap;
    double spare_T;
    int cap;                 /* the objective is a jerk Level: Level-0 baselines with the lateral-jerk cap */
    double t0;               /* s, wall clock at the start */
} opt_work;

/* ---- rbl_optimize.c (used by the descent) ---- */

/* the line's offsets onto the path */
void opt_apply_line(opt_work *w);
/* swap the two profile workspaces with their lap tags */
void opt_swap_workspace(opt_work *w);
/* a full lap at level (grid integrator, no channels): its time */
rbl_status opt_lap_time(opt_work *w, rbl_jerk_level level, double *T, rbl_error *err);
/* the footprint bounds from the current lap's lean (after a lap on the current line); returns the largest
 * amount by which the line violates them */
double opt_update_bounds(opt_work *w);

/* ---- rbl_mincurv.c ---- */

/* The minimum-curvature line from the current one (see rbl_mincurv.c): straight != 0 the straightened-road
 * linearisation (GRTO's form), 0 the spine-relative one; up to passes relinearisations. */
rbl_status opt_mincurv(opt_work *w, int passes, int straight, rbl_error *err);

/* ---- rbl_descent.c ---- */

/* Projected descent from the current (feasible) line, lap time *T at the objective's Level; *iterations
 * counts accepted steps across calls. Fills converged and stop_reason of res. */
rbl_status opt_descend(opt_work *w, double *T, int *iterations, rbl_optimize_result *res, rbl_error *err);

#endif
