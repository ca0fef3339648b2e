/* Plots through PLplot's Cairo drivers (pngcairo, svgcairo, pdfcairo), and the plotting conventions every
 * ribbonlap plot shares (docs/plots.md):
 *
 *  - units: one system per run, RBL_UNITS_KMH (default: km/h, accelerations in g) or RBL_UNITS_SI (m/s,
 *    m/s^2); distances in m, times in s and angles in degrees in both. Convert with rbl_units_speed and
 *    rbl_units_accel and label with rbl_units_speed_label / rbl_units_accel_label;
 *  - signs: the file conventions (docs/model.md §0.5): lateral offset, lateral accelerations, lean and curvature
 *    positive to the LEFT; axis labels say so with RBL_PLOT_LEFT (" (left +)");
 *  - legends and colour bars outside the data box (to its right), never over the data;
 *  - colours: one palette for series (rbl_plot_colour), one for the active limits (rbl_plot_limit_colour).
 *
 * Everything drawn is a panel (a line chart, a stack of charts sharing the distance axis over a categorical
 * band, a track map, or a table) placed in a rectangle of a page. A plot file is a page with one panel; the
 * one-page report (rbl_report.h) is a page with several. Each page is written to a temporary file and renamed,
 * so a failed run leaves no partial picture. When the options carry a log, every panel appends a record of
 * what it drew (axes, labels, ranges, points per series): the tests read it.
 *
 * PLplot keeps its streams in global state and is not thread-safe: call these from one thread at a time
 * (the CLI plots from its main thread only, after any worker threads have finished). */
#ifndef RBL_PLOT_H
#define RBL_PLOT_H

#include <stddef.h>

#include "rbl_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The file format of a plot. */
typedef enum rbl_plot_format {
    RBL_PLOT_PNG = 0, /* raster, 1000 x 650 pixels */
    RBL_PLOT_SVG,     /* vector */
    RBL_PLOT_PDF      /* vector */
} rbl_plot_format;

/* Parse "png", "svg" or "pdf" into *out; returns 0 on success, -1 otherwise (*out unchanged). */
int rbl_plot_format_parse(const char *s, rbl_plot_format *out);
/* The file extension of a format without the dot ("png", "svg", "pdf"): a static string. */
const char *rbl_plot_extension(rbl_plot_format f);

/* ---- conventions ---- */

typedef enum rbl_units { RBL_UNITS_KMH = 0, RBL_UNITS_SI } rbl_units;

/* Parse "kmh" or "si"; returns 0 on success. */
int rbl_units_parse(const char *s, rbl_units *out);
const char *rbl_units_name(rbl_units u);
/* A speed in m/s in the plot's unit, and that unit ("km/h" or "m/s"). */
double rbl_units_speed(rbl_units u, double v_mps);
const char *rbl_units_speed_label(rbl_units u);
/* An acceleration in m/s^2 in the plot's unit (g = 9.80665 m/s^2, or m/s^2), and that unit ("g", "m/s^2"). */
double rbl_units_accel(rbl_units u, double a_mps2);
const char *rbl_units_accel_label(rbl_units u);

#define RBL_PLOT_LEFT " (left +)"

/* Series colour k (0, 1, ...; cycles through ten) as 0-255 RGB. */
void rbl_plot_colour(int k, int rgb[3]);
/* Colour of an active-limit code (rbl_limit: 0 none .. 7 contact). */
void rbl_plot_limit_colour(int limit, int rgb[3]);

/* ---- what was drawn (for tests) ---- */

#define RBL_PLOT_MAX_SERIES 16
typedef struct rbl_plot_record {
    char file[256];          /* the page's file */
    char kind[16];           /* "chart", "band", "map", "table" */
    char title[128], xlabel[96], ylabel[96];
    double x0, x1, y0, y1;   /* axis ranges drawn */
    int series_count;
    size_t points[RBL_PLOT_MAX_SERIES];  /* finite points drawn per series (rows of a table) */
    char labels[RBL_PLOT_MAX_SERIES][64]; /* legend entries (a map: its elements) */
    int marker_count;        /* vertical markers (corners), map labels, table columns */
    int legend_outside;      /* 1 when a legend or colour bar was drawn, outside the data box */
} rbl_plot_record;

#define RBL_PLOT_LOG_MAX 64
typedef struct rbl_plot_log {
    size_t count;
    rbl_plot_record record[RBL_PLOT_LOG_MAX];
} rbl_plot_log;

typedef struct rbl_plot_options {
    rbl_plot_format format;
    rbl_units units;
    int width, height;   /* page size in pixels (points for PDF); 0: 1000 x 650 */
    double text_scale;   /* character size relative to the default; 0: from the page size */
    rbl_plot_log *log;   /* NULL, or a caller-owned record of every panel drawn */
} rbl_plot_options;

rbl_plot_options rbl_plot_options_default(void);

/* ---- panels ---- */

typedef enum rbl_series_style { RBL_STYLE_LINE = 0, RBL_STYLE_POINTS, RBL_STYLE_STEPS, RBL_STYLE_BARS } rbl_series_style;

/* A series, as the first API had it (its fields stay as they are, so positional initialisers keep compiling);
 * colour, style and dashes come from an optional parallel rbl_series_look array of the chart. */
typedef struct rbl_series {
    const double *x, *y;
    size_t count;
    const char *label;   /* legend entry; NULL or "" for none */
    int points;          /* 1: draw as points (the same as style RBL_STYLE_POINTS) */
} rbl_series;

typedef struct rbl_series_look {
    int colour;          /* 0: the k-th palette colour; c > 0: palette colour c - 1 */
    rbl_series_style style;
    int dashed;          /* 1: a dashed line */
} rbl_series_look;

/* A vertical marker at x with a label above the data box (corner numbers). */
typedef struct rbl_marker {
    double x;
    char label[8];
} rbl_marker;

/* A line chart. x/y ranges from the data unless x_max > x_min (y_max > y_min). */
typedef struct rbl_chart {
    const char *title, *xlabel, *ylabel;
    const rbl_series *series;
    size_t series_count;
    const rbl_series_look *looks; /* NULL, or series_count entries */
    const rbl_marker *markers;
    size_t marker_count;
    int equal_axes;  /* 1: the same scale on both axes */
    int zero_line;   /* 1: a horizontal line at y = 0 */
    double x_min, x_max, y_min, y_max;
    int bar_sign_colours; /* bars: red above zero (time lost), green below (gained) */
} rbl_chart;

/* A categorical band over x (the active limit along the lap): code[i] holds on [x[i], x[i+1]). */
typedef struct rbl_band {
    const char *title;
    const double *x;
    const int *code;
    size_t count;
    const char *const *names; /* name of each code */
    size_t name_count;
    void (*colour)(int code, int rgb[3]);
} rbl_band;

/* A track map in ENU metres: the line coloured by a value (colour bar) or a category (legend), both edges,
 * the start line, an arrow in the direction of travel after it, and labels (corner numbers). */
typedef struct rbl_map {
    const char *title;
    const double *x, *y;
    size_t count;
    const double *value;        /* colour by value (NULL: by category, or one colour) */
    const char *value_label;
    double value_lo, value_hi;  /* the colour range when value_hi > value_lo, else the data's */
    int diverging;              /* 1: blue - white - red about the middle of the range (differences) */
    const int *category;        /* colour by category code (gear, active limit) */
    const char *const *category_names;
    size_t category_count;
    void (*category_colour)(int code, int rgb[3]);
    const double *left_x, *left_y, *right_x, *right_y; /* the edges (NULL: none) */
    size_t edge_count;
    int has_start;              /* 1: start line from (start_x[0], start_y[0]) to (start_x[1], start_y[1]) */
    double start_x[2], start_y[2];
    const double *label_x, *label_y; /* label positions */
    const rbl_marker *labels;        /* label texts (x unused) */
    size_t label_count;
} rbl_map;

/* A text table: row 0 is the header; cells are preformatted strings. */
#define RBL_TABLE_ROWS 41
#define RBL_TABLE_COLS 10
#define RBL_TABLE_CELL 40
typedef struct rbl_table {
    char title[128];
    int rows, cols;
    char cell[RBL_TABLE_ROWS][RBL_TABLE_COLS][RBL_TABLE_CELL];
} rbl_table;

/* Start a table with a title and column names (NULL-terminated list). */
void rbl_table_init(rbl_table *t, const char *title, const char *const *header);
/* Append a row of preformatted cells (NULL-terminated list); returns 0, or -1 when the table is full. */
int rbl_table_add(rbl_table *t, const char *const *cells);
/* Set cell (row, col), printf-style; rows beyond the last are added. */
void rbl_table_set(rbl_table *t, int row, int col, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

/* The table as CSV (atomic): the header row, then the cells, quoted when they hold a comma. */
rbl_status rbl_table_write_csv(const rbl_table *t, const char *path, rbl_error *err);

typedef enum rbl_panel_kind { RBL_PANEL_CHART = 0, RBL_PANEL_STACK, RBL_PANEL_MAP, RBL_PANEL_TABLE } rbl_panel_kind;

/* One panel: a chart; a stack of charts[0..chart_count) (the first taller) over an optional band, all
 * on the x range of the first chart; a map; or a table. */
typedef struct rbl_panel {
    rbl_panel_kind kind;
    const rbl_chart *charts;
    size_t chart_count;
    const rbl_band *band;
    const rbl_map *map;
    const rbl_table *table;
} rbl_panel;

/* A rectangle of the page in normalised coordinates (0..1, y up). */
typedef struct rbl_rect {
    double x0, x1, y0, y1;
} rbl_rect;

/* A page being drawn. */
typedef struct rbl_page {
    char path[1024], tmp[1100];
    rbl_plot_options options;
    double scale; /* character size relative to a 1000 x 650 page */
} rbl_page;

rbl_status rbl_page_begin(rbl_page *page, const char *path, const rbl_plot_options *options, rbl_error *err);
void rbl_page_panel(rbl_page *page, const rbl_panel *panel, rbl_rect where);
/* Free text at (x, y) of the page, left-justified; size relative to the default character height. */
void rbl_page_text(rbl_page *page, double x, double y, double size, const char *text);
/* Close the page and rename it over its path. */
rbl_status rbl_page_end(rbl_page *page, rbl_error *err);

/* A file holding one panel. */
rbl_status rbl_plot_panel(const char *path, const rbl_plot_options *options, const rbl_panel *panel, rbl_error *err);
rbl_status rbl_plot_chart(const char *path, const rbl_plot_options *options, const rbl_chart *chart, rbl_error *err);

/* ---- the first API, kept for callers: a line chart of up to 16 series, a map coloured by c ---- */
rbl_status rbl_plot_lines(const char *path, rbl_plot_format format, const char *title, const char *xlabel,
                          const char *ylabel, const rbl_series *series, size_t series_count, rbl_error *err);
rbl_status rbl_plot_map(const char *path, rbl_plot_format format, const char *title, const double *x, const double *y,
                        const double *c, size_t count, const char *clabel, rbl_error *err);

/* A tornado chart: one row per entry (the first at the top) with a bar from 0 to lo[k] and one from 0 to hi[k]
 * (NaN: no bar), labelled labels[k]; lo_label / hi_label name the two bars in the legend. */
rbl_status rbl_plot_tornado(const char *path, rbl_plot_format format, const char *title, const char *xlabel,
                            const char *const *labels, const double *lo, const double *hi, size_t count,
                            const char *lo_label, const char *hi_label, rbl_error *err);

#ifdef __cplusplus
}
#endif
#endif
