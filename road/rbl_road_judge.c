/* Plausibility findings on a ribbon and its input data (the limits are documented in rbl_road_judge.h). */
#define _POSIX_C_SOURCE 200809L
#include "rbl_road_judge.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "rbl_math.h"

static const double DEG = 180.0 / RBL_PI, G = 9.81;

rbl_judge_limits rbl_judge_limits_default(void) {
    rbl_judge_limits l;
    l.pitch_max = 12.0 / DEG;
    l.camber_max = 12.0 / DEG;
    l.omega_x_max = 0.005;
    l.omega_y_max = 0.01;
    l.g_floor = 0.3;
    l.g_ceiling = 2.5;
    l.ref_speed = RBL_JUDGE_REF_SPEED;
    l.hold_length = 60.0;
    return l;
}

const char *rbl_finding_name(rbl_finding_kind kind) {
    static const char *const names[RBL_FIND_KIND_COUNT] = {"pitch",  "camber", "omega_x",   "omega_y",
                                                           "crest",  "sag",    "staircase", "dem_cell"};
    return kind < RBL_FIND_KIND_COUNT ? names[kind] : "unknown";
}

#if defined(__GNUC__)
__attribute__((format(printf, 6, 7)))
#endif
static void add(rbl_judgement *j, rbl_finding_kind kind, double s, double value, double limit, const char *fmt, ...) {
    if (j->count >= RBL_MAX_FINDINGS) {
        ++j->dropped;
        return;
    }
    rbl_finding *f = &j->items[j->count++];
    f->kind = kind;
    f->s = s;
    f->value = value;
    f->limit = limit;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(f->message, sizeof f->message, fmt, ap);
    va_end(ap);
}

/* Extremes of one channel along the road, both signs, against a symmetric limit. */
typedef struct extreme {
    double lo, hi, s_lo, s_hi;
} extreme;

static void extreme_init(extreme *e) {
    e->lo = INFINITY;
    e->hi = -INFINITY;
    e->s_lo = e->s_hi = 0.0;
}

static void extreme_put(extreme *e, double v, double s) {
    if (v < e->lo) e->lo = v, e->s_lo = s;
    if (v > e->hi) e->hi = v, e->s_hi = s;
}

/* A zone of stations where g~ at the reference speed leaves [floor, ceiling]: one finding at its worst
 * station, with the vertical radius there and the speed at which g~ meets the limit. */
typedef struct zone {
    int open;
    double s_worst, g_worst, omega_y, cos_term;
} zone;

static void zone_close(rbl_judgement *j, zone *z, const rbl_judge_limits *l, int crest) {
    if (!z->open) return;
    z->open = 0;
    double R = 1.0 / fabs(z->omega_y);
    double limit = (crest ? l->g_floor : l->g_ceiling) * G;
    /* g cos(mu) cos(phi) + V^2 Omega_y = limit */
    double v_meet = sqrt(fabs((limit - G * z->cos_term) / z->omega_y));
    if (crest)
        add(j, RBL_FIND_CREST, z->s_worst, z->g_worst, limit,
            "crest at s = %.0f m: vertical radius %.0f m, g~ %.2f g at %.1f m/s (floor %.2f g, reached at %.1f m/s)",
            z->s_worst, R, z->g_worst / G, l->ref_speed, l->g_floor, v_meet);
    else
        add(j, RBL_FIND_SAG, z->s_worst, z->g_worst, limit,
            "sag at s = %.0f m: vertical radius %.0f m, g~ %.2f g at %.1f m/s (ceiling %.2f g, reached at %.1f m/s)",
            z->s_worst, R, z->g_worst / G, l->ref_speed, l->g_ceiling, v_meet);
}

void rbl_road_judge(const rbl_road *road, const rbl_judge_limits *lim, rbl_judgement *out) {
    rbl_judge_limits l = lim ? *lim : rbl_judge_limits_default();
    memset(out, 0, sizeof *out);
    double L = rbl_road_length(road);
    size_t n = (size_t)ceil(L);
    if (n < 2) n = 2;
    double ds = L / (double)n;
    size_t count = rbl_road_closed(road) ? n : n + 1;
    extreme mu, phi, ox, oy;
    extreme_init(&mu);
    extreme_init(&phi);
    extreme_init(&ox);
    extreme_init(&oy);
    zone crest = {0, 0, 0, 0, 0}, sag = {0, 0, 0, 0, 0};
    double v2 = l.ref_speed * l.ref_speed;
    size_t hint = 0;
    rbl_road_point p;
    /* one pass at 1 m: extremes, and the crest and sag zones at the reference speed */
    for (size_t i = 0; i < count; ++i) {
        double s = (double)i * ds;
        rbl_road_eval(road, s, &p, &hint);
        extreme_put(&mu, p.mu, s);
        extreme_put(&phi, p.phi, s);
        extreme_put(&ox, p.omega[0], s);
        extreme_put(&oy, p.omega[1], s);
        double ct = cos(p.mu) * cos(p.phi), g = G * ct + v2 * p.omega[1];
        if (g < l.g_floor * G) {
            if (!crest.open || g < crest.g_worst) crest = (zone){1, s, g, p.omega[1], ct};
        } else {
            zone_close(out, &crest, &l, 1);
        }
        if (g > l.g_ceiling * G) {
            if (!sag.open || g > sag.g_worst) sag = (zone){1, s, g, p.omega[1], ct};
        } else {
            zone_close(out, &sag, &l, 0);
        }
    }
    zone_close(out, &crest, &l, 1);
    zone_close(out, &sag, &l, 0);
    /* the extremes beyond the limits, each sign once */
    if (mu.hi > l.pitch_max)
        add(out, RBL_FIND_PITCH, mu.s_hi, mu.hi, l.pitch_max, "pitch %+.1f deg (uphill) at s = %.0f m, beyond the %.0f deg of paved circuits",
            mu.hi * DEG, mu.s_hi, l.pitch_max * DEG);
    if (mu.lo < -l.pitch_max)
        add(out, RBL_FIND_PITCH, mu.s_lo, mu.lo, l.pitch_max, "pitch %+.1f deg (downhill) at s = %.0f m, beyond the %.0f deg of paved circuits",
            mu.lo * DEG, mu.s_lo, l.pitch_max * DEG);
    if (phi.hi > l.camber_max || phi.lo < -l.camber_max) {
        int hi = phi.hi > -phi.lo;
        double v = hi ? phi.hi : phi.lo, s = hi ? phi.s_hi : phi.s_lo;
        add(out, RBL_FIND_CAMBER, s, v, l.camber_max,
            "camber %+.1f deg at s = %.0f m (range %+.1f .. %+.1f deg), beyond the %.0f deg of road circuits", v * DEG, s,
            phi.lo * DEG, phi.hi * DEG, l.camber_max * DEG);
    }
    if (ox.hi > l.omega_x_max || ox.lo < -l.omega_x_max) {
        int hi = ox.hi > -ox.lo;
        double v = hi ? ox.hi : ox.lo, s = hi ? ox.s_hi : ox.s_lo;
        add(out, RBL_FIND_OMEGA_X, s, v, l.omega_x_max,
            "camber rate Omega_x %+.4f rad/m at s = %.0f m (%.1f deg in 10 m), beyond %.3f rad/m", v, s, 10.0 * v * DEG,
            l.omega_x_max);
    }
    if (oy.hi > l.omega_y_max || oy.lo < -l.omega_y_max) {
        int hi = oy.hi > -oy.lo;
        double v = hi ? oy.hi : oy.lo, s = hi ? oy.s_hi : oy.s_lo;
        add(out, RBL_FIND_OMEGA_Y, s, v, l.omega_y_max,
            "vertical curvature Omega_y %+.4f 1/m at s = %.0f m (a %s of radius %.0f m), beyond %.3f 1/m (%.0f m)", v, s,
            v < 0 ? "crest" : "sag", 1.0 / fabs(v), l.omega_y_max, 1.0 / l.omega_y_max);
    }
}

/* The grid an elevation series sits on: the largest of 1, 0.5, 0.25, 0.1 m that holds 98 % of the values
 * (0 when none does). */
static double quantum(const double *p, size_t n) {
    static const double grid[4] = {1.0, 0.5, 0.25, 0.1};
    for (int k = 0; k < 4; ++k) {
        size_t on = 0;
        for (size_t i = 0; i < n; ++i) {
            double v = p[3 * i + 2] / grid[k];
            on += fabs(v - round(v)) < 1e-6;
        }
        if ((double)on >= 0.98 * (double)n) return grid[k];
    }
    return 0.0;
}

/* Longest run (m, in plan) of one held elevation, and the steepest step of 1 m or more between
 * consecutive points (its height and grade). */
static void holds_and_steps(const double *p, size_t n, double *hold, double *step, double *grade) {
    double run = 0.0;
    for (size_t i = 1; i < n; ++i) {
        const double *a = &p[3 * (i - 1)], *b = &p[3 * i];
        double d = hypot(b[0] - a[0], b[1] - a[1]), dz = fabs(b[2] - a[2]);
        run = dz < 1e-9 ? run + d : 0.0;
        *hold = rbl_max(*hold, run);
        if (dz >= 1.0 && dz / rbl_max(d, 1e-3) > *grade) {
            *step = dz;
            *grade = dz / rbl_max(d, 1e-3);
        }
    }
}

void rbl_edges_judge(const rbl_edges *e, double width, int camber_flat, const rbl_judge_limits *lim,
                     rbl_judgement *out) {
    rbl_judge_limits l = lim ? *lim : rbl_judge_limits_default();
    if (e->has_z && !(e->dem_cell[0] > 0.0)) {
        /* the input's own elevation: quantised and held, it is a staircase */
        double q = rbl_min(quantum(e->right, e->right_count), quantum(e->left, e->left_count));
        double hold = 0.0, step = 0.0, grade = 0.0;
        holds_and_steps(e->right, e->right_count, &hold, &step, &grade);
        holds_and_steps(e->left, e->left_count, &hold, &step, &grade);
        out->z_quantum = q;
        out->hold_max = hold;
        out->step_max = step;
        out->step_grade = grade;
        if (q >= 0.5 && hold >= l.hold_length)
            add(out, RBL_FIND_STAIRCASE, -1.0, hold, l.hold_length,
                "the input elevation is a staircase: whole multiples of %g m, held over up to %.0f m, steps of %.1f m "
                "at a %.0f %% grade: smooth it with --g-floor or --min-vertical-radius, or take elevation from --dem",
                q, hold, step, 100.0 * grade);
    }
    out->dem_cell[0] = e->dem_cell[0];
    out->dem_cell[1] = e->dem_cell[1];
    double cell = rbl_max(e->dem_cell[0], e->dem_cell[1]);
    if (cell > 0.0 && cell > width && !camber_flat)
        add(out, RBL_FIND_DEM_CELL, -1.0, cell, width,
            "the DEM's cells (%.0f x %.0f m) are wider than the %.1f m road: it cannot resolve the camber ([BP24]); "
            "--camber flat takes only the spine's height from it",
            e->dem_cell[0], e->dem_cell[1], width);
}
