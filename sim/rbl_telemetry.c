/* Logged laps: reading (CSV, FastF1 JSON), a track reference, alignment by projection, lap closing. */
#define _POSIX_C_SOURCE 200809L
#include "rbl_telemetry.h"
#include "rbl_range.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_csv.h"
#include "rbl_math.h"
#include "rbl_spline.h"

void rbl_log_free(rbl_log *l) {
    if (!l) return;
    free(l->t);
    free(l->x);
    free(l->y);
    free(l->tv);
    free(l->v);
    free(l->lat);
    free(l->lon);
    memset(l, 0, sizeof *l);
}

/* "0 days 00:01:15.227000" or a plain number of seconds */
static int parse_time(const char *s, double *out) {
    while (*s == ' ' || *s == '"') ++s;
    double days = 0.0, h = 0.0, m = 0.0, sec = 0.0;
    if (strstr(s, "days")) {
        if (sscanf(s, "%lf days %lf:%lf:%lf", &days, &h, &m, &sec) != 4) return -1;
        *out = days * 86400.0 + h * 3600.0 + m * 60.0 + sec;
        return 0;
    }
    char *end;
    *out = strtod(s, &end);
    return end == s ? -1 : 0;
}

/* The span [begin, end) of the JSON value that follows "key": inside [from, to). */
static const char *json_find(const char *from, const char *to, const char *key, const char **vend) {
    char pat[80];
    snprintf(pat, sizeof pat, "\"%s\"", key);
    size_t pl = strlen(pat);
    for (const char *p = from; p + pl < to; ++p) {
        if (memcmp(p, pat, pl) != 0) continue;
        const char *q = p + pl;
        while (q < to && isspace((unsigned char)*q)) ++q;
        if (q >= to || *q != ':') continue;
        ++q;
        while (q < to && isspace((unsigned char)*q)) ++q;
        /* the value's end: match brackets/braces, skip strings */
        int depth = 0, in_str = 0;
        const char *r = q;
        for (; r < to; ++r) {
            char c = *r;
            if (in_str) {
                if (c == '\\') ++r;
                else if (c == '"') in_str = 0;
                continue;
            }
            if (c == '"') in_str = 1;
            else if (c == '[' || c == '{') ++depth;
            else if (c == ']' || c == '}') {
                if (depth == 0) break;
                if (--depth == 0) {
                    ++r;
                    break;
                }
            } else if (c == ',' && depth == 0) break;
        }
        *vend = r;
        return q;
    }
    return NULL;
}

/* An array of numbers or time strings; returns the count (malloc'd *out), or -1 on a malformed entry. */
static long json_array(const char *b, const char *e, double **out) {
    if (!b || *b != '[') return -1;
    size_t cap = 256, n = 0;
    double *v = malloc(cap * sizeof *v);
    const char *p = b + 1;
    while (p < e && v) {
        while (p < e && (isspace((unsigned char)*p) || *p == ',')) ++p;
        if (p >= e || *p == ']') break;
        double x;
        char buf[64];
        size_t k = 0;
        if (*p == '"') {
            ++p;
            while (p < e && *p != '"' && k < sizeof buf - 1) buf[k++] = *p++;
            ++p;
        } else {
            while (p < e && *p != ',' && *p != ']' && !isspace((unsigned char)*p) && k < sizeof buf - 1) buf[k++] = *p++;
        }
        buf[k] = '\0';
        if (strcmp(buf, "null") == 0 || strcmp(buf, "NaN") == 0) x = NAN;
        else if (parse_time(buf, &x) != 0) {
            free(v);
            return -1;
        }
        if (n == cap) {
            cap *= 2;
            double *nv = realloc(v, cap * sizeof *nv);
            if (!nv) {
                free(v);
                return -1;
            }
            v = nv;
        }
        v[n++] = x;
    }
    *out = v;
    return (long)n;
}

static rbl_status read_fastf1(const char *path, rbl_log *l, rbl_error *err) {
    char *buf = NULL;
    size_t len = 0;
    rbl_status st = rbl_read_file(path, &buf, &len, err);
    if (st) return st;
    const char *end = buf + len, *te, *pe, *ve;
    const char *tel = json_find(buf, end, "telemetry", &te), *pos = json_find(buf, end, "position_data", &pe);
    if (!tel || !pos) {
        free(buf);
        return rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "a FastF1 export with telemetry and position_data",
                             "missing %s", tel ? "position_data" : "telemetry");
    }
    double *tt = NULL, *sp = NULL, *pt = NULL, *px = NULL, *py = NULL;
    const char *b;
    long ntt = (b = json_find(tel, te, "Time", &ve)) ? json_array(b, ve, &tt) : -1;
    long nsp = (b = json_find(tel, te, "Speed", &ve)) ? json_array(b, ve, &sp) : -1;
    long npt = (b = json_find(pos, pe, "Time", &ve)) ? json_array(b, ve, &pt) : -1;
    long npx = (b = json_find(pos, pe, "X", &ve)) ? json_array(b, ve, &px) : -1;
    long npy = (b = json_find(pos, pe, "Y", &ve)) ? json_array(b, ve, &py) : -1;
    if (ntt < 2 || nsp != ntt || npt < 4 || npx != npt || npy != npt) {
        free(tt), free(sp), free(pt), free(px), free(py), free(buf);
        return rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "telemetry.Time/Speed and position_data.Time/X/Y arrays of equal length",
                             "arrays of %ld/%ld and %ld/%ld/%ld entries", ntt, nsp, npt, npx, npy);
    }
    l->count = (size_t)npt;
    l->t = pt;
    l->x = px;
    l->y = py;
    for (long i = 0; i < npt; ++i) {
        l->x[i] *= 0.1; /* 1/10 m */
        l->y[i] *= 0.1;
    }
    l->v_count = (size_t)ntt;
    l->tv = tt;
    l->v = sp;
    for (long i = 0; i < ntt; ++i) l->v[i] /= 3.6;
    l->has_positions = 1;
    l->logged_lap_time = NAN;
    if ((b = json_find(buf, end, "lap_time_seconds", &ve))) l->logged_lap_time = strtod(b, NULL);
    double *sec = NULL;
    if ((b = json_find(buf, end, "sector_times", &ve)) && json_array(b, ve, &sec) == 3)
        for (int k = 0; k < 3; ++k) l->logged_sectors[k] = sec[k];
    free(sec);
    if ((b = json_find(buf, end, "driver", &ve)) && *b == '"') snprintf(l->name, sizeof l->name, "%.*s", (int)(ve - b - 2), b + 1);
    free(buf);
    for (size_t i = 0; i < l->count; ++i)
        if (!isfinite(l->t[i]) || !isfinite(l->x[i]) || !isfinite(l->y[i]) || (i && l->t[i] <= l->t[i - 1]))
            return rbl_error_set(err, RBL_ERR_VALUE, path, -1, "finite, increasing position samples",
                                 "position_data sample %zu (t = %g)", i, l->t[i]);
    /* the plausible ranges (docs/input-ranges.md): positions, times, and speeds that are numbers in [0, 200] m/s
     * sampled forward in time (a null, a negative speed or a clock running backwards is a broken export) */
    for (size_t i = 0; i < l->count && !st; ++i) {
        st = rbl_range_check(path, -1, "position_data.X", l->x[i], -RBL_RANGE_XY_M, RBL_RANGE_XY_M, "m", err);
        if (!st) st = rbl_range_check(path, -1, "position_data.Y", l->y[i], -RBL_RANGE_XY_M, RBL_RANGE_XY_M, "m", err);
        if (!st) st = rbl_range_check(path, -1, "position_data.Time", l->t[i], -RBL_RANGE_TIME_S, RBL_RANGE_TIME_S, "s", err);
    }
    for (size_t i = 0; i < l->v_count && !st; ++i) {
        if (!isfinite(l->tv[i]) || (i && !(l->tv[i] > l->tv[i - 1])))
            return rbl_error_set(err, RBL_ERR_VALUE, path, -1, "telemetry.Time finite and increasing",
                                 "telemetry sample %zu: Time = %g s after %g s", i, l->tv[i], i ? l->tv[i - 1] : 0.0);
        if (!(l->v[i] >= 0.0 && l->v[i] <= RBL_RANGE_SPEED_MPS))
            return rbl_error_set(err, RBL_ERR_VALUE, path, -1, "0 <= Speed <= 720 km/h (docs/input-ranges.md)",
                                 "telemetry sample %zu: Speed = %g km/h", i, l->v[i] * 3.6);
    }
    return st;
}

static int colspec(const char *columns, const char *key, char *out, size_t n) {
    if (!columns) return 0;
    size_t kl = strlen(key);
    for (const char *p = columns; *p;) {
        if (strncmp(p, key, kl) == 0 && p[kl] == '=') {
            const char *q = p + kl + 1, *e = strchr(q, ',');
            size_t l = e ? (size_t)(e - q) : strlen(q);
            snprintf(out, n, "%.*s", (int)l, q);
            return 1;
        }
        const char *e = strchr(p, ',');
        if (!e) break;
        p = e + 1;
    }
    return 0;
}

static rbl_status read_csv_log(const char *path, const char *columns, rbl_log *l, rbl_error *err) {
    rbl_csv csv;
    rbl_status st = rbl_csv_read(path, &csv, err);
    if (st) return st;
    char ct[64] = "", cv[64] = "", cx[64] = "", cy[64] = "";
    static const char *const tn[] = {"t_s", "time_s", "time", "Time", "laptime_s", NULL};
    static const char *const vn[] = {"v_mps", "speed_mps", "speed", "Speed", NULL};
    static const char *const vk[] = {"speed_kph", "speed_kmh", "v_kph", "Speed_kph", NULL};
    static const char *const xn[] = {"x_m", "x", "X", NULL}, *const yn[] = {"y_m", "y", "Y", NULL};
    int it = colspec(columns, "time", ct, sizeof ct) ? rbl_csv_column(&csv, ct) : rbl_csv_column_any(&csv, tn);
    double vscale = 1.0;
    int iv;
    if (colspec(columns, "speed", cv, sizeof cv)) {
        char *colon = strchr(cv, ':');
        if (colon) {
            if (strcmp(colon + 1, "kph") == 0 || strcmp(colon + 1, "kmh") == 0) vscale = 1.0 / 3.6;
            *colon = '\0';
        }
        iv = rbl_csv_column(&csv, cv);
    } else {
        iv = rbl_csv_column_any(&csv, vk);
        if (iv >= 0) vscale = 1.0 / 3.6;
        else iv = rbl_csv_column_any(&csv, vn);
    }
    int ix = colspec(columns, "x", cx, sizeof cx) ? rbl_csv_column(&csv, cx) : rbl_csv_column_any(&csv, xn);
    int iy = colspec(columns, "y", cy, sizeof cy) ? rbl_csv_column(&csv, cy) : rbl_csv_column_any(&csv, yn);
    if (it < 0 || iv < 0 || ix < 0 || iy < 0) {
        st = rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "time, speed and x/y columns (or --columns time=..,speed=..,x=..,y=..)",
                           "missing the %s column", it < 0 ? "time" : (iv < 0 ? "speed" : "x/y position"));
        rbl_csv_free(&csv);
        return st;
    }
    size_t n = csv.row_count;
    l->count = l->v_count = n;
    l->t = malloc(n * sizeof(double));
    l->x = malloc(n * sizeof(double));
    l->y = malloc(n * sizeof(double));
    l->tv = malloc(n * sizeof(double));
    l->v = malloc(n * sizeof(double));
    l->has_positions = 1;
    l->logged_lap_time = NAN;
    for (size_t r = 0; r < n && !st; ++r) {
        st = rbl_csv_number_in(&csv, r, (size_t)it, -RBL_RANGE_TIME_S, RBL_RANGE_TIME_S, "s", &l->t[r], err);
        if (!st) st = rbl_csv_number(&csv, r, (size_t)iv, &l->v[r], err);
        if (!st) st = rbl_csv_number_in(&csv, r, (size_t)ix, -RBL_RANGE_XY_M, RBL_RANGE_XY_M, "m", &l->x[r], err);
        if (!st) st = rbl_csv_number_in(&csv, r, (size_t)iy, -RBL_RANGE_XY_M, RBL_RANGE_XY_M, "m", &l->y[r], err);
        if (st) break;
        l->v[r] *= vscale;
        l->tv[r] = l->t[r];
        if (l->v[r] < 0.0 || l->v[r] > 200.0)
            st = rbl_error_set(err, RBL_ERR_VALUE, path, csv.lines[r], "a speed in [0, 200] m/s", "speed = %g m/s", l->v[r]);
        else if (r > 0 && !(l->t[r] > l->t[r - 1]))
            st = rbl_error_set(err, RBL_ERR_VALUE, path, csv.lines[r], "increasing time", "time = %g after %g", l->t[r], l->t[r - 1]);
    }
    if (!st && n < 4) st = rbl_error_set(err, RBL_ERR_VALUE, path, -1, "at least 4 samples", "%zu rows", n);
    rbl_csv_free(&csv);
    const char *slash = strrchr(path, '/');
    snprintf(l->name, sizeof l->name, "%s", slash ? slash + 1 : path);
    return st;
}

rbl_status rbl_log_read(const char *path, const char *columns, rbl_log *l, rbl_error *err) {
    memset(l, 0, sizeof *l);
    size_t n = strlen(path);
    rbl_status st = n > 5 && strcmp(path + n - 5, ".json") == 0 ? read_fastf1(path, l, err) : read_csv_log(path, columns, l, err);
    if (st) rbl_log_free(l);
    return st;
}

void rbl_track_ref_free(rbl_track_ref *r) {
    free(r->x);
    free(r->y);
    free(r->s);
    memset(r, 0, sizeof *r);
}

/* resample a closed polyline (x, y, n points) at 1 m */
static rbl_status ref_from_points(const double *x, const double *y, size_t n, rbl_track_ref *ref, rbl_error *err) {
    memset(ref, 0, sizeof *ref);
    /* periodic interpolating splines x(u), y(u) in the chord-length parameter */
    double *u = malloc(n * sizeof *u);
    u[0] = 0.0;
    for (size_t i = 1; i < n; ++i) u[i] = u[i - 1] + hypot(x[i] - x[i - 1], y[i] - y[i - 1]) + 1e-9;
    double P = u[n - 1] + hypot(x[0] - x[n - 1], y[0] - y[n - 1]) + 1e-9;
    rbl_spline sx, sy;
    rbl_status st = rbl_spline_create(&sx, RBL_SPLINE_PERIODIC, u, x, n, 0, 0, P, err);
    if (!st) st = rbl_spline_create(&sy, RBL_SPLINE_PERIODIC, u, y, n, 0, 0, P, err);
    free(u);
    if (st) return st;
    size_t m = (size_t)ceil(P / 0.25);
    double *fx = malloc((m + 1) * sizeof *fx), *fy = malloc((m + 1) * sizeof *fy), *fs = malloc((m + 1) * sizeof *fs);
    for (size_t k = 0; k <= m; ++k) {
        double uu = P * (double)k / (double)m;
        fx[k] = rbl_spline_value(&sx, uu);
        fy[k] = rbl_spline_value(&sy, uu);
        fs[k] = k ? fs[k - 1] + hypot(fx[k] - fx[k - 1], fy[k] - fy[k - 1]) : 0.0;
    }
    rbl_spline_destroy(&sx);
    rbl_spline_destroy(&sy);
    double L = fs[m];
    /* a trace that does not go anywhere (every sample at one point, a loop of less than a metre) has no stations
     * to project on: refuse it here, where the length is known, instead of dividing by a count of 0 later */
    if (!(L >= RBL_TRACK_REF_MIN_LENGTH)) {
        free(fx);
        free(fy);
        free(fs);
        return rbl_error_set(err, RBL_ERR_GEOMETRY, NULL, -1, "a trace at least 100 m long (a lap's positions)",
                             "the positions span a trace of %.3g m", L);
    }
    size_t c = (size_t)floor(L);
    ref->count = c;
    ref->length = L;
    ref->x = malloc(c * sizeof(double));
    ref->y = malloc(c * sizeof(double));
    ref->s = malloc(c * sizeof(double));
    size_t k = 0;
    for (size_t i = 0; i < c; ++i) {
        double s = (double)i;
        while (k + 1 < m && fs[k + 1] < s) ++k;
        double f = fs[k + 1] > fs[k] ? (s - fs[k]) / (fs[k + 1] - fs[k]) : 0.0;
        ref->x[i] = fx[k] + f * (fx[k + 1] - fx[k]);
        ref->y[i] = fy[k] + f * (fy[k + 1] - fy[k]);
        ref->s[i] = s;
    }
    free(fx);
    free(fy);
    free(fs);
    return RBL_OK;
}

rbl_status rbl_track_ref_from_log(const rbl_log *log, rbl_track_ref *ref, rbl_error *err) {
    if (!log->has_positions || log->count < 8)
        return rbl_error_set(err, RBL_ERR_VALUE, log->name, -1, "a log with at least 8 positions", "no positions");
    return ref_from_points(log->x, log->y, log->count, ref, err);
}

rbl_status rbl_track_ref_from_road(const rbl_road *road, rbl_track_ref *ref, rbl_error *err) {
    double L = rbl_road_length(road);
    size_t n = (size_t)ceil(L / 2.0);
    double *x = malloc(n * sizeof *x), *y = malloc(n * sizeof *y);
    for (size_t i = 0; i < n; ++i) {
        rbl_road_point p;
        rbl_road_eval(road, L * (double)i / (double)n, &p, NULL);
        double enu[3];
        rbl_ned_to_enu(p.pos, enu);
        x[i] = enu[0];
        y[i] = enu[1];
    }
    rbl_status st = ref_from_points(x, y, n, ref, err);
    free(x);
    free(y);
    return st;
}

/* nearest point of the reference polyline to (px, py), searched in [lo, hi] (station indices, wrapping) */
static double project(const rbl_track_ref *r, double px, double py, long lo, long hi, long *at) {
    long n = (long)r->count;
    double best = INFINITY, bs = 0.0;
    for (long ii = lo; ii <= hi; ++ii) {
        long i = ((ii % n) + n) % n, j = (i + 1) % n;
        double ax = r->x[i], ay = r->y[i], bx = r->x[j] - ax, by = r->y[j] - ay;
        double l2 = bx * bx + by * by;
        double f = l2 > 0 ? rbl_clamp(((px - ax) * bx + (py - ay) * by) / l2, 0.0, 1.0) : 0.0;
        double d = rbl_sq(px - ax - f * bx) + rbl_sq(py - ay - f * by);
        if (d < best) {
            best = d;
            bs = (double)ii + f * (j == 0 ? r->length - r->s[i] : 1.0);
            *at = ii;
        }
    }
    return bs;
}

static double speed_at(const rbl_log *l, double t) { return rbl_interp1(l->tv, l->v, l->v_count, t); }

double rbl_track_line(const rbl_log *logs, size_t count, const rbl_track_ref *ref) {
    double L = ref->length, base = 0.0, acc = 0.0;
    for (size_t k = 0; k < count; ++k) {
        long at = 0;
        double s0 = project(ref, logs[k].x[0], logs[k].y[0], 0, (long)ref->count - 1, &at);
        double line = s0 - speed_at(&logs[k], logs[k].t[0]) * logs[k].t[0];
        if (k == 0) base = line;
        acc += remainder(line - base, L);
    }
    double s = base + acc / (double)count;
    s = fmod(s, L);
    return s < 0 ? s + L : s;
}

void rbl_aligned_free(rbl_aligned *a) {
    free(a->t);
    free(a->s);
    free(a->v);
    free(a->t_grid);
    free(a->v_grid);
    memset(a, 0, sizeof *a);
}

/* Distance travelled since t = 0 by the logged speed (trapezoids between the speed samples; constant
 * speed before the first and after the last sample). */
static double speed_distance(const rbl_log *l, const double *cum, double t) {
    size_t n = l->v_count;
    if (t <= l->tv[0]) return l->v[0] * t;
    if (t >= l->tv[n - 1]) return cum[n - 1] + l->v[n - 1] * (t - l->tv[n - 1]);
    size_t lo = 0, hi = n - 1;
    while (hi - lo > 1) {
        size_t mid = (lo + hi) / 2;
        if (l->tv[mid] <= t)
            lo = mid;
        else
            hi = mid;
    }
    double dt = t - l->tv[lo], h = l->tv[lo + 1] - l->tv[lo];
    double vt = l->v[lo] + (l->v[lo + 1] - l->v[lo]) * (h > 0.0 ? dt / h : 0.0);
    return cum[lo] + 0.5 * (l->v[lo] + vt) * dt;
}

/* A linear spline with values c[0..nk) at t = k h, extended linearly beyond the ends. */
static double lin_spline(const double *c, int nk, double h, double t) {
    int k = (int)floor(t / h);
    if (k > nk - 2) k = nk - 2;
    if (k < 0) k = 0;
    double f = t / h - (double)k;
    return c[k] + f * (c[k + 1] - c[k]);
}

rbl_status rbl_align(const rbl_log *l, const rbl_track_ref *ref, double s_line, rbl_aligned *a, rbl_error *err) {
    memset(a, 0, sizeof *a);
    if (!l->has_positions) return rbl_error_set(err, RBL_ERR_VALUE, l->name, -1, "positions", "the log has none");
    size_t n = l->count;
    double L = ref->length;
    a->count = n;
    if (n < 4) return rbl_error_set(err, RBL_ERR_VALUE, l->name, -1, "at least 4 position samples", "%zu", n);
    a->t = calloc(n, sizeof(double));
    a->s = calloc(n, sizeof(double));
    a->v = calloc(n, sizeof(double));
    if (!a->t || !a->s || !a->v) {
        rbl_aligned_free(a);
        return rbl_error_set(err, RBL_ERR_NOMEM, l->name, -1, NULL, "out of memory");
    }
    long at = 0, cur = 0;
    double prev = -INFINITY;
    for (size_t i = 0; i < n; ++i) {
        double sr = i == 0 ? project(ref, l->x[i], l->y[i], 0, (long)ref->count - 1, &at)
                           : project(ref, l->x[i], l->y[i], cur - 30, cur + 120, &at);
        cur = at;
        double d = fmod(sr - s_line, L);
        if (d < 0) d += L;
        if (i == 0 && d > 0.5 * L) d -= L; /* just before the line */
        while (i > 0 && d < prev - 0.5 * L) d += L;
        while (i > 0 && d > prev + 0.5 * L) d -= L; /* still before the line, like the first */
        if (i > 0 && d <= prev) d = prev + 1e-6;
        a->t[i] = l->t[i];
        a->s[i] = d;
        a->v[i] = speed_at(l, l->t[i]);
        prev = d;
    }
    /* The distance along the reference as the integrated logged speed d(t) plus a slowly varying
     * correction c(t), a linear spline with knots every 10 s fitted by least squares to all the position
     * samples: the positions of a ~4 Hz log carry timing jitter of several hundredths of a second (metres at
     * racing speed), the speed integral does not, but it drifts with the wheel-speed calibration and the
     * driven line; the fit takes the level from the positions and the shape from the speed. The car is at
     * S(0) = c(0) when its time is zero (the line), and the lap closes where it has covered one lap from
     * there: S(T) = c(0) + L. (Knots every 5-15 s give lap errors within 0.09-0.12 s on the Hungaroring
     * logs, 10 s the smallest; fits over the whole lap, or the extrapolation of the first and last samples,
     * 0.13-0.14 s.) */
    enum { MAXK = 64 };
    double *cum = malloc(l->v_count * sizeof(double));
    double (*A)[MAXK + 1] = malloc(MAXK * sizeof *A); /* normal equations of the spline fit */
    if (!cum || !A) {
        free(cum);
        free(A);
        rbl_aligned_free(a);
        return rbl_error_set(err, RBL_ERR_NOMEM, l->name, -1, NULL, "out of memory");
    }
    cum[0] = l->v[0] * l->tv[0];
    for (size_t i = 1; i < l->v_count; ++i) cum[i] = cum[i - 1] + 0.5 * (l->v[i] + l->v[i - 1]) * (l->tv[i] - l->tv[i - 1]);
    const double knot_dt = 10.0;
    double tmax = a->t[n - 1];
    int nk = (int)ceil(tmax / knot_dt) + 1;
    if (nk < 2) nk = 2;
    if (nk > MAXK) nk = MAXK;
    double h = tmax > 0.0 ? tmax / (double)(nk - 1) : 1.0;
    memset(A, 0, MAXK * sizeof *A);
    for (size_t i = 0; i < n; ++i) {
        double t = a->t[i], r = a->s[i] - speed_distance(l, cum, t);
        int k = (int)floor(t / h);
        if (k > nk - 2) k = nk - 2;
        if (k < 0) k = 0;
        double f = t / h - (double)k, w0 = 1.0 - f, w1 = f;
        A[k][k] += w0 * w0;
        A[k][k + 1] += w0 * w1;
        A[k + 1][k] += w0 * w1;
        A[k + 1][k + 1] += w1 * w1;
        A[k][nk] += w0 * r;
        A[k + 1][nk] += w1 * r;
    }
    for (int k = 0; k < nk; ++k) A[k][k] += 1e-9; /* a knot interval without samples */
    for (int c = 0; c < nk; ++c) /* Gauss-Jordan (symmetric positive definite, banded) */
        for (int r = 0; r < nk; ++r) {
            if (r == c) continue;
            double f = A[r][c] / A[c][c];
            for (int q = c; q <= nk; ++q) A[r][q] -= f * A[c][q];
        }
    double cval[MAXK];
    for (int k = 0; k < nk; ++k) cval[k] = A[k][nk] / A[k][k];
    double P0 = cval[0];
    double T = a->t[n - 1] + (L - a->s[n - 1]) / fmax(a->v[n - 1], 1.0);
    for (int it = 0; it < 50; ++it) {
        double f = speed_distance(l, cum, T) + lin_spline(cval, nk, h, T) - P0 - L;
        double df = speed_at(l, T) + (cval[nk - 1] - cval[nk - 2]) / h;
        if (!(df > 1.0)) break;
        double dT = f / df;
        T -= dT;
        if (fabs(dT) < 1e-9) break;
    }
    /* the samples' distances from the line on the fit (monotone, free of the jitter) */
    for (size_t i = 0; i < n; ++i) a->s[i] = speed_distance(l, cum, a->t[i]) + lin_spline(cval, nk, h, a->t[i]) - P0;
    for (size_t i = 1; i < n; ++i)
        if (a->s[i] <= a->s[i - 1]) a->s[i] = a->s[i - 1] + 1e-6;
    free(cum);
    free(A);
    a->lap_time = T;

    /* t(s), v(s) on a 1 m grid, extrapolated with the speed at the ends */
    size_t m = (size_t)floor(L) + 1;
    a->grid = m;
    a->t_grid = malloc(m * sizeof(double));
    a->v_grid = malloc(m * sizeof(double));
    size_t k = 0;
    for (size_t g = 0; g < m; ++g) {
        double s = (double)g;
        if (s <= a->s[0]) {
            a->t_grid[g] = a->t[0] - (a->s[0] - s) / fmax(a->v[0], 1.0);
            a->v_grid[g] = a->v[0];
        } else if (s >= a->s[n - 1]) {
            a->t_grid[g] = a->t[n - 1] + (s - a->s[n - 1]) / fmax(a->v[n - 1], 1.0);
            a->v_grid[g] = a->v[n - 1];
        } else {
            while (k + 1 < n && a->s[k + 1] < s) ++k;
            double f = (s - a->s[k]) / (a->s[k + 1] - a->s[k]);
            a->t_grid[g] = a->t[k] + f * (a->t[k + 1] - a->t[k]);
            a->v_grid[g] = a->v[k] + f * (a->v[k + 1] - a->v[k]);
        }
    }
    a->t_grid[m - 1] = a->lap_time;
    return RBL_OK;
}

double rbl_aligned_time_at(const rbl_aligned *a, double s) {
    if (s <= 0.0) return a->t_grid[0];
    size_t i = (size_t)floor(s);
    if (i + 1 >= a->grid) return a->t_grid[a->grid - 1];
    double f = s - (double)i;
    return a->t_grid[i] + f * (a->t_grid[i + 1] - a->t_grid[i]);
}
