/* base/: status names, error lines, CSV reading with row-numbered errors, atomic writes, splines against
 * analytic functions, table interpolation, arena, JSON. */
#include "rbl_test.h"

#include <stdlib.h>

#include "rbl_arena.h"
#include "rbl_csv.h"
#include "rbl_range.h"
#include "rbl_json.h"
#include "rbl_math.h"
#include "rbl_spline.h"
#include "rbl_sha256.h"
#include "rbl_status.h"

static void status_names_complete(void **state) {
    (void)state;
    for (int s = 0; s < RBL_STATUS_COUNT; ++s) {
        const char *n = rbl_status_name((rbl_status)s);
        assert_non_null(n);
        assert_true(strncmp(n, "RBL_", 4) == 0);
        assert_string_not_equal(n, "RBL_STATUS_UNKNOWN");
        for (int t = 0; t < s; ++t) assert_string_not_equal(n, rbl_status_name((rbl_status)t));
    }
    assert_string_equal(rbl_status_name(RBL_STATUS_COUNT), "RBL_STATUS_UNKNOWN");
    assert_int_equal(rbl_status_exit_code(RBL_OK), 0);
    assert_int_equal(rbl_status_exit_code(RBL_ERR_FORMAT), 2);
    assert_int_equal(rbl_status_exit_code(RBL_ERR_VALUE), 2);
    assert_int_equal(rbl_status_exit_code(RBL_ERR_INTERNAL), 1);
    assert_int_equal(rbl_status_exit_code(RBL_ERR_NOMEM), 1);
}

static void error_line(void **state) {
    (void)state;
    rbl_error e;
    rbl_error_clear(&e);
    rbl_error_set(&e, RBL_ERR_VALUE, "v.yaml", 7, "> 0", "engine.torque_nm[3] = %d", -12);
    char buf[512];
    rbl_error_format(&e, buf, sizeof buf);
    assert_string_equal(buf, "v.yaml:7: engine.torque_nm[3] = -12, expected > 0");
    rbl_error_set(&e, RBL_ERR_IO, "x.csv", -1, NULL, "cannot open\nnow");
    rbl_error_format(&e, buf, sizeof buf);
    assert_string_equal(buf, "x.csv: cannot open now");
}

static void csv_reads_headers_and_rows(void **state) {
    (void)state;
    char p[512];
    rbl_tmp("rbl_t1.csv", p, sizeof p);
    rbl_write_text(p, "# a comment\n# x_m,y_m\n1,2\n\n3.5, -4e1\n");
    rbl_csv c;
    rbl_error e;
    assert_int_equal(rbl_csv_read(p, &c, &e), RBL_OK);
    assert_int_equal(c.column_count, 2);
    assert_int_equal(c.row_count, 2);
    assert_int_equal(rbl_csv_column(&c, "y_m"), 1);
    double v[2];
    assert_int_equal(rbl_csv_column_numbers(&c, "y_m", v, &e), RBL_OK);
    assert_near(v[0], 2.0, 0.0);
    assert_near(v[1], -40.0, 0.0);
    assert_int_equal(c.lines[1], 5);
    rbl_csv_free(&c);
    /* semicolons and an index column without a name */
    rbl_write_text(p, "s; v\n0; 1\n1; 2\n");
    assert_int_equal(rbl_csv_read(p, &c, &e), RBL_OK);
    assert_int_equal(rbl_csv_column(&c, "v"), 1);
    rbl_csv_free(&c);
    unlink(p);
}

static void csv_errors_name_the_row(void **state) {
    (void)state;
    char p[512], line[1024];
    rbl_tmp("rbl_t2.csv", p, sizeof p);
    rbl_error e;
    rbl_csv c;
    /* a non-number on line 4 */
    rbl_write_text(p, "x_m,y_m\n1,2\n3,4\n5,abc\n");
    assert_int_equal(rbl_csv_read(p, &c, &e), RBL_OK);
    double v[3];
    assert_int_equal(rbl_csv_column_numbers(&c, "y_m", v, &e), RBL_ERR_FORMAT);
    assert_int_equal(e.row, 4);
    rbl_error_format(&e, line, sizeof line);
    assert_non_null(strstr(line, ":4: column y_m = 'abc', expected a finite number"));
    /* NaN is not a number here */
    rbl_csv_free(&c);
    rbl_write_text(p, "x_m,y_m\n1,nan\n");
    assert_int_equal(rbl_csv_read(p, &c, &e), RBL_OK);
    assert_int_equal(rbl_csv_column_numbers(&c, "y_m", v, &e), RBL_ERR_FORMAT);
    assert_int_equal(e.row, 2);
    rbl_csv_free(&c);
    /* too many cells on line 3 */
    rbl_write_text(p, "x_m,y_m\n1,2\n3,4,5\n");
    assert_int_equal(rbl_csv_read(p, &c, &e), RBL_ERR_FORMAT);
    assert_int_equal(e.row, 3);
    /* missing column */
    rbl_write_text(p, "x_m,y_m\n1,2\n");
    assert_int_equal(rbl_csv_read(p, &c, &e), RBL_OK);
    assert_int_equal(rbl_csv_column_numbers(&c, "z_m", v, &e), RBL_ERR_FORMAT);
    assert_non_null(strstr(e.what, "z_m"));
    rbl_csv_free(&c);
    /* empty file, data without header, missing file */
    rbl_write_text(p, "");
    assert_int_equal(rbl_csv_read(p, &c, &e), RBL_ERR_FORMAT);
    rbl_write_text(p, "1,2\n3,4\n");
    assert_int_equal(rbl_csv_read(p, &c, &e), RBL_ERR_FORMAT);
    assert_int_equal(e.row, 1);
    unlink(p);
    assert_int_equal(rbl_csv_read(p, &c, &e), RBL_ERR_IO);
    assert_string_equal(e.file, p);
}

static void atomic_writes(void **state) {
    (void)state;
    char p[512], tmp[600];
    rbl_tmp("rbl_atomic.csv", p, sizeof p);
    unlink(p);
    static const char *const names[] = {"a", "b"};
    rbl_csv_writer w;
    rbl_error e;
    assert_int_equal(rbl_csv_writer_open(&w, p, names, 2, &e), RBL_OK);
    snprintf(tmp, sizeof tmp, "%s", w.tmp_path);
    double row[2] = {1.5, -2.0};
    rbl_csv_writer_row(&w, row, 1);
    /* nothing at the final name before the commit */
    assert_int_not_equal(access(p, F_OK), 0);
    assert_int_equal(access(tmp, F_OK), 0);
    assert_int_equal(rbl_csv_writer_commit(&w, &e), RBL_OK);
    assert_int_equal(access(p, F_OK), 0);
    assert_int_not_equal(access(tmp, F_OK), 0);
    rbl_csv c;
    assert_int_equal(rbl_csv_read(p, &c, &e), RBL_OK);
    assert_int_equal(c.row_count, 1);
    rbl_csv_free(&c);
    unlink(p);
    /* an aborted writer leaves nothing */
    assert_int_equal(rbl_csv_writer_open(&w, p, names, 2, &e), RBL_OK);
    snprintf(tmp, sizeof tmp, "%s", w.tmp_path);
    rbl_csv_writer_row(&w, row, 1);
    rbl_csv_writer_abort(&w);
    assert_int_not_equal(access(p, F_OK), 0);
    assert_int_not_equal(access(tmp, F_OK), 0);
    /* an unwritable place is an IO error naming the file */
    assert_int_equal(rbl_csv_writer_open(&w, "/nonexistent-dir/x.csv", names, 2, &e), RBL_ERR_IO);
    assert_string_equal(e.file, "/nonexistent-dir/x.csv");
}

/* max error of a spline of f against f, f', f'' on a fine sample */
static void spline_errors(const rbl_spline *sp, double a, double b, double (*f)(double, int), double err[3]) {
    err[0] = err[1] = err[2] = 0.0;
    for (int i = 0; i <= 4000; ++i) {
        double t = a + (b - a) * i / 4000.0, o[3];
        rbl_spline_eval(sp, t, 2, o, NULL);
        for (int k = 0; k < 3; ++k) err[k] = fmax(err[k], fabs(o[k] - f(t, k)));
    }
}

static double fsin(double t, int k) { return k == 0 ? sin(t) : (k == 1 ? cos(t) : -sin(t)); }
static double fexp(double t, int k) { (void)k; return exp(t); }

static void spline_periodic_sin(void **state) {
    (void)state;
    double e1[3], e2[3];
    for (int pass = 0; pass < 2; ++pass) {
        size_t n = pass ? 64 : 32;
        double x[64], y[64];
        for (size_t i = 0; i < n; ++i) {
            x[i] = RBL_TWO_PI * (double)i / (double)n;
            y[i] = sin(x[i]);
        }
        rbl_spline sp;
        rbl_error e;
        assert_int_equal(rbl_spline_create(&sp, RBL_SPLINE_PERIODIC, x, y, n, 0, 0, RBL_TWO_PI, &e), RBL_OK);
        spline_errors(&sp, -1.0, 8.0, fsin, pass ? e2 : e1); /* wraps outside one period */
        if (pass) assert_near(rbl_spline_integral(&sp), 0.0, 1e-12);
        rbl_spline_destroy(&sp);
    }
    /* h = 2 pi / 64: cubic error bound 5/384 h^4 max|f''''| = 1.2e-6 */
    assert_true(e2[0] < 1.2e-6);
    assert_true(e2[1] < 2e-4);
    assert_true(e2[2] < 1e-2);
    /* fourth order: halving h divides the error by about 16 */
    assert_near(e1[0] / e2[0], 16.0, 2.0);
}

static void spline_clamped_exp(void **state) {
    (void)state;
    double x[11], y[11];
    for (int i = 0; i < 11; ++i) {
        x[i] = 0.1 * i;
        y[i] = exp(x[i]);
    }
    rbl_spline sp;
    rbl_error e;
    assert_int_equal(rbl_spline_create(&sp, RBL_SPLINE_CLAMPED, x, y, 11, 1.0, exp(1.0), 0, &e), RBL_OK);
    double err[3];
    spline_errors(&sp, 0.0, 1.0, fexp, err);
    /* 5/384 h^4 e = 3.5e-6 */
    assert_true(err[0] < 3.6e-6);
    assert_true(err[1] < 1e-4);
    /* the integral of exp over [0, 1] = e - 1 */
    assert_near(rbl_spline_integral(&sp), exp(1.0) - 1.0, 1e-6);
    rbl_spline_destroy(&sp);
    /* unsorted knots are an error naming the index */
    x[5] = x[4];
    assert_int_equal(rbl_spline_create(&sp, RBL_SPLINE_NATURAL, x, y, 11, 0, 0, 0, &e), RBL_ERR_VALUE);
    assert_non_null(strstr(e.what, "[5]"));
}

/* a NaN query (from a degenerate input upstream) is the first node, flagged as outside, never an index from NaN */
static void axis_locate_nan(void **state) {
    (void)state;
    const double axis[4] = {0.0, 1.0, 2.0, 3.0};
    size_t i = 99;
    double f = -1.0;
    assert_int_equal(rbl_axis_locate(axis, 4, NAN, &i, &f), 1);
    assert_int_equal(i, 0);
    assert_true(f == 0.0);
    assert_int_equal(rbl_axis_locate(axis, 4, 0.0, &i, &f), 0);
    assert_int_equal(rbl_axis_locate(axis, 4, 2.5, &i, &f), 0);
    assert_int_equal(i, 2);
    assert_true(f == 0.5);
}

/* the range check's message: file, line, name, value and the range */
static void range_check_message(void **state) {
    (void)state;
    rbl_error e;
    char line[1400];
    assert_int_equal(rbl_range_check("t.csv", 9, "phi_rad", 0.5, -1.0, 1.0, "rad", &e), RBL_OK);
    assert_int_equal(rbl_range_check("t.csv", 9, "phi_rad", 1000.0, -1.0, 1.0, "rad", &e), RBL_ERR_VALUE);
    rbl_error_format(&e, line, sizeof line);
    assert_string_equal(line, "t.csv:9: phi_rad = 1000, expected -1 <= phi_rad <= 1 rad (docs/input-ranges.md)");
    assert_int_equal(rbl_range_check("t.csv", 9, "x_m", NAN, -1.0, 1.0, "m", &e), RBL_ERR_VALUE);
}

static void table_interpolation(void **state) {
    (void)state;
    double ax[3] = {0.0, 1.0, 3.0}, ay[2] = {-1.0, 1.0}, az[2] = {0.0, 2.0};
    double v2[6], v3[12];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 2; ++j) {
            v2[i * 2 + j] = 1.0 + 2.0 * ax[i] - 3.0 * ay[j] + 0.5 * ax[i] * ay[j];
            for (int k = 0; k < 2; ++k)
                v3[(i * 2 + j) * 2 + k] = 1.0 + ax[i] + 2.0 * ay[j] + 3.0 * az[k] + ax[i] * ay[j] * az[k];
        }
    int cl = 0;
    /* multilinear functions are reproduced exactly inside the grid */
    for (double a = 0.0; a <= 3.0; a += 0.37)
        for (double b = -1.0; b <= 1.0; b += 0.29) {
            assert_near(rbl_interp2(ax, 3, ay, 2, v2, a, b, &cl), 1.0 + 2.0 * a - 3.0 * b + 0.5 * a * b, 1e-12);
            assert_int_equal(cl, 0);
            for (double c = 0.0; c <= 2.0; c += 0.5)
                assert_near(rbl_interp3(ax, 3, ay, 2, az, 2, v3, a, b, c, &cl), 1.0 + a + 2 * b + 3 * c + a * b * c,
                            1e-12);
        }
    /* outside: clamped to the edge and flagged */
    assert_near(rbl_interp2(ax, 3, ay, 2, v2, 5.0, 0.0, &cl), 1.0 + 6.0, 1e-12);
    assert_int_equal(cl, 1);
    double y1[3] = {0.0, 10.0, 30.0};
    assert_near(rbl_interp1(ax, y1, 3, 2.0), 20.0, 1e-12);
    assert_near(rbl_interp1(ax, y1, 3, -5.0), 0.0, 0.0);
    double bad[3] = {0.0, 2.0, 1.0};
    rbl_error e;
    assert_int_equal(rbl_axis_check("t.csv", "v", bad, 3, &e), RBL_ERR_VALUE);
    assert_non_null(strstr(e.what, "v[2]"));
}

static void arena_allocates_aligned(void **state) {
    (void)state;
    rbl_arena a;
    assert_int_equal(rbl_arena_init(&a, 1024), 0);
    void *p = rbl_arena_alloc(&a, 3);
    void *q = rbl_arena_alloc(&a, 8);
    assert_true(((uintptr_t)p % 16) == 0 && ((uintptr_t)q % 16) == 0);
    size_t m = rbl_arena_mark(&a);
    double *d = rbl_arena_doubles(&a, 10);
    assert_non_null(d);
    assert_near(d[9], 0.0, 0.0);
    assert_null(rbl_arena_alloc(&a, 2000));
    rbl_arena_rewind(&a, m);
    assert_int_equal(rbl_arena_mark(&a), m);
    rbl_arena_free(&a);
}

static void json_text(void **state) {
    (void)state;
    rbl_text t;
    rbl_text_init(&t);
    rbl_json_begin(&t);
    rbl_json_number(&t, "lap_time_s", 89.5);
    rbl_json_number(&t, "bad", NAN);
    rbl_json_string(&t, "name", "a\"b");
    rbl_json_end(&t);
    assert_non_null(strstr(t.data, "\"lap_time_s\": 89.5"));
    assert_non_null(strstr(t.data, "\"bad\": null"));
    assert_non_null(strstr(t.data, "\"a\\\"b\""));
    rbl_text_free(&t);
}

/* SHA-256 against FIPS 180-4's examples (one block, two blocks, empty) and a file fed in pieces. */
static void sha256_vectors(void **state) {
    (void)state;
    static const struct {
        const char *text, *hex;
    } v[] = {
        {"abc", "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"},
        {"abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq",
         "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1"},
        {"", "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855"},
    };
    for (size_t k = 0; k < sizeof v / sizeof v[0]; ++k) {
        rbl_sha256 s;
        char hex[65];
        rbl_sha256_init(&s);
        rbl_sha256_update(&s, v[k].text, strlen(v[k].text));
        rbl_sha256_final(&s, hex);
        assert_string_equal(hex, v[k].hex);
    }
    /* a million 'a' from a file (FIPS 180-4's long example), read in 64 KiB blocks */
    char path[512], hex[65];
    snprintf(path, sizeof path, "%s/sha256_a.txt", RBL_TEST_TMP);
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    for (int i = 0; i < 1000000; ++i) fputc('a', f);
    fclose(f);
    long long size = 0;
    assert_int_equal(rbl_sha256_file(path, hex, &size), 0);
    assert_true(size == 1000000);
    assert_string_equal(hex, "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
    assert_int_equal(rbl_sha256_file("/nonexistent/file", hex, &size), -1);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(status_names_complete), cmocka_unit_test(error_line),
        cmocka_unit_test(csv_reads_headers_and_rows), cmocka_unit_test(csv_errors_name_the_row),
        cmocka_unit_test(atomic_writes), cmocka_unit_test(spline_periodic_sin),
        cmocka_unit_test(spline_clamped_exp), cmocka_unit_test(table_interpolation), cmocka_unit_test(axis_locate_nan),
        cmocka_unit_test(range_check_message),
        cmocka_unit_test(arena_allocates_aligned), cmocka_unit_test(json_text),
        cmocka_unit_test(sha256_vectors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
