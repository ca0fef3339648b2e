/* The preview server's API: routing, request bodies (JSON, parsed by Jansson, checked field by field before
 * anything changes) and error answers. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_serve_assets.h"
#include "rbl_serve_lib.h"
#include "rbl_serve_session.h"
#include "rbl_sim.h"
#include "rbl_vehicle_param.h"

/* ---- answers ---- */

static void text_reply(int status, rbl_sbuf *b, const char *content_type, rbl_serve_reply *r) {
    size_t len = 0;
    char *text = rbl_sbuf_take(b, &len);
    memset(r, 0, sizeof *r);
    r->status = text ? status : 500;
    r->body = r->allocated = text;
    r->length = text ? len : 0;
    r->content_type = content_type;
}

static void json_reply(int status, rbl_sbuf *b, rbl_serve_reply *r) { text_reply(status, b, "application/json", r); }

/* {"error": message, "field": field} */
static void error_reply(int status, const char *field, const char *message, rbl_serve_reply *r) {
    rbl_sbuf b;
    rbl_sbuf_init(&b);
    rbl_sbuf_puts(&b, "{\"error\":");
    rbl_sbuf_json_string(&b, message, 1000);
    if (field) {
        rbl_sbuf_puts(&b, ",\"field\":");
        rbl_sbuf_json_string(&b, field, 200);
    }
    rbl_sbuf_printf(&b, ",\"status\":%d}", status);
    json_reply(status, &b, r);
}

void rbl_serve_error_reply(int status, const char *message, rbl_serve_reply *reply) {
    error_reply(status, NULL, message, reply);
}

/* A library error as a 422 (bad value) or 500 (internal) answer. */
static void status_reply(const rbl_error *err, const char *field, rbl_serve_reply *r) {
    char line[1400];
    rbl_error_format(err, line, sizeof line);
    int code = (err->status == RBL_ERR_NOMEM || err->status == RBL_ERR_INTERNAL) ? 500 : 422;
    error_reply(code, field, line, r);
}

/* The lap after a change; the path's channels only when the change moved the path (line_before: the
 * line revision before the change; < 0: always). */
static void lap_reply(rbl_serve *s, long line_before, rbl_serve_reply *r) {
    rbl_sbuf b;
    rbl_sbuf_init(&b);
    rbl_serve_lap_json(s, &b, line_before < 0 || s->line_revision != line_before);
    json_reply(200, &b, r);
}

static void full_lap(rbl_serve *s, rbl_sbuf *b) { rbl_serve_lap_json(s, b, 1); }

/* ---- request bodies ---- */

/* The body as a JSON object, or an error answer (400). NULL body or length 0: an empty object when
 * empty_ok. */
static json_t *parse_object(const char *body, size_t length, int empty_ok, rbl_serve_reply *r) {
    if (length == 0 && empty_ok) return json_object();
    json_error_t je;
    json_t *root = json_loadb(body ? body : "", length, JSON_REJECT_DUPLICATES, &je);
    if (!root) {
        char msg[300];
        snprintf(msg, sizeof msg, "malformed JSON at line %d, column %d: %.160s", je.line, je.column, je.text);
        error_reply(400, NULL, msg, r);
        return NULL;
    }
    if (!json_is_object(root)) {
        json_decref(root);
        error_reply(400, NULL, "expected a JSON object", r);
        return NULL;
    }
    return root;
}

/* Every key of obj is one of allowed (NULL-terminated); else a 400 naming the first other. */
static int check_keys(json_t *obj, const char *const *allowed, const char *where, rbl_serve_reply *r) {
    const char *key;
    json_t *v;
    json_object_foreach(obj, key, v) {
        int ok = 0;
        for (const char *const *a = allowed; *a && !ok; ++a)
            ok = strcmp(*a, key) == 0;
        if (!ok) {
            char msg[400];
            snprintf(msg, sizeof msg, "unknown key '%.120s' in %s", key, where);
            error_reply(400, key, msg, r);
            return -1;
        }
    }
    return 0;
}

/* A number field in [lo, hi]; absent: *out unchanged and 0. */
static int get_number(json_t *obj, const char *key, double lo, double hi, double *out, rbl_serve_reply *r) {
    json_t *v = json_object_get(obj, key);
    if (!v) return 0;
    char msg[300];
    if (!json_is_number(v)) {
        snprintf(msg, sizeof msg, "%s: expected a number", key);
        error_reply(400, key, msg, r);
        return -1;
    }
    double d = json_number_value(v);
    if (!(d >= lo && d <= hi)) {
        snprintf(msg, sizeof msg, "%s = %.17g, expected a number in [%g, %g]", key, d, lo, hi);
        error_reply(422, key, msg, r);
        return -1;
    }
    *out = d;
    return 0;
}

/* A string field that must be one of names[] (NULL-terminated): its index; absent: -1 and *out unchanged. */
static int get_choice(json_t *obj, const char *key, const char *const *names, int *out, rbl_serve_reply *r) {
    json_t *v = json_object_get(obj, key);
    if (!v) return 0;
    if (json_is_string(v))
        for (int k = 0; names[k]; ++k)
            if (strcmp(json_string_value(v), names[k]) == 0) {
                *out = k;
                return 0;
            }
    char msg[300];
    int n = snprintf(msg, sizeof msg, "%s: expected one of", key);
    for (int k = 0; names[k] && n > 0 && (size_t)n < sizeof msg; ++k)
        n += snprintf(msg + n, sizeof msg - (size_t)n, " \"%s\"", names[k]);
    error_reply(json_is_string(v) ? 422 : 400, key, msg, r);
    return -1;
}

/* "params": {name: value} onto c->def, each checked by the vehicle's validator. */
static int parse_params(rbl_serve *s, json_t *params, rbl_change *c, rbl_serve_reply *r) {
    if (!json_is_object(params)) {
        error_reply(400, "params", "params: expected an object of parameter names and numbers", r);
        return -1;
    }
    const char *key;
    json_t *v;
    json_object_foreach(params, key, v) {
        if (!json_is_number(v)) {
            char msg[300];
            snprintf(msg, sizeof msg, "params.%.120s: expected a number", key);
            error_reply(400, key, msg, r);
            return -1;
        }
        rbl_error err;
        rbl_error_clear(&err);
        if (rbl_vehicle_param_set(&c->def, key, json_number_value(v), s->vehicle_file, &err)) {
            status_reply(&err, key, r);
            return -1;
        }
        c->def_changed = 1;
    }
    return 0;
}

/* "drag": {"s": m, "n": m (left +), "width": m}: the line moved about s. */
static int parse_drag(rbl_serve *s, json_t *drag, rbl_change *c, rbl_serve_reply *r) {
    static const char *const keys[] = {"s", "n", "width", NULL};
    if (!json_is_object(drag)) {
        error_reply(400, "drag", "drag: expected an object {\"s\", \"n\", \"width\"}", r);
        return -1;
    }
    if (check_keys(drag, keys, "drag", r)) return -1;
    const rbl_path_stations *st = rbl_path_get(s->path);
    double s0 = NAN, n0 = NAN, width = 60.0;
    if (get_number(drag, "s", 0.0, st->length, &s0, r) || get_number(drag, "n", -100.0, 100.0, &n0, r) ||
        get_number(drag, "width", 5.0, 0.5 * st->length, &width, r))
        return -1;
    if (isnan(s0) || isnan(n0)) {
        error_reply(400, isnan(s0) ? "s" : "n", "drag: s and n are required", r);
        return -1;
    }
    rbl_error err;
    rbl_error_clear(&err);
    if (rbl_serve_drag(s, s0, n0, width, c, &err)) {
        status_reply(&err, "drag", r);
        return -1;
    }
    return 0;
}

/* POST /api/lap: check every field of the change, then apply it at once. */
static void post_lap(rbl_serve *s, const char *body, size_t length, rbl_serve_reply *r) {
    static const char *const keys[] = {"params", "jerk", "road", "geometry", "drag", "line", NULL};
    static const char *const jerks[] = {"none", "long", "full", NULL};
    static const char *const geometries[] = {"paper", "exact", NULL};
    static const char *const lines[] = {"initial", "centre", NULL};
    json_t *root = parse_object(body, length, 0, r);
    if (!root) return;
    rbl_change c;
    rbl_change_init(s, &c);
    int jerk = (int)c.jerk, line = -1, fail = check_keys(root, keys, "the change", r);
    double road = (double)c.road;
    json_t *params = json_object_get(root, "params"), *drag = json_object_get(root, "drag");
    if (!fail && params) fail = parse_params(s, params, &c, r);
    if (!fail) fail = get_choice(root, "jerk", jerks, &jerk, r);
    if (!fail) fail = get_choice(root, "geometry", geometries, &c.geometry, r);
    if (!fail) fail = get_choice(root, "line", lines, &line, r);
    if (!fail) fail = get_number(root, "road", 0, (double)s->road_count - 1, &road, r);
    if (!fail && road != floor(road)) {
        error_reply(422, "road", "road: expected the index of a road model (GET /api/state)", r);
        fail = 1;
    }
    if (!fail && drag && (line >= 0 || (size_t)road != s->road)) {
        error_reply(422, "drag", "drag: not together with a change of line or road", r);
        fail = 1;
    }
    c.jerk = (rbl_jerk_level)jerk;
    c.road = (size_t)road;
    rbl_error err;
    rbl_error_clear(&err);
    if (!fail && drag) fail = parse_drag(s, drag, &c, r);
    /* a new road carries the line over; a reset replaces it */
    if (!fail && line >= 0 && rbl_serve_reset_line(s, line == 1, &c, &err)) {
        status_reply(&err, "line", r);
        fail = 1;
    }
    if (!fail && line < 0 && c.road != s->road) {
        c.line_changed = 1;
        snprintf(c.line_source, sizeof c.line_source, "%.70s%s", s->line_source,
                 strstr(s->line_source, "(carried over)") ? "" : " (carried over)");
        if (rbl_serve_map_line(s, rbl_path_get(s->path), c.road, &c.line, &err)) {
            status_reply(&err, "road", r);
            fail = 1;
        }
    }
    long line_before = s->line_revision;
    if (!fail && rbl_serve_apply(s, &c, &err)) {
        status_reply(&err, NULL, r);
        fail = 1;
    }
    if (!fail) lap_reply(s, line_before, r);
    rbl_change_free(&c);
    json_decref(root);
}

/* POST /api/optimize {"init": "current"|"mincurv"|"centre", "max_iterations": N} */
static void post_optimize(rbl_serve *s, const char *body, size_t length, rbl_serve_reply *r) {
    static const char *const keys[] = {"init", "max_iterations", NULL};
    static const char *const inits[] = {"current", "mincurv", "centre", NULL};
    static const rbl_init init_of[] = {RBL_INIT_GIVEN, RBL_INIT_MINCURV, RBL_INIT_CENTRE};
    json_t *root = parse_object(body, length, 1, r);
    if (!root) return;
    int init = 0;
    double iters = 200;
    int fail = check_keys(root, keys, "the optimiser's options", r);
    if (!fail) fail = get_choice(root, "init", inits, &init, r);
    if (!fail) fail = get_number(root, "max_iterations", 1, 1000, &iters, r);
    json_decref(root);
    if (fail) return;
    rbl_error err;
    rbl_error_clear(&err);
    int started = rbl_serve_optimize_start(s, init_of[init], (int)iters, &err);
    if (started == -1) {
        error_reply(409, NULL, "the optimiser is already running (GET /api/optimize)", r);
        return;
    }
    if (started != 0) {
        status_reply(&err, NULL, r);
        return;
    }
    rbl_sbuf b;
    rbl_sbuf_init(&b);
    rbl_worker_status_json(&s->worker, &b);
    json_reply(202, &b, r);
}

/* POST /api/optimize/load: the finished optimisation's line becomes the current one. */
static void post_optimize_load(rbl_serve *s, const char *body, size_t length, rbl_serve_reply *r) {
    json_t *root = parse_object(body, length, 1, r);
    if (!root) return;
    int fail = json_object_size(root) != 0;
    json_decref(root);
    if (fail) {
        error_reply(400, NULL, "expected an empty body or {}", r);
        return;
    }
    rbl_change c;
    rbl_change_init(s, &c);
    rbl_error err;
    rbl_error_clear(&err);
    rbl_status st = rbl_serve_optimize_load(s, &c, &err);
    if (st == RBL_ERR_USAGE)
        error_reply(409, NULL, "no finished optimisation to load (GET /api/optimize)", r);
    else if (st)
        status_reply(&err, NULL, r);
    else if (rbl_serve_apply(s, &c, &err))
        status_reply(&err, NULL, r);
    else
        lap_reply(s, -1, r);
    rbl_change_free(&c);
}

/* ---- routing ---- */

static void get_answer(rbl_serve *s, void (*write)(rbl_serve *, rbl_sbuf *), const char *type, rbl_serve_reply *r) {
    rbl_sbuf b;
    rbl_sbuf_init(&b);
    write(s, &b);
    text_reply(200, &b, type, r);
}

static void optimize_status(rbl_serve *s, rbl_sbuf *b) { rbl_worker_status_json(&s->worker, b); }

static void not_allowed(const char *allow, rbl_serve_reply *r) {
    error_reply(405, NULL, "method not allowed", r);
    r->allow = allow;
}

/* The embedded files: exact paths only (nothing is looked up on disk). */
static int static_file(const char *url, rbl_serve_reply *r) {
    if (strcmp(url, "/") == 0) url = "/index.html";
    for (size_t k = 0; k < rbl_serve_asset_count; ++k) {
        const rbl_serve_asset *a = &rbl_serve_assets[k];
        if (strcmp(url, a->path) != 0) continue;
        memset(r, 0, sizeof *r);
        r->status = 200;
        r->body = (const char *)a->data;
        r->length = a->size;
        r->content_type = a->content_type;
        r->etag = a->etag;
        return 1;
    }
    return 0;
}

/* GET and HEAD answers of the API (NULL writer: not a GET path). */
static void (*get_writer(const char *url, const char **type))(rbl_serve *, rbl_sbuf *) {
    *type = "application/json";
    if (strcmp(url, "/api/state") == 0) return rbl_serve_state_json;
    if (strcmp(url, "/api/track") == 0) return rbl_serve_track_json;
    if (strcmp(url, "/api/lap") == 0) return full_lap;
    if (strcmp(url, "/api/optimize") == 0) return optimize_status;
    *type = "text/csv";
    if (strcmp(url, "/api/line.csv") == 0) return rbl_serve_line_csv;
    return NULL;
}

/* POST answers of the API (NULL: not a POST path). */
static void (*post_handler(const char *url))(rbl_serve *, const char *, size_t, rbl_serve_reply *) {
    if (strcmp(url, "/api/lap") == 0) return post_lap;
    if (strcmp(url, "/api/optimize") == 0) return post_optimize;
    if (strcmp(url, "/api/optimize/load") == 0) return post_optimize_load;
    return NULL;
}

void rbl_serve_handle(rbl_serve *s, const char *method, const char *url, const char *body, size_t length,
                      rbl_serve_reply *r) {
    memset(r, 0, sizeof *r);
    /* Jansson through the serve plugin (loaded by rbl_http_start; here for callers without a daemon) */
    rbl_error lerr;
    if (rbl_serve_lib_require(&lerr)) {
        error_reply(500, NULL, lerr.what, r);
        return;
    }
    int get = strcmp(method, "GET") == 0 || strcmp(method, "HEAD") == 0;
    int post = strcmp(method, "POST") == 0;
    const char *type = NULL;
    void (*writer)(rbl_serve *, rbl_sbuf *) = get_writer(url, &type);
    void (*handler)(rbl_serve *, const char *, size_t, rbl_serve_reply *) = post_handler(url);
    if (get && writer) {
        get_answer(s, writer, type, r);
    } else if (post && handler) {
        handler(s, body, length, r);
    } else if (writer || handler) {
        not_allowed(writer && handler ? "GET, HEAD, POST" : (writer ? "GET, HEAD" : "POST"), r);
    } else if (strncmp(url, "/api/", 5) != 0 && static_file(url, r)) {
        if (!get) not_allowed("GET, HEAD", r);
    } else {
        error_reply(404, NULL, "not found", r);
    }
}
