/* Geometry comparison of two ribbons of one track (rbl_road_compare.h). */
#define _POSIX_C_SOURCE 200809L
#include "rbl_road_compare.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_math.h"

void rbl_road_diff_free(rbl_road_diff *d) {
    if (!d) return;
    free(d->s_a);
    free(d->s_b);
    free(d->offset);
    for (int k = 0; k < RBL_CMP_COUNT; ++k) {
        free(d->a[k]);
        free(d->b[k]);
    }
    free(d->sections);
    memset(d, 0, sizeof *d);
}

static void channels(const rbl_road_point *p, double v[RBL_CMP_COUNT]) {
    v[RBL_CMP_PHI] = p->phi;
    v[RBL_CMP_MU] = p->mu;
    v[RBL_CMP_OMEGA_X] = p->omega[0];
    v[RBL_CMP_OMEGA_Y] = p->omega[1];
    v[RBL_CMP_OMEGA_Z] = p->omega[2];
}

/* The s on b nearest to the plan point q: the nearest node (within window nodes of *node, or all when
 * *node is out of range), then Newton on (q - p(s)) . t_plan = 0. Returns the plan distance. */
static double project_plan(const rbl_road *b, const double q[2], long *node, long window, double *s_out) {
    const rbl_ribbon_node *nd = rbl_road_nodes(b);
    long n = (long)rbl_road_node_count(b);
    int closed = rbl_road_closed(b);
    long lo = 0, hi = n - 1;
    if (*node >= 0) {
        lo = *node - window;
        hi = *node + window;
    }
    double best = INFINITY;
    long bi = 0;
    for (long k = lo; k <= hi; ++k) {
        long i = closed ? ((k % n) + n) % n : k;
        if (i < 0 || i >= n) continue;
        double d = rbl_sq(q[0] - nd[i].pos[0]) + rbl_sq(q[1] - nd[i].pos[1]);
        if (d < best) {
            best = d;
            bi = i;
        }
    }
    *node = bi;
    double s = nd[bi].s;
    rbl_road_point p;
    for (int it = 0; it < 8; ++it) {
        rbl_road_eval(b, s, &p, NULL);
        double th = p.t[0] * p.t[0] + p.t[1] * p.t[1];
        double g = (q[0] - p.pos[0]) * p.t[0] + (q[1] - p.pos[1]) * p.t[1];
        double step = rbl_clamp(g / rbl_max(th, 1e-6), -5.0, 5.0);
        s += step;
        if (!closed) s = rbl_clamp(s, 0.0, rbl_road_length(b));
        if (fabs(step) < 1e-7) break;
    }
    rbl_road_eval(b, s, &p, NULL);
    *s_out = p.s;
    return hypot(q[0] - p.pos[0], q[1] - p.pos[1]);
}

rbl_status rbl_road_compare(const rbl_road *a, const rbl_road *b, double step, double section, rbl_road_diff *d,
                            rbl_error *err) {
    memset(d, 0, sizeof *d);
    if (!(step > 0.0) || !(section > 0.0))
        return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "a positive step and section", "step %g, section %g", step, section);
    double L = rbl_road_length(a);
    size_t n = (size_t)ceil(L / step);
    if (n < 2) n = 2;
    double ds = L / (double)n;
    if (!rbl_road_closed(a)) ++n;
    d->count = n;
    d->s_a = malloc(n * sizeof(double));
    d->s_b = malloc(n * sizeof(double));
    d->offset = malloc(n * sizeof(double));
    int ok = d->s_a && d->s_b && d->offset;
    for (int k = 0; k < RBL_CMP_COUNT; ++k) {
        d->a[k] = malloc(n * sizeof(double));
        d->b[k] = malloc(n * sizeof(double));
        ok = ok && d->a[k] && d->b[k];
    }
    d->section_count = (size_t)ceil(L / section);
    d->sections = calloc(d->section_count ? d->section_count : 1, sizeof *d->sections);
    if (!ok || !d->sections) {
        rbl_road_diff_free(d);
        return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    }
    /* the same place on B for every station of A, and the channels of both */
    long node = -1;
    size_t hint_a = 0, hint_b = 0;
    double acc[RBL_CMP_COUNT] = {0};
    size_t *sec_n = calloc(d->section_count ? d->section_count : 1, sizeof *sec_n);
    if (!sec_n) {
        rbl_road_diff_free(d);
        return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    }
    for (size_t i = 0; i < n; ++i) {
        double s = rbl_min((double)i * ds, L);
        rbl_road_point pa, pb;
        rbl_road_eval(a, s, &pa, &hint_a);
        double sb;
        double off = project_plan(b, pa.pos, &node, 40, &sb);
        if (off > 20.0 && i == 0) {
            /* the first station may have locked onto a wrong pass: search all of B */
            node = -1;
            off = project_plan(b, pa.pos, &node, 0, &sb);
        }
        if (off > 20.0) {
            free(sec_n);
            rbl_road_diff_free(d);
            return rbl_error_set(err, RBL_ERR_GEOMETRY, NULL, -1, "two ribbons of the same track (spines within 20 m)",
                                 "the second ribbon's spine is %.1f m from the first's at s = %.0f m", off, s);
        }
        rbl_road_eval(b, sb, &pb, &hint_b);
        d->s_a[i] = s;
        d->s_b[i] = sb;
        d->offset[i] = off;
        d->offset_max = rbl_max(d->offset_max, off);
        double va[RBL_CMP_COUNT], vb[RBL_CMP_COUNT];
        channels(&pa, va);
        channels(&pb, vb);
        size_t sec = (size_t)(s / section);
        if (sec >= d->section_count) sec = d->section_count - 1;
        ++sec_n[sec];
        for (int k = 0; k < RBL_CMP_COUNT; ++k) {
            d->a[k][i] = va[k];
            d->b[k][i] = vb[k];
            double dv = vb[k] - va[k];
            acc[k] += dv * dv;
            d->sections[sec].rms[k] += dv * dv;
            if (fabs(dv) > d->max_abs[k]) {
                d->max_abs[k] = fabs(dv);
                d->s_max[k] = s;
            }
        }
    }
    /* RMS over the lap and by section */
    for (int k = 0; k < RBL_CMP_COUNT; ++k) d->rms[k] = sqrt(acc[k] / (double)n);
    for (size_t j = 0; j < d->section_count; ++j) {
        d->sections[j].s_start = (double)j * section;
        d->sections[j].s_end = rbl_min((double)(j + 1) * section, L);
        for (int k = 0; k < RBL_CMP_COUNT; ++k)
            d->sections[j].rms[k] = sec_n[j] ? sqrt(d->sections[j].rms[k] / (double)sec_n[j]) : 0.0;
    }
    free(sec_n);
    return RBL_OK;
}
