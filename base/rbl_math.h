/* Small numeric helpers shared by the modules (constants and inline functions; nothing to link). */
#ifndef RBL_MATH_H
#define RBL_MATH_H

#ifdef __cplusplus
extern "C" {
#endif

/* pi, to double precision. */
#define RBL_PI 3.14159265358979323846
/* 2 pi, to double precision. */
#define RBL_TWO_PI 6.28318530717958647692

/* A rarely taken path kept out of line (GCC, Clang): inlined into a hot function, its registers are saved and
 * restored on every call of that function. */
#if defined(__GNUC__)
#define RBL_NOINLINE __attribute__((noinline))
#else
#define RBL_NOINLINE
#endif

/* x squared. */
static inline double rbl_sq(double x) { return x * x; }
/* x limited to [lo, hi] (lo <= hi); a NaN x stays NaN. */
static inline double rbl_clamp(double x, double lo, double hi) { return x < lo ? lo : (x > hi ? hi : x); }
/* The smaller of a and b (b when either is NaN). */
static inline double rbl_min(double a, double b) { return a < b ? a : b; }
/* The larger of a and b (b when either is NaN). */
static inline double rbl_max(double a, double b) { return a > b ? a : b; }

#ifdef __cplusplus
}
#endif
#endif
