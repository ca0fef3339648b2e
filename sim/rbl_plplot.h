/* Plots through the plugin libribbonlap-plot.so (sim/rbl_plplot_plugin.c), which links PLplot: the plotting
 * code is compiled against PLplot's header (for the types, and its "plinit" -> "c_plinit" names) and reaches
 * each function through the plugin's table, loaded by rbl_plplot_require on the first page
 * (rbl_page_begin). A command that draws nothing never loads PLplot. */
#ifndef RBL_PLPLOT_H
#define RBL_PLPLOT_H

#include <plplot/plplot.h>

#include "rbl_status.h"

/* The PLplot functions ribbonlap calls, X(name) each (their c_ names). */
#define RBL_PLPLOT_FUNCTIONS(X) \
    X(c_pladv) X(c_plbox) X(c_plcol0) X(c_plcol1) X(c_plcolorbar) X(c_plend1) X(c_plfill) X(c_plfontld) \
    X(c_plgchr) X(c_plgspa) X(c_plgvpd) X(c_plinit) X(c_pljoin) X(c_pllab) X(c_pllegend) X(c_plline) X(c_pllsty) \
    X(c_plmkstrm) X(c_plmtex) X(c_plpoin) X(c_plptex) X(c_plschr) X(c_plscmap0n) X(c_plscmap1l) X(c_plscol0) \
    X(c_plscolbg) X(c_plsdev) X(c_plsetopt) X(c_plsfnam) X(c_plssym) X(c_plstyl) X(c_plsxax) X(c_plsyax) \
    X(c_plvpor) X(c_plwidth) X(c_plwind)

/* The layout version of rbl_plplot_api: raise it when the list above changes. */
#define RBL_PLPLOT_ABI 1

/* The plugin's table: abi first, then a pointer to each function of the list. */
typedef struct rbl_plplot_api {
    int abi;
#define RBL_PLPLOT_MEMBER(f) __typeof__(f) *f;
    RBL_PLPLOT_FUNCTIONS(RBL_PLPLOT_MEMBER)
#undef RBL_PLPLOT_MEMBER
} rbl_plplot_api;

/* Load the plugin (once per process); RBL_ERR_USAGE with a one-line error naming it when it is missing. */
rbl_status rbl_plplot_require(rbl_error *err);
/* The loaded table (after a successful rbl_plplot_require). */
const rbl_plplot_api *rbl_plplot_loaded(void);

/* Outside the plugin, every PLplot call goes through the table (plinit() -> c_plinit() -> the table's). */
#ifndef RBL_PLPLOT_PLUGIN
#define c_pladv (rbl_plplot_loaded()->c_pladv)
#define c_plbox (rbl_plplot_loaded()->c_plbox)
#define c_plcol0 (rbl_plplot_loaded()->c_plcol0)
#define c_plcol1 (rbl_plplot_loaded()->c_plcol1)
#define c_plcolorbar (rbl_plplot_loaded()->c_plcolorbar)
#define c_plend1 (rbl_plplot_loaded()->c_plend1)
#define c_plfill (rbl_plplot_loaded()->c_plfill)
#define c_plfontld (rbl_plplot_loaded()->c_plfontld)
#define c_plgchr (rbl_plplot_loaded()->c_plgchr)
#define c_plgspa (rbl_plplot_loaded()->c_plgspa)
#define c_plgvpd (rbl_plplot_loaded()->c_plgvpd)
#define c_plinit (rbl_plplot_loaded()->c_plinit)
#define c_pljoin (rbl_plplot_loaded()->c_pljoin)
#define c_pllab (rbl_plplot_loaded()->c_pllab)
#define c_pllegend (rbl_plplot_loaded()->c_pllegend)
#define c_plline (rbl_plplot_loaded()->c_plline)
#define c_pllsty (rbl_plplot_loaded()->c_pllsty)
#define c_plmkstrm (rbl_plplot_loaded()->c_plmkstrm)
#define c_plmtex (rbl_plplot_loaded()->c_plmtex)
#define c_plpoin (rbl_plplot_loaded()->c_plpoin)
#define c_plptex (rbl_plplot_loaded()->c_plptex)
#define c_plschr (rbl_plplot_loaded()->c_plschr)
#define c_plscmap0n (rbl_plplot_loaded()->c_plscmap0n)
#define c_plscmap1l (rbl_plplot_loaded()->c_plscmap1l)
#define c_plscol0 (rbl_plplot_loaded()->c_plscol0)
#define c_plscolbg (rbl_plplot_loaded()->c_plscolbg)
#define c_plsdev (rbl_plplot_loaded()->c_plsdev)
#define c_plsetopt (rbl_plplot_loaded()->c_plsetopt)
#define c_plsfnam (rbl_plplot_loaded()->c_plsfnam)
#define c_plssym (rbl_plplot_loaded()->c_plssym)
#define c_plstyl (rbl_plplot_loaded()->c_plstyl)
#define c_plsxax (rbl_plplot_loaded()->c_plsxax)
#define c_plsyax (rbl_plplot_loaded()->c_plsyax)
#define c_plvpor (rbl_plplot_loaded()->c_plvpor)
#define c_plwidth (rbl_plplot_loaded()->c_plwidth)
#define c_plwind (rbl_plplot_loaded()->c_plwind)
#endif

#endif
