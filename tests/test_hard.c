/* Hard numerical cases, for every kernel (scalar, stream, packet) at every width:
 *   - watertightness: closed meshes (a fine sphere; a grid cube with integer vertices) hit
 *     at random points, exactly at shared edges and exactly at vertices, at the origin and
 *     translated to 1e4, 1e5, 1e6: zero holes with the watertight test (Moller-Trumbore's
 *     and Embree's hole counts on the same rays are reported);
 *   - axis-aligned rays with +0 and -0 direction components through edges and vertices,
 *     origins on box faces; tiny (1e-20) and huge (1e20) direction magnitudes;
 *   - degenerate geometry: zero-area, collinear, needle and sliver triangles, duplicates,
 *     rays in a triangle's plane: no false hits and no NaN in any output;
 *   - segment bounds: hits exactly at tnear (excluded) and tfar (included); secondary rays
 *     from hit points never re-hit their own triangle;
 *   - closest-hit and any-hit agree on hit/miss on closed meshes for every ray;
 *   - ties: of coincident triangles, closest hit reports the smallest index (every kernel,
 *     width, test, thread count), the scalar reference's record byte for byte;
 *   - bad input: NaN/Inf rays cost no box test at all (counters), bad vertices (NaN, Inf,
 *     near FLT_MAX) and indices are dropped and counted while the rest works. */
#include <stdio.h>
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "embree_ref.h"
#include "exact_ref.h"
#include "hardcases.h"
#include "raygen.h"
#include "sampling.h"
#include "tap.h"
#include "testutil.h"

typedef struct kconf {
    rs_kernel kernel;
    unsigned width;
    const char *name;
    size_t single_below; /* wide kernel: 1 stream phase only, SIZE_MAX single rays only */
} kconf;

static const kconf kconfs[] = {
    { RS_KERNEL_SCALAR, 8, "scalar", 0 },     { RS_KERNEL_STREAM, 4, "stream W=4", 0 },
    { RS_KERNEL_STREAM, 8, "stream W=8", 0 }, { RS_KERNEL_STREAM, 16, "stream W=16", 0 },
    { RS_KERNEL_PACKET, 4, "packet W=4", 0 }, { RS_KERNEL_PACKET, 8, "packet W=8", 0 },
    { RS_KERNEL_PACKET, 16, "packet W=16", 0 },
    { RS_KERNEL_WIDE, 4, "wide-stream W=4", 1 }, { RS_KERNEL_WIDE, 8, "wide-stream W=8", 1 },
    { RS_KERNEL_WIDE, 16, "wide-stream W=16", 1 },
    { RS_KERNEL_WIDE, 4, "wide-single W=4", SIZE_MAX }, { RS_KERNEL_WIDE, 8, "wide-single W=8", SIZE_MAX },
    { RS_KERNEL_WIDE, 16, "wide-single W=16", SIZE_MAX },
    { RS_KERNEL_WIDE_PACKET, 4, "wide-packet W=4", 0 }, { RS_KERNEL_WIDE_PACKET, 8, "wide-packet W=8", 0 },
    { RS_KERNEL_WIDE_PACKET, 16, "wide-packet W=16", 0 },
};
#define NKCONF ((int)(sizeof kconfs / sizeof *kconfs))

static rs_scene *build(const scene_data *sd)
{
    rs_mesh m = scene_data_mesh(sd);
    rs_scene *s = NULL;
    rs_scene_create(&m, NULL, &s);
    return s;
}

static size_t trace_misses(const rs_scene *s, const ray_buffer *rb, const kconf *k, rs_isect isect, int any, rs_hit *h)
{
    rs_rays r = ray_buffer_view(rb);
    rs_options o;
    rs_options_default(&o);
    o.kernel = k->kernel;
    o.width = k->width;
    o.single_below = k->single_below;
    o.isect = isect;
    o.threads = 2;
    o.stream_size = 4096;
    if (any) rs_trace_any(s, &r, rb->count, h, &o);
    else rs_trace_closest(s, &r, rb->count, h, &o);
    size_t m = 0;
    for (size_t i = 0; i < rb->count; i++) m += h[i].prim == RS_INVALID;
    return m;
}

/* Every kernel: zero holes with the watertight test; any-hit agrees; MT/Embree reported. */
static void holes(const char *what, const scene_data *sd, const ray_buffer *rb)
{
    rs_scene *s = build(sd);
    rs_hit *h = malloc(rb->count * sizeof *h);
    size_t total = 0, anyd = 0;
    for (int k = 0; k < NKCONF; k++) {
        size_t m = trace_misses(s, rb, &kconfs[k], RS_ISECT_WATERTIGHT, 0, h);
        total += m;
        if (m) diag("%s: %s watertight: %zu holes", what, kconfs[k].name, m);
        anyd += trace_misses(s, rb, &kconfs[k], RS_ISECT_WATERTIGHT, 1, h) != m;
    }
    ok(total == 0, "%s: watertight test, every kernel and width: 0 holes in %zu rays", what, rb->count);
    ok(anyd == 0, "%s: any-hit misses exactly as often as closest-hit (every kernel)", what);
    size_t mt = trace_misses(s, rb, &kconfs[3], RS_ISECT_MOLLER_TRUMBORE, 0, h);
    char err[256];
    rs_mesh me = scene_data_mesh(sd);
    size_t emb[2] = { 0, 0 };
    for (int robust = 0; robust < 2; robust++) {
        embree_ref *e = embree_ref_create(&me, robust, 0, 2, err, sizeof err);
        rs_rays r = ray_buffer_view(rb);
        embree_ref_trace(e, &r, rb->count, h, 0, EMBREE_1, 2);
        for (size_t i = 0; i < rb->count; i++) emb[robust] += h[i].prim == RS_INVALID;
        embree_ref_destroy(e);
    }
    diag("%s: holes on the same rays: Moller-Trumbore %zu, Embree default %zu, Embree robust %zu", what, mt, emb[0], emb[1]);
    free(h);
    rs_scene_destroy(s);
}

static void watertight(int fast)
{
    const double offs[4] = { 0, 1e4, 1e5, 1e6 };
    size_t n = fast ? 4000 : 40000;
    for (int oi = 0; oi < 4; oi++) {
        double c[3] = { offs[oi], -0.5 * offs[oi], 0.25 * offs[oi] }, radius = fmax(1.0, 1e-4 * offs[oi]);
        scene_data sd;
        hard_sphere(fast ? 48 : 160, c, radius, &sd);
        solid_desc sol = { 0, { c[0], c[1], c[2] }, { radius, 0, 0 } };
        ray_buffer rb;
        char what[128];
        hard_aim_rays(&sd, c, solid_inside, &sol, n, 17 + (uint64_t)oi, &rb);
        snprintf(what, sizeof what, "sphere at %g, rays through its vertices and edge points", offs[oi]);
        holes(what, &sd, &rb);
        ray_buffer_free(&rb);
        /* random points: origins outside, aimed at the centre region */
        ray_buffer_alloc(&rb, n);
        for (size_t i = 0; i < n; i++) {
            float u[2], w[2];
            hash_uniform2(5, i, 0, 0, u);
            hash_uniform2(5, i, 1, 0, w);
            double z = 1 - 2.0 * u[0], r = sqrt(fmax(0, 1 - z * z)), ph = 6.283185307179586 * u[1];
            float o[3] = { (float)(c[0] + 3 * radius * r * cos(ph)), (float)(c[1] + 3 * radius * r * sin(ph)), (float)(c[2] + 3 * radius * z) };
            float d[3] = { (float)(c[0] + 0.5 * radius * (w[0] - 0.5) - o[0]), (float)(c[1] + 0.5 * radius * (w[1] - 0.5) - o[1]),
                           (float)(c[2] - o[2]) };
            ray_buffer_set(&rb, i, o, d, 0.0f, INFINITY);
        }
        snprintf(what, sizeof what, "sphere at %g, rays at random points", offs[oi]);
        holes(what, &sd, &rb);
        ray_buffer_free(&rb);
        scene_data_free(&sd);

        double go[3] = { offs[oi], -0.5 * offs[oi], 0.25 * offs[oi] };
        hard_grid_cube(16, go, &sd);
        for (int aa = 0; aa < 2; aa++) {
            hard_grid_rays(16, go, n, 29 + (uint64_t)oi, aa, &rb);
            snprintf(what, sizeof what, "grid cube at %g, rays exactly through vertices and edges%s", offs[oi],
                     aa ? ", axis-aligned with +-0 components (origins on box faces)" : "");
            holes(what, &sd, &rb);
            ray_buffer_free(&rb);
        }
        scene_data_free(&sd);
    }
}

static int finite_hit(const rs_hit *h)
{
    return h->prim == RS_INVALID ? (h->t == INFINITY && h->u == 0 && h->v == 0)
                                 : (isfinite(h->t) && isfinite(h->u) && isfinite(h->v));
}

static void degenerate(void)
{
    /* zero-area (point, collinear), needle, sliver, duplicate, and huge-but-valid triangles */
    const float p[] = {
        0, 0, 0, 0, 0, 0, 0, 0, 0,                 /* 0: a point */
        0, 0, 1, 1, 1, 1, 2, 2, 1,                 /* 1: collinear */
        0, 0, 2, 1, 0, 2, 0.5f, 1e-7f, 2,          /* 2: sliver */
        0, 0, 3, 1e-7f, 0, 3, 0, 1, 3,             /* 3: needle */
        -1, -1, 4, 2, -1, 4, -1, 2, 4,             /* 4: normal */
        -1, -1, 4, 2, -1, 4, -1, 2, 4,             /* 5: duplicate of 4 */
        0, 0, 5, NAN, 0, 5, 0, 1, 5,               /* 6: NaN vertex */
        0, 0, 6, INFINITY, 0, 6, 0, 1, 6,          /* 7: Inf vertex */
        0, 0, 7, FLT_MAX, 0, 7, 0, 1, 7,           /* 8: beyond RS_MAX_COORD */
    };
    uint32_t idx[3 * 10];
    for (int i = 0; i < 27; i++) idx[i] = (uint32_t)i;
    idx[27] = 0; idx[28] = 1; idx[29] = 99;       /* 9: out of range */
    rs_mesh m = { p, 27, idx, 10 };
    rs_scene *s = NULL;
    ok(rs_scene_create(&m, NULL, &s) == RS_OK, "degenerate mesh builds");
    rs_scene_info in;
    rs_scene_get_info(s, &in);
    ok(in.degenerate == 2 && in.dropped_nonfinite == 3 && in.dropped_index == 1,
       "2 zero-area kept out, 3 bad-vertex and 1 bad-index triangles dropped (%zu, %zu, %zu)", in.degenerate,
       in.dropped_nonfinite, in.dropped_index);
    /* rays: down through every triangle's region, in planes, grazing */
    enum { N = 4000 };
    ray_buffer rb;
    ray_buffer_alloc(&rb, N);
    for (int i = 0; i < N; i++) {
        float u[2];
        hash_uniform2(3, (uint64_t)i, 0, 0, u);
        float o[3] = { -0.5f + 2.5f * u[0], -0.5f + 2.5f * u[1], 10 }, d[3] = { 0, 0, -1 };
        if (i % 4 == 1) { o[2] = 2; d[0] = 1; d[1] = 0.3f; d[2] = 0; o[0] = -1; }      /* in the sliver's plane */
        if (i % 4 == 2) { o[2] = 1; d[0] = 1; d[1] = 1; d[2] = 0; o[0] = -1; o[1] = -1; } /* along the collinear one */
        if (i % 4 == 3) { o[2] = 4; d[0] = u[0] - 0.5f; d[1] = 1; d[2] = 0; }          /* in the plane of 4 and 5 */
        ray_buffer_set(&rb, (size_t)i, o, d, 0.0f, INFINITY);
    }
    rs_mesh mm = m;
    exact_ref *ref = exact_ref_create(&mm);
    exact_result *er = malloc(N * sizeof *er);
    rs_rays rr = ray_buffer_view(&rb);
    exact_ref_classify(ref, &rr, N, er);
    rs_hit h[N];
    for (int k = 0; k < NKCONF; k++)
        for (int isect = 0; isect < 2; isect++) {
            rs_options o;
            rs_options_default(&o);
            o.kernel = kconfs[k].kernel;
            o.width = kconfs[k].width;
            o.single_below = kconfs[k].single_below;
            o.isect = (rs_isect)isect;
            rs_trace_closest(s, &rr, N, h, &o);
            size_t bad = 0, nonfinite = 0, dead = 0, inplane = 0;
            for (int i = 0; i < N; i++) {
                nonfinite += !finite_hit(&h[i]);
                bad += er[i].cls == CLEAR_MISS && h[i].prim != RS_INVALID;
                bad += er[i].cls == CLEAR_HIT && h[i].prim != er[i].prim && !(er[i].prim == 4 && h[i].prim == 5) &&
                       !(er[i].prim == 5 && h[i].prim == 4);
                dead += h[i].prim != RS_INVALID && (h[i].prim == 0 || h[i].prim == 1 || h[i].prim >= 6);
                inplane += i % 4 != 0 && h[i].prim != RS_INVALID;
            }
            ok(bad == 0 && nonfinite == 0 && dead == 0 && inplane == 0,
               "degenerate geometry, %s %s: no false hits, no NaN, dropped and zero-area never hit, rays in planes miss (%zu, %zu, %zu, %zu)",
               kconfs[k].name, isect ? "mt" : "watertight", bad, nonfinite, dead, inplane);
        }
    free(er);
    exact_ref_destroy(ref);
    ray_buffer_free(&rb);
    rs_scene_destroy(s);
}

/* Segment ends: each ray is traced once with [0, inf) to learn the kernel's own t, then
   with tnear = t (miss: tnear < t), tnear = t's predecessor (hit), tfar = t (hit: t <= tfar),
   tfar = t's predecessor (miss); directions of magnitude 1, 1e-20, 1e20 and 2^-99 must give
   t within 2 ulps of 3 / magnitude. */
static void bounds_and_scaling(void)
{
    const float p[9] = { 0, 0, 0, 4, 0, 0, 0, 4, 0 };
    rs_mesh m = { p, 3, NULL, 1 };
    rs_scene *s = NULL;
    rs_scene_create(&m, NULL, &s);
    enum { N = 64 };
    float ox[N], oy[N], oz[N], dx[N], dy[N], dz[N], tn[N], tf[N];
    const float scales[4] = { 1.0f, 1e-20f, 1e20f, 0x1p-99f };
    for (int k = 0; k < NKCONF; k++) {
        rs_options o;
        rs_options_default(&o);
        o.kernel = kconfs[k].kernel;
        o.width = kconfs[k].width;
        o.single_below = kconfs[k].single_below;
        for (int i = 0; i < N; i++) {
            float sc = scales[i % 4];
            ox[i] = 0.5f + 0.01f * (float)(i % 16); oy[i] = 0.7f + 0.03f * (float)(i % 7); oz[i] = 3;
            dx[i] = 0.01f * sc * (float)(i % 3); dy[i] = (i / 4) % 2 ? -0.0f : 0.0f; dz[i] = -sc;
            tn[i] = 0; tf[i] = INFINITY;
        }
        rs_rays r = { ox, oy, oz, dx, dy, dz, tn, tf };
        rs_hit h0[N], h[N];
        rs_trace_closest(s, &r, N, h0, &o);
        int scaled_ok = 1, ends_ok = 1;
        for (int i = 0; i < N; i++) {
            float want = 3.0f / scales[i % 4];
            scaled_ok &= h0[i].prim == 0 && fabsf(h0[i].t - want) <= 2.0f * (nextafterf(want, INFINITY) - want);
        }
        for (int c = 0; c < 4; c++) {
            for (int i = 0; i < N; i++) {
                float t = h0[i].t;
                tn[i] = c == 0 ? t : c == 1 ? nextafterf(t, 0) : 0;
                tf[i] = c == 2 ? t : c == 3 ? nextafterf(t, 0) : INFINITY;
            }
            rs_trace_closest(s, &r, N, h, &o);
            for (int i = 0; i < N; i++) {
                int want_hit = c == 1 || c == 2;
                int good = want_hit ? (h[i].prim == 0 && h[i].t == h0[i].t) : h[i].prim == RS_INVALID;
                if (!good && ends_ok) diag("%s: ray %d case %d: t0 %.9g tnear %.9g tfar %.9g -> prim %u t %.9g", kconfs[k].name, i, c, h0[i].t, tn[i], tf[i], h[i].prim, h[i].t);
                ends_ok &= good;
            }
        }
        ok(scaled_ok, "%s: directions of magnitude 1, 1e-20, 1e20, 2^-99 give t = 3/magnitude (2 ulps)", kconfs[k].name);
        ok(ends_ok, "%s: a hit exactly at tnear is excluded, exactly at tfar included", kconfs[k].name);
    }
    rs_scene_destroy(s);
}

static void secondary(void)
{
    const char *scenes[4] = { "proc:room", "proc:forest:30000", "cornellbox-glossy", "sibenik" };
    for (int si = 0; si < 4; si++) {
        scene_data sd;
        rs_scene *s;
        if (tu_load(scenes[si], &sd, &s) != 0) continue;
        ray_buffer cam, dr;
        raygen_camera(&sd.cam, 128, 128, 2, 9, &cam);
        uint32_t *src;
        raygen_diffuse(s, &sd, &cam, 4, &dr, &src);
        rs_hit *h = malloc((dr.count ? dr.count : 1) * sizeof *h);
        size_t self = 0;
        for (int k = 0; k < NKCONF; k++) {
            rs_rays rr = ray_buffer_view(&dr);
            rs_options o;
            rs_options_default(&o);
            o.kernel = kconfs[k].kernel;
            o.width = kconfs[k].width;
            o.single_below = kconfs[k].single_below;
            rs_trace_closest(s, &rr, dr.count, h, &o);
            for (size_t i = 0; i < dr.count; i++) self += h[i].prim == src[i];
        }
        ok(self == 0, "%s: %zu bounce rays from hit points never re-hit their own triangle (every kernel)", scenes[si], dr.count);
        free(h);
        free(src);
        ray_buffer_free(&cam);
        ray_buffer_free(&dr);
        rs_scene_destroy(s);
        scene_data_free(&sd);
    }
}

/* The tie rule (docs/robustness.md, "Ties"): of triangles hit at the same t, closest hit
   reports the smallest primitive index, whatever the kernel, width, test, stream size or
   thread count. Every site is one triangle stored three times, exactly (the same vertices
   in the same order, so every ray that hits one hits all three at the same t), at indices
   scattered over the mesh so that the copies sit in one leaf or in several and are met in
   any order; rays aim at random points of random sites from random directions. */
static void ties(void)
{
    enum { SITES = 1500, COPIES = 3, TRIS = SITES * COPIES, N = 20000 };
    float *p = malloc(9 * (size_t)TRIS * sizeof *p);
    uint32_t *idx = malloc(3 * (size_t)TRIS * sizeof *idx), *site = malloc(TRIS * sizeof *site);
    uint32_t *first = malloc(SITES * sizeof *first);
    /* a random permutation of the triangle slots: site i's copies are slots perm[3i..3i+2] */
    uint32_t *perm = malloc(TRIS * sizeof *perm);
    for (uint32_t i = 0; i < TRIS; i++) perm[i] = i;
    for (uint32_t i = TRIS - 1; i > 0; i--) {
        float u[2];
        hash_uniform2(11, i, 0, 0, u);
        uint32_t j = (uint32_t)(u[0] * (float)(i + 1));
        if (j > i) j = i;
        uint32_t x = perm[i]; perm[i] = perm[j]; perm[j] = x;
    }
    float (*v)[9] = malloc(SITES * sizeof *v);
    for (uint32_t i = 0; i < SITES; i++) {
        float u[2], c[3];
        hash_uniform2(12, i, 0, 0, u);
        c[0] = 20 * u[0]; c[1] = 20 * u[1];
        hash_uniform2(12, i, 1, 0, u);
        c[2] = 20 * u[0];
        for (int k = 0; k < 9; k++) {
            hash_uniform2(13, i, (uint64_t)k, 0, u);
            v[i][k] = c[k % 3] + u[0] - 0.5f;
        }
        first[i] = UINT32_MAX;
        for (int c3 = 0; c3 < COPIES; c3++) {
            const uint32_t tri = perm[COPIES * i + (uint32_t)c3];
            memcpy(p + 9 * (size_t)tri, v[i], sizeof v[i]);
            site[tri] = i;
            if (tri < first[i]) first[i] = tri;
        }
    }
    for (uint32_t i = 0; i < 3 * TRIS; i++) idx[i] = i;
    rs_mesh m = { p, 3 * TRIS, idx, TRIS };
    rs_scene *s = NULL;
    ok(rs_scene_create(&m, NULL, &s) == RS_OK, "ties: a mesh of %d sites, each stored %d times", SITES, COPIES);
    ray_buffer rb;
    ray_buffer_alloc(&rb, N);
    for (int i = 0; i < N; i++) {
        float u[2], w[2], d[3];
        hash_uniform2(14, (uint64_t)i, 0, 0, u);
        const float *t = v[(uint32_t)(u[0] * SITES) % SITES];
        hash_uniform2(14, (uint64_t)i, 1, 0, w);
        if (w[0] + w[1] > 1) { w[0] = 1 - w[0]; w[1] = 1 - w[1]; }
        float q[3];
        for (int a = 0; a < 3; a++) q[a] = t[a] + w[0] * (t[3 + a] - t[a]) + w[1] * (t[6 + a] - t[a]);
        hash_uniform2(15, (uint64_t)i, 0, 0, u);
        d[2] = 1 - 2 * u[0]; /* uniform on the sphere */
        const float rr0 = sqrtf(fmaxf(0.0f, 1 - d[2] * d[2])), phi = 6.2831853f * u[1];
        d[0] = rr0 * cosf(phi); d[1] = rr0 * sinf(phi);
        const float o[3] = { q[0] - 40 * d[0], q[1] - 40 * d[1], q[2] - 40 * d[2] };
        ray_buffer_set(&rb, (size_t)i, o, d, 0.0f, INFINITY);
    }
    rs_rays rr = ray_buffer_view(&rb);
    rs_hit *h = malloc(N * sizeof *h), *ref = malloc(N * sizeof *ref);
    for (int isect = 0; isect < 2; isect++) {
        rs_options o;
        rs_options_default(&o);
        o.kernel = RS_KERNEL_SCALAR;
        o.isect = (rs_isect)isect;
        rs_trace_closest(s, &rr, N, ref, &o);
        size_t hits = 0;
        for (int i = 0; i < N; i++) hits += ref[i].prim != RS_INVALID;
        for (int k = 0; k < NKCONF; k++)
            for (int cfg = 0; cfg < 3; cfg++) {
                rs_options_default(&o);
                o.kernel = kconfs[k].kernel;
                o.width = kconfs[k].width;
                o.single_below = kconfs[k].single_below;
                o.isect = (rs_isect)isect;
                o.threads = cfg == 0 ? 1 : 2;
                o.stream_size = cfg == 2 ? 1000 : 0;
                rs_trace_closest(s, &rr, N, h, &o);
                size_t wrong = 0, other = 0;
                for (int i = 0; i < N; i++) {
                    if (h[i].prim == RS_INVALID) { other += ref[i].prim != RS_INVALID; continue; }
                    wrong += h[i].prim != first[site[h[i].prim]];
                    other += memcmp(&h[i], &ref[i], sizeof h[i]) != 0;
                }
                ok(hits > N / 2 && wrong == 0 && other == 0,
                   "ties, %s %s, %d thread(s)%s: the smallest of the copies hit (%zu rays not), records as the scalar "
                   "reference's, byte for byte (%zu not; %zu of %d rays hit)",
                   kconfs[k].name, isect ? "mt" : "watertight", o.threads, cfg == 2 ? ", streams of 1,000" : "", wrong,
                   other, hits, N);
            }
    }
    free(h); free(ref);
    ray_buffer_free(&rb);
    rs_scene_destroy(s);
    free(v); free(perm); free(first); free(site); free(idx); free(p);
}

static void invalid_cost(void)
{
    scene_data sd;
    rs_scene *s;
    if (tu_load("proc:forest:30000", &sd, &s) != 0) return;
    enum { N = 20000 };
    ray_buffer rb;
    ray_buffer_alloc(&rb, N);
    for (int i = 0; i < N; i++) {
        float o[3] = { 0, 1, 0 }, d[3] = { 1, 0, 0 }, tn = 0, tf = INFINITY;
        switch (i % 6) {
        case 0: o[i % 3] = NAN; break;
        case 1: d[i % 3] = INFINITY; break;
        case 2: d[0] = d[1] = d[2] = 0; break;
        case 3: tn = NAN; break;
        case 4: tf = NAN; break;
        default: o[1] = -INFINITY; break;
        }
        ray_buffer_set(&rb, (size_t)i, o, d, tn, tf);
    }
    rs_rays rr = ray_buffer_view(&rb);
    rs_hit *h = malloc(N * sizeof *h);
    for (int k = 0; k < NKCONF; k++) {
        rs_stats st;
        memset(&st, 0, sizeof st);
        rs_options o;
        rs_options_default(&o);
        o.kernel = kconfs[k].kernel;
        o.width = kconfs[k].width;
        o.single_below = kconfs[k].single_below;
        o.stats = &st;
        rs_trace_closest(s, &rr, N, h, &o);
        size_t good = 0;
        for (int i = 0; i < N; i++) good += h[i].prim == RS_INVALID && h[i].t == INFINITY;
        ok(good == N && st.box_active == 0 && st.tri_active == 0,
           "%s: %d invalid rays: all misses, no box or triangle test spent on them (%llu, %llu)", kconfs[k].name, N,
           (unsigned long long)st.box_active, (unsigned long long)st.tri_active);
    }
    free(h);
    ray_buffer_free(&rb);
    rs_scene_destroy(s);
    scene_data_free(&sd);
}

int main(void)
{
    int fast = tu_fast();
    watertight(fast);
    degenerate();
    bounds_and_scaling();
    secondary();
    ties();
    invalid_cost();
    return tap_done();
}
