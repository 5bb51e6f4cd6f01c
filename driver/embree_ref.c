/* Embree 3 backend (Debian's libembree3 3.13). Conventions and pitfalls (see
 * ../shared/REFERENCES.md): ray masks are compiled in, so every ray carries mask
 * 0xFFFFFFFF; Debian's build keeps assertions, so a NaN/Inf or huge ray would abort the
 * process: rays are validated with raysift's own rule first, and the direction is scaled
 * by the same power of two as raysift's kernels (exact), so Embree never sees a huge or
 * tiny direction. Flush-to-zero and denormals-are-zero are set on every calling thread
 * and restored afterwards. */
#include "../kernels/clock.h"
#include "embree_ref.h"
#include "embree_ref_priv.h"

#define RS_W 1 /* the scalar instantiation of the kernels' ray set-up */
#include "../kernels/ray.h"

#include <embree3/rtcore.h>
#include <math.h>
#include <omp.h>
#include <pmmintrin.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <xmmintrin.h>

/* struct embree_ref: embree_ref_priv.h */

static const char *call_names[EMBREE_CALL_COUNT] = { "1", "4", "8", "16", "4c", "8c", "16c", "1M" };

const char *embree_call_name(embree_call c) { return c < EMBREE_CALL_COUNT ? call_names[c] : "?"; }

int embree_call_parse(const char *s)
{
    for (int i = 0; i < EMBREE_CALL_COUNT; i++)
        if (strcmp(s, call_names[i]) == 0) return i;
    return -1;
}

const char *embree_ref_version(void)
{
    static char buf[128];
    RTCDevice d = rtcNewDevice("verbose=0");
    long v = d ? (long)rtcGetDeviceProperty(d, RTC_DEVICE_PROPERTY_VERSION) : 0;
    if (d) rtcReleaseDevice(d);
    snprintf(buf, sizeof buf, "Embree %ld.%ld.%ld", v / 10000, (v / 100) % 100, v % 100);
    return buf;
}

static int coord_ok(float x) { return isfinite(x) && fabsf(x) <= RS_MAX_COORD; }

/* Embree reports every allocation and release here; the sum is what it holds. */
static bool memory_monitor(void *user, ssize_t bytes, bool post)
{
    (void)post;
    __atomic_add_fetch((long long *)user, (long long)bytes, __ATOMIC_RELAXED);
    return true;
}

embree_ref *embree_ref_create(const rs_mesh *mesh, int robust, int record_any, unsigned threads,
                              char *err, size_t errlen)
{
    embree_ref *e = calloc(1, sizeof *e);
    if (!e) { snprintf(err, errlen, "out of memory"); return NULL; }
    char cfg[64];
    snprintf(cfg, sizeof cfg, "threads=%u", threads ? threads : 2);
    e->device = rtcNewDevice(cfg);
    if (!e->device) { snprintf(err, errlen, "rtcNewDevice failed"); free(e); return NULL; }
    rtcSetDeviceMemoryMonitorFunction(e->device, memory_monitor, &e->bytes);
    e->scene = rtcNewScene(e->device);
    e->record_any = record_any;
    rtcSetSceneFlags(e->scene, (robust ? RTC_SCENE_FLAG_ROBUST : RTC_SCENE_FLAG_NONE) |
                                   (record_any ? RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION : RTC_SCENE_FLAG_NONE));
    rtcSetSceneBuildQuality(e->scene, RTC_BUILD_QUALITY_HIGH);
    RTCGeometry g = rtcNewGeometry(e->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    size_t nv = mesh->vertex_count, nt = mesh->triangle_count;
    /* One extra vertex at the origin: dropped triangles point all three corners at it, so
       they are empty but keep their primID numbering. */
    float *v = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                       3 * sizeof(float), nv + 1);
    unsigned *ix = rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                           3 * sizeof(unsigned), nt);
    if (!v || (nt && !ix)) {
        snprintf(err, errlen, "Embree could not allocate the geometry buffers");
        rtcReleaseGeometry(g);
        embree_ref_destroy(e);
        return NULL;
    }
    for (size_t i = 0; i < nv; i++)
        for (int k = 0; k < 3; k++) {
            float x = mesh->positions[3 * i + k];
            v[3 * i + k] = coord_ok(x) ? x : 0.0f;
        }
    v[3 * nv] = v[3 * nv + 1] = v[3 * nv + 2] = 0.0f;
    for (size_t t = 0; t < nt; t++) {
        int ok = 1;
        size_t id[3];
        for (int k = 0; k < 3; k++) {
            id[k] = mesh->indices ? mesh->indices[3 * t + k] : 3 * t + k;
            if (id[k] >= nv) ok = 0;
        }
        for (int k = 0; ok && k < 3; k++)
            for (int j = 0; j < 3; j++) ok &= coord_ok(mesh->positions[3 * id[k] + j]);
        for (int k = 0; k < 3; k++) ix[3 * t + k] = (unsigned)(ok ? id[k] : nv);
    }
    rtcCommitGeometry(g);
    rtcAttachGeometry(e->scene, g);
    rtcReleaseGeometry(g);
    double t0 = rs_clock_seconds();
    rtcCommitScene(e->scene);
    e->build_seconds = rs_clock_seconds() - t0;
    if (rtcGetDeviceError(e->device) != RTC_ERROR_NONE) {
        snprintf(err, errlen, "Embree failed to build the scene");
        embree_ref_destroy(e);
        return NULL;
    }
    return e;
}

void embree_ref_destroy(embree_ref *e)
{
    if (!e) return;
    if (e->scene) rtcReleaseScene(e->scene);
    if (e->device) rtcReleaseDevice(e->device);
    free(e);
}

double embree_ref_build_seconds(const embree_ref *e) { return e->build_seconds; }

size_t embree_ref_bytes(const embree_ref *e) { return e->bytes > 0 ? (size_t)e->bytes : 0; }

/* raysift's own validity rule and direction scaling, from kernels/ray.h at width 1, so
   that Embree is handed exactly the rays raysift's kernels trace. */
static int prepare(const rs_rays *r, size_t i, float o[3], float d[3], float *tn, float *tf,
                   float *scale)
{
    o[0] = r->org_x[i]; o[1] = r->org_y[i]; o[2] = r->org_z[i];
    d[0] = r->dir_x[i]; d[1] = r->dir_y[i]; d[2] = r->dir_z[i];
    *tn = r->tnear[i]; *tf = r->tfar[i];
    if (!ray_valid(o[0], o[1], o[2], d[0], d[1], d[2], *tn, *tf)) return 0;
    float inv_s;
    float s = pow2_inverse_exponent(fmaxf(fabsf(d[0]), fmaxf(fabsf(d[1]), fabsf(d[2]))), &inv_s);
    for (int k = 0; k < 3; k++) d[k] *= s;
    *tn *= inv_s; /* = *tn / s */
    *tf *= inv_s;
    *scale = s;
    /* Embree requires tnear >= 0 and rejects tnear > tfar rays itself; clamp the former. */
    if (*tn < 0.0f) *tn = 0.0f;
    return 1;
}

/* Occlusion filter context: records the accepted hit of rtcOccluded1. */
typedef struct record_ctx {
    struct RTCIntersectContext ctx;
    unsigned prim;
    float t, u, v;
} record_ctx;

static void record_filter(const struct RTCFilterFunctionNArguments *a)
{
    record_ctx *rc = (record_ctx *)a->context;
    if (a->N != 1 || !a->valid[0]) return;
    /* The RTCHitN/RTCRayN accessors are C++-only; these are their documented offsets. */
    const unsigned N = a->N;
    rc->prim = ((const unsigned *)a->hit)[5 * N];
    rc->u = ((const float *)a->hit)[3 * N];
    rc->v = ((const float *)a->hit)[4 * N];
    rc->t = ((const float *)a->ray)[8 * N];
}

static void set_ray(struct RTCRay *ray, const float o[3], const float d[3], float tn, float tf)
{
    ray->org_x = o[0]; ray->org_y = o[1]; ray->org_z = o[2];
    ray->dir_x = d[0]; ray->dir_y = d[1]; ray->dir_z = d[2];
    ray->tnear = tn; ray->tfar = tf;
    ray->time = 0.0f;
    ray->mask = 0xFFFFFFFFu;
    ray->id = 0;
    ray->flags = 0;
}

static void miss(rs_hit *h) { h->t = INFINITY; h->u = h->v = 0.0f; h->prim = RS_INVALID; }

/* Single-ray calls, with the occlusion filter when recording any-hit results. */
static void trace_range_1(const embree_ref *e, const rs_rays *rays, size_t b, size_t en,
                          rs_hit *hits, int any, int record)
{
    record_ctx rc;
    rtcInitIntersectContext(&rc.ctx);
    if (any && record) rc.ctx.filter = record_filter;
    for (size_t i = b; i < en; i++) {
        float o[3], d[3], tn, tf, s;
        miss(&hits[i]);
        if (!prepare(rays, i, o, d, &tn, &tf, &s) || !(tn <= tf)) continue;
        if (any) {
            struct RTCRay ray;
            set_ray(&ray, o, d, tn, tf);
            rc.prim = RS_INVALID;
            rtcOccluded1(e->scene, &rc.ctx, &ray);
            if (ray.tfar == -INFINITY) {
                hits[i].prim = record ? rc.prim : 0;
                hits[i].t = record ? rc.t * s : 0.0f;
                hits[i].u = record ? rc.u : 0.0f;
                hits[i].v = record ? rc.v : 0.0f;
            }
        } else {
            struct RTCRayHit rh;
            set_ray(&rh.ray, o, d, tn, tf);
            rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
            rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
            rtcIntersect1(e->scene, &rc.ctx, &rh);
            if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
                hits[i].t = rh.ray.tfar * s;
                hits[i].u = rh.hit.u;
                hits[i].v = rh.hit.v;
                hits[i].prim = rh.hit.primID;
            }
        }
    }
}

/* Packets of W consecutive rays (SoA), with the coherent or incoherent flag. */
#define DEFINE_PACKET(W)                                                                          \
    static void trace_range_##W(const embree_ref *e, const rs_rays *rays, size_t b, size_t en,    \
                                rs_hit *hits, int any, int coherent)                              \
    {                                                                                             \
        struct RTCIntersectContext ctx;                                                           \
        rtcInitIntersectContext(&ctx);                                                            \
        ctx.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT                                \
                             : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;                             \
        for (size_t p = b; p < en; p += W) {                                                      \
            struct RTCRayHit##W rh;                                                               \
            int valid[W];                                                                         \
            float scale[W];                                                                       \
            for (int k = 0; k < W; k++) {                                                         \
                size_t i = p + (size_t)k;                                                         \
                float o[3] = { 0, 0, 0 }, d[3] = { 1, 0, 0 }, tn = 0, tf = 0, s = 1;              \
                valid[k] = 0;                                                                     \
                if (i < en) {                                                                     \
                    miss(&hits[i]);                                                               \
                    valid[k] = prepare(rays, i, o, d, &tn, &tf, &s) && tn <= tf ? -1 : 0;         \
                }                                                                                 \
                if (!valid[k]) { o[0] = o[1] = o[2] = 0; d[0] = 1; d[1] = d[2] = 0; tn = 0; tf = 0; } \
                scale[k] = s;                                                                     \
                rh.ray.org_x[k] = o[0]; rh.ray.org_y[k] = o[1]; rh.ray.org_z[k] = o[2];           \
                rh.ray.dir_x[k] = d[0]; rh.ray.dir_y[k] = d[1]; rh.ray.dir_z[k] = d[2];           \
                rh.ray.tnear[k] = tn; rh.ray.tfar[k] = tf; rh.ray.time[k] = 0;                    \
                rh.ray.mask[k] = 0xFFFFFFFFu; rh.ray.id[k] = (unsigned)k; rh.ray.flags[k] = 0;    \
                rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;                                       \
            }                                                                                     \
            if (any) rtcOccluded##W(valid, e->scene, &ctx, &rh.ray);                              \
            else rtcIntersect##W(valid, e->scene, &ctx, &rh);                                     \
            for (int k = 0; k < W; k++) {                                                         \
                size_t i = p + (size_t)k;                                                         \
                if (i >= en || !valid[k]) continue;                                               \
                if (any) {                                                                        \
                    if (rh.ray.tfar[k] == -INFINITY) { hits[i].prim = 0; hits[i].t = 0; }         \
                } else if (rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID) {                         \
                    hits[i].t = rh.ray.tfar[k] * scale[k];                                        \
                    hits[i].u = rh.hit.u[k];                                                      \
                    hits[i].v = rh.hit.v[k];                                                      \
                    hits[i].prim = rh.hit.primID[k];                                              \
                }                                                                                 \
            }                                                                                     \
        }                                                                                         \
    }
DEFINE_PACKET(4)
DEFINE_PACKET(8)
DEFINE_PACKET(16)

/* rtcIntersect1M / rtcOccluded1M over AoS chunks. */
static void trace_range_1M(const embree_ref *e, const rs_rays *rays, size_t b, size_t en,
                           rs_hit *hits, int any)
{
    enum { M = 256 };
    struct RTCRayHit rh[M];
    size_t idx[M];
    float scale[M];
    struct RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    size_t i = b;
    while (i < en) {
        unsigned m = 0;
        for (; i < en && m < M; i++) {
            float o[3], d[3], tn, tf, s;
            miss(&hits[i]);
            if (!prepare(rays, i, o, d, &tn, &tf, &s) || !(tn <= tf)) continue;
            set_ray(&rh[m].ray, o, d, tn, tf);
            rh[m].hit.geomID = RTC_INVALID_GEOMETRY_ID;
            idx[m] = i;
            scale[m] = s;
            m++;
        }
        if (m == 0) continue;
        if (any) rtcOccluded1M(e->scene, &ctx, &rh[0].ray, m, sizeof(struct RTCRayHit));
        else rtcIntersect1M(e->scene, &ctx, rh, m, sizeof(struct RTCRayHit));
        for (unsigned k = 0; k < m; k++) {
            rs_hit *h = &hits[idx[k]];
            if (any) {
                if (rh[k].ray.tfar == -INFINITY) { h->prim = 0; h->t = 0; }
            } else if (rh[k].hit.geomID != RTC_INVALID_GEOMETRY_ID) {
                h->t = rh[k].ray.tfar * scale[k];
                h->u = rh[k].hit.u;
                h->v = rh[k].hit.v;
                h->prim = rh[k].hit.primID;
            }
        }
    }
}

static void trace_range(const embree_ref *e, const rs_rays *rays, size_t b, size_t en,
                        rs_hit *hits, int any, embree_call call, int record)
{
    unsigned csr = _mm_getcsr();
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
    switch (call) {
    case EMBREE_4: case EMBREE_4C: trace_range_4(e, rays, b, en, hits, any, call == EMBREE_4C); break;
    case EMBREE_8: case EMBREE_8C: trace_range_8(e, rays, b, en, hits, any, call == EMBREE_8C); break;
    case EMBREE_16: case EMBREE_16C: trace_range_16(e, rays, b, en, hits, any, call == EMBREE_16C); break;
    case EMBREE_1M: trace_range_1M(e, rays, b, en, hits, any); break;
    default: trace_range_1(e, rays, b, en, hits, any, record); break;
    }
    _mm_setcsr(csr);
}

void embree_ref_trace(const embree_ref *e, const rs_rays *rays, size_t n, rs_hit *hits, int any,
                      embree_call call, unsigned threads)
{
    const size_t chunk = 1024; /* a multiple of every packet width */
    if (threads > 1 && n > chunk) {
        long nchunks = (long)((n + chunk - 1) / chunk);
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
        for (long c = 0; c < nchunks; c++) {
            size_t b = (size_t)c * chunk, en = b + chunk < n ? b + chunk : n;
            trace_range(e, rays, b, en, hits, any, call, e->record_any);
        }
    } else {
        trace_range(e, rays, 0, n, hits, any, call, e->record_any);
    }
}
