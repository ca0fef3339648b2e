/* profile/: the quasi-steady-state speed profile on a fixed path (MODEL.md §5.1-5.5).
 *
 * Level 0: no jerk limits (classic forward/backward apex passes, §5.4). Level 1: longitudinal jerk
 * J_xd <= dA/ds <= J_xa, lateral jerk as a speed cap V_jy. Level 2: the lateral-jerk coupling as a
 * state-dependent bound on A (§5.1).
 *
 * Two integrators for the forward and backward curves:
 *  - RBL_INTEGRATOR_CVODE (default): SUNDIALS CVODE (Adams, rtol 1e-8). Level 0 on u = V^2 with a root
 *    function for the speed-limit crossings; Levels 1-2 on (u, A) in two modes (jerk ramp, riding the
 *    envelope) with root functions for every switch (the acceleration reaches the envelope, the envelope
 *    rises faster than the jerk allows, the curve reaches V_lim); CVodeReInit at every event and apex
 *    restart;
 *  - RBL_INTEGRATOR_GRID: a second-order predictor-corrector station to station (the fast path, which the
 *    optimiser uses), A carried as a state at Levels 1-2;
 *  - RBL_INTEGRATOR_EXPLICIT: Level 0 only, the first-order explicit scheme of TUM's trajectory_planning_helpers
 *    (u_j = u_i + 2 ds lambda_i A(u_i)), to reproduce results computed that way; its error is first order in
 *    the station step (on TUM's Berlin line at 2 m: +0.5 % against the exact integration).
 * Both merge the curves the same way; at Levels 1-2 the braking onset is a one-dimensional shooting
 * problem on the station grid.
 *
 * A workspace (rbl_profile) is created once for a path and vehicle; rbl_profile_run allocates nothing. */
#ifndef RBL_PROFILE_H
#define RBL_PROFILE_H

#include <stddef.h>

#include "rbl_path.h"
#include "rbl_status.h"
#include "rbl_vehicle.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum rbl_jerk_level { RBL_JERK_NONE = 0, RBL_JERK_LONG = 1, RBL_JERK_FULL = 2 } rbl_jerk_level;
typedef enum rbl_integrator {
    RBL_INTEGRATOR_CVODE = 0,
    RBL_INTEGRATOR_GRID = 1,
    RBL_INTEGRATOR_EXPLICIT = 2 /* Level 0: explicit first-order steps in V^2 with the bound at the step's start,
                                 * like TUM's calc_vel_profile, for like-for-like comparisons with it */
} rbl_integrator;

typedef struct rbl_profile_options {
    rbl_jerk_level jerk;
    rbl_integrator integrator; /* default CVODE */
    double v_start;   /* m/s: initial speed of a standing start or open road; < 0: flying lap (periodic) */
    double v_cap;     /* m/s, global speed cap for the passes (default 150) */
    double rtol;      /* CVODE relative tolerance (default 1e-8) */
    int lateral_cap;  /* 1: the Level-1 lateral-jerk speed cap V_jy at Level 0 too (the optimiser's gradient
                       * surrogate for the jerk Levels; default 0) */
    int channels;     /* 1 (default): every channel of rbl_lap; 0: speed, time and lap time only (an optimiser's
                       * objective), no warnings from the channels */
} rbl_profile_options;

rbl_profile_options rbl_profile_options_default(void);

/* Counted warnings (MODEL.md §7 items 9-11), with the first station where they happened. */
typedef enum rbl_warning {
    RBL_WARN_CONTACT = 0,  /* V_lim capped by contact loss (g~ -> g~_min) */
    RBL_WARN_SPEED_CAP,    /* V_lim at the global cap */
    RBL_WARN_TABLE_CLAMP,  /* an imported table queried outside its grid */
    RBL_WARN_JERK,         /* dA/ds outside [J_xd, J_xa] (or, at Level 2, |d ay/ds| > J_y): a bound moved faster than
                              the jerk allows and the physical bound wins (item 11) */
    RBL_WARN_BANKING,      /* extreme banking: a limit's right-hand side negative at u = 0 */
    RBL_WARN_ONSET,        /* a braking onset with no bracket (very short segment) */
    RBL_WARN_COUNT
} rbl_warning;

const char *rbl_warning_name(rbl_warning w);

/* Per-station results (arrays of the path's station count, owned by the workspace). Signs are internal
 * (z down, y and n to the right); the channel writer converts to file signs. */
typedef struct rbl_lap {
    size_t count;
    double lap_time;        /* s */
    double distance;        /* m, elapsed distance along the path (one lap) */
    double v_min, v_max;    /* m/s */
    double *v, *v_lim;      /* m/s */
    double *ax;             /* m/s^2, A = V dV/dt along the path */
    double *ay;             /* m/s^2, V^2 kappa_g */
    double *ax_tilde, *ay_tilde, *g_tilde; /* apparent accelerations (§3.1) */
    double *t;              /* s, time at the station */
    double *n_front, *n_rear; /* N */
    double *lean;           /* rad, phi~ = atan(ay~/g~) */
    double *gear, *rpm;
    double *jerk_x, *jerk_y; /* dA/ds, d(ay)/ds: 1/s^2 */
    int *limit;             /* rbl_limit active at the station */
    int *violation;         /* 1 where a jerk limit is exceeded because a physical bound fell faster (logged) */
    long warning_count[RBL_WARN_COUNT];
    long warning_first[RBL_WARN_COUNT]; /* station index, -1 if none */
    long cvode_steps, cvode_rhs, cvode_roots; /* statistics of the last run (CVODE integrator) */
    long apex_count;
} rbl_lap;

typedef struct rbl_profile rbl_profile;

/* Workspace for a path (its station count) and vehicle; both must outlive it. NULL when out of memory. */
rbl_profile *rbl_profile_create(const rbl_path *path, const rbl_vehicle *vehicle, const rbl_profile_options *options);
void rbl_profile_destroy(rbl_profile *prof);
void rbl_profile_set_options(rbl_profile *prof, const rbl_profile_options *options);

/* Run one lap on the path's current offsets. Errors: an infeasible vehicle (V_lim = 0 somewhere), a
 * solver failure. */
rbl_status rbl_profile_run(rbl_profile *prof, rbl_error *err);

const rbl_lap *rbl_profile_lap(const rbl_profile *prof);

/* The lap time after stations [first, first + count) of the path changed since the last full run, without
 * re-running the whole lap (Level 0, grid integrator, closed paths; NAN otherwise). The stored run is
 * kept, so many local changes can be evaluated against it (the optimiser's finite differences). The lap
 * time is the same as a full run's, up to round-off. */
double rbl_profile_local_time(rbl_profile *prof, size_t first, size_t count);

/* The gradient of the last run's lap time with respect to n, n', n'' at every station (arrays of the
 * station count): the adjoint of the station-grid passes, exact along the branches the run took (where a
 * curve restarts on V_lim, which curve governs), with the envelope's local partials by central
 * differences. Needs the last run to be Level 0 on the grid (lateral_cap allowed) on a closed path without
 * the CoG-height terms; RBL_ERR_USAGE otherwise. Uses the workspace's scratch; the stored run is kept. */
rbl_status rbl_profile_gradient(rbl_profile *prof, double *g_n, double *g_dn, double *g_ddn, rbl_error *err);

/* The output channel dictionary: name (with unit suffix), unit, sign, meaning. Generates the CSV header. */
typedef struct rbl_channel_info {
    const char *name, *unit, *sign, *meaning;
} rbl_channel_info;

size_t rbl_channel_count(void);
const rbl_channel_info *rbl_channel(size_t k);

/* Write all channels at every station to path (atomic CSV, file signs of MODEL.md §0.5). */
rbl_status rbl_lap_write_channels(const rbl_lap *lap, const rbl_path *path, const char *file, rbl_error *err);

#ifdef __cplusplus
}
#endif
#endif
