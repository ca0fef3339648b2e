/* road/ internals shared between its files (not installed). */
#ifndef RBL_ROAD_INTERNAL_H
#define RBL_ROAD_INTERNAL_H

#include <stddef.h>

#include "rbl_road.h"

/* shared between the module's files, not exported from the shared library */
#if defined(__GNUC__)
#define ROAD_HIDDEN __attribute__((visibility("hidden")))
#else
#define ROAD_HIDDEN
#endif

/* Blend the jumps at the seam of a closed ribbon's nodes in place (road/rbl_road_seam.c explains how).
 * nd: n nodes with s increasing from nd[0].s; repeated: the last node repeats the first one lap later (it
 * is blended too, and dropped by the caller); length: the lap length; turns: full turns of theta per lap.
 * An angle jump above 0.1 rad is an error naming path. */
ROAD_HIDDEN rbl_status rbl_road_seam_blend(rbl_ribbon_node *nd, size_t n, int repeated, double length, int turns,
                                           rbl_road_seam *report, const char *path, rbl_error *err);

ROAD_HIDDEN void rbl_road_set_seam_report(rbl_road *road, const rbl_road_seam *seam);

/* The first crossing of a ribbon's spine with itself in plan whose two levels are less than clearance
 * apart: returns 1 and the two s and the vertical separation (m), else 0. */
ROAD_HIDDEN int rbl_road_find_crossing(const rbl_road *road, double clearance, double *s_a, double *s_b, double *separation);

#endif
