/* Packet traversal, the paper's baseline (Wald et al. 2007, Table 1): W consecutive rays
 * (the caller lays them out as 2x2 pixels at W = 4, 4x2 at W = 8, 4x4 at W = 16) traverse
 * the BVH together with an active mask. A packet visits a node if any active ray hits its
 * box; children are visited near-first by the direction of the packet's first active ray
 * along the split axis; at a leaf every triangle is tested against the whole packet. When
 * the packet's rays share their direction signs the slab planes are chosen once per packet,
 * and when they share their watertight axes the origin is permuted once per packet and each
 * triangle once per leaf visit (leaf.h). The node being visited stays in registers (the
 * near child of two is visited next, the far one pushed), and the traversal is inlined a
 * second time with the flags of coherent rays (shared signs and axes, robust bounds,
 * tnear >= 0) as constants.
 * Compiled once per width and once more with the counters (stats.h). */
#include "box_test.h"
#include "kernels.h"
#include "stats.h"
#include "leaf.h"
#include "packet_hits.h"

/* The lanes of bits among `lanes` whose ray meets one box: planes by each lane's signs,
   or once for the packet when its rays share them (uniform; plane[] = the indices into the
   node's bmin[3] bmax[3] of the near x, far x, near y, far y, near z, far z planes). Bits
   straight from a masked compare (simd.h vle_bits). */
static inline unsigned packet_box(const vray *r, vfloat tf, const rs_node *n, int uniform, const int *plane,
                                  box_mode mode, unsigned lanes)
{
    box_sides p;
    if (uniform) {
        const float *f = n->bmin; /* bmin[3] then bmax[3] */
        p = (box_sides){ vsplat(f[plane[0]]), vsplat(f[plane[1]]), vsplat(f[plane[2]]),
                         vsplat(f[plane[3]]), vsplat(f[plane[4]]), vsplat(f[plane[5]]) };
    } else {
        const box_bounds b = { vsplat(n->bmin[0]), vsplat(n->bmin[1]), vsplat(n->bmin[2]),
                               vsplat(n->bmax[0]), vsplat(n->bmax[1]), vsplat(n->bmax[2]) };
        p = box_sides_signed(b, r->ix < 0.0f, r->iy < 0.0f, r->iz < 0.0f);
    }
    const box_ray br = box_ray_of(r, tf);
    vfloat te, tx;
    box_slabs(&br, p, mode, &te, &tx);
    return vle_bits(te, tx, lanes);
}

/* Asks for what the visit of node k will read first: its children's boxes, or its leaf's
   triangles and ids (node k itself was read for its box test). */
static inline void prefetch_visit(const rs_scene *s, const rs_node *nodes, uint32_t k)
{
    const rs_node *n = &nodes[k];
    if (n->count > 0) {
        rs_leaf_prefetch(s, n->index, n->count);
        return;
    }
    __builtin_prefetch(&nodes[n->index]);
    __builtin_prefetch(&nodes[n->index + 1]);
}

typedef struct pframe {
    uint32_t node;
    unsigned mask;
} pframe;

/* How a packet is traversed. uniform: its rays share every direction sign (planes chosen
   once, plane[]); shared_axes: they share the watertight axes (leaf tests permuted once,
   leaf.h); mt: Moller-Trumbore instead of watertight; robust, nonneg: box_mode; any: any
   hit. */
typedef struct packet_flags {
    int uniform, shared_axes, mt, robust, nonneg, any;
} packet_flags;

/* The packet from the root: pushes, pops, box tests and leaves (closest hit in *best, or
   any hit). Inlined once more with the flags of coherent rays as constants (trace_packet). */
static inline __attribute__((always_inline)) void
traverse(const rs_scene *s, const rs_node *nodes, const vray *r, const vray *pr, const int *perm, vfloat *tf, leaf_best *best,
         const int *plane, const unsigned *dneg, unsigned root, packet_flags f, rs_stats *st)
{
    const int uniform = f.uniform, shared_axes = f.shared_axes, mt = f.mt, any = f.any;
    const box_mode mode = { f.robust, f.nonneg };
    pframe stack[RS_BVH_MAX_DEPTH + 2];
    int sp = 0;
    /* the node being visited and its rays; the far child of two waits on the stack */
    pframe cur = { 0, root };
    for (;;) {
        unsigned bits = cur.mask;
        if (any) bits &= vmovemask(*tf > -__builtin_inff());
        if (bits) {
            int active = __builtin_popcount(bits);
            RS_COUNT(st, nodes_active, active);
            const rs_node *nd = &nodes[cur.node];
            if (nd->count > 0) {
                if (shared_axes)
                    leaf_intersect_perm(s, nd->index, nd->count, pr, lanes_of(bits), 0, any, active, st, tf, best,
                                        perm, 0u);
                else
                    leaf_intersect_shared(s, nd->index, nd->count, r, lanes_of(bits), mt, any, active, st, tf,
                                          best);
            } else {
                const rs_node *l = &nodes[nd->index], *rn = l + 1;
                unsigned hl = packet_box(r, *tf, l, uniform, plane, mode, bits);
                unsigned hr = packet_box(r, *tf, rn, uniform, plane, mode, bits);
                RS_COUNT(st, box_ops, 2);
                RS_COUNT(st, box_issued, 2 * RS_W);
                RS_COUNT(st, box_active, 2 * active);
                int first = __builtin_ctz(bits);
                int right_first = (dneg[nd->axis] >> first) & 1;
                pframe left = { nd->index, hl }, right = { nd->index + 1, hr };
                pframe near = right_first ? right : left, far = right_first ? left : right;
                if (near.mask) {
                    if (far.mask) {
                        prefetch_visit(s, nodes, far.node);
                        stack[sp++] = far;
                    }
                    cur = near;
                    continue;
                }
                if (far.mask) {
                    cur = far;
                    continue;
                }
            }
        }
        if (sp == 0) break;
        cur = stack[--sp];
    }
}

static void trace_packet(const rs_scene *s, const rs_rays *rays, size_t b, int m, rs_hit *hits,
                         const rs_trace_cfg *cfg, int any, rs_stats *st)
{
    const int robust = cfg->robust, mt = cfg->isect == RS_ISECT_MOLLER_TRUMBORE;
    vray r;
    vmask valid = ray_load_group(rays, b, m, &r);
    vfloat tf = r.tfar;
    int neg[3];
    const int uniform = shared_signs(&r, valid, neg);
    /* the near and far planes of x, y, z as indices into a node's bmin[3] bmax[3] */
    const int plane[6] = { neg[0] ? 3 : 0, neg[0] ? 0 : 3, neg[1] ? 4 : 1, neg[1] ? 1 : 4, neg[2] ? 5 : 2, neg[2] ? 2 : 5 };
    const int nonneg = vall(r.tnear >= 0.0f); /* invalid lanes have tnear = +inf */
    /* lanes whose direction is negative along each axis (the near child's side) */
    const unsigned dneg[3] = { vmovemask(r.dx < 0.0f), vmovemask(r.dy < 0.0f), vmovemask(r.dz < 0.0f) };
    leaf_best best = { vsplat(0.0f), vsplat(0.0f), vsplat(0.0f), vspliti((int32_t)RS_INVALID) };
    /* the watertight axes once per packet when its rays share them (leaf.h) */
    vray pr = r;
    int perm[3] = { 0, 1, 2 };
    const int shared_axes = !mt && shared_perm(&r, valid, &pr, perm);
    if (cfg->nodes && vany(valid)) {
        unsigned root = packet_box(&r, tf, &cfg->nodes[0], 0, plane, (box_mode){ robust, nonneg }, vmovemask(valid));
        RS_COUNT(st, box_ops, 1);
        RS_COUNT(st, box_issued, RS_W);
        RS_COUNT(st, box_active, __builtin_popcount(vmovemask(valid)));
        if (uniform && shared_axes && robust && nonneg) /* coherent rays: the flags as constants */
            RS_FOLD_FLAG(any, traverse(s, cfg->nodes, &r, &pr, perm, &tf, &best, plane, dneg, root,
                                       (packet_flags){ .uniform = 1, .shared_axes = 1, .mt = 0, .robust = 1,
                                                       .nonneg = 1, .any = B_ }, st));
        else
            traverse(s, cfg->nodes, &r, &pr, perm, &tf, &best, plane, dneg, root,
                     (packet_flags){ uniform, shared_axes, mt, robust, nonneg, any }, st);
    }
    packet_write_hits(&best, &r, b, m, hits);
}

static void run(const rs_scene *s, const rs_rays *rays, size_t begin, size_t end, rs_hit *hits,
                const rs_trace_cfg *cfg, int any, rs_stats *st)
{
    for (size_t b = begin; b < end; b += RS_W) {
        rays_prefetch(rays, b + 4 * RS_W, RS_W, end); /* 4 packets ahead */
        int m = end - b < (size_t)RS_W ? (int)(end - b) : RS_W;
        trace_packet(s, rays, b, m, hits, cfg, any, st);
    }
    RS_COUNT(st, rays, end - begin);
}

RS_DEFINE_ENTRY_POINTS(packet)
