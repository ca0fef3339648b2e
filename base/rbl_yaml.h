/* YAML loading through libcyaml, with libcyaml's diagnostics turned into one rbl_error line.
 * The schema types are libcyaml's own; only this header and the modules that define schemas include
 * <cyaml/cyaml.h>. */
#ifndef RBL_YAML_H
#define RBL_YAML_H

#include <cyaml/cyaml.h>

#include "rbl_status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Load path against schema into *out (allocated by libcyaml; free with rbl_yaml_free). Unknown keys,
 * missing required keys and wrong types are RBL_ERR_FORMAT errors whose text carries libcyaml's message
 * (which names the key) and the file. */
rbl_status rbl_yaml_load(const char *path, const cyaml_schema_value_t *schema, void **out, rbl_error *err);

/* The same for any document: expected says what the file should have been ("a sweep spec with the keys of
 * docs/sweep-spec.md"). */
rbl_status rbl_yaml_load_as(const char *path, const cyaml_schema_value_t *schema, const char *expected, void **out,
                            rbl_error *err);

/* One scalar value of a YAML file as written: its key path ("chassis.mass", "engine.torque_nm[3]"), its text and
 * its line (from 1). */
typedef struct rbl_yaml_scalar {
    char key[160]; /* key path, NUL-terminated (truncated) */
    char text[64]; /* the value as written (plain scalars; "" for quoted ones), NUL-terminated (truncated) */
    long line;     /* line in the file, from 1 */
} rbl_yaml_scalar;

/* Find the first value of path that starts like a number but has text after it ("255 kg", "1.5e3rpm"), except at
 * the keys of text_keys (NULL-terminated, may be NULL: values that are text, such as a name): 1 and *out filled
 * when there is one, 0 when there is none or the file is not YAML (libcyaml then says why). libcyaml reads
 * "255 kg" as 255, so units in a file of SI numbers are looked for here, as written. */
int rbl_yaml_find_number_with_text(const char *path, const char *const *text_keys, rbl_yaml_scalar *out);

/* The line (from 1) of the value at key path key ("chassis.mass"; an index "[3]" finds that entry) in path, or -1. */
long rbl_yaml_key_line(const char *path, const char *key);

/* Free data loaded by rbl_yaml_load; data may be NULL. */
void rbl_yaml_free(const cyaml_schema_value_t *schema, void *data);

#ifdef __cplusplus
}
#endif
#endif
