/* The facade's results (<ribbonlap/ribbonlap.h>): a lap's channels copied out of the workspace in the file
 * signs, so that a result outlives the road, vehicle and workspace it came from, and its accessors. */
#include "rbl_api_internal.h"

#include <stdlib.h>
#include <string.h>

#include "rbl_csv.h"
#include "rbl_status.h"

ribbonlap_status rbl_api_fail(ribbonlap_error *e, const rbl_error *err) {
    if (!e) return (ribbonlap_status)err->status;
    e->status = (ribbonlap_status)err->status;
    e->exit_code = rbl_status_exit_code(err->status);
    rbl_error_format(err, e->message, sizeof e->message);
    return e->status;
}

const char *ribbonlap_status_name(ribbonlap_status status) {
    /* the module's names with the facade's prefix: "RBL_ERR_VALUE" -> "RIBBONLAP_ERR_VALUE" */
    static const char *const names[] = {"RIBBONLAP_OK",         "RIBBONLAP_ERR_IO",        "RIBBONLAP_ERR_FORMAT",
                                        "RIBBONLAP_ERR_VALUE",  "RIBBONLAP_ERR_GEOMETRY",  "RIBBONLAP_ERR_INFEASIBLE",
                                        "RIBBONLAP_ERR_USAGE",  "RIBBONLAP_ERR_NOMEM",     "RIBBONLAP_ERR_NUMERIC",
                                        "RIBBONLAP_ERR_INTERNAL"};
    _Static_assert(sizeof names / sizeof names[0] == RBL_STATUS_COUNT, "one name per status");
    return (unsigned)status < RBL_STATUS_COUNT ? names[status] : "RIBBONLAP_STATUS_UNKNOWN";
}

ribbonlap_result *rbl_api_result_make(const rbl_lap *lap, const rbl_path *path, size_t extra_count,
                                      const char *const *extra_names, const char *const *extra_units,
                                      const double *const *extra, const char *summary) {
    size_t nc = rbl_channel_count(), N = lap->count, total = nc + extra_count;
    if (total > RBL_API_MAX_CHANNELS) return NULL;
    ribbonlap_result *r = calloc(1, sizeof *r);
    if (!r) return NULL;
    r->count = N;
    r->channel_count = total;
    r->lap_time = lap->lap_time;
    r->data = malloc((total * N + 1) * sizeof *r->data);
    r->summary = malloc(strlen(summary) + 1);
    if (!r->data || !r->summary) {
        ribbonlap_result_destroy(r);
        return NULL;
    }
    strcpy(r->summary, summary);
    /* the dictionary's columns, then the extra ones */
    for (size_t k = 0; k < nc; ++k) {
        r->names[k] = rbl_channel(k)->name;
        r->units[k] = rbl_channel(k)->unit;
    }
    for (size_t k = 0; k < extra_count; ++k) {
        r->names[nc + k] = extra_names[k];
        r->units[nc + k] = extra_units[k];
        memcpy(r->data + (nc + k) * N, extra[k], N * sizeof(double));
    }
    /* station rows transposed into columns */
    double row[RBL_API_MAX_CHANNELS];
    for (size_t i = 0; i < N; ++i) {
        rbl_lap_channel_row(lap, path, i, row);
        for (size_t k = 0; k < nc; ++k) r->data[k * N + i] = row[k];
    }
    return r;
}

void ribbonlap_result_destroy(ribbonlap_result *r) {
    if (!r) return;
    free(r->data);
    free(r->summary);
    free(r);
}

double ribbonlap_result_lap_time(const ribbonlap_result *r) { return r->lap_time; }
size_t ribbonlap_result_station_count(const ribbonlap_result *r) { return r->count; }
size_t ribbonlap_result_channel_count(const ribbonlap_result *r) { return r->channel_count; }

const char *ribbonlap_result_channel_name(const ribbonlap_result *r, size_t k) {
    return k < r->channel_count ? r->names[k] : NULL;
}

const char *ribbonlap_result_channel_unit(const ribbonlap_result *r, size_t k) {
    return k < r->channel_count ? r->units[k] : NULL;
}

const double *ribbonlap_result_channel(const ribbonlap_result *r, size_t k) {
    return k < r->channel_count ? r->data + k * r->count : NULL;
}

const double *ribbonlap_result_channel_by_name(const ribbonlap_result *r, const char *name) {
    for (size_t k = 0; k < r->channel_count; ++k)
        if (strcmp(r->names[k], name) == 0) return r->data + k * r->count;
    return NULL;
}

const char *ribbonlap_result_summary_json(const ribbonlap_result *r) { return r->summary; }

size_t ribbonlap_result_line(const ribbonlap_result *r, const double **s, const double **n, const double **dn,
                             const double **ddn) {
    if (s) *s = ribbonlap_result_channel_by_name(r, "s_m");
    if (n) *n = ribbonlap_result_channel_by_name(r, "n_m");
    if (dn) *dn = ribbonlap_result_channel_by_name(r, "dn_ds");
    if (ddn) *ddn = ribbonlap_result_channel_by_name(r, "ddn_ds2");
    return r->count;
}

ribbonlap_status ribbonlap_result_write_channels(const ribbonlap_result *r, const char *file, ribbonlap_error *e) {
    rbl_error err;
    rbl_error_clear(&err);
    if (e) memset(e, 0, sizeof *e);
    /* the same writer as the CLI's channel CSV, row by row from the columns */
    rbl_csv_writer w;
    rbl_status st = rbl_csv_writer_open(&w, file, r->names, r->channel_count, &err);
    if (st) return rbl_api_fail(e, &err);
    double row[RBL_API_MAX_CHANNELS];
    for (size_t i = 0; i < r->count; ++i) {
        for (size_t k = 0; k < r->channel_count; ++k) row[k] = r->data[k * r->count + i];
        rbl_csv_writer_row(&w, row, 0);
    }
    st = rbl_csv_writer_commit(&w, &err);
    return st ? rbl_api_fail(e, &err) : RIBBONLAP_OK;
}
