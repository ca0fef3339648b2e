/* sim/: the growable text buffer the preview server writes its JSON answers into, with a fast writer for
 * long arrays of fixed-point numbers (a lap's channels are ~50 000 numbers; printf costs ~10 ms for them). */
#ifndef RBL_SERVE_BUF_H
#define RBL_SERVE_BUF_H

#include <stddef.h>

typedef struct rbl_sbuf {
    char *data; /* NUL-terminated when not failed, owned */
    size_t length, capacity;
    int failed; /* an allocation failed: later appends are ignored */
} rbl_sbuf;

void rbl_sbuf_init(rbl_sbuf *b);
void rbl_sbuf_free(rbl_sbuf *b);
void rbl_sbuf_put(rbl_sbuf *b, const char *text, size_t length);
void rbl_sbuf_puts(rbl_sbuf *b, const char *text);
void rbl_sbuf_printf(rbl_sbuf *b, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
/* A JSON string literal (quotes, escapes; bytes below 0x20 as \u00XX), at most max_length input bytes. */
void rbl_sbuf_json_string(rbl_sbuf *b, const char *text, size_t max_length);
/* A number that round-trips (%.17g), or null when not finite. */
void rbl_sbuf_number(rbl_sbuf *b, double value);
/* "[v0,v1,...]" with scale * values[i] rounded to decimals (0..6) places; null for non-finite values. */
void rbl_sbuf_fixed_array(rbl_sbuf *b, const double *values, size_t count, double scale, int decimals);
/* "[v0,v1,...]" of ints. */
void rbl_sbuf_int_array(rbl_sbuf *b, const int *values, size_t count);
/* Hand the text over (the caller frees it); the buffer is reset. NULL when an allocation failed. */
char *rbl_sbuf_take(rbl_sbuf *b, size_t *length);

#endif
