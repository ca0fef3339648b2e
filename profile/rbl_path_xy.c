/* A racing line given by its plan positions (x_m, y_m, ENU; e.g. TUM GRTO's traj_race_cl), expressed over a
 * road as n(s) with the n' and n'' that reproduce the line's own heading and curvature. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_csv.h"
#include "rbl_math.h"
#include "rbl_path.h"
#include "rbl_range.h"
#include "rbl_spline.h"

/* Samples per station: the line is written at four points per station spacing of the path that will hold it,
 * so that every station coincides with a sample and takes its n, n', n'' exactly (the quintic Hermite between
 * samples only serves a path at another step). */
#define XY_SAMPLES_PER_STATION 4

static const char *const xy_n_names[] = {"n_m", "n_opt", "n", NULL};

int rbl_path_file_is_xy(const char *path) {
    rbl_csv csv;
    if (rbl_csv_read(path, &csv, NULL) != RBL_OK) return 0;
    int xy = rbl_csv_column(&csv, "x_m") >= 0 && rbl_csv_column(&csv, "y_m") >= 0 &&
             rbl_csv_column_any(&csv, xy_n_names) < 0;
    rbl_csv_free(&csv);
    return xy;
}

/* The line's points in the internal frame (X north, Y east), without consecutive repeats (closer than 1 mm)
 * and without a closing repeat of the first point; *lines: the file line of each kept point. */
static rbl_status read_points(const char *path, double **X, double **Y, size_t *count, rbl_error *err) {
    rbl_csv csv;
    rbl_status st = rbl_csv_read(path, &csv, err);
    if (st) return st;
    int cx = rbl_csv_column(&csv, "x_m"), cy = rbl_csv_column(&csv, "y_m");
    size_t n = csv.row_count;
    double *x = malloc((n ? n : 1) * sizeof *x), *y = malloc((n ? n : 1) * sizeof *y);
    if (!x || !y) st = rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory");
    size_t k = 0;
    for (size_t r = 0; r < n && !st; ++r) {
        double e, nn;
        st = rbl_csv_number_in(&csv, r, (size_t)cx, -RBL_RANGE_XY_M, RBL_RANGE_XY_M, "m", &e, err);
        if (!st) st = rbl_csv_number_in(&csv, r, (size_t)cy, -RBL_RANGE_XY_M, RBL_RANGE_XY_M, "m", &nn, err);
        if (st) break;
        if (k > 0 && hypot(nn - x[k - 1], e - y[k - 1]) < 1e-3) continue;
        x[k] = nn; /* north */
        y[k] = e;  /* east */
        ++k;
    }
    if (!st && k > 1 && hypot(x[k - 1] - x[0], y[k - 1] - y[0]) < 1e-3) --k;
    if (!st && k < 4) st = rbl_error_set(err, RBL_ERR_VALUE, path, -1, "at least 4 distinct points", "%zu points", k);
    rbl_csv_free(&csv);
    if (st) {
        free(x);
        free(y);
        return st;
    }
    *X = x;
    *Y = y;
    *count = k;
    return RBL_OK;
}

/* The line where the road's cross-section at s meets it in plan: the ribbon's points p(s) + n n^(s) project onto
 * the plan line through p(s) along n^'s plan components, so Newton on g(a) = (P(a) - p(s)) x n^(s) (plan cross
 * product, signed so that it grows along the road) along the line's chord-length parameter a from *a (updated;
 * wrapped into the period). On a road both pitched and banked n^ and t are not perpendicular in plan: the
 * plane through p(s) normal to t's plan components missed the cross-section by up to 2 mm in n on Mugello.
 * Returns 0 when it does not converge. */
static int meet_normal(const rbl_spline *sx, const rbl_spline *sy, double period, const rbl_road_point *r, double *a,
                       double fx[3], double fy[3]) {
    double sg = r->t[0] * r->n[1] - r->t[1] * r->n[0] > 0.0 ? 1.0 : -1.0;
    for (int it = 0; it < 30; ++it) {
        rbl_spline_eval(sx, *a, 2, fx, NULL);
        rbl_spline_eval(sy, *a, 2, fy, NULL);
        double g = sg * ((fx[0] - r->pos[0]) * r->n[1] - (fy[0] - r->pos[1]) * r->n[0]);
        double dg = sg * (fx[1] * r->n[1] - fy[1] * r->n[0]);
        if (!(dg > 0.05)) dg = 0.05;
        double step = rbl_clamp(-g / dg, -5.0, 5.0);
        *a = fmod(*a + step, period);
        if (*a < 0.0) *a += period;
        if (fabs(step) < 1e-10) {
            rbl_spline_eval(sx, *a, 2, fx, NULL);
            rbl_spline_eval(sy, *a, 2, fy, NULL);
            return 1;
        }
    }
    return 0;
}

static inline double cross2(const double a[2], const double b[2]) { return a[0] * b[1] - a[1] * b[0]; }

/* One sample: the line's point P on the cross-section at s, its plan tangent P' and plan curvature kl (> 0
 * turning right), over the road point r: its n (P = p(s) + n n^ in plan) and the n', n'' with which the path
 * on the surface, r = p + n n^, projects onto the line. With the frame derivatives of docs/model.md §1.2
 * (t' = Oz n^ - Oy m, n^' = -Oz t + Ox m, m' = Oy t - Ox n^) and q = 1 - n Oz:
 *   r'  = q t + n' n^ + n Ox m,
 *   r'' = n'' n^ + [q' - n' Oz + n Ox Oy] t + [q Oz - n Ox^2] n^ + [-q Oy + 2 n' Ox + n Ox'] m,  q' = -n' Oz - n Oz',
 * the plan components (subscript p) must satisfy r'_p x P' = 0 (the same heading) and r'_p x r''_p = kl |r'_p|^3
 * (the same plan curvature), both linear in the unknown: n' from the first, n'' from the second. On a flat road
 * these are n' = q tan chi and n'' = (chi' lambda^2 + n' q') / q with chi' = kl lambda - Oz, which this sample
 * used on every road: on a pitched or banked one they miss, and Mugello's optimised line written as x_m,y_m ran
 * 126.70 s at Level 0 where its s_m,n_m form runs 126.51 s. (n' and n'' from a spline of n(s) instead met the 3D
 * road but not a rippled one: GRTO's Berlin line over their raw 1 cm-rounded centreline 102.8 s against 80.8 s.)
 * Returns 0 where the line cannot be written over the road there (q <= 0.05: at or past the spine's centre of
 * curvature; |chi| >= 80 deg: running across the road). */
static int sample_over_road(const rbl_road_point *r, const double fx[3], const double fy[3], double out[4]) {
    double v = hypot(fx[1], fy[1]), P1[2] = {fx[1], fy[1]};
    double kl = (fx[1] * fy[2] - fy[1] * fx[2]) / (v * v * v);
    const double tp[2] = {r->t[0], r->t[1]}, np[2] = {r->n[0], r->n[1]}, mp[2] = {r->m[0], r->m[1]};
    double nh2 = np[0] * np[0] + np[1] * np[1];
    double n = ((fx[0] - r->pos[0]) * np[0] + (fy[0] - r->pos[1]) * np[1]) / nh2;
    double chi = atan2(cross2(tp, P1), tp[0] * P1[0] + tp[1] * P1[1]);
    double Ox = r->omega[0], Oy = r->omega[1], Oz = r->omega[2];
    double q = 1.0 - n * Oz, den1 = cross2(np, P1);
    if (!(q > 0.05) || !(fabs(chi) < 80.0 * RBL_PI / 180.0) || !(fabs(den1) > 1e-9 * v)) return 0;
    /* the heading: (q t_p + n' n^_p + n Ox m_p) x P' = 0 */
    double dn = -(q * cross2(tp, P1) + n * Ox * cross2(mp, P1)) / den1;
    /* the plan curvature: r'_p x (A + n'' n^_p) = kl |r'_p|^3 */
    double dq = -dn * Oz - n * r->domega[2];
    double ct = dq - dn * Oz + n * Ox * Oy, cn = q * Oz - n * Ox * Ox, cm = -q * Oy + 2.0 * dn * Ox + n * r->domega[0];
    double r1[2], A[2];
    for (int k = 0; k < 2; ++k) {
        r1[k] = q * tp[k] + dn * np[k] + n * Ox * mp[k];
        A[k] = ct * tp[k] + cn * np[k] + cm * mp[k];
    }
    double w = hypot(r1[0], r1[1]), den2 = cross2(r1, np);
    if (!(fabs(den2) > 1e-9)) return 0;
    out[0] = r->s;
    out[1] = n;
    out[2] = dn;
    out[3] = (kl * w * w * w - cross2(r1, A)) / den2;
    return 1;
}

/* The closed line splined by chord length and met by the road's normals at K samples s_j = j L / K, in order. */
static rbl_status express(const char *path, const rbl_road *road, const double *X, const double *Y, size_t m,
                          size_t K, double *out, rbl_error *err) {
    double *sig = malloc(m * sizeof *sig);
    if (!sig) return rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory");
    sig[0] = 0.0;
    for (size_t i = 1; i < m; ++i) sig[i] = sig[i - 1] + hypot(X[i] - X[i - 1], Y[i] - Y[i - 1]);
    double period = sig[m - 1] + hypot(X[0] - X[m - 1], Y[0] - Y[m - 1]);
    rbl_spline sx, sy;
    memset(&sy, 0, sizeof sy);
    rbl_status st = rbl_spline_create(&sx, RBL_SPLINE_PERIODIC, sig, X, m, 0, 0, period, err);
    if (!st) st = rbl_spline_create(&sy, RBL_SPLINE_PERIODIC, sig, Y, m, 0, 0, period, err);
    /* the first sample starts from the line's point nearest the road's origin */
    rbl_road_point r;
    rbl_road_eval(road, 0.0, &r, NULL);
    double a = 0.0, best = INFINITY, L = rbl_road_length(road), h = L / (double)K;
    for (size_t i = 0; i < m; ++i) {
        double d = hypot(X[i] - r.pos[0], Y[i] - r.pos[1]);
        if (d < best) {
            best = d;
            a = sig[i];
        }
    }
    free(sig);
    size_t hint = 0;
    for (size_t j = 0; j < K && !st; ++j) {
        double fx[3], fy[3];
        rbl_road_eval(road, (double)j * h, &r, &hint);
        if (!meet_normal(&sx, &sy, period, &r, &a, fx, fy) || !sample_over_road(&r, fx, fy, &out[4 * j]))
            st = rbl_error_set(err, RBL_ERR_GEOMETRY, path, -1,
                               "a line the road's coordinates can hold (inside the spine's radius, along the road)",
                               "the line cannot be written as n(s) over this road at s = %.1f m", r.s);
        /* the next guess: a sample further along the line */
        else a += h * hypot(out[4 * j + 2], 1.0 - out[4 * j + 1] * r.omega[2]);
    }
    rbl_spline_destroy(&sx);
    rbl_spline_destroy(&sy);
    return st;
}

rbl_status rbl_path_read_xy(const char *path, const rbl_road *road, double step, double **s_out, double **n_out,
                            double **dn_out, double **ddn_out, size_t *count, rbl_error *err) {
    *s_out = *n_out = *dn_out = *ddn_out = NULL;
    *count = 0;
    if (!rbl_road_closed(road))
        return rbl_error_set(err, RBL_ERR_USAGE, path, -1, "a closed road", "a line of x_m,y_m on an open road");
    double *X, *Y;
    size_t m;
    rbl_status st = read_points(path, &X, &Y, &m, err);
    if (st) return st;
    /* the stations of rbl_path_create at this step, XY_SAMPLES_PER_STATION samples each */
    double L = rbl_road_length(road);
    long N = step > 0.0 ? lround(L / step) : 0;
    if (N < 4 || (double)N > RBL_PATH_MAX_STATIONS) {
        free(X);
        free(Y);
        return rbl_error_set(err, RBL_ERR_USAGE, path, -1, "a station step that gives at least 4 stations",
                             "step %g m on a %.1f m road", step, L);
    }
    size_t K = (size_t)N * XY_SAMPLES_PER_STATION, u = K;
    double *buf = malloc(4 * K * sizeof *buf);
    if (!buf) st = rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory");
    /* (a line longer than four laps of the spine cannot be one lap of it) */
    double len = 0.0;
    for (size_t i = 0; i < m; ++i) len += hypot(X[(i + 1) % m] - X[i], Y[(i + 1) % m] - Y[i]);
    if (!st && len > 4.0 * rbl_road_length(road))
        st = rbl_error_set(err, RBL_ERR_GEOMETRY, path, -1, "one lap of the road", "a line of %.0f m on a %.0f m road",
                           len, rbl_road_length(road));
    if (!st) st = express(path, road, X, Y, m, K, buf, err);
    free(X);
    free(Y);
    double *s = st ? NULL : malloc(u * sizeof *s), *n = st ? NULL : malloc(u * sizeof *n);
    double *d1 = st ? NULL : malloc(u * sizeof *d1), *d2 = st ? NULL : malloc(u * sizeof *d2);
    if (!st && (!s || !n || !d1 || !d2)) st = rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory");
    if (st) {
        free(buf);
        free(s);
        free(n);
        free(d1);
        free(d2);
        return st;
    }
    for (size_t i = 0; i < u; ++i) {
        s[i] = buf[4 * i];
        n[i] = buf[4 * i + 1];
        d1[i] = buf[4 * i + 2];
        d2[i] = buf[4 * i + 3];
    }
    free(buf);
    *s_out = s;
    *n_out = n;
    *dn_out = d1;
    *ddn_out = d2;
    *count = u;
    return RBL_OK;
}
