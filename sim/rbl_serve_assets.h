/* sim/: the preview page's files (sim/web/), embedded into the program at build time by
 * cmake/RibbonlapEmbed.cmake (generated rbl_serve_assets.c), so that serving needs no files at run time. */
#ifndef RBL_SERVE_ASSETS_H
#define RBL_SERVE_ASSETS_H

#include <stddef.h>

typedef struct rbl_serve_asset {
    const char *path; /* URL path, e.g. "/app.js" */
    const char *content_type;
    const unsigned char *data;
    size_t size;      /* bytes */
    const char *etag; /* quoted SHA-256 prefix of the content */
} rbl_serve_asset;

extern const rbl_serve_asset rbl_serve_assets[];
extern const size_t rbl_serve_asset_count;

#endif
