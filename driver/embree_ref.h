/* Embree 3 backend: the same triangles in an Embree scene, traced behind the same
 * interface as the raysift kernels. Embree is the yardstick, not the oracle. */
#ifndef RS_EMBREE_REF_H
#define RS_EMBREE_REF_H

#include <stddef.h>
#include "raysift.h"

typedef struct embree_ref embree_ref;

/* Which Embree call traces the rays. */
typedef enum embree_call {
    EMBREE_1 = 0,      /* rtcIntersect1 / rtcOccluded1 per ray */
    EMBREE_4, EMBREE_8, EMBREE_16, /* packets of consecutive rays, incoherent flag */
    EMBREE_4C, EMBREE_8C, EMBREE_16C, /* the same with the coherent flag */
    EMBREE_1M,         /* rtcIntersect1M / rtcOccluded1M over chunks of rays */
    EMBREE_CALL_COUNT
} embree_call;

/* Name of a call ("1", "16c", "1M", ...) and the reverse lookup (-1 if unknown). */
const char *embree_call_name(embree_call c);
int embree_call_parse(const char *s);

/* Builds the Embree scene from positions/indices (same contract as rs_mesh: triangles with
   out-of-range indices or non-finite vertices become empty). robust selects
   RTC_SCENE_FLAG_ROBUST. record_any enables the context filter that lets any-hit queries
   report their triangle (RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION; leave it off for timing).
   Returns NULL with a reason in err. */
embree_ref *embree_ref_create(const rs_mesh *mesh, int robust, int record_any, unsigned threads,
                              char *err, size_t errlen);
void embree_ref_destroy(embree_ref *e);
/* Wall time of rtcCommitScene. */
double embree_ref_build_seconds(const embree_ref *e);
/* Bytes Embree holds for the scene (geometry buffers and BVH), from its memory monitor. */
size_t embree_ref_bytes(const embree_ref *e);
/* The Embree version string and the ISA it reports. */
const char *embree_ref_version(void);

/* The validated path (for correctness: `raysift trace --kernel embree`, the tests, the error
   study; never timed against raysift). Traces n rays like rs_trace_closest (any = 0) or rs_trace_any (any = 1), writing the same
   hit records (Embree's u, v; prim = primID). Invalid rays (raysift's definition) are misses
   and are never handed to Embree; negative tnear is clamped to 0 (Embree requires >= 0).
   With any = 1, a scene made with record_any and call EMBREE_1, an occlusion filter records
   the hit triangle; otherwise an any-hit reports prim 0, t 0 for a hit (timing only).
   threads > 1 splits the rays over OpenMP threads. */
void embree_ref_trace(const embree_ref *e, const rs_rays *rays, size_t n, rs_hit *hits, int any,
                      embree_call call, unsigned threads);

/* The timed yardstick (embree_plain.c): Embree as a competent user calls it. The timed
   work is only: fill Embree's ray structs from rays (a valid mask only for a partial last
   packet), call, copy the answer out: closest hit t = tfar, u, v, prim = primID, a miss the
   miss record; any hit (plain rtcOccluded, no filter) prim 0, t 0 on a hit. The rays are
   handed over as they are: each must be fit for Embree (embree_plain_first_unfit).
   threads > 1: an OpenMP team of that many threads takes chunks of 1,024 rays
   dynamically, as rs_trace_* does for its packet kernels. pack_only: the same loop with the Embree
   call left out, for the report's packing-cost self-check (hits are then meaningless). */
void embree_plain_trace(const embree_ref *e, const rs_rays *rays, size_t n, rs_hit *hits, int any,
                        embree_call call, unsigned threads, int pack_only);

/* Index of the first ray Debian's asserting Embree build must not be handed (a NaN or Inf
   in origin or direction, a coordinate beyond 1e18, max |direction| below 1e-18, tnear
   negative, NaN or infinite, tfar NaN), or n when every ray is fit. O(n); call it once,
   outside any timing. */
size_t embree_plain_first_unfit(const rs_rays *rays, size_t n);

#endif /* RS_EMBREE_REF_H */
