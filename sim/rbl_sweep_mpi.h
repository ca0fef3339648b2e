/* The MPI mode of 'ribbonlap sweep' (CLI only; built when CMake finds MPI: RBL_HAVE_MPI).
 *
 * Every rank compiles the sweep itself (same spec, same roads). Rank 0 decides what is pending (resumption,
 * shard) and tells the others; the base lines are computed rank by rank (line k on rank k mod size) and
 * broadcast; then rank 0 hands out chunks of case ids on request (guided: a quarter of what is left per
 * worker, at most 64), writes every row, and runs its own worker threads; the other ranks run one case
 * at a time and send their rows back with their next request. */
#ifndef RBL_SWEEP_MPI_H
#define RBL_SWEEP_MPI_H

#include <stddef.h>

#include "rbl_mpi_api.h"
#include "rbl_sweep.h"

/* 1 when this process was started by mpirun/mpiexec (OpenMPI's or a PMI launcher's environment). */
int rbl_mpi_launched(void);

#ifdef RBL_HAVE_MPI
/* Load the MPI plugin and MPI_Init_thread (funnelled: only the calling thread talks MPI); rank and size of
 * the world. A missing plugin is an RBL_ERR_USAGE naming it; a failed MPI_Init an RBL_ERR_INTERNAL. */
rbl_status rbl_mpi_start(int *rank, int *size, rbl_error *err);
void rbl_mpi_stop(void);
void rbl_mpi_abort(int code);
/* Rank 0's value of *v on every rank. */
void rbl_mpi_bcast_int(int *v);
/* Rank 0's list of ids on every rank (*ids malloc'd on the others; rank 0's own list kept). */
int rbl_mpi_bcast_ids(size_t **ids, size_t *count);
/* Compute the base lines bases[count] across the ranks (jobs threads each) and give every rank all of them. */
rbl_status rbl_mpi_share_bases(rbl_sweep *sw, const size_t *bases, size_t count, int jobs, rbl_error *err);

/* Rank 0: the poll hook that serves the other ranks; ctx is an rbl_mpi_dispatch. */
typedef struct rbl_mpi_dispatch {
    int size;              /* ranks */
    int active;            /* other ranks not yet told to stop */
    int workers;           /* all workers of all ranks (for the chunk size) */
    void (*row)(void *ctx, size_t id, const char *line); /* where remote rows go */
    void *row_ctx;
    int stopping;          /* 1: hand out nothing more */
} rbl_mpi_dispatch;
int rbl_mpi_dispatch_poll(rbl_mpi_dispatch *d, rbl_sweep_queue *q);

/* Ranks > 0: request, run and return chunks until rank 0 has nothing left. */
rbl_status rbl_mpi_work(const rbl_sweep *sw, const char *lines_dir, rbl_error *err);
#endif

#endif
