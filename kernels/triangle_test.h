/* Ray/triangle tests, written once for every width (see simd.h): one uniform triangle
 * against W varying rays. Both return the lanes that hit with r->tnear < t <= tfar and
 * write t (scaled parametrisation, see ray.h), u, v with the hit point
 * (1-u-v)*v0 + u*v1 + v*v2 (Embree's convention). Both faces are hit.
 * Compiled with -ffp-contract=off: every product is rounded as written.
 */
#ifndef RS_TRIANGLE_TEST_H
#define RS_TRIANGLE_TEST_H

#include "ray.h"

/* The closest hit's tie rule (docs/robustness.md, "Ties"): a hit at t of primitive prim,
   which the triangle test accepted against the segment's end tfar (so t <= tfar), replaces
   the best hit so far, at tfar of primitive best (RS_INVALID while there is none), when
   t < tfar, or when t == tfar and prim < best as unsigned integers. So a closest-hit record
   is the nearest hit and, of hits at the same t, the one of the smallest primitive index,
   in whatever order a kernel meets them: the records do not depend on the traversal order,
   the kernel, the width, the streams or the threads. (Lanes of ints: the sign bit flipped
   makes the signed comparison an unsigned one.) */
static inline vmask closer_hit(vfloat t, vint prim, vfloat tfar, vint best)
{
    return (t < tfar) | ((prim ^ INT32_MIN) < (best ^ INT32_MIN));
}

/* closer_hit for one ray, where t may also exceed tfar (then 0). */
static inline int closer_hit1(float t, int32_t prim, float tfar, int32_t best)
{
    return t < tfar || (t == tfar && (uint32_t)prim < (uint32_t)best);
}

/* a*b - c*d with the products exact and one rounding (double), then rounded to float.
   Used only when the float edge function is exactly zero. */
static inline float edge_exact(float a, float b, float c, float d)
{
    return (float)((double)a * (double)b - (double)c * (double)d);
}

/* A triangle's vertices as the watertight test sees them: translated to the ray origin,
   permuted so that the ray's dominant axis is z, and sheared so that the ray is the +z
   axis (x, y sheared; z not yet scaled by sz). */
typedef struct sheared_tri {
    vfloat ax, ay, az, bx, by, bz, cx, cy, cz;
} sheared_tri;

static inline __attribute__((always_inline)) sheared_tri shear_triangle_(const vray *r, const vfloat *p, int identity)
{
    const vfloat a0 = p[0] - r->ox, a1 = p[1] - r->oy, a2 = p[2] - r->oz;
    const vfloat b0 = p[3] - r->ox, b1 = p[4] - r->oy, b2 = p[5] - r->oz;
    const vfloat c0 = p[6] - r->ox, c1 = p[7] - r->oy, c2 = p[8] - r->oz;
    sheared_tri q;
    if (identity) { /* kx, ky, kz = 0, 1, 2: what vperm3 selects, without the selections */
        q.az = a2; q.bz = b2; q.cz = c2;
        q.ax = a0 - r->sx * q.az; q.ay = a1 - r->sy * q.az;
        q.bx = b0 - r->sx * q.bz; q.by = b1 - r->sy * q.bz;
        q.cx = c0 - r->sx * q.cz; q.cy = c1 - r->sy * q.cz;
        return q;
    }
    q.az = vperm3(r->kz, a0, a1, a2);
    q.bz = vperm3(r->kz, b0, b1, b2);
    q.cz = vperm3(r->kz, c0, c1, c2);
    q.ax = vperm3(r->kx, a0, a1, a2) - r->sx * q.az;
    q.ay = vperm3(r->ky, a0, a1, a2) - r->sy * q.az;
    q.bx = vperm3(r->kx, b0, b1, b2) - r->sx * q.bz;
    q.by = vperm3(r->ky, b0, b1, b2) - r->sy * q.bz;
    q.cx = vperm3(r->kx, c0, c1, c2) - r->sx * q.cz;
    q.cy = vperm3(r->ky, c0, c1, c2) - r->sy * q.cz;
    return q;
}

static inline sheared_tri shear_triangle(const vray *r, const vfloat *p) { return shear_triangle_(r, p, 0); }

/* Watertight test: Woop, Benthin & Wald, "Watertight Ray/Triangle Intersection",
 * JCGT 2(1), 2013. The vertices are translated to the ray origin, permuted so that the
 * ray's dominant axis is z, and sheared so that the ray becomes the +z axis; then the
 * three 2D edge functions decide. Each edge function depends only on its edge's two
 * vertices and is antisymmetric in them, so two triangles sharing an edge can never both
 * reject a ray through it. An edge function that rounds to exactly zero is recomputed in
 * double (only that one, so the value stays a function of its own edge). */
static inline __attribute__((always_inline)) vmask tri_watertight_v_(const vray *r, vfloat tfar, const vfloat *p,
                                                                      vfloat *t_out, vfloat *u_out, vfloat *v_out,
                                                                      int identity)
{
    const sheared_tri q = shear_triangle_(r, p, identity);
    const vfloat ax = q.ax, ay = q.ay, az = q.az, bx = q.bx, by = q.by, bz = q.bz;
    const vfloat cx = q.cx, cy = q.cy, cz = q.cz;

    vfloat U = cx * by - cy * bx;
    vfloat V = ax * cy - ay * cx;
    vfloat W = bx * ay - by * ax;
    vmask zero = (U == 0.0f) | (V == 0.0f) | (W == 0.0f);
    if (vany(zero)) {
        for (int i = 0; i < RS_W; i++) {
            if (VLANE(U, i) == 0.0f)
                VLANE(U, i) = edge_exact(VLANE(cx, i), VLANE(by, i), VLANE(cy, i), VLANE(bx, i));
            if (VLANE(V, i) == 0.0f)
                VLANE(V, i) = edge_exact(VLANE(ax, i), VLANE(cy, i), VLANE(ay, i), VLANE(cx, i));
            if (VLANE(W, i) == 0.0f)
                VLANE(W, i) = edge_exact(VLANE(bx, i), VLANE(ay, i), VLANE(by, i), VLANE(ax, i));
        }
    }
    vmask mixed = ((U < 0.0f) | (V < 0.0f) | (W < 0.0f)) & ((U > 0.0f) | (V > 0.0f) | (W > 0.0f));
    vfloat det = U + V + W;
    vmask hit = vnot(mixed) & (det != 0.0f);
    if (!vany(hit)) return hit;

    vfloat T = U * (r->sz * az) + V * (r->sz * bz) + W * (r->sz * cz);
    vfloat t = T / det;
    vfloat inv = 1.0f / det;
    hit = hit & (t > r->tnear) & (t <= tfar);
    *t_out = t;
    *u_out = V * inv;
    *v_out = W * inv;
    return hit;
}

static inline vmask tri_watertight_v(const vray *r, vfloat tfar, const vfloat *p, vfloat *t_out, vfloat *u_out,
                                     vfloat *v_out)
{
    return tri_watertight_v_(r, tfar, p, t_out, u_out, v_out, 0);
}

/* tri_watertight_v for rays whose watertight axes are the identity (kx, ky, kz = 0, 1, 2:
   the origin and the triangle's coordinates already permuted by the ray's axes, as the
   kernels do where a leaf's rays share them); r's kx, ky, kz are not read. The same
   operations on the same values, so the same results bit for bit, without the per-lane
   axis selections (18 blends a test, which the compiler cannot drop when it does not see
   the axes' values). */
static inline vmask tri_watertight_id_v(const vray *r, vfloat tfar, const vfloat *p, vfloat *t_out, vfloat *u_out,
                                        vfloat *v_out)
{
    return tri_watertight_v_(r, tfar, p, t_out, u_out, v_out, 1);
}

/* Moller & Trumbore, "Fast, Minimum Storage Ray/Triangle Intersection", JGT 1997.
 * Each triangle rounds its own barycentrics, so a ray through a shared edge can be
 * rejected by both triangles (a hole). det == 0 (ray parallel to the plane) rejects. */
static inline vmask tri_moller_trumbore_v(const vray *r, vfloat tfar, const vfloat *p,
                                          vfloat *t_out, vfloat *u_out, vfloat *v_out)
{
    vfloat e1x = p[3] - p[0], e1y = p[4] - p[1], e1z = p[5] - p[2];
    vfloat e2x = p[6] - p[0], e2y = p[7] - p[1], e2z = p[8] - p[2];
    vfloat px = r->dy * e2z - r->dz * e2y;
    vfloat py = r->dz * e2x - r->dx * e2z;
    vfloat pz = r->dx * e2y - r->dy * e2x;
    vfloat det = e1x * px + e1y * py + e1z * pz;
    vmask hit = det != 0.0f;
    vfloat inv = 1.0f / det;
    vfloat tx = r->ox - p[0], ty = r->oy - p[1], tz = r->oz - p[2];
    vfloat u = (tx * px + ty * py + tz * pz) * inv;
    hit = hit & (u >= 0.0f) & (u <= 1.0f);
    if (!vany(hit)) return hit;
    vfloat qx = ty * e1z - tz * e1y;
    vfloat qy = tz * e1x - tx * e1z;
    vfloat qz = tx * e1y - ty * e1x;
    vfloat v = (r->dx * qx + r->dy * qy + r->dz * qz) * inv;
    vfloat t = (e2x * qx + e2y * qy + e2z * qz) * inv;
    hit = hit & (v >= 0.0f) & (u + v <= 1.0f) & (t > r->tnear) & (t <= tfar);
    *t_out = t;
    *u_out = u;
    *v_out = v;
    return hit;
}

/* The uniform-triangle forms: one triangle p[0..9) (v0 v1 v2) against W rays. The _v forms
   above take one triangle per lane (p[k] lane i = coordinate k of lane i's triangle), so
   one ray broadcast into every lane meets W triangles; the arithmetic, and hence every
   result, is the same for a given ray and triangle in either arrangement. */
static inline vmask tri_watertight(const vray *r, vfloat tfar, const float *p, vfloat *t_out,
                                   vfloat *u_out, vfloat *v_out)
{
    vfloat q[9];
    for (int k = 0; k < 9; k++) q[k] = vsplat(p[k]);
    return tri_watertight_v(r, tfar, q, t_out, u_out, v_out);
}

static inline vmask tri_moller_trumbore(const vray *r, vfloat tfar, const float *p,
                                        vfloat *t_out, vfloat *u_out, vfloat *v_out)
{
    vfloat q[9];
    for (int k = 0; k < 9; k++) q[k] = vsplat(p[k]);
    return tri_moller_trumbore_v(r, tfar, q, t_out, u_out, v_out);
}

/* The sign of an edge function e at the ray's point (the origin of the sheared 2-D plane)
   moved by (eps, eps^2), eps -> 0+, as a value of that sign: e where it is not 0, else its
   x gradient gx, else its y gradient gy (0 only for a degenerate edge). gx and gy are
   differences of two floats, whose signs are exact. */
static inline vfloat perturbed_sign(vfloat e, vfloat gx, vfloat gy)
{
    return vsel(e != 0.0f, e, vsel(gx != 0.0f, gx, gy));
}

/* The watertight test with the exactly-once rule (rs_trace_all's RS_ALL_EXACTLY_ONCE,
 * docs/robustness.md): the ray's point is taken as moved by (eps, eps^2) in the sheared
 * 2-D plane (simulation of simplicity), so an edge function that is exactly zero takes the
 * sign of its gradient. The perturbed point lies on no edge line, and an edge's function
 * there is a property of the edge alone (the same in both triangles that share it, up to
 * the sign of their winding), so the point is strictly inside exactly the triangles whose
 * projection contains it: a ray crossing a closed surface through a shared edge or vertex
 * counts that crossing once, and one grazing a silhouette counts it 0 or 2 times. Exact
 * because each edge function that rounds to zero is recomputed in double (exact for
 * products of floats) and the gradients' signs are exact. It accepts a subset of what
 * tri_watertight_v accepts (the same U, V, W, det and t; only zero edge functions decide
 * differently), with the same t, u, v. One triangle per lane, as tri_watertight_v. */
static inline vmask tri_watertight_once_v(const vray *r, vfloat tfar, const vfloat *p, vfloat *t_out,
                                          vfloat *u_out, vfloat *v_out)
{
    const sheared_tri q = shear_triangle(r, p); /* the plain test's vertices, exactly */
    const vfloat ax = q.ax, ay = q.ay, az = q.az, bx = q.bx, by = q.by, bz = q.bz;
    const vfloat cx = q.cx, cy = q.cy, cz = q.cz;
    vfloat U = cx * by - cy * bx, V = ax * cy - ay * cx, W = bx * ay - by * ax;
    if (vany((U == 0.0f) | (V == 0.0f) | (W == 0.0f))) {
        for (int i = 0; i < RS_W; i++) {
            if (VLANE(U, i) == 0.0f) VLANE(U, i) = edge_exact(VLANE(cx, i), VLANE(by, i), VLANE(cy, i), VLANE(bx, i));
            if (VLANE(V, i) == 0.0f) VLANE(V, i) = edge_exact(VLANE(ax, i), VLANE(cy, i), VLANE(ay, i), VLANE(cx, i));
            if (VLANE(W, i) == 0.0f) VLANE(W, i) = edge_exact(VLANE(bx, i), VLANE(ay, i), VLANE(by, i), VLANE(ax, i));
        }
    }
    /* U(q) = (cx - qx)(by - qy) - (cy - qy)(bx - qx): gradient (cy - by, bx - cx); V, W alike */
    const vfloat su = perturbed_sign(U, cy - by, bx - cx);
    const vfloat sv = perturbed_sign(V, ay - cy, cx - ax);
    const vfloat sw = perturbed_sign(W, by - ay, ax - bx);
    const vfloat det = U + V + W;
    vmask hit = (((su > 0.0f) & (sv > 0.0f) & (sw > 0.0f)) | ((su < 0.0f) & (sv < 0.0f) & (sw < 0.0f))) &
                (det != 0.0f);
    if (!vany(hit)) return hit;
    const vfloat T = U * (r->sz * az) + V * (r->sz * bz) + W * (r->sz * cz);
    const vfloat t = T / det;
    const vfloat inv = 1.0f / det;
    hit = hit & (t > r->tnear) & (t <= tfar);
    *t_out = t;
    *u_out = V * inv;
    *v_out = W * inv;
    return hit;
}

/* The uniform form of tri_watertight_once_v: one triangle against W rays. */
static inline vmask tri_watertight_once(const vray *r, vfloat tfar, const float *p, vfloat *t_out,
                                        vfloat *u_out, vfloat *v_out)
{
    vfloat q[9];
    for (int k = 0; k < 9; k++) q[k] = vsplat(p[k]);
    return tri_watertight_once_v(r, tfar, q, t_out, u_out, v_out);
}

#endif /* RS_TRIANGLE_TEST_H */
