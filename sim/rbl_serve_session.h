/* sim/: the preview session's state and operations, shared by rbl_serve.c (state, laps, answers) and
 * rbl_serve_api.c (requests and routing). Private to the server. */
#ifndef RBL_SERVE_SESSION_H
#define RBL_SERVE_SESSION_H

#include "rbl_optimize.h"
#include "rbl_path.h"
#include "rbl_profile.h"
#include "rbl_road.h"
#include "rbl_serve.h"
#include "rbl_serve_buf.h"
#include "rbl_serve_worker.h"
#include "rbl_vehicle.h"

/* A line as the knots of the path spline (internal sign, n > 0 right); count 0: the centreline. */
typedef struct rbl_serve_line {
    double *s, *n;
    size_t count;
} rbl_serve_line;

typedef struct rbl_serve_road {
    rbl_road *road;
    char label[128];
    char file[512];
} rbl_serve_road;

struct rbl_serve {
    rbl_serve_road roads[RBL_SERVE_MAX_ROADS];
    size_t road_count;
    char vehicle_file[512];
    rbl_vehicle_def file_def; /* as loaded (owns an imported table) */
    int have_file_def;
    rbl_vehicle_def def; /* the current one: file_def with parameters changed (shares its table) */
    rbl_path_options path_options;
    rbl_profile_options profile_options; /* grid integrator; jerk is the current Level */
    double sector_fraction[2];           /* sector boundaries as fractions of the lap */
    rbl_serve_line initial;              /* the line at start, on the first road */
    char initial_source[96];
    /* the current state and lap */
    size_t road;
    int geometry;
    rbl_serve_line line;
    char line_source[96];
    rbl_vehicle *vehicle;
    rbl_path *path;
    rbl_profile *profile;
    long revision;       /* +1 per accepted change */
    long track_revision; /* +1 per change of road or geometry (the stations change) */
    long line_revision;  /* +1 per change of the path (line, road, geometry): its x, y, n change */
    double lap_seconds;  /* the last change's build + run time, s */
    rbl_worker worker;
};

/* A change to apply at once: a copy of the current settings, edited. */
typedef struct rbl_change {
    rbl_vehicle_def def;
    int def_changed;
    size_t road;
    int geometry;
    rbl_jerk_level jerk;
    rbl_serve_line line; /* owned; used when line_changed */
    int line_changed;
    char line_source[96];
} rbl_change;

void rbl_change_init(const rbl_serve *s, rbl_change *c);
void rbl_change_free(rbl_change *c);
/* Build and run the lap of the change; replace the current one only on success. */
rbl_status rbl_serve_apply(rbl_serve *s, rbl_change *c, rbl_error *err);
/* c->line = the current line moved to n_left (m, left +) at spine s0 by a bump of half-width width (m). */
rbl_status rbl_serve_drag(const rbl_serve *s, double s0, double n_left, double width, rbl_change *c, rbl_error *err);
/* The line of stations `from` carried to road (by spine fraction), one knot per station, kept inside the edges. */
rbl_status rbl_serve_map_line(const rbl_serve *s, const rbl_path_stations *from, size_t road, rbl_serve_line *out,
                              rbl_error *err);
double rbl_serve_margin(const rbl_serve *s);
/* A path on road for line (NULL or no knots: the centreline) with the session's options. */
rbl_status rbl_serve_make_path(const rbl_serve *s, size_t road, int geometry, const rbl_serve_line *line,
                               rbl_path **out, rbl_error *err);
/* c->line = the centreline (centre = 1) or the start line, on the current road. */
rbl_status rbl_serve_reset_line(const rbl_serve *s, int centre, rbl_change *c, rbl_error *err);
/* Start the optimiser on the current road, vehicle, Level and line: 0, -1 (one is running), -2 (failed; err). */
int rbl_serve_optimize_start(rbl_serve *s, rbl_init init, int max_iterations, rbl_error *err);
/* c = the finished optimisation's line on its road (then apply c); an error when there is none. */
rbl_status rbl_serve_optimize_load(rbl_serve *s, rbl_change *c, rbl_error *err);

void rbl_line_free(rbl_serve_line *l);
rbl_status rbl_line_alloc(rbl_serve_line *l, size_t count, rbl_error *err);

void rbl_serve_state_json(rbl_serve *s, rbl_sbuf *b);
void rbl_serve_track_json(rbl_serve *s, rbl_sbuf *b);
/* The lap; with_path 0 leaves out the path's own channels (x, y, n), which only change with line_revision. */
void rbl_serve_lap_json(rbl_serve *s, rbl_sbuf *b, int with_path);
void rbl_serve_line_csv(rbl_serve *s, rbl_sbuf *b);

#endif
