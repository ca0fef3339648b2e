/* sim/: comparing aligned laps: time difference to the first, gains and losses by corner (corners from the
 * corridor's curvature, numbered from the line) and by sector, and the figures and tables that show them.
 *
 * Signs: dt = t(log) - t(first log) at the same distance from the line; a corner's gain is the change of dt over
 * its zone (rbl_corners.h): positive = time lost there, negative = time gained; split at the apex into entry
 * (zone start to apex) and exit (apex to zone end). */
#ifndef RBL_TELEMETRY_COMPARE_H
#define RBL_TELEMETRY_COMPARE_H

#include <stdio.h>

#include "rbl_corners.h"
#include "rbl_plot.h"
#include "rbl_telemetry.h"
#include "rbl_telemetry_check.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The most logs compared; rbl_compare_build ignores further ones. */
#define RBL_CMP_MAX_LOGS 24
/* The most corners found and compared (rbl_corners_detect may find more on unusual tracks: they are dropped). */
#define RBL_CMP_MAX_CORNERS 40
/* The most sectors, the last one (to the lap's end) included: at most 8 boundaries are taken. */
#define RBL_CMP_MAX_SECTORS 9
#define RBL_CMP_PLOTTED 8 /* logs drawn in the overlays */

/* A comparison of aligned laps, the first the reference: the differences on a common 1 m grid, the gains by
 * corner and sector, and the tables and figures that show them. Filled by rbl_compare_build (which allocates
 * the arrays in it) and released by rbl_compare_free. It keeps pointers to the logs' names and to the
 * corridor's line (the map): both must outlive it. Its charts, map and tables point into the struct itself:
 * do not copy or move a built one. Speeds are in the comparison's units, positions m from the line. */
typedef struct rbl_compare {
    int count;                           /* logs, the first the reference */
    const char *name[RBL_CMP_MAX_LOGS];  /* each log's name (borrowed from the logs) */
    double lap_time[RBL_CMP_MAX_LOGS];   /* s, each lap's time closed at the line (its aligned lap) */
    double logged[RBL_CMP_MAX_LOGS];     /* s, the lap time written in each file, NAN when it has none */
    size_t m;                            /* grid points, 1 m apart from the line */
    double *grid;                        /* m, the m grid positions from the line: 0, 1, 2, ... */
    double *dt[RBL_CMP_MAX_LOGS];        /* s, each log's time minus the first's at each grid point, + behind */
    double *v[RBL_CMP_MAX_LOGS];         /* each log's speed at each grid point, in the plot units */
    rbl_corner corner[RBL_CMP_MAX_CORNERS]; /* the corners, positions in m from the line */
    size_t corner_count;                 /* entries of corner in use */
    double gain[RBL_CMP_MAX_LOGS][RBL_CMP_MAX_CORNERS];  /* s, [log][corner]: change of dt over the corner's zone,
                                                          * + lost (the reference's row is 0) */
    double entry[RBL_CMP_MAX_LOGS][RBL_CMP_MAX_CORNERS]; /* s, the part of gain from the zone's start to the apex
                                                          * (the exit part is gain - entry) */
    double vmin[RBL_CMP_MAX_LOGS][RBL_CMP_MAX_CORNERS];  /* the lowest speed between the corner's start and end,
                                                          * in the plot units */
    double sector_at[RBL_CMP_MAX_SECTORS + 1]; /* the sector ends; the last is the lap */
    size_t sector_count;                 /* sectors (entries of sector_at in use) */
    int sectors_logged;                  /* 1: the boundaries come from the first log's logged sector times */
    double sector[RBL_CMP_MAX_LOGS][RBL_CMP_MAX_SECTORS]; /* s, [log][sector]: time spent in each sector */
    rbl_units units;                     /* the unit system of v, vmin and the figures */
    /* figures */
    char speed_label[48];                /* the speed axis label, with its unit */
    char map_label[64];                  /* the map's colour bar label */
    char bars_title[128];                /* the gains chart's title, naming the two logs */
    double *bar_x;                       /* corner_count corner numbers, the gains chart's x */
    double *bar_y;                       /* s, the second log's gain at each corner (0 with one log) */
    double *map_value;                   /* at each corridor point: s per 100 m the second log loses there (one
                                          * log: its speed); NULL when it could not be allocated (no map) */
    double *lx, *ly;                     /* m, ENU east and north of the left edge at each corridor point */
    double *rx, *ry;                     /* m, ENU east and north of the right edge at each corridor point */
    double *label_x, *label_y;           /* m, ENU positions of the corner numbers on the map, outside each corner */
    rbl_series s_speed[RBL_CMP_PLOTTED]; /* speed of the first RBL_CMP_PLOTTED logs over the grid */
    rbl_series s_dt[RBL_CMP_PLOTTED];    /* dt of the first RBL_CMP_PLOTTED logs over the grid */
    rbl_series s_bar[1];                 /* the gains by corner (bar_x, bar_y) */
    rbl_series_look bar_look[1];         /* the bars' look */
    rbl_marker markers[RBL_CMP_MAX_CORNERS]; /* corner numbers at their apexes, on the charts and the map */
    rbl_marker bar_labels[RBL_CMP_MAX_CORNERS]; /* unused, always zero (kept for the struct's layout) */
    rbl_chart speed;                     /* speed of the logs against the distance from the line */
    rbl_chart dt_chart;                  /* dt to the first log, + behind */
    rbl_chart bars;                      /* the second log's gains by corner, red lost, green gained */
    rbl_chart stack[2];                  /* speed over dt (the report's main panel) */
    rbl_map map;                         /* where the time goes (one log: its speed) along the corridor */
    rbl_table summary;                   /* lap times, logged times and their difference, the gap to the first */
    rbl_table corners;                   /* gains by corner (two logs: with entry, exit and minimum speeds) */
    rbl_table sectors;                   /* sector times, with the difference to the first log */
} rbl_compare;

/* Compare aligned laps al[0..count) (names, logs for the logged times) on corridor c, whose line the laps cross
 * at s_line (m along it). sectors: boundaries from the line (m, increasing), or NULL: the first log's logged
 * sector times when it has them, else thirds. units: of the speeds. Allocates inside cmp (*cmp overwritten; free
 * with rbl_compare_free). The only error is RBL_ERR_NOMEM for the grids (cmp then holds nothing); when a
 * figure's arrays cannot be allocated it is left out instead (no map, no gains chart). */
rbl_status rbl_compare_build(const rbl_log *logs, const rbl_aligned *al, int count, const rbl_corridor *c, double s_line,
                             const double *sectors, size_t sector_count, rbl_units units, rbl_compare *cmp,
                             rbl_error *err);
/* Free the arrays rbl_compare_build allocated in cmp and zero it; harmless on a zeroed struct. */
void rbl_compare_free(rbl_compare *cmp);

/* The gains-and-losses text of log k (1 .. count - 1) against the first, by corner and by sector, to out. */
void rbl_compare_print(const rbl_compare *cmp, int k, FILE *out);

/* telemetry_corners.csv (every log after the first, every corner; speeds in m/s) and telemetry_sectors.csv in
 * dir, which must exist; each written atomically. The CSV writer's errors (RBL_ERR_IO naming the file). */
rbl_status rbl_compare_write_tables(const rbl_compare *cmp, const char *dir, rbl_error *err);

/* Plots into dir: telemetry_speed, telemetry_time_difference (corners marked), telemetry_gains (by corner, the
 * second log against the first; two logs or more and a corner), telemetry_map (the time lost per 100 m along the
 * lap), in the options' format; dir must exist. Stops at the first plot that fails, with rbl_plot_panel's
 * error. */
rbl_status rbl_compare_write_plots(const rbl_compare *cmp, const char *dir, const rbl_plot_options *o, rbl_error *err);

/* The one-page report (rbl_report.h) at path, titled with the first two logs' gap: the summary, sector and
 * corner tables, warnings (NULL-terminated, may be NULL), the speed and dt stack, the map and the gains chart.
 * RBL_ERR_NOMEM, or rbl_report_write's errors. */
rbl_status rbl_compare_report(const rbl_compare *cmp, const char *path, const char *subtitle,
                              const char *const *warnings, const rbl_plot_options *o, rbl_error *err);

#ifdef __cplusplus
}
#endif
#endif
