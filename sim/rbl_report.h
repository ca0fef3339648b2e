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

#ifdef __cplusplus
extern "C" {
#endif

/* The most warnings a report lists; rbl_report_warning drops further ones. */
#define RBL_REPORT_MAX_WARNINGS 10

/* A report being assembled: a caller-owned struct (no allocation, nothing to free), filled by rbl_report_init
 * and the rbl_report_* calls below, then written by rbl_report_write. Texts are copied into it; tables and
 * panels are borrowed: the tables, and the charts, bands, maps and tables a panel points to, must stay valid
 * until the report is written. */
typedef struct rbl_report {
    char title[160];            /* heading of the page (truncated to fit) */
    char subtitle[400];         /* one line under the title: inputs, settings (truncated to fit) */
    const rbl_table *tables[3]; /* the summary first */
    size_t table_count;         /* entries of tables in use (0 to 3) */
    char warnings[RBL_REPORT_MAX_WARNINGS][240]; /* formatted warning lines, each truncated to 239 characters */
    size_t warning_count;       /* entries of warnings in use */
    rbl_panel panels[4];        /* copies of the panels; panel 0 is the main plot (layout above) */
    size_t panel_count;         /* entries of panels in use (0 to 4) */
} rbl_report;

/* Zero *r and set its title and subtitle (copied and truncated to the fields' sizes; NULL: empty). */
void rbl_report_init(rbl_report *r, const char *title, const char *subtitle);
/* Append table t (borrowed, not copied) to the left column; ignored when the report already has 3 tables. */
void rbl_report_table(rbl_report *r, const rbl_table *t);
/* Append a panel (the struct is copied, what it points to is borrowed) in the next slot, 0 to 3; ignored when
 * the report already has 4. */
void rbl_report_panel(rbl_report *r, rbl_panel panel);
/* Append a warning line, formatted printf-style and truncated to 239 characters; ignored when the report
 * already holds RBL_REPORT_MAX_WARNINGS. */
void rbl_report_warning(rbl_report *r, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* 1 when path names a report format (.pdf, .html, .htm), else 0. */
int rbl_report_path_ok(const char *path);

/* Write the report to path (atomic); the format from its extension. options: units and the test log (format
 * and size are the report's own). Another extension, or a PDF path of 1024 characters or more, is an
 * RBL_ERR_USAGE error; a file that cannot be written
 * is RBL_ERR_IO, and an allocation that fails RBL_ERR_NOMEM, each naming path; on failure no file is left at
 * path. */
rbl_status rbl_report_write(const char *path, const rbl_report *r, const rbl_plot_options *options, rbl_error *err);

#ifdef __cplusplus
}
#endif
#endif
