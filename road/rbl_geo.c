/* The core's side of the geographic-input plugin (rbl_geo.h). */
#include "rbl_geo.h"

#include <assert.h>
#include <stddef.h>

#include "rbl_plugin.h"

/* Set once by the first successful load, read without the lock after it (a pointer written once). */
static const rbl_geo_api *geo;

rbl_status rbl_geo_require(rbl_error *err) {
    const void *table = NULL;
    rbl_status st = rbl_plugin_table("geo", "rbl_geo_plugin", RBL_GEO_ABI,
                                     "geographic input (KML, GPX, GeoJSON, lat/lon, DEM rasters)", &table, err);
    if (!st) geo = table;
    return st;
}

const rbl_geo_api *rbl_geo_loaded(void) {
    assert(geo && "rbl_geo_require first");
    return geo;
}
