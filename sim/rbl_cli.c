#define _POSIX_C_SOURCE 200809L
#include "rbl_cli.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "rbl_csv.h"
#include "rbl_plot.h"
#include "rbl_report.h"

static int in_list(const char *const *list, const char *name) {
    if (!list) return 0;
    for (; *list; ++list)
        if (strcmp(*list, name) == 0) return 1;
    return 0;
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
    if (s && !rbl_report_path_ok(s)) return rbl_cli_usage(cmd, "--report %s: expected a file name ending in .pdf or .html", s);
    *path = s;
    return 0;
}
