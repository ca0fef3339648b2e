/* ribbonlap sensitivity: the lap-time change per documented step of every vehicle parameter, by central
 * differences, as a sorted table and a tornado plot. The laps run as a sweep (one point per parameter and
 * side), so they use every core and, with the line re-optimised, start from the base vehicle's line. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_cli.h"
#include "rbl_csv.h"
#include "rbl_plot.h"
#include "rbl_sim.h"
#include "rbl_sweep.h"
#include "rbl_vehicle_keys.h"

static const char *const help =
    "usage: ribbonlap sensitivity --road ROAD.csv --vehicle V.yaml [options]\n\n"
    "The lap-time change per step of every parameter of the vehicle file: T(value + step) and T(value - step),\n"
    "the central difference (T+ - T-)/2 per step and (T+ - T-)/(2 step) per unit, sorted by size, with a tornado\n"
    "plot. Where value + step or value - step is not a valid vehicle the one-sided difference is used (the\n"
    "scheme column says which). Steps: docs/sweep-spec.md (5 kg, 0.05 of friction, 5 %% of torque, ...).\n\n"
    "  --line fixed|optimised the path held fixed (default: the centreline or --path), or the line re-optimised\n"
    "                         for every changed vehicle, starting from the line optimised for the file's vehicle\n"
    "  --path PATH.csv        the fixed line (with --line fixed)\n"
    "  --jerk none|long|full  the Level (default none)\n"
    "  --integrator grid|cvode  the lap's integrator (default grid, the optimiser's)\n"
    "  --keys K1,K2,...       the parameters (default: every parameter of the vehicle's kind)\n"
    "  --delta KEY=STEP       another step for one parameter (repeatable)\n"
    "  --step M               station spacing (default 1 m)\n"
    "  --tol T, --max-iter N  the re-optimisations' tolerance and iteration cap (as 'optimize'; 1e-5, 200)\n"
    "  --jobs N               worker threads (default: every core)\n"
    "  -o TABLE.csv           the sorted table\n"
    "  --plot TORNADO.png     the tornado plot; --plot-format png|svg|pdf\n"
    "  --quiet                no progress output\n";

#define MAX_KEYS 64

/* One parameter: its value, step and the laps either side. */
typedef struct param {
    char key[RBL_VEHICLE_KEY_LEN];
    double value, step;
    int has_minus, has_plus;    /* value -/+ step is a valid vehicle */
    size_t minus_id, plus_id;   /* case ids */
    double t_minus, t_plus;     /* s */
    double per_step, per_unit;  /* s, s per unit */
    const char *scheme;
} param;

typedef struct sens {
    size_t axis_count;
    double *lap;                /* lap time per case id */
    size_t done, total;
    int tty, quiet;
} sens;

/* The lap time out of a finished row (the column after the axes), NaN for a failed case. */
static void on_row(void *ctx, size_t id, const char *line) {
    sens *s = ctx;
    const char *p = line;
    for (size_t k = 0; k < 6 + s->axis_count && p; ++k) {
        p = strchr(p, ',');
        if (p) ++p;
    }
    double t = NAN;
    if (p && *p != ',') t = strtod(p, NULL);
    s->lap[id] = t;
    s->done++;
    if (!s->quiet && s->tty) fprintf(stderr, "\rribbonlap sensitivity: %zu/%zu laps", s->done, s->total);
}

/* Keys from --keys, or every parameter of the vehicle's kind. */
static int list_keys(const rbl_args *a, const rbl_vehicle_def *def, int optimised, param *ps, size_t *count) {
    char names[MAX_KEYS][RBL_VEHICLE_KEY_LEN];
    size_t n = 0;
    const char *list = rbl_args_get(a, "keys");
    if (list) {
        const char *p = list;
        while (*p && n < MAX_KEYS) {
            size_t len = strcspn(p, ",");
            if (len == 0 || len >= RBL_VEHICLE_KEY_LEN) return rbl_cli_usage("sensitivity", "--keys %s: an empty or long key", list);
            snprintf(names[n++], RBL_VEHICLE_KEY_LEN, "%.*s", (int)len, p);
            p += len + (p[len] == ',');
        }
    } else {
        n = rbl_vehicle_key_parameters(def, optimised, names, MAX_KEYS);
    }
    for (size_t k = 0; k < n; ++k) {
        memset(&ps[k], 0, sizeof ps[k]);
        snprintf(ps[k].key, sizeof ps[k].key, "%.47s", names[k]);
    }
    *count = n;
    return -1;
}

/* Value and step of each parameter, and which sides make a valid vehicle. */
static int plan_steps(const rbl_args *a, const rbl_vehicle_def *def, const char *vfile, param *ps, size_t n,
                      rbl_error *err) {
    const char *deltas[RBL_CLI_MAX];
    int nd = rbl_args_all(a, "delta", deltas, RBL_CLI_MAX);
    for (size_t k = 0; k < n; ++k) {
        param *p = &ps[k];
        if (rbl_vehicle_key_get(def, p->key, &p->value, vfile, err)) return rbl_cli_fail(err);
        p->step = rbl_vehicle_key_step(def, p->key);
        for (int d = 0; d < nd; ++d) {
            const char *eq = strchr(deltas[d], '=');
            double h;
            if (!eq || rbl_parse_double(eq + 1, &h) != 0 || !(h > 0.0))
                return rbl_cli_usage("sensitivity", "--delta %s: expected KEY=STEP with STEP > 0", deltas[d]);
            if ((size_t)(eq - deltas[d]) == strlen(p->key) && strncmp(deltas[d], p->key, strlen(p->key)) == 0) p->step = h;
        }
        for (int side = -1; side <= 1; side += 2) {
            rbl_vehicle_def t = *def;
            int ok = rbl_vehicle_key_set(&t, p->key, p->value + side * p->step, NULL, NULL) == RBL_OK &&
                     rbl_vehicle_def_validate(&t, NULL, NULL) == RBL_OK;
            if (side < 0) p->has_minus = ok;
            else p->has_plus = ok;
        }
    }
    return -1;
}

/* The sweep of the laps: point 0 the file's vehicle, then value -/+ step of one parameter per point. */
static int make_def(const rbl_args *a, const param *ps, size_t n, rbl_sweep_def *d, param *out) {
    rbl_sweep_def_init(d);
    snprintf(d->circuits[0].name, sizeof d->circuits[0].name, "road");
    snprintf(d->circuits[0].ribbon, RBL_SWEEP_PATH, "%s", rbl_args_get(a, "road"));
    if (rbl_args_get(a, "path")) snprintf(d->circuits[0].path, RBL_SWEEP_PATH, "%s", rbl_args_get(a, "path"));
    d->circuits[0].build = rbl_road_build_options_default();
    d->circuit_count = 1;
    snprintf(d->vehicles[0].name, sizeof d->vehicles[0].name, "vehicle");
    snprintf(d->vehicles[0].file, RBL_SWEEP_PATH, "%s", rbl_args_get(a, "vehicle"));
    d->vehicle_count = 1;
    d->axis_count = n;
    for (size_t k = 0; k < n; ++k) snprintf(d->axes[k].key, sizeof d->axes[k].key, "%.47s", ps[k].key);
    d->sampling = RBL_SAMPLING_POINTS;
    d->points = malloc((1 + 2 * n) * (n ? n : 1) * sizeof(double));
    if (!d->points) return 1;
    size_t np = 0;
    for (size_t k = 0; k < (1 + 2 * n) * n; ++k) d->points[k] = NAN;
    ++np; /* the file's vehicle */
    for (size_t k = 0; k < n; ++k) {
        out[k] = ps[k];
        if (ps[k].has_minus) {
            d->points[np * n + k] = ps[k].value - ps[k].step;
            out[k].minus_id = np++;
        }
        if (ps[k].has_plus) {
            d->points[np * n + k] = ps[k].value + ps[k].step;
            out[k].plus_id = np++;
        }
    }
    d->point_count = np;
    return -1;
}

/* Differences from the laps: central where both sides ran, else one-sided against the file's vehicle. */
static void differences(param *ps, size_t n, const double *lap) {
    double t0 = lap[0];
    for (size_t k = 0; k < n; ++k) {
        param *p = &ps[k];
        p->t_minus = p->has_minus ? lap[p->minus_id] : NAN;
        p->t_plus = p->has_plus ? lap[p->plus_id] : NAN;
        if (p->has_minus && p->has_plus) {
            p->per_step = 0.5 * (p->t_plus - p->t_minus);
            p->scheme = "central";
        } else if (p->has_plus) {
            p->per_step = p->t_plus - t0;
            p->scheme = "forward";
        } else if (p->has_minus) {
            p->per_step = t0 - p->t_minus;
            p->scheme = "backward";
        } else {
            p->per_step = NAN;
            p->scheme = "none";
        }
        if (isnan(p->per_step) && (p->has_minus || p->has_plus)) p->scheme = "failed";
        p->per_unit = p->per_step / p->step;
    }
}

static int by_size(const void *a, const void *b) {
    double x = fabs(((const param *)a)->per_step), y = fabs(((const param *)b)->per_step);
    if (isnan(x)) x = -1.0;
    if (isnan(y)) y = -1.0;
    if (x != y) return x < y ? 1 : -1;
    return strcmp(((const param *)a)->key, ((const param *)b)->key);
}

static void number(rbl_text *t, double x) {
    if (!isnan(x)) rbl_text_printf(t, "%.10g", x);
}

/* The table: sorted, printed, and written as CSV. */
static int report(const rbl_args *a, param *ps, size_t n, double t0, const char *line, rbl_error *err) {
    qsort(ps, n, sizeof *ps, by_size);
    /* the integrator named, so the base lap is not mistaken for 'lap' (CVODE by default) on the same line */
    const char *integ = rbl_args_get(a, "integrator") ? rbl_args_get(a, "integrator") : "grid";
    printf("base lap %.3f s (%s line, Level %s, %s integrator)\n", t0, line,
           rbl_args_get(a, "jerk") ? rbl_args_get(a, "jerk") : "none", integ);
    printf("%-4s %-30s %12s %10s %-8s %10s %10s %12s %12s\n", "rank", "parameter", "value", "step", "unit", "T(-step)",
           "T(+step)", "dT/step [s]", "scheme");
    for (size_t k = 0; k < n; ++k)
        printf("%-4zu %-30s %12.6g %10.4g %-8s %10.3f %10.3f %+12.4f %12s\n", k + 1, ps[k].key, ps[k].value, ps[k].step,
               rbl_vehicle_key_unit(ps[k].key), ps[k].t_minus, ps[k].t_plus, ps[k].per_step, ps[k].scheme);
    const char *out = rbl_args_get(a, "o");
    if (!out) return 0;
    rbl_text t;
    rbl_text_init(&t);
    rbl_text_printf(&t, "# ribbonlap sensitivity: road %s, vehicle %s, %s line, Level %s, %s integrator, base lap %.10g s\n",
                    rbl_args_get(a, "road"), rbl_args_get(a, "vehicle"), line,
                    rbl_args_get(a, "jerk") ? rbl_args_get(a, "jerk") : "none", integ, t0);
    rbl_text_printf(&t, "rank,key,unit,value,step,scheme,lap_time_minus_s,lap_time_plus_s,delta_minus_s,delta_plus_s,"
                        "dT_per_step_s,dT_per_unit\n");
    for (size_t k = 0; k < n; ++k) {
        rbl_text_printf(&t, "%zu,%s,%s,", k + 1, ps[k].key, rbl_vehicle_key_unit(ps[k].key));
        number(&t, ps[k].value);
        rbl_text_printf(&t, ",");
        number(&t, ps[k].step);
        rbl_text_printf(&t, ",%s,", ps[k].scheme);
        double v[6] = {ps[k].t_minus, ps[k].t_plus, ps[k].t_minus - t0, ps[k].t_plus - t0, ps[k].per_step, ps[k].per_unit};
        for (int c = 0; c < 6; ++c) {
            number(&t, v[c]);
            rbl_text_printf(&t, c < 5 ? "," : "\n");
        }
    }
    rbl_status st = rbl_text_write(&t, out, err);
    rbl_text_free(&t);
    return st ? rbl_cli_fail(err) : 0;
}

/* The tornado plot of the changes at value - step and value + step, largest first. */
static int tornado(const rbl_args *a, const param *ps, size_t n, double t0, const char *line, rbl_error *err) {
    const char *file = rbl_args_get(a, "plot");
    if (!file) return 0;
    rbl_plot_format pf;
    if (rbl_cli_plot_format(a, "sensitivity", &pf)) return 2;
    const char **labels = malloc((n ? n : 1) * sizeof *labels);
    char (*text)[96] = malloc((n ? n : 1) * sizeof *text);
    double *lo = malloc((n ? n : 1) * sizeof *lo), *hi = malloc((n ? n : 1) * sizeof *hi);
    int code = 0;
    if (labels && text && lo && hi) {
        for (size_t k = 0; k < n; ++k) {
            snprintf(text[k], sizeof text[k], "%.47s (%.3g %.8s)", ps[k].key, ps[k].step, rbl_vehicle_key_unit(ps[k].key));
            labels[k] = text[k];
            lo[k] = ps[k].t_minus - t0;
            hi[k] = ps[k].t_plus - t0;
        }
        char title[160];
        snprintf(title, sizeof title, "Lap-time change per step (base %.3f s, %s line)", t0, line);
        if (rbl_plot_tornado(file, pf, title, "lap-time change [s]", labels, lo, hi, n, "value - step", "value + step",
                             err))
            code = rbl_cli_fail(err);
    } else {
        code = 1;
    }
    free(labels);
    free(text);
    free(lo);
    free(hi);
    return code;
}

int rbl_cmd_sensitivity(int argc, char **argv) {
    static const char *const vals[] = {"road", "vehicle", "line", "path", "jerk", "integrator", "keys", "delta",
                                       "step", "jobs", "o", "plot", "plot-format", "tol", "max-iter", NULL};
    static const char *const flags[] = {"help", "quiet", NULL};
    rbl_args a;
    rbl_error err;
    int code = rbl_cli_begin(argc, argv, vals, flags, help, &a, &err);
    if (code >= 0) return code;
    if ((code = rbl_cli_no_positional(&a, "sensitivity")) >= 0) return code;
    /* every input and output registered, and the outputs checked, before any work */
    static const char *const io_in[] = {"road", "vehicle", "path", NULL}, *const io_out[] = {"o", "plot", NULL}, *const io_dir[] = {NULL};
    static const rbl_cli_files io_files = {io_in, io_out, io_dir, 0};
    int io = rbl_cli_io(&a, &io_files);
    if (io >= 0) return io;
    const char *road = rbl_args_get(&a, "road"), *vfile = rbl_args_get(&a, "vehicle"), *line = rbl_args_get(&a, "line");
    if (!road) return rbl_cli_usage("sensitivity", "missing --road ROAD.csv");
    if (!vfile) return rbl_cli_usage("sensitivity", "missing --vehicle V.yaml");
    if (!line) line = "fixed";
    int optimised = strcmp(line, "optimised") == 0 || strcmp(line, "optimized") == 0;
    if (!optimised && strcmp(line, "fixed") != 0)
        return rbl_cli_usage("sensitivity", "--line %s: expected fixed or optimised", line);
    if (optimised && rbl_args_get(&a, "path"))
        return rbl_cli_usage("sensitivity", "--path with --line optimised: the line is optimised, not given");
    rbl_jerk_level jerk = RBL_JERK_NONE;
    if (rbl_sim_parse_jerk(rbl_args_get(&a, "jerk"), &jerk) != 0)
        return rbl_cli_usage("sensitivity", "--jerk %s: expected none, long or full", rbl_args_get(&a, "jerk"));
    const char *integ = rbl_args_get(&a, "integrator");
    if (integ && strcmp(integ, "grid") != 0 && strcmp(integ, "cvode") != 0)
        return rbl_cli_usage("sensitivity", "--integrator %s: expected grid or cvode", integ);
    double step, jobs, tol, maxit;
    if (rbl_args_double(&a, "step", 1.0, 0.05, 20.0, &step, &err) || rbl_args_double(&a, "jobs", 0, 1, 4096, &jobs, &err) ||
        rbl_args_double(&a, "tol", 1e-5, 0.0, 0.5, &tol, &err) ||
        rbl_args_double(&a, "max-iter", 200, 0, 100000, &maxit, &err))
        return rbl_cli_fail(&err);
    rbl_plot_format pf;
    if (rbl_cli_plot_format(&a, "sensitivity", &pf)) return 2;
    /* the parameters, their steps and the laps to run */
    rbl_vehicle_def vdef;
    if (rbl_vehicle_def_load(vfile, &vdef, &err)) return rbl_cli_fail(&err);
    param ps[MAX_KEYS], plan[MAX_KEYS];
    size_t n = 0;
    code = list_keys(&a, &vdef, optimised, ps, &n);
    if (code < 0) code = plan_steps(&a, &vdef, vfile, ps, n, &err);
    rbl_vehicle_def_free(&vdef);
    if (code >= 0) return code;
    rbl_sweep_def d;
    if (make_def(&a, ps, n, &d, plan) >= 0) return 1;
    d.levels[0] = jerk;
    d.lines[0] = optimised ? RBL_LINE_OPTIMISED : RBL_LINE_FIXED;
    d.integrator = integ && strcmp(integ, "cvode") == 0 ? RBL_INTEGRATOR_CVODE : RBL_INTEGRATOR_GRID;
    d.step = step;
    d.tolerance = tol;
    d.max_iterations = (int)maxit;
    rbl_sweep *sw = NULL;
    rbl_status st = rbl_sweep_create(&d, vfile, &sw, &err);
    rbl_sweep_def_free(&d);
    if (st) return rbl_cli_fail(&err);
    /* the base line first (re-optimised lines start from it), then every lap */
    size_t count = rbl_sweep_case_count(sw), base = rbl_sweep_case_base(sw, 0);
    sens s = {n, calloc(count, sizeof(double)), 0, count, rbl_cli_tty(), rbl_args_flag(&a, "quiet")};
    size_t *ids = malloc(count * sizeof *ids);
    if (!s.lap || !ids) st = rbl_error_set(&err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    for (size_t k = 0; ids && k < count; ++k) ids[k] = k;
    if (!st && base != SIZE_MAX) {
        if (!s.quiet) fprintf(stderr, "ribbonlap sensitivity: optimising the line of the file's vehicle\n");
        st = rbl_sweep_bases(sw, &base, 1, 1, &err);
    }
    rbl_sweep_hooks hooks = {on_row, NULL, &s, 0.05};
    if (!st) st = rbl_sweep_run(sw, ids, count, (int)jobs, NULL, &hooks, &err);
    if (!s.quiet && s.tty) fprintf(stderr, "\n");
    code = st ? rbl_cli_fail(&err) : 0;
    if (!code) {
        differences(plan, n, s.lap);
        code = report(&a, plan, n, s.lap[0], optimised ? "optimised" : "fixed", &err);
    }
    if (!code) code = tornado(&a, plan, n, s.lap[0], optimised ? "optimised" : "fixed", &err);
    free(ids);
    free(s.lap);
    rbl_sweep_destroy(sw);
    return code;
}
