/* The loop over the streams of a call, shared by the stream kernels (stream.c, wide.c):
 * one workspace per call, each stream set up, walked by the kernel's trace_stream, and
 * written back; and the macro that makes a kernel's entry points from its trace_stream.
 * A stream kernel includes this one header: the stages it brings are
 *   workspace.h   the workspace's named layout and record operations
 *   setup.h       rays into records (and the first substream)
 *   leaf_stage.h  substreams against leaves (W rays at a time, or ray/triangle pairs)
 *   write_hits.h  the best hits back to the caller's records */
#ifndef RS_TRACE_STREAMS_H
#define RS_TRACE_STREAMS_H

#include "leaf_stage.h"
#include "share.h"
#include "setup.h"
#include "workspace.h"
#include "write_hits.h"

/* Traces the stream of rays [b, b+n) (set up into w by the callee); 0, or -1 if memory
   ran out. */
typedef int (*stream_trace_fn)(stream_ws *w, const rs_scene *s, const rs_rays *rays, size_t b,
                               size_t n, rs_hit *hits, const rs_trace_cfg *cfg, int any, rs_stats *st);

/* Runs the streams of [begin, end). Without memory for a workspace of the stream size,
   streams of a quarter, a sixteenth... down to 256 rays; where even that fails (or a
   stream's set-up does), the rest goes one ray at a time allocating nothing, with the same
   records: the scalar reference kernel on the binary tree (the binary kernels' call holds
   it), or the wide tree's nearest-hit walk (rs_nearest_wide: the wide kernel's call holds
   no binary tree, and building one then would take memory that just ran out). For any hit
   that walk writes the closest hit, which is an any-hit record too. */
#define NEAREST_WIDE_(W) rs_nearest_wide_w##W
#define NEAREST_WIDE(W) NEAREST_WIDE_(W)
static void run_streams(const rs_scene *s, const rs_rays *rays, size_t begin, size_t end,
                        rs_hit *hits, const rs_trace_cfg *cfg, int any, rs_stats *st,
                        stream_trace_fn trace_stream)
{
    size_t ss = cfg->stream_size ? cfg->stream_size : RS_STREAM_SIZE_DEFAULT;
    if (ss > end - begin) ss = end - begin;
    stream_ws w;
    int ok = ss > 0 && ws_init(&w, ss) == 0;
    while (!ok && ss > 256) {
        ws_free(&w);
        ss = ss / 4 > 256 ? ss / 4 : 256;
        ok = ws_init(&w, ss) == 0;
    }
    if (ok && cfg->share) { /* a pool the call's threads used before (warm), if one is kept */
        size_t cap;
        int32_t *p = rs_share_take_pool(cfg->share, &cap, 1);
        if (p && cap >= w.pool_cap) {
            free(w.pool); /* never touched */
            w.pool = p;
            w.pool_cap = cap;
        } else {
            rs_share_put_pool(cfg->share, p, cap);
        }
    }
    size_t b = begin;
    while (ok && b < end) {
        size_t n = end - b < ss ? end - b : ss;
        if (trace_stream(&w, s, rays, b, n, hits, cfg, any, st) != 0) break;
        RS_COUNT(st, rays, n);
        b += n;
    }
    if (ss > 0) {
        /* with the call's share, the pool (warm) is kept for a gift's substreams */
        if (cfg->share) {
            rs_share_put_pool(cfg->share, w.pool, w.pool_cap);
            w.pool = NULL;
        }
        ws_free(&w);
    }
    if (b < end && cfg->nodes) {
        if (any) rs_scalar_any_w1(s, rays, b, end, hits, cfg, NULL);
        else rs_scalar_closest_w1(s, rays, b, end, hits, cfg, NULL);
    } else if (b < end) { /* a tree of arity RS_W, or none (no triangle: every ray misses) */
        NEAREST_WIDE(RS_W)(s, cfg->wide, rays, b, end, hits, cfg->robust, cfg->isect == RS_ISECT_MOLLER_TRUMBORE);
    }
}

/* The entry points of a stream kernel whose static trace_stream traces one stream. */
#define RS_DEFINE_STREAM_KERNEL(kind)                                                              \
    static void run(const rs_scene *s, const rs_rays *rays, size_t begin, size_t end,              \
                    rs_hit *hits, const rs_trace_cfg *cfg, int any, rs_stats *st)                 \
    {                                                                                            \
        run_streams(s, rays, begin, end, hits, cfg, any, st, trace_stream);                      \
    }                                                                                            \
    RS_DEFINE_ENTRY_POINTS(kind)


#endif /* RS_TRACE_STREAMS_H */
