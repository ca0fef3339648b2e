/* Plausibility of a ribbon and of the data it was built from, against documented limits for paved
 * circuits: what `road build --report` and `road info` state, and what `--strict` turns into exit 2.
 *
 * The limits (docs/road-data.md gives the sources):
 *   pitch |mu| <= 12 deg      the steepest paved circuits: Laguna Seca's Corkscrew and Eau Rouge about 10 deg
 *   camber |phi| <= 12 deg    road circuits bank a few degrees (Mugello, Road Atlanta 5-6); the ovals in
 *                             the data bank 9 deg (Las Vegas 9.0, Indianapolis 9.2); Daytona's 31 deg would warn
 *   |Omega_x| <= 0.005 rad/m  a camber change of 10 deg takes at least 35 m
 *   |Omega_y| <= 0.01 1/m     no crest or sag tighter than a 100 m radius
 *   crests: g~ = g cos(mu) cos(phi) + V^2 Omega_y >= 0.3 g at the reference speed (250 km/h unless given):
 *                             a tighter crest unloads the vehicle there (docs/model.md §2.2 on the spine)
 *   sags: g~ <= 2.5 g at the reference speed
 *   input elevation: values on a grid of 0.5 m or coarser, held over 60 m or more between steps: a
 *                             quantised source (a lap-timer database, a rounded DEM) that makes steps of pitch
 *   a DEM whose cells are wider than the road cannot resolve its camber ([BP24] §5: 30 m and 90 m DEMs give
 *                             camber noise of several degrees on a 12 m road). */
#ifndef RBL_ROAD_JUDGE_H
#define RBL_ROAD_JUDGE_H

#include <stddef.h>

#include "rbl_road.h"
#include "rbl_road_build.h"

#ifdef __cplusplus
extern "C" {
#endif

#define RBL_JUDGE_REF_SPEED 69.444444444444 /* m/s, 250 km/h */

/* The plausibility limits (rbl_judge_limits_default gives the documented ones above). */
typedef struct rbl_judge_limits {
    double pitch_max;    /* rad, default 12 deg */
    double camber_max;   /* rad, default 12 deg */
    double omega_x_max;  /* rad/m, default 0.005 */
    double omega_y_max;  /* 1/m, default 0.01 */
    double g_floor;      /* in g, default 0.3: crests */
    double g_ceiling;    /* in g, default 2.5: sags */
    double ref_speed;    /* m/s, default RBL_JUDGE_REF_SPEED */
    double hold_length;  /* m, default 60: a held elevation this long on a quantised grid is a staircase */
} rbl_judge_limits;

/* The documented limits. */
rbl_judge_limits rbl_judge_limits_default(void);

/* What a finding is about. */
typedef enum rbl_finding_kind {
    RBL_FIND_PITCH,      /* |mu| above pitch_max */
    RBL_FIND_CAMBER,     /* |phi| above camber_max */
    RBL_FIND_OMEGA_X,    /* |Omega_x| above omega_x_max */
    RBL_FIND_OMEGA_Y,    /* |Omega_y| above omega_y_max */
    RBL_FIND_CREST,      /* g~ below g_floor at the reference speed */
    RBL_FIND_SAG,        /* g~ above g_ceiling at the reference speed */
    RBL_FIND_STAIRCASE,  /* a quantised, held input elevation */
    RBL_FIND_DEM_CELL,   /* a DEM whose cells are wider than the road */
    RBL_FIND_KIND_COUNT  /* the number of kinds (not a kind) */
} rbl_finding_kind;

/* The name of a kind in reports ("pitch", "crest", ...). */
const char *rbl_finding_name(rbl_finding_kind kind);

/* One finding: where (s of the worst station, m; -1 when the data has no s), the value and the limit (SI:
 * rad, 1/m, m/s^2, m) and a one-line sentence. */
typedef struct rbl_finding {
    rbl_finding_kind kind; /* what it is about */
    double s;              /* m, the worst station, -1 when the data has no s */
    double value;          /* the value there (SI) */
    double limit;          /* the limit it breaks (SI) */
    char message[240];     /* the one-line sentence of the report */
} rbl_finding;

/* Findings kept in one judgement. */
#define RBL_MAX_FINDINGS 48

/* What the judge found on a ribbon and its data. */
typedef struct rbl_judgement {
    size_t count;               /* findings kept */
    size_t dropped;             /* findings beyond RBL_MAX_FINDINGS (counted, not kept) */
    rbl_finding items[RBL_MAX_FINDINGS]; /* the findings, count of them */
    /* the input elevation (rbl_edges_judge): its grid, longest held run, largest step and that step's grade */
    double z_quantum, hold_max, step_max, step_grade;
    double dem_cell[2];         /* m, the DEM's cell (east, north); 0 without a DEM */
} rbl_judgement;

/* Judge a ribbon: pitch, camber, Omega_x, Omega_y extremes and every crest and sag zone beyond the g~
 * limits at the reference speed. Clears *out first. lim may be NULL (the defaults). */
void rbl_road_judge(const rbl_road *road, const rbl_judge_limits *lim, rbl_judgement *out);

/* Add the findings on the input data to *out: a quantised, held (staircase) elevation, and a DEM coarser
 * than the road (skipped when camber_flat: the DEM then sets no camber). width: the road's full width, m. */
void rbl_edges_judge(const rbl_edges *edges, double width, int camber_flat, const rbl_judge_limits *lim,
                     rbl_judgement *out);

#ifdef __cplusplus
}
#endif
#endif
