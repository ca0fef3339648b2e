/* sim/: the racing line n(s) over the ribbon (docs/model.md §5.8), the outer stage of the two-stage design.
 *
 * n(s) is a periodic uniform B-spline with control points every knot_spacing metres: quartic (C3) at every
 * Level (the same lines at every Level, so that the line optimised at one Level competes with the others'
 * on the same ground), whose lateral-jerk cap and coupling use kappa_g' (a cubic line makes it
 * jump at every knot). The line stays in the band at two points per control point (where it peaks and
 * half-way to the next), inside each edge by the larger of the margin and the reach of the body's leaned
 * footprint there (the clearance model of the boundary check, at the lean of the current lap), so every
 * start and every iterate is feasible for the check; the FCL check after convergence confirms it (and
 * tightens the band where it does not, a fallback). The starts are the centreline, a minimum-curvature line
 * (a sparse QP in the control points, relinearised, solved with Eigen through road/rbl_sparse.h) and a given
 * line; each is evaluated and checked. Then projected descent on the inner stage's lap time from the chosen
 * start: each iteration tries a Newton step on a banded finite-difference Hessian and a diagonal Newton step
 * with momentum, each with a backtracking line search on full laps at the Level the user chose, and keeps
 * the better. Gradients are local finite differences of the Level-0 profile (rbl_profile_local_time: a
 * control point moves the profile only between the active apexes around it). The result is never slower
 * than the best feasible start: where descent does not beat it, that start is returned and the result says
 * so. */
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

/* How the descent takes dT/dc: the adjoint of the Level-0 grid lap (rbl_profile_gradient; with the L-BFGS
 * candidate; local differences where the adjoint is not available, i.e. with the CoG-height terms), or local
 * central differences of it. */
typedef enum rbl_gradient { RBL_GRADIENT_ADJOINT = 0, RBL_GRADIENT_DIFFERENCES } rbl_gradient;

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
    int lbfgs_memory;      /* > 0: the first candidate is a projected L-BFGS step with this many pairs instead of
                            * the banded Newton step; with the adjoint gradient it is the only one */
    rbl_gradient gradient; /* default RBL_GRADIENT_ADJOINT (used with lbfgs_memory > 0) */
    int degree;            /* 3 (cubic, C2) or 4 (quartic, C3); 0 (default): 4 (at Level 0 the quartic was faster
                            * than the cubic: Bathurst 124.575 against 124.721 s, Mugello 126.020 against
                            * 126.130 s, the test circuit 31.536 against 31.561 s, where the cubic Level-0 line
                            * was slower at Level 0 than the quartic Level-1 line) */
    double clearance;      /* m kept between the leaned body and each edge on top of its reach (default 0.05) */
    int coarse_to_fine;    /* coarse stages before the one at knot_spacing (default 2; 0: one stage): each stage
                            * the whole optimisation with control points twice as far apart as the next (half its
                            * iterations), the next one starting from its line; nested knots (K, 2K, 4K: the spacing
                            * becomes length / K whatever the start, so a written line given back fits exactly) and
                            * the finest stage's constraint points in every stage. A given start (RBL_INIT_GIVEN) goes
                            * through them as init_stages says. On a coarse
                            * spline the lap time has fewer kinks: from the minimum-curvature start Bathurst (AV-21
                            * table, Level 0) 124.58 s against 125.62 s in one cubic stage, Mugello Level 0 126.02
                            * against 127.96 s, Level 1 126.86 against 129.37 s. At Level 2 the first stage is the
                            * whole optimisation at Level 1. */
    int init_stages;       /* a given start (RBL_INIT_GIVEN) through the coarse stages too (fitted to the coarsest
                            * spline; the last stage also tries it as it is, so the result is never slower): 1
                            * always, -1 never (refined in one stage, a warm start), 0 (default) when it is not a
                            * line of the finest stage's spline (farther than 1 mm from its fit: a perturbed or
                            * foreign line; a line written at the same options is refined in one stage) */
    double coarse_step;    /* m, the station spacing of the coarse stages (default 4): where it is coarser than the
                            * path's (by half a station or more) they run on a path of their own with that spacing
                            * over the same road, and their line is resampled onto the path for the finest stage,
                            * which runs on the path's own stations; 0: every stage on the path's stations. A
                            * coarse stage's line is only the next stage's start: from 4 m stations the finest
                            * stage ended as fast or faster on Mugello and Catalunya at Levels 0 and 1 and on Laguna
                            * Seca at Level 1 (Laguna Seca Level 0 0.1 % slower), for 0.47-0.82 of the CPU time */
    int polish;            /* 1: at Level 0, local-difference iterations also after the adjoint phase met its
                            * tolerance, and its rounds while they gain, in every stage (default 0: only across a
                            * kink where the finest stage's adjoint phase stalled; Bathurst 124.779 s in 18 s of
                            * CPU, polished 124.575 s in 100 s; Mugello 126.058 s in 2.9 s, polished 126.020 s in
                            * 5.5 s) */
    int multi_start;       /* 1: the whole optimisation from each start (the centreline, the minimum-curvature line
                            * and the given line when there is one), the fastest line returned (default 0: from
                            * init alone). From one start the descent ends in the basin it started in: Mugello at
                            * Level 1 126.857 s from the centreline, 126.719 s from the minimum-curvature line,
                            * 126.673 s from the latter's line moved by a 0.5 m sine (0.15 % apart); from several,
                            * the result no longer depends on init among them. About as many times the work. */
    /* progress: called with iteration 0 at the start of the descent, then after every accepted iteration, when
     * non-NULL (lap_time at the objective's Level on
     * the station grid, step = the largest control-point move in m, seconds since the start) */
    void (*progress)(void *ctx, int iteration, double lap_time, double step, double seconds);
    /* stage messages (each start and its lap time, the boundary check, fallbacks) when non-NULL */
    void (*message)(void *ctx, const char *text);
    void *progress_ctx;    /* passed to both as ctx (borrowed) */
    /* the FCL wall meshes of the road at the path's stations (rbl_boundary_walls_create(road, path), borrowed),
     * or NULL (the default): rbl_optimize builds them once for the stages on the path's stations. A caller that
     * checks the returned line itself (the command's final check) builds them once for both. */
    struct rbl_boundary_walls *walls;
} rbl_optimize_options;

/* Knots every 12 m (uniform; the spacing is adjusted to nest the 48 m and 24 m coarse stages), the quartic line,
 * the vehicle's own margin, a minimum-curvature start, Level 0, at most 200 iterations, tolerance 1e-5. */
rbl_optimize_options rbl_optimize_options_default(void);

/* One start of the descent, evaluated at the objective's Level on the station grid and checked against the
 * walls (FCL) at the lean of that lap. */
typedef struct rbl_optimize_start {
    char name[16];          /* "centreline", "mincurv", "given", "init" */
    double lap_time;        /* s */
    double min_clearance;   /* m */
    int feasible;           /* 1: the body stays clear of both walls */
} rbl_optimize_start;

/* What an optimisation did (plain data; rbl_optimize fills it). */
typedef struct rbl_optimize_result {
    /* s, at the chosen Level on the station grid (the optimiser's objective); lap_time is the returned line's */
    double lap_time, centreline_lap_time, mincurv_lap_time, init_lap_time;
    rbl_optimize_start starts[4]; /* the starts tried, in the order tried ("init": the given line as it is, when
                                   * "given" is the coarse stages' line from it) */
    int start_count;       /* entries of starts in use (2 to 4) */
    int start_index;       /* the start the descent began from */
    int returned_start;    /* -1: the descent's line; else the start returned (descent did not beat it) */
    int iterations;        /* descent iterations */
    long laps_evaluated;   /* full laps */
    long local_evaluations; /* local re-evaluations (finite differences) */
    long adjoint_gradients; /* gradients by the adjoint */
    int converged;         /* 1: relative improvement below the tolerance; 0: iteration cap or no step */
    char stop_reason[96];  /* why it stopped, in words */
    double seconds;        /* wall-clock time */
    size_t knot_count;     /* control points of the line */
    int spline_degree;     /* 4 (C3), or 3 (C2) when asked for */
    /* the first of two stages (coarse_to_fine; Level 2 always optimises at Level 1 first) */
    int first_stage_iterations;  /* its iterations; 0 without a first stage */
    double first_stage_lap_time; /* s, its lap time on the grid at its own Level; 0 without one */
    double margin;         /* m, the margin from each edge that was used */
    int boundary_rounds;   /* times the bounds were tightened where the body touched a wall (a fallback) */
    double line_spacing;   /* m, the control-point spacing actually used (length / knot_count) */
    char warning[160];     /* a fallback taken (a lap integrator that failed), or "" */
    double coarse_step;    /* m, the station spacing the coarse stages ran on; 0 without coarse stages */
    /* with multi_start: the optimisation from each start, in the order run (the other fields are those of the
     * returned one, plus the work of all) */
    int descent_count;          /* 0 without multi_start, else 2 or 3 */
    char descent_start[3][16];  /* "centreline", "mincurv", "given" */
    double descent_lap_time[3]; /* s, each optimisation's lap time (the objective: station grid, its Level) */
    int descent_returned;       /* the index returned (the fastest) */
} rbl_optimize_result;

/* The B-spline line: control points c[knot_count] (internal sign, > 0 right); evaluates n, n', n'' at the
 * path's stations. */
/* One station's B-spline basis (rbl_line_eval's): the control points idx, the weights of n and of its first
 * two derivatives in u, and du/ds, d2u/ds2 there. */
typedef struct rbl_line_basis {
    size_t idx[5];
    double b[5], d1[5], d2[5];
    double du, ddu;
} rbl_line_basis;

typedef struct rbl_line {
    size_t knot_count; /* control points */
    int degree;      /* 3: cubic (C2); 4: quartic (C3), for the Level-2 lateral jerk */
    double spacing;  /* m */
    double *c;       /* control points */
    double *lo, *hi; /* bounds on the line's value where each control point peaks */
    /* the knot coordinate u(s) at the path's stations and its derivatives du/ds, d2u/ds2: knots at integer u,
     * denser where du/ds is larger; NULL: uniform, u = s / spacing */
    const double *u, *du, *ddu;
    /* the basis at every station of the stations the line was made for (rbl_line_basis_cache), or NULL:
     * rbl_line_eval computes it. It depends on the knots and the stations only, not on the control points */
    const rbl_line_basis *basis;
} rbl_line;

/* n, n' and n'' (m, -, 1/m; internal sign) of the line at station i of st (the stations the line was made
 * for); all three outputs required. */
void rbl_line_eval(const rbl_line *line, const rbl_path_stations *st, size_t i, double *n, double *dn, double *ddn);
/* The basis of line at each of st's stations into out (st->count entries), what rbl_line_eval computes there. */
void rbl_line_basis_cache(const rbl_line *line, const rbl_path_stations *st, rbl_line_basis *out);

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
