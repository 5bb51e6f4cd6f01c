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

/* The count after "label:" in the info text (-1 if absent). */
static long info_count(const char *text, const char *label)
{
    const char *p = strstr(text, label);
    return p ? strtol(p + strlen(label), NULL, 10) : -1;
}

/* err's newlines made spaces (for a TAP line). */
static void one_line(char *err)
{
    for (char *c = err; *c; c++)
        if (*c == '\n') *c = ' ';
}

/* One line of stderr (a final newline at most) that names the file; the newlines of err
   are then made spaces (for the TAP line). */
static int one_line_naming(char *err, const char *file)
{
    const char *base = strrchr(file, '/');
    base = base ? base + 1 : file;
    const char *nl = strchr(err, '\n');
    const int one = err[0] && (!nl || !nl[1]) && strstr(err, base) != NULL;
    one_line(err);
    return one;
}

void tu_cli_scene(const char *file_in, long want_strict, long want_lenient)
{
    char file[512], info[512], rays[512], hits[512], err[2048];
    snprintf(file, sizeof file, "%s", file_in);
    snprintf(info, sizeof info, "%s", tu_path("cli_info.txt"));
    snprintf(rays, sizeof rays, "%s", tu_path("cli.rays"));
    snprintf(hits, sizeof hits, "%s", tu_path("cli.hits"));
    const char *base = strrchr(file, '/') ? strrchr(file, '/') + 1 : file;
    for (int lenient = 0; lenient <= 1; lenient++) {
        const long want = lenient ? want_lenient : want_strict;
        const char *flags = lenient ? "--lenient --quiet" : "";
        const char *mode = lenient ? " --lenient" : "";
        remove(hits);
        int rc = tu_run(err, sizeof err, "%s info %s '%s' > '%s'", tu_raysift(), flags, file, info);
        if (want < 0) {
            ok(rc == 2 && one_line_naming(err, file), "raysift info%s %s: exit 2, one line naming it (%d: %s)", mode, base,
               rc, err);
            /* valid rays (of a procedural scene): the refusal must be the scene's */
            static char any_rays[512];
            if (!any_rays[0]) {
                snprintf(any_rays, sizeof any_rays, "%s", tu_path("cli_any.rays"));
                tu_run(NULL, 0, "%s rays --scene proc:room --kind random --count 100 --out '%s'", tu_raysift(), any_rays);
            }
            rc = tu_run(err, sizeof err, "%s trace %s --scene '%s' --rays '%s' --out '%s'", tu_raysift(), flags, file, any_rays,
                        hits);
            ok(rc == 2 && one_line_naming(err, file) && !tu_exists(hits),
               "raysift trace%s %s: exit 2, one line, no output (%d: %s)", mode, base, rc, err);
            continue;
        }
        char text[8192] = "";
        FILE *f = fopen(info, "r");
        if (f) {
            text[fread(text, 1, sizeof text - 1, f)] = 0;
            fclose(f);
        }
        const long total = info_count(text, "\ntriangles:"), in_bvh = info_count(text, "in the BVH:");
        const int quiet = !err[0];
        one_line(err);
        ok(rc == 0 && in_bvh == want && (lenient || total == want) && (!lenient || quiet),
           "raysift info%s %s: %ld triangles (printed %ld, %ld in the BVH%s%s)", mode, base, want, total, in_bvh,
           err[0] && lenient ? "; stderr not quiet: " : "", lenient ? err : "");
        if (want == 0) continue; /* an empty scene: nothing to aim rays at */
        rc = tu_run(err, sizeof err, "%s rays %s --scene '%s' --kind random --count 2000 --seed 7 --out '%s' && "
                    "%s trace %s --scene '%s' --rays '%s' --out '%s' --quiet",
                    tu_raysift(), flags, file, rays, tu_raysift(), flags, file, rays, hits);
        rs_hit *h = NULL;
        size_t n = 0, hit = 0;
        char e[1024];
        const int read = rc == 0 && hitfile_read(hits, &h, &n, e, sizeof e) == 0;
        for (size_t i = 0; read && i < n; i++) hit += h[i].prim != RS_INVALID;
        one_line(err);
        free(h);
        ok(read && n == 2000 && hit > 0, "raysift rays + trace%s %s: 2000 records, %zu hits (%d: %s)", mode, base, hit, rc, err);
    }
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
