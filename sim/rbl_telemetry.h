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

#ifdef __cplusplus
extern "C" {
#endif

/* The frame a log's positions are in (rbl_telemetry_gps.h reads the lat/lon formats; rbl_telemetry_check.h
 * checks that logs lie where they are compared). */
typedef enum rbl_log_frame {
    RBL_FRAME_LOCAL = 0, /* x/y metres in a frame the file does not name (CSV x/y: taken as the ribbon's ENU) */
    RBL_FRAME_WGS84,     /* lat/lon degrees in lat, lon; x, y filled by rbl_log_project */
    RBL_FRAME_FASTF1,    /* the F1 live-timing frame of a FastF1 export (arbitrary rotation and origin) */
    RBL_FRAME_RIBBON     /* a simulated lap: the ENU frame of the ribbon it ran on */
} rbl_log_frame;

/* A logged lap: a caller-owned struct that rbl_log_read fills and rbl_log_free releases. */
typedef struct rbl_log {
    char name[64];        /* the driver or file name, for reports */
    size_t count;         /* position samples */
    double *t, *x, *y;    /* s, m, m */
    size_t v_count;       /* speed samples */
    double *tv, *v;       /* s, m/s */
    double logged_lap_time; /* s, from the file when known, else NAN */
    double logged_sectors[3]; /* s, sector times from a FastF1 file, else 0 */
    int has_positions;    /* 1: x, y hold positions (else count = 0) */
    rbl_log_frame frame;  /* the frame of x, y (and lat, lon) */
    double *lat, *lon;    /* deg, count entries (RBL_FRAME_WGS84), else NULL */
} rbl_log;

/* Read a log (CSV or FastF1 JSON) into *log (overwritten). columns (may be NULL) maps names:
 * "time=Col,speed=Col,x=Col,y=Col,distance=Col" with an optional unit suffix ":kph" for speed. The caller
 * releases log with rbl_log_free, also after a failure. Errors name the file, row and column. */
rbl_status rbl_log_read(const char *path, const char *columns, rbl_log *log, rbl_error *err);
/* Free a log's arrays and zero it; log may be NULL. */
void rbl_log_free(rbl_log *log);

/* A closed track reference: a dense polyline with arc length; a caller-owned struct that
 * rbl_track_ref_from_log or rbl_track_ref_from_road fills and rbl_track_ref_free releases. */
typedef struct rbl_track_ref {
    size_t count;         /* points */
    double *x, *y, *s;    /* m: position in the frame of the source, arc length from the first point */
    double length;        /* m, length of the closed polyline */
} rbl_track_ref;

/* The shortest trace a reference may have, m: a log whose positions span less does not go round a track. */
#define RBL_TRACK_REF_MIN_LENGTH 100.0
/* The reference from a log's own positions (a periodic spline through them), into *ref (overwritten; at
 * least 8 positions, else RBL_ERR_VALUE; a trace shorter than RBL_TRACK_REF_MIN_LENGTH is RBL_ERR_GEOMETRY). */
rbl_status rbl_track_ref_from_log(const rbl_log *log, rbl_track_ref *ref, rbl_error *err);
/* The reference from a ribbon's centreline (ENU, m), into *ref (overwritten). */
rbl_status rbl_track_ref_from_road(const rbl_road *road, rbl_track_ref *ref, rbl_error *err);
/* Free a reference's arrays and zero it; safe on a zeroed one. ref must not be NULL. */
void rbl_track_ref_free(rbl_track_ref *ref);

/* An aligned lap: distance s(t) of every position sample (from the line, increasing), and t(s) on a 1 m grid. */
/* A caller-owned struct that rbl_align fills and rbl_aligned_free releases. */
typedef struct rbl_aligned {
    size_t count;          /* position samples */
    double *t, *s, *v;     /* per position sample: time, distance from the line, speed (merged by time) */
    double lap_time;       /* s, time at s = L (lap closed at the line) */
    size_t grid;           /* grid points, 1 m apart, 0..L */
    double *t_grid, *v_grid; /* s and m/s at each grid point */
} rbl_aligned;

/* Align a log to a reference into *out (overwritten). The line is at the reference point s_line (m, from
 * rbl_track_line). Needs positions (at least 4 samples): RBL_ERR_VALUE otherwise. */
rbl_status rbl_align(const rbl_log *log, const rbl_track_ref *ref, double s_line, rbl_aligned *out, rbl_error *err);
/* Free an aligned lap's arrays and zero it; safe on a zeroed one. a must not be NULL. */
void rbl_aligned_free(rbl_aligned *a);

/* The line on the reference (m along it): where the logs' time is zero, extrapolated back from each of the
 * count logs' first samples with its speed, averaged over the logs (count >= 1, with positions). */
double rbl_track_line(const rbl_log *logs, size_t count, const rbl_track_ref *ref);

/* Time (s) at distance s (m) on an aligned lap, interpolated on its grid and clamped to its ends. */
double rbl_aligned_time_at(const rbl_aligned *a, double s);

#ifdef __cplusplus
}
#endif
#endif
