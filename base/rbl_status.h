/* Status codes and the error detail shared by every ribbonlap module.
 *
 * Three kinds of failure are kept apart (docs/STYLE): bad user data returns a status plus an rbl_error
 * naming file, row or station, field, value and expectation; programmer mistakes are assertions; numerical
 * events during a lap are counted warnings in the result. The library never prints. */
#ifndef RBL_STATUS_H
#define RBL_STATUS_H

#ifdef __cplusplus
extern "C" {
#endif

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
    RBL_STATUS_COUNT
} rbl_status;

/* Printable name of a status ("RBL_OK", ...); never NULL, "RBL_STATUS_UNKNOWN" out of range. */
const char *rbl_status_name(rbl_status status);

/* Process exit code for a status: 0 ok, 2 bad input or usage, 1 internal failure. */
int rbl_status_exit_code(rbl_status status);

/* Error detail filled by any failing call that takes one. All strings are NUL-terminated, possibly
 * empty. row < 0 means "no row"; a row counts file lines from 1 (the CSV header is line 1). */
typedef struct rbl_error {
    rbl_status status;
    char file[512];
    long row;
    char what[512];     /* what was wrong, naming field and value */
    char expected[256]; /* what was expected; empty if nothing to say */
} rbl_error;

/* Clear an error detail (status RBL_OK, row -1, empty strings). err may be NULL. */
void rbl_error_clear(rbl_error *err);

/* Fill err (may be NULL) and return status. file may be NULL. what is a printf format. */
rbl_status rbl_error_set(rbl_error *err, rbl_status status, const char *file, long row,
                         const char *expected, const char *what_fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 6, 7)))
#endif
    ;

/* The one-line form "<file>:<row>: <what>, expected <expected>" (parts omitted when empty) into buf. */
void rbl_error_format(const rbl_error *err, char *buf, unsigned long size);

#ifdef __cplusplus
}
#endif
#endif
