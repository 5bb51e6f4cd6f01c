/* image.h for the raysift and raysift-mpi commands: OpenImageIO, with the 250-odd shared
 * libraries it pulls in, is loaded only when an image is written (raysift render), as
 * the module libraysift-image.so (driver/image_oiio.cpp), so that every other command
 * starts without them (linked in, each run of `raysift info` or `trace` spent about 0.4 s
 * in the dynamic loader; docs/performance.md). The module is looked for beside the
 * executable (the build tree) and in ../lib/raysift/ from it (make install). Programs
 * linked against OpenImageIO (the tests, the bench) link image_oiio.cpp directly. */
#include <dlfcn.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "image.h"

#define IMAGE_MODULE "libraysift-image.so"

typedef int (*format_ok_fn)(const char *);
typedef int (*write_rgb_fn)(const char *, int, int, const float *, char *, size_t);

static format_ok_fn format_ok;
static write_rgb_fn write_rgb;

/* Loads the module once; 0, or -1 with the reason in err. */
static int load(char *err, size_t errlen)
{
    if (format_ok && write_rgb) return 0;
    char exe[PATH_MAX];
    const ssize_t len = readlink("/proc/self/exe", exe, sizeof exe - 1);
    if (len <= 0) {
        snprintf(err, errlen, "cannot find the raysift executable's directory for %s", IMAGE_MODULE);
        return -1;
    }
    exe[len] = '\0';
    char *slash = strrchr(exe, '/');
    if (slash) *slash = '\0';
    static const char *const where[] = { "%s/" IMAGE_MODULE, "%s/../lib/raysift/" IMAGE_MODULE };
    char first[PATH_MAX + 64] = "", why[PATH_MAX + 128] = "not found";
    void *h = NULL;
    for (size_t k = 0; k < sizeof where / sizeof *where && !h; k++) {
        char path[PATH_MAX + 64];
        snprintf(path, sizeof path, where[k], exe);
        if (k == 0) snprintf(first, sizeof first, "%s", path);
        h = dlopen(path, RTLD_NOW | RTLD_LOCAL);
        const char *e = h ? NULL : dlerror();
        /* the reason: the first place's, unless a later place has the file */
        if (e && (k == 0 || access(path, F_OK) == 0)) snprintf(why, sizeof why, "%s", e);
    }
    if (!h) {
        snprintf(err, errlen, "cannot load the image writer %s (%s)", first, why);
        return -1;
    }
    format_ok = (format_ok_fn)dlsym(h, "image_format_ok");
    write_rgb = (write_rgb_fn)dlsym(h, "image_write_rgb");
    if (!format_ok || !write_rgb) {
        snprintf(err, errlen, "%s is not raysift's image writer (no image_format_ok / image_write_rgb)", first);
        format_ok = NULL;
        write_rgb = NULL;
        return -1;
    }
    return 0;
}

int image_format_ok(const char *path)
{
    char err[PATH_MAX + 256];
    if (load(err, sizeof err) != 0) { /* a broken installation: one line, exit status 2 */
        fprintf(stderr, "raysift: %s\n", err);
        exit(2);
    }
    return format_ok(path);
}

int image_write_rgb(const char *path, int w, int h, const float *rgb, char *err, size_t errlen)
{
    if (load(err, errlen) != 0) return -1;
    return write_rgb(path, w, h, rgb, err, errlen);
}
