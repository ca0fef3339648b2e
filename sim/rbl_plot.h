/* Plots through PLplot's Cairo drivers (pngcairo, svgcairo, pdfcairo): line charts of channels against
 * distance, g-g scatter/outline charts, and a track map coloured by a channel. Each plot is written to a
 * temporary file and renamed, so a failed run leaves no partial picture.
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

/* One series of a line chart; the arrays are the caller's, read during the call. */
typedef struct rbl_series {
    const double *x, *y; /* count values each */
    size_t count;        /* points */
    const char *label;   /* legend text; NULL: none */
    int points; /* 1: draw as points instead of a line */
} rbl_series;

/* Line chart of series[series_count] (up to 8 are drawn, with a legend) to path, with a title and axis
 * labels (PLplot text; not NULL). Atomic; RBL_ERR_IO when the file cannot be written. */
rbl_status rbl_plot_lines(const char *path, rbl_plot_format format, const char *title, const char *xlabel,
                          const char *ylabel, const rbl_series *series, size_t series_count, rbl_error *err);

/* Map of the points (x[i], y[i]), i < count, coloured by c[i] (a colour bar labelled clabel), with equal
 * axis scales, to path. Atomic; RBL_ERR_IO when the file cannot be written. */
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
