/* What the public entry points share across their files: api.c (closest and any hit, the
 * arrays call) and api_all.c (every hit: rs_trace_all, its list form, crossings, points
 * inside). Internal to the library. */
#ifndef RS_API_H
#define RS_API_H

#include <math.h>

#include "kernels.h"
#include "ray_source.h"

/* The caller's options (NULL: defaults) into *o; RS_ERR_ARGUMENT if they name an unknown
   kernel, test or width. */
rs_status rs_options_resolve(const rs_options *opt, rs_options *o);

/* 1 for the kernels that walk a wide tree (built lazily, per width). */
static inline int rs_kernel_is_wide(rs_kernel k) { return k == RS_KERNEL_WIDE || k == RS_KERNEL_WIDE_PACKET; }

/* The rays of a stream when a call's n rays go in streams of equal size (the last up to
   one ray per stream shorter), as few as max_stream allows, their number rounded up to a
   multiple of the threads, which take whole streams: full streams and a short last one
   left a thread idle at the end (docs/performance.md). At least 1. */
static inline size_t rs_stream_rays(size_t n, size_t max_stream, unsigned threads)
{
    const size_t t = threads > 1 ? threads : 1;
    size_t k = n > 0 ? (n - 1) / max_stream + 1 : 1;
    k = (k + t - 1) / t * t;
    const size_t rays = (n + k - 1) / k;
    return rays ? rays : 1;
}

/* 1 when the arrays call's rays r have a known element type and its shift (NULL: none)
   is finite: what every entry point taking rs_ray_arrays checks first. */
static inline int rs_arrays_ok(const rs_ray_arrays *r, const double *shift)
{
    return r && (r->type == RS_REAL_FLOAT32 || r->type == RS_REAL_FLOAT64) &&
           (!shift || (isfinite(shift[0]) && isfinite(shift[1]) && isfinite(shift[2])));
}

/* rs_trace_all on any ray source (rs_trace_arrays' RS_QUERY_ALL). */
rs_status rs_all_hits_source(const rs_scene *s, const ray_source *src, size_t n, size_t max_hits, rs_hit *hits,
                             uint32_t *counts, unsigned flags, const rs_options *opt);

#endif /* RS_API_H */
