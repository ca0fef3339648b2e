#include "rbl_serve_worker.h"

#include <stdlib.h>
#include <string.h>

#include "rbl_sim.h"

void rbl_worker_init(rbl_worker *w) {
    memset(w, 0, sizeof *w);
    pthread_mutex_init(&w->lock, NULL);
}

/* the job's inputs, freed by whoever ends the job */
static void free_inputs(rbl_worker *w) {
    rbl_path_destroy(w->path);
    rbl_vehicle_destroy(w->vehicle);
    free(w->init_n);
    w->path = NULL;
    w->vehicle = NULL;
    w->init_n = NULL;
}

static void join(rbl_worker *w) {
    if (!w->joinable) return;
    pthread_join(w->thread, NULL);
    w->joinable = 0;
}

void rbl_worker_destroy(rbl_worker *w) {
    join(w);
    free_inputs(w);
    free(w->n_out);
    pthread_mutex_destroy(&w->lock);
    memset(w, 0, sizeof *w);
}

/* the optimiser's per-iteration callback: append to the history */
static void progress(void *ctx, int iteration, double lap_time, double step, double seconds) {
    rbl_worker *w = ctx;
    pthread_mutex_lock(&w->lock);
    int k = w->history_count < RBL_WORKER_HISTORY ? w->history_count++ : RBL_WORKER_HISTORY - 1;
    w->history_iteration[k] = iteration;
    w->history_lap_time[k] = lap_time;
    w->history_step[k] = step;
    w->seconds = seconds;
    pthread_mutex_unlock(&w->lock);
}

static void *run(void *arg) {
    rbl_worker *w = arg;
    const rbl_path_stations *st = rbl_path_get(w->path);
    size_t count = st->count;
    double *n = malloc(count * sizeof *n);
    rbl_optimize_result res;
    memset(&res, 0, sizeof res);
    rbl_error err;
    rbl_error_clear(&err);
    rbl_status status = RBL_ERR_NOMEM;
    if (n)
        status = rbl_optimize(w->road, w->vehicle, w->path, w->init_n, &w->options, n, &res, &err);
    else
        rbl_error_set(&err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory for the optimised line");
    /* publish the result, then free the inputs (the worker thread owns them until here) */
    pthread_mutex_lock(&w->lock);
    if (status == RBL_OK) {
        w->state = RBL_WORKER_DONE;
        w->n_out = n;
        w->n_count = count;
        w->result = res;
        w->seconds = res.seconds;
    } else {
        w->state = RBL_WORKER_FAILED;
        rbl_error_format(&err, w->error, sizeof w->error);
        free(n);
    }
    pthread_mutex_unlock(&w->lock);
    return NULL;
}

int rbl_worker_start(rbl_worker *w, const rbl_road *road, size_t road_index, rbl_vehicle *vehicle, rbl_path *path,
                     double *init_n, const rbl_optimize_options *options) {
    pthread_mutex_lock(&w->lock);
    int busy = w->state == RBL_WORKER_RUNNING;
    pthread_mutex_unlock(&w->lock);
    if (busy) return -1;
    /* the previous job has ended: reap its thread and inputs, drop an unloaded result */
    join(w);
    free_inputs(w);
    free(w->n_out);
    w->n_out = NULL;
    w->n_count = 0;
    w->road = road;
    w->vehicle = vehicle;
    w->path = path;
    w->init_n = init_n;
    w->options = *options;
    w->options.progress = progress;
    w->options.progress_ctx = w;
    pthread_mutex_lock(&w->lock);
    w->state = RBL_WORKER_RUNNING;
    w->road_index = road_index;
    w->jerk = (int)options->jerk;
    w->job += 1;
    w->history_count = 0;
    w->seconds = 0.0;
    w->error[0] = '\0';
    memset(&w->result, 0, sizeof w->result);
    pthread_mutex_unlock(&w->lock);
    if (pthread_create(&w->thread, NULL, run, w) != 0) {
        pthread_mutex_lock(&w->lock);
        w->state = RBL_WORKER_FAILED;
        snprintf(w->error, sizeof w->error, "could not start the optimiser thread");
        pthread_mutex_unlock(&w->lock);
        free_inputs(w);
        return -2;
    }
    w->joinable = 1;
    return 0;
}

static const char *state_name(rbl_worker_state s) {
    switch (s) {
    case RBL_WORKER_RUNNING: return "running";
    case RBL_WORKER_DONE: return "done";
    case RBL_WORKER_FAILED: return "failed";
    default: return "idle";
    }
}

void rbl_worker_status_json(rbl_worker *w, rbl_sbuf *b) {
    pthread_mutex_lock(&w->lock);
    rbl_sbuf_printf(b, "{\"state\":\"%s\",\"job\":%ld,\"road\":%zu,\"jerk\":\"%s\",\"max_iterations\":%d,",
                    state_name(w->state), w->job, w->road_index, rbl_sim_jerk_name((rbl_jerk_level)w->jerk),
                    w->options.max_iterations);
    rbl_sbuf_puts(b, "\"seconds\":");
    rbl_sbuf_number(b, w->seconds);
    /* the history: iteration, lap time (s, the objective's: grid, the job's Level), step (m) */
    rbl_sbuf_puts(b, ",\"history\":[");
    for (int k = 0; k < w->history_count; ++k) {
        rbl_sbuf_printf(b, "%s[%d,", k ? "," : "", w->history_iteration[k]);
        rbl_sbuf_number(b, w->history_lap_time[k]);
        rbl_sbuf_puts(b, ",");
        rbl_sbuf_number(b, w->history_step[k]);
        rbl_sbuf_puts(b, "]");
    }
    rbl_sbuf_puts(b, "]");
    if (w->state == RBL_WORKER_DONE) {
        const rbl_optimize_result *r = &w->result;
        rbl_sbuf_puts(b, ",\"result\":{\"lap_time_s\":");
        rbl_sbuf_number(b, r->lap_time);
        rbl_sbuf_puts(b, ",\"init_lap_time_s\":");
        rbl_sbuf_number(b, r->init_lap_time);
        rbl_sbuf_printf(b,
                        ",\"iterations\":%d,\"laps_evaluated\":%ld,\"local_evaluations\":%ld,\"converged\":%s,"
                        "\"stop_reason\":",
                        r->iterations, r->laps_evaluated, r->local_evaluations, r->converged ? "true" : "false");
        rbl_sbuf_json_string(b, r->stop_reason, sizeof r->stop_reason);
        rbl_sbuf_puts(b, "}");
    }
    if (w->state == RBL_WORKER_FAILED) {
        rbl_sbuf_puts(b, ",\"error\":");
        rbl_sbuf_json_string(b, w->error, sizeof w->error);
    }
    rbl_sbuf_puts(b, "}");
    pthread_mutex_unlock(&w->lock);
}

int rbl_worker_take(rbl_worker *w, double **n, size_t *count, size_t *road_index, rbl_optimize_result *result) {
    pthread_mutex_lock(&w->lock);
    int ok = w->state == RBL_WORKER_DONE;
    if (ok) {
        *n = w->n_out;
        *count = w->n_count;
        *road_index = w->road_index;
        *result = w->result;
        w->n_out = NULL;
        w->n_count = 0;
        w->state = RBL_WORKER_IDLE;
    }
    pthread_mutex_unlock(&w->lock);
    if (!ok) return -1;
    join(w);
    free_inputs(w);
    return 0;
}
