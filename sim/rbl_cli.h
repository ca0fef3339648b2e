/* The ribbonlap command-line program: shared helpers of the subcommands (option parsing, error output). */
#ifndef RBL_CLI_H
#define RBL_CLI_H

#include <stddef.h>

#include "rbl_plot.h"
#include "rbl_status.h"
#include "rbl_time.h"

/* A parsed command line: options "--name value" or "--name" (flags), repeated options kept in order, and
 * positional arguments. */
#define RBL_CLI_MAX 64
typedef struct rbl_args {
    int count;
    const char *name[RBL_CLI_MAX];  /* option name without dashes, or NULL for a positional */
    const char *value[RBL_CLI_MAX]; /* value, or NULL for a flag */
    int used[RBL_CLI_MAX];
} rbl_args;

/* Option specification: names taking a value, and flags; unknown options are a usage error. */
typedef struct rbl_optspec {
    const char *const *with_value; /* NULL-terminated */
    const char *const *flags;      /* NULL-terminated */
} rbl_optspec;

rbl_status rbl_args_parse(int argc, char **argv, const rbl_optspec *spec, rbl_args *args, rbl_error *err);
const char *rbl_args_get(const rbl_args *a, const char *name);            /* last value or NULL */
int rbl_args_flag(const rbl_args *a, const char *name);                    /* 1 if present */
int rbl_args_all(const rbl_args *a, const char *name, const char **out, int max); /* every value, in order */
int rbl_args_positional(const rbl_args *a, const char **out, int max);
rbl_status rbl_args_double(const rbl_args *a, const char *name, double def, double lo, double hi, double *out,
                           rbl_error *err);

/* The common start of a command: parse argv against the option names (NULL-terminated lists), print help
 * for --help. Returns -1 to go on, else the exit code to return (0 after --help, 2 on a usage error). */
int rbl_cli_begin(int argc, char **argv, const char *const *with_value, const char *const *flags, const char *help,
                  rbl_args *args, rbl_error *err);

/* --plot-format png|svg|pdf (default png) into *format; returns 0, or prints the usage error for cmd and
 * returns 2. */
int rbl_cli_plot_format(const rbl_args *args, const char *cmd, rbl_plot_format *format);

/* --units kmh|si (default kmh: km/h and g; si: m/s and m/s^2) into *units; returns 0, or prints the usage error
 * for cmd and returns 2. */
int rbl_cli_units(const rbl_args *args, const char *cmd, rbl_units *units);

/* --report FILE (.pdf or .html) into *path (NULL when absent); returns 0, or prints the usage error and returns 2. */
int rbl_cli_report(const rbl_args *args, const char *cmd, const char **path);

/* The command's files, for rbl_cli_io: options naming input files, output files and output folders
 * (NULL-terminated lists, each may be NULL), and whether positional arguments are input files. */
typedef struct rbl_cli_files {
    const char *const *inputs;
    const char *const *outputs;
    const char *const *folders;
    int positional_inputs;
} rbl_cli_files;

/* The output transaction of the command (base/rbl_output.h), before any work: registers every input and
 * output option present in args, checks them (an output naming an input or another output, a missing
 * folder, a folder naming a file: a one-line error naming option and path), and replaces each output's value
 * in args by its staging path, so that the command writes there. The outputs are put in place together by
 * rbl_cli_finish when the command succeeds, and removed otherwise. Returns -1 to go on, else the exit code
 * (2, the error printed). */
int rbl_cli_io(rbl_args *args, const rbl_cli_files *files);

/* The original value of an output option after rbl_cli_io replaced it by a staging path (for messages and
 * for names derived from it), or the value itself when it is not an output. */
const char *rbl_cli_target(const char *value);

/* End of a command (main.c): commit the outputs when code is 0, 3 (check found a contact: its summary is
 * still written) or 130 (an interrupted sweep keeps the lines it finished; its table, not written, is not
 * created), remove them otherwise. Returns code, or the exit code of a failed commit. */
int rbl_cli_finish(int code);

/* Print "ribbonlap: <one line>" for err to stderr and return its exit code. */
int rbl_cli_fail(const rbl_error *err);
/* A usage error for command cmd. */
int rbl_cli_usage(const char *cmd, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* A command that takes options only: a stray positional argument (a forgotten option name, "lap road.csv") is a
 * usage error naming it, printed; returns 2 then, else -1. */
int rbl_cli_no_positional(const rbl_args *args, const char *cmd);

/* 1 when stderr is a terminal (progress output). */
int rbl_cli_tty(void);

/* The subcommands. */
int rbl_cmd_road(int argc, char **argv);
int rbl_cmd_road_compare(int argc, char **argv); /* road compare (sim/cmd_road_compare.c) */
int rbl_cmd_envelope(int argc, char **argv);
int rbl_cmd_lap(int argc, char **argv);
int rbl_cmd_crosscheck(int argc, char **argv);
int rbl_cmd_optimize(int argc, char **argv);
int rbl_cmd_check(int argc, char **argv);
int rbl_cmd_bench(int argc, char **argv);
int rbl_cmd_study(int argc, char **argv);
int rbl_cmd_telemetry(int argc, char **argv);
int rbl_cmd_sweep(int argc, char **argv);
int rbl_cmd_sensitivity(int argc, char **argv);
/* bench --sweep: per-case cost and the speed-up from 1 to 2 workers (sim/cmd_sweep.c) */
int rbl_bench_sweep(const char *examples_dir, int repeat);
int rbl_cmd_serve(int argc, char **argv);

#endif
