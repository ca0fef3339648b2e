#include "rbl_status.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

static const char *const status_names[RBL_STATUS_COUNT] = {
    [RBL_OK] = "RBL_OK",
    [RBL_ERR_IO] = "RBL_ERR_IO",
    [RBL_ERR_FORMAT] = "RBL_ERR_FORMAT",
    [RBL_ERR_VALUE] = "RBL_ERR_VALUE",
    [RBL_ERR_GEOMETRY] = "RBL_ERR_GEOMETRY",
    [RBL_ERR_INFEASIBLE] = "RBL_ERR_INFEASIBLE",
    [RBL_ERR_USAGE] = "RBL_ERR_USAGE",
    [RBL_ERR_NOMEM] = "RBL_ERR_NOMEM",
    [RBL_ERR_NUMERIC] = "RBL_ERR_NUMERIC",
    [RBL_ERR_INTERNAL] = "RBL_ERR_INTERNAL",
};

const char *rbl_status_name(rbl_status status) {
    if ((int)status < 0 || status >= RBL_STATUS_COUNT || !status_names[status]) return "RBL_STATUS_UNKNOWN";
    return status_names[status];
}

int rbl_status_exit_code(rbl_status status) {
    switch (status) {
    case RBL_OK: return 0;
    case RBL_ERR_IO:
    case RBL_ERR_FORMAT:
    case RBL_ERR_VALUE:
    case RBL_ERR_GEOMETRY:
    case RBL_ERR_INFEASIBLE:
    case RBL_ERR_USAGE: return 2;
    default: return 1;
    }
}

void rbl_error_clear(rbl_error *err) {
    if (!err) return;
    err->status = RBL_OK;
    err->file[0] = '\0';
    err->row = -1;
    err->what[0] = '\0';
    err->expected[0] = '\0';
}

rbl_status rbl_error_set(rbl_error *err, rbl_status status, const char *file, long row,
                         const char *expected, const char *what_fmt, ...) {
    if (!err) return status;
    err->status = status;
    snprintf(err->file, sizeof err->file, "%s", file ? file : "");
    err->row = row;
    snprintf(err->expected, sizeof err->expected, "%s", expected ? expected : "");
    va_list ap;
    va_start(ap, what_fmt);
    vsnprintf(err->what, sizeof err->what, what_fmt, ap);
    va_end(ap);
    return status;
}

void rbl_error_format(const rbl_error *err, char *buf, unsigned long size) {
    if (!buf || size == 0) return;
    buf[0] = '\0';
    if (!err) return;
    size_t n = 0;
    if (err->file[0]) {
        if (err->row >= 0)
            n += (size_t)snprintf(buf + n, size - n, "%s:%ld: ", err->file, err->row);
        else
            n += (size_t)snprintf(buf + n, size - n, "%s: ", err->file);
    } else if (err->row >= 0) {
        n += (size_t)snprintf(buf + n, size - n, "row %ld: ", err->row);
    }
    if (n >= size) return;
    n += (size_t)snprintf(buf + n, size - n, "%s", err->what[0] ? err->what : rbl_status_name(err->status));
    if (n >= size) return;
    if (err->expected[0]) snprintf(buf + n, size - n, ", expected %s", err->expected);
    /* keep it one line */
    for (char *p = buf; *p; ++p)
        if (*p == '\n' || *p == '\r') *p = ' ';
}
