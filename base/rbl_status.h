/* Status codes and the error detail shared by every ribbonlap module.
 *
 * Three kinds of failure are kept apart: bad user data returns a status plus an rbl_error naming file, row
 * or station, field, value and expectation; programmer mistakes (a NULL where a pointer is required, a
 * broken invariant) are assertions; numerical events during a lap are counted warnings in the result
 * (rbl_lap.warning_count). The library never prints, exits or aborts. */
#ifndef RBL_STATUS_H
#define RBL_STATUS_H

#ifdef __cplusplus
extern "C" {
#endif

/* The result of every fallible call: RBL_OK (0) or the kind of failure; rbl_status_name prints it. */
typedef enum rbl_status {
    RBL_OK = 0,
    RBL_ERR_IO,         /* file missing, unreadable or unwritable */
    RBL_ERR_FORMAT,     /* malformed content: bad header, bad row, unknown key, wrong type */
    RBL_ERR_VALUE,      /* a value out of its valid range, NaN, unsorted table */
    RBL_ERR_GEOMETRY,   /* an unusable track: crossed edges, too few points, not closed */
    RBL_ERR_INFEASIBLE, /* a vehicle or problem with no admissible solution */
    RBL_ERR_USAGE,      /* bad command-line or API arguments */
    RBL_ERR_NOMEM,      /* allocation failed */
    RBL_ERR_NUMERIC,    /* a solver failed to converge */
    RBL_ERR_INTERNAL,   /* an unexpected failure inside a dependency */
    RBL_STATUS_COUNT    /* the number of codes (not a status) */
} rbl_status;

/* Printable name of a status ("RBL_OK", ...): a static string, never NULL; "RBL_STATUS_UNKNOWN" out of
 * range. */
const char *rbl_status_name(rbl_status status);

/* Process exit code for a status, as the CLI uses it: 0 for RBL_OK, 2 for bad input or usage (I/O, format,
 * value, geometry, infeasible, usage), 1 for an internal failure (memory, numerics, dependency). */
int rbl_status_exit_code(rbl_status status);

/* Error detail filled by any failing call that takes one (a caller-owned struct, usually on the stack).
 * All strings are NUL-terminated, possibly empty, and truncated to their arrays. */
typedef struct rbl_error {
    rbl_status status;  /* the status the call returned */
    char file[512];     /* the file (or input) concerned; empty when none */
    long row;           /* line in that file, from 1 (a CSV header is line 1); a station index for a lap; < 0: none */
    char what[512];     /* what was wrong, naming field and value */
    char expected[256]; /* what was expected; empty if nothing to say */
} rbl_error;

/* Clear an error detail (status RBL_OK, row -1, empty strings). err may be NULL (then nothing happens). */
void rbl_error_clear(rbl_error *err);

/* Fill err (may be NULL: then only the status is returned) and return status, so that a failing function
 * can end with "return rbl_error_set(...)". file and expected may be NULL (empty); what_fmt is a printf
 * format for the "what" text. Strings are copied (truncated to the arrays). */
rbl_status rbl_error_set(rbl_error *err, rbl_status status, const char *file, long row,
                         const char *expected, const char *what_fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 6, 7)))
#endif
    ;

/* The one-line form "<file>:<row>: <what>, expected <expected>" (parts omitted when empty) into buf of
 * size bytes (NUL-terminated, truncated to fit; 1400 bytes hold any message). err may be NULL (an empty
 * line); nothing is written when buf is NULL or size is 0. */
void rbl_error_format(const rbl_error *err, char *buf, unsigned long size);

#ifdef __cplusplus
}
#endif
#endif
