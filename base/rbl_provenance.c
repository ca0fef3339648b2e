/* The provenance record of the outputs (rbl_provenance.h). */
#define _POSIX_C_SOURCE 200809L
#include "rbl_provenance.h"

#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "rbl_json.h"
#include "rbl_sha256.h"
#include "rbl_version.h"

#define MAX_INPUTS 64

/* Set once by rbl_provenance_set; the texts are made once, on first use. */
static char *command_line;
static char *inputs[MAX_INPUTS];
static int input_count;
static char *csv_text, *json_text;
static pthread_once_t made = PTHREAD_ONCE_INIT;

/* 1 when argument k is the value of an output flag. */
static int is_output(char *const *argv, int k, const char *const *output_flags) {
    for (const char *const *f = output_flags; f && *f; ++f)
        if (k > 0 && strcmp(argv[k - 1], *f) == 0) return 1;
    return 0;
}

void rbl_provenance_set(int argc, char *const *argv, const char *const *output_flags) {
    /* the command line, space-separated, newlines blanked (one comment line) */
    size_t n = 1;
    for (int k = 0; k < argc; ++k) n += strlen(argv[k]) + 1;
    command_line = calloc(n, 1);
    if (!command_line) return;
    for (int k = 0; k < argc; ++k) {
        if (k) strcat(command_line, " ");
        strcat(command_line, argv[k]);
    }
    for (char *p = command_line; *p; ++p)
        if (*p == '\n' || *p == '\r') *p = ' ';
    /* the inputs: existing regular files that are not outputs */
    for (int k = 1; k < argc && input_count < MAX_INPUTS; ++k) {
        struct stat sb;
        if (argv[k][0] == '-' || is_output(argv, k, output_flags)) continue;
        if (stat(argv[k], &sb) == 0 && S_ISREG(sb.st_mode)) inputs[input_count++] = strdup(argv[k]);
    }
}

/* A JSON string literal of s appended to t. */
static void json_quoted(rbl_text *t, const char *s) {
    rbl_text_printf(t, "\"");
    for (const unsigned char *p = (const unsigned char *)s; *p; ++p) {
        if (*p == '"' || *p == '\\') rbl_text_printf(t, "\\%c", *p);
        else if (*p < 0x20) rbl_text_printf(t, "\\u%04x", *p);
        else rbl_text_printf(t, "%c", *p);
    }
    rbl_text_printf(t, "\"");
}

/* Both texts from the record, the files hashed now (once). */
static void make_texts(void) {
    if (!command_line) return;
    rbl_text c, j;
    rbl_text_init(&c);
    rbl_text_init(&j);
    rbl_text_printf(&c, "# ribbonlap %s: %s\n", RBL_VERSION_STRING, command_line);
    rbl_text_printf(&j, "{\"ribbonlap_version\": \"%s\", \"command_line\": ", RBL_VERSION_STRING);
    json_quoted(&j, command_line);
    rbl_text_printf(&j, ", \"inputs\": [");
    for (int k = 0; k < input_count; ++k) {
        char hex[65] = "";
        long long size = -1;
        if (!inputs[k] || rbl_sha256_file(inputs[k], hex, &size) != 0) continue;
        rbl_text_printf(&c, "# input: %s, %lld bytes, sha256 %s\n", inputs[k], size, hex);
        rbl_text_printf(&j, "%s{\"file\": ", k ? ", " : "");
        json_quoted(&j, inputs[k]);
        rbl_text_printf(&j, ", \"size_bytes\": %lld, \"sha256\": \"%s\"}", size, hex);
    }
    rbl_text_printf(&j, "]}");
    csv_text = c.failed ? NULL : c.data;
    json_text = j.failed ? NULL : j.data;
}

const char *rbl_provenance_csv_comment(void) {
    pthread_once(&made, make_texts);
    return csv_text;
}

const char *rbl_provenance_json(void) {
    pthread_once(&made, make_texts);
    return json_text;
}
