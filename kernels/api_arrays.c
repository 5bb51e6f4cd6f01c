/* rs_trace_arrays: rays given by element type and byte strides (numpy's (n, 3) arrays, an
 * array of ray structs), read in place. The kernels read structure-of-arrays rays a W-wide
 * load at a time (ray.h), so the rays are transposed into the eight float arrays of one
 * chunk at a time (2^20 rays, 32 MiB at most; over the call's threads) and that chunk is
 * traced by the SoA entry point: the answers are the SoA call's on the same rays. */
#include <stdlib.h>
#include <string.h>

#include "kernels.h"

/* Rays per chunk: 2^20, a multiple of every packet width and of the 1,024-ray chunks the
   threads take (api.c), so packets and streams of a chunk are those of the SoA call on it. */
#define ARRAYS_CHUNK ((size_t)1 << 20)

/* Value k of element i of an array at base with byte stride, as a float. */
static inline float value(const void *base, ptrdiff_t stride, size_t i, int k, rs_real type)
{
    const char *p = (const char *)base + (ptrdiff_t)i * stride;
    if (type == RS_REAL_FLOAT64) return (float)((const double *)(const void *)p)[k];
    return ((const float *)(const void *)p)[k];
}

/* Rays [b, b + m) of r into the SoA arrays a[0..7] (each m floats). */
static void transpose(const rs_ray_arrays *r, size_t b, size_t m, float *const a[8], unsigned threads)
{
    const float tn0 = r->tnear ? value(r->tnear, 0, 0, 0, r->type) : 0.0f;
    const float tf0 = r->tfar ? value(r->tfar, 0, 0, 0, r->type) : __builtin_inff();
#pragma omp parallel for num_threads(threads) schedule(static) if (threads > 1 && m >= 65536)
    for (size_t i = 0; i < m; i++) {
        for (int k = 0; k < 3; k++) {
            a[k][i] = value(r->org, r->org_stride, b + i, k, r->type);
            a[3 + k][i] = value(r->dir, r->dir_stride, b + i, k, r->type);
        }
        a[6][i] = r->tnear && r->tnear_stride ? value(r->tnear, r->tnear_stride, b + i, 0, r->type) : tn0;
        a[7][i] = r->tfar && r->tfar_stride ? value(r->tfar, r->tfar_stride, b + i, 0, r->type) : tf0;
    }
}

rs_status rs_trace_arrays(const rs_scene *s, const rs_ray_arrays *r, size_t n, rs_query query, size_t max_hits,
                          rs_hit *hits, uint32_t *counts, unsigned flags, const rs_options *opt)
{
    if (!s || !r || (r->type != RS_REAL_FLOAT32 && r->type != RS_REAL_FLOAT64) ||
        (query != RS_QUERY_CLOSEST && query != RS_QUERY_ANY && query != RS_QUERY_ALL))
        return RS_ERR_ARGUMENT;
    if (query == RS_QUERY_ALL) {
        if (n > 0 && (!counts || (max_hits > 0 && !hits))) return RS_ERR_ARGUMENT;
        if (max_hits > 0 && n > SIZE_MAX / max_hits / sizeof(rs_hit)) return RS_ERR_ARGUMENT;
    } else if (n > 0 && !hits) {
        return RS_ERR_ARGUMENT;
    }
    if (n > 0 && (!r->org || !r->dir)) return RS_ERR_ARGUMENT;
    const unsigned threads = opt && opt->threads > 1 ? opt->threads : 1;
    const size_t cap = n < ARRAYS_CHUNK ? n : ARRAYS_CHUNK;
    float *buf = malloc((cap ? cap : 1) * 8 * sizeof(float));
    if (!buf) return RS_ERR_NO_MEMORY;
    rs_status st = RS_OK;
    size_t b = 0;
    do { /* once for n = 0 too: the SoA call checks the options */
        const size_t m = n - b < cap ? n - b : cap;
        float *a[8];
        for (int k = 0; k < 8; k++) a[k] = buf + (size_t)k * m;
        transpose(r, b, m, a, threads);
        const rs_rays soa = { a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7] };
        if (query == RS_QUERY_CLOSEST) st = rs_trace_closest(s, &soa, m, hits ? hits + b : NULL, opt);
        else if (query == RS_QUERY_ANY) st = rs_trace_any(s, &soa, m, hits ? hits + b : NULL, opt);
        else st = rs_trace_all(s, &soa, m, max_hits, max_hits ? hits + b * max_hits : NULL,
                               counts ? counts + b : NULL, flags, opt);
        b += m;
    } while (st == RS_OK && b < n);
    free(buf);
    return st;
}
