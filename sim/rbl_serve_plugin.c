/* libribbonlap-serve.so: the preview server's plugin (rbl_serve_lib.h). It links libmicrohttpd and Jansson
 * and returns the addresses of the functions the server calls; it needs nothing from ribbonlap. */
#define RBL_SERVE_LIB_PLUGIN
#include "rbl_serve_lib.h"

/* The entry point the server looks up (rbl_plugin_table). */
const rbl_serve_lib_api *rbl_serve_lib_plugin(void);

const rbl_serve_lib_api *rbl_serve_lib_plugin(void) {
#define RBL_SERVE_LIB_ADDRESS(f) .f = f,
    static const rbl_serve_lib_api api = {.abi = RBL_SERVE_LIB_ABI, RBL_SERVE_LIB_FUNCTIONS(RBL_SERVE_LIB_ADDRESS)};
#undef RBL_SERVE_LIB_ADDRESS
    return &api;
}
