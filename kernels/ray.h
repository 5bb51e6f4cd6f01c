/* Per-lane ray set-up shared by every kernel (scalar, packet, stream) at every width.
 *
 * A prepared ray carries what the box test (Ize 2013) and the watertight triangle test
 * (Woop, Benthin & Wald 2013) need, computed once per ray instead of once per test.
 *
 * Direction scaling: the direction is multiplied by a power of two s so that its largest
 * component lies in [1, 2), and tnear/tfar are divided by s; hit distances are multiplied
 * by s on output. Power-of-two scaling commutes with rounding, so for ordinary rays every
 * result is bit-identical to the unscaled computation, while tiny and huge directions no
 * longer overflow the slab test.
 *
 * Invalid rays (see ray_valid) become inert: finite dummy values and an empty interval,
 * so every box test fails at once and they cost O(1).
 */
#ifndef RS_RAY_H
#define RS_RAY_H

#include "raysift.h"
#include "simd.h"

/* Directions with max |component| outside [2^-100, 2^100] are invalid (documented). */
#define RS_DIR_MIN 0x1p-100f
#define RS_DIR_MAX 0x1p100f

typedef struct vray {
    vfloat ox, oy, oz;    /* origin */
    vfloat dx, dy, dz;    /* direction, scaled */
    vfloat ix, iy, iz;    /* 1 / direction (+-inf for +-0: the sign of zero is kept) */
    vfloat oix, oiy, oiz; /* origin * (1/direction), for the fast (non-robust) box test */
    vfloat sx, sy, sz;    /* watertight shear constants: d[kx]/d[kz], d[ky]/d[kz], 1/d[kz] */
    vint kx, ky, kz;      /* watertight axes: kz = axis of largest |d| */
    vfloat tnear, tfar;   /* the segment, in the scaled parametrisation */
    vfloat tscale;        /* t_caller = t_scaled * tscale */
} vray;

/* 1 where x is neither NaN nor +-Inf. */
static inline vmask vfinite(vfloat x) { return (x - x) == 0.0f; }

/* Lanes whose ray can be traced: finite origin and direction, max |d| in
   [RS_DIR_MIN, RS_DIR_MAX], tnear and tfar not NaN, tnear < +inf. */
static inline vmask ray_valid(vfloat ox, vfloat oy, vfloat oz, vfloat dx, vfloat dy, vfloat dz,
                              vfloat tnear, vfloat tfar)
{
    vfloat m = vmax(vmax(vabs(dx), vabs(dy)), vabs(dz));
    return vfinite(ox) & vfinite(oy) & vfinite(oz) & vfinite(dx) & vfinite(dy) & vfinite(dz) &
           (m >= RS_DIR_MIN) & (m <= RS_DIR_MAX) & (tnear == tnear) & (tnear < __builtin_inff()) &
           (tfar == tfar);
}

/* Power of two 2^-e with e = floor(log2(m)), for normal m in [2^-100, 2^100]; *inv = 2^e
   (x / 2^-e and x * 2^e are the same real number, so they round alike: a multiplication
   instead of a division). */
static inline vfloat pow2_inverse_exponent(vfloat m, vfloat *inv)
{
    vint e = ((vasint(m) >> 23) & 0xff) - 127;
    *inv = vasfloat((127 + e) << 23);
    return vasfloat((127 - e) << 23);
}

/* Prepares one ray per lane; returns the valid-lane mask. */
static inline vmask ray_setup(vray *r, vfloat ox, vfloat oy, vfloat oz, vfloat dx, vfloat dy,
                              vfloat dz, vfloat tnear, vfloat tfar)
{
    vmask ok = ray_valid(ox, oy, oz, dx, dy, dz, tnear, tfar);
    if (!vall(ok)) { /* invalid lanes become inert (every lane valid: the blends are identities) */
        const vfloat zero = vsplat(0.0f), one = vsplat(1.0f);
        ox = vsel(ok, ox, zero); oy = vsel(ok, oy, zero); oz = vsel(ok, oz, zero);
        dx = vsel(ok, dx, one); dy = vsel(ok, dy, one); dz = vsel(ok, dz, one);
        tnear = vsel(ok, tnear, vsplat(__builtin_inff()));
        tfar = vsel(ok, tfar, vsplat(-__builtin_inff()));
    }

    vfloat ax = vabs(dx), ay = vabs(dy), az = vabs(dz);
    vfloat inv_s;
    vfloat s = pow2_inverse_exponent(vmax(vmax(ax, ay), az), &inv_s);
    dx = dx * s; dy = dy * s; dz = dz * s;
    r->ox = ox; r->oy = oy; r->oz = oz;
    r->dx = dx; r->dy = dy; r->dz = dz;
    r->tnear = tnear * inv_s; /* = tnear / s */
    r->tfar = tfar * inv_s;
    r->tscale = s;

    r->ix = 1.0f / dx; r->iy = 1.0f / dy; r->iz = 1.0f / dz;
    r->oix = ox * r->ix; r->oiy = oy * r->iy; r->oiz = oz * r->iz;

    /* kz: the dominant axis; kx, ky the next two in cyclic order, swapped when d[kz] < 0
       so that the winding (and the sign of det) is preserved. Each of the three orders
       (kz = 0, 1, 2) is selected by two masks, for the axes and their components alike, so
       that no selection waits for another's result. */
    const vmask z0 = (ax >= ay) & (ax >= az), z1 = ~z0 & (ay >= az); /* kz = 0, kz = 1; else 2 */
    const vfloat dkz = vsel(z0, dx, vsel(z1, dy, dz));
    const vfloat d1 = vsel(z0, dy, vsel(z1, dz, dx)), d2 = vsel(z0, dz, vsel(z1, dx, dy)); /* kz + 1, kz + 2 */
    const vint k1 = vseli(z0, vspliti(1), vseli(z1, vspliti(2), vspliti(0)));
    const vint k2 = vseli(z0, vspliti(2), vseli(z1, vspliti(0), vspliti(1)));
    const vmask neg = dkz < 0.0f;
    r->kx = vseli(neg, k2, k1);
    r->ky = vseli(neg, k1, k2);
    r->kz = vseli(z0, vspliti(0), vseli(z1, vspliti(1), vspliti(2)));
    r->sx = vsel(neg, d2, d1) / dkz;
    r->sy = vsel(neg, d1, d2) / dkz;
    r->sz = 1.0f / dkz;
    return ok;
}

/* Asks for the cache lines of rays [b, b+n) of the caller's SoA arrays, those below end
   (a packet kernel's rays a few packets ahead: their eight streams are read once). */
static inline void rays_prefetch(const rs_rays *rays, size_t b, size_t n, size_t end)
{
    if (b >= end) return;
    if (n > end - b) n = end - b;
    const float *const field[8] = { rays->org_x, rays->org_y, rays->org_z, rays->dir_x,
                                    rays->dir_y, rays->dir_z, rays->tnear, rays->tfar };
    for (int k = 0; k < 8; k++)
        for (size_t o = 0; o < n * sizeof(float); o += 64) __builtin_prefetch((const char *)(field[k] + b) + o);
}

#if RS_W > 1
/* Loads and sets up rays [b, b+m) of the caller's SoA arrays (m <= RS_W) into one group;
   lanes >= m get a copy of ray b and are reported invalid. Returns the valid-lane mask. */
static inline vmask ray_load_group(const rs_rays *rays, size_t b, int m, vray *out)
{
    if (m == RS_W) /* a full group: eight loads */
        return ray_setup(out, vload(rays->org_x + b), vload(rays->org_y + b), vload(rays->org_z + b),
                         vload(rays->dir_x + b), vload(rays->dir_y + b), vload(rays->dir_z + b),
                         vload(rays->tnear + b), vload(rays->tfar + b));
    const float *const src[8] = { rays->org_x, rays->org_y, rays->org_z, rays->dir_x,
                                  rays->dir_y, rays->dir_z, rays->tnear, rays->tfar };
    float a[8][RS_W]; /* lanes past m repeat ray b */
    for (int k = 0; k < 8; k++)
        for (int i = 0; i < RS_W; i++) a[k][i] = src[k][b + (size_t)(i < m ? i : 0)];
    vint lane;
    for (int i = 0; i < RS_W; i++) lane[i] = i;
    return ray_setup(out, vload(a[0]), vload(a[1]), vload(a[2]), vload(a[3]), vload(a[4]), vload(a[5]), vload(a[6]),
                     vload(a[7])) & (lane < m);
}
#endif

#endif /* RS_RAY_H */
