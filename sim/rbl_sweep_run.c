/* Running a sweep's cases on threads (rbl_sweep.h): a queue of case ids that workers and other processes
 * take from in order, one workspace per worker, and finished rows handed to the caller's thread. */
#define _GNU_SOURCE
#include <errno.h>
#include <pthread.h>
#include <sched.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "rbl_sweep.h"

/* A finished row waiting for the caller's thread. */
typedef struct done_row {
    size_t id;
    char *line;
} done_row;

/* Design: one mutex guards the pending ids, the finished rows and the run's state; workers hold it only to
 * take an id or to append a row, so cases run without contention. Rows reach the caller's hooks on its own
 * thread, so a writer or an MPI dispatcher there needs no locking of its own. */
struct rbl_sweep_queue {
    pthread_mutex_t mu;
    pthread_cond_t cv;
    const size_t *ids;
    size_t count, next;
    int stop;
    int workers_active;
    done_row *done;
    size_t done_count, done_cap;
    rbl_status fail;
    rbl_error err;
    /* what every worker needs */
    const rbl_sweep *sw;
    const char *lines_dir;
};

size_t rbl_sweep_queue_take(rbl_sweep_queue *q, size_t max, size_t *ids) {
    pthread_mutex_lock(&q->mu);
    size_t n = 0;
    while (!q->stop && q->next < q->count && n < max) ids[n++] = q->ids[q->next++];
    pthread_mutex_unlock(&q->mu);
    return n;
}

size_t rbl_sweep_queue_left(rbl_sweep_queue *q) {
    pthread_mutex_lock(&q->mu);
    size_t n = q->stop ? 0 : q->count - q->next;
    pthread_mutex_unlock(&q->mu);
    return n;
}

int rbl_sweep_cores(void) {
    cpu_set_t set;
    if (sched_getaffinity(0, sizeof set, &set) == 0) {
        int n = CPU_COUNT(&set);
        if (n > 0) return n;
    }
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n > 0 ? (int)n : 1;
}

/* Append a finished row (the lock is held). */
static int push_row(rbl_sweep_queue *q, size_t id, const char *line) {
    if (q->done_count == q->done_cap) {
        size_t cap = q->done_cap ? 2 * q->done_cap : 64;
        done_row *d = realloc(q->done, cap * sizeof *d);
        if (!d) return -1;
        q->done = d;
        q->done_cap = cap;
    }
    char *copy = strdup(line);
    if (!copy) return -1;
    q->done[q->done_count].id = id;
    q->done[q->done_count].line = copy;
    ++q->done_count;
    return 0;
}

static void fail_run(rbl_sweep_queue *q, const rbl_error *e) {
    if (!q->fail) {
        q->fail = e->status ? e->status : RBL_ERR_INTERNAL;
        q->err = *e;
    }
    q->stop = 1;
}

/* A worker: take the next id, run it in its own workspace, hand back the row; until none is left. */
static void *worker_main(void *arg) {
    rbl_sweep_queue *q = arg;
    rbl_sweep_worker *w = rbl_sweep_worker_create(q->sw, q->lines_dir);
    rbl_text t;
    rbl_text_init(&t);
    rbl_error e;
    rbl_error_clear(&e);
    if (!w) rbl_error_set(&e, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory for a sweep worker");
    size_t id;
    while (w && rbl_sweep_queue_take(q, 1, &id) == 1) {
        rbl_sweep_result res;
        if (rbl_sweep_case_run(w, id, &res, &e)) break;
        t.length = 0;
        if (t.data) t.data[0] = '\0';
        rbl_sweep_row(q->sw, &res, &t);
        pthread_mutex_lock(&q->mu);
        int bad = t.failed || push_row(q, id, t.data);
        if (bad) rbl_error_set(&e, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory for a row");
        /* wake the caller's thread only for a batch of rows: it polls at its interval anyway, and a wake-up per
         * row (a case takes ~2 ms) preempts a worker on a machine with as many cores as workers */
        if (bad || q->done_count >= 64) pthread_cond_signal(&q->cv);
        pthread_mutex_unlock(&q->mu);
        if (bad) break;
    }
    pthread_mutex_lock(&q->mu);
    if (e.status) fail_run(q, &e);
    --q->workers_active;
    pthread_cond_signal(&q->cv);
    pthread_mutex_unlock(&q->mu);
    rbl_text_free(&t);
    rbl_sweep_worker_destroy(w);
    return NULL;
}

/* Hand the finished rows to the hook, outside the lock (the lock is held on entry and on return). */
static void drain(rbl_sweep_queue *q, const rbl_sweep_hooks *h) {
    while (q->done_count) {
        done_row *rows = q->done;
        size_t n = q->done_count;
        q->done = NULL;
        q->done_count = q->done_cap = 0;
        pthread_mutex_unlock(&q->mu);
        for (size_t k = 0; k < n; ++k) {
            if (h && h->row) h->row(h->ctx, rows[k].id, rows[k].line);
            free(rows[k].line);
        }
        free(rows);
        pthread_mutex_lock(&q->mu);
    }
}

static void deadline_in(struct timespec *ts, double seconds) {
    clock_gettime(CLOCK_REALTIME, ts);
    long ns = ts->tv_nsec + (long)(seconds * 1e9);
    ts->tv_sec += ns / 1000000000L;
    ts->tv_nsec = ns % 1000000000L;
}

rbl_status rbl_sweep_run(const rbl_sweep *sw, const size_t *ids, size_t count, int jobs, const char *lines_dir,
                         const rbl_sweep_hooks *hooks, rbl_error *err) {
    rbl_sweep_queue q;
    memset(&q, 0, sizeof q);
    pthread_mutex_init(&q.mu, NULL);
    pthread_cond_init(&q.cv, NULL);
    q.ids = ids;
    q.count = count;
    q.sw = sw;
    q.lines_dir = lines_dir;
    if (jobs <= 0) jobs = rbl_sweep_cores();
    if ((size_t)jobs > count) jobs = count ? (int)count : 0;
    pthread_t *threads = calloc(jobs ? (size_t)jobs : 1, sizeof *threads);
    if (!threads) return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    int started = 0;
    pthread_mutex_lock(&q.mu);
    for (; started < jobs; ++started) {
        q.workers_active++;
        if (pthread_create(&threads[started], NULL, worker_main, &q) != 0) {
            q.workers_active--;
            rbl_error e;
            rbl_error_set(&e, RBL_ERR_INTERNAL, NULL, -1, NULL, "cannot start a worker thread");
            fail_run(&q, &e);
            break;
        }
    }
    /* the caller's thread: rows to the hook, the poll hook, until every worker and every remote share is done */
    double interval = hooks && hooks->poll_interval > 0.0 ? hooks->poll_interval : 0.05;
    for (;;) {
        drain(&q, hooks);
        int remote = 0;
        if (hooks && hooks->poll) {
            pthread_mutex_unlock(&q.mu);
            remote = hooks->poll(hooks->ctx, &q);
            pthread_mutex_lock(&q.mu);
            if (remote < 0) q.stop = 1;
        }
        if (q.workers_active == 0 && q.done_count == 0 && remote <= 0) break;
        struct timespec ts;
        deadline_in(&ts, interval);
        if (q.done_count == 0) pthread_cond_timedwait(&q.cv, &q.mu, &ts);
    }
    pthread_mutex_unlock(&q.mu);
    for (int k = 0; k < started; ++k) pthread_join(threads[k], NULL);
    free(threads);
    pthread_mutex_lock(&q.mu);
    drain(&q, hooks);
    pthread_mutex_unlock(&q.mu);
    free(q.done);
    pthread_cond_destroy(&q.cv);
    pthread_mutex_destroy(&q.mu);
    if (q.fail) {
        if (err) *err = q.err;
        return q.fail;
    }
    return RBL_OK;
}

/* ---- base lines in parallel ---- */

typedef struct base_job {
    pthread_mutex_t mu;
    rbl_sweep *sw;
    const size_t *bases;
    size_t count, next;
    rbl_status fail;
    rbl_error err;
} base_job;

static void *base_main(void *arg) {
    base_job *j = arg;
    for (;;) {
        pthread_mutex_lock(&j->mu);
        size_t k = j->fail ? j->count : j->next++;
        pthread_mutex_unlock(&j->mu);
        if (k >= j->count) break;
        rbl_error e;
        rbl_status st = rbl_sweep_base_compute(j->sw, j->bases[k], &e);
        if (st) {
            pthread_mutex_lock(&j->mu);
            if (!j->fail) {
                j->fail = st;
                j->err = e;
            }
            pthread_mutex_unlock(&j->mu);
        }
    }
    return NULL;
}

rbl_status rbl_sweep_bases(rbl_sweep *sw, const size_t *bases, size_t count, int jobs, rbl_error *err) {
    if (count == 0) return RBL_OK;
    base_job j;
    memset(&j, 0, sizeof j);
    pthread_mutex_init(&j.mu, NULL);
    j.sw = sw;
    j.bases = bases;
    j.count = count;
    if (jobs <= 0) jobs = rbl_sweep_cores();
    if ((size_t)jobs > count) jobs = (int)count;
    pthread_t threads[256];
    if (jobs > 256) jobs = 256;
    int started = 0;
    for (; started < jobs; ++started)
        if (pthread_create(&threads[started], NULL, base_main, &j) != 0) break;
    if (started == 0) base_main(&j);
    for (int k = 0; k < started; ++k) pthread_join(threads[k], NULL);
    pthread_mutex_destroy(&j.mu);
    if (j.fail) {
        if (err) *err = j.err;
        return j.fail;
    }
    return RBL_OK;
}
