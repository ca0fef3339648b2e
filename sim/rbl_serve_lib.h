/* The preview server's libraries through the plugin libribbonlap-serve.so (sim/rbl_serve_plugin.c), which
 * links libmicrohttpd and Jansson: the server is compiled against their headers (for the types) and reaches
 * each function through the plugin's table, loaded by rbl_serve_lib_require when the server starts or a
 * request is handled. Every other command runs without either library. */
#ifndef RBL_SERVE_LIB_H
#define RBL_SERVE_LIB_H

#include <jansson.h>
#include <microhttpd.h>

#include "rbl_status.h"

/* The functions called, X(name) each (Jansson's json_object_foreach and json_decref use the iterators and
 * json_delete). */
#define RBL_SERVE_LIB_FUNCTIONS(X)                                                                                 \
    X(MHD_add_response_header) X(MHD_create_response_from_buffer) X(MHD_destroy_response)                          \
    X(MHD_lookup_connection_value) X(MHD_queue_response) X(MHD_start_daemon) X(MHD_stop_daemon) X(json_delete)     \
    X(json_loadb) X(json_number_value) X(json_object) X(json_object_get) X(json_object_size) X(json_string_value) \
    X(json_object_iter) X(json_object_iter_key) X(json_object_iter_value) X(json_object_key_to_iter)               \
    X(json_object_iter_next)

/* The layout version of rbl_serve_lib_api: raise it when the list above changes. */
#define RBL_SERVE_LIB_ABI 1

/* The plugin's table: abi first, then a pointer to each function of the list. */
typedef struct rbl_serve_lib_api {
    int abi;
#define RBL_SERVE_LIB_MEMBER(f) __typeof__(f) *f;
    RBL_SERVE_LIB_FUNCTIONS(RBL_SERVE_LIB_MEMBER)
#undef RBL_SERVE_LIB_MEMBER
} rbl_serve_lib_api;

/* Load the plugin (once per process); RBL_ERR_USAGE with a one-line error naming it when it is missing. */
rbl_status rbl_serve_lib_require(rbl_error *err);
/* The loaded table (after a successful rbl_serve_lib_require). */
const rbl_serve_lib_api *rbl_serve_lib_loaded(void);

/* Outside the plugin, every call goes through the table (Jansson's inline json_decref as well). */
#ifndef RBL_SERVE_LIB_PLUGIN
#define RBL_SERVE_LIB_CALL(f) (rbl_serve_lib_loaded()->f)
#define MHD_add_response_header RBL_SERVE_LIB_CALL(MHD_add_response_header)
#define MHD_create_response_from_buffer RBL_SERVE_LIB_CALL(MHD_create_response_from_buffer)
#define MHD_destroy_response RBL_SERVE_LIB_CALL(MHD_destroy_response)
#define MHD_lookup_connection_value RBL_SERVE_LIB_CALL(MHD_lookup_connection_value)
#define MHD_queue_response RBL_SERVE_LIB_CALL(MHD_queue_response)
#define MHD_start_daemon RBL_SERVE_LIB_CALL(MHD_start_daemon)
#define MHD_stop_daemon RBL_SERVE_LIB_CALL(MHD_stop_daemon)
#define json_loadb RBL_SERVE_LIB_CALL(json_loadb)
#define json_number_value RBL_SERVE_LIB_CALL(json_number_value)
#define json_object RBL_SERVE_LIB_CALL(json_object)
#define json_object_get RBL_SERVE_LIB_CALL(json_object_get)
#define json_object_size RBL_SERVE_LIB_CALL(json_object_size)
#define json_string_value RBL_SERVE_LIB_CALL(json_string_value)
#define json_object_iter RBL_SERVE_LIB_CALL(json_object_iter)
#define json_object_iter_key RBL_SERVE_LIB_CALL(json_object_iter_key)
#define json_object_iter_value RBL_SERVE_LIB_CALL(json_object_iter_value)
#define json_object_key_to_iter RBL_SERVE_LIB_CALL(json_object_key_to_iter)
#define json_object_iter_next RBL_SERVE_LIB_CALL(json_object_iter_next)
/* json_decref as Jansson's inline defines it, with json_delete through the table */
static inline void rbl_json_decref(json_t *json) {
    if (json && json->refcount != (size_t)-1 && JSON_INTERNAL_DECREF(json) == 0) RBL_SERVE_LIB_CALL(json_delete)(json);
}
#define json_decref rbl_json_decref
#endif

#endif
