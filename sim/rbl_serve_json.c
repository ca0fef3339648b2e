/* The preview session's answers: state, track, lap (JSON) and the line (a path file). */
#include <math.h>
#include <stdlib.h>

#include "rbl_serve_session.h"
#include "rbl_sim.h"
#include "rbl_vehicle_param.h"

static const char *geometry_name(int g) { return g == RBL_GEOMETRY_EXACT ? "exact" : "paper"; }

static const char *kind_name(rbl_vehicle_kind k) {
    return k == RBL_VEHICLE_GG_TABLE ? "gg_table" : (k == RBL_VEHICLE_GGV ? "ggv" : "motorcycle");
}

void rbl_serve_state_json(rbl_serve *s, rbl_sbuf *b) {
    rbl_sbuf_printf(b,
                    "{\"revision\":%ld,\"track_revision\":%ld,\"integrator\":\"grid\",\"jerk\":\"%s\",\"level\":%d,"
                    "\"geometry\":\"%s\",\"road\":%zu,\"step_m\":",
                    s->revision, s->track_revision, rbl_sim_jerk_name(s->profile_options.jerk),
                    (int)s->profile_options.jerk, geometry_name(s->geometry), s->road);
    rbl_sbuf_number(b, s->path_options.step);
    rbl_sbuf_puts(b, ",\"margin_m\":");
    rbl_sbuf_number(b, rbl_serve_margin(s));
    rbl_sbuf_puts(b, ",\"vehicle\":{\"name\":");
    rbl_sbuf_json_string(b, s->def.name, sizeof s->def.name);
    rbl_sbuf_printf(b, ",\"kind\":\"%s\",\"file\":", kind_name(s->def.kind));
    rbl_sbuf_json_string(b, s->vehicle_file, sizeof s->vehicle_file);
    rbl_sbuf_puts(b, "},\"params\":[");
    int first = 1;
    for (size_t k = 0; k < rbl_vehicle_param_count(); ++k) {
        const rbl_vehicle_param_info *p = rbl_vehicle_param(k);
        if (p->kind != s->def.kind) continue;
        rbl_sbuf_printf(b, "%s{\"name\":\"%s\",\"label\":\"%s\",\"unit\":\"%s\",\"value\":", first ? "" : ",", p->name,
                        p->label, p->unit);
        rbl_sbuf_number(b, rbl_vehicle_param_get(&s->def, p));
        rbl_sbuf_puts(b, ",\"file_value\":");
        rbl_sbuf_number(b, rbl_vehicle_param_get(&s->file_def, p));
        rbl_sbuf_printf(b, ",\"lo\":%.17g,\"hi\":%.17g}", p->lo, p->hi);
        first = 0;
    }
    rbl_sbuf_puts(b, "],\"roads\":[");
    for (size_t k = 0; k < s->road_count; ++k) {
        rbl_sbuf_puts(b, k ? ",{\"label\":" : "{\"label\":");
        rbl_sbuf_json_string(b, s->roads[k].label, sizeof s->roads[k].label);
        rbl_sbuf_puts(b, ",\"file\":");
        rbl_sbuf_json_string(b, s->roads[k].file, sizeof s->roads[k].file);
        rbl_sbuf_puts(b, ",\"length_m\":");
        rbl_sbuf_number(b, rbl_road_length(s->roads[k].road));
        rbl_sbuf_puts(b, "}");
    }
    rbl_sbuf_puts(b, "],\"line\":{\"source\":");
    rbl_sbuf_json_string(b, s->line_source, sizeof s->line_source);
    rbl_sbuf_printf(b, ",\"knots\":%zu},\"sector_fractions\":[%.17g,%.17g]}", s->line.count, s->sector_fraction[0],
                    s->sector_fraction[1]);
}

void rbl_serve_track_json(rbl_serve *s, rbl_sbuf *b) {
    const rbl_path_stations *st = rbl_path_get(s->path);
    size_t N = st->count;
    double *x = malloc(N * sizeof *x), *y = malloc(N * sizeof *y);
    double *nx = malloc(N * sizeof *nx), *ny = malloc(N * sizeof *ny);
    if (!x || !y || !nx || !ny) {
        b->failed = 1;
    } else {
        /* the spine and the plan components of the left normal (ENU), so that a point at offset n (left +)
         * is at spine + n (nx, ny) in plan, as the path's own x, y */
        size_t hint = 0;
        for (size_t i = 0; i < N; ++i) {
            rbl_road_point p;
            rbl_road_eval(s->roads[s->road].road, st->s[i], &p, &hint);
            x[i] = p.pos[1];
            y[i] = p.pos[0];
            nx[i] = -p.n[1];
            ny[i] = -p.n[0];
        }
        rbl_sbuf_printf(b,
                        "{\"track_revision\":%ld,\"road\":%zu,\"count\":%zu,\"closed\":%s,\"ds_m\":", s->track_revision,
                        s->road, N, st->closed ? "true" : "false");
        rbl_sbuf_number(b, st->ds);
        rbl_sbuf_puts(b, ",\"length_m\":");
        rbl_sbuf_number(b, st->length);
        rbl_sbuf_puts(b, ",\"margin_m\":");
        rbl_sbuf_number(b, rbl_serve_margin(s));
        rbl_sbuf_puts(b, ",\"s\":");
        rbl_sbuf_fixed_array(b, st->s, N, 1.0, 4);
        rbl_sbuf_puts(b, ",\"x\":");
        rbl_sbuf_fixed_array(b, x, N, 1.0, 3);
        rbl_sbuf_puts(b, ",\"y\":");
        rbl_sbuf_fixed_array(b, y, N, 1.0, 3);
        rbl_sbuf_puts(b, ",\"nx\":");
        rbl_sbuf_fixed_array(b, nx, N, 1.0, 6);
        rbl_sbuf_puts(b, ",\"ny\":");
        rbl_sbuf_fixed_array(b, ny, N, 1.0, 6);
        rbl_sbuf_puts(b, ",\"w_left\":");
        rbl_sbuf_fixed_array(b, st->w_left, N, 1.0, 3);
        rbl_sbuf_puts(b, ",\"w_right\":");
        rbl_sbuf_fixed_array(b, st->w_right, N, 1.0, 3);
        rbl_sbuf_puts(b, "}");
    }
    free(x);
    free(y);
    free(nx);
    free(ny);
}

/* Time at spine s on the lap, linearly between stations (the last sector ends at the lap time). */
static double time_at(const rbl_lap *lap, const rbl_path_stations *st, double s) {
    double x = s / st->ds;
    size_t i = (size_t)floor(x);
    if (i + 1 >= lap->count) return lap->t[lap->count - 1];
    double w = x - (double)i;
    return (1.0 - w) * lap->t[i] + w * lap->t[i + 1];
}

void rbl_serve_lap_json(rbl_serve *s, rbl_sbuf *b, int with_path) {
    const rbl_lap *lap = rbl_profile_lap(s->profile);
    const rbl_path_stations *st = rbl_path_get(s->path);
    size_t N = lap->count;
    double t1 = time_at(lap, st, s->sector_fraction[0] * st->length);
    double t2 = time_at(lap, st, s->sector_fraction[1] * st->length);
    rbl_sbuf_printf(b,
                    "{\"revision\":%ld,\"track_revision\":%ld,\"line_revision\":%ld,\"road\":%zu,"
                    "\"integrator\":\"grid\",\"jerk\":\"%s\",\"level\":%d,\"geometry\":\"%s\",\"count\":%zu,"
                    "\"lap_time_s\":",
                    s->revision, s->track_revision, s->line_revision, s->road,
                    rbl_sim_jerk_name(s->profile_options.jerk), (int)s->profile_options.jerk,
                    geometry_name(s->geometry), N);
    rbl_sbuf_number(b, lap->lap_time);
    rbl_sbuf_puts(b, ",\"sector_times_s\":[");
    rbl_sbuf_number(b, t1);
    rbl_sbuf_puts(b, ",");
    rbl_sbuf_number(b, t2 - t1);
    rbl_sbuf_puts(b, ",");
    rbl_sbuf_number(b, lap->lap_time - t2);
    rbl_sbuf_printf(b, "],\"sector_bounds_m\":[%.17g,%.17g],\"v_min_mps\":", s->sector_fraction[0] * st->length,
                    s->sector_fraction[1] * st->length);
    rbl_sbuf_number(b, lap->v_min);
    rbl_sbuf_puts(b, ",\"v_max_mps\":");
    rbl_sbuf_number(b, lap->v_max);
    rbl_sbuf_puts(b, ",\"distance_m\":");
    rbl_sbuf_number(b, lap->distance);
    rbl_sbuf_puts(b, ",\"server_ms\":");
    rbl_sbuf_number(b, 1e3 * s->lap_seconds);
    rbl_sbuf_puts(b, ",\"line_source\":");
    rbl_sbuf_json_string(b, s->line_source, sizeof s->line_source);
    /* counted warnings, with the first station's s */
    rbl_sbuf_puts(b, ",\"warnings\":{");
    int first = 1;
    for (int w = 0; w < RBL_WARN_COUNT; ++w) {
        if (!lap->warning_count[w]) continue;
        rbl_sbuf_printf(b, "%s\"%s\":{\"count\":%ld,\"first_s_m\":%.3f}", first ? "" : ",",
                        rbl_warning_name((rbl_warning)w), lap->warning_count[w], st->s[lap->warning_first[w]]);
        first = 0;
    }
    rbl_sbuf_puts(b, "},\"limit_names\":[");
    for (int k = 0; k < RBL_LIMIT_COUNT; ++k)
        rbl_sbuf_printf(b, "%s\"%s\"", k ? "," : "", rbl_limit_name((rbl_limit)k));
    /* the channels at every station, in file signs (n, ay left +), accelerations in g */
    rbl_sbuf_puts(b, "],\"channels\":{\"v\":");
    rbl_sbuf_fixed_array(b, lap->v, N, 1.0, 4);
    rbl_sbuf_puts(b, ",\"v_lim\":");
    rbl_sbuf_fixed_array(b, lap->v_lim, N, 1.0, 4);
    rbl_sbuf_puts(b, ",\"limit\":");
    rbl_sbuf_int_array(b, lap->limit, N);
    rbl_sbuf_puts(b, ",\"ax_g\":");
    rbl_sbuf_fixed_array(b, lap->ax_tilde, N, 1.0 / 9.81, 4);
    rbl_sbuf_puts(b, ",\"ay_g\":");
    rbl_sbuf_fixed_array(b, lap->ay_tilde, N, -1.0 / 9.81, 4);
    rbl_sbuf_puts(b, ",\"t\":");
    rbl_sbuf_fixed_array(b, lap->t, N, 1.0, 4);
    if (with_path) {
        /* the path's own channels: the offset n (left +) and the plan position (ENU) */
        rbl_sbuf_puts(b, ",\"n\":");
        rbl_sbuf_fixed_array(b, st->n, N, -1.0, 4);
        rbl_sbuf_puts(b, ",\"x\":");
        rbl_sbuf_fixed_array(b, st->x, N, 1.0, 3);
        rbl_sbuf_puts(b, ",\"y\":");
        rbl_sbuf_fixed_array(b, st->y, N, 1.0, 3);
    }
    rbl_sbuf_puts(b, "}}");
}

void rbl_serve_line_csv(rbl_serve *s, rbl_sbuf *b) {
    /* the knots (file sign: n left +), or the stations at n = 0 for the centreline */
    rbl_sbuf_puts(b, "s_m,n_m\n");
    if (s->line.count) {
        for (size_t k = 0; k < s->line.count; ++k)
            rbl_sbuf_printf(b, "%.17g,%.17g\n", s->line.s[k], -s->line.n[k]);
    } else {
        const rbl_path_stations *st = rbl_path_get(s->path);
        for (size_t i = 0; i < st->count; ++i)
            rbl_sbuf_printf(b, "%.17g,0\n", st->s[i]);
    }
}
