/* Track inputs: CSV (TUM bounds, centreline + widths, lat/lon), GDAL/OGR vector edges, GDAL DEM rasters,
 * PROJ projections. Points are gathered in a projected CRS (UTM for geographic input, the file's own
 * frame for local ENU), then shifted to the origin and turned into the internal frame (rbl_enu_to_ned). */
#define _POSIX_C_SOURCE 200809L
#include "rbl_road_input.h"

#include <math.h>

#include "rbl_geo.h"
#include <stdio.h>
#include <stdlib.h>
#include <ctype.h>
#include <string.h>

#include "rbl_csv.h"
#include "rbl_range.h"
#include "rbl_math.h"

static double dist3_pts(const double *a, const double *b) {
    return sqrt(rbl_sq(a[0] - b[0]) + rbl_sq(a[1] - b[1]) + rbl_sq(a[2] - b[2]));
}

rbl_input_options rbl_input_options_default(void) {
    rbl_input_options o;
    memset(&o, 0, sizeof o);
    return o;
}

int rbl_utm_epsg(double lat, double lon) {
    int zone = (int)floor((lon + 180.0) / 6.0) + 1;
    if (zone < 1) zone = 1;
    if (zone > 60) zone = 60;
    return (lat >= 0.0 ? 32600 : 32700) + zone;
}

/* A PROJ transformation between two CRS definitions, normalised to x = lon/easting, y = lat/northing. */
static PJ *make_transform(PJ_CONTEXT *ctx, const char *from, const char *to) {
    PJ *p = RBL_GEO(proj_create_crs_to_crs)(ctx, from, to, NULL);
    if (!p) return NULL;
    PJ *n = RBL_GEO(proj_normalize_for_visualization)(ctx, p);
    RBL_GEO(proj_destroy)(p);
    return n;
}

static rbl_status transform_points(const char *from, const char *to, const double *x, const double *y, size_t n,
                                   double *ox, double *oy, rbl_error *err) {
    /* PROJ through the geo plugin, loaded here on first use */
    rbl_status ld = rbl_geo_require(err);
    if (ld) return ld;
    PJ_CONTEXT *ctx = RBL_GEO(proj_context_create)();
    PJ *p = ctx ? make_transform(ctx, from, to) : NULL;
    if (!p) {
        if (ctx) RBL_GEO(proj_context_destroy)(ctx);
        return rbl_error_set(err, RBL_ERR_INTERNAL, NULL, -1, "a valid CRS pair", "PROJ cannot transform %s to %s", from,
                             to);
    }
    rbl_status st = RBL_OK;
    for (size_t i = 0; i < n; ++i) {
        PJ_COORD c = RBL_GEO(proj_coord)(x[i], y[i], 0.0, 0.0);
        PJ_COORD r = RBL_GEO(proj_trans)(p, PJ_FWD, c);
        if (!isfinite(r.xy.x) || !isfinite(r.xy.y) || r.xy.x == HUGE_VAL) {
            st = rbl_error_set(err, RBL_ERR_VALUE, NULL, -1, "a point PROJ can transform",
                               "point %zu (%.8f, %.8f) from %s to %s", i, x[i], y[i], from, to);
            break;
        }
        ox[i] = r.xy.x;
        oy[i] = r.xy.y;
    }
    RBL_GEO(proj_destroy)(p);
    RBL_GEO(proj_context_destroy)(ctx);
    return st;
}

rbl_status rbl_utm_forward(int epsg, const double *lat, const double *lon, size_t n, double *e, double *no,
                           rbl_error *err) {
    char to[32];
    snprintf(to, sizeof to, "EPSG:%d", epsg);
    return transform_points("EPSG:4326", to, lon, lat, n, e, no, err);
}

rbl_status rbl_utm_inverse(int epsg, const double *e, const double *no, size_t n, double *lat, double *lon,
                           rbl_error *err) {
    char from[32];
    snprintf(from, sizeof from, "EPSG:%d", epsg);
    return transform_points(from, "EPSG:4326", e, no, n, lon, lat, err);
}

/* ---- DEM ---- */

struct rbl_dem {
    char path[512];
    int width, height;
    double gt[6];      /* geotransform */
    double *data;      /* band 1, height x width */
    int has_nodata;
    double nodata;
    int geographic;    /* the raster's cells are in degrees */
    PJ_CONTEXT *ctx;
    PJ *to_raster;     /* WGS84 (lon, lat) -> raster CRS */
};

/* The DEM's cell in metres (east, north) at latitude lat (deg): degrees scaled on the WGS84 sphere for a
 * geographic raster (SRTM), the geotransform's units otherwise (metres in a projected CRS). */
static void dem_cell_m(const rbl_dem *d, double lat, double cell[2]) {
    double kx = 1.0, ky = 1.0;
    if (d->geographic) {
        ky = RBL_PI / 180.0 * 6378137.0;
        kx = ky * cos(lat * RBL_PI / 180.0);
    }
    cell[0] = fabs(d->gt[1]) * kx;
    cell[1] = fabs(d->gt[5]) * ky;
}

rbl_status rbl_dem_open(const char *path, rbl_dem **out, rbl_error *err) {
    *out = NULL;
    /* GDAL through the geo plugin, loaded here on first use */
    rbl_status ld = rbl_geo_require(err);
    if (ld) return ld;
    RBL_GEO(GDALAllRegister)();
    FILE *probe = fopen(path, "rb");
    if (!probe) return rbl_error_set(err, RBL_ERR_IO, path, -1, "a readable DEM raster", "cannot open");
    fclose(probe);
    RBL_GEO(CPLPushErrorHandler)(RBL_GEO(CPLQuietErrorHandler));
    GDALDatasetH ds = RBL_GEO(GDALOpen)(path, GA_ReadOnly);
    RBL_GEO(CPLPopErrorHandler)();
    if (!ds) return rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "a raster GDAL can read (GeoTIFF, SRTM .hgt)",
                                  "not a raster");
    rbl_dem *d = calloc(1, sizeof *d);
    if (!d) {
        RBL_GEO(GDALClose)(ds);
        return rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory");
    }
    snprintf(d->path, sizeof d->path, "%s", path);
    d->width = RBL_GEO(GDALGetRasterXSize)(ds);
    d->height = RBL_GEO(GDALGetRasterYSize)(ds);
    rbl_status st = RBL_OK;
    if (RBL_GEO(GDALGetGeoTransform)(ds, d->gt) != CE_None || d->gt[2] != 0.0 || d->gt[4] != 0.0)
        st = rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "a north-up georeferenced raster", "no usable geotransform");
    const char *wkt = RBL_GEO(GDALGetProjectionRef)(ds);
    if (!st && (!wkt || !wkt[0]))
        st = rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "a raster with a CRS", "the raster has no CRS");
    if (!st && (double)d->width * d->height > 2.0e8)
        st = rbl_error_set(err, RBL_ERR_VALUE, path, -1, "a raster of at most 2e8 pixels", "%d x %d pixels", d->width,
                           d->height);
    if (!st) {
        OGRSpatialReferenceH srs = RBL_GEO(OSRNewSpatialReference)(wkt);
        d->geographic = srs && RBL_GEO(OSRIsGeographic)(srs);
        if (srs) RBL_GEO(OSRDestroySpatialReference)(srs);
        d->ctx = RBL_GEO(proj_context_create)();
        d->to_raster = make_transform(d->ctx, "EPSG:4326", wkt);
        if (!d->to_raster)
            st = rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "a CRS PROJ understands", "cannot use the raster's CRS");
    }
    if (!st) {
        GDALRasterBandH band = RBL_GEO(GDALGetRasterBand)(ds, 1);
        int has = 0;
        d->nodata = RBL_GEO(GDALGetRasterNoDataValue)(band, &has);
        d->has_nodata = has;
        d->data = malloc((size_t)d->width * (size_t)d->height * sizeof(double));
        if (!d->data)
            st = rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory reading the raster");
        else if (RBL_GEO(GDALRasterIO)(band, GF_Read, 0, 0, d->width, d->height, d->data, d->width, d->height, GDT_Float64, 0,
                              0) != CE_None)
            st = rbl_error_set(err, RBL_ERR_IO, path, -1, "a readable raster band", "read error");
    }
    RBL_GEO(GDALClose)(ds);
    if (st) {
        rbl_dem_close(d);
        return st;
    }
    *out = d;
    return RBL_OK;
}

void rbl_dem_close(rbl_dem *d) {
    if (!d) return;
    free(d->data);
    if (d->to_raster) RBL_GEO(proj_destroy)(d->to_raster);
    if (d->ctx) RBL_GEO(proj_context_destroy)(d->ctx);
    free(d);
}

rbl_status rbl_dem_sample(rbl_dem *d, double lat, double lon, const char *label, double *elev, rbl_error *err) {
    PJ_COORD r = RBL_GEO(proj_trans)(d->to_raster, PJ_FWD, RBL_GEO(proj_coord)(lon, lat, 0.0, 0.0));
    /* pixel coordinates of pixel centres: col = (x - gt0)/gt1 - 0.5 */
    double col = (r.xy.x - d->gt[0]) / d->gt[1] - 0.5, row = (r.xy.y - d->gt[3]) / d->gt[5] - 0.5;
    if (!(col >= 0.0 && row >= 0.0 && col <= d->width - 1 && row <= d->height - 1))
        return rbl_error_set(err, RBL_ERR_GEOMETRY, d->path, -1, "a DEM that covers the whole track",
                             "%s (lat %.6f, lon %.6f) is outside the raster", label, lat, lon);
    int c0 = (int)floor(col), r0 = (int)floor(row);
    if (c0 >= d->width - 1) c0 = d->width - 2;
    if (r0 >= d->height - 1) r0 = d->height - 2;
    if (c0 < 0) c0 = 0;
    if (r0 < 0) r0 = 0;
    double fc = col - c0, fr = row - r0;
    double v[4];
    for (int k = 0; k < 4; ++k) {
        int cc = c0 + (k & 1), rr = r0 + (k >> 1);
        if (cc >= d->width) cc = d->width - 1;
        if (rr >= d->height) rr = d->height - 1;
        v[k] = d->data[(size_t)rr * (size_t)d->width + (size_t)cc];
        if ((d->has_nodata && v[k] == d->nodata) || !isfinite(v[k]) || v[k] < -1000.0)
            return rbl_error_set(err, RBL_ERR_VALUE, d->path, -1, "valid elevation (not nodata)",
                                 "%s (lat %.6f, lon %.6f) falls on nodata", label, lat, lon);
    }
    *elev = (1 - fr) * ((1 - fc) * v[0] + fc * v[1]) + fr * ((1 - fc) * v[2] + fc * v[3]);
    return RBL_OK;
}

/* ---- polylines ---- */

typedef struct poly {
    size_t count;
    double *x, *y, *z; /* lon/lat/elev for geographic, metres for local */
    int has_z;
    int geographic;
} poly;

static void poly_free(poly *p) {
    free(p->x);
    free(p->y);
    free(p->z);
    memset(p, 0, sizeof *p);
}

/* n points (storage for at least one, so that an empty line is a count, not a NULL) */
static int poly_alloc(poly *p, size_t n) {
    size_t cap = n ? n : 1;
    p->x = malloc(cap * sizeof(double));
    p->y = malloc(cap * sizeof(double));
    p->z = calloc(cap, sizeof(double));
    p->count = n;
    return p->x && p->y && p->z ? 0 : -1;
}

static int ends_with(const char *s, const char *suffix) {
    size_t n = strlen(s), m = strlen(suffix);
    if (m > n) return 0;
    for (size_t i = 0; i < m; ++i) {
        char a = s[n - m + i], b = suffix[i];
        if (a >= 'A' && a <= 'Z') a = (char)(a - 'A' + 'a');
        if (a != b) return 0;
    }
    return 1;
}

/* ---- vector files (KML, GPX, GeoJSON) ---- */

/* Design: every line feature of the file is gathered first (layer, name, its LineString parts), then one
 * is picked by name or because it is the only one, so that an ambiguous file is an error that lists what
 * it holds instead of a silent choice. GDAL reads the file; for a KML whose <coordinates> GDAL cannot
 * parse (fastest-lap's separate lon, lat and alt by whitespace, which LIBKML reads as an empty line) the
 * placemarks are read from the text by kml_text_candidates. */
typedef struct line_feature {
    char layer[96], name[96];
    size_t part_count;
    poly *parts;
} line_feature;

typedef struct line_features {
    size_t count;
    line_feature *items;
    int empty_lines; /* line geometries GDAL returned without points */
} line_features;

static void features_free(line_features *lf) {
    for (size_t i = 0; i < lf->count; ++i) {
        for (size_t k = 0; k < lf->items[i].part_count; ++k) poly_free(&lf->items[i].parts[k]);
        free(lf->items[i].parts);
    }
    free(lf->items);
    memset(lf, 0, sizeof *lf);
}

static line_feature *features_add(line_features *lf, const char *layer, const char *name) {
    line_feature *grown = realloc(lf->items, (lf->count + 1) * sizeof *grown);
    if (!grown) return NULL;
    lf->items = grown;
    line_feature *it = &lf->items[lf->count++];
    memset(it, 0, sizeof *it);
    snprintf(it->layer, sizeof it->layer, "%s", layer ? layer : "");
    snprintf(it->name, sizeof it->name, "%s", name ? name : "");
    return it;
}

static poly *feature_add_part(line_feature *it, size_t points) {
    poly *grown = realloc(it->parts, (it->part_count + 1) * sizeof *grown);
    if (!grown) return NULL;
    it->parts = grown;
    poly *p = &it->parts[it->part_count++];
    memset(p, 0, sizeof *p);
    if (poly_alloc(p, points) != 0) return NULL;
    p->geographic = 1;
    return p;
}

/* Copy an OGR LineString into a new part (z kept when the geometry is 3D). */
static int add_ogr_line(line_feature *it, OGRGeometryH g) {
    int n = RBL_GEO(OGR_G_GetPointCount)(g);
    poly *p = feature_add_part(it, n > 0 ? (size_t)n : 1);
    if (!p) return -1;
    p->count = n > 0 ? (size_t)n : 0;
    p->has_z = RBL_GEO(OGR_G_Is3D)(g);
    for (int i = 0; i < n; ++i) RBL_GEO(OGR_G_GetPoint)(g, i, &p->x[i], &p->y[i], &p->z[i]);
    return 0;
}

static const char *feature_name(OGRFeatureH f) {
    int fi = RBL_GEO(OGR_F_GetFieldIndex)(f, "Name");
    if (fi < 0) fi = RBL_GEO(OGR_F_GetFieldIndex)(f, "name");
    return fi >= 0 && RBL_GEO(OGR_F_IsFieldSetAndNotNull)(f, fi) ? RBL_GEO(OGR_F_GetFieldAsString)(f, fi) : "";
}

/* Every line feature of an OGR dataset (layer: only that layer, else all). */
static rbl_status ogr_candidates(const char *path, const char *layer, line_features *lf, rbl_error *err) {
    /* GDAL reads a GPX <ele>abc</ele> as 0 m: check the numbers as text first */
    size_t plen = strlen(path);
    if (plen > 4 && strcmp(path + plen - 4, ".gpx") == 0) {
        rbl_status gst = rbl_gpx_check_numbers(path, err);
        if (gst) return gst;
    }
    rbl_status ld = rbl_geo_require(err);
    if (ld) return ld;
    RBL_GEO(GDALAllRegister)();
    RBL_GEO(CPLSetConfigOption)("GPX_ELE_AS_25D", "YES");
    RBL_GEO(CPLPushErrorHandler)(RBL_GEO(CPLQuietErrorHandler));
    GDALDatasetH ds = RBL_GEO(GDALOpenEx)(path, GDAL_OF_VECTOR | GDAL_OF_READONLY, NULL, NULL, NULL);
    RBL_GEO(CPLPopErrorHandler)();
    if (!ds) return rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "KML, GPX or GeoJSON with a LineString",
                                  "GDAL cannot read it as vector data");
    rbl_status st = RBL_OK;
    int layers = RBL_GEO(GDALDatasetGetLayerCount)(ds), layer_found = 0;
    char names[256] = "";
    for (int li = 0; li < layers && !st; ++li) {
        OGRLayerH L = RBL_GEO(GDALDatasetGetLayer)(ds, li);
        const char *lname = RBL_GEO(OGR_L_GetName)(L);
        size_t k = strlen(names);
        if (k + strlen(lname) + 4 < sizeof names) snprintf(names + k, sizeof names - k, "%s'%s'", k ? ", " : "", lname);
        if (layer && strcmp(layer, lname) != 0) continue;
        layer_found = 1;
        OGRSpatialReferenceH srs = RBL_GEO(OGR_L_GetSpatialRef)(L);
        RBL_GEO(OGR_L_ResetReading)(L);
        OGRFeatureH f;
        while (!st && (f = RBL_GEO(OGR_L_GetNextFeature)(L)) != NULL) {
            OGRGeometryH g = RBL_GEO(OGR_F_GetGeometryRef)(f);
            OGRwkbGeometryType type = g ? RBL_GEO(OGR_GT_Flatten)(RBL_GEO(OGR_G_GetGeometryType)(g)) : wkbUnknown;
            if (type == wkbLineString || type == wkbMultiLineString || type == wkbGeometryCollection) {
                if (srs && !RBL_GEO(OSRIsGeographic)(srs))
                    st = rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "WGS84 coordinates",
                                       "layer '%s' is in a projected CRS", lname);
                line_feature *it = st ? NULL : features_add(lf, lname, feature_name(f));
                if (!st && !it) st = rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory");
                if (!st && type == wkbLineString) {
                    if (add_ogr_line(it, g)) st = rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory");
                    lf->empty_lines += RBL_GEO(OGR_G_GetPointCount)(g) == 0;
                } else {
                    for (int k2 = 0; k2 < RBL_GEO(OGR_G_GetGeometryCount)(g) && !st; ++k2) {
                        OGRGeometryH part = RBL_GEO(OGR_G_GetGeometryRef)(g, k2);
                        if (RBL_GEO(OGR_GT_Flatten)(RBL_GEO(OGR_G_GetGeometryType)(part)) != wkbLineString) continue;
                        if (add_ogr_line(it, part)) st = rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory");
                        lf->empty_lines += RBL_GEO(OGR_G_GetPointCount)(part) == 0;
                    }
                }
            }
            RBL_GEO(OGR_F_Destroy)(f);
        }
    }
    RBL_GEO(GDALClose)(ds);
    if (!st && layer && !layer_found)
        st = rbl_error_set(err, RBL_ERR_USAGE, path, -1, "a layer that exists", "no layer '%s' (layers: %s)", layer, names);
    return st;
}

/* Numbers of a KML <coordinates> text into a part. Tuples are "lon,lat[,alt]" separated by whitespace (the
 * standard), or, in files without commas, the numbers alone separated by whitespace: then the tuple size
 * (3 or 2) is the one whose consecutive points lie closest together. */
static int parse_kml_coordinates(const char *s, const char *end, line_feature *it) {
    size_t cap = 64, n = 0;
    double *v = malloc(cap * sizeof *v);
    int commas = 0;
    for (const char *q = s; q < end; ++q) commas += *q == ',';
    const char *q = s;
    while (v && q < end) {
        while (q < end && (*q == ',' || isspace((unsigned char)*q))) ++q;
        if (q >= end) break;
        char *stop;
        double x = strtod(q, &stop);
        if (stop == q || stop > end) break;
        if (n == cap) {
            double *grown = realloc(v, 2 * cap * sizeof *v);
            if (!grown) break;
            v = grown;
            cap *= 2;
        }
        v[n++] = x;
        q = stop;
    }
    if (!v) return -1;
    size_t tuple = 3;
    if (commas) {
        /* the fields of the first tuple: up to whitespace that no comma touches */
        const char *c = s;
        while (c < end && isspace((unsigned char)*c)) ++c;
        size_t fields = 1;
        for (; c < end; ++c) {
            if (*c == ',') {
                ++fields;
            } else if (isspace((unsigned char)*c)) {
                const char *d = c;
                while (d < end && isspace((unsigned char)*d)) ++d;
                if (c[-1] != ',' && (d >= end || *d != ',')) break;
                c = d - 1;
            }
        }
        tuple = fields >= 3 ? 3 : 2;
    } else if (n % 3 != 0 || (n % 2 == 0 && n >= 8)) {
        /* numbers alone: the tuple size under which consecutive points lie closest */
        double jump[2] = {0.0, 0.0};
        for (int t2 = 0; t2 < 2; ++t2) {
            size_t k = t2 ? 2 : 3;
            for (size_t i = k; i + 1 < n; i += k)
                jump[t2] = rbl_max(jump[t2], fabs(v[i] - v[i - k]) + fabs(v[i + 1] - v[i + 1 - k]));
        }
        tuple = n % 3 != 0 || jump[1] < jump[0] ? 2 : 3;
    }
    size_t count = n / tuple;
    poly *p = feature_add_part(it, count ? count : 1);
    if (!p) {
        free(v);
        return -1;
    }
    p->count = count;
    p->has_z = tuple == 3;
    for (size_t i = 0; i < count; ++i) {
        p->x[i] = v[tuple * i];
        p->y[i] = v[tuple * i + 1];
        p->z[i] = tuple == 3 ? v[tuple * i + 2] : 0.0;
    }
    free(v);
    return 0;
}

/* The placemarks of a plain KML file read from its text: <name> and every <coordinates> block of each
 * <Placemark> (a MultiGeometry gives several parts). Layers are not resolved: layer stays empty. */
static rbl_status kml_text_candidates(const char *path, line_features *lf, rbl_error *err) {
    FILE *fp = fopen(path, "rb");
    if (!fp) return rbl_error_set(err, RBL_ERR_IO, path, -1, "a readable file", "cannot open");
    char *text = NULL;
    size_t len = 0, cap = 0;
    for (;;) {
        if (len + 65536 + 1 > cap) {
            cap = 2 * cap + 65536 + 1;
            char *grown = realloc(text, cap);
            if (!grown) break;
            text = grown;
        }
        size_t got = fread(text + len, 1, cap - len - 1, fp);
        len += got;
        if (got == 0) break;
    }
    fclose(fp);
    if (!text) return rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory");
    text[len] = '\0';
    rbl_status st = RBL_OK;
    const char *pm = text;
    while (!st && (pm = strstr(pm, "<Placemark")) != NULL) {
        const char *pm_end = strstr(pm, "</Placemark>");
        if (!pm_end) pm_end = text + len;
        char name[96] = "";
        const char *nm = strstr(pm, "<name>");
        if (nm && nm < pm_end) {
            nm += 6;
            if (strncmp(nm, "<![CDATA[", 9) == 0) nm += 9;
            size_t k = 0;
            while (nm[k] && nm[k] != '<' && nm[k] != ']' && k + 1 < sizeof name) ++k;
            memcpy(name, nm, k);
            name[k] = '\0';
        }
        line_feature *it = NULL;
        for (const char *c = strstr(pm, "<coordinates>"); c && c < pm_end; c = strstr(c + 1, "<coordinates>")) {
            const char *ce = strstr(c, "</coordinates>");
            if (!ce || ce > pm_end) break;
            if (!it) it = features_add(lf, "", name);
            if (!it || parse_kml_coordinates(c + 13, ce, it)) {
                st = rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory");
                break;
            }
        }
        pm = pm_end;
    }
    free(text);
    return st;
}

/* The line features of a vector file, through GDAL, and from the KML text when GDAL returned lines
 * without points. */
static rbl_status gather_lines(const char *path, const rbl_input_options *o, line_features *lf, rbl_error *err) {
    memset(lf, 0, sizeof *lf);
    FILE *probe = fopen(path, "rb");
    if (!probe) return rbl_error_set(err, RBL_ERR_IO, path, -1, "a readable file", "cannot open");
    fclose(probe);
    rbl_status st = ogr_candidates(path, o->layer, lf, err);
    if (!st && lf->empty_lines && ends_with(path, ".kml") && !o->layer) {
        features_free(lf);
        st = kml_text_candidates(path, lf, err);
    }
    if (st) features_free(lf);
    return st;
}

/* "'A' (412 points), 'B' (2 parts: 30, 12 points)" for messages. */
static void describe_features(const line_features *lf, char *buf, size_t size) {
    size_t k = 0;
    buf[0] = '\0';
    for (size_t i = 0; i < lf->count && k + 40 < size; ++i) {
        const line_feature *it = &lf->items[i];
        size_t pts = 0;
        for (size_t j = 0; j < it->part_count; ++j) pts += it->parts[j].count;
        k += (size_t)snprintf(buf + k, size - k, "%s'%s' (%zu point%s%s)", i ? ", " : "", it->name[0] ? it->name : "unnamed",
                              pts, pts == 1 ? "" : "s", it->part_count > 1 ? " in parts" : "");
    }
}

/* One polyline from a feature: its single part, part k (1-based), or all parts joined end to end (each
 * turned to start at the end nearest the line so far; a repeated junction point is dropped). */
static rbl_status feature_line(const char *path, const line_feature *it, int part, poly *out, rbl_error *err) {
    const char *nm = it->name[0] ? it->name : "unnamed";
    memset(out, 0, sizeof *out);
    if (it->part_count == 0)
        return rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "a LineString with points", "feature '%s' has no line", nm);
    if (part > 0) {
        if ((size_t)part > it->part_count)
            return rbl_error_set(err, RBL_ERR_USAGE, path, -1, "--part between 1 and the number of parts",
                                 "--part %d, feature '%s' has %zu", part, nm, it->part_count);
    } else if (part == 0 && it->part_count > 1) {
        char sizes[160] = "";
        size_t k = 0;
        for (size_t j = 0; j < it->part_count && k + 16 < sizeof sizes; ++j)
            k += (size_t)snprintf(sizes + k, sizeof sizes - k, "%s%zu", j ? ", " : "", it->parts[j].count);
        return rbl_error_set(err, RBL_ERR_USAGE, path, -1, "--part K to choose one, or --part join",
                             "feature '%s' is a MultiGeometry of %zu lines (%s points)", nm, it->part_count, sizes);
    }
    size_t first = part > 0 ? (size_t)part - 1 : 0, last = part > 0 ? first + 1 : it->part_count, total = 0;
    for (size_t j = first; j < last; ++j) total += it->parts[j].count;
    if (poly_alloc(out, total ? total : 1) != 0) return rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory");
    out->geographic = 1;
    out->has_z = 1;
    size_t n = 0;
    for (size_t j = first; j < last; ++j) {
        const poly *p = &it->parts[j];
        out->has_z = out->has_z && p->has_z;
        if (p->count == 0) continue;
        int flip = 0;
        if (n > 0) {
            double ex = out->x[n - 1], ey = out->y[n - 1];
            double d0 = hypot(p->x[0] - ex, p->y[0] - ey), d1 = hypot(p->x[p->count - 1] - ex, p->y[p->count - 1] - ey);
            flip = d1 < d0;
        }
        for (size_t i = 0; i < p->count; ++i) {
            size_t src = flip ? p->count - 1 - i : i;
            if (n > 0 && p->x[src] == out->x[n - 1] && p->y[src] == out->y[n - 1]) continue;
            out->x[n] = p->x[src];
            out->y[n] = p->y[src];
            out->z[n] = p->z[src];
            ++n;
        }
    }
    out->count = n;
    for (size_t i = 0; i < n; ++i)
        if (!isfinite(out->x[i]) || !isfinite(out->y[i]) || fabs(out->y[i]) > 90.0 || fabs(out->x[i]) > 180.0) {
            rbl_status st = rbl_error_set(err, RBL_ERR_VALUE, path, -1, "lon in [-180, 180] and lat in [-90, 90]",
                                          "feature '%s' point %zu = (%g, %g)", nm, i, out->x[i], out->y[i]);
            poly_free(out);
            return st;
        } else if (out->has_z && !(out->z[i] >= RBL_RANGE_ELEV_MIN_M && out->z[i] <= RBL_RANGE_ELEV_MAX_M)) {
            rbl_status st = rbl_error_set(err, RBL_ERR_VALUE, path, -1,
                                          "-500 <= elevation <= 9000 m (docs/input-ranges.md)",
                                          "feature '%s' point %zu: elevation = %g m", nm, i, out->z[i]);
            poly_free(out);
            return st;
        }
    return RBL_OK;
}

/* want lines from a vector file: the features named in names[0..want-1] (NULL: not named), or, without
 * names, the file's only line feature (want 1) or its only two (want 2, in file order). */
static rbl_status read_vector(const char *path, const rbl_input_options *o, const char *const *names, int want,
                              poly *out, rbl_error *err) {
    line_features lf;
    rbl_status st = gather_lines(path, o, &lf, err);
    if (st) return st;
    char list[400];
    describe_features(&lf, list, sizeof list);
    size_t pick[2] = {0, 0};
    for (int k = 0; k < want && !st; ++k) {
        if (names[k]) {
            size_t hits = 0;
            for (size_t i = 0; i < lf.count; ++i)
                if (strcmp(lf.items[i].name, names[k]) == 0) {
                    if (!hits) pick[k] = i;
                    ++hits;
                }
            if (hits == 0)
                st = rbl_error_set(err, RBL_ERR_USAGE, path, -1, "--feature naming one of its lines",
                                   "no line feature named '%s' (it has %s)", names[k], lf.count ? list : "none");
            else if (hits > 1)
                st = rbl_error_set(err, RBL_ERR_USAGE, path, -1, "feature names that are unique (or --layer)",
                                   "%zu line features are named '%s'", hits, names[k]);
        } else if (lf.count == 0) {
            st = rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "a LineString with the track edge", "no line feature found");
        } else if (lf.count != (size_t)want) {
            st = rbl_error_set(err, RBL_ERR_USAGE, path, -1,
                               want == 1 ? "--feature NAME to choose the edge" : "--feature LEFT --feature RIGHT",
                               "%zu line features: %s", lf.count, list);
        } else {
            pick[k] = (size_t)k;
        }
    }
    int n_ok = 0;
    for (int k = 0; k < want && !st; ++k, ++n_ok) st = feature_line(path, &lf.items[pick[k]], o->part, &out[k], err);
    if (st)
        for (int k = 0; k < n_ok; ++k) poly_free(&out[k]);
    features_free(&lf);
    return st;
}

/* CSV lat,lon[,elev] */
static rbl_status read_latlon_csv(const rbl_csv *csv, poly *out, rbl_error *err) {
    static const char *const lat_names[] = {"lat", "latitude", "lat_deg", "Latitude", NULL};
    static const char *const lon_names[] = {"lon", "lng", "longitude", "lon_deg", "Longitude", NULL};
    static const char *const z_names[] = {"elev", "ele", "elevation", "alt", "altitude", "z", "elev_m", "alt_m", NULL};
    int clat = rbl_csv_column_any(csv, lat_names), clon = rbl_csv_column_any(csv, lon_names);
    int cz = rbl_csv_column_any(csv, z_names);
    memset(out, 0, sizeof *out);
    if (clat < 0 || clon < 0)
        return rbl_error_set(err, RBL_ERR_FORMAT, csv->path, -1, "columns lat,lon[,elev]", "no %s column",
                             clat < 0 ? "lat" : "lon");
    if (csv->row_count < 4)
        return rbl_error_set(err, RBL_ERR_GEOMETRY, csv->path, -1, "at least 4 points", "%zu data rows", csv->row_count);
    if (poly_alloc(out, csv->row_count) != 0) return rbl_error_set(err, RBL_ERR_NOMEM, csv->path, -1, NULL, "out of memory");
    out->geographic = 1;
    out->has_z = cz >= 0;
    for (size_t r = 0; r < csv->row_count; ++r) {
        rbl_status st = rbl_csv_number(csv, r, (size_t)clat, &out->y[r], err);
        if (!st) st = rbl_csv_number(csv, r, (size_t)clon, &out->x[r], err);
        if (!st && cz >= 0)
            st = rbl_csv_number_in(csv, r, (size_t)cz, RBL_RANGE_ELEV_MIN_M, RBL_RANGE_ELEV_MAX_M, "m", &out->z[r], err);
        if (!st && (fabs(out->y[r]) > 90.0 || fabs(out->x[r]) > 180.0))
            st = rbl_error_set(err, RBL_ERR_VALUE, csv->path, csv->lines[r], "lat in [-90, 90], lon in [-180, 180]",
                               "lat = %g, lon = %g", out->y[r], out->x[r]);
        if (st) {
            poly_free(out);
            return st;
        }
    }
    return RBL_OK;
}

/* Fill edges from two polylines in a common frame: geographic ones are projected to UTM. */
typedef struct frame {
    int geographic;
    int epsg;
    double e0, n0, h0; /* origin in the projected frame */
    double lat0, lon0;
} frame;

static rbl_status polys_to_edges(poly *left, poly *right, const rbl_input_options *o, rbl_edges *edges,
                                 rbl_error *err) {
    poly *ps[2] = {left, right};
    frame fr;
    memset(&fr, 0, sizeof fr);
    fr.geographic = left->geographic;
    double *E[2] = {NULL, NULL}, *Nn[2] = {NULL, NULL}, *H[2] = {NULL, NULL};
    rbl_status st = RBL_OK;
    rbl_dem *dem = NULL;
    if (o->dem) {
        st = rbl_dem_open(o->dem, &dem, err);
        if (st) return st;
    }
    if (!fr.geographic && !o->has_origin && o->dem) {
        rbl_dem_close(dem);
        return rbl_error_set(err, RBL_ERR_USAGE, o->dem, -1, "--origin LAT,LON to georeference a local ENU input",
                             "a DEM needs geographic coordinates");
    }
    for (int k = 0; k < 2 && !st; ++k) {
        size_t n = ps[k]->count;
        E[k] = malloc(n * sizeof(double));
        Nn[k] = malloc(n * sizeof(double));
        H[k] = malloc(n * sizeof(double));
        if (!E[k] || !Nn[k] || !H[k]) st = rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    }
    if (!st) {
        if (fr.geographic) {
            fr.lat0 = left->y[0];
            fr.lon0 = left->x[0];
            fr.epsg = rbl_utm_epsg(fr.lat0, fr.lon0);
            for (int k = 0; k < 2 && !st; ++k)
                st = rbl_utm_forward(fr.epsg, ps[k]->y, ps[k]->x, ps[k]->count, E[k], Nn[k], err);
            if (!st) {
                fr.e0 = E[0][0];
                fr.n0 = Nn[0][0];
            }
        } else {
            /* local ENU: keep the file's frame; georeference it from --origin when given */
            for (int k = 0; k < 2; ++k)
                for (size_t i = 0; i < ps[k]->count; ++i) {
                    E[k][i] = ps[k]->x[i];
                    Nn[k][i] = ps[k]->y[i];
                }
            if (o->has_origin) {
                fr.lat0 = o->origin_lat;
                fr.lon0 = o->origin_lon;
                fr.epsg = rbl_utm_epsg(fr.lat0, fr.lon0);
                double e = 0.0, n = 0.0;
                st = rbl_utm_forward(fr.epsg, &fr.lat0, &fr.lon0, 1, &e, &n, err);
                fr.e0 = e;
                fr.n0 = n;
            }
        }
    }
    /* elevation: the DEM overrides the input's own z */
    for (int k = 0; k < 2 && !st; ++k) {
        size_t n = ps[k]->count;
        if (dem) {
            double *lat = malloc(n * sizeof *lat), *lon = malloc(n * sizeof *lon);
            if (!lat || !lon) st = rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
            if (!st) {
                if (fr.geographic) {
                    memcpy(lat, ps[k]->y, n * sizeof *lat);
                    memcpy(lon, ps[k]->x, n * sizeof *lon);
                } else {
                    double *ee = malloc(n * sizeof *ee), *nn = malloc(n * sizeof *nn);
                    if (!ee || !nn) st = rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
                    for (size_t i = 0; i < n && !st; ++i) {
                        ee[i] = fr.e0 + E[k][i];
                        nn[i] = fr.n0 + Nn[k][i];
                    }
                    if (!st) st = rbl_utm_inverse(fr.epsg, ee, nn, n, lat, lon, err);
                    free(ee);
                    free(nn);
                }
            }
            for (size_t i = 0; i < n && !st; ++i) {
                char label[64];
                snprintf(label, sizeof label, "%s edge point %zu", k == 0 ? "left" : "right", i);
                st = rbl_dem_sample(dem, lat[i], lon[i], label, &H[k][i], err);
            }
            free(lat);
            free(lon);
        } else {
            for (size_t i = 0; i < n; ++i) H[k][i] = ps[k]->z[i];
        }
    }
    if (!st && (dem || fr.geographic)) {
        fr.h0 = H[0][0];
        if (!fr.geographic && dem) {
            /* the origin's own height, for the record */
            double h;
            if (rbl_dem_sample(dem, fr.lat0, fr.lon0, "origin", &h, NULL) == RBL_OK) fr.h0 = h;
        }
    }
    int has_z = dem || (left->has_z && right->has_z);
    if (!st) {
        memset(edges, 0, sizeof *edges);
        edges->left_count = left->count;
        edges->right_count = right->count;
        edges->left = malloc(3 * left->count * sizeof(double));
        edges->right = malloc(3 * right->count * sizeof(double));
        if (!edges->left || !edges->right) st = rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
        edges->has_z = has_z;
        for (int k = 0; k < 2 && !st; ++k) {
            double *dst = k == 0 ? edges->left : edges->right;
            for (size_t i = 0; i < ps[k]->count; ++i) {
                double enu[3];
                if (fr.geographic) {
                    enu[0] = E[k][i] - fr.e0;
                    enu[1] = Nn[k][i] - fr.n0;
                    enu[2] = has_z ? H[k][i] - fr.h0 : 0.0;
                } else {
                    enu[0] = E[k][i];
                    enu[1] = Nn[k][i];
                    enu[2] = has_z ? H[k][i] - (dem ? fr.h0 : 0.0) : 0.0;
                }
                rbl_enu_to_ned(enu, &dst[3 * i]);
            }
        }
        if (!st && dem) dem_cell_m(dem, fr.lat0, edges->dem_cell);
        if (!st && (fr.geographic || o->has_origin)) {
            edges->geo.valid = 1;
            edges->geo.lat = fr.lat0;
            edges->geo.lon = fr.lon0;
            edges->geo.height = fr.h0;
            edges->geo.epsg = fr.epsg;
            edges->geo.easting = fr.e0;
            edges->geo.northing = fr.n0;
        }
    }
    for (int k = 0; k < 2; ++k) {
        free(E[k]);
        free(Nn[k]);
        free(H[k]);
    }
    rbl_dem_close(dem);
    if (st) rbl_edges_free(edges);
    return st;
}

/* TUM bounds: right_bound_x,...,left_bound_z (local ENU). */
static rbl_status bounds_csv(const rbl_csv *csv, poly *left, poly *right, rbl_error *err) {
    static const char *const names[6] = {"right_bound_x", "right_bound_y", "right_bound_z",
                                         "left_bound_x",  "left_bound_y",  "left_bound_z"};
    int col[6];
    for (int k = 0; k < 6; ++k) col[k] = rbl_csv_column(csv, names[k]);
    memset(left, 0, sizeof *left);
    memset(right, 0, sizeof *right);
    if (poly_alloc(left, csv->row_count) || poly_alloc(right, csv->row_count)) {
        poly_free(left);
        poly_free(right);
        return rbl_error_set(err, RBL_ERR_NOMEM, csv->path, -1, NULL, "out of memory");
    }
    left->has_z = right->has_z = col[2] >= 0 && col[5] >= 0;
    for (size_t r = 0; r < csv->row_count; ++r) {
        double v[6] = {0};
        for (int k = 0; k < 6; ++k) {
            if (col[k] < 0) continue;
            double lim = k % 3 == 2 ? RBL_RANGE_Z_M : RBL_RANGE_XY_M;
            rbl_status st = rbl_csv_number_in(csv, r, (size_t)col[k], -lim, lim, "m", &v[k], err);
            if (st) {
                poly_free(left);
                poly_free(right);
                return st;
            }
        }
        right->x[r] = v[0];
        right->y[r] = v[1];
        right->z[r] = v[2];
        left->x[r] = v[3];
        left->y[r] = v[4];
        left->z[r] = v[5];
    }
    return RBL_OK;
}

/* Edges of a centreline (local metres, ENU) with half-widths and camber. With the horizontal right
 * direction r_h and the camber phi (> 0: right edge lower, §0.3), the edges lie along the road-plane normal:
 *   right = c + w_r (r_h cos phi - up sin phi),   left = c - w_l (r_h cos phi - up sin phi)   (ENU).
 * lines[i] is the file row of point i, for messages. */
static rbl_status offset_centreline(const char *path, const long *lines, const double *x, const double *y,
                                    const double *z, const double *b, const double *wr, const double *wl, size_t n,
                                    poly *left, poly *right, rbl_error *err) {
    memset(left, 0, sizeof *left);
    memset(right, 0, sizeof *right);
    if (poly_alloc(left, n) || poly_alloc(right, n)) {
        poly_free(left);
        poly_free(right);
        return rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory");
    }
    rbl_status st = RBL_OK;
    /* closed if the ends are close */
    int closed = hypot(x[n - 1] - x[0], y[n - 1] - y[0]) < 20.0;
    for (size_t i = 0; i < n && !st; ++i) {
        size_t ip = i + 1 < n ? i + 1 : (closed ? 0 : i), im = i > 0 ? i - 1 : (closed ? n - 1 : i);
        if (closed && i + 1 == n && hypot(x[n - 1] - x[0], y[n - 1] - y[0]) < 1e-6) ip = 1;
        double tx = x[ip] - x[im], ty = y[ip] - y[im], tn = hypot(tx, ty);
        if (tn <= 0.0) {
            st = rbl_error_set(err, RBL_ERR_GEOMETRY, path, lines[i], "distinct consecutive points",
                               "duplicate point (%g, %g)", x[i], y[i]);
            break;
        }
        tx /= tn;
        ty /= tn;
        double rx = ty, ry = -tx; /* horizontal right in ENU */
        double cp = cos(b[i]), sp = sin(b[i]);
        right->x[i] = x[i] + wr[i] * rx * cp;
        right->y[i] = y[i] + wr[i] * ry * cp;
        right->z[i] = z[i] - wr[i] * sp;
        left->x[i] = x[i] - wl[i] * rx * cp;
        left->y[i] = y[i] - wl[i] * ry * cp;
        left->z[i] = z[i] + wl[i] * sp;
    }
    if (st) {
        poly_free(left);
        poly_free(right);
    }
    return st;
}

static const char *const lat_names[] = {"lat", "latitude", "lat_deg", "Latitude", NULL};
static const char *const width_names[] = {"width", "width_m", "w_m", NULL};

/* Centreline CSV: local x_m,y_m[,z_m][,banking_rad] (TUM 2D) or geographic lat,lon[,elev], with widths
 * w_tr_right_m,w_tr_left_m, a full width column, or --width (which overrides the file's). A geographic
 * centreline is projected to the UTM zone of its first point; *origin then holds that point (lat, lon) and
 * the points are UTM metres relative to it. */
static rbl_status centreline_csv(const rbl_csv *csv, double width, poly *left, poly *right, int *geographic,
                                 double origin[2], rbl_error *err) {
    size_t n = csv->row_count;
    *geographic = rbl_csv_column_any(csv, lat_names) >= 0;
    int cx = rbl_csv_column(csv, "x_m"), cy = rbl_csv_column(csv, "y_m");
    int cwr = rbl_csv_column(csv, "w_tr_right_m"), cwl = rbl_csv_column(csv, "w_tr_left_m");
    int cw = rbl_csv_column_any(csv, width_names);
    int cb = rbl_csv_column(csv, "banking_rad"), cz = rbl_csv_column(csv, "z_m");
    if ((cwr < 0 || cwl < 0) && cw < 0 && !(width > 0.0))
        return rbl_error_set(err, RBL_ERR_USAGE, csv->path, -1,
                             "w_tr_right_m and w_tr_left_m columns, a width_m column, or --width",
                             "a centreline without widths");
    if (n < 4) return rbl_error_set(err, RBL_ERR_GEOMETRY, csv->path, -1, "at least 4 points", "%zu rows", n);
    double *x = malloc(n * sizeof *x), *y = malloc(n * sizeof *y), *wr = malloc(n * sizeof *wr),
           *wl = malloc(n * sizeof *wl), *b = calloc(n, sizeof *b), *z = calloc(n, sizeof *z);
    poly geo;
    memset(&geo, 0, sizeof geo);
    rbl_status st = RBL_OK;
    if (!x || !y || !wr || !wl || !b || !z) st = rbl_error_set(err, RBL_ERR_NOMEM, csv->path, -1, NULL, "out of memory");
    /* positions: local metres, or lat/lon projected to UTM about the first point */
    if (!st && *geographic) {
        st = read_latlon_csv(csv, &geo, err);
        int epsg = st ? 0 : rbl_utm_epsg(geo.y[0], geo.x[0]);
        if (!st) st = rbl_utm_forward(epsg, geo.y, geo.x, n, x, y, err);
        for (size_t i = n; i-- > 0 && !st;) {
            x[i] -= x[0];
            y[i] -= y[0];
            z[i] = geo.z[i];
        }
        if (!st) {
            origin[0] = geo.y[0];
            origin[1] = geo.x[0];
        }
    } else if (!st && (cx < 0 || cy < 0)) {
        st = rbl_error_set(err, RBL_ERR_FORMAT, csv->path, -1, "x_m,y_m or lat,lon columns", "no position columns");
    }
    for (size_t r = 0; r < n && !st; ++r) {
        if (!*geographic) {
            st = rbl_csv_number_in(csv, r, (size_t)cx, -RBL_RANGE_XY_M, RBL_RANGE_XY_M, "m", &x[r], err);
            if (!st) st = rbl_csv_number_in(csv, r, (size_t)cy, -RBL_RANGE_XY_M, RBL_RANGE_XY_M, "m", &y[r], err);
            if (!st && cz >= 0) st = rbl_csv_number_in(csv, r, (size_t)cz, -RBL_RANGE_Z_M, RBL_RANGE_Z_M, "m", &z[r], err);
        }
        /* widths: the magnitudes are checked here, the signs below (TUM's 2D files give both positive) */
        if (!st && cwr >= 0 && cwl >= 0) {
            st = rbl_csv_number_in(csv, r, (size_t)cwr, -RBL_RANGE_WIDTH_M, RBL_RANGE_WIDTH_M, "m", &wr[r], err);
            if (!st) st = rbl_csv_number_in(csv, r, (size_t)cwl, -RBL_RANGE_WIDTH_M, RBL_RANGE_WIDTH_M, "m", &wl[r], err);
        } else if (!st && cw >= 0) {
            double w = 0.0;
            st = rbl_csv_number_in(csv, r, (size_t)cw, -2.0 * RBL_RANGE_WIDTH_M, 2.0 * RBL_RANGE_WIDTH_M, "m", &w, err);
            wr[r] = wl[r] = 0.5 * w;
        }
        if (!st && cb >= 0)
            st = rbl_csv_number_in(csv, r, (size_t)cb, -RBL_RANGE_BANK_RAD, RBL_RANGE_BANK_RAD, "rad", &b[r], err);
        if (!st && width > 0.0) wr[r] = wl[r] = 0.5 * width;
        if (!st && (wr[r] <= 0.0 || wl[r] <= 0.0))
            st = rbl_error_set(err, RBL_ERR_VALUE, csv->path, csv->lines[r], "positive widths",
                               "right half-width %g m, left %g m", wr[r], wl[r]);
    }
    if (!st) st = offset_centreline(csv->path, csv->lines, x, y, z, b, wr, wl, n, left, right, err);
    if (!st) left->has_z = right->has_z = cb >= 0 || cz >= 0 || (*geographic && geo.has_z);
    poly_free(&geo);
    free(x);
    free(y);
    free(wr);
    free(wl);
    free(b);
    free(z);
    return st;
}

static int contains_ci(const char *s, const char *w) {
    size_t m = strlen(w);
    for (; *s; ++s) {
        size_t i = 0;
        while (i < m && s[i] && ((s[i] | 32) == w[i])) ++i;
        if (i == m) return 1;
    }
    return 0;
}

/* A polyline's elevation is unknown when it has none or when every value is exactly 0 (KML's
 * clampToGround, traced tracks with alt = 0). */
static void drop_zero_z(poly *p) {
    int any = 0;
    for (size_t i = 0; i < p->count && !any; ++i) any = p->z[i] != 0.0;
    if (!any) p->has_z = 0;
}

static int is_vector(const char *p) {
    return ends_with(p, ".kml") || ends_with(p, ".gpx") || ends_with(p, ".geojson") || ends_with(p, ".json") ||
           ends_with(p, ".kmz");
}

/* One CSV input: TUM bounds, or a centreline (local or lat/lon) with widths. */
static rbl_status read_one_csv(const char *p, rbl_input_options *o, poly *left, poly *right, rbl_error *err) {
    rbl_csv csv;
    rbl_status st = rbl_csv_read(p, &csv, err);
    if (st) return st;
    int geographic = 0;
    double origin[2] = {0.0, 0.0};
    if (rbl_csv_column(&csv, "right_bound_x") >= 0 && rbl_csv_column(&csv, "left_bound_x") >= 0) {
        st = bounds_csv(&csv, left, right, err);
    } else if ((rbl_csv_column(&csv, "x_m") >= 0 && rbl_csv_column(&csv, "y_m") >= 0) ||
               rbl_csv_column_any(&csv, lat_names) >= 0) {
        st = centreline_csv(&csv, o->width, left, right, &geographic, origin, err);
    } else {
        st = rbl_error_set(err, RBL_ERR_FORMAT, p, -1,
                           "TUM bounds (right_bound_x,...,left_bound_z), or a centreline (x_m,y_m or lat,lon, with "
                           "w_tr_right_m,w_tr_left_m, width_m or --width)",
                           "unknown CSV columns");
    }
    rbl_csv_free(&csv);
    /* a lat/lon centreline arrives in UTM metres about its first point: georeference that frame */
    if (!st && geographic) {
        o->has_origin = 1;
        o->origin_lat = origin[0];
        o->origin_lon = origin[1];
    }
    return st;
}

/* One edge file of a pair: lat,lon[,elev] CSV or a vector file (feature name, or NULL). */
static rbl_status read_edge_file(const char *p, const rbl_input_options *o, const char *feature, poly *out,
                                 rbl_error *err) {
    if (ends_with(p, ".csv")) {
        rbl_csv csv;
        rbl_status st = rbl_csv_read(p, &csv, err);
        if (!st) {
            st = read_latlon_csv(&csv, out, err);
            rbl_csv_free(&csv);
        }
        return st;
    }
    if (is_vector(p)) return read_vector(p, o, &feature, 1, out, err);
    return rbl_error_set(err, RBL_ERR_FORMAT, p, -1, "a .kml, .gpx, .geojson or .csv edge file", "unknown format");
}

/* The elevation of the two edges must come from one source: both from the input, both from a DEM, or
 * none (a flat road). An edge pair with elevation on one side only would give a flat road silently. */
static rbl_status check_elevation(const poly *left, const poly *right, const char *lpath, const char *rpath,
                                  const rbl_input_options *o, rbl_error *err) {
    if (o->dem || o->flat || left->has_z == right->has_z) return RBL_OK;
    const char *with = left->has_z ? "left" : "right", *without = left->has_z ? "right" : "left";
    return rbl_error_set(err, RBL_ERR_FORMAT, left->has_z ? rpath : lpath, -1,
                         "elevation on both edges, --dem to take both from a raster, or --2d",
                         "the %s edge has no elevation while the %s edge has", without, with);
}

rbl_status rbl_edges_read(const char *const *paths, size_t count, const rbl_input_options *o_in, rbl_edges *edges,
                          rbl_error *err) {
    rbl_input_options o = o_in ? *o_in : rbl_input_options_default();
    memset(edges, 0, sizeof *edges);
    poly lr[2]; /* left, right */
    memset(lr, 0, sizeof lr);
    rbl_status st = RBL_OK;
    const char *lpath = count ? paths[0] : NULL, *rpath = lpath;
    if (count == 1 && ends_with(paths[0], ".csv")) {
        st = read_one_csv(paths[0], &o, &lr[0], &lr[1], err);
    } else if (count == 1 && is_vector(paths[0])) {
        /* both edges from one file: two named features, or its only two lines */
        st = read_vector(paths[0], &o, o.features, 2, lr, err);
    } else if (count == 1) {
        return rbl_error_set(err, RBL_ERR_USAGE, paths[0], -1,
                             "one CSV (TUM bounds or centreline), one vector file with both edges, or a left and a "
                             "right edge file",
                             "a single input of unknown kind");
    } else if (count == 2) {
        int li = 0, ri = 1;
        if (contains_ci(paths[0], "right") || contains_ci(paths[1], "left")) {
            li = 1;
            ri = 0;
        }
        lpath = paths[li];
        rpath = paths[ri];
        /* --feature names the line in each file (one name serves both) */
        const char *fl = o.features[0], *fr = o.features[1] ? o.features[1] : o.features[0];
        if (li == 1) {
            const char *tmp = fl;
            fl = fr;
            fr = tmp;
        }
        st = read_edge_file(lpath, &o, fl, &lr[0], err);
        if (!st) st = read_edge_file(rpath, &o, fr, &lr[1], err);
    } else {
        return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "one or two input files", "%zu inputs", count);
    }
    for (int k = 0; k < 2 && !st; ++k) {
        const char *pk = k == 0 ? lpath : rpath;
        if (lr[k].count < 4)
            st = rbl_error_set(err, RBL_ERR_GEOMETRY, pk, -1, "at least 4 points per edge", "the %s edge has %zu points",
                               k == 0 ? "left" : "right", lr[k].count);
        drop_zero_z(&lr[k]);
    }
    if (!st && lr[0].geographic != lr[1].geographic)
        st = rbl_error_set(err, RBL_ERR_FORMAT, paths[0], -1, "both edges in the same kind of coordinates",
                           "one edge is geographic, the other local");
    if (!st) st = check_elevation(&lr[0], &lr[1], lpath, rpath, &o, err);
    if (!st) st = polys_to_edges(&lr[0], &lr[1], &o, edges, err);
    if (!st) {
        size_t k = 0;
        for (size_t i = 0; i < count && k < sizeof edges->source - 2; ++i)
            k += (size_t)snprintf(edges->source + k, sizeof edges->source - k, "%s%s", i ? "," : "", paths[i]);
    }
    poly_free(&lr[0]);
    poly_free(&lr[1]);
    return st;
}

/* A ribbon directly through a centreline, without the identification fit: s from the polyline length,
 * heading from TUM's psi_rad when present (psi = 0 north, counter-clockwise: theta_ned = -psi), else from
 * central differences; flat unless z_m is given; pitch from z. For importing racing lines as roads. */
rbl_status rbl_road_from_line(const char *path, double width, rbl_road **out, rbl_error *err) {
    *out = NULL;
    rbl_csv csv;
    rbl_status st = rbl_csv_read(path, &csv, err);
    if (st) return st;
    int cx = rbl_csv_column(&csv, "x_m"), cy = rbl_csv_column(&csv, "y_m"), cz = rbl_csv_column(&csv, "z_m");
    int cpsi = rbl_csv_column(&csv, "psi_rad");
    int cwr = rbl_csv_column(&csv, "w_tr_right_m"), cwl = rbl_csv_column(&csv, "w_tr_left_m");
    size_t n = csv.row_count;
    if (cx < 0 || cy < 0) st = rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "x_m and y_m columns", "not a centreline");
    else if ((cwr < 0 || cwl < 0) && !(width > 0.0))
        st = rbl_error_set(err, RBL_ERR_USAGE, path, -1, "w_tr_right_m,w_tr_left_m columns or --width", "no widths");
    else if (n < 4) st = rbl_error_set(err, RBL_ERR_GEOMETRY, path, -1, "at least 4 points", "%zu rows", n);
    rbl_ribbon_node *nodes = st ? NULL : calloc(n, sizeof *nodes);
    if (!st && !nodes) st = rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory");
    for (size_t i = 0; i < n && !st; ++i) {
        double v[6] = {0, 0, 0, 0, 0.5 * width, 0.5 * width};
        /* the plausible ranges (docs/input-ranges.md), at the file's line */
        st = rbl_csv_number_in(&csv, i, (size_t)cx, -RBL_RANGE_XY_M, RBL_RANGE_XY_M, "m", &v[0], err);
        if (!st) st = rbl_csv_number_in(&csv, i, (size_t)cy, -RBL_RANGE_XY_M, RBL_RANGE_XY_M, "m", &v[1], err);
        if (!st && cz >= 0) st = rbl_csv_number_in(&csv, i, (size_t)cz, -RBL_RANGE_Z_M, RBL_RANGE_Z_M, "m", &v[2], err);
        if (!st && cpsi >= 0)
            st = rbl_csv_number_in(&csv, i, (size_t)cpsi, -RBL_RANGE_YAW_RAD, RBL_RANGE_YAW_RAD, "rad", &v[3], err);
        if (!st && cwr >= 0 && !(width > 0.0))
            st = rbl_csv_number_in(&csv, i, (size_t)cwr, -RBL_RANGE_WIDTH_M, RBL_RANGE_WIDTH_M, "m", &v[4], err);
        if (!st && cwl >= 0 && !(width > 0.0))
            st = rbl_csv_number_in(&csv, i, (size_t)cwl, -RBL_RANGE_WIDTH_M, RBL_RANGE_WIDTH_M, "m", &v[5], err);
        if (st) break;
        double enu[3] = {v[0], v[1], v[2]};
        rbl_enu_to_ned(enu, nodes[i].pos);
        nodes[i].theta = -v[3];
        nodes[i].w_right = v[4];
        nodes[i].w_left = v[5];
    }
    rbl_csv_free(&csv);
    if (st) {
        free(nodes);
        return st;
    }
    /* drop a repeated closing point; closed when the ends meet */
    if (dist3_pts(nodes[0].pos, nodes[n - 1].pos) < 1e-6) --n;
    double gap = dist3_pts(nodes[0].pos, nodes[n - 1].pos);
    double s = 0.0;
    for (size_t i = 0; i < n; ++i) {
        if (i > 0) s += dist3_pts(nodes[i].pos, nodes[i - 1].pos);
        nodes[i].s = s;
    }
    int closed = gap < 20.0 && gap < 0.05 * s;
    double length = closed ? s + gap : s;
    for (size_t i = 0; i < n; ++i) {
        size_t ip = i + 1 < n ? i + 1 : (closed ? 0 : i), im = i > 0 ? i - 1 : (closed ? n - 1 : i);
        double d[3];
        for (int k = 0; k < 3; ++k) d[k] = nodes[ip].pos[k] - nodes[im].pos[k];
        double hl = hypot(d[0], d[1]);
        if (cpsi < 0) nodes[i].theta = atan2(d[1], d[0]);
        nodes[i].mu = atan2(-d[2], hl);
        if (i > 0) nodes[i].theta -= RBL_TWO_PI * round((nodes[i].theta - nodes[i - 1].theta) / RBL_TWO_PI);
    }
    st = rbl_road_create(nodes, n, closed, length, out, err);
    free(nodes);
    if (st && err && !err->file[0]) snprintf(err->file, sizeof err->file, "%s", path);
    return st;
}
