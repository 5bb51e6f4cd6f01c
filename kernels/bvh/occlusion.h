/* Occlusion-first child order: which child an any-hit ray should visit first.
 *
 * A ray that looks for any hit is done at its first hit, wherever it lies, so the best
 * order is not nearest-first but "most likely to finish the ray, per unit of work"
 * (Ize & Hansen, "RTSAH Traversal Order for Occlusion Rays", EGSR 2011: the ray
 * termination surface area heuristic). Both quantities are estimated from surface areas,
 * as the SAH estimates hit probabilities (Cauchy-Crofton: a random line that meets a
 * convex body B meets a convex body K inside it with probability SA(K) / SA(B); a flat
 * triangle of area A has SA = 2A):
 *   leaf L:   alpha(L) = 1 - prod_i (1 - 2 A_i / SA(L)), its triangles taken as independent;
 *             C(L) = the number of its triangles;
 *   inner N:  p_c = SA(c) / SA(N) for its two children, visited in order f, s:
 *             alpha(N) = 1 - (1 - p_f alpha(f)) (1 - p_s alpha(s)),
 *             C(N) = 1 + p_f C(f) + p_s C(s) (1 - p_f alpha(f)),
 * where alpha is the probability that a ray entering the box finishes inside it and C the
 * expected work (node visits and triangle tests, one unit each; the order does not move
 * with the ratio of the two: docs/performance.md). For independent tests of success
 * probability q_k and cost c_k the expected cost is smallest in decreasing q_k / c_k, here
 * p alpha / (p C) = alpha / C: the score. The order depends on the tree alone, not on the
 * ray, so a whole stream of rays can follow it (a wide node's slots are stored in it,
 * bvh/wide.h). */
#ifndef RS_BVH_OCCLUSION_H
#define RS_BVH_OCCLUSION_H

#include <stddef.h>
#include <stdint.h>

#include "bvh.h"

/* The area of triangle l (0 <= l < leaf->count) of leaf (a node with count > 0), from the
   caller's triangles. */
typedef double (*rs_tri_area_fn)(const void *ctx, const rs_node *leaf, uint32_t l);

/* score[i] = alpha / C of node i of the binary tree nodes[0..node_count) (children after
   their parent, as rs_bvh_build lays them out), in [0, 1]. Returns 0, or -1 if memory ran
   out (score then unset). */
int rs_bvh_occlusion_scores(const rs_node *nodes, size_t node_count, rs_tri_area_fn tri_area, const void *ctx,
                            float *score);

#endif /* RS_BVH_OCCLUSION_H */
