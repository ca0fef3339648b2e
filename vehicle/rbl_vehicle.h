/* vehicle/: the generalised quasi-steady-state motorcycle model and its g-g-g envelope (docs/model.md §3, §4),
 * plus imported envelopes (TUM g-g-g tables, §3.7) and the point-mass "ggv" form of TUM's
 * trajectory_planning_helpers.
 *
 * Definition -> compiled model: fill an rbl_vehicle_def (rbl_vehicle_def_default() gives the Supersport
 * bike of docs/model.md §6 Table 1 and §4.1 Table 2), or load one from YAML, validate it once, then
 * rbl_vehicle_create() an immutable rbl_vehicle that every query only reads.
 *
 * All quantities are SI. Apparent accelerations follow docs/model.md §3.1 (z down, y to the rider's right):
 * ax~ along the velocity, ay~ to the right, g~ the apparent vertical acceleration (g on flat ground). */
#ifndef RBL_VEHICLE_H
#define RBL_VEHICLE_H

#include <stddef.h>

#include "rbl_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The most gears of a motorcycle definition. */
#define RBL_VEHICLE_MAX_GEARS 10
/* The most points of a torque table. */
#define RBL_VEHICLE_MAX_TORQUE 64
/* The most speed points of a ggv table (and of its machine limits). */
#define RBL_VEHICLE_MAX_GGV 64

/* What a vehicle definition describes. */
typedef enum rbl_vehicle_kind {
    RBL_VEHICLE_MOTORCYCLE = 0, /* the physical QSS model of §3.3-3.5 */
    RBL_VEHICLE_GG_TABLE,       /* an imported g-g-g table (§3.7) */
    RBL_VEHICLE_GGV             /* TUM's point-mass ggv form */
} rbl_vehicle_kind;

/* Which limit is active; also the profile's "limit" channel (the numbers are written to files: do not
 * reorder). */
typedef enum rbl_limit {
    RBL_LIMIT_NONE = 0,
    RBL_LIMIT_GRIP,      /* tyre friction (ellipse, cornering, rear traction, braking friction) */
    RBL_LIMIT_ENGINE,    /* engine force through the best gear */
    RBL_LIMIT_WHEELIE,   /* front load N_f = 0 */
    RBL_LIMIT_STOPPIE,   /* rear load N_r = 0 */
    RBL_LIMIT_JERK,      /* a jerk limit of §4 */
    RBL_LIMIT_TOP_SPEED, /* a speed cap (v_max of the vehicle file) */
    RBL_LIMIT_CONTACT,   /* g~ below g~_min: airborne */
    RBL_LIMIT_COUNT      /* the number of limits (not a limit) */
} rbl_limit;

/* Printable lower-case name ("grip", "engine", ...): a static string, never NULL; "unknown" out of range. */
const char *rbl_limit_name(rbl_limit limit);

/* TUM's table forms (§3.7). */
typedef enum rbl_table_form {
    RBL_TABLE_DIAMOND = 0, /* ax_max, ax_min, ay_max, gg_exponent per (V, g~) */
    RBL_TABLE_POLAR        /* rho(V, g~, alpha), point at ax = rho sin(alpha), ay = rho cos(alpha) */
} rbl_table_form;

/* An imported g-g-g table: malloc'd arrays, owned by the definition once loaded (free with
 * rbl_vehicle_def_free, or rbl_gg_table_free for a table loaded on its own); the arrays of the unused form
 * are NULL. */
typedef struct rbl_gg_table {
    rbl_table_form form;  /* which arrays below are used */
    size_t v_count, g_count, alpha_count; /* points on the speed, g~ and angle axes (alpha_count 0 in the diamond form) */
    double *v;      /* v_count speeds, m/s, increasing */
    double *g;      /* g_count apparent vertical accelerations, m/s^2, increasing */
    double *alpha;  /* alpha_count angles, rad, increasing (polar form) */
    double *rho;    /* [v][g][alpha], m/s^2 (polar form) */
    double *ax_max; /* [v][g], m/s^2 (diamond form) */
    double *ax_min; /* [v][g], m/s^2, negative */
    double *ay_max; /* [v][g], m/s^2 */
    double *exponent; /* [v][g], dimensionless */
} rbl_gg_table;

/* The vehicle definition: plain data, all SI; fill it from rbl_vehicle_def_default() or
 * rbl_vehicle_def_load(). Only the fields of its kind are used. It owns its table's arrays (free with
 * rbl_vehicle_def_free); a copy of the struct shares them, so free exactly one copy. */
typedef struct rbl_vehicle_def {
    rbl_vehicle_kind kind; /* which model the fields describe */
    char name[64];         /* for reports; NUL-terminated */
    double gravity; /* m/s^2 */

    /* --- motorcycle (Table 1) --- */
    double mass;          /* kg, bike + rider */
    double wheelbase;     /* m, w */
    double cog_rear;      /* m, b: horizontal CoG distance from the rear contact */
    double cog_height;    /* m, h */
    double cop_height;    /* m, h_p: centre of pressure height */
    double rolling_coeff; /* f_w, dimensionless */
    double drag_area;     /* m^2, C_d A */
    double air_density;   /* kg/m^3 */
    double mu_x, mu_y;    /* tyre friction coefficients */
    double brake_exponent; /* p of the semi-empirical braking ellipse, §3.5 */
    double contact_min;   /* m/s^2, g~_min below which the bike is airborne (0.05 g) */

    /* --- powertrain (§3.4) --- */
    double primary_ratio; /* i_p */
    double final_ratio;   /* i_s */
    double wheel_radius;  /* m, r_t */
    double efficiency;    /* eta_t */
    double torque_scale;  /* multiplies the torque table */
    size_t gear_count;    /* gears listed in gear_ratio, 1 .. RBL_VEHICLE_MAX_GEARS */
    int first_gear;       /* number of the first listed gear (2: gear 1 excluded, as [BP24]) */
    double gear_ratio[RBL_VEHICLE_MAX_GEARS]; /* i_g of each listed gear, decreasing, > 0 */
    size_t torque_count;  /* points of the torque table, 2 .. RBL_VEHICLE_MAX_TORQUE */
    double torque_rpm[RBL_VEHICLE_MAX_TORQUE]; /* rpm, increasing; first = n_min, last = limiter */
    double torque_nm[RBL_VEHICLE_MAX_TORQUE];  /* N m at the rear wheel side of the gearbox input */

    /* --- jerk limits (§4.1, Table 2): J(V) = beta0 / V + beta1, in 1/s^2 per unit s --- */
    double jerk_beta0_xa, jerk_beta1_xa; /* J_xa (> 0, rising A): beta0 in m/s^3, beta1 in 1/s^2 */
    double jerk_beta0_xd, jerk_beta1_xd; /* J_xd (< 0, falling A): beta0 in m/s^3, beta1 in 1/s^2 */
    double jerk_beta0_y, jerk_beta1_y;   /* J_y (> 0, |d ay/ds|): beta0 in m/s^3, beta1 in 1/s^2 */
    double jerk_v_min; /* m/s: limits evaluated at max(V, jerk_v_min) */
    double jerk_floor; /* 1/s^2: |J| floored here */

    /* --- body, for the boundary check and margins --- */
    double body_length, body_width, body_height; /* m */
    double safety_margin;                        /* m, added to half the width */
    double v_max;                                /* m/s, speed cap; 0 = none */

    /* --- imported table (RBL_VEHICLE_GG_TABLE) --- */
    rbl_gg_table table;  /* the table (owned, see rbl_gg_table) */
    double table_margin; /* TUM's gg_margin: ax_max, ax_min, ay_max scaled by (1 - margin), in [0, 1) */

    /* --- ggv point mass (RBL_VEHICLE_GGV) --- */
    size_t ggv_count;     /* speed points of the ggv table */
    double ggv_v[RBL_VEHICLE_MAX_GGV], ggv_ax_max[RBL_VEHICLE_MAX_GGV], ggv_ay_max[RBL_VEHICLE_MAX_GGV]; /* m/s, m/s^2, m/s^2 */
    size_t machines_count; /* speed points of the machine (engine) acceleration limit; 0: none */
    double machines_v[RBL_VEHICLE_MAX_GGV], machines_ax_max[RBL_VEHICLE_MAX_GGV]; /* m/s, m/s^2 */
    double ggv_exponent;  /* k of the diamond/ellipse */
    double ggv_drag_coeff; /* kg/m: drag deceleration = coeff v^2 / mass */
} rbl_vehicle_def;

/* The Supersport bike of docs/model.md §6 Table 1, §4.1 Table 2 and the §3.4 torque curve. */
rbl_vehicle_def rbl_vehicle_def_default(void);

/* Check every field's range (RBL_ERR_VALUE); the error names the field (e.g. "engine.torque_nm[3] = -12"),
 * with file used as the message's file (may be NULL). */
rbl_status rbl_vehicle_def_validate(const rbl_vehicle_def *def, const char *file, rbl_error *err);

/* Load a YAML vehicle file (docs/vehicle-file.md) into *def (overwritten, starting from the defaults) and
 * validate it. Tables it references are resolved relative to the file and loaded (.npy or CSV) into
 * def->table. The caller frees def with rbl_vehicle_def_free, also after a failure. Unknown keys,
 * missing keys and bad values are errors naming the file and key. */
rbl_status rbl_vehicle_def_load(const char *path, rbl_vehicle_def *def, rbl_error *err);

/* Free the table arrays a loaded definition owns (and clear them); def may be NULL; harmless on a
 * definition without a table. */
void rbl_vehicle_def_free(rbl_vehicle_def *def);

/* Load TUM's g-g-g table from a directory of .npy files (v_list, g_list, alpha_list, rho, ax_max, ax_min,
 * ay_max, gg_exponent) or from the derived CSV (DERIVED_*_limits.csv for the diamond form,
 * DERIVED_*_rho.csv for the polar form). table is overwritten; the caller frees it with rbl_gg_table_free
 * (also after a failure). */
rbl_status rbl_gg_table_load(const char *path, rbl_table_form form, rbl_gg_table *table, rbl_error *err);
/* Free a table's arrays and zero it; table may be NULL. */
void rbl_gg_table_free(rbl_gg_table *table);

/* Read a NumPy .npy file of little-endian float64 (C order); *data is malloc'd (the caller frees it with
 * free(); NULL on failure), shape[] gets up to 4 dimensions, *ndim their count. */
rbl_status rbl_npy_read(const char *path, double **data, size_t shape[4], size_t *ndim, rbl_error *err);

/* A compiled vehicle (opaque): made by rbl_vehicle_create, released by rbl_vehicle_destroy. Immutable, so
 * one vehicle may be queried by many threads and profiles at once. */
typedef struct rbl_vehicle rbl_vehicle;

/* Compile a definition that rbl_vehicle_def_validate accepted (copied, tables deep-copied: def may be freed
 * right after). Returns the new vehicle, which the caller destroys, or NULL when out of memory. */
rbl_vehicle *rbl_vehicle_create(const rbl_vehicle_def *def);
/* Free a vehicle; veh may be NULL. Profiles using it must be destroyed first. */
void rbl_vehicle_destroy(rbl_vehicle *veh);
/* The vehicle's own copy of its definition, owned by the vehicle and valid while it lives. */
const rbl_vehicle_def *rbl_vehicle_get_def(const rbl_vehicle *veh);

/* Longitudinal bounds at one state (§3.5; §3.7 for tables). */
typedef struct rbl_bounds {
    double ax_max, ax_min; /* m/s^2, apparent (ax~); the coasting point when infeasible */
    rbl_limit limit_max, limit_min; /* the limit active at each bound */
    int feasible;          /* 0 when g~ < g~_min (contact) or |ay~| beyond the lateral limit */
    int clamped;           /* imported table queried outside its grid */
    int gear;              /* gear number used for the engine force (motorcycle), else 0 */
    double engine_rpm;     /* rpm in that gear (motorcycle), else 0 */
    double engine_force;   /* N at the contact, F_eng(V) */
    double drag_force;     /* N */
    double rolling_force;  /* N */
    double n_front, n_rear; /* N: vertical loads at ax~ = ax_max (motorcycle; 0 without contact); ggv: m g / 2
                             * each; tables: 0 */
} rbl_bounds;

/* Bounds for speed v (m/s, >= 0), apparent vertical acceleration g_tilde and lateral ay_tilde (m/s^2, > 0
 * to the right; the envelopes are symmetric in it) into *out. Never fails: an infeasible state gives
 * feasible = 0 and both bounds at the coasting point. */
void rbl_vehicle_bounds(const rbl_vehicle *veh, double v, double g_tilde, double ay_tilde, rbl_bounds *out);

/* One side of the bounds (side > 0: ax_max, else ax_min) with its active limit and the feasible and clamped
 * flags (each output may be NULL): the same numbers as rbl_vehicle_bounds, without the loads, the engine
 * details and the other side. The speed profile's passes call this. */
double rbl_vehicle_ax_bound(const rbl_vehicle *veh, int side, double v, double g_tilde, double ay_tilde,
                            rbl_limit *limit, int *feasible, int *clamped);

/* Both sides of the bounds at one state in one evaluation: bitwise rbl_vehicle_ax_bound's ax_max (side > 0) and
 * ax_min (side < 0) with their limits and flags (ax_min, ax_max required; limit_min, limit_max, feasible, clamped
 * may be NULL; feasible and clamped are the same for both sides). For the speed profile's apex states, where it
 * needs both. */
void rbl_vehicle_ax_range(const rbl_vehicle *veh, double v, double g_tilde, double ay_tilde, double *ax_min,
                          double *ax_max, rbl_limit *limit_min, rbl_limit *limit_max, int *feasible, int *clamped);

/* Vertical loads (N_f, N_r, in N; both outputs required) at a given apparent state (m/s, m/s^2), by the
 * pitch balance of docs/model.md §3.3 for the motorcycle; other kinds split m g~ equally. g_tilde must be > 0. */
void rbl_vehicle_loads(const rbl_vehicle *veh, double v, double g_tilde, double ax_tilde, double ay_tilde,
                       double *n_front, double *n_rear);

/* Drag + rolling resistance deceleration (m/s^2, >= 0) at v (m/s) and g~ (m/s^2): the coasting point is
 * -this. 0 for imported tables, whose drag is inside the table. */
double rbl_vehicle_resistance(const rbl_vehicle *veh, double v, double g_tilde);

/* Engine force F_eng(V) of the motorcycle's powertrain through the best gear (N, >= 0; 0 above the limiter
 * in top gear), with the gear number (0: none) and engine rpm (gear and rpm may be NULL). For a motorcycle
 * only: other kinds keep their drive inside the envelope. */
double rbl_vehicle_engine_force(const rbl_vehicle *veh, double v, int *gear, double *rpm);

/* Coefficients of a fixed path at one station (docs/model.md §2.2): ay~ = V^2 kappa_g - g_b and
 * g~ = g_nu + V^2 kappa_n (the ẇ term, when used, is folded in by the caller). */
typedef struct rbl_path_point {
    double kappa_g; /* 1/m, geodesic path curvature, > 0 right-hand */
    double kappa_n; /* 1/m, normal path curvature, > 0 in sags */
    double g_b;     /* m/s^2, gravity along the path's lateral (right) axis */
    double g_nu;    /* m/s^2, gravity along the road normal (down) */
} rbl_path_point;

/* The cornering speed limit (§3.5 closed form for the motorcycle; the largest V with a non-empty
 * envelope for tables): V_lim in m/s, capped at v_cap (m/s, > 0), at the vehicle's v_max and, for the
 * motorcycle, at the limiter speed in top gear. *limit (limit may be NULL) says which bound is active:
 * grip, contact or top speed (a cap). 0 when no speed is admissible. */
double rbl_vehicle_speed_limit(const rbl_vehicle *veh, const rbl_path_point *pt, double v_cap, rbl_limit *limit);

/* Jerk limits at speed v (m/s) (§4): J_xa > 0, J_xd < 0, J_y > 0 in 1/s^2 (per metre of s), with the §4.3
 * clamps; each output may be NULL. */
void rbl_vehicle_jerk(const rbl_vehicle *veh, double v, double *j_xa, double *j_xd, double *j_y);

/* The speed V (m/s) at or below v_cap where V^2 a = J_y(V) (a = |kappa_g'| in 1/m^2, >= 0): the Level-1
 * lateral-jerk speed cap V_jy of docs/model.md §5.1. v_cap when a is zero or the cap does not bind. */
double rbl_vehicle_lateral_jerk_speed(const rbl_vehicle *veh, double a, double v_cap);

/* The polar envelope rho~_max(alpha~) (§3.6, rho normalised by standard g, alpha~ = atan2(ay~, ax~) in rad)
 * for one (V, g~), into the caller's rho[alpha_count] for the angles alpha[alpha_count]. Infeasible rays,
 * and every ray where the origin is outside the envelope, give 0. */
void rbl_vehicle_polar(const rbl_vehicle *veh, double v, double g_tilde, const double *alpha, size_t alpha_count,
                       double *rho);

#ifdef __cplusplus
}
#endif
#endif
