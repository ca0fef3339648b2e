#define _POSIX_C_SOURCE 200809L
#include "rbl_plot.h"

#include <math.h>
#include <plplot/plplot.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int rbl_plot_format_parse(const char *s, rbl_plot_format *out) {
    if (strcmp(s, "png") == 0) *out = RBL_PLOT_PNG;
    else if (strcmp(s, "svg") == 0) *out = RBL_PLOT_SVG;
    else if (strcmp(s, "pdf") == 0) *out = RBL_PLOT_PDF;
    else return -1;
    return 0;
}

const char *rbl_plot_extension(rbl_plot_format f) {
    return f == RBL_PLOT_SVG ? "svg" : (f == RBL_PLOT_PDF ? "pdf" : "png");
}

static const char *device(rbl_plot_format f) {
    return f == RBL_PLOT_SVG ? "svgcairo" : (f == RBL_PLOT_PDF ? "pdfcairo" : "pngcairo");
}

/* Start a new PLplot stream writing to tmp; white background, width x height px. */
static void begin_sized(const char *tmp, rbl_plot_format f, int width, int height) {
    PLINT strm;
    char geometry[32];
    snprintf(geometry, sizeof geometry, "%dx%d", width, height);
    plmkstrm(&strm);
    plsdev(device(f));
    plsfnam(tmp);
    plsetopt("geometry", geometry);
    plscolbg(255, 255, 255);
    plscol0(1, 0, 0, 0);       /* axes: black */
    plscol0(2, 31, 119, 180);  /* series colours */
    plscol0(3, 214, 39, 40);
    plscol0(4, 44, 160, 44);
    plscol0(5, 255, 127, 14);
    plscol0(6, 148, 103, 189);
    plscol0(7, 140, 86, 75);
    plscol0(8, 227, 119, 194);
    plscol0(9, 127, 127, 127);
    plscol0(15, 200, 200, 200);
    plinit();
    plfontld(1);
}

static void begin(const char *tmp, rbl_plot_format f) { begin_sized(tmp, f, 1000, 650); }

static rbl_status finish(const char *tmp, const char *path, rbl_error *err) {
    plend1();
    FILE *f = fopen(tmp, "rb");
    long size = 0;
    if (f) {
        fseek(f, 0, SEEK_END);
        size = ftell(f);
        fclose(f);
    }
    if (size <= 0) {
        unlink(tmp);
        return rbl_error_set(err, RBL_ERR_IO, path, -1, "a writable location", "the plot could not be written");
    }
    if (rename(tmp, path) != 0) {
        unlink(tmp);
        return rbl_error_set(err, RBL_ERR_IO, path, -1, "a writable location", "cannot rename the plot");
    }
    return RBL_OK;
}

static void range(const double *v, size_t n, double *lo, double *hi) {
    for (size_t i = 0; i < n; ++i) {
        if (!isfinite(v[i])) continue;
        if (v[i] < *lo) *lo = v[i];
        if (v[i] > *hi) *hi = v[i];
    }
}

static void pad(double *lo, double *hi) {
    if (!isfinite(*lo) || !isfinite(*hi)) {
        *lo = 0.0;
        *hi = 1.0;
    }
    double d = *hi - *lo;
    if (d <= 0.0) d = fabs(*hi) > 0 ? fabs(*hi) * 0.1 : 1.0;
    *lo -= 0.05 * d;
    *hi += 0.05 * d;
}

rbl_status rbl_plot_lines(const char *path, rbl_plot_format format, const char *title, const char *xlabel,
                          const char *ylabel, const rbl_series *series, size_t count, rbl_error *err) {
    char tmp[1100];
    snprintf(tmp, sizeof tmp, "%s.tmp.%ld", path, (long)getpid());
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    for (size_t k = 0; k < count; ++k) {
        range(series[k].x, series[k].count, &x0, &x1);
        range(series[k].y, series[k].count, &y0, &y1);
    }
    pad(&x0, &x1);
    pad(&y0, &y1);
    begin(tmp, format);
    plcol0(1);
    plschr(0.0, 0.8);
    plenv(x0, x1, y0, y1, 0, 2);
    pllab(xlabel, ylabel, title);
    PLINT opt[8], lcol[8], lsty[8];
    PLFLT lwid[8];
    const char *text[8];
    size_t nl = count < 8 ? count : 8;
    for (size_t k = 0; k < nl; ++k) {
        const rbl_series *s = &series[k];
        PLFLT *xs = malloc(s->count * sizeof *xs), *ys = malloc(s->count * sizeof *ys);
        if (xs && ys) {
            for (size_t i = 0; i < s->count; ++i) {
                xs[i] = s->x[i];
                ys[i] = s->y[i];
            }
            plcol0((PLINT)(2 + k));
            plwidth(1.6);
            if (s->points)
                plstring((PLINT)s->count, xs, ys, ".");
            else
                plline((PLINT)s->count, xs, ys);
        }
        free(xs);
        free(ys);
        opt[k] = s->points ? PL_LEGEND_SYMBOL : PL_LEGEND_LINE;
        lcol[k] = (PLINT)(2 + k);
        lsty[k] = 1;
        lwid[k] = 1.6;
        text[k] = s->label ? s->label : "";
    }
    PLFLT lw, lh;
    PLINT tcol[8];
    PLFLT tscale = 0.7;
    for (size_t k = 0; k < nl; ++k) tcol[k] = 1;
    const char *sym[8];
    PLINT scol[8], snum[8];
    PLFLT sscale[8];
    for (size_t k = 0; k < nl; ++k) {
        sym[k] = ".";
        scol[k] = (PLINT)(2 + k);
        snum[k] = 3;
        sscale[k] = 2.0;
    }
    if (nl > 0)
        pllegend(&lw, &lh, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX, PL_POSITION_TOP | PL_POSITION_RIGHT | PL_POSITION_INSIDE,
                 0.01, 0.01, 0.1, 0, 1, 1, 0, 0, (PLINT)nl, opt, 1.0, tscale, 2.0, 0.0, tcol, text, NULL, NULL, NULL,
                 NULL, lcol, lsty, lwid, scol, sscale, snum, sym);
    return finish(tmp, path, err);
}

rbl_status rbl_plot_map(const char *path, rbl_plot_format format, const char *title, const double *x, const double *y,
                        const double *c, size_t n, const char *clabel, rbl_error *err) {
    char tmp[1100];
    snprintf(tmp, sizeof tmp, "%s.tmp.%ld", path, (long)getpid());
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY, c0 = INFINITY, c1 = -INFINITY;
    range(x, n, &x0, &x1);
    range(y, n, &y0, &y1);
    range(c, n, &c0, &c1);
    pad(&x0, &x1);
    pad(&y0, &y1);
    if (!(c1 > c0)) c1 = c0 + 1.0;
    begin(tmp, format);
    plcol0(1);
    plschr(0.0, 0.8);
    plenv(x0, x1, y0, y1, 1, 0);
    char lab[256];
    snprintf(lab, sizeof lab, "%s (colour: %s, blue low, red high)", title, clabel);
    pllab("x east [m]", "y north [m]", lab);
    /* colour map 1: blue -> red */
    PLFLT pos[2] = {0.0, 1.0}, r[2] = {0.1, 0.9}, g[2] = {0.2, 0.1}, b[2] = {0.9, 0.1};
    plscmap1l(1, 2, pos, r, g, b, NULL);
    plwidth(3.0);
    for (size_t i = 0; i + 1 < n; ++i) {
        PLFLT xs[2] = {x[i], x[i + 1]}, ys[2] = {y[i], y[i + 1]};
        plcol1((0.5 * (c[i] + c[i + 1]) - c0) / (c1 - c0));
        plline(2, xs, ys);
    }
    /* colour bar */
    PLFLT cw, ch;
    PLINT cont_color = 0;
    PLFLT cont_width = 0;
    PLINT n_labels = 1, label_opts[1] = {PL_COLORBAR_LABEL_BOTTOM};
    const char *labels[1] = {clabel};
    PLINT n_axes = 1;
    const char *axis_opts[1] = {"bcvtm"};
    PLFLT ticks[1] = {0.0};
    PLINT sub_ticks[1] = {0};
    PLINT n_values[1] = {2};
    PLFLT vals[2] = {c0, c1};
    PLFLT *values[1] = {vals};
    plcol0(1);
    plcolorbar(&cw, &ch, PL_COLORBAR_GRADIENT | PL_COLORBAR_SHADE_LABEL, PL_POSITION_RIGHT | PL_POSITION_INSIDE, 0.02,
               0.1, 0.03, 0.5, 0, 1, 1, 0.0, 0.0, cont_color, cont_width, n_labels, label_opts, labels, n_axes,
               axis_opts, ticks, sub_ticks, n_values, (const PLFLT *const *)values);
    return finish(tmp, path, err);
}

rbl_status rbl_plot_tornado(const char *path, rbl_plot_format format, const char *title, const char *xlabel,
                            const char *const *labels, const double *lo, const double *hi, size_t count,
                            const char *lo_label, const char *hi_label, rbl_error *err) {
    char tmp[1100];
    snprintf(tmp, sizeof tmp, "%s.tmp.%ld", path, (long)getpid());
    /* the x range covers every bar and zero */
    double x0 = 0.0, x1 = 0.0;
    range(lo, count, &x0, &x1);
    range(hi, count, &x0, &x1);
    pad(&x0, &x1);
    double n = count > 0 ? (double)count : 1.0;
    /* 28 px per row, at least 420 px; 120 px below the bars for the axis, its label and the legend */
    int height = 180 + 28 * (int)n;
    if (height < 420) height = 420;
    double bottom = 120.0 / height, top = 60.0 / height;
    begin_sized(tmp, format, 1000, height);
    plcol0(1);
    /* PLplot scales text with the page height: keep the 650 px plots' text size on a taller page */
    double chr = 0.7 * 650.0 / height;
    if (chr > 0.8) chr = 0.8;
    plschr(0.0, chr);
    pladv(0);
    plvpor(0.36, 0.97, bottom, 1.0 - top);
    plwind(x0, x1, 0.0, n);
    plbox("bcgnst", 0.0, 0, "bc", 0.0, 0);
    pllab(xlabel, "", title);
    /* one row per parameter, the first at the top: the change at value - step and at value + step */
    for (size_t k = 0; k < count; ++k) {
        double yc = n - (double)k - 0.5;
        double v[2] = {lo[k], hi[k]};
        for (int side = 0; side < 2; ++side) {
            if (!isfinite(v[side])) continue;
            double y0 = side == 0 ? yc : yc - 0.38, y1 = side == 0 ? yc + 0.38 : yc;
            PLFLT xs[4] = {0.0, v[side], v[side], 0.0}, ys[4] = {y0, y0, y1, y1};
            plcol0(side == 0 ? 2 : 3);
            plfill(4, xs, ys);
        }
        plcol0(1);
        plmtex("lv", 1.0, yc / n, 1.0, labels[k]);
    }
    /* the zero line */
    PLFLT zx[2] = {0.0, 0.0}, zy[2] = {0.0, n};
    plcol0(1);
    plwidth(1.5);
    plline(2, zx, zy);
    /* the legend */
    PLINT opt[2] = {PL_LEGEND_COLOR_BOX, PL_LEGEND_COLOR_BOX}, tcol[2] = {1, 1}, bcol[2] = {2, 3}, bpat[2] = {0, 0};
    PLFLT bscale[2] = {0.8, 0.8}, bwid[2] = {1.0, 1.0}, lw, lh;
    const char *text[2] = {lo_label, hi_label};
    /* the legend in one row under the axis label, outside the bars */
    double below = 78.0 / (height * (1.0 - bottom - top));
    pllegend(&lw, &lh, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX, PL_POSITION_BOTTOM | PL_POSITION_OUTSIDE, 0.0,
             below, 0.06, 0, 1, 1, 1, 2, 2, opt, 1.0, chr, 2.0, 0.0, tcol, text, bcol, bpat, bscale, bwid, NULL, NULL,
             NULL, NULL, NULL, NULL, NULL);
    return finish(tmp, path, err);
}
