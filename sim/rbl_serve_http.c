#define _POSIX_C_SOURCE 200809L
#include "rbl_serve_http.h"
#include "rbl_serve_lib.h"

#include <arpa/inet.h>
#include <errno.h>
#include <netinet/in.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/socket.h>
#include <unistd.h>

#include "rbl_time.h"

struct rbl_http {
    struct MHD_Daemon *daemon;
    rbl_serve *session;
    rbl_http_options options;
    char host[64];
    unsigned port;
};

/* One request's state between the calls of the access handler. */
typedef struct request {
    char *body;
    size_t length, capacity;
    double t0;
} request;

rbl_http_options rbl_http_options_default(void) {
    rbl_http_options o;
    memset(&o, 0, sizeof o);
    o.host = "127.0.0.1";
    o.port = 8080;
    o.max_body = 65536;
    o.max_connections = 32;
    o.timeout = 20;
    return o;
}

/* ---- checks on the request headers ---- */

/* name[:port] names this server: a loopback name or the bound address, and the bound port. */
static int own_authority(const rbl_http *h, const char *a, size_t len) {
    const char *colon = NULL;
    size_t host_len = len;
    if (len && a[0] == '[') {
        const char *close = memchr(a, ']', len);
        if (!close) return 0;
        host_len = (size_t)(close - a) + 1;
        if (host_len < len) {
            if (a[host_len] != ':') return 0;
            colon = a + host_len;
        }
    } else {
        colon = memchr(a, ':', len);
        if (colon) host_len = (size_t)(colon - a);
    }
    static const char *const loopback[] = {"127.0.0.1", "localhost", "[::1]"};
    int name_ok = host_len == strlen(h->host) && strncasecmp(a, h->host, host_len) == 0;
    for (size_t k = 0; k < 3 && !name_ok; ++k)
        name_ok = host_len == strlen(loopback[k]) && strncasecmp(a, loopback[k], host_len) == 0;
    if (!name_ok) return 0;
    if (!colon) return h->port == 80;
    char port[8];
    snprintf(port, sizeof port, "%u", h->port);
    size_t plen = len - (size_t)(colon + 1 - a);
    return plen == strlen(port) && strncmp(colon + 1, port, plen) == 0;
}

/* 0, or the status of a rejection with its message. */
static int check_headers(const rbl_http *h, struct MHD_Connection *c, const char *method, const char **why) {
    const char *host = MHD_lookup_connection_value(c, MHD_HEADER_KIND, MHD_HTTP_HEADER_HOST);
    if (host && !own_authority(h, host, strlen(host))) {
        *why = "the Host header does not name this server";
        return 421;
    }
    const char *origin = MHD_lookup_connection_value(c, MHD_HEADER_KIND, "Origin");
    if (origin && !(strncmp(origin, "http://", 7) == 0 && own_authority(h, origin + 7, strlen(origin + 7)))) {
        *why = "requests from other origins are not accepted";
        return 403;
    }
    if (strcmp(method, "POST") == 0) {
        const char *type = MHD_lookup_connection_value(c, MHD_HEADER_KIND, MHD_HTTP_HEADER_CONTENT_TYPE);
        if (!type || strncasecmp(type, "application/json", 16) != 0 ||
            (type[16] && type[16] != ';' && type[16] != ' ')) {
            *why = "a POST body must be application/json";
            return 415;
        }
    }
    const char *len = MHD_lookup_connection_value(c, MHD_HEADER_KIND, MHD_HTTP_HEADER_CONTENT_LENGTH);
    if (len) {
        char *end = NULL;
        errno = 0;
        unsigned long long n = strtoull(len, &end, 10);
        if (errno || end == len || *end || n > h->options.max_body) {
            *why = "the request body is too large";
            return 413;
        }
    }
    return 0;
}

/* ---- answers ---- */

static enum MHD_Result send_reply(const rbl_http *h, struct MHD_Connection *c, const char *method, const char *url,
                                  request *rq, rbl_serve_reply *r) {
    struct MHD_Response *resp =
        r->allocated ? MHD_create_response_from_buffer(r->length, r->allocated, MHD_RESPMEM_MUST_FREE)
                     : MHD_create_response_from_buffer(r->length, (void *)(size_t)r->body, MHD_RESPMEM_PERSISTENT);
    if (!resp) {
        free(r->allocated);
        return MHD_NO;
    }
    /* the body's type, caching, and the hardening headers: the page loads nothing from elsewhere */
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CONTENT_TYPE, r->content_type ? r->content_type : "application/json");
    MHD_add_response_header(resp, MHD_HTTP_HEADER_CACHE_CONTROL, r->etag ? "no-cache" : "no-store");
    if (r->etag) MHD_add_response_header(resp, MHD_HTTP_HEADER_ETAG, r->etag);
    if (r->allow) MHD_add_response_header(resp, MHD_HTTP_HEADER_ALLOW, r->allow);
    MHD_add_response_header(resp, "X-Content-Type-Options", "nosniff");
    MHD_add_response_header(resp, "X-Frame-Options", "DENY");
    MHD_add_response_header(resp, "Referrer-Policy", "no-referrer");
    MHD_add_response_header(resp, "Content-Security-Policy",
                            "default-src 'self'; img-src 'self' data:; frame-ancestors 'none'; form-action 'none'");
    if (r->status >= 400) MHD_add_response_header(resp, MHD_HTTP_HEADER_CONNECTION, "close");
    enum MHD_Result ok = MHD_queue_response(c, (unsigned)r->status, resp);
    MHD_destroy_response(resp);
    if (h->options.log)
        fprintf(h->options.log, "ribbonlap serve: %s %.200s -> %d (%zu bytes in, %zu out, %.1f ms)\n", method, url,
                r->status, rq ? rq->length : 0, r->length, rq ? 1e3 * (rbl_seconds() - rq->t0) : 0.0);
    return ok;
}

static enum MHD_Result reject(const rbl_http *h, struct MHD_Connection *c, const char *method, const char *url,
                              request *rq, int status, const char *why) {
    rbl_serve_reply r;
    rbl_serve_error_reply(status, why, &r);
    if (!r.allocated) return MHD_NO;
    return send_reply(h, c, method, url, rq, &r);
}

/* ---- the access handler: headers, then body chunks, then the answer ---- */

static enum MHD_Result on_request(void *cls, struct MHD_Connection *c, const char *url, const char *method,
                                  const char *version, const char *upload, size_t *upload_size, void **ctx) {
    (void)version;
    rbl_http *h = cls;
    request *rq = *ctx;
    if (!rq) {
        /* the headers are in: check them before any body is read */
        rq = calloc(1, sizeof *rq);
        if (!rq) return MHD_NO;
        rq->t0 = rbl_seconds();
        *ctx = rq;
        const char *why = NULL;
        int status = check_headers(h, c, method, &why);
        if (status) return reject(h, c, method, url, rq, status, why);
        return MHD_YES;
    }
    if (*upload_size) {
        /* a body chunk: keep it within the limit (a chunked body past it closes the connection) */
        size_t n = *upload_size;
        if (n > h->options.max_body - rq->length) return MHD_NO;
        if (rq->length + n > rq->capacity) {
            size_t cap = rq->capacity ? rq->capacity : 1024;
            while (cap < rq->length + n)
                cap *= 2;
            char *b = realloc(rq->body, cap);
            if (!b) return MHD_NO;
            rq->body = b;
            rq->capacity = cap;
        }
        memcpy(rq->body + rq->length, upload, n);
        rq->length += n;
        *upload_size = 0;
        return MHD_YES;
    }
    rbl_serve_reply r;
    rbl_serve_handle(h->session, method, url, rq->body, rq->length, &r);
    if (!r.body && r.status == 500) return reject(h, c, method, url, rq, 500, "out of memory");
    return send_reply(h, c, method, url, rq, &r);
}

static void on_completed(void *cls, struct MHD_Connection *c, void **ctx, enum MHD_RequestTerminationCode toe) {
    (void)cls;
    (void)c;
    (void)toe;
    request *rq = *ctx;
    if (rq) {
        free(rq->body);
        free(rq);
    }
    *ctx = NULL;
}

static int hex_digit(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

/* The URL's %XX escapes decoded in place, except %00: a NUL would cut the path short ("/index.html%00.js"
 * would read as "/index.html"), so it stays as the three characters and matches nothing. */
static size_t on_unescape(void *cls, struct MHD_Connection *c, char *s) {
    (void)cls;
    (void)c;
    char *w = s;
    for (const char *r = s; *r;) {
        int hi = r[0] == '%' ? hex_digit(r[1]) : -1, lo = hi >= 0 ? hex_digit(r[2]) : -1;
        if (hi >= 0 && lo >= 0 && (hi | lo) != 0) {
            *w++ = (char)(hi * 16 + lo);
            r += 3;
        } else {
            *w++ = *r++;
        }
    }
    *w = '\0';
    return (size_t)(w - s);
}

static void on_mhd_log(void *cls, const char *fmt, va_list ap) {
    rbl_http *h = cls;
    if (!h->options.log) return;
    fprintf(h->options.log, "ribbonlap serve: libmicrohttpd: ");
    vfprintf(h->options.log, fmt, ap);
}

/* A listening TCP socket on addr (port 0: any free one), or -1 with errno. Bound here rather than by
 * libmicrohttpd so that the port is known before the server thread starts. */
static int listen_on(struct sockaddr_in *addr, unsigned *port) {
    int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) return -1;
    int one = 1;
    socklen_t len = sizeof *addr;
    if (setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one) != 0 ||
        bind(fd, (struct sockaddr *)addr, sizeof *addr) != 0 || listen(fd, 64) != 0 ||
        getsockname(fd, (struct sockaddr *)addr, &len) != 0) {
        int e = errno;
        close(fd);
        errno = e;
        return -1;
    }
    *port = ntohs(addr->sin_port);
    return fd;
}

rbl_status rbl_http_start(rbl_serve *s, const rbl_http_options *options, rbl_http **out, rbl_error *err) {
    *out = NULL;
    /* libmicrohttpd and Jansson through the serve plugin, loaded before anything listens */
    rbl_status ld = rbl_serve_lib_require(err);
    if (ld) return ld;
    rbl_http_options o = options ? *options : rbl_http_options_default();
    if (!o.host) o.host = "127.0.0.1";
    if (o.port > 65535) return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "a port 0..65535", "--port %u", o.port);
    if (o.max_body < 1 || o.max_connections < 1)
        return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "limits >= 1", "max_body %zu, max_connections %u",
                             o.max_body, o.max_connections);
    struct sockaddr_in addr;
    memset(&addr, 0, sizeof addr);
    addr.sin_family = AF_INET;
    addr.sin_port = htons((uint16_t)o.port);
    if (inet_pton(AF_INET, o.host, &addr.sin_addr) != 1)
        return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "an IPv4 address such as 127.0.0.1", "--host %.100s",
                             o.host);
    rbl_http *h = calloc(1, sizeof *h);
    if (!h) return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    h->session = s;
    h->options = o;
    snprintf(h->host, sizeof h->host, "%s", o.host);
    int fd = listen_on(&addr, &h->port);
    if (fd < 0) {
        rbl_status st = rbl_error_set(err, RBL_ERR_IO, NULL, -1, "a free port on that address (--port 0 picks one)",
                                      "cannot listen on %.100s:%u: %s", o.host, o.port, strerror(errno));
        free(h);
        return st;
    }
    /* one polling thread; the limits of rbl_serve_http.h */
    h->daemon = MHD_start_daemon(MHD_USE_INTERNAL_POLLING_THREAD | MHD_USE_AUTO | MHD_USE_ERROR_LOG, 0, NULL, NULL,
                                 on_request, h, MHD_OPTION_EXTERNAL_LOGGER, on_mhd_log, h, MHD_OPTION_LISTEN_SOCKET, fd,
                                 MHD_OPTION_CONNECTION_LIMIT, (unsigned)o.max_connections,
                                 MHD_OPTION_CONNECTION_TIMEOUT, (unsigned)o.timeout, MHD_OPTION_CONNECTION_MEMORY_LIMIT,
                                 (size_t)32768, MHD_OPTION_NOTIFY_COMPLETED, on_completed, h,
                                 MHD_OPTION_UNESCAPE_CALLBACK, on_unescape, h, MHD_OPTION_END);
    if (!h->daemon) {
        close(fd);
        free(h);
        return rbl_error_set(err, RBL_ERR_INTERNAL, NULL, -1, NULL, "libmicrohttpd could not start on %.100s:%u",
                             o.host, o.port);
    }
    *out = h;
    return RBL_OK;
}

unsigned rbl_http_port(const rbl_http *h) { return h->port; }

void rbl_http_stop(rbl_http *h) {
    if (!h) return;
    MHD_stop_daemon(h->daemon);
    free(h);
}
