/* Packet traversal of the wide tree (bvh/wide.h), the arrangement of Embree's coherent
 * packet calls (Wald, Benthin & Boulos 2008 for the wide nodes), in two forms:
 * - the frustum path (below): a packet of FP_RAYS consecutive rays (16 at W = 4, 32 at
 *   W = 8, 64 at W = 16; the caller lays them out as 4x4 pixel blocks, one after
 *   another) whose rays share direction signs meets all W children
 *   of a node in one W-lane operation against bounds that hold for every ray, and a leaf
 *   (or a child narrower than the packet) ray by ray;
 * - the ray-by-ray path, for every other packet: W consecutive rays (2x2 pixels at W = 4,
 *   4x2 at W = 8, 4x4 at W = 16) with an active mask; every child box tested against the
 *   packet (one W-lane operation per child); the children some active ray hits visited
 *   nearest first by the smallest entry distance among their rays (any hit: in slot
 *   order, occlusion-first, bvh/occlusion.h), each with the mask of the rays that hit it.
 * The rays stay in registers from the root to the last leaf: no gathers and no
 * compaction, which is what coherent rays need; for incoherent rays the masks empty
 * quickly and the stream kernels are the better choice. Counters: a frustum test of a
 * node's children is one box operation of W lanes, its active lanes the node's children.
 * Compiled once per width and once more with the counters (stats.h). */
#include "box_test.h"
#include "leaf.h"
#include "packet_hits.h"
#include "kernels.h"
#include "stats.h"
#include "wnode.h"
#include "frustum.h"
#include "packet_pairs.h"

/* Child c's box sides for rays that share their direction signs, in every lane: plane[]
   gives the node rows of the near x, far x, near y, far y, near z, far z sides. */
static inline box_sides child_sides(const wnode *nd, int c, const int *plane)
{
    return (box_sides){ vsplat(nd->plane[plane[0]][c]), vsplat(nd->plane[plane[1]][c]), vsplat(nd->plane[plane[2]][c]),
                        vsplat(nd->plane[plane[3]][c]), vsplat(nd->plane[plane[4]][c]), vsplat(nd->plane[plane[5]][c]) };
}

typedef struct wpframe {
    uint32_t child, count; /* inner node (count 0) or leaf triangles */
    float t;               /* smallest entry distance of the rays in mask */
    unsigned mask;
} wpframe;

static void trace_packet(const rs_scene *s, const rs_wbvh *t, const rs_rays *rays, size_t b, int m,
                         rs_hit *hits, const rs_trace_cfg *cfg, int any, rs_stats *st)
{
    const int robust = cfg->robust, mt = cfg->isect == RS_ISECT_MOLLER_TRUMBORE;
    vray r;
    vmask valid = ray_load_group(rays, b, m, &r);
    vfloat tf = r.tfar;
    leaf_best best = { vsplat(0.0f), vsplat(0.0f), vsplat(0.0f), vspliti((int32_t)RS_INVALID) };
    const vmask nx = r.ix < 0.0f, ny = r.iy < 0.0f, nz = r.iz < 0.0f;
    /* planes once per packet when its rays share their direction signs (box_test.h) */
    int neg[3];
    const int uniform = shared_signs(&r, valid, neg);
    const int nonneg = vall(r.tnear >= 0.0f); /* invalid lanes have tnear = +inf */
    const int plane[6] = { neg[0] ? 3 : 0, neg[0] ? 0 : 3, neg[1] ? 4 : 1, neg[1] ? 1 : 4, neg[2] ? 5 : 2, neg[2] ? 2 : 5 };
    if (t && vany(valid)) {
        /* each level of the tree leaves at most W - 1 entries behind */
        wpframe stack[RS_BVH_MAX_DEPTH * (RS_W - 1) + 2];
        int sp = 0;
        stack[sp++] = (wpframe){ 0, 0, -__builtin_inff(), vmovemask(valid) };
        while (sp > 0) {
            wpframe f = stack[--sp];
            vmask mask = lanes_of(f.mask);
            /* rays whose hit is nearer than the entry, or that finished (any hit), leave */
            mask = mask & (tf * vsel(tf >= 0.0f, vsplat(RS_FAR_UP), vsplat(RS_FAR_DOWN)) >= f.t);
            unsigned bits = vmovemask(mask);
            if (!bits) continue;
            int active = __builtin_popcount(bits);
            RS_COUNT(st, nodes_active, active);
            if (f.count > 0) {
                leaf_intersect_shared(s, f.child, f.count, &r, mask, mt, any, active, st, &tf, &best);
                continue;
            }
            const wnode *nd = wnode_at(t, f.child);
            const int first = sp, nc = children_used(nd);
            /* closest hit: each child inserted so that the nearest is on top; any hit:
               slot order, occlusion-first (bvh/occlusion.h), the highest slot pushed first
               so that the lowest is on top without moving entries */
            for (int i = 0; i < nc; i++) {
                const int c = any ? nc - 1 - i : i;
                vfloat te, tx;
                const box_ray br = box_ray_of(&r, tf);
                const box_mode mode = { robust, nonneg };
                if (uniform) {
                    box_slabs(&br, child_sides(nd, c, plane), mode, &te, &tx);
                } else {
                    const box_bounds b = { vsplat(nd->plane[PLANE_LO_X][c]), vsplat(nd->plane[PLANE_LO_Y][c]),
                                           vsplat(nd->plane[PLANE_LO_Z][c]), vsplat(nd->plane[PLANE_HI_X][c]),
                                           vsplat(nd->plane[PLANE_HI_Y][c]), vsplat(nd->plane[PLANE_HI_Z][c]) };
                    box_slabs(&br, box_sides_signed(b, nx, ny, nz), mode, &te, &tx);
                }
                RS_COUNT(st, box_ops, 1);
                RS_COUNT(st, box_issued, RS_W);
                RS_COUNT(st, box_active, active);
                unsigned hb = vle_bits(te, tx, bits);
                if (!hb) continue;
                /* the packet's entry: the smallest entry distance among the rays that hit */
                float tmin = vhmin(vsel(lanes_of(hb), te, vsplat(__builtin_inff())));
                int k = sp++;
                while (!any && k > first && stack[k - 1].t < tmin) {
                    stack[k] = stack[k - 1];
                    k--;
                }
                stack[k] = (wpframe){ nd->child[c], nd->count[c], tmin, hb };
            }
        }
    }
    packet_write_hits(&best, &r, b, m, hits);
}

/* --- The frustum path (frustum.h: the bounds, why they are conservative) --------------- */

typedef struct fpframe {
    uint32_t child, count;     /* inner node (count 0) or leaf triangles */
    float t;                   /* the packet's entry distance (at most every ray's) */
    unsigned mask[FP_GROUPS];  /* the rays of each group that may meet its box (a leaf's and
                                  a narrow child's, frustum_narrow: those that do) */
} fpframe;

static void trace_frustum(const rs_scene *s, const rs_wbvh *t, const vray *r, const unsigned *valid,
                          const frustum *fr, vfloat *tf, leaf_best *best, const rs_trace_cfg *cfg, int any, rs_stats *st)
{
    const int mt = cfg->isect == RS_ISECT_MOLLER_TRUMBORE;
    const box_mode mode = { 1, 1 };
    const int plane[6] = { fr->near_row[0], fr->far_row[0], fr->near_row[1], fr->far_row[1], fr->near_row[2],
                           fr->far_row[2] };
    unsigned live[FP_GROUPS];
    for (int g = 0; g < FP_GROUPS; g++) live[g] = valid[g];
    /* the watertight axes, once for the packet when all its rays share them (coherent
       rays; then every leaf's rays do) */
    int axes_all[3] = { 0, 1, 2 };
    const int axes = !mt && packet_axes(r, valid, axes_all);
    float tfar = packet_tfar(tf, live);
    fpframe stack[RS_BVH_MAX_DEPTH * (RS_W - 1) + 2];
    int sp = 0;
    stack[sp++] = (fpframe){ 0, 0, -__builtin_inff(), { 0 } };
    for (int g = 0; g < FP_GROUPS; g++) stack[0].mask[g] = valid[g];
    while (sp > 0) {
        const fpframe f = stack[--sp];
        /* the packet's entry past every live ray's segment: no ray meets it now */
        if (f.t > tfar * RS_FAR_UP) continue;
        /* the frame's rays that are still live (any hit: unfinished) */
        unsigned fm[FP_GROUPS], some_live = 0;
        for (int g = 0; g < FP_GROUPS; g++) {
            fm[g] = f.mask[g] & live[g];
            some_live |= fm[g];
        }
        if (!some_live) continue;
        if (f.count > 0) {
            const unsigned *bits = fm; /* the leaf's live rays */
            int n = 0, groups = 0, perm[3];
            for (int g = 0; g < FP_GROUPS; g++) {
                n += __builtin_popcount(bits[g]);
                groups += bits[g] != 0;
            }
            /* the axes the pairs path would test with, where it pays and the rays share them */
            const int *pairs_perm = NULL;
            if (!mt && packet_pairs_pay(n, f.count, groups))
                pairs_perm = axes ? axes_all : packet_axes(r, bits, perm) ? perm : NULL;
            if (pairs_perm) {
                /* a few rays: the leaf's (ray, triangle) pairs, W per operation */
                RS_COUNT(st, nodes_active, n);
                packet_leaf_pairs(s, f.child, f.count, r, bits, pairs_perm, any, st, tf, best);
            } else {
                /* group by group, but for the leaf's triangles no ray of the packet can hit
                   (frustum_cull) */
                const unsigned skip = !mt && fr->one_origin && f.count <= RS_W
                                          ? frustum_cull(fr, s->tri + 9 * (size_t)f.child, f.count) : 0u;
                if (skip && skip == (unsigned)((1ull << f.count) - 1u)) continue; /* (skip: count <= W) */
                for (int g = 0; g < FP_GROUPS; g++) {
                    if (!bits[g]) continue;
                    const int active = __builtin_popcount(bits[g]);
                    RS_COUNT(st, nodes_active, active);
                    if (axes)
                        leaf_intersect_axes(s, f.child, f.count, &r[g], lanes_of(bits[g]), any, active, st, &tf[g],
                                            &best[g], axes_all, skip);
                    else
                        leaf_intersect_shared_skip(s, f.child, f.count, &r[g], lanes_of(bits[g]), mt, any, active,
                                                   st, &tf[g], &best[g], skip);
                }
            }
            if (any)
                for (int g = 0; g < FP_GROUPS; g++) live[g] &= vmovemask(tf[g] > -__builtin_inff());
            tfar = packet_tfar(tf, live);
            if (tfar == -__builtin_inff()) break; /* every ray finished (any hit) */
            continue;
        }
        const wnode *nd = wnode_at(t, f.child);
        vfloat te;
        unsigned hit = frustum_children(fr, nd, tfar, &te);
        RS_COUNT(st, box_ops, 1);
        RS_COUNT(st, box_issued, RS_W);
        RS_COUNT(st, box_active, children_used(nd));
        const int first = sp;
        const unsigned narrow = frustum_narrow(fr, nd, te);
        /* closest hit: each child inserted so that the nearest is on top; any hit: slot
           order, occlusion-first (bvh/occlusion.h), the highest slot pushed first so that
           the lowest is on top without moving entries */
        while (hit) {
            const int c = any ? 31 - __builtin_clz(hit) : __builtin_ctz(hit);
            hit &= ~(1u << c);
            fpframe e = { nd->child[c], nd->count[c], VLANE(te, c), { 0 } };
            if (e.count > 0 || (narrow >> c & 1)) {
                /* a leaf, or an inner child narrower than the packet (frustum_narrow): the
                   frame's rays group by group (one operation per group), the child with
                   the rays that meet it */
                const box_sides p = child_sides(nd, c, plane);
                unsigned some = 0;
                for (int g = 0; g < FP_GROUPS; g++) {
                    if (!fm[g]) continue;
                    const box_ray br = box_ray_of(&r[g], tf[g]);
                    vfloat tn, tx;
                    box_slabs(&br, p, mode, &tn, &tx);
                    RS_COUNT(st, box_ops, 1);
                    RS_COUNT(st, box_issued, RS_W);
                    RS_COUNT(st, box_active, __builtin_popcount(fm[g]));
                    e.mask[g] = vle_bits(tn, tx, fm[g]);
                    some |= e.mask[g];
                }
                if (!some) continue;
            } else {
                for (int g = 0; g < FP_GROUPS; g++) e.mask[g] = fm[g]; /* the frame's rays */
            }
            prefetch_ref(s, t, (wref){ e.child, e.count });
            int k = sp++;
            while (!any && k > first && stack[k - 1].t < e.t) {
                stack[k] = stack[k - 1];
                k--;
            }
            stack[k] = e;
        }
    }
}

/* One packet of up to FP_RAYS rays from b: the frustum path when it qualifies, else the
   ray-by-ray path group by group. */
static void trace_group_of_groups(const rs_scene *s, const rs_rays *rays, size_t b, size_t end, rs_hit *hits,
                                  const rs_trace_cfg *cfg, int any, rs_stats *st)
{
    vray r[FP_GROUPS];
    unsigned valid[FP_GROUPS];
    int m[FP_GROUPS];
    for (int g = 0; g < FP_GROUPS; g++) {
        const size_t gb = b + (size_t)g * RS_W;
        m[g] = gb >= end ? 0 : end - gb < (size_t)RS_W ? (int)(end - gb) : RS_W;
        valid[g] = m[g] ? vmovemask(ray_load_group(rays, gb, m[g], &r[g])) : 0u;
    }
    frustum fr;
    if (!cfg->wide || !cfg->robust || !frustum_setup(r, valid, &fr)) {
        for (int g = 0; g < FP_GROUPS; g++)
            if (m[g]) trace_packet(s, cfg->wide, rays, b + (size_t)g * RS_W, m[g], hits, cfg, any, st);
        return;
    }
    vfloat tf[FP_GROUPS];
    leaf_best best[FP_GROUPS];
    for (int g = 0; g < FP_GROUPS; g++) {
        tf[g] = r[g].tfar;
        best[g] = (leaf_best){ vsplat(0.0f), vsplat(0.0f), vsplat(0.0f), vspliti((int32_t)RS_INVALID) };
    }
    trace_frustum(s, cfg->wide, r, valid, &fr, tf, best, cfg, any, st);
    for (int g = 0; g < FP_GROUPS; g++)
        if (m[g]) packet_write_hits(&best[g], &r[g], b + (size_t)g * RS_W, m[g], hits);
}

static void run(const rs_scene *s, const rs_rays *rays, size_t begin, size_t end, rs_hit *hits,
                const rs_trace_cfg *cfg, int any, rs_stats *st)
{
    const size_t step = (size_t)FP_GROUPS * RS_W;
    for (size_t b = begin; b < end; b += step) {
        rays_prefetch(rays, b + 4 * step, step, end); /* 4 packets ahead */
        trace_group_of_groups(s, rays, b, end, hits, cfg, any, st);
    }
    RS_COUNT(st, rays, end - begin);
}

RS_DEFINE_ENTRY_POINTS(wide_packet)
