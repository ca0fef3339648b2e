/* Geographic input through the plugin libribbonlap-geo.so (road/rbl_geo_plugin.c): GDAL for vector files
 * (KML, GPX, GeoJSON) and DEM rasters, PROJ for coordinate transformations. The core is compiled against
 * their headers (for the types) but not linked to them: every call goes through the table of function
 * pointers the plugin returns, as RBL_GEO(GDALOpen)(...), after rbl_geo_require has loaded it. */
#ifndef RBL_GEO_H
#define RBL_GEO_H

#include <cpl_conv.h>
#include <cpl_error.h>
#include <gdal.h>
#include <ogr_api.h>
#include <ogr_srs_api.h>
#include <proj.h>

#include "rbl_status.h"

/* The functions of GDAL and PROJ that ribbonlap calls, X(name) each. */
#define RBL_GEO_FUNCTIONS(X)                                                                                       \
    X(CPLPopErrorHandler) X(CPLPushErrorHandler) X(CPLQuietErrorHandler) X(CPLSetConfigOption) X(GDALAllRegister)  \
    X(GDALClose) X(GDALDatasetGetLayer) X(GDALDatasetGetLayerByName) X(GDALDatasetGetLayerCount)                   \
    X(GDALGetGeoTransform) X(GDALGetProjectionRef) X(GDALGetRasterBand) X(GDALGetRasterNoDataValue)                \
    X(GDALGetRasterXSize) X(GDALGetRasterYSize) X(GDALOpen) X(GDALOpenEx) X(GDALRasterIO) X(OGR_FD_GetFieldCount)  \
    X(OGR_FD_GetFieldDefn) X(OGR_FD_GetFieldIndex) X(OGR_F_Destroy) X(OGR_F_GetFieldAsDateTimeEx)                  \
    X(OGR_F_GetFieldAsDouble) X(OGR_F_GetFieldAsString) X(OGR_F_GetFieldIndex) X(OGR_F_GetGeometryRef)             \
    X(OGR_F_IsFieldSetAndNotNull) X(OGR_Fld_GetNameRef) X(OGR_G_GetGeometryCount) X(OGR_G_GetGeometryRef)          \
    X(OGR_G_GetGeometryType) X(OGR_G_GetPoint) X(OGR_G_GetPointCount) X(OGR_G_GetX) X(OGR_G_GetY) X(OGR_G_Is3D)    \
    X(OGR_GT_Flatten) X(OGR_L_GetLayerDefn) X(OGR_L_GetName) X(OGR_L_GetNextFeature) X(OGR_L_GetSpatialRef)        \
    X(OGR_L_ResetReading) X(OSRDestroySpatialReference) X(OSRIsGeographic) X(OSRNewSpatialReference)               \
    X(proj_context_create) X(proj_context_destroy) X(proj_coord) X(proj_create_crs_to_crs) X(proj_destroy)         \
    X(proj_normalize_for_visualization) X(proj_trans)

/* The layout version of rbl_geo_api: raise it when the list above changes. */
#define RBL_GEO_ABI 1

/* The plugin's table: abi first, then a pointer to each function of the list. */
typedef struct rbl_geo_api {
    int abi;
#define RBL_GEO_MEMBER(f) __typeof__(f) *f;
    RBL_GEO_FUNCTIONS(RBL_GEO_MEMBER)
#undef RBL_GEO_MEMBER
} rbl_geo_api;

/* Load the plugin (once per process); RBL_ERR_USAGE with a one-line error naming it when it is missing. */
rbl_status rbl_geo_require(rbl_error *err);
/* The loaded table (after a successful rbl_geo_require). */
const rbl_geo_api *rbl_geo_loaded(void);

/* A GDAL or PROJ function through the plugin. */
#define RBL_GEO(f) (rbl_geo_loaded()->f)

#endif
