/* The BVH every kernel traverses: a binary tree of axis-aligned boxes, built with binned
 * SAH (Wald, "On fast Construction of SAH-based Bounding Volume Hierarchies", IRT 2007).
 *
 * Node layout (32 bytes, nodes[0] is the root):
 *   bmin[3], bmax[3]  the node's box (float, tight around its triangles)
 *   index             inner: index of the left child; the right child is index + 1
 *                     leaf:  index of the first triangle in the leaf-ordered arrays
 *   count             0 for an inner node, 1..255 triangles for a leaf
 *   axis              inner: the split axis (0 x, 1 y, 2 z), used for near-first order
 * Depth is at most RS_BVH_MAX_DEPTH, so traversal stacks of that size never overflow.
 */
#ifndef RS_BVH_H
#define RS_BVH_H

#include <stddef.h>
#include <stdint.h>

#define RS_BVH_MAX_DEPTH 128

typedef struct rs_node {
    float bmin[3], bmax[3];
    uint32_t index;
    uint16_t count;
    uint16_t axis;
} rs_node;

/* Input of the builder: one box and centroid per primitive. */
typedef struct rs_prim_bounds {
    float bmin[3], bmax[3];
} rs_prim_bounds;

typedef struct rs_bvh_params {
    unsigned max_leaf, bins, threads;
    float traversal_cost; /* relative to one triangle test */
} rs_bvh_params;

/* The built tree. order[i] is the primitive stored at leaf position i. */
typedef struct rs_bvh {
    rs_node *nodes;
    size_t node_count;
    uint32_t *order;
    size_t leaves;
    unsigned max_depth;
    double sah_cost;
} rs_bvh;

/* Builds the tree over n primitives (n < 2^31). Returns 0, or -1 if memory ran out
   (then *out holds nothing to free). The result does not depend on params.threads. */
int rs_bvh_build(const rs_prim_bounds *prims, size_t n, const rs_bvh_params *params, rs_bvh *out);

/* Frees what rs_bvh_build allocated. */
void rs_bvh_free(rs_bvh *bvh);

#endif /* RS_BVH_H */
