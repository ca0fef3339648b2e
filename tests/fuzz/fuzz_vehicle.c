/* Fuzz harness: the YAML vehicle loader (vehicle/rbl_vehicle_io.c, libcyaml and the libyaml pre-scan), then
 * the compiled vehicle's envelope at one state when it loads. */
#include "fuzz_common.h"
#include "rbl_vehicle.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    const char *path = fuzz_write("vehicle.yaml", data, size);
    if (!path) return 0;
    rbl_vehicle_def def;
    rbl_error err;
    if (rbl_vehicle_def_load(path, &def, &err) == RBL_OK) {
        rbl_vehicle *v = rbl_vehicle_create(&def);
        if (v) {
            rbl_bounds b;
            rbl_vehicle_bounds(v, 20.0, 9.81, 3.0, &b);
            rbl_vehicle_destroy(v);
        }
    }
    rbl_vehicle_def_free(&def);
    return 0;
}
