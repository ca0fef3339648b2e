/* Private to the rbl_plot*.c files: colour indices of PLplot's map 0 and the panel drawers. */
#ifndef RBL_PLOT_INTERNAL_H
#define RBL_PLOT_INTERNAL_H

#include "rbl_plplot.h"

#include "rbl_plot.h"

/* shared between the module's files, not exported from the shared library (not declared in an installed
 * header, so a downstream program could not call them anyway) */
#if defined(__GNUC__)
#define PLOT_HIDDEN __attribute__((visibility("hidden")))
#else
#define PLOT_HIDDEN
#endif

enum {
    RBL_COL_BG = 0,
    RBL_COL_AXES = 1,
    RBL_COL_SERIES = 2, /* 2 .. 11: the palette */
    RBL_COL_GRID = 12,
    RBL_COL_MUTED = 13,
    RBL_COL_DYN = 14, /* set just before use: categories, bar signs */
    RBL_COL_DYN2 = 15,
    RBL_COL_LEGEND = 16, /* 16 .. 31: colours of a categorical legend */
    RBL_COL_COUNT = 32
};

/* The margins of a chart inside its rectangle (normalised page units) and what it draws of its frame. */
typedef struct rbl_chart_layout {
    double left, right, bottom, top;
    int xlabels;          /* 1: x tick numbers and the x label */
    int title;            /* 1: the title above the box */
    const double *xrange; /* shared x range [2], or NULL: from the data */
    double legend_size;   /* legend text relative to its default (1: as designed) */
} rbl_chart_layout;

PLOT_HIDDEN void rbl_plot_set_rgb(int index, const int rgb[3]);
PLOT_HIDDEN void rbl_plot_text_escape(const char *in, char *out, size_t size);
/* Character height at relative size rel, as fractions of the page width (cw) and height (ch). */
PLOT_HIDDEN void rbl_plot_char_size(const rbl_page *p, double rel, double *cw, double *ch);
PLOT_HIDDEN rbl_plot_record *rbl_plot_new_record(rbl_page *p, const char *kind, const char *title,
                                                 const char *xlabel, const char *ylabel);
/* The default layout of a chart alone in r. */
PLOT_HIDDEN rbl_chart_layout rbl_plot_chart_layout(const rbl_page *p, const rbl_chart *c, rbl_rect r);
PLOT_HIDDEN void rbl_plot_draw_chart(rbl_page *p, const rbl_chart *c, rbl_rect r, const rbl_chart_layout *layout,
                                     int xlabels, int title);
PLOT_HIDDEN void rbl_plot_draw_stack(rbl_page *p, const rbl_panel *panel, rbl_rect r);
PLOT_HIDDEN void rbl_plot_draw_map(rbl_page *p, const rbl_map *m, rbl_rect r);
PLOT_HIDDEN void rbl_plot_draw_table(rbl_page *p, const rbl_table *t, rbl_rect r, double size);
/* The height (normalised page units) a table takes at text size size. */
PLOT_HIDDEN double rbl_plot_table_height(const rbl_page *p, const rbl_table *t, double size);
/* A legend outside the right edge of the current viewport: n entries with PL_LEGEND_* options, colours, line
 * styles (NULL: solid) and texts, at size times the legend's default text. */
PLOT_HIDDEN void rbl_plot_legend(const rbl_page *p, int n, const PLINT *opt, const PLINT *colour,
                                 const PLINT *style, const char *const *text, int columns, double size);

#endif
