/* vehicle/ (implemented with the key table in rbl_vehicle_keys.c): the main parameters of a vehicle definition by name, for tools that change a loaded vehicle (the
 * `serve` preview's sliders) and must say which line of the vehicle file a change corresponds to.
 *
 * A parameter's name is its key path in the vehicle file (docs/vehicle-file.md), e.g. "chassis.mass", so that
 * setting it here and editing that key in the file give the same definition, bit for bit. */
#ifndef RBL_VEHICLE_PARAM_H
#define RBL_VEHICLE_PARAM_H

#include <stddef.h>

#include "rbl_status.h"
#include "rbl_vehicle.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct rbl_vehicle_param_info {
    const char *name;      /* key path in the vehicle file, e.g. "chassis.mass" */
    const char *label;     /* short human name, e.g. "mass" */
    const char *unit;      /* SI unit, "-" when dimensionless */
    rbl_vehicle_kind kind; /* the vehicle kind that has it */
    double lo, hi;         /* a sensible interactive range, for sliders */
    double min, max;       /* the values rbl_vehicle_param_set accepts: the key's physical range, the one the
                            * validator checks (rbl_vehicle_keys.h, docs/input-ranges.md) */
} rbl_vehicle_param_info;

/* The parameters, in display order; k < rbl_vehicle_param_count(). Never NULL for a valid k. */
size_t rbl_vehicle_param_count(void);
const rbl_vehicle_param_info *rbl_vehicle_param(size_t k);

/* The parameter called name that a vehicle of this kind has, or NULL. */
const rbl_vehicle_param_info *rbl_vehicle_param_find(rbl_vehicle_kind kind, const char *name);

/* The value of parameter p in def (p must be of def's kind). */
double rbl_vehicle_param_get(const rbl_vehicle_def *def, const rbl_vehicle_param_info *p);

/* Set parameter name of def to value and validate the whole definition (file names the messages). On an
 * error (unknown name for this kind, a value outside [min, max] or one the validator rejects, NaN) def is
 * left unchanged and err names the parameter, the value and the expected range. */
rbl_status rbl_vehicle_param_set(rbl_vehicle_def *def, const char *name, double value, const char *file,
                                 rbl_error *err);

#ifdef __cplusplus
}
#endif
#endif
