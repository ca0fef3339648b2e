#include "rbl_json.h"

#include "rbl_provenance.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_csv.h"

void rbl_text_init(rbl_text *t) { memset(t, 0, sizeof *t); }

void rbl_text_free(rbl_text *t) {
    free(t->data);
    memset(t, 0, sizeof *t);
}

static int reserve(rbl_text *t, size_t extra) {
    if (t->failed) return -1;
    if (t->length + extra + 1 <= t->capacity) return 0;
    size_t cap = t->capacity ? t->capacity : 256;
    while (cap < t->length + extra + 1) cap *= 2;
    char *d = realloc(t->data, cap);
    if (!d) {
        t->failed = 1;
        return -1;
    }
    t->data = d;
    t->capacity = cap;
    return 0;
}

void rbl_text_printf(rbl_text *t, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    va_list ap2;
    va_copy(ap2, ap);
    int n = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    if (n < 0 || reserve(t, (size_t)n) != 0) {
        va_end(ap2);
        return;
    }
    vsnprintf(t->data + t->length, t->capacity - t->length, fmt, ap2);
    va_end(ap2);
    t->length += (size_t)n;
}

static void put_key(rbl_text *t, const char *key) {
    rbl_text_printf(t, "%s\n  \"%s\": ", t->need_comma ? "," : "", key);
    t->need_comma = 1;
}

void rbl_json_begin(rbl_text *t) {
    rbl_text_printf(t, "{");
    t->need_comma = 0;
}

void rbl_json_end(rbl_text *t) {
    rbl_text_printf(t, "\n}\n");
    t->need_comma = 1;
}

static void put_number(rbl_text *t, double v) {
    if (isfinite(v))
        rbl_text_printf(t, "%.10g", v);
    else
        rbl_text_printf(t, "null");
}

void rbl_json_number(rbl_text *t, const char *key, double value) {
    put_key(t, key);
    put_number(t, value);
}

void rbl_json_int(rbl_text *t, const char *key, long value) {
    put_key(t, key);
    rbl_text_printf(t, "%ld", value);
}

void rbl_json_string(rbl_text *t, const char *key, const char *value) {
    put_key(t, key);
    rbl_text_printf(t, "\"");
    for (const char *p = value; *p; ++p) {
        unsigned char c = (unsigned char)*p;
        if (c == '"' || c == '\\')
            rbl_text_printf(t, "\\%c", c);
        else if (c < 0x20)
            rbl_text_printf(t, "\\u%04x", c);
        else
            rbl_text_printf(t, "%c", c);
    }
    rbl_text_printf(t, "\"");
}

void rbl_json_bool(rbl_text *t, const char *key, int value) {
    put_key(t, key);
    rbl_text_printf(t, value ? "true" : "false");
}

void rbl_json_raw(rbl_text *t, const char *key, const char *json) {
    put_key(t, key);
    rbl_text_printf(t, "%s", json);
}

void rbl_json_numbers(rbl_text *t, const char *key, const double *values, size_t count) {
    put_key(t, key);
    rbl_text_printf(t, "[");
    for (size_t i = 0; i < count; ++i) {
        if (i) rbl_text_printf(t, ", ");
        put_number(t, values[i]);
    }
    rbl_text_printf(t, "]");
}

rbl_status rbl_text_write(const rbl_text *t, const char *path, rbl_error *err) {
    if (t->failed) return rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory building output");
    /* a JSON object gets the provenance (rbl_provenance.h) as its first member */
    const char *prov = rbl_provenance_json();
    if (prov && t->data && t->data[0] == '{') {
        const char *rest = t->data + 1;
        while (*rest == ' ' || *rest == '\n') ++rest;
        rbl_text o;
        rbl_text_init(&o);
        rbl_text_printf(&o, "{\n  \"provenance\": %s%s%s", prov, *rest == '}' ? "\n" : ",\n  ", rest);
        rbl_status st = o.failed ? rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory building output")
                                 : rbl_write_file_atomic(path, o.data, o.length, err);
        rbl_text_free(&o);
        return st;
    }
    return rbl_write_file_atomic(path, t->data ? t->data : "", t->length, err);
}
