/* Packet traversal of the wide tree (bvh/wide.h), the arrangement of Embree's coherent
 * packet calls (Wald, Benthin & Boulos 2008 for the wide nodes), in two forms:
 * - the frustum path (below): a packet of FP_RAYS = 16 consecutive rays (the caller lays
 *   them out as a 4x4 pixel block) whose rays share direction signs meets all W children
 *   of a node in one W-lane operation against bounds that hold for every ray, and a leaf
 *   ray by ray;
 * - the ray-by-ray path, for every other packet: W consecutive rays (2x2 pixels at W = 4,
 *   4x2 at W = 8, 4x4 at W = 16) with an active mask; every child box tested against the
 *   packet (one W-lane operation per child); the children some active ray hits visited
 *   nearest first by the smallest entry distance among their rays, each with the mask of
 *   the rays that hit it.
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

/* --- The frustum path: a packet of FP_RAYS coherent rays, one test per node ---------------
 *
 * Where a packet's rays share their direction signs, have finite non-zero inverse
 * directions and tnear >= 0, and the box test is the robust one, the packet traverses the
 * tree as one interval of rays (Reshetov, Soupikov & Hurley 2005, multi-level ray tracing;
 * Wald et al. 2007 and Overbeck et al. 2008 for interval and large-packet culling; Embree's
 * coherent packet calls do the same over their wide nodes): all W children of a node are
 * tested in one W-lane operation against bounds that hold for every ray of the packet, and
 * only a leaf child is tested ray by ray (one operation per group of W rays) before its
 * triangles. The bounds are conservative by monotonicity of rounding: for ray i the robust
 * test computes the near distance fl(fl(l - o_i) * inv_i); fl(l - o_i) lies between
 * fl(l - o_max) and fl(l - o_min), fl(x * inv) is monotonic in x for an inverse of fixed
 * sign and in inv for x of fixed sign, so the smallest near distance of any ray is at
 * least min(fl(x_e * inv_min), fl(x_e * inv_max)) with x_e the rounded difference to the
 * extreme origin that the sign picks (o_max for a positive direction, o_min for a
 * negative one); likewise the largest far distance is at most a max of two products, and
 * the ray's own [tnear, tfar] lies within the packet's smallest tnear and largest tfar.
 * The packet's entry is then at most every ray's entry and its exit, enlarged by the same
 * Ize factor, at least every ray's exit: a child some ray meets is never culled. Hits come
 * from the same leaf tests as the ray-by-ray path, so the records are the same but for the
 * order in which equal-t triangles are met (ties). Other packets take the ray-by-ray path
 * above, group by group. */
enum { FP_RAYS = 16, FP_GROUPS = RS_W >= FP_RAYS ? 1 : FP_RAYS / RS_W };

typedef struct fpframe {
    uint32_t child, count;     /* inner node (count 0) or leaf triangles */
    float t;                   /* the packet's entry distance (at most every ray's) */
    unsigned mask[FP_GROUPS];  /* leaf: the rays of each group that meet its box */
} fpframe;

/* The largest lane (no NaN among the lanes). */
static inline float vhmax(vfloat x)
{
    float m = VLANE(x, 0);
    for (int i = 1; i < RS_W; i++) m = VLANE(x, i) > m ? VLANE(x, i) : m;
    return m;
}

/* The packet's bounds, per axis a: the node plane rows of the near and far sides, the
   origins that give the smallest near and the largest far difference, the range of the
   inverse direction; and the segment's smallest tnear. */
typedef struct frustum {
    int near_row[3], far_row[3];
    float o_near[3], o_far[3], inv_lo[3], inv_hi[3];
    float tnear;
} frustum;

/* Sets up the frustum of the valid lanes of r[0..FP_GROUPS) (valid[g]: their bits); 0 when
   the packet does not qualify (no valid ray, mixed signs, an infinite or zero inverse
   direction, a tnear < 0). */
static int frustum_setup(const vray *r, const unsigned *valid, frustum *f)
{
    const vfloat inf = vsplat(__builtin_inff()), ninf = vsplat(-__builtin_inff());
    vfloat omin[3] = { inf, inf, inf }, omax[3] = { ninf, ninf, ninf }, ilo[3] = { inf, inf, inf };
    vfloat ihi[3] = { ninf, ninf, ninf }, tn = inf;
    unsigned neg[3] = { 0, 0, 0 }, pos[3] = { 0, 0, 0 }, any_valid = 0;
    for (int g = 0; g < FP_GROUPS; g++) {
        if (!valid[g]) continue;
        any_valid = 1;
        const vmask v = lanes_of(valid[g]);
        const vfloat o[3] = { r[g].ox, r[g].oy, r[g].oz }, iv[3] = { r[g].ix, r[g].iy, r[g].iz };
        /* every valid lane: tnear >= 0 */
        if ((vmovemask(r[g].tnear >= 0.0f) & valid[g]) != valid[g]) return 0;
        tn = vmin(tn, vsel(v, r[g].tnear, inf));
        for (int a = 0; a < 3; a++) {
            /* a finite non-zero inverse direction in every valid lane */
            if ((vmovemask((iv[a] != 0.0f) & (vabs(iv[a]) < inf)) & valid[g]) != valid[g]) return 0;
            neg[a] |= vmovemask(iv[a] < 0.0f) & valid[g];
            pos[a] |= vmovemask(iv[a] > 0.0f) & valid[g];
            omin[a] = vmin(omin[a], vsel(v, o[a], inf));
            omax[a] = vmax(omax[a], vsel(v, o[a], ninf));
            ilo[a] = vmin(ilo[a], vsel(v, iv[a], inf));
            ihi[a] = vmax(ihi[a], vsel(v, iv[a], ninf));
        }
    }
    if (!any_valid) return 0;
    f->tnear = vhmin(tn);
    for (int a = 0; a < 3; a++) {
        if (neg[a] && pos[a]) return 0;
        const int n = neg[a] != 0;
        f->near_row[a] = n ? PLANE_HI_X + a : PLANE_LO_X + a;
        f->far_row[a] = n ? PLANE_LO_X + a : PLANE_HI_X + a;
        f->o_near[a] = n ? vhmin(omin[a]) : vhmax(omax[a]);
        f->o_far[a] = n ? vhmax(omax[a]) : vhmin(omin[a]);
        f->inv_lo[a] = vhmin(ilo[a]);
        f->inv_hi[a] = vhmax(ihi[a]);
    }
    return 1;
}

/* The children of nd that the packet may meet (bits), with the packet's entry distance of
   each in *tentry; tfar: the largest tfar of the packet's live rays. */
static inline unsigned frustum_children(const frustum *f, const wnode *nd, float tfar, vfloat *tentry)
{
    vfloat tmin = vsplat(f->tnear), tmax = vsplat(tfar);
    for (int a = 0; a < 3; a++) {
        const vfloat xn = vload(nd->plane[f->near_row[a]]) - vsplat(f->o_near[a]);
        const vfloat xf = vload(nd->plane[f->far_row[a]]) - vsplat(f->o_far[a]);
        const vfloat lo = vsplat(f->inv_lo[a]), hi = vsplat(f->inv_hi[a]);
        tmin = vmax(tmin, vmin(xn * lo, xn * hi));
        tmax = vmin(tmax, vmax(xf * lo, xf * hi));
    }
    tmax = tmax * RS_FAR_UP; /* Ize's factor, as box_slabs applies it (every tnear >= 0) */
    *tentry = tmin;
    const vmask used = vload(nd->plane[PLANE_LO_X]) <= vload(nd->plane[PLANE_HI_X]); /* empty slots: +inf..-inf */
    return vmovemask((tmin <= tmax) & used);
}

/* The largest tfar of the rays in bits of each group (-inf when none). */
static inline float packet_tfar(const vfloat *tf, const unsigned *bits)
{
    float m = -__builtin_inff();
    for (int g = 0; g < FP_GROUPS; g++) {
        if (!bits[g]) continue;
        const float x = vhmax(vsel(lanes_of(bits[g]), tf[g], vsplat(-__builtin_inff())));
        m = x > m ? x : m;
    }
    return m;
}

static void trace_frustum(const rs_scene *s, const rs_wbvh *t, const vray *r, const unsigned *valid,
                          const frustum *fr, vfloat *tf, leaf_best *best, const rs_trace_cfg *cfg, int any, rs_stats *st)
{
    const int mt = cfg->isect == RS_ISECT_MOLLER_TRUMBORE;
    const box_mode mode = { 1, 1 };
    const int plane[6] = { fr->near_row[0], fr->far_row[0], fr->near_row[1], fr->far_row[1], fr->near_row[2],
                           fr->far_row[2] };
    unsigned live[FP_GROUPS];
    for (int g = 0; g < FP_GROUPS; g++) live[g] = valid[g];
    float tfar = packet_tfar(tf, live);
    fpframe stack[RS_BVH_MAX_DEPTH * (RS_W - 1) + 2];
    int sp = 0;
    stack[sp++] = (fpframe){ 0, 0, -__builtin_inff(), { 0 } };
    while (sp > 0) {
        const fpframe f = stack[--sp];
        /* the packet's entry past every live ray's segment: no ray meets it now */
        if (f.t > tfar * RS_FAR_UP) continue;
        if (f.count > 0) {
            for (int g = 0; g < FP_GROUPS; g++) {
                const unsigned bits = f.mask[g] & live[g];
                if (!bits) continue;
                const int active = __builtin_popcount(bits);
                RS_COUNT(st, nodes_active, active);
                leaf_intersect_shared(s, f.child, f.count, &r[g], lanes_of(bits), mt, any, active, st, &tf[g], &best[g]);
                if (any) live[g] &= vmovemask(tf[g] > -__builtin_inff());
            }
            tfar = packet_tfar(tf, live);
            if (tfar == -__builtin_inff()) break; /* every ray finished (any hit) */
            continue;
        }
        const wnode *nd = wnode_at(t, f.child);
        vfloat te;
        unsigned hit = frustum_children(fr, nd, tfar, &te);
        RS_COUNT(st, box_ops, 1);
        RS_COUNT(st, box_issued, RS_W);
        RS_COUNT(st, box_active, __builtin_popcount(vmovemask(vload(nd->plane[PLANE_LO_X]) <= vload(nd->plane[PLANE_HI_X]))));
        const int first = sp;
        while (hit) {
            const int c = __builtin_ctz(hit);
            hit &= hit - 1;
            fpframe e = { nd->child[c], nd->count[c], VLANE(te, c), { 0 } };
            if (e.count > 0) { /* a leaf: its rays one by one (one operation per group) */
                const box_sides p = { vsplat(nd->plane[plane[0]][c]), vsplat(nd->plane[plane[1]][c]),
                                      vsplat(nd->plane[plane[2]][c]), vsplat(nd->plane[plane[3]][c]),
                                      vsplat(nd->plane[plane[4]][c]), vsplat(nd->plane[plane[5]][c]) };
                unsigned some = 0;
                for (int g = 0; g < FP_GROUPS; g++) {
                    if (!live[g]) continue;
                    const box_ray br = box_ray_of(&r[g], tf[g]);
                    vfloat tn, tx;
                    box_slabs(&br, p, mode, &tn, &tx);
                    RS_COUNT(st, box_ops, 1);
                    RS_COUNT(st, box_issued, RS_W);
                    RS_COUNT(st, box_active, __builtin_popcount(live[g]));
                    e.mask[g] = vle_bits(tn, tx, live[g]);
                    some |= e.mask[g];
                }
                if (!some) continue;
            }
            /* nearest first (for any hit too: leaf children first was no faster) */
            int k = sp++;
            while (k > first && stack[k - 1].t < e.t) {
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
    for (size_t b = begin; b < end; b += (size_t)FP_GROUPS * RS_W) trace_group_of_groups(s, rays, b, end, hits, cfg, any, st);
    RS_COUNT(st, rays, end - begin);
}

RS_DEFINE_ENTRY_POINTS(wide_packet)
