/* sim/: corners of a track found from its curvature, numbered along the lap from the line.
 *
 * A corner is a stretch where the smoothed plan curvature |kappa| exceeds kappa_min, its same-sign parts
 * closer than merge_gap joined (a double apex is one corner, a chicane two), kept when it turns by at least
 * angle_min and is tighter than radius_max at its apex, or turns by sweeper_angle or more whatever its radius (a
 * fast kink is not a corner, a long sweeper is). Its apex is the point of largest |kappa|; its zone, for gains and losses, runs from the middle of
 * the straight before it to the middle of the straight after it, so the zones of a closed lap tile it. */
#ifndef RBL_CORNERS_H
#define RBL_CORNERS_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* One corner found by rbl_corners_detect: its number, direction, extent, apex radius and turning angle.
 * start and end bound the stretch above kappa_min (not the zone: rbl_corner_zone gives that); they are
 * unwrapped, start <= apex <= end: on a closed lap the apex lies in [0, length), and a corner across the line
 * has start < 0 or end > length. */
typedef struct rbl_corner {
    int number;        /* 1, 2, ... along the lap */
    int direction;     /* +1 a left-hander, -1 a right-hander */
    double start, apex, end; /* positions along the lap, in the caller's coordinate (m) */
    double min_radius; /* m, 1 / the largest smoothed |kappa| */
    double angle;      /* rad, turning angle |integral of kappa| */
} rbl_corner;

/* The thresholds of corner detection (rbl_corners_detect); start from rbl_corner_options_default(). */
typedef struct rbl_corner_options {
    double smooth;    /* m, width of the moving average of the curvature (default 20 m) */
    double kappa_min; /* 1/m, threshold of a corner (default 1/300 m) */
    double merge_gap; /* m, same-sign parts closer than this are one corner (default 40 m) */
    double angle_min; /* rad, the smallest turning angle of a corner (default 15 degrees) */
    double radius_max; /* m, the largest apex radius of a corner turning less than sweeper_angle (default 150 m) */
    double sweeper_angle; /* rad (default 45 degrees) */
} rbl_corner_options;

/* The default thresholds, by value: smooth 20 m, kappa_min 1/300 1/m, merge_gap 40 m, angle_min 15 degrees,
 * radius_max 150 m, sweeper_angle 45 degrees (in radians in the struct). */
rbl_corner_options rbl_corner_options_default(void);

/* Corners from kappa[i] (1/m, left +) at positions x[i] (n >= 4 samples, increasing). length > 0: a closed lap
 * with x in [0, length); 0: an open road over [x[0], x[n-1]]. Writes up to max corners, sorted by apex, and
 * returns how many there are (possibly more than max). */
size_t rbl_corners_detect(const double *x, const double *kappa, size_t n, double length, const rbl_corner_options *options,
                          rbl_corner *out, size_t max);

/* The zone of corner k of count: [*from, *to). On a closed lap (length > 0) the first zone may start below 0
 * and the last end beyond length (they wrap); on an open road the first starts at 0 and the last ends at
 * length_open. */
void rbl_corner_zone(const rbl_corner *corners, size_t count, size_t k, double length, double length_open, double *from,
                     double *to);

/* The time gained or lost in each corner's zone: dt[i] is a time difference at position i * step from the
 * line (i < count_dt, dt[0] at the line, the last at the lap's end); gain[k] = dt(zone end) - dt(zone start),
 * the wrapped part of the first and last zones taken from the lap's end. The gains sum to dt at the end minus
 * dt at the line. */
void rbl_corner_gains(const rbl_corner *corners, size_t count, double length, const double *dt, size_t count_dt,
                      double step, double *gain);

/* The change of dt over [a, b) on its grid (a < 0 or b beyond the grid's end wrap around the lap). */
double rbl_grid_span(const double *dt, size_t count_dt, double step, double a, double b);

/* dt interpolated at position x (clamped to the grid). */
double rbl_grid_at(const double *dt, size_t count_dt, double step, double x);

#ifdef __cplusplus
}
#endif
#endif
