/* The stream filter primitive at every width with both compaction paths (hardware
 * compress where the target has it, portable otherwise), and the SIMD-efficiency
 * counters on cases whose answers are known by hand. */
#include <stdio.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "kernels.h"
#include "tap.h"

typedef size_t (*filter_fn)(const int32_t *, size_t, const float *, float, int32_t *, int);

static void check_filter(void)
{
    const filter_fn fns[3] = { rs_filter_check_w4, rs_filter_check_w8, rs_filter_check_w16 };
    const int hw[3] = { rs_filter_has_hw_w4(), rs_filter_has_hw_w8(), rs_filter_has_hw_w16() };
    const int widths[3] = { 4, 8, 16 };
    enum { N = 5000 };
    float *key = malloc(N * sizeof *key);
    int32_t *in = malloc((N + 16) * sizeof *in), *out = malloc((N + 16) * sizeof *out);
    int32_t *want = malloc(N * sizeof *want);
    uint64_t x = 12345;
    for (int i = 0; i < N; i++) {
        x = x * 6364136223846793005ull + 1442695040888963407ull;
        key[i] = (float)(x >> 40) * 0x1p-24f;
    }
    for (int wi = 0; wi < 3; wi++) {
        int w = widths[wi];
        size_t lens[7] = { 0, 1, (size_t)w - 1, (size_t)w, (size_t)w + 1, 1000, N };
        for (int path = 0; path < 2; path++) {
            int good = 1;
            for (int li = 0; li < 7; li++) {
                size_t n = lens[li];
                for (size_t i = 0; i < n; i++) in[i] = (int32_t)((i * 7919) % N); /* scattered indices */
                for (int thr = 0; thr < 3; thr++) {
                    float t = thr == 0 ? 0.0f : thr == 1 ? 0.5f : 2.0f;
                    size_t m = 0;
                    for (size_t i = 0; i < n; i++)
                        if (key[in[i]] < t) want[m++] = in[i];
                    size_t got = fns[wi](in, n, key, t, out, path);
                    good &= got == m && memcmp(out, want, m * sizeof *out) == 0;
                }
            }
            ok(good, "filter W=%d, %s path: survivors in order for lengths 0,1,W-1,W,W+1,1000,5000 and 0%%/50%%/100%% kept",
               w, path ? (hw[wi] ? "hardware-compress" : "hardware path (portable here: no AVX-512)") : "portable");
        }
        diag("W=%d: hardware compress %s in this build", w, hw[wi] ? "available" : "not available");
    }
    free(key);
    free(in);
    free(out);
    free(want);
}

/* n rays straight down onto a one-triangle scene (the root is a leaf). */
static rs_stats count(const rs_scene *s, int n, rs_kernel k, unsigned w, float miss_every)
{
    float ox[64], oy[64], oz[64], dx[64], dy[64], dz[64], tn[64], tf[64];
    for (int i = 0; i < n; i++) {
        ox[i] = 0.1f + 0.01f * (float)i; oy[i] = 0.1f; oz[i] = 1;
        if (miss_every > 0 && i % (int)miss_every == 0) ox[i] = 5; /* misses the box */
        dx[i] = 0; dy[i] = 0; dz[i] = -1; tn[i] = 0; tf[i] = INFINITY;
    }
    rs_rays r = { ox, oy, oz, dx, dy, dz, tn, tf };
    rs_hit h[64];
    rs_stats st;
    memset(&st, 0, sizeof st);
    rs_options o;
    rs_options_default(&o);
    o.kernel = k;
    o.width = w;
    o.stats = &st;
    rs_trace_closest(s, &r, (size_t)n, h, &o);
    return st;
}

static void check_counters(void)
{
    static const float p[9] = { 0, 0, 0, 1, 0, 0, 0, 1, 0 };
    rs_mesh m = { p, 3, NULL, 1 };
    rs_scene *s;
    rs_scene_create(&m, NULL, &s);
    rs_stats a = count(s, 5, RS_KERNEL_STREAM, 4, 0);
    ok(a.rays == 5 && a.box_ops == 2 && a.box_issued == 8 && a.box_active == 5,
       "stream W=4, 5 rays through one box: 2 box operations, 5 active of 8 issued lanes (%llu/%llu in %llu)",
       (unsigned long long)a.box_active, (unsigned long long)a.box_issued, (unsigned long long)a.box_ops);
    ok(a.tri_ops == 2 && a.tri_issued == 8 && a.tri_active == 5 && a.nodes_active == 5,
       "... and its triangle: 5 active of 8 issued, 5 node visits");
    a = count(s, 5, RS_KERNEL_PACKET, 4, 0);
    ok(a.box_ops == 2 && a.box_issued == 8 && a.box_active == 5 && a.tri_issued == 8 && a.tri_active == 5,
       "packet W=4, 5 rays: packets of 4 and 1 give the same 5 of 8 lanes");
    a = count(s, 16, RS_KERNEL_STREAM, 16, 0);
    ok(a.box_issued == 16 && a.box_active == 16 && a.tri_active == 16, "stream W=16, 16 rays: full lanes");
    a = count(s, 16, RS_KERNEL_STREAM, 16, 2);
    ok(a.box_issued == 16 && a.box_active == 16 && a.tri_ops == 1 && a.tri_issued == 16 && a.tri_active == 8,
       "stream W=16, 16 rays of which 8 miss the box: the 8 survivors, compacted, fill one triangle operation (8 of 16)");
    a = count(s, 16, RS_KERNEL_PACKET, 16, 2);
    ok(a.tri_ops == 1 && a.tri_issued == 16 && a.tri_active == 8, "packet W=16, same rays: 8 of 16 lanes active at the leaf");
    a = count(s, 16, RS_KERNEL_PACKET, 8, 2);
    ok(a.box_ops == 2 && a.box_issued == 16 && a.tri_ops == 2 && a.tri_active == 8, "packet W=8: two packets, 8 of 16 at the leaf");
    a = count(s, 7, RS_KERNEL_SCALAR, 8, 0);
    ok(a.box_issued == 7 && a.box_active == 7 && a.tri_issued == 7 && a.tri_active == 7 && a.nodes_active == 7,
       "scalar: one lane per test, always active");
    rs_scene_destroy(s);

    /* two separated triangles under one root: a stream splits, a packet does not */
    static const float q[18] = { 0, 0, 0, 1, 0, 0, 0, 1, 0, 10, 0, 0, 11, 0, 0, 10, 1, 0 };
    rs_mesh qm = { q, 6, NULL, 2 };
    rs_build_options bo;
    rs_build_options_default(&bo);
    bo.max_leaf_size = 1;
    rs_scene_create(&qm, &bo, &s);
    float ox[8], oy[8], oz[8], dx[8], dy[8], dz[8], tn[8], tf[8];
    for (int i = 0; i < 8; i++) {
        ox[i] = (i % 2 ? 10.2f : 0.2f); oy[i] = 0.2f; oz[i] = 1; dx[i] = dy[i] = 0; dz[i] = -1; tn[i] = 0; tf[i] = INFINITY;
    }
    rs_rays r = { ox, oy, oz, dx, dy, dz, tn, tf };
    rs_hit h[8];
    for (int k = 0; k < 2; k++) {
        rs_stats st;
        memset(&st, 0, sizeof st);
        rs_options o;
        rs_options_default(&o);
        o.kernel = k ? RS_KERNEL_PACKET : RS_KERNEL_STREAM;
        o.width = 8;
        o.stats = &st;
        rs_trace_closest(s, &r, 8, h, &o);
        /* stream: root 8 of 8; each child: 8 of 8 box lanes; each leaf: 4 of 8 triangle lanes.
           packet: root 8/8, children 2 x 8/8, leaves 2 x 4/8. Same lanes, different reasons. */
        ok(st.box_ops == 3 && st.box_active == 24 && st.box_issued == 24 && st.tri_ops == 2 && st.tri_active == 8 && st.tri_issued == 16,
           "%s W=8, 8 rays alternating between two leaves: box 24/24, triangle 8/16 lanes", k ? "packet" : "stream");
        ok(h[0].prim == 0 && h[1].prim == 1, "%s: each ray finds its own triangle", k ? "packet" : "stream");
    }
    rs_scene_destroy(s);
}

int main(void)
{
    check_filter();
    check_counters();
    return tap_done();
}
