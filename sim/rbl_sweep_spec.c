/* Sweep specs: YAML through libcyaml into an rbl_sweep_def (docs/sweep-spec.md). libcyaml checks the keys
 * and types; this file checks the values and resolves file names relative to the spec. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_sweep.h"
#include "rbl_vehicle_keys.h"
#include "rbl_yaml.h"

/* ---- the YAML schema ---- */

typedef struct y_build {
    double *step, *width, *w_theta, *w_mu, *w_phi, *w_width, *corner_tol;
    char *dem;
    double *origin;
    unsigned origin_count;
} y_build;
typedef struct y_circuit {
    char *name, *ribbon, *path;
    char **edges;
    unsigned edges_count;
    y_build *build;
    double *sectors;
    unsigned sectors_count;
} y_circuit;
typedef struct y_vehicle {
    char *name, *file;
} y_vehicle;
typedef struct y_axis {
    char *key;
    double *values;
    unsigned values_count;
    double *from, *to, *step;
    int *count;
} y_axis;
typedef struct y_optimise {
    char *warm_start;
    int *max_iterations;
    double *tolerance, *knots, *margin;
} y_optimise;
typedef struct y_spec {
    char *name;
    y_circuit *circuits;
    unsigned circuits_count;
    y_vehicle *vehicles;
    unsigned vehicles_count;
    y_axis *axes;
    unsigned axes_count;
    char *sampling;
    int *samples;
    int *seed;
    char **levels;
    unsigned levels_count;
    char **road_models;
    unsigned road_models_count;
    char **lines;
    unsigned lines_count;
    char *integrator;
    double *step;
    y_optimise *optimise;
} y_spec;

#define OPT_F(k, s, m) CYAML_FIELD_FLOAT_PTR(k, CYAML_FLAG_OPTIONAL, s, m)
#define OPT_I(k, s, m) CYAML_FIELD_INT_PTR(k, CYAML_FLAG_OPTIONAL, s, m)
#define OPT_S(k, s, m) CYAML_FIELD_STRING_PTR(k, CYAML_FLAG_POINTER | CYAML_FLAG_OPTIONAL, s, m, 0, 1000)
#define OPT_SEQ(k, s, m, entry) CYAML_FIELD_SEQUENCE(k, CYAML_FLAG_POINTER | CYAML_FLAG_OPTIONAL, s, m, entry, 0, CYAML_UNLIMITED)

static const cyaml_schema_value_t float_entry = {CYAML_VALUE_FLOAT(CYAML_FLAG_DEFAULT, double)};
static const cyaml_schema_value_t string_entry = {CYAML_VALUE_STRING(CYAML_FLAG_POINTER, char, 0, 1000)};

static const cyaml_schema_field_t build_fields[] = {
    OPT_F("step", y_build, step),         OPT_F("width", y_build, width),   OPT_F("w_theta", y_build, w_theta),
    OPT_F("w_mu", y_build, w_mu),         OPT_F("w_phi", y_build, w_phi),   OPT_F("w_width", y_build, w_width),
    OPT_F("corner_tol", y_build, corner_tol), OPT_S("dem", y_build, dem),
    OPT_SEQ("origin", y_build, origin, &float_entry), CYAML_FIELD_END};
static const cyaml_schema_field_t circuit_fields[] = {
    CYAML_FIELD_STRING_PTR("name", CYAML_FLAG_POINTER, y_circuit, name, 1, RBL_SWEEP_NAME - 1),
    OPT_S("ribbon", y_circuit, ribbon),
    OPT_S("path", y_circuit, path),
    OPT_SEQ("edges", y_circuit, edges, &string_entry),
    CYAML_FIELD_MAPPING_PTR("build", CYAML_FLAG_POINTER | CYAML_FLAG_OPTIONAL, y_circuit, build, build_fields),
    OPT_SEQ("sectors", y_circuit, sectors, &float_entry),
    CYAML_FIELD_END};
static const cyaml_schema_field_t vehicle_fields[] = {
    CYAML_FIELD_STRING_PTR("name", CYAML_FLAG_POINTER | CYAML_FLAG_OPTIONAL, y_vehicle, name, 1, RBL_SWEEP_NAME - 1),
    CYAML_FIELD_STRING_PTR("file", CYAML_FLAG_POINTER, y_vehicle, file, 1, 1000), CYAML_FIELD_END};
static const cyaml_schema_field_t axis_fields[] = {
    CYAML_FIELD_STRING_PTR("key", CYAML_FLAG_POINTER, y_axis, key, 1, 47),
    OPT_SEQ("values", y_axis, values, &float_entry),
    OPT_F("from", y_axis, from),
    OPT_F("to", y_axis, to),
    OPT_F("step", y_axis, step),
    OPT_I("count", y_axis, count),
    CYAML_FIELD_END};
static const cyaml_schema_field_t optimise_fields[] = {
    OPT_S("warm_start", y_optimise, warm_start), OPT_I("max_iterations", y_optimise, max_iterations),
    OPT_F("tolerance", y_optimise, tolerance),   OPT_F("knots", y_optimise, knots),
    OPT_F("margin", y_optimise, margin),         CYAML_FIELD_END};
static const cyaml_schema_value_t circuit_entry = {CYAML_VALUE_MAPPING(CYAML_FLAG_DEFAULT, y_circuit, circuit_fields)};
static const cyaml_schema_value_t vehicle_entry = {CYAML_VALUE_MAPPING(CYAML_FLAG_DEFAULT, y_vehicle, vehicle_fields)};
static const cyaml_schema_value_t axis_entry = {CYAML_VALUE_MAPPING(CYAML_FLAG_DEFAULT, y_axis, axis_fields)};
static const cyaml_schema_field_t spec_fields[] = {
    OPT_S("name", y_spec, name),
    OPT_SEQ("circuits", y_spec, circuits, &circuit_entry),
    OPT_SEQ("vehicles", y_spec, vehicles, &vehicle_entry),
    OPT_SEQ("axes", y_spec, axes, &axis_entry),
    OPT_S("sampling", y_spec, sampling),
    OPT_I("samples", y_spec, samples),
    OPT_I("seed", y_spec, seed),
    OPT_SEQ("levels", y_spec, levels, &string_entry),
    OPT_SEQ("road_models", y_spec, road_models, &string_entry),
    OPT_SEQ("lines", y_spec, lines, &string_entry),
    OPT_S("integrator", y_spec, integrator),
    OPT_F("step", y_spec, step),
    CYAML_FIELD_MAPPING_PTR("optimise", CYAML_FLAG_POINTER | CYAML_FLAG_OPTIONAL, y_spec, optimise, optimise_fields),
    CYAML_FIELD_END};
static const cyaml_schema_value_t spec_schema = {CYAML_VALUE_MAPPING(CYAML_FLAG_POINTER, y_spec, spec_fields)};

/* ---- values ---- */

/* A file name relative to the spec's folder (absolute names kept). */
static rbl_status resolve(const char *spec, const char *name, char *out, const char *key, rbl_error *err) {
    const char *slash = strrchr(spec, '/');
    int n;
    if (name[0] == '/' || !slash) n = snprintf(out, RBL_SWEEP_PATH, "%s", name);
    else n = snprintf(out, RBL_SWEEP_PATH, "%.*s/%s", (int)(slash - spec), spec, name);
    if (n < 0 || n >= RBL_SWEEP_PATH)
        return rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "a shorter file name", "%s: name too long", key);
    return RBL_OK;
}

static rbl_status bad(const char *spec, const char *expected, const char *key, const char *value, rbl_error *err) {
    return rbl_error_set(err, RBL_ERR_VALUE, spec, -1, expected, "%s = '%s'", key, value);
}

/* A list of names (levels, road models, lines) into codes by a name table; duplicates are errors. */
static rbl_status name_list(const char *spec, const char *key, char **items, unsigned count, const char *const *names,
                            const int *codes, const char *expected, int *out, size_t cap, size_t *out_count,
                            rbl_error *err) {
    if (count > cap) return rbl_error_set(err, RBL_ERR_VALUE, spec, -1, expected, "%s has %u entries", key, count);
    for (unsigned i = 0; i < count; ++i) {
        char k[64];
        snprintf(k, sizeof k, "%s[%u]", key, i);
        int code = -1;
        for (size_t j = 0; names[j]; ++j)
            if (strcmp(items[i], names[j]) == 0) code = codes[j];
        if (code < 0) return bad(spec, expected, k, items[i], err);
        for (unsigned j = 0; j < i; ++j)
            if (out[j] == code) return rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "each once", "%s = '%s' repeats", k, items[i]);
        out[i] = code;
    }
    *out_count = count;
    return RBL_OK;
}

static rbl_status read_circuit(const char *spec, size_t i, const y_circuit *y, rbl_sweep_circuit *c, rbl_error *err) {
    char key[64];
    snprintf(c->name, sizeof c->name, "%s", y->name);
    c->build = rbl_road_build_options_default();
    rbl_status st = RBL_OK;
    if (!!y->ribbon == (y->edges_count > 0))
        return rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "either ribbon: FILE or edges: [FILE, FILE]",
                             "circuits[%zu] (%s): %s", i, y->name, y->ribbon ? "both ribbon and edges" : "no ribbon or edges");
    if (y->ribbon) st = resolve(spec, y->ribbon, c->ribbon, "ribbon", err);
    if (y->edges_count > 2)
        return rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "one or two edge files", "circuits[%zu].edges has %u entries",
                             i, y->edges_count);
    for (unsigned k = 0; k < y->edges_count && !st; ++k) st = resolve(spec, y->edges[k], c->edges[k], "edges", err);
    c->edge_count = y->edges_count;
    if (!st && y->path) st = resolve(spec, y->path, c->path, "path", err);
    if (st) return st;
    if (y->build && y->ribbon && (y->build->dem || y->build->origin || y->build->width))
        return rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "dem, origin and width with edges only",
                             "circuits[%zu].build: input options for a ribbon", i);
    if (y->build) {
        const y_build *b = y->build;
        if (b->step) c->build.step = *b->step;
        if (b->w_theta) c->build.w_theta = *b->w_theta;
        if (b->w_mu) c->build.w_mu = *b->w_mu;
        if (b->w_phi) c->build.w_phi = *b->w_phi;
        if (b->w_width) c->build.w_width = *b->w_width;
        if (b->corner_tol) c->build.corner_tol = *b->corner_tol;
        if (b->width) c->width = *b->width;
        snprintf(key, sizeof key, "circuits[%zu].build.step", i);
        if (!(c->build.step >= 0.25 && c->build.step <= 20.0))
            return rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "0.25 <= step <= 20 m", "%s = %g", key, c->build.step);
        if (b->dem && (st = resolve(spec, b->dem, c->dem, "dem", err))) return st;
        if (b->origin_count != 0 && b->origin_count != 2)
            return rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "[lat, lon] in degrees",
                                 "circuits[%zu].build.origin has %u entries", i, b->origin_count);
        if (b->origin_count == 2) {
            c->has_origin = 1;
            c->origin_lat = b->origin[0];
            c->origin_lon = b->origin[1];
            if (fabs(c->origin_lat) > 90.0 || fabs(c->origin_lon) > 180.0)
                return rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "|lat| <= 90, |lon| <= 180",
                                     "circuits[%zu].build.origin = [%g, %g]", i, c->origin_lat, c->origin_lon);
        }
    }
    if (y->sectors_count > RBL_SWEEP_MAX_SECTORS)
        return rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "at most 16 sector ends", "circuits[%zu].sectors has %u entries",
                             i, y->sectors_count);
    for (unsigned k = 0; k < y->sectors_count; ++k) c->sectors[k] = y->sectors[k];
    c->sector_count = y->sectors_count;
    return RBL_OK;
}

/* The values of a grid axis: a list, or from/to with count (both ends included) or step. */
static rbl_status read_axis(const char *spec, size_t i, const y_axis *y, rbl_sampling sampling, rbl_sweep_axis *a,
                            rbl_error *err) {
    snprintf(a->key, sizeof a->key, "%s", y->key);
    int ranged = y->from || y->to;
    if (sampling != RBL_SAMPLING_GRID) {
        if (!y->from || !y->to || y->values || y->count || y->step)
            return rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "from and to only (the interval sampled)",
                                 "axes[%zu] (%s) with lhs/random sampling", i, y->key);
        a->from = *y->from;
        a->to = *y->to;
        if (!(a->to > a->from) || !isfinite(a->from) || !isfinite(a->to))
            return rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "from < to", "axes[%zu] (%s): from = %g, to = %g", i,
                                 y->key, a->from, a->to);
        return RBL_OK;
    }
    if (y->values) {
        if (ranged || y->count || y->step)
            return rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "values, or from/to with count or step",
                                 "axes[%zu] (%s): values with from/to/count/step", i, y->key);
        if (y->values_count < 1 || y->values_count > RBL_SWEEP_MAX_VALUES)
            return rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "1 to 1024 values", "axes[%zu].values has %u entries", i,
                                 y->values_count);
        for (unsigned k = 0; k < y->values_count; ++k) a->values[k] = y->values[k];
        a->value_count = y->values_count;
        return RBL_OK;
    }
    if (!y->from || !y->to || !!y->count == !!y->step)
        return rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "values: [...], or from, to and one of count or step",
                             "axes[%zu] (%s): incomplete range", i, y->key);
    double from = *y->from, to = *y->to;
    if (!(to >= from))
        return rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "from <= to", "axes[%zu] (%s): from = %g, to = %g", i, y->key,
                             from, to);
    if (y->count) {
        if (*y->count < 1 || *y->count > RBL_SWEEP_MAX_VALUES || (*y->count == 1 && to != from))
            return rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "2 to 1024 (1 when from = to)", "axes[%zu].count = %d", i,
                                 *y->count);
        a->value_count = (size_t)*y->count;
        for (size_t k = 0; k < a->value_count; ++k)
            a->values[k] = a->value_count == 1 ? from : from + (to - from) * (double)k / (double)(a->value_count - 1);
        return RBL_OK;
    }
    double h = *y->step;
    if (!(h > 0.0) || (to - from) / h + 1.0 > RBL_SWEEP_MAX_VALUES)
        return rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "a step > 0 giving at most 1024 values",
                             "axes[%zu].step = %g", i, h);
    size_t n = (size_t)floor((to - from) / h + 1e-9) + 1;
    for (size_t k = 0; k < n; ++k) a->values[k] = from + h * (double)k;
    a->value_count = n;
    return RBL_OK;
}

/* The vehicle's table name: its own, or the file's base name without the extension. */
static void vehicle_name(const y_vehicle *y, char *out) {
    if (y->name) {
        snprintf(out, RBL_SWEEP_NAME, "%s", y->name);
        return;
    }
    const char *b = strrchr(y->file, '/');
    b = b ? b + 1 : y->file;
    size_t n = strcspn(b, ".");
    snprintf(out, RBL_SWEEP_NAME, "%.*s", (int)(n < RBL_SWEEP_NAME - 1 ? n : RBL_SWEEP_NAME - 1), b);
}

static rbl_status read_lists(const char *spec, const y_spec *y, rbl_sweep_def *d, rbl_error *err) {
    static const char *const level_names[] = {"0", "1", "2", "none", "long", "full", NULL};
    static const int level_codes[] = {0, 1, 2, 0, 1, 2};
    static const char *const model_names[] = {"3d", "2d", NULL};
    static const int model_codes[] = {RBL_ROAD_3D, RBL_ROAD_2D};
    static const char *const line_names[] = {"fixed", "optimised", "optimized", NULL};
    static const int line_codes[] = {RBL_LINE_FIXED, RBL_LINE_OPTIMISED, RBL_LINE_OPTIMISED};
    int codes[3];
    rbl_status st = RBL_OK;
    if (y->levels) {
        st = name_list(spec, "levels", y->levels, y->levels_count, level_names, level_codes,
                       "Levels 0, 1, 2 (or none, long, full), each once", codes, 3, &d->level_count, err);
        for (size_t k = 0; !st && k < d->level_count; ++k) d->levels[k] = (rbl_jerk_level)codes[k];
    }
    if (!st && y->road_models) {
        st = name_list(spec, "road_models", y->road_models, y->road_models_count, model_names, model_codes,
                       "3d or 2d, each once", codes, 2, &d->model_count, err);
        for (size_t k = 0; !st && k < d->model_count; ++k) d->models[k] = (rbl_road_model)codes[k];
    }
    if (!st && y->lines) {
        st = name_list(spec, "lines", y->lines, y->lines_count, line_names, line_codes, "fixed or optimised, each once",
                       codes, 2, &d->line_count, err);
        for (size_t k = 0; !st && k < d->line_count; ++k) d->lines[k] = (rbl_line_mode)codes[k];
    }
    return st;
}

static rbl_status read_options(const char *spec, const y_spec *y, rbl_sweep_def *d, rbl_error *err) {
    if (y->name) snprintf(d->name, sizeof d->name, "%s", y->name);
    if (y->sampling) {
        if (strcmp(y->sampling, "grid") == 0) d->sampling = RBL_SAMPLING_GRID;
        else if (strcmp(y->sampling, "lhs") == 0) d->sampling = RBL_SAMPLING_LHS;
        else if (strcmp(y->sampling, "random") == 0) d->sampling = RBL_SAMPLING_RANDOM;
        else return bad(spec, "grid, lhs or random", "sampling", y->sampling, err);
    }
    if (y->samples) {
        if (d->sampling == RBL_SAMPLING_GRID)
            return rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "sampling: lhs or random with samples",
                                 "samples = %d with grid sampling", *y->samples);
        if (*y->samples < 1 || *y->samples > RBL_SWEEP_MAX_CASES)
            return rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "1 <= samples <= 10000000", "samples = %d", *y->samples);
        d->sample_count = (size_t)*y->samples;
    } else if (d->sampling != RBL_SAMPLING_GRID) {
        return rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "samples: N with lhs or random sampling", "samples missing");
    }
    if (y->seed) {
        if (*y->seed < 0) return rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "an integer >= 0", "seed = %d", *y->seed);
        d->seed = (uint64_t)*y->seed;
    }
    if (y->integrator) {
        if (strcmp(y->integrator, "grid") == 0) d->integrator = RBL_INTEGRATOR_GRID;
        else if (strcmp(y->integrator, "cvode") == 0) d->integrator = RBL_INTEGRATOR_CVODE;
        else return bad(spec, "grid or cvode", "integrator", y->integrator, err);
    }
    if (y->step) d->step = *y->step;
    if (!(d->step >= 0.05 && d->step <= 20.0))
        return rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "0.05 <= step <= 20 m", "step = %g", d->step);
    const y_optimise *o = y->optimise;
    if (o && o->warm_start) {
        if (strcmp(o->warm_start, "base") == 0) d->warm_start_mincurv = 0;
        else if (strcmp(o->warm_start, "mincurv") == 0) d->warm_start_mincurv = 1;
        else return bad(spec, "base or mincurv", "optimise.warm_start", o->warm_start, err);
    }
    if (o && o->max_iterations) d->max_iterations = *o->max_iterations;
    if (o && o->tolerance) d->tolerance = *o->tolerance;
    if (o && o->knots) d->knot_spacing = *o->knots;
    if (o && o->margin) d->margin = *o->margin;
    if (d->max_iterations < 0 || d->max_iterations > 100000)
        return rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "0 to 100000", "optimise.max_iterations = %d", d->max_iterations);
    if (!(d->tolerance >= 0.0 && d->tolerance < 1.0))
        return rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "0 <= tolerance < 1", "optimise.tolerance = %g", d->tolerance);
    if (!(d->knot_spacing >= 2.0 && d->knot_spacing <= 100.0))
        return rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "2 <= knots <= 100 m", "optimise.knots = %g", d->knot_spacing);
    if (o && o->margin && !(d->margin >= 0.0 && d->margin <= 50.0))
        return rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "0 <= margin <= 50 m", "optimise.margin = %g", d->margin);
    return RBL_OK;
}

static rbl_status read_spec(const char *spec, const y_spec *y, rbl_sweep_def *d, rbl_error *err) {
    rbl_status st = read_options(spec, y, d, err);
    if (!st) st = read_lists(spec, y, d, err);
    if (!st && (y->circuits_count < 1 || y->circuits_count > RBL_SWEEP_MAX_CIRCUITS))
        st = rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "1 to 64 circuits", "circuits has %u entries", y->circuits_count);
    if (!st && (y->vehicles_count < 1 || y->vehicles_count > RBL_SWEEP_MAX_VEHICLES))
        st = rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "1 to 32 vehicles", "vehicles has %u entries", y->vehicles_count);
    if (!st && y->axes_count > RBL_SWEEP_MAX_AXES)
        st = rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "at most 32 axes", "axes has %u entries", y->axes_count);
    for (unsigned i = 0; i < y->circuits_count && !st; ++i) {
        st = read_circuit(spec, i, &y->circuits[i], &d->circuits[i], err);
        for (unsigned j = 0; j < i && !st; ++j)
            if (strcmp(d->circuits[j].name, d->circuits[i].name) == 0)
                st = rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "distinct names", "circuits[%u].name = '%s' repeats", i,
                                   d->circuits[i].name);
    }
    d->circuit_count = y->circuits_count;
    for (unsigned i = 0; i < y->vehicles_count && !st; ++i) {
        vehicle_name(&y->vehicles[i], d->vehicles[i].name);
        st = resolve(spec, y->vehicles[i].file, d->vehicles[i].file, "vehicles.file", err);
        for (unsigned j = 0; j < i && !st; ++j)
            if (strcmp(d->vehicles[j].name, d->vehicles[i].name) == 0)
                st = rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "distinct names (name: to tell them apart)",
                                   "vehicles[%u].name = '%s' repeats", i, d->vehicles[i].name);
    }
    d->vehicle_count = y->vehicles_count;
    for (unsigned i = 0; i < y->axes_count && !st; ++i) {
        st = read_axis(spec, i, &y->axes[i], d->sampling, &d->axes[i], err);
        for (unsigned j = 0; j < i && !st; ++j)
            if (strcmp(d->axes[j].key, d->axes[i].key) == 0)
                st = rbl_error_set(err, RBL_ERR_VALUE, spec, -1, "each key once", "axes[%u].key = '%s' repeats", i,
                                   d->axes[i].key);
    }
    d->axis_count = y->axes_count;
    return st;
}

rbl_status rbl_sweep_def_load(const char *spec, rbl_sweep_def *d, rbl_error *err) {
    rbl_sweep_def_init(d);
    y_spec *y = NULL;
    rbl_status st = rbl_yaml_load_as(spec, &spec_schema, "a sweep spec with the keys of docs/sweep-spec.md", (void **)&y,
                                     err);
    if (st) return st;
    st = read_spec(spec, y, d, err);
    rbl_yaml_free(&spec_schema, y);
    return st;
}
