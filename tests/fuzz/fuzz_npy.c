/* Fuzz harness: the NumPy .npy reader (vehicle/rbl_vehicle_io.c): header, shape and payload. */
#include "fuzz_common.h"
#include "rbl_vehicle.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    const char *path = fuzz_write("input.npy", data, size);
    if (!path) return 0;
    double *values = NULL;
    size_t shape[4], ndim = 0;
    rbl_error err;
    if (rbl_npy_read(path, &values, shape, &ndim, &err) == RBL_OK) {
        /* the shape must describe what was allocated: touch the last element */
        size_t count = 1;
        for (size_t i = 0; i < ndim; ++i) count *= shape[i];
        volatile double last = count ? values[count - 1] : 0.0;
        (void)last;
    }
    free(values);
    return 0;
}
