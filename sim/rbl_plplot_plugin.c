/* libribbonlap-plot.so: the plot plugin (rbl_plplot.h). It links PLplot and returns the addresses of the
 * functions ribbonlap calls; it needs nothing from ribbonlap. */
#define RBL_PLPLOT_PLUGIN
#include "rbl_plplot.h"

/* The entry point the core looks up (rbl_plugin_table). */
const rbl_plplot_api *rbl_plplot_plugin(void);

const rbl_plplot_api *rbl_plplot_plugin(void) {
#define RBL_PLPLOT_ADDRESS(f) .f = f,
    static const rbl_plplot_api api = {.abi = RBL_PLPLOT_ABI, RBL_PLPLOT_FUNCTIONS(RBL_PLPLOT_ADDRESS)};
#undef RBL_PLPLOT_ADDRESS
    return &api;
}
