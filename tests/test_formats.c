/* RSRAYS01 / RSHITS01: round trips (bit-exact, including NaN, Inf and -0), and every
 * malformed-file and bad-argument case of `raysift trace`: exit status 2, one line on
 * stderr naming the problem, and no output file (nor temporary file) left behind. */
#include <dirent.h>
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rayfile.h"
#include "tap.h"
#include "testutil.h"

static int count_lines(const char *s)
{
    int n = 0;
    for (; *s; s++) n += *s == '\n';
    return n;
}

/* Files in the temp dir whose name contains ".tmp." (leftover temporaries). */
static int leftovers(void)
{
    DIR *d = opendir(tu_tmpdir());
    int n = 0;
    struct dirent *e;
    while (d && (e = readdir(d))) n += strstr(e->d_name, ".tmp.") != NULL;
    if (d) closedir(d);
    return n;
}

static void write_header(const char *path, const char *magic, uint64_t count, const void *body, size_t len)
{
    unsigned char *b = malloc(16 + len);
    memcpy(b, magic, 8);
    memcpy(b + 8, &count, 8);
    if (len) memcpy(b + 16, body, len);
    tu_write_file(path, b, 16 + len);
    free(b);
}

/* Runs trace expecting exit 2 with one stderr line containing want; no output left. */
static void expect_fail(const char *what, const char *want, const char *extra_args, const char *rays, const char *out)
{
    char err[4096];
    remove(out);
    int rc = tu_run(err, sizeof err, "%s trace --scene proc:soup:100 --rays '%s' --out '%s' %s", tu_raysift(), rays, out, extra_args);
    ok(rc == 2, "%s: exit status 2 (got %d)", what, rc);
    ok(count_lines(err) == 1 && strstr(err, want) != NULL, "%s: one line naming the problem ('%s' in: %.*s)", what, want,
       (int)strcspn(err, "\n"), err);
    ok(!tu_exists(out) && leftovers() == 0, "%s: no output file left behind", what);
}

int main(void)
{
    /* round trip of awkward values */
    ray_buffer rb;
    ray_buffer_alloc(&rb, 5);
    float vals[5][8] = {
        { 0, 0, 0, 1, 0, 0, 0, INFINITY },
        { -0.0f, NAN, 1e30f, -1e-30f, 0, -0.0f, -INFINITY, NAN },
        { 1, 2, 3, 4, 5, 6, 7, 8 },
        { FLT_MIN, -FLT_MAX, 1e-45f, 3, 2, 1, 0.5f, 0.25f },
        { INFINITY, -INFINITY, 0, 0, 0, 0, 0, 0 },
    };
    for (int i = 0; i < 5; i++) ray_buffer_set(&rb, (size_t)i, vals[i], vals[i] + 3, vals[i][6], vals[i][7]);
    char err[1024];
    char rays[512], hits[512], out[512];
    snprintf(rays, sizeof rays, "%s", tu_path("a.rays"));
    snprintf(hits, sizeof hits, "%s", tu_path("a.hits"));
    snprintf(out, sizeof out, "%s", tu_path("out.hits"));
    ok(rayfile_write(rays, &rb, err, sizeof err) == 0, "rays file written");
    ray_buffer back;
    ok(rayfile_read(rays, &back, err, sizeof err) == 0 && back.count == 5, "rays file read back");
    int same = 1;
    for (int i = 0; i < 5; i++) {
        float r[8] = { back.org_x[i], back.org_y[i], back.org_z[i], back.dir_x[i], back.dir_y[i], back.dir_z[i], back.tnear[i], back.tfar[i] };
        same &= memcmp(r, vals[i], sizeof r) == 0;
    }
    ok(same, "rays round-trip bit for bit (NaN, Inf, -0, denormals)");
    ray_buffer_free(&back);
    rs_hit h[3] = { { 1.5f, 0.25f, 0.5f, 7 }, { INFINITY, 0, 0, RS_INVALID }, { -0.0f, NAN, 1, 0 } };
    ok(hitfile_write(hits, h, 3, err, sizeof err) == 0, "hits file written");
    rs_hit *hb;
    size_t hn;
    ok(hitfile_read(hits, &hb, &hn, err, sizeof err) == 0 && hn == 3 && memcmp(hb, h, sizeof h) == 0, "hits round-trip bit for bit");
    free(hb);
    ray_buffer_alloc(&back, 0);
    ok(rayfile_write(tu_path("empty.rays"), &back, err, sizeof err) == 0, "an empty rays file is valid");
    ray_buffer_free(&back);

    /* the command on good input */
    int rc = tu_run(err, sizeof err, "%s trace --scene proc:soup:100 --rays '%s' --out '%s' --quiet", tu_raysift(), rays, out);
    ok(rc == 0 && err[0] == 0, "trace of the awkward rays succeeds quietly");
    ok(hitfile_read(out, &hb, &hn, err, sizeof err) == 0 && hn == 5, "one hit record per ray");
    if (hn == 5) {
        int allmiss = 1;
        for (int i = 0; i < 5; i++)
            if (i != 0 && i != 2) allmiss &= hb[i].prim == RS_INVALID && hb[i].t == INFINITY && hb[i].u == 0 && hb[i].v == 0;
        ok(allmiss, "invalid rays (NaN, Inf origin, huge/denormal mixes) write the documented miss record");
        free(hb);
    }
    rc = tu_run(err, sizeof err, "%s trace --scene proc:soup:100 --rays '%s' --out '%s' --quiet", tu_raysift(), tu_path("empty.rays"), out);
    ok(rc == 0 && hitfile_read(out, &hb, &hn, err, sizeof err) == 0 && hn == 0, "an empty rays file gives an empty hits file");
    free(hb);

    /* malformed inputs */
    float rec[8] = { 0, 0, 0, 1, 0, 0, 0, INFINITY };
    char bad[512];
    snprintf(bad, sizeof bad, "%s", tu_path("bad.rays"));
    write_header(bad, "RSHITS01", 1, rec, sizeof rec);
    expect_fail("wrong magic", "wrong magic", "", bad, out);
    tu_write_file(bad, "RSRAYS01\1\0", 10);
    expect_fail("truncated header", "truncated header", "", bad, out);
    write_header(bad, "RSRAYS01", 3, rec, sizeof rec);
    expect_fail("truncated body", "truncated", "", bad, out);
    write_header(bad, "RSRAYS01", 1, vals, 2 * 32);
    expect_fail("trailing data", "trailing data", "", bad, out);
    write_header(bad, "RSRAYS01", (uint64_t)1 << 62, rec, sizeof rec);
    expect_fail("absurd count", "truncated", "", bad, out);
    tu_write_file(bad, "", 0);
    expect_fail("empty file", "truncated header", "", bad, out);
    expect_fail("missing file", "cannot open", "", tu_path("nope.rays"), out);
    expect_fail("a directory as input", "not a regular file", "", tu_tmpdir(), out);
    char notdir[512];
    snprintf(notdir, sizeof notdir, "%s/out.hits", rays);
    expect_fail("output under a regular file", "cannot write", "", rays, notdir);
    snprintf(notdir, sizeof notdir, "%s/no/such/dir/out.hits", tu_tmpdir());
    expect_fail("output in a missing directory", "cannot write", "", rays, notdir);

    /* bad arguments */
    expect_fail("unknown option", "unknown option", "--frobnicate", rays, out);
    expect_fail("threads 0", "--threads expects a whole number", "--threads 0", rays, out);
    expect_fail("threads not a number", "--threads expects a whole number", "--threads two", rays, out);
    expect_fail("unknown kernel", "--kernel expects one of", "--kernel quantum", rays, out);
    expect_fail("unknown isect", "--isect expects one of", "--isect exact", rays, out);
    expect_fail("missing value", "needs a value", "--threads", rays, out);
    rc = tu_run(err, sizeof err, "%s trace --scene nosuchscene --rays '%s' --out '%s'", tu_raysift(), rays, out);
    ok(rc == 2 && strstr(err, "unknown scene") && !tu_exists(out), "unknown scene: exit 2, named, no output");
    rc = tu_run(err, sizeof err, "%s trace --scene proc:forest:12 --rays '%s' --out '%s'", tu_raysift(), rays, out);
    ok(rc == 2 && strstr(err, "forest size") && !tu_exists(out), "bad procedural size: exit 2, range given");
    rc = tu_run(err, sizeof err, "%s trace --rays '%s'", tu_raysift(), rays);
    ok(rc == 2 && strstr(err, "required"), "missing required options: exit 2");
    rc = tu_run(err, sizeof err, "%s frobnicate", tu_raysift());
    ok(rc == 2 && strstr(err, "unknown command"), "unknown command: exit 2");
    rc = tu_run(err, sizeof err, "%s trace --help >/dev/null && %s info --help >/dev/null && %s rays --help >/dev/null && %s --help >/dev/null", tu_raysift(), tu_raysift(), tu_raysift(), tu_raysift());
    ok(rc == 0, "--help of every command exits 0");
    if (!tu_fast()) { /* sanitizer builds reserve terabytes of address space: skip there */
        rc = tu_run(err, sizeof err, "ulimit -v 600000; %s info proc:forest:20000000", tu_raysift());
        ok(rc == 2 && strstr(err, "out of memory") && count_lines(err) == 1,
           "a scene too large for the memory (600 MB limit): one-line 'out of memory', exit 2 (%.80s)", err);
        /* a stream workspace that cannot be had under a memory limit: the wide kernel runs
           shorter streams, or the reference kernel on the binary tree, and gives the same
           records; or the command refuses with exit 2. (It once wrote every ray as a miss:
           at 200 MB on this VM.) */
        char fr[4096], fref[4096], flim[4096];
        snprintf(fr, sizeof fr, "%s", tu_path("oom.rays"));
        snprintf(fref, sizeof fref, "%s", tu_path("oom_ref.hits"));
        snprintf(flim, sizeof flim, "%s", tu_path("oom_lim.hits"));
        rc = tu_run(err, sizeof err, "%s rays --scene proc:forest:174000 --kind random --count 500000 --out '%s' && "
                    "%s trace --scene proc:forest:174000 --rays '%s' --out '%s' --threads 1 --quiet", tu_raysift(), fr,
                    tu_raysift(), fr, fref);
        size_t same = 0, refused = 0, wrong = 0;
        const int limits[] = { 400000, 300000, 250000, 200000, 150000, 100000 };
        for (int i = 0; rc == 0 && i < 6; i++) {
            remove(flim);
            int r = tu_run(err, sizeof err, "ulimit -v %d; %s trace --scene proc:forest:174000 --rays '%s' --out '%s' "
                           "--threads 1 --stream-size 1000000 --quiet && cmp -s '%s' '%s'",
                           limits[i], tu_raysift(), fr, flim, fref, flim);
            if (r == 0) same++;
            else if (r == 2 && !tu_exists(flim)) refused++;
            else wrong++;
        }
        ok(rc == 0 && wrong == 0,
           "memory limits of 100-400 MB on a trace of 500,000 rays in one stream: the same records (%zu), or exit 2 "
           "and no output (%zu), never other records (%zu)", same, refused, wrong);
    }
    ray_buffer_free(&rb);
    return tap_done();
}
