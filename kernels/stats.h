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

/* RS_COUNT(st, field, value): adds value to the counter in the counting build; in the
   plain build it only names st and value (so that neither is left unused), which the
   compiler drops. */
#ifdef RS_STATS
#define RS_STATS_SUFFIX s
#define RS_COUNT(st, field, value) ((st)->field += (uint64_t)(value))
#else
#define RS_STATS_SUFFIX
#define RS_COUNT(st, field, value) ((void)(st), (void)(value))
#endif

#define RS_SYM_(a, b, c) a##_w##b##c
#define RS_SYM2_(a, b, c) RS_SYM_(a, b, c)
/* The name of a symbol of this build (kernels.h): name_w<RS_W>, with "s" in the counting
   build, e.g. RS_SYM(rs_packet_any) is rs_packet_any_w8s in the counting build at W = 8. */
#define RS_SYM(name) RS_SYM2_(name, RS_W, RS_STATS_SUFFIX)

/* The two exported entry points of a SIMD kernel, around its static
   run(s, rays, begin, end, hits, cfg, any, st). */
#define RS_DEFINE_ENTRY_POINTS(kind)                                                              \
    void RS_SYM(rs_##kind##_closest)(const rs_scene *s, const rs_rays *rays, size_t begin,       \
                                     size_t end, rs_hit *hits, const rs_trace_cfg *cfg,          \
                                     rs_stats *st)                                               \
    {                                                                                            \
        run(s, rays, begin, end, hits, cfg, 0, st);                                              \
    }                                                                                            \
    void RS_SYM(rs_##kind##_any)(const rs_scene *s, const rs_rays *rays, size_t begin,           \
                                 size_t end, rs_hit *hits, const rs_trace_cfg *cfg, rs_stats *st) \
    {                                                                                            \
        run(s, rays, begin, end, hits, cfg, 1, st);                                              \
    }

#endif /* RS_STATS_H */
