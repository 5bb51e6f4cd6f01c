/* The wide kernel's single-ray phase (Benthin, Wald, Woop, Ernst & Mark, "Combining
 * Single and Packet-Ray Tracing for Arbitrary Ray Distributions on the Intel MIC
 * Architecture", TVCG 2012): a ray of the workspace finished from a subtree on its own,
 * all W children of a node in one W-wide box test, hit children visited nearest first
 * with a per-ray stack, a leaf's triangles W at a time (one per lane). Included by wide.c
 * (compiled per width); the stream phase calls trace_one for substreams smaller than
 * cfg->single_below (off by default: docs/performance.md). */
#ifndef RS_TRACE_WIDE_SINGLE_H
#define RS_TRACE_WIDE_SINGLE_H

#include "box_test.h"
#include "streams.h"
#include "wnode.h"

/* One ray of the workspace, prepared for the single-ray phase: broadcast into every lane
   for the box test of W children, the near/far plane arrays chosen once by the signs of its
   direction, and its origin permuted to the watertight test's axes (kx, ky, kz). */
typedef struct one_ray {
    vfloat ox, oy, oz, ix, iy, iz, oix, oiy, oiz, tnear;
    int nonneg;            /* tnear >= 0 (box_mode) */
    int plane[6];          /* wnode planes of the near x, far x, near y, far y, near z, far z */
    int k[3];              /* watertight axes kx, ky, kz */
    vfloat po[3], sx, sy, sz; /* origin in the permuted axes, shear constants */
    vfloat dx, dy, dz;     /* direction (Moller-Trumbore) */
} one_ray;

/* The fields only one test reads (oix oiy oiz: the fast box test, !robust; dx dy dz:
   Moller-Trumbore, mt) are loaded for it alone, as setup_stream writes them; else zero. */
static inline void load_one(const stream_ws *w, int32_t j, int robust, int mt, one_ray *r)
{
    const float *q = ws_rec(w, j, REC_OX);
    r->ox = vsplat(q[REC_OX]); r->oy = vsplat(q[REC_OY]); r->oz = vsplat(q[REC_OZ]); r->tnear = vsplat(q[REC_TNEAR]);
    r->ix = vsplat(q[REC_IX]); r->iy = vsplat(q[REC_IY]); r->iz = vsplat(q[REC_IZ]);
    r->nonneg = q[REC_TNEAR] >= 0.0f;
    const vfloat zero = vsplat(0.0f);
    r->oix = robust ? zero : vsplat(w->oix[j]);
    r->oiy = robust ? zero : vsplat(w->oiy[j]);
    r->oiz = robust ? zero : vsplat(w->oiz[j]);
    for (int a = 0; a < 3; a++) {
        int neg = q[REC_IX + a] < 0.0f;
        r->plane[2 * a] = neg ? 3 + a : a;
        r->plane[2 * a + 1] = neg ? a : 3 + a;
    }
    const float *e = w->lrec + LREC_FLOATS * (size_t)j;
    int32_t kp;
    memcpy(&kp, &e[LREC_AXES], sizeof kp);
    r->k[0] = kp & 3; r->k[1] = (kp >> 2) & 3; r->k[2] = (kp >> 4) & 3;
    for (int a = 0; a < 3; a++) r->po[a] = vsplat(q[r->k[a]]);
    r->sx = vsplat(e[LREC_SX]); r->sy = vsplat(e[LREC_SY]); r->sz = vsplat(e[LREC_SZ]);
    r->dx = mt ? vsplat(w->dx[j]) : zero;
    r->dy = mt ? vsplat(w->dy[j]) : zero;
    r->dz = mt ? vsplat(w->dz[j]) : zero;
}

/* The ray against the W children of node nd: hit mask and entry distances. */
static inline unsigned children_one(const one_ray *r, const wnode *nd, float tfar, int robust,
                                    vfloat *te)
{
    const box_ray br = { r->ox, r->oy, r->oz, r->ix, r->iy, r->iz, r->oix, r->oiy, r->oiz, r->tnear, vsplat(tfar) };
    const box_sides p = { vload(nd->plane[r->plane[0]]), vload(nd->plane[r->plane[1]]),
                          vload(nd->plane[r->plane[2]]), vload(nd->plane[r->plane[3]]),
                          vload(nd->plane[r->plane[4]]), vload(nd->plane[r->plane[5]]) };
    vmask hit = box_test_planes(&br, p, (box_mode){ robust, r->nonneg }, te);
    return vmovemask(hit);
}

/* The ray against the leaf's triangles, W per operation (one per lane), loaded from the
   leaf's structure-of-arrays block (scene.h). For the watertight test the coordinates are
   loaded already permuted to the ray's axes and the ray given the identity permutation:
   the same selections, made once per ray instead of per lane. Updates *tfar and the best
   hit; returns 1 if a triangle was hit. */
static int leaf_one(const rs_scene *s, const one_ray *r, wref leaf, int mt, int any, float *tfar,
                    float *bt, float *bu, float *bv, int32_t *bp, rs_stats *st)
{
    const vint iota = viota();
    static const int identity[3] = { 0, 1, 2 };
    int found = 0;
    vray rr;
    memset(&rr, 0, sizeof rr);
    rr.tnear = r->tnear;
    if (mt) {
        rr.ox = r->ox; rr.oy = r->oy; rr.oz = r->oz;
        rr.dx = r->dx; rr.dy = r->dy; rr.dz = r->dz;
    } else {
        rr.ox = r->po[0]; rr.oy = r->po[1]; rr.oz = r->po[2];
        rr.sx = r->sx; rr.sy = r->sy; rr.sz = r->sz;
        rr.kx = vspliti(0); rr.ky = vspliti(1); rr.kz = vspliti(2);
    }
    for (uint32_t b = 0; b < leaf.count; b += RS_W) {
        uint32_t m = leaf.count - b < RS_W ? leaf.count - b : RS_W;
        vmask lanes = iota < (int32_t)m;
        vfloat p[9];
        leaf_block_load(s, leaf, b, mt ? identity : r->k, p);
        vfloat t = vsplat(0.0f), u = t, v = t;
        vfloat tf = vsplat(*tfar);
        vmask h = (mt ? tri_moller_trumbore_v(&rr, tf, p, &t, &u, &v)
                      : tri_watertight_id_v(&rr, tf, p, &t, &u, &v)) & lanes;
        RS_COUNT(st, tri_ops, 1);
        RS_COUNT(st, tri_issued, RS_W);
        RS_COUNT(st, tri_active, m);
        unsigned bits = vmovemask(h);
        if (!bits) continue;
        /* the first lane by the tie rule (triangle_test.h), then against the best so far */
        int l = -1;
        int32_t pl = 0;
        while (bits) {
            int i = __builtin_ctz(bits);
            bits &= bits - 1;
            const int32_t pi = (int32_t)s->tri_prim[leaf.child + b + (uint32_t)i];
            if (l < 0 || closer_hit1(t[i], pi, t[l], pl)) { l = i; pl = pi; }
        }
        if (!closer_hit1(t[l], pl, *tfar, *bp)) continue;
        *tfar = any ? -__builtin_inff() : t[l];
        *bt = t[l]; *bu = u[l]; *bv = v[l];
        *bp = pl;
        found = 1;
        if (any) return 1;
    }
    return found;
}

/* Finishes ray j from the subtree at ref: per-ray stack, children nearest first. */
static void trace_one(stream_ws *w, const rs_scene *s, const rs_wbvh *t, int32_t j, wref ref,
                      int robust, int mt, int any, rs_stats *st)
{
    one_ray r;
    load_one(w, j, robust, mt, &r);
    float tfar = *ws_rec(w, j, REC_TFAR);
    float bt = 0.0f, bu = 0.0f, bv = 0.0f;
    int32_t bp = (int32_t)RS_INVALID;
    int found = 0;
    /* each level of the tree leaves at most W - 1 entries behind */
    struct { wref ref; float t; } stack[RS_BVH_MAX_DEPTH * (RS_W - 1) + 2];
    int sp = 0;
    wref cur = ref;
    for (;;) {
        RS_COUNT(st, nodes_active, 1);
        if (cur.count > 0) {
            found |= leaf_one(s, &r, cur, mt, any, &tfar, &bt, &bu, &bv, &bp, st);
            if (any && found) break;
        } else {
            const wnode *nd = wnode_at(t, cur.child);
            vfloat te;
            unsigned bits = children_one(&r, nd, tfar, robust, &te);
            RS_COUNT(st, box_ops, 1);
            RS_COUNT(st, box_issued, RS_W);
            RS_COUNT(st, box_active, 1);
            if (bits) {
                int i = __builtin_ctz(bits);
                bits &= bits - 1;
                if (!bits) { /* one child: straight on */
                    cur.child = nd->child[i];
                    cur.count = nd->count[i];
                    continue;
                }
                /* several: push them sorted so that the nearest is on top, then pop it */
                int first = sp;
                for (;;) {
                    float ti = te[i];
                    int k = sp++;
                    while (k > first && stack[k - 1].t < ti) { stack[k] = stack[k - 1]; k--; }
                    stack[k].ref.child = nd->child[i];
                    stack[k].ref.count = nd->count[i];
                    stack[k].t = ti;
                    if (!bits) break;
                    i = __builtin_ctz(bits);
                    bits &= bits - 1;
                }
            }
        }
        /* next entry whose box the ray can still reach: its entry distance against tfar,
           enlarged as the box test enlarges it (box_test.h), so that a hit exactly at tfar
           on the box's face is never culled */
        const float cull = robust ? tfar * (tfar >= 0.0f ? RS_FAR_UP : RS_FAR_DOWN) : tfar;
        while (sp > 0 && stack[sp - 1].t > cull) sp--;
        if (sp == 0) break;
        cur = stack[--sp].ref;
    }
    if (found) ws_offer_hit(w, j, any, bt, bu, bv, bp); /* a tie with the stream phase's hit: the tie rule */
}

#endif /* RS_TRACE_WIDE_SINGLE_H */
