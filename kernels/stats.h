/* SIMD-efficiency and work counters, behind one compile-time switch.
 *
 * Each kernel source is compiled twice per width: plainly, and with -DRS_STATS (symbols
 * suffixed "s", e.g. rs_stream_closest_w16s). RS_COUNT(...) expands to nothing in the
 * plain build, so the kernels that run by default carry no counting code. The counted
 * build is chosen when the caller passes an rs_stats to the options.
 *
 * Definitions (docs/performance.md): a W-wide ray/box operation issues W lanes; a lane is
 * active when it carries a ray of the packet's active mask (packets) or of the substream
 * (streams). Traversal efficiency = box_active / box_issued; intersection efficiency =
 * tri_active / tri_issued. Per-ray work: box_active, tri_active and nodes_active summed
 * over rays (divide by rays).
 */
#ifndef RS_STATS_H
#define RS_STATS_H

#include "raysift.h"

#ifdef RS_STATS
#define RS_STATS_SUFFIX s
#define RS_COUNT(st, field, value) ((st)->field += (uint64_t)(value))
#else
#define RS_STATS_SUFFIX
#define RS_COUNT(st, field, value) ((void)0)
#endif

#define RS_CAT3_(a, b, c) a##_w##b##c
#define RS_CAT3(a, b, c) RS_CAT3_(a, b, c)
/* Kernel entry names: width and stats variant, e.g. rs_packet_any_w8s. */
#define RS_KFN(name) RS_CAT3(name, RS_W, RS_STATS_SUFFIX)

/* The two exported entry points of a SIMD kernel, around its static
   run(s, rays, begin, end, hits, cfg, any, st). */
#define RS_DEFINE_ENTRY_POINTS(kind)                                                              \
    void RS_KFN(rs_##kind##_closest)(const rs_scene *s, const rs_rays *rays, size_t begin,       \
                                     size_t end, rs_hit *hits, const rs_trace_cfg *cfg,          \
                                     rs_stats *st)                                               \
    {                                                                                            \
        run(s, rays, begin, end, hits, cfg, 0, st);                                              \
    }                                                                                            \
    void RS_KFN(rs_##kind##_any)(const rs_scene *s, const rs_rays *rays, size_t begin,           \
                                 size_t end, rs_hit *hits, const rs_trace_cfg *cfg, rs_stats *st) \
    {                                                                                            \
        run(s, rays, begin, end, hits, cfg, 1, st);                                              \
    }

#endif /* RS_STATS_H */
