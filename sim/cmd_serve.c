/* ribbonlap serve: the interactive preview, a local web page on which every change re-runs the lap. */
#define _POSIX_C_SOURCE 200809L
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_cli.h"
#include "rbl_serve.h"
#include "rbl_serve_http.h"
#include "rbl_sim.h"

static const char *const help =
    "usage: ribbonlap serve --road ROAD.csv --vehicle V.yaml [options]\n\n"
    "A local web page (http://127.0.0.1:8080/ by default) that shows the lap: the track map coloured by speed,\n"
    "the speed trace with the active limit, the g-g diagram, lap and sector times. Changing a vehicle\n"
    "parameter, the jerk Level or the road model, or dragging the line on the map, re-runs the lap on the\n"
    "station grid and redraws it, with the previous lap as a ghost; the optimiser runs in the background.\n"
    "Nothing is loaded from the network; the page and its scripts are built into the program.\n\n"
    "  --road ROAD.csv        a ribbon; repeat (up to 4) for other road models of the same track (2D, 3D, another\n"
    "                         DEM), each with an optional --label NAME in the same order\n"
    "  --path PATH.csv        the start line on the first road (default: the centreline)\n"
    "  --jerk none|long|full  the start Level (default long)\n"
    "  --step M               station spacing (default 1 m)\n"
    "  --sectors S1,S2        sector boundaries along the spine (m; default: thirds of the lap)\n"
    "  --port P               TCP port (default 8080; 0: any free port, printed)\n"
    "  --host ADDR            IPv4 address to listen on (default 127.0.0.1; the page has no authentication)\n"
    "  --max-body BYTES       largest request body accepted (default 65536)\n"
    "  --max-connections N    simultaneous connections (default 32)\n"
    "  --log                  one line per request on stderr\n"
    "Stop with Ctrl-C (a running optimisation is finished first; Ctrl-C again quits at once).\n";

/* --sectors S1,S2 */
static int parse_sectors(const char *text, double out[2]) {
    if (!text) return 0;
    char *end = NULL;
    out[0] = strtod(text, &end);
    if (end == text || *end != ',') return -1;
    const char *b = end + 1;
    out[1] = strtod(b, &end);
    if (end == b || *end) return -1;
    return 0;
}

/* The command line into the session's configuration and the server's options; -1 to go on, else the exit
 * code. */
static int configure(const rbl_args *a, rbl_serve_config *cfg, rbl_http_options *ho) {
    rbl_error err;
    rbl_error_clear(&err);
    const char *roads[RBL_SERVE_MAX_ROADS + 1], *labels[RBL_SERVE_MAX_ROADS + 1];
    int nr = rbl_args_all(a, "road", roads, RBL_SERVE_MAX_ROADS + 1);
    int nl = rbl_args_all(a, "label", labels, RBL_SERVE_MAX_ROADS + 1);
    if (nr < 1) return rbl_cli_usage("serve", "missing --road ROAD.csv");
    if (nr > RBL_SERVE_MAX_ROADS) return rbl_cli_usage("serve", "at most %d --road files", RBL_SERVE_MAX_ROADS);
    if (nl > nr) return rbl_cli_usage("serve", "%d --label for %d --road", nl, nr);
    for (int k = 0; k < nr; ++k) {
        cfg->road_path[k] = roads[k];
        cfg->road_label[k] = k < nl ? labels[k] : NULL;
    }
    cfg->road_count = (size_t)nr;
    cfg->vehicle_path = rbl_args_get(a, "vehicle");
    cfg->path_path = rbl_args_get(a, "path");
    if (!cfg->vehicle_path) return rbl_cli_usage("serve", "missing --vehicle V.yaml");
    if (rbl_sim_parse_jerk(rbl_args_get(a, "jerk"), &cfg->jerk) != 0)
        return rbl_cli_usage("serve", "--jerk %s: expected none, long or full", rbl_args_get(a, "jerk"));
    if (parse_sectors(rbl_args_get(a, "sectors"), cfg->sectors) != 0)
        return rbl_cli_usage("serve", "--sectors %s: expected S1,S2 in metres", rbl_args_get(a, "sectors"));
    double port, body, conns;
    if (rbl_args_double(a, "step", 1.0, 0.05, 20.0, &cfg->step, &err) ||
        rbl_args_double(a, "port", 8080, 0, 65535, &port, &err) ||
        rbl_args_double(a, "max-body", 65536, 1024, 64.0 * 1024 * 1024, &body, &err) ||
        rbl_args_double(a, "max-connections", 32, 1, 1024, &conns, &err))
        return rbl_cli_fail(&err);
    if (port != (unsigned)port)
        return rbl_cli_usage("serve", "--port %s: expected an integer", rbl_args_get(a, "port"));
    *ho = rbl_http_options_default();
    if (rbl_args_get(a, "host")) ho->host = rbl_args_get(a, "host");
    ho->port = (unsigned)port;
    ho->max_body = (size_t)body;
    ho->max_connections = (unsigned)conns;
    ho->log = rbl_args_flag(a, "log") ? stderr : NULL;
    return -1;
}

int rbl_cmd_serve(int argc, char **argv) {
    static const char *const vals[] = {"road", "label",    "vehicle",         "path", "jerk", "step", "sectors", "port",
                                       "host", "max-body", "max-connections", NULL};
    static const char *const flags[] = {"help", "log", NULL};
    rbl_args a;
    rbl_error err;
    int done = rbl_cli_begin(argc, argv, vals, flags, help, &a, &err);
    if (done >= 0) return done;
    if ((done = rbl_cli_no_positional(&a, "serve")) >= 0) return done;
    rbl_serve_config cfg;
    rbl_serve_config_default(&cfg);
    rbl_http_options ho;
    done = configure(&a, &cfg, &ho);
    if (done >= 0) return done;
    /* SIGINT and SIGTERM are waited for below: block them before any thread starts, so that all inherit it */
    sigset_t stop;
    sigemptyset(&stop);
    sigaddset(&stop, SIGINT);
    sigaddset(&stop, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stop, NULL);
    rbl_serve *s = NULL;
    if (rbl_serve_create(&cfg, &s, &err)) return rbl_cli_fail(&err);
    rbl_http *h = NULL;
    if (rbl_http_start(s, &ho, &h, &err)) {
        rbl_serve_destroy(s);
        return rbl_cli_fail(&err);
    }
    printf("ribbonlap serve: http://%s:%u/ (Ctrl-C to stop)\n", ho.host, rbl_http_port(h));
    fflush(stdout);
    int sig = 0;
    sigwait(&stop, &sig);
    fprintf(stderr, "ribbonlap serve: stopping (%s)\n", sig == SIGINT ? "interrupt" : "terminate");
    rbl_http_stop(h);
    if (rbl_serve_optimizing(s)) {
        /* a second Ctrl-C ends the process at once: the signals' default action, in this thread only */
        fprintf(stderr, "ribbonlap serve: waiting for the optimiser to finish its run (Ctrl-C again to quit now)\n");
        signal(SIGINT, SIG_DFL);
        signal(SIGTERM, SIG_DFL);
        pthread_sigmask(SIG_UNBLOCK, &stop, NULL);
    }
    rbl_serve_destroy(s);
    return 0;
}
