/* The library's private view of a scene, shared by scene.c and every kernel. */
#ifndef RS_SCENE_H
#define RS_SCENE_H

#include "raysift.h"
#include "bvh.h"

struct rs_scene {
    rs_node *nodes;      /* BVH, nodes[0] the root; NULL when no triangle was kept */
    size_t node_count;
    float *tri_verts;    /* 9 floats per triangle (v0 v1 v2), in leaf order */
    uint32_t *tri_prim;  /* caller's triangle index of each leaf-ordered triangle */
    size_t tri_count;    /* triangles kept in the BVH */
    rs_scene_info info;
};

/* What a kernel needs to know from rs_options, resolved and validated by api.c. */
typedef struct rs_trace_cfg {
    int isect;  /* rs_isect */
    int robust; /* Ize bounds on/off */
} rs_trace_cfg;

/* Writes the miss record. */
static inline void rs_hit_miss(rs_hit *h)
{
    h->t = __builtin_inff();
    h->u = 0.0f;
    h->v = 0.0f;
    h->prim = RS_INVALID;
}

/* Scalar reference kernels (kernels/trace_scalar.c, RS_W = 1): rays [begin, end). */
void rs_scalar_closest_w1(const rs_scene *s, const rs_rays *rays, size_t begin, size_t end,
                          rs_hit *hits, const rs_trace_cfg *cfg);
void rs_scalar_any_w1(const rs_scene *s, const rs_rays *rays, size_t begin, size_t end,
                      rs_hit *hits, const rs_trace_cfg *cfg);

#endif /* RS_SCENE_H */
