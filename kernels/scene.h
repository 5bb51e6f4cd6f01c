/* The library's private view of a scene, shared by scene.c and every kernel. */
#ifndef RS_SCENE_H
#define RS_SCENE_H

#include <pthread.h>

#include "raysift.h"
#include "bvh.h"
#include "bvh_wide.h"

struct rs_scene {
    rs_node *nodes;      /* BVH, nodes[0] the root; NULL when no triangle was kept */
    size_t node_count;
    float *tri_verts;    /* 9 floats per triangle (v0 v1 v2), in leaf order */
    uint32_t *tri_prim;  /* caller's triangle index of each leaf-ordered triangle */
    size_t tri_count;    /* triangles kept in the BVH */
    rs_scene_info info;
    /* wide trees of arity 4, 8, 16, built on first use (rs_scene_wide) */
    pthread_mutex_t wide_lock;
    rs_wbvh wide[3];
    int wide_state[3]; /* 0 not built, 1 built, -1 out of memory (read under wide_lock) */
    /* the triangles again, each leaf's as structure of arrays: a leaf of c triangles from
       index i holds at tri_soa + 9i the c values of v0.x, then the c values of v0.y, ...,
       v2.z (so one leaf is one contiguous block); padded with 16 zeros; built with the
       first wide tree */
    float *tri_soa;
};

/* The scene's tree of arity n (4, 8 or 16), collapsed from the binary tree on first use
   (thread-safe); NULL if it could not be built (memory) or the scene is empty. */
const rs_wbvh *rs_scene_wide(const rs_scene *s, unsigned n);

/* What a kernel needs to know from rs_options, resolved and validated by api.c. */
typedef struct rs_trace_cfg {
    int isect;          /* rs_isect */
    int robust;         /* Ize bounds on/off */
    size_t stream_size; /* rays per stream (stream kernel) */
    size_t single_below;    /* wide kernel: substreams smaller than this go one ray at a time */
    const rs_wbvh *wide;    /* wide kernel: the tree of arity W */
} rs_trace_cfg;

/* Every kernel entry point: traces rays [begin, end), writing hits[begin, end); st is
   NULL for the plain variants and the thread's counters for the counting ones. */
typedef void (*rs_kernel_fn)(const rs_scene *s, const rs_rays *rays, size_t begin, size_t end,
                             rs_hit *hits, const rs_trace_cfg *cfg, rs_stats *st);

#define RS_DECLARE_KERNELS(kind, W)                                                                \
    void rs_##kind##_closest_w##W(const rs_scene *, const rs_rays *, size_t, size_t, rs_hit *,   \
                                  const rs_trace_cfg *, rs_stats *);                              \
    void rs_##kind##_any_w##W(const rs_scene *, const rs_rays *, size_t, size_t, rs_hit *,       \
                              const rs_trace_cfg *, rs_stats *);                                  \
    void rs_##kind##_closest_w##W##s(const rs_scene *, const rs_rays *, size_t, size_t, rs_hit *,\
                                     const rs_trace_cfg *, rs_stats *);                           \
    void rs_##kind##_any_w##W##s(const rs_scene *, const rs_rays *, size_t, size_t, rs_hit *,    \
                                 const rs_trace_cfg *, rs_stats *);
RS_DECLARE_KERNELS(scalar, 1)
RS_DECLARE_KERNELS(stream, 4)
RS_DECLARE_KERNELS(stream, 8)
RS_DECLARE_KERNELS(stream, 16)
RS_DECLARE_KERNELS(packet, 4)
RS_DECLARE_KERNELS(packet, 8)
RS_DECLARE_KERNELS(packet, 16)
RS_DECLARE_KERNELS(wide, 4)
RS_DECLARE_KERNELS(wide, 8)
RS_DECLARE_KERNELS(wide, 16)
RS_DECLARE_KERNELS(wide_packet, 4)
RS_DECLARE_KERNELS(wide_packet, 8)
RS_DECLARE_KERNELS(wide_packet, 16)

/* Writes the miss record. */
static inline void rs_hit_miss(rs_hit *h)
{
    h->t = __builtin_inff();
    h->u = 0.0f;
    h->v = 0.0f;
    h->prim = RS_INVALID;
}

/* Filter primitive exported for the tests (kernels/filter_check.c, one per width): keeps
   the elements of in[0..n) whose key[element] < threshold, in order, into out (room for
   n + 16); hardware selects the hardware compress path (if the target has one) or the
   portable path. Returns the count. */
size_t rs_filter_check_w4(const int32_t *in, size_t n, const float *key, float threshold,
                          int32_t *out, int hardware);
size_t rs_filter_check_w8(const int32_t *in, size_t n, const float *key, float threshold,
                          int32_t *out, int hardware);
size_t rs_filter_check_w16(const int32_t *in, size_t n, const float *key, float threshold,
                           int32_t *out, int hardware);
/* 1 if the width has a hardware compress path in this build. */
int rs_filter_has_hw_w4(void);
int rs_filter_has_hw_w8(void);
int rs_filter_has_hw_w16(void);

#endif /* RS_SCENE_H */
