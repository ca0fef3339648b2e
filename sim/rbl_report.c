/* The one-page report: PDF through PLplot's pdfcairo, or self-contained HTML with embedded PNG panels. */
#define _POSIX_C_SOURCE 200809L
#include "rbl_report.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "rbl_csv.h"
#include "rbl_json.h"
#include "rbl_output.h"
#include "rbl_plot_internal.h"

void rbl_report_init(rbl_report *r, const char *title, const char *subtitle) {
    memset(r, 0, sizeof *r);
    snprintf(r->title, sizeof r->title, "%s", title ? title : "");
    snprintf(r->subtitle, sizeof r->subtitle, "%s", subtitle ? subtitle : "");
}

void rbl_report_table(rbl_report *r, const rbl_table *t) {
    if (r->table_count < 3) r->tables[r->table_count++] = t;
}

void rbl_report_panel(rbl_report *r, rbl_panel panel) {
    if (r->panel_count < 4) r->panels[r->panel_count++] = panel;
}

void rbl_report_warning(rbl_report *r, const char *fmt, ...) {
    if (r->warning_count >= RBL_REPORT_MAX_WARNINGS) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(r->warnings[r->warning_count++], sizeof r->warnings[0], fmt, ap);
    va_end(ap);
}

static int ends_with(const char *s, const char *tail) {
    size_t n = strlen(s), k = strlen(tail);
    return n >= k && strcmp(s + n - k, tail) == 0;
}

int rbl_report_path_ok(const char *path) {
    return ends_with(path, ".pdf") || ends_with(path, ".html") || ends_with(path, ".htm");
}

/* ---- PDF ---- */

/* Where each panel goes (normalised page coordinates); panel 3 takes what the left column leaves. */
static const rbl_rect slots[3] = {{0.345, 0.995, 0.015, 0.565}, {0.345, 0.665, 0.565, 0.915}, {0.67, 0.995, 0.565, 0.915}};

/* Greedy word wrap of text into lines of at most width characters; returns the line count. */
static int wrap(const char *text, size_t width, char lines[][128], int max) {
    int n = 0;
    const char *p = text;
    while (*p && n < max) {
        size_t len = strlen(p);
        if (len <= width) {
            snprintf(lines[n++], 128, "%s", p);
            break;
        }
        size_t cut = width;
        while (cut > 0 && p[cut] != ' ') --cut;
        if (cut == 0) cut = width;
        snprintf(lines[n++], 128, "%.*s", (int)cut, p);
        p += cut;
        while (*p == ' ') ++p;
    }
    return n;
}

static double draw_warnings(rbl_page *p, const rbl_report *r, double y) {
    double cw, ch;
    rbl_plot_char_size(p, 0.85, &cw, &ch);
    rbl_page_text(p, 0.015, y - ch, 1.0, r->warning_count ? "Warnings" : "Warnings: none");
    y -= 2.2 * ch;
    for (size_t k = 0; k < r->warning_count; ++k) {
        char lines[4][128];
        int n = wrap(r->warnings[k], 78, lines, 4);
        for (int i = 0; i < n; ++i) {
            char buf[140];
            snprintf(buf, sizeof buf, "%s%s", i ? "   " : "- ", lines[i]);
            rbl_page_text(p, 0.015, y, 0.85, buf);
            y -= 1.4 * ch;
        }
    }
    return y - ch;
}

static rbl_status write_pdf(const char *path, const rbl_report *r, const rbl_plot_options *o, rbl_error *err) {
    rbl_plot_options po = *o;
    po.format = RBL_PLOT_PDF;
    po.width = 842; /* A4 landscape, points */
    po.height = 595;
    po.text_scale = 0.52;
    rbl_page p;
    rbl_status st = rbl_page_begin(&p, path, &po, err);
    if (st) return st;
    rbl_page_text(&p, 0.015, 0.965, 1.9, r->title);
    rbl_page_text(&p, 0.015, 0.935, 1.05, r->subtitle);
    /* the left column: tables, warnings, then panel 3 */
    double y = 0.915;
    for (size_t k = 0; k < r->table_count; ++k) {
        double size = 0.9, h = rbl_plot_table_height(&p, r->tables[k], size);
        rbl_plot_draw_table(&p, r->tables[k], (rbl_rect){0.015, 0.335, y - h, y}, size);
        y -= h + 0.012;
    }
    y = draw_warnings(&p, r, y);
    for (size_t k = 0; k < r->panel_count && k < 3; ++k) rbl_page_panel(&p, &r->panels[k], slots[k]);
    if (r->panel_count > 3 && y > 0.2) rbl_page_panel(&p, &r->panels[3], (rbl_rect){0.0, 0.335, 0.015, y});
    return rbl_page_end(&p, err);
}

/* ---- HTML ---- */

static void base64(rbl_text *t, const unsigned char *d, size_t n) {
    static const char a[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    char buf[5] = {0};
    for (size_t i = 0; i < n; i += 3) {
        unsigned v = (unsigned)d[i] << 16 | (i + 1 < n ? (unsigned)d[i + 1] << 8 : 0u) | (i + 2 < n ? d[i + 2] : 0u);
        buf[0] = a[(v >> 18) & 63];
        buf[1] = a[(v >> 12) & 63];
        buf[2] = i + 1 < n ? a[(v >> 6) & 63] : '=';
        buf[3] = i + 2 < n ? a[v & 63] : '=';
        rbl_text_printf(t, "%s", buf);
    }
}

static void html_escaped(rbl_text *t, const char *s) {
    for (; *s; ++s) {
        if (*s == '<') rbl_text_printf(t, "&lt;");
        else if (*s == '>') rbl_text_printf(t, "&gt;");
        else if (*s == '&') rbl_text_printf(t, "&amp;");
        else rbl_text_printf(t, "%c", *s);
    }
}

static void html_table(rbl_text *t, const rbl_table *tab) {
    rbl_text_printf(t, "<table><caption>");
    html_escaped(t, tab->title);
    rbl_text_printf(t, "</caption>\n");
    for (int r = 0; r < tab->rows; ++r) {
        rbl_text_printf(t, "<tr>");
        for (int c = 0; c < tab->cols; ++c) {
            rbl_text_printf(t, r == 0 ? "<th>" : "<td>");
            html_escaped(t, tab->cell[r][c]);
            rbl_text_printf(t, r == 0 ? "</th>" : "</td>");
        }
        rbl_text_printf(t, "</tr>\n");
    }
    rbl_text_printf(t, "</table>\n");
}

/* A panel drawn to a temporary PNG next to the report, embedded, and removed. */
static rbl_status html_panel(rbl_text *t, const char *path, int k, const rbl_panel *panel, const rbl_plot_options *o,
                             const char *cls, rbl_error *err) {
    char png[1400], name[1300];
    /* a new file under a random name (O_EXCL | O_NOFOLLOW), which the plot replaces by its own rename */
    snprintf(name, sizeof name, "%s.%d.png", path, k);
    int fd = rbl_output_temp_open(name, png, sizeof png);
    if (fd < 0)
        return rbl_error_set(err, RBL_ERR_IO, path, -1, "a writable location", "cannot create a temporary plot: %s",
                             strerror(errno));
    close(fd);
    rbl_plot_options po = *o;
    po.format = RBL_PLOT_PNG;
    po.width = k == 0 ? 1500 : 800;
    po.height = k == 0 ? 760 : 680;
    po.text_scale = k == 0 ? 1.2 : 0.85;
    rbl_status st = rbl_plot_panel(png, &po, panel, err);
    if (st) {
        unlink(png);
        return st;
    }
    char *data = NULL;
    size_t len = 0;
    st = rbl_read_file(png, &data, &len, err);
    unlink(png);
    if (st) return st;
    rbl_text_printf(t, "<img class=\"%s\" alt=\"panel %d\" src=\"data:image/png;base64,", cls, k);
    base64(t, (const unsigned char *)data, len);
    rbl_text_printf(t, "\">\n");
    free(data);
    return RBL_OK;
}

static const char *const css =
    "@page { size: A4 landscape; margin: 7mm; }\n"
    "body { font-family: 'DejaVu Sans', Helvetica, Arial, sans-serif; font-size: 9pt; margin: 6px; color: #111; }\n"
    "h1 { font-size: 15pt; margin: 0 0 2px 0; } .sub { color: #444; margin: 0 0 6px 0; }\n"
    ".page { display: grid; grid-template-columns: 31% 34.5% 34.5%; grid-template-rows: auto auto; gap: 4px; }\n"
    ".left { grid-row: 1 / span 2; } .wide { grid-column: 2 / span 2; width: 100%; } .half { width: 100%; }\n"
    ".left img { width: 100%; }\n"
    "table { border-collapse: collapse; margin-bottom: 8px; width: 100%; }\n"
    "caption { text-align: left; font-weight: bold; padding-bottom: 2px; }\n"
    "th { color: #555; font-weight: normal; border-bottom: 1px solid #999; text-align: right; padding: 0 4px; }\n"
    "td { text-align: right; padding: 0 4px; font-variant-numeric: tabular-nums; }\n"
    "th:first-child, td:first-child { text-align: left; }\n"
    ".warn { margin: 0; padding-left: 14px; } .warn li { margin-bottom: 2px; }\n";

static rbl_status write_html(const char *path, const rbl_report *r, const rbl_plot_options *o, rbl_error *err) {
    rbl_text t;
    rbl_text_init(&t);
    rbl_text_printf(&t, "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>");
    html_escaped(&t, r->title);
    rbl_text_printf(&t, "</title>\n<style>\n%s</style></head>\n<body>\n<h1>", css);
    html_escaped(&t, r->title);
    rbl_text_printf(&t, "</h1>\n<p class=\"sub\">");
    html_escaped(&t, r->subtitle);
    rbl_text_printf(&t, "</p>\n<div class=\"page\">\n<div class=\"left\">\n");
    for (size_t k = 0; k < r->table_count; ++k) html_table(&t, r->tables[k]);
    rbl_text_printf(&t, "<b>Warnings%s</b>\n<ul class=\"warn\">\n", r->warning_count ? "" : ": none");
    for (size_t k = 0; k < r->warning_count; ++k) {
        rbl_text_printf(&t, "<li>");
        html_escaped(&t, r->warnings[k]);
        rbl_text_printf(&t, "</li>\n");
    }
    rbl_text_printf(&t, "</ul>\n");
    rbl_status st = RBL_OK;
    if (r->panel_count > 3) st = html_panel(&t, path, 3, &r->panels[3], o, "half", err);
    rbl_text_printf(&t, "</div>\n");
    /* the top row: panels 1 and 2; the bottom row: panel 0 across */
    for (size_t k = 1; k < r->panel_count && k < 3 && !st; ++k) st = html_panel(&t, path, (int)k, &r->panels[k], o, "half", err);
    if (r->panel_count > 0 && !st) st = html_panel(&t, path, 0, &r->panels[0], o, "wide", err);
    rbl_text_printf(&t, "</div>\n</body></html>\n");
    if (!st && t.failed) st = rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory for the report");
    if (!st) st = rbl_text_write(&t, path, err);
    rbl_text_free(&t);
    return st;
}

rbl_status rbl_report_write(const char *path, const rbl_report *r, const rbl_plot_options *options, rbl_error *err) {
    rbl_plot_options o = options ? *options : rbl_plot_options_default();
    if (ends_with(path, ".pdf")) return write_pdf(path, r, &o, err);
    if (ends_with(path, ".html") || ends_with(path, ".htm")) return write_html(path, r, &o, err);
    return rbl_error_set(err, RBL_ERR_USAGE, path, -1, "a report name ending in .pdf or .html", "unknown report format");
}
