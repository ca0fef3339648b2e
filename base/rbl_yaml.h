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

/* Free data loaded by rbl_yaml_load; data may be NULL. */
void rbl_yaml_free(const cyaml_schema_value_t *schema, void *data);

#ifdef __cplusplus
}
#endif
#endif
