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

/* Where the descent starts. */
typedef enum rbl_init {
    RBL_INIT_CENTRE = 0, /* the centreline */
    RBL_INIT_MINCURV,    /* the minimum-curvature line (default) */
    RBL_INIT_GIVEN       /* the offsets passed to rbl_optimize as init_n */
} rbl_init;

/* Options of the optimiser; start from rbl_optimize_options_default(). */
typedef struct rbl_optimize_options {
    double knot_spacing;   /* m (default 12); with adaptive_knots the mean spacing */
    int adaptive_knots;    /* 1: 1.5 times denser in corners and where the curvature changes fast; 0 (default):
                            * uniform (on Mugello, Berlin and the test circuit the adaptive density came out
                            * within +-0.1 % of the uniform one, with more iterations) */
    double margin;         /* m from each edge; < 0: half the vehicle body width plus its safety margin */
    rbl_init init;         /* the start (default RBL_INIT_MINCURV) */
    int max_iterations;    /* default 200 */
    double tolerance;      /* relative lap-time improvement per iteration to stop (default 1e-5) */
    double fd_step;        /* m, finite-difference step on a control point (default 0.05) */
    rbl_jerk_level jerk;   /* the Level of the objective */
    int mincurv_passes;    /* relinearisations of the minimum-curvature problem (default 4) */
    double momentum;       /* fraction of the last move added to a diagonal step (default 0.6) */
    int hessian_every;     /* iterations between banded-Hessian estimates (default 5; 0: diagonal steps only) */
    /* progress: called after every iteration when non-NULL, on the calling thread, with the iteration
     * number, the lap time (s), the largest control-point move (m) and the seconds so far */
    void (*progress)(void *ctx, int iteration, double lap_time, double step, double seconds);
    void *progress_ctx;    /* passed to progress as ctx (borrowed) */
} rbl_optimize_options;

/* Knots every 12 m (uniform), the vehicle's own margin, a minimum-curvature start, Level 0, at most 200
 * iterations, tolerance 1e-5. */
rbl_optimize_options rbl_optimize_options_default(void);

/* What an optimisation did (plain data; rbl_optimize fills it). */
typedef struct rbl_optimize_result {
    double lap_time, centreline_lap_time, mincurv_lap_time, init_lap_time; /* s, at the chosen Level */
    int iterations;        /* descent iterations */
    long laps_evaluated;   /* full laps */
    long local_evaluations; /* local re-evaluations (finite differences) */
    int converged;         /* 1: relative improvement below the tolerance; 0: iteration cap or no step */
    char stop_reason[96];  /* why it stopped, in words */
    double seconds;        /* wall-clock time */
    size_t knot_count;     /* control points of the line */
    int spline_degree;     /* 3 (C2), or 4 (C3) at Level 2 */
    double margin;         /* m, the margin from each edge that was used */
    int boundary_rounds;   /* times the bounds were tightened where the body touched a wall */
} rbl_optimize_result;

/* The B-spline line: control points c[knot_count] (internal sign, > 0 right); evaluates n, n', n'' at the
 * path's stations. */
typedef struct rbl_line {
    size_t knot_count; /* control points */
    int degree;      /* 3: cubic (C2); 4: quartic (C3), for the Level-2 lateral jerk */
    double spacing;  /* m */
    double *c;       /* control points */
    double *lo, *hi; /* bounds on the line's value where each control point peaks */
    /* the knot coordinate u(s) at the path's stations and its derivatives du/ds, d2u/ds2: knots at integer u,
     * denser where du/ds is larger; NULL: uniform, u = s / spacing */
    const double *u, *du, *ddu;
} rbl_line;

/* n, n' and n'' (m, -, 1/m; internal sign) of the line at station i of st (the stations the line was made
 * for); all three outputs required. */
void rbl_line_eval(const rbl_line *line, const rbl_path_stations *st, size_t i, double *n, double *dn, double *ddn);

/* Optimise the racing line of path (on road, a closed circuit) for vehicle. init_n: offsets at the path's
 * stations (internal sign) for RBL_INIT_GIVEN (fitted to the B-spline), else NULL. options may be NULL (the
 * defaults). On success the path holds the optimised line, n_out (the caller's array of the path's station
 * count, may be NULL) its offsets, and *result (required) the figures. Errors: an open road or bad options
 * (RBL_ERR_USAGE), an infeasible lap (RBL_ERR_INFEASIBLE), memory, FCL failures. Takes seconds to minutes;
 * options->progress reports each iteration. */
rbl_status rbl_optimize(const rbl_road *road, const rbl_vehicle *vehicle, rbl_path *path, const double *init_n,
                        const rbl_optimize_options *options, double *n_out, rbl_optimize_result *result,
                        rbl_error *err);

#ifdef __cplusplus
}
#endif
#endif
