/* Ribbon identification from measured track edges (docs/model.md §1.5), and the flat road (§1.6).
 *
 * Inputs are two polylines, right and left edge, in the internal z-down frame (rbl_enu_to_ned converts
 * ENU). The fit is the penalised Perantoni-Limebeer problem on a uniform grid, solved by
 * Gauss-Newton/Levenberg-Marquardt with a sparse LDL^T (road/rbl_sparse.h): unknowns are the ten states
 * (X, Y, Z, theta, mu, phi, theta', mu', phi', t_w) at every node plus the grid step; the controls are the
 * node-to-node differences of the rates; collocation defects enter as heavy quadratic penalties. */
#ifndef RBL_ROAD_BUILD_H
#define RBL_ROAD_BUILD_H

#include <stddef.h>

#include "rbl_road.h"
#include "rbl_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Measured track edges: a caller-owned struct that rbl_edges_read fills (or the caller, with malloc'd
 * arrays) and rbl_edges_free releases. */
typedef struct rbl_edges {
    size_t right_count, left_count; /* points on each edge */
    double *right; /* right_count x 3, m, internal frame (NED) about the origin, owned */
    double *left;  /* left_count x 3, the same */
    int has_z;     /* 0: elevation unknown (z = 0) */
    double dem_cell[2]; /* m, the cell of the DEM the elevation came from (east, north); 0: no DEM */
    rbl_georef geo; /* where the frame's origin is (valid = 0 for a local input without --origin) */
    char source[512]; /* for messages: the input file(s) */
} rbl_edges;

/* Free the edge arrays and zero the counts; edges may be NULL; safe on a zeroed struct. */
void rbl_edges_free(rbl_edges *edges);

/* Options of the ribbon fit; start from rbl_road_build_options_default(). */
typedef struct rbl_road_build_options {
    double step;          /* m, grid step (default 2) */
    int flat;             /* 1: the 2D road of §1.6 */
    int open;             /* 1: an open road (free ends), else a closed circuit */
    double w_theta;       /* weight on theta'' (default 4e6) */
    double w_theta_low;   /* weight in tight corners when auto_weights (default 4e4) */
    double w_mu, w_phi;   /* weights on mu'', phi'' (4e6) */
    double w_width;       /* weight on t_w' (default 1e2; [BP24] used 1e4, docs/model-notes.md) */
    int auto_weights;     /* 1: lower w_theta where the smooth fit misses the edges in plan (default 1) */
    double corner_tol;    /* m, plan-view edge error above which w_theta is lowered (default 0.5) */
    int camber_flat;      /* 1: no camber (phi = 0): the elevation source sets only the spine's height and
                           * pitch, e.g. a DEM coarser than the road (default 0) */
    double min_vertical_radius; /* m, bound on the radius of crests and sags, |mu'| <= 1/R, as a one-sided
                                 * penalty (0: none, the default) */
    int max_iterations;   /* Gauss-Newton iterations per pass (default 40) */
    int allow_crossing;   /* 1: accept a centreline that crosses itself in plan (a figure-8 without 3D data
                           * of its bridge); the ribbon then carries crossing=allowed (default 0) */
    int keep_edges;       /* 1: the half-widths re-measured along the fitted spine's normals to the input's own
                           * edges, so the edges stay where the data put them while the spine is the smooth
                           * fitted one (default 0: the fitted width, whose edges may miss the data's) */
} rbl_road_build_options;

/* The defaults of docs/model.md §1.5 with the project's revisions (docs/model-notes.md): step 2 m, w = 4e6 (4e4 in
 * tight corners, found automatically), w_width 1e2, a closed 3D circuit. */
rbl_road_build_options rbl_road_build_options_default(void);

/* The most corners a build report lists (further corners are fitted, not listed). */
#define RBL_MAX_CORNERS 64

/* One corner of the fitted ribbon (|theta'| above 1/250 m, merged across gaps shorter than 20 m). */
typedef struct rbl_corner_report {
    double s_start, s_end;     /* m */
    double omega_z_peak;       /* 1/m, peak theta' (the spine's turn rate), signed (> 0 right-hand) */
    double rms_error, max_error; /* m, edge error */
    double w_theta;            /* smallest weight used in the corner */
} rbl_corner_report;

/* What a fit did and how well it matches the data (rbl_road_build fills it; plain data, no pointers). */
typedef struct rbl_road_build_report {
    size_t node_count;         /* nodes of the fitted ribbon */
    double length;             /* m */
    double step;               /* m, fitted grid step */
    double preprocess_length;  /* m, centreline estimate before the fit */
    double rms_error, max_error, s_max_error; /* m, edge error of the fit */
    double max_defect;         /* m or rad, largest collocation defect left by the penalty */
    int iterations;            /* Gauss-Newton / Levenberg-Marquardt iterations, both passes */
    int passes;                /* fit passes completed (2 on success) */
    double seconds;            /* wall-clock time of the build */
    size_t duplicates_removed; /* repeated consecutive edge points dropped (closer than 1 mm) */
    int swapped;               /* 1 if left/right were swapped and fixed */
    int reversed_left;         /* 1 if the left edge ran the other way and was reversed */
    size_t lowered_nodes;      /* nodes where w_theta was lowered */
    size_t crossings;          /* plan crossings of the centreline accepted (bridges in the data, or allowed) */
    size_t corner_count;       /* corners listed below (at most RBL_MAX_CORNERS) */
    rbl_corner_report corners[RBL_MAX_CORNERS]; /* in order of s */
    rbl_road_build_options options; /* the options used */
} rbl_road_build_report;

/* Fit a ribbon to the edges (read only). options may be NULL (the defaults), report may be NULL (not
 * wanted). Errors: a step out of (0.05, 50] m (RBL_ERR_USAGE), too few points, edges of very different
 * lengths, crossed or self-intersecting edges, an open track given as closed (ends far apart)
 * (RBL_ERR_GEOMETRY), solver failure (RBL_ERR_NUMERIC). On success *out is a new road with the edges'
 * georeference, which the caller destroys; on failure NULL. Takes about a second per 5 km on one core. */
rbl_status rbl_road_build(const rbl_edges *edges, const rbl_road_build_options *options, rbl_road **out,
                          rbl_road_build_report *report, rbl_error *err);

#ifdef __cplusplus
}
#endif
#endif
