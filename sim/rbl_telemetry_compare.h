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

#define RBL_CMP_MAX_LOGS 24
#define RBL_CMP_MAX_CORNERS 40
#define RBL_CMP_MAX_SECTORS 9
#define RBL_CMP_PLOTTED 8 /* logs drawn in the overlays */

typedef struct rbl_compare {
    int count;                           /* logs, the first the reference */
    const char *name[RBL_CMP_MAX_LOGS];
    double lap_time[RBL_CMP_MAX_LOGS], logged[RBL_CMP_MAX_LOGS];
    size_t m;                            /* grid points, 1 m apart from the line */
    double *grid, *dt[RBL_CMP_MAX_LOGS], *v[RBL_CMP_MAX_LOGS]; /* s, speed in the plot units */
    rbl_corner corner[RBL_CMP_MAX_CORNERS];
    size_t corner_count;
    double gain[RBL_CMP_MAX_LOGS][RBL_CMP_MAX_CORNERS], entry[RBL_CMP_MAX_LOGS][RBL_CMP_MAX_CORNERS],
        vmin[RBL_CMP_MAX_LOGS][RBL_CMP_MAX_CORNERS];
    double sector_at[RBL_CMP_MAX_SECTORS + 1]; /* the sector ends; the last is the lap */
    size_t sector_count;
    int sectors_logged;                  /* 1: the boundaries come from the first log's logged sector times */
    double sector[RBL_CMP_MAX_LOGS][RBL_CMP_MAX_SECTORS];
    rbl_units units;
    /* figures */
    char speed_label[48], map_label[64], bars_title[128];
    double *bar_x, *bar_y, *map_value, *lx, *ly, *rx, *ry, *label_x, *label_y;
    rbl_series s_speed[RBL_CMP_PLOTTED], s_dt[RBL_CMP_PLOTTED], s_bar[1];
    rbl_series_look bar_look[1];
    rbl_marker markers[RBL_CMP_MAX_CORNERS], bar_labels[RBL_CMP_MAX_CORNERS];
    rbl_chart speed, dt_chart, bars, stack[2];
    rbl_map map;
    rbl_table summary, corners, sectors;
} rbl_compare;

/* Compare aligned laps al[0..count) (names, logs for the logged times) on corridor c, whose line the laps cross
 * at s_line (m along it). sectors: boundaries from the line (m, increasing), or NULL: the first log's logged
 * sector times when it has them, else thirds. Allocates inside cmp (free with rbl_compare_free). */
rbl_status rbl_compare_build(const rbl_log *logs, const rbl_aligned *al, int count, const rbl_corridor *c, double s_line,
                             const double *sectors, size_t sector_count, rbl_units units, rbl_compare *cmp,
                             rbl_error *err);
void rbl_compare_free(rbl_compare *cmp);

/* The gains-and-losses text of log k against the first, by corner and by sector. */
void rbl_compare_print(const rbl_compare *cmp, int k, FILE *out);

/* telemetry_corners.csv (every log, every corner), telemetry_sectors.csv. */
rbl_status rbl_compare_write_tables(const rbl_compare *cmp, const char *dir, rbl_error *err);

/* Plots into dir: telemetry_speed, telemetry_time_difference (corners marked), telemetry_gains (by corner, the
 * second log against the first), telemetry_map (the time lost per 100 m along the lap). */
rbl_status rbl_compare_write_plots(const rbl_compare *cmp, const char *dir, const rbl_plot_options *o, rbl_error *err);

/* The one-page report. warnings: NULL-terminated, may be NULL. */
rbl_status rbl_compare_report(const rbl_compare *cmp, const char *path, const char *subtitle,
                              const char *const *warnings, const rbl_plot_options *o, rbl_error *err);

#endif
