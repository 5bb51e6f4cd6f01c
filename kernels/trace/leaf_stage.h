/* The leaf stage of the stream kernels: a substream against a leaf's triangles, W rays at a
 * time, or, where few rays meet small leaves, as ray/triangle pairs filling the lanes. */
#ifndef RS_TRACE_LEAF_STAGE_H
#define RS_TRACE_LEAF_STAGE_H

#include "workspace.h"

/* 1 when intersect_leaf tests n < RS_W rays (a small substream, or the last group of a
   larger one) against a leaf of count triangles as ray/triangle pairs in one operation
   (intersect_leaf_pairs). */
static inline int leaf_pairs(size_t n, uint32_t count, int mt)
{
    return !mt && count > 1 && n * count <= RS_W;
}

/* One operation of m <= RS_W ray/triangle pairs, lane l: ray idx[l] against the
   leaf-ordered triangle tri[l], triangle lc[l] & 255 of a leaf of lc[l] >> 8 (lanes past m repeat a valid pair and are ignored). The
   pairs are resolved in lane order against each ray's tfar so far, so that a ray with
   several pairs gets the record the one-triangle-at-a-time loop gives when its pairs are
   in that loop's order: the test's t, u, v do not depend on tfar, and a hit replaces the
   ray's best one only where the tie rule puts it first (ws_offer_hit; any hit keeps the
   first triangle that hits, since it sets tfar to -inf). Triangles from the kernel's prefetches (the
   leaf's structure-of-arrays block with lane permutes instead was slower, and so was
   holding a leaf's floats in registers: docs/performance.md). */
static inline void pairs_op(stream_ws *w, const rs_scene *s, vint idx, vint tri, vint lc, int m, int any,
                            rs_stats *st)
{
    vray r;
    const vfloat tf = gather_leaf_rays(w, idx, 0, &r);
    vfloat p[9];
    /* triangle tri = f + l of a leaf (f, c), lc = l | c << 8: coordinate a at 9f + a c + l
       (scene.h) */
    const vint l = lc & 255, c = lc >> 8;
    const vint base = tri * 9 - l * 8;
    for (int a = 0; a < 9; a++) p[a] = vgather(s->tri, base + c * a);
    vfloat t = vsplat(0.0f), u = t, v = t;
    unsigned bits = vmovemask(tri_watertight_v(&r, tf, p, &t, &u, &v)) & (unsigned)((1ull << m) - 1u);
    RS_COUNT(st, tri_ops, 1);
    RS_COUNT(st, tri_issued, RS_W);
    RS_COUNT(st, tri_active, m);
    while (bits) {
        const int l = __builtin_ctz(bits);
        bits &= bits - 1;
        const int32_t j = idx[l];
        /* dropped where a nearer triangle of this ray came first (or one at the same t of
           a smaller primitive: the tie rule) */
        ws_offer_hit(w, j, any, t[l], u[l], v[l], (int32_t)s->tri_prim[tri[l]]);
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
    const vint lc = (tri - (int32_t)first) | (int32_t)(count << 8);
    pairs_op(w, s, vpermutei(vloadi(in), which), tri, lc, np, any, st);
}

/* Most ray/triangle pairs one batch of consecutive leaf visits gathers (intersect_pairs). */
#define RS_PAIR_BATCH (4 * RS_W)

/* The watertight test of np ray/triangle pairs (ray pe[k], leaf-ordered triangle pt[k],
   its place in its leaf and the leaf's count pl[k] = l | count << 8), RS_W per operation,
   where pe, pt and pl have RS_W entries of room past np: the pairs of
   several small leaf visits, listed visit by visit, each visit's rays in order with each
   ray's triangles in leaf order, so that every ray meets its triangles in the order the
   visits one by one would test them. An operation tests its pairs against the tfar the
   operations before it left (pairs_op), so every record is the same as there. */
static inline void intersect_pairs(stream_ws *w, const rs_scene *s, const int32_t *pe,
                                   const int32_t *pt, const int32_t *pl, size_t np, int any, rs_stats *st)
{
    const vint iota = viota();
    for (size_t c0 = 0; c0 < np; c0 += RS_W) {
        const int m = np - c0 < (size_t)RS_W ? (int)(np - c0) : RS_W;
        const vmask used = iota < m;
        pairs_op(w, s, vseli(used, vloadi(pe + c0), vspliti(pe[c0])),
                 vseli(used, vloadi(pt + c0), vspliti(pt[c0])), vseli(used, vloadi(pl + c0), vspliti(pl[c0])),
                 m, any, st);
    }
}

/* Appends the pairs of n rays in[0..n) with the count triangles from first to pe, pt, pl
   (ray-major, triangles in leaf order); returns the new number of pairs. */
static inline size_t append_pairs(int32_t *pe, int32_t *pt, int32_t *pl, size_t np, const int32_t *in,
                                  size_t n, uint32_t first, uint32_t count)
{
    for (size_t i = 0; i < n; i++)
        for (uint32_t k = 0; k < count; k++) {
            pe[np] = in[i];
            pt[np] = (int32_t)(first + k);
            pl[np] = (int32_t)(k | count << 8);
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
            ws_offer_hit(w, idx[l], any, best.t[l], best.u[l], best.v[l], best.prim[l]);
        }
    }
}

#endif /* RS_TRACE_LEAF_STAGE_H */
