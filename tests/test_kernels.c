/* Every SIMD kernel (stream and packet) at every width (4, 8, 16), plain and counting
 * variants, against the scalar reference on the same rays: real scenes when present and
 * procedural ones; random, camera and diffuse rays; stream lengths 1, W-1, W+1, 1000 and
 * 65536; invalid rays mixed in; every ray also traced again at a random position among
 * the others (a random lane of a random group).
 *
 * They share the box and triangle tests with the reference, so a ray's record must be
 * bit-identical to the reference's whenever both report the same triangle. A different
 * triangle is allowed only for a tie (the same t) or for a ray the double-precision
 * reference calls ambiguous (at an edge, where traversal order may decide). Any-hit must
 * agree with closest-hit on hit/miss for every ray. The packet kernels give the same
 * records, byte for byte, at 1, 2 and 3 threads on the procedural scenes (their chunks,
 * kernels/chunks.h, are whole packets); closest hit gives the scalar reference's records,
 * byte for byte, in every kernel, width, thread count and stream size (the tie rule). */
#include <stdio.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "chunks.h"
#include "exact_ref.h"
#include "raygen.h"
#include "tap.h"
#include "testutil.h"

/* the SIMD configurations of testutil.h (every kind but the scalar reference) */
#define NKINDS (TEST_KINDS - 1)
#define kind_names_k test_kind_name(k + 1)
static const unsigned widths[3] = { 4, 8, 16 };

typedef struct verdict {
    size_t bad, ties, ambiguous_diff;
} verdict;

static verdict compare(const rs_hit *ref, const rs_hit *h, const exact_result *er, size_t n)
{
    verdict v = { 0, 0, 0 };
    for (size_t i = 0; i < n; i++) {
        if (memcmp(&ref[i], &h[i], sizeof(rs_hit)) == 0) continue;
        int both = ref[i].prim != RS_INVALID && h[i].prim != RS_INVALID;
        if (both && ref[i].prim != h[i].prim && ref[i].t == h[i].t) v.ties++;
        else if (er && er[i].cls == AMBIGUOUS) v.ambiguous_diff++;
        else v.bad++;
    }
    return v;
}

static size_t hitmiss_diff(const rs_hit *a, const rs_hit *b, size_t n)
{
    size_t d = 0;
    for (size_t i = 0; i < n; i++) d += (a[i].prim == RS_INVALID) != (b[i].prim == RS_INVALID);
    return d;
}

/* Mixes invalid rays into a copy of rb at every 97th position. */
static void poison(ray_buffer *rb)
{
    for (size_t i = 13; i < rb->count; i += 97) {
        switch ((i / 97) % 5) {
        case 0: rb->org_x[i] = NAN; break;
        case 1: rb->dir_y[i] = INFINITY; break;
        case 2: rb->dir_x[i] = rb->dir_y[i] = rb->dir_z[i] = 0; break;
        case 3: rb->tnear[i] = NAN; break;
        default: rb->tnear[i] = 10; rb->tfar[i] = 1; break;
        }
    }
}

/* 1 where the library has no 512-bit vectors (its default width is not 16): its 16-lane
   kernels then run in the compiler's emulation, 6-20 times slower than at W = 8. */
static int w16_emulated(void)
{
    rs_options d;
    rs_options_default(&d);
    return d.width != 16;
}

/* Every kind at widths[w0..w1) against the reference on the first n rays of rb. */
static void check_widths(const char *scene, const char *kind, const rs_scene *s, const exact_result *er,
                         const ray_buffer *rb, size_t n, int w0, int w1)
{
    rs_rays rays = ray_buffer_view(rb);
    rs_hit *ref = malloc(n * sizeof *ref), *h = malloc(n * sizeof *h), *ha = malloc(n * sizeof *ha);
    rs_options o;
    rs_options_default(&o);
    o.kernel = RS_KERNEL_SCALAR;
    rs_trace_closest(s, &rays, n, ref, &o);
    /* permutation for the random-lane check */
    size_t *perm = malloc(n * sizeof *perm);
    for (size_t i = 0; i < n; i++) perm[i] = i;
    uint64_t x = 88172645463325252ull;
    for (size_t i = n; i > 1; i--) {
        x ^= x << 13; x ^= x >> 7; x ^= x << 17;
        size_t j = (size_t)(x % i), t = perm[i - 1];
        perm[i - 1] = perm[j];
        perm[j] = t;
    }
    ray_buffer pb;
    ray_buffer_alloc(&pb, n);
    for (size_t i = 0; i < n; i++)
        ray_buffer_set(&pb, i, (float[]){ rb->org_x[perm[i]], rb->org_y[perm[i]], rb->org_z[perm[i]] },
                       (float[]){ rb->dir_x[perm[i]], rb->dir_y[perm[i]], rb->dir_z[perm[i]] }, rb->tnear[perm[i]], rb->tfar[perm[i]]);
    rs_rays prays = ray_buffer_view(&pb);
    rs_hit *hp = malloc(n * sizeof *hp), *hq = malloc(n * sizeof *hq);
    for (int k = 0; k < NKINDS; k++)
        for (int wi = w0; wi < w1; wi++) {
            test_kind_options(&o, k + 1, widths[wi]);
            o.threads = 2;
            o.stream_size = 16384;
            rs_stats st;
            memset(&st, 0, sizeof st);
            rs_trace_closest(s, &rays, n, h, &o);
            verdict v = compare(ref, h, er, n);
            ok(v.bad == 0, "%s %s %s W=%u: records equal the scalar reference's (%zu differ; %zu ties, %zu ambiguous edge rays)",
               scene, kind, kind_names_k, widths[wi], v.bad, v.ties, v.ambiguous_diff);
            o.stats = &st;
            rs_trace_closest(s, &rays, n, hq, &o);
            ok(memcmp(h, hq, n * sizeof *h) == 0 && st.rays == n, "%s %s %s W=%u: the counting variant gives the same records",
               scene, kind, kind_names_k, widths[wi]);
            o.stats = NULL;
            rs_trace_any(s, &rays, n, ha, &o);
            ok(hitmiss_diff(ref, ha, n) == 0, "%s %s %s W=%u: any-hit agrees with closest-hit on hit/miss", scene, kind,
               kind_names_k, widths[wi]);
            rs_trace_closest(s, &prays, n, hp, &o);
            for (size_t i = 0; i < n; i++) hq[perm[i]] = hp[i];
            v = compare(ref, hq, er, n);
            ok(v.bad == 0, "%s %s %s W=%u: every ray gives the same record at a random position (%zu differ)", scene, kind,
               kind_names_k, widths[wi], v.bad);
        }
    free(perm);
    free(hp);
    free(hq);
    ray_buffer_free(&pb);
    free(ref);
    free(h);
    free(ha);
}

/* Every kind at every width against the reference on rb; the emulated 16-lane kernels
   (w16_emulated) on the first quarter of the rays (the same code paths; make test's time,
   docs/performance.md "Session 14"). */
static void check_set(const char *scene, const char *kind, const rs_scene *s, const exact_result *er,
                      const ray_buffer *rb)
{
    const size_t n = rb->count, n16 = !w16_emulated() || n < 4000 ? n : n / 4;
    check_widths(scene, kind, s, er, rb, n, 0, 2);
    check_widths(scene, kind, s, er, rb, n16, 2, 3);
}

/* Streams of awkward lengths: each length is one stream (stream_size = length). */
static void check_lengths(const char *scene, const rs_scene *s, const ray_buffer *rb)
{
    rs_rays rays = ray_buffer_view(rb);
    enum { LONGEST = 65536 }; /* longer than the default stream (RS_STREAM_SIZE_DEFAULT) */
    size_t nmax = rb->count < LONGEST ? rb->count : LONGEST;
    rs_hit *ref = malloc(nmax * sizeof *ref), *h = malloc(nmax * sizeof *h);
    rs_options o;
    rs_options_default(&o);
    o.kernel = RS_KERNEL_SCALAR;
    rs_trace_closest(s, &rays, nmax, ref, &o);
    for (int wi = 0; wi < 3; wi++) {
        unsigned w = widths[wi];
        /* the emulated 16-lane kernels (w16_emulated): a quarter of it */
        const size_t longest = w == 16 && w16_emulated() ? LONGEST / 4 : LONGEST;
        size_t lens[5] = { 1, w - 1, w + 1, 1000, longest };
        size_t bad = 0, ran = 0;
        for (int li = 0; li < 5; li++) {
            size_t n = lens[li] < nmax ? lens[li] : nmax;
            for (int k = 0; k < NKINDS; k++) {
                test_kind_options(&o, k + 1, w);
                o.stream_size = n;
                rs_trace_closest(s, &rays, n, h, &o);
                for (size_t i = 0; i < n; i++)
                    bad += (h[i].prim == RS_INVALID) != (ref[i].prim == RS_INVALID) ||
                           (h[i].prim == ref[i].prim && memcmp(&h[i], &ref[i], sizeof *h) != 0);
                ran++;
            }
        }
        ok(bad == 0, "%s W=%u: streams, wide streams and packets of 1, W-1, W+1, 1000, %zu rays match the reference (%zu runs, %zu differ)",
           scene, w, longest, ran, bad);
    }
    free(ref);
    free(h);
}

/* The packet kernels' records at 2 and 3 threads against 1 thread's, byte for byte:
   their chunks (rs_packet_chunk) hold whole packets, so no packet depends on the team. */
static void check_threads(const char *scene, const rs_scene *s, const ray_buffer *rb)
{
    rs_rays rays = ray_buffer_view(rb);
    /* enough rays for chunks longer than one quantum at 2 and 3 threads (32 and 48 chunks
       of 1,024 hold 32,768 and 49,152 rays) */
    const size_t n = rb->count < 50000 ? rb->count : 50000;
    rs_hit *one = malloc(n * sizeof *one), *h = malloc(n * sizeof *h);
    const rs_kernel kinds[2] = { RS_KERNEL_PACKET, RS_KERNEL_WIDE_PACKET };
    for (int wi = 0; wi < 3; wi++) {
        size_t differ = 0, runs = 0;
        for (int k = 0; k < 2; k++)
            for (int any = 0; any < 2; any++) {
                rs_options o;
                rs_options_default(&o);
                o.kernel = kinds[k];
                o.width = widths[wi];
                o.threads = 1;
                (any ? rs_trace_any : rs_trace_closest)(s, &rays, n, one, &o);
                for (unsigned t = 2; t <= 3; t++) {
                    o.threads = t;
                    (any ? rs_trace_any : rs_trace_closest)(s, &rays, n, h, &o);
                    differ += memcmp(one, h, n * sizeof *h) != 0;
                    runs++;
                }
            }
        ok(differ == 0, "%s W=%u: packet and wide-packet kernels, closest and any hit, the same records at 1, 2 and 3 "
           "threads (%zu rays, chunks of %zu and %zu; %zu of %zu runs differ)", scene, widths[wi], n,
           rs_packet_chunk(n, 2), rs_packet_chunk(n, 3), differ, runs);
    }
    free(one);
    free(h);
}

/* Traces n rays with kernel k at width w (closest or any hit) at 1, 2 and 3 threads, with
   the scene's streams and with 1,000-ray streams, into h; returns how many of those runs
   gave other records than ref, and adds their number to *runs. */
static size_t runs_differing(const rs_scene *s, const rs_rays *rays, size_t n, int any, rs_kernel k, unsigned w,
                             const rs_hit *ref, rs_hit *h, size_t *runs)
{
    size_t differ = 0;
    for (unsigned t = 1; t <= 3; t++)
        for (int small = 0; small < 2; small++) {
            rs_options o;
            rs_options_default(&o);
            o.kernel = k;
            o.width = w;
            o.threads = t;
            o.stream_size = small ? 1000 : 0;
            (any ? rs_trace_any : rs_trace_closest)(s, rays, n, h, &o);
            differ += memcmp(ref, h, n * sizeof *h) != 0;
            (*runs)++;
        }
    return differ;
}

/* Closest hit's records depend on nothing but the rays and the scene (the tie rule,
   kernels/triangle_test.h): every kernel at every width, at 1, 2 and 3 threads, with the
   scene's streams and with streams of 1,000 rays (where the wide kernel's threads hand
   each other parts of their streams, kernels/share.h), gives the scalar reference's
   records byte for byte. */
static void check_closest_everywhere(const char *scene, const rs_scene *s, const ray_buffer *rb)
{
    rs_rays rays = ray_buffer_view(rb);
    const size_t n = rb->count < 50000 ? rb->count : 50000;
    rs_hit *ref = malloc(n * sizeof *ref), *h = malloc(n * sizeof *h);
    rs_options o;
    rs_options_default(&o);
    o.kernel = RS_KERNEL_SCALAR;
    rs_trace_closest(s, &rays, n, ref, &o);
    const rs_kernel kinds[4] = { RS_KERNEL_STREAM, RS_KERNEL_WIDE, RS_KERNEL_PACKET, RS_KERNEL_WIDE_PACKET };
    size_t differ = 0, runs = 0;
    for (int wi = 0; wi < 3; wi++)
        for (int k = 0; k < 4; k++) differ += runs_differing(s, &rays, n, 0, kinds[k], widths[wi], ref, h, &runs);
    ok(differ == 0, "%s: closest hit, every kernel and width at 1, 2 and 3 threads, the scene's streams and streams "
       "of 1,000: the scalar reference's records, byte for byte (%zu rays; %zu of %zu runs differ)", scene, n, differ,
       runs);
    free(ref);
    free(h);
}

/* The wide kernel's any-hit records depend on the rays and the scene alone (with the
   default single_below: no single-ray phase, whose nearest-first order would depend on the
   substreams): a ray meets its visits in slot order whatever rays travel with it, and a
   gift (kernels/share.h) keeps that order. At every width, 1, 2 and 3 threads, the scene's
   streams and streams of 1,000 rays (where threads hand each other parts of their
   streams; a gift that changed a ray's order failed this check on every test scene): the
   1-thread records of the scene's streams, byte for byte. */
static void check_any_everywhere(const char *scene, const rs_scene *s, const ray_buffer *rb)
{
    rs_rays rays = ray_buffer_view(rb);
    const size_t n = rb->count < 50000 ? rb->count : 50000;
    rs_hit *ref = malloc(n * sizeof *ref), *h = malloc(n * sizeof *h);
    size_t differ = 0, runs = 0;
    for (int wi = 0; wi < 3; wi++) {
        rs_options o;
        rs_options_default(&o);
        o.kernel = RS_KERNEL_WIDE;
        o.width = widths[wi];
        o.threads = 1;
        rs_trace_any(s, &rays, n, ref, &o);
        differ += runs_differing(s, &rays, n, 1, RS_KERNEL_WIDE, widths[wi], ref, h, &runs);
    }
    ok(differ == 0, "%s: wide kernel's any hit at every width, 1, 2 and 3 threads, the scene's streams and streams of "
       "1,000: the same records, byte for byte (%zu rays; %zu of %zu runs differ)", scene, n, differ, runs);
    free(ref);
    free(h);
}

/* The wide kernel's single-ray phase against its stream phase, in every test and box mode
   (watertight and Moller-Trumbore, robust and fast box tests), substreams of fewer than
   64 rays, or every ray from the root, one ray at a time (single_below 64, SIZE_MAX)
   against none (1). Robust box tests: every box holding a ray's closest hit is entered
   whatever the order, so the closest hits are the same records byte for byte. The fast
   box test can miss a box at its rounding boundary, and the two phases meet boxes in
   other orders, with other tfar at each test: there at most one ray in a hundred may get
   another record (measured: at most 19 of 20,000, the conference's random rays; 0-5 on
   the other scenes). Each mode's rays carry what only that mode reads (the direction for
   Moller-Trumbore, origin * (1 / direction) for the fast box test: kernels/trace/setup.h);
   a single-ray phase that read zeros for the latter gave 193-4,993 of proc:room's 8,000
   rays other records (2.4-62 %). */
static void check_phases(const char *scene, const rs_scene *s, const ray_buffer *rb)
{
    rs_rays rays = ray_buffer_view(rb);
    const size_t n = rb->count < 20000 ? rb->count : 20000;
    rs_hit *ref = malloc(n * sizeof *ref), *h = malloc(n * sizeof *h);
    const size_t below[2] = { 64, SIZE_MAX };
    size_t bad = 0, runs = 0, most_fast = 0;
    for (int wi = 0; wi < 3; wi++)
        for (int isect = 0; isect < 2; isect++)
            for (int rob = 0; rob < 2; rob++) {
                rs_options o;
                rs_options_default(&o);
                o.kernel = RS_KERNEL_WIDE;
                o.width = widths[wi];
                o.isect = (rs_isect)isect;
                o.robust_bounds = rob;
                o.single_below = 1;
                rs_trace_closest(s, &rays, n, ref, &o);
                for (int b = 0; b < 2; b++) {
                    o.single_below = below[b];
                    rs_trace_closest(s, &rays, n, h, &o);
                    size_t d = 0;
                    for (size_t i = 0; i < n; i++) d += memcmp(&ref[i], &h[i], sizeof *h) != 0;
                    if (!rob && d > most_fast) most_fast = d;
                    bad += rob ? d != 0 : d * 100 > n;
                    runs++;
                }
            }
    ok(bad == 0, "%s: wide kernel's closest hit, every width and test, single-ray phase below 64 rays and from the "
       "root against the stream phase: robust boxes the same records byte for byte, fast boxes at most 1 in 100 "
       "rays other (%zu rays; %zu of %zu runs off; fast boxes: at most %zu rays other)", scene, n, bad, runs, most_fast);
    free(ref);
    free(h);
}

/* rs_packet_chunk's contract: whole quanta (whole packets), at least one, and about
   RS_CHUNKS_PER_THREAD chunks a thread (at most that many, plus one, a thread). */
static void check_chunk_rule(void)
{
    size_t bad = 0, cases = 0;
    const size_t ns[] = { 0, 1, 1023, 1024, 1025, 32767, 32768, 100000, 1048576, 1048577, 16777216, 1000000007 };
    for (size_t i = 0; i < sizeof ns / sizeof *ns; i++)
        for (unsigned t = 0; t <= 64; t += t < 4 ? 1 : 12) {
            const size_t c = rs_packet_chunk(ns[i], t), tt = t > 1 ? t : 1;
            const size_t chunks = (ns[i] + c - 1) / c;
            bad += c % RS_CHUNK_QUANTUM != 0 || c < RS_CHUNK_QUANTUM ||
                   chunks > (size_t)RS_CHUNKS_PER_THREAD * tt + 1 ||
                   (c > RS_CHUNK_QUANTUM && (c - RS_CHUNK_QUANTUM) * RS_CHUNKS_PER_THREAD * tt >= ns[i]);
            cases++;
        }
    ok(bad == 0, "rs_packet_chunk: whole %d-ray quanta, at most %d chunks a thread plus one, none longer than needed "
       "(%zu of %zu cases wrong)", RS_CHUNK_QUANTUM, RS_CHUNKS_PER_THREAD, bad, cases);
}

static void check_scene(const char *arg, size_t nrandom, int res)
{
    scene_data sd;
    rs_scene *s;
    if (tu_load(arg, &sd, &s) != 0) return;
    rs_mesh m = scene_data_mesh(&sd);
    exact_ref *ref = exact_ref_create(&m);
    ray_buffer rb;
    raygen_random(s, nrandom, 21, &rb);
    poison(&rb);
    exact_result *er = malloc(rb.count * sizeof *er);
    rs_rays rr = ray_buffer_view(&rb);
    exact_ref_classify(ref, &rr, rb.count, er);
    check_set(arg, "random", s, er, &rb);
    check_lengths(arg, s, &rb);
    if (strncmp(arg, "proc:", 5) == 0) check_threads(arg, s, &rb); /* a property of the chunks, not the scene */
    check_closest_everywhere(arg, s, &rb);
    check_any_everywhere(arg, s, &rb);
    check_phases(arg, s, &rb);
    free(er);
    ray_buffer_free(&rb);
    if (sd.has_camera) {
        ray_buffer cr, dr;
        raygen_camera(&sd.cam, res, res, 1, 4, &cr);
        raygen_diffuse(s, &sd, &cr, 6, &dr, NULL);
        er = malloc((dr.count ? dr.count : 1) * sizeof *er);
        rr = ray_buffer_view(&dr);
        exact_ref_classify(ref, &rr, dr.count, er);
        check_set(arg, "diffuse", s, er, &dr);
        free(er);
        er = malloc(cr.count * sizeof *er);
        rr = ray_buffer_view(&cr);
        exact_ref_classify(ref, &rr, cr.count, er);
        check_set(arg, "camera", s, er, &cr);
        free(er);
        ray_buffer_free(&cr);
        ray_buffer_free(&dr);
    }
    exact_ref_destroy(ref);
    rs_scene_destroy(s);
    scene_data_free(&sd);
}

/* Leaves larger than W triangles (rs_build_options: max_leaf_size 32 and 64, a traversal
   cost that makes the builder fill them) on a bumpy grid of 80,000 triangles, with
   pinhole camera rays in 4x4 pixel blocks (the packet kernels' frustum and pairs paths):
   every kind and width gives the scalar reference's closest-hit records byte for byte,
   and its hits and misses for any hit. (The wide-packet kernel's pairs path once read
   triangle k mod W of a leaf of more than W triangles.) */
static void check_large_leaves(void)
{
    enum { G = 200, R = 128 };
    const size_t nv = (size_t)(G + 1) * (G + 1), nt = 2 * (size_t)G * G;
    float *pos = malloc(nv * 3 * sizeof *pos);
    uint32_t *idx = malloc(nt * 3 * sizeof *idx);
    for (int y = 0; y <= G; y++)
        for (int x = 0; x <= G; x++) {
            const size_t i = (size_t)y * (G + 1) + (size_t)x;
            pos[3 * i] = (float)x / G;
            pos[3 * i + 1] = (float)y / G;
            pos[3 * i + 2] = 0.01f * sinf(0.7f * (float)x) * cosf(0.3f * (float)y);
        }
    size_t t = 0;
    for (uint32_t y = 0; y < G; y++)
        for (uint32_t x = 0; x < G; x++) {
            const uint32_t a = y * (G + 1) + x, b = a + 1, c = a + G + 1, d = c + 1;
            const uint32_t q[6] = { a, b, d, a, d, c };
            memcpy(idx + 6 * t++, q, sizeof q);
        }
    ray_buffer rb;
    ray_buffer_alloc(&rb, (size_t)R * R);
    size_t i = 0;
    for (int by = 0; by < R; by += 4)
        for (int bx = 0; bx < R; bx += 4)
            for (int yy = 0; yy < 4; yy++)
                for (int xx = 0; xx < 4; xx++) {
                    const float px = ((float)(bx + xx) + 0.5f) / R, py = ((float)(by + yy) + 0.5f) / R;
                    ray_buffer_set(&rb, i++, (float[]){ 0.5f, 0.5f, 2.0f }, (float[]){ 1.2f * px - 0.6f, 1.2f * py - 0.6f, -2.0f },
                                   0.0f, INFINITY);
                }
    const rs_rays rays = ray_buffer_view(&rb);
    const size_t n = rb.count;
    rs_hit *ref[2] = { malloc(n * sizeof(rs_hit)), malloc(n * sizeof(rs_hit)) }, *h = malloc(n * sizeof(rs_hit));
    const rs_mesh mesh = { pos, nv, idx, nt };
    const unsigned leaves[2] = { 32, 64 };
    for (int li = 0; li < 2; li++) {
        rs_build_options bo;
        rs_build_options_default(&bo);
        bo.max_leaf_size = leaves[li];
        bo.traversal_cost = 1000.0f;
        rs_scene *s;
        if (rs_scene_create(&mesh, &bo, &s) != RS_OK) {
            ok(0, "large leaves: the scene (max_leaf_size %u) builds", leaves[li]);
            continue;
        }
        rs_scene_info info;
        rs_scene_get_info(s, &info);
        rs_options o;
        rs_options_default(&o);
        o.kernel = RS_KERNEL_SCALAR;
        rs_trace_closest(s, &rays, n, ref[0], &o);
        rs_trace_any(s, &rays, n, ref[1], &o);
        size_t hits = 0;
        for (size_t j = 0; j < n; j++) hits += ref[0][j].prim != RS_INVALID;
        size_t bad = 0, runs = 0;
        for (int k = 1; k < TEST_KINDS; k++)
            for (int w = 0; w < 3; w++)
                for (int any = 0; any < 2; any++) {
                    test_kind_options(&o, k, widths[w]);
                    const rs_status st = any ? rs_trace_any(s, &rays, n, h, &o) : rs_trace_closest(s, &rays, n, h, &o);
                    size_t d = st == RS_OK ? 0 : n;
                    for (size_t j = 0; st == RS_OK && j < n; j++)
                        d += any ? (h[j].prim == RS_INVALID) != (ref[1][j].prim == RS_INVALID)
                                 : memcmp(&h[j], &ref[0][j], sizeof *h) != 0;
                    if (d) diag("large leaves %u: %s W=%u %s: %zu rays differ", leaves[li], test_kind_name(k), widths[w],
                                any ? "any" : "closest", d);
                    bad += d != 0;
                    runs++;
                }
        ok(bad == 0 && hits > n / 4 && info.triangles > 16 * info.leaves,
           "leaves of up to %u triangles (%.1f a leaf), pinhole camera rays (%zu of %zu hit): every kind and width "
           "gives the reference's records (%zu of %zu runs differ)",
           leaves[li], (double)info.triangles / (double)info.leaves, hits, n, bad, runs);
        rs_scene_destroy(s);
    }
    free(ref[0]);
    free(ref[1]);
    free(h);
    ray_buffer_free(&rb);
    free(pos);
    free(idx);
}

int main(void)
{
    int fast = tu_fast();
    size_t n = fast ? 8000 : 100000;
    int res = fast ? 48 : 160;
    check_chunk_rule();
    check_large_leaves();
    check_scene("proc:room", n, res);
    check_scene("proc:forest:30000", n, res);
    check_scene("proc:soup:5000", n, res);
    check_scene("cornellbox-glossy", n, res);
    if (!fast) {
        check_scene("conference", n, res);
        check_scene("sibenik", n, res);
        check_scene("dragon", n, res);
    }
    return tap_done();
}
