/* A node of the wide tree read at the kernel's width W = RS_W (the tree's arity): the
 * layout bvh/wide.h gives for any arity, as a struct of the kernel's width. */
#ifndef RS_TRACE_WNODE_H
#define RS_TRACE_WNODE_H

#include "scene.h"
#include "simd.h"

/* The six plane rows of a node's child boxes. */
enum wnode_plane { PLANE_LO_X, PLANE_LO_Y, PLANE_LO_Z, PLANE_HI_X, PLANE_HI_Y, PLANE_HI_Z };

typedef struct wnode {
    float plane[6][RS_W];  /* child boxes, enum wnode_plane (RS_WN_PLANES of bvh/wide.h) */
    uint32_t child[RS_W];  /* inner child: its node; leaf child: its first triangle */
    uint32_t count[RS_W];  /* 0 for an inner child, else the leaf's triangles */
} wnode;

_Static_assert(sizeof(wnode) == RS_WNODE_WORDS(RS_W) * sizeof(uint32_t), "wnode is bvh/wide.h's layout");

/* A child reference: inner node (count 0) or leaf triangles [first, first + count). */
typedef struct wref {
    uint32_t child, count;
} wref;

/* Number of used child slots (unused ones have lo > hi and come last): the slots before
   the first unused one, from one compare of the rows. */
static inline int children_used(const wnode *nd)
{
    const unsigned used = vmovemask(vload(nd->plane[PLANE_LO_X]) <= vload(nd->plane[PLANE_HI_X]));
    return __builtin_ctz(~used); /* vmovemask sets bits below W only, so ~used has bit W */
}

/* Triangles [b, b + RS_W) of a leaf child, one per lane, from the leaf's structure-of-arrays
   block (scene.h): p[3v + a] = coordinate perm[a] of vertex v. Lanes past the leaf read
   the block's next values (the array is padded): the caller masks them off. */
static inline void leaf_block_load(const rs_scene *s, wref leaf, uint32_t b, const int perm[3], vfloat p[9])
{
    const float *base = s->tri + 9 * (size_t)leaf.child + b;
    for (int v = 0; v < 3; v++)
        for (int a = 0; a < 3; a++) p[3 * v + a] = vload(base + (size_t)(3 * v + perm[a]) * leaf.count);
}

/* Node k of the tree of arity RS_W. */
static inline const wnode *wnode_at(const rs_wbvh *t, uint32_t k)
{
    return (const wnode *)(const void *)rs_wbvh_node(t, k);
}

/* Asks for a subtree's first cache lines (node, or leaf triangles) ahead of its visit. */
static inline void prefetch_ref(const rs_scene *s, const rs_wbvh *t, wref r)
{
    if (r.count > 0) {
        rs_leaf_prefetch(s, r.child, r.count);
        return;
    }
    const char *p = (const char *)wnode_at(t, r.child);
    for (size_t o = 0; o < sizeof(wnode); o += 64) __builtin_prefetch(p + o);
}

#endif /* RS_TRACE_WNODE_H */
