#include "rbl_serve_buf.h"

#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void rbl_sbuf_init(rbl_sbuf *b) { memset(b, 0, sizeof *b); }

void rbl_sbuf_free(rbl_sbuf *b) {
    free(b->data);
    memset(b, 0, sizeof *b);
}

/* room for extra more bytes and the terminating NUL */
static int reserve(rbl_sbuf *b, size_t extra) {
    if (b->failed) return -1;
    if (b->length + extra + 1 <= b->capacity) return 0;
    size_t cap = b->capacity ? b->capacity : 1024;
    while (cap < b->length + extra + 1) {
        if (cap > SIZE_MAX / 2) {
            b->failed = 1;
            return -1;
        }
        cap *= 2;
    }
    char *d = realloc(b->data, cap);
    if (!d) {
        b->failed = 1;
        return -1;
    }
    b->data = d;
    b->capacity = cap;
    return 0;
}

void rbl_sbuf_put(rbl_sbuf *b, const char *text, size_t length) {
    if (reserve(b, length)) return;
    memcpy(b->data + b->length, text, length);
    b->length += length;
    b->data[b->length] = '\0';
}

void rbl_sbuf_puts(rbl_sbuf *b, const char *text) { rbl_sbuf_put(b, text, strlen(text)); }

void rbl_sbuf_printf(rbl_sbuf *b, const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    va_list ap2;
    va_copy(ap2, ap);
    int n = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    if (n >= 0 && reserve(b, (size_t)n) == 0) {
        vsnprintf(b->data + b->length, b->capacity - b->length, fmt, ap2);
        b->length += (size_t)n;
    }
    va_end(ap2);
}

void rbl_sbuf_json_string(rbl_sbuf *b, const char *text, size_t max_length) {
    rbl_sbuf_put(b, "\"", 1);
    for (size_t i = 0; text && text[i] && i < max_length; ++i) {
        unsigned char c = (unsigned char)text[i];
        if (c == '"' || c == '\\') {
            char esc[2] = {'\\', (char)c};
            rbl_sbuf_put(b, esc, 2);
        } else if (c < 0x20) {
            rbl_sbuf_printf(b, "\\u%04x", c);
        } else {
            rbl_sbuf_put(b, (const char *)&c, 1);
        }
    }
    rbl_sbuf_put(b, "\"", 1);
}

void rbl_sbuf_number(rbl_sbuf *b, double value) {
    if (isfinite(value))
        rbl_sbuf_printf(b, "%.17g", value);
    else
        rbl_sbuf_puts(b, "null");
}

/* Decimal digits of u, most significant first, into out; returns their count. */
static int put_digits(char *out, uint64_t u) {
    char tmp[24];
    int n = 0;
    do {
        tmp[n++] = (char)('0' + u % 10);
        u /= 10;
    } while (u);
    for (int k = 0; k < n; ++k)
        out[k] = tmp[n - 1 - k];
    return n;
}

/* One fixed-point number (|scaled| < 1e15) into out; returns its length (at most 24). */
static int put_fixed(char *out, double x, uint64_t pow10, int decimals) {
    if (!isfinite(x) || fabs(x) * (double)pow10 >= 9e15) {
        memcpy(out, "null", 4);
        return 4;
    }
    double r = round(x * (double)pow10);
    int len = 0;
    if (r < 0.0) {
        out[len++] = '-';
        r = -r;
    }
    uint64_t q = (uint64_t)r;
    len += put_digits(out + len, q / pow10);
    if (decimals > 0) {
        uint64_t f = q % pow10;
        if (f) {
            /* the fraction with its leading zeros, trailing zeros dropped */
            out[len++] = '.';
            char d[8];
            for (int k = decimals - 1; k >= 0; --k) {
                d[k] = (char)('0' + f % 10);
                f /= 10;
            }
            int last = decimals;
            while (last > 0 && d[last - 1] == '0')
                --last;
            memcpy(out + len, d, (size_t)last);
            len += last;
        }
    }
    return len;
}

void rbl_sbuf_fixed_array(rbl_sbuf *b, const double *values, size_t count, double scale, int decimals) {
    if (decimals < 0) decimals = 0;
    if (decimals > 6) decimals = 6;
    uint64_t pow10 = 1;
    for (int k = 0; k < decimals; ++k)
        pow10 *= 10;
    if (count > SIZE_MAX / 32 || reserve(b, 2 + 26 * count)) return;
    char *p = b->data + b->length;
    *p++ = '[';
    for (size_t i = 0; i < count; ++i) {
        if (i) *p++ = ',';
        p += put_fixed(p, scale * values[i], pow10, decimals);
    }
    *p++ = ']';
    *p = '\0';
    b->length = (size_t)(p - b->data);
}

void rbl_sbuf_int_array(rbl_sbuf *b, const int *values, size_t count) {
    if (count > SIZE_MAX / 32 || reserve(b, 2 + 13 * count)) return;
    char *p = b->data + b->length;
    *p++ = '[';
    for (size_t i = 0; i < count; ++i) {
        if (i) *p++ = ',';
        int v = values[i];
        uint64_t u = v < 0 ? (uint64_t)(-(int64_t)v) : (uint64_t)v;
        if (v < 0) *p++ = '-';
        p += put_digits(p, u);
    }
    *p++ = ']';
    *p = '\0';
    b->length = (size_t)(p - b->data);
}

char *rbl_sbuf_take(rbl_sbuf *b, size_t *length) {
    if (b->failed) {
        rbl_sbuf_free(b);
        if (length) *length = 0;
        return NULL;
    }
    if (!b->data) rbl_sbuf_put(b, "", 0);
    char *d = b->data;
    if (length) *length = b->length;
    if (b->failed) d = NULL;
    memset(b, 0, sizeof *b);
    return d;
}
