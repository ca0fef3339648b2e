/* Plots: the track map (ENU metres, equal scales): both edges, the line coloured by a value or a category,
 * the start line, the direction of travel and labels (corner numbers). */
#include <math.h>
#include "rbl_plplot.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_plot.h"
#include "rbl_plot_internal.h"

static void extent(const double *v, size_t n, double *lo, double *hi) {
    for (size_t i = 0; v && i < n; ++i)
        if (isfinite(v[i])) {
            *lo = fmin(*lo, v[i]);
            *hi = fmax(*hi, v[i]);
        }
}

/* Colour map 1 for values: dark blue, cyan, yellow, red (slow to fast). */
static void value_colours(int diverging) {
    PLFLT pos[5] = {0.0, 0.3, 0.55, 0.8, 1.0};
    PLFLT r[5] = {0.10, 0.10, 0.95, 0.95, 0.65}, g[5] = {0.15, 0.70, 0.85, 0.35, 0.05}, b[5] = {0.60, 0.85, 0.20, 0.10, 0.10};
    /* differences: dark blue, white at zero, dark red */
    PLFLT dp[5] = {0.0, 0.25, 0.5, 0.75, 1.0};
    PLFLT dr[5] = {0.02, 0.40, 0.90, 0.85, 0.55}, dg[5] = {0.19, 0.60, 0.90, 0.35, 0.0}, db[5] = {0.38, 0.85, 0.90, 0.25, 0.05};
    if (diverging) plscmap1l(1, 5, dp, dr, dg, db, NULL);
    else plscmap1l(1, 5, pos, r, g, b, NULL);
}

/* a polyline of points [i0, i1] of x, y (i1 may be count: the first point again) */
static void run(const double *x, const double *y, size_t count, size_t i0, size_t i1) {
    size_t n = i1 - i0 + 1;
    PLFLT *xs = malloc(n * sizeof *xs), *ys = malloc(n * sizeof *ys);
    if (xs && ys) {
        for (size_t k = 0; k < n; ++k) {
            xs[k] = x[(i0 + k) % count];
            ys[k] = y[(i0 + k) % count];
        }
        plline((PLINT)n, xs, ys);
    }
    free(xs);
    free(ys);
}

static void draw_edges(const rbl_map *m) {
    if (!m->left_x || !m->right_x || m->edge_count < 2) return;
    plcol0(RBL_COL_MUTED);
    plwidth(1.0);
    for (int side = 0; side < 2; ++side) {
        const double *ex = side ? m->right_x : m->left_x, *ey = side ? m->right_y : m->left_y;
        size_t n = m->edge_count;
        /* closed unless the ends are far apart (an open road) */
        int closed = hypot(ex[0] - ex[n - 1], ey[0] - ey[n - 1]) < 50.0;
        run(ex, ey, n, 0, closed ? n : n - 1);
    }
}

/* The line in runs of one colour: 64 levels of the value, or the category. */
static void draw_line(const rbl_map *m, double c0, double c1) {
    plwidth(3.2);
    size_t start = 0;
    int level = -1;
    for (size_t i = 0; i + 1 < m->count; ++i) {
        int l = 0;
        if (m->value) {
            double v = 0.5 * (m->value[i] + m->value[i + 1]);
            l = isfinite(v) ? (int)lround(63.0 * fmin(1.0, fmax(0.0, (v - c0) / (c1 - c0)))) : 0;
        } else if (m->category) {
            l = m->category[i];
        }
        if (i == 0) level = l;
        if (l != level) {
            run(m->x, m->y, m->count, start, i);
            start = i;
        }
        if (l != level || i == 0) {
            level = l;
            if (m->value) {
                plcol1((double)l / 63.0);
            } else if (m->category && m->category_colour) {
                int rgb[3];
                m->category_colour(l, rgb);
                rbl_plot_set_rgb(RBL_COL_DYN, rgb);
                plcol0(RBL_COL_DYN);
            } else {
                plcol0(RBL_COL_SERIES);
            }
        }
    }
    if (m->count > 1) run(m->x, m->y, m->count, start, m->count - 1);
    plwidth(1.0);
}

/* The start line across the track, and an arrowhead of size metres on the line about 4 % of the lap after it. */
static void draw_start(const rbl_map *m, double size, double text_size) {
    if (!m->has_start) return;
    plcol0(RBL_COL_AXES);
    plwidth(4.0);
    /* across the track and as far again beyond each edge, so it shows at the map's scale */
    double wx = m->start_x[1] - m->start_x[0], wy = m->start_y[1] - m->start_y[0];
    PLFLT sx[2] = {m->start_x[0] - wx, m->start_x[1] + wx}, sy[2] = {m->start_y[0] - wy, m->start_y[1] + wy};
    plline(2, sx, sy);
    plwidth(1.0);
    double total = 0.0;
    for (size_t i = 0; i + 1 < m->count; ++i) total += hypot(m->x[i + 1] - m->x[i], m->y[i + 1] - m->y[i]);
    double along = 0.0;
    size_t i = 0;
    for (; i + 2 < m->count && along < 0.04 * total; ++i) along += hypot(m->x[i + 1] - m->x[i], m->y[i + 1] - m->y[i]);
    double dx = m->x[i + 1] - m->x[i], dy = m->y[i + 1] - m->y[i], d = hypot(dx, dy);
    if (!(d > 0.0)) return;
    dx /= d;
    dy /= d;
    PLFLT ax[3] = {m->x[i] + dx * size, m->x[i] - dx * 0.6 * size - dy * 0.55 * size, m->x[i] - dx * 0.6 * size + dy * 0.55 * size};
    PLFLT ay[3] = {m->y[i] + dy * size, m->y[i] - dy * 0.6 * size + dx * 0.55 * size, m->y[i] - dy * 0.6 * size - dx * 0.55 * size};
    plfill(3, ax, ay);
    /* the start line's name, beyond its second end */
    double ox = m->start_x[1] - m->start_x[0], oy = m->start_y[1] - m->start_y[0], ol = hypot(ox, oy);
    if (ol > 0) {
        plschr(0.0, text_size);
        plptex(m->start_x[1] + wx + ox / ol * 0.4 * size, m->start_y[1] + wy + oy / ol * 0.4 * size, 1.0, 0.0,
               ox >= 0 ? 0.0 : 1.0, "start");
    }
}

static void draw_labels(const rbl_map *m, double size) {
    if (!m->labels || !m->label_x) return;
    plcol0(RBL_COL_AXES);
    plschr(0.0, size);
    char buf[32];
    for (size_t i = 0; i < m->label_count; ++i) {
        rbl_plot_text_escape(m->labels[i].label, buf, sizeof buf);
        plptex(m->label_x[i], m->label_y[i], 1.0, 0.0, 0.5, buf);
    }
}

static void value_bar(const rbl_page *p, const rbl_map *m, double c0, double c1) {
    PLFLT cw, chh;
    PLINT n_labels = 1, label_opts[1] = {PL_COLORBAR_LABEL_TOP};
    char lab[128];
    rbl_plot_text_escape(m->value_label ? m->value_label : "", lab, sizeof lab);
    const char *labels[1] = {lab};
    const char *axis_opts[1] = {"bcvtm"};
    PLFLT ticks[1] = {0.0};
    PLINT sub_ticks[1] = {0}, n_values[1] = {2};
    PLFLT vals[2] = {c0, c1};
    PLFLT *values[1] = {vals};
    plcol0(RBL_COL_AXES);
    plschr(0.0, 0.8 * p->scale * 0.8);
    plcolorbar(&cw, &chh, PL_COLORBAR_GRADIENT, PL_POSITION_RIGHT | PL_POSITION_OUTSIDE | PL_POSITION_VIEWPORT, 0.03,
               0.0, 0.03, 0.6, RBL_COL_BG, RBL_COL_AXES, 0, 0.0, 0.0, 0, 0.0, n_labels, label_opts, labels, 1,
               axis_opts, ticks, sub_ticks, n_values, (const PLFLT *const *)values);
}

static int category_legend(const rbl_page *p, const rbl_map *m, char names[][64]) {
    int present[32] = {0}, k = 0;
    for (size_t i = 0; i < m->count; ++i)
        if (m->category[i] >= 0 && m->category[i] < 32) present[m->category[i]] = 1;
    PLINT opt[RBL_PLOT_MAX_SERIES], col[RBL_PLOT_MAX_SERIES];
    const char *text[RBL_PLOT_MAX_SERIES];
    for (int c = 0; c < 32 && k < 16; ++c) {
        if (!present[c] || (size_t)c >= m->category_count) continue;
        int rgb[3];
        m->category_colour(c, rgb);
        rbl_plot_set_rgb(RBL_COL_LEGEND + k, rgb);
        opt[k] = PL_LEGEND_COLOR_BOX;
        col[k] = RBL_COL_LEGEND + k;
        text[k] = m->category_names[c];
        snprintf(names[k], 64, "%s", text[k]);
        ++k;
    }
    rbl_plot_legend(p, k, opt, col, NULL, text, 1, 1.0);
    return k;
}

/* The world window: everything drawn plus 4 %, widened on one axis for equal scales in the box. */
static void map_window(const rbl_map *m, rbl_rect box, double w[4]) {
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    extent(m->x, m->count, &x0, &x1);
    extent(m->y, m->count, &y0, &y1);
    extent(m->left_x, m->left_x ? m->edge_count : 0, &x0, &x1);
    extent(m->right_x, m->right_x ? m->edge_count : 0, &x0, &x1);
    extent(m->left_y, m->left_y ? m->edge_count : 0, &y0, &y1);
    extent(m->right_y, m->right_y ? m->edge_count : 0, &y0, &y1);
    extent(m->label_x, m->label_count, &x0, &x1);
    extent(m->label_y, m->label_count, &y0, &y1);
    if (!isfinite(x0)) x0 = y0 = 0.0, x1 = y1 = 1.0;
    double margin = 0.04 * fmax(x1 - x0, y1 - y0) + 1.0;
    x0 -= margin, x1 += margin, y0 -= margin, y1 += margin;
    PLFLT sx0, sx1, sy0, sy1;
    plgspa(&sx0, &sx1, &sy0, &sy1);
    double wmm = (box.x1 - box.x0) * (sx1 - sx0), hmm = (box.y1 - box.y0) * (sy1 - sy0);
    double kx = (x1 - x0) / wmm, ky = (y1 - y0) / hmm;
    if (kx > ky) {
        double mid = 0.5 * (y0 + y1);
        y0 = mid - 0.5 * kx * hmm, y1 = mid + 0.5 * kx * hmm;
    } else {
        double mid = 0.5 * (x0 + x1);
        x0 = mid - 0.5 * ky * wmm, x1 = mid + 0.5 * ky * wmm;
    }
    w[0] = x0, w[1] = x1, w[2] = y0, w[3] = y1;
}

static void record_map(rbl_page *p, const rbl_map *m, const double w[4], char names[][64], int legend) {
    rbl_plot_record *rec = rbl_plot_new_record(p, "map", m->title, "x east [m]", "y north [m]");
    if (!rec) return;
    rec->x0 = w[0], rec->x1 = w[1], rec->y0 = w[2], rec->y1 = w[3];
    size_t finite = 0;
    for (size_t i = 0; i < m->count; ++i) finite += isfinite(m->x[i]) && isfinite(m->y[i]);
    rec->points[0] = finite;
    snprintf(rec->labels[0], sizeof rec->labels[0], "line coloured by %s",
             m->value ? (m->value_label ? m->value_label : "value") : (m->category ? "category" : "none"));
    int k = 1;
    if (m->left_x && m->right_x) {
        rec->points[k] = m->edge_count;
        snprintf(rec->labels[k++], sizeof rec->labels[0], "left edge");
        rec->points[k] = m->edge_count;
        snprintf(rec->labels[k++], sizeof rec->labels[0], "right edge");
    }
    if (m->has_start) {
        rec->points[k] = 2;
        snprintf(rec->labels[k++], sizeof rec->labels[0], "start line and direction");
    }
    for (int c = 0; c < legend && k < RBL_PLOT_MAX_SERIES; ++c) snprintf(rec->labels[k++], sizeof rec->labels[0], "%.63s", names[c]);
    rec->series_count = k;
    rec->marker_count = (int)m->label_count;
    rec->legend_outside = m->value || legend > 0;
}

void rbl_plot_draw_map(rbl_page *p, const rbl_map *m, rbl_rect r) {
    /* the colour range: the values', or the one asked for */
    double c0 = INFINITY, c1 = -INFINITY;
    extent(m->value, m->value ? m->count : 0, &c0, &c1);
    if (m->value_hi > m->value_lo) c0 = m->value_lo, c1 = m->value_hi;
    if (!(c1 > c0)) c1 = c0 + 1.0;
    /* the layout: a colour bar or legend outside the box, to its right */
    double cw, ch;
    rbl_plot_char_size(p, 1.0, &cw, &ch);
    rbl_chart layout_chart;
    memset(&layout_chart, 0, sizeof layout_chart);
    layout_chart.title = m->title;
    layout_chart.xlabel = "x east [m]";
    rbl_chart_layout l = rbl_plot_chart_layout(p, &layout_chart, r);
    size_t vl = m->value_label ? strlen(m->value_label) : 0;
    l.right = (m->value ? fmax(9.0, 4.0 + 0.6 * (double)vl) : 13.0) * cw; /* the colour bar's label is centred on it */
    rbl_rect box = {r.x0 + l.left, r.x1 - l.right, r.y0 + l.bottom, r.y1 - l.top};
    plvpor(box.x0, box.x1, box.y0, box.y1);
    double w[4];
    map_window(m, box, w);
    plwind(w[0], w[1], w[2], w[3]);
    /* the frame */
    plschr(0.0, 0.8 * p->scale);
    plcol0(RBL_COL_GRID);
    plbox("g", 0.0, 0, "g", 0.0, 0);
    plcol0(RBL_COL_AXES);
    plbox("bcnst", 0.0, 0, "bcnstv", 0.0, 0);
    char buf[256];
    plmtex("b", 2.8, 0.5, 0.5, "x east [m]");
    plmtex("l", 5.4, 0.5, 0.5, "y north [m]");
    rbl_plot_text_escape(m->title, buf, sizeof buf);
    plmtex("t", 1.0, 0.5, 0.5, buf);
    /* the track, then what is drawn on it, then the key */
    value_colours(m->diverging);
    draw_edges(m);
    draw_line(m, c0, c1);
    draw_start(m, 0.025 * fmax(w[1] - w[0], w[3] - w[2]), 0.8 * p->scale * 0.75);
    draw_labels(m, 0.8 * p->scale * 0.75);
    char names[16][64];
    int legend = 0;
    if (m->value) value_bar(p, m, c0, c1);
    else if (m->category && m->category_colour) legend = category_legend(p, m, names);
    record_map(p, m, w, names, legend);
}
