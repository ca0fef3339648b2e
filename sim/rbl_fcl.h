/* The track-boundary check (docs/model.md §5.8): the edges as triangle-mesh walls, the vehicle as an oriented box
 * leaned by phi~ at every station and swept between stations. FCL (0.7) is wrapped in rbl_fcl.cpp behind the
 * plain C functions below (opaque handles, arrays; exceptions caught); the check itself is C. */
#ifndef RBL_FCL_H
#define RBL_FCL_H

#include <stddef.h>

#include "rbl_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- the FCL adapter ---- */
/* An FCL triangle mesh (opaque; immutable once built). */
typedef struct rbl_fcl_mesh rbl_fcl_mesh;

/* A BVH (OBBRSS) triangle mesh from vertices[3 * vertex_count] (m) and triangles[3 * triangle_count] (vertex
 * indices), both copied. Returns the new mesh, which the caller destroys, or NULL on failure. */
rbl_fcl_mesh *rbl_fcl_mesh_create(const double *vertices, size_t vertex_count, const int *triangles,
                                  size_t triangle_count);
/* Free a mesh; mesh may be NULL. */
void rbl_fcl_mesh_destroy(rbl_fcl_mesh *mesh);

/* A box of full sizes size[3] at pose (rotation R row-major 3x3, translation t) against the mesh: the
 * distance (0 when colliding) and whether they collide. Returns 0, or -1 when FCL failed. */
int rbl_fcl_box_distance(const rbl_fcl_mesh *mesh, const double size[3], const double R[9], const double t[3],
                         double *distance, int *collide);

/* The box swept from pose 0 to pose 1 (collision tests at 7 poses, the ends included: translation linear,
 * rotation slerp): *collide and the first pose fraction in contact. */
int rbl_fcl_box_sweep(const rbl_fcl_mesh *mesh, const double size[3], const double R0[9], const double t0[3],
                      const double R1[9], const double t1[3], int *collide, double *time_of_contact);

/* The adapter's functions as the plugin libribbonlap-fcl.so returns them (rbl_fcl.cpp); the four functions
 * above call through it once rbl_fcl_require has loaded the plugin. */
#define RBL_FCL_ABI 1
typedef struct rbl_fcl_api {
    int abi; /* RBL_FCL_ABI */
    rbl_fcl_mesh *(*mesh_create)(const double *, size_t, const int *, size_t); /* rbl_fcl_mesh_create */
    void (*mesh_destroy)(rbl_fcl_mesh *);                                       /* rbl_fcl_mesh_destroy */
    int (*box_distance)(const rbl_fcl_mesh *, const double *, const double *, const double *, double *,
                        int *);                                                 /* rbl_fcl_box_distance */
    int (*box_sweep)(const rbl_fcl_mesh *, const double *, const double *, const double *, const double *,
                     const double *, int *, double *);                         /* rbl_fcl_box_sweep */
} rbl_fcl_api;
/* Load the plugin (once per process); RBL_ERR_USAGE with a one-line error naming it when it is missing. */
rbl_status rbl_fcl_require(rbl_error *err);

/* ---- the check ---- */
#include "rbl_path.h"
#include "rbl_profile.h"
#include "rbl_road.h"
#include "rbl_vehicle.h"

/* The most contact intervals a boundary report lists. */
#define RBL_MAX_INTERVALS 256

/* An interval of s where the vehicle's body touches or crosses an edge. */
typedef struct rbl_boundary_interval {
    double s_start, s_end; /* m */
    int side;              /* -1 left wall, +1 right wall */
    int crossed;           /* 1: the footprint is (partly) outside the edge, 0: touching the wall */
} rbl_boundary_interval;

/* The result of a boundary check (plain data). */
typedef struct rbl_boundary_report {
    double min_clearance;   /* m, smallest distance from the box to a wall over the lap */
    double s_min_clearance; /* m, where it is */
    size_t interval_count;  /* intervals listed (at most RBL_MAX_INTERVALS) */
    rbl_boundary_interval intervals[RBL_MAX_INTERVALS]; /* in order of s; none when the path is clear */
    size_t stations;        /* stations checked */
    double seconds;         /* wall-clock time */
} rbl_boundary_report;

/* Check the path (with its lap for the lean angle; lap may be NULL: upright) on road for the vehicle's body
 * box, into *report. A path that touches or crosses an edge is a result (intervals), not an error; errors
 * (RBL_ERR_INTERNAL, RBL_ERR_NOMEM) only for FCL failures or memory. */
rbl_status rbl_boundary_check(const rbl_road *road, const rbl_path *path, const rbl_lap *lap,
                              const rbl_vehicle *vehicle, rbl_boundary_report *report, rbl_error *err);

/* The wall meshes of a road at a path's stations, built once for repeated checks (the optimiser); opaque. */
typedef struct rbl_boundary_walls rbl_boundary_walls;
/* Build the walls of road along path's stations. Returns the new walls, which the caller destroys, or NULL
 * when out of memory or FCL failed. */
rbl_boundary_walls *rbl_boundary_walls_create(const rbl_road *road, const rbl_path *path);
/* Free the walls; walls may be NULL. */
void rbl_boundary_walls_destroy(rbl_boundary_walls *walls);
/* rbl_boundary_check with walls built once by rbl_boundary_walls_create for the same road and a path with
 * the same stations (its offsets may have changed). */
rbl_status rbl_boundary_check_walls(const rbl_boundary_walls *walls, const rbl_road *road, const rbl_path *path,
                                    const rbl_lap *lap, const rbl_vehicle *vehicle, rbl_boundary_report *report,
                                    rbl_error *err);

#ifdef __cplusplus
}
#endif
#endif
