/* sim/: the one-page report, as an engineer hands it on: a title, the summary table and up to two more tables,
 * the warnings, and up to four panels, on one page.
 *
 *  - PDF (a path ending in .pdf): one A4 landscape page drawn by PLplot's pdfcairo driver;
 *  - HTML (.html or .htm): one self-contained file, the tables as HTML and the panels as PNG images embedded
 *    in base64 (pngcairo), laid out to print on one landscape page.
 * Layout: the tables and warnings in a left column (panel 3, if any, below them), panels 1 and 2 side by side at
 * the top right, panel 0 (the main plot, e.g. the speed trace) across the bottom right. */
#ifndef RBL_REPORT_H
#define RBL_REPORT_H

#include <stddef.h>

#include "rbl_plot.h"

#define RBL_REPORT_MAX_WARNINGS 10

typedef struct rbl_report {
    char title[160];
    char subtitle[400];
    const rbl_table *tables[3]; /* the summary first */
    size_t table_count;
    char warnings[RBL_REPORT_MAX_WARNINGS][240];
    size_t warning_count;
    rbl_panel panels[4];
    size_t panel_count;
} rbl_report;

void rbl_report_init(rbl_report *r, const char *title, const char *subtitle);
void rbl_report_table(rbl_report *r, const rbl_table *t);
void rbl_report_panel(rbl_report *r, rbl_panel panel);
void rbl_report_warning(rbl_report *r, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* 1 when path names a report format (.pdf, .html, .htm), else 0. */
int rbl_report_path_ok(const char *path);

/* Write the report to path (atomic); the format from its extension. options: units and the test log (format
 * and size are the report's own). */
rbl_status rbl_report_write(const char *path, const rbl_report *r, const rbl_plot_options *options, rbl_error *err);

#endif
