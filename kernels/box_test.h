/* Ray/box (slab) tests, written once for every width (see simd.h).
 *
 * Robust mode follows Ize, "Robust BVH Ray Traversal" (JCGT 2013): each slab distance is
 * (bound - org) * inv_dir, three roundings, no FMA, no precomputed org*inv_dir; the far
 * distance is then enlarged by the factor 1 + 2*gamma_3 (gamma_n = n*u/(1-n*u), u = 2^-24),
 * which makes the test conservative: a ray that truly touches the box is never rejected.
 *
 * Fast mode computes bound*inv_dir - org*inv_dir (what FMA-based traversals do); far from
 * the origin the subtraction cancels and the test can reject boxes the ray does hit.
 *
 * NaN discipline: a zero direction component gives inv = +-inf (the sign of the zero is
 * kept), and an origin exactly on that slab's plane gives 0*inf = NaN. The ray then lies
 * in the box's face plane, inside the closed slab, so that axis must not constrain it: an
 * axis with a NaN distance is skipped. (Clamping inv to a large finite value instead would
 * send such a ray out of the box at t = 0 and leave holes where triangle edges lie on box
 * faces, e.g. axis-aligned rays through the vertices of axis-aligned walls.)
 */
#ifndef RS_BOX_TEST_H
#define RS_BOX_TEST_H

#include "ray.h"

/* 1 + 2*gamma_3 and 1 - 2*gamma_3, rounded outward to float. */
#define RS_FAR_UP 1.0000004f
#define RS_FAR_DOWN 0.9999996f

/* Accumulates one axis' slab [t0, t1] (unordered) into [*tmin, *tmax]. */
static inline void box_slab(vfloat t0, vfloat t1, vfloat *tmin, vfloat *tmax, int robust)
{
    vmask swap = t0 > t1;
    vfloat tn = vsel(swap, t1, t0);
    vfloat tf = vsel(swap, t0, t1);
    if (robust) tf = tf * vsel(tf >= 0.0f, vsplat(RS_FAR_UP), vsplat(RS_FAR_DOWN));
    vmask ordered = (tn == tn) & (tf == tf);
    *tmin = vsel(ordered & (tn > *tmin), tn, *tmin);
    *tmax = vsel(ordered & (tf < *tmax), tf, *tmax);
}

/* Lanes whose ray segment [r->tnear, tfar] meets the box bmin..bmax (uniform);
   *tentry receives the entry distance (scaled parametrisation). */
static inline vmask box_test(const vray *r, vfloat tfar, const float *bmin, const float *bmax,
                             int robust, vfloat *tentry)
{
    vfloat tmin = r->tnear, tmax = tfar;
    if (robust) {
        box_slab((bmin[0] - r->ox) * r->ix, (bmax[0] - r->ox) * r->ix, &tmin, &tmax, 1);
        box_slab((bmin[1] - r->oy) * r->iy, (bmax[1] - r->oy) * r->iy, &tmin, &tmax, 1);
        box_slab((bmin[2] - r->oz) * r->iz, (bmax[2] - r->oz) * r->iz, &tmin, &tmax, 1);
    } else {
        box_slab(bmin[0] * r->ix - r->oix, bmax[0] * r->ix - r->oix, &tmin, &tmax, 0);
        box_slab(bmin[1] * r->iy - r->oiy, bmax[1] * r->iy - r->oiy, &tmin, &tmax, 0);
        box_slab(bmin[2] * r->iz - r->oiz, bmax[2] * r->iz - r->oiz, &tmin, &tmax, 0);
    }
    *tentry = tmin;
    return tmin <= tmax;
}

#endif /* RS_BOX_TEST_H */
