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

#ifdef __cplusplus
extern "C" {
#endif

/* The most corners the figures number and tabulate (rbl_sim_corners finds more only on unusual tracks). */
#define RBL_LAP_MAX_CORNERS 40
/* The most sector boundaries rbl_lap_figures_build takes (the lap's end adds one more sector). */
#define RBL_LAP_MAX_SECTORS 9

/* The figures of one lap: the channels converted to the plot units, the series, charts, band, maps and tables
 * built on them. Filled by rbl_lap_figures_build and released by rbl_lap_figures_free. The charts and maps
 * point into the struct itself (its arrays, series, labels and markers), into the run's path (the map's line
 * is the path's x, y) and into the lap (the tyre loads): do not copy or move a built struct, and keep the run
 * and the lap alive while drawing it.
 * Station arrays hold n entries; distances are the elapsed distance along the path (sigma, m). */
typedef struct rbl_lap_figures {
    size_t n;              /* stations */
    double *arena;         /* every array below lives in it */
    double *dist;          /* m, elapsed distance along the path at each station (the x axis of the charts) */
    double *speed;         /* speed in the run's unit (rbl_units_speed) */
    double *vlim;          /* the speed limit V_lim in the run's unit, cut at 1.1 x the lap's top speed */
    double *lean;          /* deg, lean angle, left + */
    double *gear;          /* gear number as a double (0: none), the gear chart's series */
    double *rpm;           /* krpm, engine speed */
    double *z;             /* m, elevation above the path's first station (up +) */
    double *camber;        /* deg, road roll phi at the station, > 0 with the right edge lower */
    double *pitch;         /* deg, road pitch mu, > 0 uphill */
    double *ay;            /* scratch of the g-g-g build (band speeds); no channel once built */
    double *ax;            /* scratch of the g-g-g build (sorted speeds); no channel once built */
    double *left_x, *left_y;   /* m, ENU plan position of the left edge at each station */
    double *right_x, *right_y; /* m, ENU plan position of the right edge at each station */
    int *gear_code;        /* the gear as an integer code (the gear map's categories) */
    int *limit_code;       /* the active limit (rbl_limit) at each station (band and limit map) */
    double *band_x[4];     /* g-g-g points of speed band b (0-2, the lap's speed terciles): ay~ in the accel unit,
                            * left +; entry 3 is spare */
    double *band_y[4];     /* the same points' ax~ in the accel unit, forward + */
    double env_x[6][181];  /* envelope outlines, two per band (2b: at the band's median g~, 2b + 1: at its
                            * largest), 181 angles: lateral component in the accel unit, left + */
    double env_y[6][181];  /* the outlines' longitudinal component in the accel unit, forward + */
    size_t band_count[4];  /* points in band_x[b], band_y[b] */
    char speed_label[64];  /* axis label of the speed, with its unit */
    char lean_label[64];   /* axis label of the lean angle */
    char ay_label[64];     /* axis label of ay~ (g-g-g x axis) */
    char ax_label[64];     /* axis label of ax~ (g-g-g y axis) */
    char gg_label[9][64];  /* legend entries of the g-g-g series, three per band (points, two outlines) */
    rbl_series speed_series[2]; /* speed and V_lim over dist */
    rbl_series lean_series[1];  /* lean over dist */
    rbl_series gear_series[1];  /* gear over dist */
    rbl_series rpm_series[1];   /* engine speed over dist */
    rbl_series gg_series[9];    /* g-g-g: per band with points, its points and two envelope outlines */
    rbl_series load_series[2];  /* vertical tyre loads N_f and N_r (N; pointing into the lap) */
    rbl_series elev_series[1];  /* elevation z over dist */
    rbl_series angle_series[2]; /* camber and pitch over dist */
    rbl_series_look speed_looks[2]; /* colour and style of each series above, entry for entry */
    rbl_series_look lean_looks[1];  /* look of lean_series */
    rbl_series_look gear_looks[1];  /* look of gear_series (steps) */
    rbl_series_look rpm_looks[1];   /* look of rpm_series */
    rbl_series_look gg_looks[9];    /* look of gg_series: a band's colour, points or solid or dashed outline */
    rbl_series_look load_looks[2];  /* look of load_series */
    rbl_series_look elev_looks[1];  /* look of elev_series */
    rbl_series_look angle_looks[2]; /* look of angle_series */
    rbl_chart speed_charts[4]; /* the speed stack: speed, then lean (a motorcycle), gear and engine speed (gears) */
    rbl_chart gg;              /* the g-g-g diagram (equal axes) */
    rbl_chart loads;           /* vertical tyre loads over distance */
    rbl_chart road[2];         /* road profile: elevation, then camber and pitch */
    size_t speed_chart_count;  /* charts of speed_charts in use (1 to 4) */
    rbl_band limit_band;       /* the active limit along the lap, under the speed stack */
    rbl_map map_speed;         /* the track map coloured by speed */
    rbl_map map_gear;          /* the track map coloured by gear */
    rbl_map map_limit;         /* the track map coloured by the active limit */
    int has_gear, has_lean; /* a motorcycle's gearbox and lean angle */
    rbl_corner corners[RBL_LAP_MAX_CORNERS]; /* the corners, positions in dist (m) */
    size_t corner_count;       /* entries of corners, markers, label_x and label_y in use */
    rbl_marker markers[RBL_LAP_MAX_CORNERS]; /* corner numbers at their apexes (dist, m), on every chart */
    double label_x[RBL_LAP_MAX_CORNERS]; /* m, ENU position of each corner number on the maps, outside the corner */
    double label_y[RBL_LAP_MAX_CORNERS]; /* m, the same positions' north coordinate */
    double sector_at[RBL_LAP_MAX_SECTORS + 1]; /* spine s of the sector ends, the last = the lap */
    size_t sector_count;       /* sectors (entries of sector_at in use) */
    rbl_table sectors;         /* the sector table: from, to, time, minimum, maximum and mean speed */
    rbl_table corner_table;    /* the corner table: apex, radius, minimum speed, lean and gear, limit there */
} rbl_lap_figures;

/* Build the figures of lap on run. sector_at: sector boundaries along the spine from the line (m, increasing,
 * inside (0, L); at most RBL_LAP_MAX_SECTORS are used); NULL or count 0: three sectors of equal length.
 * options: the units (NULL: the defaults). figures is caller-allocated (large: keep it on the heap) and
 * overwritten; the station arrays are allocated in it. A failed allocation is an RBL_ERR_NOMEM error (nothing
 * is then held). Free with rbl_lap_figures_free after success or failure. */
rbl_status rbl_lap_figures_build(const rbl_sim_run *run, const rbl_lap *lap, const rbl_plot_options *options,
                                 const double *sector_at, size_t sector_count, rbl_lap_figures *figures, rbl_error *err);
/* Free the arrays that rbl_lap_figures_build allocated in figures (not figures itself); figures may be NULL,
 * and the call is harmless on a zeroed struct and a second time. */
void rbl_lap_figures_free(rbl_lap_figures *figures);

/* The panels of a built lap_figures, by value; each points into f, which must outlive its use (no copy).
 * The speed stack: speed and V_lim, then lean, gear and engine speed where the vehicle has them, over the
 * active-limit band. */
rbl_panel rbl_lap_panel_speed(const rbl_lap_figures *f);
/* The track map coloured by speed (colour_by 0, or any other value), gear (1) or the active limit (2). */
rbl_panel rbl_lap_panel_map(const rbl_lap_figures *f, int colour_by);
/* The g-g-g diagram: the lap's points in three speed bands and the envelope outlines at their speeds. */
rbl_panel rbl_lap_panel_gg(const rbl_lap_figures *f);
/* The vertical tyre loads, front and rear (N), over distance. */
rbl_panel rbl_lap_panel_loads(const rbl_lap_figures *f);
/* The road profile along the line: elevation above the start over camber and pitch (deg). */
rbl_panel rbl_lap_panel_road(const rbl_lap_figures *f);
/* The sector table drawn as a panel. */
rbl_panel rbl_lap_panel_sectors(const rbl_lap_figures *f);

/* Write every figure into dir (created where missing) as <prefix>_speed, _map, _map_gear (when the vehicle has
 * gears), _map_limit, _gg, _loads, _road, _sectors (a table) in the options' format, and the tables as
 * <prefix>_sectors.csv and <prefix>_corners.csv. Stops at the first failure with its error (RBL_ERR_IO for a
 * directory or file that cannot be written, naming it); files written before it stay. options is required. */
rbl_status rbl_lap_figures_write(const rbl_lap_figures *figures, const char *dir, const char *prefix,
                                 const rbl_plot_options *options, rbl_error *err);

/* Corners of the track from the spine's plan curvature at the path's stations (rbl_corners_detect with the
 * default options), positions in elapsed distance along the path (sigma, m). Returns the count written to out
 * (at most max; 0 also when the scratch array cannot be allocated). */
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

/* Parse "D1,D2,..." (m, increasing, inside (0, length)) into at[] (at most max); 0 on success. -1 for an
 * empty text, a value that is not a number, out of range or not increasing, or more than max values (the
 * caller words the error); *count holds the values parsed so far. */
int rbl_sim_parse_sectors(const char *text, double length, double *at, size_t max, size_t *count);

#ifdef __cplusplus
}
#endif
#endif
