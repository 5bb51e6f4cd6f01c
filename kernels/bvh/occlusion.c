/* Occlusion-first child order (see occlusion.h). */
#include "occlusion.h"

#include <stdlib.h>

/* Surface area of a node's box (0 for a point or an empty box). */
static double box_sa(const rs_node *n)
{
    const double dx = (double)n->bmax[0] - n->bmin[0], dy = (double)n->bmax[1] - n->bmin[1],
                 dz = (double)n->bmax[2] - n->bmin[2];
    const double sa = 2.0 * (dx * dy + dy * dz + dz * dx);
    return sa > 0.0 ? sa : 0.0;
}

static double clamp01(double x)
{
    return x > 1.0 ? 1.0 : x > 0.0 ? x : 0.0; /* NaN: 0 */
}

/* alpha(L): each triangle of area A meets a line through the leaf's box with probability
   2A / SA(box) (at most 1), independently; a box of no area holds a sure hit. */
static double leaf_alpha(const rs_node *leaf, rs_tri_area_fn tri_area, const void *ctx)
{
    const double sa = box_sa(leaf);
    double miss = 1.0;
    for (uint32_t l = 0; l < leaf->count; l++) {
        const double q = sa > 0.0 ? 2.0 * tri_area(ctx, leaf, l) / sa : 1.0;
        miss *= q >= 1.0 ? 0.0 : q > 0.0 ? 1.0 - q : 1.0; /* a NaN area: no hit */
    }
    return 1.0 - miss;
}

int rs_bvh_occlusion_scores(const rs_node *nodes, size_t node_count, rs_tri_area_fn tri_area, const void *ctx,
                            float *score)
{
    if (node_count == 0) return 0;
    /* alpha and C per node, filled children first: every child's index is above its
       parent's, so one pass from the last node to the root sees children first */
    float *alpha = malloc(node_count * sizeof *alpha), *cost = malloc(node_count * sizeof *cost);
    if (!alpha || !cost) { free(alpha); free(cost); return -1; }
    for (size_t i = node_count; i-- > 0;) {
        const rs_node *n = &nodes[i];
        double a, c;
        if (n->count > 0) {
            a = clamp01(leaf_alpha(n, tri_area, ctx));
            c = n->count;
        } else {
            const double sa = box_sa(n);
            const uint32_t k[2] = { n->index, n->index + 1 };
            double p[2], ca[2], cc[2];
            for (int j = 0; j < 2; j++) {
                p[j] = sa > 0.0 ? clamp01(box_sa(&nodes[k[j]]) / sa) : 1.0;
                ca[j] = alpha[k[j]];
                cc[j] = cost[k[j]];
            }
            const int f = ca[0] * cc[1] >= ca[1] * cc[0] ? 0 : 1, s = 1 - f; /* larger alpha / C first */
            a = 1.0 - (1.0 - p[f] * ca[f]) * (1.0 - p[s] * ca[s]);
            c = 1.0 + p[f] * cc[f] + p[s] * cc[s] * (1.0 - p[f] * ca[f]);
        }
        alpha[i] = (float)a;
        cost[i] = (float)c;
        score[i] = (float)(a / c); /* c >= 1 */
    }
    free(alpha);
    free(cost);
    return 0;
}
