/* Packet traversal of the wide tree: W consecutive rays (the caller lays them out as pixel
 * blocks: 2x2 at W = 4, 4x2 at W = 8, 4x4 at W = 16) traverse the W-ary tree of
 * bvh/wide.h together with an active mask, the arrangement of Embree's coherent packet
 * calls (Wald, Benthin & Boulos 2008 for the wide nodes). At a node every child box is
 * tested against the packet (one W-lane operation per child); the children some active
 * ray hits are visited nearest first by the smallest entry distance among their rays,
 * each with the mask of the rays that hit it. The rays stay in registers from the root to
 * the last leaf: no gathers and no compaction, which is what coherent rays need; for
 * incoherent rays the masks empty quickly and the stream kernels are the better choice.
 * Compiled once per width and once more with the counters (stats.h). */
#include "box_test.h"
#include "leaf.h"
#include "packet_hits.h"
#include "kernels.h"
#include "stats.h"
#include "wnode.h"

typedef struct wpframe {
    uint32_t child, count; /* inner node (count 0) or leaf triangles */
    float t;               /* smallest entry distance of the rays in mask */
    unsigned mask;
} wpframe;

/* The smallest lane (no NaN among the lanes). */
static inline float vhmin(vfloat x)
{
#if RS_W == 16 && defined(__AVX512F__)
    return _mm512_reduce_min_ps((__m512)x);
#else
    float m = VLANE(x, 0);
    for (int i = 1; i < RS_W; i++) m = VLANE(x, i) < m ? VLANE(x, i) : m;
    return m;
#endif
}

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
            int first = sp;
            for (int c = 0; c < RS_W; c++) {
                if (!(nd->plane[PLANE_LO_X][c] <= nd->plane[PLANE_HI_X][c])) break; /* unused slots come last */
                vfloat te, tx;
                const box_ray br = box_ray_of(&r, tf);
                const box_mode mode = { robust, nonneg };
                if (uniform) {
                    const box_sides p = { vsplat(nd->plane[plane[0]][c]), vsplat(nd->plane[plane[1]][c]),
                                          vsplat(nd->plane[plane[2]][c]), vsplat(nd->plane[plane[3]][c]),
                                          vsplat(nd->plane[plane[4]][c]), vsplat(nd->plane[plane[5]][c]) };
                    box_slabs(&br, p, mode, &te, &tx);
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
                /* any hit: leaf children first (they can finish rays), then nearest */
                int leaf = any && nd->count[c] > 0;
                while (k > first && (leaf ? (stack[k - 1].count == 0 || stack[k - 1].t < tmin)
                                          : ((!any || stack[k - 1].count == 0) && stack[k - 1].t < tmin))) {
                    stack[k] = stack[k - 1];
                    k--;
                }
                stack[k] = (wpframe){ nd->child[c], nd->count[c], tmin, hb };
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
        trace_packet(s, cfg->wide, rays, b, m, hits, cfg, any, st);
    }
    RS_COUNT(st, rays, end - begin);
}

RS_DEFINE_ENTRY_POINTS(wide_packet)
