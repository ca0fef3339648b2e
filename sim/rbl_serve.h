/* sim/: the interactive preview behind `ribbonlap serve`: one session (road models, a vehicle whose main
 * parameters can change, a racing line that can be moved locally, the jerk Level) and its small JSON API,
 * independent of the HTTP transport (sim/rbl_serve_http.h carries it over HTTP).
 *
 * Every change re-runs the lap on the station grid (RBL_INTEGRATOR_GRID, what the optimiser uses) and is
 * atomic: the new vehicle, path and workspace are built beside the current ones and replace them only when
 * the lap succeeds, so a rejected change leaves the session as it was. The line is kept as the knots of the
 * path spline (the path file's own, or one knot per station once it has been moved), so that the line
 * exported by GET /api/line.csv gives `ribbonlap lap --path line.csv --integrator grid` the same lap, bit
 * for bit. The optimiser runs in a worker thread with its own vehicle, path and workspaces (the roads are
 * immutable and shared); its progress is polled.
 *
 * API (all answers JSON unless stated; errors are 4xx with {"error": "...", ...}):
 *   GET  /api/state           the session: roads, vehicle parameters, Level, geometry, line, sectors
 *   GET  /api/track           the current road's stations: spine, lateral direction, half-widths
 *   GET  /api/lap             the current lap: times, sectors, channels
 *   POST /api/lap             apply a change {params, jerk, road, geometry, drag, line}, re-run, the new lap
 *                             (without the path's channels n, x, y when its line_revision did not change)
 *   POST /api/optimize        start the optimiser {init, max_iterations}
 *   GET  /api/optimize        its progress and result
 *   POST /api/optimize/load   make its result the current line
 *   GET  /api/line.csv        the current line as a path file (s_m, n_m; text/csv)
 *   GET  /, /app.js, /style.css   the page (embedded at build time) */
#ifndef RBL_SERVE_H
#define RBL_SERVE_H

#include <stddef.h>

#include "rbl_profile.h"
#include "rbl_status.h"

#define RBL_SERVE_MAX_ROADS 4

typedef struct rbl_serve_config {
    const char *road_path[RBL_SERVE_MAX_ROADS];  /* ribbon files (road models of one track); at least one */
    const char *road_label[RBL_SERVE_MAX_ROADS]; /* their names on the page; NULL: the file name */
    size_t road_count;
    const char *vehicle_path; /* vehicle YAML */
    const char *path_path;    /* initial line (path file) on the first road, or NULL: the centreline */
    rbl_jerk_level jerk;      /* initial Level (default RBL_JERK_LONG) */
    double step;              /* m, station spacing (default 1) */
    double sectors[2];        /* m of spine: the two sector boundaries; <= 0: thirds of the lap */
} rbl_serve_config;

void rbl_serve_config_default(rbl_serve_config *cfg);

typedef struct rbl_serve rbl_serve;

/* Load the roads, vehicle and line and run the first lap; the same checks and messages as `ribbonlap lap`. */
rbl_status rbl_serve_create(const rbl_serve_config *cfg, rbl_serve **out, rbl_error *err);
/* Waits for a running optimiser to finish (it cannot be interrupted), then frees everything. NULL is a no-op. */
void rbl_serve_destroy(rbl_serve *s);

/* 1 while an optimisation runs (rbl_serve_destroy then waits for it). */
int rbl_serve_optimizing(rbl_serve *s);

/* One answer: HTTP status, body and its content type. body is either an embedded file (allocated NULL) or
 * the text in allocated, which the caller frees. */
typedef struct rbl_serve_reply {
    int status;
    const char *body;
    size_t length;
    char *allocated;          /* malloc'd body to free, or NULL */
    const char *content_type; /* static string */
    const char *etag;         /* static string (quoted) for the embedded files, else NULL */
    const char *allow;        /* the methods allowed, for a 405 answer, else NULL */
} rbl_serve_reply;

/* Answer one request. method "GET", "HEAD" or "POST" (others: 405); url the path without the query; body
 * the request body (may be NULL when length is 0; need not be NUL-terminated). Never fails: bad requests
 * give 4xx answers; only an allocation failure gives 500 (with body NULL when even that failed). Not
 * thread-safe: one caller thread at a time (the optimiser worker is synchronised inside). */
void rbl_serve_handle(rbl_serve *s, const char *method, const char *url, const char *body, size_t length,
                      rbl_serve_reply *reply);

/* A JSON error answer {"error": message} with status (a helper for the transport's own rejections). */
void rbl_serve_error_reply(int status, const char *message, rbl_serve_reply *reply);

#endif
