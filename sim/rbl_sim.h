/* sim/: loading a run (road, vehicle, path, workspace) from files and summarising laps, as the CLI's
 * commands do: the shortest way from files to a lap. */
#ifndef RBL_SIM_H
#define RBL_SIM_H

#include <stdio.h>

#include "rbl_json.h"
#include "rbl_path.h"
#include "rbl_plot.h"
#include "rbl_profile.h"
#include "rbl_road.h"
#include "rbl_vehicle.h"

#ifdef __cplusplus
extern "C" {
#endif

/* What to load; start from rbl_sim_inputs_default(). The strings are borrowed: read by rbl_sim_load, and
 * kept (as pointers, in rbl_sim_run.inputs) for the summaries. */
typedef struct rbl_sim_inputs {
    const char *road_path;    /* ribbon file */
    const char *vehicle_path; /* vehicle YAML */
    const char *path_path;    /* path file or NULL (centreline) */
    rbl_path_options path;    /* options of the path (gravity and cog_height are set from the vehicle) */
    rbl_profile_options profile; /* options of the speed profile */
    int cog_terms;            /* 1: path.cog_height from the vehicle (a motorcycle), docs/model.md §2.3 (iii) */
    int off_road;             /* a path that leaves the road at a station: RBL_SIM_OFF_ROAD_ERROR (default),
                               * _WARN (the lap, with run.off_road filled) or _ALLOW (the check command) */
    const char *const *set;   /* set_count "key=value" changes of the vehicle file (rbl_vehicle_keys.h), or NULL */
    int set_count;            /* entries of set */
} rbl_sim_inputs;

enum { RBL_SIM_OFF_ROAD_ERROR = 0, RBL_SIM_OFF_ROAD_WARN = 1, RBL_SIM_OFF_ROAD_ALLOW = 2 };

/* Stations of the path outside the ribbon's edges (n beyond a half-width). */
typedef struct rbl_sim_off_road {
    long count;        /* stations off the road */
    long first, worst; /* station indices (-1 if none) */
    double distance;   /* m, how far beyond the edge at the worst station */
} rbl_sim_off_road;

/* A loaded run: a caller-owned struct that rbl_sim_load fills and rbl_sim_free releases; it owns the four
 * objects (the profile uses the path and vehicle, the path the road). */
typedef struct rbl_sim_run {
    rbl_road *road;        /* the ribbon (owned) */
    rbl_vehicle *vehicle;  /* the compiled vehicle (owned) */
    rbl_path *path;        /* the path on the road (owned) */
    rbl_profile *profile;  /* the speed-profile workspace on that path (owned) */
    rbl_sim_inputs inputs; /* a copy of what was loaded */
    rbl_sim_off_road off_road; /* the path's stations outside the edges, found by rbl_sim_load */
    /* the station-spacing check (rbl_sim_step_check): the lap at half the spacing, for the summaries */
    struct {
        int state;         /* 0: not asked; 1: run; -1: asked, not run (reason in note) */
        double lap_time;   /* s, the lap at half the spacing */
        double step;       /* m, its station spacing */
        char note[160];
    } step_check;
} rbl_sim_run;

/* Fill *in with no files and the default path and profile options. */
void rbl_sim_inputs_default(rbl_sim_inputs *in);
/* Parse "none"/"long"/"full" into *out (s = NULL keeps *out); 0 on success, -1 for another text. */
int rbl_sim_parse_jerk(const char *s, rbl_jerk_level *out);
/* "none", "long" or "full": a static string. */
const char *rbl_sim_jerk_name(rbl_jerk_level j);
/* Load the road, the vehicle and the path (checked to lie inside the edges) and create the workspace, into
 * *run (overwritten). On failure run holds nothing (rbl_sim_free is harmless); errors name the file. */
rbl_status rbl_sim_load(const rbl_sim_inputs *in, rbl_sim_run *run, rbl_error *err);
/* The path and workspace of a run whose road, vehicle and inputs are set (rbl_sim_load's second half, for
 * callers that hold the road and vehicle already): n(s) at count points in the internal frame (count 0: the
 * centreline; dn, ddn may be NULL: a cubic spline through n), checked to lie on the road as inputs.off_road
 * says; label names the path in errors (may be NULL). On failure run->path or run->profile may be set: the
 * caller releases them. A run that holds a path and profile already (from an earlier rbl_sim_make_path with the
 * same inputs) keeps both: the new line replaces the path's in place (rbl_path_set_line) and the workspace is
 * reused, with the same checks and stations, bit for bit, as a new path. */
rbl_status rbl_sim_make_path(rbl_sim_run *run, const double *s, const double *n, const double *dn,
                             const double *ddn, size_t count, const char *label, rbl_error *err);
/* Apply "key=value" changes to a loaded vehicle definition and validate it again (file names the vehicle). */
rbl_status rbl_sim_apply_set(rbl_vehicle_def *def, const char *const *set, int count, const char *file, rbl_error *err);
/* A lap that a vehicle cannot drive: below this top speed, or slower than RBL_SIM_LAP_TIME_FACTOR times the
 * lap's length over it, the vehicle is infeasible (docs/input-ranges.md). */
#define RBL_SIM_LAP_MIN_SPEED 5.0   /* m/s */
#define RBL_SIM_LAP_TIME_FACTOR 4.0 /* a lap slower than 4 L / (5 m/s), an average under 1.25 m/s */

/* After rbl_profile_run on run's profile returned st: an infeasible vehicle (no admissible speed at a station,
 * a lap whose top speed stays under RBL_SIM_LAP_MIN_SPEED or whose time exceeds RBL_SIM_LAP_TIME_FACTOR L /
 * RBL_SIM_LAP_MIN_SPEED) becomes RBL_ERR_INFEASIBLE naming the vehicle file and the key most likely responsible
 * (the one furthest from the bundled Supersport's value in the slower direction: mass, torque, gearing, grip),
 * never a lap time. Other statuses are returned unchanged. */
rbl_status rbl_sim_check_lap(const rbl_sim_run *run, rbl_status st, rbl_error *err);

/* Destroy what run owns and zero it; safe on a zeroed run. run must not be NULL. */
void rbl_sim_free(rbl_sim_run *run);
/* The CLI's human-readable summary of a lap of run (lap time, speeds, accelerations, warnings; seconds is the
 * run time to report) to f. */
void rbl_sim_print_summary(FILE *f, const rbl_sim_run *run, const rbl_lap *lap, double seconds);

/* An OCP's speed at arc length at, linear between its n rows (s increasing), periodic on a closed road of length
 * L (between the last row and the first one a lap on); *hint holds the last row found, for a walk along the
 * lap (start it at 0). The interpolation of 'ribbonlap crosscheck' and of ribbonlap_crosscheck. */
double rbl_sim_ocp_speed_at(const double *s, const double *v, size_t n, double at, double L, int closed, size_t *hint);
/* Run the lap with run's profile options; where CVODE fails (a noisy road: too many steps between
 * stations), retry it at rtol 1e-6, then run the station grid, each time with a one-line warning on warn
 * naming cmd. *evaluator names what gave the lap ("CVODE", "CVODE (rtol 1e-6)", "station grid"). The same
 * fallback in every command, so that 'lap --path' reproduces what 'optimize' reported. */
rbl_status rbl_sim_run_lap(rbl_sim_run *run, const char *cmd, FILE *warn, const char **evaluator, rbl_error *err);
/* The station-spacing check of run's lap, into run->step_check for rbl_sim_print_summary and
 * rbl_sim_summary_json: what 'lap --path FILE --step h/2' gives with run's other options (the line read from
 * path_file, NULL for the centreline, on stations half as far apart as run's), on a run of its own. Not run on an
 * open road, or where h/2 is below the finest step the CLI takes (0.05 m); the reason goes to the note. At Level
 * 1 the lap time at 1 m stations was 0.05-0.45 % below the one at 0.25 m on optimised lines (Laguna Seca's
 * centreline 105.657 against 106.003 s), while Level 0 agreed to 1e-4: the summaries say so (a step_convergence
 * warning beyond RBL_SIM_STEP_TOL, the agreement tolerance). */
void rbl_sim_step_check(rbl_sim_run *run, const char *path_file);
#define RBL_SIM_STEP_TOL 5e-4
/* The summary's members (lap_time_s, length_m, distance_m, v_min_mps, v_max_mps, jerk_level, warnings, ...)
 * appended to a JSON object the caller opened with rbl_json_begin. */
void rbl_sim_summary_json(rbl_text *t, const rbl_sim_run *run, const rbl_lap *lap);
/* The optimiser's members of a summary (optimizer_lap_time_s, every start tried, the work done, the boundary
 * check, the stop reason, ...), appended after rbl_sim_summary_json: one list for 'ribbonlap optimize
 * --summary' and ribbonlap_optimize's result, so that the two say the same. */
struct rbl_optimize_result;
struct rbl_boundary_report;
void rbl_sim_optimize_json(rbl_text *t, const struct rbl_optimize_result *res, const struct rbl_boundary_report *br);

/* Plots of one lap into dir (created if missing), in the options' format and units: <prefix>_speed (with
 * lean, gear, engine speed and active limit), _map, _map_gear, _map_limit, _gg (with the envelope), _loads,
 * _road, _sectors, and the tables <prefix>_sectors.csv, <prefix>_corners.csv (rbl_lap_figures.h). sector_at:
 * sector boundaries along the spine (NULL: thirds). Errors: RBL_ERR_NOMEM when the figures cannot be
 * allocated, else those of rbl_lap_figures_write (the first file that fails; the ones before it stay). */
rbl_status rbl_sim_plots(const rbl_sim_run *run, const rbl_lap *lap, const char *dir, const char *prefix,
                         const rbl_plot_options *options, const double *sector_at, size_t sector_count, rbl_error *err);
/* rbl_sim_plots with rbl_plot_options_default() in the given format (km/h and g, the default page size) and
 * three equal sectors; the same errors. */
rbl_status rbl_sim_plot_lap(const rbl_sim_run *run, const rbl_lap *lap, const char *dir, rbl_plot_format format,
                            const char *prefix, rbl_error *err);
/* Create directory dir and its parents where missing (mkdir -p); RBL_ERR_IO when that fails. */
rbl_status rbl_sim_mkdir(const char *dir, rbl_error *err);

#ifdef __cplusplus
}
#endif
#endif
