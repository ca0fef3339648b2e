/* The FCL adapter's functions (rbl_fcl.h) through the plugin libribbonlap-fcl.so. */
#include "rbl_fcl.h"

#include <assert.h>

#include "rbl_plugin.h"

/* Set by the first successful load (a pointer written once, to the same table every time). */
static const rbl_fcl_api *fcl;

rbl_status rbl_fcl_require(rbl_error *err) {
    const void *table = NULL;
    rbl_status st = rbl_plugin_table("fcl", "rbl_fcl_plugin", RBL_FCL_ABI, "the boundary check (FCL)", &table, err);
    if (!st) fcl = table;
    return st;
}

static const rbl_fcl_api *loaded(void) {
    assert(fcl && "rbl_fcl_require first");
    return fcl;
}

rbl_fcl_mesh *rbl_fcl_mesh_create(const double *vertices, size_t vertex_count, const int *triangles,
                                  size_t triangle_count) {
    return loaded()->mesh_create(vertices, vertex_count, triangles, triangle_count);
}

void rbl_fcl_mesh_destroy(rbl_fcl_mesh *mesh) {
    if (mesh) loaded()->mesh_destroy(mesh);
}

int rbl_fcl_box_distance(const rbl_fcl_mesh *mesh, const double size[3], const double R[9], const double t[3],
                         double *distance, int *collide) {
    return loaded()->box_distance(mesh, size, R, t, distance, collide);
}

int rbl_fcl_box_sweep(const rbl_fcl_mesh *mesh, const double size[3], const double R0[9], const double t0[3],
                      const double R1[9], const double t1[3], int *collide, double *time_of_contact) {
    return loaded()->box_sweep(mesh, size, R0, t0, R1, t1, collide, time_of_contact);
}
