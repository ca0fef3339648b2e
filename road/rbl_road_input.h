/* Track edge inputs for the road builder: TUM 3D bounds CSV, TUM centreline + widths CSV, WGS84 edges
 * (KML, GPX, GeoJSON through GDAL/OGR; CSV lat,lon[,elev]), and elevation from a DEM raster (GeoTIFF,
 * SRTM .hgt) through GDAL with PROJ transforms. Everything lands in rbl_edges in the internal frame,
 * relative to a recorded origin. */
#ifndef RBL_ROAD_INPUT_H
#define RBL_ROAD_INPUT_H

#include "rbl_road_build.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Options of the edge readers; start from rbl_input_options_default(). */
typedef struct rbl_input_options {
    double width;          /* m, constant full width for a centreline without widths (0: none) */
    int has_origin;        /* 1: origin_lat/lon georeference a local ENU input */
    double origin_lat, origin_lon; /* deg */
    const char *dem;       /* DEM raster path, or NULL; overrides the input's own z (borrowed: read during the call) */
    int flat;              /* 1: the elevation will be dropped (a 2D road): edges may differ in having it */
    const char *layer;     /* vector files: only this layer (KML folder, GPX "tracks", ...), or NULL */
    const char *features[2]; /* vector files: the line features by name (KML <name>, the Name/name field):
                              * with one file, the left and the right edge; with two, one per file (one name
                              * serves both); NULL: the file's only line (two lines for one file) */
    int part;              /* a MultiGeometry: 0 refuses one of several lines, k >= 1 takes line k, -1 joins
                            * them end to end */
} rbl_input_options;

/* No width, no origin, no DEM. */
rbl_input_options rbl_input_options_default(void);

/* Read one or two input files (path_count paths) into edges: one CSV (TUM bounds, or a centreline with
 * widths), or a left and a right edge file in WGS84 (KML/GPX/GeoJSON/CSV lat,lon[,elev]). Which is which is
 * told by the file names when they contain "left"/"right", else the first is the left edge. Geographic
 * input is projected to its UTM zone and put in the internal frame about the left edge's first point,
 * which becomes edges->geo. options may be NULL (the defaults). edges is overwritten; on success the
 * caller releases it with rbl_edges_free, on failure it holds nothing. One CSV may also be a centreline
 * x_m,y_m or lat,lon with widths, and one vector file may hold both edges (features). KML coordinates separated by any whitespace are read; the builder fixes a swap of
 * the edges. Errors name the file and row: fewer than 4 points, an ambiguous or missing feature, elevation
 * on one edge only (without a DEM or flat), mixed geographic and local edges. */
rbl_status rbl_edges_read(const char *const *paths, size_t path_count, const rbl_input_options *options,
                          rbl_edges *edges, rbl_error *err);

/* A ribbon straight through a centreline CSV (x_m, y_m[, z_m][, psi_rad][, w_tr_right_m, w_tr_left_m], ENU
 * m), without the identification fit: for importing a racing line as a road. width > 0 (m, full width)
 * overrides the widths; without width columns it is required. Closed when the ends meet (within 20 m and
 * 5 % of the length). On success *out is a new road the caller destroys; on failure NULL. */
rbl_status rbl_road_from_line(const char *path, double width, rbl_road **out, rbl_error *err);

/* A DEM raster opened for bilinear sampling in any CRS (opaque; one thread at a time). */
typedef struct rbl_dem rbl_dem;

/* Open a raster GDAL reads (GeoTIFF, SRTM .hgt) and load its first band. On success *out is a new DEM the
 * caller closes with rbl_dem_close; on failure NULL (RBL_ERR_IO, RBL_ERR_FORMAT). */
rbl_status rbl_dem_open(const char *path, rbl_dem **out, rbl_error *err);
/* Free a DEM; dem may be NULL. */
void rbl_dem_close(rbl_dem *dem);

/* Elevation (m) at WGS84 lat/lon (deg); an error naming the point when it is outside the raster or on
 * nodata. label names the point in messages (e.g. "left edge point 12"). */
rbl_status rbl_dem_sample(rbl_dem *dem, double lat, double lon, const char *label, double *elevation,
                          rbl_error *err);

/* WGS84 lat/lon (deg, count points) -> easting/northing (m) in the projected CRS epsg (e.g. a UTM zone,
 * rbl_utm_epsg), through PROJ; the output arrays are the caller's. RBL_ERR_INTERNAL when PROJ cannot
 * make the transformation, RBL_ERR_VALUE for a point it cannot transform. */
rbl_status rbl_utm_forward(int epsg, const double *lat, const double *lon, size_t count, double *easting,
                           double *northing, rbl_error *err);
/* The inverse of rbl_utm_forward: easting/northing (m) in CRS epsg -> WGS84 lat/lon (deg). */
rbl_status rbl_utm_inverse(int epsg, const double *easting, const double *northing, size_t count, double *lat,
                           double *lon, rbl_error *err);
/* The EPSG code of the UTM zone holding (lat, lon) in degrees: 326zz north of the equator, 327zz south. */
int rbl_utm_epsg(double lat, double lon);

#ifdef __cplusplus
}
#endif
#endif
