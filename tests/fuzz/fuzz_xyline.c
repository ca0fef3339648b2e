/* Fuzz harness: a racing line given by its plan positions (x_m,y_m, e.g. GRTO's traj_race_cl; the reader in
 * profile/rbl_path_xy.c), expressed over a fixed closed road (the ring of the ribbon corpus, 150 m radius,
 * 10 m wide), then set as a path's offsets as `lap --path` does: the projection onto the road's normals and the
 * Hermite rebuild are where a hostile line (points beyond the spine's centre of curvature, repeated points,
 * huge coordinates) could overflow or divide by zero. */
#include "fuzz_common.h"
#include "rbl_path.h"
#include "rbl_road.h"

/* the road, read once: every input is a line over the same ring */
static rbl_road *ring_road(void) {
    static rbl_road *road;
    static int tried;
    if (!tried) {
        tried = 1;
        rbl_error err;
        if (rbl_road_read(RBL_SOURCE_DIR "/tests/fuzz/corpus/ribbon/ring.csv", -1, &road, &err) != RBL_OK) road = NULL;
    }
    return road;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    rbl_road *road = ring_road();
    const char *path = fuzz_write("line.csv", data, size);
    if (!road || !path || !rbl_path_file_is_xy(path)) return 0;
    double *s = NULL, *n = NULL, *dn = NULL, *ddn = NULL;
    size_t count = 0;
    rbl_error err;
    if (rbl_path_read_xy(path, road, 2.0, &s, &n, &dn, &ddn, &count, &err) == RBL_OK) {
        rbl_path_options o = rbl_path_options_default();
        o.step = 2.0;
        rbl_path *p = NULL;
        if (rbl_path_create(road, NULL, NULL, 0, &o, &p, &err) == RBL_OK) {
            rbl_path_set_hermite(p, s, n, dn, ddn, count);
            rbl_path_destroy(p);
        }
    }
    free(s);
    free(n);
    free(dn);
    free(ddn);
    return 0;
}
