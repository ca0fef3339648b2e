/* Vehicle definition scalars by the key paths of the vehicle file (rbl_vehicle_keys.h). */
#include "rbl_vehicle_keys.h"
#include "rbl_vehicle_param.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { K_MOTO = 1 << RBL_VEHICLE_MOTORCYCLE, K_TABLE = 1 << RBL_VEHICLE_GG_TABLE, K_GGV = 1 << RBL_VEHICLE_GGV };
enum { K_ALL = K_MOTO | K_TABLE | K_GGV };
enum { NOT_PARAM = 0, PARAM = 1, BODY = 2 }; /* role in a sensitivity study */
#define SCALAR SIZE_MAX

/* One key of the vehicle file: where its value lives in rbl_vehicle_def, for which kinds, its unit and its
 * documented sensitivity step (absolute, or a fraction of |value| when relative). Lists (count_offset set)
 * are addressed by index and are not sensitivity parameters, except the gear ratios, one per gear. */
typedef struct key_entry {
    const char *key;
    unsigned kinds;
    size_t offset;       /* of the double (or the list's first double) */
    size_t count_offset; /* of the list's size_t count, or SCALAR */
    int per_g;           /* the file value is in g: stored value = file value * gravity */
    const char *unit;
    double step;
    int relative;
    int role;
    double min, max; /* the physical range of the file value (docs/input-ranges.md), inclusive */
} key_entry;

/* The physical ranges, in the file's units: wide enough for any motorcycle, car or kart a user may describe
 * (a 50 kg kart to a 5 t truck, 1000 N m at the gearbox input), narrow enough that a typo (1e308 kg, a
 * torque scale of 1e-6) is refused at load instead of giving a lap time that only looks like one. The serve
 * page's sliders (rbl_vehicle_param.h) use the same ranges. */
#define R_MASS 20.0, 5000.0
#define R_TORQUE_SCALE 0.05, 10.0
#define R_MU 0.1, 3.0
#define R_FINAL 0.3, 20.0
#define R_DRAG_AREA 0.0, 3.0
#define R_MARGIN 0.0, 0.95
#define R_GGV_MASS 50.0, 50000.0
#define R_GGV_DRAG 0.0, 20.0
#define R_RATIO 0.1, 10.0
#define R_BETA0 -1.0e4, 1.0e4
#define R_BETA1 -100.0, 100.0
#define R_SPEED 0.0, 200.0
#define R_ACCEL 0.01, 100.0
#define R_BODY 0.0, 20.0

#define F(field) offsetof(rbl_vehicle_def, field)
static const key_entry keys[] = {
    {"chassis.mass", K_MOTO, F(mass), SCALAR, 0, "kg", 5.0, 0, PARAM, R_MASS},
    {"chassis.wheelbase", K_MOTO, F(wheelbase), SCALAR, 0, "m", 0.01, 0, PARAM, 0.3, 5.0},
    {"chassis.cog_rear", K_MOTO, F(cog_rear), SCALAR, 0, "m", 0.01, 0, PARAM, 0.01, 5.0},
    {"chassis.cog_height", K_MOTO, F(cog_height), SCALAR, 0, "m", 0.01, 0, PARAM, 0.05, 3.0},
    {"chassis.cop_height", K_MOTO, F(cop_height), SCALAR, 0, "m", 0.01, 0, PARAM, 0.0, 5.0},
    {"aero.drag_area", K_MOTO, F(drag_area), SCALAR, 0, "m^2", 0.01, 0, PARAM, R_DRAG_AREA},
    {"aero.air_density", K_MOTO, F(air_density), SCALAR, 0, "kg/m^3", 0.05, 0, PARAM, 0.0, 2.0},
    {"tyres.mu_x", K_MOTO, F(mu_x), SCALAR, 0, "-", 0.05, 0, PARAM, R_MU},
    {"tyres.mu_y", K_MOTO, F(mu_y), SCALAR, 0, "-", 0.05, 0, PARAM, R_MU},
    {"tyres.rolling_coeff", K_MOTO, F(rolling_coeff), SCALAR, 0, "-", 0.005, 0, PARAM, 0.0, 0.2},
    {"engine.torque_rpm", K_MOTO, F(torque_rpm), F(torque_count), 0, "rpm", 100.0, 0, NOT_PARAM, 100.0, 40000.0},
    {"engine.torque_nm", K_MOTO, F(torque_nm), F(torque_count), 0, "N m", 1.0, 0, NOT_PARAM, 0.01, 5000.0},
    {"engine.torque_scale", K_MOTO, F(torque_scale), SCALAR, 0, "-", 0.05, 0, PARAM, R_TORQUE_SCALE},
    {"engine.efficiency", K_MOTO, F(efficiency), SCALAR, 0, "-", 0.05, 0, PARAM, 0.05, 1.0},
    {"transmission.primary_ratio", K_MOTO, F(primary_ratio), SCALAR, 0, "-", 0.05, 0, PARAM, R_RATIO},
    {"transmission.gear_ratios", K_MOTO, F(gear_ratio), F(gear_count), 0, "-", 0.02, 0, PARAM, R_RATIO},
    {"transmission.final_ratio", K_MOTO, F(final_ratio), SCALAR, 0, "-", 0.05, 0, PARAM, R_FINAL},
    {"transmission.wheel_radius", K_MOTO, F(wheel_radius), SCALAR, 0, "m", 0.005, 0, PARAM, 0.05, 2.0},
    {"jerk.beta0_xa", K_MOTO | K_TABLE, F(jerk_beta0_xa), SCALAR, 0, "m/s^3", 0.05, 1, PARAM, R_BETA0},
    {"jerk.beta1_xa", K_MOTO | K_TABLE, F(jerk_beta1_xa), SCALAR, 0, "1/s^2", 0.05, 1, PARAM, R_BETA1},
    {"jerk.beta0_xd", K_MOTO | K_TABLE, F(jerk_beta0_xd), SCALAR, 0, "m/s^3", 0.05, 1, PARAM, R_BETA0},
    {"jerk.beta1_xd", K_MOTO | K_TABLE, F(jerk_beta1_xd), SCALAR, 0, "1/s^2", 0.05, 1, PARAM, R_BETA1},
    {"jerk.beta0_y", K_MOTO | K_TABLE, F(jerk_beta0_y), SCALAR, 0, "m/s^3", 0.05, 1, PARAM, R_BETA0},
    {"jerk.beta1_y", K_MOTO | K_TABLE, F(jerk_beta1_y), SCALAR, 0, "1/s^2", 0.05, 1, PARAM, R_BETA1},
    {"jerk.v_min", K_MOTO, F(jerk_v_min), SCALAR, 0, "m/s", 0.5, 0, PARAM, 0.1, 100.0},
    {"jerk.floor", K_MOTO, F(jerk_floor), SCALAR, 0, "1/s^2", 0.005, 0, PARAM, 1e-6, 100.0},
    {"envelope.brake_exponent", K_MOTO, F(brake_exponent), SCALAR, 0, "-", 0.1, 0, PARAM, 1.0, 10.0},
    {"envelope.contact_min_g", K_MOTO, F(contact_min), SCALAR, 1, "g", 0.01, 0, PARAM, 0.001, 0.99},
    {"table.margin", K_TABLE, F(table_margin), SCALAR, 0, "-", 0.01, 0, PARAM, R_MARGIN},
    {"ggv.mass", K_GGV, F(mass), SCALAR, 0, "kg", 0.01, 1, PARAM, R_GGV_MASS},
    {"ggv.drag_coeff", K_GGV, F(ggv_drag_coeff), SCALAR, 0, "kg/m", 0.05, 1, PARAM, R_GGV_DRAG},
    {"ggv.exponent", K_GGV, F(ggv_exponent), SCALAR, 0, "-", 0.1, 0, PARAM, 0.1, 20.0},
    {"ggv.v", K_GGV, F(ggv_v), F(ggv_count), 0, "m/s", 1.0, 0, NOT_PARAM, R_SPEED},
    {"ggv.ax_max", K_GGV, F(ggv_ax_max), F(ggv_count), 0, "m/s^2", 0.1, 0, NOT_PARAM, R_ACCEL},
    {"ggv.ay_max", K_GGV, F(ggv_ay_max), F(ggv_count), 0, "m/s^2", 0.1, 0, NOT_PARAM, R_ACCEL},
    {"ggv.machines_v", K_GGV, F(machines_v), F(machines_count), 0, "m/s", 1.0, 0, NOT_PARAM, R_SPEED},
    {"ggv.machines_ax_max", K_GGV, F(machines_ax_max), F(machines_count), 0, "m/s^2", 0.1, 0, NOT_PARAM, 0.0, 100.0},
    {"v_max", K_ALL, F(v_max), SCALAR, 0, "m/s", 1.0, 0, PARAM, R_SPEED},
    {"body.length", K_ALL, F(body_length), SCALAR, 0, "m", 0.05, 0, BODY, R_BODY},
    {"body.width", K_ALL, F(body_width), SCALAR, 0, "m", 0.05, 0, BODY, R_BODY},
    {"body.height", K_ALL, F(body_height), SCALAR, 0, "m", 0.05, 0, BODY, R_BODY},
    {"body.safety_margin", K_ALL, F(safety_margin), SCALAR, 0, "m", 0.05, 0, BODY, R_BODY},
};
#undef F
#define KEY_COUNT (sizeof keys / sizeof keys[0])

static const char *kind_name(rbl_vehicle_kind k) {
    return k == RBL_VEHICLE_GGV ? "ggv" : (k == RBL_VEHICLE_GG_TABLE ? "gg_table" : "motorcycle");
}

/* Split "name[index]" into the table entry and the index (-1 without brackets); NULL when unknown. */
static const key_entry *parse_key(const char *key, long *index) {
    *index = -1;
    size_t len = strcspn(key, "[");
    if (key[len] == '[') {
        char *end;
        long i = strtol(key + len + 1, &end, 10);
        if (end == key + len + 1 || strcmp(end, "]") != 0 || i < 0) return NULL;
        *index = i;
    }
    for (size_t k = 0; k < KEY_COUNT; ++k)
        if (strlen(keys[k].key) == len && strncmp(keys[k].key, key, len) == 0) return &keys[k];
    return NULL;
}

/* The entry and the address of the value at key in def, or an error naming what is wrong. */
static rbl_status locate(const rbl_vehicle_def *def, const char *key, const char *file, const key_entry **entry,
                         size_t *offset, rbl_error *err) {
    long index;
    const key_entry *e = parse_key(key, &index);
    if (strcmp(key, "gravity") == 0)
        return rbl_error_set(err, RBL_ERR_VALUE, file, -1, "a vehicle key other than gravity",
                             "'gravity' cannot change alone (it is also the road's gravity)");
    if (!e)
        return rbl_error_set(err, RBL_ERR_VALUE, file, -1, "a key of docs/vehicle-file.md, e.g. chassis.mass",
                             "unknown vehicle key '%s'", key);
    if (!(e->kinds & (1u << def->kind)))
        return rbl_error_set(err, RBL_ERR_VALUE, file, -1, "a key of that kind (docs/vehicle-file.md)",
                             "'%s' is not a key of a %s vehicle", key, kind_name(def->kind));
    size_t off = e->offset;
    if (e->count_offset != SCALAR) {
        size_t count;
        memcpy(&count, (const char *)def + e->count_offset, sizeof count);
        if (index < 0)
            return rbl_error_set(err, RBL_ERR_VALUE, file, -1, "an index, e.g. [0]", "'%s' is a list of %zu entries",
                                 key, count);
        if ((size_t)index >= count)
            return rbl_error_set(err, RBL_ERR_VALUE, file, -1, "an index below the list's length",
                                 "'%s': the list has %zu entries", key, count);
        off += (size_t)index * sizeof(double);
    } else if (index >= 0) {
        return rbl_error_set(err, RBL_ERR_VALUE, file, -1, "no index (a single value)", "'%s' is not a list", key);
    }
    *entry = e;
    *offset = off;
    return RBL_OK;
}

rbl_status rbl_vehicle_key_set(rbl_vehicle_def *def, const char *key, double value, const char *file,
                               rbl_error *err) {
    const key_entry *e = NULL;
    size_t off = 0;
    rbl_status st = locate(def, key, file, &e, &off, err);
    if (st) return st;
    if (!isfinite(value))
        return rbl_error_set(err, RBL_ERR_VALUE, file, -1, "a finite number", "%s = %g", key, value);
    double stored = e->per_g ? value * def->gravity : value;
    memcpy((char *)def + off, &stored, sizeof stored);
    return RBL_OK;
}

rbl_status rbl_vehicle_key_get(const rbl_vehicle_def *def, const char *key, double *value, const char *file,
                               rbl_error *err) {
    const key_entry *e = NULL;
    size_t off = 0;
    rbl_status st = locate(def, key, file, &e, &off, err);
    if (st) return st;
    double stored;
    memcpy(&stored, (const char *)def + off, sizeof stored);
    *value = e->per_g ? stored / def->gravity : stored;
    return RBL_OK;
}

double rbl_vehicle_key_step(const rbl_vehicle_def *def, const char *key) {
    const key_entry *e = NULL;
    size_t off = 0;
    double v;
    if (locate(def, key, NULL, &e, &off, NULL) || rbl_vehicle_key_get(def, key, &v, NULL, NULL)) return 0.0;
    if (!e->relative) return e->step;
    return fabs(v) > 0.0 ? e->step * fabs(v) : e->step;
}

const char *rbl_vehicle_key_unit(const char *key) {
    long index;
    const key_entry *e = parse_key(key, &index);
    return e ? e->unit : "";
}

size_t rbl_vehicle_key_parameters(const rbl_vehicle_def *def, int body, char (*names)[RBL_VEHICLE_KEY_LEN],
                                  size_t max) {
    size_t n = 0;
    for (size_t k = 0; k < KEY_COUNT && n < max; ++k) {
        const key_entry *e = &keys[k];
        if (!(e->kinds & (1u << def->kind)) || e->role == NOT_PARAM || (e->role == BODY && !body)) continue;
        /* a speed cap of 0 means none: nothing to perturb */
        if (e->offset == offsetof(rbl_vehicle_def, v_max) && !(def->v_max > 0.0)) continue;
        if (e->count_offset == SCALAR) {
            snprintf(names[n++], RBL_VEHICLE_KEY_LEN, "%s", e->key);
            continue;
        }
        size_t count;
        memcpy(&count, (const char *)def + e->count_offset, sizeof count);
        for (size_t i = 0; i < count && n < max; ++i) snprintf(names[n++], RBL_VEHICLE_KEY_LEN, "%s[%zu]", e->key, i);
    }
    return n;
}

rbl_status rbl_vehicle_key_check_ranges(const rbl_vehicle_def *def, const char *file, rbl_error *err) {
    for (size_t k = 0; k < KEY_COUNT; ++k) {
        const key_entry *e = &keys[k];
        if (!(e->kinds & (1u << def->kind))) continue;
        size_t count = 1;
        if (e->count_offset != SCALAR) memcpy(&count, (const char *)def + e->count_offset, sizeof count);
        /* every value of the key (every entry of a list), in file units */
        for (size_t i = 0; i < count; ++i) {
            double stored;
            memcpy(&stored, (const char *)def + e->offset + i * sizeof(double), sizeof stored);
            double v = e->per_g ? stored / def->gravity : stored;
            if (isfinite(v) && v >= e->min && v <= e->max) continue;
            char name[RBL_VEHICLE_KEY_LEN + 8];
            if (e->count_offset != SCALAR)
                snprintf(name, sizeof name, "%s[%zu]", e->key, i);
            else
                snprintf(name, sizeof name, "%s", e->key);
            char expected[160];
            int unitless = strcmp(e->unit, "-") == 0;
            snprintf(expected, sizeof expected, "%g <= %s <= %g%s%s (docs/input-ranges.md)", e->min, e->key, e->max,
                     unitless ? "" : " ", unitless ? "" : e->unit);
            return rbl_error_set(err, RBL_ERR_VALUE, file, -1, expected, "%s = %g", name, v);
        }
    }
    return RBL_OK;
}

int rbl_vehicle_key_range(const char *key, double *min, double *max) {
    long index;
    const key_entry *e = parse_key(key, &index);
    if (!e) return -1;
    if (min) *min = e->min;
    if (max) *max = e->max;
    return 0;
}

/* ---- the serve page's parameters (rbl_vehicle_param.h): a few keys of the table above, with a slider's
 * interactive range (about +-50 % around the bundled vehicles' values) inside the key's physical range ---- */

typedef struct param_row {
    rbl_vehicle_param_info info;
    size_t offset;
} param_row;

#define F(field) offsetof(rbl_vehicle_def, field)
static const param_row rows[] = {
    {{"chassis.mass", "mass", "kg", RBL_VEHICLE_MOTORCYCLE, 100.0, 500.0, R_MASS}, F(mass)},
    {{"engine.torque_scale", "torque scale", "-", RBL_VEHICLE_MOTORCYCLE, 0.5, 1.5, R_TORQUE_SCALE}, F(torque_scale)},
    {{"tyres.mu_x", "grip mu_x", "-", RBL_VEHICLE_MOTORCYCLE, 0.6, 1.8, R_MU}, F(mu_x)},
    {{"tyres.mu_y", "grip mu_y", "-", RBL_VEHICLE_MOTORCYCLE, 0.6, 1.8, R_MU}, F(mu_y)},
    {{"transmission.final_ratio", "final ratio", "-", RBL_VEHICLE_MOTORCYCLE, 1.5, 4.5, R_FINAL}, F(final_ratio)},
    {{"aero.drag_area", "drag area", "m^2", RBL_VEHICLE_MOTORCYCLE, 0.1, 0.6, R_DRAG_AREA}, F(drag_area)},
    {{"table.margin", "grip margin", "-", RBL_VEHICLE_GG_TABLE, 0.0, 0.5, R_MARGIN}, F(table_margin)},
    {{"ggv.mass", "mass", "kg", RBL_VEHICLE_GGV, 400.0, 2500.0, R_GGV_MASS}, F(mass)},
    {{"ggv.drag_coeff", "drag coefficient", "kg/m", RBL_VEHICLE_GGV, 0.0, 2.0, R_GGV_DRAG}, F(ggv_drag_coeff)},
};
#undef F
static const size_t row_count = sizeof rows / sizeof rows[0];

static double *field(rbl_vehicle_def *def, const rbl_vehicle_param_info *p) {
    const param_row *r = (const param_row *)(const void *)p;
    return (double *)(void *)((char *)def + r->offset);
}

size_t rbl_vehicle_param_count(void) { return row_count; }

const rbl_vehicle_param_info *rbl_vehicle_param(size_t k) { return k < row_count ? &rows[k].info : NULL; }

const rbl_vehicle_param_info *rbl_vehicle_param_find(rbl_vehicle_kind kind, const char *name) {
    for (size_t k = 0; k < row_count; ++k)
        if (rows[k].info.kind == kind && strcmp(rows[k].info.name, name) == 0) return &rows[k].info;
    return NULL;
}

double rbl_vehicle_param_get(const rbl_vehicle_def *def, const rbl_vehicle_param_info *p) {
    return *field((rbl_vehicle_def *)def, p);
}

rbl_status rbl_vehicle_param_set(rbl_vehicle_def *def, const char *name, double value, const char *file,
                                 rbl_error *err) {
    const rbl_vehicle_param_info *p = rbl_vehicle_param_find(def->kind, name);
    if (!p)
        return rbl_error_set(err, RBL_ERR_VALUE, file, -1,
                             "a parameter of this vehicle kind (GET /api/state lists them)",
                             "unknown vehicle parameter '%.200s'", name);
    if (!(value >= p->min && value <= p->max)) {
        char expected[128];
        snprintf(expected, sizeof expected, "%g <= %s <= %g %s", p->min, p->label, p->max, p->unit);
        return rbl_error_set(err, RBL_ERR_VALUE, file, -1, expected, "%s = %g", name, value);
    }
    /* set, validate the whole definition (some ranges depend on other fields), restore on failure */
    double *f = field(def, p);
    double old = *f;
    *f = value;
    rbl_status st = rbl_vehicle_def_validate(def, file, err);
    if (st) *f = old;
    return st;
}
