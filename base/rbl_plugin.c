/* Plugins opened with dlopen on first use (rbl_plugin.h). */
#define _GNU_SOURCE
#include "rbl_plugin.h"

#include <dlfcn.h>
#include <limits.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#ifndef RBL_PLUGIN_BUILD_DIR
#define RBL_PLUGIN_BUILD_DIR ""
#endif
#ifndef RBL_PLUGIN_INSTALL_DIR
#define RBL_PLUGIN_INSTALL_DIR ""
#endif

#define MAX_PLUGINS 8

/* The tables opened so far, by name: written under the lock, never released (a plugin stays loaded). */
static struct {
    char name[32];
    const void *table;
} loaded[MAX_PLUGINS];
static int loaded_count;
static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;

/* The folder of a file path into dir ("" when it has none). */
static void folder_of(const char *path, char *dir, size_t size) {
    const char *slash = strrchr(path, '/');
    snprintf(dir, size, "%.*s", slash ? (int)(slash - path) : 0, path);
}

/* The folders to look in, in order, into dirs (count returned): the environment's alone, or ours. */
static int search_dirs(char dirs[][PATH_MAX], int max) {
    const char *env = getenv("RIBBONLAP_PLUGIN_DIR");
    int n = 0;
    if (env && env[0]) {
        snprintf(dirs[n++], PATH_MAX, "%s", env);
        return n;
    }
    /* beside the shared object holding this code (libribbonlap.so, or the program itself), and its ../lib */
    char here[PATH_MAX] = "", exe_file[PATH_MAX] = "", exe[PATH_MAX] = "";
    Dl_info info;
    if (dladdr(&loaded_count, &info) && info.dli_fname && strchr(info.dli_fname, '/'))
        folder_of(info.dli_fname, here, sizeof here);
    ssize_t k = readlink("/proc/self/exe", exe_file, sizeof exe_file - 1);
    exe_file[k > 0 ? k : 0] = '\0';
    if (exe_file[0]) folder_of(exe_file, exe, sizeof exe);
    const char *bases[] = {here, exe};
    for (int b = 0; b < 2; ++b) {
        if (!bases[b][0] || n + 2 > max) continue;
        snprintf(dirs[n++], PATH_MAX, "%s", bases[b]);
        snprintf(dirs[n++], PATH_MAX, "%s/../lib", bases[b]);
    }
    /* the build tree and the install prefix this copy was configured with */
    if (RBL_PLUGIN_BUILD_DIR[0] && n < max) snprintf(dirs[n++], PATH_MAX, "%s", RBL_PLUGIN_BUILD_DIR);
    if (RBL_PLUGIN_INSTALL_DIR[0] && n < max) snprintf(dirs[n++], PATH_MAX, "%s", RBL_PLUGIN_INSTALL_DIR);
    return n;
}

/* Open the plugin and fetch its table; NULL with the reason in why. */
static const void *open_plugin(const char *file, const char *entry, int abi, char *tried, size_t tried_size,
                               char *why, size_t why_size) {
    char dirs[8][PATH_MAX];
    int n = search_dirs(dirs, 8);
    tried[0] = why[0] = '\0';
    for (int d = 0; d < n; ++d) {
        char path[PATH_MAX + 64];
        if (snprintf(path, sizeof path, "%s/%s", dirs[d], file) >= (int)sizeof path) continue;
        size_t used = strlen(tried);
        if (snprintf(tried + used, tried_size - used, "%s%s", used ? ", " : "", dirs[d]) < 0) tried[used] = '\0';
        if (access(path, F_OK) != 0) continue;
        /* a file that is there but does not load (a missing GDAL, a wrong build) is the error to report */
        void *h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
        if (!h) {
            snprintf(why, why_size, "%s", dlerror());
            return NULL;
        }
        const void *(*get)(void) = NULL;
        *(void **)(&get) = dlsym(h, entry);
        const void *table = get ? get() : NULL;
        if (!table || *(const int *)table != abi) {
            snprintf(why, why_size, "%s", table ? "the file found is built for another version of ribbonlap"
                                                : "the file found has no entry point");
            return NULL;
        }
        return table;
    }
    snprintf(why, why_size, "not found");
    return NULL;
}

rbl_status rbl_plugin_table(const char *name, const char *entry, int abi, const char *what, const void **table,
                            rbl_error *err) {
    pthread_mutex_lock(&lock);
    *table = NULL;
    for (int k = 0; k < loaded_count && !*table; ++k)
        if (strcmp(loaded[k].name, name) == 0) *table = loaded[k].table;
    char file[64], tried[1024], why[512];
    snprintf(file, sizeof file, "libribbonlap-%s.so", name);
    if (!*table) {
        *table = open_plugin(file, entry, abi, tried, sizeof tried, why, sizeof why);
        if (*table && loaded_count < MAX_PLUGINS) {
            snprintf(loaded[loaded_count].name, sizeof loaded[loaded_count].name, "%s", name);
            loaded[loaded_count++].table = *table;
        }
    }
    pthread_mutex_unlock(&lock);
    if (*table) return RBL_OK;
    return rbl_error_set(err, RBL_ERR_USAGE, file, -1, "the plugin installed beside libribbonlap (or RIBBONLAP_PLUGIN_DIR set to its folder)",
                         "%s needs this plugin: %s (looked in %s)", what, why, tried);
}
