/* Synthetic exact ribbons for the tests: angles given as functions of s, positions integrated from the
 * spine ODE p' = t(theta, mu) (docs/model.md §1.3) by composite Simpson on a fine grid. */
#ifndef RBL_SYNTH_H
#define RBL_SYNTH_H

#include <math.h>
#include <stdlib.h>

#include "rbl_math.h"
#include "rbl_road.h"

typedef struct synth {
    double length;
    int closed;
    double (*theta)(double s, const double *par);
    double (*mu)(double s, const double *par);
    double (*phi)(double s, const double *par);
    double (*width)(double s, const double *par); /* full width */
    double par[8];
} synth;

static inline void synth_tangent(const synth *sy, double s, double t[3]) {
    double th = sy->theta(s, sy->par), mu = sy->mu(s, sy->par);
    t[0] = cos(th) * cos(mu);
    t[1] = sin(th) * cos(mu);
    t[2] = -sin(mu);
}

/* count nodes at spacing length/count (closed) or length/(count-1) (open); caller frees */
static inline rbl_ribbon_node *synth_nodes(const synth *sy, size_t count) {
    rbl_ribbon_node *nd = calloc(count, sizeof *nd);
    double h = sy->closed ? sy->length / (double)count : sy->length / (double)(count - 1);
    double p[3] = {0, 0, 0};
    for (size_t i = 0; i < count; ++i) {
        double s = (double)i * h;
        if (i > 0) {
            /* Simpson over [s - h, s] with 8 sub-intervals */
            const int m = 8;
            double a = s - h, hh = h / m, acc[3] = {0, 0, 0};
            for (int k = 0; k <= m; ++k) {
                double w = (k == 0 || k == m) ? 1.0 : (k % 2 ? 4.0 : 2.0), t[3];
                synth_tangent(sy, a + k * hh, t);
                for (int c = 0; c < 3; ++c) acc[c] += w * t[c];
            }
            for (int c = 0; c < 3; ++c) p[c] += acc[c] * hh / 3.0;
        }
        nd[i].s = s;
        for (int c = 0; c < 3; ++c) nd[i].pos[c] = p[c];
        nd[i].theta = sy->theta(s, sy->par);
        nd[i].mu = sy->mu(s, sy->par);
        nd[i].phi = sy->phi(s, sy->par);
        nd[i].w_left = nd[i].w_right = 0.5 * sy->width(s, sy->par);
    }
    return nd;
}

/* Edges (internal frame) of the exact ribbon at count stations, with uniform noise of the given standard
 * deviation per coordinate (deterministic LCG). */
static inline void synth_edges(const synth *sy, size_t count, double noise, double **right, double **left) {
    rbl_ribbon_node *nd = synth_nodes(sy, count);
    *right = malloc(3 * count * sizeof(double));
    *left = malloc(3 * count * sizeof(double));
    unsigned long long seed = 12345;
    for (size_t i = 0; i < count; ++i) {
        double th = nd[i].theta, mu = nd[i].mu, ph = nd[i].phi;
        double nh[3] = {cos(th) * sin(mu) * sin(ph) - sin(th) * cos(ph), sin(th) * sin(mu) * sin(ph) + cos(th) * cos(ph),
                        cos(mu) * sin(ph)};
        for (int c = 0; c < 3; ++c) {
            double r[2];
            for (int k = 0; k < 2; ++k) {
                seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
                r[k] = ((double)(seed >> 11) / 9007199254740992.0 - 0.5) * 2.0 * sqrt(3.0) * noise;
            }
            (*right)[3 * i + c] = nd[i].pos[c] + nd[i].w_right * nh[c] + r[0];
            (*left)[3 * i + c] = nd[i].pos[c] - nd[i].w_left * nh[c] + r[1];
        }
    }
    free(nd);
}

/* ---- the test tracks ---- */

/* banked constant-radius circle: par = {R, phi} (clockwise: theta = s/R) */
static inline double circ_theta(double s, const double *p) { return s / p[0]; }
static inline double zero_fn(double s, const double *p) { (void)s; (void)p; return 0.0; }
static inline double circ_phi(double s, const double *p) { (void)s; return p[1]; }
static inline double width10(double s, const double *p) { (void)s; (void)p; return 10.0; }

/* closed 3D circuit: theta = 2 pi s/L + a sin(4 pi s/L), mu = b sin(2 pi s/L), phi = c0 + c1 cos(4 pi s/L);
 * the half-lap symmetry theta(s + L/2) = theta + pi, mu(s + L/2) = -mu closes the loop exactly.
 * par = {L, a, b, c0, c1, w0, w1} */
static inline double c3_theta(double s, const double *p) { return RBL_TWO_PI * s / p[0] + p[1] * sin(2.0 * RBL_TWO_PI * s / p[0]); }
static inline double c3_mu(double s, const double *p) { return p[2] * sin(RBL_TWO_PI * s / p[0]); }
static inline double c3_phi(double s, const double *p) { return p[3] + p[4] * cos(2.0 * RBL_TWO_PI * s / p[0]); }
static inline double c3_width(double s, const double *p) { return p[5] + p[6] * cos(RBL_TWO_PI * s / p[0] * 3.0); }

static inline synth synth_circuit3d(void) {
    synth sy = {2000.0, 1, c3_theta, c3_mu, c3_phi, c3_width, {2000.0, 0.6, 0.04, 0.03, 0.02, 11.0, 1.0, 0}};
    return sy;
}

/* a rounded rectangle: straights A, B, A, B and four 90-degree right-handers of arc length l whose curvature
 * rises and falls smoothly (smoothstep heading, clothoid-like); pitch b sin(2 pi s/L). The half-lap symmetry
 * closes it exactly. par = {A, B, l, b} */
static inline double smoothstep01(double x) { return x <= 0.0 ? 0.0 : (x >= 1.0 ? 1.0 : x * x * (3.0 - 2.0 * x)); }
static inline double rr_theta(double s, const double *p) {
    double A = p[0], B = p[1], l = p[2], L = 2.0 * (A + B) + 4.0 * l;
    double u = fmod(s, L);
    if (u < 0) u += L;
    double laps = floor(s / L), th = 0.0, pos = 0.0;
    const double seg[4] = {A, B, A, B};
    for (int k = 0; k < 4; ++k) {
        pos += seg[k];
        th += 0.5 * RBL_PI * smoothstep01((u - pos) / l);
        pos += l;
    }
    return th + RBL_TWO_PI * laps;
}
static inline double rr_mu(double s, const double *p) {
    double L = 2.0 * (p[0] + p[1]) + 4.0 * p[2];
    return p[3] * sin(RBL_TWO_PI * s / L);
}
static inline double rr_phi(double s, const double *p) { (void)s; (void)p; return 0.02; }

static inline synth synth_circuit_tight(void) {
    synth sy = {2.0 * (250.0 + 120.0) + 4.0 * 90.0, 1, rr_theta, rr_mu, rr_phi, width10, {250.0, 120.0, 90.0, 0.02, 0, 0, 0, 0}};
    return sy;
}

/* a tight closed circuit with esses: theta = 2 pi s/L + a sin(8 pi s/L) turns right at up to 3.4 times the
 * mean rate and left at up to 1.4 times it (a = 0.6: radii from about 75 m right to 180 m left at L = 1600
 * m), with the pitch and camber of synth_circuit3d; width 10 m. The half-lap symmetry closes it.
 * par = {L, a, b, c0, c1, w0, w1} */
static inline double es_theta(double s, const double *p) { return RBL_TWO_PI * s / p[0] + p[1] * sin(4.0 * RBL_TWO_PI * s / p[0]); }

static inline synth synth_circuit_esses(void) {
    synth sy = {1600.0, 1, es_theta, c3_mu, c3_phi, c3_width, {1600.0, 0.6, 0.03, 0.02, 0.02, 10.0, 0.0, 0}};
    return sy;
}

static inline synth synth_circle(double R, double phi) {
    synth sy = {RBL_TWO_PI * R, 1, circ_theta, zero_fn, circ_phi, width10, {R, phi, 0, 0, 0, 0, 0, 0}};
    return sy;
}

/* open road with a crest and a sag: mu = A sin(2 pi s / P), par = {A, P}; S-bends: theta = a sin(2 pi s/P) */
static inline double cs_mu(double s, const double *p) { return p[0] * sin(RBL_TWO_PI * s / p[1]); }
static inline double sb_theta(double s, const double *p) { return p[2] * sin(RBL_TWO_PI * s / p[1]); }

static inline synth synth_crest_sbend(double A, double P, double a) {
    synth sy = {2.0 * P, 0, sb_theta, cs_mu, zero_fn, width10, {A, P, a, 0, 0, 0, 0, 0}};
    return sy;
}

#endif
