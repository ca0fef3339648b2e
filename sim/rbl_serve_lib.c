/* The server's side of the serve plugin (rbl_serve_lib.h). */
#include "rbl_serve_lib.h"

#include <assert.h>
#include <stddef.h>

#include "rbl_plugin.h"

/* Set by the first successful load (a pointer written once, to the same table every time). */
static const rbl_serve_lib_api *serve_lib;

rbl_status rbl_serve_lib_require(rbl_error *err) {
    const void *table = NULL;
    rbl_status st = rbl_plugin_table("serve", "rbl_serve_lib_plugin", RBL_SERVE_LIB_ABI,
                                     "the preview server (libmicrohttpd, Jansson)", &table, err);
    if (!st) serve_lib = table;
    return st;
}

const rbl_serve_lib_api *rbl_serve_lib_loaded(void) {
    assert(serve_lib && "rbl_serve_lib_require first");
    return serve_lib;
}
