/* Shared helpers of the cmocka tests: numeric comparisons that print file:line, both values and the
 * tolerance, and access to the real data in ../shared (tests skip cleanly when it is absent). */
#ifndef RBL_TEST_H
#define RBL_TEST_H

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#ifndef RBL_SHARED_DATA
#define RBL_SHARED_DATA "../shared/data"
#endif
#ifndef RBL_SOURCE_DIR
#define RBL_SOURCE_DIR "."
#endif
#ifndef RBL_TEST_TMP
#define RBL_TEST_TMP "/tmp"
#endif

/* |a - b| <= tol (absolute) */
#define assert_near(a, b, tol) rbl_assert_near((a), (b), (tol), 0, #a, __FILE__, __LINE__)
/* |a - b| <= tol * max(|b|, tiny) (relative) */
#define assert_rel(a, b, tol) rbl_assert_near((a), (b), (tol), 1, #a, __FILE__, __LINE__)

static inline void rbl_assert_near(double a, double b, double tol, int relative, const char *expr, const char *file,
                                   int line) {
    double d = fabs(a - b);
    double lim = relative ? tol * fmax(fabs(b), 1e-300) : tol;
    if (!(d <= lim) || !isfinite(a)) {
        print_error("%s:%d: %s = %.15g, expected %.15g within %s %.3g (difference %.3g)\n", file, line, expr, a, b,
                    relative ? "relative" : "absolute", tol, d);
        _fail(file, line);
    }
}

/* Path to a file in ../shared/data, or skip the test when the folder is absent. */
static inline const char *rbl_shared(const char *rel, char *buf, size_t size) {
    snprintf(buf, size, "%s/%s", RBL_SHARED_DATA, rel);
    if (access(buf, R_OK) != 0) {
        print_message("[  SKIPPED ] %s not found (../shared absent): skipping\n", buf);
        skip();
    }
    return buf;
}

/* A temporary file name under the build tree. */
static inline const char *rbl_tmp(const char *name, char *buf, size_t size) {
    snprintf(buf, size, "%s/%s", RBL_TEST_TMP, name);
    return buf;
}

/* Write a text file (for error-path tests). */
static inline void rbl_write_text(const char *path, const char *text) {
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
}

#endif
