/* Every hit along each ray over the wide tree (rs_trace_all, rs_count_crossings,
 * rs_points_inside with a wide kernel, the default): one ray at a time against all W
 * children of a node in one W-wide box test (the single-ray traversal of Benthin, Wald,
 * Woop, Ernst & Mark, TVCG 2012, as in wide_single.h), a leaf's triangles W at a time,
 * one per lane. Every child box the ray's segment meets is entered (no order, nothing
 * culled: every hit is wanted). The hits are those of the binary walk (all.c): the box
 * tests only decide which triangles are tested (robust bounds never skip one that is
 * hit), and each ray/triangle test computes what it computes there, so with the sink's
 * order (all_sink.h) the records are the same, bit for bit (tests/test_all).
 * Compiled once per width (rs_all_hits_wide_w4, _w8, _w16). */
#include "kernels.h"
#include "all_sink.h"
#include "box_test.h"
#include "triangle_test.h"
#include "wnode.h"

#define ALL_WIDE_SYM_(W) rs_all_hits_wide_w##W
#define ALL_WIDE_SYM(W) ALL_WIDE_SYM_(W)
#define NEAREST_WIDE_SYM_(W) rs_nearest_wide_w##W
#define NEAREST_WIDE_SYM(W) NEAREST_WIDE_SYM_(W)

/* One ray broadcast into every lane: for the box test of W children, with its near/far
   plane rows, and for the leaf test, its watertight form with the origin permuted to the
   ray's axes (the leaf's coordinates are loaded permuted the same way, wide_single.h). */
typedef struct all_ray {
    vray r;          /* as set up (Moller-Trumbore reads it) */
    vray rp;         /* permuted to the identity axes (watertight tests) */
    box_ray br;
    box_mode mode;
    int plane[6];    /* wnode planes: near x, far x, near y, far y, near z, far z */
    int k[3];        /* watertight axes kx, ky, kz */
    float tscale;
} all_ray;

static int all_ray_setup(all_ray *a, const rs_rays *rays, size_t i, int robust)
{
    vray *r = &a->r;
    const vmask ok = ray_setup(r, vsplat(rays->org_x[i]), vsplat(rays->org_y[i]), vsplat(rays->org_z[i]),
                               vsplat(rays->dir_x[i]), vsplat(rays->dir_y[i]), vsplat(rays->dir_z[i]),
                               vsplat(rays->tnear[i]), vsplat(rays->tfar[i]));
    if (!(vmovemask(ok) & 1u)) return 0;
    a->br = box_ray_of(r, r->tfar);
    a->mode = (box_mode){ robust, VLANE(r->tnear, 0) >= 0.0f };
    const float inv[3] = { VLANE(r->ix, 0), VLANE(r->iy, 0), VLANE(r->iz, 0) };
    for (int ax = 0; ax < 3; ax++) {
        const int neg = inv[ax] < 0.0f;
        a->plane[2 * ax] = neg ? PLANE_HI_X + ax : PLANE_LO_X + ax;
        a->plane[2 * ax + 1] = neg ? PLANE_LO_X + ax : PLANE_HI_X + ax;
    }
    a->k[0] = VLANE(r->kx, 0); a->k[1] = VLANE(r->ky, 0); a->k[2] = VLANE(r->kz, 0);
    const vfloat o[3] = { r->ox, r->oy, r->oz };
    a->rp = *r;
    a->rp.ox = o[a->k[0]]; a->rp.oy = o[a->k[1]]; a->rp.oz = o[a->k[2]];
    a->rp.kx = vspliti(0); a->rp.ky = vspliti(1); a->rp.kz = vspliti(2);
    a->tscale = VLANE(r->tscale, 0);
    return 1;
}

/* The leaf's triangles against the ray, W at a time; every hit into the sink. */
static void all_leaf(const rs_scene *s, const all_ray *a, wref leaf, int mt, int once, all_sink *k)
{
    const vint iota = viota();
    static const int identity[3] = { 0, 1, 2 };
    const vfloat tfar = a->r.tfar;
    for (uint32_t b = 0; b < leaf.count; b += RS_W) {
        const uint32_t m = leaf.count - b < RS_W ? leaf.count - b : RS_W;
        vfloat p[9];
        leaf_block_load(s, leaf, b, mt ? identity : a->k, p);
        vfloat t = vsplat(0.0f), u = t, v = t;
        const vmask h = (once ? tri_watertight_once_v(&a->rp, tfar, p, &t, &u, &v)
                         : mt ? tri_moller_trumbore_v(&a->r, tfar, p, &t, &u, &v)
                              : tri_watertight_id_v(&a->rp, tfar, p, &t, &u, &v)) & (iota < (int32_t)m);
        for (unsigned bits = vmovemask(h); bits; bits &= bits - 1) {
            const int l = __builtin_ctz(bits);
            sink_add(k, VLANE(t, l) * a->tscale, VLANE(u, l), VLANE(v, l), s->tri_prim[leaf.child + b + (uint32_t)l]);
        }
    }
}

static void all_one(const rs_scene *s, const rs_wbvh *tree, const all_ray *a, int mt, int once, all_sink *k)
{
    /* each level leaves at most W - 1 entries behind */
    wref stack[RS_BVH_MAX_DEPTH * (RS_W - 1) + 2];
    int sp = 0;
    wref cur = { 0, 0 }; /* the root */
    for (;;) {
        if (cur.count > 0) {
            all_leaf(s, a, cur, mt, once, k);
        } else {
            const wnode *nd = wnode_at(tree, cur.child);
            const box_sides p = { vload(nd->plane[a->plane[0]]), vload(nd->plane[a->plane[1]]),
                                  vload(nd->plane[a->plane[2]]), vload(nd->plane[a->plane[3]]),
                                  vload(nd->plane[a->plane[4]]), vload(nd->plane[a->plane[5]]) };
            vfloat te;
            unsigned bits = vmovemask(box_test_planes(&a->br, p, a->mode, &te));
            if (bits) {
                const int i = __builtin_ctz(bits);
                bits &= bits - 1;
                for (unsigned rest = bits; rest; rest &= rest - 1) {
                    const int j = __builtin_ctz(rest);
                    stack[sp++] = (wref){ nd->child[j], nd->count[j] };
                }
                cur = (wref){ nd->child[i], nd->count[i] };
                continue;
            }
        }
        if (sp == 0) break;
        cur = stack[--sp];
    }
}

void ALL_WIDE_SYM(RS_W)(const rs_scene *s, const rs_wbvh *tree, const rs_rays *rays, size_t begin, size_t end,
                        size_t max_hits, rs_hit *hits, uint32_t *counts, int robust, int mt, int once)
{
    for (size_t i = begin; i < end; i++) {
        all_sink k = { hits ? hits + i * max_hits : NULL, hits ? max_hits : 0, 0 };
        all_ray a;
        if (tree && all_ray_setup(&a, rays, i, robust)) all_one(s, tree, &a, mt, once, &k);
        counts[i] = k.count;
        sink_finish(&k);
    }
}

void NEAREST_WIDE_SYM(RS_W)(const rs_scene *s, const rs_wbvh *tree, const rs_rays *rays, size_t begin, size_t end,
                            rs_hit *hits, int robust, int mt)
{
    for (size_t i = begin; i < end; i++) {
        rs_hit best;
        all_sink k = { &best, 1, 0 };
        all_ray a;
        if (tree && all_ray_setup(&a, rays, i, robust)) {
            /* the sink compares the kernels' unscaled t (their tie rule, triangle_test.h);
               scaled once at the end, as the kernels write their records */
            const float tscale = a.tscale;
            a.tscale = 1.0f;
            all_one(s, tree, &a, mt, 0, &k);
            if (k.count > 0) best.t *= tscale;
        }
        sink_finish(&k);
        hits[i] = best;
    }
}
