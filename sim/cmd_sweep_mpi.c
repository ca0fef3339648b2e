/* The MPI mode of 'ribbonlap sweep' (rbl_sweep_mpi.h), through the plugin libribbonlap-mpi.so. Only the main
 * thread of each rank calls MPI. */
#define _POSIX_C_SOURCE 200809L
#include <assert.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_plugin.h"
#include "rbl_sweep_mpi.h"

enum { TAG_REQUEST = 1, TAG_IDS = 2 };
#define CHUNK_MAX 64

/* The plugin's table and this rank's place, set by rbl_mpi_start. */
static const rbl_mpi_api *mpi;
static int my_rank, world_size;

static const rbl_mpi_api *M(void) {
    assert(mpi && "rbl_mpi_start first");
    return mpi;
}

rbl_status rbl_mpi_start(int *rank, int *size, rbl_error *err) {
    const void *table = NULL;
    rbl_status st = rbl_plugin_table("mpi", "rbl_mpi_plugin", RBL_MPI_ABI, "the MPI mode of 'sweep' (OpenMPI)", &table, err);
    if (st) return st;
    mpi = table;
    if (mpi->start(rank, size) != 0) return rbl_error_set(err, RBL_ERR_INTERNAL, NULL, -1, NULL, "MPI_Init failed");
    my_rank = *rank;
    world_size = *size;
    return RBL_OK;
}

void rbl_mpi_stop(void) { M()->stop(); }
void rbl_mpi_abort(int code) { M()->abort(code); }
void rbl_mpi_bcast_int(int *v) { M()->bcast(v, sizeof *v, 0); }

int rbl_mpi_bcast_ids(size_t **ids, size_t *count) {
    int rank = my_rank;
    uint64_t n = *count;
    M()->bcast(&n, sizeof n, 0);
    uint64_t *buf = malloc((n ? n : 1) * sizeof *buf);
    if (!buf) return -1;
    if (rank == 0)
        for (uint64_t k = 0; k < n; ++k) buf[k] = (*ids)[k];
    M()->bcast(buf, n * sizeof *buf, 0);
    if (rank != 0) {
        size_t *out = malloc((n ? n : 1) * sizeof *out);
        if (!out) {
            free(buf);
            return -1;
        }
        for (uint64_t k = 0; k < n; ++k) out[k] = (size_t)buf[k];
        *ids = out;
        *count = (size_t)n;
    }
    free(buf);
    return 0;
}

rbl_status rbl_mpi_share_bases(rbl_sweep *sw, const size_t *bases, size_t count, int jobs, rbl_error *err) {
    int rank = my_rank, size = world_size;
    /* this rank's share: base lines rank, rank + size, ... of the list */
    size_t *mine = calloc(count ? count : 1, sizeof *mine), n = 0;
    if (!mine) return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    for (size_t k = (size_t)rank; k < count; k += (size_t)size) mine[n++] = bases[k];
    rbl_status st = rbl_sweep_bases(sw, mine, n, jobs, err);
    free(mine);
    /* every rank learns whether all succeeded before the lines are broadcast */
    int all_ok = M()->all_true(st == RBL_OK);
    if (!all_ok)
        return st ? st : rbl_error_set(err, RBL_ERR_NUMERIC, NULL, -1, NULL, "a base line failed on another rank");
    for (size_t k = 0; k < count; ++k) {
        int owner = (int)(k % (size_t)size);
        size_t m = rbl_sweep_base_station_count(sw, bases[k]);
        double *buf = malloc((m ? m : 1) * sizeof *buf);
        if (!buf) return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
        if (rank == owner) memcpy(buf, rbl_sweep_base_line(sw, bases[k]), m * sizeof *buf);
        M()->bcast(buf, m * sizeof *buf, owner);
        if (rank != owner) st = rbl_sweep_base_set(sw, bases[k], buf, err);
        free(buf);
        if (st) return st;
    }
    return RBL_OK;
}

/* Rows sent back by a rank: lines "id,...", each ending in a newline. */
static void take_rows(rbl_mpi_dispatch *d, char *text) {
    for (char *line = text; *line;) {
        char *end = strchr(line, '\n');
        if (!end) break;
        *end = '\0';
        d->row(d->row_ctx, (size_t)strtoull(line, NULL, 10), line);
        line = end + 1;
    }
}

int rbl_mpi_dispatch_poll(rbl_mpi_dispatch *d, rbl_sweep_queue *q) {
    for (;;) {
        int source = 0, len = 0;
        if (!M()->probe(TAG_REQUEST, &source, &len)) break;
        char *text = malloc((size_t)len + 1);
        if (!text) rbl_mpi_abort(1);
        len = M()->recv(text, len, source, TAG_REQUEST);
        text[len] = '\0';
        take_rows(d, text);
        free(text);
        /* guided chunks: large while much is left, single cases at the end */
        size_t left = rbl_sweep_queue_left(q);
        size_t want = left / (4 * (size_t)(d->workers > 0 ? d->workers : 1));
        want = want < 1 ? 1 : (want > CHUNK_MAX ? CHUNK_MAX : want);
        size_t ids[CHUNK_MAX];
        size_t n = d->stopping ? 0 : rbl_sweep_queue_take(q, want, ids);
        uint64_t out[CHUNK_MAX];
        for (size_t k = 0; k < n; ++k) out[k] = ids[k];
        M()->send(out, (int)(n * sizeof *out), source, TAG_IDS);
        if (n == 0) d->active--;
    }
    return d->active > 0 ? 1 : 0;
}

rbl_status rbl_mpi_work(const rbl_sweep *sw, const char *lines_dir, rbl_error *err) {
    rbl_sweep_worker *w = rbl_sweep_worker_create(sw, lines_dir);
    if (!w) rbl_mpi_abort(1);
    rbl_text rows;
    rbl_text_init(&rows);
    rbl_text_printf(&rows, "%s", "");
    rbl_status st = RBL_OK;
    for (;;) {
        /* the rows of the last chunk go with the request for the next */
        M()->send(rows.data, (int)rows.length, 0, TAG_REQUEST);
        rows.length = 0;
        rows.data[0] = '\0';
        uint64_t ids[CHUNK_MAX];
        int n = M()->recv(ids, (int)sizeof ids, 0, TAG_IDS) / (int)sizeof ids[0];
        if (n == 0) break;
        for (int k = 0; k < n && !st; ++k) {
            rbl_sweep_result res;
            st = rbl_sweep_case_run(w, (size_t)ids[k], &res, err);
            if (!st) {
                rbl_sweep_row(sw, &res, &rows);
                rbl_text_printf(&rows, "\n");
            }
        }
        if (st || rows.failed) break;
    }
    rbl_text_free(&rows);
    rbl_sweep_worker_destroy(w);
    if (st) rbl_mpi_abort(1);
    return st;
}
