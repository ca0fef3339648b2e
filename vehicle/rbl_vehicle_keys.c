/* Vehicle definition scalars by the key paths of the vehicle file (rbl_vehicle_keys.h). */
#include "rbl_vehicle_keys.h"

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
} key_entry;

#define F(field) offsetof(rbl_vehicle_def, field)
static const key_entry keys[] = {
    {"chassis.mass", K_MOTO, F(mass), SCALAR, 0, "kg", 5.0, 0, PARAM},
    {"chassis.wheelbase", K_MOTO, F(wheelbase), SCALAR, 0, "m", 0.01, 0, PARAM},
    {"chassis.cog_rear", K_MOTO, F(cog_rear), SCALAR, 0, "m", 0.01, 0, PARAM},
    {"chassis.cog_height", K_MOTO, F(cog_height), SCALAR, 0, "m", 0.01, 0, PARAM},
    {"chassis.cop_height", K_MOTO, F(cop_height), SCALAR, 0, "m", 0.01, 0, PARAM},
    {"aero.drag_area", K_MOTO, F(drag_area), SCALAR, 0, "m^2", 0.01, 0, PARAM},
    {"aero.air_density", K_MOTO, F(air_density), SCALAR, 0, "kg/m^3", 0.05, 0, PARAM},
    {"tyres.mu_x", K_MOTO, F(mu_x), SCALAR, 0, "-", 0.05, 0, PARAM},
    {"tyres.mu_y", K_MOTO, F(mu_y), SCALAR, 0, "-", 0.05, 0, PARAM},
    {"tyres.rolling_coeff", K_MOTO, F(rolling_coeff), SCALAR, 0, "-", 0.005, 0, PARAM},
    {"engine.torque_rpm", K_MOTO, F(torque_rpm), F(torque_count), 0, "rpm", 100.0, 0, NOT_PARAM},
    {"engine.torque_nm", K_MOTO, F(torque_nm), F(torque_count), 0, "N m", 1.0, 0, NOT_PARAM},
    {"engine.torque_scale", K_MOTO, F(torque_scale), SCALAR, 0, "-", 0.05, 0, PARAM},
    {"engine.efficiency", K_MOTO, F(efficiency), SCALAR, 0, "-", 0.05, 0, PARAM},
    {"transmission.primary_ratio", K_MOTO, F(primary_ratio), SCALAR, 0, "-", 0.05, 0, PARAM},
    {"transmission.gear_ratios", K_MOTO, F(gear_ratio), F(gear_count), 0, "-", 0.02, 0, PARAM},
    {"transmission.final_ratio", K_MOTO, F(final_ratio), SCALAR, 0, "-", 0.05, 0, PARAM},
    {"transmission.wheel_radius", K_MOTO, F(wheel_radius), SCALAR, 0, "m", 0.005, 0, PARAM},
    {"jerk.beta0_xa", K_MOTO | K_TABLE, F(jerk_beta0_xa), SCALAR, 0, "m/s^3", 0.05, 1, PARAM},
    {"jerk.beta1_xa", K_MOTO | K_TABLE, F(jerk_beta1_xa), SCALAR, 0, "1/s^2", 0.05, 1, PARAM},
    {"jerk.beta0_xd", K_MOTO | K_TABLE, F(jerk_beta0_xd), SCALAR, 0, "m/s^3", 0.05, 1, PARAM},
    {"jerk.beta1_xd", K_MOTO | K_TABLE, F(jerk_beta1_xd), SCALAR, 0, "1/s^2", 0.05, 1, PARAM},
    {"jerk.beta0_y", K_MOTO | K_TABLE, F(jerk_beta0_y), SCALAR, 0, "m/s^3", 0.05, 1, PARAM},
    {"jerk.beta1_y", K_MOTO | K_TABLE, F(jerk_beta1_y), SCALAR, 0, "1/s^2", 0.05, 1, PARAM},
    {"jerk.v_min", K_MOTO, F(jerk_v_min), SCALAR, 0, "m/s", 0.5, 0, PARAM},
    {"jerk.floor", K_MOTO, F(jerk_floor), SCALAR, 0, "1/s^2", 0.005, 0, PARAM},
    {"envelope.brake_exponent", K_MOTO, F(brake_exponent), SCALAR, 0, "-", 0.1, 0, PARAM},
    {"envelope.contact_min_g", K_MOTO, F(contact_min), SCALAR, 1, "g", 0.01, 0, PARAM},
    {"table.margin", K_TABLE, F(table_margin), SCALAR, 0, "-", 0.01, 0, PARAM},
    {"ggv.mass", K_GGV, F(mass), SCALAR, 0, "kg", 0.01, 1, PARAM},
    {"ggv.drag_coeff", K_GGV, F(ggv_drag_coeff), SCALAR, 0, "kg/m", 0.05, 1, PARAM},
    {"ggv.exponent", K_GGV, F(ggv_exponent), SCALAR, 0, "-", 0.1, 0, PARAM},
    {"ggv.v", K_GGV, F(ggv_v), F(ggv_count), 0, "m/s", 1.0, 0, NOT_PARAM},
    {"ggv.ax_max", K_GGV, F(ggv_ax_max), F(ggv_count), 0, "m/s^2", 0.1, 0, NOT_PARAM},
    {"ggv.ay_max", K_GGV, F(ggv_ay_max), F(ggv_count), 0, "m/s^2", 0.1, 0, NOT_PARAM},
    {"ggv.machines_v", K_GGV, F(machines_v), F(machines_count), 0, "m/s", 1.0, 0, NOT_PARAM},
    {"ggv.machines_ax_max", K_GGV, F(machines_ax_max), F(machines_count), 0, "m/s^2", 0.1, 0, NOT_PARAM},
    {"v_max", K_ALL, F(v_max), SCALAR, 0, "m/s", 1.0, 0, PARAM},
    {"body.length", K_ALL, F(body_length), SCALAR, 0, "m", 0.05, 0, BODY},
    {"body.width", K_ALL, F(body_width), SCALAR, 0, "m", 0.05, 0, BODY},
    {"body.height", K_ALL, F(body_height), SCALAR, 0, "m", 0.05, 0, BODY},
    {"body.safety_margin", K_ALL, F(safety_margin), SCALAR, 0, "m", 0.05, 0, BODY},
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
