/* The library's private view of a scene, shared by scene.c, scene_wide.c and every kernel
 * (which include it through kernels.h). */
#ifndef RS_SCENE_H
#define RS_SCENE_H

#include <pthread.h>

#include "raysift.h"
#include "bvh/bvh.h"
#include "bvh/wide.h"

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

#endif /* RS_SCENE_H */
