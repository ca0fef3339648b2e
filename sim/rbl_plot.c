/* Plots: the shared conventions, pages, line charts, stacks, bands and tables (maps in rbl_plot_map.c). */
#define _POSIX_C_SOURCE 200809L
#include "rbl_plot.h"

#include <errno.h>
#include <math.h>
#include <plplot/plplot.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "rbl_csv.h"
#include "rbl_output.h"
#include "rbl_plot_internal.h"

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

/* ---- conventions ---- */

int rbl_units_parse(const char *s, rbl_units *out) {
    if (strcmp(s, "kmh") == 0) *out = RBL_UNITS_KMH;
    else if (strcmp(s, "si") == 0) *out = RBL_UNITS_SI;
    else return -1;
    return 0;
}

const char *rbl_units_name(rbl_units u) { return u == RBL_UNITS_SI ? "si" : "kmh"; }
double rbl_units_speed(rbl_units u, double v) { return u == RBL_UNITS_SI ? v : 3.6 * v; }
const char *rbl_units_speed_label(rbl_units u) { return u == RBL_UNITS_SI ? "m/s" : "km/h"; }
double rbl_units_accel(rbl_units u, double a) { return u == RBL_UNITS_SI ? a : a / 9.80665; }
const char *rbl_units_accel_label(rbl_units u) { return u == RBL_UNITS_SI ? "m/s^2" : "g"; }

/* Tableau's ten colours: distinguishable, and printable in grey. */
static const int palette[10][3] = {{31, 119, 180}, {214, 39, 40},  {44, 160, 44},  {255, 127, 14}, {148, 103, 189},
                                   {140, 86, 75},  {227, 119, 194}, {127, 127, 127}, {188, 189, 34}, {23, 190, 207}};

void rbl_plot_colour(int k, int rgb[3]) {
    int i = ((k % 10) + 10) % 10;
    for (int c = 0; c < 3; ++c) rgb[c] = palette[i][c];
}

/* none, grip, engine, wheelie, stoppie, jerk, top speed, contact */
static const int limit_palette[8][3] = {{200, 200, 200}, {44, 160, 44},  {214, 39, 40},  {255, 127, 14},
                                        {148, 103, 189}, {23, 190, 207}, {140, 86, 75},  {0, 0, 0}};

void rbl_plot_limit_colour(int limit, int rgb[3]) {
    int i = limit >= 0 && limit < 8 ? limit : 0;
    for (int c = 0; c < 3; ++c) rgb[c] = limit_palette[i][c];
}

rbl_plot_options rbl_plot_options_default(void) {
    rbl_plot_options o;
    memset(&o, 0, sizeof o);
    o.format = RBL_PLOT_PNG;
    o.units = RBL_UNITS_KMH;
    return o;
}

/* ---- tables ---- */

void rbl_table_init(rbl_table *t, const char *title, const char *const *header) {
    memset(t, 0, sizeof *t);
    snprintf(t->title, sizeof t->title, "%s", title ? title : "");
    for (int c = 0; header && header[c] && c < RBL_TABLE_COLS; ++c) {
        snprintf(t->cell[0][c], RBL_TABLE_CELL, "%s", header[c]);
        t->cols = c + 1;
    }
    t->rows = 1;
}

int rbl_table_add(rbl_table *t, const char *const *cells) {
    if (t->rows >= RBL_TABLE_ROWS) return -1;
    for (int c = 0; cells[c] && c < RBL_TABLE_COLS; ++c) {
        snprintf(t->cell[t->rows][c], RBL_TABLE_CELL, "%s", cells[c]);
        if (c + 1 > t->cols) t->cols = c + 1;
    }
    ++t->rows;
    return 0;
}

void rbl_table_set(rbl_table *t, int row, int col, const char *fmt, ...) {
    if (row < 0 || row >= RBL_TABLE_ROWS || col < 0 || col >= RBL_TABLE_COLS) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(t->cell[row][col], RBL_TABLE_CELL, fmt, ap);
    va_end(ap);
    if (row + 1 > t->rows) t->rows = row + 1;
    if (col + 1 > t->cols) t->cols = col + 1;
}

rbl_status rbl_table_write_csv(const rbl_table *t, const char *path, rbl_error *err) {
    rbl_csv_writer w;
    rbl_status st = rbl_csv_writer_open(&w, path, NULL, 0, err);
    if (st) return st;
    for (int r = 0; r < t->rows; ++r) {
        char line[RBL_TABLE_COLS * (RBL_TABLE_CELL + 3)];
        size_t k = 0;
        for (int c = 0; c < t->cols; ++c) {
            int quote = strchr(t->cell[r][c], ',') != NULL;
            k += (size_t)snprintf(line + k, sizeof line - k, "%s%s%s%s", c ? "," : "", quote ? "\"" : "", t->cell[r][c],
                                  quote ? "\"" : "");
        }
        rbl_csv_writer_line(&w, line);
    }
    return rbl_csv_writer_commit(&w, err);
}

/* ---- pages ---- */

static const char *device(rbl_plot_format f) {
    return f == RBL_PLOT_SVG ? "svgcairo" : (f == RBL_PLOT_PDF ? "pdfcairo" : "pngcairo");
}

void rbl_plot_set_rgb(int index, const int rgb[3]) { plscol0(index, rgb[0], rgb[1], rgb[2]); }

rbl_status rbl_page_begin(rbl_page *p, const char *path, const rbl_plot_options *o, rbl_error *err) {
    memset(p, 0, sizeof *p);
    p->options = o ? *o : rbl_plot_options_default();
    if (strlen(path) >= sizeof p->path)
        return rbl_error_set(err, RBL_ERR_USAGE, path, -1, "a shorter file name", "plot path too long");
    snprintf(p->path, sizeof p->path, "%s", path);
    /* the page goes to a new temporary file beside path (O_EXCL | O_NOFOLLOW under a random name, so that
     * PLplot never opens a planted symlink) renamed over path at the end; a symlink at path is followed */
    if (rbl_output_is_stream(path))
        return rbl_error_set(err, RBL_ERR_USAGE, path, -1, "a file name", "a plot cannot go to a device or a pipe");
    char target[sizeof p->path];
    rbl_output_follow(path, target, sizeof target);
    snprintf(p->path, sizeof p->path, "%s", target);
    int fd = rbl_output_temp_open(target, p->tmp, sizeof p->tmp);
    if (fd < 0)
        return rbl_error_set(err, RBL_ERR_IO, path, -1, "a writable location", "cannot create the plot: %s",
                             strerror(errno));
    close(fd);
    int w = p->options.width > 0 ? p->options.width : 1000, h = p->options.height > 0 ? p->options.height : 650;
    p->scale = fmin((double)w / 1000.0, (double)h / 650.0); /* a taller or wider page keeps the text size */
    if (p->options.text_scale > 0.0) p->scale = p->options.text_scale;
    char geometry[64];
    snprintf(geometry, sizeof geometry, "%dx%d", w, h);
    PLINT strm;
    plmkstrm(&strm);
    plsdev(device(p->options.format));
    plsfnam(p->tmp);
    plsetopt("geometry", geometry);
    plscmap0n(RBL_COL_COUNT);
    plscolbg(255, 255, 255);
    plscol0(RBL_COL_AXES, 0, 0, 0);
    for (int k = 0; k < 10; ++k) rbl_plot_set_rgb(RBL_COL_SERIES + k, palette[k]);
    plscol0(RBL_COL_GRID, 225, 225, 225);
    plscol0(RBL_COL_MUTED, 140, 140, 140);
    plinit();
    plfontld(1);
    /* numbers as they are on the axes, no common "(x10^n)" factor over the labels */
    plsxax(10, 0);
    plsyax(10, 0);
    pladv(0);
    return RBL_OK;
}

rbl_status rbl_page_end(rbl_page *p, rbl_error *err) {
    plend1();
    FILE *f = fopen(p->tmp, "rb");
    long size = 0;
    if (f) {
        fseek(f, 0, SEEK_END);
        size = ftell(f);
        fclose(f);
    }
    if (size <= 0) {
        unlink(p->tmp);
        return rbl_error_set(err, RBL_ERR_IO, p->path, -1, "a writable location", "the plot could not be written");
    }
    if (rename(p->tmp, p->path) != 0) {
        unlink(p->tmp);
        return rbl_error_set(err, RBL_ERR_IO, p->path, -1, "a writable location", "cannot rename the plot");
    }
    return RBL_OK;
}

/* the length of the valid UTF-8 sequence at c, or 0 */
static size_t utf8_length(const unsigned char *c) {
    size_t n = c[0] < 0x80 ? 1 : ((c[0] & 0xE0) == 0xC0 ? 2 : ((c[0] & 0xF0) == 0xE0 ? 3 : ((c[0] & 0xF8) == 0xF0 ? 4 : 0)));
    for (size_t k = 1; k < n; ++k)
        if ((c[k] & 0xC0) != 0x80) return 0;
    return n;
}

void rbl_plot_text_escape(const char *in, char *out, size_t size) {
    size_t k = 0;
    for (const unsigned char *c = (const unsigned char *)(in ? in : ""); *c && k + 5 < size;) {
        size_t n = utf8_length(c);
        if (n == 0) { /* not UTF-8 (a Latin-1 file name): PLplot would refuse the whole string */
            out[k++] = '?';
            ++c;
            continue;
        }
        if (*c == '#') out[k++] = '#'; /* PLplot's escape character, doubled */
        for (size_t j = 0; j < n; ++j) out[k++] = (char)*c++;
    }
    out[k] = '\0';
}

void rbl_page_text(rbl_page *p, double x, double y, double size, const char *text) {
    char buf[512];
    rbl_plot_text_escape(text, buf, sizeof buf);
    plvpor(0.0, 1.0, 0.0, 1.0);
    plwind(0.0, 1.0, 0.0, 1.0);
    plschr(0.0, 0.8 * p->scale * size);
    plcol0(RBL_COL_AXES);
    plptex(x, y, 1.0, 0.0, 0.0, buf);
}

void rbl_plot_char_size(const rbl_page *p, double rel, double *cw, double *ch) {
    plschr(0.0, 0.8 * p->scale * rel);
    PLFLT def, ht, x0, x1, y0, y1;
    plgchr(&def, &ht);
    plgspa(&x0, &x1, &y0, &y1);
    *cw = ht / (x1 - x0);
    *ch = ht / (y1 - y0);
}

rbl_plot_record *rbl_plot_new_record(rbl_page *p, const char *kind, const char *title, const char *xlabel,
                                     const char *ylabel) {
    rbl_plot_log *log = p->options.log;
    if (!log || log->count >= RBL_PLOT_LOG_MAX) return NULL;
    rbl_plot_record *r = &log->record[log->count++];
    memset(r, 0, sizeof *r);
    snprintf(r->file, sizeof r->file, "%.255s", p->path);
    snprintf(r->kind, sizeof r->kind, "%s", kind);
    snprintf(r->title, sizeof r->title, "%s", title ? title : "");
    snprintf(r->xlabel, sizeof r->xlabel, "%s", xlabel ? xlabel : "");
    snprintf(r->ylabel, sizeof r->ylabel, "%s", ylabel ? ylabel : "");
    return r;
}

void rbl_page_panel(rbl_page *p, const rbl_panel *panel, rbl_rect r) {
    switch (panel->kind) {
    case RBL_PANEL_CHART:
        if (panel->chart_count) rbl_plot_draw_chart(p, &panel->charts[0], r, NULL, 1, 1);
        break;
    case RBL_PANEL_STACK: rbl_plot_draw_stack(p, panel, r); break;
    case RBL_PANEL_MAP:
        if (panel->map) rbl_plot_draw_map(p, panel->map, r);
        break;
    case RBL_PANEL_TABLE:
        if (panel->table) rbl_plot_draw_table(p, panel->table, r, 1.0);
        break;
    }
}

rbl_status rbl_plot_panel(const char *path, const rbl_plot_options *o, const rbl_panel *panel, rbl_error *err) {
    rbl_page p;
    rbl_status st = rbl_page_begin(&p, path, o, err);
    if (st) return st;
    if (panel->kind == RBL_PANEL_TABLE && panel->table) /* a table alone: larger, with a margin */
        rbl_plot_draw_table(&p, panel->table, (rbl_rect){0.05, 0.95, 0.05, 0.95}, 1.4);
    else
        rbl_page_panel(&p, panel, (rbl_rect){0.0, 1.0, 0.0, 1.0});
    return rbl_page_end(&p, err);
}

rbl_status rbl_plot_chart(const char *path, const rbl_plot_options *o, const rbl_chart *c, rbl_error *err) {
    rbl_panel panel = {RBL_PANEL_CHART, c, 1, NULL, NULL, NULL};
    return rbl_plot_panel(path, o, &panel, err);
}

/* ---- the first API ---- */

rbl_status rbl_plot_lines(const char *path, rbl_plot_format format, const char *title, const char *xlabel,
                          const char *ylabel, const rbl_series *series, size_t count, rbl_error *err) {
    rbl_plot_options o = rbl_plot_options_default();
    o.format = format;
    rbl_chart c;
    memset(&c, 0, sizeof c);
    c.title = title;
    c.xlabel = xlabel;
    c.ylabel = ylabel;
    c.series = series;
    c.series_count = count;
    return rbl_plot_chart(path, &o, &c, err);
}

rbl_status rbl_plot_map(const char *path, rbl_plot_format format, const char *title, const double *x, const double *y,
                        const double *c, size_t n, const char *clabel, rbl_error *err) {
    rbl_plot_options o = rbl_plot_options_default();
    o.format = format;
    rbl_map m;
    memset(&m, 0, sizeof m);
    m.title = title;
    m.x = x;
    m.y = y;
    m.count = n;
    m.value = c;
    m.value_label = clabel;
    rbl_panel panel = {RBL_PANEL_MAP, NULL, 0, NULL, &m, NULL};
    return rbl_plot_panel(path, &o, &panel, err);
}

rbl_status rbl_plot_tornado(const char *path, rbl_plot_format format, const char *title, const char *xlabel,
                            const char *const *labels, const double *lo, const double *hi, size_t count,
                            const char *lo_label, const char *hi_label, rbl_error *err) {
    /* the x range covers every bar and zero, with 5 % to spare */
    double x0 = 0.0, x1 = 0.0;
    for (size_t k = 0; k < count; ++k) {
        const double v[2] = {lo[k], hi[k]};
        for (int side = 0; side < 2; ++side) {
            if (!isfinite(v[side])) continue;
            x0 = fmin(x0, v[side]);
            x1 = fmax(x1, v[side]);
        }
    }
    double span = x1 > x0 ? x1 - x0 : 1.0;
    x0 -= 0.05 * span;
    x1 += 0.05 * span;
    double n = count > 0 ? (double)count : 1.0;
    /* 28 px per row, at least 420 px; 120 px below the bars for the axis, its label and the legend */
    int height = 180 + 28 * (int)n;
    if (height < 420) height = 420;
    double bottom = 120.0 / height, top = 60.0 / height;
    rbl_plot_options o = rbl_plot_options_default();
    o.format = format;
    o.width = 1000;
    o.height = height;
    rbl_page page;
    rbl_status st = rbl_page_begin(&page, path, &o, err);
    if (st) return st;
    plcol0(RBL_COL_AXES);
    /* PLplot scales text with the page height: keep the 650 px plots' text size on a taller page */
    double chr = 0.7 * 650.0 / height;
    if (chr > 0.8) chr = 0.8;
    plschr(0.0, chr);
    plvpor(0.36, 0.97, bottom, 1.0 - top);
    plwind(x0, x1, 0.0, n);
    plbox("bcgnst", 0.0, 0, "bc", 0.0, 0);
    pllab(xlabel, "", title);
    /* one row per parameter, the first at the top: the change at value - step (blue) and at value + step (orange;
     * not red or green, which mean time lost and gained in every other plot) */
    const int side_colour[2] = {RBL_COL_SERIES, RBL_COL_SERIES + 3};
    for (size_t k = 0; k < count; ++k) {
        double yc = n - (double)k - 0.5;
        double v[2] = {lo[k], hi[k]};
        for (int side = 0; side < 2; ++side) {
            if (!isfinite(v[side])) continue;
            double y0 = side == 0 ? yc : yc - 0.38, y1 = side == 0 ? yc + 0.38 : yc;
            PLFLT xs[4] = {0.0, v[side], v[side], 0.0}, ys[4] = {y0, y0, y1, y1};
            plcol0(side_colour[side]);
            plfill(4, xs, ys);
        }
        plcol0(RBL_COL_AXES);
        plmtex("lv", 1.0, yc / n, 1.0, labels[k]);
    }
    /* the zero line */
    PLFLT zx[2] = {0.0, 0.0}, zy[2] = {0.0, n};
    plcol0(RBL_COL_AXES);
    plwidth(1.5);
    plline(2, zx, zy);
    /* the legend */
    PLINT opt[2] = {PL_LEGEND_COLOR_BOX, PL_LEGEND_COLOR_BOX}, tcol[2] = {RBL_COL_AXES, RBL_COL_AXES}, bcol[2] = {side_colour[0], side_colour[1]}, bpat[2] = {0, 0};
    PLFLT bscale[2] = {0.8, 0.8}, bwid[2] = {1.0, 1.0}, lw, lh;
    const char *text[2] = {lo_label, hi_label};
    /* the legend in one row under the axis label, outside the bars */
    double below = 78.0 / (height * (1.0 - bottom - top));
    pllegend(&lw, &lh, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX, PL_POSITION_BOTTOM | PL_POSITION_OUTSIDE, 0.0,
             below, 0.06, 0, 1, 1, 1, 2, 2, opt, 1.0, chr, 2.0, 0.0, tcol, text, bcol, bpat, bscale, bwid, NULL, NULL,
             NULL, NULL, NULL, NULL, NULL);
    return rbl_page_end(&page, err);
}
