/* ribbonlap: minimum lap time of a racing motorcycle on a 3D ribbon road. Subcommand dispatch. */
#include <stdio.h>
#include <string.h>

#include "rbl_cli.h"

#ifndef RBL_VERSION
#define RBL_VERSION "0.0.0"
#endif

typedef struct command {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *summary;
} command;

static const command commands[] = {
    {"road", rbl_cmd_road, "build a 3D (or flat) ribbon road from track edges; show a ribbon's summary"},
    {"envelope", rbl_cmd_envelope, "query a vehicle's g-g-g envelope, export its polar table and plot"},
#ifdef RBL_HAVE_PROFILE
    {"lap", rbl_cmd_lap, "jerk-limited QSS lap on a fixed path (centreline, path file, TUM line)"},
    {"crosscheck", rbl_cmd_crosscheck, "an optimal-control result against the QSS on its own path: times, speeds, apexes"},
#endif
#ifdef RBL_HAVE_OPTIMIZE
    {"optimize", rbl_cmd_optimize, "optimise the racing line over the ribbon"},
    {"check", rbl_cmd_check, "check a path against the track boundaries (FCL)"},
#endif
#ifdef RBL_HAVE_OPTIMIZE
    {"telemetry", rbl_cmd_telemetry, "align logged laps to the track; time differences, segments, sectors"},
    {"sweep", rbl_cmd_sweep, "many laps from a spec: circuits x vehicles x parameters x Levels, all cores or MPI"},
    {"sensitivity", rbl_cmd_sensitivity, "lap-time change per step of every vehicle parameter; table and tornado plot"},
    {"study", rbl_cmd_study, "the same vehicle on several road models of one track (2D vs 3D), aligned by distance"},
#endif
#ifdef RBL_HAVE_SERVE
    {"serve", rbl_cmd_serve, "a local web page that re-runs the lap as you change the bike, the road or the line"},
#endif
#ifdef RBL_HAVE_BENCH
    {"bench", rbl_cmd_bench, "time road build, envelope, laps and optimisation on the bundled data"},
#endif
};

static void usage(FILE *f) {
    fprintf(f, "usage: ribbonlap <command> [options]\n\n"
               "Estimate the minimum lap time of a racing motorcycle (or any g-g-g vehicle) on a 3D track.\n\n"
               "commands:\n");
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; ++i)
        fprintf(f, "  %-10s %s\n", commands[i].name, commands[i].summary);
    fprintf(f, "\n'ribbonlap <command> --help' describes a command. --version prints the version.\n"
               "Exit codes: 0 success, 2 bad input or usage, 1 internal failure.\n");
}

int main(int argc, char **argv) {
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    if (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0 || strcmp(argv[1], "help") == 0) {
        usage(stdout);
        return 0;
    }
    if (strcmp(argv[1], "--version") == 0) {
        printf("ribbonlap %s\n", RBL_VERSION);
        return 0;
    }
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; ++i)
        if (strcmp(argv[1], commands[i].name) == 0) return rbl_cli_finish(commands[i].run(argc - 2, argv + 2));
    fprintf(stderr, "ribbonlap: unknown command '%s', expected one of the commands in 'ribbonlap --help'\n", argv[1]);
    return 2;
}
