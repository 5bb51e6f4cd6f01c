/* Packet traversal of the wide tree: W consecutive rays (the caller lays them out as pixel
 * blocks: 2x2 at W = 4, 4x2 at W = 8, 4x4 at W = 16) traverse the W-ary tree of
 * bvh_wide.h together with an active mask, the arrangement of Embree's coherent packet
 * calls (Wald, Benthin & Boulos 2008 for the wide nodes). At a node every child box is
 * tested against the packet (one W-lane operation per child); the children some active
 * ray hits are visited nearest first by the smallest entry distance among their rays,
 * each with the mask of the rays that hit it. The rays stay in registers from the root to
 * the last leaf: no gathers and no compaction, which is what coherent rays need; for
 * incoherent rays the masks empty quickly and the stream kernels are the better choice.
 * Compiled once per width and once more with the counters (stats.h). */
#include "box_test.h"
#include "leaf.h"
#include "scene.h"
#include "stats.h"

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
    (void)st;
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
            (void)active;
            RS_COUNT(st, nodes_active, active);
            if (f.count > 0) {
                leaf_intersect_shared(s, f.child, f.count, &r, mask, mt, any, active, st, &tf, &best);
                continue;
            }
            const uint32_t *nd = rs_wbvh_node(t, f.child);
            const float *bx = (const float *)nd;
            int first = sp;
            for (int c = 0; c < RS_W; c++) {
                if (!(bx[c] <= bx[3 * RS_W + c])) break; /* unused slots come last */
                vfloat te, tx;
                if (uniform) {
                    box_slabs(r.ox, r.oy, r.oz, r.ix, r.iy, r.iz, r.oix, r.oiy, r.oiz, r.tnear, tf,
                              vsplat(bx[plane[0] * RS_W + c]), vsplat(bx[plane[1] * RS_W + c]),
                              vsplat(bx[plane[2] * RS_W + c]), vsplat(bx[plane[3] * RS_W + c]),
                              vsplat(bx[plane[4] * RS_W + c]), vsplat(bx[plane[5] * RS_W + c]), robust,
                              nonneg, &te, &tx);
                } else {
                    vfloat x0 = vsplat(bx[c]), y0 = vsplat(bx[RS_W + c]), z0 = vsplat(bx[2 * RS_W + c]);
                    vfloat x1 = vsplat(bx[3 * RS_W + c]), y1 = vsplat(bx[4 * RS_W + c]), z1 = vsplat(bx[5 * RS_W + c]);
                    box_slabs_signed(r.ox, r.oy, r.oz, r.ix, r.iy, r.iz, r.oix, r.oiy, r.oiz, r.tnear, tf,
                                     nx, ny, nz, x0, y0, z0, x1, y1, z1, robust, nonneg, &te, &tx);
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
                int leaf = any && nd[7 * RS_W + c] > 0;
                while (k > first && (leaf ? (stack[k - 1].count == 0 || stack[k - 1].t < tmin)
                                          : ((!any || stack[k - 1].count == 0) && stack[k - 1].t < tmin))) {
                    stack[k] = stack[k - 1];
                    k--;
                }
                stack[k] = (wpframe){ nd[6 * RS_W + c], nd[7 * RS_W + c], tmin, hb };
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
