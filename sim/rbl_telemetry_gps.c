/* Logs in lat/lon: CSV with named columns (RaceChrono v3, AiM and plain ones), GPX through OGR, VBOX .vbo; the
 * projection into a ribbon's frame; and the reader of every log format. */
#define _POSIX_C_SOURCE 200809L
#include "rbl_telemetry_gps.h"

#include <ctype.h>
#include <math.h>

#include "rbl_geo.h"
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "rbl_csv.h"
#include "rbl_range.h"
#include "rbl_road_input.h"

/* ---- small text helpers ---- */

static int ends_with(const char *s, const char *tail) {
    size_t n = strlen(s), k = strlen(tail);
    return n >= k && strcasecmp(s + n - k, tail) == 0;
}

static const char *base_name(const char *path) {
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

/* Split a CSV line in place into at most max fields (',' or ';', double quotes honoured, blanks trimmed). */
static int split(char *line, char delim, char **field, int max) {
    int n = 0;
    char *p = line;
    while (n < max) {
        while (*p == ' ' || *p == '\t') ++p;
        char *start = p, *out = p;
        int quoted = *p == '"';
        if (quoted) ++p, start = out = p;
        while (*p && (quoted || *p != delim) && *p != '\r' && *p != '\n') {
            if (quoted && *p == '"') {
                if (p[1] == '"') *out++ = '"', p += 2;
                else quoted = 0, ++p;
                continue;
            }
            *out++ = *p++;
        }
        char *end = out;
        while (end > start && (end[-1] == ' ' || end[-1] == '\t')) --end;
        char stop = *p;
        *end = '\0';
        field[n++] = start;
        if (stop != delim) break;
        ++p;
    }
    return n;
}

static int is_number(const char *s) {
    double v;
    return *s && rbl_parse_double(s, &v) == 0;
}

/* seconds since 1970 of a civil date (proleptic Gregorian) */
static double days_from_civil(int y, int m, int d) {
    y -= m <= 2;
    int era = (y >= 0 ? y : y - 399) / 400;
    int yoe = y - era * 400, doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
    int doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    return (double)era * 146097.0 + (double)doe - 719468.0;
}

/* "2024-07-20T14:03:12.345Z" (or with a +hh:mm offset) -> seconds since 1970; 0 on success */
static int parse_iso_time(const char *s, double *out) {
    int y, mo, d, h, mi;
    double sec;
    if (sscanf(s, "%d-%d-%d%*[T ]%d:%d:%lf", &y, &mo, &d, &h, &mi, &sec) != 6) return -1;
    double t = days_from_civil(y, mo, d) * 86400.0 + h * 3600.0 + mi * 60.0 + sec;
    const char *z = strpbrk(s + 10, "+-Z");
    if (z && (*z == '+' || *z == '-')) {
        int oh = 0, om = 0;
        if (sscanf(z + 1, "%d:%d", &oh, &om) >= 1) t -= (*z == '+' ? 1.0 : -1.0) * (oh * 3600.0 + om * 60.0);
    }
    *out = t;
    return 0;
}

static double speed_scale(const char *name, const char *unit) {
    char both[160];
    snprintf(both, sizeof both, "%s %s", name, unit ? unit : "");
    for (char *c = both; *c; ++c) *c = (char)tolower((unsigned char)*c);
    if (strstr(both, "km/h") || strstr(both, "kph") || strstr(both, "kmh")) return 1.0 / 3.6;
    if (strstr(both, "mph")) return 0.44704;
    if (strstr(both, "knot") || strstr(both, "kts") || strstr(both, " kn")) return 0.514444;
    return 1.0; /* m/s */
}

/* ---- the log under construction ---- */

typedef struct builder {
    size_t n, cap;
    double *t, *lat, *lon, *v;
    int has_speed;
} builder;

static int push(builder *b, double t, double lat, double lon, double v) {
    if (b->n == b->cap) {
        size_t cap = b->cap ? 2 * b->cap : 1024;
        double *arr[4] = {b->t, b->lat, b->lon, b->v};
        for (int k = 0; k < 4; ++k) {
            double *p = realloc(arr[k], cap * sizeof(double));
            if (!p) return -1;
            arr[k] = p;
        }
        b->t = arr[0], b->lat = arr[1], b->lon = arr[2], b->v = arr[3];
        b->cap = cap;
    }
    b->t[b->n] = t, b->lat[b->n] = lat, b->lon[b->n] = lon, b->v[b->n] = v;
    ++b->n;
    return 0;
}

static void builder_free(builder *b) {
    free(b->t), free(b->lat), free(b->lon), free(b->v);
    memset(b, 0, sizeof *b);
}

/* Hand the samples to the log: time from the first sample when absolute, checks on every value. */
static rbl_status finish(builder *b, const char *path, int absolute_time, rbl_log *l, rbl_error *err) {
    if (b->n < 4) {
        builder_free(b);
        return rbl_error_set(err, RBL_ERR_VALUE, path, -1, "at least 4 position samples", "%zu samples with a position", b->n);
    }
    double t0 = absolute_time ? b->t[0] : 0.0;
    for (size_t i = 0; i < b->n; ++i) {
        b->t[i] -= t0;
        if (!(fabs(b->lat[i]) <= 90.0) || !(fabs(b->lon[i]) <= 180.0)) {
            rbl_status st = rbl_error_set(err, RBL_ERR_VALUE, path, -1, "latitude in [-90, 90], longitude in [-180, 180] degrees",
                                          "sample %zu at lat %g, lon %g", i + 1, b->lat[i], b->lon[i]);
            builder_free(b);
            return st;
        }
        if (!(fabs(b->t[i]) <= RBL_RANGE_TIME_S)) {
            rbl_status st = rbl_error_set(err, RBL_ERR_VALUE, path, -1, "|t| <= 1e7 s from the first sample (docs/input-ranges.md)",
                                          "sample %zu at t = %g s", i + 1, b->t[i]);
            builder_free(b);
            return st;
        }
        if (i && !(b->t[i] > b->t[i - 1])) {
            rbl_status st = rbl_error_set(err, RBL_ERR_VALUE, path, -1, "increasing time", "sample %zu at t = %.3f s after %.3f s",
                                          i + 1, b->t[i], b->t[i - 1]);
            builder_free(b);
            return st;
        }
        if (b->has_speed && !(b->v[i] >= 0.0 && b->v[i] < 200.0)) {
            rbl_status st = rbl_error_set(err, RBL_ERR_VALUE, path, -1, "a speed in [0, 200] m/s", "sample %zu: speed %g m/s",
                                          i + 1, b->v[i]);
            builder_free(b);
            return st;
        }
    }
    memset(l, 0, sizeof *l);
    snprintf(l->name, sizeof l->name, "%s", base_name(path));
    l->count = b->n;
    l->t = b->t;
    l->lat = b->lat;
    l->lon = b->lon;
    l->frame = RBL_FRAME_WGS84;
    l->logged_lap_time = NAN;
    if (b->has_speed) {
        l->v_count = b->n;
        l->v = b->v;
        l->tv = malloc(b->n * sizeof(double));
        if (!l->tv) {
            rbl_log_free(l);
            return rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory");
        }
        memcpy(l->tv, l->t, b->n * sizeof(double));
    } else {
        free(b->v);
    }
    memset(b, 0, sizeof *b);
    return RBL_OK;
}

/* ---- CSV with named columns ---- */

static int find_col(char **name, int n, const char *const *cands) {
    for (const char *const *c = cands; *c; ++c)
        for (int i = 0; i < n; ++i)
            if (strcasecmp(name[i], *c) == 0) return i;
    return -1;
}

/* the column given in columns (key=NAME), or the first of the candidate names */
static int pick(char **name, int n, const char *columns, const char *key, const char *const *cands) {
    if (columns) {
        char pat[32];
        snprintf(pat, sizeof pat, "%s=", key);
        const char *p = columns;
        while ((p = strstr(p, pat))) {
            if (p == columns || p[-1] == ',') {
                char want[96];
                size_t k = 0;
                for (p += strlen(pat); *p && *p != ',' && *p != ':' && k + 1 < sizeof want; ++p) want[k++] = *p;
                want[k] = '\0';
                for (int i = 0; i < n; ++i)
                    if (strcasecmp(name[i], want) == 0) return i;
                return -2; /* named but absent */
            }
            ++p;
        }
    }
    return find_col(name, n, cands);
}

static const char *const lat_names[] = {"lat", "latitude", "lat_deg", "gps latitude", "latitude (deg)", "lat (deg)", "gps_lat", NULL};
static const char *const lon_names[] = {"lon", "lng", "long", "longitude", "lon_deg", "gps longitude", "longitude (deg)",
                                        "lon (deg)", "gps_lon", "gps_long", NULL};
static const char *const time_names[] = {"timestamp", "time", "t", "t_s", "time_s", "time (s)", "elapsed_time", "utc",
                                         "gps time", "laptime_s", NULL};
static const char *const speed_names[] = {"speed_kph", "speed_kmh", "speed (km/h)", "speed_mps", "speed (m/s)", "speed",
                                          "gps speed", "velocity", "v_mps", "speed_ms", NULL};

#define MAXF 256

/* Does this text hold a lat/lon CSV header (within its first 60 lines)? */
static int latlon_header_line(char **lines, size_t nlines, const char *columns, size_t *header) {
    for (size_t i = 0; i < nlines && i < 60; ++i) {
        char buf[8192];
        snprintf(buf, sizeof buf, "%s", lines[i]);
        char delim = strchr(buf, ',') ? ',' : ';';
        char *f[MAXF];
        int n = split(buf, delim, f, MAXF);
        if (pick(f, n, columns, "lat", lat_names) >= 0 && pick(f, n, columns, "lon", lon_names) >= 0) {
            *header = i;
            return 1;
        }
    }
    return 0;
}

static rbl_status read_latlon_csv(const char *path, char **lines, size_t nlines, size_t h, const char *columns, rbl_log *l,
                                  rbl_error *err) {
    char hdr[8192];
    snprintf(hdr, sizeof hdr, "%s", lines[h]);
    char delim = strchr(hdr, ',') ? ',' : ';';
    char *name[MAXF];
    int nc = split(hdr, delim, name, MAXF);
    int ilat = pick(name, nc, columns, "lat", lat_names), ilon = pick(name, nc, columns, "lon", lon_names);
    int it = pick(name, nc, columns, "time", time_names), iv = pick(name, nc, columns, "speed", speed_names);
    if (it < 0) return rbl_error_set(err, RBL_ERR_FORMAT, path, (long)h + 1, "a time column (time, t_s, timestamp, ...)",
                                     "no time column in the header");
    if (iv == -2) return rbl_error_set(err, RBL_ERR_FORMAT, path, (long)h + 1, "the speed column named in --columns",
                                       "no such column");
    const char *spec_unit = columns && strstr(columns, ":kph") ? "km/h" : (columns && strstr(columns, ":mph") ? "mph" : NULL);
    char units[MAXF][32];
    memset(units, 0, sizeof units);
    builder b;
    memset(&b, 0, sizeof b);
    b.has_speed = iv >= 0;
    int absolute = strcasecmp(name[it], "timestamp") == 0 || strcasecmp(name[it], "utc") == 0;
    double tscale = 1.0;
    int in_data = 0;
    for (size_t r = h + 1; r < nlines; ++r) {
        char buf[8192];
        snprintf(buf, sizeof buf, "%s", lines[r]);
        char *f[MAXF];
        int n = split(buf, delim, f, MAXF);
        if (n == 1 && !f[0][0]) continue;
        int need = ilat > ilon ? ilat : ilon;
        need = need > it ? need : it;
        /* rows of text right after the header: units (kept) and sources */
        if (!in_data && (n <= need || (!is_number(f[ilat]) && !strchr(f[it], ':')))) {
            if (!units[0][0] && !units[1][0])
                for (int c = 0; c < n && c < MAXF; ++c) snprintf(units[c], sizeof units[c], "%s", f[c]);
            continue;
        }
        in_data = 1;
        if (n <= need || !f[ilat][0] || !f[ilon][0] || !f[it][0]) continue; /* a row of other channels */
        double lat, lon, t, v = 0.0;
        int bad = rbl_parse_double(f[ilat], &lat) || rbl_parse_double(f[ilon], &lon);
        if (!bad && rbl_parse_double(f[it], &t) != 0) {
            bad = parse_iso_time(f[it], &t) != 0;
            absolute = 1;
        }
        if (!bad && iv >= 0) {
            if (iv >= n || !f[iv][0]) continue;
            bad = rbl_parse_double(f[iv], &v) != 0;
            v *= speed_scale(name[iv], spec_unit ? spec_unit : units[iv]);
        }
        if (bad) {
            builder_free(&b);
            return rbl_error_set(err, RBL_ERR_FORMAT, path, (long)r + 1, "numbers in the time, latitude, longitude and speed columns",
                                 "'%s', '%s', '%s'", f[it], f[ilat], f[ilon]);
        }
        if (units[it][0] && strcasecmp(units[it], "ms") == 0) tscale = 1e-3;
        if (push(&b, t * tscale, lat, lon, v)) {
            builder_free(&b);
            return rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory");
        }
    }
    return finish(&b, path, absolute, l, err);
}

/* ---- VBOX .vbo ---- */

static rbl_status read_vbo(const char *path, char **lines, size_t nlines, rbl_log *l, rbl_error *err) {
    int section = 0; /* 1 header, 2 column names, 3 data */
    double vscale = 1.0 / 3.6;
    char names[8192] = "";
    int it = -1, ilat = -1, ilon = -1, iv = -1;
    builder b;
    memset(&b, 0, sizeof b);
    double last_t = -1.0, day = 0.0;
    for (size_t r = 0; r < nlines; ++r) {
        char *s = lines[r];
        while (*s == ' ') ++s;
        if (*s == '[') {
            section = strncasecmp(s, "[header]", 8) == 0 ? 1 : (strncasecmp(s, "[column names]", 14) == 0 ? 2 : (strncasecmp(s, "[data]", 6) == 0 ? 3 : 0));
            continue;
        }
        if (!*s || *s == '\r') continue;
        if (section == 1 && strncasecmp(s, "velocity", 8) == 0) { /* "velocity kmh" (the default), "velocity knots" */
            double k = speed_scale(s, NULL);
            vscale = k == 1.0 && !strstr(s, "m/s") ? 1.0 / 3.6 : k;
        }
        if (section == 2 && !names[0]) {
            snprintf(names, sizeof names, "%s", s);
            char *f[MAXF];
            int n = split(names, ' ', f, MAXF);
            int k = 0;
            for (int i = 0; i < n; ++i) {
                if (!f[i][0]) continue;
                if (strcasecmp(f[i], "time") == 0) it = k;
                else if (strcasecmp(f[i], "lat") == 0) ilat = k;
                else if (strcasecmp(f[i], "long") == 0) ilon = k;
                else if (strcasecmp(f[i], "velocity") == 0) iv = k;
                ++k;
            }
        }
        if (section != 3) continue;
        if (it < 0 || ilat < 0 || ilon < 0) {
            builder_free(&b);
            return rbl_error_set(err, RBL_ERR_FORMAT, path, (long)r + 1, "a [column names] line with time, lat and long",
                                 "missing before [data]");
        }
        char buf[8192];
        snprintf(buf, sizeof buf, "%s", s);
        char *tok[MAXF];
        int n = 0;
        for (char *p = strtok(buf, " \t\r"); p && n < MAXF; p = strtok(NULL, " \t\r")) tok[n++] = p;
        int need = it > ilat ? it : ilat;
        need = need > ilon ? need : ilon;
        if (n <= need) continue;
        double hms, latm, lonm, v = 0.0;
        if (rbl_parse_double(tok[it], &hms) || rbl_parse_double(tok[ilat], &latm) || rbl_parse_double(tok[ilon], &lonm) ||
            (iv >= 0 && iv < n && rbl_parse_double(tok[iv], &v))) {
            builder_free(&b);
            return rbl_error_set(err, RBL_ERR_FORMAT, path, (long)r + 1, "numbers in the time, lat, long and velocity columns",
                                 "'%s'", s);
        }
        /* HHMMSS.SS UTC since midnight; a day later after midnight */
        double hh = floor(hms / 10000.0), mm = floor((hms - hh * 10000.0) / 100.0), t = hh * 3600.0 + mm * 60.0 + (hms - hh * 10000.0 - mm * 100.0);
        if (last_t >= 0.0 && t + day < last_t - 43200.0) day += 86400.0;
        last_t = t + day;
        /* minutes; longitude positive to the west */
        if (push(&b, t + day, latm / 60.0, -lonm / 60.0, v * vscale)) {
            builder_free(&b);
            return rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory");
        }
    }
    b.has_speed = iv >= 0;
    if (section != 3 && b.n == 0)
        return rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "a VBOX file with [column names] and [data]", "no [data] section");
    return finish(&b, path, 1, l, err);
}

/* ---- GPX through OGR ---- */

static rbl_status read_gpx(const char *path, rbl_log *l, rbl_error *err) {
    /* GDAL reads a non-numeric <ele> or <speed> as 0: check the numbers as text first */
    rbl_status cst = rbl_gpx_check_numbers(path, err);
    if (cst) return cst;
    /* GDAL through the geo plugin, loaded here on first use */
    rbl_status ld = rbl_geo_require(err);
    if (ld) return ld;
    RBL_GEO(GDALAllRegister)();
    const char *opts[] = {"GPX_USE_EXTENSIONS=YES", NULL};
    GDALDatasetH ds = RBL_GEO(GDALOpenEx)(path, GDAL_OF_VECTOR | GDAL_OF_READONLY, NULL, opts, NULL);
    if (!ds) return rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "a GPX file GDAL can read", "cannot open it as GPX");
    OGRLayerH layer = RBL_GEO(GDALDatasetGetLayerByName)(ds, "track_points");
    if (!layer) {
        RBL_GEO(GDALClose)(ds);
        return rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "a GPX track (<trk><trkseg><trkpt>)", "no track points");
    }
    OGRFeatureDefnH def = RBL_GEO(OGR_L_GetLayerDefn)(layer);
    int itime = RBL_GEO(OGR_FD_GetFieldIndex)(def, "time"), ispeed = RBL_GEO(OGR_FD_GetFieldIndex)(def, "speed");
    for (int k = 0; ispeed < 0 && k < RBL_GEO(OGR_FD_GetFieldCount)(def); ++k) /* extensions: <...:speed> */
        if (ends_with(RBL_GEO(OGR_Fld_GetNameRef)(RBL_GEO(OGR_FD_GetFieldDefn)(def, k)), "speed")) ispeed = k;
    if (itime < 0) {
        RBL_GEO(GDALClose)(ds);
        return rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "track points with <time>", "no time field");
    }
    builder b;
    memset(&b, 0, sizeof b);
    b.has_speed = ispeed >= 0;
    RBL_GEO(OGR_L_ResetReading)(layer);
    OGRFeatureH f;
    rbl_status st = RBL_OK;
    long k = 0;
    while (!st && (f = RBL_GEO(OGR_L_GetNextFeature)(layer)) != NULL) {
        ++k;
        OGRGeometryH g = RBL_GEO(OGR_F_GetGeometryRef)(f);
        int y, mo, d, h, mi, tz;
        float sec;
        if (!g || !RBL_GEO(OGR_F_IsFieldSetAndNotNull)(f, itime) ||
            !RBL_GEO(OGR_F_GetFieldAsDateTimeEx)(f, itime, &y, &mo, &d, &h, &mi, &sec, &tz)) {
            st = rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "a position and a <time> on every track point",
                               "track point %ld has none", k);
        } else {
            double t = days_from_civil(y, mo, d) * 86400.0 + h * 3600.0 + mi * 60.0 + sec;
            if (tz > 1) t -= (tz - 100) * 900.0; /* OGR: 100 = UTC, steps of 15 minutes */
            double v = ispeed >= 0 ? RBL_GEO(OGR_F_GetFieldAsDouble)(f, ispeed) : 0.0;
            if (b.has_speed && !RBL_GEO(OGR_F_IsFieldSetAndNotNull)(f, ispeed)) b.has_speed = 0;
            if (push(&b, t, RBL_GEO(OGR_G_GetY)(g, 0), RBL_GEO(OGR_G_GetX)(g, 0), v))
                st = rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory");
        }
        RBL_GEO(OGR_F_Destroy)(f);
    }
    RBL_GEO(GDALClose)(ds);
    if (st) {
        builder_free(&b);
        return st;
    }
    return finish(&b, path, 1, l, err);
}

/* ---- every format ---- */

static size_t split_lines(char *text, char ***out) {
    size_t n = 0, cap = 1024;
    char **lines = malloc(cap * sizeof *lines);
    for (char *p = text; lines && *p;) {
        if (n == cap) {
            char **nl = realloc(lines, 2 * cap * sizeof *lines);
            if (!nl) break;
            lines = nl;
            cap *= 2;
        }
        lines[n++] = p;
        char *e = strchr(p, '\n');
        if (!e) break;
        *e = '\0';
        if (e > p && e[-1] == '\r') e[-1] = '\0';
        p = e + 1;
    }
    *out = lines;
    return lines ? n : 0;
}

rbl_status rbl_log_read_any(const char *path, const char *columns, rbl_log *l, rbl_error *err) {
    memset(l, 0, sizeof *l);
    if (ends_with(path, ".gpx")) return read_gpx(path, l, err);
    if (ends_with(path, ".json")) {
        rbl_status st = rbl_log_read(path, columns, l, err);
        if (!st) l->frame = RBL_FRAME_FASTF1;
        return st;
    }
    char *text = NULL;
    rbl_status st = rbl_read_file(path, &text, NULL, err);
    if (st) return st;
    char **lines = NULL;
    size_t nl = split_lines(text, &lines);
    size_t header = 0;
    if (ends_with(path, ".vbo")) st = read_vbo(path, lines, nl, l, err);
    else if (latlon_header_line(lines, nl, columns, &header)) st = read_latlon_csv(path, lines, nl, header, columns, l, err);
    else st = rbl_log_read(path, columns, l, err); /* CSV with x/y positions */
    free(lines);
    free(text);
    return st;
}

/* ---- projection ---- */

static rbl_status speed_from_positions(rbl_log *l, rbl_error *err) {
    size_t n = l->count;
    l->tv = malloc(n * sizeof(double));
    l->v = malloc(n * sizeof(double));
    if (!l->tv || !l->v) return rbl_error_set(err, RBL_ERR_NOMEM, l->name, -1, NULL, "out of memory");
    /* central differences of the positions */
    for (size_t i = 0; i < n; ++i) {
        size_t a = i ? i - 1 : 0, b = i + 1 < n ? i + 1 : n - 1;
        l->tv[i] = l->t[i];
        l->v[i] = hypot(l->x[b] - l->x[a], l->y[b] - l->y[a]) / (l->t[b] - l->t[a]);
    }
    l->v_count = n;
    return RBL_OK;
}

rbl_status rbl_log_project(rbl_log *l, const rbl_georef *geo, rbl_georef *used, rbl_error *err) {
    if (l->frame != RBL_FRAME_WGS84 || l->has_positions || !l->lat) return RBL_OK;
    rbl_georef g;
    if (geo && geo->valid && geo->epsg > 0) g = *geo;
    else if (used && used->valid) g = *used;
    else {
        memset(&g, 0, sizeof g);
        g.valid = 1;
        g.lat = l->lat[0];
        g.lon = l->lon[0];
        g.epsg = rbl_utm_epsg(g.lat, g.lon);
        rbl_status st = rbl_utm_forward(g.epsg, &g.lat, &g.lon, 1, &g.easting, &g.northing, err);
        if (st) return st;
    }
    if (used && !used->valid) *used = g;
    free(l->x);
    free(l->y);
    l->x = malloc(l->count * sizeof(double));
    l->y = malloc(l->count * sizeof(double));
    if (!l->x || !l->y) return rbl_error_set(err, RBL_ERR_NOMEM, l->name, -1, NULL, "out of memory");
    rbl_status st = rbl_utm_forward(g.epsg, l->lat, l->lon, l->count, l->x, l->y, err);
    if (st) {
        if (!err->file[0]) snprintf(err->file, sizeof err->file, "%s", l->name);
        return st;
    }
    for (size_t i = 0; i < l->count; ++i) {
        l->x[i] -= g.easting;
        l->y[i] -= g.northing;
    }
    l->has_positions = 1;
    if (!l->v_count) return speed_from_positions(l, err);
    return RBL_OK;
}
