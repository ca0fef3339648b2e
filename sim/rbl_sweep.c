/* Sweeps: compiling a sweep definition (roads, vehicles, points, cases), base lines, running one case and
 * formatting its row (rbl_sweep.h). */
#define _POSIX_C_SOURCE 200809L
#include "rbl_sweep.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_csv.h"
#include "rbl_optimize.h"
#include "rbl_path.h"
#include "rbl_road_input.h"
#include "rbl_time.h"
#include "rbl_vehicle.h"
#include "rbl_vehicle_keys.h"

/* What a compiled sweep keeps per circuit: its road for each road model of the definition, and the fixed
 * line read from its path file (internal sign). */
typedef struct circuit_data {
    rbl_road *road[2];
    double *path_s, *path_n;
    double *path_dn, *path_ddn; /* n', n'' when the file has them (lap and optimize write them), else NULL */
    size_t path_count;
} circuit_data;

typedef struct base_line {
    double *n;     /* offsets at the path's stations, or NULL */
    size_t count;
} base_line;

struct rbl_sweep {
    rbl_sweep_def def;            /* a copy; def.points is this sweep's own copy */
    char label[RBL_SWEEP_PATH];
    double *points;               /* point_count x axis_count, NaN: the vehicle file's value */
    size_t point_count;
    circuit_data circuits[RBL_SWEEP_MAX_CIRCUITS];
    rbl_vehicle_def vehicles[RBL_SWEEP_MAX_VEHICLES];
    size_t vehicles_loaded;
    size_t case_count;
    size_t sector_columns;        /* the most sectors of any circuit */
    base_line *bases;
    size_t base_count;
    uint64_t hash;
};

void rbl_sweep_def_init(rbl_sweep_def *d) {
    memset(d, 0, sizeof *d);
    d->sampling = RBL_SAMPLING_GRID;
    d->seed = 1;
    d->level_count = d->model_count = d->line_count = 1;
    d->levels[0] = RBL_JERK_NONE;
    d->models[0] = RBL_ROAD_3D;
    d->lines[0] = RBL_LINE_FIXED;
    d->integrator = RBL_INTEGRATOR_GRID;
    d->step = 1.0;
    d->max_iterations = 200;
    d->tolerance = 1e-5;
    d->knot_spacing = 12.0;
    d->margin = -1.0;
}

void rbl_sweep_def_free(rbl_sweep_def *d) {
    if (!d) return;
    free(d->points);
    d->points = NULL;
    d->point_count = 0;
}

/* ---- deterministic samples: splitmix64, uniform doubles in [0, 1) from its top 53 bits ---- */

static uint64_t splitmix(uint64_t *state) {
    uint64_t z = (*state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

static double uniform(uint64_t *state) { return (double)(splitmix(state) >> 11) * 0x1.0p-53; }

/* The points of the axes: the full grid (first axis slowest), a Latin hypercube (each axis's interval cut
 * into n strata, each stratum used once, in a random order per axis, at a uniform place inside it), uniform
 * random samples, or the given points. */
static rbl_status make_points(rbl_sweep *sw, const double *given, rbl_error *err) {
    const rbl_sweep_def *d = &sw->def;
    size_t na = d->axis_count, n = 1;
    if (d->sampling == RBL_SAMPLING_GRID) {
        for (size_t a = 0; a < na; ++a) {
            n *= d->axes[a].value_count;
            if (n > RBL_SWEEP_MAX_CASES)
                return rbl_error_set(err, RBL_ERR_VALUE, sw->label, -1, "at most 10 million cases",
                                     "the grid of the axes has more than %d points", RBL_SWEEP_MAX_CASES);
        }
    } else if (d->sampling == RBL_SAMPLING_POINTS) {
        n = d->point_count;
    } else {
        n = d->sample_count;
    }
    sw->point_count = n;
    sw->points = malloc((n * na > 0 ? n * na : 1) * sizeof(double));
    if (!sw->points) return rbl_error_set(err, RBL_ERR_NOMEM, sw->label, -1, NULL, "out of memory for the points");
    uint64_t state = d->seed;
    if (d->sampling == RBL_SAMPLING_GRID) {
        for (size_t p = 0; p < n; ++p) {
            size_t rest = p;
            for (size_t a = na; a-- > 0;) {
                size_t c = d->axes[a].value_count;
                sw->points[p * na + a] = d->axes[a].values[rest % c];
                rest /= c;
            }
        }
    } else if (d->sampling == RBL_SAMPLING_POINTS) {
        if (n > 0 && na > 0) memcpy(sw->points, given, n * na * sizeof(double));
    } else if (d->sampling == RBL_SAMPLING_RANDOM) {
        for (size_t p = 0; p < n; ++p)
            for (size_t a = 0; a < na; ++a)
                sw->points[p * na + a] = d->axes[a].from + (d->axes[a].to - d->axes[a].from) * uniform(&state);
    } else {
        size_t *perm = malloc(n * sizeof *perm);
        if (!perm) return rbl_error_set(err, RBL_ERR_NOMEM, sw->label, -1, NULL, "out of memory for the samples");
        for (size_t a = 0; a < na; ++a) {
            /* Fisher-Yates shuffle of the strata */
            for (size_t i = 0; i < n; ++i) perm[i] = i;
            for (size_t i = n; i-- > 1;) {
                size_t j = (size_t)(uniform(&state) * (double)(i + 1));
                if (j > i) j = i;
                size_t t = perm[i];
                perm[i] = perm[j];
                perm[j] = t;
            }
            for (size_t p = 0; p < n; ++p)
                sw->points[p * na + a] = d->axes[a].from + (d->axes[a].to - d->axes[a].from) *
                                                               ((double)perm[p] + uniform(&state)) / (double)n;
        }
        free(perm);
    }
    return RBL_OK;
}

/* ---- roads ---- */

/* The 2D road of a ribbon (docs/model.md §1.6): the same spine seen from above. Nodes keep their plan position and
 * heading, pitch and roll become zero, arc length is the plan length (ds cos mu) and each half-width its
 * horizontal projection (|n^ horizontal| = sqrt(1 - (cos mu sin phi)^2)), as the 2D fit of the same edges
 * would give, without refitting the spine. */
static rbl_status flatten_ribbon(const rbl_road *road, const char *file, rbl_road **out, rbl_error *err) {
    size_t n = rbl_road_node_count(road);
    const rbl_ribbon_node *nd = rbl_road_nodes(road);
    rbl_ribbon_node *flat = malloc(n * sizeof *flat);
    if (!flat) return rbl_error_set(err, RBL_ERR_NOMEM, file, -1, NULL, "out of memory");
    double s = 0.0;
    for (size_t i = 0; i < n; ++i) {
        if (i > 0) s += 0.5 * (cos(nd[i - 1].mu) + cos(nd[i].mu)) * (nd[i].s - nd[i - 1].s);
        double lateral = sqrt(1.0 - pow(cos(nd[i].mu) * sin(nd[i].phi), 2));
        flat[i] = nd[i];
        flat[i].s = s;
        flat[i].pos[2] = 0.0;
        flat[i].mu = flat[i].phi = 0.0;
        flat[i].w_right = nd[i].w_right * lateral;
        flat[i].w_left = nd[i].w_left * lateral;
    }
    double length = s + 0.5 * (cos(nd[n - 1].mu) + cos(nd[0].mu)) * (rbl_road_length(road) - nd[n - 1].s);
    rbl_status st = rbl_road_create(flat, n, rbl_road_closed(road), length, out, err);
    free(flat);
    if (!st) rbl_road_set_georef(*out, rbl_road_georef(road));
    return st;
}

static rbl_status build_road(const rbl_sweep_circuit *c, rbl_road_model model, rbl_road **out, rbl_error *err) {
    rbl_edges edges;
    rbl_status st;
    if (c->ribbon[0]) {
        rbl_road *road3d = NULL;
        st = rbl_road_read(c->ribbon, -1, &road3d, err);
        if (st || model == RBL_ROAD_3D) {
            *out = road3d;
            return st;
        }
        st = flatten_ribbon(road3d, c->ribbon, out, err);
        rbl_road_destroy(road3d);
        return st;
    } else {
        rbl_input_options io = rbl_input_options_default();
        io.width = c->width;
        io.has_origin = c->has_origin;
        io.origin_lat = c->origin_lat;
        io.origin_lon = c->origin_lon;
        io.dem = c->dem[0] ? c->dem : NULL;
        const char *paths[2] = {c->edges[0], c->edges[1]};
        st = rbl_edges_read(paths, c->edge_count, &io, &edges, err);
        if (st) return st;
    }
    rbl_road_build_options bo = c->build;
    bo.flat = model == RBL_ROAD_2D;
    bo.open = 0;
    rbl_road_build_report report;
    st = rbl_road_build(&edges, &bo, out, &report, err);
    rbl_edges_free(&edges);
    return st;
}

/* ---- hashing (FNV-1a, 64 bit) ---- */

static void hash_bytes(uint64_t *h, const void *data, size_t n) {
    const unsigned char *p = data;
    for (size_t i = 0; i < n; ++i) {
        *h ^= p[i];
        *h *= 0x100000001b3ULL;
    }
}

static void hash_text(uint64_t *h, const char *s) { hash_bytes(h, s, strlen(s) + 1); }

static rbl_status hash_file(uint64_t *h, const char *path, rbl_error *err) {
    char *data;
    size_t len;
    rbl_status st = rbl_read_file(path, &data, &len, err);
    if (st) return st;
    hash_bytes(h, data, len);
    free(data);
    return RBL_OK;
}

/* Everything a row depends on: the case list (names, points, options) and the data behind it (the roads'
 * nodes, the fixed lines, the vehicle files and their tables). */
static rbl_status compute_hash(rbl_sweep *sw, rbl_error *err) {
    const rbl_sweep_def *d = &sw->def;
    uint64_t h = 0xcbf29ce484222325ULL;
    char buf[256];
    for (size_t c = 0; c < d->circuit_count; ++c) {
        hash_text(&h, d->circuits[c].name);
        for (size_t m = 0; m < d->model_count; ++m) {
            const rbl_road *r = sw->circuits[c].road[m];
            hash_bytes(&h, rbl_road_nodes(r), rbl_road_node_count(r) * sizeof(rbl_ribbon_node));
        }
        hash_bytes(&h, sw->circuits[c].path_s, sw->circuits[c].path_count * sizeof(double));
        hash_bytes(&h, sw->circuits[c].path_n, sw->circuits[c].path_count * sizeof(double));
        if (sw->circuits[c].path_dn) {
            hash_bytes(&h, sw->circuits[c].path_dn, sw->circuits[c].path_count * sizeof(double));
            hash_bytes(&h, sw->circuits[c].path_ddn, sw->circuits[c].path_count * sizeof(double));
        }
        hash_bytes(&h, d->circuits[c].sectors, d->circuits[c].sector_count * sizeof(double));
    }
    for (size_t v = 0; v < d->vehicle_count; ++v) {
        hash_text(&h, d->vehicles[v].name);
        rbl_status st = hash_file(&h, d->vehicles[v].file, err);
        if (st) return st;
        const rbl_gg_table *t = &sw->vehicles[v].table;
        size_t nvg = t->v_count * t->g_count;
        if (t->v) hash_bytes(&h, t->v, t->v_count * sizeof(double));
        if (t->g) hash_bytes(&h, t->g, t->g_count * sizeof(double));
        if (t->rho) hash_bytes(&h, t->rho, nvg * t->alpha_count * sizeof(double));
        if (t->ax_max) hash_bytes(&h, t->ax_max, nvg * sizeof(double));
        if (t->ay_max) hash_bytes(&h, t->ay_max, nvg * sizeof(double));
    }
    for (size_t a = 0; a < d->axis_count; ++a) hash_text(&h, d->axes[a].key);
    hash_bytes(&h, sw->points, sw->point_count * d->axis_count * sizeof(double));
    snprintf(buf, sizeof buf, "levels %d %d %d/%zu models %d %d/%zu lines %d %d/%zu integrator %d step %.17g", d->levels[0],
             d->levels[1], d->levels[2], d->level_count, d->models[0], d->models[1], d->model_count, d->lines[0],
             d->lines[1], d->line_count, d->integrator, d->step);
    hash_text(&h, buf);
    snprintf(buf, sizeof buf, "optimise %d %d %.17g %.17g %.17g", d->warm_start_mincurv, d->max_iterations,
             d->tolerance, d->knot_spacing, d->margin);
    hash_text(&h, buf);
    sw->hash = h;
    return RBL_OK;
}

/* ---- compiling a definition ---- */

static rbl_status check_def(const rbl_sweep_def *d, const char *label, rbl_error *err) {
    if (d->circuit_count < 1)
        return rbl_error_set(err, RBL_ERR_VALUE, label, -1, "at least one circuit", "circuits: none given");
    if (d->vehicle_count < 1)
        return rbl_error_set(err, RBL_ERR_VALUE, label, -1, "at least one vehicle", "vehicles: none given");
    if (d->level_count < 1 || d->model_count < 1 || d->line_count < 1)
        return rbl_error_set(err, RBL_ERR_VALUE, label, -1, "at least one entry each",
                             "levels, road_models or lines is empty");
    if (!(d->step >= 0.05 && d->step <= 20.0))
        return rbl_error_set(err, RBL_ERR_VALUE, label, -1, "0.05 <= step <= 20 m", "step = %g", d->step);
    if (d->integrator != RBL_INTEGRATOR_GRID && d->integrator != RBL_INTEGRATOR_CVODE)
        return rbl_error_set(err, RBL_ERR_VALUE, label, -1, "grid or cvode", "integrator: not supported in sweeps");
    for (size_t c = 0; c < d->circuit_count; ++c) {
        const rbl_sweep_circuit *ci = &d->circuits[c];
        for (size_t k = 1; k < ci->sector_count; ++k)
            if (!(ci->sectors[k] > ci->sectors[k - 1]))
                return rbl_error_set(err, RBL_ERR_VALUE, label, -1, "increasing distances",
                                     "circuits[%zu].sectors[%zu] = %g after %g", c, k, ci->sectors[k],
                                     ci->sectors[k - 1]);
        if (ci->sector_count && !(ci->sectors[0] > 0.0))
            return rbl_error_set(err, RBL_ERR_VALUE, label, -1, "a distance > 0 m", "circuits[%zu].sectors[0] = %g", c,
                                 ci->sectors[0]);
        if (ci->path[0] && (d->model_count > 1 || d->models[0] != RBL_ROAD_3D) && !ci->ribbon[0])
            return rbl_error_set(err, RBL_ERR_VALUE, label, -1, "a path with a ribbon and road_models [3d] only",
                                 "circuits[%zu].path: a line belongs to one ribbon", c);
        if (ci->path[0] && (d->model_count > 1 || d->models[0] != RBL_ROAD_3D))
            return rbl_error_set(err, RBL_ERR_VALUE, label, -1, "road_models [3d] with a fixed path",
                                 "circuits[%zu].path: a line belongs to the ribbon it was made on, not its 2D road",
                                 c);
    }
    if (d->sampling == RBL_SAMPLING_GRID)
        for (size_t a = 0; a < d->axis_count; ++a)
            if (d->axes[a].value_count < 1)
                return rbl_error_set(err, RBL_ERR_VALUE, label, -1, "values, or from/to with count or step",
                                     "axes[%zu] (%s): no values", a, d->axes[a].key);
    if ((d->sampling == RBL_SAMPLING_LHS || d->sampling == RBL_SAMPLING_RANDOM) && d->sample_count < 1)
        return rbl_error_set(err, RBL_ERR_VALUE, label, -1, "samples >= 1", "samples: none for lhs/random sampling");
    return RBL_OK;
}

/* The vehicle of vehicle v at point p: the file's definition with the point's axis values. */
static rbl_status case_vehicle(const rbl_sweep *sw, size_t v, size_t p, rbl_vehicle_def *out, rbl_error *err) {
    *out = sw->vehicles[v];
    const rbl_sweep_def *d = &sw->def;
    for (size_t a = 0; a < d->axis_count; ++a) {
        double x = sw->points[p * d->axis_count + a];
        if (isnan(x)) continue;
        rbl_status st = rbl_vehicle_key_set(out, d->axes[a].key, x, sw->label, err);
        if (st) return st;
    }
    return RBL_OK;
}

/* Every (vehicle, point) makes a valid vehicle, checked once here so that no case fails on bad input. */
static rbl_status check_vehicles(const rbl_sweep *sw, rbl_error *err) {
    const rbl_sweep_def *d = &sw->def;
    for (size_t v = 0; v < d->vehicle_count; ++v) {
        for (size_t a = 0; a < d->axis_count; ++a) {
            double x;
            rbl_error e;
            if (rbl_vehicle_key_get(&sw->vehicles[v], d->axes[a].key, &x, d->vehicles[v].file, &e))
                return rbl_error_set(err, e.status, sw->label, -1, e.expected, "axes[%zu].key: %s (vehicle %s)", a,
                                     e.what, d->vehicles[v].name);
        }
        for (size_t p = 0; p < sw->point_count; ++p) {
            rbl_vehicle_def def;
            rbl_error e;
            rbl_status st = case_vehicle(sw, v, p, &def, &e);
            if (!st) st = rbl_vehicle_def_validate(&def, NULL, &e);
            if (st) {
                char where[512] = "";
                size_t used = 0;
                for (size_t a = 0; a < d->axis_count && used + 64 < sizeof where; ++a)
                    used += (size_t)snprintf(where + used, sizeof where - used, "%s%s = %g", a ? ", " : "",
                                             d->axes[a].key, sw->points[p * d->axis_count + a]);
                return rbl_error_set(err, st, sw->label, -1, e.expected, "point %zu (%s) of vehicle %s: %s", p, where,
                                     d->vehicles[v].name, e.what);
            }
        }
    }
    return RBL_OK;
}

/* Read or build the roads, read the fixed lines and check they stay on the road and the sectors fit. */
static rbl_status prepare_circuits(rbl_sweep *sw, rbl_error *err) {
    const rbl_sweep_def *d = &sw->def;
    for (size_t c = 0; c < d->circuit_count; ++c) {
        const rbl_sweep_circuit *ci = &d->circuits[c];
        circuit_data *cd = &sw->circuits[c];
        for (size_t m = 0; m < d->model_count; ++m) {
            rbl_status st = build_road(ci, d->models[m], &cd->road[m], err);
            if (st) return st;
            double L = rbl_road_length(cd->road[m]);
            if (!rbl_road_closed(cd->road[m]))
                return rbl_error_set(err, RBL_ERR_GEOMETRY, sw->label, -1, "a closed circuit",
                                     "circuits[%zu] (%s): an open road", c, ci->name);
            if (ci->sector_count && ci->sectors[ci->sector_count - 1] >= L)
                return rbl_error_set(err, RBL_ERR_VALUE, sw->label, -1, "sector ends inside the lap",
                                     "circuits[%zu].sectors[%zu] = %g m, the %s road is %.1f m long", c,
                                     ci->sector_count - 1, ci->sectors[ci->sector_count - 1],
                                     d->models[m] == RBL_ROAD_2D ? "2D" : "3D", L);
        }
        if (ci->path[0]) {
            /* a line of plan positions (x_m, y_m) is expressed over the ribbon at the spec's step, as lap --path
             * does; otherwise n(s) as written */
            rbl_status st = rbl_path_file_is_xy(ci->path)
                                ? rbl_path_read_xy(ci->path, cd->road[0], d->step, &cd->path_s, &cd->path_n, &cd->path_dn,
                                                   &cd->path_ddn, &cd->path_count, err)
                                : rbl_path_read_derivatives(ci->path, &cd->path_s, &cd->path_n, &cd->path_dn,
                                                            &cd->path_ddn, &cd->path_count, err);
            if (st) return st;
            for (size_t k = 0; k < cd->path_count; ++k) {
                rbl_road_point p;
                rbl_road_eval(cd->road[0], cd->path_s[k], &p, NULL);
                if (cd->path_n[k] > p.w_right + 1e-6 || -cd->path_n[k] > p.w_left + 1e-6)
                    return rbl_error_set(err, RBL_ERR_GEOMETRY, ci->path, rbl_path_file_line(ci->path, k), "a path inside the track edges",
                                         "n_m = %.3f at s = %.1f m is off the road", -cd->path_n[k], cd->path_s[k]);
            }
        }
        size_t sectors = (ci->sector_count ? ci->sector_count : 2) + 1;
        if (sectors > sw->sector_columns) sw->sector_columns = sectors;
    }
    return RBL_OK;
}

rbl_status rbl_sweep_create(const rbl_sweep_def *def, const char *label, rbl_sweep **out, rbl_error *err) {
    *out = NULL;
    rbl_status st = check_def(def, label, err);
    if (st) return st;
    rbl_sweep *sw = calloc(1, sizeof *sw);
    if (!sw) return rbl_error_set(err, RBL_ERR_NOMEM, label, -1, NULL, "out of memory");
    sw->def = *def;
    sw->def.points = NULL;
    snprintf(sw->label, sizeof sw->label, "%s", label ? label : "sweep");
    st = make_points(sw, def->points, err);
    /* the vehicles, then every case's vehicle, before the roads (cheap checks first) */
    for (size_t v = 0; v < def->vehicle_count && !st; ++v) {
        st = rbl_vehicle_def_load(def->vehicles[v].file, &sw->vehicles[v], err);
        if (!st) sw->vehicles_loaded = v + 1;
    }
    if (!st) st = check_vehicles(sw, err);
    if (!st) st = prepare_circuits(sw, err);
    if (!st) {
        const rbl_sweep_def *d = &sw->def;
        double n = (double)d->circuit_count * (double)d->model_count * (double)d->vehicle_count *
                   (double)d->level_count * (double)d->line_count * (double)sw->point_count;
        if (n > RBL_SWEEP_MAX_CASES || n < 1)
            st = rbl_error_set(err, RBL_ERR_VALUE, sw->label, -1, "1 to 10 million cases", "the spec makes %.0f cases",
                               n);
        sw->case_count = (size_t)n;
        sw->base_count = d->circuit_count * d->model_count * d->vehicle_count * d->level_count;
    }
    if (!st) {
        sw->bases = calloc(sw->base_count, sizeof *sw->bases);
        if (!sw->bases) st = rbl_error_set(err, RBL_ERR_NOMEM, sw->label, -1, NULL, "out of memory");
    }
    if (!st) st = compute_hash(sw, err);
    if (st) {
        rbl_sweep_destroy(sw);
        return st;
    }
    *out = sw;
    return RBL_OK;
}

void rbl_sweep_destroy(rbl_sweep *sw) {
    if (!sw) return;
    for (size_t c = 0; c < RBL_SWEEP_MAX_CIRCUITS; ++c) {
        rbl_road_destroy(sw->circuits[c].road[0]);
        rbl_road_destroy(sw->circuits[c].road[1]);
        free(sw->circuits[c].path_s);
        free(sw->circuits[c].path_n);
        free(sw->circuits[c].path_dn);
        free(sw->circuits[c].path_ddn);
    }
    for (size_t v = 0; v < sw->vehicles_loaded; ++v) rbl_vehicle_def_free(&sw->vehicles[v]);
    for (size_t k = 0; k < sw->base_count && sw->bases; ++k) free(sw->bases[k].n);
    free(sw->bases);
    free(sw->points);
    free(sw);
}

const rbl_sweep_def *rbl_sweep_get_def(const rbl_sweep *sw) { return &sw->def; }
size_t rbl_sweep_case_count(const rbl_sweep *sw) { return sw->case_count; }
uint64_t rbl_sweep_hash(const rbl_sweep *sw) { return sw->hash; }

/* ---- cases: id = ((((circuit M + model) V + vehicle) L + level) Ln + line) P + point ---- */

void rbl_sweep_case_get(const rbl_sweep *sw, size_t id, rbl_sweep_case *c) {
    const rbl_sweep_def *d = &sw->def;
    c->point = id % sw->point_count;
    id /= sw->point_count;
    c->line = id % d->line_count;
    id /= d->line_count;
    c->level = id % d->level_count;
    id /= d->level_count;
    c->vehicle = id % d->vehicle_count;
    id /= d->vehicle_count;
    c->model = id % d->model_count;
    c->circuit = id / d->model_count;
}

double rbl_sweep_case_value(const rbl_sweep *sw, size_t id, size_t axis) {
    rbl_sweep_case c;
    rbl_sweep_case_get(sw, id, &c);
    double x = sw->points[c.point * sw->def.axis_count + axis];
    if (isnan(x)) rbl_vehicle_key_get(&sw->vehicles[c.vehicle], sw->def.axes[axis].key, &x, NULL, NULL);
    return x;
}

/* ---- base lines: k = ((circuit M + model) V + vehicle) L + level ---- */

size_t rbl_sweep_base_count(const rbl_sweep *sw) { return sw->base_count; }

size_t rbl_sweep_case_base(const rbl_sweep *sw, size_t id) {
    rbl_sweep_case c;
    rbl_sweep_case_get(sw, id, &c);
    if (sw->def.lines[c.line] != RBL_LINE_OPTIMISED || sw->def.warm_start_mincurv) return SIZE_MAX;
    const rbl_sweep_def *d = &sw->def;
    return ((c.circuit * d->model_count + c.model) * d->vehicle_count + c.vehicle) * d->level_count + c.level;
}

/* The path every case of (circuit, model, vehicle) runs on: the fixed line or the centreline, at the
 * spec's station step and the vehicle's gravity. */
static rbl_status make_path(const rbl_sweep *sw, size_t circuit, size_t model, size_t vehicle, int fixed_line,
                            rbl_path **out, rbl_error *err) {
    const circuit_data *cd = &sw->circuits[circuit];
    rbl_path_options po = rbl_path_options_default();
    po.step = sw->def.step;
    po.gravity = sw->vehicles[vehicle].gravity;
    size_t n = fixed_line ? cd->path_count : 0;
    /* a file with n' and n'' is rebuilt exactly, as lap --path does (through a spline of n alone the optimised
     * Mugello line ran 0.06 s slower than optimize reported) */
    if (n && cd->path_dn) {
        rbl_status st = rbl_path_create(cd->road[model], NULL, NULL, 0, &po, out, err);
        if (!st) rbl_path_set_hermite(*out, cd->path_s, cd->path_n, cd->path_dn, cd->path_ddn, n);
        return st;
    }
    return rbl_path_create(cd->road[model], n ? cd->path_s : NULL, n ? cd->path_n : NULL, n, &po, out, err);
}

static rbl_optimize_options optimize_options(const rbl_sweep_def *d, rbl_jerk_level level) {
    rbl_optimize_options oo = rbl_optimize_options_default();
    oo.jerk = level;
    oo.max_iterations = d->max_iterations;
    oo.tolerance = d->tolerance;
    oo.knot_spacing = d->knot_spacing;
    oo.margin = d->margin;
    return oo;
}

rbl_status rbl_sweep_base_compute(rbl_sweep *sw, size_t k, rbl_error *err) {
    const rbl_sweep_def *d = &sw->def;
    size_t level = k % d->level_count, rest = k / d->level_count;
    size_t vehicle = rest % d->vehicle_count, model = (rest / d->vehicle_count) % d->model_count;
    size_t circuit = rest / d->vehicle_count / d->model_count;
    rbl_vehicle *veh = rbl_vehicle_create(&sw->vehicles[vehicle]);
    if (!veh) return rbl_error_set(err, RBL_ERR_NOMEM, sw->label, -1, NULL, "out of memory");
    rbl_path *path = NULL;
    rbl_status st = make_path(sw, circuit, model, vehicle, 0, &path, err);
    double *n = NULL;
    if (!st) {
        size_t count = rbl_path_get(path)->count;
        n = malloc(count * sizeof *n);
        if (!n) st = rbl_error_set(err, RBL_ERR_NOMEM, sw->label, -1, NULL, "out of memory");
        rbl_optimize_options oo = optimize_options(d, d->levels[level]);
        rbl_optimize_result r;
        if (!st) st = rbl_optimize(sw->circuits[circuit].road[model], veh, path, NULL, &oo, n, &r, err);
        if (!st) {
            free(sw->bases[k].n);
            sw->bases[k].n = n;
            sw->bases[k].count = count;
            n = NULL;
        }
    }
    free(n);
    rbl_path_destroy(path);
    rbl_vehicle_destroy(veh);
    return st;
}

size_t rbl_sweep_base_station_count(const rbl_sweep *sw, size_t k) {
    const rbl_sweep_def *d = &sw->def;
    size_t rest = k / d->level_count;
    size_t model = (rest / d->vehicle_count) % d->model_count, circuit = rest / d->vehicle_count / d->model_count;
    /* the station count of a path at the spec's step: the same rule as rbl_path_create's */
    rbl_path *path = NULL;
    if (make_path(sw, circuit, model, rest % d->vehicle_count, 0, &path, NULL)) return 0;
    size_t n = rbl_path_get(path)->count;
    rbl_path_destroy(path);
    return n;
}

const double *rbl_sweep_base_line(const rbl_sweep *sw, size_t k) { return k < sw->base_count ? sw->bases[k].n : NULL; }

rbl_status rbl_sweep_base_set(rbl_sweep *sw, size_t k, const double *n, rbl_error *err) {
    size_t count = rbl_sweep_base_station_count(sw, k);
    double *copy = malloc((count ? count : 1) * sizeof *copy);
    if (!copy) return rbl_error_set(err, RBL_ERR_NOMEM, sw->label, -1, NULL, "out of memory");
    memcpy(copy, n, count * sizeof *copy);
    free(sw->bases[k].n);
    sw->bases[k].n = copy;
    sw->bases[k].count = count;
    return RBL_OK;
}

/* ---- one case ---- */

/* A worker keeps the path of its last (circuit, model, vehicle), and a profile workspace on it: consecutive cases
 * usually share the path, and a case on it only swaps its vehicle into the workspace (rbl_profile_set_vehicle;
 * the lap is bitwise a fresh workspace's), so a case allocates no profile. */
struct rbl_sweep_worker {
    const rbl_sweep *sw;
    char lines_dir[RBL_SWEEP_PATH];
    size_t path_key;
    rbl_path *path;
    rbl_profile *prof; /* on path, NULL until the first fixed-line case on it */
};

rbl_sweep_worker *rbl_sweep_worker_create(const rbl_sweep *sw, const char *lines_dir) {
    rbl_sweep_worker *w = calloc(1, sizeof *w);
    if (!w) return NULL;
    w->sw = sw;
    w->path_key = SIZE_MAX;
    if (lines_dir) snprintf(w->lines_dir, sizeof w->lines_dir, "%s", lines_dir);
    return w;
}

void rbl_sweep_worker_destroy(rbl_sweep_worker *w) {
    if (!w) return;
    rbl_profile_destroy(w->prof);
    rbl_path_destroy(w->path);
    free(w);
}

/* Time at distance s along the spine from the lap's station times (linear between stations). */
static double time_at(const rbl_lap *lap, const rbl_path_stations *st, double s) {
    double x = s / st->ds;
    size_t i = (size_t)floor(x);
    if (i >= st->count) return lap->lap_time;
    double f = x - (double)i;
    double t1 = i + 1 < st->count ? lap->t[i + 1] : lap->lap_time;
    return lap->t[i] + f * (t1 - lap->t[i]);
}

/* The lap's numbers into the result: lap time, sectors, speeds, warnings. */
static void fill_result(const rbl_sweep *sw, size_t circuit, const rbl_lap *lap, const rbl_path *path,
                        rbl_sweep_result *res) {
    const rbl_sweep_circuit *ci = &sw->def.circuits[circuit];
    const rbl_path_stations *st = rbl_path_get(path);
    double bounds[RBL_SWEEP_MAX_SECTORS];
    size_t nb = ci->sector_count;
    if (nb) memcpy(bounds, ci->sectors, nb * sizeof *bounds);
    else {
        nb = 2;
        bounds[0] = st->length / 3.0;
        bounds[1] = 2.0 * st->length / 3.0;
    }
    double prev = 0.0;
    for (size_t k = 0; k < nb; ++k) {
        double t = time_at(lap, st, bounds[k]);
        res->sectors[k] = t - prev;
        prev = t;
    }
    res->sectors[nb] = lap->lap_time - prev;
    res->sector_count = nb + 1;
    res->lap_time = lap->lap_time;
    res->v_min = lap->v_min;
    res->v_max = lap->v_max;
    memcpy(res->warnings, lap->warning_count, sizeof res->warnings);
}

static void case_failed(rbl_sweep_result *res, const rbl_error *e) {
    res->status = e->status ? e->status : RBL_ERR_INTERNAL;
    rbl_error_format(e, res->message, sizeof res->message);
    res->lap_time = res->v_min = res->v_max = NAN;
    res->sector_count = 0;
}

/* The re-optimised line of a case into path (created here), from the base line or the minimum-curvature
 * start; res gets the iteration count. */
static rbl_status optimise_case(rbl_sweep_worker *w, const rbl_sweep_case *c, size_t id, const rbl_vehicle *veh,
                                rbl_path **path, rbl_sweep_result *res, rbl_error *err) {
    const rbl_sweep *sw = w->sw;
    rbl_status st = make_path(sw, c->circuit, c->model, c->vehicle, 0, path, err);
    if (st) return st;
    rbl_optimize_options oo = optimize_options(&sw->def, sw->def.levels[c->level]);
    size_t base = rbl_sweep_case_base(sw, id);
    const double *init = NULL;
    if (base != SIZE_MAX) {
        init = sw->bases[base].n;
        if (!init)
            return rbl_error_set(err, RBL_ERR_INTERNAL, sw->label, -1, "the base lines computed first",
                                 "case %zu: base line %zu missing", id, base);
        oo.init = RBL_INIT_GIVEN;
    }
    rbl_optimize_result r;
    st = rbl_optimize(sw->circuits[c->circuit].road[c->model], veh, *path, init, &oo, NULL, &r, err);
    res->iterations = r.iterations;
    if (st) return st;
    /* the lap is run on the line as its file gives it to 'lap --path': the offsets at the stations through the
     * path's spline, so that the row and the written line tell the same lap time */
    const rbl_path_stations *ps = rbl_path_get(*path);
    rbl_path *resampled = NULL;
    rbl_path_options po = rbl_path_options_default();
    po.step = sw->def.step;
    po.gravity = sw->vehicles[c->vehicle].gravity;
    st = rbl_path_create(sw->circuits[c->circuit].road[c->model], ps->s, ps->n, ps->count, &po, &resampled, err);
    rbl_path_destroy(*path);
    *path = resampled;
    return st;
}

/* DIR/case_<id>.csv: s_m, n_m (+ left) with 17 digits, the line exactly as the case ran it (a Level-1 lap moves
 * by milliseconds when n is rounded to 9 digits: its lateral-jerk cap differentiates n three times); and
 * DIR/case_<id>_channels.csv: every channel of the lap. */
static rbl_status write_line(const char *dir, size_t id, const rbl_path *path, const rbl_lap *lap, rbl_error *err) {
    char file[RBL_SWEEP_PATH + 40];
    snprintf(file, sizeof file, "%s/case_%zu.csv", dir, id);
    static const char *const names[2] = {"s_m", "n_m"};
    rbl_csv_writer wr;
    rbl_status st = rbl_csv_writer_open(&wr, file, names, 2, err);
    if (st) return st;
    const rbl_path_stations *ps = rbl_path_get(path);
    for (size_t i = 0; i < ps->count; ++i) {
        double row[2] = {ps->s[i], -ps->n[i]};
        rbl_csv_writer_row(&wr, row, 1);
    }
    st = rbl_csv_writer_commit(&wr, err);
    if (st) return st;
    snprintf(file, sizeof file, "%s/case_%zu_channels.csv", dir, id);
    return rbl_lap_write_channels(lap, path, file, err);
}

rbl_status rbl_sweep_case_run(rbl_sweep_worker *w, size_t id, rbl_sweep_result *res, rbl_error *err) {
    const rbl_sweep *sw = w->sw;
    const rbl_sweep_def *d = &sw->def;
    double t0 = rbl_seconds();
    memset(res, 0, sizeof *res);
    res->id = id;
    rbl_sweep_case c;
    rbl_sweep_case_get(sw, id, &c);
    rbl_vehicle_def vdef;
    rbl_status st = case_vehicle(sw, c.vehicle, c.point, &vdef, err);
    if (st) return st;
    rbl_vehicle *veh = rbl_vehicle_create(&vdef);
    if (!veh) return rbl_error_set(err, RBL_ERR_NOMEM, sw->label, -1, NULL, "out of memory");
    /* the path: the worker's fixed line, or a re-optimised one of this case */
    rbl_path *own = NULL, *path = NULL;
    rbl_error e;
    rbl_error_clear(&e);
    rbl_status cst = RBL_OK;
    if (d->lines[c.line] == RBL_LINE_FIXED) {
        size_t key = (c.circuit * d->model_count + c.model) * d->vehicle_count + c.vehicle;
        if (key != w->path_key) {
            rbl_profile_destroy(w->prof);
            w->prof = NULL;
            rbl_path_destroy(w->path);
            w->path = NULL;
            w->path_key = SIZE_MAX;
            st = make_path(sw, c.circuit, c.model, c.vehicle, 1, &w->path, err);
            if (!st) w->path_key = key;
        }
        path = w->path;
    } else {
        cst = optimise_case(w, &c, id, veh, &own, res, &e);
        path = own;
    }
    /* the lap at the case's Level with the spec's integrator: on the worker's workspace for its fixed line (the
     * case's vehicle swapped in), on a workspace of its own for an optimised line */
    rbl_profile *prof = NULL;
    if (!st && !cst) {
        rbl_profile_options po = rbl_profile_options_default();
        po.jerk = d->levels[c.level];
        po.integrator = d->integrator;
        if (own) {
            prof = rbl_profile_create(path, veh, &po);
        } else {
            if (!w->prof) w->prof = rbl_profile_create(path, veh, &po);
            prof = w->prof;
            if (prof) {
                rbl_profile_set_vehicle(prof, veh);
                rbl_profile_set_options(prof, &po);
            }
        }
        if (!prof) st = rbl_error_set(err, RBL_ERR_NOMEM, sw->label, -1, NULL, "out of memory for a profile");
        if (!st) cst = rbl_profile_run(prof, &e);
    }
    if (!st && !cst) fill_result(sw, c.circuit, rbl_profile_lap(prof), path, res);
    if (!st && cst) case_failed(res, &e);
    /* the optimised line (full precision, for 'lap --path') and its lap's channels */
    if (!st && !cst && own && w->lines_dir[0]) st = write_line(w->lines_dir, id, path, rbl_profile_lap(prof), err);
    if (own) rbl_profile_destroy(prof);
    rbl_path_destroy(own);
    /* (the worker's workspace keeps a pointer to the vehicle until the next case swaps its own in) */
    rbl_vehicle_destroy(veh);
    res->seconds = rbl_seconds() - t0;
    return st;
}

/* ---- rows ---- */

/* The shortest of %.15g and %.17g that reads back to the same double; NaN as an empty cell. */
static void put_number(rbl_text *t, double x) {
    if (isnan(x)) return;
    char buf[40];
    snprintf(buf, sizeof buf, "%.15g", x);
    if (strtod(buf, NULL) != x) snprintf(buf, sizeof buf, "%.17g", x);
    rbl_text_printf(t, "%s", buf);
}

/* Free text in a cell: commas, quotes and line breaks would break the table. */
static void put_text(rbl_text *t, const char *s) {
    for (; *s; ++s) {
        char ch = *s == ',' ? ';' : (*s == '"' || *s == '\n' || *s == '\r') ? ' ' : *s;
        rbl_text_printf(t, "%c", ch);
    }
}

void rbl_sweep_header(const rbl_sweep *sw, rbl_text *t) {
    rbl_text_printf(t, "case,circuit,road_model,vehicle,level,line");
    for (size_t a = 0; a < sw->def.axis_count; ++a) rbl_text_printf(t, ",%s", sw->def.axes[a].key);
    rbl_text_printf(t, ",lap_time_s");
    for (size_t k = 0; k < sw->sector_columns; ++k) rbl_text_printf(t, ",sector_%zu_s", k + 1);
    rbl_text_printf(t, ",v_min_mps,v_max_mps,warnings,warning_detail,iterations,status,run_time_s");
}

void rbl_sweep_row(const rbl_sweep *sw, const rbl_sweep_result *res, rbl_text *t) {
    const rbl_sweep_def *d = &sw->def;
    rbl_sweep_case c;
    rbl_sweep_case_get(sw, res->id, &c);
    rbl_text_printf(t, "%zu,", res->id);
    put_text(t, d->circuits[c.circuit].name);
    rbl_text_printf(t, ",%s,", d->models[c.model] == RBL_ROAD_2D ? "2d" : "3d");
    put_text(t, d->vehicles[c.vehicle].name);
    rbl_text_printf(t, ",%d,%s", (int)d->levels[c.level], d->lines[c.line] == RBL_LINE_OPTIMISED ? "optimised" : "fixed");
    for (size_t a = 0; a < d->axis_count; ++a) {
        rbl_text_printf(t, ",");
        put_number(t, rbl_sweep_case_value(sw, res->id, a));
    }
    rbl_text_printf(t, ",");
    put_number(t, res->lap_time);
    for (size_t k = 0; k < sw->sector_columns; ++k) {
        rbl_text_printf(t, ",");
        if (k < res->sector_count) put_number(t, res->sectors[k]);
    }
    rbl_text_printf(t, ",");
    put_number(t, res->v_min);
    rbl_text_printf(t, ",");
    put_number(t, res->v_max);
    long total = 0;
    for (int w = 0; w < RBL_WARN_COUNT; ++w) total += res->warnings[w];
    rbl_text_printf(t, ",%ld,", total);
    int first = 1;
    for (int w = 0; w < RBL_WARN_COUNT; ++w) {
        if (!res->warnings[w]) continue;
        rbl_text_printf(t, "%s%s=%ld", first ? "" : " ", rbl_warning_name((rbl_warning)w), res->warnings[w]);
        first = 0;
    }
    rbl_text_printf(t, ",%d,", res->iterations);
    if (res->status == RBL_OK) rbl_text_printf(t, "ok");
    else {
        rbl_text_printf(t, "failed: ");
        put_text(t, res->message);
    }
    rbl_text_printf(t, ",%.4f", res->seconds);
}
