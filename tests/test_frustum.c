/* The wide-packet kernel's frustum (kernels/trace/frustum.h) is conservative: a node child
 * that any ray of the packet meets, by the robust ray-by-ray box test, is never culled by
 * the packet's frustum test. Checked at W = 4, 8, 16 on random coherent packets (one
 * origin, or origins spread a little; directions in a cone) near the origin and far from
 * it (1e4, 1e6), against boxes around points of the rays, boxes whose face passes exactly
 * through such a point (grazing), flat and point boxes, and boxes anywhere; and the
 * packets that must not take the frustum path (mixed signs, a zero direction component, a
 * negative tnear) are refused. The counts of trials where the frustum kept more than the
 * rays meet, and culled children, show the check can tell a loose test from a wrong one. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "kernels.h"
#include "tap.h"

typedef int (*frustum_fn)(const rs_rays *, size_t, const float *, int, unsigned *, unsigned *);

static uint64_t rng = 0x9E3779B97F4A7C15ull;

static double uniform(void) /* [0, 1) */
{
    rng = rng * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(rng >> 11) * 0x1p-53;
}

static float range(double lo, double hi) { return (float)(lo + (hi - lo) * uniform()); }

/* Rays of one frustum packet: 16 at W = 4, 32 at W = 8, 64 at W = 16 (FP_RAYS of
   kernels/trace/frustum.h; packet_rays finds it from the check itself). */
#define MAX_PACKET 64

typedef struct packet {
    float ox[MAX_PACKET], oy[MAX_PACKET], oz[MAX_PACKET], dx[MAX_PACKET], dy[MAX_PACKET], dz[MAX_PACKET],
        tn[MAX_PACKET], tf[MAX_PACKET];
} packet;

static rs_rays view(packet *p) { return (rs_rays){ p->ox, p->oy, p->oz, p->dx, p->dy, p->dz, p->tn, p->tf }; }

/* A coherent packet of n rays at distance scale from the origin. */
static void make_packet(packet *p, int n, double scale, int spread_origins)
{
    const float c[3] = { range(-scale, scale), range(-scale, scale), range(-scale, scale) };
    float d0[3];
    for (int a = 0; a < 3; a++) {
        d0[a] = range(0.05, 1.0);
        if (uniform() < 0.5) d0[a] = -d0[a];
    }
    for (int i = 0; i < n; i++) {
        const double r = spread_origins ? 0.01 * (scale > 1 ? scale : 1) : 0.0;
        p->ox[i] = c[0] + range(-r, r);
        p->oy[i] = c[1] + range(-r, r);
        p->oz[i] = c[2] + range(-r, r);
        p->dx[i] = d0[0] * range(0.9, 1.1);
        p->dy[i] = d0[1] * range(0.9, 1.1);
        p->dz[i] = d0[2] * range(0.9, 1.1);
        p->tn[i] = uniform() < 0.8 ? 0.0f : range(0, 1);
        p->tf[i] = uniform() < 0.7 ? INFINITY : range(1, 50) * (float)(scale > 1 ? scale : 1);
    }
}

/* Boxes for one trial: around a float point of a ray, with a face through it, flat,
   a point, or anywhere near the packet. */
static void make_boxes(const packet *p, int n, double scale, float *boxes, int nc)
{
    for (int c = 0; c < nc; c++) {
        const int i = (int)(uniform() * n);
        const float t = range(0, 20) * (float)(scale > 1 ? scale * 0.01 : 1);
        const float q[3] = { p->ox[i] + t * p->dx[i], p->oy[i] + t * p->dy[i], p->oz[i] + t * p->dz[i] };
        const int kind = (int)(uniform() * 5);
        for (int a = 0; a < 3; a++) {
            const float h = range(0, 2) * (float)(scale > 1 ? scale * 1e-3 : 1);
            float lo = q[a] - h, hi = q[a] + h;
            if (kind == 1 && a == c % 3) { /* a face exactly through the point: grazing */
                if (uniform() < 0.5) lo = q[a];
                else hi = q[a];
            } else if (kind == 2 && a == c % 3) { /* flat */
                lo = hi = q[a];
            } else if (kind == 3) { /* a point of the ray */
                lo = hi = q[a];
            } else if (kind == 4) { /* anywhere near */
                const float m = q[a] + range(-5, 5) * (float)(scale > 1 ? scale * 0.01 : 1);
                lo = m - h;
                hi = m + h;
            }
            boxes[6 * c + a] = lo;
            boxes[6 * c + 3 + a] = hi;
        }
    }
}

/* The rays of the check's packet at its width: the largest n it does not refuse. */
static int packet_rays(frustum_fn fn, int W)
{
    packet p;
    make_packet(&p, MAX_PACKET, 1.0, 0);
    float boxes[16 * 6];
    make_boxes(&p, MAX_PACKET, 1.0, boxes, W);
    rs_rays r = view(&p);
    unsigned kept, met;
    for (int n = MAX_PACKET; n > 1; n /= 2)
        if (fn(&r, (size_t)n, boxes, W, &kept, &met) != -1) return n;
    return 1;
}

static void conservative(int wi)
{
    const frustum_fn fns[3] = { rs_frustum_check_w4, rs_frustum_check_w8, rs_frustum_check_w16 };
    const int widths[3] = { 4, 8, 16 };
    const double scales[3] = { 1.0, 1e4, 1e6 };
    const int W = widths[wi];
    const int P = packet_rays(fns[wi], W);
    ok(P >= 16, "W=%d: the frustum packet holds %d rays", W, P);
    if (P < 16) return; /* the trials below change rays P - 7 .. P - 3 */
    size_t trials = 0, qualified = 0, met_some = 0, loose = 0, culled = 0, wrong = 0;
    for (int si = 0; si < 3; si++)
        for (int k = 0; k < 4000; k++) {
            packet p;
            const int n = k % 5 == 0 ? 1 + (int)(uniform() * P) : P;
            make_packet(&p, n, scales[si], k % 2);
            float boxes[16 * 6];
            make_boxes(&p, n, scales[si], boxes, W);
            rs_rays r = view(&p);
            unsigned kept = 0, met = 0;
            const int q = fns[wi](&r, (size_t)n, boxes, W, &kept, &met);
            trials++;
            if (q != 1) continue;
            qualified++;
            met_some += met != 0;
            loose += kept != met;
            culled += kept != (W == 32 ? ~0u : (1u << W) - 1u);
            if ((met & ~kept) != 0 && wrong++ < 5)
                diag("W=%d scale %g: children met %#x, kept %#x", W, scales[si], met, kept);
        }
    ok(wrong == 0, "W=%d: the frustum never culls a child a ray meets (%zu packets, %zu took the frustum, %zu met "
                   "some child; %zu kept more than met, %zu culled some: %zu wrong)",
       W, trials, qualified, met_some, loose, culled, wrong);
    ok(qualified > trials / 2 && met_some > qualified / 4 && culled > qualified / 10,
       "W=%d: the trials exercise it (most packets qualify, many meet a child, many culled)", W);

    /* packets the frustum path must refuse */
    packet p;
    make_packet(&p, P, 1.0, 0);
    float boxes[16 * 6];
    make_boxes(&p, P, 1.0, boxes, W);
    unsigned kept, met;
    rs_rays r = view(&p);
    packet m = p;
    m.dx[P - 5] = -m.dx[P - 5];
    r = view(&m);
    ok(fns[wi](&r, (size_t)P, boxes, W, &kept, &met) == 0, "W=%d: mixed direction signs: not a frustum", W);
    m = p;
    m.dy[P - 3] = 0.0f;
    r = view(&m);
    ok(fns[wi](&r, (size_t)P, boxes, W, &kept, &met) == 0, "W=%d: a zero direction component: not a frustum", W);
    m = p;
    m.tn[P - 7] = -1.0f;
    r = view(&m);
    ok(fns[wi](&r, (size_t)P, boxes, W, &kept, &met) == 0, "W=%d: a negative tnear: not a frustum", W);
    r = view(&p);
    ok(fns[wi](&r, (size_t)P + 1, boxes, W, &kept, &met) == -1 && fns[wi](&r, (size_t)P, boxes, W + 1, &kept, &met) == -1,
       "W=%d: more than %d rays or W children: refused", W, P);
    /* a ray exactly along a box's edge line: its corner points are on the ray */
    packet e;
    make_packet(&e, 1, 1.0, 0);
    const float t0 = 3.0f;
    const float a[3] = { e.ox[0] + t0 * e.dx[0], e.oy[0] + t0 * e.dy[0], e.oz[0] + t0 * e.dz[0] };
    float one[6] = { a[0], a[1], a[2], a[0], a[1], a[2] };
    r = view(&e);
    const int q = fns[wi](&r, 1, one, 1, &kept, &met);
    ok(q == 1 && (met & ~kept) == 0, "W=%d: a point box on the ray: met %#x, kept %#x", W, met, kept);
}

/* Some triangles, for a call that must refuse before reading them. */
static const float *t9_dummy(void)
{
    static float t[16 * 9];
    for (int k = 0; k < 16 * 9; k++) t[k] = (float)(k % 7);
    return t;
}

typedef int (*cull_fn)(const rs_rays *, size_t, const float *, int, unsigned *, unsigned *);

/* A point of ray i of p at t (as float arithmetic gives it: near the ray, not on it). */
static void ray_point(const packet *p, int i, float t, float *q)
{
    q[0] = p->ox[i] + t * p->dx[i];
    q[1] = p->oy[i] + t * p->dy[i];
    q[2] = p->oz[i] + t * p->dz[i];
}

/* The leaf cull (frustum_cull) never leaves out a triangle the watertight test accepts for
   a ray of the packet: one-origin packets (near the origin and at 1e4, 1e6) against leaves
   of W triangles of six kinds: around points of the rays (of the packet's width), with
   an edge along a ray (two vertices at points of one ray: the ray grazes the edge, its
   edge function within rounding of zero), with a vertex at a point of a ray, tiny ones
   (1e-4 of the packet's width) near the rays, big ones anywhere near, and ones beside the
   packet (moved off it by a few of its widths). Packets with
   spread origins are refused (no cull). The counts of culled and accepted triangles show
   the trials reach both sides of the margin. */
static void cull_conservative(int wi)
{
    const cull_fn fns[3] = { rs_frustum_cull_check_w4, rs_frustum_cull_check_w8, rs_frustum_cull_check_w16 };
    const frustum_fn pfns[3] = { rs_frustum_check_w4, rs_frustum_check_w8, rs_frustum_check_w16 };
    const int widths[3] = { 4, 8, 16 };
    const double scales[3] = { 1.0, 1e4, 1e6 };
    const int W = widths[wi];
    const int P = packet_rays(pfns[wi], W);
    size_t leaves = 0, tris = 0, culled = 0, accepted = 0, grazing_hit = 0, wrong = 0;
    for (int si = 0; si < 3; si++)
        for (int k = 0; k < 3000; k++) {
            packet p;
            const int n = k % 5 == 0 ? 1 + (int)(uniform() * P) : P;
            make_packet(&p, n, scales[si], 0);
            const float far = (float)(scales[si] > 1 ? scales[si] * 0.01 : 1);
            float t9[16 * 9];
            int grazing = 0;
            for (int c = 0; c < W; c++) {
                const int kind = (int)(uniform() * 6), i = (int)(uniform() * n), j = (int)(uniform() * n);
                const float t = range(1, 20) * far, width = 0.1f * t; /* about the packet's width there */
                float *v = t9 + 9 * c;
                ray_point(&p, i, t, v);
                if (kind == 1) { /* an edge along ray i */
                    ray_point(&p, i, t * range(1.1, 2.0), v + 3);
                    grazing |= 1 << c;
                } else if (kind == 2) { /* a vertex at a point of ray j */
                    ray_point(&p, j, t * range(0.9, 1.1), v + 3);
                } else {
                    for (int a = 0; a < 3; a++) v[3 + a] = v[a] + range(-1, 1) * width;
                }
                const float spread = kind == 3 ? 1e-4f * width : kind == 4 ? 10.0f * width : width;
                for (int a = 0; a < 3; a++) {
                    if (kind == 3) v[3 + a] = v[a] + range(-1, 1) * spread;
                    v[6 + a] = v[a] + range(-1, 1) * spread;
                }
                if (kind != 1 && kind != 2)
                    for (int a = 0; a < 3; a++) v[a] += range(-1, 1) * spread;
                if (kind == 5) { /* beside the packet: moved by 2-4 of its widths, one way */
                    const float m[3] = { range(-1, 1), range(-1, 1), range(-1, 1) }, f = range(2, 4) * width;
                    for (int q = 0; q < 9; q++) v[q] += m[q % 3] * f;
                }
            }
            rs_rays r = view(&p);
            unsigned cu = 0, hit = 0;
            if (fns[wi](&r, (size_t)n, t9, W, &cu, &hit) != 1) continue;
            leaves++;
            tris += (size_t)W;
            culled += (size_t)__builtin_popcount(cu);
            accepted += (size_t)__builtin_popcount(hit);
            grazing_hit += (size_t)__builtin_popcount(hit & (unsigned)grazing);
            if (cu & hit && wrong++ < 5) diag("W=%d scale %g: culled %#x, accepted %#x", W, scales[si], cu, hit);
        }
    ok(wrong == 0, "W=%d: the leaf cull never leaves out a triangle a ray's watertight test accepts (%zu leaves, "
                   "%zu triangles: %zu culled, %zu accepted, %zu of them grazing an edge; %zu wrong)",
       W, leaves, tris, culled, accepted, grazing_hit, wrong);
    ok(leaves > 8000 && culled > tris / 10 && accepted > tris / 10 && grazing_hit > leaves / 10,
       "W=%d: the trials exercise it (most packets take the cull; many triangles culled, many accepted, many "
       "grazing hits)", W);
    packet q;
    make_packet(&q, P, 1.0, 1);
    rs_rays r = view(&q);
    unsigned cu, hit;
    ok(fns[wi](&r, (size_t)P, t9_dummy(), W, &cu, &hit) == 0, "W=%d: rays from several origins: no cull", W);
}

int main(void)
{
    for (int wi = 0; wi < 3; wi++) conservative(wi);
    for (int wi = 0; wi < 3; wi++) cull_conservative(wi);
    return tap_done();
}
