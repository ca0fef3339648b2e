#define _POSIX_C_SOURCE 200809L
#include "rbl_yaml.h"

#include <errno.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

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
