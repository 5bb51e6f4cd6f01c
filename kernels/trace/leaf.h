/* One leaf against W rays, shared by the stream and packet kernels: each triangle of the
 * leaf is tested against the active lanes (one W-wide ray/triangle operation each), and
 * the closest hit so far (t, u, v, prim) and the lanes' tfar are updated in registers by
 * the tie rule (triangle_test.h: closer_hit; best.prim is RS_INVALID where the caller does
 * not hold a lane's earlier hit in registers, and then resolves the tie when it stores the
 * hit: ws_offer_hit);
 * for any-hit a hit lane's tfar becomes -inf, so it takes no further hit, and leaves the
 * leaf's remaining triangles (the leaf ends when every lane has its hit). */
#ifndef RS_LEAF_H
#define RS_LEAF_H

#include "kernels.h"
#include "stats.h"
#include "triangle_test.h"

typedef struct leaf_best {
    vfloat t, u, v;
    vint prim;
} leaf_best;

/* Returns the lanes that hit a triangle of the leaf, but for the triangles in skip (bit k:
   the leaf's triangle k, k < 32; 0: none skipped). active = number of active lanes
   (for the counters). perm: NULL, or the watertight axes (kx, ky, kz) shared by every lane,
   in which case r has the identity axes and its origin permuted (r->ox = origin[kx], ...),
   and each triangle's coordinates are permuted the same way before the test: the same
   selections per lane, made once per triangle instead. */
static inline __attribute__((always_inline)) vmask
leaf_intersect_perm(const rs_scene *s, uint32_t first, uint32_t count, const vray *r, vmask lanes, int mt,
                    int any, int active, rs_stats *st, vfloat *tf, leaf_best *best, const int *perm,
                    unsigned skip)
{
    vmask hitany = lanes & vnot(lanes);
    for (uint32_t k = first; k < first + count; k++) {
        if (skip && k - first < 32 && (skip >> (k - first) & 1u)) continue;
        vfloat t = vsplat(0.0f), u = t, v = t;
        float p[9];
        rs_tri_load(s, first, count, k - first, p);
        vmask h;
        if (perm) {
            vfloat q[9];
            for (int j = 0; j < 3; j++)
                for (int a = 0; a < 3; a++) q[3 * j + a] = vsplat(p[3 * j + perm[a]]);
            h = tri_watertight_id_v(r, *tf, q, &t, &u, &v) & lanes;
        } else {
            h = (mt ? tri_moller_trumbore(r, *tf, p, &t, &u, &v) : tri_watertight(r, *tf, p, &t, &u, &v)) & lanes;
        }
        RS_COUNT(st, tri_ops, 1);
        RS_COUNT(st, tri_issued, RS_W);
        RS_COUNT(st, tri_active, active);
        if (!vany(h)) continue;
        const vint pk = vspliti((int32_t)s->tri_prim[k]);
        h = h & closer_hit(t, pk, *tf, best->prim); /* the tie rule (only where a lane hit) */
        best->t = vsel(h, t, best->t);
        best->u = vsel(h, u, best->u);
        best->v = vsel(h, v, best->v);
        best->prim = vseli(h, pk, best->prim);
        *tf = vsel(h, any ? vsplat(-__builtin_inff()) : t, *tf);
        hitany = hitany | h;
        if (any) { /* a lane with its hit takes no other: the leaf is done when every lane is */
            lanes = lanes & vnot(h);
            active = __builtin_popcount(vmovemask(lanes));
            if (!active) break;
        }
    }
    return hitany;
}

/* 1 when the lanes in bits (not none) share their watertight axes, which perm[] then
   holds (kx, ky, kz). */
static inline int group_axes(const vray *r, unsigned bits, int perm[3])
{
    const int l = __builtin_ctz(bits);
    const int32_t kx = VLANE(r->kx, l), ky = VLANE(r->ky, l), kz = VLANE(r->kz, l);
    if ((vmovemask((r->kx == kx) & (r->ky == ky) & (r->kz == kz)) & bits) != bits) return 0;
    perm[0] = kx; perm[1] = ky; perm[2] = kz;
    return 1;
}

/* *p = r with its origin permuted by the watertight axes perm[] (kx, ky, kz) and the
   identity axes, as leaf_intersect_perm takes it: the fields the watertight test reads
   (origin, shear constants, axes, tnear, tfar), the others zero. A compound literal, not
   a copy of *r and then the changes: the whole struct (22 vectors, 1,408 bytes at W = 16)
   was a memcpy call at every leaf visit of the frustum path, where the stores to the
   fields no test reads are dropped once this is inlined. */
static inline void permuted_ray(const vray *r, const int perm[3], vray *p)
{
    const vfloat o[3] = { r->ox, r->oy, r->oz };
    *p = (vray){ .ox = o[perm[0]], .oy = o[perm[1]], .oz = o[perm[2]], .sx = r->sx, .sy = r->sy, .sz = r->sz,
                 .kx = vspliti(0), .ky = vspliti(1), .kz = vspliti(2), .tnear = r->tnear, .tfar = r->tfar };
}

/* 1 when the lanes in `lanes` (not none) share their watertight axes (coherent rays): then
   *p is r permuted by them (permuted_ray) and perm[] the shared axes (kx, ky, kz). */
static inline int shared_perm(const vray *r, vmask lanes, vray *p, int perm[3])
{
    unsigned act = vmovemask(lanes);
    if (!act || !group_axes(r, act, perm)) return 0;
    permuted_ray(r, perm, p);
    return 1;
}

/* leaf_intersect_perm (watertight) for lanes the caller knows to share the watertight
   axes perm[] (a packet whose rays all share them: no check per leaf visit), without the
   triangles in skip. */
static inline vmask leaf_intersect_axes(const rs_scene *s, uint32_t first, uint32_t count, const vray *r,
                                        vmask lanes, int any, int active, rs_stats *st, vfloat *tf,
                                        leaf_best *best, const int *perm, unsigned skip)
{
    vray p;
    permuted_ray(r, perm, &p);
    return leaf_intersect_perm(s, first, count, &p, lanes, 0, any, active, st, tf, best, perm, skip);
}

/* leaf_intersect_perm, taking the shared-permutation path when every active lane of r has
   the same watertight axes (shared_perm), without the triangles in skip. Moller-Trumbore
   has no axes and takes the plain path. */
static inline vmask leaf_intersect_shared_skip(const rs_scene *s, uint32_t first, uint32_t count, const vray *r,
                                               vmask lanes, int mt, int any, int active, rs_stats *st, vfloat *tf,
                                               leaf_best *best, unsigned skip)
{
    vray p;
    int perm[3];
    if (!mt && shared_perm(r, lanes, &p, perm))
        return leaf_intersect_perm(s, first, count, &p, lanes, 0, any, active, st, tf, best, perm, skip);
    return leaf_intersect_perm(s, first, count, r, lanes, mt, any, active, st, tf, best, NULL, skip);
}

/* leaf_intersect_shared_skip skipping none. */
static inline vmask leaf_intersect_shared(const rs_scene *s, uint32_t first, uint32_t count, const vray *r,
                                          vmask lanes, int mt, int any, int active, rs_stats *st, vfloat *tf,
                                          leaf_best *best)
{
    return leaf_intersect_shared_skip(s, first, count, r, lanes, mt, any, active, st, tf, best, 0u);
}

/* leaf_intersect_perm without a shared permutation. */
static inline vmask leaf_intersect(const rs_scene *s, uint32_t first, uint32_t count, const vray *r, vmask lanes,
                                   int mt, int any, int active, rs_stats *st, vfloat *tf, leaf_best *best)
{
    return leaf_intersect_perm(s, first, count, r, lanes, mt, any, active, st, tf, best, NULL, 0u);
}

#endif /* RS_LEAF_H */
