/* Ray/box (slab) tests, written once for every width (see simd.h).
 *
 * Robust mode follows Ize, "Robust BVH Ray Traversal" (JCGT 2013): each slab distance is
 * (bound - org) * inv_dir, three roundings, no FMA, no precomputed org*inv_dir; the far
 * distance is then enlarged by the factor 1 + 2*gamma_3 (gamma_n = n*u/(1-n*u), u = 2^-24),
 * which makes the test conservative: a ray that truly touches the box is never rejected.
 * The factor is applied once, to the smallest far distance including the ray's own tfar
 * (the same as applying it to each, since it is monotonic).
 *
 * Fast mode computes bound*inv_dir - org*inv_dir (what FMA-based traversals do); far from
 * the origin the subtraction cancels and the test can reject boxes the ray does hit.
 *
 * Planes are chosen per ray by the sign of the inverse direction (near = bmin where
 * inv >= 0, else bmax; Williams et al., "An Efficient and Robust Ray-Box Intersection
 * Algorithm", JGT 2005), so each slab side is computed on its own.
 *
 * NaN discipline: a zero direction component gives inv = +-inf (the sign of the zero is
 * kept), and an origin exactly on a slab plane gives 0*inf = NaN for that side alone. The
 * ray then lies in the box's face plane, inside the closed slab, so that side must not
 * constrain it: the accumulation "take t only if t > tmin" (resp. "< tmax") discards a
 * NaN. (Clamping inv to a large finite value instead sends such a ray out of the box at
 * t = 0 and leaves holes where triangle edges lie on box faces, e.g. axis-aligned rays
 * through the vertices of axis-aligned walls.)
 */
#ifndef RS_BOX_TEST_H
#define RS_BOX_TEST_H

#include "ray.h"

/* 1 + 2*gamma_3 and 1 - 2*gamma_3, rounded outward to float. */
#define RS_FAR_UP 1.0000004f
#define RS_FAR_DOWN 0.9999996f

/* Accumulates one slab side: near distance tn and far distance tf of one axis. */
static inline void box_slab(vfloat tn, vfloat tf, vfloat *tmin, vfloat *tmax)
{
    /* tn > tmin ? tn : tmin, and tf < tmax ? tf : tmax: a NaN side is dropped */
    *tmin = vmax(tn, *tmin);
    *tmax = vmin(tf, *tmax);
}

/* What the slab test reads of a ray, or of W rays (one per lane), or of one ray in every
   lane: origin, inverse direction, origin * inverse direction (fast mode), segment. */
typedef struct box_ray {
    vfloat ox, oy, oz;    /* origin (robust mode) */
    vfloat ix, iy, iz;    /* 1 / direction */
    vfloat oix, oiy, oiz; /* origin * (1 / direction) (fast mode) */
    vfloat tnear, tfar;
} box_ray;

/* A box's planes as the slab test reads them: each axis's near (l) and far (h) plane,
   already chosen by the sign of the inverse direction. */
typedef struct box_sides {
    vfloat lx, hx, ly, hy, lz, hz;
} box_sides;

/* A box as stored: lower planes x0, y0, z0 and upper planes x1, y1, z1. */
typedef struct box_bounds {
    vfloat x0, y0, z0, x1, y1, z1;
} box_bounds;

/* How a box test runs. robust: Ize's conservative test (else the fast one). nonneg: the
   caller knows every lane's tnear >= 0; then an exit below zero misses whatever its
   factor (the entry is >= tnear >= 0), so the factor for a negative exit is never needed
   and RS_FAR_UP alone gives the same hit and the same entry. Callers pass constants where
   they can (RS_FOLD_FLAG), so that each variant is compiled without the tests. */
typedef struct box_mode {
    int robust, nonneg;
} box_mode;

/* Evaluates call twice, once with the enumerator B_ the constant 1 (where cond holds) and
   once with B_ = 0, so that an inline function called with B_ as a flag is compiled with
   the flag folded in each branch. */
#define RS_FOLD_FLAG(cond, call)                                                                  \
    do {                                                                                          \
        if (cond) {                                                                               \
            enum { B_ = 1 };                                                                      \
            call;                                                                                 \
        } else {                                                                                  \
            enum { B_ = 0 };                                                                      \
            call;                                                                                 \
        }                                                                                         \
    } while (0)

/* RS_FOLD_FLAG for both flags of a box_mode: call is evaluated four times, with the
   enumerators R_ (robust) and N_ (nonneg) constants, so that a filter's loop over children
   holds only the registers of its own formula (the robust test's branch inside the loop
   kept both formulas' ray data live, and spilled it). */
#define RS_FOLD_MODE(robust, nonneg, call)                                                        \
    do {                                                                                          \
        if (robust) {                                                                             \
            if (nonneg) { enum { R_ = 1, N_ = 1 }; call; }                                        \
            else { enum { R_ = 1, N_ = 0 }; call; }                                               \
        } else {                                                                                  \
            if (nonneg) { enum { R_ = 0, N_ = 1 }; call; }                                        \
            else { enum { R_ = 0, N_ = 0 }; call; }                                               \
        }                                                                                         \
    } while (0)

/* The box_ray of the prepared rays r with the segment's end tfar. */
static inline box_ray box_ray_of(const vray *r, vfloat tfar)
{
    return (box_ray){ r->ox, r->oy, r->oz, r->ix, r->iy, r->iz, r->oix, r->oiy, r->oiz, r->tnear, tfar };
}

/* The slab distances of r against the planes p: entry *tentry and exit *texit of the
   segment [tnear, tfar] clipped to the box (it meets the box where *tentry <= *texit).
   Robust mode enlarges the exit by Ize's factor. Written once for both arrangements: W
   rays against one box and one ray against W boxes. */
static inline void box_slabs(const box_ray *r, box_sides p, box_mode m, vfloat *tentry, vfloat *texit)
{
    vfloat tmin = r->tnear, tmax = r->tfar;
    if (m.robust) {
        box_slab((p.lx - r->ox) * r->ix, (p.hx - r->ox) * r->ix, &tmin, &tmax);
        box_slab((p.ly - r->oy) * r->iy, (p.hy - r->oy) * r->iy, &tmin, &tmax);
        box_slab((p.lz - r->oz) * r->iz, (p.hz - r->oz) * r->iz, &tmin, &tmax);
        /* Ize's factor on the smallest far distance, the ray's tfar included: a near
           distance rounded up may exceed a tfar that equals the exact entry (a hit exactly
           at tfar on the box's face); enlarging every far bound keeps the test conservative */
        tmax = m.nonneg ? tmax * RS_FAR_UP
                        : tmax * vsel(tmax >= 0.0f, vsplat(RS_FAR_UP), vsplat(RS_FAR_DOWN));
    } else {
        box_slab(p.lx * r->ix - r->oix, p.hx * r->ix - r->oix, &tmin, &tmax);
        box_slab(p.ly * r->iy - r->oiy, p.hy * r->iy - r->oiy, &tmin, &tmax);
        box_slab(p.lz * r->iz - r->oiz, p.hz * r->iz - r->oiz, &tmin, &tmax);
    }
    *tentry = tmin;
    *texit = tmax;
}

/* The sides of box b for each lane, near and far chosen by the sign of its inverse
   direction (nx, ny, nz: the lanes where ix, iy, iz < 0). */
static inline box_sides box_sides_signed(box_bounds b, vmask nx, vmask ny, vmask nz)
{
    return (box_sides){ vsel(nx, b.x1, b.x0), vsel(nx, b.x0, b.x1), vsel(ny, b.y1, b.y0),
                        vsel(ny, b.y0, b.y1), vsel(nz, b.z1, b.z0), vsel(nz, b.z0, b.z1) };
}

/* box_sides_signed with the sides chosen by the sign bits of the inverse direction ix, iy,
   iz themselves (vsel_sign: no mask registers, which the wide filter's child loop spilled).
   The same sides for every valid ray: its inverse direction is never NaN or -0 (a finite
   direction component gives a finite nonzero or an infinite inverse, ray.h), so its sign
   bit is set exactly where it is < 0. */
static inline box_sides box_sides_sign(box_bounds b, vfloat ix, vfloat iy, vfloat iz)
{
    return (box_sides){ vsel_sign(ix, b.x1, b.x0), vsel_sign(ix, b.x0, b.x1), vsel_sign(iy, b.y1, b.y0),
                        vsel_sign(iy, b.y0, b.y1), vsel_sign(iz, b.z1, b.z0), vsel_sign(iz, b.z0, b.z1) };
}

/* The slab test (box_slabs): lanes whose segment meets the box; *tentry receives the
   entry distance. */
static inline vmask box_test_planes(const box_ray *r, box_sides p, box_mode m, vfloat *tentry)
{
    vfloat texit;
    box_slabs(r, p, m, tentry, &texit);
    return *tentry <= texit;
}

/* 1 when the lanes in valid share the sign of each inverse direction component (coherent
   rays: a packet can then choose its near and far planes once, not per lane); neg[a] = 1
   where the shared sign of axis a is negative. */
static inline int shared_signs(const vray *r, vmask valid, int neg[3])
{
    const unsigned vb = vmovemask(valid);
    const unsigned sb[3] = { vmovemask(r->ix < 0.0f) & vb, vmovemask(r->iy < 0.0f) & vb,
                             vmovemask(r->iz < 0.0f) & vb };
    int uniform = 1;
    for (int a = 0; a < 3; a++) {
        neg[a] = sb[a] != 0;
        uniform &= sb[a] == 0 || sb[a] == vb;
    }
    return uniform;
}

/* Lanes whose ray segment [r->tnear, tfar] meets the box bmin..bmax (uniform);
   *tentry receives the entry distance (scaled parametrisation). */
static inline vmask box_test(const vray *r, vfloat tfar, const float *bmin, const float *bmax,
                             box_mode m, vfloat *tentry)
{
    const box_ray br = box_ray_of(r, tfar);
    const box_bounds b = { vsplat(bmin[0]), vsplat(bmin[1]), vsplat(bmin[2]),
                           vsplat(bmax[0]), vsplat(bmax[1]), vsplat(bmax[2]) };
    return box_test_planes(&br, box_sides_signed(b, r->ix < 0.0f, r->iy < 0.0f, r->iz < 0.0f), m, tentry);
}

#endif /* RS_BOX_TEST_H */
