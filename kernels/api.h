/* What the public entry points share across their files: api.c (closest and any hit, the
 * arrays call) and api_all.c (every hit: rs_trace_all, its list form, crossings, points
 * inside). Internal to the library. */
#ifndef RS_API_H
#define RS_API_H

#include "kernels.h"
#include "ray_source.h"

/* The caller's options (NULL: defaults) into *o; RS_ERR_ARGUMENT if they name an unknown
   kernel, test or width. */
rs_status rs_options_resolve(const rs_options *opt, rs_options *o);

/* 1 for the kernels that walk a wide tree (built lazily, per width). */
static inline int rs_kernel_is_wide(rs_kernel k) { return k == RS_KERNEL_WIDE || k == RS_KERNEL_WIDE_PACKET; }

/* rs_trace_all on any ray source (rs_trace_arrays' RS_QUERY_ALL). */
rs_status rs_all_hits_source(const rs_scene *s, const ray_source *src, size_t n, size_t max_hits, rs_hit *hits,
                             uint32_t *counts, unsigned flags, const rs_options *opt);

#endif /* RS_API_H */
