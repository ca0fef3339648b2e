#define _POSIX_C_SOURCE 200809L
#include "rbl_csv.h"

#include <fcntl.h>
#include "rbl_provenance.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "rbl_output.h"

static char *dup_string(const char *s) {
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d) memcpy(d, s, n);
    return d;
}

static char *trim(char *s) {
    while (*s && isspace((unsigned char)*s)) ++s;
    char *e = s + strlen(s);
    while (e > s && isspace((unsigned char)e[-1])) --e;
    *e = '\0';
    /* strip one pair of surrounding double quotes */
    size_t n = strlen(s);
    if (n >= 2 && s[0] == '"' && s[n - 1] == '"') {
        s[n - 1] = '\0';
        ++s;
    }
    return s;
}

rbl_status rbl_read_file(const char *path, char **out, size_t *length, rbl_error *err) {
    *out = NULL;
    FILE *f = fopen(path, "rb");
    if (!f) return rbl_error_set(err, RBL_ERR_IO, path, -1, "a readable file", "cannot open: %s", strerror(errno));
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap);
    if (!buf) {
        fclose(f);
        return rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory reading file");
    }
    for (;;) {
        if (n + 1 >= cap) {
            cap *= 2;
            char *nb = realloc(buf, cap);
            if (!nb) {
                free(buf);
                fclose(f);
                return rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory reading file");
            }
            buf = nb;
        }
        size_t got = fread(buf + n, 1, cap - n - 1, f);
        n += got;
        if (got == 0) break;
    }
    int bad = ferror(f);
    fclose(f);
    if (bad) {
        free(buf);
        return rbl_error_set(err, RBL_ERR_IO, path, -1, "a readable file", "read error");
    }
    buf[n] = '\0';
    *out = buf;
    if (length) *length = n;
    return RBL_OK;
}

int rbl_parse_double(const char *text, double *out) {
    while (*text && isspace((unsigned char)*text)) ++text;
    if (!*text) return -1;
    char *end = NULL;
    errno = 0;
    double v = strtod(text, &end);
    if (end == text) return -1;
    while (*end && isspace((unsigned char)*end)) ++end;
    if (*end) return -1;
    if (!isfinite(v)) return -1;
    *out = v;
    return 0;
}

/* Split one line in place at delim; returns the cell count (cells[] up to max). */
static size_t split_line(char *line, char delim, char **cells, size_t max) {
    size_t n = 0;
    char *p = line;
    for (;;) {
        char *q = strchr(p, delim);
        if (q) *q = '\0';
        if (n < max) cells[n] = trim(p);
        ++n;
        if (!q) break;
        p = q + 1;
    }
    return n;
}

static int looks_numeric_line(const char *line, char delim) {
    /* true if the first cell parses as a number */
    char tmp[128];
    size_t i = 0;
    while (line[i] && line[i] != delim && i < sizeof tmp - 1) {
        tmp[i] = line[i];
        ++i;
    }
    tmp[i] = '\0';
    double v;
    return rbl_parse_double(tmp, &v) == 0;
}

void rbl_csv_free(rbl_csv *csv) {
    if (!csv) return;
    free(csv->path);
    free(csv->buffer);
    free(csv->names);
    free(csv->cells);
    free(csv->lines);
    memset(csv, 0, sizeof *csv);
}

rbl_status rbl_csv_read(const char *path, rbl_csv *csv, rbl_error *err) {
    memset(csv, 0, sizeof *csv);
    char *buf = NULL;
    size_t len = 0;
    rbl_status st = rbl_read_file(path, &buf, &len, err);
    if (st) return st;
    csv->buffer = buf;
    csv->path = dup_string(path);

    /* split into lines, remembering line numbers */
    size_t line_cap = 1024, line_count = 0;
    char **lines = malloc(line_cap * sizeof *lines);
    long *numbers = malloc(line_cap * sizeof *numbers);
    if (!lines || !numbers || !csv->path) {
        free(lines);
        free(numbers);
        rbl_csv_free(csv);
        return rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory");
    }
    long lineno = 0;
    char *p = buf;
    while (*p) {
        char *e = strchr(p, '\n');
        if (e) *e = '\0';
        ++lineno;
        size_t l = strlen(p);
        if (l && p[l - 1] == '\r') p[l - 1] = '\0';
        if (line_count == line_cap) {
            line_cap *= 2;
            char **nl = realloc(lines, line_cap * sizeof *lines);
            long *nn = realloc(numbers, line_cap * sizeof *numbers);
            if (nl) lines = nl;
            if (nn) numbers = nn;
            if (!nl || !nn) {
                free(lines);
                free(numbers);
                rbl_csv_free(csv);
                return rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory");
            }
        }
        lines[line_count] = p;
        numbers[line_count] = lineno;
        ++line_count;
        if (!e) break;
        p = e + 1;
    }

    /* find the header: the first non-comment, non-blank line, or the last comment line before numeric data */
    size_t i = 0, header = (size_t)-1;
    const char *last_comment = NULL;
    size_t last_comment_index = 0;
    for (; i < line_count; ++i) {
        char *s = lines[i];
        while (*s && isspace((unsigned char)*s)) ++s;
        if (!*s) continue;
        if (*s == '#') {
            last_comment = s;
            last_comment_index = i;
            continue;
        }
        break;
    }
    if (i == line_count) {
        free(lines);
        free(numbers);
        rbl_csv_free(csv);
        return rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "a header line and data rows", "file is empty");
    }
    char delim = ',';
    {
        const char *probe = last_comment ? last_comment : lines[i];
        if (!strchr(probe, ',') && strchr(probe, ';')) delim = ';';
        if (!strchr(lines[i], ',') && strchr(lines[i], ';')) delim = ';';
    }
    char *header_text;
    size_t data_start;
    if (looks_numeric_line(lines[i], delim) && last_comment) {
        header_text = (char *)last_comment + 1;
        header = last_comment_index;
        data_start = i;
    } else {
        header_text = lines[i];
        header = i;
        data_start = i + 1;
    }
    if (looks_numeric_line(header_text, delim)) {
        long ln = numbers[header];
        free(lines);
        free(numbers);
        rbl_csv_free(csv);
        return rbl_error_set(err, RBL_ERR_FORMAT, path, ln, "a header line naming the columns",
                             "first line is data, not column names");
    }

    /* header cells: split in place, then trim each piece */
    size_t ncol = 1;
    for (const char *q = header_text; *q; ++q) ncol += (*q == delim);
    csv->names = malloc(ncol * sizeof *csv->names);
    if (!csv->names) {
        free(lines);
        free(numbers);
        rbl_csv_free(csv);
        return rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory");
    }
    split_line(header_text, delim, csv->names, ncol);
    csv->column_count = ncol;

    /* data rows */
    size_t rows = 0;
    for (size_t k = data_start; k < line_count; ++k) {
        const char *s = lines[k];
        while (*s && isspace((unsigned char)*s)) ++s;
        if (*s && *s != '#') ++rows;
    }
    csv->cells = calloc(rows ? rows * ncol : 1, sizeof *csv->cells);
    csv->lines = malloc((rows ? rows : 1) * sizeof *csv->lines);
    char **tmp = malloc((ncol + 1) * sizeof *tmp);
    if (!csv->cells || !csv->lines || !tmp) {
        free(tmp);
        free(lines);
        free(numbers);
        rbl_csv_free(csv);
        return rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory");
    }
    static char empty[1] = "";
    size_t r = 0;
    for (size_t k = data_start; k < line_count; ++k) {
        char *s = lines[k];
        while (*s && isspace((unsigned char)*s)) ++s;
        if (!*s || *s == '#') continue;
        size_t got = split_line(s, delim, tmp, ncol + 1);
        if (got > ncol) {
            long ln = numbers[k];
            free(tmp);
            free(lines);
            free(numbers);
            rbl_csv_free(csv);
            char exp[64];
            snprintf(exp, sizeof exp, "%zu cells as in the header", ncol);
            return rbl_error_set(err, RBL_ERR_FORMAT, path, ln, exp, "row has %zu cells", got);
        }
        for (size_t c = 0; c < ncol; ++c) csv->cells[r * ncol + c] = c < got ? tmp[c] : empty;
        csv->lines[r] = numbers[k];
        ++r;
    }
    csv->row_count = r;
    free(tmp);
    free(lines);
    free(numbers);
    return RBL_OK;
}

int rbl_csv_column(const rbl_csv *csv, const char *name) {
    for (size_t c = 0; c < csv->column_count; ++c)
        if (strcmp(csv->names[c], name) == 0) return (int)c;
    return -1;
}

int rbl_csv_column_any(const rbl_csv *csv, const char *const *names) {
    for (; *names; ++names) {
        int c = rbl_csv_column(csv, *names);
        if (c >= 0) return c;
    }
    return -1;
}

const char *rbl_csv_cell(const rbl_csv *csv, size_t row, size_t column) {
    if (row >= csv->row_count || column >= csv->column_count) return "";
    return csv->cells[row * csv->column_count + column];
}

rbl_status rbl_csv_number(const rbl_csv *csv, size_t row, size_t column, double *out, rbl_error *err) {
    const char *text = rbl_csv_cell(csv, row, column);
    if (rbl_parse_double(text, out) != 0) {
        const char *name = column < csv->column_count ? csv->names[column] : "?";
        return rbl_error_set(err, RBL_ERR_FORMAT, csv->path, csv->lines[row], "a finite number",
                             "column %s = '%s'", name, text);
    }
    return RBL_OK;
}

rbl_status rbl_csv_column_numbers(const rbl_csv *csv, const char *name, double *out, rbl_error *err) {
    int c = rbl_csv_column(csv, name);
    if (c < 0) return rbl_error_set(err, RBL_ERR_FORMAT, csv->path, -1, "a column with that name in the header",
                                    "no column '%s'", name);
    for (size_t r = 0; r < csv->row_count; ++r) {
        rbl_status st = rbl_csv_number(csv, r, (size_t)c, &out[r], err);
        if (st) return st;
    }
    return RBL_OK;
}

/* ---- writing ---- */

rbl_status rbl_csv_writer_open(rbl_csv_writer *w, const char *path, const char *const *names,
                               size_t column_count, rbl_error *err) {
    memset(w, 0, sizeof *w);
    size_t n = strlen(path) + 4096;
    w->path = malloc(n);
    w->tmp_path = malloc(n);
    if (!w->path || !w->tmp_path) {
        rbl_csv_writer_abort(w);
        return rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory");
    }
    /* a symlink is followed (the new file replaces its target, the link stays); a device, a FIFO or "-" is
     * written in place; anything else goes to a new temporary file beside it (O_EXCL | O_NOFOLLOW: nothing
     * planted under that name is opened) that the commit renames over it */
    if (rbl_output_is_stream(path)) {
        snprintf(w->path, n, "%s", path);
        w->tmp_path[0] = '\0';
        w->file = strcmp(path, "-") == 0 ? stdout : fopen(path, "w");
    } else {
        if (rbl_output_follow(path, w->path, n) != 0) snprintf(w->path, n, "%s", path);
        int fd = rbl_output_temp_open(w->path, w->tmp_path, n);
        w->file = fd >= 0 ? fdopen(fd, "w") : NULL;
        if (fd >= 0 && !w->file) {
            close(fd);
            unlink(w->tmp_path);
        }
        if (!w->file) w->tmp_path[0] = '\0';
    }
    if (!w->file) {
        rbl_status st = rbl_error_set(err, RBL_ERR_IO, path, -1, "a writable location", "cannot create: %s",
                                      strerror(errno));
        rbl_csv_writer_abort(w);
        return st;
    }
    w->column_count = column_count;
    /* a table's provenance above its header (rbl_provenance.h) */
    const char *prov = column_count ? rbl_provenance_csv_comment() : NULL;
    if (prov) fputs(prov, w->file);
    for (size_t c = 0; c < column_count; ++c) fprintf(w->file, "%s%s", c ? "," : "", names[c]);
    if (column_count) fputc('\n', w->file);
    return RBL_OK;
}

void rbl_csv_writer_row(rbl_csv_writer *w, const double *values, int precise) {
    if (!w->file) return;
    for (size_t c = 0; c < w->column_count; ++c) {
        if (c) fputc(',', w->file);
        fprintf(w->file, precise ? "%.17g" : "%.9g", values[c]);
    }
    if (fputc('\n', w->file) == EOF) w->failed = 1;
}

double rbl_csv_as_written(double x) {
    char text[40];
    snprintf(text, sizeof text, "%.9g", x);
    return strtod(text, NULL);
}

void rbl_csv_writer_line(rbl_csv_writer *w, const char *text) {
    if (!w->file) return;
    if (fputs(text, w->file) == EOF || fputc('\n', w->file) == EOF) w->failed = 1;
}

rbl_status rbl_csv_writer_commit(rbl_csv_writer *w, rbl_error *err) {
    rbl_status st = RBL_OK;
    if (!w->file) {
        rbl_csv_writer_abort(w);
        return rbl_error_set(err, RBL_ERR_IO, NULL, -1, NULL, "writer not open");
    }
    int bad = w->failed || ferror(w->file);
    if (w->file == stdout ? fflush(w->file) != 0 : fclose(w->file) != 0) bad = 1;
    w->file = NULL;
    if (bad) {
        st = rbl_error_set(err, RBL_ERR_IO, w->path, -1, "room to write", "write failed");
    } else if (w->tmp_path[0] && rename(w->tmp_path, w->path) != 0) {
        st = rbl_error_set(err, RBL_ERR_IO, w->path, -1, "a writable location", "cannot rename: %s",
                           strerror(errno));
    }
    if (st && w->tmp_path[0]) unlink(w->tmp_path);
    free(w->path);
    free(w->tmp_path);
    memset(w, 0, sizeof *w);
    return st;
}

void rbl_csv_writer_abort(rbl_csv_writer *w) {
    if (w->file && w->file != stdout) fclose(w->file);
    if (w->tmp_path && w->tmp_path[0]) unlink(w->tmp_path);
    free(w->path);
    free(w->tmp_path);
    memset(w, 0, sizeof *w);
}

rbl_status rbl_write_file_atomic(const char *path, const char *text, size_t length, rbl_error *err) {
    rbl_csv_writer w;
    rbl_status st = rbl_csv_writer_open(&w, path, NULL, 0, err);
    if (st) return st;
    if (fwrite(text, 1, length, w.file) != length) w.failed = 1;
    return rbl_csv_writer_commit(&w, err);
}
