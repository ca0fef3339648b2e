/* Plugins: the parts of ribbonlap that need heavy libraries (GDAL and PROJ for geographic input, PLplot for
 * plots, libmicrohttpd and Jansson for the preview server) live in small shared libraries of their own,
 * libribbonlap-<name>.so, opened with dlopen when a command first needs them. A lap on a ribbon file loads
 * none of them, so it starts without the ~110 libraries GDAL pulls in; the Python core imports without GDAL.
 *
 * Each plugin exports one function, named by the caller, that returns a table of function pointers (a
 * struct the caller and the plugin share through a header, filled with the addresses of the library's own
 * functions). The plugin needs nothing from ribbonlap itself. */
#ifndef RBL_PLUGIN_H
#define RBL_PLUGIN_H

#include "rbl_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The table of plugin `name` ("geo" for libribbonlap-geo.so): opened on first use and kept for the life of
 * the process (thread-safe; a failed load is retried on the next call). entry is the exported function that
 * returns the table; abi its layout version, which the table's first int must equal. what says, for the
 * error, what needs the plugin ("geographic input (KML, GPX, GeoJSON, lat/lon, DEM)").
 *
 * The plugin is looked for in $RIBBONLAP_PLUGIN_DIR alone when that is set; otherwise beside the library or
 * program that contains ribbonlap (and in its ../lib), in the build tree and in the install prefix's
 * library folder. On failure *table is NULL and the status RBL_ERR_USAGE, with a one-line error naming the
 * plugin, where it was looked for and why it did not load. */
rbl_status rbl_plugin_table(const char *name, const char *entry, int abi, const char *what, const void **table,
                            rbl_error *err);

#ifdef __cplusplus
}
#endif
#endif
