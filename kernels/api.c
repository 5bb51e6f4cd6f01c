/* The public trace entry points: validate arguments, resolve options, split the rays
 * over OpenMP threads when asked, and dispatch to a kernel. */
#include "scene.h"

void rs_options_default(rs_options *opt)
{
    opt->isect = RS_ISECT_WATERTIGHT;
    opt->robust_bounds = 1;
    opt->kernel = RS_KERNEL_SCALAR;
    opt->width = 8;
    opt->stream_size = 65536;
    opt->threads = 1;
}

typedef void (*kernel_fn)(const rs_scene *, const rs_rays *, size_t, size_t, rs_hit *,
                          const rs_trace_cfg *);

static rs_status trace(const rs_scene *s, const rs_rays *rays, size_t n, rs_hit *hits,
                       const rs_options *opt, int any)
{
    if (!s || !rays || (n > 0 && !hits)) return RS_ERR_ARGUMENT;
    if (n > 0 && (!rays->org_x || !rays->org_y || !rays->org_z || !rays->dir_x || !rays->dir_y ||
                  !rays->dir_z || !rays->tnear || !rays->tfar))
        return RS_ERR_ARGUMENT;
    rs_options o;
    rs_options_default(&o);
    if (opt) o = *opt;
    if ((o.isect != RS_ISECT_WATERTIGHT && o.isect != RS_ISECT_MOLLER_TRUMBORE) ||
        (o.width != 4 && o.width != 8 && o.width != 16))
        return RS_ERR_ARGUMENT;
    kernel_fn fn;
    switch (o.kernel) {
    case RS_KERNEL_SCALAR: fn = any ? rs_scalar_any_w1 : rs_scalar_closest_w1; break;
    default: return RS_ERR_ARGUMENT;
    }
    rs_trace_cfg cfg = { (int)o.isect, o.robust_bounds != 0 };
    if (o.threads > 1 && n > 4096) {
        const size_t chunk = 1024;
        long nchunks = (long)((n + chunk - 1) / chunk);
#pragma omp parallel for schedule(dynamic, 1) num_threads(o.threads)
        for (long c = 0; c < nchunks; c++) {
            size_t b = (size_t)c * chunk, e = b + chunk < n ? b + chunk : n;
            fn(s, rays, b, e, hits, &cfg);
        }
    } else {
        fn(s, rays, 0, n, hits, &cfg);
    }
    return RS_OK;
}

rs_status rs_trace_closest(const rs_scene *s, const rs_rays *rays, size_t n, rs_hit *hits,
                           const rs_options *opt)
{
    return trace(s, rays, n, hits, opt, 0);
}

rs_status rs_trace_any(const rs_scene *s, const rs_rays *rays, size_t n, rs_hit *hits,
                       const rs_options *opt)
{
    return trace(s, rays, n, hits, opt, 1);
}
