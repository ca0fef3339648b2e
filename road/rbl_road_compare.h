/* Two ribbons of one track compared geometry-wise, as [BP24] §5 compares road models built from the same
 * edges with different elevation sources: camber, pitch and the three curvatures of each at the same place,
 * their RMS and largest differences over the lap and by section. */
#ifndef RBL_ROAD_COMPARE_H
#define RBL_ROAD_COMPARE_H

#include <stddef.h>

#include "rbl_road.h"
#include "rbl_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The compared channels (internal signs, docs/model.md §0.3): camber phi, pitch mu (rad), Omega_x, Omega_y,
 * Omega_z (rad/m). */
enum { RBL_CMP_PHI, RBL_CMP_MU, RBL_CMP_OMEGA_X, RBL_CMP_OMEGA_Y, RBL_CMP_OMEGA_Z, RBL_CMP_COUNT };

/* One section of the comparison. */
typedef struct rbl_road_diff_section {
    double s_start, s_end;        /* m, along A */
    double rms[RBL_CMP_COUNT];    /* RMS of B - A over the section */
} rbl_road_diff_section;

/* The comparison of two ribbons (rbl_road_compare fills it, rbl_road_diff_free releases its arrays). */
typedef struct rbl_road_diff {
    size_t count;                     /* stations along A */
    double *s_a, *s_b;                /* m: each station on A and the same place on B (plan projection) */
    double *offset;                   /* m, plan distance between A's spine and B's there */
    double *a[RBL_CMP_COUNT];         /* each channel on A at the stations (owned arrays of count) */
    double *b[RBL_CMP_COUNT];         /* each channel on B at the same places */
    double rms[RBL_CMP_COUNT];        /* RMS of B - A over the lap */
    double max_abs[RBL_CMP_COUNT];    /* largest |B - A| */
    double s_max[RBL_CMP_COUNT];      /* m along A, where it is */
    double offset_max;                /* m */
    size_t section_count;             /* entries of sections */
    rbl_road_diff_section *sections;  /* owned */
} rbl_road_diff;

/* Sample A every step m (> 0), find each station's place on B by projecting A's spine point onto B's spine
 * in plan (elevation plays no part: a 2D road compares with a 3D one), and difference the channels; sections
 * of section m along A (> 0). Errors: B's spine more than 20 m from A's somewhere (not the same track). */
rbl_status rbl_road_compare(const rbl_road *a, const rbl_road *b, double step, double section, rbl_road_diff *out,
                            rbl_error *err);
/* Free the arrays d owns and zero it; d may be NULL. */
void rbl_road_diff_free(rbl_road_diff *d);

#ifdef __cplusplus
}
#endif
#endif
