#include "rbl_spline.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

rbl_status rbl_axis_check(const char *file, const char *name, const double *axis, size_t n, rbl_error *err) {
    for (size_t i = 0; i < n; ++i) {
        if (!isfinite(axis[i]))
            return rbl_error_set(err, RBL_ERR_VALUE, file, -1, "a finite number", "%s[%zu] = %g", name, i, axis[i]);
        if (i > 0 && !(axis[i] > axis[i - 1]))
            return rbl_error_set(err, RBL_ERR_VALUE, file, -1, "strictly increasing values",
                                 "%s[%zu] = %g after %g", name, i, axis[i], axis[i - 1]);
    }
    return RBL_OK;
}

/* Solve a tridiagonal system a[i] x[i-1] + b[i] x[i] + c[i] x[i+1] = d[i] (Thomas); b, d overwritten. */
static void solve_tridiag(const double *a, double *b, const double *c, double *d, size_t n) {
    for (size_t i = 1; i < n; ++i) {
        double w = a[i] / b[i - 1];
        b[i] -= w * c[i - 1];
        d[i] -= w * d[i - 1];
    }
    d[n - 1] /= b[n - 1];
    for (size_t i = n - 1; i-- > 0;) d[i] = (d[i] - c[i] * d[i + 1]) / b[i];
}

/* Cyclic tridiagonal by Sherman-Morrison: corners alpha = A[n-1][0], beta = A[0][n-1]. */
static int solve_cyclic(const double *a, const double *b, const double *c, double alpha, double beta, double *d,
                        size_t n) {
    double *bb = malloc(n * sizeof *bb), *u = malloc(n * sizeof *u), *b2 = malloc(n * sizeof *b2);
    if (!bb || !u || !b2) {
        free(bb);
        free(u);
        free(b2);
        return -1;
    }
    double gamma = -b[0];
    memcpy(bb, b, n * sizeof *bb);
    bb[0] -= gamma;
    bb[n - 1] -= alpha * beta / gamma;
    memcpy(b2, bb, n * sizeof *b2);
    solve_tridiag(a, bb, c, d, n);
    for (size_t i = 0; i < n; ++i) u[i] = 0.0;
    u[0] = gamma;
    u[n - 1] = alpha;
    solve_tridiag(a, b2, c, u, n);
    double fact = (d[0] + beta * d[n - 1] / gamma) / (1.0 + u[0] + beta * u[n - 1] / gamma);
    for (size_t i = 0; i < n; ++i) d[i] -= fact * u[i];
    free(bb);
    free(u);
    free(b2);
    return 0;
}

void rbl_spline_destroy(rbl_spline *sp) {
    if (!sp) return;
    free(sp->x);
    free(sp->y);
    free(sp->m);
    memset(sp, 0, sizeof *sp);
}

rbl_status rbl_spline_create(rbl_spline *sp, rbl_spline_kind kind, const double *x, const double *y, size_t n,
                             double slope0, double slope1, double period, rbl_error *err) {
    memset(sp, 0, sizeof *sp);
    size_t nmin = kind == RBL_SPLINE_PERIODIC ? 3 : 2;
    if (n < nmin) return rbl_error_set(err, RBL_ERR_VALUE, NULL, -1, kind == RBL_SPLINE_PERIODIC ? "at least 3" : "at least 2",
                                       "spline has %zu knots", n);
    rbl_status st = rbl_axis_check(NULL, "spline knot", x, n, err);
    if (st) return st;
    for (size_t i = 0; i < n; ++i)
        if (!isfinite(y[i]))
            return rbl_error_set(err, RBL_ERR_VALUE, NULL, -1, "a finite number", "spline value[%zu] = %g", i, y[i]);
    if (kind == RBL_SPLINE_PERIODIC && !(period > x[n - 1] - x[0]))
        return rbl_error_set(err, RBL_ERR_VALUE, NULL, -1, "a period longer than the knot span",
                             "spline period = %g for span %g", period, x[n - 1] - x[0]);
    sp->kind = kind;
    sp->count = n;
    sp->period = period;
    sp->x = malloc(n * sizeof *sp->x);
    sp->y = malloc(n * sizeof *sp->y);
    sp->m = malloc(n * sizeof *sp->m);
    double *a = malloc(n * sizeof *a), *b = malloc(n * sizeof *b), *c = malloc(n * sizeof *c);
    if (!sp->x || !sp->y || !sp->m || !a || !b || !c) {
        free(a);
        free(b);
        free(c);
        rbl_spline_destroy(sp);
        return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    }
    memcpy(sp->x, x, n * sizeof *x);
    memcpy(sp->y, y, n * sizeof *y);
    double *d = sp->m;
    if (kind == RBL_SPLINE_PERIODIC) {
        /* h_i = x_{i+1} - x_i with x_n = x_0 + P */
        for (size_t i = 0; i < n; ++i) {
            size_t ip = (i + 1) % n, im = (i + n - 1) % n;
            double hi = (i + 1 < n ? x[i + 1] : x[0] + period) - x[i];
            double hm = (i > 0 ? x[i] : x[0] + period) - (i > 0 ? x[i - 1] : x[n - 1]);
            a[i] = hm;
            b[i] = 2.0 * (hm + hi);
            c[i] = hi;
            d[i] = 6.0 * ((y[ip] - y[i]) / hi - (y[i] - y[im]) / hm);
        }
        double alpha = c[n - 1], beta = a[0];
        if (solve_cyclic(a, b, c, alpha, beta, d, n) != 0) {
            free(a);
            free(b);
            free(c);
            rbl_spline_destroy(sp);
            return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
        }
    } else {
        for (size_t i = 1; i + 1 < n; ++i) {
            double hm = x[i] - x[i - 1], hi = x[i + 1] - x[i];
            a[i] = hm;
            b[i] = 2.0 * (hm + hi);
            c[i] = hi;
            d[i] = 6.0 * ((y[i + 1] - y[i]) / hi - (y[i] - y[i - 1]) / hm);
        }
        double h0 = x[1] - x[0], hn = x[n - 1] - x[n - 2];
        if (kind == RBL_SPLINE_CLAMPED) {
            a[0] = 0.0;
            b[0] = 2.0 * h0;
            c[0] = h0;
            d[0] = 6.0 * ((y[1] - y[0]) / h0 - slope0);
            a[n - 1] = hn;
            b[n - 1] = 2.0 * hn;
            c[n - 1] = 0.0;
            d[n - 1] = 6.0 * (slope1 - (y[n - 1] - y[n - 2]) / hn);
        } else {
            a[0] = 0.0;
            b[0] = 1.0;
            c[0] = 0.0;
            d[0] = 0.0;
            a[n - 1] = 0.0;
            b[n - 1] = 1.0;
            c[n - 1] = 0.0;
            d[n - 1] = 0.0;
        }
        solve_tridiag(a, b, c, d, n);
    }
    free(a);
    free(b);
    free(c);
    return RBL_OK;
}

static size_t find_segment(const double *x, size_t n, double t, size_t *hint) {
    if (hint && *hint + 1 < n && x[*hint] <= t && t < x[*hint + 1]) return *hint;
    if (hint && *hint + 2 < n && x[*hint + 1] <= t && t < x[*hint + 2]) return ++*hint;
    size_t lo = 0, hi = n - 1;
    while (hi - lo > 1) {
        size_t mid = (lo + hi) / 2;
        if (x[mid] <= t)
            lo = mid;
        else
            hi = mid;
    }
    if (hint) *hint = lo;
    return lo;
}

void rbl_spline_eval(const rbl_spline *sp, double t, int order, double *out, size_t *hint) {
    size_t n = sp->count;
    const double *x = sp->x, *y = sp->y, *m = sp->m;
    size_t i, j;
    double x0, x1;
    if (sp->kind == RBL_SPLINE_PERIODIC) {
        double P = sp->period;
        double u = fmod(t - x[0], P);
        if (u < 0) u += P;
        t = x[0] + u;
        if (t >= x[n - 1]) {
            i = n - 1;
            j = 0;
            x0 = x[n - 1];
            x1 = x[0] + P;
            if (hint) *hint = n - 1;
        } else {
            i = find_segment(x, n, t, hint);
            j = i + 1;
            x0 = x[i];
            x1 = x[j];
        }
    } else {
        i = find_segment(x, n, t, hint);
        j = i + 1;
        x0 = x[i];
        x1 = x[j];
    }
    double h = x1 - x0;
    double A = (x1 - t) / h, B = (t - x0) / h;
    double mi = m[i], mj = m[j];
    out[0] = A * y[i] + B * y[j] + ((A * A * A - A) * mi + (B * B * B - B) * mj) * h * h / 6.0;
    if (order >= 1) out[1] = (y[j] - y[i]) / h - (3.0 * A * A - 1.0) / 6.0 * h * mi + (3.0 * B * B - 1.0) / 6.0 * h * mj;
    if (order >= 2) out[2] = A * mi + B * mj;
    if (order >= 3) out[3] = (mj - mi) / h;
}

double rbl_spline_value(const rbl_spline *sp, double t) {
    double v;
    rbl_spline_eval(sp, t, 0, &v, NULL);
    return v;
}

double rbl_spline_integral(const rbl_spline *sp) {
    size_t n = sp->count;
    size_t segs = sp->kind == RBL_SPLINE_PERIODIC ? n : n - 1;
    double sum = 0.0;
    for (size_t i = 0; i < segs; ++i) {
        size_t j = (i + 1) % n;
        double h = (i + 1 < n ? sp->x[i + 1] : sp->x[0] + sp->period) - sp->x[i];
        sum += 0.5 * h * (sp->y[i] + sp->y[j]) - h * h * h / 24.0 * (sp->m[i] + sp->m[j]);
    }
    return sum;
}

int rbl_axis_locate(const double *axis, size_t n, double t, size_t *i, double *frac) {
    if (n < 2) {
        *i = 0;
        *frac = 0.0;
        return t != axis[0];
    }
    /* below the axis, or NaN (a query from a degenerate input must not become an index): the first node */
    if (!(t > axis[0])) {
        *i = 0;
        *frac = 0.0;
        return !(t == axis[0]);
    }
    if (t >= axis[n - 1]) {
        *i = n - 2;
        *frac = 1.0;
        return t > axis[n - 1];
    }
    /* a uniform axis (the usual table) needs no search: try the interpolated index first */
    size_t k = (size_t)((t - axis[0]) / (axis[n - 1] - axis[0]) * (double)(n - 1));
    if (k < n - 1 && axis[k] <= t && t < axis[k + 1]) {
        *i = k;
        *frac = (t - axis[k]) / (axis[k + 1] - axis[k]);
        return 0;
    }
    size_t lo = 0, hi = n - 1;
    while (hi - lo > 1) {
        size_t mid = (lo + hi) / 2;
        if (axis[mid] <= t)
            lo = mid;
        else
            hi = mid;
    }
    *i = lo;
    *frac = (t - axis[lo]) / (axis[lo + 1] - axis[lo]);
    return 0;
}

double rbl_interp1(const double *x, const double *y, size_t n, double t) {
    size_t i;
    double f;
    rbl_axis_locate(x, n, t, &i, &f);
    if (n < 2) return y[0];
    return y[i] + f * (y[i + 1] - y[i]);
}

double rbl_interp2(const double *ax, size_t nx, const double *ay, size_t ny, const double *v, double a, double b,
                   int *clamped) {
    size_t i, j;
    double fa, fb;
    int c = rbl_axis_locate(ax, nx, a, &i, &fa);
    c |= rbl_axis_locate(ay, ny, b, &j, &fb);
    if (clamped) *clamped = c;
    size_t i1 = nx > 1 ? i + 1 : i, j1 = ny > 1 ? j + 1 : j;
    double v00 = v[i * ny + j], v01 = v[i * ny + j1], v10 = v[i1 * ny + j], v11 = v[i1 * ny + j1];
    return (1 - fa) * ((1 - fb) * v00 + fb * v01) + fa * ((1 - fb) * v10 + fb * v11);
}

double rbl_interp3(const double *ax, size_t nx, const double *ay, size_t ny, const double *az, size_t nz,
                   const double *v, double a, double b, double c, int *clamped) {
    size_t i, j, k;
    double fa, fb, fc;
    int cl = rbl_axis_locate(ax, nx, a, &i, &fa);
    cl |= rbl_axis_locate(ay, ny, b, &j, &fb);
    cl |= rbl_axis_locate(az, nz, c, &k, &fc);
    if (clamped) *clamped = cl;
    size_t i1 = nx > 1 ? i + 1 : i, j1 = ny > 1 ? j + 1 : j, k1 = nz > 1 ? k + 1 : k;
#define V3(p, q, r) v[((p)*ny + (q)) * nz + (r)]
    double c00 = (1 - fc) * V3(i, j, k) + fc * V3(i, j, k1);
    double c01 = (1 - fc) * V3(i, j1, k) + fc * V3(i, j1, k1);
    double c10 = (1 - fc) * V3(i1, j, k) + fc * V3(i1, j, k1);
    double c11 = (1 - fc) * V3(i1, j1, k) + fc * V3(i1, j1, k1);
#undef V3
    return (1 - fa) * ((1 - fb) * c00 + fb * c01) + fa * ((1 - fb) * c10 + fb * c11);
}
