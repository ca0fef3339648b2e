/* ribbonlap._core: the CPython extension over libribbonlap's public API (<ribbonlap/ribbonlap.h>).
 *
 * A thin layer: handles for roads, vehicles and lap sessions, one function per call of the facade, a result's channels
 * handed over in place (a Channels object owning the result, whose block of doubles ribbonlap/__init__.py
 * views as numpy arrays without a copy), and the facade's errors raised as the Python class registered by _register_error. Every call that
 * runs a lap, an optimisation or a road fit releases the GIL: roads and vehicles are immutable and the
 * library is reentrant, so threads run laps in parallel. Only the stable C API of CPython is used (no numpy
 * headers): arrays come in through the buffer protocol as contiguous doubles. */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <string.h>

#include <ribbonlap/ribbonlap.h>

static PyObject *error_class = NULL; /* ribbonlap.RibbonlapError, set by _register_error */

/* Raise the facade's error: RibbonlapError(message, status_name, exit_code). */
static PyObject *raise_error(const ribbonlap_error *e) {
    PyObject *cls = error_class ? error_class : PyExc_RuntimeError;
    PyObject *args = Py_BuildValue("(ssi)", e->message, ribbonlap_status_name(e->status), e->exit_code);
    if (args) {
        PyErr_SetObject(cls, args);
        Py_DECREF(args);
    }
    return NULL;
}

/* ---- handles ---- */

typedef struct {
    PyObject_HEAD
    ribbonlap_road *road;
} RoadObject;

typedef struct {
    PyObject_HEAD
    ribbonlap_vehicle *vehicle;
} VehicleObject;

static void road_dealloc(RoadObject *self) {
    ribbonlap_road_destroy(self->road);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

static void vehicle_dealloc(VehicleObject *self) {
    ribbonlap_vehicle_destroy(self->vehicle);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

static PyTypeObject RoadType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "ribbonlap._core.RoadHandle",
    .tp_basicsize = sizeof(RoadObject),
    .tp_dealloc = (destructor)road_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "An immutable ribbon road (libribbonlap's ribbonlap_road).",
};

static PyTypeObject VehicleType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "ribbonlap._core.VehicleHandle",
    .tp_basicsize = sizeof(VehicleObject),
    .tp_dealloc = (destructor)vehicle_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "An immutable compiled vehicle (libribbonlap's ribbonlap_vehicle).",
};

static PyObject *wrap_road(ribbonlap_road *road) {
    RoadObject *o = PyObject_New(RoadObject, &RoadType);
    if (!o) {
        ribbonlap_road_destroy(road);
        return NULL;
    }
    o->road = road;
    return (PyObject *)o;
}

/* ---- arrays in: contiguous doubles through the buffer protocol ---- */

typedef struct {
    Py_buffer view;
    int held;
} dbuf;

/* obj (None allowed when optional) as count doubles into b; -1 with an exception on failure. */
static int get_doubles(PyObject *obj, const char *name, dbuf *b, Py_ssize_t *count) {
    b->held = 0;
    if (obj == Py_None) return 0;
    if (PyObject_GetBuffer(obj, &b->view, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT) < 0) return -1;
    b->held = 1;
    if (!b->view.format || strcmp(b->view.format, "d") != 0 || b->view.ndim != 1) {
        PyErr_Format(PyExc_TypeError, "%s: expected a 1-D array of float64", name);
        return -1;
    }
    Py_ssize_t n = b->view.len / (Py_ssize_t)sizeof(double);
    if (*count >= 0 && n != *count) {
        PyErr_Format(PyExc_ValueError, "%s: %zd values, expected %zd", name, n, *count);
        return -1;
    }
    *count = n;
    return 0;
}

static void release(dbuf *b) {
    if (b->held) PyBuffer_Release(&b->view);
    b->held = 0;
}

static const double *data_of(const dbuf *b) { return b->held ? (const double *)b->view.buf : NULL; }

/* ---- results out ---- */

/* The channels of a result without a copy: an object that owns the ribbonlap_result and exposes its
 * channel-major block of doubles through the buffer protocol (read-only), which numpy views; the result is
 * destroyed when the last view is gone. */
typedef struct {
    PyObject_HEAD
    ribbonlap_result *result;
    const double *data; /* channel_count x station_count doubles, channel k at data + k * station_count */
    Py_ssize_t bytes;
    Py_ssize_t exports; /* live buffer views */
} ChannelsObject;

static int channels_getbuffer(ChannelsObject *self, Py_buffer *view, int flags) {
    if (PyBuffer_FillInfo(view, (PyObject *)self, (void *)self->data, self->bytes, 1, flags) < 0) return -1;
    view->format = (flags & PyBUF_FORMAT) ? "B" : NULL;
    self->exports++;
    return 0;
}

static void channels_releasebuffer(ChannelsObject *self, Py_buffer *view) {
    (void)view;
    self->exports--;
}

static void channels_dealloc(ChannelsObject *self) {
    ribbonlap_result_destroy(self->result);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

static PyBufferProcs channels_buffer = {(getbufferproc)channels_getbuffer, (releasebufferproc)channels_releasebuffer};

static PyTypeObject ChannelsType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "ribbonlap._core.Channels",
    .tp_basicsize = sizeof(ChannelsObject),
    .tp_dealloc = (destructor)channels_dealloc,
    .tp_as_buffer = &channels_buffer,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "The channel block of a lap result (libribbonlap's ribbonlap_result), viewed by numpy.",
};

/* (names, units, channel block, station count, summary JSON, lap time) of a result, which the block owns
 * from here on (the block is a Channels object, or bytes when the library's channels are not one block). */
static PyObject *result_tuple(ribbonlap_result *r) {
    size_t nc = ribbonlap_result_channel_count(r), N = ribbonlap_result_station_count(r);
    PyObject *names = PyTuple_New((Py_ssize_t)nc), *units = PyTuple_New((Py_ssize_t)nc), *block = NULL, *out = NULL;
    /* the channels in one block, as libribbonlap lays them out: viewed in place */
    const double *base = ribbonlap_result_channel(r, 0);
    int contiguous = base != NULL;
    for (size_t k = 0; k < nc && contiguous; ++k) contiguous = ribbonlap_result_channel(r, k) == base + k * N;
    if (contiguous) {
        ChannelsObject *c = PyObject_New(ChannelsObject, &ChannelsType);
        if (c) {
            c->result = NULL;
            c->data = base;
            c->bytes = (Py_ssize_t)(nc * N * sizeof(double));
            c->exports = 0;
        }
        block = (PyObject *)c;
    } else {
        block = PyBytes_FromStringAndSize(NULL, (Py_ssize_t)(nc * N * sizeof(double)));
        for (size_t k = 0; block && k < nc; ++k)
            memcpy(PyBytes_AS_STRING(block) + k * N * sizeof(double), ribbonlap_result_channel(r, k), N * sizeof(double));
    }
    if (names && units && block) {
        for (size_t k = 0; k < nc; ++k) {
            PyTuple_SET_ITEM(names, (Py_ssize_t)k, PyUnicode_FromString(ribbonlap_result_channel_name(r, k)));
            PyTuple_SET_ITEM(units, (Py_ssize_t)k, PyUnicode_FromString(ribbonlap_result_channel_unit(r, k)));
        }
        out = Py_BuildValue("(OOOnsd)", names, units, block, (Py_ssize_t)N, ribbonlap_result_summary_json(r),
                            ribbonlap_result_lap_time(r));
    }
    /* the result now belongs to the block (or, copied, is freed here) */
    if (block && contiguous) ((ChannelsObject *)block)->result = r;
    else ribbonlap_result_destroy(r);
    Py_XDECREF(names);
    Py_XDECREF(units);
    Py_XDECREF(block);
    return out;
}

/* ---- roads ---- */

static PyObject *road_read(PyObject *mod, PyObject *args) {
    (void)mod;
    const char *file;
    if (!PyArg_ParseTuple(args, "s", &file)) return NULL;
    ribbonlap_road *road = NULL;
    ribbonlap_error e;
    ribbonlap_status st;
    Py_BEGIN_ALLOW_THREADS /* the lap, fit or check runs without the GIL */
        st = ribbonlap_road_read(file, &road, &e);
    Py_END_ALLOW_THREADS
    if (st) return raise_error(&e);
    return wrap_road(road);
}

static PyObject *road_build(PyObject *mod, PyObject *args, PyObject *kw) {
    (void)mod;
    static char *keys[] = {"files", "flat", "open", "step", "width", "dem", "origin", "layer", "left_feature",
                           "right_feature", "allow_crossing", NULL};
    PyObject *files, *origin = Py_None;
    ribbonlap_road_build_options o = ribbonlap_road_build_options_default();
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O|ppddzOzzzp", keys, &files, &o.flat, &o.open, &o.step, &o.width,
                                     &o.dem, &origin, &o.layer, &o.feature[0], &o.feature[1], &o.allow_crossing))
        return NULL;
    if (origin != Py_None) {
        if (!PyArg_ParseTuple(origin, "dd", &o.origin_lat, &o.origin_lon)) return NULL;
        o.has_origin = 1;
    }
    PyObject *seq = PySequence_Fast(files, "files: expected a sequence of one or two file names");
    if (!seq) return NULL;
    Py_ssize_t n = PySequence_Fast_GET_SIZE(seq);
    const char *names[2] = {NULL, NULL};
    if (n < 1 || n > 2) {
        Py_DECREF(seq);
        return PyErr_Format(PyExc_ValueError, "files: %zd given, expected one or two", n);
    }
    for (Py_ssize_t k = 0; k < n; ++k) {
        names[k] = PyUnicode_AsUTF8(PySequence_Fast_GET_ITEM(seq, k));
        if (!names[k]) {
            Py_DECREF(seq);
            return NULL;
        }
    }
    ribbonlap_road *road = NULL;
    ribbonlap_error e;
    ribbonlap_status st;
    Py_BEGIN_ALLOW_THREADS /* the lap, fit or check runs without the GIL */
        st = ribbonlap_road_build(names, (size_t)n, &o, &road, &e);
    Py_END_ALLOW_THREADS
    Py_DECREF(seq);
    if (st) return raise_error(&e);
    return wrap_road(road);
}

static PyObject *road_write(PyObject *mod, PyObject *args) {
    (void)mod;
    RoadObject *r;
    const char *file;
    if (!PyArg_ParseTuple(args, "O!s", &RoadType, &r, &file)) return NULL;
    ribbonlap_error e;
    if (ribbonlap_road_write(r->road, file, &e)) return raise_error(&e);
    Py_RETURN_NONE;
}

static PyObject *road_info(PyObject *mod, PyObject *args) {
    (void)mod;
    RoadObject *r;
    if (!PyArg_ParseTuple(args, "O!", &RoadType, &r)) return NULL;
    return Py_BuildValue("(din)", ribbonlap_road_length(r->road), ribbonlap_road_closed(r->road),
                         (Py_ssize_t)ribbonlap_road_node_count(r->road));
}

/* (s, x, y, z, theta, mu, phi, w_left, w_right) as one bytes block of 9 x count doubles. */
static PyObject *road_eval(PyObject *mod, PyObject *args) {
    (void)mod;
    RoadObject *r;
    PyObject *s_obj;
    if (!PyArg_ParseTuple(args, "O!O", &RoadType, &r, &s_obj)) return NULL;
    dbuf s;
    Py_ssize_t n = -1;
    if (get_doubles(s_obj, "s", &s, &n) < 0) {
        release(&s);
        return NULL;
    }
    ribbonlap_road_sample *p = PyMem_Malloc((size_t)(n ? n : 1) * sizeof *p);
    PyObject *out = p ? PyBytes_FromStringAndSize(NULL, (Py_ssize_t)(9 * (size_t)n * sizeof(double))) : NULL;
    if (out) {
        ribbonlap_road_eval(r->road, data_of(&s), (size_t)n, p);
        double *d = (double *)PyBytes_AS_STRING(out);
        for (Py_ssize_t i = 0; i < n; ++i) {
            const double v[9] = {p[i].s, p[i].x, p[i].y, p[i].z, p[i].theta, p[i].mu, p[i].phi, p[i].w_left, p[i].w_right};
            for (int k = 0; k < 9; ++k) d[k * n + i] = v[k];
        }
    } else if (!p) {
        PyErr_NoMemory();
    }
    PyMem_Free(p);
    release(&s);
    return out;
}

/* ---- vehicles ---- */

static PyObject *vehicle_load(PyObject *mod, PyObject *args) {
    (void)mod;
    const char *file;
    PyObject *set_obj;
    if (!PyArg_ParseTuple(args, "sO", &file, &set_obj)) return NULL;
    PyObject *seq = PySequence_Fast(set_obj, "set: expected a sequence of 'key=value' strings");
    if (!seq) return NULL;
    Py_ssize_t n = PySequence_Fast_GET_SIZE(seq);
    const char **set = PyMem_Malloc((size_t)(n ? n : 1) * sizeof *set);
    if (!set) {
        Py_DECREF(seq);
        return PyErr_NoMemory();
    }
    for (Py_ssize_t k = 0; k < n; ++k) {
        set[k] = PyUnicode_AsUTF8(PySequence_Fast_GET_ITEM(seq, k));
        if (!set[k]) {
            PyMem_Free(set);
            Py_DECREF(seq);
            return NULL;
        }
    }
    ribbonlap_vehicle *v = NULL;
    ribbonlap_error e;
    ribbonlap_status st = ribbonlap_vehicle_load(file, set, (size_t)n, &v, &e);
    PyMem_Free(set);
    Py_DECREF(seq);
    if (st) return raise_error(&e);
    VehicleObject *o = PyObject_New(VehicleObject, &VehicleType);
    if (!o) {
        ribbonlap_vehicle_destroy(v);
        return NULL;
    }
    o->vehicle = v;
    return (PyObject *)o;
}

static PyObject *envelope(PyObject *mod, PyObject *args) {
    (void)mod;
    VehicleObject *v;
    double speed, g, ay;
    if (!PyArg_ParseTuple(args, "O!ddd", &VehicleType, &v, &speed, &g, &ay)) return NULL;
    ribbonlap_envelope_point p;
    ribbonlap_envelope_query(v->vehicle, speed, g, ay, &p);
    return Py_BuildValue("{s:d,s:d,s:s,s:s,s:O,s:i,s:d,s:d,s:d}", "ax_max", p.ax_max, "ax_min", p.ax_min, "limit_max",
                         p.limit_max, "limit_min", p.limit_min, "feasible", p.feasible ? Py_True : Py_False, "gear",
                         p.gear, "engine_rpm", p.engine_rpm, "n_front", p.n_front, "n_rear", p.n_rear);
}

/* ---- laps ---- */

/* The lap options from keywords (jerk, integrator, step, v_start, cog_terms, exact_geometry, no_wdot,
 * omega_rate_nodes, off_road_warn); -1 with an exception on a bad one. */
static int lap_options(PyObject *kw, ribbonlap_lap_options *o) {
    *o = ribbonlap_lap_options_default();
    if (!kw) return 0;
    PyObject *key, *value;
    Py_ssize_t pos = 0;
    while (PyDict_Next(kw, &pos, &key, &value)) {
        const char *k = PyUnicode_AsUTF8(key);
        if (!k) return -1;
        int *flag = !strcmp(k, "cog_terms")          ? &o->cog_terms
                    : !strcmp(k, "exact_geometry")   ? &o->exact_geometry
                    : !strcmp(k, "no_wdot")          ? &o->no_wdot
                    : !strcmp(k, "omega_rate_nodes") ? &o->omega_rate_nodes
                    : !strcmp(k, "off_road_warn")    ? &o->off_road_warn
                                                     : NULL;
        if (flag) {
            int t = PyObject_IsTrue(value);
            if (t < 0) return -1;
            *flag = t;
        } else if (!strcmp(k, "jerk") || !strcmp(k, "integrator")) {
            long x = PyLong_AsLong(value);
            if (x == -1 && PyErr_Occurred()) return -1;
            if (!strcmp(k, "jerk")) o->jerk = (ribbonlap_jerk)x;
            else o->integrator = (ribbonlap_integrator)x;
        } else if (!strcmp(k, "step") || !strcmp(k, "v_start")) {
            double x = PyFloat_AsDouble(value);
            if (x == -1.0 && PyErr_Occurred()) return -1;
            if (!strcmp(k, "step")) o->step = x;
            else o->v_start = x;
        } else {
            PyErr_Format(PyExc_TypeError, "unexpected lap option '%s'", k);
            return -1;
        }
    }
    return 0;
}

/* The path (s, n, dn, ddn; s None: the centreline) from four objects into bufs and *p. */
static int get_path(PyObject *const obj[4], dbuf b[4], ribbonlap_path *p) {
    static const char *const names[4] = {"s", "n", "dn", "ddn"};
    Py_ssize_t n = -1;
    memset(p, 0, sizeof *p);
    for (int k = 0; k < 4; ++k) b[k].held = 0;
    if (obj[0] == Py_None) return 0;
    for (int k = 0; k < 4; ++k)
        if (get_doubles(obj[k], names[k], &b[k], &n) < 0) return -1;
    if (!b[1].held) {
        PyErr_SetString(PyExc_ValueError, "n: required with s");
        return -1;
    }
    p->s = data_of(&b[0]);
    p->n = data_of(&b[1]);
    p->dn = data_of(&b[2]);
    p->ddn = data_of(&b[3]);
    p->count = (size_t)n;
    return 0;
}

/* The arguments of a call on a fixed path (lap, check): the road and vehicle handles, the path's four columns
 * (s, n, n', n''; None for the centreline) and the lap options. 0, or -1 with a Python exception set; b is
 * initialised first, so the caller releases it either way. */
static int path_call_args(PyObject *args, PyObject *kw, RoadObject **r, VehicleObject **v, ribbonlap_lap_options *o,
                          dbuf b[4], ribbonlap_path *path) {
    PyObject *obj[4];
    for (int k = 0; k < 4; ++k) b[k].held = 0;
    if (!PyArg_ParseTuple(args, "O!O!OOOO", &RoadType, r, &VehicleType, v, &obj[0], &obj[1], &obj[2], &obj[3]))
        return -1;
    if (lap_options(kw, o) != 0) return -1;
    return get_path(obj, b, path);
}

static PyObject *lap(PyObject *mod, PyObject *args, PyObject *kw) {
    (void)mod;
    RoadObject *r;
    VehicleObject *v;
    ribbonlap_lap_options o;
    dbuf b[4];
    ribbonlap_path path;
    PyObject *out = NULL;
    if (path_call_args(args, kw, &r, &v, &o, b, &path) == 0) {
        ribbonlap_result *res = NULL;
        ribbonlap_error e;
        ribbonlap_status st;
        Py_BEGIN_ALLOW_THREADS /* the lap, fit or check runs without the GIL */
            st = ribbonlap_lap(r->road, v->vehicle, path.count ? &path : NULL, &o, &res, &e);
        Py_END_ALLOW_THREADS
        out = st ? raise_error(&e) : result_tuple(res);
    }
    for (int k = 0; k < 4; ++k) release(&b[k]);
    return out;
}

/* ---- sessions: one lap workspace reused by many laps ---- */

/* A ribbonlap_session with references to the road and vehicle handles it borrows (so that they outlive it),
 * and a flag that keeps it to one lap at a time: the lap runs without the GIL, and a second thread calling the
 * same session meanwhile gets an exception instead of sharing the workspace. */
typedef struct {
    PyObject_HEAD
    ribbonlap_session *session;
    PyObject *road;    /* RoadObject, owned reference */
    PyObject *vehicle; /* VehicleObject, owned reference */
    int busy;          /* a lap is running (read and set under the GIL) */
} SessionObject;

static void session_dealloc(SessionObject *self) {
    ribbonlap_session_destroy(self->session);
    Py_XDECREF(self->road);
    Py_XDECREF(self->vehicle);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

static PyObject *session_new(PyTypeObject *type, PyObject *args, PyObject *kw) {
    RoadObject *r;
    VehicleObject *v;
    if (!PyArg_ParseTuple(args, "O!O!", &RoadType, &r, &VehicleType, &v)) return NULL;
    ribbonlap_lap_options o;
    if (lap_options(kw, &o) < 0) return NULL;
    ribbonlap_session *ses = NULL;
    ribbonlap_error e;
    if (ribbonlap_session_create(r->road, v->vehicle, &o, &ses, &e)) return raise_error(&e);
    SessionObject *self = (SessionObject *)type->tp_alloc(type, 0);
    if (!self) {
        ribbonlap_session_destroy(ses);
        return NULL;
    }
    self->session = ses;
    Py_INCREF(r);
    Py_INCREF(v);
    self->road = (PyObject *)r;
    self->vehicle = (PyObject *)v;
    self->busy = 0;
    return (PyObject *)self;
}

static PyObject *session_lap(SessionObject *self, PyObject *args) {
    PyObject *obj[4];
    if (!PyArg_ParseTuple(args, "OOOO", &obj[0], &obj[1], &obj[2], &obj[3])) return NULL;
    if (self->busy)
        return PyErr_Format(PyExc_RuntimeError, "a ribbonlap Session runs one lap at a time: give each thread its own");
    dbuf b[4];
    ribbonlap_path path;
    PyObject *out = NULL;
    if (get_path(obj, b, &path) == 0) {
        ribbonlap_result *res = NULL;
        ribbonlap_error e;
        ribbonlap_status st;
        self->busy = 1;
        Py_BEGIN_ALLOW_THREADS /* the lap runs without the GIL */
            st = ribbonlap_session_lap(self->session, path.count ? &path : NULL, &res, &e);
        Py_END_ALLOW_THREADS
        self->busy = 0;
        out = st ? raise_error(&e) : result_tuple(res);
    }
    for (int k = 0; k < 4; ++k) release(&b[k]);
    return out;
}

static PyMethodDef session_methods[] = {
    {"lap", (PyCFunction)session_lap, METH_VARARGS, "lap(s, n, dn, ddn) -> result tuple"},
    {NULL, NULL, 0, NULL},
};

static PyTypeObject SessionType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "ribbonlap._core.SessionHandle",
    .tp_basicsize = sizeof(SessionObject),
    .tp_dealloc = (destructor)session_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_new = session_new,
    .tp_methods = session_methods,
    .tp_doc = "SessionHandle(road, vehicle, **lap options): libribbonlap's ribbonlap_session, one lap at a time.",
};

static PyObject *check(PyObject *mod, PyObject *args, PyObject *kw) {
    (void)mod;
    RoadObject *r;
    VehicleObject *v;
    ribbonlap_lap_options o;
    dbuf b[4];
    ribbonlap_path path;
    PyObject *out = NULL;
    if (path_call_args(args, kw, &r, &v, &o, b, &path) == 0) {
        ribbonlap_check_report rep;
        ribbonlap_error e;
        ribbonlap_status st;
        Py_BEGIN_ALLOW_THREADS /* the lap, fit or check runs without the GIL */
            st = ribbonlap_check(r->road, v->vehicle, path.count ? &path : NULL, &o, &rep, &e);
        Py_END_ALLOW_THREADS
        if (st) out = raise_error(&e);
        else out = Py_BuildValue("{s:n,s:d,s:d,s:n,s:d,s:d,s:s}", "stations", (Py_ssize_t)rep.stations,
                                 "min_clearance_m", rep.min_clearance, "s_min_clearance_m", rep.s_min_clearance,
                                 "boundary_violations", (Py_ssize_t)rep.interval_count, "first_s_start_m",
                                 rep.first_s_start, "first_s_end_m", rep.first_s_end, "first_side",
                                 rep.interval_count ? (rep.first_side > 0 ? "left" : "right") : "");
    }
    for (int k = 0; k < 4; ++k) release(&b[k]);
    return out;
}

static PyObject *optimize(PyObject *mod, PyObject *args, PyObject *kw) {
    (void)mod;
    static char *keys[] = {"road", "vehicle", "init_s", "init_n", "jerk", "margin", "knot_spacing", "max_iterations",
                           "tolerance", "step", "adaptive_knots", "coarse_stages", "init", "multi_start", NULL};
    RoadObject *r;
    VehicleObject *v;
    PyObject *obj[4] = {Py_None, Py_None, Py_None, Py_None};
    ribbonlap_optimize_options o = ribbonlap_optimize_options_default();
    int jerk = (int)o.jerk, init = (int)o.init;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O!O!|OOiddiddpiip", keys, &RoadType, &r, &VehicleType, &v, &obj[0],
                                     &obj[1], &jerk, &o.margin, &o.knot_spacing, &o.max_iterations, &o.tolerance,
                                     &o.step, &o.adaptive_knots, &o.coarse_to_fine, &init, &o.multi_start))
        return NULL;
    o.jerk = (ribbonlap_jerk)jerk;
    o.init = (ribbonlap_init)init;
    dbuf b[4];
    ribbonlap_path path;
    PyObject *out = NULL;
    if (get_path(obj, b, &path) == 0) {
        ribbonlap_result *res = NULL;
        ribbonlap_error e;
        ribbonlap_status st;
        Py_BEGIN_ALLOW_THREADS /* the lap, fit or check runs without the GIL */
            st = ribbonlap_optimize(r->road, v->vehicle, &o, path.count ? &path : NULL, &res, &e);
        Py_END_ALLOW_THREADS
        out = st ? raise_error(&e) : result_tuple(res);
    }
    for (int k = 0; k < 4; ++k) release(&b[k]);
    return out;
}

static PyObject *crosscheck(PyObject *mod, PyObject *args, PyObject *kw) {
    (void)mod;
    RoadObject *r;
    VehicleObject *v;
    PyObject *obj[3];
    if (!PyArg_ParseTuple(args, "O!O!OOO", &RoadType, &r, &VehicleType, &v, &obj[0], &obj[1], &obj[2])) return NULL;
    ribbonlap_lap_options o;
    dbuf b[3] = {{.held = 0}, {.held = 0}, {.held = 0}};
    Py_ssize_t n = -1;
    PyObject *out = NULL;
    if (lap_options(kw, &o) == 0 && get_doubles(obj[0], "s", &b[0], &n) == 0 && get_doubles(obj[1], "n", &b[1], &n) == 0 &&
        get_doubles(obj[2], "v", &b[2], &n) == 0) {
        ribbonlap_ocp ocp = {data_of(&b[0]), data_of(&b[1]), data_of(&b[2]), (size_t)(n > 0 ? n : 0)};
        ribbonlap_result *res = NULL;
        ribbonlap_error e;
        ribbonlap_status st;
        Py_BEGIN_ALLOW_THREADS /* the lap, fit or check runs without the GIL */
            st = ribbonlap_crosscheck(r->road, v->vehicle, &ocp, &o, &res, &e);
        Py_END_ALLOW_THREADS
        out = st ? raise_error(&e) : result_tuple(res);
    }
    for (int k = 0; k < 3; ++k) release(&b[k]);
    return out;
}

/* ---- the module ---- */

static PyObject *register_error(PyObject *mod, PyObject *cls) {
    (void)mod;
    Py_XDECREF(error_class);
    Py_INCREF(cls);
    error_class = cls;
    Py_RETURN_NONE;
}

static PyObject *version(PyObject *mod, PyObject *unused) {
    (void)mod;
    (void)unused;
    return PyUnicode_FromString(rbl_version());
}

static PyMethodDef methods[] = {
    {"road_read", road_read, METH_VARARGS, "road_read(file) -> RoadHandle"},
    {"road_build", (PyCFunction)(void (*)(void))road_build, METH_VARARGS | METH_KEYWORDS,
     "road_build(files, **options) -> RoadHandle"},
    {"road_write", road_write, METH_VARARGS, "road_write(road, file)"},
    {"road_info", road_info, METH_VARARGS, "road_info(road) -> (length, closed, node_count)"},
    {"road_eval", road_eval, METH_VARARGS, "road_eval(road, s) -> bytes of 9 x len(s) doubles"},
    {"vehicle_load", vehicle_load, METH_VARARGS, "vehicle_load(file, set) -> VehicleHandle"},
    {"envelope", envelope, METH_VARARGS, "envelope(vehicle, v, g_tilde, ay_tilde) -> dict"},
    {"lap", (PyCFunction)(void (*)(void))lap, METH_VARARGS | METH_KEYWORDS,
     "lap(road, vehicle, s, n, dn, ddn, **options) -> result tuple"},
    {"check", (PyCFunction)(void (*)(void))check, METH_VARARGS | METH_KEYWORDS,
     "check(road, vehicle, s, n, dn, ddn, **options) -> dict"},
    {"optimize", (PyCFunction)(void (*)(void))optimize, METH_VARARGS | METH_KEYWORDS,
     "optimize(road, vehicle, init_s, init_n, **options) -> result tuple"},
    {"crosscheck", (PyCFunction)(void (*)(void))crosscheck, METH_VARARGS | METH_KEYWORDS,
     "crosscheck(road, vehicle, s, n, v, **options) -> result tuple"},
    {"_register_error", register_error, METH_O, "the exception class raised for the library's errors"},
    {"version", version, METH_NOARGS, "the version of the loaded libribbonlap"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "ribbonlap._core",
                                    "CPython extension over libribbonlap's public C API.", -1, methods,
                                    NULL, NULL, NULL, NULL};

PyMODINIT_FUNC PyInit__core(void) {
    if (PyType_Ready(&RoadType) < 0 || PyType_Ready(&VehicleType) < 0 || PyType_Ready(&ChannelsType) < 0 ||
        PyType_Ready(&SessionType) < 0)
        return NULL;
    PyObject *m = PyModule_Create(&module);
    if (!m) return NULL;
    Py_INCREF(&RoadType);
    Py_INCREF(&VehicleType);
    PyModule_AddObject(m, "RoadHandle", (PyObject *)&RoadType);
    PyModule_AddObject(m, "VehicleHandle", (PyObject *)&VehicleType);
    Py_INCREF(&SessionType);
    PyModule_AddObject(m, "SessionHandle", (PyObject *)&SessionType);
    PyModule_AddStringConstant(m, "HEADER_VERSION", RBL_VERSION_STRING);
    return m;
}
