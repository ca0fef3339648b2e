/* The core's side of the plot plugin (rbl_plplot.h). */
#include "rbl_plplot.h"

#include <assert.h>
#include <stddef.h>

#include "rbl_plugin.h"

/* Set by the first successful load (a pointer written once, to the same table every time). */
static const rbl_plplot_api *plplot;

rbl_status rbl_plplot_require(rbl_error *err) {
    const void *table = NULL;
    rbl_status st = rbl_plugin_table("plot", "rbl_plplot_plugin", RBL_PLPLOT_ABI, "plots and reports (PLplot)", &table, err);
    if (!st) plplot = table;
    return st;
}

const rbl_plplot_api *rbl_plplot_loaded(void) {
    assert(plplot && "rbl_plplot_require first");
    return plplot;
}
