/* Whether a log lies where it is compared (corridors, fit reports), rigid registration, and lap picking. */
#define _POSIX_C_SOURCE 200809L
#include "rbl_telemetry_check.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_math.h"
#include "rbl_spline.h"

/* ---- corridors ---- */

static rbl_status corridor_alloc(rbl_corridor *c, size_t n, rbl_error *err) {
    memset(c, 0, sizeof *c);
    c->count = n;
    c->x = malloc(n * sizeof(double));
    c->y = malloc(n * sizeof(double));
    c->s = malloc(n * sizeof(double));
    c->w_left = malloc(n * sizeof(double));
    c->w_right = malloc(n * sizeof(double));
    if (!c->x || !c->y || !c->s || !c->w_left || !c->w_right) {
        rbl_corridor_free(c);
        return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory for the track corridor");
    }
    return RBL_OK;
}

void rbl_corridor_free(rbl_corridor *c) {
    free(c->x), free(c->y), free(c->s), free(c->w_left), free(c->w_right);
    memset(c, 0, sizeof *c);
}

rbl_status rbl_corridor_from_road(const rbl_road *road, rbl_corridor *c, rbl_error *err) {
    double L = rbl_road_length(road);
    if (!rbl_road_closed(road))
        return rbl_error_set(err, RBL_ERR_GEOMETRY, NULL, -1, "a closed circuit", "telemetry needs a closed ribbon, this one is open");
    size_t n = (size_t)ceil(L);
    rbl_status st = corridor_alloc(c, n, err);
    if (st) return st;
    size_t hint = 0;
    for (size_t i = 0; i < n; ++i) {
        rbl_road_point p;
        c->s[i] = L * (double)i / (double)n;
        rbl_road_eval(road, c->s[i], &p, &hint);
        double enu[3];
        rbl_ned_to_enu(p.pos, enu);
        c->x[i] = enu[0];
        c->y[i] = enu[1];
        c->w_left[i] = p.w_left;
        c->w_right[i] = p.w_right;
    }
    c->length = L;
    c->from_road = 1;
    return RBL_OK;
}

rbl_status rbl_corridor_from_ref(const rbl_track_ref *ref, double half_width, rbl_corridor *c, rbl_error *err) {
    if (ref->count < 4) return rbl_error_set(err, RBL_ERR_GEOMETRY, NULL, -1, "a reference of 4 points or more", "%zu points", ref->count);
    rbl_status st = corridor_alloc(c, ref->count, err);
    if (st) return st;
    memcpy(c->x, ref->x, ref->count * sizeof(double));
    memcpy(c->y, ref->y, ref->count * sizeof(double));
    memcpy(c->s, ref->s, ref->count * sizeof(double));
    for (size_t i = 0; i < ref->count; ++i) c->w_left[i] = c->w_right[i] = half_width;
    c->length = ref->length;
    return RBL_OK;
}

/* segment i -> i+1 (closed): the point's distance along it, its signed offset (left +) and squared distance */
static double segment(const rbl_corridor *c, long i, double px, double py, double *f, double *n) {
    long j = (i + 1) % (long)c->count;
    double ax = c->x[i], ay = c->y[i], bx = c->x[j] - ax, by = c->y[j] - ay, l2 = bx * bx + by * by;
    double u = l2 > 0 ? rbl_clamp(((px - ax) * bx + (py - ay) * by) / l2, 0.0, 1.0) : 0.0;
    double dx = px - ax - u * bx, dy = py - ay - u * by, l = sqrt(l2);
    *f = u;
    *n = l > 0 ? (bx * (py - ay) - by * (px - ax)) / l : 0.0;
    return dx * dx + dy * dy;
}

static long search(const rbl_corridor *c, double x, double y, long lo, long hi, double *best_d) {
    long n = (long)c->count, at = 0;
    double best = INFINITY, f, nn;
    for (long k = lo; k <= hi; ++k) {
        long i = ((k % n) + n) % n;
        double d = segment(c, i, x, y, &f, &nn);
        if (d < best) best = d, at = i;
    }
    *best_d = sqrt(best);
    return at;
}

long rbl_corridor_locate(const rbl_corridor *c, double x, double y, long hint, double *s, double *n, double *outside) {
    double d;
    long at;
    /* near the previous answer first; everywhere when that finds nothing close */
    if (hint >= 0) {
        at = search(c, x, y, hint - 60, hint + 250, &d);
        if (d > 30.0 + fmax(c->w_left[at], c->w_right[at])) at = search(c, x, y, 0, (long)c->count - 1, &d);
    } else {
        at = search(c, x, y, 0, (long)c->count - 1, &d);
    }
    double f, nn;
    segment(c, at, x, y, &f, &nn);
    long j = (at + 1) % (long)c->count;
    double seg = j == 0 ? c->length - c->s[at] : c->s[j] - c->s[at];
    *s = c->s[at] + f * seg;
    if (*s >= c->length) *s -= c->length;
    *n = nn;
    double w = nn >= 0 ? c->w_left[at] + f * (c->w_left[j] - c->w_left[at]) : c->w_right[at] + f * (c->w_right[j] - c->w_right[at]);
    *outside = fabs(nn) - w;
    return at;
}

void rbl_corridor_curvature(const rbl_corridor *c, double *kappa) {
    long n = (long)c->count;
    double *raw = malloc((size_t)n * sizeof *raw);
    if (!raw) {
        memset(kappa, 0, (size_t)n * sizeof *kappa);
        return;
    }
    /* heading change over two metres, then a 10 m moving average */
    for (long i = 0; i < n; ++i) {
        long a = (i - 1 + n) % n, b = (i + 1) % n;
        double h0 = atan2(c->y[i] - c->y[a], c->x[i] - c->x[a]), h1 = atan2(c->y[b] - c->y[i], c->x[b] - c->x[i]);
        double l = hypot(c->x[i] - c->x[a], c->y[i] - c->y[a]) + hypot(c->x[b] - c->x[i], c->y[b] - c->y[i]);
        raw[i] = l > 0 ? 2.0 * remainder(h1 - h0, RBL_TWO_PI) / l : 0.0;
    }
    for (long i = 0; i < n; ++i) {
        double acc = 0.0;
        for (long d = -5; d <= 5; ++d) acc += raw[((i + d) % n + n) % n];
        kappa[i] = acc / 11.0;
    }
    free(raw);
}

/* ---- the fit of a log ---- */

static int cmp_double(const void *a, const void *b) {
    double d = *(const double *)a - *(const double *)b;
    return d < 0 ? -1 : (d > 0 ? 1 : 0);
}

static double median(double *v, size_t n) {
    qsort(v, n, sizeof *v, cmp_double);
    return n ? v[n / 2] : NAN;
}

rbl_status rbl_log_fit(const rbl_log *l, const rbl_corridor *c, double tol, rbl_fit_report *r, double *s_out,
                       rbl_error *err) {
    memset(r, 0, sizeof *r);
    size_t n = l->count;
    if (!l->has_positions || n < 4)
        return rbl_error_set(err, RBL_ERR_VALUE, l->name, -1, "a log with 4 positions or more", "%zu positions", n);
    double *out = malloc(n * sizeof *out), *off = malloc(n * sizeof *off), *ss = malloc(n * sizeof *ss);
    if (!out || !off || !ss) {
        free(out), free(off), free(ss);
        return rbl_error_set(err, RBL_ERR_NOMEM, l->name, -1, NULL, "out of memory");
    }
    long hint = -1;
    size_t inside = 0, forward = 0;
    double L = c->length, path = 0.0, travelled = 0.0;
    r->max_outside = -INFINITY;
    for (size_t i = 0; i < n; ++i) {
        double s, nn, o;
        hint = rbl_corridor_locate(c, l->x[i], l->y[i], hint, &s, &nn, &o);
        ss[i] = s;
        inside += o <= tol;
        out[i] = fmax(o, 0.0);
        off[i] = fabs(nn);
        if (o > r->max_outside) r->max_outside = o, r->t_max = l->t[i];
        if (i > 0) {
            double ds = remainder(s - ss[i - 1], L);
            forward += ds >= -0.5;
            path += hypot(l->x[i] - l->x[i - 1], l->y[i] - l->y[i - 1]);
            /* the logged speed over the same step, on its own time base */
            double tm = 0.5 * (l->t[i] + l->t[i - 1]);
            if (l->v_count) travelled += rbl_interp1(l->tv, l->v, l->v_count, tm) * (l->t[i] - l->t[i - 1]);
        }
    }
    r->samples = n;
    r->on_road = c->from_road;
    r->half_width = c->w_left[0];
    r->inside = (double)inside / (double)n;
    r->forward = (double)forward / (double)(n - 1);
    r->s_first = ss[0];
    r->speed_ratio = l->v_count && path > 0 ? travelled / path : NAN;
    if (s_out) memcpy(s_out, ss, n * sizeof *ss);
    r->median_outside = median(out, n);
    r->median_offset = median(off, n);
    /* the largest stretch of the lap without a sample */
    qsort(ss, n, sizeof *ss, cmp_double);
    double gap = ss[0] + L - ss[n - 1];
    for (size_t i = 1; i < n; ++i) gap = fmax(gap, ss[i] - ss[i - 1]);
    r->largest_gap = gap / L;
    free(out), free(off), free(ss);
    return RBL_OK;
}

static void distance_text(double d, char *buf, size_t size) {
    if (d >= 1000.0) snprintf(buf, size, "%.1f km", d / 1000.0);
    else snprintf(buf, size, "%.1f m", d);
}

rbl_status rbl_fit_accept(const rbl_fit_report *r, const char *log, const char *what, double tol, const char *hint,
                          rbl_error *err) {
    char med[32], big[32];
    distance_text(r->median_outside, med, sizeof med);
    distance_text(r->max_outside, big, sizeof big);
    const char *h = hint ? hint : "";
    char within[96], beyond[64];
    if (r->on_road) {
        snprintf(within, sizeof within, "within the edges + %.1f m", tol);
        snprintf(beyond, sizeof beyond, "beyond the edges");
    } else {
        snprintf(within, sizeof within, "within %.0f m + %.1f m of it", r->half_width, tol);
        snprintf(beyond, sizeof beyond, "farther than %.0f m from it", r->half_width);
    }
    if (r->inside < RBL_FIT_INSIDE)
        return rbl_error_set(err, RBL_ERR_GEOMETRY, log, -1, "at least 90 % of the samples on the track",
                             "%.0f %% of its %zu samples lie on %s (%s); the median sample is %s %s (the farthest %s at "
                             "t = %.1f s): not a lap of this track, or not in its frame%s",
                             100.0 * r->inside, r->samples, what, within, med, beyond, big, r->t_max, h);
    if (r->forward < RBL_FIT_INSIDE)
        return rbl_error_set(err, RBL_ERR_GEOMETRY, log, -1, "a lap in the track's direction",
                             "runs backwards along %s (%.0f %% of its steps forward)", what, 100.0 * r->forward);
    if (r->largest_gap > RBL_FIT_GAP)
        return rbl_error_set(err, RBL_ERR_GEOMETRY, log, -1, "samples along the whole lap (gaps under 10 % of it)",
                             "covers only part of %s: no sample over %.0f %% of the lap", what, 100.0 * r->largest_gap);
    if (isfinite(r->speed_ratio) && (r->speed_ratio < 0.8 || r->speed_ratio > 1.25))
        return rbl_error_set(err, RBL_ERR_VALUE, log, -1, "a ratio of 0.8 to 1.25",
                             "its speed integrates to %.2f times the distance between its positions (a speed in %s? give "
                             "the unit with --columns speed=COL:kph, or name the column speed_kph or speed_mps)",
                             r->speed_ratio, r->speed_ratio > 1.0 ? "km/h read as m/s" : "m/s read as km/h");
    return RBL_OK;
}

/* ---- rigid registration ---- */

typedef struct pts {
    size_t n;
    double *x, *y;
} pts;

static double nearest(const rbl_corridor *c, size_t stride, double x, double y, long *hint) {
    long n = (long)c->count, at = 0;
    double best = INFINITY;
    long lo = *hint >= 0 ? *hint - 40 : 0, hi = *hint >= 0 ? *hint + 40 : n - 1;
    for (long k = lo; k <= hi; k += *hint >= 0 ? 1 : (long)stride) {
        long i = ((k % n) + n) % n;
        double d = rbl_sq(x - c->x[i]) + rbl_sq(y - c->y[i]);
        if (d < best) best = d, at = i;
    }
    *hint = at;
    return sqrt(best);
}

/* mean distance (capped at 100 m) of the points moved by (angle about (cx, cy), then to (qx, qy)) */
static double score(const pts *p, const rbl_corridor *c, double angle, double cx, double cy, double qx, double qy) {
    double ca = cos(angle), sa = sin(angle), acc = 0.0;
    for (size_t i = 0; i < p->n; ++i) {
        double x = ca * (p->x[i] - cx) - sa * (p->y[i] - cy) + qx, y = sa * (p->x[i] - cx) + ca * (p->y[i] - cy) + qy;
        long h = -1;
        acc += fmin(nearest(c, 5, x, y, &h), 100.0);
    }
    return acc / (double)p->n;
}

/* one closest-point step: pair every moved point with its nearest corridor point, keep the pairs within three
 * times the median distance, and solve the 2D Procrustes problem for the update */
static double icp_step(const pts *p, const rbl_corridor *c, rbl_rigid *m, long *hints) {
    double ca = cos(m->angle), sa = sin(m->angle);
    double *d = malloc(p->n * sizeof *d), *qx = malloc(p->n * sizeof *qx), *qy = malloc(p->n * sizeof *qy);
    double *mx = malloc(p->n * sizeof *mx), *my = malloc(p->n * sizeof *my), *tmp = malloc(p->n * sizeof *tmp);
    double rms = INFINITY;
    if (d && qx && qy && mx && my && tmp) {
        double sq = 0.0;
        for (size_t i = 0; i < p->n; ++i) {
            mx[i] = ca * p->x[i] - sa * p->y[i] + m->tx;
            my[i] = sa * p->x[i] + ca * p->y[i] + m->ty;
            nearest(c, 1, mx[i], my[i], &hints[i]);
            /* the foot of the point on the nearer of the two segments at that vertex */
            long h = hints[i], nseg = (long)c->count;
            double f0, n0, f1, n1;
            long a0 = (h - 1 + nseg) % nseg;
            double d0 = segment(c, a0, mx[i], my[i], &f0, &n0), d1 = segment(c, h, mx[i], my[i], &f1, &n1);
            long a = d0 < d1 ? a0 : h, b = (a + 1) % nseg;
            double f = d0 < d1 ? f0 : f1;
            qx[i] = c->x[a] + f * (c->x[b] - c->x[a]);
            qy[i] = c->y[a] + f * (c->y[b] - c->y[a]);
            d[i] = sqrt(d0 < d1 ? d0 : d1);
            tmp[i] = d[i];
            sq += d[i] * d[i];
        }
        rms = sqrt(sq / (double)p->n);
        double cut = 3.0 * median(tmp, p->n) + 1.0, px = 0, py = 0, cx = 0, cy = 0, w = 0;
        for (size_t i = 0; i < p->n; ++i)
            if (d[i] <= cut) px += mx[i], py += my[i], cx += qx[i], cy += qy[i], w += 1.0;
        if (w >= 3) {
            px /= w, py /= w, cx /= w, cy /= w;
            double sxx = 0, sxy = 0;
            for (size_t i = 0; i < p->n; ++i) {
                if (d[i] > cut) continue;
                double ax = mx[i] - px, ay = my[i] - py, bx = qx[i] - cx, by = qy[i] - cy;
                sxx += ax * bx + ay * by;
                sxy += ax * by - ay * bx;
            }
            double da = atan2(sxy, sxx), cd = cos(da), sd = sin(da);
            /* compose: p'' = R(da) (p' - pbar) + cbar */
            double tx = cd * (m->tx - px) - sd * (m->ty - py) + cx, ty = sd * (m->tx - px) + cd * (m->ty - py) + cy;
            m->angle += da;
            m->tx = tx;
            m->ty = ty;
        }
    }
    free(d), free(qx), free(qy), free(mx), free(my), free(tmp);
    return rms;
}

rbl_status rbl_log_register(const rbl_log *l, const rbl_corridor *c, rbl_rigid *out, rbl_error *err) {
    if (!l->has_positions || l->count < 8)
        return rbl_error_set(err, RBL_ERR_VALUE, l->name, -1, "a log with 8 positions or more", "%zu positions", l->count);
    /* up to 600 of the log's points, evenly by index */
    pts p;
    p.n = l->count < 600 ? l->count : 600;
    p.x = malloc(p.n * sizeof(double));
    p.y = malloc(p.n * sizeof(double));
    long *hints = malloc(p.n * sizeof *hints);
    if (!p.x || !p.y || !hints) {
        free(p.x), free(p.y), free(hints);
        return rbl_error_set(err, RBL_ERR_NOMEM, l->name, -1, NULL, "out of memory");
    }
    double lx = 0, ly = 0, qx = 0, qy = 0;
    for (size_t i = 0; i < p.n; ++i) {
        size_t k = i * (l->count - 1) / (p.n > 1 ? p.n - 1 : 1);
        p.x[i] = l->x[k], p.y[i] = l->y[k];
        lx += p.x[i] / (double)p.n, ly += p.y[i] / (double)p.n;
    }
    for (size_t i = 0; i < c->count; ++i) qx += c->x[i] / (double)c->count, qy += c->y[i] / (double)c->count;
    /* the rotation: the best of every 3 degrees with the centroids matched */
    double best = INFINITY, angle = 0.0;
    for (int k = 0; k < 120; ++k) {
        double a = RBL_TWO_PI * k / 120.0, sc = score(&p, c, a, lx, ly, qx, qy);
        if (sc < best) best = sc, angle = a;
    }
    rbl_rigid m = {angle, 0, 0, INFINITY};
    m.tx = qx - (cos(angle) * lx - sin(angle) * ly);
    m.ty = qy - (sin(angle) * lx + cos(angle) * ly);
    /* iterated closest points */
    for (size_t i = 0; i < p.n; ++i) hints[i] = -1;
    double rms = INFINITY;
    for (int it = 0; it < 60; ++it) {
        double prev = rms;
        rms = icp_step(&p, c, &m, hints);
        if (fabs(prev - rms) < 1e-4) break;
    }
    m.angle = remainder(m.angle, RBL_TWO_PI);
    m.rms = rms;
    free(p.x), free(p.y), free(hints);
    double wmean = 0.0;
    for (size_t i = 0; i < c->count; ++i) wmean += 0.5 * (c->w_left[i] + c->w_right[i]) / (double)c->count;
    *out = m;
    if (!(rms <= 3.0 * wmean))
        return rbl_error_set(err, RBL_ERR_GEOMETRY, l->name, -1, "a log of the same track",
                             "no rotation and translation puts it on the track: the best leaves it %.1f m RMS from the "
                             "spine (half-width %.1f m)", rms, wmean);
    return RBL_OK;
}

void rbl_log_move(rbl_log *l, const rbl_rigid *m) {
    double ca = cos(m->angle), sa = sin(m->angle);
    for (size_t i = 0; i < l->count; ++i) {
        double x = l->x[i], y = l->y[i];
        l->x[i] = ca * x - sa * y + m->tx;
        l->y[i] = sa * x + ca * y + m->ty;
    }
}

/* ---- laps ---- */

size_t rbl_log_crossings(const rbl_log *l, const rbl_corridor *c, double tol, double *t, size_t max) {
    size_t k = 0;
    long hint = -1;
    double L = c->length, prev = 0.0, prev_out = INFINITY;
    for (size_t i = 0; i < l->count; ++i) {
        double s, n, o;
        hint = rbl_corridor_locate(c, l->x[i], l->y[i], hint, &s, &n, &o);
        /* forward over the line, on the track: from the last quarter of the lap to its first */
        if (i > 0 && prev > 0.75 * L && s < 0.25 * L && o <= tol && prev_out <= tol) {
            double f = (L - prev) / (s + L - prev);
            if (k < max) t[k] = l->t[i - 1] + f * (l->t[i] - l->t[i - 1]);
            ++k;
        }
        prev = s;
        prev_out = o;
    }
    return k < max ? k : max;
}

static rbl_status trim(double **t, double **a, double **b, size_t *count, double t0, double t1, double shift, rbl_error *err) {
    size_t n = 0;
    for (size_t i = 0; i < *count; ++i)
        if ((*t)[i] >= t0 && (*t)[i] <= t1) {
            (*t)[n] = (*t)[i] - shift;
            if (a && *a) (*a)[n] = (*a)[i];
            if (b && *b) (*b)[n] = (*b)[i];
            ++n;
        }
    *count = n;
    if (n < 4) return rbl_error_set(err, RBL_ERR_VALUE, NULL, -1, "4 samples or more in the lap", "%zu samples", n);
    return RBL_OK;
}

rbl_status rbl_log_pick_lap(rbl_log *l, const double *tc, size_t nc, int k, double *lap_time, rbl_error *err) {
    if (nc < 2)
        return rbl_error_set(err, RBL_ERR_GEOMETRY, l->name, -1, "two crossings of the line or more",
                             "no complete lap (%zu crossing%s of the line)", nc, nc == 1 ? "" : "s");
    size_t laps = nc - 1, pick = 0;
    if (k <= 0) {
        for (size_t j = 1; j < laps; ++j)
            if (tc[j + 1] - tc[j] < tc[pick + 1] - tc[pick]) pick = j;
    } else if ((size_t)k > laps) {
        return rbl_error_set(err, RBL_ERR_USAGE, l->name, -1, "a lap the log holds", "--lap %d: it has %zu complete lap%s", k,
                             laps, laps == 1 ? "" : "s");
    } else {
        pick = (size_t)k - 1;
    }
    double t0 = tc[pick], t1 = tc[pick + 1];
    *lap_time = t1 - t0;
    /* the lap and two seconds either side, re-timed from its first crossing */
    size_t n = l->count, nv = l->v_count;
    rbl_status st = trim(&l->t, &l->x, &l->y, &n, t0 - 2.0, t1 + 2.0, t0, err);
    if (!st) st = trim(&l->tv, &l->v, NULL, &nv, t0 - 2.0, t1 + 2.0, t0, err);
    if (st) {
        if (err && !err->file[0]) snprintf(err->file, sizeof err->file, "%s", l->name);
        return st;
    }
    l->count = n;
    l->v_count = nv;
    free(l->lat), free(l->lon);
    l->lat = l->lon = NULL; /* no longer in step with the positions */
    l->logged_lap_time = NAN;
    return RBL_OK;
}
