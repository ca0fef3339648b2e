/* vehicle/: the main parameters of a vehicle definition by name, for tools that change a loaded vehicle (the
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

/* One tunable parameter: its key path, labels, the vehicle kind it belongs to and its ranges. The entries are
 * static tables of the library (never freed, shareable by threads); a pointer to one is also the handle that
 * rbl_vehicle_param_get takes. */
typedef struct rbl_vehicle_param_info {
    const char *name;      /* key path in the vehicle file, e.g. "chassis.mass" */
    const char *label;     /* short human name, e.g. "mass" */
    const char *unit;      /* SI unit, "-" when dimensionless */
    rbl_vehicle_kind kind; /* the vehicle kind that has it */
    double lo, hi;         /* a sensible interactive range, for sliders */
    double min, max;       /* the values rbl_vehicle_param_set accepts: physically possible ones, narrower than the
                            * validator's where its range is open (a mass of 1e308 kg passes the validator, and the
                            * lap then does not end) */
} rbl_vehicle_param_info;

/* The number of parameters in the table, of every vehicle kind (rbl_vehicle_param(k) for k below it). */
size_t rbl_vehicle_param_count(void);
/* Parameter k of the table, in display order (the motorcycle's first, then the g-g table's and the GGV's):
 * a static entry, never NULL for k < rbl_vehicle_param_count(), NULL for a larger k. Check ->kind before
 * using it on a definition. */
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
