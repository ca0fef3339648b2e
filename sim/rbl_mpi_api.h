/* The MPI mode's plugin interface (sim/rbl_mpi_plugin.c, sim/cmd_sweep_mpi.c). */
#ifndef RBL_MPI_API_H
#define RBL_MPI_API_H

#include <stddef.h>

/* MPI through the plugin libribbonlap-mpi.so (sim/rbl_mpi_plugin.c, linked to OpenMPI), as the few
 * operations the sweep needs, on bytes (every rank runs the same build: no conversion between ranks). */
#define RBL_MPI_ABI 1
typedef struct rbl_mpi_api {
    int abi;                                                      /* RBL_MPI_ABI */
    int (*start)(int *rank, int *size);                           /* MPI_Init_thread (funnelled); 0 on success */
    void (*stop)(void);                                           /* MPI_Finalize */
    void (*abort)(int code);                                      /* MPI_Abort on the world */
    void (*bcast)(void *buf, size_t bytes, int root);             /* MPI_Bcast */
    int (*all_true)(int value);                                   /* MPI_Allreduce with MPI_LAND */
    int (*probe)(int tag, int *source, int *bytes);               /* MPI_Iprobe from any source: 1 if one waits */
    int (*recv)(void *buf, int bytes, int source, int tag);       /* MPI_Recv: the bytes received */
    void (*send)(const void *buf, int bytes, int dest, int tag);  /* MPI_Send */
} rbl_mpi_api;

#endif
