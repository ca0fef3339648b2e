/* A growable text buffer with helpers for writing JSON summaries and reports (numbers printed with
 * enough digits to round-trip, strings escaped, NaN written as null). */
#ifndef RBL_JSON_H
#define RBL_JSON_H

#include <stddef.h>

#include "rbl_status.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct rbl_text {
    char *data;      /* NUL-terminated, owned */
    size_t length;
    size_t capacity;
    int failed;      /* set when an allocation failed; further appends are ignored */
    int need_comma;  /* JSON helper state: a value was written at this nesting level */
} rbl_text;

void rbl_text_init(rbl_text *t);
void rbl_text_free(rbl_text *t);
void rbl_text_printf(rbl_text *t, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* JSON object helpers: rbl_json_begin writes "{", rbl_json_end "}"; keys get commas as needed. */
void rbl_json_begin(rbl_text *t);
void rbl_json_end(rbl_text *t);
void rbl_json_number(rbl_text *t, const char *key, double value);
void rbl_json_int(rbl_text *t, const char *key, long value);
void rbl_json_string(rbl_text *t, const char *key, const char *value);
void rbl_json_bool(rbl_text *t, const char *key, int value);
/* Raw JSON value (already formatted: an array or nested object) under key. */
void rbl_json_raw(rbl_text *t, const char *key, const char *json);
/* An array of numbers under key. */
void rbl_json_numbers(rbl_text *t, const char *key, const double *values, size_t count);

/* Write the buffer atomically to path. */
rbl_status rbl_text_write(const rbl_text *t, const char *path, rbl_error *err);

#ifdef __cplusplus
}
#endif
#endif
