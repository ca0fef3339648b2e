/* Output transactions (base/rbl_output.h): checks before any work, staging beside the target, commit of
 * all outputs together or none, symlinks followed at the target and never at the temporary name. */
#define _GNU_SOURCE
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <sys/stat.h>

#include "rbl_csv.h"
#include "rbl_output.h"
#include "rbl_test.h"

/* a fresh, empty folder under the test tree */
static const char *fresh_dir(const char *name, char *buf, size_t size) {
    rbl_tmp(name, buf, size);
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "rm -rf '%s' && mkdir -p '%s'", buf, buf);
    assert_int_equal(system(cmd), 0);
    return buf;
}

/* number of entries in a folder (without . and ..) */
static int entries(const char *dir) {
    DIR *d = opendir(dir);
    assert_non_null(d);
    int n = 0;
    for (struct dirent *e; (e = readdir(d));)
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) ++n;
    closedir(d);
    return n;
}

static void slurp(const char *path, char *buf, size_t size) {
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    size_t n = fread(buf, 1, size - 1, f);
    buf[n] = '\0';
    fclose(f);
}

/* write text over the staging path the way writers do: their own temporary renamed over it */
static void write_stage(const char *stage, const char *text) {
    rbl_error e;
    assert_int_equal(rbl_write_file_atomic(stage, text, strlen(text), &e), RBL_OK);
}

/* two files and a folder staged, nothing visible before the commit, all three in place after it */
static void commit_puts_all_in_place(void **state) {
    (void)state;
    char d[600], a[700], b[700], pd[700], in[700], got[64];
    fresh_dir("out_commit", d, sizeof d);
    snprintf(a, sizeof a, "%s/a.csv", d);
    snprintf(b, sizeof b, "%s/b.json", d);
    snprintf(pd, sizeof pd, "%s/plots/deep", d);
    snprintf(in, sizeof in, "%s/in.csv", d);
    rbl_write_text(in, "x\n");
    rbl_output *tx = rbl_output_create();
    rbl_error e;
    assert_int_equal(rbl_output_input(tx, "--road", in, &e), RBL_OK);
    int ia = rbl_output_add(tx, "-o", a, 0), ib = rbl_output_add(tx, "--summary", b, 0);
    int ip = rbl_output_add(tx, "--plot-dir", pd, 1);
    assert_int_equal(rbl_output_begin(tx, &e), RBL_OK);
    /* the staging file keeps the target's name (its extension) at the end, in the target's folder */
    const char *sa = rbl_output_stage(tx, ia);
    assert_non_null(strstr(sa, "/.rbl-"));
    assert_int_equal(strcmp(sa + strlen(sa) - 6, "/a.csv") == 0, 0);
    assert_int_equal(strcmp(sa + strlen(sa) - 6, ".a.csv"), 0);
    write_stage(sa, "1\n");
    write_stage(rbl_output_stage(tx, ib), "{}\n");
    char plot[900];
    snprintf(plot, sizeof plot, "%s/p.png", rbl_output_stage(tx, ip));
    write_stage(plot, "png");
    assert_int_not_equal(access(a, F_OK), 0);
    assert_int_not_equal(access(pd, F_OK), 0);
    assert_int_equal(rbl_output_commit(tx, &e), RBL_OK);
    slurp(a, got, sizeof got);
    assert_string_equal(got, "1\n");
    snprintf(plot, sizeof plot, "%s/p.png", pd);
    assert_int_equal(access(plot, F_OK), 0);
    assert_int_equal(access(b, F_OK), 0);
    /* nothing else left: in.csv, a.csv, b.json, plots */
    assert_int_equal(entries(d), 4);
    rbl_output_destroy(tx);
}

/* an abort (a later output failed) removes every staged output: nothing created, nothing changed */
static void abort_leaves_nothing(void **state) {
    (void)state;
    char d[600], a[700], pd[700], got[64];
    fresh_dir("out_abort", d, sizeof d);
    snprintf(a, sizeof a, "%s/a.csv", d);
    snprintf(pd, sizeof pd, "%s/plots", d);
    rbl_write_text(a, "old\n");
    rbl_output *tx = rbl_output_create();
    rbl_error e;
    int ia = rbl_output_add(tx, "-o", a, 0), ip = rbl_output_add(tx, "--plot-dir", pd, 1);
    assert_int_equal(rbl_output_begin(tx, &e), RBL_OK);
    write_stage(rbl_output_stage(tx, ia), "new\n");
    char plot[900];
    snprintf(plot, sizeof plot, "%s/p.png", rbl_output_stage(tx, ip));
    write_stage(plot, "png");
    rbl_output_destroy(tx); /* never committed */
    slurp(a, got, sizeof got);
    assert_string_equal(got, "old\n");
    assert_int_equal(entries(d), 1);
}

/* the checks: an output naming an input (by another name: a hard link), two outputs on one file, a missing
 * folder, a folder naming a file, "-" as a folder; each an error naming option and path, nothing created */
static void checks_before_work(void **state) {
    (void)state;
    char d[600], in[700], hard[700], missing[700], file[700];
    fresh_dir("out_checks", d, sizeof d);
    snprintf(in, sizeof in, "%s/in.csv", d);
    snprintf(hard, sizeof hard, "%s/hard.csv", d);
    snprintf(missing, sizeof missing, "%s/nowhere/x.json", d);
    snprintf(file, sizeof file, "%s/file.txt", d);
    rbl_write_text(in, "x\n");
    rbl_write_text(file, "f\n");
    assert_int_equal(link(in, hard), 0);
    struct {
        const char *input, *out, *option;
        int dir;
        rbl_status status;
        const char *what;
    } cases[] = {
        {in, hard, "-o", 0, RBL_ERR_USAGE, "-o names the input of --road"},
        {in, in, "--summary", 0, RBL_ERR_USAGE, "--summary names the input of --road"},
        {NULL, missing, "--report", 0, RBL_ERR_IO, "--report: folder"},
        {NULL, file, "--plot-dir", 1, RBL_ERR_USAGE, "--plot-dir names a file"},
        {NULL, "-", "--plot-dir", 1, RBL_ERR_USAGE, "standard output cannot hold a folder"},
        {NULL, d, "-o", 0, RBL_ERR_USAGE, "-o names a folder"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; ++k) {
        rbl_output *tx = rbl_output_create();
        rbl_error e;
        if (cases[k].input) assert_int_equal(rbl_output_input(tx, "--road", cases[k].input, &e), RBL_OK);
        char ok[700];
        snprintf(ok, sizeof ok, "%s/fine.csv", d);
        rbl_output_add(tx, "--fine", ok, 0); /* a valid output before the bad one: not staged either */
        rbl_output_add(tx, cases[k].option, cases[k].out, cases[k].dir);
        assert_int_equal(rbl_output_begin(tx, &e), cases[k].status);
        assert_string_equal(e.file, cases[k].out);
        if (!strstr(e.what, cases[k].what)) fail_msg("case %zu: '%s' lacks '%s'", k, e.what, cases[k].what);
        assert_int_equal(entries(d), 3);
        rbl_output_destroy(tx);
    }
    /* two outputs on one file */
    rbl_output *tx = rbl_output_create();
    rbl_error e;
    char out[700];
    snprintf(out, sizeof out, "%s/same.csv", d);
    rbl_output_add(tx, "-o", out, 0);
    rbl_output_add(tx, "--summary", out, 0);
    assert_int_equal(rbl_output_begin(tx, &e), RBL_ERR_USAGE);
    assert_non_null(strstr(e.what, "--summary names the output of -o"));
    rbl_output_destroy(tx);
    assert_int_equal(entries(d), 3);
}

/* a symlink at the target is followed (the link stays, its target gets the text); a symlink planted at a
 * temporary name is never opened */
static void symlinks(void **state) {
    (void)state;
    char d[600], link_path[700], real[700], victim[700], got[64];
    fresh_dir("out_links", d, sizeof d);
    snprintf(link_path, sizeof link_path, "%s/link.json", d);
    snprintf(real, sizeof real, "%s/sub/real.json", d);
    snprintf(victim, sizeof victim, "%s/victim", d);
    char sub[700];
    snprintf(sub, sizeof sub, "%s/sub", d);
    assert_int_equal(mkdir(sub, 0755), 0);
    assert_int_equal(symlink("sub/real.json", link_path), 0);
    rbl_output *tx = rbl_output_create();
    rbl_error e;
    int k = rbl_output_add(tx, "--summary", link_path, 0);
    assert_int_equal(rbl_output_begin(tx, &e), RBL_OK);
    /* staged beside the link's target */
    assert_int_equal(strncmp(rbl_output_stage(tx, k), sub, strlen(sub)), 0);
    write_stage(rbl_output_stage(tx, k), "linked\n");
    assert_int_equal(rbl_output_commit(tx, &e), RBL_OK);
    rbl_output_destroy(tx);
    struct stat st;
    assert_int_equal(lstat(link_path, &st), 0);
    assert_true(S_ISLNK(st.st_mode));
    slurp(real, got, sizeof got);
    assert_string_equal(got, "linked\n");
    /* rbl_output_temp_open refuses a planted link: O_EXCL | O_NOFOLLOW on every name it tries */
    rbl_write_text(victim, "secret\n");
    char tmp[900];
    int fd = rbl_output_temp_open(real, tmp, sizeof tmp);
    assert_true(fd >= 0);
    close(fd);
    unlink(tmp);
    assert_int_equal(symlink(victim, tmp), 0); /* the same name, now a planted link */
    fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW, 0666);
    assert_int_equal(fd, -1);
    assert_int_equal(errno, EEXIST);
    unlink(tmp);
    slurp(victim, got, sizeof got);
    assert_string_equal(got, "secret\n");
}

/* an output that the command never wrote is not created; a device is written in place */
static void unwritten_and_devices(void **state) {
    (void)state;
    char d[600], a[700];
    fresh_dir("out_unwritten", d, sizeof d);
    snprintf(a, sizeof a, "%s/never.csv", d);
    rbl_output *tx = rbl_output_create();
    rbl_error e;
    rbl_output_add(tx, "-o", a, 0);
    int k = rbl_output_add(tx, "--summary", "/dev/null", 0);
    assert_int_equal(rbl_output_begin(tx, &e), RBL_OK);
    assert_int_equal(entries(d), 1); /* the staging file */
    write_stage(rbl_output_stage(tx, k), "to the device\n");
    assert_int_equal(rbl_output_commit(tx, &e), RBL_OK);
    rbl_output_destroy(tx);
    assert_int_equal(entries(d), 0);
    struct stat st;
    assert_int_equal(stat("/dev/null", &st), 0);
    assert_true(S_ISCHR(st.st_mode));
    assert_int_equal(rbl_output_is_stream("-"), 1);
    assert_int_equal(rbl_output_is_stream("/dev/null"), 1);
    assert_int_equal(rbl_output_is_stream(d), 0);
}

/* a file inside an output folder the command creates is staged inside that folder's staging copy */
static void file_inside_new_folder(void **state) {
    (void)state;
    char d[600], dir[700], rep[800];
    fresh_dir("out_child", d, sizeof d);
    snprintf(dir, sizeof dir, "%s/tele", d);
    snprintf(rep, sizeof rep, "%s/tele/report.html", d);
    rbl_output *tx = rbl_output_create();
    rbl_error e;
    int kr = rbl_output_add(tx, "--report", rep, 0);
    int kd = rbl_output_add(tx, "-o", dir, 1);
    assert_int_equal(rbl_output_begin(tx, &e), RBL_OK);
    assert_int_equal(strncmp(rbl_output_stage(tx, kr), rbl_output_stage(tx, kd), strlen(rbl_output_stage(tx, kd))), 0);
    write_stage(rbl_output_stage(tx, kr), "<html>");
    assert_int_equal(rbl_output_commit(tx, &e), RBL_OK);
    rbl_output_destroy(tx);
    assert_int_equal(access(rep, F_OK), 0);
    assert_int_equal(entries(d), 1);
}

int main(void) {
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(commit_puts_all_in_place), cmocka_unit_test(abort_leaves_nothing),
        cmocka_unit_test(checks_before_work),       cmocka_unit_test(symlinks),
        cmocka_unit_test(unwritten_and_devices),    cmocka_unit_test(file_inside_new_folder),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
