/* Fuzz harness: the ribbon reader (road/rbl_road_io.c), then a centreline path on what it read (the path's
 * station count comes from the ribbon's length: the s_m = 1e300 overflow of issue 15). */
#include "fuzz_common.h"
#include "rbl_path.h"
#include "rbl_road.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    const char *path = fuzz_write("ribbon.csv", data, size);
    if (!path) return 0;
    rbl_road *road = NULL;
    rbl_error err;
    if (rbl_road_read(path, -1, &road, &err) == RBL_OK) {
        rbl_path_options o = rbl_path_options_default();
        o.step = 4.0;
        rbl_path *p = NULL;
        if (rbl_path_create(road, NULL, NULL, 0, &o, &p, &err) == RBL_OK) rbl_path_destroy(p);
        rbl_road_destroy(road);
    }
    return 0;
}
