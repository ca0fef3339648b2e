/* ribbonlap sweep: many laps from a spec (docs/sweep-spec.md) on all cores, resumable, sharded for job
 * arrays, or across MPI ranks; ribbonlap sweep merge: the shards' tables into one. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "rbl_cli.h"
#include "rbl_csv.h"
#include "rbl_road_input.h"
#include "rbl_sim.h"
#include "rbl_sweep.h"
#include "rbl_sweep_mpi.h"

static const char *const help =
    "usage: ribbonlap sweep SPEC.yaml -o RESULTS.csv [options]\n"
    "       ribbonlap sweep merge -o RESULTS.csv PART.csv...\n\n"
    "Run every case of a sweep spec (docs/sweep-spec.md: circuits, vehicles, parameter axes, Levels, road\n"
    "models, fixed or re-optimised lines) and write one row per case, sorted by case number. Rows are the same\n"
    "whatever the number of workers (except run_time_s). Finished rows are kept in RESULTS.csv.partial while\n"
    "the sweep runs: run the same command again to continue an interrupted sweep.\n\n"
    "  -o RESULTS.csv   the table (required)\n"
    "  --jobs N         worker threads (default: every core; 1 per rank under mpirun)\n"
    "  --shard I/N      run the cases with number % N == I only (job arrays); 'sweep merge' joins the parts\n"
    "  --lines DIR      write every re-optimised line as DIR/case_<n>.csv (for 'lap --path') and its lap's\n"
    "                   channels as DIR/case_<n>_channels.csv\n"
    "  --max-cases N    run at most N pending cases, then stop (run again to continue)\n"
    "  --list           print the number of cases and base lines and exit\n"
    "  --quiet          no progress output\n\n"
    "Under 'mpirun -n N ribbonlap sweep ...' (when built with MPI) rank 0 hands the cases out to all ranks and\n"
    "writes the table. Exit codes: 0 done, 2 bad spec or usage, 1 internal failure, 130 interrupted.\n";

static volatile sig_atomic_t interrupted = 0;
static void on_signal(int sig) {
    (void)sig;
    interrupted = 1;
}

int rbl_mpi_launched(void) {
    return getenv("OMPI_COMM_WORLD_SIZE") || getenv("PMI_SIZE") || getenv("PMIX_RANK") ? 1 : 0;
}

/* ---- the output files: "# ribbonlap sweep ..." line, the CSV header, rows ---- */

/* Every row so far, by case id, and where new rows are appended while the sweep runs. */
typedef struct table {
    size_t count;      /* cases of the sweep */
    char **rows;       /* count entries, NULL until done */
    size_t done;       /* rows present */
    FILE *journal;
    char journal_path[1100];
} table;

static void comment_line(const rbl_sweep *sw, const char *spec, int shard, int shards, char *out, size_t size) {
    int n = snprintf(out, size, "# ribbonlap sweep: spec %s, %zu cases, hash %016" PRIx64, spec,
                     rbl_sweep_case_count(sw), rbl_sweep_hash(sw));
    if (shards > 1 && n > 0 && (size_t)n < size) snprintf(out + n, size - (size_t)n, ", shard %d/%d", shard, shards);
}

/* The hash and case count of a table file's first line; -1 when it is not one. */
static int parse_comment(const char *line, uint64_t *hash, size_t *cases) {
    const char *c = strstr(line, " cases, hash ");
    if (strncmp(line, "# ribbonlap sweep:", 18) != 0 || !c) return -1;
    const char *p = c;
    while (p > line && p[-1] != ' ') --p;
    *cases = (size_t)strtoull(p, NULL, 10);
    *hash = (uint64_t)strtoull(c + 13, NULL, 16);
    return 0;
}

/* Read a table or journal: check it belongs to this sweep (hash, header) and take its complete rows. A last
 * line without its newline (the run was killed while writing it) is dropped. */
static rbl_status read_rows(const char *path, uint64_t hash, size_t cases, const char *header, table *t, int strict,
                            rbl_error *err) {
    char *text;
    size_t len;
    rbl_status st = rbl_read_file(path, &text, &len, err);
    if (st) return st;
    char *nl = strchr(text, '\n');
    uint64_t h = 0;
    size_t n = 0;
    if (!nl || (*nl = '\0', parse_comment(text, &h, &n) != 0)) {
        free(text);
        return rbl_error_set(err, RBL_ERR_FORMAT, path, 1, "a table written by 'ribbonlap sweep'",
                             "no '# ribbonlap sweep' first line");
    }
    if (h != hash || n != cases) {
        free(text);
        return rbl_error_set(err, RBL_ERR_VALUE, path, 1, "the output of this spec (remove the file or choose another -o)",
                             "written by another spec or other input files (hash %016" PRIx64 ", %zu cases; this spec "
                             "%016" PRIx64 ", %zu cases)", h, n, hash, cases);
    }
    char *line = nl + 1, *hdr_end = strchr(line, '\n');
    if (!hdr_end || (*hdr_end = '\0', strcmp(line, header) != 0)) {
        free(text);
        return rbl_error_set(err, RBL_ERR_FORMAT, path, 2, "the header of this spec's table", "another header");
    }
    long row = 3;
    for (line = hdr_end + 1; *line; ++row) {
        char *end = strchr(line, '\n');
        if (!end) break; /* an unfinished last line */
        *end = '\0';
        char *after;
        unsigned long long id = strtoull(line, &after, 10);
        if (after == line || *after != ',' || id >= cases) {
            if (strict) {
                free(text);
                return rbl_error_set(err, RBL_ERR_FORMAT, path, row, "a case number below the case count",
                                     "row starts '%.20s'", line);
            }
        } else if (!t->rows[id]) {
            t->rows[id] = strdup(line);
            if (!t->rows[id]) {
                free(text);
                return rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory");
            }
            t->done++;
        } else if (strict) {
            /* the same case twice (overlapping shards): the rows must agree but for the run time */
            const char *a = strrchr(t->rows[id], ','), *b = strrchr(line, ',');
            if (a - t->rows[id] != b - line || strncmp(t->rows[id], line, (size_t)(a - t->rows[id])) != 0) {
                free(text);
                return rbl_error_set(err, RBL_ERR_VALUE, path, row, "identical rows for one case",
                                     "case %llu differs from its row in an earlier file", id);
            }
        }
        line = end + 1;
    }
    free(text);
    return RBL_OK;
}

/* Write the rows of the selected cases (shard), sorted, atomically to path. */
static rbl_status write_table(const char *path, const char *comment, const char *header, const table *t, int shard,
                              int shards, rbl_error *err) {
    rbl_text out;
    rbl_text_init(&out);
    rbl_text_printf(&out, "%s\n%s\n", comment, header);
    for (size_t id = 0; id < t->count; ++id)
        if (t->rows[id] && (shards <= 1 || id % (size_t)shards == (size_t)shard)) rbl_text_printf(&out, "%s\n", t->rows[id]);
    rbl_status st = out.failed ? rbl_error_set(err, RBL_ERR_NOMEM, path, -1, NULL, "out of memory")
                               : rbl_write_file_atomic(path, out.data, out.length, err);
    rbl_text_free(&out);
    return st;
}

static void table_free(table *t) {
    if (t->journal) fclose(t->journal);
    for (size_t k = 0; t->rows && k < t->count; ++k) free(t->rows[k]);
    free(t->rows);
}

/* ---- progress ---- */

typedef struct progress {
    int quiet, tty;
    size_t done, total;
    double t0, last;
    int last_decile;
    size_t last_done;
} progress;

static void show_progress(progress *p, int final) {
    if (p->quiet) return;
    double now = rbl_seconds(), dt = now - p->t0;
    /* a terminal: redraw every 0.25 s; a log: a line per tenth of the cases or per 30 s, and the last */
    int decile = p->total ? (int)(10 * p->done / p->total) : 10;
    if (final && !p->tty && p->done == p->last_done && p->last > 0.0) return;
    if (!final && now - p->last < (p->tty ? 0.25 : 30.0) && (p->tty || decile == p->last_decile)) return;
    p->last_done = p->done;
    p->last = now;
    p->last_decile = decile;
    double rate = dt > 0 ? (double)p->done / dt : 0.0;
    double left = rate > 0 ? (double)(p->total - p->done) / rate : 0.0;
    char eta[32];
    snprintf(eta, sizeof eta, "%d:%02d", (int)(left / 60), (int)left % 60);
    if (p->tty) {
        char bar[31];
        size_t fill = p->total ? 30 * p->done / p->total : 30;
        for (size_t k = 0; k < 30; ++k) bar[k] = k < fill ? '#' : '.';
        bar[30] = '\0';
        fprintf(stderr, "\rribbonlap sweep: [%s] %zu/%zu cases  %.1f cases/s  %s left   %s", bar, p->done, p->total, rate,
                eta, final ? "\n" : "");
    } else {
        fprintf(stderr, "ribbonlap sweep: %zu/%zu cases (%.0f %%), %.1f cases/s, about %s left\n", p->done, p->total,
                p->total ? 100.0 * (double)p->done / (double)p->total : 100.0, rate, eta);
    }
    fflush(stderr);
}

/* ---- the run ---- */

typedef struct run_ctx {
    table *t;
    progress *p;
    int journal_failed;
#ifdef RBL_HAVE_MPI
    rbl_mpi_dispatch *mpi;
#endif
} run_ctx;

static void on_row(void *ctx, size_t id, const char *line) {
    run_ctx *r = ctx;
    table *t = r->t;
    if (id < t->count && !t->rows[id]) {
        t->rows[id] = strdup(line);
        if (t->rows[id]) t->done++;
        /* one complete line per write, flushed: an interrupted sweep keeps every finished row */
        if (fprintf(t->journal, "%s\n", line) < 0 || fflush(t->journal) != 0) r->journal_failed = 1;
    }
    r->p->done++;
    show_progress(r->p, 0);
}

static int on_poll(void *ctx, rbl_sweep_queue *q) {
    run_ctx *r = ctx;
    int remote = 0;
#ifdef RBL_HAVE_MPI
    if (r->mpi) {
        r->mpi->stopping = interrupted || r->journal_failed;
        remote = rbl_mpi_dispatch_poll(r->mpi, q);
    }
#endif
    (void)q;
    show_progress(r->p, 0);
    if (interrupted || r->journal_failed) return remote ? 1 : -1;
    return remote;
}

/* Parse "I/N" with 0 <= I < N. */
static int parse_shard(const char *s, int *i, int *n) {
    char *end;
    long a = strtol(s, &end, 10);
    if (end == s || *end != '/') return -1;
    const char *q = end + 1;
    long b = strtol(q, &end, 10);
    if (end == q || *end || b < 1 || b > 100000 || a < 0 || a >= b) return -1;
    *i = (int)a;
    *n = (int)b;
    return 0;
}

/* The options of a run, parsed and checked. */
typedef struct sweep_opts {
    const char *spec, *out, *lines;
    const char *target; /* the results table as given: out is its staging file (rbl_cli_io), written at the end */
    int jobs, shard, shards, list, quiet;
    size_t max_cases;
    int rank, size;
} sweep_opts;

static int parse_opts(const rbl_args *a, sweep_opts *o, rbl_error *err) {
    const char *pos[4];
    if (rbl_args_positional(a, pos, 4) != 1) return rbl_cli_usage("sweep", "expected one SPEC.yaml");
    o->spec = pos[0];
    o->out = rbl_args_get(a, "o");
    o->target = rbl_cli_target(o->out);
    o->lines = rbl_args_get(a, "lines");
    o->list = rbl_args_flag(a, "list");
    o->quiet = rbl_args_flag(a, "quiet");
    if (!o->out && !o->list) return rbl_cli_usage("sweep", "missing -o RESULTS.csv");
    double jobs, maxc;
    if (rbl_args_double(a, "jobs", 0, 1, 4096, &jobs, err) || rbl_args_double(a, "max-cases", 0, 1, 1e12, &maxc, err))
        return rbl_cli_fail(err);
    o->jobs = (int)jobs;
    o->max_cases = rbl_args_get(a, "max-cases") ? (size_t)maxc : SIZE_MAX;
    o->shard = 0;
    o->shards = 1;
    const char *sh = rbl_args_get(a, "shard");
    if (sh && parse_shard(sh, &o->shard, &o->shards) != 0)
        return rbl_cli_usage("sweep", "--shard %s: expected I/N with 0 <= I < N", sh);
    return -1;
}

/* The pending cases of this run: not in the table yet, in the shard, at most max_cases. */
static size_t *pending_cases(const table *t, const sweep_opts *o, size_t *count) {
    size_t *ids = malloc((t->count ? t->count : 1) * sizeof *ids), n = 0;
    if (!ids) return NULL;
    for (size_t id = 0; id < t->count && n < o->max_cases; ++id)
        if (!t->rows[id] && id % (size_t)o->shards == (size_t)o->shard) ids[n++] = id;
    *count = n;
    return ids;
}

/* The base lines the pending cases start from, each once. */
static size_t *needed_bases(const rbl_sweep *sw, const size_t *ids, size_t count, size_t *n_out) {
    size_t nb = rbl_sweep_base_count(sw), n = 0;
    char *need = calloc(nb ? nb : 1, 1);
    size_t *list = malloc((nb ? nb : 1) * sizeof *list);
    if (!need || !list) {
        free(need);
        free(list);
        return NULL;
    }
    for (size_t k = 0; k < count; ++k) {
        size_t b = rbl_sweep_case_base(sw, ids[k]);
        if (b != SIZE_MAX) need[b] = 1;
    }
    for (size_t b = 0; b < nb; ++b)
        if (need[b]) list[n++] = b;
    free(need);
    *n_out = n;
    return list;
}

/* Rank 0 (or the only process): resume from the table and journal, open the journal. */
static int open_table(const rbl_sweep *sw, const sweep_opts *o, const char *comment, const char *header, table *t,
                      rbl_error *err) {
    t->count = rbl_sweep_case_count(sw);
    t->rows = calloc(t->count, sizeof *t->rows);
    if (!t->rows) {
        rbl_error_set(err, RBL_ERR_NOMEM, o->out, -1, NULL, "out of memory");
        return rbl_cli_fail(err);
    }
    /* the journal and an earlier table sit at the table's own name, so that a rerun continues from them */
    snprintf(t->journal_path, sizeof t->journal_path, "%s.partial", o->target);
    uint64_t h = rbl_sweep_hash(sw);
    if (access(o->target, F_OK) == 0 && read_rows(o->target, h, t->count, header, t, 0, err)) return rbl_cli_fail(err);
    int resumed = access(t->journal_path, F_OK) == 0;
    if (resumed && read_rows(t->journal_path, h, t->count, header, t, 0, err)) return rbl_cli_fail(err);
    if (resumed) {
        /* rewrite the journal with its complete rows only, so that a cut last line is gone */
        rbl_status st = write_table(t->journal_path, comment, header, t, 0, 1, err);
        if (st) return rbl_cli_fail(err);
    }
    /* O_NOFOLLOW: a symlink planted at the journal's name is refused, never written through */
    int fd = open(t->journal_path, O_WRONLY | O_CREAT | O_NOFOLLOW | O_CLOEXEC | (resumed ? O_APPEND : O_TRUNC), 0666);
    t->journal = fd >= 0 ? fdopen(fd, resumed ? "a" : "w") : NULL;
    if (fd >= 0 && !t->journal) close(fd);
    if (!t->journal) {
        rbl_error_set(err, RBL_ERR_IO, t->journal_path, -1, "a writable location", "cannot write: %s", strerror(errno));
        return rbl_cli_fail(err);
    }
    if (!resumed) fprintf(t->journal, "%s\n%s\n", comment, header);
    fflush(t->journal);
    return -1;
}

/* Rank 0 (or the only process): run the pending cases, then the table once all of the shard is there. */
static int run_master(rbl_sweep *sw, const sweep_opts *o, table *t, const char *comment, const char *header,
                      size_t *ids, size_t count, rbl_error *err) {
    int jobs = o->jobs ? o->jobs : (o->size > 1 ? 1 : rbl_sweep_cores());
    double start = rbl_seconds();
    progress p = {o->quiet, rbl_cli_tty(), 0, count, start, start, 0, 0};
    run_ctx ctx = {t, &p, 0
#ifdef RBL_HAVE_MPI
                   , NULL
#endif
    };
    rbl_sweep_hooks hooks = {on_row, on_poll, &ctx, 0.05};
#ifdef RBL_HAVE_MPI
    rbl_mpi_dispatch d = {o->size, o->size - 1, jobs + o->size - 1, on_row, &ctx, 0};
    if (o->size > 1) {
        ctx.mpi = &d;
        hooks.poll_interval = 0.002;
    }
#endif
    double t0 = rbl_seconds();
    rbl_status st = rbl_sweep_run(sw, ids, count, jobs, o->lines, &hooks, err);
    show_progress(&p, 1);
    if (st) return rbl_cli_fail(err);
    if (ctx.journal_failed) {
        rbl_error_set(err, RBL_ERR_IO, t->journal_path, -1, "a writable location", "cannot append a row");
        return rbl_cli_fail(err);
    }
    fclose(t->journal);
    t->journal = NULL;
    size_t in_shard = 0, missing = 0;
    for (size_t id = 0; id < t->count; ++id)
        if (id % (size_t)o->shards == (size_t)o->shard) {
            ++in_shard;
            missing += !t->rows[id];
        }
    double dt = rbl_seconds() - t0;
    if (missing) {
        printf("sweep: %zu cases run in %.1f s; %zu of %zu still to run (in %s: run the same command to continue)\n",
               p.done, dt, missing, in_shard, t->journal_path);
        return interrupted ? 130 : 0;
    }
    if (write_table(o->out, comment, header, t, o->shard, o->shards, err)) return rbl_cli_fail(err);
    unlink(t->journal_path);
    printf("sweep: %zu cases (%zu run, %zu from earlier runs) in %.1f s with %d worker(s)%s: %.1f cases/s -> %s\n",
           in_shard, p.done, in_shard - p.done, dt, jobs,
           o->size > 1 ? " per rank" : "", dt > 0 ? (double)p.done / dt : 0.0, o->target);
    return 0;
}

static int sweep_merge(int argc, char **argv);

int rbl_cmd_sweep(int argc, char **argv) {
    if (argc >= 1 && strcmp(argv[0], "merge") == 0) return sweep_merge(argc - 1, argv + 1);
    static const char *const vals[] = {"o", "jobs", "shard", "lines", "max-cases", NULL};
    static const char *const flags[] = {"help", "quiet", "list", NULL};
    rbl_args a;
    rbl_error err;
    int done = rbl_cli_begin(argc, argv, vals, flags, help, &a, &err);
    if (done >= 0) return done;
    /* every input and output registered, and the outputs checked, before any work */
    static const char *const io_in[] = {NULL}, *const io_out[] = {"o", NULL}, *const io_dir[] = {"lines", NULL};
    static const rbl_cli_files io_files = {io_in, io_out, io_dir, 1};
    int io = rbl_cli_io(&a, &io_files);
    if (io >= 0) return io;
    sweep_opts o;
    memset(&o, 0, sizeof o);
    o.size = 1;
    int code = parse_opts(&a, &o, &err);
    if (code >= 0) return code;
#ifdef RBL_HAVE_MPI
    int mpi = rbl_mpi_launched();
    if (mpi && rbl_mpi_start(&o.rank, &o.size) != 0) return rbl_cli_usage("sweep", "MPI_Init failed");
    if (o.rank > 0) o.quiet = 1;
#else
    if (rbl_mpi_launched() && getenv("OMPI_COMM_WORLD_SIZE") && strcmp(getenv("OMPI_COMM_WORLD_SIZE"), "1") != 0) {
        if (getenv("OMPI_COMM_WORLD_RANK") && strcmp(getenv("OMPI_COMM_WORLD_RANK"), "0") != 0) return 2;
        return rbl_cli_usage("sweep", "started by mpirun, but this ribbonlap is built without MPI (libopenmpi-dev)");
    }
#endif
    code = -1;
    rbl_sweep_def def;
    rbl_sweep *sw = NULL;
    if (rbl_sweep_def_load(o.spec, &def, &err) || rbl_sweep_create(&def, o.spec, &sw, &err))
        code = o.rank == 0 ? rbl_cli_fail(&err) : rbl_status_exit_code(err.status);
    rbl_sweep_def_free(&def);
    if (code < 0 && o.list) {
        printf("%zu cases, %zu base lines, hash %016" PRIx64 "\n", rbl_sweep_case_count(sw), rbl_sweep_base_count(sw),
               rbl_sweep_hash(sw));
        code = 0;
    }
    /* rank 0: the table so far, the pending cases */
    char comment[1400];
    rbl_text header;
    rbl_text_init(&header);
    table t;
    memset(&t, 0, sizeof t);
    size_t *ids = NULL, count = 0;
    if (code < 0) {
        comment_line(sw, o.spec, o.shard, o.shards, comment, sizeof comment);
        rbl_sweep_header(sw, &header);
        if (o.rank == 0) code = open_table(sw, &o, comment, header.data, &t, &err);
        if (code < 0 && o.rank == 0 && !(ids = pending_cases(&t, &o, &count))) code = 1;
    }
#ifdef RBL_HAVE_MPI
    if (o.size > 1) {
        rbl_mpi_bcast_int(&code);
        if (code < 0 && rbl_mpi_bcast_ids(&ids, &count) != 0) rbl_mpi_abort(1);
    }
#endif
    /* the folder of the re-optimised lines */
    if (code < 0 && o.lines && o.rank == 0 && rbl_sim_mkdir(o.lines, &err)) code = rbl_cli_fail(&err);
#ifdef RBL_HAVE_MPI
    if (o.size > 1) rbl_mpi_bcast_int(&code);
#endif
    /* the base lines the pending cases start from */
    if (code < 0) {
        size_t nb = 0, *bases = needed_bases(sw, ids, count, &nb);
        rbl_status st = bases ? RBL_OK : RBL_ERR_NOMEM;
        if (!o.quiet && nb) fprintf(stderr, "ribbonlap sweep: optimising %zu base line(s)\n", nb);
        int bjobs = o.jobs ? o.jobs : (o.size > 1 ? 1 : rbl_sweep_cores());
#ifdef RBL_HAVE_MPI
        if (!st && o.size > 1) st = rbl_mpi_share_bases(sw, bases, nb, bjobs, &err);
        else
#endif
            if (!st) st = rbl_sweep_bases(sw, bases, nb, bjobs, &err);
        free(bases);
        if (st) code = o.rank == 0 ? rbl_cli_fail(&err) : 1;
    }
    if (code < 0) {
        signal(SIGINT, on_signal);
        signal(SIGTERM, on_signal);
        if (o.rank == 0) code = run_master(sw, &o, &t, comment, header.data, ids, count, &err);
#ifdef RBL_HAVE_MPI
        else code = rbl_mpi_work(sw, o.lines, &err) ? 1 : 0;
#endif
    }
    free(ids);
    table_free(&t);
    rbl_text_free(&header);
    rbl_sweep_destroy(sw);
#ifdef RBL_HAVE_MPI
    if (o.size > 1 || mpi) rbl_mpi_stop();
#endif
    return code;
}

/* ---- merge ---- */

static const char *const merge_help =
    "usage: ribbonlap sweep merge -o RESULTS.csv PART.csv...\n\n"
    "Join the tables of one spec's shards (--shard I/N) into one, sorted by case number. Every part must come\n"
    "from the same spec and inputs (the hash on its first line), and together they must hold every case.\n";

static int sweep_merge(int argc, char **argv) {
    static const char *const vals[] = {"o", NULL};
    static const char *const flags[] = {"help", NULL};
    rbl_args a;
    rbl_error err;
    int done = rbl_cli_begin(argc, argv, vals, flags, merge_help, &a, &err);
    if (done >= 0) return done;
    /* every input and output registered, and the outputs checked, before any work */
    static const char *const io_in[] = {NULL}, *const io_out[] = {"o", NULL}, *const io_dir[] = {NULL};
    static const rbl_cli_files io_files = {io_in, io_out, io_dir, 1};
    int io = rbl_cli_io(&a, &io_files);
    if (io >= 0) return io;
    const char *out = rbl_args_get(&a, "o");
    const char *parts[RBL_CLI_MAX];
    int np = rbl_args_positional(&a, parts, RBL_CLI_MAX);
    if (!out) return rbl_cli_usage("sweep merge", "missing -o RESULTS.csv");
    if (np < 1) return rbl_cli_usage("sweep merge", "expected one or more PART.csv");
    /* the first part sets the hash, the case count and the header */
    char *text;
    if (rbl_read_file(parts[0], &text, NULL, &err)) return rbl_cli_fail(&err);
    uint64_t hash = 0;
    size_t cases = 0;
    char *nl = strchr(text, '\n'), *nl2 = nl ? strchr(nl + 1, '\n') : NULL;
    if (!nl || !nl2 || (*nl = '\0', parse_comment(text, &hash, &cases) != 0) || cases == 0) {
        free(text);
        rbl_error_set(&err, RBL_ERR_FORMAT, parts[0], 1, "a table written by 'ribbonlap sweep'",
                      "no '# ribbonlap sweep' first line");
        return rbl_cli_fail(&err);
    }
    *nl2 = '\0';
    char header[8192], comment[1400];
    snprintf(header, sizeof header, "%s", nl + 1);
    snprintf(comment, sizeof comment, "%s", text);
    char *shard = strstr(comment, ", shard ");
    if (shard) *shard = '\0';
    free(text);
    table t;
    memset(&t, 0, sizeof t);
    t.count = cases;
    t.rows = calloc(cases, sizeof *t.rows);
    int code = t.rows ? 0 : 1;
    for (int k = 0; k < np && !code; ++k)
        if (read_rows(parts[k], hash, cases, header, &t, 1, &err)) code = rbl_cli_fail(&err);
    if (!code && t.done < cases) {
        size_t first = 0;
        while (t.rows[first]) ++first;
        rbl_error_set(&err, RBL_ERR_VALUE, parts[0], -1, "every shard of the sweep",
                      "%zu of %zu cases missing, the first is case %zu", cases - t.done, cases, first);
        code = rbl_cli_fail(&err);
    }
    if (!code && write_table(out, comment, header, &t, 0, 1, &err)) code = rbl_cli_fail(&err);
    if (!code) printf("sweep merge: %zu cases from %d part(s) -> %s\n", cases, np, rbl_cli_target(out));
    table_free(&t);
    return code;
}

/* ---- ribbonlap bench --sweep ---- */

typedef struct bench_sink {
    size_t rows;
} bench_sink;

static void bench_row(void *ctx, size_t id, const char *line) {
    (void)id;
    (void)line;
    ((bench_sink *)ctx)->rows++;
}

static double load_average(void) {
    double l = -1.0;
    FILE *f = fopen("/proc/loadavg", "r");
    if (f) {
        if (fscanf(f, "%lf", &l) != 1) l = -1.0;
        fclose(f);
    }
    return l;
}

static double cpu_seconds(clockid_t clock) {
    struct timespec ts;
    clock_gettime(clock, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* Wall time of the whole sweep on jobs workers, and the CPU time of the process during it (*cpu). */
static double bench_run(const rbl_sweep *sw, const size_t *ids, size_t n, int jobs, double *cpu, rbl_error *err) {
    bench_sink sink = {0};
    rbl_sweep_hooks h = {bench_row, NULL, &sink, 0.01};
    double c0 = cpu_seconds(CLOCK_PROCESS_CPUTIME_ID), t0 = rbl_seconds();
    if (rbl_sweep_run(sw, ids, n, jobs, NULL, &h, err) || sink.rows != n) return -1.0;
    *cpu = cpu_seconds(CLOCK_PROCESS_CPUTIME_ID) - c0;
    return rbl_seconds() - t0;
}

int rbl_bench_sweep(const char *examples, int repeat) {
    rbl_error err;
    rbl_sweep_def d;
    rbl_sweep_def_init(&d);
    rbl_sweep_circuit *c = &d.circuits[0];
    snprintf(c->name, sizeof c->name, "mugello");
    snprintf(c->edges[0], sizeof c->edges[0], "%s/data/mugello/mugello_left_3d.kml", examples);
    snprintf(c->edges[1], sizeof c->edges[1], "%s/data/mugello/mugello_right_3d.kml", examples);
    c->edge_count = 2;
    c->build = rbl_road_build_options_default();
    d.circuit_count = 1;
    snprintf(d.vehicles[0].name, sizeof d.vehicles[0].name, "supersport");
    snprintf(d.vehicles[0].file, sizeof d.vehicles[0].file, "%s/vehicles/supersport.yaml", examples);
    d.vehicle_count = 1;
    /* 400 distinct vehicles at Level 1 on the fixed centreline: every case builds its own vehicle and profile */
    d.axis_count = 1;
    snprintf(d.axes[0].key, sizeof d.axes[0].key, "chassis.mass");
    d.axes[0].value_count = 400;
    for (size_t k = 0; k < 400; ++k) d.axes[0].values[k] = 230.0 + 0.1 * (double)k;
    d.levels[0] = RBL_JERK_LONG;
    rbl_sweep *sw = NULL;
    if (rbl_sweep_create(&d, "bench", &sw, &err)) return rbl_cli_fail(&err);
    size_t n = rbl_sweep_case_count(sw);
    size_t *ids = malloc(n * sizeof *ids);
    if (!ids) return 1;
    for (size_t k = 0; k < n; ++k) ids[k] = k;
    /* the bare lap: one profile run on the same path, best of a few */
    rbl_sweep_worker *w = rbl_sweep_worker_create(sw, NULL);
    rbl_sweep_result res;
    double bare = INFINITY, length = 0.0;
    {
        rbl_vehicle_def vd;
        rbl_path *path = NULL;
        rbl_path_options po = rbl_path_options_default();
        if (rbl_vehicle_def_load(d.vehicles[0].file, &vd, &err)) return rbl_cli_fail(&err);
        rbl_vehicle *veh = rbl_vehicle_create(&vd);
        rbl_road *road = NULL;
        const char *paths[2] = {c->edges[0], c->edges[1]};
        rbl_edges edges;
        rbl_road_build_report br;
        if (rbl_edges_read(paths, 2, NULL, &edges, &err) || rbl_road_build(&edges, &c->build, &road, &br, &err) ||
            rbl_path_create(road, NULL, NULL, 0, &po, &path, &err))
            return rbl_cli_fail(&err);
        rbl_edges_free(&edges);
        rbl_profile_options o = rbl_profile_options_default();
        o.jerk = RBL_JERK_LONG;
        o.integrator = RBL_INTEGRATOR_GRID;
        rbl_profile *prof = rbl_profile_create(path, veh, &o);
        for (int r = 0; r < 20; ++r) {
            double t0 = cpu_seconds(CLOCK_THREAD_CPUTIME_ID);
            rbl_profile_run(prof, &err);
            bare = fmin(bare, cpu_seconds(CLOCK_THREAD_CPUTIME_ID) - t0);
        }
        length = rbl_path_get(path)->length;
        rbl_profile_destroy(prof);
        rbl_path_destroy(path);
        rbl_road_destroy(road);
        rbl_vehicle_destroy(veh);
        rbl_vehicle_def_free(&vd);
    }
    rbl_sweep_case_run(w, 0, &res, &err);
    rbl_sweep_worker_destroy(w);
    /* 1 and 2 workers, interleaved, best of repeat each */
    /* CPU time per case is the per-core cost whatever else runs on the machine; wall time gives the speed-up */
    double load0 = load_average(), best1 = INFINITY, best2 = INFINITY, cpu1 = INFINITY, cpu2 = INFINITY;
    for (int r = 0; r < repeat; ++r) {
        double c1, c2, t1 = bench_run(sw, ids, n, 1, &c1, &err), t2 = bench_run(sw, ids, n, 2, &c2, &err);
        if (t1 < 0 || t2 < 0) return rbl_cli_fail(&err);
        best1 = fmin(best1, t1);
        best2 = fmin(best2, t2);
        cpu1 = fmin(cpu1, c1);
        cpu2 = fmin(cpu2, c2);
    }
    double load1 = load_average();
    double per4 = length / 4000.0; /* a 4 km lap takes 4000 / length of this one's time */
    printf("%-44s %10.2f ms  CPU, Level 1, station grid, %.0f m (%.2f ms per 4 km)\n", "sweep: bare lap (profile run only)",
           1e3 * bare, length, 1e3 * bare / per4);
    printf("%-44s %10.2f ms  CPU per case over %zu cases, a vehicle and profile each (%.2f ms per 4 km; overhead %.2f ms)\n",
           "sweep: one case, 1 worker", 1e3 * cpu1 / (double)n, n, 1e3 * cpu1 / (double)n / per4,
           1e3 * (cpu1 / (double)n - bare));
    printf("%-44s %10.0f /s  per CPU second on a 4 km lap, 1 worker (target >= 400); 2 workers %.0f /s per core\n",
           "sweep: laps per second per core", (double)n / cpu1 * per4, (double)n / cpu2 * per4);
    printf("%-44s %10.2f x  wall %.2f s on 1 worker, %.2f s on 2 (target >= 1.8); load average %.2f -> %.2f on %d "
           "core(s)\n",
           "sweep: speed-up 1 -> 2 workers", best1 / best2, best1, best2, load0, load1, rbl_sweep_cores());
    free(ids);
    rbl_sweep_destroy(sw);
    return 0;
}
