#define _GNU_SOURCE
#include "rbl_output.h"

#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <ftw.h>
#include <limits.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <time.h>
#include <unistd.h>

#define TX_PATH 4096

/* How an output is put in place at the commit. */
typedef enum kind {
    KIND_RENAME,     /* a file: the staged file renamed over the target (in the same folder) */
    KIND_STDOUT,     /* "-": the staged file (in the temporary folder) copied to standard output */
    KIND_STREAM,     /* a character device, FIFO or /dev, /proc name: copied into it, opened for writing */
    KIND_CHILD,      /* a file inside an output folder of the transaction: moved with that folder */
    KIND_DIR_NEW,    /* a missing folder: the staged folder (beside it) renamed to its name */
    KIND_DIR_MERGE   /* an existing folder: the staged folder's entries moved into it */
} kind;

typedef struct entry {
    char *option;       /* the option that named it, for messages */
    char *path;         /* as given */
    int dir;            /* an output folder */
    kind how;           /* set by rbl_output_begin */
    char target[TX_PATH]; /* symlinks followed */
    char real[TX_PATH]; /* canonical form of target (the folder's realpath and the name), for comparisons */
    char stage[TX_PATH]; /* the staging path; empty when nothing is staged */
    char top[TX_PATH];  /* a missing folder: the highest missing folder of its target, then its staged copy */
    char top_target[TX_PATH]; /* ... and where that staged copy goes */
    int exists;         /* target exists (dev and ino valid) */
    dev_t dev;
    ino_t ino;
    dev_t stage_dev;    /* the staging file as created: still this inode at the commit means never written */
    ino_t stage_ino;
} entry;

struct rbl_output {
    entry *inputs, *outputs;
    size_t input_count, output_count, input_cap, output_cap;
};

static char *dup_string(const char *s) {
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (d) memcpy(d, s, n);
    return d;
}

rbl_output *rbl_output_create(void) { return calloc(1, sizeof(rbl_output)); }

static void free_entries(entry *e, size_t n) {
    for (size_t k = 0; k < n; ++k) {
        free(e[k].option);
        free(e[k].path);
    }
    free(e);
}

void rbl_output_destroy(rbl_output *tx) {
    if (!tx) return;
    rbl_output_abort(tx);
    free_entries(tx->inputs, tx->input_count);
    free_entries(tx->outputs, tx->output_count);
    free(tx);
}

/* append one entry to a growable array; NULL when out of memory */
static entry *push(entry **list, size_t *count, size_t *cap, const char *option, const char *path) {
    if (*count == *cap) {
        size_t nc = *cap ? 2 * *cap : 8;
        entry *n = realloc(*list, nc * sizeof *n);
        if (!n) return NULL;
        *list = n;
        *cap = nc;
    }
    entry *e = &(*list)[*count];
    memset(e, 0, sizeof *e);
    e->option = dup_string(option);
    e->path = dup_string(path);
    if (!e->option || !e->path) {
        free(e->option);
        free(e->path);
        return NULL;
    }
    ++*count;
    return e;
}

rbl_status rbl_output_input(rbl_output *tx, const char *option, const char *path, rbl_error *err) {
    if (!push(&tx->inputs, &tx->input_count, &tx->input_cap, option, path))
        return rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory");
    return RBL_OK;
}

int rbl_output_add(rbl_output *tx, const char *option, const char *path, int dir) {
    entry *e = push(&tx->outputs, &tx->output_count, &tx->output_cap, option, path);
    if (!e) return -1;
    e->dir = dir;
    return (int)(tx->output_count - 1);
}

/* ---- paths ---- */

/* a name in /dev or /proc (/dev/stdout, /proc/self/fd/1): written in place, never replaced */
static int special_name(const char *path) {
    return strncmp(path, "/dev/", 5) == 0 || strncmp(path, "/proc/", 6) == 0;
}


/* the folder part of path into out ("." when there is none) and a pointer to the name part of path */
static const char *split(const char *path, char *folder, size_t size) {
    const char *slash = strrchr(path, '/');
    if (!slash) {
        snprintf(folder, size, ".");
        return path;
    }
    size_t n = (size_t)(slash - path);
    if (n == 0) n = 1; /* "/name": the root */
    if (n >= size) n = size - 1;
    memcpy(folder, path, n);
    folder[n] = '\0';
    return slash + 1;
}

int rbl_output_follow(const char *path, char *out, size_t size) {
    char cur[TX_PATH], link[TX_PATH], folder[TX_PATH];
    if ((size_t)snprintf(cur, sizeof cur, "%s", path) >= sizeof cur) goto fail;
    /* a chain of links: each relative one is read from its own folder */
    for (int hop = 0; hop < 40; ++hop) {
        struct stat st;
        if (lstat(cur, &st) != 0 || !S_ISLNK(st.st_mode)) {
            if ((size_t)snprintf(out, size, "%s", cur) >= size) goto fail;
            return 0;
        }
        ssize_t n = readlink(cur, link, sizeof link - 1);
        if (n < 0) goto fail;
        link[n] = '\0';
        if (link[0] == '/' || !strchr(cur, '/')) {
            snprintf(cur, sizeof cur, "%s", link); /* absolute, or relative to the current folder */
        } else {
            split(cur, folder, sizeof folder);
            if ((size_t)snprintf(cur, sizeof cur, "%s/%s", folder, link) >= sizeof cur) goto fail;
        }
    }
fail:
    snprintf(out, size, "%s", path);
    return -1;
}

/* the canonical name of a path whose folder exists: realpath(folder)/name; the path itself when the folder
 * cannot be resolved */
static void canonical(const char *path, char *out, size_t size) {
    char folder[TX_PATH], rp[PATH_MAX];
    const char *name = split(path, folder, sizeof folder);
    if (!realpath(folder, rp)) {
        snprintf(out, size, "%s", path);
        return;
    }
    int n = strcmp(name, "") == 0 || strcmp(name, ".") == 0
                ? snprintf(out, size, "%s", rp)
                : snprintf(out, size, "%s%s%s", rp, strcmp(rp, "/") == 0 ? "" : "/", name);
    if (n < 0 || (size_t)n >= size) snprintf(out, size, "%s", path);
}

int rbl_output_is_stream(const char *path) {
    if (strcmp(path, "-") == 0) return 1;
    struct stat st;
    if (stat(path, &st) != 0) return 0;
    return S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode) || (special_name(path) && !S_ISDIR(st.st_mode));
}

/* a random 12-hex-digit tag for temporary names */
static void random_tag(char *tag) {
    static unsigned counter;
    uint64_t r = 0;
    if (getrandom(&r, sizeof r, GRND_NONBLOCK) != (ssize_t)sizeof r)
        r = ((uint64_t)getpid() << 32) ^ (uint64_t)time(NULL) ^ ((uint64_t)clock() << 16) ^ ++counter;
    snprintf(tag, 13, "%012llx", (unsigned long long)(r & 0xffffffffffffULL));
}

int rbl_output_temp_open(const char *target, char *tmp, size_t size) {
    char folder[TX_PATH];
    const char *name = split(target, folder, sizeof folder);
    size_t len = strlen(name);
    if (len > 200) name += len - 200; /* keep the name within NAME_MAX, with its extension */
    for (int attempt = 0; attempt < 100; ++attempt) {
        char tag[16];
        random_tag(tag);
        if ((size_t)snprintf(tmp, size, "%s/.rbl-%s.%s", folder, tag, name) >= size) {
            errno = ENAMETOOLONG;
            return -1;
        }
        /* O_EXCL | O_NOFOLLOW: a file or a symlink planted under this name is never opened */
        int fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
        if (fd >= 0 || errno != EEXIST) return fd;
    }
    errno = EEXIST;
    return -1;
}

/* ---- begin: checks ---- */

/* resolve one entry: its target (symlinks followed), canonical name and identity when it exists */
static void resolve(entry *e) {
    /* /dev/stdout and /proc/self/fd/N are magic links (to "pipe:[N]"): opened by their own name */
    if (special_name(e->path)) snprintf(e->target, sizeof e->target, "%s", e->path);
    else rbl_output_follow(e->path, e->target, sizeof e->target);
    canonical(e->target, e->real, sizeof e->real);
    struct stat st;
    e->exists = stat(e->target, &st) == 0;
    if (e->exists) {
        e->dev = st.st_dev;
        e->ino = st.st_ino;
    }
}

static int same_file(const entry *a, const entry *b) {
    if (a->exists && b->exists && a->dev == b->dev && a->ino == b->ino) return 1;
    return strcmp(a->real, b->real) == 0;
}

/* the output folder of tx (other than self) whose target is folder, or NULL */
static const entry *folder_output(const rbl_output *tx, const char *folder) {
    char real[TX_PATH];
    canonical(folder, real, sizeof real);
    for (size_t k = 0; k < tx->output_count; ++k) {
        const entry *d = &tx->outputs[k];
        if (d->dir && strcmp(d->path, "-") != 0 && (strcmp(d->real, real) == 0 || strcmp(d->target, folder) == 0))
            return d;
    }
    return NULL;
}

/* decide how an output file is written; an error when its folder is missing or it names a folder */
static rbl_status classify_file(const rbl_output *tx, entry *e, rbl_error *err) {
    if (strcmp(e->path, "-") == 0) {
        e->how = KIND_STDOUT;
        return RBL_OK;
    }
    struct stat st;
    if (stat(e->target, &st) == 0) {
        if (S_ISDIR(st.st_mode))
            return rbl_error_set(err, RBL_ERR_USAGE, e->path, -1, "a file name", "%s names a folder", e->option);
        e->how = (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode) || special_name(e->path)) ? KIND_STREAM : KIND_RENAME;
        return RBL_OK;
    }
    if (special_name(e->path))
        return rbl_error_set(err, RBL_ERR_USAGE, e->path, -1, "an existing device or a file elsewhere",
                             "%s names a missing file under /dev or /proc", e->option);
    char folder[TX_PATH];
    split(e->target, folder, sizeof folder);
    if (stat(folder, &st) == 0) {
        if (!S_ISDIR(st.st_mode))
            return rbl_error_set(err, RBL_ERR_USAGE, e->path, -1, "an existing folder", "%s: %s is not a folder",
                                 e->option, folder);
        e->how = KIND_RENAME;
        return RBL_OK;
    }
    /* a file inside a folder that this command creates (telemetry -o DIR --report DIR/report.html) */
    if (folder_output(tx, folder)) {
        e->how = KIND_CHILD;
        return RBL_OK;
    }
    return rbl_error_set(err, RBL_ERR_IO, e->path, -1, "an existing folder", "%s: folder %s does not exist",
                         e->option, folder);
}

/* decide how an output folder is written; an error for "-", a file, or a missing parent */
static rbl_status classify_dir(entry *e, rbl_error *err) {
    if (strcmp(e->path, "-") == 0)
        return rbl_error_set(err, RBL_ERR_USAGE, e->path, -1, "a folder name", "%s: standard output cannot hold a folder",
                             e->option);
    struct stat st;
    if (stat(e->target, &st) == 0) {
        if (!S_ISDIR(st.st_mode))
            return rbl_error_set(err, RBL_ERR_USAGE, e->path, -1, "a folder (or a name to create one)",
                                 "%s names a file", e->option);
        e->how = KIND_DIR_MERGE;
        return RBL_OK;
    }
    /* a missing folder (and missing folders above it, as mkdir -p): the nearest existing one must be a folder */
    char up[TX_PATH], top[TX_PATH];
    snprintf(top, sizeof top, "%s", e->target);
    split(top, up, sizeof up);
    while (stat(up, &st) != 0 && strcmp(up, top) != 0) {
        snprintf(top, sizeof top, "%s", up);
        split(top, up, sizeof up);
    }
    if (stat(up, &st) != 0 || !S_ISDIR(st.st_mode))
        return rbl_error_set(err, RBL_ERR_USAGE, e->path, -1, "a folder (or a name to create one)", "%s: %s is not a folder",
                             e->option, up);
    snprintf(e->top, sizeof e->top, "%s", top);
    e->how = KIND_DIR_NEW;
    return RBL_OK;
}

/* an output may not name an input or another output (streams excepted: /dev/null twice is fine) */
static rbl_status check_conflicts(const rbl_output *tx, size_t k, rbl_error *err) {
    const entry *e = &tx->outputs[k];
    if (e->how == KIND_STDOUT || e->how == KIND_STREAM) return RBL_OK;
    for (size_t i = 0; i < tx->input_count; ++i)
        if (same_file(e, &tx->inputs[i]))
            return rbl_error_set(err, RBL_ERR_USAGE, e->path, -1, "an output that is not an input",
                                 "%s names the input of %s", e->option, tx->inputs[i].option);
    for (size_t j = 0; j < k; ++j) {
        const entry *o = &tx->outputs[j];
        if (o->how != KIND_STDOUT && o->how != KIND_STREAM && same_file(e, o))
            return rbl_error_set(err, RBL_ERR_USAGE, e->path, -1, "a different file for each output",
                                 "%s names the output of %s", e->option, o->option);
    }
    return RBL_OK;
}

/* ---- begin: staging ---- */

static void remove_tree(const char *path);

static int process_umask(void) {
    mode_t m = umask(022);
    umask(m);
    return (int)m;
}

/* a file inside an output folder of tx: its place in that folder's staging copy */
static rbl_status stage_child(const rbl_output *tx, entry *e, rbl_error *err) {
    char folder[TX_PATH];
    const char *name = split(e->target, folder, sizeof folder);
    const entry *d = folder_output(tx, folder);
    if ((size_t)snprintf(e->stage, sizeof e->stage, "%s/%s", d->stage, name) >= sizeof e->stage)
        return rbl_error_set(err, RBL_ERR_USAGE, e->path, -1, "a shorter name", "%s: path too long", e->option);
    return RBL_OK;
}

/* an existing folder: a hidden staging folder inside it, whose entries the commit moves up */
static rbl_status stage_merge(entry *e, rbl_error *err) {
    int n = snprintf(e->stage, sizeof e->stage, "%s/.rbl-XXXXXX", e->target);
    if (n < 0 || (size_t)n >= sizeof e->stage || !mkdtemp(e->stage)) {
        int code = n < 0 || (size_t)n >= sizeof e->stage ? ENAMETOOLONG : errno;
        e->stage[0] = '\0';
        return rbl_error_set(err, RBL_ERR_IO, e->path, -1, "a writable folder", "%s: cannot create a folder there: %s",
                             e->option, strerror(code));
    }
    return RBL_OK;
}

/* a missing folder: its highest missing ancestor staged beside that one, the rest of the chain inside */
static rbl_status stage_new_dir(entry *e, rbl_error *err) {
    char folder[TX_PATH], staged_top[TX_PATH], target_top[TX_PATH];
    const char *name = split(e->top, folder, sizeof folder);
    size_t top_len = strlen(e->top);
    int n = snprintf(staged_top, sizeof staged_top, "%s/.rbl-%.200s.XXXXXX", folder, name);
    if (n < 0 || (size_t)n >= sizeof staged_top || !mkdtemp(staged_top)) {
        int code = n < 0 || (size_t)n >= sizeof staged_top ? ENAMETOOLONG : errno;
        return rbl_error_set(err, RBL_ERR_IO, e->path, -1, "a writable folder", "%s: cannot create a folder there: %s",
                             e->option, strerror(code));
    }
    /* mkdtemp makes it 0700: the folder gets the mode mkdir would give it */
    chmod(staged_top, (mode_t)(0777 & ~process_umask()));
    if ((size_t)snprintf(e->stage, sizeof e->stage, "%s%s", staged_top, e->target + top_len) >= sizeof e->stage) {
        rmdir(staged_top);
        e->stage[0] = '\0';
        return rbl_error_set(err, RBL_ERR_USAGE, e->path, -1, "a shorter name", "%s: path too long", e->option);
    }
    /* top holds the staged copy from here on (commit renames it to top_target, abort removes it) */
    snprintf(target_top, sizeof target_top, "%s", e->top);
    snprintf(e->top, sizeof e->top, "%s", staged_top);
    snprintf(e->top_target, sizeof e->top_target, "%s", target_top);
    for (char *c = e->stage + strlen(staged_top) + 1; *c; ++c) {
        if (*c != '/') continue;
        *c = '\0';
        mkdir(e->stage, 0777);
        *c = '/';
    }
    if (strcmp(e->stage, staged_top) != 0 && mkdir(e->stage, 0777) != 0 && errno != EEXIST) {
        int code = errno;
        remove_tree(staged_top);
        e->stage[0] = '\0';
        return rbl_error_set(err, RBL_ERR_IO, e->path, -1, "a writable folder", "%s: cannot create: %s", e->option,
                             strerror(code));
    }
    return RBL_OK;
}

/* a file: a new temporary file beside its target, or for standard output and devices in the temporary
 * folder; its inode is remembered to tell at the commit whether the command wrote it */
static rbl_status stage_file(entry *e, rbl_error *err) {
    char where[TX_PATH];
    if (e->how == KIND_RENAME) {
        snprintf(where, sizeof where, "%s", e->target);
    } else {
        /* the target's name at the end, so that its extension (a report's .html) is kept */
        char folder[TX_PATH];
        const char *t = getenv("TMPDIR"), *name = split(e->target, folder, sizeof folder);
        snprintf(where, sizeof where, "%s/%.200s", t && *t ? t : "/tmp", name);
    }
    struct stat st;
    int fd = rbl_output_temp_open(where, e->stage, sizeof e->stage);
    if (fd < 0 || fstat(fd, &st) != 0) {
        int code = errno;
        if (fd >= 0) {
            close(fd);
            unlink(e->stage);
        }
        e->stage[0] = '\0';
        return rbl_error_set(err, RBL_ERR_IO, e->path, -1, "a writable folder", "%s: cannot create a file there: %s",
                             e->option, strerror(code));
    }
    close(fd);
    e->stage_dev = st.st_dev;
    e->stage_ino = st.st_ino;
    return RBL_OK;
}

/* create the staging file or folder of e (children after their folders) */
static rbl_status stage(const rbl_output *tx, entry *e, rbl_error *err) {
    switch (e->how) {
    case KIND_CHILD: return stage_child(tx, e, err);
    case KIND_DIR_MERGE: return stage_merge(e, err);
    case KIND_DIR_NEW: return stage_new_dir(e, err);
    default: return stage_file(e, err);
    }
}

rbl_status rbl_output_begin(rbl_output *tx, rbl_error *err) {
    rbl_status st = RBL_OK;
    for (size_t i = 0; i < tx->input_count; ++i) resolve(&tx->inputs[i]);
    for (size_t k = 0; k < tx->output_count; ++k) resolve(&tx->outputs[k]);
    /* every check before anything is created: folders first (files may sit in them) */
    for (size_t k = 0; k < tx->output_count && !st; ++k)
        if (tx->outputs[k].dir) st = classify_dir(&tx->outputs[k], err);
    for (size_t k = 0; k < tx->output_count && !st; ++k)
        if (!tx->outputs[k].dir) st = classify_file(tx, &tx->outputs[k], err);
    for (size_t k = 0; k < tx->output_count && !st; ++k) st = check_conflicts(tx, k, err);
    /* then the staging files and folders, folders first for their children */
    for (int pass = 0; pass < 2 && !st; ++pass)
        for (size_t k = 0; k < tx->output_count && !st; ++k) {
            entry *e = &tx->outputs[k];
            int first = e->dir;
            if ((pass == 0) == first) st = stage(tx, e, err);
        }
    if (st) rbl_output_abort(tx);
    return st;
}

const char *rbl_output_stage(const rbl_output *tx, int index) {
    if (index < 0 || (size_t)index >= tx->output_count || !tx->outputs[index].stage[0]) return NULL;
    return tx->outputs[index].stage;
}

/* ---- commit and abort ---- */

static int remove_one(const char *path, const struct stat *st, int flag, struct FTW *ftw) {
    (void)st;
    (void)flag;
    (void)ftw;
    remove(path);
    return 0;
}

static void remove_tree(const char *path) { nftw(path, remove_one, 16, FTW_DEPTH | FTW_PHYS); }

void rbl_output_abort(rbl_output *tx) {
    if (!tx) return;
    for (size_t k = 0; k < tx->output_count; ++k) {
        entry *e = &tx->outputs[k];
        if (!e->stage[0]) continue;
        if (e->dir) remove_tree(e->how == KIND_DIR_NEW ? e->top : e->stage);
        else if (e->how != KIND_CHILD) unlink(e->stage);
        e->stage[0] = '\0';
    }
}

/* 1 when the staging file of e was replaced or written since rbl_output_begin created it */
static int written(const entry *e) {
    struct stat st;
    if (lstat(e->stage, &st) != 0) return 0;
    return !(st.st_dev == e->stage_dev && st.st_ino == e->stage_ino && st.st_size == 0);
}

/* copy the staged file into fd (standard output, a device, a FIFO) */
static int copy_into(const char *from, int fd) {
    int in = open(from, O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
    if (in < 0) return -1;
    char buf[65536];
    int rc = 0;
    for (;;) {
        ssize_t n = read(in, buf, sizeof buf);
        if (n == 0) break;
        if (n < 0) {
            if (errno == EINTR) continue;
            rc = -1;
            break;
        }
        for (ssize_t off = 0; off < n;) {
            ssize_t w = write(fd, buf + off, (size_t)(n - off));
            if (w < 0 && errno == EINTR) continue;
            if (w <= 0) {
                rc = -1;
                break;
            }
            off += w;
        }
        if (rc) break;
    }
    close(in);
    return rc;
}

/* move every entry of the staged folder from into the folder to (recursing into folders both have) */
static int merge(const char *from, const char *to) {
    DIR *d = opendir(from);
    if (!d) return -1;
    int rc = 0;
    struct dirent *de;
    while (!rc && (de = readdir(d))) {
        if (strcmp(de->d_name, ".") == 0 || strcmp(de->d_name, "..") == 0) continue;
        char a[TX_PATH], b[TX_PATH];
        if ((size_t)snprintf(a, sizeof a, "%s/%s", from, de->d_name) >= sizeof a ||
            (size_t)snprintf(b, sizeof b, "%s/%s", to, de->d_name) >= sizeof b) {
            rc = -1;
            break;
        }
        struct stat sa, sb;
        if (lstat(a, &sa) == 0 && S_ISDIR(sa.st_mode) && stat(b, &sb) == 0 && S_ISDIR(sb.st_mode))
            rc = merge(a, b);
        else if (rename(a, b) != 0)
            rc = -1;
    }
    closedir(d);
    if (!rc) rmdir(from);
    return rc;
}

/* put one staged output in place */
static int commit_one(entry *e) {
    switch (e->how) {
    case KIND_CHILD: return 0;
    case KIND_RENAME:
        if (!written(e)) return unlink(e->stage), 0;
        return rename(e->stage, e->target);
    case KIND_STDOUT:
    case KIND_STREAM: {
        if (!written(e)) return unlink(e->stage), 0;
        fflush(stdout);
        struct stat st;
        int fd = 1;
        if (e->how == KIND_STREAM) {
            int trunc = stat(e->path, &st) == 0 && S_ISREG(st.st_mode) ? O_TRUNC : 0;
            fd = open(e->path, O_WRONLY | O_NOCTTY | O_CLOEXEC | trunc);
        }
        int rc = fd < 0 ? -1 : copy_into(e->stage, fd);
        if (fd > 1) close(fd);
        unlink(e->stage);
        return rc;
    }
    case KIND_DIR_NEW:
        if (rename(e->top, e->top_target) == 0) return 0;
        if (mkdir(e->top_target, (mode_t)0777) != 0 && errno != EEXIST) return -1;
        return merge(e->top, e->top_target); /* the folder appeared meanwhile */
    case KIND_DIR_MERGE: return merge(e->stage, e->target);
    }
    return -1;
}

rbl_status rbl_output_commit(rbl_output *tx, rbl_error *err) {
    rbl_status st = RBL_OK;
    /* streams first: a full device or a closed pipe fails there, before any file is put in place */
    for (int pass = 0; pass < 2 && !st; ++pass) {
        for (size_t k = 0; k < tx->output_count && !st; ++k) {
            entry *e = &tx->outputs[k];
            int stream = e->how == KIND_STDOUT || e->how == KIND_STREAM;
            if (!e->stage[0] || stream != (pass == 0)) continue;
            if (commit_one(e) != 0)
                st = rbl_error_set(err, RBL_ERR_IO, e->path, -1, "a writable location", "%s: cannot write: %s",
                                   e->option, strerror(errno));
            else
                e->stage[0] = '\0';
        }
    }
    rbl_output_abort(tx);
    return st;
}
