/* Shared by the fuzz harnesses (libFuzzer's LLVMFuzzerTestOneInput): the readers take file names, so each input
 * is written to a file with the suffix the reader dispatches on, in a folder of this process. */
#ifndef RBL_FUZZ_COMMON_H
#define RBL_FUZZ_COMMON_H

#define _POSIX_C_SOURCE 200809L
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* The file name "<folder>/<name>" for this input, the input written to it; NULL when it cannot be written. */
static inline const char *fuzz_write(const char *name, const uint8_t *data, size_t size) {
    static char dir[256];
    static char path[512];
    if (!dir[0]) {
        const char *tmp = getenv("TMPDIR");
        snprintf(dir, sizeof dir, "%s/rbl_fuzz_XXXXXX", tmp && *tmp ? tmp : "/tmp");
        if (!mkdtemp(dir)) {
            dir[0] = '\0';
            return NULL;
        }
    }
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "wb");
    if (!f) return NULL;
    if (size && fwrite(data, 1, size, f) != size) {
        fclose(f);
        return NULL;
    }
    fclose(f);
    return path;
}

#endif
