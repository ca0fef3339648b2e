/* CSV tables with header-named columns, row-numbered errors, and atomic writes.
 *
 * Reading: the whole file is loaded once; cells are kept as strings and converted on request, so the
 * same reader serves numeric tables and key/value files. Lines starting with '#' before the data are
 * comments, except that a last comment line holding the column names is taken as the header (TUM's
 * "# x_m,y_m,..." files). The delimiter is ',' or ';' (detected from the header). Blank lines are
 * skipped. Rows are reported by their line number in the file (the first line is 1).
 *
 * Writing: rows go to a new temporary file beside path (rbl_output_temp_open: O_EXCL, O_NOFOLLOW, a random
 * name; a symlink at path is followed, a device or FIFO written in place), and rbl_csv_writer_commit() renames
 * it over path; a writer that is aborted (or never committed) removes its temporary file, so a failed run
 * leaves no half-written output. */
#ifndef RBL_CSV_H
#define RBL_CSV_H

#include <stddef.h>
#include <stdio.h>

#include "rbl_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A CSV table read whole: a caller-owned struct that rbl_csv_read fills and rbl_csv_free releases; every
 * string in it lives until then. */
typedef struct rbl_csv {
    char *path;          /* owned copy of the file name, for messages */
    char *buffer;        /* owned file contents, cells point into it */
    size_t column_count; /* columns in the header */
    char **names;        /* column_count names, trimmed */
    size_t row_count;    /* data rows (comments and blank lines excluded) */
    char **cells;        /* row_count * column_count, row-major; missing trailing cells are "" */
    long *lines;         /* row_count line numbers in the file */
} rbl_csv;

/* Load path into csv (overwritten). On failure csv is left empty and err says why: missing file,
 * empty file, no header, a row with more cells than the header. */
rbl_status rbl_csv_read(const char *path, rbl_csv *csv, rbl_error *err);

/* Free everything csv owns; csv may be NULL or already freed (zeroed). */
void rbl_csv_free(rbl_csv *csv);

/* Index of the column called name (exact, case-sensitive match after trimming), or -1. */
int rbl_csv_column(const rbl_csv *csv, const char *name);

/* Index of the first column whose name is one of the NULL-terminated list, or -1. */
int rbl_csv_column_any(const rbl_csv *csv, const char *const *names);

/* Cell text at (row, column), owned by csv; never NULL: "" for a missing cell or an index out of range. */
const char *rbl_csv_cell(const rbl_csv *csv, size_t row, size_t column);

/* Parse cell (row, column) (row < row_count) as a finite double into *out. A non-number, empty cell, NaN
 * or infinity is an RBL_ERR_FORMAT naming the file, line, column name and text. */
rbl_status rbl_csv_number(const rbl_csv *csv, size_t row, size_t column, double *out, rbl_error *err);

/* Parse the whole column called name into out[row_count] (caller-allocated). A missing column is an
 * RBL_ERR_FORMAT naming the column; a bad cell as rbl_csv_number (out is then partly written). */
rbl_status rbl_csv_column_numbers(const rbl_csv *csv, const char *name, double *out, rbl_error *err);

/* Parse a string as a finite double (trims blanks; the whole text must be the number); returns 0 on
 * success, -1 otherwise (*out unspecified). */
int rbl_parse_double(const char *text, double *out);

/* An atomic CSV writer: a caller-owned struct that rbl_csv_writer_open fills; it must end in exactly one
 * rbl_csv_writer_commit or rbl_csv_writer_abort, which release it. */
typedef struct rbl_csv_writer {
    FILE *file;          /* the temporary file, NULL when not open */
    char *path;          /* final name, symlinks followed */
    char *tmp_path;      /* temporary name; "" when path is written in place (a device, FIFO or "-") */
    size_t column_count; /* numbers per rbl_csv_writer_row */
    int failed;          /* a write failed; commit reports it */
} rbl_csv_writer;

/* Open a temporary file next to path and write the header (column_count names; names may be NULL when
 * column_count is 0, for a file that writes its own lines). On failure (RBL_ERR_IO, RBL_ERR_NOMEM) nothing
 * is left on disk and w needs no abort. */
rbl_status rbl_csv_writer_open(rbl_csv_writer *w, const char *path, const char *const *names,
                               size_t column_count, rbl_error *err);

/* Write one row of column_count numbers (printed with %.17g when precise != 0, else %.9g). Errors are
 * remembered for the commit. */
void rbl_csv_writer_row(rbl_csv_writer *w, const double *values, int precise);
/* x as a row that is not precise holds it (%.9g), read back: what a reader of the file gets. */
double rbl_csv_as_written(double x);

/* Write a raw, already formatted line (a comment, a header); the newline is added. */
void rbl_csv_writer_line(rbl_csv_writer *w, const char *text);

/* Flush, close and rename over the final path; RBL_ERR_IO if any write failed (then the temporary file is
 * removed and path is untouched). Releases the writer in every case. */
rbl_status rbl_csv_writer_commit(rbl_csv_writer *w, rbl_error *err);

/* Close and delete the temporary file. Frees the writer. Safe on a zeroed or committed writer. */
void rbl_csv_writer_abort(rbl_csv_writer *w);

/* Atomic write of length bytes of text to path (temporary file + rename); RBL_ERR_IO on failure. */
rbl_status rbl_write_file_atomic(const char *path, const char *text, size_t length, rbl_error *err);

/* Read a whole file into a NUL-terminated buffer *out, which the caller frees with free(); its length in
 * *length (length may be NULL). RBL_ERR_IO when the file cannot be read (*out is then NULL). */
rbl_status rbl_read_file(const char *path, char **out, size_t *length, rbl_error *err);

#ifdef __cplusplus
}
#endif
#endif
