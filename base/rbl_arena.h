/* A bump allocator for per-run scratch memory: one block allocated up front, carved into aligned pieces,
 * released all at once by a reset. Used by the profile and optimiser workspaces so that a lap allocates
 * nothing once its workspace exists. */
#ifndef RBL_ARENA_H
#define RBL_ARENA_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* An arena: a caller-owned struct (rbl_arena_init fills it, rbl_arena_free releases its block). One thread
 * at a time. */
typedef struct rbl_arena {
    unsigned char *base; /* owned block */
    size_t capacity;     /* bytes */
    size_t used;         /* bytes handed out */
    size_t peak;         /* largest used since creation */
} rbl_arena;

/* Allocate the arena's block of capacity bytes (arena is overwritten); returns 0 on success, -1 when out of
 * memory (then the arena is zeroed). */
int rbl_arena_init(rbl_arena *arena, size_t capacity);

/* Free the block and zero the arena. arena may be NULL; safe on a zeroed arena. Every piece handed out
 * becomes invalid. */
void rbl_arena_free(rbl_arena *arena);

/* An uninitialised piece of size bytes aligned to 16, valid until the arena is rewound past it or freed;
 * NULL when the arena is full (nothing is allocated from the system). */
void *rbl_arena_alloc(rbl_arena *arena, size_t size);

/* Like rbl_arena_alloc for count doubles, zero-filled; NULL when the arena is full. */
double *rbl_arena_doubles(rbl_arena *arena, size_t count);

/* The arena's current fill, to rewind to later. */
size_t rbl_arena_mark(const rbl_arena *arena);
/* Release everything allocated after mark (a value of rbl_arena_mark); a mark beyond the current fill is
 * ignored. */
void rbl_arena_rewind(rbl_arena *arena, size_t mark);

#ifdef __cplusplus
}
#endif
#endif
