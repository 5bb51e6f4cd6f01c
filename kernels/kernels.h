/* The kernels the library is built with, and what every kernel entry point shares: the
 * resolved trace options (rs_trace_cfg), the entry-point type, the one list of kernels x
 * widths that generates their declarations here and the dispatch table in api.c, and the
 * miss record.
 *
 * Instantiation (sleef-style): a kernel source is compiled once per width W with
 * -DRS_W=W, and once more per width with -DRS_STATS (stats.h); RS_SYM(name) names a
 * symbol of that build: name_w<W>, with the suffix "s" in the counting build. The entry
 * points of kind K at width W are therefore (RS_KERNEL_LIST below; each also with "s"):
 *   rs_scalar_closest_w1 rs_scalar_any_w1 rs_stream_closest_w4 rs_stream_any_w4
 *   rs_stream_closest_w8 rs_stream_any_w8 rs_stream_closest_w16 rs_stream_any_w16
 *   rs_packet_closest_w4 rs_packet_any_w4 rs_packet_closest_w8 rs_packet_any_w8
 *   rs_packet_closest_w16 rs_packet_any_w16 rs_wide_closest_w4 rs_wide_any_w4
 *   rs_wide_closest_w8 rs_wide_any_w8 rs_wide_closest_w16 rs_wide_any_w16
 *   rs_wide_packet_closest_w4 rs_wide_packet_any_w4
 *   rs_wide_packet_closest_w8 rs_wide_packet_any_w8
 *   rs_wide_packet_closest_w16 rs_wide_packet_any_w16
 * and, for the tests, rs_filter_check_w4/8/16 and rs_filter_has_hw_w4/8/16
 * (trace/filter_check.c), and for the bench rs_filter_box_vec_w4/8/16 and
 * rs_filter_box_omp_w4/8/16 (trace/filter_omp.c), and for the tests rs_frustum_check_w4
 * rs_frustum_check_w8 rs_frustum_check_w16 and rs_frustum_cull_check_w4/8/16
 * (trace/frustum_check.c). tests/test_exports
 * checks that the library defines exactly these.
 */
#ifndef RS_KERNELS_H
#define RS_KERNELS_H

#include "big_alloc.h"
#include "scene.h"

/* What a kernel needs to know from rs_options, resolved and validated by api.c. */
typedef struct rs_trace_cfg {
    int isect;              /* rs_isect */
    int robust;             /* Ize bounds on/off */
    size_t stream_size;     /* rays per stream (stream and wide kernels) */
    size_t single_below;    /* wide kernel: substreams smaller than this go one ray at a time */
    const rs_node *nodes;   /* binary kernels: the binary tree (NULL: no triangle) */
    const rs_wbvh *wide;    /* wide kernels: the tree of arity W */
    struct rs_share *share; /* the call's work sharing between threads (share.h), or NULL */
} rs_trace_cfg;

/* Every kernel entry point: traces rays [begin, end), writing hits[begin, end); st is
   NULL for the plain variants and the thread's counters for the counting ones. */
typedef void (*rs_kernel_fn)(const rs_scene *s, const rs_rays *rays, size_t begin, size_t end,
                             rs_hit *hits, const rs_trace_cfg *cfg, rs_stats *st);

/* Every kernel kind and width: X(kind, W). */
#define RS_KERNEL_LIST(X)                                                                         \
    X(scalar, 1)                                                                                  \
    X(stream, 4) X(stream, 8) X(stream, 16)                                                       \
    X(packet, 4) X(packet, 8) X(packet, 16)                                                       \
    X(wide, 4) X(wide, 8) X(wide, 16)                                                             \
    X(wide_packet, 4) X(wide_packet, 8) X(wide_packet, 16)

/* The symbol names of kind K at width W: closest and any hit, plain and counting. */
#define RS_KERNEL_SYM(kind, W, query, suffix) rs_##kind##_##query##_w##W##suffix

#define RS_DECLARE_KERNEL_(kind, W)                                                               \
    void RS_KERNEL_SYM(kind, W, closest, )(const rs_scene *, const rs_rays *, size_t, size_t,    \
                                           rs_hit *, const rs_trace_cfg *, rs_stats *);          \
    void RS_KERNEL_SYM(kind, W, any, )(const rs_scene *, const rs_rays *, size_t, size_t,        \
                                       rs_hit *, const rs_trace_cfg *, rs_stats *);              \
    void RS_KERNEL_SYM(kind, W, closest, s)(const rs_scene *, const rs_rays *, size_t, size_t,   \
                                            rs_hit *, const rs_trace_cfg *, rs_stats *);         \
    void RS_KERNEL_SYM(kind, W, any, s)(const rs_scene *, const rs_rays *, size_t, size_t,       \
                                        rs_hit *, const rs_trace_cfg *, rs_stats *);
RS_KERNEL_LIST(RS_DECLARE_KERNEL_)

/* Writes the miss record. */
static inline void rs_hit_miss(rs_hit *h)
{
    h->t = __builtin_inff();
    h->u = 0.0f;
    h->v = 0.0f;
    h->prim = RS_INVALID;
}

/* Every hit of rays [begin, end) over the binary tree nodes (trace/all.c, W = 1): ray i's
   nearest max_hits hits by t (ties by prim) into hits[i * max_hits ...] (hits may be NULL
   when max_hits is 0), the rest of its slots miss records, its total into counts[i]; with
   the plain watertight test, Moller-Trumbore (mt) or the exactly-once rule (once). */
void rs_all_hits_w1(const rs_scene *s, const rs_node *nodes, const rs_rays *rays, size_t begin, size_t end,
                    size_t max_hits, rs_hit *hits, uint32_t *counts, int robust, int mt, int once);

/* The same over the wide tree of arity W (trace/all_wide.c, one per width): the same
   records, bit for bit, one ray against W child boxes at a time. */
#define RS_DECLARE_ALL_WIDE_(W)                                                                  \
    void rs_all_hits_wide_w##W(const rs_scene *s, const rs_wbvh *tree, const rs_rays *rays, size_t begin, \
                               size_t end, size_t max_hits, rs_hit *hits, uint32_t *counts, int robust,  \
                               int mt, int once);
RS_DECLARE_ALL_WIDE_(4)
RS_DECLARE_ALL_WIDE_(8)
RS_DECLARE_ALL_WIDE_(16)

/* The closest hit of rays [begin, end) over the wide tree of arity W (trace/all_wide.c,
   one per width), allocating nothing: the all-hits walk above keeping the nearest hit by
   the closest hit's tie rule, so the records are the closest-hit kernels', bit for bit.
   Every box the ray's segment meets is entered (none culled by the best hit so far): the
   stream kernels' last resort where memory ran out (trace/streams.h), not a fast path. */
#define RS_DECLARE_NEAREST_WIDE_(W)                                                              \
    void rs_nearest_wide_w##W(const rs_scene *s, const rs_wbvh *tree, const rs_rays *rays, size_t begin, \
                              size_t end, rs_hit *hits, int robust, int mt);
RS_DECLARE_NEAREST_WIDE_(4)
RS_DECLARE_NEAREST_WIDE_(8)
RS_DECLARE_NEAREST_WIDE_(16)

/* The same by stream filtering over the wide tree of arity W (trace/all_stream.c, one per
   width): streams of stream_size rays (0: the default), W rays against a child box at a
   time; the same records, bit for bit. */
#define RS_DECLARE_ALL_STREAM_(W)                                                                \
    void rs_all_hits_stream_w##W(const rs_scene *s, const rs_wbvh *tree, const rs_rays *rays, size_t begin, \
                                 size_t end, size_t max_hits, rs_hit *hits, uint32_t *counts, int robust,  \
                                 int mt, int once, size_t stream_size);
RS_DECLARE_ALL_STREAM_(4)
RS_DECLARE_ALL_STREAM_(8)
RS_DECLARE_ALL_STREAM_(16)

/* Records appended in order, in memory that grows (rs_trace_all_list's). */
typedef struct rs_hit_buf {
    rs_hit *h;
    size_t size, cap;
} rs_hit_buf;

/* Room for `more` records past b->size; 0 when out of memory (b unchanged). api_all.c. */
int rs_hit_buf_reserve(rs_hit_buf *b, size_t more);

/* The stream walk for rs_trace_all_list (trace/all_stream.c, one per width): rays [begin,
   end)'s totals into counts[begin ...] and their nearest max_hits hits (max_hits > 0),
   ray after ray, in rs_trace_all's order, appended to *out; 0, or -1 when memory ran out
   (out and counts then partly written). */
#define RS_DECLARE_ALL_LIST_STREAM_(W)                                                           \
    int rs_all_list_stream_w##W(const rs_scene *s, const rs_wbvh *tree, const rs_rays *rays, size_t begin,  \
                                size_t end, size_t max_hits, uint32_t *counts, int robust, int mt, int once, \
                                size_t stream_size, rs_hit_buf *out);
RS_DECLARE_ALL_LIST_STREAM_(4)
RS_DECLARE_ALL_LIST_STREAM_(8)
RS_DECLARE_ALL_LIST_STREAM_(16)

/* Filter primitive exported for the tests (trace/filter_check.c, one per width): keeps
   the elements of in[0..n) whose key[element] < threshold, in order, into out (room for
   n + 16); hardware selects the hardware compress path (if the target has one) or the
   portable path. Returns the count. */
size_t rs_filter_check_w4(const int32_t *in, size_t n, const float *key, float threshold,
                          int32_t *out, int hardware);
size_t rs_filter_check_w8(const int32_t *in, size_t n, const float *key, float threshold,
                          int32_t *out, int hardware);
size_t rs_filter_check_w16(const int32_t *in, size_t n, const float *key, float threshold,
                           int32_t *out, int hardware);
/* One node's stream filter, by vector extensions and by `#pragma omp simd` alone
   (trace/filter_omp.c, one per width; the bench's comparison): keeps the ray indices of
   in[0..n) whose ray (r, by index) passes the slab test against box (lo xyz, hi xyz), in
   order, into out (room for n + 16; in readable to n + 16). Returns the count; both forms
   give the same output. */
typedef struct rs_filter_rays {
    const float *ox, *oy, *oz, *ix, *iy, *iz, *tnear, *tfar; /* origin, 1 / direction, interval */
} rs_filter_rays;
#define RS_DECLARE_FILTER_BOX_(W) \
    size_t rs_filter_box_vec_w##W(const rs_filter_rays *r, const int32_t *in, size_t n, const float box[6], int32_t *out); \
    size_t rs_filter_box_omp_w##W(const rs_filter_rays *r, const int32_t *in, size_t n, const float box[6], int32_t *out);
/* The wide-packet kernel's frustum test, exported for the tests (trace/frustum_check.c, one
   per width): rays [0, n) (n <= 16) as one packet against a node of nc <= W children
   (boxes[6c..6c+6): lo xyz, hi xyz). Returns 0 when the packet does not qualify for the
   frustum path (mixed direction signs, a zero or infinite inverse direction, a tnear < 0,
   no valid ray), -1 for bad arguments, else 1 with *kept the children the frustum keeps
   and *met the children at least one ray meets by the ray-by-ray robust test (bits by
   child). The frustum is conservative when met is always within kept. */
/* And its leaf cull (frustum_cull): rays [0, n) as one packet against the count <= W
   triangles tris[9k..9k+9) (v0, v1, v2). Returns -1 for bad arguments, 0 when the packet
   takes no frustum or its rays do not share one origin (no cull), else 1 with *culled the
   triangles the cull leaves out and *hit those the watertight test accepts for at least
   one valid ray (bits by triangle). The cull is conservative when hit and culled never
   share a bit. */
#define RS_DECLARE_FRUSTUM_CHECK_(W) \
    int rs_frustum_check_w##W(const rs_rays *rays, size_t n, const float *boxes, int nc, unsigned *kept, unsigned *met); \
    int rs_frustum_cull_check_w##W(const rs_rays *rays, size_t n, const float *tris, int count, unsigned *culled, \
                                   unsigned *hit);
RS_DECLARE_FRUSTUM_CHECK_(4)
RS_DECLARE_FRUSTUM_CHECK_(8)
RS_DECLARE_FRUSTUM_CHECK_(16)
RS_DECLARE_FILTER_BOX_(4)
RS_DECLARE_FILTER_BOX_(8)
RS_DECLARE_FILTER_BOX_(16)

/* 1 if the width has a hardware compress path in this build. */
int rs_filter_has_hw_w4(void);
int rs_filter_has_hw_w8(void);
int rs_filter_has_hw_w16(void);

#endif /* RS_KERNELS_H */
