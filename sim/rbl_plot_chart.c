/* Plots: line charts (lines, points, steps, bars; markers; legends outside the box), stacks of charts over a
 * categorical band, and text tables. */
#include <math.h>
#include "rbl_plplot.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_plot.h"
#include "rbl_plot_internal.h"

#define LEGEND_TEXT 0.75 /* legend text size relative to the axis labels */

static rbl_series_style style_of(const rbl_chart *c, size_t k) {
    return c->series[k].points ? RBL_STYLE_POINTS : (c->looks ? c->looks[k].style : RBL_STYLE_LINE);
}
static int colour_of(const rbl_chart *c, size_t k) {
    int col = c->looks && c->looks[k].colour > 0 ? c->looks[k].colour - 1 : (int)k;
    return RBL_COL_SERIES + col % 10;
}

static void range(const double *v, size_t n, double *lo, double *hi) {
    for (size_t i = 0; v && i < n; ++i) {
        if (!isfinite(v[i])) continue;
        if (v[i] < *lo) *lo = v[i];
        if (v[i] > *hi) *hi = v[i];
    }
}

static void pad(double *lo, double *hi, double frac) {
    if (!isfinite(*lo) || !isfinite(*hi)) {
        *lo = 0.0;
        *hi = 1.0;
    }
    double d = *hi - *lo;
    if (d <= 0.0) {
        d = fabs(*hi) > 0 ? fabs(*hi) * 0.1 : 1.0;
        *lo -= 0.5 * d;
        *hi += 0.5 * d;
        return;
    }
    *lo -= frac * d;
    *hi += frac * d;
}

static size_t finite_points(const rbl_series *s) {
    size_t k = 0;
    for (size_t i = 0; i < s->count; ++i) k += isfinite(s->x[i]) && isfinite(s->y[i]);
    return k;
}

/* ---- legends ---- */

static size_t legend_entries(const rbl_chart *c) {
    if (c->bar_sign_colours) return 2;
    size_t k = 0;
    for (size_t i = 0; i < c->series_count; ++i) k += c->series[i].label && c->series[i].label[0];
    return k;
}

/* Width (normalised page units) a legend of these texts needs to the right of a box. */
static double legend_width(const rbl_page *p, const char *const *text, size_t n, int columns) {
    double cw, ch;
    rbl_plot_char_size(p, 1.0, &cw, &ch);
    size_t longest = 0;
    for (size_t i = 0; i < n; ++i) longest = strlen(text[i]) > longest ? strlen(text[i]) : longest;
    (void)ch;
    return (double)columns * ((double)longest * 0.62 * LEGEND_TEXT + 6.5) * cw + 1.0 * cw;
}

static size_t chart_legend_texts(const rbl_chart *c, const char **text, size_t max) {
    if (c->bar_sign_colours) {
        text[0] = "time lost (+)";
        text[1] = "time gained (-)";
        return 2;
    }
    size_t k = 0;
    for (size_t i = 0; i < c->series_count && k < max; ++i)
        if (c->series[i].label && c->series[i].label[0]) text[k++] = c->series[i].label;
    return k;
}

void rbl_plot_legend(const rbl_page *p, int n, const PLINT *opt, const PLINT *colour, const PLINT *style,
                     const char *const *text, int columns, double size) {
    if (n <= 0) return;
    enum { M = RBL_PLOT_MAX_SERIES };
    char buf[M][80];
    const char *tx[M];
    PLINT tcol[M], lsty[M], snum[M], bpat[M], cols[M];
    PLFLT lwid[M], sscale[M], bscale[M], bwid[M];
    const char *sym[M];
    int k = n < M ? n : M;
    for (int i = 0; i < k; ++i) {
        rbl_plot_text_escape(text[i], buf[i], sizeof buf[i]);
        tx[i] = buf[i];
        tcol[i] = RBL_COL_AXES;
        lsty[i] = style ? style[i] : 1;
        lwid[i] = 2.0;
        snum[i] = 3;
        sscale[i] = 0.9;
        sym[i] = "\u2022"; /* a filled dot */
        bpat[i] = 0;
        bscale[i] = 0.8;
        bwid[i] = 1.0;
        cols[i] = colour[i];
    }
    PLFLT w, h;
    int nrow = (k + columns - 1) / columns;
    pllegend(&w, &h, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
             PL_POSITION_RIGHT | PL_POSITION_OUTSIDE | PL_POSITION_VIEWPORT, 0.01, 0.0, 0.045,
             RBL_COL_BG, RBL_COL_MUTED, 1, nrow, columns, k, opt, 0.8, 0.8 * p->scale * LEGEND_TEXT * size, 1.6, 0.0, tcol,
             tx, cols, bpat, bscale, bwid, cols, lsty, lwid, cols, sscale, snum, sym);
    plschr(0.0, 0.8 * p->scale);
}

static void draw_chart_legend(const rbl_page *p, const rbl_chart *c, double size) {
    PLINT opt[RBL_PLOT_MAX_SERIES], col[RBL_PLOT_MAX_SERIES], sty[RBL_PLOT_MAX_SERIES];
    const char *text[RBL_PLOT_MAX_SERIES];
    int k = 0;
    for (int i = 0; i < RBL_PLOT_MAX_SERIES; ++i) sty[i] = 1;
    if (c->bar_sign_colours) {
        int red[3] = {214, 39, 40}, green[3] = {44, 160, 44};
        rbl_plot_set_rgb(RBL_COL_DYN, red);
        rbl_plot_set_rgb(RBL_COL_DYN2, green);
        opt[0] = opt[1] = PL_LEGEND_COLOR_BOX;
        col[0] = RBL_COL_DYN;
        col[1] = RBL_COL_DYN2;
        text[0] = "time lost (+)";
        text[1] = "time gained (-)";
        k = 2;
    } else {
        for (size_t i = 0; i < c->series_count && k < RBL_PLOT_MAX_SERIES; ++i) {
            const rbl_series *s = &c->series[i];
            if (!s->label || !s->label[0]) continue;
            rbl_series_style st = style_of(c, i);
            opt[k] = st == RBL_STYLE_POINTS ? PL_LEGEND_SYMBOL : (st == RBL_STYLE_BARS ? PL_LEGEND_COLOR_BOX : PL_LEGEND_LINE);
            col[k] = colour_of(c, i);
            sty[k] = c->looks && c->looks[i].dashed ? 2 : 1;
            text[k] = s->label;
            ++k;
        }
    }
    rbl_plot_legend(p, k, opt, col, sty, text, 1, size);
}

/* ---- layout ---- */

rbl_chart_layout rbl_plot_chart_layout(const rbl_page *p, const rbl_chart *c, rbl_rect r) {
    double cw, ch;
    rbl_plot_char_size(p, 1.0, &cw, &ch);
    rbl_chart_layout l;
    memset(&l, 0, sizeof l);
    l.left = 8.2 * cw; /* tick numbers of six characters and the label */
    l.bottom = (c->xlabel && c->xlabel[0] ? 3.6 : 2.0) * ch;
    l.top = ((c->title && c->title[0]) ? 2.6 : 0.8) * ch + (c->marker_count ? 2.0 * ch : 0.0);
    const char *text[RBL_PLOT_MAX_SERIES];
    size_t n = chart_legend_texts(c, text, RBL_PLOT_MAX_SERIES);
    l.right = n ? legend_width(p, text, n, 1) : 2.0 * cw;
    l.legend_size = 1.0;
    /* never more than 35 % of the rectangle's width for the legend: smaller text instead */
    double wmax = 0.35 * (r.x1 - r.x0);
    if (l.right > wmax) {
        l.legend_size = fmax(0.5, wmax / l.right);
        l.right = wmax;
    }
    l.xlabels = 1;
    l.title = 1;
    return l;
}

/* The viewport of the data box inside r, and the world window (equal scales when asked). */
static void set_box(const rbl_chart_layout *l, rbl_rect r, double *x0, double *x1, double *y0, double *y1, int equal) {
    double vx0 = r.x0 + l->left, vx1 = r.x1 - l->right, vy0 = r.y0 + l->bottom, vy1 = r.y1 - l->top;
    if (vx1 <= vx0 + 0.02) vx1 = vx0 + 0.02;
    if (vy1 <= vy0 + 0.02) vy1 = vy0 + 0.02;
    plvpor(vx0, vx1, vy0, vy1);
    if (equal) {
        PLFLT sx0, sx1, sy0, sy1;
        plgspa(&sx0, &sx1, &sy0, &sy1);
        double wmm = (vx1 - vx0) * (sx1 - sx0), hmm = (vy1 - vy0) * (sy1 - sy0);
        double kx = (*x1 - *x0) / wmm, ky = (*y1 - *y0) / hmm;
        if (kx > ky) {
            double mid = 0.5 * (*y0 + *y1), half = 0.5 * kx * hmm;
            *y0 = mid - half;
            *y1 = mid + half;
        } else {
            double mid = 0.5 * (*x0 + *x1), half = 0.5 * ky * wmm;
            *x0 = mid - half;
            *x1 = mid + half;
        }
    }
    plwind(*x0, *x1, *y0, *y1);
}

static void frame(const char *xopt, const char *yopt) {
    plcol0(RBL_COL_GRID);
    plwidth(0.8);
    plbox("g", 0.0, 0, "g", 0.0, 0);
    plcol0(RBL_COL_AXES);
    plwidth(1.0);
    plbox(xopt, 0.0, 0, yopt, 0.0, 0);
}

static void mtex(const char *side, double disp, double pos, double just, const char *text) {
    char buf[512];
    rbl_plot_text_escape(text, buf, sizeof buf);
    plmtex(side, disp, pos, just, buf);
}

/* ---- series ---- */

static void polyline(const double *x, const double *y, size_t n) {
    PLFLT *xs = malloc(n * sizeof *xs), *ys = malloc(n * sizeof *ys);
    if (!xs || !ys) {
        free(xs);
        free(ys);
        return;
    }
    /* runs of finite points; a NaN breaks the line */
    size_t k = 0;
    for (size_t i = 0; i <= n; ++i) {
        int ok = i < n && isfinite(x[i]) && isfinite(y[i]);
        if (ok) {
            xs[k] = x[i];
            ys[k] = y[i];
            ++k;
        } else {
            if (k > 1) plline((PLINT)k, xs, ys);
            k = 0;
        }
    }
    free(xs);
    free(ys);
}

static void steps(const double *x, const double *y, size_t n) {
    if (n < 2) return;
    double *sx = malloc(2 * n * sizeof *sx), *sy = malloc(2 * n * sizeof *sy);
    if (!sx || !sy) {
        free(sx);
        free(sy);
        return;
    }
    size_t k = 0;
    for (size_t i = 0; i < n; ++i) {
        if (i > 0) {
            sx[k] = x[i];
            sy[k++] = y[i - 1];
        }
        sx[k] = x[i];
        sy[k++] = y[i];
    }
    polyline(sx, sy, k);
    free(sx);
    free(sy);
}

static void points(const double *x, const double *y, size_t n, double scale) {
    plssym(0.0, 0.5 * scale);
    for (size_t i = 0; i < n; ++i) {
        if (!isfinite(x[i]) || !isfinite(y[i])) continue;
        PLFLT px = x[i], py = y[i];
        plpoin(1, &px, &py, 17);
    }
}

static void bars(const rbl_series *s, int colour, int sign_colours, double width, double offset) {
    int red[3] = {214, 39, 40}, green[3] = {44, 160, 44};
    for (size_t i = 0; i < s->count; ++i) {
        if (!isfinite(s->x[i]) || !isfinite(s->y[i])) continue;
        if (sign_colours) {
            rbl_plot_set_rgb(RBL_COL_DYN, s->y[i] > 0 ? red : green);
            plcol0(RBL_COL_DYN);
        } else {
            plcol0(colour);
        }
        double x0 = s->x[i] + offset - 0.5 * width, x1 = x0 + width;
        PLFLT bx[4] = {x0, x1, x1, x0}, by[4] = {0.0, 0.0, s->y[i], s->y[i]};
        plfill(4, bx, by);
    }
}

/* Bar width: 80 % of the closest spacing of the bar series' x values, shared by the bar series side by side. */
static double bar_width(const rbl_chart *c, size_t *bar_count) {
    double dmin = INFINITY;
    *bar_count = 0;
    for (size_t k = 0; k < c->series_count; ++k) {
        const rbl_series *s = &c->series[k];
        if (style_of(c, k) != RBL_STYLE_BARS) continue;
        ++*bar_count;
        for (size_t i = 1; i < s->count; ++i) {
            double d = fabs(s->x[i] - s->x[i - 1]);
            if (d > 0 && d < dmin) dmin = d;
        }
    }
    return isfinite(dmin) ? 0.8 * dmin : 1.0;
}

static void data_range(const rbl_chart *c, double *x0, double *x1, double *y0, double *y1) {
    *x0 = *y0 = INFINITY;
    *x1 = *y1 = -INFINITY;
    int has_bars = 0;
    for (size_t k = 0; k < c->series_count; ++k) {
        range(c->series[k].x, c->series[k].count, x0, x1);
        range(c->series[k].y, c->series[k].count, y0, y1);
        has_bars |= style_of(c, k) == RBL_STYLE_BARS;
    }
    if (has_bars || c->zero_line) {
        *y0 = fmin(*y0, 0.0);
        *y1 = fmax(*y1, 0.0);
    }
    if (has_bars) {
        size_t nb;
        double w = bar_width(c, &nb);
        *x0 -= w;
        *x1 += w;
    }
    if (c->x_max > c->x_min) {
        *x0 = c->x_min;
        *x1 = c->x_max;
    } else {
        pad(x0, x1, has_bars ? 0.0 : 0.0);
    }
    if (c->y_max > c->y_min) {
        *y0 = c->y_min;
        *y1 = c->y_max;
    } else {
        pad(y0, y1, 0.05);
    }
}

static void draw_markers(const rbl_chart *c, double x0, double x1, double y0, double y1, int labels, double scale) {
    if (!c->marker_count) return;
    PLINT mark = 300, space = 600;
    plcol0(RBL_COL_MUTED);
    plwidth(0.8);
    plstyl(1, &mark, &space);
    for (size_t i = 0; i < c->marker_count; ++i) {
        double x = c->markers[i].x;
        if (x < x0 || x > x1) continue;
        pljoin(x, y0, x, y1);
    }
    plstyl(0, NULL, NULL);
    if (!labels) return;
    plschr(0.0, 0.8 * scale * 0.7);
    plcol0(RBL_COL_AXES);
    /* a label that would touch the previous one goes one row up */
    PLFLT vx0, vx1, vy0, vy1, sx0, sx1, sy0, sy1, def, ht;
    plgvpd(&vx0, &vx1, &vy0, &vy1);
    plgspa(&sx0, &sx1, &sy0, &sy1);
    plgchr(&def, &ht);
    double char_w = 0.62 * ht / ((vx1 - vx0) * (sx1 - sx0)), last = -1.0;
    size_t last_len = 0;
    int row = 0;
    for (size_t i = 0; i < c->marker_count; ++i) {
        double x = c->markers[i].x;
        if (x < x0 || x > x1) continue;
        double pos = (x - x0) / (x1 - x0);
        size_t len = strlen(c->markers[i].label);
        row = pos - last < (0.5 * (double)(len + last_len) + 1.0) * char_w ? !row : 0;
        mtex("t", row ? 1.5 : 0.4, pos, 0.5, c->markers[i].label);
        last = pos;
        last_len = len;
    }
    plschr(0.0, 0.8 * scale);
}

static void draw_series(const rbl_page *p, const rbl_chart *c) {
    size_t nb = 0, kb = 0;
    double bw = bar_width(c, &nb);
    for (size_t k = 0; k < c->series_count; ++k) {
        const rbl_series *s = &c->series[k];
        int col = colour_of(c, k);
        plcol0(col);
        plwidth(1.6 * p->scale);
        if (c->looks && c->looks[k].dashed) pllsty(2);
        switch (style_of(c, k)) {
        case RBL_STYLE_POINTS: points(s->x, s->y, s->count, p->scale); break;
        case RBL_STYLE_STEPS: steps(s->x, s->y, s->count); break;
        case RBL_STYLE_BARS:
            bars(s, col, c->bar_sign_colours, bw / (double)nb, ((double)kb - 0.5 * (double)(nb - 1)) * bw / (double)nb);
            ++kb;
            break;
        default: polyline(s->x, s->y, s->count); break;
        }
        pllsty(1);
    }
}

static void record_chart(rbl_page *p, const rbl_chart *c, double x0, double x1, double y0, double y1) {
    rbl_plot_record *r = rbl_plot_new_record(p, "chart", c->title, c->xlabel, c->ylabel);
    if (!r) return;
    r->x0 = x0;
    r->x1 = x1;
    r->y0 = y0;
    r->y1 = y1;
    r->series_count = (int)(c->series_count < RBL_PLOT_MAX_SERIES ? c->series_count : RBL_PLOT_MAX_SERIES);
    for (int k = 0; k < r->series_count; ++k) {
        r->points[k] = finite_points(&c->series[k]);
        snprintf(r->labels[k], sizeof r->labels[k], "%s", c->series[k].label ? c->series[k].label : "");
    }
    r->marker_count = (int)c->marker_count;
    r->legend_outside = legend_entries(c) > 0;
}

void rbl_plot_draw_chart(rbl_page *p, const rbl_chart *c, rbl_rect r, const rbl_chart_layout *layout, int xlabels,
                         int title) {
    rbl_chart_layout l = layout ? *layout : rbl_plot_chart_layout(p, c, r);
    double x0, x1, y0, y1;
    data_range(c, &x0, &x1, &y0, &y1);
    if (l.xrange) {
        x0 = l.xrange[0];
        x1 = l.xrange[1];
    }
    plschr(0.0, 0.8 * p->scale);
    set_box(&l, r, &x0, &x1, &y0, &y1, c->equal_axes);
    frame(xlabels ? "bcnst" : "bcst", "bcnstv");
    if (c->zero_line) {
        plcol0(RBL_COL_MUTED);
        pljoin(x0, 0.0, x1, 0.0);
    }
    draw_markers(c, x0, x1, y0, y1, title, p->scale);
    draw_series(p, c);
    plcol0(RBL_COL_AXES);
    plschr(0.0, 0.8 * p->scale);
    if (xlabels && c->xlabel) mtex("b", 2.8, 0.5, 0.5, c->xlabel);
    if (c->ylabel) {
        /* a label longer than its box gets smaller text */
        PLFLT vx0, vx1, vy0, vy1, sx0, sx1, sy0, sy1, def, ht;
        plgvpd(&vx0, &vx1, &vy0, &vy1);
        plgspa(&sx0, &sx1, &sy0, &sy1);
        plgchr(&def, &ht);
        double need = 0.6 * ht * (double)strlen(c->ylabel), have = (vy1 - vy0) * (sy1 - sy0);
        double f = need > have ? fmax(0.55, have / need) : 1.0;
        plschr(0.0, 0.8 * p->scale * f);
        mtex("l", 5.4 / f, 0.5, 0.5, c->ylabel); /* the offset counts character heights */
        plschr(0.0, 0.8 * p->scale);
    }
    if (title && c->title && c->title[0]) mtex("t", c->marker_count ? 2.7 : 1.0, 0.5, 0.5, c->title);
    draw_chart_legend(p, c, l.legend_size > 0 ? l.legend_size : 1.0);
    record_chart(p, c, x0, x1, y0, y1);
}

/* ---- bands ---- */

static void draw_band(rbl_page *p, const rbl_band *b, rbl_rect r, const rbl_chart_layout *l, const double *xr) {
    double x0 = xr[0], x1 = xr[1], y0 = 0.0, y1 = 1.0;
    set_box(l, r, &x0, &x1, &y0, &y1, 0);
    int present[32] = {0};
    for (size_t i = 0; i + 1 < b->count; ++i) {
        int code = b->code[i];
        size_t j = i;
        while (j + 1 < b->count && b->code[j + 1] == code) ++j;
        int rgb[3];
        b->colour(code, rgb);
        rbl_plot_set_rgb(RBL_COL_DYN, rgb);
        plcol0(RBL_COL_DYN);
        double xa = b->x[i], xb = b->x[j + 1 < b->count ? j + 1 : j];
        PLFLT bx[4] = {xa, xb, xb, xa}, by[4] = {0.0, 0.0, 1.0, 1.0};
        plfill(4, bx, by);
        if (code >= 0 && code < 32) present[code] = 1;
        i = j;
    }
    plschr(0.0, 0.8 * p->scale);
    plcol0(RBL_COL_AXES);
    plbox(l->xlabels ? "bcnst" : "bcst", 0.0, 0, "bc", 0.0, 0);
    if (b->title) mtex("l", 1.0, 0.5, 0.5, b->title);
    /* the legend: the codes that occur, in two columns */
    PLINT opt[RBL_PLOT_MAX_SERIES], col[RBL_PLOT_MAX_SERIES];
    const char *text[RBL_PLOT_MAX_SERIES];
    size_t seen[RBL_PLOT_MAX_SERIES];
    int k = 0;
    for (int code = 0; code < 32 && code < (int)b->name_count && k < 8; ++code) {
        if (!present[code]) continue;
        int rgb[3];
        b->colour(code, rgb);
        rbl_plot_set_rgb(RBL_COL_LEGEND + k, rgb);
        opt[k] = PL_LEGEND_COLOR_BOX;
        col[k] = RBL_COL_LEGEND + k;
        text[k] = b->names[code];
        seen[k] = 0;
        for (size_t j = 0; j < b->count; ++j) seen[k] += b->code[j] == code;
        ++k;
    }
    rbl_plot_legend(p, k, opt, col, NULL, text, 1, l->legend_size > 0 ? l->legend_size : 1.0);
    rbl_plot_record *rec = rbl_plot_new_record(p, "band", b->title, "", b->title);
    if (rec) {
        rec->x0 = x0;
        rec->x1 = x1;
        rec->y0 = 0.0;
        rec->y1 = 1.0;
        rec->series_count = k;
        for (int i = 0; i < k; ++i) {
            snprintf(rec->labels[i], sizeof rec->labels[i], "%s", text[i]);
            rec->points[i] = seen[i];
        }
        rec->legend_outside = k > 0;
    }
}

/* ---- stacks ---- */

void rbl_plot_draw_stack(rbl_page *p, const rbl_panel *panel, rbl_rect r) {
    size_t n = panel->chart_count;
    if (!n) return;
    double cw, ch;
    rbl_plot_char_size(p, 1.0, &cw, &ch);
    /* one layout for every member: the widest legend, so the boxes line up */
    rbl_chart_layout l = rbl_plot_chart_layout(p, &panel->charts[0], r);
    for (size_t k = 1; k < n; ++k) {
        rbl_chart_layout lk = rbl_plot_chart_layout(p, &panel->charts[k], r);
        if (lk.right > l.right) l.right = lk.right;
    }
    if (panel->band) {
        const char *wide[1] = {"top speed "};
        double wb = legend_width(p, wide, 1, 1);
        if (wb > l.right) l.right = fmin(wb, 0.35 * (r.x1 - r.x0));
    }
    double x0, x1, y0, y1;
    data_range(&panel->charts[0], &x0, &x1, &y0, &y1);
    double xr[2] = {x0, x1};
    l.xrange = xr;
    /* heights: the first chart 1.6 times the others, the band a third */
    const double first = n > 2 ? 1.6 : 2.0;
    double total = first + (double)(n - 1) + (panel->band ? 0.35 : 0.0);
    double top_margin = l.top, bottom_margin = 3.6 * ch;
    double usable = (r.y1 - r.y0) - top_margin - bottom_margin;
    double gap = 0.6 * ch, y = r.y1 - top_margin;
    for (size_t k = 0; k < n; ++k) {
        double h = usable * (k == 0 ? first : 1.0) / total;
        int last = k + 1 == n && !panel->band;
        /* the rectangle of chart k: its box from y - h + gap to y, the title margin above the first */
        rbl_chart_layout lk = l;
        lk.top = k == 0 ? top_margin : 0.0;
        lk.bottom = last ? bottom_margin : gap;
        rbl_rect rk = {r.x0, r.x1, last ? r.y0 : y - h, k == 0 ? r.y1 : y};
        lk.xlabels = last;
        rbl_plot_draw_chart(p, &panel->charts[k], rk, &lk, last, k == 0);
        y -= h;
    }
    if (panel->band) {
        rbl_chart_layout lb = l;
        lb.top = 0.0;
        lb.bottom = bottom_margin;
        lb.xlabels = 1;
        rbl_rect rb = {r.x0, r.x1, r.y0, y};
        draw_band(p, panel->band, rb, &lb, xr);
        plcol0(RBL_COL_AXES);
        if (panel->charts[0].xlabel) mtex("b", 2.8, 0.5, 0.5, panel->charts[0].xlabel);
    }
}

/* ---- tables ---- */

double rbl_plot_table_height(const rbl_page *p, const rbl_table *t, double size) {
    double cw, ch;
    rbl_plot_char_size(p, size, &cw, &ch);
    return ((double)(t->rows + (t->title[0] ? 1 : 0)) * 1.55 + 0.5) * ch;
}

void rbl_plot_draw_table(rbl_page *p, const rbl_table *t, rbl_rect r, double size) {
    double cw, ch;
    rbl_plot_char_size(p, size, &cw, &ch);
    /* column widths from the longest cell; shrink the text until the table fits */
    double width[RBL_TABLE_COLS] = {0}, total = 0.0;
    for (int c = 0; c < t->cols; ++c) {
        for (int row = 0; row < t->rows; ++row) width[c] = fmax(width[c], (double)strlen(t->cell[row][c]));
        total += width[c];
    }
    double rows_h = (double)(t->rows + (t->title[0] ? 1 : 0)) * 1.55;
    double fit = fmin((r.x1 - r.x0) / ((total * 0.8 + 2.0 * (double)t->cols) * cw), (r.y1 - r.y0) / (rows_h * ch));
    if (fit < 1.0) {
        size *= fit;
        rbl_plot_char_size(p, size, &cw, &ch);
    }
    plvpor(r.x0, r.x1, r.y0, r.y1);
    plwind(r.x0, r.x1, r.y0, r.y1);
    plcol0(RBL_COL_AXES);
    double y = r.y1 - 1.1 * ch;
    char buf[2 * RBL_TABLE_CELL + 8];
    if (t->title[0]) {
        rbl_plot_text_escape(t->title, buf, sizeof buf);
        plschr(0.0, 0.8 * p->scale * size * 1.1);
        plptex(r.x0, y, 1.0, 0.0, 0.0, buf);
        plschr(0.0, 0.8 * p->scale * size);
        y -= 1.55 * ch;
    }
    for (int row = 0; row < t->rows; ++row) {
        double x = r.x0;
        for (int c = 0; c < t->cols; ++c) {
            double w = (width[c] * 0.8 + 2.0) * cw;
            rbl_plot_text_escape(t->cell[row][c], buf, sizeof buf);
            plcol0(row == 0 ? RBL_COL_MUTED : RBL_COL_AXES);
            if (c == 0) plptex(x, y, 1.0, 0.0, 0.0, buf);
            else plptex(x + w - 0.4 * cw, y, 1.0, 0.0, 1.0, buf);
            x += w;
        }
        if (row == 0) {
            plcol0(RBL_COL_MUTED);
            pljoin(r.x0, y - 0.45 * ch, x, y - 0.45 * ch);
        }
        y -= 1.55 * ch;
    }
    rbl_plot_record *rec = rbl_plot_new_record(p, "table", t->title, "", "");
    if (rec) {
        rec->series_count = 1;
        rec->points[0] = (size_t)(t->rows > 0 ? t->rows - 1 : 0);
        rec->marker_count = t->cols;
        for (int c = 0; c < t->cols && c < RBL_PLOT_MAX_SERIES; ++c)
            snprintf(rec->labels[c], sizeof rec->labels[c], "%s", t->cell[0][c]);
    }
}
