/* A growable text buffer with helpers for writing JSON summaries and reports: numbers printed with ten
 * significant digits (%.10g), strings escaped, NaN and infinities written as null. An allocation failure
 * sets rbl_text.failed and later appends are ignored, so a writer checks once, at rbl_text_write. */
#ifndef RBL_JSON_H
#define RBL_JSON_H

#include <stddef.h>

#include "rbl_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A text buffer: a caller-owned struct, started by rbl_text_init, released by rbl_text_free. */
typedef struct rbl_text {
    char *data;      /* NUL-terminated, owned; NULL while empty */
    size_t length;   /* bytes of text, without the NUL */
    size_t capacity; /* bytes allocated */
    int failed;      /* set when an allocation failed; further appends are ignored */
    int need_comma;  /* JSON helper state: a value was written at this nesting level */
} rbl_text;

/* An empty buffer (t is overwritten; nothing is allocated yet). */
void rbl_text_init(rbl_text *t);
/* Free the text and zero the buffer; safe on an empty one. t must not be NULL. */
void rbl_text_free(rbl_text *t);
/* Append printf-formatted text. */
void rbl_text_printf(rbl_text *t, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* Open a JSON object ("{"); the key helpers below then add "key": value members, with commas as needed.
 * Keys are written as given (not escaped): pass plain identifiers. */
void rbl_json_begin(rbl_text *t);
/* Close the object opened by rbl_json_begin ("}" and a newline). */
void rbl_json_end(rbl_text *t);
/* A number member (%.10g; NaN and infinities as null). */
void rbl_json_number(rbl_text *t, const char *key, double value);
/* An integer member. */
void rbl_json_int(rbl_text *t, const char *key, long value);
/* A string member; value (not NULL) is escaped. */
void rbl_json_string(rbl_text *t, const char *key, const char *value);
/* A boolean member (value != 0: true). */
void rbl_json_bool(rbl_text *t, const char *key, int value);
/* Raw JSON value (already formatted: an array or nested object) under key, copied as it is. */
void rbl_json_raw(rbl_text *t, const char *key, const char *json);
/* An array of count numbers under key (values may be NULL when count is 0). */
void rbl_json_numbers(rbl_text *t, const char *key, const double *values, size_t count);

/* Write the buffer to path atomically (a temporary file renamed over it; no half-written file is left).
 * RBL_ERR_NOMEM when an append failed earlier, RBL_ERR_IO when the file cannot be written. */
rbl_status rbl_text_write(const rbl_text *t, const char *path, rbl_error *err);

#ifdef __cplusplus
}
#endif
#endif
