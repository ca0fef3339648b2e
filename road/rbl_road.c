/* The ribbon as C2 cubic splines of position, angles and half-widths; frame and curvatures (§1.1-1.4). */
#include "rbl_road.h"

#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_math.h"
#include "rbl_road_internal.h"
#include "rbl_spline.h"

enum { SP_X, SP_Y, SP_Z, SP_THETA, SP_MU, SP_PHI, SP_WR, SP_WL, SP_COUNT };

/* Design: the nodes are kept as given, and every quantity the later stages need is a spline through them.
 * On a closed road theta is splined without its per-lap ramp 2 pi turns s / L, so all splines are
 * periodic; derivatives come analytically from the splines, curvatures from §1.2. */
struct rbl_road {
    size_t count;
    int closed;
    int turns;
    double length;
    double theta_ramp; /* 2 pi turns / L */
    rbl_ribbon_node *nodes;
    rbl_spline sp[SP_COUNT];
    rbl_georef geo;
    rbl_road_seam seam;
    int crossing_allowed;
};

void rbl_enu_to_ned(const double enu[3], double ned[3]) {
    double x = enu[0], y = enu[1], z = enu[2];
    ned[0] = y;
    ned[1] = x;
    ned[2] = -z;
}

void rbl_ned_to_enu(const double ned[3], double enu[3]) {
    double X = ned[0], Y = ned[1], Z = ned[2];
    enu[0] = Y;
    enu[1] = X;
    enu[2] = -Z;
}

void rbl_road_destroy(rbl_road *road) {
    if (!road) return;
    for (int k = 0; k < SP_COUNT; ++k) rbl_spline_destroy(&road->sp[k]);
    free(road->nodes);
    free(road);
}

rbl_status rbl_road_create(const rbl_ribbon_node *nodes, size_t count, int closed, double length, rbl_road **out,
                           rbl_error *err) {
    *out = NULL;
    if (count < 4) return rbl_error_set(err, RBL_ERR_GEOMETRY, NULL, -1, "at least 4 stations", "road has %zu", count);
    for (size_t i = 0; i < count; ++i) {
        const rbl_ribbon_node *q = &nodes[i];
        double vals[] = {q->s, q->pos[0], q->pos[1], q->pos[2], q->theta, q->mu, q->phi, q->w_right, q->w_left};
        for (size_t k = 0; k < sizeof vals / sizeof vals[0]; ++k)
            if (!isfinite(vals[k]))
                return rbl_error_set(err, RBL_ERR_VALUE, NULL, (long)i, "finite values", "station %zu has a NaN", i);
        if (i > 0 && !(q->s > nodes[i - 1].s))
            return rbl_error_set(err, RBL_ERR_VALUE, NULL, -1, "strictly increasing s",
                                 "s[%zu] = %g after %g", i, q->s, nodes[i - 1].s);
        if (q->w_right < 0.0 || q->w_left < 0.0 || q->w_right + q->w_left <= 0.0)
            return rbl_error_set(err, RBL_ERR_GEOMETRY, NULL, -1, "positive half-widths",
                                 "station %zu (s = %.1f m): w_right = %g, w_left = %g", i, q->s, q->w_right, q->w_left);
    }
    if (closed && !(length > nodes[count - 1].s - nodes[0].s))
        return rbl_error_set(err, RBL_ERR_VALUE, NULL, -1, "a lap length beyond the last station",
                             "length = %g", length);
    rbl_road *r = calloc(1, sizeof *r);
    if (!r) return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    r->count = count;
    r->closed = closed;
    r->nodes = malloc(count * sizeof *r->nodes);
    double *s = malloc(count * sizeof *s), *v = malloc(count * sizeof *v);
    if (!r->nodes || !s || !v) {
        free(s);
        free(v);
        rbl_road_destroy(r);
        return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    }
    memcpy(r->nodes, nodes, count * sizeof *nodes);
    /* shift s so that the first station is at 0 */
    double s0 = nodes[0].s;
    for (size_t i = 0; i < count; ++i) {
        r->nodes[i].s -= s0;
        s[i] = r->nodes[i].s;
    }
    r->length = closed ? length : s[count - 1];
    if (closed) {
        double dtheta = nodes[count - 1].theta - nodes[0].theta;
        r->turns = (int)lround(dtheta / RBL_TWO_PI);
        r->theta_ramp = RBL_TWO_PI * r->turns / r->length;
    }
    rbl_spline_kind kind = closed ? RBL_SPLINE_PERIODIC : RBL_SPLINE_NATURAL;
    rbl_status st = RBL_OK;
    for (int k = 0; k < SP_COUNT && !st; ++k) {
        for (size_t i = 0; i < count; ++i) {
            const rbl_ribbon_node *q = &r->nodes[i];
            switch (k) {
            case SP_X: v[i] = q->pos[0]; break;
            case SP_Y: v[i] = q->pos[1]; break;
            case SP_Z: v[i] = q->pos[2]; break;
            case SP_THETA: v[i] = q->theta - r->theta_ramp * q->s; break;
            case SP_MU: v[i] = q->mu; break;
            case SP_PHI: v[i] = q->phi; break;
            case SP_WR: v[i] = q->w_right; break;
            default: v[i] = q->w_left; break;
            }
        }
        st = rbl_spline_create(&r->sp[k], kind, s, v, count, 0.0, 0.0, r->length, err);
    }
    free(s);
    free(v);
    if (st) {
        rbl_road_destroy(r);
        return st;
    }
    *out = r;
    return RBL_OK;
}

int rbl_road_closed(const rbl_road *road) { return road->closed; }
double rbl_road_length(const rbl_road *road) { return road->length; }
size_t rbl_road_node_count(const rbl_road *road) { return road->count; }
const rbl_ribbon_node *rbl_road_nodes(const rbl_road *road) { return road->nodes; }
int rbl_road_turns(const rbl_road *road) { return road->turns; }
const rbl_georef *rbl_road_georef(const rbl_road *road) { return &road->geo; }
void rbl_road_set_georef(rbl_road *road, const rbl_georef *geo) { road->geo = *geo; }
const rbl_road_seam *rbl_road_seam_report(const rbl_road *road) { return &road->seam; }
void rbl_road_set_seam_report(rbl_road *road, const rbl_road_seam *seam) { road->seam = *seam; }
int rbl_road_crossing_allowed(const rbl_road *road) { return road->crossing_allowed; }
void rbl_road_set_crossing_allowed(rbl_road *road, int allowed) { road->crossing_allowed = allowed != 0; }

/* Plan intersection of the open segments a-b and c-d: 1 and the parameters along each, else 0. */
static int plan_cross(const double *a, const double *b, const double *c, const double *d, double *ta, double *tc) {
    double r0 = b[0] - a[0], r1 = b[1] - a[1], s0 = d[0] - c[0], s1 = d[1] - c[1];
    double den = r0 * s1 - r1 * s0;
    if (fabs(den) < 1e-12) return 0;
    double q0 = c[0] - a[0], q1 = c[1] - a[1];
    double t = (q0 * s1 - q1 * s0) / den, u = (q0 * r1 - q1 * r0) / den;
    /* half-open [0, 1) with a round-off margin: a crossing exactly at a node is found once */
    if (!(t >= -1e-9 && t < 1.0 - 1e-9 && u >= -1e-9 && u < 1.0 - 1e-9)) return 0;
    *ta = t;
    *tc = u;
    return 1;
}

/* Design: the spine's node polyline in chunks of 16 segments with plan bounding boxes, so that only chunk
 * pairs whose boxes overlap are tested segment by segment (a few ms on a 6 km ribbon at 2 m). Segments
 * less than 20 m of s apart never count: a spine cannot cross itself that soon. */
int rbl_road_find_crossing(const rbl_road *road, double clearance, double *s_a, double *s_b, double *sep) {
    const rbl_ribbon_node *nd = road->nodes;
    size_t n = road->count, nseg = road->closed ? n : n - 1;
    enum { CHUNK = 16 };
    size_t nchunk = (nseg + CHUNK - 1) / CHUNK;
    double *box = malloc(4 * nchunk * sizeof *box);
    if (!box) return 0;
    for (size_t c = 0; c < nchunk; ++c) {
        double *b = &box[4 * c];
        b[0] = b[2] = INFINITY;
        b[1] = b[3] = -INFINITY;
        for (size_t i = c * CHUNK; i < nseg && i < (c + 1) * CHUNK; ++i)
            for (size_t e = 0; e < 2; ++e) {
                const double *p = nd[(i + e) % n].pos;
                b[0] = rbl_min(b[0], p[0]);
                b[1] = rbl_max(b[1], p[0]);
                b[2] = rbl_min(b[2], p[1]);
                b[3] = rbl_max(b[3], p[1]);
            }
    }
    int found = 0;
    for (size_t ca = 0; ca < nchunk && !found; ++ca)
        for (size_t cb = ca; cb < nchunk && !found; ++cb) {
            const double *A = &box[4 * ca], *B = &box[4 * cb];
            if (A[1] < B[0] || B[1] < A[0] || A[3] < B[2] || B[3] < A[2]) continue;
            for (size_t i = ca * CHUNK; i < nseg && i < (ca + 1) * CHUNK && !found; ++i)
                for (size_t j = cb * CHUNK; j < nseg && j < (cb + 1) * CHUNK && !found; ++j) {
                    if (j <= i) continue;
                    double ds = nd[j].s - nd[i].s;
                    if (road->closed) ds = rbl_min(ds, road->length - ds);
                    if (ds < 20.0) continue;
                    const double *a = nd[i].pos, *b = nd[(i + 1) % n].pos, *c = nd[j].pos, *d = nd[(j + 1) % n].pos;
                    double ta, tc;
                    if (!plan_cross(a, b, c, d, &ta, &tc)) continue;
                    double za = a[2] + ta * (b[2] - a[2]), zc = c[2] + tc * (d[2] - c[2]);
                    if (fabs(za - zc) >= clearance) continue;
                    double sb_end = (i + 1 < n) ? nd[i + 1].s : road->length, sd_end = (j + 1 < n) ? nd[j + 1].s : road->length;
                    *s_a = nd[i].s + ta * (sb_end - nd[i].s);
                    *s_b = nd[j].s + tc * (sd_end - nd[j].s);
                    *sep = fabs(za - zc);
                    found = 1;
                }
        }
    free(box);
    return found;
}

/* Frame columns of R = Rz(theta) Ry(mu) Rx(phi) (§1.1); curvatures (§1.2):
 *   Omega_x = phi' - theta' s_mu,  Omega_y = mu' c_phi + theta' c_mu s_phi,  Omega_z = theta' c_mu c_phi - mu' s_phi
 * and their s-derivatives by the product rule. */
void rbl_road_eval(const rbl_road *road, double s, rbl_road_point *o, size_t *hint) {
    assert(road && o);
    if (road->closed) {
        s = fmod(s, road->length);
        if (s < 0) s += road->length;
    } else {
        s = rbl_clamp(s, 0.0, road->length);
    }
    double f[SP_COUNT][3];
    size_t h = hint ? *hint : 0;
    for (int k = 0; k < SP_COUNT; ++k) {
        size_t hk = h;
        rbl_spline_eval(&road->sp[k], s, 2, f[k], &hk);
        if (k == SP_COUNT - 1 && hint) *hint = hk;
    }
    o->s = s;
    o->pos[0] = f[SP_X][0];
    o->pos[1] = f[SP_Y][0];
    o->pos[2] = f[SP_Z][0];
    double th = f[SP_THETA][0] + road->theta_ramp * s, dth = f[SP_THETA][1] + road->theta_ramp, ddth = f[SP_THETA][2];
    double mu = f[SP_MU][0], dmu = f[SP_MU][1], ddmu = f[SP_MU][2];
    double ph = f[SP_PHI][0], dph = f[SP_PHI][1], ddph = f[SP_PHI][2];
    o->theta = th;
    o->mu = mu;
    o->phi = ph;
    o->dtheta = dth;
    o->dmu = dmu;
    o->dphi = dph;
    o->ddtheta = ddth;
    o->ddmu = ddmu;
    o->ddphi = ddph;
    double ct = cos(th), st = sin(th), cm = cos(mu), sm = sin(mu), cp = cos(ph), sp = sin(ph);
    o->t[0] = ct * cm;
    o->t[1] = st * cm;
    o->t[2] = -sm;
    o->n[0] = ct * sm * sp - st * cp;
    o->n[1] = st * sm * sp + ct * cp;
    o->n[2] = cm * sp;
    o->m[0] = ct * sm * cp + st * sp;
    o->m[1] = st * sm * cp - ct * sp;
    o->m[2] = cm * cp;
    o->omega[0] = dph - dth * sm;
    o->omega[1] = dmu * cp + dth * cm * sp;
    o->omega[2] = dth * cm * cp - dmu * sp;
    o->domega[0] = ddph - ddth * sm - dth * cm * dmu;
    o->domega[1] = ddmu * cp - dmu * sp * dph + ddth * cm * sp - dth * sm * dmu * sp + dth * cm * cp * dph;
    o->domega[2] = ddth * cm * cp - dth * sm * dmu * cp - dth * cm * sp * dph - ddmu * sp - dmu * cp * dph;
    o->w_right = f[SP_WR][0];
    o->w_left = f[SP_WL][0];
    o->dw_right = f[SP_WR][1];
    o->dw_left = f[SP_WL][1];
}

void rbl_road_point_at(const rbl_road *road, double s, double n, double out[3]) {
    rbl_road_point p;
    rbl_road_eval(road, s, &p, NULL);
    for (int k = 0; k < 3; ++k) out[k] = p.pos[k] + n * p.n[k];
}

void rbl_road_project(const rbl_road *road, const double p[3], double *s_out, double *n_out, double *height) {
    /* coarse: nearest node; fine: Newton on (P - p(s)) . t = 0 */
    size_t best = 0;
    double bd = INFINITY;
    for (size_t i = 0; i < road->count; ++i) {
        const double *q = road->nodes[i].pos;
        double d = rbl_sq(p[0] - q[0]) + rbl_sq(p[1] - q[1]) + rbl_sq(p[2] - q[2]);
        if (d < bd) {
            bd = d;
            best = i;
        }
    }
    double s = road->nodes[best].s;
    rbl_road_point e;
    for (int it = 0; it < 20; ++it) {
        rbl_road_eval(road, s, &e, NULL);
        double d[3] = {p[0] - e.pos[0], p[1] - e.pos[1], p[2] - e.pos[2]};
        double g = d[0] * e.t[0] + d[1] * e.t[1] + d[2] * e.t[2];
        /* d/ds of (P - p).t = -1 + (P - p).t' with t' = Omega_z n - Omega_y m */
        double dn = d[0] * e.n[0] + d[1] * e.n[1] + d[2] * e.n[2];
        double dm = d[0] * e.m[0] + d[1] * e.m[1] + d[2] * e.m[2];
        double jac = -1.0 + e.omega[2] * dn - e.omega[1] * dm;
        if (fabs(jac) < 0.1) jac = jac < 0 ? -0.1 : 0.1;
        double step = -g / jac;
        step = rbl_clamp(step, -5.0, 5.0);
        s += step;
        if (!road->closed) s = rbl_clamp(s, 0.0, road->length);
        if (fabs(step) < 1e-9) break;
    }
    rbl_road_eval(road, s, &e, NULL);
    double d[3] = {p[0] - e.pos[0], p[1] - e.pos[1], p[2] - e.pos[2]};
    *s_out = e.s;
    *n_out = d[0] * e.n[0] + d[1] * e.n[1] + d[2] * e.n[2];
    if (height) *height = d[0] * e.m[0] + d[1] * e.m[1] + d[2] * e.m[2];
}

void rbl_road_statistics(const rbl_road *road, double step, rbl_road_stats *st) {
    memset(st, 0, sizeof *st);
    if (step <= 0.0) step = 1.0;
    size_t n = (size_t)ceil(road->length / step);
    if (n < 2) n = 2;
    double ds = road->length / (double)n;
    st->length = road->length;
    st->z_min = st->mu_min = st->phi_min = st->width_min = st->omega_y_min = INFINITY;
    st->z_max = st->mu_max = st->phi_max = st->width_max = st->omega_y_max = -INFINITY;
    rbl_road_point p, first, prev;
    size_t hint = 0;
    size_t count = road->closed ? n : n + 1;
    for (size_t i = 0; i < count; ++i) {
        double s = (double)i * ds;
        rbl_road_eval(road, s, &p, &hint);
        double z = -p.pos[2];
        double w = p.w_left + p.w_right;
        if (z < st->z_min) { st->z_min = z; st->s_z_min = s; }
        if (z > st->z_max) { st->z_max = z; st->s_z_max = s; }
        if (p.mu < st->mu_min) { st->mu_min = p.mu; st->s_mu_min = s; }
        if (p.mu > st->mu_max) { st->mu_max = p.mu; st->s_mu_max = s; }
        if (p.phi < st->phi_min) { st->phi_min = p.phi; st->s_phi_min = s; }
        if (p.phi > st->phi_max) { st->phi_max = p.phi; st->s_phi_max = s; }
        if (w < st->width_min) { st->width_min = w; st->s_width_min = s; }
        if (w > st->width_max) { st->width_max = w; st->s_width_max = s; }
        if (fabs(p.omega[2]) > st->omega_z_max_abs) st->omega_z_max_abs = fabs(p.omega[2]);
        st->omega_y_min = rbl_min(st->omega_y_min, p.omega[1]);
        st->omega_y_max = rbl_max(st->omega_y_max, p.omega[1]);
        if (i == 0) first = p;
        else st->plan_length += hypot(p.pos[0] - prev.pos[0], p.pos[1] - prev.pos[1]);
        prev = p;
    }
    if (road->closed) st->plan_length += hypot(first.pos[0] - prev.pos[0], first.pos[1] - prev.pos[1]);
}
