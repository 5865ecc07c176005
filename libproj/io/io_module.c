/* io_module.c — finding and loading the OpenImageIO backend module.
 *
 * The module (worldproj-oiio.so) is looked for, in order: the file named
 * by $WORLDPROJ_OIIO_MODULE (and only there, when it is set); beside the
 * shared library or program this code is part of, and in libproj/ one or
 * two directories above the running program (the build tree, where tools
 * and tests run uninstalled); in the installed module directory
 * (WP_MODULE_DIR, meson's libdir/worldproj). It is loaded once per
 * process (pthread_once); a failure is remembered and reported on every
 * call that needs the module, naming what was tried.
 */
#define _GNU_SOURCE
#include "io/io_private.h"

#include <dlfcn.h>
#include <limits.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#ifndef WP_MODULE_DIR
#define WP_MODULE_DIR "/usr/local/lib/worldproj"
#endif
#define MODULE_FILE "worldproj-oiio.so"

static pthread_once_t once = PTHREAD_ONCE_INIT;
static const wp__oiio_api *api;
static char why[WP_ERROR_MSG_SIZE];

/* Tries one file; true when loaded. Records the first failure's reason. */
static bool try_load(const char *file, bool must_exist)
{
    if (!must_exist && access(file, F_OK) != 0)
        return false;
    void *h = dlopen(file, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        if (!why[0])
            snprintf(why, sizeof why, "%s", dlerror());
        return false;
    }
    typedef const wp__oiio_api *(*entry_fn)(void);
    entry_fn entry;
    *(void **)&entry = dlsym(h, WP__OIIO_MODULE_SYMBOL);
    const wp__oiio_api *a = entry ? entry() : NULL;
    if (!a || a->abi != WP__OIIO_ABI) {
        if (!why[0])
            snprintf(why, sizeof why, "%s: not a worldproj %s module of this version",
                     file, MODULE_FILE);
        dlclose(h);
        return false;
    }
    api = a;
    return true;
}

/* dir (a file's directory with its slash) + rel. */
static bool try_beside(const char *file, const char *rel)
{
    char path[PATH_MAX];
    const char *slash = strrchr(file, '/');
    if (!slash)
        return false;
    int n = snprintf(path, sizeof path, "%.*s/%s", (int)(slash - file), file, rel);
    return n > 0 && (size_t)n < sizeof path && try_load(path, false);
}

static void load(void)
{
    const char *env = getenv("WORLDPROJ_OIIO_MODULE");
    if (env && *env) {
        if (!try_load(env, true) && !why[0])
            snprintf(why, sizeof why, "%s: cannot load", env);
        return;
    }
    static const char here;
    Dl_info info;
    if (dladdr(&here, &info) && info.dli_fname &&
        try_beside(info.dli_fname, MODULE_FILE))
        return;
    char exe[PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (n > 0) {
        exe[n] = '\0';
        if (try_beside(exe, MODULE_FILE) || try_beside(exe, "../libproj/" MODULE_FILE) ||
            try_beside(exe, "../../libproj/" MODULE_FILE))
            return;
    }
    if (try_load(WP_MODULE_DIR "/" MODULE_FILE, false))
        return;
    if (!why[0])
        snprintf(why, sizeof why, "%s not found (looked beside the program and in %s; "
                 "$WORLDPROJ_OIIO_MODULE names it)", MODULE_FILE, WP_MODULE_DIR);
}

const wp__oiio_api *wp__oiio(const char *name, wp_error *err)
{
    pthread_once(&once, load);
    if (!api)
        wp_error_set(err, WP_ERR_CONFIG,
                     "%s: this format needs the OpenImageIO module, which cannot "
                     "be loaded: %s", name, why);
    return api;
}
