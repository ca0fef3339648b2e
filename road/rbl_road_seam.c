/* The seam of a closed ribbon read from a file: the closing interval from the last station back to the
 * first. A file whose smoothing ran as an open problem closes in position but not in heading (TUM's Las
 * Vegas ribbon: 0.006 rad), and a periodic spline through such nodes turns the mismatch into a phantom
 * corner (a 181 m radius on an oval). Here the jumps at the seam are measured against the file's own
 * interior and blended:
 *   - a jump in value J (heading, pitch, camber; position and widths when the last row repeats the first)
 *     is distributed linearly along the lap, as a surveyor distributes a traverse's misclosure: the
 *     correction -J (s - s0)/L changes the rate by -J/L everywhere (2.4e-6 rad/m for Las Vegas), so no
 *     corner appears anywhere;
 *   - a jump D in the rate (a curvature step across the seam) is blended over 2B about the seam by
 *     c(u) = (D/2) |u| (1 - S(|u|/B)), u the signed distance from the seam and S the C2 quintic step,
 *     which makes the rates meet at the seam and leaves the nodes beyond B untouched.
 * Jumps no larger than the file's largest interior one (times 3) or than an absolute floor are left alone,
 * so a ribbon that closes cleanly (TUM's Bathurst) is read bit for bit; angle jumps above 0.1 rad are not
 * blended but refused, with their size. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "rbl_math.h"
#include "rbl_road_internal.h"

enum { CH_X, CH_Y, CH_Z, CH_THETA, CH_MU, CH_PHI, CH_WR, CH_WL, CH_COUNT };

/* Floors below which a jump is round-off (value in rad or m; rate in rad/m or m/m), and the angle jump
 * above which a file is refused rather than blended. */
static const double VALUE_FLOOR[CH_COUNT] = {1e-3, 1e-3, 1e-3, 1e-4, 1e-4, 1e-4, 1e-3, 1e-3};
static const double RATE_FLOOR[CH_COUNT] = {1e-4, 1e-4, 1e-4, 1e-5, 1e-5, 1e-5, 1e-3, 1e-3};
static const double ANGLE_REFUSE = 0.1; /* rad */

static double *channel(rbl_ribbon_node *q, int k) {
    switch (k) {
    case CH_X: return &q->pos[0];
    case CH_Y: return &q->pos[1];
    case CH_Z: return &q->pos[2];
    case CH_THETA: return &q->theta;
    case CH_MU: return &q->mu;
    case CH_PHI: return &q->phi;
    case CH_WR: return &q->w_right;
    default: return &q->w_left;
    }
}

/* quintic smooth step, S(0) = 0, S(1) = 1, S' and S'' zero at both ends */
static double smooth_step(double x) {
    if (x <= 0.0) return 0.0;
    if (x >= 1.0) return 1.0;
    return x * x * x * (10.0 + x * (-15.0 + 6.0 * x));
}

/* The value jump of channel k at the interval a -> b (b's value continued by add) with the neighbour
 * intervals' slopes e (before a) and f (after b): the mismatch of the two linear extrapolations to the
 * interval's middle. Zero for any linear function. */
static double value_jump(double va, double vb, double gap, double e, double f) {
    return (va + 0.5 * gap * e) - (vb - 0.5 * gap * f);
}

/* Largest interior value jump and rate jump of channel k (nodes 0..m-1, not across the seam). */
static void interior_jumps(rbl_ribbon_node *nd, size_t m, int k, double *jmax, double *dmax) {
    *jmax = *dmax = 0.0;
    for (size_t i = 1; i + 2 < m; ++i) {
        double v0 = *channel(&nd[i - 1], k), v1 = *channel(&nd[i], k), v2 = *channel(&nd[i + 1], k),
               v3 = *channel(&nd[i + 2], k);
        double e = (v1 - v0) / (nd[i].s - nd[i - 1].s), g = nd[i + 1].s - nd[i].s, f = (v3 - v2) / (nd[i + 2].s - nd[i + 1].s);
        double slope = (v2 - v1) / g;
        *jmax = rbl_max(*jmax, fabs(value_jump(v1, v2, g, e, f)));
        *dmax = rbl_max(*dmax, fabs(slope - e));
    }
}

rbl_status rbl_road_seam_blend(rbl_ribbon_node *nd, size_t n, int repeated, double length, int turns,
                               rbl_road_seam *rep, const char *path, rbl_error *err) {
    memset(rep, 0, sizeof *rep);
    /* m distinct stations; the seam interval runs from station m-1 (or the repeated row) to station 0 + L */
    size_t m = repeated ? n - 1 : n;
    if (m < 6) return RBL_OK;
    double L = length;
    double B = rbl_min(50.0, 0.125 * L);
    rep->blend_length = B;
    static const char *const names[CH_COUNT] = {"x", "y", "z", "heading", "pitch", "camber", "right width", "left width"};
    for (int k = 0; k < CH_COUNT; ++k) {
        double wrap = k == CH_THETA ? RBL_TWO_PI * turns : 0.0;
        double jmax, dmax;
        interior_jumps(nd, m, k, &jmax, &dmax);
        /* the jump in value at the seam */
        double v_first = *channel(&nd[0], k) + wrap, v_second = *channel(&nd[1], k) + wrap;
        double f = (v_second - v_first) / (nd[1].s - nd[0].s);
        double J;
        if (repeated) {
            J = *channel(&nd[n - 1], k) - v_first;
        } else {
            double va = *channel(&nd[m - 1], k), vp = *channel(&nd[m - 2], k);
            double e = (va - vp) / (nd[m - 1].s - nd[m - 2].s);
            J = value_jump(va, v_first, nd[0].s + L - nd[m - 1].s, e, f);
        }
        /* positions and widths are continuous through a regular closing interval; only a repeated last row
         * tells their mismatch */
        int is_angle = k >= CH_THETA && k <= CH_PHI;
        if (!repeated && !is_angle) J = 0.0;
        if (fabs(J) > rbl_max(VALUE_FLOOR[k], 3.0 * jmax)) {
            if (is_angle && fabs(J) > ANGLE_REFUSE)
                return rbl_error_set(err, RBL_ERR_GEOMETRY, path, -1,
                                     "a closed ribbon whose angles close (jumps up to 0.1 rad are blended)",
                                     "the %s jumps by %.4f rad (%.2f deg) between the last station and the first", names[k],
                                     J, J * 180.0 / RBL_PI);
            for (size_t i = 0; i < n; ++i) *channel(&nd[i], k) -= J * (nd[i].s - nd[0].s) / L;
            if (k == CH_THETA) rep->heading_jump = J;
            else if (k == CH_MU) rep->pitch_jump = J;
            else if (k == CH_PHI) rep->camber_jump = J;
            else if (k <= CH_Z) rep->position_jump = hypot(rep->position_jump, J);
            else rep->width_jump = rbl_max(rep->width_jump, fabs(J));
            rep->blended = 1;
        }
        /* the jump in rate at the seam, after the value correction */
        v_first = *channel(&nd[0], k) + wrap;
        v_second = *channel(&nd[1], k) + wrap;
        f = (v_second - v_first) / (nd[1].s - nd[0].s);
        size_t last = repeated ? n - 1 : m - 1;
        double e = (*channel(&nd[last], k) - *channel(&nd[last - 1], k)) / (nd[last].s - nd[last - 1].s);
        double D = e - f;
        if (fabs(D) > rbl_max(RATE_FLOOR[k], 3.0 * dmax)) {
            for (size_t i = 0; i < n; ++i) {
                double u = nd[i].s - nd[0].s;
                if (u > 0.5 * L) u -= L;
                if (repeated && i == n - 1) u = 0.0;
                double a = fabs(u);
                if (a < B) *channel(&nd[i], k) += 0.5 * D * a * (1.0 - smooth_step(a / B));
            }
            if (k == CH_THETA) rep->curvature_jump = D;
            else if (k == CH_MU) rep->pitch_rate_jump = D;
            else if (k == CH_PHI) rep->camber_rate_jump = D;
            rep->blended = 1;
        }
    }
    return RBL_OK;
}
