/* sim/: whether a log lies where it is compared, and putting it there.
 *
 * A corridor is a closed reference line in plan (ENU metres, every metre) with a half-width on each side: the
 * ribbon's spine and its edges, or, without a ribbon, the first log's trace with a fixed half-width. A log lies
 * on a corridor when at least RBL_FIT_INSIDE of its samples are within the half-width plus a tolerance, it runs
 * forward along it, its speed agrees with the distance between its positions, and no stretch of the lap longer
 * than RBL_FIT_GAP of it lacks samples; rbl_fit_accept turns a failed check into one error line naming the log,
 * the fraction inside and the distance found. Logs in their own frame (FastF1's, or x/y in an unknown frame)
 * can be put onto a corridor by a rigid motion (rbl_log_register: rotation and translation, no scale, no
 * mirror). A session log (several laps) is cut to one lap between two crossings of the line (rbl_log_pick_lap). */
#ifndef RBL_TELEMETRY_CHECK_H
#define RBL_TELEMETRY_CHECK_H

#include <stddef.h>

#include "rbl_road.h"
#include "rbl_telemetry.h"

#ifdef __cplusplus
extern "C" {
#endif

#define RBL_FIT_INSIDE 0.9 /* fraction of the samples inside the corridor */
#define RBL_FIT_GAP 0.1    /* largest fraction of the lap without a sample */
#define RBL_TRACE_HALF_WIDTH 12.0 /* m, half-width of a corridor around a log's trace (no ribbon) */

/* A corridor: count points of a closed line with its half-widths, in arrays that the struct owns (filled by
 * rbl_corridor_from_road or rbl_corridor_from_ref, released by rbl_corridor_free). */
typedef struct rbl_corridor {
    size_t count;            /* points in each array below */
    double *x, *y, *s;       /* m, ENU, one point per metre (closed: the last joins the first) */
    double *w_left, *w_right; /* m, half-widths (>= 0) */
    double length;           /* m */
    int from_road;           /* 1: a ribbon's spine and edges, 0: a trace with a fixed half-width */
} rbl_corridor;

/* A ribbon's corridor into *c (overwritten): its spine in the ribbon's ENU frame at ceil(L) points evenly
 * spaced over the lap length L (about 1 m apart, s from 0), and the edges' distances w_left, w_right. The road
 * must be closed: an open one is an RBL_ERR_GEOMETRY error; RBL_ERR_NOMEM when the arrays cannot be
 * allocated. On failure *c holds nothing. Free with rbl_corridor_free. */
rbl_status rbl_corridor_from_road(const rbl_road *road, rbl_corridor *c, rbl_error *err);
/* A trace's corridor: the reference polyline (copied) with half_width (m, >= 0) on both sides. Fewer than 4
 * points is an RBL_ERR_GEOMETRY error, a failed allocation RBL_ERR_NOMEM; on failure *c holds nothing. */
rbl_status rbl_corridor_from_ref(const rbl_track_ref *ref, double half_width, rbl_corridor *c, rbl_error *err);
/* Free the corridor's arrays and zero it; harmless on a zeroed corridor and after a failed call. */
void rbl_corridor_free(rbl_corridor *c);

/* Where (x, y) lies: s along the corridor, n (left +), and how far beyond the edge on that side (<= 0 inside).
 * hint: the index of the previous answer for a local search, or -1 for a global one. Returns the index. */
long rbl_corridor_locate(const rbl_corridor *c, double x, double y, long hint, double *s, double *n, double *outside);

/* The plan curvature of the corridor's line (1/m, left +) at its points, smoothed over 10 m; kappa has count
 * entries. */
void rbl_corridor_curvature(const rbl_corridor *c, double *kappa);

/* What rbl_log_fit found about a log on a corridor; rbl_fit_accept judges it. */
typedef struct rbl_fit_report {
    size_t samples;         /* samples of the log checked (its count) */
    double inside;          /* fraction of the samples within the corridor + tolerance */
    double median_outside;  /* m, median distance beyond the edges (0 for a sample inside) */
    double median_offset;   /* m, median distance from the corridor's line */
    double max_outside;     /* m, the largest, at time t_max */
    double t_max;           /* s, log time of the sample farthest beyond the edges */
    double forward;         /* fraction of the steps between samples that move forward along s */
    double largest_gap;     /* fraction of the lap between two consecutive samples, the largest */
    double speed_ratio;     /* integral of the logged speed over the distance between positions */
    double s_first;         /* m, s of the first sample */
    int on_road;            /* 1: checked against a ribbon's edges, 0: against a trace's corridor */
    double half_width;      /* m, the trace corridor's half-width */
} rbl_fit_report;

/* Check log against c, with tolerance (m) added to the half-widths; *report is overwritten. s (NULL, or an
 * array of the log's count) receives every sample's s along c. A log without positions or with fewer than 4
 * is an RBL_ERR_VALUE error naming the log, a failed allocation RBL_ERR_NOMEM; a log off the corridor is not an
 * error here (rbl_fit_accept decides). */
rbl_status rbl_log_fit(const rbl_log *log, const rbl_corridor *c, double tolerance, rbl_fit_report *report, double *s,
                       rbl_error *err);

/* RBL_OK when the report says the log lies on the corridor; else an RBL_ERR_GEOMETRY error for log_name against
 * what (the road file, or "the trace of LOG"), with hint (may be NULL) at the end. */
rbl_status rbl_fit_accept(const rbl_fit_report *report, const char *log_name, const char *what, double tolerance,
                          const char *hint, rbl_error *err);

/* A rigid motion of the plane: p' = R(angle) p + (tx, ty). */
typedef struct rbl_rigid {
    double angle;  /* rad */
    double tx, ty; /* m */
    double rms;    /* m, RMS distance of the moved log from the corridor's line */
} rbl_rigid;

/* The rigid motion that puts the log's positions on the corridor's line (a search over rotations, then iterated
 * closest points). An RBL_ERR_GEOMETRY error when none brings the log within 3 half-widths RMS. */
rbl_status rbl_log_register(const rbl_log *log, const rbl_corridor *c, rbl_rigid *out, rbl_error *err);
/* Apply motion to every position of log in place: (x, y) <- R(angle) (x, y) + (tx, ty). Only x and y change
 * (times, speeds and any latitude/longitude stay as they were). */
void rbl_log_move(rbl_log *log, const rbl_rigid *motion);

/* Complete laps of a log on c: the times it crosses the line (s = 0) going forward on the track (both samples
 * around the crossing within the edges + tolerance: a pit lane beside the line does not count). Returns the
 * number of crossings written to t_cross (at most max). */
size_t rbl_log_crossings(const rbl_log *log, const rbl_corridor *c, double tolerance, double *t_cross, size_t max);

/* Keep lap k (1-based; 0: the fastest) between crossings, re-timed from its first crossing (t = 0 at the line),
 * with the samples a little before and after. Needs two crossings or more; *lap_time receives its duration. */
rbl_status rbl_log_pick_lap(rbl_log *log, const double *t_cross, size_t crossings, int k, double *lap_time,
                            rbl_error *err);

#ifdef __cplusplus
}
#endif
#endif
