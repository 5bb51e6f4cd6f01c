/* Packet traversal, the paper's baseline (Wald et al. 2007, Table 1): W consecutive rays
 * (the caller lays them out as 2x2 pixels at W = 4, 4x2 at W = 8, 4x4 at W = 16) traverse
 * the BVH together with an active mask. A packet visits a node if any active ray hits its
 * box; children are visited near-first by the direction of the packet's first active ray
 * along the split axis; at a leaf every triangle is tested against the whole packet. When
 * the packet's rays share their direction signs the slab planes are chosen once per packet,
 * and when they share their watertight axes the triangles are permuted once (leaf.h).
 * Compiled once per width and once more with the counters (stats.h). */
#include "box_test.h"
#include "scene.h"
#include "stats.h"
#include "leaf.h"

/* The lanes of bits among `lanes` whose ray meets one box: planes by each lane's signs,
   or once for the packet when its rays share them (uniform; neg[a] = the shared sign of
   axis a is negative). Bits straight from a masked compare (simd.h vle_bits). */
static inline unsigned packet_box(const vray *r, vfloat tf, const rs_node *n, int uniform, const int *neg,
                                  int robust, int nonneg, unsigned lanes)
{
    const float *lo[2] = { n->bmin, n->bmax };
    vfloat lx, hx, ly, hy, lz, hz;
    if (uniform) {
        lx = vsplat(lo[neg[0]][0]); hx = vsplat(lo[!neg[0]][0]);
        ly = vsplat(lo[neg[1]][1]); hy = vsplat(lo[!neg[1]][1]);
        lz = vsplat(lo[neg[2]][2]); hz = vsplat(lo[!neg[2]][2]);
    } else {
        vmask nx = r->ix < 0.0f, ny = r->iy < 0.0f, nz = r->iz < 0.0f;
        lx = vsel(nx, vsplat(n->bmax[0]), vsplat(n->bmin[0])); hx = vsel(nx, vsplat(n->bmin[0]), vsplat(n->bmax[0]));
        ly = vsel(ny, vsplat(n->bmax[1]), vsplat(n->bmin[1])); hy = vsel(ny, vsplat(n->bmin[1]), vsplat(n->bmax[1]));
        lz = vsel(nz, vsplat(n->bmax[2]), vsplat(n->bmin[2])); hz = vsel(nz, vsplat(n->bmin[2]), vsplat(n->bmax[2]));
    }
    vfloat te, tx;
    box_slabs(r->ox, r->oy, r->oz, r->ix, r->iy, r->iz, r->oix, r->oiy, r->oiz, r->tnear, tf,
              lx, hx, ly, hy, lz, hz, robust, nonneg, &te, &tx);
    return vle_bits(te, tx, lanes);
}

typedef struct pframe {
    uint32_t node;
    unsigned mask;
} pframe;

static void trace_packet(const rs_scene *s, const rs_rays *rays, size_t b, int m, rs_hit *hits,
                         const rs_trace_cfg *cfg, int any, rs_stats *st)
{
    const int robust = cfg->robust, mt = cfg->isect == RS_ISECT_MOLLER_TRUMBORE;
    (void)st;
    vray r;
    vmask valid = ray_load_group(rays, b, m, &r);
    vfloat tf = r.tfar;
    int neg[3];
    const int uniform = shared_signs(&r, valid, neg);
    const int nonneg = vall(r.tnear >= 0.0f); /* invalid lanes have tnear = +inf */
    leaf_best best = { vsplat(0.0f), vsplat(0.0f), vsplat(0.0f), vspliti((int32_t)RS_INVALID) };
    if (s->nodes && vany(valid)) {
        pframe stack[RS_BVH_MAX_DEPTH + 2];
        int sp = 0;
        unsigned root = packet_box(&r, tf, &s->nodes[0], 0, neg, robust, nonneg, vmovemask(valid));
        RS_COUNT(st, box_ops, 1);
        RS_COUNT(st, box_issued, RS_W);
        RS_COUNT(st, box_active, __builtin_popcount(vmovemask(valid)));
        if (root) stack[sp++] = (pframe){ 0, root };
        while (sp > 0) {
            pframe f = stack[--sp];
            unsigned bits = f.mask;
            if (any) bits &= vmovemask(tf > -__builtin_inff());
            if (!bits) continue;
            int active = __builtin_popcount(bits);
            (void)active;
            RS_COUNT(st, nodes_active, active);
            const rs_node *nd = &s->nodes[f.node];
            if (nd->count > 0) {
                leaf_intersect_shared(s, nd->index, nd->count, &r, lanes_of(bits), mt, any, active, st, &tf, &best);
                continue;
            }
            const rs_node *l = &s->nodes[nd->index], *rn = l + 1;
            unsigned hl = packet_box(&r, tf, l, uniform, neg, robust, nonneg, bits);
            unsigned hr = packet_box(&r, tf, rn, uniform, neg, robust, nonneg, bits);
            RS_COUNT(st, box_ops, 2);
            RS_COUNT(st, box_issued, 2 * RS_W);
            RS_COUNT(st, box_active, 2 * active);
            int first = __builtin_ctz(bits);
            const vfloat *dirs[3] = { &r.dx, &r.dy, &r.dz };
            int right_first = VLANE(*dirs[nd->axis], first) < 0.0f;
            int anyl = hl != 0, anyr = hr != 0;
            if (right_first) {
                if (anyl) stack[sp++] = (pframe){ nd->index, hl };
                if (anyr) stack[sp++] = (pframe){ nd->index + 1, hr };
            } else {
                if (anyr) stack[sp++] = (pframe){ nd->index + 1, hr };
                if (anyl) stack[sp++] = (pframe){ nd->index, hl };
            }
        }
    }
    packet_write_hits(&best, &r, b, m, hits);
}

static void run(const rs_scene *s, const rs_rays *rays, size_t begin, size_t end, rs_hit *hits,
                const rs_trace_cfg *cfg, int any, rs_stats *st)
{
    for (size_t b = begin; b < end; b += RS_W) {
        int m = end - b < (size_t)RS_W ? (int)(end - b) : RS_W;
        trace_packet(s, rays, b, m, hits, cfg, any, st);
    }
    RS_COUNT(st, rays, end - begin);
}

RS_DEFINE_ENTRY_POINTS(packet)
