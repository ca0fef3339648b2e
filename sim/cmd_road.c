/* ribbonlap road build | info */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_cli.h"
#include "rbl_csv.h"
#include "rbl_json.h"
#include "rbl_math.h"
#include "rbl_road.h"
#include "rbl_road_build.h"
#include "rbl_road_input.h"
#include "rbl_road_judge.h"

static const char *const build_help =
    "usage: ribbonlap road build INPUT... -o ROAD.csv [options]\n\n"
    "Fit a smooth 3D ribbon (docs/model.md §1.5) to track edges and write it in TUM's 3D track columns.\n\n"
    "INPUT is one of:\n"
    "  BOUNDS.csv               TUM 3D bounds: right_bound_x,right_bound_y,right_bound_z,left_bound_x,... (ENU m)\n"
    "  CENTRE.csv               centreline x_m,y_m,w_tr_right_m,w_tr_left_m[,banking_rad][,z_m] (ENU m)\n"
    "  LATLON.csv               centreline lat,lon[,elev] (WGS84) with w_tr_right_m,w_tr_left_m, width_m or --width\n"
    "  LEFT.kml RIGHT.kml       WGS84 edges (KML, GPX, GeoJSON, or CSV lat,lon[,elev]); names with\n"
    "                           'left'/'right' decide the side, otherwise the first file is the left edge\n"
    "  EDGES.kml                both edges in one file: its only two lines, or --feature LEFT --feature RIGHT\n\n"
    "options:\n"
    "  -o ROAD.csv              output ribbon (required)\n"
    "  --dem DEM                elevation raster (GeoTIFF, SRTM .hgt); overrides the input's z\n"
    "  --origin LAT,LON         georeference a local ENU input (needed with --dem)\n"
    "  --2d                     the flat road of docs/model.md §1.6\n"
    "  --open                   an open road (hill climb): free ends instead of cyclic closure\n"
    "  --layer NAME             vector files: read only this layer (a KML folder, GPX 'tracks', ...)\n"
    "  --feature NAME           vector files: the line (placemark) by name; twice for both edges of one file;\n"
    "                           without it a file must hold exactly one line (two for one file)\n"
    "  --part K|join            a MultiGeometry of several lines: take line K (1-based), or join them end to end\n"
    "  --allow-crossing         accept a centreline that crosses itself in plan on one level (a figure-8 without\n"
    "                           3D data of its bridge); recorded in the ribbon's header (crossing=allowed), so\n"
    "                           that road info, lap and optimize accept the file\n"
    "  --step M                 grid step in m (default 2)\n"
    "  --width M                constant full width for a centreline without widths\n"
    "  --w-theta W              weight on theta'' (default 4e6); --w-theta-low W in tight corners (4e4)\n"
    "  --w-mu W, --w-phi W      weights on mu'', phi'' (4e6); --w-width W on the width rate (1e2)\n"
    "  --no-auto-weights        keep w_theta uniform (by default it is lowered where the fit misses the edges\n"
    "                           in plan by more than --corner-tol: tight corners; elevation misfit never lowers it)\n"
    "  --camber flat|dem|edges  where the camber comes from: flat = none (the DEM or the edges' z set only the\n"
    "                           spine's height and pitch: for a DEM coarser than the road); dem = from the DEM's\n"
    "                           heights at the two edges (the default with --dem); edges = from the edges' own\n"
    "                           z (the default without --dem)\n"
    "  --min-vertical-radius R  bound the radius of crests and sags to at least R m (smooths staircase or noisy\n"
    "                           elevation by a physical criterion)\n"
    "  --g-floor G [--ref-speed V]  the same bound from a g~ floor: crests and sags no tighter than R, so\n"
    "                           that a vehicle at V m/s keeps G g of vertical load (default V 69.4 m/s, 250 km/h;\n"
    "                           the radius is 1.05 V^2 / (g (cos 12 deg - G)): 761 m for G = 0.3)\n"
    "  --no-fit                 a centreline CSV taken as it is (splines through the points, heading from\n"
    "                           psi_rad when present): to use a racing line as a flat road\n"
    "  --corner-tol M           edge error that lowers w_theta (default 0.5 m)\n"
    "  --keep-edges             half-widths re-measured to the input's edges along the fitted spine's normals\n"
    "  --report REPORT.json     length, elevation, camber, pitch, width, edge errors per corner, weights, and\n"
    "                           the plausibility findings with the limits (docs/road-data.md)\n"
    "  --strict                 a plausibility warning is exit 2 (nothing written)\n"
    "  --output-step M          spacing of the written ribbon (default: the fit grid)\n";

static const char *const info_help =
    "usage: ribbonlap road info ROAD.csv [--json] [--strict] [--g-floor G] [--ref-speed V]\n\n"
    "Summary of a ribbon in TUM's 3D columns (ribbonlap's own or TUM's): length, elevation range, camber and\n"
    "pitch extremes with their positions, width range, curvature extremes; and its plausibility: a warning on\n"
    "stderr for each pitch, camber, Omega_x, Omega_y beyond the limits of paved circuits and for each crest or\n"
    "sag where g~ at V m/s (default 69.4, 250 km/h) leaves [G, 2.5] g (G default 0.3); the limits are listed in\n"
    "docs/road-data.md. --strict: any warning is exit 2. A jump at the seam of a closed ribbon is blended\n"
    "(a note says how much); a ribbon crossing itself in plan without a bridge is refused.\n";

/* The plausibility limits, with --g-floor and --ref-speed when given. */
static rbl_status judge_limits(const rbl_args *a, rbl_judge_limits *l, rbl_error *err) {
    *l = rbl_judge_limits_default();
    rbl_status st = rbl_args_double(a, "g-floor", l->g_floor, 0.0, 0.95, &l->g_floor, err);
    if (!st) st = rbl_args_double(a, "ref-speed", l->ref_speed, 1.0, 150.0, &l->ref_speed, err);
    return st;
}

/* Warnings on stderr, one line each; with strict, one error line for the first and exit 2 instead. Returns
 * the exit code (0 or 2). */
static int report_findings(const char *file, const rbl_judgement *j, int strict) {
    if (strict && j->count > 0) {
        fprintf(stderr, "ribbonlap: %s: %s (%zu warning%s, --strict), expected a plausible road\n", file,
                j->items[0].message, j->count + j->dropped, j->count + j->dropped == 1 ? "" : "s");
        return 2;
    }
    for (size_t i = 0; i < j->count; ++i) fprintf(stderr, "ribbonlap: warning: %s: %s\n", file, j->items[i].message);
    if (j->dropped) fprintf(stderr, "ribbonlap: warning: %s: %zu more findings not listed\n", file, j->dropped);
    return 0;
}

/* The judgement in a report: limits, data profile and every finding. */
static void judgement_json(rbl_text *t, const rbl_judgement *j, const rbl_judge_limits *l) {
    rbl_text_printf(t,
                    ",\n  \"limits\": {\"pitch_max_deg\": %g, \"camber_max_deg\": %g, \"omega_x_max_radpm\": %g, "
                    "\"omega_y_max_radpm\": %g, \"g_floor\": %g, \"g_ceiling\": %g, \"ref_speed_mps\": %g, "
                    "\"hold_length_m\": %g}",
                    l->pitch_max * 180 / RBL_PI, l->camber_max * 180 / RBL_PI, l->omega_x_max, l->omega_y_max, l->g_floor,
                    l->g_ceiling, l->ref_speed, l->hold_length);
    rbl_text_printf(t,
                    ",\n  \"input_elevation\": {\"quantum_m\": %g, \"hold_max_m\": %.1f, \"step_max_m\": %.3f, "
                    "\"step_grade\": %.4f, \"dem_cell_m\": [%.1f, %.1f]}",
                    j->z_quantum, j->hold_max, j->step_max, j->step_grade, j->dem_cell[0], j->dem_cell[1]);
    rbl_text_printf(t, ",\n  \"warning_count\": %zu,\n  \"warnings\": [", j->count + j->dropped);
    for (size_t i = 0; i < j->count; ++i) {
        const rbl_finding *f = &j->items[i];
        rbl_text_printf(t, "%s\n    {\"kind\": \"%s\", \"s_m\": %.1f, \"value\": %.6g, \"limit\": %.6g, \"message\": \"",
                        i ? "," : "", rbl_finding_name(f->kind), f->s, f->value, f->limit);
        for (const char *c = f->message; *c; ++c) rbl_text_printf(t, "%s%c", (*c == '"' || *c == '\\') ? "\\" : "", *c);
        rbl_text_printf(t, "\"}");
    }
    rbl_text_printf(t, "\n  ]");
}

static void stats_json(rbl_text *t, const rbl_road *road, const rbl_road_stats *st) {
    const rbl_georef *g = rbl_road_georef(road);
    double h0 = g->valid ? g->height : 0.0;
    rbl_json_number(t, "length_m", st->length);
    rbl_json_number(t, "plan_length_m", st->plan_length);
    rbl_json_bool(t, "closed", rbl_road_closed(road));
    rbl_json_number(t, "elevation_min_m", st->z_min + h0);
    rbl_json_number(t, "elevation_max_m", st->z_max + h0);
    rbl_json_number(t, "elevation_range_m", st->z_max - st->z_min);
    rbl_json_number(t, "s_elevation_min_m", st->s_z_min);
    rbl_json_number(t, "s_elevation_max_m", st->s_z_max);
    rbl_json_number(t, "camber_min_deg", st->phi_min * 180 / RBL_PI);
    rbl_json_number(t, "s_camber_min_m", st->s_phi_min);
    rbl_json_number(t, "camber_max_deg", st->phi_max * 180 / RBL_PI);
    rbl_json_number(t, "s_camber_max_m", st->s_phi_max);
    rbl_json_number(t, "pitch_min_deg", st->mu_min * 180 / RBL_PI);
    rbl_json_number(t, "s_pitch_min_m", st->s_mu_min);
    rbl_json_number(t, "pitch_max_deg", st->mu_max * 180 / RBL_PI);
    rbl_json_number(t, "s_pitch_max_m", st->s_mu_max);
    rbl_json_number(t, "width_min_m", st->width_min);
    rbl_json_number(t, "s_width_min_m", st->s_width_min);
    rbl_json_number(t, "width_max_m", st->width_max);
    rbl_json_number(t, "s_width_max_m", st->s_width_max);
    rbl_json_number(t, "omega_z_max_abs_radpm", st->omega_z_max_abs);
    if (g->valid) {
        rbl_json_number(t, "origin_lat_deg", g->lat);
        rbl_json_number(t, "origin_lon_deg", g->lon);
        rbl_json_number(t, "origin_elevation_m", g->height);
        rbl_json_int(t, "epsg", g->epsg);
    }
}

static void print_stats(const rbl_road *road, const rbl_road_stats *st) {
    const rbl_georef *g = rbl_road_georef(road);
    double h0 = g->valid ? g->height : 0.0;
    printf("%s ribbon, %zu stations\n", rbl_road_closed(road) ? "closed" : "open", rbl_road_node_count(road));
    printf("  length      %.2f m (plan %.2f m)\n", st->length, st->plan_length);
    printf("  elevation   %.2f .. %.2f m (range %.2f m; lowest at s = %.0f m, highest at %.0f m)%s\n", st->z_min + h0,
           st->z_max + h0, st->z_max - st->z_min, st->s_z_min, st->s_z_max, g->valid ? "" : " (relative)");
    printf("  camber      %+.2f deg at s = %.0f m .. %+.2f deg at s = %.0f m (> 0: right edge lower)\n",
           st->phi_min * 180 / RBL_PI, st->s_phi_min, st->phi_max * 180 / RBL_PI, st->s_phi_max);
    printf("  pitch       %+.2f deg at s = %.0f m .. %+.2f deg at s = %.0f m (> 0: uphill)\n", st->mu_min * 180 / RBL_PI,
           st->s_mu_min, st->mu_max * 180 / RBL_PI, st->s_mu_max);
    printf("  width       %.2f m at s = %.0f m .. %.2f m at s = %.0f m\n", st->width_min, st->s_width_min,
           st->width_max, st->s_width_max);
    printf("  curvature   max |Omega_z| %.4f 1/m (R = %.1f m); Omega_y %.5f .. %.5f 1/m\n", st->omega_z_max_abs,
           st->omega_z_max_abs > 0 ? 1.0 / st->omega_z_max_abs : INFINITY, st->omega_y_min, st->omega_y_max);
    if (g->valid)
        printf("  origin      lat %.7f, lon %.7f, elevation %.2f m, EPSG:%d\n", g->lat, g->lon, g->height, g->epsg);
    if (rbl_road_crossing_allowed(road)) printf("  crossing    allowed (declared: the plan may cross itself without a bridge)\n");
}

/* A note on stderr for each jump blended at the seam of a closed ribbon read from a file. */
static void print_seam(const char *path, const rbl_road *road) {
    const rbl_road_seam *sm = rbl_road_seam_report(road);
    if (!sm->blended) return;
    const double deg = 180.0 / RBL_PI;
    if (sm->heading_jump != 0.0)
        fprintf(stderr, "ribbonlap: note: %s: heading jump of %.4f rad (%.3f deg) at the seam, spread along the lap\n",
                path, sm->heading_jump, sm->heading_jump * deg);
    if (sm->pitch_jump != 0.0 || sm->camber_jump != 0.0)
        fprintf(stderr, "ribbonlap: note: %s: pitch jump %.4f rad, camber jump %.4f rad at the seam, spread along the lap\n",
                path, sm->pitch_jump, sm->camber_jump);
    if (sm->position_jump != 0.0 || sm->width_jump != 0.0)
        fprintf(stderr, "ribbonlap: note: %s: the last row misses the first by %.3f m (widths by %.3f m), spread along the lap\n",
                path, sm->position_jump, sm->width_jump);
    if (sm->curvature_jump != 0.0 || sm->pitch_rate_jump != 0.0 || sm->camber_rate_jump != 0.0)
        fprintf(stderr,
                "ribbonlap: note: %s: rate jumps at the seam (theta' %.2e, mu' %.2e, phi' %.2e rad/m) blended over %.0f m\n",
                path, sm->curvature_jump, sm->pitch_rate_jump, sm->camber_rate_jump, 2.0 * sm->blend_length);
}

static int road_info(int argc, char **argv) {
    static const char *const flags[] = {"json", "strict", "help", NULL};
    static const char *const vals[] = {"g-floor", "ref-speed", NULL};
    rbl_optspec spec = {vals, flags};
    rbl_args a;
    rbl_error err;
    rbl_error_clear(&err);
    if (rbl_args_parse(argc, argv, &spec, &a, &err)) return rbl_cli_fail(&err);
    if (rbl_args_flag(&a, "help")) {
        fputs(info_help, stdout);
        return 0;
    }
    const char *pos[4];
    if (rbl_args_positional(&a, pos, 4) != 1) return rbl_cli_usage("road info", "expected one ribbon file");
    rbl_road *road = NULL;
    if (rbl_road_read(pos[0], -1, &road, &err)) return rbl_cli_fail(&err);
    print_seam(pos[0], road);
    rbl_judge_limits lim;
    if (judge_limits(&a, &lim, &err)) {
        rbl_road_destroy(road);
        return rbl_cli_fail(&err);
    }
    rbl_judgement jd;
    rbl_road_judge(road, &lim, &jd);
    if (report_findings(pos[0], &jd, rbl_args_flag(&a, "strict"))) {
        rbl_road_destroy(road);
        return 2;
    }
    rbl_road_stats st;
    rbl_road_statistics(road, 1.0, &st);
    if (rbl_args_flag(&a, "json")) {
        rbl_text t;
        rbl_text_init(&t);
        rbl_json_begin(&t);
        stats_json(&t, road, &st);
        judgement_json(&t, &jd, &lim);
        rbl_json_end(&t);
        fputs(t.data, stdout);
        rbl_text_free(&t);
    } else {
        print_stats(road, &st);
    }
    rbl_road_destroy(road);
    return 0;
}

static int parse_latlon(const char *s, double *lat, double *lon) {
    char *end;
    *lat = strtod(s, &end);
    if (end == s || *end != ',') return -1;
    const char *q = end + 1;
    *lon = strtod(q, &end);
    if (end == q || *end) return -1;
    return fabs(*lat) <= 90.0 && fabs(*lon) <= 180.0 ? 0 : -1;
}

static int road_build(int argc, char **argv) {
    static const char *const vals[] = {"o", "dem", "origin", "step", "width", "w-theta", "w-theta-low", "w-mu",
                                       "w-phi", "w-width", "corner-tol", "report", "output-step", "layer",
                                       "feature", "part", "camber", "min-vertical-radius", "g-floor",
                                       "ref-speed", NULL};
    static const char *const flags[] = {"2d", "open", "no-auto-weights", "no-fit", "allow-crossing", "strict", "keep-edges", "help", NULL};
    rbl_args a;
    rbl_error err;
    int done = rbl_cli_begin(argc, argv, vals, flags, build_help, &a, &err);
    if (done >= 0) return done;
    /* every input and output registered, and the outputs checked, before any work */
    static const char *const io_in[] = {"dem", NULL}, *const io_out[] = {"o", "report", NULL}, *const io_dir[] = {NULL};
    static const rbl_cli_files io_files = {io_in, io_out, io_dir, 1};
    int io = rbl_cli_io(&a, &io_files);
    if (io >= 0) return io;
    const char *inputs[4];
    int n_in = rbl_args_positional(&a, inputs, 4);
    const char *out = rbl_args_get(&a, "o");
    if (n_in < 1 || n_in > 2) return rbl_cli_usage("road build", "expected one or two input files");
    if (!out) return rbl_cli_usage("road build", "missing -o ROAD.csv");
    rbl_road_build_options o = rbl_road_build_options_default();
    rbl_input_options in = rbl_input_options_default();
    double out_step = 0.0;
    if (rbl_args_double(&a, "step", 2.0, 0.1, 50.0, &o.step, &err) ||
        rbl_args_double(&a, "width", 0.0, 0.0, 100.0, &in.width, &err) ||
        rbl_args_double(&a, "w-theta", o.w_theta, 1.0, 1e12, &o.w_theta, &err) ||
        rbl_args_double(&a, "w-theta-low", o.w_theta_low, 1.0, 1e12, &o.w_theta_low, &err) ||
        rbl_args_double(&a, "w-mu", o.w_mu, 1.0, 1e12, &o.w_mu, &err) ||
        rbl_args_double(&a, "w-phi", o.w_phi, 1.0, 1e12, &o.w_phi, &err) ||
        rbl_args_double(&a, "w-width", o.w_width, 1e-3, 1e12, &o.w_width, &err) ||
        rbl_args_double(&a, "corner-tol", o.corner_tol, 0.0, 100.0, &o.corner_tol, &err) ||
        rbl_args_double(&a, "output-step", 0.0, 0.0, 50.0, &out_step, &err))
        return rbl_cli_fail(&err);
    o.flat = rbl_args_flag(&a, "2d");
    o.open = rbl_args_flag(&a, "open");
    o.allow_crossing = rbl_args_flag(&a, "allow-crossing");
    const char *camber = rbl_args_get(&a, "camber");
    if (camber && strcmp(camber, "flat") == 0) o.camber_flat = 1;
    else if (camber && strcmp(camber, "dem") == 0 && !rbl_args_get(&a, "dem"))
        return rbl_cli_usage("road build", "--camber dem needs --dem DEM");
    else if (camber && strcmp(camber, "edges") == 0 && rbl_args_get(&a, "dem"))
        return rbl_cli_usage("road build", "--camber edges takes the edges' own elevation: drop --dem");
    else if (camber && strcmp(camber, "dem") != 0 && strcmp(camber, "edges") != 0)
        return rbl_cli_usage("road build", "--camber %s: expected flat, dem or edges", camber);
    /* the physical bound on vertical curvature: a radius, or the g~ floor at a reference speed */
    double g_floor = 0.0, v_ref = 0.0;
    if (rbl_args_double(&a, "min-vertical-radius", 0.0, 0.0, 1e6, &o.min_vertical_radius, &err) ||
        rbl_args_double(&a, "g-floor", 0.0, 0.0, 0.95, &g_floor, &err) ||
        rbl_args_double(&a, "ref-speed", RBL_JUDGE_REF_SPEED, 1.0, 150.0, &v_ref, &err))
        return rbl_cli_fail(&err);
    if (g_floor > 0.0) {
        if (o.min_vertical_radius > 0.0)
            return rbl_cli_usage("road build", "--min-vertical-radius and --g-floor exclude each other");
        /* g cos(mu) + V^2 Omega_y >= G g at the steepest plausible pitch, with 5 % for the soft bound */
        o.min_vertical_radius = 1.05 * v_ref * v_ref / (9.81 * (cos(12.0 * RBL_PI / 180.0) - g_floor));
    }
    in.flat = o.flat;
    in.layer = rbl_args_get(&a, "layer");
    if (rbl_args_all(&a, "feature", in.features, 3) > 2)
        return rbl_cli_usage("road build", "--feature given more than twice (one name per edge)");
    const char *part = rbl_args_get(&a, "part");
    if (part) {
        char *end;
        long k = strtol(part, &end, 10);
        if (strcmp(part, "join") == 0) in.part = -1;
        else if (end != part && !*end && k >= 1 && k <= 100000) in.part = (int)k;
        else return rbl_cli_usage("road build", "--part %s: expected a line number (1, 2, ...) or join", part);
    }
    o.auto_weights = !rbl_args_flag(&a, "no-auto-weights");
    o.keep_edges = rbl_args_flag(&a, "keep-edges");
    in.dem = rbl_args_get(&a, "dem");
    const char *origin = rbl_args_get(&a, "origin");
    if (origin) {
        if (parse_latlon(origin, &in.origin_lat, &in.origin_lon) != 0)
            return rbl_cli_usage("road build", "--origin %s: expected LAT,LON in degrees", origin);
        in.has_origin = 1;
    }
    if (o.flat && in.dem) return rbl_cli_usage("road build", "--2d and --dem exclude each other");
    if (rbl_args_flag(&a, "no-fit")) {
        if (n_in != 1) return rbl_cli_usage("road build", "--no-fit takes one centreline CSV");
        rbl_road *line = NULL;
        if (rbl_road_from_line(inputs[0], in.width, &line, &err)) return rbl_cli_fail(&err);
        int rc = 0;
        if (rbl_road_write(line, out, out_step, &err)) rc = rbl_cli_fail(&err);
        else {
            rbl_road_stats rs0;
            rbl_road_statistics(line, 1.0, &rs0);
            printf("wrote %s (no fit)\n", rbl_cli_target(out));
            print_stats(line, &rs0);
        }
        rbl_road_destroy(line);
        return rc;
    }
    rbl_judge_limits lim;
    if (judge_limits(&a, &lim, &err)) return rbl_cli_fail(&err);
    rbl_edges edges;
    if (rbl_edges_read(inputs, (size_t)n_in, &in, &edges, &err)) return rbl_cli_fail(&err);
    rbl_road *road = NULL;
    rbl_road_build_report rep;
    rbl_status st = rbl_road_build(&edges, &o, &road, &rep, &err);
    if (st) {
        rbl_edges_free(&edges);
        return rbl_cli_fail(&err);
    }
    rbl_road_stats rs;
    rbl_road_statistics(road, 1.0, &rs);
    /* the plausibility of the result and of the data, before anything is written */
    rbl_judgement jd;
    rbl_road_judge(road, &lim, &jd);
    /* (a flat road takes nothing from the input elevation: nothing to judge there) */
    if (!o.flat) rbl_edges_judge(&edges, 0.5 * (rs.width_min + rs.width_max), o.camber_flat, &lim, &jd);
    rbl_edges_free(&edges);
    if (report_findings(rbl_cli_target(out), &jd, rbl_args_flag(&a, "strict"))) {
        rbl_road_destroy(road);
        return 2;
    }
    if (rbl_road_write(road, out, out_step, &err)) {
        rbl_road_destroy(road);
        return rbl_cli_fail(&err);
    }
    if (rep.swapped) fprintf(stderr, "ribbonlap: note: the edges were given swapped left/right; fixed\n");
    if (rep.reversed_left) fprintf(stderr, "ribbonlap: note: the left edge ran against the right one; reversed\n");
    if (rep.duplicates_removed)
        fprintf(stderr, "ribbonlap: note: %zu duplicate edge points removed\n", rep.duplicates_removed);
    printf("built %s: %zu nodes, step %.4f m, %d Gauss-Newton iterations in %d passes, %.3f s\n", rbl_cli_target(out),
           rep.node_count,
           rep.step, rep.iterations, rep.passes, rep.seconds);
    printf("  edge error  rms %.3f m, max %.3f m at s = %.0f m; w_theta lowered on %zu of %zu nodes (plan-view misfit)\n",
           rep.rms_error, rep.max_error, rep.s_max_error, rep.lowered_nodes, rep.node_count);
    if (o.camber_flat || o.min_vertical_radius > 0.0) {
        printf("  elevation   %s", o.camber_flat ? "camber flat (the source sets only the spine)" : "camber from the data");
        if (o.min_vertical_radius > 0.0) printf("; crests and sags bounded to a %.0f m radius", o.min_vertical_radius);
        printf("\n");
    }
    print_stats(road, &rs);
    const char *report = rbl_args_get(&a, "report");
    int code = 0;
    if (report) {
        rbl_text t;
        rbl_text_init(&t);
        rbl_json_begin(&t);
        stats_json(&t, road, &rs);
        rbl_json_number(&t, "preprocess_length_m", rep.preprocess_length);
        rbl_json_number(&t, "grid_step_m", rep.step);
        rbl_json_int(&t, "node_count", (long)rep.node_count);
        rbl_json_number(&t, "edge_error_rms_m", rep.rms_error);
        rbl_json_number(&t, "edge_error_max_m", rep.max_error);
        rbl_json_number(&t, "s_edge_error_max_m", rep.s_max_error);
        rbl_json_number(&t, "max_defect", rep.max_defect);
        rbl_json_int(&t, "iterations", rep.iterations);
        rbl_json_int(&t, "passes", rep.passes);
        rbl_json_number(&t, "seconds", rep.seconds);
        rbl_json_bool(&t, "flat_2d", o.flat);
        rbl_json_bool(&t, "edges_swapped", rep.swapped);
        rbl_json_int(&t, "duplicates_removed", (long)rep.duplicates_removed);
        rbl_text_printf(&t, ",\n  \"weights\": {\"w_theta\": %g, \"w_theta_low\": %g, \"w_mu\": %g, \"w_phi\": %g, "
                            "\"w_width\": %g, \"auto\": %s, \"lowered_nodes\": %zu}",
                        o.w_theta, o.w_theta_low, o.w_mu, o.w_phi, o.w_width, o.auto_weights ? "true" : "false",
                        rep.lowered_nodes);
        rbl_text_printf(&t, ",\n  \"elevation_control\": {\"camber\": \"%s\", \"min_vertical_radius_m\": %g}",
                        o.flat ? "none (2d)" : o.camber_flat ? "flat" : in.dem ? "dem" : "edges", o.min_vertical_radius);
        rbl_json_int(&t, "crossings_accepted", (long)rep.crossings);
        judgement_json(&t, &jd, &lim);
        rbl_text_printf(&t, ",\n  \"corners\": [");
        for (size_t i = 0; i < rep.corner_count; ++i) {
            const rbl_corner_report *c = &rep.corners[i];
            rbl_text_printf(&t,
                            "%s\n    {\"s_start_m\": %.1f, \"s_end_m\": %.1f, \"radius_min_m\": %.1f, \"direction\": "
                            "\"%s\", \"edge_error_rms_m\": %.4f, \"edge_error_max_m\": %.4f, \"w_theta\": %g}",
                            i ? "," : "", c->s_start, c->s_end, 1.0 / fabs(c->omega_z_peak),
                            c->omega_z_peak > 0 ? "right" : "left", c->rms_error, c->max_error, c->w_theta);
        }
        rbl_text_printf(&t, "\n  ]");
        rbl_json_end(&t);
        if (rbl_text_write(&t, report, &err)) code = rbl_cli_fail(&err);
        rbl_text_free(&t);
    }
    rbl_road_destroy(road);
    return code;
}

int rbl_cmd_road(int argc, char **argv) {
    if (argc < 1 || strcmp(argv[0], "--help") == 0) {
        fputs("usage: ribbonlap road build|info|compare ...\n\n", argc < 1 ? stderr : stdout);
        fputs(build_help, argc < 1 ? stderr : stdout);
        fputs("\n", argc < 1 ? stderr : stdout);
        fputs(info_help, argc < 1 ? stderr : stdout);
        fputs("\nribbonlap road compare A.csv B.csv -o DIR: two ribbons of one track side by side (road compare --help)\n",
              argc < 1 ? stderr : stdout);
        return argc < 1 ? 2 : 0;
    }
    if (strcmp(argv[0], "build") == 0) return road_build(argc - 1, argv + 1);
    if (strcmp(argv[0], "info") == 0) return road_info(argc - 1, argv + 1);
    if (strcmp(argv[0], "compare") == 0) return rbl_cmd_road_compare(argc - 1, argv + 1);
    return rbl_cli_usage("road", "unknown subcommand '%s', expected build, info or compare", argv[0]);
}
