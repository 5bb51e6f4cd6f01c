/* Where a trace call's rays come from: the caller's eight SoA float arrays (rs_rays), read
 * by the kernels directly, or rs_ray_arrays (element type and byte strides: numpy's (n, 3)
 * arrays, an array of ray structs), which the kernels cannot load a W-wide vector at a
 * time, so each thread transposes the chunk it is about to trace into SoA arrays of its
 * own (32 bytes per ray of the chunk) and traces that: the same rays in the same streams
 * and packets, so the same answers, bit for bit, as the SoA call (tests/test_arrays). */
#ifndef RS_RAY_SOURCE_H
#define RS_RAY_SOURCE_H

#include <stddef.h>
#include <stdlib.h>

#include "raysift.h"

typedef struct ray_source {
    const rs_rays *soa;         /* one of the two is set */
    const rs_ray_arrays *arrays;
    const double *shift;        /* arrays only: NULL, or the 3 values subtracted from every
                                   origin in double before rounding (rs_trace_arrays_shifted) */
} ray_source;

/* Floats of SoA workspace per ray of a chunk, for a ray_source with arrays. */
#define RS_SOURCE_FLOATS_PER_RAY 8

/* Value k of element i of an array at base with byte stride, as a float (float64:
   rounded to nearest). */
static inline float source_value(const void *base, ptrdiff_t stride, size_t i, int k, rs_real type)
{
    const char *p = (const char *)base + (ptrdiff_t)i * stride;
    if (type == RS_REAL_FLOAT64) return (float)((const double *)(const void *)p)[k];
    return ((const float *)(const void *)p)[k];
}

/* Component k of elements [b, b + m) of an array (byte stride) into out[0..m): the
   stream set-up of a chunk, one SPMD loop per element type (strided loads, a float64 one
   rounded to nearest by the conversion: the same float as source_value gives). */
static inline void source_component(const void *base, ptrdiff_t stride, size_t b, size_t m, int k, rs_real type,
                                    float *out)
{
    const char *p = (const char *)base + (ptrdiff_t)b * stride + (ptrdiff_t)k * (type == RS_REAL_FLOAT64 ? 8 : 4);
    if (type == RS_REAL_FLOAT64) {
#pragma omp simd
        for (size_t i = 0; i < m; i++) out[i] = (float)*(const double *)(const void *)(p + (ptrdiff_t)i * stride);
    } else {
#pragma omp simd
        for (size_t i = 0; i < m; i++) out[i] = *(const float *)(const void *)(p + (ptrdiff_t)i * stride);
    }
}

/* Component k of elements [b, b + m) of an array, less shift, as source_component: the
   difference in double (a float32 element widened exactly), then rounded to nearest, so
   the float of (x - shift) computed in double and rounded, as numpy's (o - shift) in
   float64 cast to float32 gives it. */
static inline void source_component_shifted(const void *base, ptrdiff_t stride, size_t b, size_t m, int k,
                                            rs_real type, double shift, float *out)
{
    const char *p = (const char *)base + (ptrdiff_t)b * stride + (ptrdiff_t)k * (type == RS_REAL_FLOAT64 ? 8 : 4);
    if (type == RS_REAL_FLOAT64) {
#pragma omp simd
        for (size_t i = 0; i < m; i++) out[i] = (float)(*(const double *)(const void *)(p + (ptrdiff_t)i * stride) - shift);
    } else {
#pragma omp simd
        for (size_t i = 0; i < m; i++)
            out[i] = (float)((double)*(const float *)(const void *)(p + (ptrdiff_t)i * stride) - shift);
    }
}

/* Rays [b, b + m) of r (origins less shift[], when shift is not NULL) as SoA arrays in
   buf (8 * m floats): *out views them as rays 0..m-1. */
static inline void source_transpose(const rs_ray_arrays *r, const double *shift, size_t b, size_t m, float *buf,
                                    rs_rays *out)
{
    float *a[8];
    for (int k = 0; k < 8; k++) a[k] = buf + (size_t)k * m;
    for (int k = 0; k < 3; k++) {
        if (shift) source_component_shifted(r->org, r->org_stride, b, m, k, r->type, shift[k], a[k]);
        else source_component(r->org, r->org_stride, b, m, k, r->type, a[k]);
        source_component(r->dir, r->dir_stride, b, m, k, r->type, a[3 + k]);
    }
    const float tn0 = r->tnear ? source_value(r->tnear, 0, 0, 0, r->type) : 0.0f;
    const float tf0 = r->tfar ? source_value(r->tfar, 0, 0, 0, r->type) : __builtin_inff();
    if (r->tnear && r->tnear_stride) source_component(r->tnear, r->tnear_stride, b, m, 0, r->type, a[6]);
    else
        for (size_t i = 0; i < m; i++) a[6][i] = tn0;
    if (r->tfar && r->tfar_stride) source_component(r->tfar, r->tfar_stride, b, m, 0, r->type, a[7]);
    else
        for (size_t i = 0; i < m; i++) a[7][i] = tf0;
    *out = (rs_rays){ a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7] };
}

/* 1 when every array of r is there. */
static inline int rays_ok(const rs_rays *r)
{
    return r && r->org_x && r->org_y && r->org_z && r->dir_x && r->dir_y && r->dir_z && r->tnear && r->tfar;
}

/* 1 when the rays of src can be read. */
static inline int source_ok(const ray_source *src)
{
    if (src->soa) return rays_ok(src->soa);
    return src->arrays->org && src->arrays->dir;
}

/* Workspace for a source's chunks: none for SoA rays, else one chunk's SoA arrays per
   thread (ray_source.h). 0, or -1 when out of memory. */
static inline int source_buffers(const ray_source *src, size_t chunk, size_t threads, float **buf)
{
    *buf = NULL;
    if (src->soa) return 0;
    *buf = malloc(chunk * threads * RS_SOURCE_FLOATS_PER_RAY * sizeof(float));
    return *buf ? 0 : -1;
}

/* Rays [b, e) of src as SoA arrays: src's own, where ray b is *first = b, or the chunk
   transposed into buf (*tmp), where it is *first = 0. */
static inline const rs_rays *source_chunk(const ray_source *src, size_t b, size_t e, float *buf, rs_rays *tmp, size_t *first)
{
    if (src->soa) { *first = b; return src->soa; }
    source_transpose(src->arrays, src->shift, b, e - b, buf, tmp);
    *first = 0;
    return tmp;
}

#endif /* RS_RAY_SOURCE_H */
