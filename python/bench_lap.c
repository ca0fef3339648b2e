/* The C side of python/bench.py: REPS laps, each timed, and the median seconds per call, either through one
 * ribbonlap_session (MODE "session": the call the Python package makes, one workspace for every lap) or
 * through the one-shot ribbonlap_lap (MODE "lap": a workspace per lap). Each result is destroyed before the next
 * lap, except with MODE "session-hold": one session, each result destroyed after the next lap is made (as
 * 'res = ribbonlap.lap(...)' in a Python loop holds the previous result during the call).
 * CLOCK "cpu" times each lap in the thread's CPU time (not counting the time other processes of a loaded machine
 * take from it), else in wall-clock time.
 * usage: bench_lap RIBBON.csv VEHICLE.yaml JERK(0-2) INTEGRATOR(0-1) REPS session|session-hold|lap [wall|cpu] */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <ribbonlap/ribbonlap.h>

static clockid_t clock_id = CLOCK_MONOTONIC;

static double now(void) {
    struct timespec t;
    clock_gettime(clock_id, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv) {
    if ((argc != 7 && argc != 8) || (strcmp(argv[6], "session") != 0 && strcmp(argv[6], "session-hold") != 0 &&
                      strcmp(argv[6], "lap") != 0)) {
        fprintf(stderr, "usage: %s RIBBON.csv VEHICLE.yaml JERK INTEGRATOR REPS session|session-hold|lap [wall|cpu]\n",
                argv[0]);
        return 2;
    }
    if (argc == 8 && strcmp(argv[7], "cpu") == 0) clock_id = CLOCK_THREAD_CPUTIME_ID;
    ribbonlap_error e;
    ribbonlap_road *road = NULL;
    ribbonlap_vehicle *veh = NULL;
    if (ribbonlap_road_read(argv[1], &road, &e) || ribbonlap_vehicle_load(argv[2], NULL, 0, &veh, &e)) {
        fprintf(stderr, "bench_lap: %s\n", e.message);
        return e.exit_code;
    }
    ribbonlap_lap_options o = ribbonlap_lap_options_default();
    o.jerk = (ribbonlap_jerk)atoi(argv[3]);
    o.integrator = (ribbonlap_integrator)atoi(argv[4]);
    int reps = atoi(argv[5]), session = strcmp(argv[6], "lap") != 0, hold = strcmp(argv[6], "session-hold") == 0;
    ribbonlap_result *held = NULL;
    ribbonlap_session *ses = NULL;
    if (session && ribbonlap_session_create(road, veh, &o, &ses, &e)) {
        fprintf(stderr, "bench_lap: %s\n", e.message);
        return e.exit_code;
    }
    double *t = malloc((size_t)(reps > 0 ? reps : 1) * sizeof *t), lap_time = 0.0;
    for (int k = 0; k < reps; ++k) {
        /* the same work as one Python call: the lap, its result, and freeing it */
        double t0 = now();
        ribbonlap_result *r = NULL;
        if (session ? ribbonlap_session_lap(ses, NULL, &r, &e) : ribbonlap_lap(road, veh, NULL, &o, &r, &e)) {
            fprintf(stderr, "bench_lap: %s\n", e.message);
            return e.exit_code;
        }
        lap_time = ribbonlap_result_lap_time(r);
        if (hold) {
            /* the previous result goes once the new one exists */
            ribbonlap_result_destroy(held);
            held = r;
        } else {
            ribbonlap_result_destroy(r);
        }
        t[k] = now() - t0;
    }
    qsort(t, (size_t)reps, sizeof *t, cmp);
    printf("%.9f %.9f\n", t[reps / 2], lap_time);
    free(t);
    ribbonlap_result_destroy(held);
    ribbonlap_session_destroy(ses);
    ribbonlap_vehicle_destroy(veh);
    ribbonlap_road_destroy(road);
    return 0;
}
