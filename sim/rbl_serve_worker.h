/* sim/: the preview server's optimiser worker: one background optimisation at a time, in its own thread,
 * with its own vehicle and path (handed over at start and owned by the worker), polled for progress.
 *
 * The worker writes its progress and result under a mutex; the server thread reads them there. The road is
 * only read (it is immutable and shared). An optimisation cannot be interrupted (the optimiser's options have
 * no cancel hook), so stopping waits for it. */
#ifndef RBL_SERVE_WORKER_H
#define RBL_SERVE_WORKER_H

#include <pthread.h>
#include <stddef.h>

#include "rbl_optimize.h"
#include "rbl_serve_buf.h"

typedef enum rbl_worker_state {
    RBL_WORKER_IDLE = 0, /* never started, or its result was loaded */
    RBL_WORKER_RUNNING,
    RBL_WORKER_DONE, /* a result waits to be loaded */
    RBL_WORKER_FAILED
} rbl_worker_state;

#define RBL_WORKER_HISTORY 1024

typedef struct rbl_worker {
    pthread_mutex_t lock;
    pthread_t thread;
    int joinable; /* a thread was started and not joined */
    /* owned inputs of the running job (worker thread only while running) */
    const rbl_road *road;
    rbl_vehicle *vehicle;
    rbl_path *path;
    double *init_n; /* NULL: the options' init */
    rbl_optimize_options options;
    /* shared, under lock */
    rbl_worker_state state;
    size_t road_index; /* the road model the job runs on */
    int jerk;          /* its Level */
    long job;          /* job counter */
    int history_count;
    int history_iteration[RBL_WORKER_HISTORY];
    double history_lap_time[RBL_WORKER_HISTORY], history_step[RBL_WORKER_HISTORY];
    double seconds;
    double *n_out; /* the optimised offsets at the path's stations (internal sign), when DONE */
    size_t n_count;
    rbl_optimize_result result;
    char error[600];
} rbl_worker;

void rbl_worker_init(rbl_worker *w);
/* Waits for a running job, then frees everything it owns. */
void rbl_worker_destroy(rbl_worker *w);

/* Start a job; takes ownership of vehicle, path and init_n (freed by the worker, also on failure). Returns
 * 0, or -1 when a job is running (nothing taken then), -2 when the thread could not start (inputs freed). */
int rbl_worker_start(rbl_worker *w, const rbl_road *road, size_t road_index, rbl_vehicle *vehicle, rbl_path *path,
                     double *init_n, const rbl_optimize_options *options);

/* The progress and result as a JSON object into b. */
void rbl_worker_status_json(rbl_worker *w, rbl_sbuf *b);

/* Take a finished job's offsets (malloc'd, the caller frees them) and its road index; the worker goes back
 * to IDLE. Returns 0, or -1 when there is no result (running, idle or failed). */
int rbl_worker_take(rbl_worker *w, double **n, size_t *count, size_t *road_index, rbl_optimize_result *result);

#endif
