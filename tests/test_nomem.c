/* The trace calls where memory runs out during a call (docs/robustness.md, "Out of
 * memory"): every kernel at every width, closest and any hit, with the library's
 * allocations made to fail (this program is linked with -Wl,--wrap=malloc,realloc,calloc:
 * the library's archive is linked in, so its calls come here first). Either every
 * allocation of the call fails, or only the k-th of it, for every k the call makes; at 1
 * and 2 threads. The trees are built before (rs_scene_prepare), so what fails is the
 * call's own memory: the stream workspace, its pool as it grows, the walk's stack, a
 * gift. The call must still return RS_OK with the scalar reference's closest-hit records
 * byte for byte (the tie rule) and, for any hit, a hit exactly where the reference has
 * one: the fallbacks (shorter streams, the single-ray phase, the one-ray-at-a-time walks
 * of trace/streams.h) give the same answers. (The wide kernel's last resort once wrote
 * every remaining ray as a miss when the binary tree could not be rebuilt.) */
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "raygen.h"
#include "tap.h"
#include "testutil.h"

void *__real_malloc(size_t n);
void *__real_realloc(void *p, size_t n);
void *__real_calloc(size_t c, size_t n);

/* -1: no allocation fails; 0: every one fails; k > 0: only the k-th after arming. */
static atomic_long fail_at = -1;
static atomic_long made;

static int fails(void)
{
    const long f = atomic_load(&fail_at);
    if (f < 0) return 0;
    const long k = atomic_fetch_add(&made, 1) + 1;
    return f == 0 || k == f;
}

void *__wrap_malloc(size_t n) { return fails() ? NULL : __real_malloc(n); }
void *__wrap_realloc(void *p, size_t n) { return n > 0 && fails() ? NULL : __real_realloc(p, n); }
void *__wrap_calloc(size_t c, size_t n) { return fails() ? NULL : __real_calloc(c, n); }

static void arm(long f)
{
    atomic_store(&made, 0);
    atomic_store(&fail_at, f);
}

static long disarm(void)
{
    atomic_store(&fail_at, -1);
    return atomic_load(&made);
}

typedef struct outcome {
    size_t calls, not_ok, wrong; /* calls made; status not RS_OK; records not as wanted */
} outcome;

/* One call with the allocations failing as f says; its verdict into o. */
static void one_call(const rs_scene *s, const rs_rays *rays, size_t n, const rs_hit *ref, rs_hit *h,
                     const rs_options *o, int any, long f, outcome *out)
{
    memset(h, 0xA5, n * sizeof *h); /* no stale record passes */
    arm(f);
    const rs_status st = any ? rs_trace_any(s, rays, n, h, o) : rs_trace_closest(s, rays, n, h, o);
    disarm();
    out->calls++;
    if (st != RS_OK) {
        out->not_ok++;
        return;
    }
    for (size_t i = 0; i < n; i++) {
        const int differ = any ? (h[i].prim == RS_INVALID) != (ref[i].prim == RS_INVALID)
                               : memcmp(&h[i], &ref[i], sizeof *h) != 0;
        if (differ) {
            out->wrong++;
            return;
        }
    }
}

/* Kind k at width w: every allocation failing, then the k-th alone for every k the call
   makes unhindered (up to 64). */
static void check_kind(const rs_scene *s, const rs_rays *rays, size_t n, const rs_hit *ref, int kind, unsigned w,
                       int threads, int any)
{
    rs_options o;
    test_kind_options(&o, kind, w);
    o.threads = threads;
    o.stream_size = 4096; /* several streams, each of several pool growths */
    rs_hit *h = malloc(n * sizeof *h);
    outcome every = { 0, 0, 0 }, each = { 0, 0, 0 };
    one_call(s, rays, n, ref, h, &o, any, 0, &every);
    arm(1L << 62); /* counts the call's allocations, fails none */
    any ? rs_trace_any(s, rays, n, h, &o) : rs_trace_closest(s, rays, n, h, &o);
    const long total = disarm();
    for (long k = 1; k <= total && k <= 64; k++) one_call(s, rays, n, ref, h, &o, any, k, &each);
    ok(h && every.not_ok == 0 && every.wrong == 0 && each.not_ok == 0 && each.wrong == 0,
       "%s W=%u %d thread%s %s: every allocation failing, then each of the %ld (up to 64) alone: RS_OK and "
       "the reference's %s (%zu and %zu calls not RS_OK, %zu and %zu with other records)",
       test_kind_name(kind), w, threads, threads > 1 ? "s" : "", any ? "any hit" : "closest hit", total,
       any ? "hits and misses" : "records", every.not_ok, each.not_ok, every.wrong, each.wrong);
    free(h);
}

int main(void)
{
    scene_data sd;
    rs_scene *s;
    if (tu_load("proc:forest:20000", &sd, &s) != 0) return tap_done();
    ray_buffer rb;
    raygen_random(s, tu_fast() ? 6000 : 20000, 5, &rb);
    rs_rays rays = ray_buffer_view(&rb);
    const size_t n = rb.count;
    rs_hit *ref[2] = { malloc(n * sizeof(rs_hit)), malloc(n * sizeof(rs_hit)) };
    rs_options o;
    rs_options_default(&o);
    o.kernel = RS_KERNEL_SCALAR;
    const int traced = rs_trace_closest(s, &rays, n, ref[0], &o) == RS_OK && rs_trace_any(s, &rays, n, ref[1], &o) == RS_OK;
    size_t hits = 0;
    for (size_t i = 0; traced && i < n; i++) hits += ref[0][i].prim != RS_INVALID;
    ok(traced && hits > n / 10, "the scalar reference hits %zu of %zu rays", hits, n);
    /* the wide kernels on a second scene of the same triangles (the same trees) that no
       binary kernel has used: its binary tree is dropped once the wide trees are built
       (scene_trees.c), as in a program that calls only the default kernel */
    scene_data sd2;
    rs_scene *s2;
    if (tu_load("proc:forest:20000", &sd2, &s2) != 0) return tap_done();
    static const unsigned widths[3] = { 4, 8, 16 };
    for (int wi = 0; wi < 3; wi++) {
        test_kind_options(&o, 3, widths[wi]);
        ok(rs_scene_prepare(s, &o) == RS_OK && rs_scene_prepare(s2, &o) == RS_OK,
           "the wide trees of arity %u built before", widths[wi]);
    }
    for (int kind = 1; kind < TEST_KINDS; kind++) {
        rs_options ko;
        test_kind_options(&ko, kind, 4);
        const int wide = ko.kernel == RS_KERNEL_WIDE || ko.kernel == RS_KERNEL_WIDE_PACKET;
        for (int wi = 0; wi < 3; wi++)
            for (int any = 0; any < 2; any++)
                for (int threads = 1; threads <= 2; threads++)
                    check_kind(wide ? s2 : s, &rays, n, ref[any], kind, widths[wi], threads, any);
    }
    rs_scene_destroy(s2);
    scene_data_free(&sd2);
    free(ref[0]);
    free(ref[1]);
    ray_buffer_free(&rb);
    rs_scene_destroy(s);
    scene_data_free(&sd);
    return tap_done();
}
