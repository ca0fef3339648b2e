/* Ribbon identification (docs/model.md §1.5): preprocessing of the edges, then a penalised Gauss-Newton /
 * Levenberg-Marquardt fit of the ten states on a uniform grid with a free grid step. */
#define _POSIX_C_SOURCE 200809L
#include "rbl_road_build.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <stdio.h>

#include "rbl_math.h"
#include "rbl_road_internal.h"
#include "rbl_sparse.h"
#include "rbl_time.h"

void rbl_edges_free(rbl_edges *e) {
    if (!e) return;
    free(e->right);
    free(e->left);
    e->right = e->left = NULL;
    e->right_count = e->left_count = 0;
}

rbl_road_build_options rbl_road_build_options_default(void) {
    rbl_road_build_options o;
    o.step = 2.0;
    o.flat = 0;
    o.open = 0;
    o.w_theta = 4e6;
    o.w_theta_low = 4e4;
    o.w_mu = 4e6;
    o.w_phi = 4e6;
    o.w_width = 1e2;
    o.auto_weights = 1;
    o.corner_tol = 0.5;
    o.max_iterations = 40;
    o.allow_crossing = 0;
    o.camber_flat = 0;
    o.min_vertical_radius = 0.0;
    o.keep_edges = 0;
    return o;
}

static double dist3(const double *a, const double *b) {
    return sqrt(rbl_sq(a[0] - b[0]) + rbl_sq(a[1] - b[1]) + rbl_sq(a[2] - b[2]));
}

/* Copy pts dropping consecutive duplicates (closer than 1 mm), and a closing repeat of the first point. */
static size_t clean_polyline(const double *in, size_t n, int closed, double *out, size_t *removed) {
    size_t m = 0;
    for (size_t i = 0; i < n; ++i) {
        if (m > 0 && dist3(&in[3 * i], &out[3 * (m - 1)]) < 1e-3) {
            ++*removed;
            continue;
        }
        memcpy(&out[3 * m], &in[3 * i], 3 * sizeof(double));
        ++m;
    }
    if (closed && m > 1 && dist3(&out[0], &out[3 * (m - 1)]) < 1e-3) {
        --m;
        ++*removed;
    }
    return m;
}

static double polyline_length(const double *p, size_t n, int closed) {
    double L = 0.0;
    for (size_t i = 1; i < n; ++i) L += dist3(&p[3 * i], &p[3 * (i - 1)]);
    if (closed) L += dist3(&p[0], &p[3 * (n - 1)]);
    return L;
}

/* Resample a polyline by arc length into m points (closed: spacing L/m; open: L/(m-1)). */
static void resample(const double *p, size_t n, int closed, size_t m, double *out) {
    double L = polyline_length(p, n, closed);
    double ds = closed ? L / (double)m : L / (double)(m - 1);
    size_t seg = 0;
    double seg_start = 0.0;
    size_t nseg = closed ? n : n - 1;
    for (size_t k = 0; k < m; ++k) {
        double target = (double)k * ds;
        for (;;) {
            const double *a = &p[3 * seg], *b = &p[3 * ((seg + 1) % n)];
            double l = dist3(a, b);
            if (target <= seg_start + l || seg + 1 >= nseg) {
                double f = l > 0.0 ? (target - seg_start) / l : 0.0;
                f = rbl_clamp(f, 0.0, 1.0);
                for (int c = 0; c < 3; ++c) out[3 * k + c] = a[c] + f * (b[c] - a[c]);
                break;
            }
            seg_start += l;
            ++seg;
        }
    }
}

/* Closest point to q on segment i of polyline p (wrapping when closed); returns squared distance. */
static double closest_on_segment(const double *p, size_t n, size_t i, const double *q, double out[3]) {
    const double *a = &p[3 * (i % n)], *b = &p[3 * ((i + 1) % n)];
    double ab[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double l2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
    double f = l2 > 0.0 ? ((q[0] - a[0]) * ab[0] + (q[1] - a[1]) * ab[1] + (q[2] - a[2]) * ab[2]) / l2 : 0.0;
    f = rbl_clamp(f, 0.0, 1.0);
    for (int c = 0; c < 3; ++c) out[c] = a[c] + f * ab[c];
    return rbl_sq(q[0] - out[0]) + rbl_sq(q[1] - out[1]) + rbl_sq(q[2] - out[2]);
}

/* Preprocessed data: pairs (R_k, L_k) with centreline arc length s_k, k < count. */
typedef struct pairs {
    size_t count;
    double *right, *left, *s;
    double length; /* centreline length (closed: including the closing segment) */
} pairs;

static void pairs_free(pairs *p) {
    free(p->right);
    free(p->left);
    free(p->s);
    memset(p, 0, sizeof *p);
}

/* Periodic (closed) or clamped (open) linear interpolation of a 3-vector sequence over s. */
static void interp_pairs(const pairs *p, int closed, double s, const double *vals, double out[3]) {
    size_t n = p->count;
    const double *ss = p->s;
    if (closed) {
        double L = p->length;
        double u = fmod(s - ss[0], L);
        if (u < 0) u += L;
        s = ss[0] + u;
        if (s >= ss[n - 1]) {
            double f = (s - ss[n - 1]) / (ss[0] + L - ss[n - 1]);
            for (int c = 0; c < 3; ++c) out[c] = vals[3 * (n - 1) + c] + f * (vals[c] - vals[3 * (n - 1) + c]);
            return;
        }
    } else {
        s = rbl_clamp(s, ss[0], ss[n - 1]);
    }
    size_t lo = 0, hi = n - 1;
    while (hi - lo > 1) {
        size_t mid = (lo + hi) / 2;
        if (ss[mid] <= s)
            lo = mid;
        else
            hi = mid;
    }
    double f = ss[hi] > ss[lo] ? (s - ss[lo]) / (ss[hi] - ss[lo]) : 0.0;
    for (int c = 0; c < 3; ++c) out[c] = vals[3 * lo + c] + f * (vals[3 * hi + c] - vals[3 * lo + c]);
}

/* Segment intersection in plan (X, Y); returns 1 and the parameters if the open segments cross. */
static int plan_cross(const double *a, const double *b, const double *c, const double *d, double *ta, double *tc) {
    double r0 = b[0] - a[0], r1 = b[1] - a[1], s0 = d[0] - c[0], s1 = d[1] - c[1];
    double den = r0 * s1 - r1 * s0;
    if (fabs(den) < 1e-12) return 0;
    double qp0 = c[0] - a[0], qp1 = c[1] - a[1];
    double t = (qp0 * s1 - qp1 * s0) / den, u = (qp0 * r1 - qp1 * r0) / den;
    if (t > 0.0 && t < 1.0 && u > 0.0 && u < 1.0) {
        *ta = t;
        *tc = u;
        return 1;
    }
    return 0;
}

/* The next self-intersection of a polyline in plan after segment pair (*i, *j). Returns 1 with the pair,
 * the plan point of the crossing and the height between its two levels, or 0. Start with *i = *j = 0. */
static int next_self_intersection(const double *p, size_t n, int closed, size_t *ii, size_t *jj, double at[2],
                                  double *separation) {
    size_t nseg = closed ? n : n - 1;
    for (size_t i = *ii; i < nseg; ++i) {
        const double *a = &p[3 * i], *b = &p[3 * ((i + 1) % n)];
        double minx = rbl_min(a[0], b[0]), maxx = rbl_max(a[0], b[0]);
        double miny = rbl_min(a[1], b[1]), maxy = rbl_max(a[1], b[1]);
        size_t j0 = i == *ii && *jj > i + 1 ? *jj + 1 : i + 2;
        for (size_t j = j0; j < nseg; ++j) {
            if (closed && i == 0 && j == nseg - 1) continue;
            const double *c = &p[3 * j], *d = &p[3 * ((j + 1) % n)];
            if (rbl_max(c[0], d[0]) < minx || rbl_min(c[0], d[0]) > maxx || rbl_max(c[1], d[1]) < miny ||
                rbl_min(c[1], d[1]) > maxy)
                continue;
            double ta, tc;
            if (plan_cross(a, b, c, d, &ta, &tc)) {
                double za = a[2] + ta * (b[2] - a[2]), zc = c[2] + tc * (d[2] - c[2]);
                *separation = fabs(za - zc);
                *ii = i;
                *jj = j;
                at[0] = a[0] + ta * (b[0] - a[0]);
                at[1] = a[1] + ta * (b[1] - a[1]);
                return 1;
            }
        }
    }
    return 0;
}

/* 1 if the 3D edge data passes over the plan point q on two levels at least RBL_ROAD_BRIDGE_CLEARANCE
 * apart (a bridge the flat road has lost): the heights of the edge segments within radius of q. */
static int bridge_in_data(const rbl_edges *e, const double q[2], double radius) {
    double zmin = INFINITY, zmax = -INFINITY;
    for (int side = 0; side < 2; ++side) {
        const double *p = side ? e->left : e->right;
        size_t n = side ? e->left_count : e->right_count;
        for (size_t i = 0; i + 1 < n; ++i) {
            const double *a = &p[3 * i], *b = &p[3 * (i + 1)];
            double ab0 = b[0] - a[0], ab1 = b[1] - a[1], l2 = ab0 * ab0 + ab1 * ab1;
            double f = l2 > 0.0 ? rbl_clamp(((q[0] - a[0]) * ab0 + (q[1] - a[1]) * ab1) / l2, 0.0, 1.0) : 0.0;
            if (hypot(a[0] + f * ab0 - q[0], a[1] + f * ab1 - q[1]) > radius) continue;
            double z = a[2] + f * (b[2] - a[2]);
            zmin = rbl_min(zmin, z);
            zmax = rbl_max(zmax, z);
        }
    }
    return zmax - zmin >= RBL_ROAD_BRIDGE_CLEARANCE;
}

/* The crossing of the plane through c with normal t and polyline p, searched near segment *cur (globally
 * when global): the crossing closest to c. Returns 0 if none is found. */
static int plane_crossing(const double *p, size_t n, int closed, const double *c, const double *t, long *cur,
                          int global, double out[3]) {
    long nseg = closed ? (long)n : (long)n - 1;
    long lo = global ? 0 : *cur - 4, hi = global ? nseg - 1 : *cur + 40;
    double best = INFINITY;
    long bi = -1;
    for (long ii = lo; ii <= hi; ++ii) {
        long i = ii;
        if (closed) i = ((ii % nseg) + nseg) % nseg;
        else if (i < 0 || i >= nseg) continue;
        const double *a = &p[3 * i], *b = &p[3 * ((i + 1) % (long)n)];
        double fa = (a[0] - c[0]) * t[0] + (a[1] - c[1]) * t[1] + (a[2] - c[2]) * t[2];
        double fb = (b[0] - c[0]) * t[0] + (b[1] - c[1]) * t[1] + (b[2] - c[2]) * t[2];
        if (!((fa <= 0.0 && fb > 0.0) || (fa >= 0.0 && fb < 0.0))) continue;
        double f = fa / (fa - fb);
        double q[3];
        for (int k = 0; k < 3; ++k) q[k] = a[k] + f * (b[k] - a[k]);
        double d = rbl_sq(q[0] - c[0]) + rbl_sq(q[1] - c[1]) + rbl_sq(q[2] - c[2]);
        if (d < best) {
            best = d;
            bi = ii;
            memcpy(out, q, 3 * sizeof(double));
        }
    }
    if (bi < 0) return 0;
    *cur = bi;
    return 1;
}

/* An elevation glitch in an edge: one point off both its neighbours by more than 3 m at more than a 50 %
 * grade, in the same direction (a missing altitude read as 0, a DEM void), or a single step of more than
 * 30 m at more than a 100 % grade. A monotone step between held values is a staircase, which the
 * plausibility report warns about (rbl_road_judge.h), not a glitch. */
static rbl_status elevation_glitch(const double *p, size_t n, int closed, const char *side, const char *src,
                                   rbl_error *err) {
    /* spikes first (a cliff test would name the spike's neighbour), then cliffs */
    for (int rule = 0; rule < 2; ++rule)
        for (size_t i = 0; i < n; ++i) {
            int has_prev = closed || i > 0, has_next = closed || i + 1 < n;
            const double *c = &p[3 * i], *a = &p[3 * ((i + n - 1) % n)], *b = &p[3 * ((i + 1) % n)];
            double da = hypot(c[0] - a[0], c[1] - a[1]), db = hypot(b[0] - c[0], b[1] - c[1]);
            double za = c[2] - a[2], zb = c[2] - b[2]; /* the point against each neighbour (NED: > 0 lower) */
            int steep_a = has_prev && fabs(za) > 3.0 && fabs(za) > 0.5 * rbl_max(da, 1.0) && da < 200.0;
            int steep_b = has_next && fabs(zb) > 3.0 && fabs(zb) > 0.5 * rbl_max(db, 1.0) && db < 200.0;
            int hit = rule == 0 ? steep_a && steep_b && za * zb > 0.0
                                : (steep_a && fabs(za) > 30.0 && fabs(za) > rbl_max(da, 1.0)) ||
                                      (steep_b && fabs(zb) > 30.0 && fabs(zb) > rbl_max(db, 1.0));
            if (hit)
                return rbl_error_set(err, RBL_ERR_VALUE, src, -1,
                                     "an elevation without spikes or cliffs (fix or drop the point, or use --dem or --2d)",
                                     "elevation glitch: the %s edge's point %zu is %.1f m %s its neighbour %.1f m away", side,
                                     i, fabs(steep_a ? za : zb), (steep_a ? za : zb) > 0 ? "below" : "above",
                                     steep_a ? da : db);
        }
    return RBL_OK;
}

/* Pair the edges: resample the right edge finely, match each point to the nearest point of the left edge
 * (a local, monotone search), and take midpoints as the centreline. Detects swapped, reversed and crossed
 * edges. */
static rbl_status preprocess(const rbl_edges *e, const rbl_edges *data, const rbl_road_build_options *o,
                             pairs *out, rbl_road_build_report *rep, rbl_error *err) {
    int closed = !o->open;
    const char *src = e->source;
    memset(out, 0, sizeof *out);
    if (e->right_count < 4 || e->left_count < 4)
        return rbl_error_set(err, RBL_ERR_GEOMETRY, src, -1, "at least 4 points per edge",
                             "right edge has %zu points, left edge %zu", e->right_count, e->left_count);
    for (size_t i = 0; i < 3 * e->right_count; ++i)
        if (!isfinite(e->right[i]))
            return rbl_error_set(err, RBL_ERR_VALUE, src, -1, "finite coordinates", "right edge point %zu is NaN", i / 3);
    for (size_t i = 0; i < 3 * e->left_count; ++i)
        if (!isfinite(e->left[i]))
            return rbl_error_set(err, RBL_ERR_VALUE, src, -1, "finite coordinates", "left edge point %zu is NaN", i / 3);
    if (e->has_z) {
        rbl_status gst = elevation_glitch(e->right, e->right_count, closed, "right", src, err);
        if (!gst) gst = elevation_glitch(e->left, e->left_count, closed, "left", src, err);
        if (gst) return gst;
    }
    double *R = malloc(3 * e->right_count * sizeof *R), *Lf = malloc(3 * e->left_count * sizeof *Lf);
    if (!R || !Lf) {
        free(R);
        free(Lf);
        return rbl_error_set(err, RBL_ERR_NOMEM, src, -1, NULL, "out of memory");
    }
    size_t removed = 0;
    size_t nr = clean_polyline(e->right, e->right_count, closed, R, &removed);
    size_t nl = clean_polyline(e->left, e->left_count, closed, Lf, &removed);
    rep->duplicates_removed = removed;
    rbl_status st = RBL_OK;
    if (nr < 4 || nl < 4) {
        st = rbl_error_set(err, RBL_ERR_GEOMETRY, src, -1, "at least 4 distinct points per edge",
                           "%zu right and %zu left distinct points", nr, nl);
        goto done;
    }
    /* an open road's far ends, or a closed one whose ends do not meet */
    {
        double lr = polyline_length(R, nr, 0), ll = polyline_length(Lf, nl, 0);
        double ratio = lr > ll ? lr / ll : ll / lr;
        if (ratio > 1.5) {
            st = rbl_error_set(err, RBL_ERR_GEOMETRY, src, -1, "edges of similar length (ratio < 1.5)",
                               "right edge is %.0f m, left edge %.0f m", lr, ll);
            goto done;
        }
        double width0 = dist3(&R[0], &Lf[0]);
        double gap_r = hypot(R[0] - R[3 * (nr - 1)], R[1] - R[3 * (nr - 1) + 1]); /* in plan: z may glitch */
        if (closed && gap_r > rbl_max(30.0, 3.0 * width0) && gap_r > 0.02 * lr) {
            st = rbl_error_set(err, RBL_ERR_GEOMETRY, src, -1, "a closed circuit (or pass --open)",
                               "right edge ends %.0f m from its start", gap_r);
            goto done;
        }
    }
    /* left edge direction: reverse it if it runs against the right edge */
    {
        double dot = 0.0;
        size_t kmax = nr < nl ? nr : nl;
        for (size_t k = 0; k + 1 < kmax; k += (kmax / 16 + 1)) {
            size_t kl = k * (nl - 1) / (nr - 1);
            if (kl + 1 >= nl) break;
            double dr[3], dl[3];
            for (int c = 0; c < 3; ++c) {
                dr[c] = R[3 * (k + 1) + c] - R[3 * k + c];
                dl[c] = Lf[3 * (kl + 1) + c] - Lf[3 * kl + c];
            }
            dot += (dr[0] * dl[0] + dr[1] * dl[1]) / (hypot(dr[0], dr[1]) * hypot(dl[0], dl[1]) + 1e-12);
        }
        if (dot < 0.0) {
            for (size_t i = 0; i < nl / 2; ++i)
                for (int c = 0; c < 3; ++c) {
                    double t = Lf[3 * i + c];
                    Lf[3 * i + c] = Lf[3 * (nl - 1 - i) + c];
                    Lf[3 * (nl - 1 - i) + c] = t;
                }
            rep->reversed_left = 1;
        }
    }
    {
        double lr = polyline_length(R, nr, closed);
        size_t m = (size_t)ceil(lr / rbl_min(1.0, 0.5 * o->step));
        if (m < 8) m = 8;
        double *Rs = malloc(3 * m * sizeof *Rs);
        out->right = malloc(3 * m * sizeof(double));
        out->left = malloc(3 * m * sizeof(double));
        out->s = malloc(m * sizeof(double));
        if (!Rs || !out->right || !out->left || !out->s) {
            free(Rs);
            st = rbl_error_set(err, RBL_ERR_NOMEM, src, -1, NULL, "out of memory");
            goto done;
        }
        resample(R, nr, closed, m, Rs);
        /* match: global search for the first point, then a local window */
        size_t nseg = closed ? nl : nl - 1;
        size_t cur = 0;
        double best = INFINITY, q[3];
        /* the first match runs the same way as the right edge (within 18 deg), so that a start at a
         * figure-8's crossing does not pair with the other pass */
        double tr[2] = {Rs[3] - Rs[0], Rs[4] - Rs[1]};
        for (int pass = 0; pass < 2 && !isfinite(best); ++pass)
            for (size_t i = 0; i < nseg; ++i) {
                const double *la = &Lf[3 * i], *lb = &Lf[3 * ((i + 1) % nl)];
                double tl[2] = {lb[0] - la[0], lb[1] - la[1]};
                double cosang = (tr[0] * tl[0] + tr[1] * tl[1]) / (hypot(tr[0], tr[1]) * hypot(tl[0], tl[1]) + 1e-300);
                if (pass == 0 && cosang < 0.95) continue;
                double d = closest_on_segment(Lf, nl, i, &Rs[0], q);
                if (d < best) {
                    best = d;
                    cur = i;
                }
            }
        size_t cur_first = cur;
        size_t window = nl / 10 + 5;
        long negative = 0, first_negative = -1;
        for (size_t k = 0; k < m; ++k) {
            size_t bi = cur;
            best = INFINITY;
            for (size_t dlt = 0; dlt <= window; ++dlt) {
                size_t i = closed ? (cur + dlt) % nl : cur + dlt;
                if (!closed && i >= nseg) break;
                double d = closest_on_segment(Lf, nl, i, &Rs[3 * k], q);
                if (d < best) {
                    best = d;
                    bi = i;
                }
            }
            cur = bi;
            closest_on_segment(Lf, nl, cur, &Rs[3 * k], q);
            memcpy(&out->right[3 * k], &Rs[3 * k], 3 * sizeof(double));
            memcpy(&out->left[3 * k], q, 3 * sizeof(double));
            window = 8;
        }
        /* stabilise the pairing: smooth the rough midpoints over about 10 m, and re-pair each smoothed
         * centre point with the crossings of its normal plane with both edge polylines (a nearest-point
         * match on a noisy polyline jumps along the track) */
        {
            double *mid = malloc(3 * m * sizeof *mid), *sm = malloc(3 * m * sizeof *sm);
            if (!mid || !sm) {
                free(mid);
                free(sm);
                free(Rs);
                st = rbl_error_set(err, RBL_ERR_NOMEM, src, -1, NULL, "out of memory");
                goto done;
            }
            for (size_t k = 0; k < 3 * m; ++k) mid[k] = 0.5 * (out->right[k] + out->left[k]);
            long hw = (long)ceil(5.0 / (lr / (double)m));
            for (size_t k = 0; k < m; ++k) {
                double acc[3] = {0, 0, 0};
                long cnt = 0;
                long w = hw;
                if (!closed) {
                    /* a symmetric window near open ends, so the ends do not move inward */
                    if ((long)k < w) w = (long)k;
                    if ((long)(m - 1 - k) < w) w = (long)(m - 1 - k);
                }
                for (long d = -w; d <= w; ++d) {
                    long j = (long)k + d;
                    if (closed) j = ((j % (long)m) + (long)m) % (long)m;
                    else if (j < 0 || j >= (long)m) continue;
                    for (int c = 0; c < 3; ++c) acc[c] += mid[3 * j + c];
                    ++cnt;
                }
                for (int c = 0; c < 3; ++c) sm[3 * k + c] = acc[c] / (double)cnt;
            }
            long cur_r = 0, cur_l = (long)cur_first;
            for (size_t k = 0; k < m; ++k) {
                size_t kp = closed ? (k + 1) % m : (k + 1 < m ? k + 1 : k);
                size_t km = closed ? (k + m - 1) % m : (k > 0 ? k - 1 : k);
                double t[3];
                for (int c = 0; c < 3; ++c) t[c] = sm[3 * kp + c] - sm[3 * km + c];
                double rr[3], ll[3];
                int okr = plane_crossing(Rs, m, closed, &sm[3 * k], t, &cur_r, k == 0, rr);
                int okl = plane_crossing(Lf, nl, closed, &sm[3 * k], t, &cur_l, k == 0, ll);
                if (okr && okl) {
                    memcpy(&out->right[3 * k], rr, sizeof rr);
                    memcpy(&out->left[3 * k], ll, sizeof ll);
                }
            }
            free(mid);
            free(sm);
        }
        free(Rs);
        out->count = m;
        /* centreline arc length */
        double s = 0.0, prev[3], c[3];
        for (size_t k = 0; k < m; ++k) {
            for (int j = 0; j < 3; ++j) c[j] = 0.5 * (out->right[3 * k + j] + out->left[3 * k + j]);
            if (k > 0) s += dist3(c, prev);
            out->s[k] = s;
            memcpy(prev, c, sizeof c);
        }
        double c0[3];
        for (int j = 0; j < 3; ++j) c0[j] = 0.5 * (out->right[j] + out->left[j]);
        out->length = closed ? s + dist3(c0, prev) : s;
        /* side test: the right edge must lie to the right of the travel direction (NED: (t x d)_Z > 0) */
        for (size_t k = 0; k < m; ++k) {
            size_t kp = closed ? (k + 1) % m : (k + 1 < m ? k + 1 : k);
            size_t km = closed ? (k + m - 1) % m : (k > 0 ? k - 1 : k);
            double t0 = 0.5 * (out->right[3 * kp] + out->left[3 * kp]) - 0.5 * (out->right[3 * km] + out->left[3 * km]);
            double t1 = 0.5 * (out->right[3 * kp + 1] + out->left[3 * kp + 1]) -
                        0.5 * (out->right[3 * km + 1] + out->left[3 * km + 1]);
            double d0 = out->right[3 * k] - out->left[3 * k], d1 = out->right[3 * k + 1] - out->left[3 * k + 1];
            double side = t0 * d1 - t1 * d0;
            if (side <= 0.0) {
                if (first_negative < 0) first_negative = (long)k;
                ++negative;
            }
        }
        if (negative > (long)(m / 2)) {
            /* swapped: exchange the sides */
            for (size_t k = 0; k < 3 * m; ++k) {
                double t = out->right[k];
                out->right[k] = out->left[k];
                out->left[k] = t;
            }
            rep->swapped = 1;
        } else if (negative > 0) {
            st = rbl_error_set(err, RBL_ERR_GEOMETRY, src, -1, "edges that do not cross",
                               "the edges cross near s = %.0f m (%ld stations on the wrong side)",
                               out->s[first_negative], negative);
            goto done;
        }
        /* the centreline must not cross itself, unless at a bridge or where the user allows it */
        {
            size_t mc = (size_t)ceil(out->length / 5.0);
            if (mc < 8) mc = 8;
            double *cl = malloc(3 * m * sizeof *cl), *cs = malloc(3 * mc * sizeof *cs);
            if (!cl || !cs) {
                free(cl);
                free(cs);
                st = rbl_error_set(err, RBL_ERR_NOMEM, src, -1, NULL, "out of memory");
                goto done;
            }
            for (size_t k = 0; k < 3 * m; ++k) cl[k] = 0.5 * (out->right[k] + out->left[k]);
            resample(cl, m, closed, mc, cs);
            size_t ci = 0, cj = 0;
            double at[2], sep;
            while (!st && next_self_intersection(cs, mc, closed, &ci, &cj, at, &sep)) {
                double width = dist3(&out->right[0], &out->left[0]);
                if (sep >= RBL_ROAD_BRIDGE_CLEARANCE || o->allow_crossing ||
                    (data->has_z && bridge_in_data(data, at, rbl_max(10.0, width)))) {
                    ++rep->crossings;
                    continue;
                }
                double s1 = (double)ci * out->length / (double)mc, s2 = (double)cj * out->length / (double)mc;
                st = rbl_error_set(err, RBL_ERR_GEOMETRY, src, -1,
                                   "a track that does not cross itself (a figure-8 with a bridge in 3D data, or "
                                   "--allow-crossing)",
                                   "the centreline crosses itself near s = %.0f m and s = %.0f m%s", s1, s2,
                                   e->has_z ? " on one level" : "");
            }
            free(cl);
            free(cs);
            if (st) goto done;
        }
        /* the paired edges must be a road apart (the same line given twice, or one edge following the other) */
        for (size_t k = 0; k < m; ++k) {
            double w = dist3(&out->right[3 * k], &out->left[3 * k]);
            if (w < 1.0) {
                st = rbl_error_set(err, RBL_ERR_GEOMETRY, src, -1, "two edges at least 1 m apart",
                                   "the edges are %.2f m apart near s = %.0f m (the same line twice?)", w, out->s[k]);
                goto done;
            }
        }
    }
done:
    free(R);
    free(Lf);
    if (st) pairs_free(out);
    return st;
}

/* ---- the fit ---- */

enum { IX, IY, IZ, ITH, IMU, IPH, IDTH, IDMU, IDPH, IW, NS };

typedef struct fit {
    size_t nodes, intervals, unknowns;
    int closed, flat, turns;
    double h0;
    double *dr, *dl;   /* data at the nodes, nodes x 3 */
    double *w_theta;   /* per node */
    double w_mu, w_phi, w_width;
    int camber_flat;     /* phi and phi' pinned to 0: the spine takes the elevation, the road no camber */
    double mu_rate_max;  /* rad/m, bound on |mu'| (a minimum vertical radius), 0: none */
    size_t node_rows;    /* rows of the node terms (the defect rows follow) */
    /* work */
    size_t rows, nnz, cap_rows, cap_nnz;
    int *ri, *ci;
    double *val, *res;
} fit;

static const double W_POS = 1e7, W_ANG = 1e9, W_PIN = 1e6, W_BEND = 1e10;

static void put(fit *f, int row, size_t col, double v) {
    f->ri[f->nnz] = row;
    f->ci[f->nnz] = (int)col;
    f->val[f->nnz] = v;
    ++f->nnz;
}

/* Assemble residuals (and the Jacobian triplets when jac) at x; returns the cost sum r^2. */
static double assemble(fit *f, const double *x, int jac) {
    f->rows = 0;
    f->nnz = 0;
    size_t H = f->unknowns - 1;
    double h = x[H];
    double sq_e = sqrt(f->h0);
    for (size_t i = 0; i < f->nodes; ++i) {
        const double *q = &x[NS * i];
        double th = q[ITH], mu = q[IMU], ph = q[IPH], w = q[IW];
        double ct = cos(th), st = sin(th), cm = cos(mu), sm = sin(mu), cp = cos(ph), sp = sin(ph);
        double nh[3] = {ct * sm * sp - st * cp, st * sm * sp + ct * cp, cm * sp};
        double dth[3] = {-st * sm * sp - ct * cp, ct * sm * sp - st * cp, 0.0};
        double dmu[3] = {ct * cm * sp, st * cm * sp, -sm * sp};
        double dph[3] = {ct * sm * cp + st * sp, st * sm * cp - ct * sp, cm * cp};
        for (int side = 0; side < 2; ++side) {
            double sg = side == 0 ? 0.5 : -0.5;
            const double *d = side == 0 ? &f->dr[3 * i] : &f->dl[3 * i];
            for (int c = 0; c < 3; ++c) {
                int row = (int)f->rows++;
                f->res[row] = sq_e * (q[c] + sg * w * nh[c] - d[c]);
                if (jac) {
                    put(f, row, NS * i + (size_t)c, sq_e);
                    put(f, row, NS * i + ITH, sq_e * sg * w * dth[c]);
                    put(f, row, NS * i + IMU, sq_e * sg * w * dmu[c]);
                    put(f, row, NS * i + IPH, sq_e * sg * w * dph[c]);
                    put(f, row, NS * i + IW, sq_e * sg * nh[c]);
                }
            }
        }
        if (f->flat || f->camber_flat) {
            /* the flat road pins its elevation and angles; --camber flat only the roll */
            static const int flat_pins[5] = {IZ, IMU, IPH, IDMU, IDPH}, roll_pins[2] = {IPH, IDPH};
            const int *pinned = f->flat ? flat_pins : roll_pins;
            int count = f->flat ? 5 : 2;
            double sw = sqrt(W_PIN);
            for (int k = 0; k < count; ++k) {
                int row = (int)f->rows++;
                f->res[row] = sw * q[pinned[k]];
                if (jac) put(f, row, NS * i + (size_t)pinned[k], sw);
            }
        }
    }
    f->node_rows = f->rows;
    double swp = sqrt(W_POS), swa = sqrt(W_ANG);
    for (size_t i = 0; i < f->intervals; ++i) {
        size_t j = (i + 1) % f->nodes;
        const double *a = &x[NS * i], *b = &x[NS * j];
        int wrap = f->closed && j == 0;
        double ta[3] = {cos(a[ITH]) * cos(a[IMU]), sin(a[ITH]) * cos(a[IMU]), -sin(a[IMU])};
        double tb[3] = {cos(b[ITH]) * cos(b[IMU]), sin(b[ITH]) * cos(b[IMU]), -sin(b[IMU])};
        double dta_th[3] = {-sin(a[ITH]) * cos(a[IMU]), cos(a[ITH]) * cos(a[IMU]), 0.0};
        double dta_mu[3] = {-cos(a[ITH]) * sin(a[IMU]), -sin(a[ITH]) * sin(a[IMU]), -cos(a[IMU])};
        double dtb_th[3] = {-sin(b[ITH]) * cos(b[IMU]), cos(b[ITH]) * cos(b[IMU]), 0.0};
        double dtb_mu[3] = {-cos(b[ITH]) * sin(b[IMU]), -sin(b[ITH]) * sin(b[IMU]), -cos(b[IMU])};
        /* position defects */
        for (int c = 0; c < 3; ++c) {
            int row = (int)f->rows++;
            f->res[row] = swp * (b[c] - a[c] - 0.5 * h * (ta[c] + tb[c]));
            if (jac) {
                put(f, row, NS * j + (size_t)c, swp);
                put(f, row, NS * i + (size_t)c, -swp);
                put(f, row, NS * i + ITH, -swp * 0.5 * h * dta_th[c]);
                put(f, row, NS * i + IMU, -swp * 0.5 * h * dta_mu[c]);
                put(f, row, NS * j + ITH, -swp * 0.5 * h * dtb_th[c]);
                put(f, row, NS * j + IMU, -swp * 0.5 * h * dtb_mu[c]);
                put(f, row, H, -swp * 0.5 * (ta[c] + tb[c]));
            }
        }
        /* angle defects (theta wraps by 2 pi turns on the closing interval) */
        for (int k = 0; k < 3; ++k) {
            int row = (int)f->rows++;
            double add = (wrap && k == 0) ? RBL_TWO_PI * f->turns : 0.0;
            f->res[row] = swa * (b[ITH + k] + add - a[ITH + k] - 0.5 * h * (a[IDTH + k] + b[IDTH + k]));
            if (jac) {
                put(f, row, NS * j + ITH + (size_t)k, swa);
                put(f, row, NS * i + ITH + (size_t)k, -swa);
                put(f, row, NS * i + IDTH + (size_t)k, -swa * 0.5 * h);
                put(f, row, NS * j + IDTH + (size_t)k, -swa * 0.5 * h);
                put(f, row, H, -swa * 0.5 * (a[IDTH + k] + b[IDTH + k]));
            }
        }
        /* controls: u = (rate_j - rate_i)/h0, penalised with w h0 */
        double wk[4] = {0.5 * (f->w_theta[i] + f->w_theta[j]), f->w_mu, f->w_phi, f->w_width};
        for (int k = 0; k < 4; ++k) {
            int row = (int)f->rows++;
            size_t idx = k < 3 ? (size_t)(IDTH + k) : IW;
            double sw = sqrt(wk[k] * f->h0) / f->h0;
            f->res[row] = sw * (b[idx] - a[idx]);
            if (jac) {
                put(f, row, NS * j + idx, sw);
                put(f, row, NS * i + idx, -sw);
            }
        }
        if (f->mu_rate_max > 0.0 && !f->flat) {
            /* the vertical radius bound on the chord of mu: a one-sided penalty on |mu_j - mu_i| / h0 beyond
             * 1/R_min (zero inside), so that the spline through the nodes keeps it too */
            double rate = (b[IMU] - a[IMU]) / f->h0, excess = fabs(rate) - f->mu_rate_max;
            double sw = sqrt(W_BEND * f->h0), sg = rate > 0.0 ? 1.0 : -1.0;
            /* a C1 hinge (quadratic over the first delta of excess) keeps Gauss-Newton converging */
            double delta = 0.2 * f->mu_rate_max, r = 0.0, dr = 0.0;
            if (excess > delta) r = excess - 0.5 * delta, dr = 1.0;
            else if (excess > 0.0) r = 0.5 * excess * excess / delta, dr = excess / delta;
            int row = (int)f->rows++;
            f->res[row] = sw * r * sg;
            if (jac && excess > 0.0) {
                put(f, row, NS * j + IMU, sw * dr / f->h0);
                put(f, row, NS * i + IMU, -sw * dr / f->h0);
            }
        }
    }
    double cost = 0.0;
    for (size_t r = 0; r < f->rows; ++r) cost += f->res[r] * f->res[r];
    return cost;
}

static rbl_status solve_fit(fit *f, double *x, int max_it, int *iterations, rbl_error *err) {
    rbl_sparse_solver *solver = rbl_sparse_create();
    double *dx = malloc(f->unknowns * sizeof *dx), *xt = malloc(f->unknowns * sizeof *xt);
    if (!solver || !dx || !xt) {
        rbl_sparse_destroy(solver);
        free(dx);
        free(xt);
        return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    }
    double lambda = 1e-9;
    double cost = assemble(f, x, 1);
    rbl_status st = RBL_OK;
    int it = 0, same = 0;
    for (; it < max_it; ++it) {
        st = rbl_sparse_gauss_newton(solver, f->rows, f->unknowns, f->nnz, f->ri, f->ci, f->val, f->res, lambda, same,
                                     dx, NULL, err);
        same = 1;
        if (st) break;
        double step_max = 0.0;
        for (size_t k = 0; k < f->unknowns; ++k) {
            xt[k] = x[k] + dx[k];
            step_max = rbl_max(step_max, fabs(dx[k]));
        }
        double trial = assemble(f, xt, 0);
        if (trial < cost) {
            double rel = (cost - trial) / cost;
            memcpy(x, xt, f->unknowns * sizeof *x);
            cost = assemble(f, x, 1);
            lambda = rbl_max(lambda / 4.0, 1e-12);
            if (rel < 1e-10 || step_max < 1e-9) {
                ++it;
                break;
            }
        } else {
            lambda *= 10.0;
            assemble(f, x, 1);
            if (lambda > 1e8) break;
        }
    }
    *iterations += it;
    rbl_sparse_destroy(solver);
    free(dx);
    free(xt);
    return st;
}

/* Node edge errors of x against the data: max(|R - R0|, |L - L0|). */
static void edge_errors(const fit *f, const double *x, double *e) {
    for (size_t i = 0; i < f->nodes; ++i) {
        const double *q = &x[NS * i];
        double ct = cos(q[ITH]), st = sin(q[ITH]), cm = cos(q[IMU]), sm = sin(q[IMU]), cp = cos(q[IPH]), sp = sin(q[IPH]);
        double nh[3] = {ct * sm * sp - st * cp, st * sm * sp + ct * cp, cm * sp};
        double er = 0.0, el = 0.0;
        for (int c = 0; c < 3; ++c) {
            er += rbl_sq(q[c] + 0.5 * q[IW] * nh[c] - f->dr[3 * i + c]);
            el += rbl_sq(q[c] - 0.5 * q[IW] * nh[c] - f->dl[3 * i + c]);
        }
        e[i] = sqrt(rbl_max(er, el));
    }
}

/* Node edge errors across the road in plan: the edge misfit along the horizontal normal (-sin theta,
 * cos theta), what a too-stiff heading misses in a tight corner. Neither elevation misfit (a noisy DEM)
 * nor the along-track shift of a re-parameterised point may lower w_theta, or they feed noise into the
 * horizontal curvature. */
static void plan_errors(const fit *f, const double *x, double *e) {
    for (size_t i = 0; i < f->nodes; ++i) {
        const double *q = &x[NS * i];
        double ct = cos(q[ITH]), st = sin(q[ITH]), sm = sin(q[IMU]), cp = cos(q[IPH]), sp = sin(q[IPH]);
        double nh[2] = {ct * sm * sp - st * cp, st * sm * sp + ct * cp}, nn[2] = {-st, ct};
        double er = 0.0, el = 0.0;
        for (int c = 0; c < 2; ++c) {
            er += (q[c] + 0.5 * q[IW] * nh[c] - f->dr[3 * i + c]) * nn[c];
            el += (q[c] - 0.5 * q[IW] * nh[c] - f->dl[3 * i + c]) * nn[c];
        }
        e[i] = rbl_max(fabs(er), fabs(el));
    }
}

/* Data at the nodes s_i = i h from the pairs. */
static void sample_data(fit *f, const pairs *p, double h) {
    for (size_t i = 0; i < f->nodes; ++i) {
        double s = (double)i * h;
        interp_pairs(p, f->closed, s, p->right, &f->dr[3 * i]);
        interp_pairs(p, f->closed, s, p->left, &f->dl[3 * i]);
    }
}

/* Angle k (0 theta, 1 mu, 2 phi) at an unwrapped node index of a closed track. */
static double angle_at(const fit *f, const double *x, long idx, int k) {
    long n = (long)f->nodes;
    long laps = idx >= 0 ? idx / n : -((-idx + n - 1) / n);
    long i = idx - laps * n;
    double v = x[NS * (size_t)i + ITH + (size_t)k];
    if (k == 0) v += RBL_TWO_PI * f->turns * (double)laps;
    return v;
}

/* Initial guess from the data at the nodes (§1.5). */
static void initial_guess(fit *f, double *x, double h) {
    size_t n = f->nodes;
    for (size_t i = 0; i < n; ++i) {
        double *q = &x[NS * i];
        for (int c = 0; c < 3; ++c) q[c] = 0.5 * (f->dr[3 * i + c] + f->dl[3 * i + c]);
        q[IW] = dist3(&f->dr[3 * i], &f->dl[3 * i]);
    }
    for (size_t i = 0; i < n; ++i) {
        size_t ip = f->closed ? (i + 1) % n : (i + 1 < n ? i + 1 : i);
        size_t im = f->closed ? (i + n - 1) % n : (i > 0 ? i - 1 : i);
        double t[3], d[3];
        double tn = 0.0;
        for (int c = 0; c < 3; ++c) {
            t[c] = x[NS * ip + c] - x[NS * im + c];
            tn += t[c] * t[c];
        }
        tn = sqrt(tn);
        for (int c = 0; c < 3; ++c) t[c] /= tn;
        for (int c = 0; c < 3; ++c) d[c] = f->dr[3 * i + c] - f->dl[3 * i + c];
        double dt = d[0] * t[0] + d[1] * t[1] + d[2] * t[2];
        double nn = 0.0;
        for (int c = 0; c < 3; ++c) {
            d[c] -= dt * t[c];
            nn += d[c] * d[c];
        }
        nn = sqrt(nn);
        for (int c = 0; c < 3; ++c) d[c] /= nn;
        double m[3] = {t[1] * d[2] - t[2] * d[1], t[2] * d[0] - t[0] * d[2], t[0] * d[1] - t[1] * d[0]};
        double *q = &x[NS * i];
        q[ITH] = atan2(t[1], t[0]);
        q[IMU] = -asin(rbl_clamp(t[2], -1.0, 1.0));
        q[IPH] = atan2(d[2], m[2]);
        if (f->flat) q[IMU] = q[IPH] = 0.0;
        if (i > 0) {
            double dd = q[ITH] - x[NS * (i - 1) + ITH];
            q[ITH] -= RBL_TWO_PI * round(dd / RBL_TWO_PI);
        }
    }
    if (f->closed) {
        double dth = x[NS * (n - 1) + ITH] - x[ITH];
        f->turns = (int)lround(dth / RBL_TWO_PI);
    }
    /* rates by central differences (theta continued by 2 pi turns across the closing interval) */
    for (size_t i = 0; i < n; ++i) {
        long ip = (long)i + 1, im = (long)i - 1;
        if (!f->closed) {
            if (ip >= (long)n) ip = (long)n - 1;
            if (im < 0) im = 0;
        }
        double span = (double)(ip - im) * h;
        for (int k = 0; k < 3; ++k) {
            double a = angle_at(f, x, ip, k), b = angle_at(f, x, im, k);
            x[NS * i + IDTH + (size_t)k] = span > 0.0 ? (a - b) / span : 0.0;
        }
    }
    x[f->unknowns - 1] = h;
}

/* Re-parameterise the data: project each data midpoint onto the fitted spine, so that the data's s
 * follows the smooth spine rather than the noisy midpoint polyline. */
static void reproject(const fit *f, const double *x, pairs *p) {
    long n = (long)f->nodes;
    double h = x[f->unknowns - 1];
    double L = f->closed ? (double)n * h : (double)(n - 1) * h;
    long nseg = f->closed ? n : n - 1;
    long cur = 0; /* unwrapped segment index */
    double prev = -INFINITY;
    for (size_t k = 0; k < p->count; ++k) {
        double c[3];
        for (int j = 0; j < 3; ++j) c[j] = 0.5 * (p->right[3 * k + j] + p->left[3 * k + j]);
        long lo = k == 0 ? 0 : cur - 6, hi = k == 0 ? nseg - 1 : cur + 6;
        double best = INFINITY, bs = prev;
        long bi = cur;
        for (long ii = lo; ii <= hi; ++ii) {
            long i = ii;
            if (f->closed)
                i = ((ii % n) + n) % n;
            else if (i < 0 || i >= nseg)
                continue;
            size_t a = (size_t)i, b = (size_t)((i + 1) % n);
            const double *pa = &x[NS * a], *pb = &x[NS * b];
            double ab[3] = {pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]};
            double l2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
            double t = l2 > 0 ? ((c[0] - pa[0]) * ab[0] + (c[1] - pa[1]) * ab[1] + (c[2] - pa[2]) * ab[2]) / l2 : 0.0;
            t = rbl_clamp(t, 0.0, 1.0);
            double d = rbl_sq(c[0] - pa[0] - t * ab[0]) + rbl_sq(c[1] - pa[1] - t * ab[1]) +
                       rbl_sq(c[2] - pa[2] - t * ab[2]);
            if (d < best) {
                best = d;
                bi = ii;
                bs = ((double)ii + t) * h;
            }
        }
        if (k == 0 && f->closed && bs > 0.5 * L) {
            /* the first point projects just before the start line */
            bs -= L;
            bi -= n;
        }
        cur = bi;
        if (k > 0 && bs <= prev) bs = prev + 1e-6;
        p->s[k] = bs;
        prev = bs;
    }
    p->length = L;
    /* the unwrapped s must span less than one lap */
    if (f->closed) {
        double lim = p->s[0] + L;
        for (size_t k = p->count; k-- > 1;) {
            if (p->s[k] >= lim - 1e-6 * (double)(p->count - k)) p->s[k] = lim - 1e-6 * (double)(p->count - k);
            else break;
        }
    }
}

/* The half-widths of the fitted nodes re-measured to the data's own edges (options.keep_edges): at each node
 * the crossing of its normal plane with each edge polyline (the one nearest the spine, searched along the
 * edge from the previous node's crossing), measured along the node's right normal. The spine stays the
 * smooth fitted one; the edges are the data's, so margins taken from them are the data's margins (a peer's
 * track given as a rough centreline and widths). A node whose normal misses an edge, or a spine off the
 * road, is an RBL_ERR_GEOMETRY. */
static rbl_status keep_data_edges(const rbl_edges *e, rbl_ribbon_node *nodes, size_t count, int closed,
                                  rbl_error *err) {
    long cur_r = 0, cur_l = 0;
    for (size_t i = 0; i < count; ++i) {
        rbl_ribbon_node *nd = &nodes[i];
        double ct = cos(nd->theta), st = sin(nd->theta), cm = cos(nd->mu), sm = sin(nd->mu);
        double cp = cos(nd->phi), sp = sin(nd->phi);
        double t[3] = {ct * cm, st * cm, -sm};
        double nr[3] = {ct * sm * sp - st * cp, st * sm * sp + ct * cp, cm * sp};
        double qr[3], ql[3];
        int okr = plane_crossing(e->right, e->right_count, closed, nd->pos, t, &cur_r, i == 0, qr);
        int okl = plane_crossing(e->left, e->left_count, closed, nd->pos, t, &cur_l, i == 0, ql);
        if (!okr || !okl)
            return rbl_error_set(err, RBL_ERR_GEOMETRY, e->source, -1, "the spine's normal crossing both edges",
                                 "the normal at s = %.1f m misses the %s edge", nd->s, okr ? "left" : "right");
        double wr = 0.0, wl = 0.0;
        for (int k = 0; k < 3; ++k) {
            wr += (qr[k] - nd->pos[k]) * nr[k];
            wl -= (ql[k] - nd->pos[k]) * nr[k];
        }
        if (!(wr > 0.0 && wl > 0.0))
            return rbl_error_set(err, RBL_ERR_GEOMETRY, e->source, -1, "a fitted spine between the edges",
                                 "at s = %.1f m the spine is %.2f m outside the %s edge", nd->s,
                                 -rbl_min(wr, wl), wr <= 0.0 ? "right" : "left");
        nd->w_right = wr;
        nd->w_left = wl;
    }
    return RBL_OK;
}

rbl_status rbl_road_build(const rbl_edges *edges, const rbl_road_build_options *opt_in, rbl_road **out,
                          rbl_road_build_report *rep, rbl_error *err) {
    *out = NULL;
    double t0 = rbl_seconds();
    rbl_road_build_options o = opt_in ? *opt_in : rbl_road_build_options_default();
    rbl_road_build_report local;
    if (!rep) rep = &local;
    memset(rep, 0, sizeof *rep);
    rep->options = o;
    if (!(o.step > 0.05 && o.step <= 50.0))
        return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "0.05 < step <= 50 m", "step = %g", o.step);
    rbl_edges e = *edges;
    double *rz = NULL, *lz = NULL;
    if (o.flat) {
        /* the flat road of §1.6: drop the elevation */
        rz = malloc(3 * e.right_count * sizeof *rz);
        lz = malloc(3 * e.left_count * sizeof *lz);
        if (!rz || !lz) {
            free(rz);
            free(lz);
            return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
        }
        memcpy(rz, e.right, 3 * e.right_count * sizeof *rz);
        memcpy(lz, e.left, 3 * e.left_count * sizeof *lz);
        for (size_t i = 0; i < e.right_count; ++i) rz[3 * i + 2] = 0.0;
        for (size_t i = 0; i < e.left_count; ++i) lz[3 * i + 2] = 0.0;
        e.right = rz;
        e.left = lz;
        e.has_z = 0;
    }
    pairs p;
    rbl_status st = preprocess(&e, edges, &o, &p, rep, err);
    if (st) {
        free(rz);
        free(lz);
        return st;
    }
    rep->preprocess_length = p.length;

    fit f;
    memset(&f, 0, sizeof f);
    f.closed = !o.open;
    f.flat = o.flat;
    size_t N = (size_t)lround(p.length / o.step);
    if (N < 8) N = 8;
    f.nodes = f.closed ? N : N + 1;
    f.intervals = f.closed ? N : N;
    f.h0 = p.length / (double)N;
    f.unknowns = NS * f.nodes + 1;
    f.w_mu = o.w_mu;
    f.w_phi = o.w_phi;
    f.w_width = o.w_width;
    f.camber_flat = o.camber_flat;
    f.mu_rate_max = o.min_vertical_radius > 0.0 ? 1.0 / o.min_vertical_radius : 0.0;
    f.cap_rows = f.nodes * 11 + f.intervals * 11 + 8;
    f.cap_nnz = f.nodes * 40 + f.intervals * 48 + 8;
    f.dr = malloc(3 * f.nodes * sizeof(double));
    f.dl = malloc(3 * f.nodes * sizeof(double));
    f.w_theta = malloc(f.nodes * sizeof(double));
    f.ri = malloc(f.cap_nnz * sizeof(int));
    f.ci = malloc(f.cap_nnz * sizeof(int));
    f.val = malloc(f.cap_nnz * sizeof(double));
    f.res = malloc(f.cap_rows * sizeof(double));
    double *x = malloc(f.unknowns * sizeof *x);
    double *e_node = malloc(f.nodes * sizeof *e_node);
    rbl_ribbon_node *nodes = malloc(f.nodes * sizeof *nodes);
    if (!f.dr || !f.dl || !f.w_theta || !f.ri || !f.ci || !f.val || !f.res || !x || !e_node || !nodes) {
        st = rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
        goto cleanup;
    }
    for (size_t i = 0; i < f.nodes; ++i) f.w_theta[i] = o.w_theta;

    /* pass 1: uniform weights, data parameterised by the midpoint polyline */
    sample_data(&f, &p, f.h0);
    initial_guess(&f, x, f.h0);
    st = solve_fit(&f, x, o.max_iterations, &rep->iterations, err);
    if (st) goto cleanup;
    rep->passes = 1;

    /* pass 2: data re-parameterised along the fitted spine; w_theta lowered where the fit misses */
    reproject(&f, x, &p);
    sample_data(&f, &p, x[f.unknowns - 1]);
    if (o.auto_weights) {
        plan_errors(&f, x, e_node);
        size_t n = f.nodes;
        long reach = (long)ceil(25.0 / f.h0);
        for (size_t i = 0; i < n; ++i) f.w_theta[i] = o.w_theta;
        for (size_t i = 0; i < n; ++i) {
            /* only in corners of the plan (|theta'| > 1/250 m, as the corner report counts them) */
            if (e_node[i] <= o.corner_tol || fabs(x[NS * i + IDTH]) <= 1.0 / 250.0) continue;
            for (long d = -reach; d <= reach; ++d) {
                long j = (long)i + d;
                if (f.closed) j = ((j % (long)n) + (long)n) % (long)n;
                else if (j < 0 || j >= (long)n) continue;
                /* log-linear taper over the outer half of the reach */
                double a = fabs((double)d) / (double)reach;
                double frac = a < 0.5 ? 0.0 : (a - 0.5) / 0.5;
                double w = exp(log(o.w_theta_low) + frac * (log(o.w_theta) - log(o.w_theta_low)));
                if (w < f.w_theta[j]) f.w_theta[j] = w;
            }
        }
        for (size_t i = 0; i < n; ++i) rep->lowered_nodes += f.w_theta[i] < o.w_theta;
    }
    st = solve_fit(&f, x, o.max_iterations, &rep->iterations, err);
    if (st) goto cleanup;
    ++rep->passes;

    /* results */
    {
        double h = x[f.unknowns - 1];
        rep->step = h;
        rep->node_count = f.nodes;
        rep->length = f.closed ? (double)N * h : (double)N * h;
        edge_errors(&f, x, e_node);
        double sum = 0.0;
        for (size_t i = 0; i < f.nodes; ++i) {
            sum += e_node[i] * e_node[i];
            if (e_node[i] > rep->max_error) {
                rep->max_error = e_node[i];
                rep->s_max_error = (double)i * h;
            }
        }
        rep->rms_error = sqrt(sum / (double)f.nodes);
        assemble(&f, x, 0);
        /* largest defect: scan the defect rows (after the node rows) */
        double md = 0.0;
        size_t stride = 10 + (f.mu_rate_max > 0.0 && !f.flat);
        for (size_t i = 0; i < f.intervals; ++i) {
            size_t base = f.node_rows + i * stride;
            for (int k = 0; k < 3; ++k) md = rbl_max(md, fabs(f.res[base + (size_t)k]) / sqrt(W_POS));
            for (int k = 3; k < 6; ++k) md = rbl_max(md, fabs(f.res[base + (size_t)k]) / sqrt(W_ANG));
        }
        rep->max_defect = md;
        for (size_t i = 0; i < f.nodes; ++i) {
            const double *q = &x[NS * i];
            rbl_ribbon_node *nd = &nodes[i];
            nd->s = (double)i * h;
            nd->pos[0] = q[IX];
            nd->pos[1] = q[IY];
            nd->pos[2] = q[IZ];
            nd->theta = q[ITH];
            nd->mu = q[IMU];
            nd->phi = q[IPH];
            nd->w_right = nd->w_left = 0.5 * q[IW];
        }
        /* corners: |theta'| above 1/250 m, merged across 20 m gaps, with their edge errors */
        size_t n = f.nodes;
        int in = 0;
        size_t start = 0;
        for (size_t i = 0; i <= n && rep->corner_count < RBL_MAX_CORNERS; ++i) {
            int c = i < n && fabs(x[NS * i + IDTH]) > 1.0 / 250.0;
            if (c && !in) {
                in = 1;
                start = i;
            } else if (!c && in) {
                /* look ahead for a short gap */
                size_t gap = (size_t)ceil(20.0 / h), j = i;
                while (j < n && j < i + gap && fabs(x[NS * j + IDTH]) <= 1.0 / 250.0) ++j;
                if (j < n && j < i + gap) {
                    i = j;
                    continue;
                }
                in = 0;
                if ((double)(i - start) * h < 10.0) continue;
                rbl_corner_report *cr = &rep->corners[rep->corner_count++];
                cr->s_start = (double)start * h;
                cr->s_end = (double)(i - 1) * h;
                double ss = 0.0, peak = 0.0, wmin = INFINITY;
                cr->max_error = 0.0;
                for (size_t k = start; k < i; ++k) {
                    ss += e_node[k] * e_node[k];
                    cr->max_error = rbl_max(cr->max_error, e_node[k]);
                    if (fabs(x[NS * k + IDTH]) > fabs(peak)) peak = x[NS * k + IDTH];
                    wmin = rbl_min(wmin, f.w_theta[k]);
                }
                cr->rms_error = sqrt(ss / (double)(i - start));
                cr->omega_z_peak = peak;
                cr->w_theta = wmin;
            }
        }
        if (o.keep_edges) st = keep_data_edges(&e, nodes, f.nodes, f.closed, err);
        if (!st) st = rbl_road_create(nodes, f.nodes, f.closed, rep->length, out, err);
        if (!st) rbl_road_set_georef(*out, &edges->geo);
        /* a crossing the data or the user accepted is recorded, so that the written ribbon reads back */
        double sa, sb, sep;
        if (!st && rep->crossings && rbl_road_find_crossing(*out, RBL_ROAD_BRIDGE_CLEARANCE, &sa, &sb, &sep))
            rbl_road_set_crossing_allowed(*out, 1);
    }
cleanup:
    rep->seconds = rbl_seconds() - t0;
    free(rz);
    free(lz);
    pairs_free(&p);
    free(f.dr);
    free(f.dl);
    free(f.w_theta);
    free(f.ri);
    free(f.ci);
    free(f.val);
    free(f.res);
    free(x);
    free(e_node);
    free(nodes);
    return st;
}
