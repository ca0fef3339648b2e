/* A bump allocator for per-run scratch memory: one block allocated up front, carved into aligned pieces,
 * released all at once by a reset. Used by the profile and optimiser workspaces so that a lap allocates
 * nothing once its workspace exists. */
#ifndef RBL_ARENA_H
#define RBL_ARENA_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct rbl_arena {
    unsigned char *base; /* owned block */
    size_t capacity;     /* bytes */
    size_t used;         /* bytes handed out */
    size_t peak;         /* largest used since creation */
} rbl_arena;

/* Allocate a block of capacity bytes; returns 0 on success, -1 when out of memory. */
int rbl_arena_init(rbl_arena *arena, size_t capacity);

/* Free the block. Safe on a zeroed arena. */
void rbl_arena_free(rbl_arena *arena);

/* An uninitialised piece of size bytes aligned to 16, or NULL when the arena is full. */
void *rbl_arena_alloc(rbl_arena *arena, size_t size);

/* Like rbl_arena_alloc for count doubles, zero-filled. */
double *rbl_arena_doubles(rbl_arena *arena, size_t count);

/* Mark and rewind: everything allocated after the mark is released. */
size_t rbl_arena_mark(const rbl_arena *arena);
void rbl_arena_rewind(rbl_arena *arena, size_t mark);

#ifdef __cplusplus
}
#endif
#endif
