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

/* The unit system of a run's plots, tables and reports (distances m, times s and angles degrees in both). */
typedef enum rbl_units {
    RBL_UNITS_KMH = 0, /* speeds in km/h, accelerations in g (9.80665 m/s^2); the default */
    RBL_UNITS_SI       /* speeds in m/s, accelerations in m/s^2 */
} rbl_units;

/* Parse "kmh" or "si" into *out; returns 0 on success, -1 for another text (*out unchanged). */
int rbl_units_parse(const char *s, rbl_units *out);
/* The name rbl_units_parse reads, "kmh" or "si": a static string. */
const char *rbl_units_name(rbl_units u);
/* A speed in m/s in the plot's unit (x 3.6 for km/h). */
double rbl_units_speed(rbl_units u, double v_mps);
/* The speed unit of u for labels, "km/h" or "m/s": a static string. */
const char *rbl_units_speed_label(rbl_units u);
/* An acceleration in m/s^2 in the plot's unit (g = 9.80665 m/s^2, or m/s^2). */
double rbl_units_accel(rbl_units u, double a_mps2);
/* The acceleration unit of u for labels, "g" or "m/s^2": a static string. */
const char *rbl_units_accel_label(rbl_units u);

/* Appended to an axis label whose quantity is positive to the left (file convention, MODEL.md §0.5). */
#define RBL_PLOT_LEFT " (left +)"

/* Series colour k (0, 1, ...; cycles through ten) as 0-255 RGB. */
void rbl_plot_colour(int k, int rgb[3]);
/* Colour of an active-limit code (rbl_limit: 0 none .. 7 contact). */
void rbl_plot_limit_colour(int limit, int rgb[3]);

/* ---- what was drawn (for tests) ---- */

/* The most series a chart's legend lists and a record describes (a chart may hold more: they are drawn). */
#define RBL_PLOT_MAX_SERIES 16
/* What one panel drew, appended to the options' log by every panel drawn (the tests compare it). */
typedef struct rbl_plot_record {
    char file[256];          /* the page's file */
    char kind[16];           /* "chart", "band", "map", "table" */
    char title[128];         /* the panel's title ("" for none), truncated */
    char xlabel[96];         /* the x axis label, truncated */
    char ylabel[96];         /* the y axis label, truncated */
    double x0, x1, y0, y1;   /* axis ranges drawn */
    int series_count;        /* series described in points and labels (at most RBL_PLOT_MAX_SERIES) */
    size_t points[RBL_PLOT_MAX_SERIES];  /* finite points drawn per series (rows of a table) */
    char labels[RBL_PLOT_MAX_SERIES][64]; /* legend entries (a map: its elements) */
    int marker_count;        /* vertical markers (corners), map labels, table columns */
    int legend_outside;      /* 1 when a legend or colour bar was drawn, outside the data box */
} rbl_plot_record;

/* The most records a log keeps; panels drawn after it is full are not recorded. */
#define RBL_PLOT_LOG_MAX 64
/* A caller-owned record of the panels drawn (zero it before use; the plots append, never allocate). */
typedef struct rbl_plot_log {
    size_t count;                             /* records in use */
    rbl_plot_record record[RBL_PLOT_LOG_MAX]; /* in drawing order */
} rbl_plot_log;

/* How plots are written; start from rbl_plot_options_default(). */
typedef struct rbl_plot_options {
    rbl_plot_format format;  /* file format of each page */
    rbl_units units;         /* unit system of speeds and accelerations */
    int width, height;   /* page size in pixels (points for PDF); 0: 1000 x 650 */
    double text_scale;   /* character size relative to the default; 0: from the page size */
    rbl_plot_log *log;   /* NULL, or a caller-owned record of every panel drawn */
} rbl_plot_options;

/* The defaults, by value: PNG, RBL_UNITS_KMH, 1000 x 650, text scaled to the page, no log. */
rbl_plot_options rbl_plot_options_default(void);

/* ---- panels ---- */

/* How a series is drawn. Non-finite points are skipped in every style (a line breaks there). */
typedef enum rbl_series_style {
    RBL_STYLE_LINE = 0, /* a polyline through the points */
    RBL_STYLE_POINTS,   /* a symbol at each point */
    RBL_STYLE_STEPS,    /* a staircase: y[i] held until x[i+1] */
    RBL_STYLE_BARS      /* a bar from 0 to y[i] at each x[i], 80 % of the closest x spacing wide */
} rbl_series_style;

/* A series, as the first API had it (its fields stay as they are, so positional initialisers keep compiling);
 * colour, style and dashes come from an optional parallel rbl_series_look array of the chart. */
typedef struct rbl_series {
    const double *x, *y;  /* count values each, in the chart's axis units (borrowed, not copied) */
    size_t count;         /* points in x and y */
    const char *label;   /* legend entry; NULL or "" for none */
    int points;          /* 1: draw as points (the same as style RBL_STYLE_POINTS) */
} rbl_series;

/* How series k of a chart looks (rbl_chart.looks); a zeroed look is the k-th palette colour, solid line. */
typedef struct rbl_series_look {
    int colour;          /* 0: the k-th palette colour; c > 0: palette colour c - 1 */
    rbl_series_style style; /* ignored when the series' points flag is set (then points) */
    int dashed;          /* 1: a dashed line */
} rbl_series_look;

/* A vertical marker at x with a label above the data box (corner numbers). */
typedef struct rbl_marker {
    double x;       /* position on the chart's x axis (a map's labels: unused) */
    char label[8];  /* the text, at most 7 characters */
} rbl_marker;

/* A line chart. x/y ranges from the data unless x_max > x_min (y_max > y_min). */
typedef struct rbl_chart {
    const char *title;   /* above the box; NULL or "" for none */
    const char *xlabel;  /* x axis label with its unit; NULL or "" for none */
    const char *ylabel;  /* y axis label with its unit; NULL or "" for none */
    const rbl_series *series; /* series_count series, drawn in order (borrowed) */
    size_t series_count; /* entries of series */
    const rbl_series_look *looks; /* NULL, or series_count entries */
    const rbl_marker *markers;    /* marker_count vertical markers, or NULL */
    size_t marker_count; /* entries of markers */
    int equal_axes;  /* 1: the same scale on both axes */
    int zero_line;   /* 1: a horizontal line at y = 0 */
    double x_min;        /* x range when x_max > x_min, else the data's */
    double x_max;        /* see x_min */
    double y_min;        /* y range when y_max > y_min, else the data's */
    double y_max;        /* see y_min */
    int bar_sign_colours; /* bars: red above zero (time lost), green below (gained) */
} rbl_chart;

/* A categorical band over x (the active limit along the lap): code[i] holds on [x[i], x[i+1]). */
typedef struct rbl_band {
    const char *title;        /* the band's y label, e.g. "limit" */
    const double *x;          /* count positions, increasing, on the x axis of the stack above it */
    const int *code;          /* count category codes, 0 to 31 (the last holds at x[count-1] only) */
    size_t count;             /* entries of x and code */
    const char *const *names; /* name of each code */
    size_t name_count;        /* entries of names; codes at or beyond it are drawn but not in the legend */
    void (*colour)(int code, int rgb[3]); /* fills rgb (0-255) with the colour of code; required */
} rbl_band;

/* A track map in ENU metres: the line coloured by a value (colour bar) or a category (legend), both edges,
 * the start line, an arrow in the direction of travel after it, and labels (corner numbers). */
typedef struct rbl_map {
    const char *title;          /* above the map; NULL or "" for none */
    const double *x, *y;        /* m, ENU east and north of the line's count points */
    size_t count;               /* points of the line (and of value or category) */
    const double *value;        /* colour by value (NULL: by category, or one colour) */
    const char *value_label;    /* the colour bar's label, with the value's unit */
    double value_lo, value_hi;  /* the colour range when value_hi > value_lo, else the data's */
    int diverging;              /* 1: blue - white - red about the middle of the range (differences) */
    const int *category;        /* colour by category code (gear, active limit) */
    const char *const *category_names; /* legend name of each code 0 .. category_count - 1 */
    size_t category_count;      /* entries of category_names; codes 0 to 31 that occur are in the legend */
    void (*category_colour)(int code, int rgb[3]); /* fills rgb (0-255) for a code; required with category */
    const double *left_x, *left_y, *right_x, *right_y; /* the edges (NULL: none) */
    size_t edge_count;          /* points of each edge (fewer than 2: no edges drawn) */
    int has_start;              /* 1: start line from (start_x[0], start_y[0]) to (start_x[1], start_y[1]) */
    double start_x[2];          /* m, east of the start line's two ends */
    double start_y[2];          /* m, north of the start line's ends */
    const double *label_x, *label_y; /* label positions */
    const rbl_marker *labels;        /* label texts (x unused) */
    size_t label_count;         /* entries of label_x, label_y and labels */
} rbl_map;

/* The most rows of a table, the header row included (a header and 40 rows). */
#define RBL_TABLE_ROWS 41
/* The most columns of a table; cells beyond are dropped. */
#define RBL_TABLE_COLS 10
/* The size of a cell's buffer: text beyond 39 bytes is truncated. */
#define RBL_TABLE_CELL 40
/* A text table: row 0 is the header; cells are preformatted strings. Held by value (no allocation, nothing to free; about 16 kB: keep large ones off small stacks). */
typedef struct rbl_table {
    char title[128];  /* drawn above the table ("" for none), truncated to 127 bytes */
    int rows;         /* rows in use, the header included */
    int cols;         /* columns in use: the widest row */
    char cell[RBL_TABLE_ROWS][RBL_TABLE_COLS][RBL_TABLE_CELL]; /* [row][column], NUL-terminated; unset cells "" */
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

/* What a panel holds (rbl_panel.kind). */
typedef enum rbl_panel_kind {
    RBL_PANEL_CHART = 0, /* charts[0] alone */
    RBL_PANEL_STACK,     /* charts[0 .. chart_count) stacked over band (may be NULL) */
    RBL_PANEL_MAP,       /* map */
    RBL_PANEL_TABLE      /* table */
} rbl_panel_kind;

/* One panel: a chart; a stack of charts[0..chart_count) (the first taller) over an optional band, all
 * on the x range of the first chart; a map; or a table. */
typedef struct rbl_panel {
    rbl_panel_kind kind;      /* which of the members below is drawn */
    const rbl_chart *charts;  /* chart and stack: chart_count charts (borrowed) */
    size_t chart_count;       /* entries of charts; 0 draws nothing */
    const rbl_band *band;     /* stack: the band under the charts, or NULL */
    const rbl_map *map;       /* map: the map (NULL draws nothing) */
    const rbl_table *table;   /* table: the table (NULL draws nothing) */
} rbl_panel;

/* A rectangle of the page in normalised coordinates (0..1, y up). */
typedef struct rbl_rect {
    double x0, x1;  /* left and right edges, 0 (the page's left) to 1 */
    double y0, y1;  /* bottom and top edges, 0 (the page's bottom) to 1 */
} rbl_rect;

/* A page being drawn: a caller-owned struct between rbl_page_begin and rbl_page_end (no allocation of its own;
 * PLplot's stream is open in between). */
typedef struct rbl_page {
    char path[1024];  /* the file the page is renamed to at the end */
    char tmp[1100];   /* the temporary file drawn into: path + ".tmp." + the process id */
    rbl_plot_options options; /* a copy of the options it was begun with */
    double scale; /* character size relative to a 1000 x 650 page */
} rbl_page;

/* Begin a page for path (*page overwritten) in the options' format and size (options NULL: the defaults),
 * drawing into a temporary file beside path. A path of 1024 characters or more is an RBL_ERR_USAGE error
 * (nothing is then open). A page begun with RBL_OK must be ended with rbl_page_end. */
rbl_status rbl_page_begin(rbl_page *page, const char *path, const rbl_plot_options *options, rbl_error *err);
/* Draw panel into the rectangle where of the page (legends and colour bars inside it, to the right of the
 * data box), and append its record to the options' log. A panel whose member for its kind is missing draws
 * nothing. */
void rbl_page_panel(rbl_page *page, const rbl_panel *panel, rbl_rect where);
/* Free text at (x, y) of the page, left-justified; size relative to the default character height. */
void rbl_page_text(rbl_page *page, double x, double y, double size, const char *text);
/* Close the page and rename it over its path. An empty or unwritable temporary file, or a failed rename, is an
 * RBL_ERR_IO error naming path; the temporary file is then removed and path is left as it was. */
rbl_status rbl_page_end(rbl_page *page, rbl_error *err);

/* A file holding one panel over the whole page (a table alone gets a margin and larger text); options NULL:
 * the defaults. The errors of rbl_page_begin and rbl_page_end. */
rbl_status rbl_plot_panel(const char *path, const rbl_plot_options *options, const rbl_panel *panel, rbl_error *err);
/* A file holding one chart: rbl_plot_panel with an RBL_PANEL_CHART panel. */
rbl_status rbl_plot_chart(const char *path, const rbl_plot_options *options, const rbl_chart *chart, rbl_error *err);

/* ---- the first API, kept for callers: a line chart of up to 16 series, a map coloured by c ---- */
/* A line chart of series[0 .. series_count) with a title and axis labels, in format with the other options at
 * their defaults (the legend lists the first 16 labelled series). Errors as rbl_plot_panel's. */
rbl_status rbl_plot_lines(const char *path, rbl_plot_format format, const char *title, const char *xlabel,
                          const char *ylabel, const rbl_series *series, size_t series_count, rbl_error *err);
/* A track map of the count points (x, y) (m, ENU), coloured by c (count values, NULL: one colour) with a colour
 * bar labelled clabel; no edges, start line or labels. Errors as rbl_plot_panel's. */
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
