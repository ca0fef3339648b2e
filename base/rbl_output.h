/* Output transactions: every output of one command checked before any work, written to temporary files
 * beside their targets, and put in place together at the end (or none of them).
 *
 * A command registers its inputs and its outputs (files and folders) with the option that named them, then
 * calls rbl_output_begin, which checks them all before anything is computed:
 *   - an output may not name an input, nor another output (same resolved path, or same device and inode);
 *   - the folder an output file goes to must exist (a missing folder is an error up front), unless it is an
 *     output folder of the same command; an output folder may be missing (it is created at the commit, with
 *     any missing folders above it, as mkdir -p) but may not name an existing file;
 *   - a symlink is followed: the output is written to the link's target and the link is kept;
 *   - "-" is standard output (files only); a character device or a FIFO (/dev/null, /dev/stdout, a pipe)
 *     is written directly, by opening it for writing, never replaced.
 * For each output rbl_output_begin gives a staging path, which the command writes instead of the target:
 * a temporary file created with open(O_CREAT | O_EXCL | O_NOFOLLOW, 0666) under a random name in the
 * target's folder (so that nobody can plant a symlink there), or a temporary folder. Writers may replace the
 * staging file by renaming their own temporary over it (rename never follows a symlink at its destination).
 * rbl_output_commit renames every staged file over its target (copies it to standard output or the device),
 * moves every staged folder's files into place, and removes what is left; rbl_output_abort removes every
 * staged file and folder, so a failed command leaves nothing behind. An output the command never wrote (its
 * staging file still the empty one created by rbl_output_begin) is not created.
 *
 * The transaction is a caller-owned object, not thread-safe; nothing in it is global. */
#ifndef RBL_OUTPUT_H
#define RBL_OUTPUT_H

#include <stddef.h>

#include "rbl_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/** An output transaction: an opaque, caller-owned handle from rbl_output_create, freed by rbl_output_destroy. */
typedef struct rbl_output rbl_output;

/* A new, empty transaction, or NULL when out of memory. Destroy with rbl_output_destroy. */
rbl_output *rbl_output_create(void);

/* Abort what is still staged (as rbl_output_abort) and free the transaction; tx may be NULL. */
void rbl_output_destroy(rbl_output *tx);

/* Register an input file named by option (for messages, e.g. "--road"; a positional argument: any text such
 * as "argument 1"). A path that does not exist is ignored here (the reader reports it). Both strings are
 * copied. Returns RBL_ERR_NOMEM or RBL_OK. */
rbl_status rbl_output_input(rbl_output *tx, const char *option, const char *path, rbl_error *err);

/* Register an output file (dir = 0) or folder (dir = 1) named by option; strings are copied. Returns its
 * index for rbl_output_stage (>= 0), or -1 when out of memory. Must come before rbl_output_begin. */
int rbl_output_add(rbl_output *tx, const char *option, const char *path, int dir);

/* Check every registered output against the rules above and create the staging files and folders. On an
 * error (RBL_ERR_USAGE for an output naming an input or another output, "-" as a folder or a folder naming a
 * file; RBL_ERR_IO for a missing or unwritable folder) err names the option and the path, nothing is left on
 * disk and the transaction only needs rbl_output_destroy. */
rbl_status rbl_output_begin(rbl_output *tx, rbl_error *err);

/* The staging path of output index (valid after a successful rbl_output_begin, until commit, abort or
 * destroy): the path the command writes instead of the target. An output file's staging path keeps the
 * target's name as its suffix (so its extension), and an output file whose folder is itself an output folder
 * of the transaction is staged inside that folder's staging folder. */
const char *rbl_output_stage(const rbl_output *tx, int index);

/* Put every staged output in place; on the first failure (err names the output) the rest is removed.
 * Leaves the transaction empty either way. */
rbl_status rbl_output_commit(rbl_output *tx, rbl_error *err);

/* Remove every staged file and folder (recursively: what the command wrote there too). */
void rbl_output_abort(rbl_output *tx);

/* Create a new temporary file for target with open(O_CREAT | O_EXCL | O_NOFOLLOW | O_WRONLY, 0666) in
 * target's folder, named "<folder>/.rbl-<random>.<name of target>", retrying on a name collision. Writes the
 * name into tmp (size bytes) and returns the open descriptor, or -1 with errno set (ENAMETOOLONG when tmp is
 * too small). */
int rbl_output_temp_open(const char *target, char *tmp, size_t size);

/* 1 when path is written in place rather than replaced: "-" (standard output), or an existing character
 * device or FIFO (after following symlinks); 0 otherwise. */
int rbl_output_is_stream(const char *path);

/* Resolve symlinks at the end of path (a chain of them, even to a target that does not exist yet) into out
 * (size bytes): the path a writer should replace so that a link keeps pointing at the new file. Returns 0, or
 * -1 (a loop, a name too long; out then holds path). */
int rbl_output_follow(const char *path, char *out, size_t size);

#ifdef __cplusplus
}
#endif
#endif
