/* The MPI mode of 'ribbonlap sweep' (rbl_sweep_mpi.h). Only the main thread of each rank calls MPI. */
#define _POSIX_C_SOURCE 200809L
#include <mpi.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_sweep_mpi.h"

enum { TAG_REQUEST = 1, TAG_IDS = 2 };
#define CHUNK_MAX 64

int rbl_mpi_start(int *rank, int *size) {
    int provided;
    if (MPI_Init_thread(NULL, NULL, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) return -1;
    MPI_Comm_rank(MPI_COMM_WORLD, rank);
    MPI_Comm_size(MPI_COMM_WORLD, size);
    return 0;
}

void rbl_mpi_stop(void) { MPI_Finalize(); }
void rbl_mpi_abort(int code) { MPI_Abort(MPI_COMM_WORLD, code); }
void rbl_mpi_bcast_int(int *v) { MPI_Bcast(v, 1, MPI_INT, 0, MPI_COMM_WORLD); }

int rbl_mpi_bcast_ids(size_t **ids, size_t *count) {
    int rank;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    uint64_t n = *count;
    MPI_Bcast(&n, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
    uint64_t *buf = malloc((n ? n : 1) * sizeof *buf);
    if (!buf) return -1;
    if (rank == 0)
        for (uint64_t k = 0; k < n; ++k) buf[k] = (*ids)[k];
    MPI_Bcast(buf, (int)n, MPI_UINT64_T, 0, MPI_COMM_WORLD);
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
    int rank, size;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    /* this rank's share: base lines rank, rank + size, ... of the list */
    size_t *mine = malloc((count ? count : 1) * sizeof *mine), n = 0;
    if (!mine) return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
    for (size_t k = (size_t)rank; k < count; k += (size_t)size) mine[n++] = bases[k];
    rbl_status st = rbl_sweep_bases(sw, mine, n, jobs, err);
    free(mine);
    /* every rank learns whether all succeeded before the lines are broadcast */
    int ok = st == RBL_OK, all_ok = 0;
    MPI_Allreduce(&ok, &all_ok, 1, MPI_INT, MPI_LAND, MPI_COMM_WORLD);
    if (!all_ok)
        return st ? st : rbl_error_set(err, RBL_ERR_NUMERIC, NULL, -1, NULL, "a base line failed on another rank");
    for (size_t k = 0; k < count; ++k) {
        int owner = (int)(k % (size_t)size);
        size_t m = rbl_sweep_base_station_count(sw, bases[k]);
        double *buf = malloc((m ? m : 1) * sizeof *buf);
        if (!buf) return rbl_error_set(err, RBL_ERR_NOMEM, NULL, -1, NULL, "out of memory");
        if (rank == owner) memcpy(buf, rbl_sweep_base_line(sw, bases[k]), m * sizeof *buf);
        MPI_Bcast(buf, (int)m, MPI_DOUBLE, owner, MPI_COMM_WORLD);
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
        int flag = 0;
        MPI_Status status;
        MPI_Iprobe(MPI_ANY_SOURCE, TAG_REQUEST, MPI_COMM_WORLD, &flag, &status);
        if (!flag) break;
        int len = 0;
        MPI_Get_count(&status, MPI_CHAR, &len);
        char *text = malloc((size_t)len + 1);
        if (!text) rbl_mpi_abort(1);
        MPI_Recv(text, len, MPI_CHAR, status.MPI_SOURCE, TAG_REQUEST, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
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
        MPI_Send(out, (int)n, MPI_UINT64_T, status.MPI_SOURCE, TAG_IDS, MPI_COMM_WORLD);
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
        MPI_Send(rows.data, (int)rows.length, MPI_CHAR, 0, TAG_REQUEST, MPI_COMM_WORLD);
        rows.length = 0;
        rows.data[0] = '\0';
        uint64_t ids[CHUNK_MAX];
        MPI_Status status;
        int n = 0;
        MPI_Recv(ids, CHUNK_MAX, MPI_UINT64_T, 0, TAG_IDS, MPI_COMM_WORLD, &status);
        MPI_Get_count(&status, MPI_UINT64_T, &n);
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
