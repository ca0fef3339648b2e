/* The QSS motorcycle envelope (docs/model.md §3.3-3.6), imported tables (§3.7), ggv point mass, jerk (§4). */
#include "rbl_vehicle.h"

#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_math.h"
#include "rbl_spline.h"

#define ENGINE_BREAKS 512

struct rbl_vehicle {
    rbl_vehicle_def def;
    /* F_eng(V) is piecewise linear (linear torque table, fixed ratios): kept exactly as breakpoints with the
     * best gear of each segment, so a query is one bisection instead of a search per gear */
    size_t engine_count;
    double engine_v[ENGINE_BREAKS], engine_f[ENGINE_BREAKS], engine_slope[ENGINE_BREAKS];
    int engine_gear[ENGINE_BREAKS]; /* gear number of the segment [v_i, v_i+1), 0 for none */
    double rpm_per_v[RBL_VEHICLE_MAX_GEARS]; /* engine rpm per m/s in each gear */
    unsigned short bucket[1024];  /* first segment of each 0.1 m/s speed bucket */
    double overall[RBL_VEHICLE_MAX_GEARS]; /* i_p * i_g * i_s per gear */
    double drag_half;                      /* 0.5 rho C_d A */
    double inv_mass, inv_cog_height, inv_wheelbase; /* reciprocals: the bounds run in the profile's inner loop */
    /* the mass products the bounds' expressions start with, (w - b) m, C_rr m and mu_x m: evaluated left to right,
     * x m g~ is (x m) g~, so the same bits as computing them there */
    double wb_mass, rolling_mass, mux_mass;
    double rpm_min, rpm_max;
    double v_limiter; /* the limiter's speed in top gear (a motorcycle with gears and a torque table), else 0 */
    /* the bounds' common case without a call (moto_call_free): a motorcycle with the braking ellipse (p = 2) and
     * an engine table, and for the traction side a speed 0 <= v < bucket_vmax, the speeds in the table's buckets */
    int call_free;
    double bucket_vmax;
};

static const char *const limit_names[RBL_LIMIT_COUNT] = {
    "none", "grip", "engine", "wheelie", "stoppie", "jerk", "top_speed", "contact",
};

const char *rbl_limit_name(rbl_limit limit) {
    if ((int)limit < 0 || limit >= RBL_LIMIT_COUNT) return "unknown";
    return limit_names[limit];
}

rbl_vehicle_def rbl_vehicle_def_default(void) {
    rbl_vehicle_def d;
    memset(&d, 0, sizeof d);
    d.kind = RBL_VEHICLE_MOTORCYCLE;
    strcpy(d.name, "supersport");
    d.gravity = 9.81;
    /* Table 1 */
    d.mass = 255.0;
    d.wheelbase = 1.40;
    d.cog_rear = 0.69;
    d.cog_height = 0.66;
    d.cop_height = 0.66;
    d.rolling_coeff = 0.02;
    d.drag_area = 0.28;
    d.air_density = 1.20;
    d.mu_x = 1.18;
    d.mu_y = 1.13;
    d.brake_exponent = 2.0;
    d.contact_min = 0.05 * 9.81;
    d.primary_ratio = 2.07;
    d.final_ratio = 2.88;
    d.wheel_radius = 0.330;
    d.efficiency = 1.0;
    d.torque_scale = 1.0;
    d.first_gear = 2;
    static const double gears[] = {2.00, 1.67, 1.44, 1.29, 1.15};
    d.gear_count = 5;
    memcpy(d.gear_ratio, gears, sizeof gears);
    /* §3.4 placeholder torque curve */
    static const double rpm[] = {4000, 6000, 7000, 8000, 9000, 10000, 11000, 12000, 13000, 14000, 15000, 16000};
    static const double nm[] = {30, 42, 45, 48, 52, 56, 58, 58, 56, 53, 48, 40};
    d.torque_count = 12;
    memcpy(d.torque_rpm, rpm, sizeof rpm);
    memcpy(d.torque_nm, nm, sizeof nm);
    /* Table 2 */
    d.jerk_beta0_xa = 15.440;
    d.jerk_beta1_xa = -0.148;
    d.jerk_beta0_xd = -28.440;
    d.jerk_beta1_xd = 0.148;
    d.jerk_beta0_y = 32.559;
    d.jerk_beta1_y = -0.378;
    d.jerk_v_min = 5.0;
    d.jerk_floor = 0.02;
    /* body: a supersport with rider, for the boundary check */
    d.body_length = 2.05;
    d.body_width = 0.75;
    d.body_height = 1.15;
    d.safety_margin = 0.5;
    d.v_max = 0.0;
    d.table_margin = 0.0;
    d.ggv_exponent = 2.0;
    return d;
}

static void engine_table(rbl_vehicle *veh);
static void call_free_range(rbl_vehicle *veh);

rbl_vehicle *rbl_vehicle_create(const rbl_vehicle_def *def) {
    rbl_vehicle *veh = calloc(1, sizeof *veh);
    if (!veh) return NULL;
    veh->def = *def;
    memset(&veh->def.table, 0, sizeof veh->def.table);
    if (def->kind == RBL_VEHICLE_GG_TABLE) {
        const rbl_gg_table *s = &def->table;
        rbl_gg_table *t = &veh->def.table;
        t->form = s->form;
        t->v_count = s->v_count;
        t->g_count = s->g_count;
        t->alpha_count = s->alpha_count;
        size_t nvg = s->v_count * s->g_count;
        int ok = 1;
#define COPY(field, n)                                                                                                 \
    if (s->field) {                                                                                                    \
        t->field = malloc((n) * sizeof(double));                                                                       \
        if (t->field)                                                                                                  \
            memcpy(t->field, s->field, (n) * sizeof(double));                                                          \
        else                                                                                                           \
            ok = 0;                                                                                                    \
    }
        COPY(v, s->v_count)
        COPY(g, s->g_count)
        COPY(alpha, s->alpha_count)
        COPY(rho, nvg * s->alpha_count)
        COPY(ax_max, nvg)
        COPY(ax_min, nvg)
        COPY(ay_max, nvg)
        COPY(exponent, nvg)
#undef COPY
        if (!ok) {
            rbl_vehicle_destroy(veh);
            return NULL;
        }
    }
    for (size_t k = 0; k < def->gear_count; ++k)
        veh->overall[k] = def->primary_ratio * def->gear_ratio[k] * def->final_ratio;
    veh->drag_half = 0.5 * def->air_density * def->drag_area;
    veh->inv_mass = def->mass > 0.0 ? 1.0 / def->mass : 0.0;
    veh->inv_cog_height = def->cog_height > 0.0 ? 1.0 / def->cog_height : 0.0;
    veh->inv_wheelbase = def->wheelbase > 0.0 ? 1.0 / def->wheelbase : 0.0;
    veh->wb_mass = (def->wheelbase - def->cog_rear) * def->mass;
    veh->rolling_mass = def->rolling_coeff * def->mass;
    veh->mux_mass = def->mu_x * def->mass;
    if (def->torque_count > 0) {
        veh->rpm_min = def->torque_rpm[0];
        veh->rpm_max = def->torque_rpm[def->torque_count - 1];
    }
    engine_table(veh);
    /* (once here: rbl_vehicle_speed_limit, at every station of every lap, needs it) */
    if (def->gear_count > 0 && def->torque_count > 0)
        veh->v_limiter = veh->rpm_max * RBL_PI / 30.0 * def->wheel_radius / veh->overall[def->gear_count - 1];
    call_free_range(veh);
    return veh;
}

void rbl_vehicle_destroy(rbl_vehicle *veh) {
    if (!veh) return;
    rbl_gg_table_free(&veh->def.table);
    free(veh);
}

const rbl_vehicle_def *rbl_vehicle_get_def(const rbl_vehicle *veh) { return &veh->def; }

/* ---------------------------------------------------------------------------------------------------------
 * Powertrain (§3.4): F_eng(V) = max over usable gears of eta T(n_e) i_k / r_t, n_e = 30 V i_k / (pi r_t).
 * A gear is usable where n_min <= n_e <= n_max; the lowest gear below n_min uses T(n_min) (clutch slip).
 * Above the limiter in top gear there is no drive force. */
static double engine_direct(const rbl_vehicle *veh, double v, int *gear, double *rpm) {
    const rbl_vehicle_def *d = &veh->def;
    double best = 0.0, best_rpm = 0.0;
    int best_gear = 0;
    double rad_to_rpm = 30.0 / RBL_PI;
    for (size_t k = 0; k < d->gear_count; ++k) {
        double ik = veh->overall[k];
        double ne = v * ik / d->wheel_radius * rad_to_rpm;
        double torque;
        if (ne > veh->rpm_max) continue;
        if (ne < veh->rpm_min) {
            if (k != 0) continue;
            torque = d->torque_nm[0];
        } else {
            torque = rbl_interp1(d->torque_rpm, d->torque_nm, d->torque_count, ne);
        }
        double f = d->efficiency * d->torque_scale * torque * ik / d->wheel_radius;
        if (f > best) {
            best = f;
            best_gear = d->first_gear + (int)k;
            best_rpm = ne;
        }
    }
    if (gear) *gear = best_gear;
    if (rpm) *rpm = best_rpm;
    return best;
}

/* The force of gear number g at v (0 for no gear), with the clutch-slip rule of the lowest gear. */
static double gear_force(const rbl_vehicle *veh, int g, double v) {
    const rbl_vehicle_def *d = &veh->def;
    if (g <= 0) return 0.0;
    size_t k = (size_t)(g - d->first_gear);
    double ik = veh->overall[k];
    double ne = v * ik / d->wheel_radius * 30.0 / RBL_PI;
    double torque = ne < veh->rpm_min ? d->torque_nm[0] : rbl_interp1(d->torque_rpm, d->torque_nm, d->torque_count, ne);
    return d->efficiency * d->torque_scale * torque * ik / d->wheel_radius;
}

/* Build the breakpoint table: every speed where a gear meets a torque-table point, the clutch-slip edge, the
 * limiter, and (by bisection) every speed where the best gear changes between two of those. */
static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : (x > y);
}

static void engine_table(rbl_vehicle *veh) {
    const rbl_vehicle_def *d = &veh->def;
    veh->engine_count = 0;
    if (d->kind != RBL_VEHICLE_MOTORCYCLE || d->gear_count == 0 || d->torque_count < 2) return;
    double cand[ENGINE_BREAKS];
    size_t n = 0;
    double k = RBL_PI / 30.0 * d->wheel_radius;
    cand[n++] = 0.0;
    for (size_t g = 0; g < d->gear_count; ++g)
        for (size_t p = 0; p < d->torque_count && n < ENGINE_BREAKS / 4; ++p) {
            double v = d->torque_rpm[p] * k / veh->overall[g];
            cand[n++] = v;
            cand[n++] = nextafter(v, INFINITY); /* the right side of a gear's limiter step */
        }
    qsort(cand, n, sizeof cand[0], cmp_double);
    /* add the gear-change crossings */
    size_t m = n;
    for (size_t i = 0; i + 1 < n && m < ENGINE_BREAKS / 2; ++i) {
        int g0, g1;
        engine_direct(veh, cand[i], &g0, NULL);
        engine_direct(veh, cand[i + 1], &g1, NULL);
        if (g0 == g1 || cand[i + 1] - cand[i] < 1e-9) continue;
        double a = cand[i], b = cand[i + 1];
        for (int it = 0; it < 80; ++it) {
            double mid = 0.5 * (a + b);
            int gm;
            engine_direct(veh, mid, &gm, NULL);
            if (gm == g0) a = mid;
            else b = mid;
        }
        cand[m++] = a;
        cand[m++] = b;
    }
    qsort(cand, m, sizeof cand[0], cmp_double);
    size_t c = 0;
    for (size_t i = 0; i < m && c < ENGINE_BREAKS; ++i) {
        if (c > 0 && cand[i] <= veh->engine_v[c - 1]) continue;
        veh->engine_v[c++] = cand[i];
    }
    /* each segment: the gear at its midpoint and that gear's (linear) force over the segment */
    for (size_t i = 0; i + 1 < c; ++i) {
        double va = veh->engine_v[i], vb = veh->engine_v[i + 1];
        int g;
        engine_direct(veh, 0.5 * (va + vb), &g, NULL);
        veh->engine_gear[i] = g;
        double fa = gear_force(veh, g, va), fb = gear_force(veh, g, vb);
        veh->engine_f[i] = fa;
        veh->engine_slope[i] = vb > va ? (fb - fa) / (vb - va) : 0.0;
    }
    veh->engine_count = c;
    for (size_t g = 0; g < d->gear_count; ++g) veh->rpm_per_v[g] = veh->overall[g] / d->wheel_radius * 30.0 / RBL_PI;
    /* bucket b covers [0.1 b, 0.1 (b + 1)): its first segment */
    size_t seg = 0;
    for (size_t b = 0; b < 1024; ++b) {
        double vb = 0.1 * (double)b;
        while (seg + 2 < c && veh->engine_v[seg + 1] <= vb) ++seg;
        veh->bucket[b] = (unsigned short)seg;
    }
}

/* The search of the segment beyond the buckets, and the direct evaluation outside the table, kept out of line:
 * inlined, their registers made every call of rbl_vehicle_engine_force save six. */
static RBL_NOINLINE double engine_outside(const rbl_vehicle *veh, double v, int *gear, double *rpm) {
    return engine_direct(veh, v, gear, rpm);
}

static RBL_NOINLINE size_t engine_search(const rbl_vehicle *veh, double v) {
    size_t hi = veh->engine_count - 1, lo = 0;
    while (hi - lo > 1) {
        size_t mid = (lo + hi) / 2;
        if (veh->engine_v[mid] <= v) lo = mid;
        else hi = mid;
    }
    return lo;
}

/* 1 where the speed v lies in the breakpoint table's buckets (0 <= v < the last breakpoint, 10 v < 1024), where
 * the force is engine_bucket_force's. */
static inline int engine_in_buckets(const rbl_vehicle *veh, double v) {
    size_t n = veh->engine_count;
    return n >= 2 && v >= 0.0 && v < veh->engine_v[n - 1] && v * 10.0 < 1024.0;
}

/* call_free and bucket_vmax (see struct rbl_vehicle): v < bucket_vmax exactly where v is below the last breakpoint
 * and 10 v < 1024 in floating point, which is monotonic in v, so below the least double T with 10 T >= 1024. */
static void call_free_range(rbl_vehicle *veh) {
    size_t n = veh->engine_count;
    veh->call_free = veh->def.kind == RBL_VEHICLE_MOTORCYCLE && veh->def.brake_exponent == 2.0 && n >= 2;
    if (!veh->call_free) return;
    double t = 102.4;
    while (t * 10.0 < 1024.0) t = nextafter(t, INFINITY);
    while (nextafter(t, -INFINITY) * 10.0 >= 1024.0) t = nextafter(t, -INFINITY);
    veh->bucket_vmax = rbl_min(veh->engine_v[n - 1], t);
}

/* The force (and gear, rpm) on the segment lo of the table at v. */
static inline double engine_segment_force(const rbl_vehicle *veh, size_t lo, double v, int *gear, double *rpm) {
    int g = veh->engine_gear[lo];
    double f = veh->engine_f[lo] + veh->engine_slope[lo] * (v - veh->engine_v[lo]);
    if (gear) *gear = g;
    if (rpm) *rpm = g ? v * veh->rpm_per_v[g - veh->def.first_gear] : 0.0;
    return f;
}

/* The force at a speed in the buckets (engine_in_buckets): the bucket's first segment, then forward. No calls,
 * so that the envelope's bounds around it stay in registers. */
static inline double engine_bucket_force(const rbl_vehicle *veh, double v, int *gear, double *rpm) {
    size_t n = veh->engine_count;
    /* (the bucket from the scaled speed: below 1024, so it fits an int) */
    size_t lo = veh->bucket[(int)(v * 10.0)];
    while (lo + 2 < n && veh->engine_v[lo + 1] <= v) ++lo;
    return engine_segment_force(veh, lo, v, gear, rpm);
}

static inline double engine_force_at(const rbl_vehicle *veh, double v, int *gear, double *rpm) {
    if (engine_in_buckets(veh, v)) return engine_bucket_force(veh, v, gear, rpm);
    size_t n = veh->engine_count;
    if (n < 2 || v < 0.0 || v >= veh->engine_v[n - 1]) return engine_outside(veh, v, gear, rpm);
    return engine_segment_force(veh, engine_search(veh, v), v, gear, rpm);
}

double rbl_vehicle_engine_force(const rbl_vehicle *veh, double v, int *gear, double *rpm) {
    return engine_force_at(veh, v, gear, rpm);
}

double rbl_vehicle_resistance(const rbl_vehicle *veh, double v, double g_tilde) {
    const rbl_vehicle_def *d = &veh->def;
    switch (d->kind) {
    case RBL_VEHICLE_MOTORCYCLE: return (veh->drag_half * v * v + veh->rolling_mass * g_tilde) / d->mass;
    case RBL_VEHICLE_GGV: return d->ggv_drag_coeff * v * v / d->mass;
    case RBL_VEHICLE_GG_TABLE: return 0.0; /* drag and power are inside the table */
    }
    return 0.0;
}

/* Vertical loads (§3.3): pitch balance about the rear contact, lean phi~ = atan(ay~/g~):
 *   N_r = [ (m ax~ h + F_d h_p) cos phi~ + (w - b) m g~ ] / w,   N_f = m g~ - N_r. */
void rbl_vehicle_loads(const rbl_vehicle *veh, double v, double g_tilde, double ax_tilde, double ay_tilde,
                       double *n_front, double *n_rear) {
    const rbl_vehicle_def *d = &veh->def;
    double m = d->mass;
    if (d->kind != RBL_VEHICLE_MOTORCYCLE) {
        *n_front = 0.5 * m * g_tilde;
        *n_rear = 0.5 * m * g_tilde;
        return;
    }
    double c = g_tilde / sqrt(g_tilde * g_tilde + ay_tilde * ay_tilde);
    double fd = veh->drag_half * v * v;
    double nr = ((m * ax_tilde * d->cog_height + fd * d->cop_height) * c + (d->wheelbase - d->cog_rear) * m * g_tilde) /
                d->wheelbase;
    *n_rear = nr;
    *n_front = m * g_tilde - nr;
}

/* §3.5: the motorcycle's bounds.
 *   r = ay~/(mu_y g~), k = sqrt(1 - r^2), c = cos phi~ = g~/sqrt(g~^2 + ay~^2)
 *   A_eng = (F_eng - F_d - F_rr)/m
 *   A_wh  = (b g~/c - F_d h_p/m)/h                                   (N_f = 0)
 *   A_tr  = [mu_x k (F_d h_p c + (w-b) m g~)/w - F_d - F_rr]/(m D),  D = 1 - mu_x k h c/w   (rear ellipse)
 *   S0    = [(w-b) m g~ + F_d h_p]/h - F_d - F_rr,  F_b0 = min(mu_x m g~, S0)
 *   ax_min = -(F_b0 (1 - |r|^p)^(1/p) + F_d + F_rr)/m                 (semi-empirical braking) */
/* The two sides of the motorcycle's bounds; the traction side needs the engine force f_eng (the braking
 * side does not: pass f_eng < 0 when only ax_min is wanted, ax_max is then meaningless). Returns 0 when
 * infeasible (contact loss or |ay~| beyond the lateral limit), with both bounds at the coasting point. */
/* (1 - |r|^p)^(1/p), the braking ellipse's shrink for p != 2: out of line, since a call inside moto_sides made
 * it keep its values in saved registers on every evaluation */
static RBL_NOINLINE double brake_shrink(double ar, double p) { return pow(1.0 - pow(ar, p), 1.0 / p); }

/* (ellipse: 1 when the caller knows the braking exponent is 2, so that the evaluation makes no call) */
static inline int moto_sides_at(const rbl_vehicle *veh, double v, double gt, double ay, double f_eng, double *ax_max,
                                double *ax_min, rbl_limit *limit_max, rbl_limit *limit_min, int ellipse) {
    const rbl_vehicle_def *d = &veh->def;
    double m = d->mass, h = d->cog_height, b = d->cog_rear, hp = d->cop_height;
    double im = veh->inv_mass, ih = veh->inv_cog_height, iw = veh->inv_wheelbase;
    double fd = veh->drag_half * v * v;
    double frr = veh->rolling_mass * gt;
    double coast = -(fd + frr) * im;
    double r = ay / (d->mu_y * gt);
    double ar = fabs(r);
    if (gt < d->contact_min || ar > 1.0) {
        *ax_max = *ax_min = coast;
        *limit_max = *limit_min = gt < d->contact_min ? RBL_LIMIT_CONTACT : RBL_LIMIT_GRIP;
        return 0;
    }
    double k = sqrt(1.0 - r * r);
    double wb_m_gt = veh->wb_mass * gt; /* (w - b) m g~ */
    /* braking side */
    double s0 = (wb_m_gt + fd * hp) * ih - fd - frr;
    double fric = veh->mux_mass * gt;
    double fb0 = fric < s0 ? fric : s0;
    *limit_min = fric < s0 ? RBL_LIMIT_GRIP : RBL_LIMIT_STOPPIE;
    if (fb0 < 0.0) fb0 = 0.0;
    double p = d->brake_exponent;
    double shrink = ar >= 1.0 ? 0.0 : (ellipse || p == 2.0 ? k : brake_shrink(ar, p));
    double amin = -(fb0 * shrink + fd + frr) * im;
    *ax_min = amin;
    if (f_eng < 0.0) return 1;
    /* traction side; b g~/c = b sqrt(g~^2 + ay~^2) */
    double sq = sqrt(gt * gt + ay * ay);
    double c = gt / sq;
    double a_eng = (f_eng - fd - frr) * im;
    double a_wh = (b * sq - fd * hp * im) * ih;
    double mk = d->mu_x * k;
    double dd = 1.0 - mk * h * c * iw;
    double a_tr = dd > 0.0 ? (mk * (fd * hp * c + wb_m_gt) * iw - fd - frr) / (m * dd) : INFINITY;
    double amax = a_eng;
    rbl_limit lim = RBL_LIMIT_ENGINE;
    if (a_wh < amax) {
        amax = a_wh;
        lim = RBL_LIMIT_WHEELIE;
    }
    if (a_tr < amax) {
        amax = a_tr;
        lim = RBL_LIMIT_GRIP;
    }
    /* the coasting point always lies inside (the engine may be unable to hold it at top speed) */
    if (amax < amin) amax = amin;
    if (d->v_max > 0.0 && v >= d->v_max && amax > coast) {
        amax = coast > amin ? coast : amin;
        lim = RBL_LIMIT_TOP_SPEED;
    }
    *ax_max = amax;
    *limit_max = lim;
    return 1;
}

static int moto_sides(const rbl_vehicle *veh, double v, double gt, double ay, double f_eng, double *ax_max,
                      double *ax_min, rbl_limit *limit_max, rbl_limit *limit_min) {
    return moto_sides_at(veh, v, gt, ay, f_eng, ax_max, ax_min, limit_max, limit_min, 0);
}

/* 1 where the motorcycle's bounds at v need no call (the profile's inner loop): the braking ellipse (p = 2)
 * and, for the traction side (side > 0), a speed in the engine table's buckets. */
static inline int moto_call_free(const rbl_vehicle *veh, int side, double v) {
    return veh->call_free && (side <= 0 || (v >= 0.0 && v < veh->bucket_vmax));
}

static void bounds_motorcycle(const rbl_vehicle *veh, double v, double gt, double ay, rbl_bounds *o) {
    const rbl_vehicle_def *d = &veh->def;
    o->drag_force = veh->drag_half * v * v;
    o->rolling_force = d->rolling_coeff * d->mass * gt;
    o->engine_force = engine_force_at(veh, v, &o->gear, &o->engine_rpm);
    o->feasible = moto_sides(veh, v, gt, ay, o->engine_force, &o->ax_max, &o->ax_min, &o->limit_max, &o->limit_min);
    if (gt < d->contact_min)
        o->n_front = o->n_rear = 0.0;
    else
        rbl_vehicle_loads(veh, v, gt, o->ax_max, ay, &o->n_front, &o->n_rear);
}

/* TUM ggv point mass: ax_avail = ax_max(v) (1 - (|ay|/ay_max(v))^k)^(1/k); accelerating is capped by
 * ax_max_machines(v); drag = coeff v^2 / m is subtracted when accelerating and helps when braking. */
static void bounds_ggv(const rbl_vehicle *veh, double v, double ay, rbl_bounds *o) {
    const rbl_vehicle_def *d = &veh->def;
    double axm = rbl_interp1(d->ggv_v, d->ggv_ax_max, d->ggv_count, v);
    double aym = rbl_interp1(d->ggv_v, d->ggv_ay_max, d->ggv_count, v);
    double drag = d->ggv_drag_coeff * v * v / d->mass;
    o->drag_force = drag * d->mass;
    o->clamped = v > d->ggv_v[d->ggv_count - 1] || v < d->ggv_v[0];
    double ratio = fabs(ay) / aym;
    if (ratio > 1.0) {
        o->feasible = 0;
        o->ax_max = o->ax_min = -drag;
        o->limit_max = o->limit_min = RBL_LIMIT_GRIP;
        return;
    }
    o->feasible = 1;
    double kexp = d->ggv_exponent;
    double f = kexp == 1.0 ? 1.0 - ratio : pow(1.0 - pow(ratio, kexp), 1.0 / kexp);
    double tyre = axm * f;
    double mach = d->machines_count ? rbl_interp1(d->machines_v, d->machines_ax_max, d->machines_count, v) : INFINITY;
    o->limit_max = RBL_LIMIT_GRIP;
    double acc = tyre;
    if (mach < acc) {
        acc = mach;
        o->limit_max = RBL_LIMIT_ENGINE;
    }
    o->ax_max = acc - drag;
    o->ax_min = -tyre - drag;
    o->limit_min = RBL_LIMIT_GRIP;
    if (o->ax_max < o->ax_min) o->ax_max = o->ax_min;
    if (d->v_max > 0.0 && v >= d->v_max && o->ax_max > 0.0) {
        o->ax_max = 0.0 > o->ax_min ? 0.0 : o->ax_min;
        o->limit_max = RBL_LIMIT_TOP_SPEED;
    }
    o->n_front = o->n_rear = 0.5 * d->mass * d->gravity;
}

/* TUM diamond in the velocity frame (tumrt-sampling-3d SOURCE.md): with (p, ax_min, ax_max, ay_max)
 * bilinear in (V, g~) and scaled by (1 - margin):
 *   |ay~| <= ay_max,  |ax~| <= |ax_min| max(1 - min(|ay~|/ay_max, 1)^p, 1e-3)^(1/p),  ax~ <= ax_max.
 * Upstream pads the tables with a V = 0 row (copy of the first speed) and a g~ = 0 column
 * (1e-3 limits); we reproduce that by clamping in V and by blending toward 1e-3 below the first g~. */
static double table_vg(const rbl_gg_table *t, const double *val, double v, double g, double pad, int *clamped) {
    int cl = 0;
    double g0 = t->g[0];
    if (g < g0 && pad >= 0.0) {
        double at0 = rbl_interp2(t->v, t->v_count, t->g, t->g_count, val, v, g0, &cl);
        double f = g <= 0.0 ? 0.0 : g / g0;
        if (clamped) *clamped = 1;
        return pad + f * (at0 - pad);
    }
    double r = rbl_interp2(t->v, t->v_count, t->g, t->g_count, val, v, g, &cl);
    if (clamped) *clamped = cl && v > t->v[t->v_count - 1];
    return r;
}

/* The four diamond tables (p, ax_max, ax_min, ay_max) at (v, g) from one pair of axis look-ups: each value
 * bitwise what table_vg gives (p unpadded, the others padded toward 1e-3 below the first g~), at a quarter of
 * the searches (the envelope is most of a table vehicle's lap). *clamped as table_vg's for ax_max. */
static void diamond_vg(const rbl_gg_table *t, double v, double g, double out[4], int *clamped) {
    const double *val[4] = {t->exponent, t->ax_max, t->ax_min, t->ay_max};
    double g0 = t->g[0];
    size_t i, j, nx = t->v_count, ny = t->g_count;
    double fa, fb;
    /* below the first g~ the look-up clamps there (i = 0, frac = 0), as rbl_interp2 at g does */
    rbl_axis_locate(t->v, nx, v, &i, &fa);
    rbl_axis_locate(t->g, ny, g < g0 ? g0 : g, &j, &fb);
    size_t i1 = nx > 1 ? i + 1 : i, j1 = ny > 1 ? j + 1 : j;
    for (int k = 0; k < 4; ++k) {
        const double *tv = val[k];
        double v00 = tv[i * ny + j], v01 = tv[i * ny + j1], v10 = tv[i1 * ny + j], v11 = tv[i1 * ny + j1];
        out[k] = (1 - fa) * ((1 - fb) * v00 + fb * v01) + fa * ((1 - fb) * v10 + fb * v11);
    }
    if (g < g0) {
        double f = g <= 0.0 ? 0.0 : g / g0;
        for (int k = 1; k < 4; ++k) out[k] = 1e-3 + f * (out[k] - 1e-3);
        *clamped = 1;
    } else {
        *clamped = v > t->v[nx - 1];
    }
}

/* Polar form: the boundary point at angle alpha is (ax, ay) = rho (sin alpha, cos alpha). For a given ay~,
 * the accelerating bound lies at alpha in [0, pi/2] (ay >= 0) where rho cos(alpha) = ay~; bisection on
 * alpha, rho trilinear in (V, g~, alpha). */
static double polar_rho(const rbl_gg_table *t, double v, double g, double alpha, int *clamped) {
    return rbl_interp3(t->v, t->v_count, t->g, t->g_count, t->alpha, t->alpha_count, t->rho, v, g, alpha, clamped);
}

static double polar_ax(const rbl_gg_table *t, double v, double g, double ay_abs, int accel, double scale) {
    /* alpha from 0 (pure lateral) toward +pi/2 (traction) or -pi/2 (braking) */
    double lo = 0.0, hi = accel ? RBL_PI / 2 : -RBL_PI / 2;
    for (int it = 0; it < 60; ++it) {
        double mid = 0.5 * (lo + hi);
        double y = scale * polar_rho(t, v, g, mid, NULL) * cos(mid);
        if (y > ay_abs)
            lo = mid;
        else
            hi = mid;
    }
    double a = 0.5 * (lo + hi);
    return scale * polar_rho(t, v, g, a, NULL) * sin(a);
}

static void bounds_table(const rbl_vehicle *veh, double v, double gt, double ay, rbl_bounds *o) {
    const rbl_vehicle_def *d = &veh->def;
    const rbl_gg_table *t = &d->table;
    double scale = 1.0 - d->table_margin;
    int cl = 0;
    o->limit_max = o->limit_min = RBL_LIMIT_GRIP;
    if (t->form == RBL_TABLE_DIAMOND) {
        double tv[4];
        diamond_vg(t, v, gt, tv, &cl);
        double p = tv[0];
        double axmax = scale * tv[1];
        double axmin = scale * fabs(tv[2]);
        double aymax = scale * tv[3];
        o->clamped = cl;
        if (gt <= 0.0 || fabs(ay) > aymax) {
            o->feasible = 0;
            o->ax_max = o->ax_min = 0.0;
            o->limit_max = o->limit_min = gt <= 0.0 ? RBL_LIMIT_CONTACT : RBL_LIMIT_GRIP;
            return;
        }
        double ratio = fabs(ay) / aymax;
        double base = 1.0 - pow(ratio, p);
        if (base < 1e-3) base = 1e-3;
        double cap = axmin * pow(base, 1.0 / p);
        o->feasible = 1;
        o->ax_min = -cap;
        o->ax_max = axmax < cap ? axmax : cap;
        o->limit_max = axmax < cap ? RBL_LIMIT_ENGINE : RBL_LIMIT_GRIP;
    } else {
        int c2 = 0;
        double ymax = scale * polar_rho(t, v, gt, 0.0, &c2);
        o->clamped = c2;
        if (gt <= 0.0 || fabs(ay) > ymax) {
            o->feasible = 0;
            o->ax_max = o->ax_min = 0.0;
            o->limit_max = o->limit_min = gt <= 0.0 ? RBL_LIMIT_CONTACT : RBL_LIMIT_GRIP;
            return;
        }
        o->feasible = 1;
        o->ax_max = polar_ax(t, v, gt, fabs(ay), 1, scale);
        o->ax_min = polar_ax(t, v, gt, fabs(ay), 0, scale);
        if (o->ax_max < o->ax_min) o->ax_max = o->ax_min;
    }
    if (d->v_max > 0.0 && v >= d->v_max && o->ax_max > 0.0) {
        o->ax_max = 0.0 > o->ax_min ? 0.0 : o->ax_min;
        o->limit_max = RBL_LIMIT_TOP_SPEED;
    }
    o->n_front = o->n_rear = 0.0;
}

void rbl_vehicle_bounds(const rbl_vehicle *veh, double v, double g_tilde, double ay_tilde, rbl_bounds *out) {
    assert(veh && out);
    memset(out, 0, sizeof *out);
    switch (veh->def.kind) {
    case RBL_VEHICLE_MOTORCYCLE: bounds_motorcycle(veh, v, g_tilde, ay_tilde, out); break;
    case RBL_VEHICLE_GGV: bounds_ggv(veh, v, ay_tilde, out); break;
    case RBL_VEHICLE_GG_TABLE: bounds_table(veh, v, g_tilde, ay_tilde, out); break;
    }
}

/* The general case of rbl_vehicle_ax_bound: out of line, so that the common one below makes no call and keeps its
 * values in registers (it is most of a motorcycle's lap). */
static RBL_NOINLINE double ax_bound_general(const rbl_vehicle *veh, int side, double v, double g_tilde, double ay_tilde,
                                            rbl_limit *limit, int *feasible, int *clamped) {
    if (veh->def.kind == RBL_VEHICLE_MOTORCYCLE) {
        double f = side > 0 ? engine_force_at(veh, v, NULL, NULL) : -1.0;
        double amax = 0.0, amin = 0.0;
        rbl_limit lmax = RBL_LIMIT_NONE, lmin = RBL_LIMIT_NONE;
        int feas = moto_sides(veh, v, g_tilde, ay_tilde, f, &amax, &amin, &lmax, &lmin);
        if (feasible) *feasible = feas;
        if (clamped) *clamped = 0;
        if (limit) *limit = side > 0 ? lmax : lmin;
        return side > 0 ? amax : amin;
    }
    rbl_bounds b;
    rbl_vehicle_bounds(veh, v, g_tilde, ay_tilde, &b);
    if (feasible) *feasible = b.feasible;
    if (clamped) *clamped = b.clamped;
    if (limit) *limit = side > 0 ? b.limit_max : b.limit_min;
    return side > 0 ? b.ax_max : b.ax_min;
}

double rbl_vehicle_ax_bound(const rbl_vehicle *veh, int side, double v, double g_tilde, double ay_tilde,
                            rbl_limit *limit, int *feasible, int *clamped) {
    if (!moto_call_free(veh, side, v)) return ax_bound_general(veh, side, v, g_tilde, ay_tilde, limit, feasible, clamped);
    /* the general case's motorcycle branch, with the engine force from the buckets and the ellipse's shrink: the
     * same numbers */
    double f = side > 0 ? engine_bucket_force(veh, v, NULL, NULL) : -1.0;
    double amax = 0.0, amin = 0.0;
    rbl_limit lmax = RBL_LIMIT_NONE, lmin = RBL_LIMIT_NONE;
    int feas = moto_sides_at(veh, v, g_tilde, ay_tilde, f, &amax, &amin, &lmax, &lmin, 1);
    if (feasible) *feasible = feas;
    if (clamped) *clamped = 0;
    if (limit) *limit = side > 0 ? lmax : lmin;
    return side > 0 ? amax : amin;
}

void rbl_vehicle_ax_range(const rbl_vehicle *veh, double v, double g_tilde, double ay_tilde, double *ax_min,
                          double *ax_max, rbl_limit *limit_min, rbl_limit *limit_max, int *feasible, int *clamped) {
    rbl_limit lmax = RBL_LIMIT_NONE, lmin = RBL_LIMIT_NONE;
    int feas, cl = 0;
    if (moto_call_free(veh, 1, v)) {
        /* the braking side does not depend on the engine force: one moto_sides gives both (here without a call,
         * as in rbl_vehicle_ax_bound) */
        double f = engine_bucket_force(veh, v, NULL, NULL);
        feas = moto_sides_at(veh, v, g_tilde, ay_tilde, f, ax_max, ax_min, &lmax, &lmin, 1);
    } else if (veh->def.kind == RBL_VEHICLE_MOTORCYCLE) {
        double f = engine_force_at(veh, v, NULL, NULL);
        feas = moto_sides(veh, v, g_tilde, ay_tilde, f, ax_max, ax_min, &lmax, &lmin);
    } else {
        rbl_bounds b;
        rbl_vehicle_bounds(veh, v, g_tilde, ay_tilde, &b);
        *ax_max = b.ax_max;
        *ax_min = b.ax_min;
        lmax = b.limit_max;
        lmin = b.limit_min;
        feas = b.feasible;
        cl = b.clamped;
    }
    if (limit_min) *limit_min = lmin;
    if (limit_max) *limit_max = lmax;
    if (feasible) *feasible = feas;
    if (clamped) *clamped = cl;
}

/* The lateral margin of the envelope (tables, ggv): ay_max(V, g~) - |ay~|, and g~ itself where it is smaller
 * (no contact below 0). Continuous in V; >= 0 exactly where rbl_vehicle_bounds calls the state feasible. */
static double lateral_margin(const rbl_vehicle *veh, double v, double g, double ay) {
    const rbl_vehicle_def *d = &veh->def;
    if (d->kind == RBL_VEHICLE_GGV) return rbl_interp1(d->ggv_v, d->ggv_ay_max, d->ggv_count, v) - fabs(ay);
    const rbl_gg_table *t = &d->table;
    double scale = 1.0 - d->table_margin;
    if (g <= 0.0) return g;
    double ymax = t->form == RBL_TABLE_DIAMOND ? scale * table_vg(t, t->ay_max, v, g, 1e-3, NULL)
                                               : scale * polar_rho(t, v, g, 0.0, NULL);
    double m = ymax - fabs(ay);
    return m < g ? m : g;
}

static double path_margin(const rbl_vehicle *veh, const rbl_path_point *pt, double v) {
    double u = v * v;
    return lateral_margin(veh, v, pt->g_nu + u * pt->kappa_n, u * pt->kappa_g - pt->g_b);
}

/* Feasibility of a path point at speed v (tables, ggv): a non-empty ax interval. */
static int path_feasible(const rbl_vehicle *veh, const rbl_path_point *pt, double v) {
    double u = v * v;
    const rbl_vehicle_def *d = &veh->def;
    if (d->kind == RBL_VEHICLE_GG_TABLE && d->table.form == RBL_TABLE_DIAMOND) {
        /* the diamond's feasibility is its lateral limit alone (bounds_table's test, without the ax side's
         * two pow calls: the speed limit's search asks it at every step) */
        double g = pt->g_nu + u * pt->kappa_n, ay = u * pt->kappa_g - pt->g_b;
        const rbl_gg_table *t = &d->table;
        double aymax = (1.0 - d->table_margin) * table_vg(t, t->ay_max, v, g, 1e-3, NULL);
        return !(g <= 0.0 || fabs(ay) > aymax);
    }
    rbl_bounds b;
    rbl_vehicle_bounds(veh, v, pt->g_nu + u * pt->kappa_n, u * pt->kappa_g - pt->g_b, &b);
    return b.feasible;
}

/* §3.5 speed limit. Motorcycle: |ay~| <= mu_y g~ is linear in u = V^2:
 *   side +:  u (kappa_g - mu_y kappa_n) <= mu_y g_nu + g_b
 *   side -:  u (-kappa_g - mu_y kappa_n) <= mu_y g_nu - g_b
 *   contact: kappa_n < 0:  u <= (g_nu - g~_min)/(-kappa_n)
 * Tables: bisection on the largest feasible V below v_cap. */
double rbl_vehicle_speed_limit(const rbl_vehicle *veh, const rbl_path_point *pt, double v_cap, rbl_limit *limit) {
    const rbl_vehicle_def *d = &veh->def;
    double cap = v_cap;
    rbl_limit lim = RBL_LIMIT_NONE;
    if (d->v_max > 0.0 && d->v_max < cap) {
        cap = d->v_max;
        lim = RBL_LIMIT_TOP_SPEED;
    }
    if (d->kind == RBL_VEHICLE_MOTORCYCLE) {
        /* the limiter in top gear is a speed cap: beyond it there is no drive force at all, and a bang-bang
         * right-hand side there would make the integrators chatter */
        if (d->gear_count > 0 && d->torque_count > 0 && veh->v_limiter < cap) {
            cap = veh->v_limiter;
            lim = RBL_LIMIT_TOP_SPEED;
        }
        double umax = cap * cap;
        double c1 = pt->kappa_g - d->mu_y * pt->kappa_n, r1 = d->mu_y * pt->g_nu + pt->g_b;
        double c2 = -pt->kappa_g - d->mu_y * pt->kappa_n, r2 = d->mu_y * pt->g_nu - pt->g_b;
        if (c1 > 0.0) {
            double u = r1 > 0.0 ? r1 / c1 : 0.0;
            if (u < umax) {
                umax = u;
                lim = RBL_LIMIT_GRIP;
            }
        } else if (r1 < 0.0) {
            umax = 0.0;
            lim = RBL_LIMIT_GRIP;
        }
        if (c2 > 0.0) {
            double u = r2 > 0.0 ? r2 / c2 : 0.0;
            if (u < umax) {
                umax = u;
                lim = RBL_LIMIT_GRIP;
            }
        } else if (r2 < 0.0) {
            umax = 0.0;
            lim = RBL_LIMIT_GRIP;
        }
        if (pt->kappa_n < 0.0) {
            double u = (pt->g_nu - d->contact_min) / (-pt->kappa_n);
            if (u < 0.0) u = 0.0;
            if (u < umax) {
                umax = u;
                lim = RBL_LIMIT_CONTACT;
            }
        }
        if (limit) *limit = lim;
        return sqrt(umax);
    }
    if (path_feasible(veh, pt, cap)) {
        if (limit) *limit = lim;
        return cap;
    }
    double lo = 0.0, hi = cap;
    if (!path_feasible(veh, pt, 1e-3)) {
        if (limit) *limit = RBL_LIMIT_GRIP;
        return 0.0;
    }
    /* the margin changes sign in (lo, hi): regula falsi with the Illinois modification (a few evaluations
     * instead of a bisection's 40), kept to the feasible side */
    double flo = path_margin(veh, pt, lo), fhi = path_margin(veh, pt, hi);
    int side = 0;
    for (int it = 0; it < 100 && hi - lo > 1e-10 * (1.0 + hi); ++it) {
        double mid = flo > 0.0 && fhi < 0.0 ? (lo * fhi - hi * flo) / (fhi - flo) : 0.5 * (lo + hi);
        if (!(mid > lo && mid < hi)) mid = 0.5 * (lo + hi);
        double fm = path_margin(veh, pt, mid);
        if (fm >= 0.0 && path_feasible(veh, pt, mid)) {
            lo = mid;
            flo = fm;
            if (side == -1) fhi *= 0.5;
            side = -1;
        } else {
            hi = mid;
            fhi = fm < 0.0 ? fm : -1e-300;
            if (side == 1) flo *= 0.5;
            side = 1;
        }
    }
    if (limit) {
        double u = lo * lo;
        *limit = pt->g_nu + u * pt->kappa_n <= 0.0 ? RBL_LIMIT_CONTACT : RBL_LIMIT_GRIP;
    }
    return lo;
}

/* §4.1/4.3: J_r(V) = beta0_r / max(V, v_min) + beta1_r, |J| floored at jerk_floor (signs kept). */
void rbl_vehicle_jerk(const rbl_vehicle *veh, double v, double *j_xa, double *j_xd, double *j_y) {
    const rbl_vehicle_def *d = &veh->def;
    double ve = v > d->jerk_v_min ? v : d->jerk_v_min;
    /* only the limits asked for (the profile asks one at a time, several times per station: a division each) */
    if (j_xa) {
        double xa = d->jerk_beta0_xa / ve + d->jerk_beta1_xa;
        *j_xa = xa < d->jerk_floor ? d->jerk_floor : xa;
    }
    if (j_xd) {
        double xd = d->jerk_beta0_xd / ve + d->jerk_beta1_xd;
        *j_xd = xd > -d->jerk_floor ? -d->jerk_floor : xd;
    }
    if (j_y) {
        double y = d->jerk_beta0_y / ve + d->jerk_beta1_y;
        *j_y = y < d->jerk_floor ? d->jerk_floor : y;
    }
}
/* The speed where V^2 a = J_y(V), a = |kappa_g'| > 0. J_y = max(b0 / max(V, v_min) + b1, floor) does not rise
 * with V, so f(V) = a V^2 - J_y(V) increases and has one root: on the hyperbolic branch it solves the cubic
 * a V^3 - b1 V - b0 = 0 (its largest real root, in closed form), on the flat branches V = sqrt(J / a); the
 * one consistent with its branch gets a Newton step. */
double rbl_vehicle_lateral_jerk_speed(const rbl_vehicle *veh, double a, double v_cap) {
    const rbl_vehicle_def *d = &veh->def;
    double jy;
    rbl_vehicle_jerk(veh, v_cap, NULL, NULL, &jy);
    if (!(a > 0.0) || v_cap * v_cap * a <= jy) return v_cap;
    double b0 = d->jerk_beta0_y, b1 = d->jerk_beta1_y, vmin = d->jerk_v_min, fl = d->jerk_floor;
    /* hyperbolic branch: t^3 + p t + q = 0 with p = -b1 / a, q = -b0 / a */
    double p = -b1 / a, q = -b0 / a, disc = q * q / 4.0 + p * p * p / 27.0;
    double t;
    if (disc >= 0.0) {
        double r = sqrt(disc);
        t = cbrt(-q / 2.0 + r) + cbrt(-q / 2.0 - r);
    } else {
        double m = 2.0 * sqrt(-p / 3.0);
        double arg = 3.0 * q / (p * m);
        arg = arg > 1.0 ? 1.0 : (arg < -1.0 ? -1.0 : arg);
        t = m * cos(acos(arg) / 3.0); /* the largest of the three */
    }
    /* the branch each candidate belongs to decides (J_y is continuous, so exactly one is consistent) */
    double best;
    double jmin = b0 / (vmin > 0.0 ? vmin : 1e-9) + b1; /* J_y below v_min, before the floor */
    if (t >= vmin && b0 / t + b1 >= fl)
        best = t;
    else if (jmin >= fl && sqrt(jmin / a) <= vmin)
        best = sqrt(jmin / a);
    else
        best = sqrt(fl / a);
    { /* one Newton step against the closed form's round-off: f' = 2 a V - dJ_y/dV */
        double j1, h = 1e-7 * best;
        rbl_vehicle_jerk(veh, best, NULL, NULL, &jy);
        rbl_vehicle_jerk(veh, best + h, NULL, NULL, &j1);
        double f = a * best * best - jy, df = 2.0 * a * best - (j1 - jy) / h;
        if (df > 0.0) best -= f / df;
    }
    /* the feasible side */
    rbl_vehicle_jerk(veh, best, NULL, NULL, &jy);
    if (best * best * a > jy) best *= 1.0 - 1e-12;
    return best < v_cap ? best : v_cap;
}


/* §3.6: along each ray alpha~, the largest rho with ax~ = rho g cos(alpha~), ay~ = rho g sin(alpha~) inside
 * [ax_min, ax_max](V, g~, ay~); bisection on rho in [0, 1.6 g~/g]. Not star-shaped (origin outside): 0. */
void rbl_vehicle_polar(const rbl_vehicle *veh, double v, double g_tilde, const double *alpha, size_t alpha_count,
                       double *rho) {
    double g = veh->def.gravity;
    rbl_bounds b;
    rbl_vehicle_bounds(veh, v, g_tilde, 0.0, &b);
    int origin = b.feasible && b.ax_min <= 0.0 && b.ax_max >= 0.0;
    double rho_hi = 1.6 * g_tilde / g;
    if (rho_hi < 1.6) rho_hi = 1.6;
    /* every envelope here is symmetric in ay~: on a symmetric angle grid compute one half and mirror it */
    int sym = alpha_count > 2;
    for (size_t i = 0; i < alpha_count && sym; ++i) sym = fabs(alpha[i] + alpha[alpha_count - 1 - i]) < 1e-12;
    for (size_t i = 0; i < alpha_count; ++i) {
        if (!origin) {
            rho[i] = 0.0;
            continue;
        }
        if (sym && i > (alpha_count - 1) / 2) {
            rho[i] = rho[alpha_count - 1 - i];
            continue;
        }
        double ca = cos(alpha[i]), sa = sin(alpha[i]);
        double lo = 0.0, hi = rho_hi;
        for (int it = 0; it < 32; ++it) { /* 1.6 g / 2^32: 4e-10 g */
            double mid = 0.5 * (lo + hi);
            double ax = mid * g * ca, ay = mid * g * sa;
            rbl_vehicle_bounds(veh, v, g_tilde, ay, &b);
            int in = b.feasible && ax <= b.ax_max + 1e-12 && ax >= b.ax_min - 1e-12;
            if (in)
                lo = mid;
            else
                hi = mid;
        }
        rho[i] = lo;
    }
}
