/* sim/: logged laps (telemetry), their alignment to a track reference, and comparisons.
 *
 * A log is a set of timed samples: positions (x, y in metres, in the ribbon's ENU frame or in any local
 * frame), and speed. Logs come from CSV (time + speed, distance + speed, x/y or lat/lon + time; columns
 * recognised by name or given) or FastF1 JSON exports (telemetry.Time/Speed in km/h, position_data.X/Y in
 * 1/10 m). Alignment gives every sample its distance s from the line along a reference: the ribbon (positions
 * projected onto it) or, for logs in an unknown local frame, a smooth closed reference built from the first
 * log's own positions. The line is where the logs' time is zero; each lap is closed at the line. */
#ifndef RBL_TELEMETRY_H
#define RBL_TELEMETRY_H

#include <stddef.h>

#include "rbl_road.h"
#include "rbl_status.h"

/* The frame a log's positions are in (rbl_telemetry_gps.h reads the lat/lon formats; rbl_telemetry_check.h
 * checks that logs lie where they are compared). */
typedef enum rbl_log_frame {
    RBL_FRAME_LOCAL = 0, /* x/y metres in a frame the file does not name (CSV x/y: taken as the ribbon's ENU) */
    RBL_FRAME_WGS84,     /* lat/lon degrees in lat, lon; x, y filled by rbl_log_project */
    RBL_FRAME_FASTF1,    /* the F1 live-timing frame of a FastF1 export (arbitrary rotation and origin) */
    RBL_FRAME_RIBBON     /* a simulated lap: the ENU frame of the ribbon it ran on */
} rbl_log_frame;

typedef struct rbl_log {
    char name[64];
    size_t count;         /* position samples */
    double *t, *x, *y;    /* s, m, m */
    size_t v_count;       /* speed samples */
    double *tv, *v;       /* s, m/s */
    double logged_lap_time; /* s, from the file when known, else NAN */
    double logged_sectors[3];
    int has_positions;
    rbl_log_frame frame;
    double *lat, *lon;    /* deg, count entries (RBL_FRAME_WGS84), else NULL */
} rbl_log;

/* Read a log (CSV or FastF1 JSON). columns (may be NULL) maps names: "time=Col,speed=Col,x=Col,y=Col,
 * distance=Col" with an optional unit suffix ":kph" for speed. */
rbl_status rbl_log_read(const char *path, const char *columns, rbl_log *log, rbl_error *err);
void rbl_log_free(rbl_log *log);

/* A closed track reference: a dense polyline (1 m) with arc length. */
typedef struct rbl_track_ref {
    size_t count;
    double *x, *y, *s;
    double length;
} rbl_track_ref;

/* The reference from a log's own positions (a periodic smoothing spline through them). */
rbl_status rbl_track_ref_from_log(const rbl_log *log, rbl_track_ref *ref, rbl_error *err);
/* The reference from a ribbon's centreline (ENU). */
rbl_status rbl_track_ref_from_road(const rbl_road *road, rbl_track_ref *ref, rbl_error *err);
void rbl_track_ref_free(rbl_track_ref *ref);

/* An aligned lap: distance s(t) of every position sample (from the line, increasing), and t(s) on a 1 m grid. */
typedef struct rbl_aligned {
    size_t count;
    double *t, *s, *v;     /* per position sample: time, distance from the line, speed (merged by time) */
    double lap_time;       /* s, time at s = L (lap closed at the line) */
    size_t grid;           /* grid points, 1 m apart, 0..L */
    double *t_grid, *v_grid;
} rbl_aligned;

/* Align a log to a reference. The line is at the reference point s_line (from rbl_track_line). */
rbl_status rbl_align(const rbl_log *log, const rbl_track_ref *ref, double s_line, rbl_aligned *out, rbl_error *err);
void rbl_aligned_free(rbl_aligned *a);

/* The line on the reference: where the logs' time is zero, extrapolated back from each log's first samples
 * with its speed, averaged over the logs. */
double rbl_track_line(const rbl_log *logs, size_t count, const rbl_track_ref *ref);

/* Time at distance s on an aligned lap (interpolated on its grid). */
double rbl_aligned_time_at(const rbl_aligned *a, double s);

#endif
