/* The library's private view of a scene, shared by scene.c, scene_trees.c and every kernel
 * (which include it through kernels.h). */
#ifndef RS_SCENE_H
#define RS_SCENE_H

#include <math.h>
#include <pthread.h>

#include "raysift.h"
#include "bvh/bvh.h"
#include "bvh/wide.h"

struct rs_scene {
    rs_node *nodes;      /* binary BVH, nodes[0] the root; NULL when no triangle was kept, or
                            while dropped (scene_trees.c: kernels use rs_scene_binary) */
    size_t node_count;
    float *tri;          /* the triangles, once, in the layout every kernel reads (below) */
    uint32_t *tri_prim;  /* caller's triangle index of each leaf-ordered triangle */
    size_t tri_count;    /* triangles kept in the BVH */
    rs_scene_info info;
    rs_bvh_params build_params; /* the binary tree's, for its rebuild (scene_trees.c) */
    /* the trees built after rs_scene_create (scene_trees.c), under wide_lock: wide trees
       of arity 4, 8, 16 on first use; nodes dropped (NULL) after a collapse while
       binary_used is 0, rebuilt by rs_scene_binary */
    pthread_mutex_t wide_lock;
    int binary_used;   /* a binary kernel has asked for the binary tree: never dropped */
    rs_wbvh wide[3];
    int wide_state[3]; /* 0 not built, 1 built, -1 out of memory (read under wide_lock) */
};

/* Triangle layout (s->tri): leaf-ordered, each leaf's triangles as structure of arrays. A
   leaf of c triangles from leaf-ordered index f is the contiguous block of 9c floats at
   tri + 9f: the c values of v0.x, then the c values of v0.y, ..., then of v2.z; so
   coordinate a (0..8: v0.xyz, v1.xyz, v2.xyz) of the leaf's triangle l is
   tri[9f + a*c + l]. The array is padded with 16 zeros, so a W-wide load from any leaf
   stays inside it. One layout for every kernel: a leaf is one block of 36c bytes for a
   prefetch, W triangles of a leaf are W-wide loads for the single-ray phase, and a
   triangle is 9 loads (or gathers) with stride c for everyone else. */
#define RS_TRI_PAD 16

/* The builder's box of the triangle with vertices a, b, c: rs_scene_create's and the
   binary tree's rebuild's (scene_trees.c), which must be the same floats. */
static inline rs_prim_bounds rs_tri_box(const float *a, const float *b, const float *c)
{
    rs_prim_bounds r;
    for (int k = 0; k < 3; k++) {
        r.bmin[k] = fminf(a[k], fminf(b[k], c[k]));
        r.bmax[k] = fmaxf(a[k], fmaxf(b[k], c[k]));
    }
    return r;
}

/* Coordinates of triangle l of the leaf (first, count), in the order v0.xyz v1.xyz v2.xyz. */
static inline void rs_tri_load(const rs_scene *s, uint32_t first, uint32_t count, uint32_t l, float p[9])
{
    const float *b = s->tri + 9 * (size_t)first + l;
    for (int a = 0; a < 9; a++) p[a] = b[(size_t)a * count];
}

/* Asks for the cache lines a visit of the leaf (first, count) reads: its triangles'
   coordinates, and their ids (read for every hit). A W-wide load of the last row
   (leaf_block_load, the pairs' rows) reads up to RS_TRI_PAD floats past each multiple of
   RS_TRI_PAD triangles, beyond the block's 9c floats when c is not a multiple of 16, and
   the block starts anywhere in a line: the lines asked for run from the block's first
   line to the end of those loads. Asking for the block's 36c bytes from its start left
   up to two lines of a small leaf to wait for (the dragon's camera rays: 1.37x at one
   thread, docs/performance.md, session 19). */
static inline void rs_leaf_prefetch(const rs_scene *s, uint32_t first, uint32_t count)
{
    const size_t floats = 8 * (size_t)count + ((size_t)count + RS_TRI_PAD - 1) / RS_TRI_PAD * RS_TRI_PAD;
    const uintptr_t b = (uintptr_t)(s->tri + 9 * (size_t)first), e = b + 4 * floats;
    for (uintptr_t a = b & ~(uintptr_t)63; a < e; a += 64) __builtin_prefetch((const void *)a);
    __builtin_prefetch(s->tri_prim + first);
}

/* Area of triangle l of the leaf (first, count), in double (half its edges' cross product). */
static inline double rs_tri_area(const rs_scene *s, uint32_t first, uint32_t count, uint32_t l)
{
    float p[9];
    rs_tri_load(s, first, count, l, p);
    double e1[3], e2[3];
    for (int a = 0; a < 3; a++) {
        e1[a] = (double)p[3 + a] - p[a];
        e2[a] = (double)p[6 + a] - p[a];
    }
    const double cx = e1[1] * e2[2] - e1[2] * e2[1], cy = e1[2] * e2[0] - e1[0] * e2[2],
                 cz = e1[0] * e2[1] - e1[1] * e2[0];
    return 0.5 * sqrt(cx * cx + cy * cy + cz * cz);
}

/* Workspace of the stream and wide kernels per ray in flight (bytes, per thread): the
   stream's records and a substream pool of 4 entries per ray (trace/workspace.h, which
   checks this figure against its layout; the pool grows only if a walk needs more). */
#define RS_WS_BYTES_PER_RAY 108

/* The scene's binary tree, rebuilt if it was dropped, and from now on kept (thread-safe);
   NULL if the scene is empty or memory ran out. */
const rs_node *rs_scene_binary(const rs_scene *s);

/* The scene's tree of arity n (4, 8 or 16), collapsed from the binary tree on first use
   (thread-safe); NULL if it could not be built (memory) or the scene is empty. */
const rs_wbvh *rs_scene_wide(const rs_scene *s, unsigned n);

#endif /* RS_SCENE_H */
