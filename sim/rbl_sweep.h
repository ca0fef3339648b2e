/* sim/: parameter sweeps — many laps over circuits, road models, vehicles, vehicle parameters, Levels and
 * line modes (docs/sweep-spec.md).
 *
 * Definition -> compiled sweep -> per-worker workspace -> one result per case, like a single lap:
 *   rbl_sweep_def      what to run (filled from a YAML spec by rbl_sweep_def_load, or by code);
 *   rbl_sweep          the roads built or read, the vehicles loaded, every case's vehicle validated, the
 *                      cases enumerated in a fixed order; read-only once created, shared by all workers;
 *   rbl_sweep_worker   one thread's workspace (its path, profile and optimiser runs);
 *   rbl_sweep_result   one case's numbers, formatted into one CSV row by rbl_sweep_row.
 * A case's row depends on the case alone, never on the worker, the thread count or the order of the cases:
 * rows are bitwise the same however the cases are distributed (only run_time_s differs).
 *
 * Re-optimised lines (line "optimised") start from a base line per (circuit, road model, vehicle, Level),
 * the line optimised for the unmodified vehicle (rbl_sweep_bases), unless the warm start is "mincurv". */
#ifndef RBL_SWEEP_H
#define RBL_SWEEP_H

#include <stddef.h>
#include <stdint.h>

#include "rbl_json.h"
#include "rbl_profile.h"
#include "rbl_road_build.h"
#include "rbl_status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define RBL_SWEEP_MAX_CIRCUITS 64  /* circuits of one sweep */
#define RBL_SWEEP_MAX_VEHICLES 32  /* vehicle files of one sweep */
#define RBL_SWEEP_MAX_AXES 32      /* parameter axes of one sweep */
#define RBL_SWEEP_MAX_VALUES 1024  /* values of one grid axis */
#define RBL_SWEEP_MAX_SECTORS 16   /* sector boundaries of a circuit */
#define RBL_SWEEP_MAX_CASES 10000000 /* cases of one sweep */
#define RBL_SWEEP_NAME 64          /* bytes of a name, with its NUL */
#define RBL_SWEEP_PATH 1024        /* bytes of a file name, with its NUL */

/* The road model of a case: the ribbon as built (3D) or its spine seen from above (2D). */
typedef enum rbl_road_model { RBL_ROAD_3D = 0, RBL_ROAD_2D = 1 } rbl_road_model;
/* The line of a case: the circuit's fixed path, or re-optimised for the case's vehicle. */
typedef enum rbl_line_mode { RBL_LINE_FIXED = 0, RBL_LINE_OPTIMISED = 1 } rbl_line_mode;

/* How the axes make points: the full grid of their values, a Latin hypercube or uniform random samples of
 * their [from, to] intervals, or points given one by one (NaN keeps the vehicle file's value). */
typedef enum rbl_sampling {
    RBL_SAMPLING_GRID = 0, /* every combination of the axes' values */
    RBL_SAMPLING_LHS,      /* a Latin hypercube of sample_count points */
    RBL_SAMPLING_RANDOM,   /* sample_count uniform random points */
    RBL_SAMPLING_POINTS    /* the points given */
} rbl_sampling;

/* One circuit of a sweep: a ribbon file, or edge inputs built with road build's options. */
typedef struct rbl_sweep_circuit {
    char name[RBL_SWEEP_NAME];      /* its label in the table */
    char ribbon[RBL_SWEEP_PATH];    /* a ribbon file, or "" when built from edges */
    char edges[2][RBL_SWEEP_PATH];  /* one or two edge inputs of 'road build' */
    size_t edge_count;              /* edge inputs given (0 with a ribbon) */
    char dem[RBL_SWEEP_PATH];       /* DEM raster for the edges, or "" */
    int has_origin;                 /* origin_lat/lon georeference a local ENU input */
    double origin_lat, origin_lon;  /* deg */
    double width;                   /* m, constant full width for a centreline without widths (0: none) */
    rbl_road_build_options build;   /* options of the road build (flat is set per road model) */
    char path[RBL_SWEEP_PATH];      /* the fixed line (path file), or "" for the centreline */
    double sectors[RBL_SWEEP_MAX_SECTORS]; /* m along the spine, increasing; none: three equal sectors */
    size_t sector_count;            /* entries of sectors */
} rbl_sweep_circuit;

/* One vehicle file of a sweep. */
typedef struct rbl_sweep_vehicle {
    char name[RBL_SWEEP_NAME];      /* its label in the table */
    char file[RBL_SWEEP_PATH];      /* the vehicle YAML file */
} rbl_sweep_vehicle;

/* One parameter axis: a vehicle value by its key path, with grid values or an interval to sample. */
typedef struct rbl_sweep_axis {
    char key[48];          /* vehicle key path (rbl_vehicle_keys.h) */
    size_t value_count;    /* grid values */
    double values[RBL_SWEEP_MAX_VALUES]; /* the grid values, in the key's unit */
    double from, to;       /* the interval of lhs / random sampling */
} rbl_sweep_axis;

/* What a sweep runs (plain data; rbl_sweep_def_init gives the defaults, rbl_sweep_def_free releases points). */
typedef struct rbl_sweep_def {
    char name[RBL_SWEEP_NAME];     /* the sweep's name */
    size_t circuit_count;          /* entries of circuits */
    size_t vehicle_count;          /* entries of vehicles */
    size_t axis_count;             /* entries of axes */
    rbl_sweep_circuit circuits[RBL_SWEEP_MAX_CIRCUITS]; /* the circuits */
    rbl_sweep_vehicle vehicles[RBL_SWEEP_MAX_VEHICLES]; /* the vehicles */
    rbl_sweep_axis axes[RBL_SWEEP_MAX_AXES];            /* the parameter axes */
    rbl_sampling sampling;         /* how the axes make points */
    size_t sample_count;           /* points of lhs / random sampling */
    uint64_t seed;                 /* seed of lhs / random sampling */
    double *points;        /* RBL_SAMPLING_POINTS: point_count x axis_count, owned (free with rbl_sweep_def_free) */
    size_t point_count;            /* rows of points */
    size_t level_count;            /* entries of levels */
    size_t model_count;            /* entries of models */
    size_t line_count;             /* entries of lines */
    rbl_jerk_level levels[3];      /* the jerk Levels to run */
    rbl_road_model models[2];      /* the road models to run */
    rbl_line_mode lines[2];        /* the line modes to run */
    rbl_integrator integrator; /* grid (default) or cvode */
    double step;               /* m, station spacing (default 1) */
    /* the re-optimised line */
    int warm_start_mincurv;    /* 0 (default): from the base line; 1: from the minimum-curvature line */
    int max_iterations;        /* default 200 */
    double tolerance;          /* default 1e-5 */
    double knot_spacing;       /* m, default 12 */
    double margin;             /* m, < 0: the vehicle's (default) */
} rbl_sweep_def;

/* Defaults: no circuits or vehicles, grid sampling, Level 0, 3D, fixed line, grid integrator, 1 m. */
void rbl_sweep_def_init(rbl_sweep_def *def);
/* Free what def owns (its points) and clear them; def may be NULL. */
void rbl_sweep_def_free(rbl_sweep_def *def);

/* Read a YAML sweep spec (docs/sweep-spec.md) into *def (initialised here); relative file names are taken
 * relative to the spec's folder. Errors name the spec, the key and the value. */
rbl_status rbl_sweep_def_load(const char *spec, rbl_sweep_def *def, rbl_error *err);

/* A compiled sweep (opaque): roads, vehicles and cases; read-only once created except for its base lines. */
typedef struct rbl_sweep rbl_sweep;

/* Check def, make the points, read or build every (circuit, road model) road, load the vehicles, and
 * validate the vehicle of every case. label names def in messages (the spec file; may be NULL). */
rbl_status rbl_sweep_create(const rbl_sweep_def *def, const char *label, rbl_sweep **out, rbl_error *err);
/* Destroy sw (may be NULL); no worker may still use it. */
void rbl_sweep_destroy(rbl_sweep *sw);

/* The definition sw was created from (a copy owned by sw). */
const rbl_sweep_def *rbl_sweep_get_def(const rbl_sweep *sw);
/* The number of cases. */
size_t rbl_sweep_case_count(const rbl_sweep *sw);
/* A hash of everything a row depends on: the cases and the contents of every input file. */
uint64_t rbl_sweep_hash(const rbl_sweep *sw);

/* The coordinates of case id (0 <= id < case count); the point is an index into the points. */
typedef struct rbl_sweep_case {
    size_t circuit; /* index into the definition's circuits */
    size_t model;   /* index into models */
    size_t vehicle; /* index into vehicles */
    size_t level;   /* index into levels */
    size_t line;    /* index into lines */
    size_t point;   /* index of the parameter point */
} rbl_sweep_case;
/* The coordinates of case id into *c. */
void rbl_sweep_case_get(const rbl_sweep *sw, size_t id, rbl_sweep_case *c);
/* The value of axis a at case id (the vehicle file's value where the point keeps it). */
double rbl_sweep_case_value(const rbl_sweep *sw, size_t id, size_t axis);

/* ---- base lines of the re-optimised cases ---- */

/* The number of base lines (one per circuit, road model, vehicle and Level with a re-optimised line). */
size_t rbl_sweep_base_count(const rbl_sweep *sw);
/* The base line case id starts from, or SIZE_MAX when it needs none. */
size_t rbl_sweep_case_base(const rbl_sweep *sw, size_t id);
/* Optimise base line k for the unmodified vehicle. Distinct k may run concurrently. */
rbl_status rbl_sweep_base_compute(rbl_sweep *sw, size_t k, rbl_error *err);
/* The stations of base line k (its offsets n, internal sign, one per station of the road's path), for
 * handing computed lines between processes: rbl_sweep_base_set installs one computed elsewhere. */
size_t rbl_sweep_base_station_count(const rbl_sweep *sw, size_t k);
/* The offsets of base line k (owned by sw), or NULL until computed or set. */
const double *rbl_sweep_base_line(const rbl_sweep *sw, size_t k);
/* Install base line k from n (its station count of values, copied). */
rbl_status rbl_sweep_base_set(rbl_sweep *sw, size_t k, const double *n, rbl_error *err);

/* ---- running cases ---- */

/* One case's numbers. */
typedef struct rbl_sweep_result {
    size_t id;                  /* the case */
    rbl_status status;          /* RBL_OK, or why the case has no lap (message) */
    char message[256];          /* why there is no lap, or "" */
    double lap_time;            /* s */
    size_t sector_count;        /* entries of sectors */
    double sectors[RBL_SWEEP_MAX_SECTORS + 1]; /* s, the sector times */
    double v_min, v_max;        /* m/s */
    long warnings[RBL_WARN_COUNT]; /* the lap's warning counts (rbl_warning) */
    int iterations;             /* optimiser iterations (optimised line), else 0 */
    double seconds;             /* run time of the case */
} rbl_sweep_result;

/* One thread's workspace (opaque). */
typedef struct rbl_sweep_worker rbl_sweep_worker;

/* A workspace for one thread; lines_dir (may be NULL) receives every optimised line as case_<id>.csv (s_m,
 * n_m with 17 digits: 'lap --path' on it gives the row's lap time) and its lap as case_<id>_channels.csv.
 * NULL when out of memory. */
rbl_sweep_worker *rbl_sweep_worker_create(const rbl_sweep *sw, const char *lines_dir);
/* Destroy w (may be NULL). */
void rbl_sweep_worker_destroy(rbl_sweep_worker *w);

/* Run case id. A case that has no lap (an infeasible vehicle, a failed optimisation) is a result with a
 * status and message, not an error; the return value is an error only when the run itself failed (out of
 * memory, a line that cannot be written). */
rbl_status rbl_sweep_case_run(rbl_sweep_worker *w, size_t id, rbl_sweep_result *res, rbl_error *err);

/* The CSV header and one case's row (no newline). Columns: docs/sweep-spec.md. */
/* The CSV header of sw's table, appended to t. */
void rbl_sweep_header(const rbl_sweep *sw, rbl_text *t);
/* Case res's row, appended to t. */
void rbl_sweep_row(const rbl_sweep *sw, const rbl_sweep_result *res, rbl_text *t);

/* ---- many cases on many threads (rbl_sweep_run.c) ---- */

/* The pending cases, handed out in order to the workers (and, through a hook, to other processes). */
typedef struct rbl_sweep_queue rbl_sweep_queue;

/* Take up to max case ids into ids[]; 0 when none are left or the run is stopping. Thread-safe. */
size_t rbl_sweep_queue_take(rbl_sweep_queue *q, size_t max, size_t *ids);
/* The case ids not yet taken. Thread-safe. */
size_t rbl_sweep_queue_left(rbl_sweep_queue *q);

/* Callbacks of a run, all called on the thread that called rbl_sweep_run. */
typedef struct rbl_sweep_hooks {
    /* a finished row (id, the formatted line without newline) */
    void (*row)(void *ctx, size_t id, const char *line);
    /* called every poll_interval seconds: 1 while work handed out elsewhere is outstanding, 0 when none
     * is, -1 to stop (workers finish their current case) */
    int (*poll)(void *ctx, rbl_sweep_queue *queue);
    void *ctx;                  /* passed to row and poll (borrowed) */
    double poll_interval;       /* s (default 0.05 when <= 0) */
} rbl_sweep_hooks;

/* Run the cases ids[count] on jobs threads (>= 1; 0: one per core) and hand each row to hooks->row.
 * Base lines the cases need must be computed or set first. lines_dir as for rbl_sweep_worker_create. */
rbl_status rbl_sweep_run(const rbl_sweep *sw, const size_t *ids, size_t count, int jobs, const char *lines_dir,
                         const rbl_sweep_hooks *hooks, rbl_error *err);

/* Compute the base lines bases[count] on jobs threads. */
rbl_status rbl_sweep_bases(rbl_sweep *sw, const size_t *bases, size_t count, int jobs, rbl_error *err);

/* The cores this process may run on (at least 1). */
int rbl_sweep_cores(void);

#ifdef __cplusplus
}
#endif
#endif
