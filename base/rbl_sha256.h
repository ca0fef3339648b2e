/* SHA-256 (FIPS 180-4) of a byte stream or a file: the hashes of the inputs in the outputs' provenance. */
#ifndef RBL_SHA256_H
#define RBL_SHA256_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* A running hash: start with rbl_sha256_init, feed with rbl_sha256_update, finish with rbl_sha256_final. */
typedef struct rbl_sha256 {
    uint32_t h[8];          /* the chaining state */
    uint64_t length;        /* bytes fed so far */
    unsigned char block[64]; /* the partial block */
    size_t fill;            /* bytes in block */
} rbl_sha256;

void rbl_sha256_init(rbl_sha256 *s);
void rbl_sha256_update(rbl_sha256 *s, const void *data, size_t size);
/* The digest as 64 lowercase hex digits and a NUL into hex[65]. */
void rbl_sha256_final(rbl_sha256 *s, char hex[65]);

/* The SHA-256 of a file's contents into hex[65] and its size in bytes into *size; 0, or -1 when it cannot
 * be read. */
int rbl_sha256_file(const char *path, char hex[65], long long *size);

#ifdef __cplusplus
}
#endif
#endif
