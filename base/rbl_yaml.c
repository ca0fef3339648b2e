#define _POSIX_C_SOURCE 200809L
#include "rbl_yaml.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <yaml.h>

/* libcyaml reports an error as several log lines (the message, then a backtrace of keys); collect them. */
typedef struct log_capture {
    char text[400];
} log_capture;

static void capture_log(cyaml_log_t level, void *ctx, const char *fmt, va_list args) {
    log_capture *cap = ctx;
    if (level < CYAML_LOG_ERROR) return;
    char line[256];
    vsnprintf(line, sizeof line, fmt, args);
    for (char *p = line; *p; ++p)
        if (*p == '\n' || *p == '\t') *p = ' ';
    /* trim trailing blanks */
    size_t n = strlen(line);
    while (n && line[n - 1] == ' ') line[--n] = '\0';
    const char *s = line;
    if (strncmp(s, "Load: ", 6) == 0) s += 6;
    if (!*s) return;
    size_t used = strlen(cap->text);
    if (used + 3 < sizeof cap->text)
        snprintf(cap->text + used, sizeof cap->text - used, "%s%s", used ? "; " : "", s);
}

rbl_status rbl_yaml_load(const char *path, const cyaml_schema_value_t *schema, void **out, rbl_error *err) {
    return rbl_yaml_load_as(path, schema, "a vehicle file with the documented keys and types", out, err);
}

rbl_status rbl_yaml_load_as(const char *path, const cyaml_schema_value_t *schema, const char *expected, void **out,
                            rbl_error *err) {
    *out = NULL;
    FILE *f = fopen(path, "rb");
    if (!f) return rbl_error_set(err, RBL_ERR_IO, path, -1, "a readable YAML file", "cannot open: %s", strerror(errno));
    fclose(f);
    log_capture cap = {{0}};
    cyaml_config_t config = {
        .log_fn = capture_log,
        .log_ctx = &cap,
        .mem_fn = cyaml_mem,
        .log_level = CYAML_LOG_ERROR,
        .flags = CYAML_CFG_DEFAULT,
    };
    cyaml_err_t e = cyaml_load_file(path, &config, schema, (cyaml_data_t **)out, NULL);
    if (e == CYAML_OK && !*out)
        return rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "a YAML mapping with the documented keys",
                             "the file is empty");
    if (e != CYAML_OK) {
        *out = NULL;
        return rbl_error_set(err, RBL_ERR_FORMAT, path, -1, expected, "%s%s%s", cyaml_strerror(e), cap.text[0] ? ": " : "", cap.text);
    }
    return RBL_OK;
}

void rbl_yaml_free(const cyaml_schema_value_t *schema, void *data) {
    if (!data) return;
    cyaml_config_t config = {.log_fn = NULL, .mem_fn = cyaml_mem, .log_level = CYAML_LOG_ERROR};
    cyaml_free(&config, schema, data, 0);
}

/* ---- scalars as written (libyaml's event parser): key paths, texts, lines ---- */

/* Walk every scalar value of the file with its key path; visit returns nonzero to stop (then 1 is returned). */
typedef int (*scalar_visit)(const rbl_yaml_scalar *s, void *ctx);

typedef struct walk_level {
    int is_map;   /* a mapping (else a sequence) */
    int want_key; /* mapping: the next scalar is a key */
    long index;   /* sequence: the next entry's index */
    size_t len;   /* length of the key path at this level's start */
} walk_level;

static int walk_scalars(const char *file, scalar_visit visit, void *ctx) {
    FILE *f = fopen(file, "rb");
    if (!f) return 0;
    yaml_parser_t parser;
    if (!yaml_parser_initialize(&parser)) {
        fclose(f);
        return 0;
    }
    yaml_parser_set_input_file(&parser, f);
    enum { MAX_DEPTH = 32 };
    walk_level lv[MAX_DEPTH];
    int depth = 0, stop = 0, done = 0;
    char path[128] = "";
    while (!stop && !done) {
        yaml_event_t ev;
        if (!yaml_parser_parse(&parser, &ev)) break;
        walk_level *top = depth > 0 ? &lv[depth - 1] : NULL;
        switch (ev.type) {
        case YAML_MAPPING_START_EVENT:
        case YAML_SEQUENCE_START_EVENT:
            if (depth < MAX_DEPTH) {
                /* a nested value: the path gets the sequence index of its parent */
                if (top && !top->is_map) {
                    size_t n = strlen(path);
                    snprintf(path + n, sizeof path - n, "[%ld]", top->index++);
                }
                lv[depth].is_map = ev.type == YAML_MAPPING_START_EVENT;
                lv[depth].want_key = 1;
                lv[depth].index = 0;
                lv[depth].len = strlen(path);
                ++depth;
            } else {
                done = 1;
            }
            break;
        case YAML_MAPPING_END_EVENT:
        case YAML_SEQUENCE_END_EVENT:
            if (depth > 0) --depth;
            /* back to the parent's path: drop this value's key (or index) */
            if (depth > 0) {
                walk_level *p = &lv[depth - 1];
                if (p->is_map) {
                    path[p->len] = '\0';
                    p->want_key = 1;
                } else {
                    path[p->len] = '\0';
                }
            } else {
                path[0] = '\0';
            }
            break;
        case YAML_SCALAR_EVENT: {
            const char *text = (const char *)ev.data.scalar.value;
            if (top && top->is_map && top->want_key) {
                /* a key: extend the path */
                path[top->len] = '\0';
                size_t n = strlen(path);
                snprintf(path + n, sizeof path - n, "%s%s", n ? "." : "", text);
                top->want_key = 0;
                break;
            }
            rbl_yaml_scalar s;
            memset(&s, 0, sizeof s);
            if (top && !top->is_map)
                snprintf(s.key, sizeof s.key, "%.127s[%ld]", path, top->index++);
            else
                snprintf(s.key, sizeof s.key, "%.127s", path);
            snprintf(s.text, sizeof s.text, "%s", ev.data.scalar.style == YAML_PLAIN_SCALAR_STYLE ? text : "");
            s.line = (long)ev.start_mark.line + 1;
            stop = visit(&s, ctx);
            if (top && top->is_map) {
                path[top->len] = '\0';
                top->want_key = 1;
            }
            break;
        }
        case YAML_STREAM_END_EVENT: done = 1; break;
        default: break;
        }
        yaml_event_delete(&ev);
    }
    yaml_parser_delete(&parser);
    fclose(f);
    return stop;
}

typedef struct number_search {
    const char *const *text_keys; /* keys whose values are text (NULL-terminated) */
    rbl_yaml_scalar *found;
} number_search;

static int visit_number_with_text(const rbl_yaml_scalar *s, void *ctx) {
    number_search *ns = ctx;
    for (const char *const *k = ns->text_keys; k && *k; ++k)
        if (strcmp(s->key, *k) == 0) return 0;
    const char *t = s->text;
    if (!((*t >= '0' && *t <= '9') || ((*t == '-' || *t == '+' || *t == '.') && t[1] >= '0' && t[1] <= '9')))
        return 0;
    char *end;
    (void)strtod(t, &end);
    while (*end == ' ' || *end == '\t') ++end;
    if (end == t || *end == '\0') return 0;
    *ns->found = *s;
    return 1;
}

int rbl_yaml_find_number_with_text(const char *path, const char *const *text_keys, rbl_yaml_scalar *out) {
    number_search ns = {text_keys, out};
    return walk_scalars(path, visit_number_with_text, &ns);
}

typedef struct key_search {
    const char *key;
    long line;
} key_search;

static int visit_key_line(const rbl_yaml_scalar *s, void *ctx) {
    key_search *k = ctx;
    size_t n = strlen(k->key);
    /* the key itself, or the first entry of a list called key */
    if (strcmp(s->key, k->key) == 0 || (strncmp(s->key, k->key, n) == 0 && s->key[n] == '[')) {
        k->line = s->line;
        return 1;
    }
    return 0;
}

long rbl_yaml_key_line(const char *path, const char *key) {
    key_search k = {key, -1};
    walk_scalars(path, visit_key_line, &k);
    return k.line;
}
