#define _POSIX_C_SOURCE 200809L
#include "rbl_cli.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "rbl_csv.h"
#include "rbl_output.h"
#include "rbl_plot.h"
#include "rbl_report.h"

static int in_list(const char *const *list, const char *name) {
    if (!list) return 0;
    for (; *list; ++list)
        if (strcmp(*list, name) == 0) return 1;
    return 0;
}

/* Levenshtein distance between a and b (each at most 63 characters; longer: a large number) */
static int edit_distance(const char *a, const char *b) {
    size_t na = strlen(a), nb = strlen(b);
    if (na > 63 || nb > 63) return 1000;
    int row[64];
    for (size_t j = 0; j <= nb; ++j) row[j] = (int)j;
    for (size_t i = 1; i <= na; ++i) {
        int diag = row[0];
        row[0] = (int)i;
        for (size_t j = 1; j <= nb; ++j) {
            int up = row[j], best = diag + (a[i - 1] != b[j - 1]);
            if (up + 1 < best) best = up + 1;
            if (row[j - 1] + 1 < best) best = row[j - 1] + 1;
            diag = up;
            row[j] = best;
        }
    }
    return row[nb];
}

/* The option of spec closest to name by edit distance, when it is close enough to be a slip (at most 2 edits,
 * and fewer than half the name's length), else NULL: "--multistart" suggests "multi-start" */
static const char *closest_option(const rbl_optspec *spec, const char *name) {
    const char *best = NULL;
    int bd = 3;
    const char *const *lists[2] = {spec->with_value, spec->flags};
    for (int l = 0; l < 2; ++l)
        for (const char *const *o = lists[l]; o && *o; ++o) {
            int d = edit_distance(name, *o);
            if (d < bd && 2 * d < (int)strlen(name)) {
                bd = d;
                best = *o;
            }
        }
    return best;
}

rbl_status rbl_args_parse(int argc, char **argv, const rbl_optspec *spec, rbl_args *a, rbl_error *err) {
    memset(a, 0, sizeof *a);
    for (int i = 0; i < argc; ++i) {
        const char *s = argv[i];
        if (a->count >= RBL_CLI_MAX)
            return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "fewer arguments", "too many arguments");
        if (s[0] == '-' && s[1] != '\0' && !(s[1] >= '0' && s[1] <= '9')) {
            const char *name = s + (s[1] == '-' ? 2 : 1);
            if (strcmp(s, "-o") == 0) name = "o";
            if (in_list(spec->with_value, name)) {
                if (i + 1 >= argc)
                    return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "a value after it", "option %s needs a value", s);
                a->name[a->count] = name;
                a->value[a->count] = argv[++i];
                ++a->count;
            } else if (in_list(spec->flags, name)) {
                a->name[a->count] = name;
                a->value[a->count] = NULL;
                ++a->count;
            } else {
                const char *near = closest_option(spec, name);
                if (near)
                    return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "an option listed by --help",
                                         "unknown option %s (did you mean %s%s?)", s, strcmp(near, "o") ? "--" : "-", near);
                return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, "an option listed by --help", "unknown option %s", s);
            }
        } else {
            a->name[a->count] = NULL;
            a->value[a->count] = s;
            ++a->count;
        }
    }
    return RBL_OK;
}

const char *rbl_args_get(const rbl_args *a, const char *name) {
    const char *v = NULL;
    for (int i = 0; i < a->count; ++i)
        if (a->name[i] && strcmp(a->name[i], name) == 0) v = a->value[i];
    return v;
}

int rbl_args_flag(const rbl_args *a, const char *name) {
    for (int i = 0; i < a->count; ++i)
        if (a->name[i] && strcmp(a->name[i], name) == 0) return 1;
    return 0;
}

int rbl_args_all(const rbl_args *a, const char *name, const char **out, int max) {
    int k = 0;
    for (int i = 0; i < a->count && k < max; ++i)
        if (a->name[i] && strcmp(a->name[i], name) == 0) out[k++] = a->value[i];
    return k;
}

int rbl_args_positional(const rbl_args *a, const char **out, int max) {
    int k = 0;
    for (int i = 0; i < a->count && k < max; ++i)
        if (!a->name[i]) out[k++] = a->value[i];
    return k;
}

rbl_status rbl_args_double(const rbl_args *a, const char *name, double def, double lo, double hi, double *out,
                           rbl_error *err) {
    const char *v = rbl_args_get(a, name);
    if (!v) {
        *out = def;
        return RBL_OK;
    }
    double d;
    if (rbl_parse_double(v, &d) != 0 || d < lo || d > hi) {
        char exp[96];
        snprintf(exp, sizeof exp, "a number in [%g, %g]", lo, hi);
        return rbl_error_set(err, RBL_ERR_USAGE, NULL, -1, exp, "--%s %s", name, v);
    }
    *out = d;
    return RBL_OK;
}

int rbl_cli_fail(const rbl_error *err) {
    char line[1600];
    rbl_error_format(err, line, sizeof line);
    fprintf(stderr, "ribbonlap: %s\n", line);
    return rbl_status_exit_code(err->status);
}

int rbl_cli_usage(const char *cmd, const char *fmt, ...) {
    char msg[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    fprintf(stderr, "ribbonlap %s: %s (see 'ribbonlap %s --help')\n", cmd, msg, cmd);
    return 2;
}

int rbl_cli_tty(void) { return isatty(2); }

int rbl_cli_no_positional(const rbl_args *a, const char *cmd) {
    const char *pos[1];
    if (rbl_args_positional(a, pos, 1) == 0) return -1;
    return rbl_cli_usage(cmd, "unexpected argument '%s': this command takes options only", pos[0]);
}

int rbl_cli_begin(int argc, char **argv, const char *const *with_value, const char *const *flags, const char *help,
                  rbl_args *args, rbl_error *err) {
    rbl_optspec spec = {with_value, flags};
    rbl_error_clear(err);
    if (rbl_args_parse(argc, argv, &spec, args, err)) return rbl_cli_fail(err);
    if (rbl_args_flag(args, "help")) {
        fputs(help, stdout);
        return 0;
    }
    return -1;
}

int rbl_cli_plot_format(const rbl_args *args, const char *cmd, rbl_plot_format *format) {
    rbl_plot_format f = RBL_PLOT_PNG;
    const char *s = rbl_args_get(args, "plot-format");
    if (s && rbl_plot_format_parse(s, &f) != 0)
        return rbl_cli_usage(cmd, "--plot-format %s: expected png, svg or pdf", s);
    *format = f;
    return 0;
}

int rbl_cli_units(const rbl_args *args, const char *cmd, rbl_units *units) {
    rbl_units u = RBL_UNITS_KMH;
    const char *s = rbl_args_get(args, "units");
    if (s && rbl_units_parse(s, &u) != 0) return rbl_cli_usage(cmd, "--units %s: expected kmh or si", s);
    *units = u;
    return 0;
}

int rbl_cli_report(const rbl_args *args, const char *cmd, const char **path) {
    const char *s = rbl_args_get(args, "report");
    /* the name as given (s may be the staging path of rbl_cli_io, which keeps the extension of a file) */
    const char *given_name = rbl_cli_target(s);
    if (s && !rbl_report_path_ok(given_name))
        return rbl_cli_usage(cmd, "--report %s: expected a file name ending in .pdf or .html", given_name);
    *path = s;
    return 0;
}

/* ---- the output transaction of the running command ---- */

/* The CLI runs one command per process: its transaction lives here, committed or removed by rbl_cli_finish.
 * staged[i] / given[i]: the staging path that replaced argument i and what the user gave. */
static rbl_output *cli_tx;
static const char *given[RBL_CLI_MAX];
static const char *staged[RBL_CLI_MAX];

/* the option name as the user spells it, for messages */
static void option_label(const char *name, char *out, size_t size) {
    snprintf(out, size, "%s%s", strlen(name) == 1 ? "-" : "--", name);
}

/* index of the last occurrence of option name (the one rbl_args_get returns), or -1 */
static int last_of(const rbl_args *a, const char *name) {
    int k = -1;
    for (int i = 0; i < a->count; ++i)
        if (a->name[i] && strcmp(a->name[i], name) == 0) k = i;
    return k;
}

/* register inputs and outputs of args with tx; slot[i] the output index of argument i (or -1) */
static int register_files(rbl_output *tx, const rbl_args *a, const rbl_cli_files *f, int *slot, rbl_error *err) {
    char label[96];
    int positional = 0;
    for (int i = 0; i < a->count; ++i) {
        slot[i] = -1;
        if (!a->value[i]) continue;
        if (!a->name[i]) {
            snprintf(label, sizeof label, "argument %d", ++positional);
            if (f->positional_inputs && rbl_output_input(tx, label, a->value[i], err)) return -1;
            continue;
        }
        option_label(a->name[i], label, sizeof label);
        if (in_list(f->inputs, a->name[i]) && rbl_output_input(tx, label, a->value[i], err)) return -1;
        int file = in_list(f->outputs, a->name[i]), dir = in_list(f->folders, a->name[i]);
        if ((file || dir) && last_of(a, a->name[i]) == i) {
            slot[i] = rbl_output_add(tx, label, a->value[i], dir);
            if (slot[i] < 0) {
                rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
                return -1;
            }
        }
    }
    return 0;
}

int rbl_cli_io(rbl_args *a, const rbl_cli_files *f) {
    rbl_error err;
    rbl_error_clear(&err);
    rbl_output_destroy(cli_tx);
    cli_tx = rbl_output_create();
    int slot[RBL_CLI_MAX];
    if (!cli_tx) {
        rbl_error_set(&err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
        return rbl_cli_fail(&err);
    }
    if (register_files(cli_tx, a, f, slot, &err) != 0 || rbl_output_begin(cli_tx, &err)) {
        rbl_output_destroy(cli_tx);
        cli_tx = NULL;
        return rbl_cli_fail(&err);
    }
    /* the command writes the staging paths; messages and derived names ask rbl_cli_target */
    for (int i = 0; i < a->count; ++i) {
        given[i] = staged[i] = NULL;
        if (slot[i] < 0) continue;
        given[i] = a->value[i];
        staged[i] = a->value[i] = rbl_output_stage(cli_tx, slot[i]);
    }
    return -1;
}

const char *rbl_cli_target(const char *value) {
    if (!value) return NULL;
    for (int i = 0; i < RBL_CLI_MAX; ++i)
        if (staged[i] && strcmp(staged[i], value) == 0) return given[i];
    return value;
}

int rbl_cli_finish(int code) {
    if (!cli_tx) return code;
    rbl_error err;
    rbl_error_clear(&err);
    if (code == 0 || code == 3 || code == 130) {
        fflush(stdout);
        if (rbl_output_commit(cli_tx, &err)) code = rbl_cli_fail(&err);
    }
    rbl_output_destroy(cli_tx);
    cli_tx = NULL;
    for (int i = 0; i < RBL_CLI_MAX; ++i) given[i] = staged[i] = NULL;
    return code;
}
