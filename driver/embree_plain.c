/* The yardstick: Embree 3 called as a competent user calls it (issue 14). Per packet or
 * chunk the timed loop fills Embree's ray structs from the caller's SoA arrays (a valid
 * mask only for a partial last packet), calls, and copies the answer out; nothing else:
 * no validity rule, no direction scaling, no occlusion filter, no per-lane branches.
 * Rays must be fit for Embree (embree_plain_first_unfit), which the caller checks once,
 * outside any timing. Flush-to-zero and denormals-are-zero are set once per thread, as
 * Embree's documentation asks of its users.
 *
 * The team: an OpenMP team of the call's thread count takes chunks of consecutive rays
 * dynamically, as rs_trace_* hands SoA rays to its packet kernels and by the same rule
 * (rs_packet_chunk, kernels/chunks.h: about 16 chunks per thread, at least 1,024 rays;
 * its stream kernels take whole streams instead); one thread runs on the calling thread.
 * Chunks balance the two threads better than whole halves (conference primary rays,
 * rtcIntersect16 coherent: 31.6 against 30.5 Mrays/s, within the noise), and 1,024-ray
 * chunks whatever the call cost Embree's coherent 16-wide calls up to 12 % on 1M camera
 * rays (docs/performance.md, session 23), so Embree is not handicapped by the team. */
#include "embree_ref.h"
#include "embree_ref_priv.h"
#include "../kernels/chunks.h"

#include <math.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

size_t embree_plain_first_unfit(const rs_rays *r, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        const float v[6] = { r->org_x[i], r->org_y[i], r->org_z[i], r->dir_x[i], r->dir_y[i], r->dir_z[i] };
        int ok = 1;
        for (int k = 0; k < 6; k++) ok &= isfinite(v[k]) && fabsf(v[k]) <= 1e18f;
        float m = fmaxf(fabsf(v[3]), fmaxf(fabsf(v[4]), fabsf(v[5])));
        ok &= m >= 1e-18f && r->tnear[i] >= 0.0f && isfinite(r->tnear[i]) && !isnan(r->tfar[i]);
        if (!ok) return i;
    }
    return n;
}

/* Stands in for the Embree call in the packing-cost self-check: the compiler must still
   fill the structs and read them back, as around a real call. */
#define PACK_ONLY_BARRIER(p) __asm__ volatile("" : : "r"(p) : "memory")

static inline void copy_closest(rs_hit *h, float tfar, float u, float v, unsigned geom, unsigned prim)
{
    int hit = geom != RTC_INVALID_GEOMETRY_ID;
    h->t = hit ? tfar : INFINITY;
    h->u = hit ? u : 0.0f;
    h->v = hit ? v : 0.0f;
    h->prim = hit ? prim : RS_INVALID;
}

static inline void copy_any(rs_hit *h, float tfar)
{
    int hit = tfar == -INFINITY;
    h->t = hit ? 0.0f : INFINITY;
    h->u = h->v = 0.0f;
    h->prim = hit ? 0u : RS_INVALID;
}

static void range_1(RTCScene sc, const rs_rays *r, size_t b, size_t e, rs_hit *hits, int any, int pack_only)
{
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (size_t i = b; i < e; i++) {
        struct RTCRayHit rh;
        rh.ray.org_x = r->org_x[i]; rh.ray.org_y = r->org_y[i]; rh.ray.org_z = r->org_z[i];
        rh.ray.dir_x = r->dir_x[i]; rh.ray.dir_y = r->dir_y[i]; rh.ray.dir_z = r->dir_z[i];
        rh.ray.tnear = r->tnear[i]; rh.ray.tfar = r->tfar[i];
        rh.ray.time = 0.0f; rh.ray.mask = 0xFFFFFFFFu; rh.ray.id = 0; rh.ray.flags = 0;
        if (any) {
            if (pack_only) PACK_ONLY_BARRIER(&rh.ray);
            else rtcOccluded1(sc, &ctx, &rh.ray);
            copy_any(&hits[i], rh.ray.tfar);
        } else {
            rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
            if (pack_only) PACK_ONLY_BARRIER(&rh);
            else rtcIntersect1(sc, &ctx, &rh);
            copy_closest(&hits[i], rh.ray.tfar, rh.hit.u, rh.hit.v, rh.hit.geomID, rh.hit.primID);
        }
    }
}

/* Packets of W consecutive rays. Embree's RTCRayW and RTCRayHitW are filled lane by lane
   from the SoA arrays (loops the compiler vectorizes); lanes past a partial last packet
   are switched off in the valid mask and left zero. */
#define DEFINE_PACKET(W)                                                                          \
    static void range_##W(RTCScene sc, const rs_rays *r, size_t b, size_t e, rs_hit *hits,        \
                          int any, int coherent, int pack_only)                                   \
    {                                                                                             \
        struct RTCIntersectContext ctx;                                                           \
        rtcInitIntersectContext(&ctx);                                                            \
        ctx.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT                                \
                             : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;                             \
        int valid[W];                                                                             \
        for (int k = 0; k < W; k++) valid[k] = -1;                                                \
        struct RTCRayHit##W rh = { 0 };                                                           \
        for (int k = 0; k < W; k++) rh.ray.mask[k] = 0xFFFFFFFFu;                                 \
        for (size_t p = b; p < e; p += W) {                                                       \
            const int m = e - p < W ? (int)(e - p) : W;                                           \
            if (m < W)                                                                            \
                for (int k = 0; k < W; k++) {                                                     \
                    valid[k] = k < m ? -1 : 0;                                                    \
                    if (k >= m) {                                                                 \
                        rh.ray.org_x[k] = rh.ray.org_y[k] = rh.ray.org_z[k] = 0.0f;               \
                        rh.ray.dir_x[k] = 1.0f; rh.ray.dir_y[k] = rh.ray.dir_z[k] = 0.0f;         \
                        rh.ray.tnear[k] = rh.ray.tfar[k] = 0.0f;                                  \
                    }                                                                             \
                }                                                                                 \
            for (int k = 0; k < m; k++) {                                                         \
                rh.ray.org_x[k] = r->org_x[p + k]; rh.ray.org_y[k] = r->org_y[p + k];             \
                rh.ray.org_z[k] = r->org_z[p + k];                                                \
                rh.ray.dir_x[k] = r->dir_x[p + k]; rh.ray.dir_y[k] = r->dir_y[p + k];             \
                rh.ray.dir_z[k] = r->dir_z[p + k];                                                \
                rh.ray.tnear[k] = r->tnear[p + k]; rh.ray.tfar[k] = r->tfar[p + k];               \
            }                                                                                     \
            if (any) {                                                                            \
                if (pack_only) PACK_ONLY_BARRIER(&rh.ray);                                        \
                else rtcOccluded##W(valid, sc, &ctx, &rh.ray);                                    \
                for (int k = 0; k < m; k++) copy_any(&hits[p + k], rh.ray.tfar[k]);               \
            } else {                                                                              \
                for (int k = 0; k < W; k++) rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;           \
                if (pack_only) PACK_ONLY_BARRIER(&rh);                                            \
                else rtcIntersect##W(valid, sc, &ctx, &rh);                                       \
                for (int k = 0; k < m; k++)                                                       \
                    copy_closest(&hits[p + k], rh.ray.tfar[k], rh.hit.u[k], rh.hit.v[k],          \
                                 rh.hit.geomID[k], rh.hit.primID[k]);                             \
            }                                                                                     \
        }                                                                                         \
    }
DEFINE_PACKET(4)
DEFINE_PACKET(8)
DEFINE_PACKET(16)

/* rtcIntersect1M / rtcOccluded1M over AoS blocks of M rays. */
static void range_1M(RTCScene sc, const rs_rays *r, size_t b, size_t e, rs_hit *hits, int any, int pack_only)
{
    enum { M = 256 };
    struct RTCRayHit rh[M];
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (size_t p = b; p < e; p += M) {
        const unsigned m = e - p < M ? (unsigned)(e - p) : M;
        for (unsigned k = 0; k < m; k++) {
            struct RTCRay *ray = &rh[k].ray;
            ray->org_x = r->org_x[p + k]; ray->org_y = r->org_y[p + k]; ray->org_z = r->org_z[p + k];
            ray->dir_x = r->dir_x[p + k]; ray->dir_y = r->dir_y[p + k]; ray->dir_z = r->dir_z[p + k];
            ray->tnear = r->tnear[p + k]; ray->tfar = r->tfar[p + k];
            ray->time = 0.0f; ray->mask = 0xFFFFFFFFu; ray->id = k; ray->flags = 0;
            rh[k].hit.geomID = RTC_INVALID_GEOMETRY_ID;
        }
        if (pack_only) PACK_ONLY_BARRIER(rh);
        else if (any) rtcOccluded1M(sc, &ctx, &rh[0].ray, m, sizeof(struct RTCRayHit));
        else rtcIntersect1M(sc, &ctx, rh, m, sizeof(struct RTCRayHit));
        if (any)
            for (unsigned k = 0; k < m; k++) copy_any(&hits[p + k], rh[k].ray.tfar);
        else
            for (unsigned k = 0; k < m; k++)
                copy_closest(&hits[p + k], rh[k].ray.tfar, rh[k].hit.u, rh[k].hit.v, rh[k].hit.geomID, rh[k].hit.primID);
    }
}

static void range(RTCScene sc, const rs_rays *r, size_t b, size_t e, rs_hit *hits, int any,
                  embree_call call, int pack_only)
{
    switch (call) {
    case EMBREE_4: case EMBREE_4C: range_4(sc, r, b, e, hits, any, call == EMBREE_4C, pack_only); break;
    case EMBREE_8: case EMBREE_8C: range_8(sc, r, b, e, hits, any, call == EMBREE_8C, pack_only); break;
    case EMBREE_16: case EMBREE_16C: range_16(sc, r, b, e, hits, any, call == EMBREE_16C, pack_only); break;
    case EMBREE_1M: range_1M(sc, r, b, e, hits, any, pack_only); break;
    default: range_1(sc, r, b, e, hits, any, pack_only); break;
    }
}

void embree_plain_trace(const embree_ref *e, const rs_rays *rays, size_t n, rs_hit *hits, int any,
                        embree_call call, unsigned threads, int pack_only)
{
    /* the team's chunks, by raysift's packet kernels' rule (a multiple of every packet
       width, see above) */
    const size_t chunk = rs_packet_chunk(n, threads);
    const long nchunks = (long)((n + chunk - 1) / chunk);
    RTCScene sc = e->scene;
    if (threads <= 1) {
        unsigned csr = _mm_getcsr();
        _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
        _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
        range(sc, rays, 0, n, hits, any, call, pack_only);
        _mm_setcsr(csr);
        return;
    }
#pragma omp parallel num_threads(threads)
    {
        unsigned csr = _mm_getcsr();
        _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
        _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
#pragma omp for schedule(dynamic, 1)
        for (long c = 0; c < nchunks; c++) {
            size_t b = (size_t)c * chunk, en = b + chunk < n ? b + chunk : n;
            range(sc, rays, b, en, hits, any, call, pack_only);
        }
        _mm_setcsr(csr);
    }
}
