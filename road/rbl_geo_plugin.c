/* libribbonlap-geo.so: the plugin of geographic input (rbl_geo.h). It links GDAL and PROJ and returns the
 * addresses of the functions ribbonlap calls; it needs nothing from ribbonlap. */
#include "rbl_geo.h"

/* The entry point the core looks up (rbl_plugin_table). */
const rbl_geo_api *rbl_geo_plugin(void);

const rbl_geo_api *rbl_geo_plugin(void) {
#define RBL_GEO_ADDRESS(f) .f = f,
    static const rbl_geo_api api = {.abi = RBL_GEO_ABI, RBL_GEO_FUNCTIONS(RBL_GEO_ADDRESS)};
#undef RBL_GEO_ADDRESS
    return &api;
}
