/* Test helpers (see testutil.h). */
#include "testutil.h"

#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "tap.h"

const char *tu_raysift(void)
{
    const char *e = getenv("RAYSIFT");
    return e && *e ? e : "build/raysift";
}

static char tmpdir[256];

static void cleanup(void)
{
    if (tmpdir[0]) {
        char cmd[300];
        snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
        if (system(cmd) != 0) { /* best effort */ }
    }
}

const char *tu_tmpdir(void)
{
    if (!tmpdir[0]) {
        snprintf(tmpdir, sizeof tmpdir, "/tmp/raysift-test-XXXXXX");
        if (!mkdtemp(tmpdir)) { perror("mkdtemp"); exit(1); }
        atexit(cleanup);
    }
    return tmpdir;
}

const char *tu_path(const char *name)
{
    static char buf[8][512];
    static int k;
    k = (k + 1) % 8;
    snprintf(buf[k], sizeof buf[k], "%s/%s", tu_tmpdir(), name);
    return buf[k];
}

int tu_run(char *err, size_t errlen, const char *fmt, ...)
{
    char cmd[8192];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    const char *ef = tu_path("stderr.txt");
    char full[8800];
    snprintf(full, sizeof full, "( %s ) 2>'%s'", cmd, ef);
    int st = system(full);
    if (err && errlen) {
        err[0] = 0;
        FILE *f = fopen(ef, "r");
        if (f) {
            size_t n = fread(err, 1, errlen - 1, f);
            err[n] = 0;
            fclose(f);
        }
    }
    if (st == -1) return -1;
    if (WIFEXITED(st)) return WEXITSTATUS(st);
    return -1;
}

int tu_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

int tu_write_file(const char *path, const void *data, size_t len)
{
    FILE *f = fopen(path, "wb");
    if (!f) return -1;
    size_t w = fwrite(data, 1, len, f);
    return fclose(f) == 0 && w == len ? 0 : -1;
}

int tu_load(const char *arg, scene_data *sd, rs_scene **s)
{
    char err[1024];
    *s = NULL;
    if (scene_load(arg, sd, 1, err, sizeof err) != 0) {
        /* a real scene may be absent here; a procedural one must always load */
        if (strncmp(arg, "proc:", 5) == 0) ok(0, "%s loads (%s)", arg, err);
        else tap_skip("%s: %s", arg, err);
        return -1;
    }
    rs_mesh m = scene_data_mesh(sd);
    if (rs_scene_create(&m, NULL, s) != RS_OK) {
        ok(0, "%s: the scene builds", arg);
        scene_data_free(sd);
        return -1;
    }
    return 0;
}

int tu_fast(void)
{
    const char *e = getenv("RAYSIFT_FAST");
    return e && *e && strcmp(e, "0") != 0;
}

void test_kind_options(rs_options *o, int kind, unsigned w)
{
    static const rs_kernel k[TEST_KINDS] = { RS_KERNEL_SCALAR, RS_KERNEL_STREAM, RS_KERNEL_PACKET,
                                             RS_KERNEL_WIDE, RS_KERNEL_WIDE, RS_KERNEL_WIDE,
                                             RS_KERNEL_WIDE_PACKET };
    static const size_t sb[TEST_KINDS] = { 0, 0, 0, 1, SIZE_MAX, 0, 0 };
    rs_options_default(o);
    o->kernel = k[kind];
    o->width = w;
    o->single_below = sb[kind];
}

const char *test_kind_name(int kind)
{
    static const char *const n[TEST_KINDS] = { "scalar", "stream", "packet", "wide-stream", "wide-single", "wide",
                                                 "wide-packet" };
    return kind >= 0 && kind < TEST_KINDS ? n[kind] : "?";
}
