/* The facade's objects (sim/rbl_api.c, sim/rbl_api_result.c): the handles of <ribbonlap/ribbonlap.h> around
 * the modules' objects, and the results' tables. Not installed. */
#ifndef RBL_API_INTERNAL_H
#define RBL_API_INTERNAL_H

#include "ribbonlap.h"

#include "rbl_json.h"
#include "rbl_sim.h"

/* A road of the facade: the module's road and the file it came from (for the summaries). */
struct ribbonlap_road {
    rbl_road *road;  /* owned */
    char file[512];  /* the ribbon file, or "" when built in memory */
};

/* A vehicle of the facade: the compiled vehicle and its file. */
struct ribbonlap_vehicle {
    rbl_vehicle *vehicle; /* owned */
    char file[512];
};

/* A result: every channel in the file signs, column-major, with names and units (static strings), the
 * summary JSON and the lap time. Self-contained: it refers to no road, vehicle or workspace. */
#define RBL_API_MAX_CHANNELS 40
struct ribbonlap_result {
    size_t count;                             /* stations */
    size_t channel_count;                     /* columns */
    const char *names[RBL_API_MAX_CHANNELS];  /* static strings */
    const char *units[RBL_API_MAX_CHANNELS];  /* static strings */
    double *data;                             /* channel_count x count, channel k at data + k * count */
    char *summary;                            /* JSON object, owned */
    double lap_time;                          /* s */
};

/* Fill *e from a module error (e may be NULL); returns its status. */
ribbonlap_status rbl_api_fail(ribbonlap_error *e, const rbl_error *err);
/* A result with the lap's channels (rbl_lap_channel_row) and extra columns of extra_count (names, units,
 * values at each station; may be 0), and a copy of summary; NULL when out of memory. */
ribbonlap_result *rbl_api_result_make(const rbl_lap *lap, const rbl_path *path, size_t extra_count,
                                      const char *const *extra_names, const char *const *extra_units,
                                      const double *const *extra, const char *summary);

#endif
