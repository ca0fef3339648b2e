/* libribbonlap-mpi.so: the MPI mode's plugin (rbl_sweep_mpi.h). It links OpenMPI and offers the sweep's
 * few operations on bytes; it needs nothing from ribbonlap. Only the main thread of each rank calls it. */
#include <mpi.h>
#include <stddef.h>

#include "rbl_mpi_api.h"

static int start(int *rank, int *size) {
    int provided;
    if (MPI_Init_thread(NULL, NULL, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS) return -1;
    MPI_Comm_rank(MPI_COMM_WORLD, rank);
    MPI_Comm_size(MPI_COMM_WORLD, size);
    return 0;
}

static void stop(void) { MPI_Finalize(); }
static void abort_all(int code) { MPI_Abort(MPI_COMM_WORLD, code); }
static void bcast(void *buf, size_t bytes, int root) { MPI_Bcast(buf, (int)bytes, MPI_BYTE, root, MPI_COMM_WORLD); }

static int all_true(int value) {
    int all = 0;
    MPI_Allreduce(&value, &all, 1, MPI_INT, MPI_LAND, MPI_COMM_WORLD);
    return all;
}

static int probe(int tag, int *source, int *bytes) {
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(MPI_ANY_SOURCE, tag, MPI_COMM_WORLD, &flag, &status);
    if (!flag) return 0;
    *source = status.MPI_SOURCE;
    MPI_Get_count(&status, MPI_BYTE, bytes);
    return 1;
}

static int recv(void *buf, int bytes, int source, int tag) {
    MPI_Status status;
    int got = 0;
    MPI_Recv(buf, bytes, MPI_BYTE, source, tag, MPI_COMM_WORLD, &status);
    MPI_Get_count(&status, MPI_BYTE, &got);
    return got;
}

static void send(const void *buf, int bytes, int dest, int tag) {
    MPI_Send(buf, bytes, MPI_BYTE, dest, tag, MPI_COMM_WORLD);
}

/* The entry point the CLI looks up (rbl_plugin_table). */
const rbl_mpi_api *rbl_mpi_plugin(void);

const rbl_mpi_api *rbl_mpi_plugin(void) {
    static const rbl_mpi_api api = {RBL_MPI_ABI, start, stop, abort_all, bcast, all_true, probe, recv, send};
    return &api;
}
