/* The documented plausible ranges of numeric inputs (docs/input-ranges.md) and the check every reader makes
 * at load: one error naming the file, its line (comments and blank lines counted), the field, the value and
 * the range.
 *
 * Vehicle keys have physical ranges in vehicle/rbl_vehicle_keys.c (one table for every key path); the ranges
 * here are the track and log ones: coordinates, angles, widths, elevations, times and speeds. They are wide
 * enough for every real circuit and logger (the Isle of Man TT course is 61 km, the steepest banking 38°)
 * and narrow enough that a corrupt value (1e308, a banking of 1000 rad) is refused instead of producing a
 * plausible-looking lap. */
#ifndef RBL_RANGE_H
#define RBL_RANGE_H

#include "rbl_csv.h"
#include "rbl_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Track geometry, ENU metres and radians. */
#define RBL_RANGE_XY_M 1.0e7       /* |x|, |y| of ENU or projected (UTM) coordinates, m */
#define RBL_RANGE_Z_M 1.0e4        /* |z| of ENU coordinates, m */
#define RBL_RANGE_ELEV_MIN_M -500.0 /* elevation above the ellipsoid/sea level, m (Dead Sea -430 m) */
#define RBL_RANGE_ELEV_MAX_M 9000.0 /* the highest elevation, m (Everest 8849 m) */
#define RBL_RANGE_S_M 1.0e6        /* |s| of ribbon and path stations, m (a lap is at most 1000 km) */
#define RBL_RANGE_YAW_RAD 1.0e4    /* |theta| (unwrapped yaw), rad */
#define RBL_RANGE_PITCH_RAD 0.8    /* |mu|, rad (46 deg; the steepest paved roads are under 20 deg) */
#define RBL_RANGE_BANK_RAD 1.0     /* |phi|, rad (57 deg; the steepest banked ovals are 31-38 deg) */
#define RBL_RANGE_RATE_RADPM 2.0   /* |dtheta|, |dmu|, |dphi|, |omega_*| per metre of s, rad/m */
#define RBL_RANGE_WIDTH_M 500.0    /* |w_tr_right|, |w_tr_left|, |n|, m */
/* Logs. */
#define RBL_RANGE_TIME_S 1.0e7     /* |t| of log samples, s (re-based unix times; 115 days) */
#define RBL_RANGE_SPEED_MPS 200.0  /* logged speed, m/s (720 km/h) */
#define RBL_RANGE_LAT_DEG 90.0    /* |latitude|, deg */
#define RBL_RANGE_LON_DEG 180.0   /* |longitude|, deg */

/* The check: min <= value <= max and finite, else RBL_ERR_VALUE naming file, line (< 0: none), name, value and
 * "min <= name <= max unit (docs/input-ranges.md)". unit may be NULL or "". */
rbl_status rbl_range_check(const char *file, long line, const char *name, double value, double min, double max,
                           const char *unit, rbl_error *err);

/* rbl_csv_number and the range check in one: the cell (row, column) as a finite double in [min, max]; errors
 * name the file, the line of the row in the file and the column's name. */
rbl_status rbl_csv_number_in(const rbl_csv *csv, size_t row, size_t column, double min, double max,
                             const char *unit, double *out, rbl_error *err);

/* The numbers of a GPX file as text, before GDAL reads them (it takes "abc" for 0): every lat="..." and lon="..."
 * attribute and every <ele> and <speed> element must be a number in its range. Errors name the file and line. */
rbl_status rbl_gpx_check_numbers(const char *path, rbl_error *err);

#ifdef __cplusplus
}
#endif
#endif
