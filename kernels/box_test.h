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

/* The slab distances on near planes (lx, ly, lz) and far planes (hx, hy, hz) already
   chosen by the sign of the inverse direction: entry *tmin and exit *tmax of the segment
   [tnear, tfar] clipped to the box (it meets the box where *tmin <= *tmax). Robust mode
   enlarges the exit by Ize's factor. nonneg: the caller knows every lane's tnear >= 0;
   then an exit below zero misses whatever its factor (the entry is >= tnear >= 0), so
   the factor for a negative exit is never needed and RS_FAR_UP alone gives the same
   hit and the same entry. Written once for both arrangements: W rays against one box and
   one ray against W boxes. */
static inline void box_slabs(vfloat ox, vfloat oy, vfloat oz, vfloat ix, vfloat iy, vfloat iz,
                             vfloat oix, vfloat oiy, vfloat oiz, vfloat tnear, vfloat tfar,
                             vfloat lx, vfloat hx, vfloat ly, vfloat hy, vfloat lz, vfloat hz,
                             int robust, int nonneg, vfloat *tentry, vfloat *texit)
{
    vfloat tmin = tnear, tmax = tfar;
    if (robust) {
        box_slab((lx - ox) * ix, (hx - ox) * ix, &tmin, &tmax);
        box_slab((ly - oy) * iy, (hy - oy) * iy, &tmin, &tmax);
        box_slab((lz - oz) * iz, (hz - oz) * iz, &tmin, &tmax);
        /* Ize's factor on the smallest far distance, the ray's tfar included: a near
           distance rounded up may exceed a tfar that equals the exact entry (a hit exactly
           at tfar on the box's face); enlarging every far bound keeps the test conservative */
        tmax = nonneg ? tmax * RS_FAR_UP
                      : tmax * vsel(tmax >= 0.0f, vsplat(RS_FAR_UP), vsplat(RS_FAR_DOWN));
    } else {
        box_slab(lx * ix - oix, hx * ix - oix, &tmin, &tmax);
        box_slab(ly * iy - oiy, hy * iy - oiy, &tmin, &tmax);
        box_slab(lz * iz - oiz, hz * iz - oiz, &tmin, &tmax);
    }
    *tentry = tmin;
    *texit = tmax;
}

/* box_slabs against the box with lower planes x0, y0, z0 and upper planes x1, y1, z1,
   each lane's near and far plane chosen by the sign of its inverse direction (nx, ny,
   nz: the lanes where ix, iy, iz < 0). */
static inline void box_slabs_signed(vfloat ox, vfloat oy, vfloat oz, vfloat ix, vfloat iy, vfloat iz,
                                    vfloat oix, vfloat oiy, vfloat oiz, vfloat tnear, vfloat tfar,
                                    vmask nx, vmask ny, vmask nz, vfloat x0, vfloat y0, vfloat z0,
                                    vfloat x1, vfloat y1, vfloat z1, int robust, int nonneg,
                                    vfloat *tentry, vfloat *texit)
{
    box_slabs(ox, oy, oz, ix, iy, iz, oix, oiy, oiz, tnear, tfar, vsel(nx, x1, x0), vsel(nx, x0, x1),
              vsel(ny, y1, y0), vsel(ny, y0, y1), vsel(nz, z1, z0), vsel(nz, z0, z1), robust, nonneg,
              tentry, texit);
}

/* The slab test (box_slabs; nonneg as there, 0 when unknown): lanes whose segment
   [tnear, tfar] meets the box; *tentry receives the entry distance. */
static inline vmask box_test_planes(vfloat ox, vfloat oy, vfloat oz, vfloat ix, vfloat iy, vfloat iz,
                                    vfloat oix, vfloat oiy, vfloat oiz, vfloat tnear, vfloat tfar,
                                    vfloat lx, vfloat hx, vfloat ly, vfloat hy, vfloat lz, vfloat hz,
                                    int robust, int nonneg, vfloat *tentry)
{
    vfloat texit;
    box_slabs(ox, oy, oz, ix, iy, iz, oix, oiy, oiz, tnear, tfar, lx, hx, ly, hy, lz, hz, robust,
              nonneg, tentry, &texit);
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
   *tentry receives the entry distance (scaled parametrisation); nonneg as in box_slabs. */
static inline vmask box_test(const vray *r, vfloat tfar, const float *bmin, const float *bmax,
                             int robust, int nonneg, vfloat *tentry)
{
    vmask nx = r->ix < 0.0f, ny = r->iy < 0.0f, nz = r->iz < 0.0f;
    vfloat lx = vsel(nx, vsplat(bmax[0]), vsplat(bmin[0])), hx = vsel(nx, vsplat(bmin[0]), vsplat(bmax[0]));
    vfloat ly = vsel(ny, vsplat(bmax[1]), vsplat(bmin[1])), hy = vsel(ny, vsplat(bmin[1]), vsplat(bmax[1]));
    vfloat lz = vsel(nz, vsplat(bmax[2]), vsplat(bmin[2])), hz = vsel(nz, vsplat(bmin[2]), vsplat(bmax[2]));
    return box_test_planes(r->ox, r->oy, r->oz, r->ix, r->iy, r->iz, r->oix, r->oiy, r->oiz, r->tnear,
                           tfar, lx, hx, ly, hy, lz, hz, robust, nonneg, tentry);
}

#endif /* RS_BOX_TEST_H */
