/* Vehicle files: YAML through libcyaml (docs/vehicle-file.md), validation, NumPy .npy and CSV g-g-g tables. */
#define _POSIX_C_SOURCE 200809L
#include <ctype.h>
#include <stdint.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_csv.h"
#include "rbl_spline.h"
#include "rbl_vehicle.h"
#include "rbl_vehicle_keys.h"
#include "rbl_yaml.h"

/* ---- validation ---- */

#define CHECK(cond, field, value, expect)                                                                              \
    do {                                                                                                               \
        if (!(cond) || !isfinite(value))                                                                               \
            return rbl_error_set(err, RBL_ERR_VALUE, file, -1, expect, "%s = %g", field, (double)(value));             \
    } while (0)

static rbl_status validate_table(const rbl_vehicle_def *d, const char *file, rbl_error *err) {
    const rbl_gg_table *t = &d->table;
    if (!t->v || !t->g || t->v_count < 1 || t->g_count < 1)
        return rbl_error_set(err, RBL_ERR_FORMAT, file, -1, "a loaded table", "table.path: no table data");
    rbl_status st = rbl_axis_check(file, "table.v", t->v, t->v_count, err);
    if (!st) st = rbl_axis_check(file, "table.g_tilde", t->g, t->g_count, err);
    if (st) return st;
    /* the table's plausible ranges (docs/input-ranges.md): speeds to 200 m/s, accelerations to 100 m/s^2 */
    CHECK(t->v[0] >= 0.0 && t->v[t->v_count - 1] <= 200.0, "table.v", t->v[t->v_count - 1], "0 <= v <= 200 m/s");
    CHECK(t->g[0] >= -100.0 && t->g[t->g_count - 1] <= 300.0, "table.g_tilde", t->g[t->g_count - 1],
          "-100 <= g~ <= 300 m/s^2");
    size_t nvg = t->v_count * t->g_count;
    if (t->form == RBL_TABLE_POLAR) {
        if (!t->alpha || !t->rho)
            return rbl_error_set(err, RBL_ERR_FORMAT, file, -1, "alpha and rho", "table: polar form without rho");
        st = rbl_axis_check(file, "table.alpha", t->alpha, t->alpha_count, err);
        if (st) return st;
        for (size_t i = 0; i < nvg * t->alpha_count; ++i)
            if (!(t->rho[i] >= 0.0 && t->rho[i] <= 100.0))
                return rbl_error_set(err, RBL_ERR_VALUE, file, -1, "0 <= rho <= 100 m/s^2", "table.rho[%zu] = %g", i,
                                     t->rho[i]);
    } else {
        if (!t->ax_max || !t->ax_min || !t->ay_max || !t->exponent)
            return rbl_error_set(err, RBL_ERR_FORMAT, file, -1, "ax_max, ax_min, ay_max, gg_exponent",
                                 "table: diamond form incomplete");
        for (size_t i = 0; i < nvg; ++i) {
            char f[64];
            snprintf(f, sizeof f, "table.ax_max[%zu]", i);
            CHECK(t->ax_max[i] > 0.0 && t->ax_max[i] <= 100.0, f, t->ax_max[i], "0 < ax_max <= 100 m/s^2");
            snprintf(f, sizeof f, "table.ax_min[%zu]", i);
            CHECK(t->ax_min[i] < 0.0 && t->ax_min[i] >= -100.0, f, t->ax_min[i], "-100 <= ax_min < 0 m/s^2");
            snprintf(f, sizeof f, "table.ay_max[%zu]", i);
            CHECK(t->ay_max[i] > 0.0 && t->ay_max[i] <= 100.0, f, t->ay_max[i], "0 < ay_max <= 100 m/s^2");
            snprintf(f, sizeof f, "table.gg_exponent[%zu]", i);
            CHECK(t->exponent[i] > 0.0 && t->exponent[i] <= 20.0, f, t->exponent[i], "0 < gg_exponent <= 20");
        }
    }
    CHECK(d->table_margin >= 0.0 && d->table_margin < 1.0, "table.margin", d->table_margin, "0 <= margin < 1");
    return RBL_OK;
}

rbl_status rbl_vehicle_def_validate(const rbl_vehicle_def *d, const char *file, rbl_error *err) {
    /* gravity first: the per-g keys are converted with it */
    CHECK(d->gravity >= 1.0 && d->gravity <= 30.0, "gravity", d->gravity, "1 <= gravity <= 30 m/s^2 (docs/input-ranges.md)");
    /* every key's physical range, from the one key table (rbl_vehicle_keys.c) */
    rbl_status st = rbl_vehicle_key_check_ranges(d, file, err);
    if (st) return st;
    /* the cross-field rules the table cannot hold */
    if (d->kind == RBL_VEHICLE_GG_TABLE) return validate_table(d, file, err);
    if (d->kind == RBL_VEHICLE_GGV) {
        if (d->ggv_count < 1) return rbl_error_set(err, RBL_ERR_VALUE, file, -1, "at least one row", "ggv.v is empty");
        st = rbl_axis_check(file, "ggv.v", d->ggv_v, d->ggv_count, err);
        if (!st && d->machines_count) st = rbl_axis_check(file, "ggv.machines_v", d->machines_v, d->machines_count, err);
        return st;
    }
    CHECK(d->cog_rear < d->wheelbase, "chassis.cog_rear", d->cog_rear, "0 < b < wheelbase (CoG inside the wheelbase)");
    CHECK(d->contact_min < d->gravity, "envelope.contact_min_g", d->contact_min / d->gravity, "0 < g~_min < 1 g");
    if (d->gear_count < 1 || d->gear_count > RBL_VEHICLE_MAX_GEARS)
        return rbl_error_set(err, RBL_ERR_VALUE, file, -1, "1 to 10 gears", "transmission.gear_ratios has %zu entries",
                             d->gear_count);
    /* the number of the first listed gear: gear numbers are what the lap reports, and gear 0 or below drives nothing */
    if (d->first_gear < 1 || d->first_gear > RBL_VEHICLE_MAX_GEARS)
        return rbl_error_set(err, RBL_ERR_VALUE, file, -1, "an integer 1 <= first_gear <= 10 (docs/input-ranges.md)",
                             "transmission.first_gear = %d", d->first_gear);
    for (size_t k = 1; k < d->gear_count; ++k)
        if (!(d->gear_ratio[k] < d->gear_ratio[k - 1]))
            return rbl_error_set(err, RBL_ERR_VALUE, file, -1, "decreasing ratios (lowest gear first)",
                                 "transmission.gear_ratios[%zu] = %g after %g", k, d->gear_ratio[k], d->gear_ratio[k - 1]);
    if (d->torque_count < 2)
        return rbl_error_set(err, RBL_ERR_VALUE, file, -1, "at least 2 points", "engine.torque_rpm has %zu entries",
                             d->torque_count);
    for (size_t i = 1; i < d->torque_count; ++i)
        if (!(d->torque_rpm[i] > d->torque_rpm[i - 1]))
            return rbl_error_set(err, RBL_ERR_VALUE, file, -1, "increasing rpm (a sorted torque table)",
                                 "engine.torque_rpm[%zu] = %g after %g", i, d->torque_rpm[i], d->torque_rpm[i - 1]);
    /* the raw limits must be positive (xa, y) or negative (xd) over the track speed range 5..90 m/s */
    static const char *const names[3] = {"jerk.beta*_xa", "jerk.beta*_xd", "jerk.beta*_y"};
    for (double v = 5.0; v <= 90.0; v += 5.0) {
        double ve = v > d->jerk_v_min ? v : d->jerk_v_min;
        double j[3] = {d->jerk_beta0_xa / ve + d->jerk_beta1_xa, d->jerk_beta0_xd / ve + d->jerk_beta1_xd,
                       d->jerk_beta0_y / ve + d->jerk_beta1_y};
        for (int r = 0; r < 3; ++r) {
            int ok = r == 1 ? j[r] < 0.0 : j[r] > 0.0;
            if (!isfinite(j[r]) || (!ok && v <= 70.0))
                return rbl_error_set(err, RBL_ERR_VALUE, file, -1,
                                     r == 1 ? "J_xd < 0 up to 70 m/s" : "J > 0 up to 70 m/s",
                                     "%s give J = %g 1/s^2 at V = %g m/s", names[r], j[r], v);
        }
    }
    return RBL_OK;
}

/* ---- NumPy .npy ---- */

rbl_status rbl_npy_read(const char *path, double **data, size_t shape[4], size_t *ndim, rbl_error *err) {
    *data = NULL;
    *ndim = 0;
    char *buf = NULL;
    size_t len = 0;
    rbl_status st = rbl_read_file(path, &buf, &len, err);
    if (st) return st;
    if (len < 10 || memcmp(buf, "\x93NUMPY", 6) != 0) {
        free(buf);
        return rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "a NumPy .npy file", "missing the \\x93NUMPY magic");
    }
    unsigned major = (unsigned char)buf[6];
    size_t hlen, hstart;
    if (major == 1) {
        hlen = (unsigned char)buf[8] | ((size_t)(unsigned char)buf[9] << 8);
        hstart = 10;
    } else {
        hlen = (unsigned char)buf[8] | ((size_t)(unsigned char)buf[9] << 8) | ((size_t)(unsigned char)buf[10] << 16) |
               ((size_t)(unsigned char)buf[11] << 24);
        hstart = 12;
    }
    if (hstart + hlen > len) {
        free(buf);
        return rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "a complete .npy header", "truncated header");
    }
    char header[1024];
    size_t n = hlen < sizeof header - 1 ? hlen : sizeof header - 1;
    memcpy(header, buf + hstart, n);
    header[n] = '\0';
    if (!strstr(header, "'<f8'")) {
        free(buf);
        return rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "dtype '<f8' (little-endian float64)", "header: %s", header);
    }
    if (strstr(header, "'fortran_order': True")) {
        free(buf);
        return rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "C order", "fortran_order is True");
    }
    const char *sp = strstr(header, "'shape':");
    const char *lp = sp ? strchr(sp, '(') : NULL;
    if (!lp) {
        free(buf);
        return rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "a shape tuple", "header: %s", header);
    }
    size_t count = 1;
    ++lp;
    while (*lp && *lp != ')') {
        while (*lp == ' ' || *lp == ',') ++lp;
        if (*lp == ')') break;
        char *end;
        unsigned long v = strtoul(lp, &end, 10);
        if (end == lp || *ndim >= 4) {
            free(buf);
            return rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "up to 4 integer dimensions", "shape in %s", header);
        }
        /* the element count must fit the file: refuse a shape whose product overflows before comparing */
        if (v > 0 && count > (SIZE_MAX / 8) / v) {
            free(buf);
            return rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "a shape that fits the file",
                                 "shape in %s: more elements than the file can hold", header);
        }
        shape[(*ndim)++] = v;
        count *= v;
        lp = end;
    }
    size_t off = hstart + hlen;
    if (count > (len - off) / 8) {
        free(buf);
        return rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "8 bytes per element", "file too short for its shape");
    }
    double *d = malloc((count ? count : 1) * sizeof *d);
    if (!d) {
        free(buf);
        return rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory");
    }
    memcpy(d, buf + off, count * sizeof *d); /* little-endian host assumed (x86_64, aarch64) */
    free(buf);
    for (size_t i = 0; i < count; ++i)
        if (!isfinite(d[i])) {
            double bad = d[i];
            free(d);
            return rbl_error_set(err, RBL_ERR_VALUE, path, -1, "finite numbers", "element %zu is %g", i, bad);
        }
    *data = d;
    return RBL_OK;
}

void rbl_gg_table_free(rbl_gg_table *t) {
    if (!t) return;
    free(t->v);
    free(t->g);
    free(t->alpha);
    free(t->rho);
    free(t->ax_max);
    free(t->ax_min);
    free(t->ay_max);
    free(t->exponent);
    memset(t, 0, sizeof *t);
}

static rbl_status npy_into(const char *dir, const char *name, size_t expect, double **out, rbl_error *err) {
    char path[1024];
    snprintf(path, sizeof path, "%s/%s.npy", dir, name);
    size_t shape[4], nd, count = 1;
    rbl_status st = rbl_npy_read(path, out, shape, &nd, err);
    if (st) return st;
    for (size_t i = 0; i < nd; ++i) count *= shape[i];
    if (expect && count != expect) {
        free(*out);
        *out = NULL;
        return rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "a shape matching v_list x g_list", "%zu elements", count);
    }
    return RBL_OK;
}

/* Collect the distinct values of a grid column in order of first appearance (rows ordered v, then g). */
static size_t distinct(const double *col, size_t n, double *out) {
    size_t k = 0;
    for (size_t i = 0; i < n; ++i) {
        int seen = 0;
        for (size_t j = 0; j < k; ++j)
            if (out[j] == col[i]) {
                seen = 1;
                break;
            }
        if (!seen) out[k++] = col[i];
    }
    return k;
}

static rbl_status table_from_csv(const char *path, rbl_table_form form, rbl_gg_table *t, rbl_error *err) {
    rbl_csv csv;
    rbl_status st = rbl_csv_read(path, &csv, err);
    if (st) return st;
    size_t n = csv.row_count;
    const char *cols_d[] = {"v_mps", "g_tilde_mps2", "ax_max_mps2", "ax_min_mps2", "ay_max_mps2", "gg_exponent"};
    const char *cols_p[] = {"v_mps", "g_tilde_mps2", "alpha_rad", "rho_mps2"};
    size_t ncols = form == RBL_TABLE_DIAMOND ? 6 : 4;
    const char *const *cols = form == RBL_TABLE_DIAMOND ? cols_d : cols_p;
    double *col[6] = {0};
    for (size_t c = 0; c < ncols && !st; ++c) {
        col[c] = malloc((n ? n : 1) * sizeof(double));
        if (!col[c])
            st = rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory");
        else
            st = rbl_csv_column_numbers(&csv, cols[c], col[c], err);
    }
    if (!st && n == 0) st = rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "table rows", "no data rows");
    if (!st) {
        memset(t, 0, sizeof *t);
        t->form = form;
        double *vv = malloc(n * sizeof *vv), *gg = malloc(n * sizeof *gg), *aa = malloc(n * sizeof *aa);
        t->v_count = distinct(col[0], n, vv);
        t->g_count = distinct(col[1], n, gg);
        t->alpha_count = form == RBL_TABLE_POLAR ? distinct(col[2], n, aa) : 0;
        t->v = vv;
        t->g = gg;
        if (form == RBL_TABLE_POLAR)
            t->alpha = aa;
        else
            free(aa);
        size_t expect = t->v_count * t->g_count * (form == RBL_TABLE_POLAR ? t->alpha_count : 1);
        if (expect != n) {
            st = rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "a full grid (rows ordered v, then g~, then alpha)",
                               "%zu rows for a %zu x %zu grid", n, t->v_count, t->g_count);
        } else {
            /* check ordering: row r must hold the grid point it stands for */
            for (size_t r = 0; r < n && !st; ++r) {
                size_t per_v = n / t->v_count, per_g = per_v / t->g_count;
                size_t iv = r / per_v, ig = (r % per_v) / per_g;
                if (col[0][r] != t->v[iv] || col[1][r] != t->g[ig])
                    st = rbl_error_set(err, RBL_ERR_FORMAT, path, csv.lines[r], "rows ordered v, then g~, then alpha",
                                       "v = %g, g~ = %g out of order", col[0][r], col[1][r]);
            }
        }
        if (!st) {
            if (form == RBL_TABLE_POLAR) {
                t->rho = col[3];
                col[3] = NULL;
            } else {
                t->ax_max = col[2];
                t->ax_min = col[3];
                t->ay_max = col[4];
                t->exponent = col[5];
                col[2] = col[3] = col[4] = col[5] = NULL;
            }
        }
        if (st) rbl_gg_table_free(t);
    }
    for (size_t c = 0; c < 6; ++c) free(col[c]);
    rbl_csv_free(&csv);
    return st;
}

/* An axis of the table: a 1-D .npy of at least one value, increasing (checked by the validator); a scalar or a
 * 2-D array is an error naming its own file (its shape would otherwise be read from unset dimensions). */
static rbl_status npy_axis(const char *dir, const char *name, double **out, size_t *count, rbl_error *err) {
    char path[1024];
    snprintf(path, sizeof path, "%s/%s.npy", dir, name);
    size_t shape[4] = {0, 0, 0, 0}, nd = 0;
    rbl_status st = rbl_npy_read(path, out, shape, &nd, err);
    if (st) return st;
    if (nd != 1 || shape[0] < 1) {
        free(*out);
        *out = NULL;
        return rbl_error_set(err, RBL_ERR_FORMAT, path, -1, "a 1-D array of at least one value (shape (n,))",
                             "an array of %zu dimensions%s", nd, nd == 0 ? " (a scalar)" : "");
    }
    *count = shape[0];
    return RBL_OK;
}

rbl_status rbl_gg_table_load(const char *path, rbl_table_form form, rbl_gg_table *t, rbl_error *err) {
    memset(t, 0, sizeof *t);
    size_t len = strlen(path);
    if (len > 4 && strcmp(path + len - 4, ".csv") == 0) return table_from_csv(path, form, t, err);
    /* a directory of .npy files */
    t->form = form;
    rbl_status st = npy_axis(path, "v_list", &t->v, &t->v_count, err);
    if (!st) st = npy_axis(path, "g_list", &t->g, &t->g_count, err);
    size_t nvg = t->v_count * t->g_count;
    if (!st && form == RBL_TABLE_POLAR) {
        st = npy_axis(path, "alpha_list", &t->alpha, &t->alpha_count, err);
        if (!st) st = npy_into(path, "rho", nvg * t->alpha_count, &t->rho, err);
    } else if (!st) {
        st = npy_into(path, "ax_max", nvg, &t->ax_max, err);
        if (!st) st = npy_into(path, "ax_min", nvg, &t->ax_min, err);
        if (!st) st = npy_into(path, "ay_max", nvg, &t->ay_max, err);
        if (!st) st = npy_into(path, "gg_exponent", nvg, &t->exponent, err);
    }
    if (st) rbl_gg_table_free(t);
    return st;
}

void rbl_vehicle_def_free(rbl_vehicle_def *def) {
    if (def) rbl_gg_table_free(&def->table);
}

/* ---- YAML schema (docs/vehicle-file.md) ---- */

typedef struct y_chassis {
    double mass, wheelbase, cog_rear, cog_height, cop_height;
} y_chassis;
typedef struct y_aero {
    double drag_area, air_density;
} y_aero;
typedef struct y_tyres {
    double mu_x, mu_y, rolling_coeff;
} y_tyres;
typedef struct y_engine {
    double *torque_rpm;
    unsigned torque_rpm_count;
    double *torque_nm;
    unsigned torque_nm_count;
    double *torque_scale, *efficiency;
} y_engine;
typedef struct y_trans {
    double primary_ratio, final_ratio, wheel_radius;
    double *first_gear;
    double *gear_ratios;
    unsigned gear_ratios_count;
} y_trans;
typedef struct y_jerk {
    double beta0_xa, beta1_xa, beta0_xd, beta1_xd, beta0_y, beta1_y;
    double *v_min, *floor;
} y_jerk;
typedef struct y_env {
    double *brake_exponent, *contact_min_g;
} y_env;
typedef struct y_body {
    double *length, *width, *height, *safety_margin;
} y_body;
typedef struct y_table {
    char *path, *form;
    double *margin;
} y_table;
typedef struct y_ggv {
    double mass, drag_coeff;
    double *exponent;
    double *v;
    unsigned v_count;
    double *ax_max;
    unsigned ax_max_count;
    double *ay_max;
    unsigned ay_max_count;
    double *machines_v;
    unsigned machines_v_count;
    double *machines_ax_max;
    unsigned machines_ax_max_count;
} y_ggv;
typedef struct y_vehicle {
    char *name, *kind;
    double *gravity, *v_max;
    y_chassis *chassis;
    y_aero *aero;
    y_tyres *tyres;
    y_engine *engine;
    y_trans *transmission;
    y_jerk *jerk;
    y_env *envelope;
    y_body *body;
    y_table *table;
    y_ggv *ggv;
} y_vehicle;

static const cyaml_schema_value_t float_entry = {CYAML_VALUE_FLOAT(CYAML_FLAG_DEFAULT, double)};

#define REQ(k, s, m) CYAML_FIELD_FLOAT(k, CYAML_FLAG_DEFAULT, s, m)
#define OPT(k, s, m) CYAML_FIELD_FLOAT_PTR(k, CYAML_FLAG_OPTIONAL, s, m)
#define SEQ(k, flags, s, m) CYAML_FIELD_SEQUENCE(k, CYAML_FLAG_POINTER | (flags), s, m, &float_entry, 0, 256)

static const cyaml_schema_field_t chassis_fields[] = {
    REQ("mass", y_chassis, mass),           REQ("wheelbase", y_chassis, wheelbase),
    REQ("cog_rear", y_chassis, cog_rear),   REQ("cog_height", y_chassis, cog_height),
    REQ("cop_height", y_chassis, cop_height), CYAML_FIELD_END};
static const cyaml_schema_field_t aero_fields[] = {REQ("drag_area", y_aero, drag_area),
                                                   REQ("air_density", y_aero, air_density), CYAML_FIELD_END};
static const cyaml_schema_field_t tyres_fields[] = {REQ("mu_x", y_tyres, mu_x), REQ("mu_y", y_tyres, mu_y),
                                                    REQ("rolling_coeff", y_tyres, rolling_coeff), CYAML_FIELD_END};
static const cyaml_schema_field_t engine_fields[] = {
    SEQ("torque_rpm", 0, y_engine, torque_rpm), SEQ("torque_nm", 0, y_engine, torque_nm),
    OPT("torque_scale", y_engine, torque_scale), OPT("efficiency", y_engine, efficiency), CYAML_FIELD_END};
static const cyaml_schema_field_t trans_fields[] = {
    REQ("primary_ratio", y_trans, primary_ratio), REQ("final_ratio", y_trans, final_ratio),
    REQ("wheel_radius", y_trans, wheel_radius),
    OPT("first_gear", y_trans, first_gear),
    SEQ("gear_ratios", 0, y_trans, gear_ratios), CYAML_FIELD_END};
static const cyaml_schema_field_t jerk_fields[] = {
    REQ("beta0_xa", y_jerk, beta0_xa), REQ("beta1_xa", y_jerk, beta1_xa), REQ("beta0_xd", y_jerk, beta0_xd),
    REQ("beta1_xd", y_jerk, beta1_xd), REQ("beta0_y", y_jerk, beta0_y),   REQ("beta1_y", y_jerk, beta1_y),
    OPT("v_min", y_jerk, v_min),       OPT("floor", y_jerk, floor),       CYAML_FIELD_END};
static const cyaml_schema_field_t env_fields[] = {OPT("brake_exponent", y_env, brake_exponent),
                                                  OPT("contact_min_g", y_env, contact_min_g), CYAML_FIELD_END};
static const cyaml_schema_field_t body_fields[] = {OPT("length", y_body, length), OPT("width", y_body, width),
                                                   OPT("height", y_body, height),
                                                   OPT("safety_margin", y_body, safety_margin), CYAML_FIELD_END};
static const cyaml_schema_field_t table_fields[] = {
    CYAML_FIELD_STRING_PTR("path", CYAML_FLAG_POINTER, y_table, path, 1, 1000),
    CYAML_FIELD_STRING_PTR("form", CYAML_FLAG_POINTER | CYAML_FLAG_OPTIONAL, y_table, form, 1, 32),
    OPT("margin", y_table, margin), CYAML_FIELD_END};
static const cyaml_schema_field_t ggv_fields[] = {
    REQ("mass", y_ggv, mass),
    REQ("drag_coeff", y_ggv, drag_coeff),
    OPT("exponent", y_ggv, exponent),
    SEQ("v", 0, y_ggv, v),
    SEQ("ax_max", 0, y_ggv, ax_max),
    SEQ("ay_max", 0, y_ggv, ay_max),
    SEQ("machines_v", CYAML_FLAG_OPTIONAL, y_ggv, machines_v),
    SEQ("machines_ax_max", CYAML_FLAG_OPTIONAL, y_ggv, machines_ax_max),
    CYAML_FIELD_END};

#define SECTION(k, s, m, fields) CYAML_FIELD_MAPPING_PTR(k, CYAML_FLAG_POINTER | CYAML_FLAG_OPTIONAL, y_vehicle, m, fields)
static const cyaml_schema_field_t vehicle_fields[] = {
    CYAML_FIELD_STRING_PTR("name", CYAML_FLAG_POINTER | CYAML_FLAG_OPTIONAL, y_vehicle, name, 0, 63),
    CYAML_FIELD_STRING_PTR("kind", CYAML_FLAG_POINTER, y_vehicle, kind, 1, 32),
    OPT("gravity", y_vehicle, gravity),
    OPT("v_max", y_vehicle, v_max),
    SECTION("chassis", y_chassis, chassis, chassis_fields),
    SECTION("aero", y_aero, aero, aero_fields),
    SECTION("tyres", y_tyres, tyres, tyres_fields),
    SECTION("engine", y_engine, engine, engine_fields),
    SECTION("transmission", y_trans, transmission, trans_fields),
    SECTION("jerk", y_jerk, jerk, jerk_fields),
    SECTION("envelope", y_env, envelope, env_fields),
    SECTION("body", y_body, body, body_fields),
    SECTION("table", y_table, table, table_fields),
    SECTION("ggv", y_ggv, ggv, ggv_fields),
    CYAML_FIELD_END};
static const cyaml_schema_value_t vehicle_schema = {
    CYAML_VALUE_MAPPING(CYAML_FLAG_POINTER, y_vehicle, vehicle_fields),
};

static rbl_status copy_seq(const char *file, const char *field, const double *src, unsigned n, double *dst,
                           size_t cap, size_t *count, rbl_error *err) {
    if (n > cap)
        return rbl_error_set(err, RBL_ERR_VALUE, file, -1, "fewer entries", "%s has %u entries (at most %zu)", field, n,
                             cap);
    for (unsigned i = 0; i < n; ++i) dst[i] = src[i];
    *count = n;
    return RBL_OK;
}

static rbl_status missing(const char *file, const char *key, const char *kind, rbl_error *err) {
    return rbl_error_set(err, RBL_ERR_FORMAT, file, -1, "the section for this kind", "missing key '%s' (kind %s)", key,
                         kind);
}

/* A value written with a unit ("mass: 255 kg"): libcyaml would read the number and drop the unit, so a file in
 * other units than the documented SI ones would load silently wrong. */
static rbl_status check_units(const char *path, rbl_error *err) {
    static const char *const text_keys[] = {"name", "kind", "table.path", "table.form", NULL};
    rbl_yaml_scalar s;
    if (!rbl_yaml_find_number_with_text(path, text_keys, &s)) return RBL_OK;
    const char *unit = strcmp(s.key, "gravity") == 0 ? "m/s^2" : rbl_vehicle_key_unit(s.key);
    char expected[160];
    if (unit[0] && strcmp(unit, "-") != 0)
        snprintf(expected, sizeof expected, "a plain number in %s, without a unit (docs/vehicle-file.md)", unit);
    else
        snprintf(expected, sizeof expected, "a plain number without a unit (docs/vehicle-file.md)");
    return rbl_error_set(err, RBL_ERR_FORMAT, path, s.line, expected, "%s = '%s'", s.key, s.text);
}

/* The line of the key a validation message names ("chassis.mass = ..." -> the line of chassis.mass). */
static void locate_key_line(const char *path, rbl_error *err) {
    if (!err || err->row >= 0 || strcmp(err->file, path) != 0) return;
    char key[128];
    size_t n = strcspn(err->what, " ");
    if (n == 0 || n >= sizeof key) return;
    memcpy(key, err->what, n);
    key[n] = '\0';
    err->row = rbl_yaml_key_line(path, key);
}

rbl_status rbl_vehicle_def_load(const char *path, rbl_vehicle_def *def, rbl_error *err) {
    *def = rbl_vehicle_def_default();
    y_vehicle *y = NULL;
    rbl_status st = check_units(path, err);
    if (st) return st;
    st = rbl_yaml_load(path, &vehicle_schema, (void **)&y, err);
    if (st) return st;
    if (y->name) snprintf(def->name, sizeof def->name, "%s", y->name);
    if (y->gravity) def->gravity = *y->gravity;
    if (y->v_max) def->v_max = *y->v_max;
    if (y->body) {
        if (y->body->length) def->body_length = *y->body->length;
        if (y->body->width) def->body_width = *y->body->width;
        if (y->body->height) def->body_height = *y->body->height;
        if (y->body->safety_margin) def->safety_margin = *y->body->safety_margin;
    }
    const char *kind = y->kind;
    if (strcmp(kind, "motorcycle") == 0) {
        def->kind = RBL_VEHICLE_MOTORCYCLE;
        if (!y->chassis) st = missing(path, "chassis", kind, err);
        else if (!y->aero) st = missing(path, "aero", kind, err);
        else if (!y->tyres) st = missing(path, "tyres", kind, err);
        else if (!y->engine) st = missing(path, "engine", kind, err);
        else if (!y->transmission) st = missing(path, "transmission", kind, err);
        else if (!y->jerk) st = missing(path, "jerk", kind, err);
        if (!st) {
            def->mass = y->chassis->mass;
            def->wheelbase = y->chassis->wheelbase;
            def->cog_rear = y->chassis->cog_rear;
            def->cog_height = y->chassis->cog_height;
            def->cop_height = y->chassis->cop_height;
            def->drag_area = y->aero->drag_area;
            def->air_density = y->aero->air_density;
            def->mu_x = y->tyres->mu_x;
            def->mu_y = y->tyres->mu_y;
            def->rolling_coeff = y->tyres->rolling_coeff;
            def->primary_ratio = y->transmission->primary_ratio;
            def->final_ratio = y->transmission->final_ratio;
            def->wheel_radius = y->transmission->wheel_radius;
            /* read as a number so that 1.5 or 2147483647 is refused rather than truncated or overflowed */
            if (y->transmission->first_gear) {
                double g = *y->transmission->first_gear;
                if (!(g >= 1.0 && g <= RBL_VEHICLE_MAX_GEARS) || g != floor(g))
                    st = rbl_error_set(err, RBL_ERR_VALUE, path, rbl_yaml_key_line(path, "transmission.first_gear"),
                                       "an integer 1 <= first_gear <= 10 (docs/input-ranges.md)",
                                       "transmission.first_gear = %.10g", g);
                else
                    def->first_gear = (int)g;
            }
            if (!st)
                st = copy_seq(path, "transmission.gear_ratios", y->transmission->gear_ratios,
                          y->transmission->gear_ratios_count, def->gear_ratio, RBL_VEHICLE_MAX_GEARS, &def->gear_count,
                          err);
        }
        if (!st) {
            if (y->engine->torque_rpm_count != y->engine->torque_nm_count)
                st = rbl_error_set(err, RBL_ERR_VALUE, path, -1, "as many torque_nm as torque_rpm entries",
                                   "engine.torque_nm has %u entries, engine.torque_rpm %u", y->engine->torque_nm_count,
                                   y->engine->torque_rpm_count);
        }
        if (!st) {
            size_t c2;
            st = copy_seq(path, "engine.torque_rpm", y->engine->torque_rpm, y->engine->torque_rpm_count,
                          def->torque_rpm, RBL_VEHICLE_MAX_TORQUE, &def->torque_count, err);
            if (!st)
                st = copy_seq(path, "engine.torque_nm", y->engine->torque_nm, y->engine->torque_nm_count,
                              def->torque_nm, RBL_VEHICLE_MAX_TORQUE, &c2, err);
            if (y->engine->torque_scale) def->torque_scale = *y->engine->torque_scale;
            if (y->engine->efficiency) def->efficiency = *y->engine->efficiency;
        }
        if (!st) {
            def->jerk_beta0_xa = y->jerk->beta0_xa;
            def->jerk_beta1_xa = y->jerk->beta1_xa;
            def->jerk_beta0_xd = y->jerk->beta0_xd;
            def->jerk_beta1_xd = y->jerk->beta1_xd;
            def->jerk_beta0_y = y->jerk->beta0_y;
            def->jerk_beta1_y = y->jerk->beta1_y;
            if (y->jerk->v_min) def->jerk_v_min = *y->jerk->v_min;
            if (y->jerk->floor) def->jerk_floor = *y->jerk->floor;
            if (y->envelope && y->envelope->brake_exponent) def->brake_exponent = *y->envelope->brake_exponent;
            if (y->envelope && y->envelope->contact_min_g) def->contact_min = *y->envelope->contact_min_g * def->gravity;
        }
    } else if (strcmp(kind, "gg_table") == 0) {
        def->kind = RBL_VEHICLE_GG_TABLE;
        if (!y->table) st = missing(path, "table", kind, err);
        if (!st) {
            rbl_table_form form = RBL_TABLE_DIAMOND;
            if (y->table->form && strcmp(y->table->form, "polar") == 0)
                form = RBL_TABLE_POLAR;
            else if (y->table->form && strcmp(y->table->form, "diamond") != 0)
                st = rbl_error_set(err, RBL_ERR_VALUE, path, -1, "diamond or polar", "table.form = '%s'",
                                   y->table->form);
            if (y->table->margin) def->table_margin = *y->table->margin;
            if (y->jerk) {
                def->jerk_beta0_xa = y->jerk->beta0_xa;
                def->jerk_beta1_xa = y->jerk->beta1_xa;
                def->jerk_beta0_xd = y->jerk->beta0_xd;
                def->jerk_beta1_xd = y->jerk->beta1_xd;
                def->jerk_beta0_y = y->jerk->beta0_y;
                def->jerk_beta1_y = y->jerk->beta1_y;
            }
            /* resolve the table path relative to the vehicle file */
            char full[1024];
            const char *tp = y->table->path;
            const char *slash = strrchr(path, '/');
            if (tp[0] == '/' || !slash)
                snprintf(full, sizeof full, "%s", tp);
            else
                snprintf(full, sizeof full, "%.*s/%s", (int)(slash - path), path, tp);
            if (!st) st = rbl_gg_table_load(full, form, &def->table, err);
            /* the table's own values are reported against the table's file, not the vehicle file */
            if (!st) st = validate_table(def, full, err);
        }
    } else if (strcmp(kind, "ggv") == 0) {
        def->kind = RBL_VEHICLE_GGV;
        if (!y->ggv) st = missing(path, "ggv", kind, err);
        if (!st) {
            y_ggv *g = y->ggv;
            def->mass = g->mass;
            def->ggv_drag_coeff = g->drag_coeff;
            def->ggv_exponent = g->exponent ? *g->exponent : 1.0;
            if (g->v_count != g->ax_max_count || g->v_count != g->ay_max_count)
                st = rbl_error_set(err, RBL_ERR_VALUE, path, -1, "v, ax_max and ay_max of equal length",
                                   "ggv.v has %u entries, ax_max %u, ay_max %u", g->v_count, g->ax_max_count,
                                   g->ay_max_count);
            else if (g->machines_v_count != g->machines_ax_max_count)
                st = rbl_error_set(err, RBL_ERR_VALUE, path, -1, "machines_v and machines_ax_max of equal length",
                                   "ggv.machines_v has %u entries, machines_ax_max %u", g->machines_v_count,
                                   g->machines_ax_max_count);
            size_t c;
            if (!st) st = copy_seq(path, "ggv.v", g->v, g->v_count, def->ggv_v, RBL_VEHICLE_MAX_GGV, &def->ggv_count, err);
            if (!st) st = copy_seq(path, "ggv.ax_max", g->ax_max, g->ax_max_count, def->ggv_ax_max, RBL_VEHICLE_MAX_GGV, &c, err);
            if (!st) st = copy_seq(path, "ggv.ay_max", g->ay_max, g->ay_max_count, def->ggv_ay_max, RBL_VEHICLE_MAX_GGV, &c, err);
            if (!st)
                st = copy_seq(path, "ggv.machines_v", g->machines_v, g->machines_v_count, def->machines_v,
                              RBL_VEHICLE_MAX_GGV, &def->machines_count, err);
            if (!st)
                st = copy_seq(path, "ggv.machines_ax_max", g->machines_ax_max, g->machines_ax_max_count,
                              def->machines_ax_max, RBL_VEHICLE_MAX_GGV, &c, err);
        }
    } else {
        st = rbl_error_set(err, RBL_ERR_VALUE, path, -1, "motorcycle, gg_table or ggv", "kind = '%s'", kind);
    }
    rbl_yaml_free(&vehicle_schema, y);
    if (!st) st = rbl_vehicle_def_validate(def, path, err);
    if (st) {
        locate_key_line(path, err);
        rbl_vehicle_def_free(def);
    }
    return st;
}
