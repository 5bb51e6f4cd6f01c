/* All hits along a ray, crossings counted exactly once, points inside (rs_trace_all,
 * rs_count_crossings, rs_points_inside):
 *   - every hit against a brute-force double-precision loop on small meshes: each clear hit
 *     listed with t within 1e-5 relative, no clear miss listed, sorted by t, counted once;
 *     a cut list is the nearest max_hits of the full one with the full count;
 *   - the first hit is rs_trace_closest's (same t; same prim unless tied);
 *   - exactly once: rays aimed exactly at shared vertices and edges of closed meshes (a
 *     bipyramid whose apexes 64 triangles share, a UV sphere (K = 48), an integer-grid cube, near
 *     the origin and translated to 1e4 and 1e6), from outside, cross the surface an even
 *     number of times, twice for a convex mesh (with the plain watertight test some count
 *     a crossing twice, shown as a diagnostic); from inside, once;
 *   - points inside: random points and points whose +x ray runs exactly through grid
 *     vertices and along grid edges agree with the exact inside test of the convex solid;
 *   - the walks over the wide tree at W = 4, 8, 16, by stream filtering (the wide kernel,
 *     the default) and one ray at a time (wide-packet), give the records of the walk over
 *     the binary tree (the other kernels), bit for bit, with each test, on the random and
 *     on the adversarial rays;
 *   - rs_trace_all_list and its arrays form give rs_trace_all's records, packed;
 *   - bad arguments are refused. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hardcases.h"
#include "raygen.h"
#include "tap.h"
#include "testutil.h"

static rs_scene *make_scene(const scene_data *sd)
{
    rs_mesh m = scene_data_mesh(sd);
    rs_scene *s = NULL;
    return rs_scene_create(&m, NULL, &s) == RS_OK ? s : NULL;
}

/* Double-precision Moller-Trumbore of ray (o, d) against triangle k of sd: 1 clear hit,
   -1 clear miss, 0 too close to call (barycentrics or t within eps of a boundary). */
static int brute(const scene_data *sd, size_t k, const double o[3], const double d[3], double tnear, double tfar,
                 double *t_out)
{
    const double eps = 1e-6;
    double v[3][3];
    for (int j = 0; j < 3; j++) {
        size_t vi = sd->indices ? sd->indices[3 * k + (size_t)j] : 3 * k + (size_t)j;
        for (int a = 0; a < 3; a++) v[j][a] = sd->positions[3 * vi + (size_t)a];
    }
    double e1[3], e2[3], p[3], q[3], s[3];
    for (int a = 0; a < 3; a++) { e1[a] = v[1][a] - v[0][a]; e2[a] = v[2][a] - v[0][a]; s[a] = o[a] - v[0][a]; }
    p[0] = d[1] * e2[2] - d[2] * e2[1]; p[1] = d[2] * e2[0] - d[0] * e2[2]; p[2] = d[0] * e2[1] - d[1] * e2[0];
    double det = e1[0] * p[0] + e1[1] * p[1] + e1[2] * p[2];
    double scale = sqrt((e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]) * (e2[0] * e2[0] + e2[1] * e2[1] + e2[2] * e2[2])) *
                   sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (fabs(det) <= 1e-9 * scale) return 0;
    double inv = 1.0 / det;
    double u = (s[0] * p[0] + s[1] * p[1] + s[2] * p[2]) * inv;
    q[0] = s[1] * e1[2] - s[2] * e1[1]; q[1] = s[2] * e1[0] - s[0] * e1[2]; q[2] = s[0] * e1[1] - s[1] * e1[0];
    double w = (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) * inv;
    double t = (e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]) * inv;
    *t_out = t;
    double tm = eps * (fabs(t) + 1.0);
    if (u < -eps || w < -eps || u + w > 1 + eps || t < tnear - tm || t > tfar + tm) return -1;
    if (u > eps && w > eps && u + w < 1 - eps && t > tnear + tm && t < tfar - tm) return 1;
    return 0;
}

/* rs_trace_all over the wide tree at every width = over the binary tree (the scalar
   kernel's), records and counts, for the plain test, the exactly-once rule and
   Moller-Trumbore. */
static void check_walks(const char *name, const rs_scene *s, const rs_rays *r, size_t n)
{
    const size_t cap = 6;
    rs_hit *want = malloc(n * cap * sizeof *want), *got = malloc(n * cap * sizeof *got);
    uint32_t *wc = malloc(n * sizeof *wc), *gc = malloc(n * sizeof *gc);
    int bad = 0, runs = 0;
    for (int test = 0; test < 3; test++) {
        const unsigned flags = test == 1 ? RS_ALL_EXACTLY_ONCE : 0;
        rs_options o;
        rs_options_default(&o);
        o.threads = 2;
        o.isect = test == 2 ? RS_ISECT_MOLLER_TRUMBORE : RS_ISECT_WATERTIGHT;
        o.kernel = RS_KERNEL_SCALAR;
        bad += rs_trace_all(s, r, n, cap, want, wc, flags, &o) != RS_OK;
        /* the stream walk (wide: the scene's streams, and streams of 100 rays), the one-ray
           walk (wide-packet) */
        for (unsigned w = 4; w <= 16; w *= 2)
            for (int walk = 0; walk < 3; walk++) {
                o.kernel = walk == 2 ? RS_KERNEL_WIDE_PACKET : RS_KERNEL_WIDE;
                o.stream_size = walk == 1 ? 100 : 0;
                o.width = w;
                bad += rs_trace_all(s, r, n, cap, got, gc, flags, &o) != RS_OK ||
                       memcmp(want, got, n * cap * sizeof *got) || memcmp(wc, gc, n * sizeof *gc);
                runs++;
            }
        o.stream_size = 0;
    }
    ok(bad == 0, "%s: all hits over the wide tree (W = 4, 8, 16; stream walk with the scene's streams and 100-ray ones, "
       "one-ray walk; plain, exactly once, Moller-Trumbore) = over the binary tree (%d of %d differ)", name, bad, runs);
    free(want); free(got); free(wc); free(gc);
}

/* 1 when rs_hit_list_columns gives list l's records field by field, each with its ray
   (from counts and max_hits), every column asked for at once and each alone (the others
   NULL). */
static int columns_match(const rs_hit_list *l, const uint32_t *counts, size_t n, size_t max_hits, unsigned threads)
{
    const size_t m = l->size ? l->size : 1;
    int64_t *ray = malloc(m * sizeof *ray), *prim = malloc(m * sizeof *prim);
    float *t = malloc(m * sizeof *t), *u = malloc(m * sizeof *u), *v = malloc(m * sizeof *v);
    rs_options o;
    rs_options_default(&o);
    o.threads = threads;
    int good = ray && prim && t && u && v;
    for (int only = -1; good && only < 5; only++) {
        memset(ray, 0xab, m * sizeof *ray); memset(prim, 0xab, m * sizeof *prim);
        memset(t, 0xab, m * sizeof *t); memset(u, 0xab, m * sizeof *u); memset(v, 0xab, m * sizeof *v);
        good &= rs_hit_list_columns(l, counts, n, max_hits, only < 0 || only == 0 ? ray : NULL,
                                    only < 0 || only == 1 ? t : NULL, only < 0 || only == 2 ? u : NULL,
                                    only < 0 || only == 3 ? v : NULL, only < 0 || only == 4 ? prim : NULL, &o) == RS_OK;
        size_t k = 0;
        for (size_t i = 0; good && i < n; i++) {
            const size_t keep = counts[i] < max_hits ? counts[i] : max_hits;
            for (size_t j = 0; good && j < keep; j++, k++) {
                const rs_hit *h = &l->hits[k];
                if (only < 0 || only == 0) good &= ray[k] == (int64_t)i;
                if (only < 0 || only == 1) good &= memcmp(&t[k], &h->t, sizeof(float)) == 0;
                if (only < 0 || only == 2) good &= memcmp(&u[k], &h->u, sizeof(float)) == 0;
                if (only < 0 || only == 3) good &= memcmp(&v[k], &h->v, sizeof(float)) == 0;
                if (only < 0 || only == 4) good &= prim[k] == (int64_t)h->prim;
            }
        }
        good &= k == l->size;
        /* a column not asked for is left as it was */
        if (only == 1 && l->size) good &= ((const unsigned char *)ray)[0] == 0xab && ((const unsigned char *)prim)[0] == 0xab;
    }
    free(ray); free(prim); free(t); free(u); free(v);
    return good;
}

/* 1 when rs_trace_all_parts on the float32 arrays a (the rays of the list's call) gives
   the counts c and, through rs_hit_parts_columns, the columns rs_hit_list_columns gives
   for list l; and when it refuses counts that do not describe the parts (nothing written). */
static int parts_match(const rs_scene *s, const rs_ray_arrays *a, size_t n, size_t max_hits, const uint32_t *c,
                       unsigned flags, const rs_options *o, const rs_hit_list *l)
{
    uint32_t *pc = malloc((n ? n : 1) * sizeof *pc);
    rs_hit_parts *const unset = (rs_hit_parts *)&pc, *p = unset; /* the call must set it */
    int good = pc && rs_trace_all_parts(s, a, NULL, n, max_hits, pc, flags, o, &p) == RS_OK;
    if (p == unset) { good = 0; p = NULL; }
    good = good && p && memcmp(pc, c, n * sizeof *pc) == 0 && rs_hit_parts_size(p) == l->size;
    const size_t m = l->size ? l->size : 1;
    int64_t *ray[2], *prim[2];
    float *t[2], *u[2], *v[2];
    for (int k = 0; k < 2; k++) {
        ray[k] = malloc(m * sizeof(int64_t)); prim[k] = malloc(m * sizeof(int64_t));
        t[k] = malloc(m * sizeof(float)); u[k] = malloc(m * sizeof(float)); v[k] = malloc(m * sizeof(float));
        good &= ray[k] && prim[k] && t[k] && u[k] && v[k];
        if (good) {
            memset(ray[k], k, m * sizeof(int64_t)); memset(prim[k], k, m * sizeof(int64_t));
            memset(t[k], k, m * sizeof(float)); memset(u[k], k, m * sizeof(float)); memset(v[k], k, m * sizeof(float));
        }
    }
    good = good && rs_hit_list_columns(l, c, n, max_hits, ray[0], t[0], u[0], v[0], prim[0], o) == RS_OK &&
           rs_hit_parts_columns(p, pc, ray[1], t[1], u[1], v[1], prim[1], o) == RS_OK &&
           memcmp(ray[0], ray[1], l->size * sizeof(int64_t)) == 0 && memcmp(prim[0], prim[1], l->size * sizeof(int64_t)) == 0 &&
           memcmp(t[0], t[1], l->size * sizeof(float)) == 0 && memcmp(u[0], u[1], l->size * sizeof(float)) == 0 &&
           memcmp(v[0], v[1], l->size * sizeof(float)) == 0;
    /* a ray's count changed so that it keeps one record more: refused, nothing written */
    size_t i = 0;
    while (i < n && pc[i] >= max_hits) i++;
    if (good && i < n && l->size > 0) {
        pc[i] += 1;
        int64_t before = ray[1][0];
        good &= rs_hit_parts_columns(p, pc, ray[1], NULL, NULL, NULL, NULL, o) == RS_ERR_ARGUMENT && ray[1][0] == before;
    }
    rs_hit_parts_free(p);
    for (int k = 0; k < 2; k++) { free(ray[k]); free(prim[k]); free(t[k]); free(u[k]); free(v[k]); }
    free(pc);
    return good;
}

/* rs_trace_all_list (and its arrays form, float64 AoS) = rs_trace_all with room for every
   hit, packed: for the plain test, the exactly-once rule and Moller-Trumbore, the binary,
   stream and one-ray wide walks, 1 and 2 threads, and max_hits 1, 5, 16, 17 and all (with
   a one-ray walk, rays with more hits than the first walk's 16 slots take a second). */
static void check_list(const char *name, const rs_scene *s, const rs_rays *r, size_t n)
{
    uint32_t *want_c = malloc(n * sizeof *want_c), *got_c = malloc(n * sizeof *got_c);
    double *aos = malloc(n * 6 * sizeof *aos);
    for (size_t i = 0; i < n; i++) {
        const double v[6] = { r->org_x[i], r->org_y[i], r->org_z[i], r->dir_x[i], r->dir_y[i], r->dir_z[i] };
        memcpy(aos + 6 * i, v, sizeof v);
    }
    float tn[1] = { r->tnear[0] }, tf[1] = { r->tfar[0] };
    int uniform = 1;
    for (size_t i = 0; i < n; i++) uniform &= r->tnear[i] == tn[0] && r->tfar[i] == tf[0];
    const rs_ray_arrays ra = { RS_REAL_FLOAT64, aos, aos + 3, 6 * sizeof(double), 6 * sizeof(double), NULL, NULL, 0, 0 };
    /* the same rays as float32 arrays with their own segments (rs_trace_all_parts) */
    float *a32 = malloc(n * 6 * sizeof *a32);
    for (size_t i = 0; i < n; i++) {
        const float v[6] = { r->org_x[i], r->org_y[i], r->org_z[i], r->dir_x[i], r->dir_y[i], r->dir_z[i] };
        memcpy(a32 + 6 * i, v, sizeof v);
    }
    const rs_ray_arrays r32 = { RS_REAL_FLOAT32, a32, a32 + 3, 6 * sizeof(float), 6 * sizeof(float), r->tnear, r->tfar,
                                sizeof(float), sizeof(float) };
    int bad = 0, runs = 0, second = 0;
    size_t max_count = 0;
    for (int test = 0; test < 3; test++) {
        const unsigned flags = test == 1 ? RS_ALL_EXACTLY_ONCE : 0;
        /* the binary walk, the stream walk (the scene's streams, 100-ray ones), the one-ray
           wide walk */
        for (int kernel = 0; kernel < 4; kernel++) {
            for (unsigned threads = 1; threads <= 2; threads++) {
                rs_options o;
                rs_options_default(&o);
                o.threads = threads;
                o.isect = test == 2 ? RS_ISECT_MOLLER_TRUMBORE : RS_ISECT_WATERTIGHT;
                o.kernel = kernel == 0 ? RS_KERNEL_STREAM : kernel == 3 ? RS_KERNEL_WIDE_PACKET : RS_KERNEL_WIDE;
                o.stream_size = kernel == 2 ? 100 : 0;
                bad += rs_count_crossings(s, r, n, want_c, flags, &o) != RS_OK;
                size_t cap = 1;
                for (size_t i = 0; i < n; i++) cap = want_c[i] > cap ? want_c[i] : cap;
                max_count = cap > max_count ? cap : max_count;
                for (size_t i = 0; i < n; i++) second += want_c[i] > 16;
                rs_hit *want = malloc(n * cap * sizeof *want);
                bad += rs_trace_all(s, r, n, cap, want, want_c, flags, &o) != RS_OK;
                const size_t mhs[5] = { 1, 5, 16, 17, SIZE_MAX };
                for (int k = 0; k < 5; k++) {
                    for (int form = 0; form < 2; form++) {
                        if (form == 1 && !uniform) continue;
                        rs_hit_list l = { (rs_hit *)1, 7 };
                        memset(got_c, 0xab, n * sizeof *got_c);
                        const rs_status st = form ? rs_trace_all_list_arrays(s, &ra, n, mhs[k], got_c, flags, &o, &l)
                                                  : rs_trace_all_list(s, r, n, mhs[k], got_c, flags, &o, &l);
                        int wrong = st != RS_OK || memcmp(want_c, got_c, n * sizeof *got_c) != 0;
                        size_t at = 0;
                        for (size_t i = 0; !wrong && i < n; i++) {
                            const size_t keep = want_c[i] < mhs[k] ? want_c[i] : mhs[k];
                            wrong |= at + keep > l.size || (keep && memcmp(l.hits + at, want + i * cap, keep * sizeof(rs_hit)));
                            at += keep;
                        }
                        wrong |= at != l.size || (l.size == 0) != (l.hits == NULL);
                        if (!wrong && form == 0) wrong |= !columns_match(&l, got_c, n, mhs[k], threads);
                        if (!wrong && form == 0) wrong |= !parts_match(s, &r32, n, mhs[k], got_c, flags, &o, &l);
                        bad += wrong;
                        runs++;
                        rs_hit_list_free(&l);
                        bad += l.hits != NULL || l.size != 0;
                    }
                }
                free(want);
            }
        }
    }
    ok(bad == 0, "%s: rs_trace_all_list (SoA%s) = rs_trace_all, packed, rs_hit_list_columns its records and rs_trace_all_parts' columns the same (plain, exactly once, MT; binary, stream and one-ray wide walks; "
       "1, 2 threads; max_hits 1, 5, 16, 17, all: %d of %d differ; up to %zu hits a ray, %d rays over 16)",
       name, uniform ? " and float64 AoS" : "", bad, runs, max_count, second);
    free(want_c); free(got_c); free(aos); free(a32);
}

/* A stack of `layers` unit squares (two triangles each) at z = 0, 1, ...: rays along z
   through it have up to `layers` hits, more than the list's first walk holds. */
static void check_list_layers(int layers)
{
    float *pos = malloc((size_t)layers * 12 * sizeof *pos);
    uint32_t *idx = malloc((size_t)layers * 6 * sizeof *idx);
    for (int l = 0; l < layers; l++) {
        const float q[12] = { 0, 0, (float)l, 1, 0, (float)l, 1, 1, (float)l, 0, 1, (float)l };
        memcpy(pos + 12 * l, q, sizeof q);
        const uint32_t b = 4u * (uint32_t)l, t[6] = { b, b + 1, b + 2, b, b + 2, b + 3 };
        memcpy(idx + 6 * l, t, sizeof t);
    }
    rs_mesh m = { pos, (size_t)layers * 4, idx, (size_t)layers * 2 };
    rs_scene *s = NULL;
    if (rs_scene_create(&m, NULL, &s) != RS_OK) { ok(0, "layers: scene"); free(pos); free(idx); return; }
    enum { N = 3000 };
    float *a = malloc(8 * N * sizeof *a);
    uint64_t x = 88172645463325252ull;
    for (size_t i = 0; i < N; i++) {
        float v[8];
        for (int k = 0; k < 6; k++) {
            x ^= x << 13; x ^= x >> 7; x ^= x << 17;
            v[k] = (float)((double)(x >> 11) / 9007199254740992.0);
        }
        /* from below the stack, up through it, slightly tilted; some along an edge */
        v[0] = i % 7 == 0 ? 0.5f : v[0]; v[1] = i % 7 == 0 ? 0.5f : v[1]; v[2] = -1.0f;
        v[3] = (v[3] - 0.5f) * 0.01f; v[4] = (v[4] - 0.5f) * 0.01f; v[5] = 1.0f;
        if (i % 7 == 0) v[3] = v[4] = 0.0f;
        v[6] = 0.0f; v[7] = INFINITY;
        for (int k = 0; k < 8; k++) a[(size_t)k * N + i] = v[k];
    }
    const rs_rays r = { a, a + N, a + 2 * N, a + 3 * N, a + 4 * N, a + 5 * N, a + 6 * N, a + 7 * N };
    char name[64];
    snprintf(name, sizeof name, "stack of %d squares", layers);
    check_list(name, s, &r, N);
    free(a);
    rs_scene_destroy(s);
    free(pos);
    free(idx);
}

static void check_against_brute(const char *spec, size_t nrays)
{
    scene_data sd;
    char err[256];
    if (scene_make_procedural(spec, &sd, err, sizeof err) != 0) { ok(0, "%s: %s", spec, err); return; }
    rs_scene *s = make_scene(&sd);
    ray_buffer rb;
    raygen_random(s, nrays, 11, &rb);
    rs_rays r = ray_buffer_view(&rb);
    const size_t cap = 64;
    rs_hit *h = malloc(rb.count * cap * sizeof *h), *h2 = malloc(rb.count * 2 * sizeof *h2), *hc = malloc(rb.count * sizeof *hc);
    uint32_t *cnt = malloc(rb.count * sizeof *cnt), *cnt2 = malloc(rb.count * sizeof *cnt2), *cnt3 = malloc(rb.count * sizeof *cnt3);
    rs_options o;
    rs_options_default(&o);
    o.threads = 2;
    check_walks(spec, s, &r, rb.count);
    check_list(spec, s, &r, rb.count);
    ok(rs_trace_all(s, &r, rb.count, cap, h, cnt, 0, &o) == RS_OK, "%s: rs_trace_all runs", spec);
    ok(rs_trace_all(s, &r, rb.count, 2, h2, cnt2, 0, &o) == RS_OK && rs_count_crossings(s, &r, rb.count, cnt3, 0, &o) == RS_OK,
       "%s: with 2 slots per ray, and counts only", spec);
    rs_trace_closest(s, &r, rb.count, hc, &o);
    size_t missing = 0, extra = 0, unsorted = 0, badt = 0, cut = 0, first = 0, clear = 0, total = 0, over = 0;
    for (size_t i = 0; i < rb.count; i++) {
        const rs_hit *hi = h + i * cap;
        size_t m = cnt[i] < cap ? cnt[i] : cap;
        if (cnt[i] > cap) over++;
        total += cnt[i];
        for (size_t k = 1; k < m; k++)
            if (hi[k].t < hi[k - 1].t || (hi[k].t == hi[k - 1].t && hi[k].prim <= hi[k - 1].prim)) unsorted++;
        for (size_t k = m; k < cap; k++)
            if (hi[k].prim != RS_INVALID || !isinf(hi[k].t)) unsorted++;
        /* the cut list and the counts */
        if (cnt2[i] != cnt[i] || cnt3[i] != cnt[i]) cut++;
        for (size_t k = 0; k < 2 && k < m; k++)
            if (memcmp(&h2[2 * i + k], &hi[k], sizeof(rs_hit)) != 0) cut++;
        /* first hit = closest hit */
        if (m > 0) {
            if (hc[i].t != hi[0].t || (hc[i].prim != hi[0].prim && !(m > 1 && hi[1].t == hi[0].t))) first++;
        } else if (hc[i].prim != RS_INVALID) {
            first++;
        }
        double org[3] = { r.org_x[i], r.org_y[i], r.org_z[i] }, dir[3] = { r.dir_x[i], r.dir_y[i], r.dir_z[i] };
        for (size_t k = 0; k < sd.triangle_count; k++) {
            double t;
            int c = brute(&sd, k, org, dir, r.tnear[i], r.tfar[i], &t);
            if (c == 0) continue;
            int found = -1;
            for (size_t j = 0; j < m; j++)
                if (hi[j].prim == k) found = (int)j;
            if (c > 0) {
                clear++;
                if (found < 0) { if (cnt[i] <= cap) missing++; }
                else if (fabs(hi[found].t - t) > 1e-5 * (fabs(t) + 1.0)) badt++;
            } else if (found >= 0) {
                extra++;
            }
        }
    }
    ok(missing == 0 && extra == 0, "%s: every clear hit listed, no clear miss (%zu clear hits of %zu rays; %zu missing, %zu extra)",
       spec, clear, rb.count, missing, extra);
    ok(badt == 0, "%s: t within 1e-5 relative of the double-precision t (%zu off)", spec, badt);
    ok(unsorted == 0, "%s: sorted by t then prim, unused slots miss records (%zu wrong)", spec, unsorted);
    ok(cut == 0, "%s: 2 slots keep the nearest 2 with the full count; counts alone the same (%zu wrong)", spec, cut);
    ok(first == 0, "%s: the first hit is rs_trace_closest's (%zu differ; %zu hits in all, %zu rays over %zu)", spec, first,
       total, over, cap);
    free(h); free(h2); free(hc); free(cnt); free(cnt2); free(cnt3);
    ray_buffer_free(&rb);
    rs_scene_destroy(s);
    scene_data_free(&sd);
}

/* Counts of rays from outside through exact vertices/edges of closed convex meshes. */
static void check_once(const char *name, const scene_data *sd, const double center[3], const ray_buffer *rb, int convex)
{
    rs_scene *s = make_scene(sd);
    rs_rays r = ray_buffer_view(rb);
    uint32_t *once = malloc(rb->count * sizeof *once), *plain = malloc(rb->count * sizeof *plain);
    rs_options o;
    rs_options_default(&o);
    o.threads = 2;
    ok(rs_count_crossings(s, &r, rb->count, once, RS_ALL_EXACTLY_ONCE, &o) == RS_OK &&
           rs_count_crossings(s, &r, rb->count, plain, 0, &o) == RS_OK,
       "%s: counts", name);
    size_t not_two = 0, odd = 0, plain_more = 0, plain_odd = 0;
    for (size_t i = 0; i < rb->count; i++) {
        if (once[i] != 2) not_two++;
        if (once[i] & 1) odd++;
        if (plain[i] > 2) plain_more++;
        if (plain[i] & 1) plain_odd++;
    }
    check_walks(name, s, &r, rb->count);
    ok(odd == 0, "%s: exactly once: every one of %zu rays through shared vertices and edges from outside crosses an even number of times (%zu odd)",
       name, rb->count, odd);
    ok(not_two == 0 || !convex, "%s: ... twice, the mesh being convex in float (%zu not)", name, not_two);
    diag("%s: the plain watertight test counts more than 2 on %zu rays, odd on %zu", name, plain_more, plain_odd);
    /* from inside: the same crossing points, origins at the centre */
    ray_buffer in;
    ray_buffer_alloc(&in, rb->count);
    size_t n = 0;
    for (size_t i = 0; i < rb->count; i++) {
        float o3[3] = { (float)center[0], (float)center[1], (float)center[2] }, d[3];
        const float p[3] = { rb->org_x[i] + rb->dir_x[i], rb->org_y[i] + rb->dir_y[i], rb->org_z[i] + rb->dir_z[i] };
        for (int k = 0; k < 3; k++) d[k] = p[k] - o3[k];
        ray_buffer_set(&in, n++, o3, d, 0.0f, INFINITY);
    }
    in.count = n;
    rs_rays ri = ray_buffer_view(&in);
    size_t not_one = 0, even = 0;
    rs_count_crossings(s, &ri, n, once, RS_ALL_EXACTLY_ONCE, &o);
    for (size_t i = 0; i < n; i++) {
        if (once[i] != 1) not_one++;
        if (!(once[i] & 1)) even++;
    }
    ok(even == 0 && (not_one == 0 || !convex), "%s: exactly once from the centre towards the same points: an odd number of times%s (%zu even, %zu not once of %zu)",
       name, convex ? ", once each" : "", even, not_one, n);
    ray_buffer_free(&in);
    free(once);
    free(plain);
    rs_scene_destroy(s);
}

/* Points inside the grid cube [0, n]^3 + offset: random ones, and ones whose +x ray runs
   along grid lines (through vertices) or through edges, against the exact box test. */
static void check_inside_grid(int cells, double off)
{
    scene_data sd;
    const double offset[3] = { off, off, off };
    hard_grid_cube(cells, offset, &sd);
    rs_scene *s = make_scene(&sd);
    const size_t n = 4000;
    float *pts = malloc(3 * n * sizeof(float));
    uint8_t *in = malloc(n);
    int *want = malloc(n * sizeof(int));
    uint64_t seed = 99;
    for (size_t i = 0; i < n; i++) {
        double q[3];
        for (int k = 0; k < 3; k++) {
            seed = seed * 6364136223846793005ull + 1442695040888963407ull;
            int g = (int)((seed >> 33) % (unsigned)(cells + 3)) - 1; /* -1 .. cells + 1 */
            double frac = (double)((seed >> 13) & 0xfffff) / 1048576.0;
            /* x: half-integers (the ray's start); y, z: grid lines (through vertices and
               edges) for most points, anywhere for the rest */
            q[k] = k == 0 ? g + 0.5 : (i % 4 == 0 ? g + frac : (double)g);
        }
        /* a point on a face is on the surface, where the answer is a convention: moved off
           its face plane by half a unit (x is a half-integer, never on one) */
        for (int k = 1; k < 3; k++)
            if (q[k] == 0 || q[k] == cells) {
                int in_others = 1;
                for (int j = 0; j < 3; j++)
                    if (j != k) in_others &= q[j] >= 0 && q[j] <= cells;
                if (in_others) q[k] += 0.5;
            }
        /* the answer for the point as a float (q + off rounded; minus off again exactly),
           and a point the rounding put on a face is drawn again */
        double f[3];
        int on_face = 0, inside = 1;
        for (int k = 0; k < 3; k++) {
            pts[3 * i + (size_t)k] = (float)(q[k] + off);
            f[k] = (double)pts[3 * i + (size_t)k] - off;
            inside &= f[k] > 0 && f[k] < cells;
        }
        for (int k = 0; k < 3; k++) {
            int in_others = 1;
            for (int j = 0; j < 3; j++)
                if (j != k) in_others &= f[j] >= 0 && f[j] <= cells;
            on_face |= (f[k] == 0 || f[k] == cells) && in_others;
        }
        if (on_face) { i--; continue; }
        want[i] = inside;
    }
    rs_options o;
    rs_options_default(&o);
    o.threads = 2;
    ok(rs_points_inside(s, pts, n, in, &o) == RS_OK, "grid cube %d at %g: rs_points_inside runs", cells, off);
    size_t wrong = 0, inside_n = 0;
    for (size_t i = 0; i < n; i++) {
        if (in[i] != want[i]) wrong++;
        inside_n += (size_t)want[i];
    }
    ok(wrong == 0, "grid cube %d at %g: %zu points (%zu inside), +x rays along grid lines and through edges: %zu wrong",
       cells, off, n, inside_n, wrong);
    free(pts);
    free(in);
    free(want);
    rs_scene_destroy(s);
    scene_data_free(&sd);
}

static void check_inside_convex(const char *name, const scene_data *sd)
{
    rs_scene *s = make_scene(sd);
    rs_scene_info info;
    rs_scene_get_info(s, &info);
    const size_t n = tu_fast() ? 400 : 1500;
    float *pts = malloc(3 * n * sizeof(float));
    uint8_t *in = malloc(n);
    uint64_t seed = 5;
    size_t wrong = 0, inside_n = 0, near = 0;
    for (size_t i = 0; i < n; i++) {
        for (int k = 0; k < 3; k++) {
            seed = seed * 6364136223846793005ull + 1442695040888963407ull;
            double u = (double)(seed >> 11) / 9007199254740992.0;
            double lo = info.bounds_min[k], hi = info.bounds_max[k], ext = hi - lo;
            pts[3 * i + (size_t)k] = (float)(lo - 0.1 * ext + 1.2 * ext * u);
        }
        /* half the points: their +x ray aimed exactly through a vertex (same y, z) */
        if (i % 2 == 0 && sd->vertex_count > 0) {
            size_t vi = (size_t)(seed >> 20) % sd->vertex_count;
            pts[3 * i + 1] = sd->positions[3 * vi + 1];
            pts[3 * i + 2] = sd->positions[3 * vi + 2];
        }
    }
    rs_options o;
    rs_options_default(&o);
    o.threads = 2;
    rs_points_inside(s, pts, n, in, &o);
    for (size_t i = 0; i < n; i++) {
        double q[3] = { pts[3 * i], pts[3 * i + 1], pts[3 * i + 2] };
        /* the exact answer where the point is clearly off the surface (both the solid
           and its complement shrunk by a margin) */
        int a = solid_inside_convex(q, sd);
        double qq[3];
        int stable = 1;
        for (int k = 0; k < 3 && stable; k++)
            for (int sgn = -1; sgn <= 1; sgn += 2) {
                memcpy(qq, q, sizeof qq);
                qq[k] += sgn * 1e-4 * (info.bounds_max[k] - info.bounds_min[k]);
                if (solid_inside_convex(qq, sd) != a) stable = 0;
            }
        if (!stable) { near++; continue; }
        inside_n += (size_t)a;
        if (in[i] != a) wrong++;
    }
    ok(wrong == 0, "%s: %zu points (%zu inside, half aimed at vertices along +x; %zu near the surface skipped): %zu wrong",
       name, n - near, inside_n, near, wrong);
    free(pts);
    free(in);
    rs_scene_destroy(s);
}

int main(void)
{
    check_against_brute("soup:3000:3", tu_fast() ? 200 : 600);
    check_against_brute("sphere:24", tu_fast() ? 300 : 1500);
    check_list_layers(40);

    const double offs[3] = { 0.0, 1e4, 1e6 };
    for (int i = 0; i < 3; i++) {
        const double c[3] = { offs[i], offs[i] * 0.5, -offs[i] };
        char name[128];
        scene_data sd;
        ray_buffer rb;
        hard_aim_opts ho = { 0.5, 10.0, 90.0, 4.0, 1 };
        hard_bipyramid(64, c, 1.0, &sd);
        hard_aim_rays_opt(&sd, c, solid_inside_convex, &sd, &ho, tu_fast() ? 1000 : 5000, 7 + (uint64_t)i, &rb);
        snprintf(name, sizeof name, "bipyramid 64 at %g", offs[i]);
        check_once(name, &sd, c, &rb, 1);
        ray_buffer_free(&rb);
        scene_data_free(&sd);
        /* radius 1000 float steps at 1e6 (at radius 1 a float step there is 1/16 of the
           radius: a third of the sphere's triangles collapse to zero area and the aimed
           rays' origins fall inside the float mesh) */
        const double rad = offs[i] > 1e5 ? offs[i] * 1e-3 : 1.0;
        hard_sphere(48, c, rad, &sd);
        const solid_desc ball = { 0, { c[0], c[1], c[2] }, { rad, 0, 0 } };
        hard_aim_rays_opt(&sd, c, solid_inside, &ball, &ho, tu_fast() ? 1000 : 5000, 17 + (uint64_t)i, &rb);
        snprintf(name, sizeof name, "UV sphere 48, radius %g, at %g", rad, offs[i]);
        check_once(name, &sd, c, &rb, 1);
        ray_buffer_free(&rb);
        scene_data_free(&sd);
        /* points: meshes whose float vertices keep them convex at this distance, so that
           the plane-side test is the exact answer */
        hard_bipyramid(64, c, rad, &sd);
        snprintf(name, sizeof name, "bipyramid 64, radius %g, at %g", rad, offs[i]);
        check_inside_convex(name, &sd);
        scene_data_free(&sd);
        hard_sphere(24, c, rad, &sd);
        snprintf(name, sizeof name, "UV sphere 24, radius %g, at %g", rad, offs[i]);
        check_inside_convex(name, &sd);
        scene_data_free(&sd);
    }
    {
        scene_data sd;
        ray_buffer rb;
        const double off[3] = { 0, 0, 0 }, c[3] = { 4, 4, 4 };
        hard_grid_cube(8, off, &sd);
        for (int axis = 0; axis < 2; axis++) {
            hard_grid_rays(8, off, tu_fast() ? 2000 : 20000, 23 + (uint64_t)axis, axis, &rb);
            check_once(axis ? "grid cube 8, axis-aligned rays" : "grid cube 8, oblique rays", &sd, c, &rb, 1);
            ray_buffer_free(&rb);
        }
        scene_data_free(&sd);
    }
    check_inside_grid(8, 0.0);
    check_inside_grid(8, 1e5);

    /* bad arguments */
    scene_data sd;
    char err[256];
    scene_make_procedural("soup:50:1", &sd, err, sizeof err);
    rs_scene *s = make_scene(&sd);
    float z = 0, one = 1, inf = INFINITY;
    rs_rays r = { &z, &z, &z, &one, &z, &z, &z, &inf };
    rs_hit h[4];
    uint32_t c;
    rs_options mt;
    rs_options_default(&mt);
    mt.isect = RS_ISECT_MOLLER_TRUMBORE;
    ok(rs_trace_all(NULL, &r, 1, 4, h, &c, 0, NULL) == RS_ERR_ARGUMENT, "rs_trace_all: NULL scene refused");
    ok(rs_trace_all(s, &r, 1, 4, NULL, &c, 0, NULL) == RS_ERR_ARGUMENT, "rs_trace_all: NULL hits with slots refused");
    ok(rs_trace_all(s, &r, 1, 4, h, NULL, 0, NULL) == RS_ERR_ARGUMENT, "rs_trace_all: NULL counts refused");
    ok(rs_trace_all(s, &r, 1, 4, h, &c, 8, NULL) == RS_ERR_ARGUMENT, "rs_trace_all: unknown flags refused");
    ok(rs_trace_all(s, &r, 1, 4, h, &c, RS_ALL_EXACTLY_ONCE, &mt) == RS_ERR_ARGUMENT, "rs_trace_all: exactly once with Moller-Trumbore refused");
    ok(rs_trace_all(s, &r, 1, 4, h, &c, 0, &mt) == RS_OK, "rs_trace_all: Moller-Trumbore without the rule runs");
    ok(rs_trace_all(s, &r, SIZE_MAX / 2, 4, h, &c, 0, NULL) == RS_ERR_ARGUMENT, "rs_trace_all: n * max_hits overflowing refused");
    ok(rs_trace_all(s, &r, 0, 4, NULL, NULL, 0, NULL) == RS_OK, "rs_trace_all: no rays, nothing needed");
    {
        rs_hit_list l = { h, 3 };
        int refused = rs_trace_all_list(s, &r, 1, 0, &c, 0, NULL, &l) == RS_ERR_ARGUMENT && !l.hits && !l.size;
        l = (rs_hit_list){ h, 3 };
        refused &= rs_trace_all_list(s, &r, 1, 4, NULL, 0, NULL, &l) == RS_ERR_ARGUMENT && !l.hits && !l.size;
        l = (rs_hit_list){ h, 3 };
        refused &= rs_trace_all_list(s, NULL, 1, 4, &c, 0, NULL, &l) == RS_ERR_ARGUMENT && !l.hits && !l.size;
        l = (rs_hit_list){ h, 3 };
        refused &= rs_trace_all_list(s, &r, 1, 4, &c, 8, NULL, &l) == RS_ERR_ARGUMENT && !l.hits && !l.size;
        l = (rs_hit_list){ h, 3 };
        refused &= rs_trace_all_list(s, &r, 1, 4, &c, RS_ALL_EXACTLY_ONCE, &mt, &l) == RS_ERR_ARGUMENT && !l.hits;
        refused &= rs_trace_all_list(s, &r, 1, 4, &c, 0, NULL, NULL) == RS_ERR_ARGUMENT;
        refused &= rs_trace_all_list(NULL, &r, 1, 4, &c, 0, NULL, &l) == RS_ERR_ARGUMENT;
        const rs_ray_arrays bad_type = { (rs_real)5, &z, &one, 0, 0, NULL, NULL, 0, 0 };
        l = (rs_hit_list){ h, 3 };
        refused &= rs_trace_all_list_arrays(s, &bad_type, 1, 4, &c, 0, NULL, &l) == RS_ERR_ARGUMENT && !l.hits;
        ok(refused, "rs_trace_all_list: max_hits 0, NULL counts, rays, scene or out, unknown flags or type, MT with the rule refused; out left empty");
        ok(rs_trace_all_list(s, &r, 0, 4, NULL, 0, NULL, &l) == RS_OK && !l.hits && l.size == 0,
           "rs_trace_all_list: no rays, an empty list");
        {
            /* the parts form: the same refusals, *out NULL after each */
            static const float o3[3] = { 0, 0, 0 }, d3[3] = { 1, 0, 0 };
            const rs_ray_arrays ok_arrays = { RS_REAL_FLOAT32, o3, d3, 0, 0, NULL, NULL, 0, 0 };
            const double inf_shift[3] = { 0.0, INFINITY, 0.0 };
            rs_hit_parts *p = (rs_hit_parts *)&l;
            int pr = rs_trace_all_parts(s, &ok_arrays, NULL, 1, 0, &c, 0, NULL, &p) == RS_ERR_ARGUMENT && !p;
            p = (rs_hit_parts *)&l;
            pr &= rs_trace_all_parts(s, &ok_arrays, NULL, 1, 4, NULL, 0, NULL, &p) == RS_ERR_ARGUMENT && !p;
            p = (rs_hit_parts *)&l;
            pr &= rs_trace_all_parts(s, &bad_type, NULL, 1, 4, &c, 0, NULL, &p) == RS_ERR_ARGUMENT && !p;
            p = (rs_hit_parts *)&l;
            pr &= rs_trace_all_parts(s, &ok_arrays, inf_shift, 1, 4, &c, 0, NULL, &p) == RS_ERR_ARGUMENT && !p;
            p = (rs_hit_parts *)&l;
            pr &= rs_trace_all_parts(NULL, &ok_arrays, NULL, 1, 4, &c, 0, NULL, &p) == RS_ERR_ARGUMENT && !p;
            p = (rs_hit_parts *)&l;
            pr &= rs_trace_all_parts(s, NULL, NULL, 1, 4, &c, 0, NULL, &p) == RS_ERR_ARGUMENT && !p;
            p = (rs_hit_parts *)&l;
            pr &= rs_trace_all_parts(s, &ok_arrays, NULL, 1, 4, &c, 8, NULL, &p) == RS_ERR_ARGUMENT && !p;
            pr &= rs_trace_all_parts(s, &ok_arrays, NULL, 1, 4, &c, 0, NULL, NULL) == RS_ERR_ARGUMENT;
            int64_t rr0 = -7;
            pr &= rs_hit_parts_columns(NULL, &c, &rr0, NULL, NULL, NULL, NULL, NULL) == RS_ERR_ARGUMENT && rr0 == -7;
            pr &= rs_hit_parts_size(NULL) == 0;
            rs_hit_parts_free(NULL);
            ok(pr, "rs_trace_all_parts: max_hits 0, NULL counts, rays, scene or out, unknown flags or type, a shift not finite refused, *out NULL; NULL parts: size 0, columns refused, free nothing");
            p = NULL;
            ok(rs_trace_all_parts(s, &ok_arrays, NULL, 0, 4, NULL, 0, NULL, &p) == RS_OK && p && rs_hit_parts_size(p) == 0 &&
                   rs_hit_parts_columns(p, NULL, NULL, NULL, NULL, NULL, NULL, NULL) == RS_OK,
               "rs_trace_all_parts: no rays, empty parts, their (no) columns written");
            rs_hit_parts_free(p);
        }
        rs_hit_list_free(NULL);
        rs_hit_list_free(&l);
        /* the columns of a list refused when counts do not describe it; nothing written */
        rs_hit one_hit = { 1.0f, 0.25f, 0.5f, 0 };
        const rs_hit_list one_rec = { &one_hit, 1 };
        uint32_t two = 2, zero = 0;
        int64_t rr = -7;
        ok(rs_hit_list_columns(&one_rec, &two, 1, SIZE_MAX, &rr, NULL, NULL, NULL, NULL, NULL) == RS_ERR_ARGUMENT &&
               rs_hit_list_columns(&one_rec, &zero, 1, SIZE_MAX, &rr, NULL, NULL, NULL, NULL, NULL) == RS_ERR_ARGUMENT &&
               rs_hit_list_columns(&one_rec, NULL, 1, SIZE_MAX, &rr, NULL, NULL, NULL, NULL, NULL) == RS_ERR_ARGUMENT &&
               rs_hit_list_columns(NULL, &two, 1, SIZE_MAX, &rr, NULL, NULL, NULL, NULL, NULL) == RS_ERR_ARGUMENT && rr == -7,
           "rs_hit_list_columns: counts that are not the list's (2 or 0 for 1 record, NULL), a NULL list refused, nothing written");
        ok(rs_hit_list_columns(&one_rec, &two, 1, 1, &rr, NULL, NULL, NULL, NULL, NULL) == RS_OK && rr == 0,
           "rs_hit_list_columns: max_hits 1 keeps 1 of a ray's 2 counted hits, the ray's index");
    }
    ok(rs_points_inside(s, NULL, 1, (uint8_t *)&c, NULL) == RS_ERR_ARGUMENT, "rs_points_inside: NULL points refused");
    float nanp[3] = { NAN, 0, 0 };
    uint8_t in = 7;
    ok(rs_points_inside(s, nanp, 1, &in, NULL) == RS_OK && in == 0, "rs_points_inside: a NaN point is outside");
    rs_scene_destroy(s);
    scene_data_free(&sd);
    return tap_done();
}
