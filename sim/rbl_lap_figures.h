/* sim/: the figures and tables of one simulated lap, built once and then drawn to files or onto a report page.
 *
 *  - speed: speed and V_lim with the corners marked, over lean angle, gear, engine speed and the active limit;
 *  - maps: the line with both edges, the start line, the direction and corner numbers, coloured by speed,
 *    by gear and by the active limit;
 *  - g-g-g: the lap's apparent accelerations in three speed bands, each with the envelope at the band's median
 *    speed for its median and its largest g~ (docs/model.md §3.6 polar form);
 *  - loads, road profile; the sector table and the corner table (also written as CSV).
 * All quantities in the run's units (rbl_plot_options.units), lateral ones left +. */
#ifndef RBL_LAP_FIGURES_H
#define RBL_LAP_FIGURES_H

#include "rbl_corners.h"
#include "rbl_plot.h"
#include "rbl_sim.h"

#define RBL_LAP_MAX_CORNERS 40
#define RBL_LAP_MAX_SECTORS 9

typedef struct rbl_lap_figures {
    size_t n;              /* stations */
    double *arena;         /* every array below lives in it */
    double *dist, *speed, *vlim, *lean, *gear, *rpm, *z, *camber, *pitch, *ay, *ax;
    double *left_x, *left_y, *right_x, *right_y;
    int *gear_code, *limit_code;
    double *band_x[4], *band_y[4], env_x[6][181], env_y[6][181];
    size_t band_count[4];
    char speed_label[64], lean_label[64], ay_label[64], ax_label[64], gg_label[9][64];
    rbl_series speed_series[2], lean_series[1], gear_series[1], rpm_series[1], gg_series[9], load_series[2],
        elev_series[1], angle_series[2];
    rbl_series_look speed_looks[2], lean_looks[1], gear_looks[1], rpm_looks[1], gg_looks[9], load_looks[2],
        elev_looks[1], angle_looks[2];
    rbl_chart speed_charts[4], gg, loads, road[2];
    size_t speed_chart_count;
    rbl_band limit_band;
    rbl_map map_speed, map_gear, map_limit;
    int has_gear, has_lean; /* a motorcycle's gearbox and lean angle */
    rbl_corner corners[RBL_LAP_MAX_CORNERS];
    size_t corner_count;
    rbl_marker markers[RBL_LAP_MAX_CORNERS];
    double label_x[RBL_LAP_MAX_CORNERS], label_y[RBL_LAP_MAX_CORNERS];
    double sector_at[RBL_LAP_MAX_SECTORS + 1]; /* spine s of the sector ends, the last = the lap */
    size_t sector_count;
    rbl_table sectors, corner_table;
} rbl_lap_figures;

/* Build the figures of lap on run. sector_at: sector boundaries along the spine from the line (m, increasing,
 * inside (0, L)); NULL or count 0: three sectors of equal length. figures is caller-allocated (large: keep it
 * on the heap); free with rbl_lap_figures_free. */
rbl_status rbl_lap_figures_build(const rbl_sim_run *run, const rbl_lap *lap, const rbl_plot_options *options,
                                 const double *sector_at, size_t sector_count, rbl_lap_figures *figures, rbl_error *err);
void rbl_lap_figures_free(rbl_lap_figures *figures);

/* The panels: speed stack, map (0 speed, 1 gear, 2 active limit), g-g, loads, road profile, sector table. */
rbl_panel rbl_lap_panel_speed(const rbl_lap_figures *f);
rbl_panel rbl_lap_panel_map(const rbl_lap_figures *f, int colour_by);
rbl_panel rbl_lap_panel_gg(const rbl_lap_figures *f);
rbl_panel rbl_lap_panel_loads(const rbl_lap_figures *f);
rbl_panel rbl_lap_panel_road(const rbl_lap_figures *f);
rbl_panel rbl_lap_panel_sectors(const rbl_lap_figures *f);

/* Write every figure into dir as <prefix>_speed, _map, _map_gear (when the vehicle has gears), _map_limit,
 * _gg, _loads, _road, _sectors (a table) in the options' format, and the tables as <prefix>_sectors.csv and
 * <prefix>_corners.csv. */
rbl_status rbl_lap_figures_write(const rbl_lap_figures *figures, const char *dir, const char *prefix,
                                 const rbl_plot_options *options, rbl_error *err);

/* Corners of the track from the spine's plan curvature at the path's stations, positions in elapsed distance
 * along the path (sigma). Returns the count (at most max). */
size_t rbl_sim_corners(const rbl_sim_run *run, rbl_corner *out, size_t max);

/* The summary table of a lap: inputs, lap time, speeds, lean, accelerations, stations. The caller may add rows
 * (rbl_table_add) before the report. */
void rbl_sim_summary_table(const rbl_sim_run *run, const rbl_lap *lap, rbl_units units, rbl_table *table);

/* The one-page report of a lap (rbl_report.h): title, the summary, sector and corner tables, the lap's
 * warnings and extra (NULL-terminated, may be NULL) ones, the speed stack, the speed map and the g-g-g diagram. */
rbl_status rbl_sim_report(const char *path, const char *title, const rbl_sim_run *run, const rbl_lap *lap,
                          const rbl_table *summary, const char *const *extra_warnings, const rbl_plot_options *options,
                          const double *sector_at, size_t sector_count, rbl_error *err);

/* The track edges at the path's stations (ENU m; arrays of the station count). */
void rbl_sim_edges(const rbl_sim_run *run, double *left_x, double *left_y, double *right_x, double *right_y);

/* Positions for corner numbers on a map: offset metres beyond the edge on the outside of each corner. */
void rbl_sim_corner_labels(const rbl_sim_run *run, const rbl_corner *corners, size_t count, double offset, double *x,
                           double *y);

/* Parse "D1,D2,..." (m, increasing, inside (0, length)) into at[] (at most max); 0 on success. */
int rbl_sim_parse_sectors(const char *text, double length, double *at, size_t max, size_t *count);

#endif
