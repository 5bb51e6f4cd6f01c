/* What every stream kernel (stream.c: binary tree; wide.c: wide tree) shares: the
 * workspace a stream is set up into, the leaf test of a substream, writing the hits, and
 * the loop over the streams of a call.
 *
 * Memory: one workspace per call (per thread): the rays (a 32-byte record per ray with
 * everything a box test gathers, so a lane's gathers hit one cache line: +20 % at W = 8
 * against pure structure of arrays, measured on conference diffuse rays; a 16-byte record
 * with what the watertight leaf test adds, 1-2 % over three arrays and a fourth), and a pool of
 * substreams (ray indices), allocated once with room for 4 streams and grown
 * geometrically if a deep walk ever needs more (never per node).
 */
#ifndef RS_STREAM_WS_H
#define RS_STREAM_WS_H

#include <stdlib.h>
#include <string.h>

#include "leaf.h"
#include "scene.h"
#include "stats.h"

/* Ray storage of one stream (scaled parametrisation, see ray.h): what the box tests and
 * the leaves always need as one record per ray, the rest as structure of arrays. */
typedef struct stream_ws {
    float *dx, *dy, *dz, *oix, *oiy, *oiz;
    float *tscale, *ht, *hu, *hv;
    int32_t *prim;
    float *rec;    /* per ray, one 32-byte record: ox oy oz tnear ix iy iz tfar (what every
                      box test gathers, in one cache line per ray) */
    float *lrec;   /* per ray, one 16-byte record of what the watertight leaf test adds:
                      sx sy sz and the axes kx | ky << 2 | kz << 4 (an int's bits) */
    float *block;  /* one allocation behind every array above */
    int32_t *pool; /* substreams */
    size_t pool_cap, cap;
    uint32_t *done;  /* any-hit: bit j set once ray j has found its hit (cap bits: 8 KB for
                        65,536 rays, so the test of a substream stays in the L1 cache where
                        its records may not) */
    size_t finished; /* any-hit: rays that have found their hit so far (they stay in the
                        substreams still pending, and a kernel may drop them) */
} stream_ws;

static int ws_init(stream_ws *w, size_t cap)
{
    const size_t stride = cap + RS_W;
    w->cap = cap;
    w->block = malloc((23 * stride + stride / 32 + 1) * sizeof(float));
    w->pool_cap = 4 * stride;
    w->pool = malloc(w->pool_cap * sizeof(int32_t));
    if (!w->block || !w->pool) return -1;
    float **f[10] = { &w->dx, &w->dy, &w->dz, &w->oix, &w->oiy, &w->oiz,
                      &w->tscale, &w->ht, &w->hu, &w->hv };
    for (int k = 0; k < 10; k++) *f[k] = w->block + (size_t)k * stride;
    w->prim = (int32_t *)(w->block + 10 * stride);
    w->rec = w->block + 11 * stride;  /* 8 floats per ray */
    w->lrec = w->block + 19 * stride; /* 4 floats per ray */
    w->done = (uint32_t *)(w->block + 23 * stride);
    return 0;
}

static void ws_free(stream_ws *w)
{
    free(w->block);
    free(w->pool);
}

/* Any hit: ray j has found its hit. */
static inline void ws_finish(stream_ws *w, int32_t j)
{
    w->done[(uint32_t)j >> 5] |= 1u << ((uint32_t)j & 31u);
    w->finished++;
}

/* Makes room for need more pool entries (plus slack) above top. */
static int pool_reserve(stream_ws *w, size_t top, size_t need)
{
    if (top + need + RS_W <= w->pool_cap) return 0;
    size_t c = w->pool_cap;
    while (top + need + RS_W > c) c *= 2;
    int32_t *p = realloc(w->pool, c * sizeof(int32_t));
    if (!p) return -1;
    w->pool = p;
    w->pool_cap = c;
    return 0;
}

/* Asks for the box-test records of rays in[i..min(i + RS_W, n)) ahead of their gathers
   (the substreams are sparse over the stream's records, which fill the L2 cache at the
   default stream size, so the gathers of a group otherwise wait on memory). */
static inline void prefetch_records(const stream_ws *w, const int32_t *in, size_t i, size_t n)
{
    const size_t e = i + RS_W < n ? i + RS_W : n;
    for (; i < e; i++) __builtin_prefetch(w->rec + 8 * (size_t)in[i]);
}

#if RS_W == 16 && defined(__AVX512F__)
/* Within each 128-bit lane j: out[k] = (a, b, c, d)[4j + k], a 4x4 transpose per lane. */
static inline void transpose4_lanes(__m512 a, __m512 b, __m512 c, __m512 d, __m512 out[4])
{
    const __m512 t0 = _mm512_unpacklo_ps(a, b), t1 = _mm512_unpackhi_ps(a, b);
    const __m512 t2 = _mm512_unpacklo_ps(c, d), t3 = _mm512_unpackhi_ps(c, d);
    out[0] = _mm512_shuffle_ps(t0, t2, _MM_SHUFFLE(1, 0, 1, 0));
    out[1] = _mm512_shuffle_ps(t0, t2, _MM_SHUFFLE(3, 2, 3, 2));
    out[2] = _mm512_shuffle_ps(t1, t3, _MM_SHUFFLE(1, 0, 1, 0));
    out[3] = _mm512_shuffle_ps(t1, t3, _MM_SHUFFLE(3, 2, 3, 2));
}
#elif RS_W == 8 && defined(__AVX__)
/* Within each 128-bit half j: out[k] = (a, b, c, d)[4j + k], a 4x4 transpose per half. */
static inline void transpose4_halves(__m256 a, __m256 b, __m256 c, __m256 d, __m256 out[4])
{
    const __m256 t0 = _mm256_unpacklo_ps(a, b), t1 = _mm256_unpackhi_ps(a, b);
    const __m256 t2 = _mm256_unpacklo_ps(c, d), t3 = _mm256_unpackhi_ps(c, d);
    out[0] = _mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(1, 0, 1, 0));
    out[1] = _mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(3, 2, 3, 2));
    out[2] = _mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(1, 0, 1, 0));
    out[3] = _mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(3, 2, 3, 2));
}
#endif

/* Writes W records of four 32-bit fields (fields g[0..4), record l from lane l) to out[0..4W)
   (any 32-bit fields: stored as bits, never read as floats): with
   AVX-512 at W = 16 and AVX at W = 8 transposed in registers and stored a vector at a time,
   otherwise lane by lane. */
static inline void store_quads(float *out, const vfloat g[4])
{
#if RS_W == 16 && defined(__AVX512F__)
    __m512 c[4];
    transpose4_lanes((__m512)g[0], (__m512)g[1], (__m512)g[2], (__m512)g[3], c); /* c[k] lane j: record 4j+k */
    const __m512 p0 = _mm512_shuffle_f32x4(c[0], c[1], _MM_SHUFFLE(1, 0, 1, 0));
    const __m512 p1 = _mm512_shuffle_f32x4(c[2], c[3], _MM_SHUFFLE(1, 0, 1, 0));
    const __m512 q0 = _mm512_shuffle_f32x4(c[0], c[1], _MM_SHUFFLE(3, 2, 3, 2));
    const __m512 q1 = _mm512_shuffle_f32x4(c[2], c[3], _MM_SHUFFLE(3, 2, 3, 2));
    _mm512_storeu_ps(out, _mm512_shuffle_f32x4(p0, p1, _MM_SHUFFLE(2, 0, 2, 0)));      /* records 0-3 */
    _mm512_storeu_ps(out + 16, _mm512_shuffle_f32x4(p0, p1, _MM_SHUFFLE(3, 1, 3, 1))); /* 4-7 */
    _mm512_storeu_ps(out + 32, _mm512_shuffle_f32x4(q0, q1, _MM_SHUFFLE(2, 0, 2, 0))); /* 8-11 */
    _mm512_storeu_ps(out + 48, _mm512_shuffle_f32x4(q0, q1, _MM_SHUFFLE(3, 1, 3, 1))); /* 12-15 */
#elif RS_W == 8 && defined(__AVX__)
    __m256 c[4];
    transpose4_halves((__m256)g[0], (__m256)g[1], (__m256)g[2], (__m256)g[3], c); /* c[k] half j: record 4j+k */
    _mm256_storeu_ps(out, _mm256_permute2f128_ps(c[0], c[1], 0x20));      /* records 0, 1 */
    _mm256_storeu_ps(out + 8, _mm256_permute2f128_ps(c[2], c[3], 0x20));  /* 2, 3 */
    _mm256_storeu_ps(out + 16, _mm256_permute2f128_ps(c[0], c[1], 0x31)); /* 4, 5 */
    _mm256_storeu_ps(out + 24, _mm256_permute2f128_ps(c[2], c[3], 0x31)); /* 6, 7 */
#else
    for (int l = 0; l < RS_W; l++)
        for (int k = 0; k < 4; k++) {
            const float x = g[k][l]; /* any 32-bit field: copied as bits */
            memcpy(out + 4 * l + k, &x, sizeof x);
        }
#endif
}

/* Writes W rays' box-test records (rec: 8 floats per ray, fields f[0..8) lane by lane) and
   leaf records (lrec: 4 floats per ray, fields g[0..4)). With AVX-512 at W = 16 and AVX at
   W = 8 the lanes are transposed in registers and stored a vector at a time (GCC compiled
   the lane-by-lane form into inserts and scalar stores, most of a set-up that took 7-19 % of
   the time on sibenik, the conference and the cornell box: docs/performance.md); otherwise
   lane by lane. */
static inline void store_records(float *rec, const vfloat f[8], float *lrec, const vfloat g[4])
{
#if RS_W == 16 && defined(__AVX512F__)
    __m512 a[4], b[4];
    transpose4_lanes((__m512)f[0], (__m512)f[1], (__m512)f[2], (__m512)f[3], a); /* a[k] lane j: ray 4j+k, fields 0-3 */
    transpose4_lanes((__m512)f[4], (__m512)f[5], (__m512)f[6], (__m512)f[7], b); /* fields 4-7 */
    for (int h = 0; h < 2; h++) { /* rays 8h .. 8h+7: lanes 2h and 2h+1 */
        __m512 m[4];
        for (int k = 0; k < 4; k++)
            m[k] = h ? _mm512_shuffle_f32x4(a[k], b[k], _MM_SHUFFLE(3, 2, 3, 2))
                     : _mm512_shuffle_f32x4(a[k], b[k], _MM_SHUFFLE(1, 0, 1, 0));
        /* m[k] = a[k].lane(2h), a[k].lane(2h+1), b[k].lane(2h), b[k].lane(2h+1) */
        float *o = rec + 64 * h;
        _mm512_storeu_ps(o, _mm512_shuffle_f32x4(m[0], m[1], _MM_SHUFFLE(2, 0, 2, 0)));      /* rays 8h+0, 1 */
        _mm512_storeu_ps(o + 16, _mm512_shuffle_f32x4(m[2], m[3], _MM_SHUFFLE(2, 0, 2, 0))); /* 8h+2, 3 */
        _mm512_storeu_ps(o + 32, _mm512_shuffle_f32x4(m[0], m[1], _MM_SHUFFLE(3, 1, 3, 1))); /* 8h+4, 5 */
        _mm512_storeu_ps(o + 48, _mm512_shuffle_f32x4(m[2], m[3], _MM_SHUFFLE(3, 1, 3, 1))); /* 8h+6, 7 */
    }
#elif RS_W == 8 && defined(__AVX__)
    __m256 a[4], b[4];
    transpose4_halves((__m256)f[0], (__m256)f[1], (__m256)f[2], (__m256)f[3], a); /* a[k] half j: ray 4j+k, fields 0-3 */
    transpose4_halves((__m256)f[4], (__m256)f[5], (__m256)f[6], (__m256)f[7], b); /* fields 4-7 */
    for (int k = 0; k < 4; k++) {
        _mm256_storeu_ps(rec + 8 * k, _mm256_permute2f128_ps(a[k], b[k], 0x20));      /* ray k */
        _mm256_storeu_ps(rec + 8 * (4 + k), _mm256_permute2f128_ps(a[k], b[k], 0x31)); /* ray 4+k */
    }
#else
    for (int l = 0; l < RS_W; l++)
        for (int k = 0; k < 8; k++) rec[8 * l + k] = f[k][l];
#endif
    store_quads(lrec, g);
}

/* Sets up rays [b, b+n) into the workspace; returns the number of valid rays, whose
   indices are written to idx (in order). */
static size_t setup_stream(stream_ws *w, const rs_rays *rays, size_t b, size_t n, int32_t *idx)
{
    size_t k = 0;
    memset(w->done, 0, (n / 32 + 1) * sizeof(uint32_t));
    for (size_t i = 0; i < n; i += RS_W) {
        int m = n - i < (size_t)RS_W ? (int)(n - i) : RS_W;
        vray r;
        vmask ok = ray_load_group(rays, b + i, m, &r);
        vstore(w->dx + i, r.dx); vstore(w->dy + i, r.dy); vstore(w->dz + i, r.dz);
        vstore(w->oix + i, r.oix); vstore(w->oiy + i, r.oiy); vstore(w->oiz + i, r.oiz);
        vint kp = r.kx | (r.ky << 2) | (r.kz << 4);
        vstore(w->tscale + i, r.tscale);
        const vfloat rf[8] = { r.ox, r.oy, r.oz, r.tnear, r.ix, r.iy, r.iz, r.tfar };
        const vfloat lf[4] = { r.sx, r.sy, r.sz, vasfloat(kp) };
        store_records(w->rec + 8 * i, rf, w->lrec + 4 * i, lf);
        vstorei(w->prim + i, vspliti((int32_t)RS_INVALID));
        k += vcompress(idx + k, viota() + (int32_t)i, vmovemask(ok));
    }
    return k;
}

/* The leaf test's data of rays idx (one per lane) into *r: origin and tnear, and the
   shear constants and axes (watertight) or the direction (Moller-Trumbore; mt); returns
   their tfar. Fields the chosen test does not read are zero. */
static inline vfloat gather_leaf_rays(const stream_ws *w, vint idx, int mt, vray *r)
{
    memset(r, 0, sizeof *r);
    const vint i8 = idx << 3;
    r->ox = vgather(w->rec, i8); r->oy = vgather(w->rec + 1, i8); r->oz = vgather(w->rec + 2, i8);
    r->tnear = vgather(w->rec + 3, i8);
    if (mt) {
        r->dx = vgather(w->dx, idx); r->dy = vgather(w->dy, idx); r->dz = vgather(w->dz, idx);
    } else {
        const vint i4 = idx << 2;
        r->sx = vgather(w->lrec, i4); r->sy = vgather(w->lrec + 1, i4); r->sz = vgather(w->lrec + 2, i4);
        const vint kp = vgatheri((const int32_t *)(w->lrec + 3), i4);
        r->kx = kp & 3; r->ky = (kp >> 2) & 3; r->kz = (kp >> 4) & 3;
    }
    return vgather(w->rec + 7, i8);
}

/* Ray j's new closest hit (scaled t, u, v, primitive): its tfar becomes t, or -inf for any
   hit (the ray is then finished). */
static inline void ws_set_hit(stream_ws *w, int32_t j, int any, float t, float u, float v,
                              int32_t prim)
{
    w->rec[8 * (size_t)j + 7] = any ? -__builtin_inff() : t;
    if (any) ws_finish(w, j);
    w->ht[j] = t;
    w->hu[j] = u;
    w->hv[j] = v;
    w->prim[j] = prim;
}

/* 1 when intersect_leaf tests n < RS_W rays (a small substream, or the last group of a
   larger one) against a leaf of count triangles as ray/triangle pairs in one operation
   (intersect_leaf_pairs). */
static inline int leaf_pairs(size_t n, uint32_t count, int mt)
{
    return !mt && count > 1 && n * count <= RS_W;
}

/* One operation of m <= RS_W ray/triangle pairs, lane l: ray idx[l] against the
   leaf-ordered triangle tri[l] (lanes past m repeat a valid pair and are ignored). The
   pairs are resolved in lane order against each ray's tfar so far, so that a ray with
   several pairs gets the record the one-triangle-at-a-time loop gives when its pairs are
   in that loop's order: the test's t, u, v do not depend on tfar, and a hit replaces the
   ray's best one only when its t <= the best t so far (any hit keeps the first triangle
   that hits, since it sets tfar to -inf). Triangles from the kernel's prefetches (the
   leaf's structure-of-arrays block with lane permutes instead was slower, and so was
   holding a leaf's floats in registers: docs/performance.md). */
static inline void pairs_op(stream_ws *w, const rs_scene *s, vint idx, vint tri, int m, int any,
                            rs_stats *st)
{
    vray r;
    const vfloat tf = gather_leaf_rays(w, idx, 0, &r);
    vfloat p[9];
    const vint t9 = tri * 9;
    for (int c = 0; c < 9; c++) p[c] = vgather(s->tri_verts + c, t9);
    vfloat t = vsplat(0.0f), u = t, v = t;
    unsigned bits = vmovemask(tri_watertight_v(&r, tf, p, &t, &u, &v)) & (unsigned)((1ull << m) - 1u);
    (void)st;
    RS_COUNT(st, tri_ops, 1);
    RS_COUNT(st, tri_issued, RS_W);
    RS_COUNT(st, tri_active, m);
    while (bits) {
        const int l = __builtin_ctz(bits);
        bits &= bits - 1;
        const int32_t j = idx[l];
        if (!(t[l] <= w->rec[8 * (size_t)j + 7])) continue; /* a nearer triangle of this ray came first */
        ws_set_hit(w, j, any, t[l], u[l], v[l], (int32_t)s->tri_prim[tri[l]]);
    }
}

/* The watertight test of n rays in[0..n) against a small leaf, n * count <= RS_W, as one
   operation of ray/triangle pairs (lane l: ray in[l / count], triangle first + l % count),
   so that a leaf met by a few rays fills one operation instead of count nearly empty ones;
   a ray's pairs are in triangle order, so every record is the same (pairs_op). */
static void intersect_leaf_pairs(stream_ws *w, const rs_scene *s, uint32_t first, uint32_t count,
                                 const int32_t *in, size_t n, int any, rs_stats *st)
{
    const int np = (int)(n * count);
    const vint iota = viota();
    /* lane l: substream entry l / count, triangle l % count (the quotient of small integers
       in float: (l + 1/2) / count is at least 1/(2 count) from an integer, far beyond the
       rounding); idle lanes repeat pair 0 */
    const vmask used = iota < np;
    vint which = __builtin_convertvector((__builtin_convertvector(iota, vfloat) + 0.5f) *
                                             (1.0f / (float)count), vint);
    which = vseli(used, which, vspliti(0));
    const vint tri = vseli(used, iota - which * (int32_t)count, vspliti(0)) + (int32_t)first;
    /* the pool has RS_W entries of room past every substream; lanes past n are not used */
    pairs_op(w, s, vpermutei(vloadi(in), which), tri, np, any, st);
}

/* Most ray/triangle pairs one batch of consecutive leaf visits gathers (intersect_pairs). */
#define RS_PAIR_BATCH (4 * RS_W)

/* The watertight test of np ray/triangle pairs (ray pe[k], leaf-ordered triangle pt[k]),
   RS_W per operation, where pe and pt have RS_W entries of room past np: the pairs of
   several small leaf visits, listed visit by visit, each visit's rays in order with each
   ray's triangles in leaf order, so that every ray meets its triangles in the order the
   visits one by one would test them. An operation tests its pairs against the tfar the
   operations before it left (pairs_op), so every record is the same as there. */
static inline void intersect_pairs(stream_ws *w, const rs_scene *s, const int32_t *pe,
                                   const int32_t *pt, size_t np, int any, rs_stats *st)
{
    const vint iota = viota();
    for (size_t c0 = 0; c0 < np; c0 += RS_W) {
        const int m = np - c0 < (size_t)RS_W ? (int)(np - c0) : RS_W;
        const vmask used = iota < m;
        pairs_op(w, s, vseli(used, vloadi(pe + c0), vspliti(pe[c0])),
                 vseli(used, vloadi(pt + c0), vspliti(pt[c0])), m, any, st);
    }
}

/* Appends the pairs of n rays in[0..n) with the count triangles from first to pe, pt
   (ray-major, triangles in leaf order); returns the new number of pairs. */
static inline size_t append_pairs(int32_t *pe, int32_t *pt, size_t np, const int32_t *in, size_t n,
                                  uint32_t first, uint32_t count)
{
    for (size_t i = 0; i < n; i++)
        for (uint32_t k = 0; k < count; k++) {
            pe[np] = in[i];
            pt[np] = (int32_t)(first + k);
            np++;
        }
    return np;
}

/* Tests the substream in[0..n), W rays at a time, against the leaf's triangles
   [first, first + count), updating the rays' tfar and hit records (a last group of fewer
   than W rays goes to intersect_leaf_pairs where leaf_pairs says so). */
static void intersect_leaf(stream_ws *w, const rs_scene *s, uint32_t first, uint32_t count,
                           const int32_t *in, size_t n, int mt, int any, rs_stats *st)
{
    const vint iota = viota();
    (void)st;
    for (size_t i = 0; i < n; i += RS_W) {
        int m = n - i < (size_t)RS_W ? (int)(n - i) : RS_W;
        if (m < RS_W && leaf_pairs((size_t)m, count, mt)) {
            intersect_leaf_pairs(w, s, first, count, in + i, (size_t)m, any, st);
            break;
        }
        vmask lanes = iota < m;
        vint idx = vseli(lanes, vloadi(in + i), vspliti(0));
        vray r;
        vfloat tf = gather_leaf_rays(w, idx, mt, &r);
        leaf_best best = { tf, vsplat(0.0f), vsplat(0.0f), vspliti((int32_t)RS_INVALID) };
        vmask hitany = mt ? leaf_intersect(s, first, count, &r, lanes, 1, any, m, st, &tf, &best)
                          : leaf_intersect_shared(s, first, count, &r, lanes, 0, any, m, st, &tf, &best);
        unsigned bits = vmovemask(hitany);
        while (bits) {
            int l = __builtin_ctz(bits);
            bits &= bits - 1;
            ws_set_hit(w, idx[l], any, best.t[l], best.u[l], best.v[l], best.prim[l]);
        }
    }
}

/* Writes the hits of rays [b, b+n) from the workspace. */
static void stream_write_hits(const stream_ws *w, size_t b, size_t n, rs_hit *hits)
{
    size_t i0 = 0;
    if (sizeof(rs_hit) == 16) { /* {t, u, v, prim}: W records of four fields at a time */
        for (; i0 + RS_W <= n; i0 += RS_W) {
            const vint prim = vloadi(w->prim + i0);
            const vmask hit = prim != (int32_t)RS_INVALID;
            const vfloat g[4] = { vsel(hit, vload(w->ht + i0) * vload(w->tscale + i0), vsplat(__builtin_inff())),
                                  vsel(hit, vload(w->hu + i0), vsplat(0.0f)), vsel(hit, vload(w->hv + i0), vsplat(0.0f)),
                                  vasfloat(prim) };
            store_quads((float *)(hits + b + i0), g);
        }
    }
    for (size_t i = i0; i < n; i++) {
        rs_hit *h = &hits[b + i];
        if (w->prim[i] == (int32_t)RS_INVALID) {
            rs_hit_miss(h);
        } else {
            h->t = w->ht[i] * w->tscale[i];
            h->u = w->hu[i];
            h->v = w->hv[i];
            h->prim = (uint32_t)w->prim[i];
        }
    }
}

/* Traces the stream of rays [b, b+n) (set up into w by the callee); 0, or -1 if memory
   ran out. */
typedef int (*stream_trace_fn)(stream_ws *w, const rs_scene *s, const rs_rays *rays, size_t b,
                               size_t n, rs_hit *hits, const rs_trace_cfg *cfg, int any, rs_stats *st);

/* Runs the streams of [begin, end); on allocation failure falls back to the scalar
   reference kernel for the rest (same answers, no crash). */
static void run_streams(const rs_scene *s, const rs_rays *rays, size_t begin, size_t end,
                        rs_hit *hits, const rs_trace_cfg *cfg, int any, rs_stats *st,
                        stream_trace_fn trace_stream)
{
    size_t ss = cfg->stream_size ? cfg->stream_size : 65536;
    if (ss > end - begin) ss = end - begin;
    stream_ws w;
    int ok = ss > 0 && ws_init(&w, ss) == 0;
    size_t b = begin;
    while (ok && b < end) {
        size_t n = end - b < ss ? end - b : ss;
        if (trace_stream(&w, s, rays, b, n, hits, cfg, any, st) != 0) break;
        RS_COUNT(st, rays, n);
        b += n;
    }
    if (ss > 0) ws_free(&w);
    if (b < end) {
        if (any) rs_scalar_any_w1(s, rays, b, end, hits, cfg, NULL);
        else rs_scalar_closest_w1(s, rays, b, end, hits, cfg, NULL);
    }
}

/* The entry points of a stream kernel whose static trace_stream traces one stream. */
#define RS_DEFINE_STREAM_KERNEL(kind)                                                              \
    static void run(const rs_scene *s, const rs_rays *rays, size_t begin, size_t end,              \
                    rs_hit *hits, const rs_trace_cfg *cfg, int any, rs_stats *st)                 \
    {                                                                                            \
        run_streams(s, rays, begin, end, hits, cfg, any, st, trace_stream);                      \
    }                                                                                            \
    RS_DEFINE_ENTRY_POINTS(kind)

#endif /* RS_STREAM_WS_H */
