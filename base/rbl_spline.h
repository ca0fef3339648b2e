/* Cubic splines (natural, clamped, periodic) and 1D/2D/3D table interpolation.
 *
 * A spline owns copies of its knots x[0..n-1] (strictly increasing) and values, plus the second
 * derivatives M found once at creation. Periodic splines take n distinct knots and a period
 * P > x[n-1] - x[0]; the last segment runs from x[n-1] to x[0] + P and arguments wrap. Clamped
 * splines take the end slopes. Evaluation is O(log n) by bisection, or O(1) with a cached hint. */
#ifndef RBL_SPLINE_H
#define RBL_SPLINE_H

#include <stddef.h>

#include "rbl_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The end conditions of a cubic spline. */
typedef enum rbl_spline_kind {
    RBL_SPLINE_NATURAL = 0, /* zero second derivative at both ends */
    RBL_SPLINE_CLAMPED,     /* given first derivatives at both ends */
    RBL_SPLINE_PERIODIC     /* value and first two derivatives continuous across the period */
} rbl_spline_kind;

/* A cubic spline: a caller-owned struct that rbl_spline_create fills and rbl_spline_destroy releases.
 * Evaluation only reads it, so one spline may be evaluated by several threads (each with its own hint). */
typedef struct rbl_spline {
    rbl_spline_kind kind; /* end conditions */
    size_t count;   /* number of knots */
    double period;  /* periodic only */
    double *x;      /* count knots */
    double *y;      /* count values */
    double *m;      /* count second derivatives */
} rbl_spline;

/* Build a spline through (x[i], y[i]), i < count (both copied). slope0/slope1 are used by RBL_SPLINE_CLAMPED
 * only, period by RBL_SPLINE_PERIODIC only (> x[count-1] - x[0]). Needs count >= 2 (>= 3 periodic),
 * strictly increasing finite x and finite y; errors (RBL_ERR_VALUE) name the offending index. sp is
 * overwritten; after a failure it holds nothing to free. */
rbl_status rbl_spline_create(rbl_spline *sp, rbl_spline_kind kind, const double *x, const double *y, size_t count,
                             double slope0, double slope1, double period, rbl_error *err);

/* Free the spline's arrays and zero it; sp may be NULL; safe on a zeroed spline. */
void rbl_spline_destroy(rbl_spline *sp);

/* Value and derivatives at t: out[0] = f, out[1] = f', out[2] = f'', out[3] = f''' (piecewise constant).
 * out may hold fewer entries: order is the highest derivative wanted (0..3). hint (may be NULL) caches the
 * segment of the last call. Outside [x0, x_{n-1}] non-periodic splines extrapolate the end cubic. */
void rbl_spline_eval(const rbl_spline *sp, double t, int order, double *out, size_t *hint);

/* f(t) only (no hint). */
double rbl_spline_value(const rbl_spline *sp, double t);

/* Integral of f over one period (periodic) or [x0, x_{n-1}]. */
double rbl_spline_integral(const rbl_spline *sp);

/* Check that axis[0..n-1] is finite and strictly increasing; the error names "<name>[i]". */
rbl_status rbl_axis_check(const char *file, const char *name, const double *axis, size_t n, rbl_error *err);

/* Index i with axis[i] <= t < axis[i+1], clamped to [0, n-2]; *frac gets the position in the cell,
 * clamped to [0, 1]; returns 1 if t was outside the axis (clamped), else 0. */
int rbl_axis_locate(const double *axis, size_t n, double t, size_t *i, double *frac);

/* Linear interpolation of y(x) on a table of n >= 1 points with increasing x, clamping at the ends. */
double rbl_interp1(const double *x, const double *y, size_t n, double t);

/* Bilinear interpolation of v[i*ny + j] on axes ax[nx], ay[ny]; clamps; *clamped (may be NULL) set to 1
 * if (a, b) was outside. */
double rbl_interp2(const double *ax, size_t nx, const double *ay, size_t ny, const double *v, double a, double b,
                   int *clamped);

/* Trilinear interpolation of v[(i*ny + j)*nz + k]; clamps; *clamped as above. */
double rbl_interp3(const double *ax, size_t nx, const double *ay, size_t ny, const double *az, size_t nz,
                   const double *v, double a, double b, double c, int *clamped);

#ifdef __cplusplus
}
#endif
#endif
