/* CSV tables with header-named columns, row-numbered errors, and atomic writes.
 *
 * Reading: the whole file is loaded once; cells are kept as strings and converted on request, so the
 * same reader serves numeric tables and key/value files. Lines starting with '#' before the data are
 * comments, except that a last comment line holding the column names is taken as the header (TUM's
 * "# x_m,y_m,..." files). The delimiter is ',' or ';' (detected from the header). Blank lines are
 * skipped. Rows are reported by their line number in the file (the first line is 1).
 *
 * Writing: rows go to "<path>.tmp.<pid>", and rbl_csv_writer_commit() renames it over path; a writer that
 * is aborted (or never committed) removes its temporary file, so a failed run leaves no half-written output. */
#ifndef RBL_CSV_H
#define RBL_CSV_H

#include <stddef.h>
#include <stdio.h>

#include "rbl_status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct rbl_csv {
    char *path;          /* owned copy of the file name, for messages */
    char *buffer;        /* owned file contents, cells point into it */
    size_t column_count;
    char **names;        /* column_count names, trimmed */
    size_t row_count;
    char **cells;        /* row_count * column_count, row-major; missing trailing cells are "" */
    long *lines;         /* row_count line numbers in the file */
} rbl_csv;

/* Load path into csv (overwritten). On failure csv is left empty and err says why: missing file,
 * empty file, no header, a row with more cells than the header. */
rbl_status rbl_csv_read(const char *path, rbl_csv *csv, rbl_error *err);

/* Free everything csv owns; csv may be NULL or already freed (zeroed). */
void rbl_csv_free(rbl_csv *csv);

/* Index of the column called name (exact match after trimming), or -1. */
int rbl_csv_column(const rbl_csv *csv, const char *name);

/* Index of the first column whose name is one of the NULL-terminated list, or -1. */
int rbl_csv_column_any(const rbl_csv *csv, const char *const *names);

/* Cell text at (row, column); never NULL. */
const char *rbl_csv_cell(const rbl_csv *csv, size_t row, size_t column);

/* Parse cell (row, column) as a finite double into *out. A non-number, empty cell, NaN or infinity is
 * an error naming the file, line, column name and text. */
rbl_status rbl_csv_number(const rbl_csv *csv, size_t row, size_t column, double *out, rbl_error *err);

/* Parse the whole column called name into out[row_count]. A missing column is an RBL_ERR_FORMAT naming
 * the column and the header. */
rbl_status rbl_csv_column_numbers(const rbl_csv *csv, const char *name, double *out, rbl_error *err);

/* Parse a string as a finite double (trims blanks); returns 0 on success. */
int rbl_parse_double(const char *text, double *out);

typedef struct rbl_csv_writer {
    FILE *file;
    char *path;     /* final name */
    char *tmp_path; /* temporary name */
    size_t column_count;
    int failed;
} rbl_csv_writer;

/* Open a temporary file next to path and write the header (column_count names). */
rbl_status rbl_csv_writer_open(rbl_csv_writer *w, const char *path, const char *const *names,
                               size_t column_count, rbl_error *err);

/* Write one row of column_count numbers (printed with %.17g when precise, else %.9g). */
void rbl_csv_writer_row(rbl_csv_writer *w, const double *values, int precise);

/* Write a raw, already formatted line (no newline needed). */
void rbl_csv_writer_line(rbl_csv_writer *w, const char *text);

/* Flush, close and rename over the final path. Frees the writer. */
rbl_status rbl_csv_writer_commit(rbl_csv_writer *w, rbl_error *err);

/* Close and delete the temporary file. Frees the writer. Safe on a zeroed or committed writer. */
void rbl_csv_writer_abort(rbl_csv_writer *w);

/* Atomic write of a whole text buffer to path (temp file + rename). */
rbl_status rbl_write_file_atomic(const char *path, const char *text, size_t length, rbl_error *err);

/* Read a whole file into a NUL-terminated malloc'd buffer (*out, length in *length if non-NULL). */
rbl_status rbl_read_file(const char *path, char **out, size_t *length, rbl_error *err);

#ifdef __cplusplus
}
#endif
#endif
