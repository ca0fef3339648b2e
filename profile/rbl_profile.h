/* profile/: the quasi-steady-state speed profile on a fixed path (docs/model.md §5.1-5.5).
 *
 * Level 0: no jerk limits (classic forward/backward apex passes, §5.4). Level 1: longitudinal jerk
 * J_xd <= dA/ds <= J_xa, lateral jerk as a speed cap V_jy. Level 2: the lateral-jerk coupling as a
 * state-dependent bound on A (§5.1).
 *
 * Two integrators for the forward and backward curves:
 *  - RBL_INTEGRATOR_CVODE (default): SUNDIALS CVODE (Adams, rtol 1e-7). Level 0 on u = V^2 (coefficients
 *    interpolated C1 between stations, no stop at them) with a root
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

/* The jerk Level of docs/model.md §5.1 (the CLI's --jerk none|long|full). */
typedef enum rbl_jerk_level {
    RBL_JERK_NONE = 0, /* Level 0: no jerk limits (classic QSS) */
    RBL_JERK_LONG = 1, /* Level 1: longitudinal jerk; the lateral jerk as the speed cap V_jy */
    RBL_JERK_FULL = 2  /* Level 2: the lateral-jerk coupling as a state-dependent bound on A as well */
} rbl_jerk_level;
/* How the forward and backward curves are integrated (see the file's comment). */
typedef enum rbl_integrator {
    RBL_INTEGRATOR_CVODE = 0, /* SUNDIALS CVODE with root-found events (default) */
    RBL_INTEGRATOR_GRID = 1,  /* the station-grid predictor-corrector (the optimiser's) */
    RBL_INTEGRATOR_EXPLICIT = 2 /* Level 0: explicit first-order steps in V^2 with the bound at the step's start,
                                 * like TUM's calc_vel_profile, for like-for-like comparisons with it */
} rbl_integrator;

/* Options of a speed profile; start from rbl_profile_options_default(). */
typedef struct rbl_profile_options {
    rbl_jerk_level jerk;       /* the Level (default RBL_JERK_NONE) */
    rbl_integrator integrator; /* default CVODE */
    double v_start;   /* m/s: initial speed of a standing start or open road; < 0: flying lap (periodic) */
    double v_cap;     /* m/s, global speed cap for the passes (default 150) */
    double rtol;      /* CVODE relative tolerance (default 1e-7; docs/model.md §5.6 asks 1e-8: verified against the
                       * independent Level-0 reference, 1.0e-7 at 1e-7 and 1.9e-7 at 1e-8, 2.2x the steps) */
    int lateral_cap;  /* 1: the Level-1 lateral-jerk speed cap V_jy at Level 0 too (the optimiser's gradient
                       * surrogate for the jerk Levels; default 0) */
    int channels;     /* 1 (default): every channel of rbl_lap; 0: speed, time and lap time only (an optimiser's
                       * objective), no warnings from the channels */
    double low_load;  /* m/s^2: stations where the lap's g~ falls below this are counted as RBL_WARN_LOW_LOAD
                       * (default 0.3 g = 2.943 m/s^2; the envelope itself is empty below 0.05 g) */
} rbl_profile_options;

/* Level 0, CVODE at rtol 1e-8, a flying lap, cap 150 m/s, all channels. */
rbl_profile_options rbl_profile_options_default(void);

/* Counted warnings (docs/model.md §7 items 9-11): how many stations, the first (lowest s) and the worst one, with
 * the value there (rbl_warning_unit names its unit). Each counts one thing, named by rbl_warning_name: */
typedef enum rbl_warning {
    RBL_WARN_CONTACT = 0,  /* "contact_cap": V_lim set by the contact cap (the speed at which g~ falls to g~_min =
                              0.05 g over a crest); worst = the lowest such V_lim, m/s. The lap's own load is
                              RBL_WARN_LOW_LOAD */
    RBL_WARN_SPEED_CAP,    /* "speed_cap": the speed at the global cap (options.v_cap); worst = the highest, m/s */
    RBL_WARN_TABLE_CLAMP,  /* "table_clamped": an imported table queried outside its grid; worst = the fastest such
                              station, m/s */
    RBL_WARN_JERK,         /* "jerk_violation": dA/ds outside [J_xd, J_xa] by more than 5 % (or, at Level 2,
                              |d ay/ds| > J_y): a bound moved faster than the jerk allows and the physical bound wins
                              (item 11); worst = the largest ratio of the jerk to its limit, - */
    RBL_WARN_BANKING,      /* "extreme_banking": reserved (a limit's right-hand side negative at u = 0); not raised */
    RBL_WARN_ONSET,        /* "onset_unbracketed": a braking onset with no bracket (very short segment) */
    RBL_WARN_LOW_LOAD,     /* "low_load": the lap's g~ below options.low_load (the front wheel close to leaving the
                              road, e.g. a crest at speed); worst = the minimum g~, m/s^2 */
    RBL_WARN_COUNT         /* the number of warnings (not a warning) */
} rbl_warning;

/* Printable name of a warning ("contact_loss", "jerk_violation", ...), as the summaries write it: a static
 * string, never NULL; "unknown" out of range. */
const char *rbl_warning_name(rbl_warning w);
/* the unit of rbl_lap.warning_value[w] ("m/s", "m/s^2", "-"; "" where the warning has no value) */
const char *rbl_warning_unit(rbl_warning w);

/* Per-station results (arrays of the path's station count, owned by the workspace: valid until it is
 * destroyed, rewritten by its next rbl_profile_run). Signs are internal (z down, y and n to the right);
 * the channel writer converts to file signs. */
typedef struct rbl_lap {
    size_t count;           /* stations (the path's station count) */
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
    double *gear, *rpm;     /* gear number giving the engine force (0: none) and engine rpm in it (motorcycle) */
    double *jerk_x, *jerk_y; /* dA/ds, d(ay)/ds: 1/s^2 */
    int *limit;             /* rbl_limit active at the station */
    int *violation;         /* 1 where a jerk limit is exceeded because a physical bound fell faster (logged) */
    long warning_count[RBL_WARN_COUNT]; /* stations (each counted once) */
    long warning_first[RBL_WARN_COUNT]; /* the lowest station index, -1 if none */
    long warning_worst[RBL_WARN_COUNT]; /* the station of the worst case, -1 if none */
    double warning_value[RBL_WARN_COUNT]; /* the value there (rbl_warning_unit), NAN if none */
    long cvode_steps, cvode_rhs, cvode_roots; /* statistics of the last run (CVODE integrator) */
    long apex_count;        /* strict local minima of V_lim below the cap (for the report) */
} rbl_lap;

/* A speed-profile workspace (opaque): all the memory of a lap, allocated once, so that rbl_profile_run
 * allocates nothing. Made by rbl_profile_create, released by rbl_profile_destroy. It keeps pointers to its
 * path and vehicle. One thread at a time; several workspaces (each on its own path) may run in parallel on
 * one road and vehicle. */
typedef struct rbl_profile rbl_profile;

/* Workspace for a path (its station count) and vehicle; both must outlive it. options may be NULL (the
 * defaults; copied). Returns the new workspace, which the caller destroys, or NULL when out of memory. */
rbl_profile *rbl_profile_create(const rbl_path *path, const rbl_vehicle *vehicle, const rbl_profile_options *options);
/* Free a workspace; prof may be NULL. Its lap arrays become invalid. */
void rbl_profile_destroy(rbl_profile *prof);
/* Replace the options (copied) for the next run. */
void rbl_profile_set_options(rbl_profile *prof, const rbl_profile_options *options);
/* Reuse the workspace with another compiled vehicle (prof and vehicle non-NULL, any kind; the workspace keeps
 * the pointer: the vehicle must stay valid for every run and query on the workspace until another one is set).
 * Allocates nothing: a sweep over vehicle parameters keeps one
 * workspace per path instead of creating one (about 1.6 MB for a 5 km lap at 1 m) per case. The next run is
 * bitwise the same as a fresh workspace's on that vehicle; the stored run of rbl_profile_local_time and
 * rbl_profile_gradient is dropped (they need a new full run). The path is kept: a path built for another
 * vehicle's gravity or CoG height (rbl_path_options) stays as it was built. */
void rbl_profile_set_vehicle(rbl_profile *prof, const rbl_vehicle *vehicle);

/* Run one lap on the path's current offsets. Errors: an infeasible vehicle (V_lim = 0 somewhere:
 * RBL_ERR_INFEASIBLE, naming the station), the explicit integrator above Level 0 (RBL_ERR_USAGE), a solver
 * failure (RBL_ERR_NUMERIC). The result is in rbl_profile_lap. */
rbl_status rbl_profile_run(rbl_profile *prof, rbl_error *err);

/* The result of the last run, owned by the workspace (undefined before the first successful run). */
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
    const char *name, *unit, *sign, *meaning; /* static strings: the CSV column, its unit, what positive means
                                               * ("" when unsigned), a one-line description */
} rbl_channel_info;

/* The number of channels (columns of rbl_lap_write_channels). */
size_t rbl_channel_count(void);
/* Channel k (k < rbl_channel_count()), a static entry; NULL out of range. */
const rbl_channel_info *rbl_channel(size_t k);

/* The values of every channel (rbl_channel_count of them, in the dictionary's order and the file signs of
 * MODEL.md §0.5) at station i of lap (from a profile on path) into row: one row of rbl_lap_write_channels. */
void rbl_lap_channel_row(const rbl_lap *lap, const rbl_path *path, size_t i, double *row);

/* Write all channels of lap (from a profile on path) at every station to file (atomic CSV, file signs of
 * docs/model.md §0.5; docs/channels.md lists the columns). RBL_ERR_IO when file cannot be written. */
rbl_status rbl_lap_write_channels(const rbl_lap *lap, const rbl_path *path, const char *file, rbl_error *err);
/* Put path at its line as the channel file gives it back: s, n, n' and n'' at the written digits
 * (rbl_csv_as_written), rebuilt as a reader of that file rebuilds it (rbl_path_set_hermite), so that a lap on
 * path next gives, bit for bit, what a lap on the written line gives (the line itself differs from it at the
 * 9th digit, which can move a marginal station in or out of a warning, or a CVODE event). RBL_ERR_NOMEM. */
rbl_status rbl_path_round_to_channels(rbl_path *path, rbl_error *err);

#ifdef __cplusplus
}
#endif
#endif
