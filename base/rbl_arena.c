#include "rbl_arena.h"

#include <stdlib.h>
#include <string.h>

int rbl_arena_init(rbl_arena *arena, size_t capacity) {
    memset(arena, 0, sizeof *arena);
    arena->base = malloc(capacity ? capacity : 1);
    if (!arena->base) return -1;
    arena->capacity = capacity;
    return 0;
}

void rbl_arena_free(rbl_arena *arena) {
    if (!arena) return;
    free(arena->base);
    memset(arena, 0, sizeof *arena);
}

void *rbl_arena_alloc(rbl_arena *arena, size_t size) {
    size_t start = (arena->used + 15u) & ~(size_t)15u;
    if (start > arena->capacity || size > arena->capacity - start) return NULL;
    arena->used = start + size;
    if (arena->used > arena->peak) arena->peak = arena->used;
    return arena->base + start;
}

double *rbl_arena_doubles(rbl_arena *arena, size_t count) {
    double *p = rbl_arena_alloc(arena, count * sizeof *p);
    if (p) memset(p, 0, count * sizeof *p);
    return p;
}

size_t rbl_arena_mark(const rbl_arena *arena) { return arena->used; }

void rbl_arena_rewind(rbl_arena *arena, size_t mark) {
    if (mark <= arena->used) arena->used = mark;
}
