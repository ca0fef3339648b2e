/* vehicle/: the scalars of a vehicle definition addressed by the key paths of its YAML file
 * (docs/vehicle-file.md): "chassis.mass", "engine.torque_scale", "transmission.gear_ratios[2]".
 *
 * Sweeps and sensitivities change one definition field at a time by name: set the value, then validate the
 * whole definition once (rbl_vehicle_def_validate), so that a combination that breaks a cross-field rule
 * (cog_rear < wheelbase, decreasing gear ratios) is caught like a bad file. Values are in the file's units
 * (envelope.contact_min_g in g; everything else SI). Every key also has a documented sensitivity step and a
 * physical range (docs/input-ranges.md): this table is the one place where the vehicle keys are listed. */
#ifndef RBL_VEHICLE_KEYS_H
#define RBL_VEHICLE_KEYS_H

#include <stddef.h>

#include "rbl_status.h"
#include "rbl_vehicle.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Set the scalar at key to value (no validation). Errors (RBL_ERR_VALUE, file used as the message's file,
 * may be NULL): an unknown key, a key of another vehicle kind, an index past the table's length, a key
 * that cannot change on its own ("gravity" also sets the path's gravity). */
rbl_status rbl_vehicle_key_set(rbl_vehicle_def *def, const char *key, double value, const char *file,
                               rbl_error *err);

/* The value at key into *value (file units); errors as for rbl_vehicle_key_set. */
rbl_status rbl_vehicle_key_get(const rbl_vehicle_def *def, const char *key, double *value, const char *file,
                               rbl_error *err);

/* The documented sensitivity step of key at the definition's value (> 0, file units): an absolute step
 * (5 kg of mass, 0.05 of friction) or a fraction of |value| (the jerk coefficients); 0 for unknown keys. */
double rbl_vehicle_key_step(const rbl_vehicle_def *def, const char *key);

/* The unit of key as printed in tables ("kg", "m", "-"); "" for unknown keys. */
const char *rbl_vehicle_key_unit(const char *key);

/* Check every value of def's kind against its key's documented physical range (docs/input-ranges.md; lists
 * entry by entry): RBL_ERR_VALUE naming the key (with its index), the value and the range, file as the
 * message's file (may be NULL). rbl_vehicle_def_validate calls it before its cross-field rules. */
rbl_status rbl_vehicle_key_check_ranges(const rbl_vehicle_def *def, const char *file, rbl_error *err);

/* The physical range [*min, *max] of key (file units; an index is ignored); -1 for unknown keys, else 0. min and
 * max may be NULL. */
int rbl_vehicle_key_range(const char *key, double *min, double *max);

/* Bytes of one key path, with its NUL. */
#define RBL_VEHICLE_KEY_LEN 48
/* The parameters of def's kind that a sensitivity study perturbs, in the order of the vehicle file, into
 * names[0..max) (caller-owned, RBL_VEHICLE_KEY_LEN bytes each). body = 1 adds the body keys (they move an
 * optimised line's margin only). Keys whose value switches a feature off (v_max = 0) are left out. Returns
 * the number of keys written. */
size_t rbl_vehicle_key_parameters(const rbl_vehicle_def *def, int body, char (*names)[RBL_VEHICLE_KEY_LEN],
                                  size_t max);

#ifdef __cplusplus
}
#endif
#endif
