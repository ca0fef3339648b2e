/* sim/: the racing line n(s) over the ribbon (MODEL.md §5.8), the outer stage of the two-stage design.
 *
 * n(s) is a periodic uniform cubic B-spline (C2; quartic, C3, when the objective is Level 2, whose lateral
 * jerk needs kappa_g') with control points every knot_spacing metres. Bounds on the line's value where each
 * control point peaks (inside the edges minus the margin there) keep the line in the allowed band; the FCL boundary check after convergence tightens them where the body touches a wall, so the line
 * reported always passes the check. The warm start is a minimum-curvature line (a sparse quadratic
 * problem in the control points, relinearised a few times, solved with Eigen through road/rbl_sparse.h);
 * then projected descent on the inner stage's lap time: each iteration tries a Newton step on a banded
 * finite-difference Hessian and a diagonal Newton step with momentum, each with a backtracking line search
 * on full laps at the Level the user chose, and keeps the better. Gradients are local finite differences
 * of the Level-0 profile (rbl_profile_local_time: a control point moves the profile only between the
 * active apexes around it). */
#ifndef RBL_OPTIMIZE_H
#define RBL_OPTIMIZE_H

#include <stddef.h>

#include "rbl_path.h"
#include "rbl_profile.h"
#include "rbl_road.h"
#include "rbl_status.h"
#include "rbl_vehicle.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum rbl_init { RBL_INIT_CENTRE = 0, RBL_INIT_MINCURV, RBL_INIT_GIVEN } rbl_init;

typedef struct rbl_optimize_options {
    double knot_spacing;   /* m (default 12); with adaptive_knots the mean spacing */
    int adaptive_knots;    /* 1: 1.5 times denser in corners and where the curvature changes fast; 0 (default):
                            * uniform (on Mugello, Berlin and the test circuit the adaptive density came out
                            * within +-0.1 % of the uniform one, with more iterations) */
    double margin;         /* m from each edge; < 0: half the vehicle body width plus its safety margin */
    rbl_init init;
    int max_iterations;    /* default 200 */
    double tolerance;      /* relative lap-time improvement per iteration to stop (default 1e-5) */
    double fd_step;        /* m, finite-difference step on a control point (default 0.02) */
    rbl_jerk_level jerk;   /* the Level of the objective */
    int mincurv_passes;
    double momentum;       /* fraction of the last move added to a diagonal step (default 0.6) */
    int hessian_every;     /* iterations between banded-Hessian estimates (default 5; 0: diagonal steps only) */    /* relinearisations of the minimum-curvature problem (default 4) */
    /* progress: called after every iteration when non-NULL */
    void (*progress)(void *ctx, int iteration, double lap_time, double step, double seconds);
    void *progress_ctx;
} rbl_optimize_options;

rbl_optimize_options rbl_optimize_options_default(void);

typedef struct rbl_optimize_result {
    double lap_time, centreline_lap_time, mincurv_lap_time, init_lap_time; /* s, at the chosen Level */
    int iterations;
    long laps_evaluated;   /* full laps */
    long local_evaluations; /* local re-evaluations (finite differences) */
    int converged;         /* 1: relative improvement below the tolerance; 0: iteration cap or no step */
    char stop_reason[96];
    double seconds;
    size_t knot_count;
    int spline_degree;     /* 3 (C2), or 4 (C3) at Level 2 */
    double margin;
    int boundary_rounds;   /* times the bounds were tightened where the body touched a wall */
} rbl_optimize_result;

/* The B-spline line: control points c[knot_count] (internal sign, > 0 right); evaluates n, n', n'' at the
 * path's stations. */
typedef struct rbl_line {
    size_t knot_count;
    int degree;      /* 3: cubic (C2); 4: quartic (C3), for the Level-2 lateral jerk */
    double spacing;  /* m */
    double *c;       /* control points */
    double *lo, *hi; /* bounds on the line's value where each control point peaks */
    /* the knot coordinate u(s) at the path's stations and its derivatives du/ds, d2u/ds2: knots at integer u,
     * denser where du/ds is larger; NULL: uniform, u = s / spacing */
    const double *u, *du, *ddu;
} rbl_line;

void rbl_line_eval(const rbl_line *line, const rbl_path_stations *st, size_t i, double *n, double *dn, double *ddn);

/* Optimise the line of run's path (closed roads). init_n: offsets at the path's stations for RBL_INIT_GIVEN
 * (fitted to the B-spline), else NULL. On success the path holds the optimised line, and n_out (path
 * station count, may be NULL) its offsets. */
rbl_status rbl_optimize(const rbl_road *road, const rbl_vehicle *vehicle, rbl_path *path, const double *init_n,
                        const rbl_optimize_options *options, double *n_out, rbl_optimize_result *result,
                        rbl_error *err);

#ifdef __cplusplus
}
#endif
#endif
