/* Range checks of numeric inputs at load (rbl_range.h, docs/input-ranges.md). */
#include "rbl_range.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

rbl_status rbl_range_check(const char *file, long line, const char *name, double value, double min, double max,
                           const char *unit, rbl_error *err) {
    if (isfinite(value) && value >= min && value <= max) return RBL_OK;
    char expected[200];
    snprintf(expected, sizeof expected, "%g <= %s <= %g%s%s (docs/input-ranges.md)", min, name, max,
             unit && *unit ? " " : "", unit ? unit : "");
    return rbl_error_set(err, RBL_ERR_VALUE, file, line, expected, "%s = %g", name, value);
}

rbl_status rbl_csv_number_in(const rbl_csv *csv, size_t row, size_t column, double min, double max,
                             const char *unit, double *out, rbl_error *err) {
    rbl_status st = rbl_csv_number(csv, row, column, out, err);
    if (st) return st;
    const char *name = column < csv->column_count ? csv->names[column] : "?";
    return rbl_range_check(csv->path, csv->lines[row], name, *out, min, max, unit, err);
}

/* One number of a GPX text: from p up to the first of the stop characters; *line is the line where it starts. */
static rbl_status gpx_number(const char *path, long line, const char *name, const char *p, const char *stops,
                             double min, double max, const char *unit, rbl_error *err) {
    size_t n = strcspn(p, stops);
    char text[64];
    if (n >= sizeof text) n = sizeof text - 1;
    memcpy(text, p, n);
    text[n] = '\0';
    double v;
    if (rbl_parse_double(text, &v) != 0)
        return rbl_error_set(err, RBL_ERR_FORMAT, path, line, "a number", "%s = '%s'", name, text);
    return rbl_range_check(path, line, name, v, min, max, unit, err);
}

rbl_status rbl_gpx_check_numbers(const char *path, rbl_error *err) {
    char *buf = NULL;
    size_t len = 0;
    rbl_status st = rbl_read_file(path, &buf, &len, err);
    if (st) return st;
    /* walk the text once, counting lines; attributes and the elements GDAL turns into numbers */
    long line = 1;
    for (const char *p = buf; *p && !st; ++p) {
        if (*p == '\n') {
            ++line;
            continue;
        }
        if ((p == buf || isspace((unsigned char)p[-1])) && (strncmp(p, "lat=", 4) == 0 || strncmp(p, "lon=", 4) == 0) &&
            (p[4] == '"' || p[4] == '\'')) {
            int lat = p[1] == 'a';
            char stops[2] = {p[4], '\0'};
            st = gpx_number(path, line, lat ? "lat" : "lon", p + 5, stops, lat ? -RBL_RANGE_LAT_DEG : -RBL_RANGE_LON_DEG,
                            lat ? RBL_RANGE_LAT_DEG : RBL_RANGE_LON_DEG, "deg", err);
        } else if (strncmp(p, "<ele>", 5) == 0) {
            st = gpx_number(path, line, "<ele>", p + 5, "<", RBL_RANGE_ELEV_MIN_M, RBL_RANGE_ELEV_MAX_M, "m", err);
        } else if (strncmp(p, "<speed>", 7) == 0) {
            st = gpx_number(path, line, "<speed>", p + 7, "<", 0.0, RBL_RANGE_SPEED_MPS, "m/s", err);
        }
    }
    free(buf);
    return st;
}
