/* base/: a monotonic clock for timings (progress, reports, benchmarks). */
#ifndef RBL_TIME_H
#define RBL_TIME_H

#ifdef __cplusplus
extern "C" {
#endif

/* Seconds on the monotonic clock (only differences mean anything). */
double rbl_seconds(void);

#ifdef __cplusplus
}
#endif
#endif
