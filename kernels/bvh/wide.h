/* Wide BVH: the binary tree (bvh.h) collapsed into nodes of N = 4, 8 or 16 children, stored
 * as structure of arrays so that one N-wide SIMD operation tests one ray against every
 * child box (Wald, Benthin & Boulos, "Getting Rid of Packets", IRT 2008; Dammertz et al.,
 * "Shallow Bounding Volume Hierarchies", EGSR 2008), and so that a stream of rays can be
 * filtered into N child substreams in one pass (Tsakok, "Faster Incoherent Rays:
 * Multi-BVH Ray Stream Tracing", HPG 2009).
 *
 * A node of arity N is 8N 32-bit words:
 *   lo[3][N], hi[3][N]  child boxes (float), axis-major: lo[0] holds the N min-x values
 *   child[N]            inner child: index of its node; leaf child: first triangle
 *   count[N]            0 for an inner child, 1..255 triangles for a leaf child
 * Unused slots have the empty box lo = +inf, hi = -inf (no ray meets it: both slab
 * distances are infinite with opposite order) and count 0. Node 0 is the root; the
 * triangles are the scene's leaf-ordered arrays, so a leaf child is exactly a leaf of the
 * binary tree and every kernel sees the same triangles in the same leaves.
 *
 * Collapse (Wald et al. 2008): starting from a binary node's two children, the inner child
 * of largest surface area is replaced by its two children until N slots are filled or
 * only leaves remain, except that a chosen child whose whole subtree's leaves fit in the
 * free slots is replaced by all of them at once (so that a small subtree does not end up
 * as a wide node of a few slots, which costs as many cache lines as a full one: the
 * dragon's 16-wide tree 33.3 -> 21.8 MB, docs/performance.md, session 17); each remaining
 * inner child becomes a wide node. A node's used slots
 * come first, in occlusion-first order (occlusion.h: the any-hit kernels visit a node's
 * children in slot order), and the subtrees of its inner slots are laid out depth first
 * in slot order (the lowest slot's nodes right after the node's children), the order in
 * which the kernels visit them when nothing else decides. Depth never exceeds
 * the binary depth (RS_BVH_MAX_DEPTH).
 */
#ifndef RS_BVH_WIDE_H
#define RS_BVH_WIDE_H

#include <stddef.h>
#include <stdint.h>

#include "bvh.h"

/* The rows of a node of arity n, each n 32-bit words: row r, slot k is word r * n + k. */
enum rs_wnode_row {
    RS_WN_LO_X, RS_WN_LO_Y, RS_WN_LO_Z, /* lo[3][n] (float) */
    RS_WN_HI_X, RS_WN_HI_Y, RS_WN_HI_Z, /* hi[3][n] (float) */
    RS_WN_CHILD,                        /* child[n] */
    RS_WN_COUNT,                        /* count[n] */
    RS_WN_ROWS
};

/* 32-bit words per node of arity n. */
#define RS_WNODE_WORDS(n) (RS_WN_ROWS * (size_t)(n))

typedef struct rs_wbvh {
    uint32_t *nodes;     /* node_count * RS_WNODE_WORDS(arity) words, 64-byte aligned */
    size_t node_count;
    unsigned arity;
} rs_wbvh;

/* Node k of t (RS_WNODE_WORDS(t->arity) words). */
static inline const uint32_t *rs_wbvh_node(const rs_wbvh *t, uint32_t k)
{
    return t->nodes + (size_t)k * RS_WNODE_WORDS(t->arity);
}

/* Collapses the binary tree nodes[0..node_count) into arity-n nodes (n = 4, 8 or 16). With
   order (one value per binary node, or NULL) each node's slots are sorted by decreasing
   order[] of the binary nodes they stand for (the scene gives the occlusion-first scores
   of occlusion.h, the any-hit kernels' visit order); NULL keeps the collapse's order.
   Returns 0, or -1 if memory ran out (out then holds nothing to free). */
int rs_wbvh_build(const rs_node *nodes, size_t node_count, unsigned n, const float *order, rs_wbvh *out);

/* Bytes the nodes of w take. */
static inline size_t rs_wbvh_bytes(const rs_wbvh *w)
{
    return w->node_count * RS_WNODE_WORDS(w->arity) * sizeof(uint32_t);
}

/* Frees what rs_wbvh_build allocated (safe on a zeroed rs_wbvh). */
void rs_wbvh_free(rs_wbvh *w);

#endif /* RS_BVH_WIDE_H */
