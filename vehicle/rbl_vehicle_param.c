#include "rbl_vehicle_param.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>

/* One table row per parameter: its field's offset in rbl_vehicle_def, so get and set share one lookup. The
 * interactive ranges are about +-50 % around the bundled vehicles' values, inside the validator's ranges. */
typedef struct param_row {
    rbl_vehicle_param_info info;
    size_t offset;
} param_row;

static const param_row rows[] = {
    {{"chassis.mass", "mass", "kg", RBL_VEHICLE_MOTORCYCLE, 100.0, 500.0, 20.0, 5000.0},
     offsetof(rbl_vehicle_def, mass)},
    {{"engine.torque_scale", "torque scale", "-", RBL_VEHICLE_MOTORCYCLE, 0.5, 1.5, 0.05, 10.0},
     offsetof(rbl_vehicle_def, torque_scale)},
    {{"tyres.mu_x", "grip mu_x", "-", RBL_VEHICLE_MOTORCYCLE, 0.6, 1.8, 0.1, 3.0}, offsetof(rbl_vehicle_def, mu_x)},
    {{"tyres.mu_y", "grip mu_y", "-", RBL_VEHICLE_MOTORCYCLE, 0.6, 1.8, 0.1, 3.0}, offsetof(rbl_vehicle_def, mu_y)},
    {{"transmission.final_ratio", "final ratio", "-", RBL_VEHICLE_MOTORCYCLE, 1.5, 4.5, 0.3, 20.0},
     offsetof(rbl_vehicle_def, final_ratio)},
    {{"aero.drag_area", "drag area", "m^2", RBL_VEHICLE_MOTORCYCLE, 0.1, 0.6, 0.0, 3.0},
     offsetof(rbl_vehicle_def, drag_area)},
    {{"table.margin", "grip margin", "-", RBL_VEHICLE_GG_TABLE, 0.0, 0.5, 0.0, 0.9},
     offsetof(rbl_vehicle_def, table_margin)},
    {{"ggv.mass", "mass", "kg", RBL_VEHICLE_GGV, 400.0, 2500.0, 50.0, 50000.0}, offsetof(rbl_vehicle_def, mass)},
    {{"ggv.drag_coeff", "drag coefficient", "kg/m", RBL_VEHICLE_GGV, 0.0, 2.0, 0.0, 20.0},
     offsetof(rbl_vehicle_def, ggv_drag_coeff)},
};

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
