/* vehicle/: the generalised quasi-steady-state motorcycle model and its g-g-g envelope (MODEL.md §3, §4),
 * plus imported envelopes (TUM g-g-g tables, §3.7) and the point-mass "ggv" form of TUM's
 * trajectory_planning_helpers.
 *
 * Definition -> compiled model: fill an rbl_vehicle_def (rbl_vehicle_def_default() gives the Supersport
 * bike of MODEL.md §6 Table 1 and §4.1 Table 2), or load one from YAML, validate it once, then
 * rbl_vehicle_create() an immutable rbl_vehicle that every query only reads.
 *
 * All quantities are SI. Apparent accelerations follow MODEL.md §3.1 (z down, y to the rider's right):
 * ax~ along the velocity, ay~ to the right, g~ the apparent vertical acceleration (g on flat ground). */
#ifndef RBL_VEHICLE_H
#define RBL_VEHICLE_H

#include <stddef.h>

#include "rbl_status.h"

#ifdef __cplusplus
extern "C" {
#endif

#define RBL_VEHICLE_MAX_GEARS 10
#define RBL_VEHICLE_MAX_TORQUE 64
#define RBL_VEHICLE_MAX_GGV 64

typedef enum rbl_vehicle_kind {
    RBL_VEHICLE_MOTORCYCLE = 0, /* the physical QSS model of §3.3-3.5 */
    RBL_VEHICLE_GG_TABLE,       /* an imported g-g-g table (§3.7) */
    RBL_VEHICLE_GGV             /* TUM's point-mass ggv form */
} rbl_vehicle_kind;

/* Which limit is active; also used for the profile's "active limit" channel. */
typedef enum rbl_limit {
    RBL_LIMIT_NONE = 0,
    RBL_LIMIT_GRIP,      /* tyre friction (ellipse, cornering, rear traction, braking friction) */
    RBL_LIMIT_ENGINE,    /* engine force through the best gear */
    RBL_LIMIT_WHEELIE,   /* front load N_f = 0 */
    RBL_LIMIT_STOPPIE,   /* rear load N_r = 0 */
    RBL_LIMIT_JERK,      /* a jerk limit of §4 */
    RBL_LIMIT_TOP_SPEED, /* a speed cap (v_max of the vehicle file) */
    RBL_LIMIT_CONTACT,   /* g~ below g~_min: airborne */
    RBL_LIMIT_COUNT
} rbl_limit;

/* Printable lower-case name ("grip", "engine", ...); never NULL. */
const char *rbl_limit_name(rbl_limit limit);

/* TUM's table forms (§3.7). */
typedef enum rbl_table_form {
    RBL_TABLE_DIAMOND = 0, /* ax_max, ax_min, ay_max, gg_exponent per (V, g~) */
    RBL_TABLE_POLAR        /* rho(V, g~, alpha), point at ax = rho sin(alpha), ay = rho cos(alpha) */
} rbl_table_form;

/* An imported g-g-g table, owned by the definition once loaded (free with rbl_vehicle_def_free). */
typedef struct rbl_gg_table {
    rbl_table_form form;
    size_t v_count, g_count, alpha_count;
    double *v;      /* v_count speeds, m/s, increasing */
    double *g;      /* g_count apparent vertical accelerations, m/s^2, increasing */
    double *alpha;  /* alpha_count angles, rad, increasing (polar form) */
    double *rho;    /* [v][g][alpha], m/s^2 (polar form) */
    double *ax_max; /* [v][g], m/s^2 (diamond form) */
    double *ax_min; /* [v][g], m/s^2, negative */
    double *ay_max; /* [v][g], m/s^2 */
    double *exponent; /* [v][g], dimensionless */
} rbl_gg_table;

/* The vehicle definition: plain data, all SI. */
typedef struct rbl_vehicle_def {
    rbl_vehicle_kind kind;
    char name[64];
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
    size_t gear_count;
    int first_gear;       /* number of the first listed gear (2: gear 1 excluded, as [BP24]) */
    double gear_ratio[RBL_VEHICLE_MAX_GEARS];
    size_t torque_count;
    double torque_rpm[RBL_VEHICLE_MAX_TORQUE]; /* rpm, increasing; first = n_min, last = limiter */
    double torque_nm[RBL_VEHICLE_MAX_TORQUE];  /* N m at the rear wheel side of the gearbox input */

    /* --- jerk limits (§4.1, Table 2): J(V) = beta0 / V + beta1, in 1/s^2 per unit s --- */
    double jerk_beta0_xa, jerk_beta1_xa;
    double jerk_beta0_xd, jerk_beta1_xd;
    double jerk_beta0_y, jerk_beta1_y;
    double jerk_v_min; /* m/s: limits evaluated at max(V, jerk_v_min) */
    double jerk_floor; /* 1/s^2: |J| floored here */

    /* --- body, for the boundary check and margins --- */
    double body_length, body_width, body_height; /* m */
    double safety_margin;                        /* m, added to half the width */
    double v_max;                                /* m/s, speed cap; 0 = none */

    /* --- imported table (RBL_VEHICLE_GG_TABLE) --- */
    rbl_gg_table table;
    double table_margin; /* TUM's gg_margin: ax_max, ax_min, ay_max scaled by (1 - margin) */

    /* --- ggv point mass (RBL_VEHICLE_GGV) --- */
    size_t ggv_count;
    double ggv_v[RBL_VEHICLE_MAX_GGV], ggv_ax_max[RBL_VEHICLE_MAX_GGV], ggv_ay_max[RBL_VEHICLE_MAX_GGV];
    size_t machines_count;
    double machines_v[RBL_VEHICLE_MAX_GGV], machines_ax_max[RBL_VEHICLE_MAX_GGV];
    double ggv_exponent;  /* k of the diamond/ellipse */
    double ggv_drag_coeff; /* kg/m: drag deceleration = coeff v^2 / mass */
} rbl_vehicle_def;

/* The Supersport bike of MODEL.md §6 Table 1, §4.1 Table 2 and the §3.4 torque curve. */
rbl_vehicle_def rbl_vehicle_def_default(void);

/* Check every field's range; the error names the field (e.g. "engine.torque_nm[3] = -12"), with file
 * used as the message's file (may be NULL). */
rbl_status rbl_vehicle_def_validate(const rbl_vehicle_def *def, const char *file, rbl_error *err);

/* Load a YAML vehicle file (docs/vehicle-file.md) into *def and validate it. Tables it references are
 * resolved relative to the file and loaded (.npy or CSV). */
rbl_status rbl_vehicle_def_load(const char *path, rbl_vehicle_def *def, rbl_error *err);

/* Free the table arrays a loaded definition owns. */
void rbl_vehicle_def_free(rbl_vehicle_def *def);

/* Load TUM's g-g-g table from a directory of .npy files (v_list, g_list, alpha_list, rho, ax_max, ax_min,
 * ay_max, gg_exponent) or from the derived CSV (DERIVED_*_limits.csv for the diamond form,
 * DERIVED_*_rho.csv for the polar form). */
rbl_status rbl_gg_table_load(const char *path, rbl_table_form form, rbl_gg_table *table, rbl_error *err);
void rbl_gg_table_free(rbl_gg_table *table);

/* Read a NumPy .npy file of little-endian float64 (C order); *data is malloc'd, shape[] gets up to 4
 * dimensions, *ndim their count. */
rbl_status rbl_npy_read(const char *path, double **data, size_t shape[4], size_t *ndim, rbl_error *err);

typedef struct rbl_vehicle rbl_vehicle;

/* Compile a validated definition (copied; tables deep-copied). Returns NULL when out of memory. */
rbl_vehicle *rbl_vehicle_create(const rbl_vehicle_def *def);
void rbl_vehicle_destroy(rbl_vehicle *veh);
const rbl_vehicle_def *rbl_vehicle_get_def(const rbl_vehicle *veh);

/* Longitudinal bounds at one state (§3.5; §3.7 for tables). */
typedef struct rbl_bounds {
    double ax_max, ax_min; /* m/s^2, apparent (ax~); the coasting point when infeasible */
    rbl_limit limit_max, limit_min;
    int feasible;          /* 0 when g~ < g~_min (contact) or |ay~| beyond the lateral limit */
    int clamped;           /* imported table queried outside its grid */
    int gear;              /* gear number used for the engine force (motorcycle), else 0 */
    double engine_rpm;     /* rpm in that gear (motorcycle), else 0 */
    double engine_force;   /* N at the contact, F_eng(V) */
    double drag_force;     /* N */
    double rolling_force;  /* N */
    double n_front, n_rear; /* N: vertical loads at ax~ = ax_max (motorcycle), else m g~ split 0/1 */
} rbl_bounds;

/* Bounds for speed v (m/s), apparent vertical acceleration g_tilde and lateral ay_tilde (m/s^2). */
void rbl_vehicle_bounds(const rbl_vehicle *veh, double v, double g_tilde, double ay_tilde, rbl_bounds *out);

/* One side of the bounds (side > 0: ax_max, else ax_min) with its active limit and the feasible and clamped
 * flags (each output may be NULL): the same numbers as rbl_vehicle_bounds, without the loads, the engine
 * details and the other side. The speed profile's passes call this. */
double rbl_vehicle_ax_bound(const rbl_vehicle *veh, int side, double v, double g_tilde, double ay_tilde,
                            rbl_limit *limit, int *feasible, int *clamped);

/* Vertical loads (N_f, N_r) at a given apparent state (motorcycle; §3.3). */
void rbl_vehicle_loads(const rbl_vehicle *veh, double v, double g_tilde, double ax_tilde, double ay_tilde,
                       double *n_front, double *n_rear);

/* Drag + rolling resistance deceleration (m/s^2, >= 0) at v and g~: the coasting point is -this. */
double rbl_vehicle_resistance(const rbl_vehicle *veh, double v, double g_tilde);

/* Engine force F_eng(V) through the best gear (N), with the gear number and rpm (either may be NULL). */
double rbl_vehicle_engine_force(const rbl_vehicle *veh, double v, int *gear, double *rpm);

/* Coefficients of a fixed path at one station (MODEL.md §2.2): ay~ = V^2 kappa_g - g_b and
 * g~ = g_nu + V^2 kappa_n (the ẇ term, when used, is folded in by the caller). */
typedef struct rbl_path_point {
    double kappa_g; /* 1/m, geodesic path curvature, > 0 right-hand */
    double kappa_n; /* 1/m, normal path curvature, > 0 in sags */
    double g_b;     /* m/s^2, gravity along the path's lateral (right) axis */
    double g_nu;    /* m/s^2, gravity along the road normal (down) */
} rbl_path_point;

/* The cornering speed limit (§3.5 closed form for the motorcycle; the largest V with a non-empty
 * envelope for tables): V_lim in m/s, capped at v_cap (> 0). *limit says which bound is active:
 * grip, contact or top speed. */
double rbl_vehicle_speed_limit(const rbl_vehicle *veh, const rbl_path_point *pt, double v_cap, rbl_limit *limit);

/* Jerk limits (§4): J_xa > 0, J_xd < 0, J_y > 0 in 1/s^2 (per metre of s), with the §4.3 clamps. */
void rbl_vehicle_jerk(const rbl_vehicle *veh, double v, double *j_xa, double *j_xd, double *j_y);

/* The speed V at or below v_cap where V^2 a = J_y(V) (a = |kappa_g'| in 1/m^2): the Level-1 lateral-jerk
 * speed cap. v_cap when a is zero or the cap does not bind. */
double rbl_vehicle_lateral_jerk_speed(const rbl_vehicle *veh, double a, double v_cap);

/* The polar envelope rho~_max(alpha~) (§3.6, rho normalised by standard g, alpha~ = atan2(ay~, ax~))
 * for one (V, g~), into rho[alpha_count] for angles alpha[]. Infeasible rays give 0. */
void rbl_vehicle_polar(const rbl_vehicle *veh, double v, double g_tilde, const double *alpha, size_t alpha_count,
                       double *rho);

#ifdef __cplusplus
}
#endif
#endif
