/* Vehicle files: YAML through libcyaml (docs/vehicle-file.md), validation, NumPy .npy and CSV g-g-g tables. */
#define _POSIX_C_SOURCE 200809L
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rbl_csv.h"
#include "rbl_spline.h"
#include "rbl_vehicle.h"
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
    size_t nvg = t->v_count * t->g_count;
    if (t->form == RBL_TABLE_POLAR) {
        if (!t->alpha || !t->rho)
            return rbl_error_set(err, RBL_ERR_FORMAT, file, -1, "alpha and rho", "table: polar form without rho");
        st = rbl_axis_check(file, "table.alpha", t->alpha, t->alpha_count, err);
        if (st) return st;
        for (size_t i = 0; i < nvg * t->alpha_count; ++i)
            CHECK(t->rho[i] >= 0.0, "table.rho[i]", t->rho[i], "a finite value >= 0");
    } else {
        if (!t->ax_max || !t->ax_min || !t->ay_max || !t->exponent)
            return rbl_error_set(err, RBL_ERR_FORMAT, file, -1, "ax_max, ax_min, ay_max, gg_exponent",
                                 "table: diamond form incomplete");
        for (size_t i = 0; i < nvg; ++i) {
            char f[64];
            snprintf(f, sizeof f, "table.ax_max[%zu]", i);
            CHECK(t->ax_max[i] > 0.0, f, t->ax_max[i], "a finite value > 0");
            snprintf(f, sizeof f, "table.ax_min[%zu]", i);
            CHECK(t->ax_min[i] < 0.0, f, t->ax_min[i], "a finite value < 0");
            snprintf(f, sizeof f, "table.ay_max[%zu]", i);
            CHECK(t->ay_max[i] > 0.0, f, t->ay_max[i], "a finite value > 0");
            snprintf(f, sizeof f, "table.gg_exponent[%zu]", i);
            CHECK(t->exponent[i] > 0.0, f, t->exponent[i], "a finite value > 0");
        }
    }
    CHECK(d->table_margin >= 0.0 && d->table_margin < 1.0, "table.margin", d->table_margin, "0 <= margin < 1");
    return RBL_OK;
}

rbl_status rbl_vehicle_def_validate(const rbl_vehicle_def *d, const char *file, rbl_error *err) {
    CHECK(d->gravity > 0.0 && d->gravity < 100.0, "gravity", d->gravity, "0 < g < 100 m/s^2");
    CHECK(d->v_max >= 0.0, "v_max", d->v_max, "v_max >= 0 m/s (0 = no cap)");
    CHECK(d->body_length >= 0.0, "body.length", d->body_length, "length >= 0 m");
    CHECK(d->body_width >= 0.0, "body.width", d->body_width, "width >= 0 m");
    CHECK(d->body_height >= 0.0, "body.height", d->body_height, "height >= 0 m");
    CHECK(d->safety_margin >= 0.0, "body.safety_margin", d->safety_margin, "margin >= 0 m");
    if (d->kind == RBL_VEHICLE_GG_TABLE) return validate_table(d, file, err);
    if (d->kind == RBL_VEHICLE_GGV) {
        CHECK(d->mass > 0.0, "ggv.mass", d->mass, "mass > 0 kg");
        CHECK(d->ggv_drag_coeff >= 0.0, "ggv.drag_coeff", d->ggv_drag_coeff, "drag_coeff >= 0 kg/m");
        CHECK(d->ggv_exponent > 0.0, "ggv.exponent", d->ggv_exponent, "exponent > 0");
        if (d->ggv_count < 1) return rbl_error_set(err, RBL_ERR_VALUE, file, -1, "at least one row", "ggv.v is empty");
        rbl_status st = rbl_axis_check(file, "ggv.v", d->ggv_v, d->ggv_count, err);
        if (!st && d->machines_count) st = rbl_axis_check(file, "ggv.machines_v", d->machines_v, d->machines_count, err);
        if (st) return st;
        for (size_t i = 0; i < d->ggv_count; ++i) {
            char f[48];
            snprintf(f, sizeof f, "ggv.ax_max[%zu]", i);
            CHECK(d->ggv_ax_max[i] > 0.0, f, d->ggv_ax_max[i], "a value > 0 m/s^2");
            snprintf(f, sizeof f, "ggv.ay_max[%zu]", i);
            CHECK(d->ggv_ay_max[i] > 0.0, f, d->ggv_ay_max[i], "a value > 0 m/s^2");
        }
        for (size_t i = 0; i < d->machines_count; ++i) {
            char f[48];
            snprintf(f, sizeof f, "ggv.machines_ax_max[%zu]", i);
            CHECK(d->machines_ax_max[i] >= 0.0, f, d->machines_ax_max[i], "a value >= 0 m/s^2");
        }
        return RBL_OK;
    }
    CHECK(d->mass > 0.0, "chassis.mass", d->mass, "mass > 0 kg");
    CHECK(d->wheelbase > 0.0 && d->wheelbase < 10.0, "chassis.wheelbase", d->wheelbase, "0 < w < 10 m");
    CHECK(d->cog_rear > 0.0 && d->cog_rear < d->wheelbase, "chassis.cog_rear", d->cog_rear,
          "0 < b < wheelbase (CoG inside the wheelbase)");
    CHECK(d->cog_height > 0.0 && d->cog_height < 5.0, "chassis.cog_height", d->cog_height, "0 < h < 5 m");
    CHECK(d->cop_height >= 0.0 && d->cop_height < 5.0, "chassis.cop_height", d->cop_height, "0 <= h_p < 5 m");
    CHECK(d->drag_area >= 0.0, "aero.drag_area", d->drag_area, "C_dA >= 0 m^2");
    CHECK(d->air_density >= 0.0 && d->air_density < 5.0, "aero.air_density", d->air_density, "0 <= rho < 5 kg/m^3");
    CHECK(d->mu_x > 0.0 && d->mu_x < 5.0, "tyres.mu_x", d->mu_x, "0 < mu_x < 5");
    CHECK(d->mu_y > 0.0 && d->mu_y < 5.0, "tyres.mu_y", d->mu_y, "0 < mu_y < 5");
    CHECK(d->rolling_coeff >= 0.0 && d->rolling_coeff < 0.5, "tyres.rolling_coeff", d->rolling_coeff,
          "0 <= f_w < 0.5");
    CHECK(d->brake_exponent >= 1.0 && d->brake_exponent <= 10.0, "envelope.brake_exponent", d->brake_exponent,
          "1 <= p <= 10");
    CHECK(d->contact_min > 0.0 && d->contact_min < d->gravity, "envelope.contact_min_g", d->contact_min / d->gravity,
          "0 < g~_min < 1 g");
    CHECK(d->primary_ratio > 0.0, "transmission.primary_ratio", d->primary_ratio, "a ratio > 0");
    CHECK(d->final_ratio > 0.0, "transmission.final_ratio", d->final_ratio, "a ratio > 0");
    CHECK(d->wheel_radius > 0.05 && d->wheel_radius < 2.0, "transmission.wheel_radius", d->wheel_radius,
          "0.05 < r_t < 2 m");
    CHECK(d->efficiency > 0.0 && d->efficiency <= 1.0, "engine.efficiency", d->efficiency, "0 < eta <= 1");
    CHECK(d->torque_scale > 0.0, "engine.torque_scale", d->torque_scale, "a scale > 0");
    if (d->gear_count < 1 || d->gear_count > RBL_VEHICLE_MAX_GEARS)
        return rbl_error_set(err, RBL_ERR_VALUE, file, -1, "1 to 10 gears", "transmission.gear_ratios has %zu entries",
                             d->gear_count);
    for (size_t k = 0; k < d->gear_count; ++k) {
        char f[48];
        snprintf(f, sizeof f, "transmission.gear_ratios[%zu]", k);
        CHECK(d->gear_ratio[k] > 0.0, f, d->gear_ratio[k], "a ratio > 0");
        if (k > 0 && !(d->gear_ratio[k] < d->gear_ratio[k - 1]))
            return rbl_error_set(err, RBL_ERR_VALUE, file, -1, "decreasing ratios (lowest gear first)",
                                 "%s = %g after %g", f, d->gear_ratio[k], d->gear_ratio[k - 1]);
    }
    if (d->torque_count < 2)
        return rbl_error_set(err, RBL_ERR_VALUE, file, -1, "at least 2 points", "engine.torque_rpm has %zu entries",
                             d->torque_count);
    for (size_t i = 0; i < d->torque_count; ++i) {
        char f[48];
        snprintf(f, sizeof f, "engine.torque_rpm[%zu]", i);
        CHECK(d->torque_rpm[i] > 0.0, f, d->torque_rpm[i], "rpm > 0");
        if (i > 0 && !(d->torque_rpm[i] > d->torque_rpm[i - 1]))
            return rbl_error_set(err, RBL_ERR_VALUE, file, -1, "increasing rpm (a sorted torque table)",
                                 "%s = %g after %g", f, d->torque_rpm[i], d->torque_rpm[i - 1]);
        snprintf(f, sizeof f, "engine.torque_nm[%zu]", i);
        CHECK(d->torque_nm[i] > 0.0, f, d->torque_nm[i], "> 0");
    }
    CHECK(d->jerk_v_min > 0.0, "jerk.v_min", d->jerk_v_min, "v_min > 0 m/s");
    CHECK(d->jerk_floor > 0.0, "jerk.floor", d->jerk_floor, "floor > 0 1/s^2");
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
        shape[(*ndim)++] = v;
        count *= v;
        lp = end;
    }
    size_t off = hstart + hlen;
    if (off + count * 8 > len) {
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

rbl_status rbl_gg_table_load(const char *path, rbl_table_form form, rbl_gg_table *t, rbl_error *err) {
    memset(t, 0, sizeof *t);
    size_t len = strlen(path);
    if (len > 4 && strcmp(path + len - 4, ".csv") == 0) return table_from_csv(path, form, t, err);
    /* a directory of .npy files */
    t->form = form;
    size_t shape[4], nd;
    char p[1024];
    snprintf(p, sizeof p, "%s/v_list.npy", path);
    rbl_status st = rbl_npy_read(p, &t->v, shape, &nd, err);
    if (!st) t->v_count = shape[0];
    if (!st) {
        snprintf(p, sizeof p, "%s/g_list.npy", path);
        st = rbl_npy_read(p, &t->g, shape, &nd, err);
        if (!st) t->g_count = shape[0];
    }
    size_t nvg = t->v_count * t->g_count;
    if (!st && form == RBL_TABLE_POLAR) {
        snprintf(p, sizeof p, "%s/alpha_list.npy", path);
        st = rbl_npy_read(p, &t->alpha, shape, &nd, err);
        if (!st) t->alpha_count = shape[0];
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
    int *first_gear;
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
    CYAML_FIELD_INT_PTR("first_gear", CYAML_FLAG_OPTIONAL, y_trans, first_gear),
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

rbl_status rbl_vehicle_def_load(const char *path, rbl_vehicle_def *def, rbl_error *err) {
    *def = rbl_vehicle_def_default();
    y_vehicle *y = NULL;
    rbl_status st = rbl_yaml_load(path, &vehicle_schema, (void **)&y, err);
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
            if (y->transmission->first_gear) def->first_gear = *y->transmission->first_gear;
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
    if (st) rbl_vehicle_def_free(def);
    return st;
}
