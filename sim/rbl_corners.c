/* Corners from the curvature: resample, smooth, threshold, merge, filter, number. */
#include "rbl_corners.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

rbl_corner_options rbl_corner_options_default(void) {
    rbl_corner_options o;
    o.smooth = 20.0;
    o.kappa_min = 1.0 / 300.0;
    o.merge_gap = 40.0;
    o.angle_min = 15.0 * 3.14159265358979323846 / 180.0;
    o.radius_max = 150.0;
    o.sweeper_angle = 45.0 * 3.14159265358979323846 / 180.0;
    return o;
}

/* kappa resampled every h metres from x0 (m samples), linear between the given points */
static void resample(const double *x, const double *kappa, size_t n, double x0, double h, size_t m, double *out) {
    size_t j = 0;
    for (size_t i = 0; i < m; ++i) {
        double q = x0 + h * (double)i;
        while (j + 2 < n && x[j + 1] < q) ++j;
        double f = x[j + 1] > x[j] ? (q - x[j]) / (x[j + 1] - x[j]) : 0.0;
        if (f < 0.0) f = 0.0;
        if (f > 1.0) f = 1.0;
        out[i] = kappa[j] + f * (kappa[j + 1] - kappa[j]);
    }
}

/* moving average over 2w+1 samples (periodic when closed, shortened at the ends when open) */
static void smooth(const double *in, size_t m, size_t w, int closed, double *out) {
    for (size_t i = 0; i < m; ++i) {
        double acc = 0.0;
        long cnt = 0;
        for (long d = -(long)w; d <= (long)w; ++d) {
            long j = (long)i + d;
            if (closed) j = ((j % (long)m) + (long)m) % (long)m;
            else if (j < 0 || j >= (long)m) continue;
            acc += in[j];
            ++cnt;
        }
        out[i] = acc / (double)cnt;
    }
}

typedef struct run {
    long a, b; /* samples [a, b], unwrapped */
    int sign;
} run;

/* Runs of |k| > thr with one sign, over the samples first .. first + m - 1 (unwrapped indices). */
static size_t find_runs(const double *k, size_t m, long first, double thr, run *runs, size_t cap) {
    size_t nr = 0;
    long i = first;
    while (i < first + (long)m) {
        double v = k[i % (long)m];
        if (fabs(v) <= thr) {
            ++i;
            continue;
        }
        int sign = v > 0 ? 1 : -1;
        long a = i;
        while (i + 1 < first + (long)m && fabs(k[(i + 1) % (long)m]) > thr && (k[(i + 1) % (long)m] > 0 ? 1 : -1) == sign) ++i;
        if (nr < cap) runs[nr++] = (run){a, i, sign};
        ++i;
    }
    return nr;
}

static size_t merge_runs(run *runs, size_t nr, long gap) {
    size_t out = 0;
    for (size_t i = 0; i < nr; ++i) {
        if (out > 0 && runs[out - 1].sign == runs[i].sign && runs[i].a - runs[out - 1].b <= gap) runs[out - 1].b = runs[i].b;
        else runs[out++] = runs[i];
    }
    return out;
}

static int by_apex(const void *a, const void *b) {
    double d = ((const rbl_corner *)a)->apex - ((const rbl_corner *)b)->apex;
    return d < 0 ? -1 : (d > 0 ? 1 : 0);
}

size_t rbl_corners_detect(const double *x, const double *kappa, size_t n, double length, const rbl_corner_options *opt,
                          rbl_corner *out, size_t max) {
    if (n < 4) return 0;
    rbl_corner_options o = opt ? *opt : rbl_corner_options_default();
    int closed = length > 0.0;
    double x0 = closed ? 0.0 : x[0], span = closed ? length : x[n - 1] - x[0];
    const double h = 1.0;
    size_t m = (size_t)floor(span / h) + (closed ? 0 : 1);
    if (m < 4) return 0;
    double *raw = malloc(m * sizeof *raw), *k = malloc(m * sizeof *k);
    size_t cap = m / 2 + 1;
    run *runs = malloc(cap * sizeof *runs);
    if (!raw || !k || !runs) {
        free(raw);
        free(k);
        free(runs);
        return 0;
    }
    resample(x, kappa, n, x0, h, m, raw);
    smooth(raw, m, (size_t)(0.5 * o.smooth / h), closed, k);
    /* a closed lap is scanned from a straight, so no corner is cut in two by the line */
    long first = 0;
    if (closed) {
        while (first < (long)m && fabs(k[first]) > o.kappa_min) ++first;
        if (first == (long)m) first = 0;
    }
    size_t nr = find_runs(k, m, first, o.kappa_min, runs, cap);
    nr = merge_runs(runs, nr, (long)(o.merge_gap / h));
    if (closed && nr > 1 && runs[nr - 1].sign == runs[0].sign && runs[0].a + (long)m - runs[nr - 1].b <= (long)(o.merge_gap / h)) {
        runs[0].a = runs[nr - 1].a - (long)m; /* the last part joins the first across the scan's start */
        --nr;
    }
    size_t count = 0;
    for (size_t r = 0; r < nr; ++r) {
        /* the turning angle, the apex and the tightest radius of the run */
        double angle = 0.0, best = 0.0;
        long apex = runs[r].a;
        for (long i = runs[r].a; i <= runs[r].b; ++i) {
            double v = k[((i % (long)m) + (long)m) % (long)m];
            angle += v * h;
            if (fabs(v) > best) best = fabs(v), apex = i;
        }
        if (fabs(angle) < o.angle_min || (best < 1.0 / o.radius_max && fabs(angle) < o.sweeper_angle)) continue;
        if (count < max) {
            rbl_corner *c = &out[count];
            c->direction = runs[r].sign;
            c->start = x0 + h * (double)runs[r].a;
            c->end = x0 + h * (double)runs[r].b;
            c->apex = x0 + h * (double)apex;
            if (closed) {
                double shift = floor(c->apex / length) * length; /* apex in [0, length) */
                c->apex -= shift;
                c->start -= shift;
                c->end -= shift;
            }
            c->min_radius = best > 0 ? 1.0 / best : INFINITY;
            c->angle = fabs(angle);
        }
        ++count;
    }
    size_t kept = count < max ? count : max;
    qsort(out, kept, sizeof *out, by_apex);
    for (size_t i = 0; i < kept; ++i) out[i].number = (int)i + 1;
    free(raw);
    free(k);
    free(runs);
    return count;
}

void rbl_corner_zone(const rbl_corner *c, size_t count, size_t k, double length, double length_open, double *from,
                     double *to) {
    int closed = length > 0.0;
    if (k == 0) *from = closed ? 0.5 * (c[count - 1].end - length + c[0].start) : 0.0;
    else *from = 0.5 * (c[k - 1].end + c[k].start);
    if (k + 1 == count) *to = closed ? 0.5 * (c[count - 1].end + c[0].start + length) : length_open;
    else *to = 0.5 * (c[k].end + c[k + 1].start);
}

double rbl_grid_at(const double *v, size_t n, double step, double x) {
    double q = x / step;
    if (q <= 0.0) return v[0];
    size_t i = (size_t)floor(q);
    if (i + 1 >= n) return v[n - 1];
    double f = q - (double)i;
    return v[i] + f * (v[i + 1] - v[i]);
}

double rbl_grid_span(const double *dt, size_t n, double step, double a, double b) {
    double end = step * (double)(n - 1), g = 0.0;
    /* the parts of [a, b) before 0 or after the end wrap to the other end of the lap */
    if (a < 0.0) {
        g += dt[n - 1] - rbl_grid_at(dt, n, step, end + a);
        a = 0.0;
    }
    if (b > end) {
        g += rbl_grid_at(dt, n, step, b - end) - dt[0];
        b = end;
    }
    return g + rbl_grid_at(dt, n, step, b) - rbl_grid_at(dt, n, step, a);
}

void rbl_corner_gains(const rbl_corner *c, size_t count, double length, const double *dt, size_t n, double step,
                      double *gain) {
    double end = step * (double)(n - 1);
    for (size_t k = 0; k < count; ++k) {
        double a, b;
        rbl_corner_zone(c, count, k, length, end, &a, &b);
        gain[k] = rbl_grid_span(dt, n, step, a, b);
    }
}
