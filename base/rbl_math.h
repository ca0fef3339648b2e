/* Small numeric helpers shared by the modules. */
#ifndef RBL_MATH_H
#define RBL_MATH_H

#ifdef __cplusplus
extern "C" {
#endif

#define RBL_PI 3.14159265358979323846
#define RBL_TWO_PI 6.28318530717958647692

static inline double rbl_sq(double x) { return x * x; }
static inline double rbl_clamp(double x, double lo, double hi) { return x < lo ? lo : (x > hi ? hi : x); }
static inline double rbl_min(double a, double b) { return a < b ? a : b; }
static inline double rbl_max(double a, double b) { return a > b ? a : b; }

#ifdef __cplusplus
}
#endif
#endif
