/* Fuzz harness: the edge readers (road/rbl_road_input.c): the first byte picks the format, CSV (one file: TUM
 * bounds or a centreline), or a KML, GPX or GeoJSON left edge read with the bundled Mugello right edge. */
#include "fuzz_common.h"
#include "rbl_road.h"
#include "rbl_road_build.h"
#include "rbl_road_input.h"

#ifndef RBL_SOURCE_DIR
#define RBL_SOURCE_DIR "."
#endif

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    if (size < 1) return 0;
    static const char *const names[4] = {"edges.csv", "left.kml", "left.gpx", "left.geojson"};
    int kind = data[0] % 4;
    const char *path = fuzz_write(names[kind], data + 1, size - 1);
    if (!path) return 0;
    const char *paths[2] = {path, RBL_SOURCE_DIR "/examples/data/mugello/mugello_right_3d.kml"};
    rbl_input_options o = rbl_input_options_default();
    o.width = 10.0;
    rbl_edges edges;
    rbl_error err;
    if (rbl_edges_read(paths, kind == 0 ? 1 : 2, &o, &edges, &err) == RBL_OK) rbl_edges_free(&edges);
    return 0;
}
