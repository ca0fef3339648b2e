/* The provenance of a program's outputs: the ribbonlap version, the command line, and each input file with
 * its size and SHA-256. A program (the CLI's main) records its command line once, before it starts any work
 * or thread; the writers then put the record into every output: a "provenance" member at the head of each
 * JSON object written by rbl_text_write, and "# ribbonlap ..." comment lines above the header of each CSV
 * (rbl_csv_writer_open, rbl_road_write). The one process-wide setting of the library, written once and
 * only read afterwards; a program that never sets it (a library user) writes outputs without it. */
#ifndef RBL_PROVENANCE_H
#define RBL_PROVENANCE_H

#ifdef __cplusplus
extern "C" {
#endif

/* Record argv[0..argc) (copied): the inputs are the arguments that name existing regular files, except the
 * values of the flags in output_flags (a NULL-terminated list, e.g. "-o", "--summary"). The files are hashed
 * when the first output is written. */
void rbl_provenance_set(int argc, char *const *argv, const char *const *output_flags);

/* The record as CSV comment lines ("# ribbonlap VERSION: COMMAND", then "# input: FILE, N bytes, sha256 H"
 * per input), each ending in a newline; NULL when no record was set. Static, valid for the process. */
const char *rbl_provenance_csv_comment(void);

/* The record as a JSON object {"ribbonlap_version", "command_line", "inputs": [{"file", "size_bytes",
 * "sha256"}]}; NULL when no record was set. Static, valid for the process. */
const char *rbl_provenance_json(void);

#ifdef __cplusplus
}
#endif
#endif
