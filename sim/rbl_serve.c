/* The preview session: its state, the atomic change -> lap cycle, and the JSON it answers with. The request
 * parsing and routing are in rbl_serve_api.c. */
#define _POSIX_C_SOURCE 200809L
#include "rbl_serve_session.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_sim.h"
#include "rbl_time.h"
#include "rbl_vehicle_param.h"

void rbl_serve_config_default(rbl_serve_config *cfg) {
    memset(cfg, 0, sizeof *cfg);
    cfg->jerk = RBL_JERK_LONG;
    cfg->step = 1.0;
}

/* ---- lines: knots on a road ---- */

void rbl_line_free(rbl_serve_line *l) {
    free(l->s);
    free(l->n);
    memset(l, 0, sizeof *l);
}

rbl_status rbl_line_alloc(rbl_serve_line *l, size_t count, rbl_error *err) {
    memset(l, 0, sizeof *l);
    if (count == 0) return RBL_OK;
    l->s = malloc(count * sizeof *l->s);
    l->n = malloc(count * sizeof *l->n);
    if (!l->s || !l->n) {
        rbl_line_free(l);
        return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory for the line");
    }
    l->count = count;
    return RBL_OK;
}

/* A path on road for line (NULL or no knots: the centreline), with the session's path options. */
rbl_status rbl_serve_make_path(const rbl_serve *s, size_t road, int geometry, const rbl_serve_line *line,
                               rbl_path **out, rbl_error *err) {
    rbl_path_options po = s->path_options;
    po.geometry = geometry;
    po.gravity = s->def.gravity;
    return rbl_path_create(s->roads[road].road, line ? line->s : NULL, line ? line->n : NULL, line ? line->count : 0,
                           &po, out, err);
}

double rbl_serve_margin(const rbl_serve *s) { return 0.5 * s->def.body_width + s->def.safety_margin; }

/* Keep n (internal sign, > 0 right) inside the edges less the margin at station i of st. */
static double clamp_n(const rbl_path_stations *st, size_t i, double n, double margin) {
    double lo = -(st->w_left[i] - margin), hi = st->w_right[i] - margin;
    if (lo > hi) lo = hi = 0.5 * (lo + hi);
    return n < lo ? lo : (n > hi ? hi : n);
}

/* n of stations `from` at spine fraction f of the lap, linearly between stations, periodic. */
static double n_at_fraction(const rbl_path_stations *from, double f) {
    double x = f * (double)from->count;
    double i0 = floor(x);
    size_t a = (size_t)i0 % from->count, b = (a + 1) % from->count;
    double w = x - i0;
    return (1.0 - w) * from->n[a] + w * from->n[b];
}

rbl_status rbl_serve_map_line(const rbl_serve *s, const rbl_path_stations *from, size_t road, rbl_serve_line *out,
                              rbl_error *err) {
    /* the target road's stations, from its centreline path */
    rbl_path *centre = NULL;
    rbl_status st = rbl_serve_make_path(s, road, s->geometry, NULL, &centre, err);
    if (st) return st;
    const rbl_path_stations *to = rbl_path_get(centre);
    st = rbl_line_alloc(out, to->count, err);
    if (!st) {
        double margin = rbl_serve_margin(s);
        for (size_t i = 0; i < to->count; ++i) {
            out->s[i] = to->s[i];
            double n = n_at_fraction(from, to->s[i] / to->length);
            /* only a point beyond the edges less the margin moves (the line is kept where it fits) */
            out->n[i] = clamp_n(to, i, n, margin);
        }
    }
    rbl_path_destroy(centre);
    return st;
}

/* ---- the change -> lap cycle ---- */

void rbl_change_init(const rbl_serve *s, rbl_change *c) {
    memset(c, 0, sizeof *c);
    c->def = s->def;
    c->road = s->road;
    c->geometry = s->geometry;
    c->jerk = s->profile_options.jerk;
}

void rbl_change_free(rbl_change *c) {
    rbl_line_free(&c->line);
    memset(c, 0, sizeof *c);
}

rbl_status rbl_serve_apply(rbl_serve *s, rbl_change *c, rbl_error *err) {
    double t0 = rbl_seconds();
    /* build the new vehicle, path and workspace beside the current ones */
    rbl_vehicle *veh = s->vehicle;
    if (c->def_changed && !(veh = rbl_vehicle_create(&c->def)))
        return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory for the vehicle");
    int new_path =
        c->line_changed || c->road != s->road || c->geometry != s->geometry || c->def.gravity != s->def.gravity;
    rbl_path *path = s->path;
    rbl_status st = RBL_OK;
    if (new_path) {
        rbl_serve_line *line = c->line_changed ? &c->line : &s->line;
        rbl_path_options po = s->path_options;
        po.geometry = c->geometry;
        po.gravity = c->def.gravity;
        path = NULL;
        st = rbl_path_create(s->roads[c->road].road, line->s, line->n, line->count, &po, &path, err);
    }
    rbl_profile *prof = NULL;
    if (!st) {
        rbl_profile_options po = s->profile_options;
        po.jerk = c->jerk;
        prof = rbl_profile_create(path, veh, &po);
        st = prof ? rbl_profile_run(prof, err)
                  : rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory for the profile workspace");
    }
    if (st) {
        /* rejected: the session stays as it was */
        rbl_profile_destroy(prof);
        if (new_path) rbl_path_destroy(path);
        if (veh != s->vehicle) rbl_vehicle_destroy(veh);
        return st;
    }
    /* accepted: replace, and free what was replaced */
    rbl_profile_destroy(s->profile);
    s->profile = prof;
    if (new_path) {
        rbl_path_destroy(s->path);
        s->path = path;
        s->line_revision += 1;
    }
    if (veh != s->vehicle) {
        rbl_vehicle_destroy(s->vehicle);
        s->vehicle = veh;
    }
    if (c->line_changed) {
        rbl_line_free(&s->line);
        s->line = c->line;
        memset(&c->line, 0, sizeof c->line);
        snprintf(s->line_source, sizeof s->line_source, "%s", c->line_source);
    }
    s->def = c->def;
    if (c->road != s->road || c->geometry != s->geometry) s->track_revision += 1;
    s->road = c->road;
    s->geometry = c->geometry;
    s->profile_options.jerk = c->jerk;
    s->revision += 1;
    s->lap_seconds = rbl_seconds() - t0;
    return RBL_OK;
}

rbl_status rbl_serve_drag(const rbl_serve *s, double s0, double n_left, double width, rbl_change *c, rbl_error *err) {
    const rbl_path_stations *st = rbl_path_get(s->path);
    rbl_status e = rbl_line_alloc(&c->line, st->count, err);
    if (e) return e;
    /* the bump n += delta (1 - (d/width)^2)^3 (C2, with a bounded third derivative) about the nearest station */
    size_t i0 = (size_t)lround(s0 / st->ds) % st->count;
    double margin = rbl_serve_margin(s);
    double target = clamp_n(st, i0, -n_left, margin);
    double delta = target - st->n[i0];
    for (size_t i = 0; i < st->count; ++i) {
        double d = fabs(st->s[i] - st->s[i0]);
        if (st->closed) d = fmin(d, st->length - d);
        double n = st->n[i];
        if (d < width) {
            double q = 1.0 - (d / width) * (d / width);
            n = clamp_n(st, i, n + delta * q * q * q, margin);
        }
        c->line.s[i] = st->s[i];
        c->line.n[i] = n;
    }
    c->line_changed = 1;
    snprintf(c->line_source, sizeof c->line_source, "edited");
    return RBL_OK;
}

/* ---- create / destroy ---- */

static const char *base_name(const char *path) {
    const char *slash = strrchr(path, '/');
    return slash ? slash + 1 : path;
}

/* Copy a name into fixed storage, NUL-terminated. */
static void copy_name(char *dst, size_t size, const char *src) { snprintf(dst, size, "%s", src ? src : ""); }

/* The first road, vehicle and line through the CLI's own loader (the same checks and messages as `lap`). */
static rbl_status load_first(rbl_serve *s, const rbl_serve_config *cfg, rbl_error *err) {
    rbl_sim_inputs in;
    rbl_sim_inputs_default(&in);
    in.road_path = cfg->road_path[0];
    in.vehicle_path = cfg->vehicle_path;
    in.path_path = cfg->path_path;
    in.path.step = cfg->step > 0.0 ? cfg->step : 1.0;
    in.profile.jerk = cfg->jerk;
    in.profile.integrator = RBL_INTEGRATOR_GRID;
    rbl_sim_run run;
    rbl_status st = rbl_sim_load(&in, &run, err);
    if (st) return st;
    s->roads[0].road = run.road;
    s->vehicle = run.vehicle;
    s->path = run.path;
    s->profile = run.profile;
    s->path_options = in.path;
    s->profile_options = in.profile;
    /* the definition again, for the parameters (validated by the loader above) */
    st = rbl_vehicle_def_load(cfg->vehicle_path, &s->file_def, err);
    if (st) return st;
    s->have_file_def = 1;
    s->def = s->file_def;
    /* the line's knots: the path file's own, so the exported line reproduces the same lap */
    if (cfg->path_path) {
        st = rbl_path_read(cfg->path_path, &s->line.s, &s->line.n, &s->line.count, err);
        if (st) return st;
        snprintf(s->line_source, sizeof s->line_source, "file %.80s", base_name(cfg->path_path));
    } else {
        snprintf(s->line_source, sizeof s->line_source, "centreline");
    }
    /* and a copy to reset to */
    st = rbl_line_alloc(&s->initial, s->line.count, err);
    if (st) return st;
    if (s->line.count) {
        memcpy(s->initial.s, s->line.s, s->line.count * sizeof *s->line.s);
        memcpy(s->initial.n, s->line.n, s->line.count * sizeof *s->line.n);
    }
    snprintf(s->initial_source, sizeof s->initial_source, "%s", s->line_source);
    return RBL_OK;
}

/* The other road models: read, and closed like the first (the line is carried over by spine fraction). */
static rbl_status load_roads(rbl_serve *s, const rbl_serve_config *cfg, rbl_error *err) {
    for (size_t k = 0; k < cfg->road_count; ++k) {
        copy_name(s->roads[k].file, sizeof s->roads[k].file, cfg->road_path[k]);
        copy_name(s->roads[k].label, sizeof s->roads[k].label,
                  cfg->road_label[k] ? cfg->road_label[k] : base_name(cfg->road_path[k]));
        if (k == 0) continue;
        rbl_status st = rbl_road_read(cfg->road_path[k], -1, &s->roads[k].road, err);
        if (st) return st;
        s->road_count = k + 1;
        if (rbl_road_closed(s->roads[k].road) != rbl_road_closed(s->roads[0].road))
            return rbl_error_set(err, RBL_ERR_GEOMETRY, cfg->road_path[k], -1,
                                 "road models of one track, all closed or all open", "a %s road beside the %s road %s",
                                 rbl_road_closed(s->roads[k].road) ? "closed" : "open",
                                 rbl_road_closed(s->roads[0].road) ? "closed" : "open", cfg->road_path[0]);
    }
    return RBL_OK;
}

rbl_status rbl_serve_create(const rbl_serve_config *cfg, rbl_serve **out, rbl_error *err) {
    *out = NULL;
    if (cfg->road_count < 1 || cfg->road_count > RBL_SERVE_MAX_ROADS)
        return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "1 to 4 road models", "%zu --road files", cfg->road_count);
    for (int k = 0; k < 2; ++k)
        if (!isfinite(cfg->sectors[k]))
            return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "finite sector boundaries", "sector %d at %g m", k + 1,
                                 cfg->sectors[k]);
    rbl_serve *s = calloc(1, sizeof *s);
    if (!s) return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    rbl_worker_init(&s->worker);
    s->road_count = 1;
    copy_name(s->vehicle_file, sizeof s->vehicle_file, cfg->vehicle_path);
    rbl_status st = load_first(s, cfg, err);
    if (!st) st = load_roads(s, cfg, err);
    if (!st) {
        /* the sector boundaries as fractions of the lap, checked on the first road */
        double L = rbl_road_length(s->roads[0].road);
        double a = cfg->sectors[0], b = cfg->sectors[1];
        if (a <= 0.0 && b <= 0.0) {
            a = L / 3.0;
            b = 2.0 * L / 3.0;
        }
        if (!(a > 0.0 && a < b && b < L))
            st = rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "0 < S1 < S2 < the lap length",
                               "--sectors %g,%g (lap %.1f m)", a, b, L);
        s->sector_fraction[0] = a / L;
        s->sector_fraction[1] = b / L;
    }
    if (!st) {
        /* the first lap */
        double t0 = rbl_seconds();
        st = rbl_profile_run(s->profile, err);
        s->lap_seconds = rbl_seconds() - t0;
    }
    if (st) {
        rbl_serve_destroy(s);
        return st;
    }
    s->geometry = s->path_options.geometry;
    s->revision = 1;
    s->track_revision = 1;
    s->line_revision = 1;
    *out = s;
    return RBL_OK;
}

int rbl_serve_optimizing(rbl_serve *s) {
    pthread_mutex_lock(&s->worker.lock);
    int running = s->worker.state == RBL_WORKER_RUNNING;
    pthread_mutex_unlock(&s->worker.lock);
    return running;
}

void rbl_serve_destroy(rbl_serve *s) {
    if (!s) return;
    rbl_worker_destroy(&s->worker);
    rbl_profile_destroy(s->profile);
    rbl_path_destroy(s->path);
    rbl_vehicle_destroy(s->vehicle);
    for (size_t k = 0; k < RBL_SERVE_MAX_ROADS; ++k)
        rbl_road_destroy(s->roads[k].road);
    if (s->have_file_def) rbl_vehicle_def_free(&s->file_def);
    rbl_line_free(&s->line);
    rbl_line_free(&s->initial);
    free(s);
}

rbl_status rbl_serve_reset_line(const rbl_serve *s, int centre, rbl_change *c, rbl_error *err) {
    c->line_changed = 1;
    if (centre) {
        snprintf(c->line_source, sizeof c->line_source, "centreline");
        return RBL_OK;
    }
    snprintf(c->line_source, sizeof c->line_source, "%s", s->initial_source);
    if (s->road == 0) {
        /* the start line's own knots */
        rbl_status st = rbl_line_alloc(&c->line, s->initial.count, err);
        if (st || !s->initial.count) return st;
        memcpy(c->line.s, s->initial.s, s->initial.count * sizeof *c->line.s);
        memcpy(c->line.n, s->initial.n, s->initial.count * sizeof *c->line.n);
        return RBL_OK;
    }
    /* the start line of the first road, carried over to the current one */
    rbl_path *p = NULL;
    rbl_status st = rbl_serve_make_path(s, 0, s->geometry, &s->initial, &p, err);
    if (!st) st = rbl_serve_map_line(s, rbl_path_get(p), s->road, &c->line, err);
    rbl_path_destroy(p);
    return st;
}

int rbl_serve_optimize_start(rbl_serve *s, rbl_init init, int max_iterations, rbl_error *err) {
    /* the worker's own vehicle and path (the current ones), and the start offsets */
    rbl_vehicle *veh = rbl_vehicle_create(&s->def);
    rbl_path *path = NULL;
    rbl_status st = veh ? rbl_serve_make_path(s, s->road, s->geometry, &s->line, &path, err)
                        : rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory for the vehicle");
    double *init_n = NULL;
    const rbl_path_stations *cur = rbl_path_get(s->path);
    if (!st && init == RBL_INIT_GIVEN) {
        init_n = malloc(cur->count * sizeof *init_n);
        if (init_n)
            memcpy(init_n, cur->n, cur->count * sizeof *init_n);
        else
            st = rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory for the start line");
    }
    if (st) {
        rbl_vehicle_destroy(veh);
        rbl_path_destroy(path);
        return -2;
    }
    rbl_optimize_options oo = rbl_optimize_options_default();
    oo.jerk = s->profile_options.jerk;
    oo.init = init;
    oo.max_iterations = max_iterations;
    int r = rbl_worker_start(&s->worker, s->roads[s->road].road, s->road, veh, path, init_n, &oo);
    if (r == -1) {
        rbl_vehicle_destroy(veh);
        rbl_path_destroy(path);
        free(init_n);
        rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "one optimisation at a time", "the optimiser is already running");
    } else if (r == -2) {
        rbl_error_set(err, RBL_ERR_INTERNAL, NULL, -1, NULL, "could not start the optimiser thread");
    }
    return r;
}

rbl_status rbl_serve_optimize_load(rbl_serve *s, rbl_change *c, rbl_error *err) {
    double *n = NULL;
    size_t count = 0, road = 0;
    rbl_optimize_result res;
    if (rbl_worker_take(&s->worker, &n, &count, &road, &res) != 0)
        return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "a finished optimisation (GET /api/optimize: state done)",
                             "no optimised line to load");
    /* one knot per station of the road it was optimised on */
    rbl_path *centre = NULL;
    rbl_status st = rbl_serve_make_path(s, road, s->geometry, NULL, &centre, err);
    if (!st && rbl_path_get(centre)->count != count)
        st = rbl_error_set(err, RBL_ERR_INTERNAL, NULL, -1, NULL, "the optimised line has %zu stations, the road %zu",
                           count, rbl_path_get(centre)->count);
    if (!st) st = rbl_line_alloc(&c->line, count, err);
    if (!st) {
        const rbl_path_stations *ps = rbl_path_get(centre);
        for (size_t i = 0; i < count; ++i) {
            c->line.s[i] = ps->s[i];
            /* the optimiser keeps its line inside its margin; this only guards the edges themselves */
            c->line.n[i] = clamp_n(ps, i, n[i], 0.0);
        }
        c->road = road;
        c->line_changed = 1;
        snprintf(c->line_source, sizeof c->line_source, "optimised, %d iterations", res.iterations);
    }
    rbl_path_destroy(centre);
    free(n);
    return st;
}
