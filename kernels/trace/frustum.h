/* The frustum of a packet of coherent rays (wide_packet.c's frustum path; the tests reach
 * it through trace/frustum_check.c): bounds that hold for every ray of the packet, and
 * the one W-lane test of a node's children against them. Included per width. */
#ifndef RS_TRACE_FRUSTUM_H
#define RS_TRACE_FRUSTUM_H

#include "box_test.h"
#include "wnode.h"

/* --- A packet of FP_RAYS coherent rays, one test per node ---------------------------------
 *
 * Where a packet's rays share their direction signs, have finite non-zero inverse
 * directions and tnear >= 0, and the box test is the robust one, the packet traverses the
 * tree as one interval of rays (Reshetov, Soupikov & Hurley 2005, multi-level ray tracing;
 * Wald et al. 2007 and Overbeck et al. 2008 for interval and large-packet culling; Embree's
 * coherent packet calls do the same over their wide nodes): all W children of a node are
 * tested in one W-lane operation against bounds that hold for every ray of the packet, and
 * only a leaf child is tested ray by ray (one operation per group of W rays) before its
 * triangles, or an inner child narrower than the packet (frustum_narrow). The bounds are
 * conservative by monotonicity of rounding: for ray i the robust test computes the near
 * distance fl(fl(l - o_i) * inv_i); fl(l - o_i) lies between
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
/* The packet: 16 rays at W = 4, 32 at W = 8, 64 at W = 16 (one node test for more rays;
   16 at every width ran 1.2-1.3x slower on primary rays at W = 16, 128 slower again:
   docs/performance.md, session 16), FP_GROUPS groups of W. */
enum { FP_RAYS = RS_W == 16 ? 64 : RS_W == 8 ? 32 : 16, FP_GROUPS = RS_W >= FP_RAYS ? 1 : FP_RAYS / RS_W };

/* The packet's bounds, per axis a: the node plane rows of the near and far sides, the
   origins that give the smallest near and the largest far difference, the range of the
   inverse direction; and the segment's smallest tnear. */
typedef struct frustum {
    int near_row[3], far_row[3];
    float o_near[3], o_far[3], inv_lo[3], inv_hi[3];
    float tnear;
    /* the packet's width across its travel (frustum_narrow): along each axis the spread
       of its origins and of its direction components; the two axes other than the one of
       the largest direction component */
    float spread_o[3], spread_d[3];
    int across[2];
    /* frustum_cull: 1 when every ray starts at one point (a pinhole camera's rays); the
       box of the rays' directions and the largest magnitude of a component in it */
    int one_origin;
    float dlo[3], dhi[3], dmax;
} frustum;

/* Sets up the frustum of the valid lanes of r[0..FP_GROUPS) (valid[g]: their bits); 0 when
   the packet does not qualify (no valid ray, mixed signs, an infinite or zero inverse
   direction, a tnear < 0). The checks read the reductions: an axis's inverse directions
   all lie in (0, +inf) or all in (-inf, 0) exactly when their smallest and largest do
   (a valid ray's inverse direction is never NaN), and every tnear >= 0 when the smallest
   is. */
static inline int frustum_setup(const vray *r, const unsigned *valid, frustum *f)
{
    const vfloat inf = vsplat(__builtin_inff()), ninf = vsplat(-__builtin_inff());
    vfloat omin[3] = { inf, inf, inf }, omax[3] = { ninf, ninf, ninf }, ilo[3] = { inf, inf, inf };
    vfloat ihi[3] = { ninf, ninf, ninf }, tn = inf;
    unsigned any_valid = 0;
    for (int g = 0; g < FP_GROUPS; g++) {
        if (!valid[g]) continue;
        any_valid = 1;
        const vfloat o[3] = { r[g].ox, r[g].oy, r[g].oz }, iv[3] = { r[g].ix, r[g].iy, r[g].iz };
        if (valid[g] == (1u << RS_W) - 1u) { /* a full group */
            tn = vmin(tn, r[g].tnear);
            for (int a = 0; a < 3; a++) {
                omin[a] = vmin(omin[a], o[a]);
                omax[a] = vmax(omax[a], o[a]);
                ilo[a] = vmin(ilo[a], iv[a]);
                ihi[a] = vmax(ihi[a], iv[a]);
            }
            continue;
        }
        const vmask v = lanes_of(valid[g]);
        tn = vmin(tn, vsel(v, r[g].tnear, inf));
        for (int a = 0; a < 3; a++) {
            omin[a] = vmin(omin[a], vsel(v, o[a], inf));
            omax[a] = vmax(omax[a], vsel(v, o[a], ninf));
            ilo[a] = vmin(ilo[a], vsel(v, iv[a], inf));
            ihi[a] = vmax(ihi[a], vsel(v, iv[a], ninf));
        }
    }
    if (!any_valid) return 0;
    f->tnear = vhmin(tn);
    /* without branches on the signs, which vary from packet to packet (every reduction
       is needed either way) */
    int ok = f->tnear >= 0.0f;
    float dmin[3], dmaxa[3]; /* per axis, the smallest and largest direction component's magnitude */
    for (int a = 0; a < 3; a++) {
        const float lo = vhmin(ilo[a]), hi = vhmax(ihi[a]), olo = vhmin(omin[a]), ohi = vhmax(omax[a]);
        const int n = hi < 0.0f;
        ok &= n ? lo > -__builtin_inff() : (lo > 0.0f) & (hi < __builtin_inff());
        f->inv_lo[a] = lo;
        f->inv_hi[a] = hi;
        f->near_row[a] = PLANE_LO_X + a + 3 * n;
        f->far_row[a] = PLANE_HI_X + a - 3 * n;
        f->o_near[a] = n ? olo : ohi;
        f->o_far[a] = n ? ohi : olo;
        /* from the values, not read back from *f (the narrow stores then a wide load
           missed store forwarding: 9 % of frustum_setup's samples on the cornell box) */
        const float d0 = 1.0f / lo, d1 = 1.0f / hi;
        f->spread_o[a] = __builtin_fabsf(ohi - olo); /* |o_near - o_far| */
        f->spread_d[a] = __builtin_fabsf(d0 - d1);
        const float m0 = __builtin_fabsf(d0), m1 = __builtin_fabsf(d1);
        dmin[a] = m0 < m1 ? m0 : m1; /* not fminf: without -ffinite-math-only GCC calls libm
                                        for it (NaN rules), three calls a packet */
        /* the box of the directions (one sign an axis), for frustum_cull */
        f->dlo[a] = d0 < d1 ? d0 : d1;
        f->dhi[a] = d0 < d1 ? d1 : d0;
        dmaxa[a] = m0 > m1 ? m0 : m1;
    }
    f->one_origin = f->spread_o[0] == 0.0f && f->spread_o[1] == 0.0f && f->spread_o[2] == 0.0f;
    f->dmax = dmaxa[0] > dmaxa[1] ? dmaxa[0] : dmaxa[1];
    f->dmax = dmaxa[2] > f->dmax ? dmaxa[2] : f->dmax;
    const int major = dmin[0] >= dmin[1] && dmin[0] >= dmin[2] ? 0 : dmin[1] >= dmin[2] ? 1 : 2;
    f->across[0] = major == 0 ? 1 : 0;
    f->across[1] = major == 2 ? 1 : 2;
    return ok;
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

/* The children of nd narrower than the packet where it enters them (bits): along one of
   the two axes across the packet's travel, the box's extent is less than the packet's
   width there (its origins' spread plus its direction spread times the entry distance
   tentry, at least tnear). The frustum test keeps such a child whenever it lies anywhere
   in the packet, though only some rays may meet it: where the rays are sparse beside the
   geometry (a low-resolution camera, a finely tessellated model) the packet then
   descends into most of the tree it covers (the dragon's camera rays at 256 x 256: 769 box
   tests a ray). Testing such a child's rays group by group, as a leaf's are, keeps only
   the rays that meet it; a child wider than the packet is met by most of them, and the
   group tests would cost without culling (docs/performance.md, session 18). Speed only:
   both tests are conservative, the records are the same. */
static inline unsigned frustum_narrow(const frustum *f, const wnode *nd, vfloat tentry)
{
    const vfloat t = vmax(tentry, vsplat(f->tnear));
    unsigned narrow = 0;
    for (int q = 0; q < 2; q++) {
        const int a = f->across[q];
        const vfloat extent = vload(nd->plane[PLANE_HI_X + a]) - vload(nd->plane[PLANE_LO_X + a]);
        narrow |= vmovemask(extent < vsplat(f->spread_o[a]) + t * vsplat(f->spread_d[a]));
    }
    return narrow;
}

/* The triangles of a leaf of count <= RS_W triangles (its structure-of-arrays block,
 * scene.h, padded past its end) that no ray of a one-origin packet can hit (bits), by the
 * edge functions (Plucker tests against the packet: the shared origin makes every edge a
 * plane through it). For a ray from o with direction d the edge function of the edge (p,
 * q) is the triple product ((p - o) x (q - o)) . d; the watertight test's U, V, W are the
 * ray's three edge functions divided by one common factor (its dominant direction
 * component, the axes ordered to keep the winding), and it accepts the triangle only
 * where no two of them have opposite signs. A triangle is culled when one edge function
 * is positive and another negative for every direction of the packet's box (f->dlo..dhi),
 * each by a margin. Both start from the same floats p - o, q - o; to first order in the
 * unit roundoff u = 2^-24, with A = |p - o|_1, B = |q - o|_1 (so that every sheared
 * coordinate is at most A or B in magnitude, the shear constants being at most 1): the
 * test's sheared coordinates are within 3uA (3uB) of their exact values, so its U is
 * within 16uAB of the exact edge function over d[kz], i.e. U d[kz] within 16uAB dmax of
 * it; the box, from the inverse directions, holds every ray's direction to within 2u of
 * each component (4uAB dmax on the edge function); and this computation rounds by at
 * most 12uAB dmax. The margin is 2^-16 AB dmax, 8 times the 32uAB dmax these add up to,
 * so no ray the test accepts is culled; overflow gives inf or NaN, which culls nothing.
 * For the watertight test only (Moller-Trumbore rounds otherwise); tests/test_frustum
 * checks it against the test itself, grazing edges included. The records are the same:
 * a culled triangle is one every test of it would reject. */
static inline unsigned frustum_cull(const frustum *f, const float *block, uint32_t count)
{
    vfloat e[3][3], n1[3]; /* the vertices less the origin, their 1-norms; lanes: triangles */
    for (int v = 0; v < 3; v++) {
        for (int a = 0; a < 3; a++) e[v][a] = vload(block + (size_t)(3 * v + a) * count) - vsplat(f->o_near[a]);
        n1[v] = vabs(e[v][0]) + vabs(e[v][1]) + vabs(e[v][2]);
    }
    const vfloat lo[3] = { vsplat(f->dlo[0]), vsplat(f->dlo[1]), vsplat(f->dlo[2]) };
    const vfloat hi[3] = { vsplat(f->dhi[0]), vsplat(f->dhi[1]), vsplat(f->dhi[2]) };
    const vfloat scale = vsplat(0x1p-16f * f->dmax);
    vmask pos = vsplat(0.0f) != vsplat(0.0f), neg = pos;
    for (int k = 0; k < 3; k++) {
        const vfloat *a = e[k], *b = e[(k + 1) % 3];
        const vfloat n[3] = { a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0] };
        vfloat emin = vsplat(0.0f), emax = emin; /* the edge function's range over the box */
        for (int c = 0; c < 3; c++) {
            const vfloat x = n[c] * lo[c], y = n[c] * hi[c];
            emin = emin + vmin(x, y);
            emax = emax + vmax(x, y);
        }
        const vfloat margin = n1[k] * n1[(k + 1) % 3] * scale;
        pos = pos | (emin > margin);
        neg = neg | (emax < -margin);
    }
    return vmovemask(pos & neg) & (unsigned)((1ull << count) - 1u);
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

#endif /* RS_TRACE_FRUSTUM_H */
