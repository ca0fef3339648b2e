/* sim/: the preview server's HTTP transport (GNU libmicrohttpd): one polling thread answers every request in
 * turn through rbl_serve_handle, so the session needs no locks.
 *
 * Defences (the server listens on 127.0.0.1 by default, for the user's own browser):
 *  - bodies: at most max_body bytes (413 when Content-Length says more; a chunked body that grows past it
 *    closes the connection); POST bodies must be application/json (415), so that another site's page cannot
 *    post to the API without a CORS preflight, which is never granted;
 *  - the Host header must name this server (loopback names or the bound address, the bound port): 421
 *    otherwise, against DNS rebinding; an Origin header must be this server's own: 403 otherwise;
 *  - headers and URL within libmicrohttpd's per-connection memory limit (431/414 otherwise), at most
 *    max_connections connections (further ones are refused), idle connections closed after timeout s;
 *  - only the embedded files and the API paths exist: nothing is read from disk. */
#ifndef RBL_SERVE_HTTP_H
#define RBL_SERVE_HTTP_H

#include <stdio.h>

#include "rbl_serve.h"

typedef struct rbl_http_options {
    const char *host;         /* IPv4 address to bind (default "127.0.0.1") */
    unsigned port;            /* 0: any free port (see rbl_http_port) */
    size_t max_body;          /* bytes (default 65536) */
    unsigned max_connections; /* default 32 */
    unsigned timeout;         /* s, idle connections (default 20) */
    FILE *log;                /* one line per request, or NULL */
} rbl_http_options;

rbl_http_options rbl_http_options_default(void);

typedef struct rbl_http rbl_http;

/* Start serving session s (which must outlive the server). Errors: a bad address, a port in use. */
rbl_status rbl_http_start(rbl_serve *s, const rbl_http_options *options, rbl_http **out, rbl_error *err);
unsigned rbl_http_port(const rbl_http *h);
/* Stop accepting, finish the request in progress, free. NULL is a no-op. */
void rbl_http_stop(rbl_http *h);

#endif
