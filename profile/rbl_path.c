/* Fixed-path geometry on the ribbon (docs/model.md §2.2, ẇ of §2.3). */
#include "rbl_path.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_csv.h"
#include "rbl_range.h"
#include "rbl_math.h"
#include "rbl_spline.h"

/* What a station needs of the road: it does not change when n(s) does, so it is evaluated once (the
 * optimiser recomputes stations thousands of times). */
typedef struct station_road {
    double pos[3], nrm[3];   /* spine point and right normal (NED) */
    double ox, oy, oz, dox, doy, doz;
    double cm, sm, cp, sp;   /* cos, sin of mu and phi */
    double mu, phi, w_left, w_right;
} station_road;

/* A station's geometry for given n, n', n'' (what compute_station writes that depends on them), kept by
 * rbl_path_update_range: the optimiser's local differences move a window and then put it back. */
enum { MEMO_OUT = 14, MEMO_CAP = 4096 };
typedef struct station_memo {
    size_t i;           /* the station (SIZE_MAX: empty) */
    double in[3];       /* n, n', n'' */
    double out[MEMO_OUT]; /* chi, zeta, lambda, kappa_g, kappa_n, c_ax, g_t, g_b, g_nu, fx, fy, x, y, z */
} station_memo;

struct rbl_path {
    const rbl_road *road;
    rbl_path_options opt;
    rbl_path_stations st;
    double *block; /* one allocation for all arrays */
    station_road *sr;
    int fresh; /* 1: every station's geometry is that of its n, n', n'' (0 while they are being rewritten) */
    station_memo *memo; /* memo_cap entries, station i in entry i % memo_cap */
    size_t memo_cap;
};

rbl_path_options rbl_path_options_default(void) {
    rbl_path_options o;
    o.step = 1.0;
    o.wdot = 1;
    o.omega_rate = RBL_OMEGA_RATE_SPLINE;
    o.geometry = RBL_GEOMETRY_PAPER;
    o.cog_height = 0.0;
    o.gravity = 9.81;
    return o;
}

const rbl_path_stations *rbl_path_get(const rbl_path *p) { return &p->st; }
const rbl_road *rbl_path_road(const rbl_path *p) { return p->road; }
rbl_path_options rbl_path_get_options(const rbl_path *p) { return p->opt; }

void rbl_path_destroy(rbl_path *p) {
    if (!p) return;
    free(p->block);
    free(p->sr);
    free(p->memo);
    free(p);
}

/* The station quantities from the road frame and n, n', n'':
 *   q = 1 - n Oz, q' = -n' Oz - n Oz', lambda = sqrt(q^2 + n'^2), zeta = 1/lambda, chi = atan2(n', q)
 *   kappa_g = (chi' + Oz)/lambda with chi' = (q n'' - n' q')/lambda^2
 *   kappa_n = (q Oy - n' Ox)/lambda^2
 *   g_t = g (c_mu s_phi s_chi - s_mu c_chi), g_b = g (s_mu s_chi + c_mu s_phi c_chi), g_nu = g c_mu c_phi
 *   ẇ = V^2 zeta^2 (n' Ox + n Ox') + n Ox zeta (A + V^2 zeta'), zeta' = -lambda'/lambda^2,
 *   lambda' = (q q' + n' n'')/lambda; g~ gains -ẇ. */
static void cache_road(rbl_path *p, size_t i) {
    rbl_road_point r;
    rbl_road_eval(p->road, p->st.s[i], &r, NULL);
    station_road *c = &p->sr[i];
    for (int k = 0; k < 3; ++k) {
        c->pos[k] = r.pos[k];
        c->nrm[k] = r.n[k];
    }
    c->ox = r.omega[0];
    c->oy = r.omega[1];
    c->oz = r.omega[2];
    c->dox = r.domega[0];
    c->doy = r.domega[1];
    c->doz = r.domega[2];
    c->cm = cos(r.mu);
    c->sm = sin(r.mu);
    c->cp = cos(r.phi);
    c->sp = sin(r.phi);
    c->mu = r.mu;
    c->phi = r.phi;
    c->w_left = r.w_left;
    c->w_right = r.w_right;
}

/* RBL_OMEGA_RATE_NODES: Omega_x' and Omega_z' at the stations from forward differences of Omega between
 * consecutive ribbon nodes (closed: the last node differences to the first one a lap on; open: the last
 * copies the one before), interpolated linearly between nodes. */
static rbl_status node_rates(rbl_path *p, rbl_error *err) {
    const rbl_road *road = p->road;
    size_t M = rbl_road_node_count(road);
    const rbl_ribbon_node *nd = rbl_road_nodes(road);
    double L = rbl_road_length(road);
    int closed = rbl_road_closed(road);
    double *fx = malloc(2 * M * sizeof *fx), *fz = fx ? fx + M : NULL;
    if (!fx) return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    rbl_road_point a, b;
    for (size_t k = 0; k < M; ++k) {
        size_t k1 = k + 1 < M ? k + 1 : (closed ? 0 : k);
        if (k1 == k) {
            fx[k] = fx[k - 1];
            fz[k] = fz[k - 1];
            continue;
        }
        double s0 = nd[k].s, s1 = k + 1 < M ? nd[k1].s : nd[0].s + L;
        rbl_road_eval(road, s0, &a, NULL);
        rbl_road_eval(road, s1, &b, NULL);
        fx[k] = (b.omega[0] - a.omega[0]) / (s1 - s0);
        fz[k] = (b.omega[2] - a.omega[2]) / (s1 - s0);
    }
    size_t k = 0;
    for (size_t i = 0; i < p->st.count; ++i) {
        double s = p->st.s[i];
        if (closed) s = fmod(s, L);
        while (k + 1 < M && nd[k + 1].s <= s) ++k;
        size_t k1 = k + 1 < M ? k + 1 : (closed ? 0 : k);
        double s1 = k + 1 < M ? nd[k1].s : nd[0].s + L;
        double w = s1 > nd[k].s ? rbl_clamp((s - nd[k].s) / (s1 - nd[k].s), 0.0, 1.0) : 0.0;
        p->sr[i].dox = fx[k] + w * (fx[k1] - fx[k]);
        p->sr[i].doz = fz[k] + w * (fz[k1] - fz[k]);
    }
    free(fx);
    return RBL_OK;
}

/* The coefficients of station i at (n, n', n''), paper or exact geometry (see compute_station). */
static void station_coefs(const rbl_path *p, size_t i, double n, double dn, double ddn, rbl_path_coefs *o) {
    const station_road *r = &p->sr[i];
    double Ox = r->ox, Oy = r->oy, Oz = r->oz;
    double q = 1.0 - n * Oz, dq = -dn * Oz - n * r->doz;
    double lam = sqrt(q * q + dn * dn), zeta = 1.0 / lam;
    double cc = q / lam, sc = dn / lam;
    double dchi = (q * ddn - dn * dq) / (lam * lam);
    double g = p->opt.gravity;
    double cm = r->cm, sm = r->sm, cp = r->cp, sp = r->sp;
    o->zeta = zeta;
    o->lambda = lam;
    o->kappa_g = (dchi + Oz) / lam;
    double kn = (q * Oy - dn * Ox) / (lam * lam);
    double cax = 0.0;
    if (p->opt.wdot) {
        double dlam = (q * dq + dn * ddn) / lam, dzeta = -dlam / (lam * lam);
        kn -= zeta * zeta * (dn * Ox + n * r->dox) + n * Ox * zeta * dzeta;
        cax = -n * Ox * zeta;
    }
    o->kappa_n = kn;
    o->c_ax = cax;
    o->g_t = g * (cm * sp * sc - sm * cc);
    o->g_b = g * (sm * sc + cm * sp * cc);
    o->g_nu = g * cm * cp;
    if (p->opt.geometry == RBL_GEOMETRY_EXACT) {
        /* §2.3, exact fixed path, in the road frame (t, n_hat, m): r' = (q, n', w), r'' below, w = n Ox */
        double w = n * Ox, dw = dn * Ox + n * r->dox;
        double r1[3] = {q, dn, w};
        double r2[3] = {dq - dn * Oz + w * Oy, q * Oz + ddn - w * Ox, -q * Oy + dn * Ox + dw};
        double lx = sqrt(q * q + dn * dn + w * w), hq = sqrt(q * q + w * w);
        double T[3] = {r1[0] / lx, r1[1] / lx, r1[2] / lx};
        double nu[3] = {-w / hq, 0.0, q / hq};
        double B[3] = {nu[1] * T[2] - nu[2] * T[1], nu[2] * T[0] - nu[0] * T[2], nu[0] * T[1] - nu[1] * T[0]};
        double G[3] = {-g * sm, g * cm * sp, g * cm * cp};
        double l2 = lx * lx;
        o->lambda = lx;
        o->zeta = 1.0 / lx;
        o->kappa_g = (r2[0] * B[0] + r2[1] * B[1] + r2[2] * B[2]) / l2;
        o->kappa_n = -(r2[0] * nu[0] + r2[1] * nu[1] + r2[2] * nu[2]) / l2; /* internal sign: -(r'' . nu)/lambda^2 */
        o->c_ax = 0.0;
        o->g_t = G[0] * T[0] + G[1] * T[1] + G[2] * T[2];
        o->g_b = G[0] * B[0] + G[1] * B[1] + G[2] * B[2];
        o->g_nu = G[0] * nu[0] + G[1] * nu[1] + G[2] * nu[2];
    }
}

void rbl_path_station_coefs(const rbl_path *p, size_t i, double n, double dn, double ddn, rbl_path_coefs *out) {
    station_coefs(p, i, n, dn, ddn, out);
}

static void compute_station(rbl_path *p, size_t i) {
    rbl_path_stations *s = &p->st;
    const station_road *r = &p->sr[i];
    double n = s->n[i], dn = s->dn[i];
    double Ox = r->ox, Oy = r->oy, Oz = r->oz;
    double q = 1.0 - n * Oz;
    double cc = q / sqrt(q * q + dn * dn), sc = dn / sqrt(q * q + dn * dn);
    rbl_path_coefs c;
    station_coefs(p, i, n, dn, s->ddn[i], &c);
    s->chi[i] = atan2(dn, q);
    s->zeta[i] = c.zeta;
    s->lambda[i] = c.lambda;
    s->kappa_g[i] = c.kappa_g;
    s->kappa_n[i] = c.kappa_n;
    s->c_ax[i] = c.c_ax;
    s->g_t[i] = c.g_t;
    s->g_b[i] = c.g_b;
    s->g_nu[i] = c.g_nu;
    /* the vehicle's angular velocity per unit speed in its own frame (x along the path, z the road normal):
     * omega = V (fx, fy, kappa_g), fx = zeta (Ox c_chi + Oy s_chi), fy = zeta (Oy c_chi - Ox s_chi); the CoG
     * height h adds g~ -= h V^2 (fx^2 + fy^2) here and, with fx', fy' (cog_at), the terms of ax~ and ay~ */
    s->fx[i] = s->zeta[i] * (Ox * cc + Oy * sc);
    s->fy[i] = s->zeta[i] * (Oy * cc - Ox * sc);
    s->kappa_n[i] -= p->opt.cog_height * (s->fx[i] * s->fx[i] + s->fy[i] * s->fy[i]);
    double P[3], enu[3];
    for (int k = 0; k < 3; ++k) P[k] = r->pos[k] + n * r->nrm[k];
    rbl_ned_to_enu(P, enu);
    s->x[i] = enu[0];
    s->y[i] = enu[1];
    s->z[i] = enu[2];
    s->w_left[i] = r->w_left;
    s->w_right[i] = r->w_right;
    s->omega_x[i] = Ox;
    s->omega_y[i] = Oy;
    s->omega_z[i] = Oz;
    s->mu[i] = r->mu;
    s->phi[i] = r->phi;
}

/* The stations either side of i for a central difference (closed: periodic; open: one-sided at the ends)
 * and the span between them. */
static double neighbours(const rbl_path_stations *s, size_t i, size_t *ip, size_t *im) {
    size_t N = s->count;
    if (s->closed) {
        *ip = (i + 1) % N;
        *im = (i + N - 1) % N;
        return 2.0 * s->ds;
    }
    *ip = i + 1 < N ? i + 1 : i;
    *im = i > 0 ? i - 1 : i;
    return (double)(*ip - *im) * s->ds;
}

/* The CoG-height terms of §2.3 (iii) at station i, with omega = V f and d omega/dt = A f + V^2 zeta f'
 * (f' by central differences, one-sided at open ends):
 *   ax~ += -h (omega_y' + omega_z omega_x) = -h (A fy + V^2 (zeta fy' + kappa_g fx))
 *   ay~ += h (omega_x' - omega_z omega_y)  =  h (A fx + V^2 (zeta fx' - kappa_g fy)) */
static void cog_at(rbl_path *p, size_t i) {
    rbl_path_stations *s = &p->st;
    double h = p->opt.cog_height;
    s->ax_a[i] = 1.0;
    s->ax_u[i] = 0.0;
    s->ay_u[i] = s->kappa_g[i];
    s->ay_a[i] = 0.0;
    if (!(h > 0.0)) return;
    size_t ip, im;
    double span = neighbours(s, i, &ip, &im);
    double dfx = (s->fx[ip] - s->fx[im]) / span, dfy = (s->fy[ip] - s->fy[im]) / span;
    double z = s->zeta[i], kg = s->kappa_g[i];
    s->ax_a[i] = 1.0 - h * s->fy[i];
    s->ax_u[i] = h * (z * dfy + kg * s->fx[i]);
    s->ay_u[i] = kg + h * (z * dfx - kg * s->fy[i]);
    s->ay_a[i] = h * s->fx[i];
}

static void dkappa_at(rbl_path *p, size_t i) {
    rbl_path_stations *s = &p->st;
    size_t ip, im;
    double span = neighbours(s, i, &ip, &im);
    s->dkappa_g[i] = (s->kappa_g[ip] - s->kappa_g[im]) / span;
}

/* 1 where a and b have the same bits (a station's inputs unchanged: its geometry is the same function of them) */
static int same_bits(double a, double b) { return memcmp(&a, &b, sizeof a) == 0; }

/* the station arrays compute_station writes from n, n', n'' (station_memo.out's order) */
static void memo_arrays(rbl_path_stations *s, double *a[MEMO_OUT]) {
    double *v[MEMO_OUT] = {s->chi, s->zeta, s->lambda, s->kappa_g, s->kappa_n, s->c_ax, s->g_t,
                           s->g_b, s->g_nu, s->fx,   s->fy,     s->x,       s->y,       s->z};
    memcpy(a, v, sizeof v);
}

void rbl_path_update_range(rbl_path *p, size_t first, size_t count, const double *n, const double *dn,
                           const double *ddn) {
    rbl_path_stations *s = &p->st;
    size_t N = s->count;
    double *a[MEMO_OUT];
    memo_arrays(s, a);
    for (size_t k = 0; k < count; ++k) {
        size_t i = (first + k) % N;
        /* a station set back to the n, n', n'' it had before the last change takes that geometry from the memo
         * (compute_station is a function of them and the cached road); the geometry it leaves goes there */
        station_memo *m = &p->memo[i % p->memo_cap], prev;
        int hit = m->i == i && same_bits(m->in[0], n[k]) && same_bits(m->in[1], dn[k]) && same_bits(m->in[2], ddn[k]);
        if (p->fresh) {
            prev.i = i;
            prev.in[0] = s->n[i];
            prev.in[1] = s->dn[i];
            prev.in[2] = s->ddn[i];
            for (int q = 0; q < MEMO_OUT; ++q) prev.out[q] = a[q][i];
        } else {
            prev.i = SIZE_MAX;
        }
        s->n[i] = n[k];
        s->dn[i] = dn[k];
        s->ddn[i] = ddn[k];
        if (hit)
            for (int q = 0; q < MEMO_OUT; ++q) a[q][i] = m->out[q];
        else
            compute_station(p, i);
        *m = prev;
    }
    for (long k = -1; k <= (long)count; ++k) {
        long i = (long)first + k;
        if (s->closed) i = ((i % (long)N) + (long)N) % (long)N;
        else if (i < 0 || i >= (long)N) continue;
        dkappa_at(p, (size_t)i);
        cog_at(p, (size_t)i);
    }
}

/* kappa_g', the CoG-height terms and sigma of every station from the stations' geometry */
static void finish_rates(rbl_path *p) {
    rbl_path_stations *s = &p->st;
    size_t N = s->count;
    /* kappa_g' by central differences (one-sided at open ends) */
    for (size_t i = 0; i < N; ++i) {
        dkappa_at(p, i);
        cog_at(p, i);
    }
    s->sigma[0] = 0.0;
    for (size_t i = 1; i < N; ++i) s->sigma[i] = s->sigma[i - 1] + 0.5 * s->ds * (s->lambda[i - 1] + s->lambda[i]);
    p->fresh = 1;
}

/* every station from its n, n', n'' */
static void finish(rbl_path *p) {
    for (size_t i = 0; i < p->st.count; ++i) compute_station(p, i);
    finish_rates(p);
}


void rbl_path_set_offsets(rbl_path *p, const double *n, const double *dn, const double *ddn) {
    rbl_path_stations *s = &p->st;
    size_t N = s->count;
    /* a station whose n, n', n'' keep their bits keeps its geometry (the optimiser's line searches and restores
     * move only the stations under the control points they change); the rates need the neighbours: all */
    int keep = p->fresh;
    p->fresh = 0;
    for (size_t i = 0; i < N; ++i) {
        size_t ip, im;
        double span = neighbours(s, i, &ip, &im), h = s->ds, d1, d2;
        if (dn)
            d1 = dn[i];
        else
            d1 = (n[ip] - n[im]) / span;
        if (ddn)
            d2 = ddn[i];
        else if (s->closed || (i > 0 && i + 1 < N))
            d2 = (n[ip] - 2.0 * n[i] + n[im]) / (h * h);
        else
            d2 = 0.0;
        int same = keep && same_bits(s->n[i], n[i]) && same_bits(s->dn[i], d1) && same_bits(s->ddn[i], d2);
        s->n[i] = n[i];
        s->dn[i] = d1;
        s->ddn[i] = d2;
        if (!same) compute_station(p, i);
    }
    finish_rates(p);
}

/* n, n', n'' at the stations from a periodic (closed road) or natural cubic spline through the path's points.
 * A closed road's path lies within one lap: a repeated closing point (s = s0 + L) is dropped, and a point past
 * it (a file covering more than one lap) is an error rather than silently lost. */
static rbl_status sample_offsets(rbl_path *p, const double *n_s, const double *n_val, size_t n_count, rbl_error *err) {
    rbl_path_stations *s = &p->st;
    double L = s->length;
    int closed = s->closed;
    if (n_count < 4) return rbl_error_set(err, RBL_ERR_VALUE, NULL, -1, "at least 4 path points", "%zu points", n_count);
    size_t used = n_count;
    while (closed && used > 4 && n_s[used - 1] >= n_s[0] + L - 1e-6) --used;
    if (closed && used < n_count && n_s[used] > n_s[0] + L + 1e-6 * L)
        return rbl_error_set(err, RBL_ERR_VALUE, NULL, (long)used, "a path of one lap (s < s0 + road length)",
                             "path point %zu at s = %.3f m is past one lap (%.3f m from s0 = %.3f m)", used, n_s[used], L,
                             n_s[0]);
    rbl_spline sp;
    rbl_status st = rbl_spline_create(&sp, closed ? RBL_SPLINE_PERIODIC : RBL_SPLINE_NATURAL, n_s, n_val, used, 0, 0,
                                      closed ? L : 0.0, err);
    if (st) return st;
    size_t hint = 0;
    for (size_t i = 0; i < s->count; ++i) {
        double f[3];
        rbl_spline_eval(&sp, s->s[i], 2, f, &hint);
        s->n[i] = f[0];
        s->dn[i] = f[1];
        s->ddn[i] = f[2];
    }
    rbl_spline_destroy(&sp);
    return RBL_OK;
}

rbl_status rbl_path_create(const rbl_road *road, const double *n_s, const double *n_val, size_t n_count,
                           const rbl_path_options *opt, rbl_path **out, rbl_error *err) {
    *out = NULL;
    rbl_path_options o = opt ? *opt : rbl_path_options_default();
    if (!(o.step > 0.01 && o.step <= 20.0))
        return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "0.01 < step <= 20 m", "station step = %g", o.step);
    double L = rbl_road_length(road);
    int closed = rbl_road_closed(road);
    /* a lap of more than 1000 km (a corrupt s column) would overflow the station arrays */
    if (!(L > 0.0 && L / o.step <= RBL_PATH_MAX_STATIONS))
        return rbl_error_set(err, RBL_ERR_GEOMETRY, NULL, -1, "a road of at most 1000 km, at most 1e7 stations",
                             "road length %g m at a %g m step", L, o.step);
    size_t N = (size_t)lround(L / o.step);
    if (N < 4) N = 4;
    size_t count = closed ? N : N + 1;
    rbl_path *p = calloc(1, sizeof *p);
    enum { ARRAYS = 31 };
    double *block = p ? malloc(ARRAYS * count * sizeof *block) : NULL;
    station_road *sr = p ? malloc(count * sizeof *sr) : NULL;
    size_t memo_cap = count < MEMO_CAP ? count : MEMO_CAP;
    station_memo *memo = p ? malloc(memo_cap * sizeof *memo) : NULL;
    if (!p || !block || !sr || !memo) {
        free(p);
        free(block);
        free(sr);
        free(memo);
        return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    }
    memset(block, 0, ARRAYS * count * sizeof *block);
    p->road = road;
    p->opt = o;
    p->block = block;
    p->sr = sr;
    p->memo = memo;
    p->memo_cap = memo_cap;
    for (size_t k = 0; k < memo_cap; ++k) memo[k].i = SIZE_MAX;
    rbl_path_stations *s = &p->st;
    s->count = count;
    s->closed = closed;
    s->cog = o.cog_height > 0.0;
    s->ds = L / (double)N;
    s->length = L;
    double **arrays[ARRAYS] = {&s->s,       &s->n,       &s->dn,      &s->ddn,     &s->zeta,    &s->lambda,
                               &s->chi,     &s->kappa_g, &s->dkappa_g, &s->kappa_n, &s->c_ax,    &s->g_t,
                               &s->g_b,     &s->g_nu,    &s->x,       &s->y,       &s->z,       &s->w_left,
                               &s->w_right, &s->omega_x, &s->omega_y, &s->omega_z, &s->mu,      &s->phi,
                               &s->sigma,   &s->ax_a,    &s->ax_u,    &s->ay_u,    &s->ay_a,
                               &s->fx,      &s->fy};
    for (size_t k = 0; k < ARRAYS; ++k)
        if (arrays[k]) *arrays[k] = block + k * count;
    for (size_t i = 0; i < count; ++i) {
        s->s[i] = (double)i * s->ds;
        cache_road(p, i);
    }
    if (o.omega_rate == RBL_OMEGA_RATE_NODES) {
        rbl_status st = node_rates(p, err);
        if (st) {
            rbl_path_destroy(p);
            return st;
        }
    } else if (o.omega_rate != RBL_OMEGA_RATE_SPLINE) {
        rbl_path_destroy(p);
        return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "RBL_OMEGA_RATE_SPLINE or RBL_OMEGA_RATE_NODES",
                             "omega_rate = %d", o.omega_rate);
    }
    if (!(o.cog_height >= 0.0 && o.cog_height < 5.0)) {
        rbl_path_destroy(p);
        return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "0 <= cog_height < 5 m", "cog_height = %g",
                             o.cog_height);
    }
    if (o.geometry != RBL_GEOMETRY_PAPER && o.geometry != RBL_GEOMETRY_EXACT) {
        rbl_path_destroy(p);
        return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "RBL_GEOMETRY_PAPER or RBL_GEOMETRY_EXACT",
                             "geometry = %d", o.geometry);
    }
    if (n_count > 0) {
        rbl_status st = sample_offsets(p, n_s, n_val, n_count, err);
        if (st) {
            rbl_path_destroy(p);
            return st;
        }
    }
    finish(p);
    *out = p;
    return RBL_OK;
}

rbl_status rbl_path_set_line(rbl_path *p, const double *n_s, const double *n_val, size_t n_count, rbl_error *err) {
    rbl_path_stations *s = &p->st;
    p->fresh = 0; /* (a failure leaves the offsets partly rewritten) */
    /* the offsets as rbl_path_create forms them (its zeroed block for the centreline), then every station:
     * finish() reads nothing but the cached road, n, n' and n'', so the path equals a new one bit for bit */
    if (n_count > 0) {
        rbl_status st = sample_offsets(p, n_s, n_val, n_count, err);
        if (st) return st;
    } else {
        memset(s->n, 0, s->count * sizeof *s->n);
        memset(s->dn, 0, s->count * sizeof *s->dn);
        memset(s->ddn, 0, s->count * sizeof *s->ddn);
    }
    finish(p);
    return RBL_OK;
}

long rbl_path_file_line(const char *path, size_t k) {
    rbl_csv csv;
    if (rbl_csv_read(path, &csv, NULL) != RBL_OK) return -1;
    long line = k < csv.row_count ? csv.lines[k] : -1;
    rbl_csv_free(&csv);
    return line;
}

rbl_status rbl_path_read(const char *path, double **s_out, double **n_out, size_t *count, rbl_error *err) {
    return rbl_path_read_derivatives(path, s_out, n_out, NULL, NULL, count, err);
}

/* A column of numbers (row by row, with the file's sign flipped when flip) into a new array. */
static rbl_status read_column(const rbl_csv *csv, const char *path, int col, int flip, double limit,
                               const char *unit, double *out, rbl_error *err) {
    for (size_t r = 0; r < csv->row_count; ++r) {
        rbl_status st = rbl_csv_number_in(csv, r, (size_t)col, -limit, limit, unit, &out[r], err);
        if (st) return st;
        if (flip) out[r] = -out[r];
    }
    (void)path;
    return RBL_OK;
}

rbl_status rbl_path_read_derivatives(const char *path, double **s_out, double **n_out, double **dn_out,
                                     double **ddn_out, size_t *count, rbl_error *err) {
    *s_out = *n_out = NULL;
    if (dn_out) *dn_out = NULL;
    if (ddn_out) *ddn_out = NULL;
    *count = 0;
    rbl_csv csv;
    rbl_status st = rbl_csv_read(path, &csv, err);
    if (st) return st;
    static const char *const s_names[] = {"s_m", "s_opt", "s", NULL};
    static const char *const n_names[] = {"n_m", "n_opt", "n", NULL};
    static const char *const dn_names[] = {"dn_ds", NULL};
    static const char *const ddn_names[] = {"ddn_ds2", NULL};
    int cs = rbl_csv_column_any(&csv, s_names), cn = rbl_csv_column_any(&csv, n_names);
    int cd = rbl_csv_column_any(&csv, dn_names), cdd = rbl_csv_column_any(&csv, ddn_names);
    if (cs < 0 || cn < 0) {
        st = rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "a path with s_m,n_m (or TUM's s_opt,n_opt, or s,n) columns",
                           "missing %s", cs < 0 ? "s_m" : "n_m");
        rbl_csv_free(&csv);
        return st;
    }
    if (dn_out && (cd < 0) != (cdd < 0)) {
        st = rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "both dn_ds and ddn_ds2, or neither", "only %s",
                           cd < 0 ? "ddn_ds2" : "dn_ds");
        rbl_csv_free(&csv);
        return st;
    }
    int with_d = dn_out && cd >= 0;
    size_t n = csv.row_count, cap = n ? n : 1;
    double *s = malloc(cap * sizeof *s), *v = malloc(cap * sizeof *v);
    double *d1 = with_d ? malloc(cap * sizeof *d1) : NULL, *d2 = with_d ? malloc(cap * sizeof *d2) : NULL;
    if (!s || !v || (with_d && (!d1 || !d2))) st = rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory");
    /* file: n > 0 to the left; internal: > 0 to the right */
    /* the plausible ranges (docs/input-ranges.md): a corrupt value is refused at its line */
    if (!st) st = read_column(&csv, path, cs, 0, RBL_RANGE_S_M, "m", s, err);
    if (!st) st = read_column(&csv, path, cn, 1, RBL_RANGE_WIDTH_M, "m", v, err);
    if (!st && with_d) st = read_column(&csv, path, cd, 1, 1e3, "", d1, err);
    if (!st && with_d) st = read_column(&csv, path, cdd, 1, 1e3, "1/m", d2, err);
    for (size_t r = 1; r < n && !st; ++r)
        if (!(s[r] > s[r - 1]))
            st = rbl_error_set(err, RBL_ERR_VALUE, path, csv.lines[r], "s strictly increasing", "s = %g after %g", s[r],
                               s[r - 1]);
    if (!st && n < 4) st = rbl_error_set(err, RBL_ERR_VALUE, path, -1, "at least 4 rows", "%zu rows", n);
    rbl_csv_free(&csv);
    if (st) {
        free(s);
        free(v);
        free(d1);
        free(d2);
        return st;
    }
    *s_out = s;
    *n_out = v;
    if (with_d) {
        *dn_out = d1;
        *ddn_out = d2;
    }
    *count = n;
    return RBL_OK;
}

/* Quintic Hermite basis on t in [0, 1] for (p0, h m0, h^2 a0, h^2 a1, h m1, p1), and its first and second
 * derivatives per unit t. */
static void hermite5(double t, double b[6], double d1[6], double d2[6]) {
    double t2 = t * t, t3 = t2 * t, t4 = t3 * t, t5 = t4 * t;
    b[0] = 1.0 - 10.0 * t3 + 15.0 * t4 - 6.0 * t5;
    b[1] = t - 6.0 * t3 + 8.0 * t4 - 3.0 * t5;
    b[2] = 0.5 * (t2 - 3.0 * t3 + 3.0 * t4 - t5);
    b[3] = 0.5 * (t3 - 2.0 * t4 + t5);
    b[4] = -4.0 * t3 + 7.0 * t4 - 3.0 * t5;
    b[5] = 10.0 * t3 - 15.0 * t4 + 6.0 * t5;
    d1[0] = -30.0 * t2 + 60.0 * t3 - 30.0 * t4;
    d1[1] = 1.0 - 18.0 * t2 + 32.0 * t3 - 15.0 * t4;
    d1[2] = 0.5 * (2.0 * t - 9.0 * t2 + 12.0 * t3 - 5.0 * t4);
    d1[3] = 0.5 * (3.0 * t2 - 8.0 * t3 + 5.0 * t4);
    d1[4] = -12.0 * t2 + 28.0 * t3 - 15.0 * t4;
    d1[5] = 30.0 * t2 - 60.0 * t3 + 30.0 * t4;
    d2[0] = -60.0 * t + 180.0 * t2 - 120.0 * t3;
    d2[1] = -36.0 * t + 96.0 * t2 - 60.0 * t3;
    d2[2] = 0.5 * (2.0 - 18.0 * t + 36.0 * t2 - 20.0 * t3);
    d2[3] = 0.5 * (6.0 * t - 24.0 * t2 + 20.0 * t3);
    d2[4] = -24.0 * t + 84.0 * t2 - 60.0 * t3;
    d2[5] = 60.0 * t - 180.0 * t2 + 120.0 * t3;
}

void rbl_path_set_hermite(rbl_path *p, const double *s, const double *n, const double *dn, const double *ddn,
                          size_t count) {
    rbl_path_stations *st = &p->st;
    size_t N = st->count, k = 0;
    double L = st->length, snap = 1e-3 * st->ds;
    double *v = st->kappa_g, *v1 = st->dkappa_g, *v2 = st->sigma; /* scratch until finish() recomputes them */
    p->fresh = 0;
    for (size_t i = 0; i < N; ++i) {
        double x = st->s[i];
        while (k + 1 < count && s[k + 1] <= x + snap) ++k;
        /* the interval [s[k], s[k+1]) holding x; past the last point: to the first one a lap on (closed), or
         * held (open); before the first point of a closed lap: from the last one a lap back */
        size_t k0 = k, k1 = k + 1;
        double a = s[k], b;
        if (x + snap < s[0]) {
            k0 = count - 1;
            k1 = 0;
            a = s[count - 1] - L;
            b = s[0];
        } else if (k + 1 < count) {
            b = s[k + 1];
        } else {
            k1 = st->closed ? 0 : k;
            b = st->closed ? s[0] + L : s[k];
        }
        if (fabs(x - a) <= snap || b <= a) {
            v[i] = n[k0];
            v1[i] = dn[k0];
            v2[i] = ddn[k0];
            continue;
        }
        double h = b - a, t = (x - a) / h, B[6], D1[6], D2[6];
        hermite5(t, B, D1, D2);
        double c[6] = {n[k0], h * dn[k0], h * h * ddn[k0], h * h * ddn[k1], h * dn[k1], n[k1]};
        double f = 0.0, f1 = 0.0, f2 = 0.0;
        for (int q = 0; q < 6; ++q) {
            f += B[q] * c[q];
            f1 += D1[q] * c[q];
            f2 += D2[q] * c[q];
        }
        v[i] = f;
        v1[i] = f1 / h;
        v2[i] = f2 / (h * h);
    }
    memcpy(st->n, v, N * sizeof *v);
    memcpy(st->dn, v1, N * sizeof *v1);
    memcpy(st->ddn, v2, N * sizeof *v2);
    finish(p);
}
