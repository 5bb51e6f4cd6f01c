/* A leaf against a packet's rays as (ray, triangle) pairs (wide_packet.c's frustum path):
 * where a leaf meets a few rays of each group, testing it group by group leaves most
 * lanes idle (the dragon's primary rays: 29 % of the lanes active); listing the pairs of
 * every ray that meets it with each of its triangles and testing W pairs per operation
 * fills them, as the stream kernels' leaf stage does (leaf_stage.h). The rays stay in
 * the packet's registers: a pair's ray fields are lane permutes of its group's vectors,
 * a triangle's coordinates a lane permute of the leaf's structure-of-arrays row
 * (scene.h). Included per width, after frustum.h. */
#ifndef RS_TRACE_PACKET_PAIRS_H
#define RS_TRACE_PACKET_PAIRS_H

#include <stddef.h>

#include "frustum.h"
#include "leaf.h"

/* Most pairs one leaf visit lists for the pairs path (packet_pairs_pay). */
#define RS_PACKET_PAIRS_MAX (4 * RS_W)

/* 1 when testing the leaf's count triangles against n <= W rays of the packet as pairs
   (ceil(n count / W) operations) takes fewer operations than testing it group by group
   (count per group with a ray in it, `groups`), and the pairs fit the list. Only leaves
   of at most W triangles: packet_leaf_pairs picks a triangle's coordinates as a lane of
   one W-wide load of each row (a leaf of 17-64 triangles, possible with a larger
   rs_build_options.max_leaf_size, once read triangle k mod W there: wrong records). */
static inline int packet_pairs_pay(int n, uint32_t count, int groups)
{
    const unsigned np = (unsigned)n * count;
    return n <= RS_W && count <= RS_W && np <= RS_PACKET_PAIRS_MAX &&
           (np + RS_W - 1) / RS_W < (unsigned)groups * count;
}

/* 1 when the rays in bits[g] of every group (some) share their watertight axes, which
   perm[] then holds (kx, ky, kz). */
static inline int packet_axes(const vray *r, const unsigned *bits, int perm[3])
{
    int have = 0;
    for (int g = 0; g < FP_GROUPS; g++) {
        if (!bits[g]) continue;
        if (!have) {
            if (!group_axes(&r[g], bits[g], perm)) return 0;
            have = 1;
            continue;
        }
        if ((vmovemask((r[g].kx == perm[0]) & (r[g].ky == perm[1]) & (r[g].kz == perm[2])) & bits[g]) != bits[g])
            return 0;
    }
    return have;
}

/* The origin's coordinate a of r (0..2). */
static inline const vfloat *origin_axis(const vray *r, int a)
{
    return a == 0 ? &r->ox : a == 1 ? &r->oy : &r->oz;
}

/* Lane l: a field of the packet's ray j[l] (group j / W, lane j % W); first: group 0's
   vector of it (a field of r[0], or tf[0]), stride: the bytes from one group's vector to
   the next's. */
static inline vfloat packet_pick(const void *first, size_t stride, vint j)
{
    const vint lane = j & (RS_W - 1);
    vfloat x = vpermute(*(const vfloat *)first, lane);
    const vint grp = j >> __builtin_ctz(RS_W);
    for (int g = 1; g < FP_GROUPS; g++) /* FP_GROUPS is an enum: no loop at W = 16 */
        x = vsel(grp == g, vpermute(*(const vfloat *)((const char *)first + (size_t)g * stride), lane), x);
    return x;
}

/* The watertight test of the leaf's triangles [first, first + count) against the rays in
   bits[g] of the packet's groups r[0..FP_GROUPS), at most W of them, whose axes perm[]
   they share (packet_axes), as pairs: each ray with each triangle, ray by ray in packet
   order and each ray's triangles in leaf order, W pairs per operation. An operation
   tests its pairs against the tfar the operations before it left, and resolves its hits
   in lane order against each ray's tfar so far by the tie rule (triangle_test.h; the
   test's t, u, v do not depend on tfar): so every ray gets the record the
   triangle-by-triangle loop gives it (leaf_intersect_perm; any hit keeps the first, as
   its tfar becomes -inf). tf[g], best[g] as there. */
static void packet_leaf_pairs(const rs_scene *s, uint32_t first, uint32_t count, const vray *r, const unsigned *bits,
                              const int perm[3], int any, rs_stats *st, vfloat *tf, leaf_best *best)
{
    /* the rays, n <= W of them (packet_pairs_pay): their packet indices in packet order */
    int32_t list[FP_GROUPS * RS_W + RS_W];
    vstorei(list, vspliti(0)); /* lanes past n: defined, never picked */
    unsigned n = 0;
    for (int g = 0; g < FP_GROUPS; g++)
        if (bits[g]) n += vcompress(list + n, viota() + g * RS_W, bits[g]);
    const vint rays = vloadi(list);
    const size_t stride = sizeof(vray);
    const vfloat *const o[3] = { origin_axis(&r[0], perm[0]), origin_axis(&r[0], perm[1]), origin_axis(&r[0], perm[2]) };
    const float *row[9]; /* the leaf's rows in the order the shared axes permute them */
    const float *leaf = s->tri + 9 * (size_t)first;
    for (int v = 0; v < 3; v++)
        for (int a = 0; a < 3; a++) row[3 * v + a] = leaf + (size_t)(3 * v + perm[a]) * count;
    const int np = (int)(n * count);
    const float inv_count = 1.0f / (float)count;
    for (int c0 = 0; c0 < np; c0 += RS_W) {
        const int m = np - c0 < RS_W ? np - c0 : RS_W;
        /* pair L = c0 + lane: ray L / count, triangle L % count (the quotient of small
           integers in float: (L + 1/2) / count is at least 1/(2 count) from an integer, far
           beyond the rounding); idle lanes repeat pair c0 and are ignored */
        const vint L = vseli(viota() < m, viota() + c0, vspliti(c0));
        const vint which = __builtin_convertvector((__builtin_convertvector(L, vfloat) + 0.5f) * inv_count, vint);
        const vint k = L - which * (int32_t)count, j = vpermutei(rays, which);
        vray q; /* the pairs' rays with their shared axes as the identity, origin permuted */
        q.ox = packet_pick(o[0], stride, j);
        q.oy = packet_pick(o[1], stride, j);
        q.oz = packet_pick(o[2], stride, j);
        q.sx = packet_pick(&r[0].sx, stride, j);
        q.sy = packet_pick(&r[0].sy, stride, j);
        q.sz = packet_pick(&r[0].sz, stride, j);
        q.tnear = packet_pick(&r[0].tnear, stride, j);
        q.kx = vspliti(0); q.ky = vspliti(1); q.kz = vspliti(2);
        const vfloat tfar = packet_pick(&tf[0], sizeof(vfloat), j);
        /* coordinate a of the leaf's triangle k: lane k of its row (the block is padded
           past its end: scene.h) */
        vfloat p[9];
        for (int a = 0; a < 9; a++) p[a] = vpermute(vload(row[a]), k);
        vfloat t = vsplat(0.0f), u = t, vv = t;
        unsigned hit = vmovemask(tri_watertight_id_v(&q, tfar, p, &t, &u, &vv)) & ((1u << m) - 1u);
        RS_COUNT(st, tri_ops, 1);
        RS_COUNT(st, tri_issued, RS_W);
        RS_COUNT(st, tri_active, m);
        for (; hit; hit &= hit - 1) {
            const int l = __builtin_ctz(hit);
            const unsigned g = (unsigned)VLANE(j, l) / RS_W, i = (unsigned)VLANE(j, l) % RS_W;
            const int32_t prim = (int32_t)s->tri_prim[first + (uint32_t)VLANE(k, l)];
            /* dropped where a nearer triangle of this ray came first (or one at the same t
               of a smaller primitive: the tie rule, triangle_test.h) */
            if (!closer_hit1(VLANE(t, l), prim, VLANE(tf[g], i), VLANE(best[g].prim, i))) continue;
            VLANE(best[g].t, i) = VLANE(t, l);
            VLANE(best[g].u, i) = VLANE(u, l);
            VLANE(best[g].v, i) = VLANE(vv, l);
            VLANE(best[g].prim, i) = prim;
            VLANE(tf[g], i) = any ? -__builtin_inff() : VLANE(t, l);
        }
    }
}

#endif /* RS_TRACE_PACKET_PAIRS_H */
