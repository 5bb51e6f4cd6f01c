/* Every hit along each ray (rs_trace_all, rs_count_crossings, rs_points_inside): one ray
 * at a time over the binary tree, depth first; every box the ray's segment meets is
 * entered (nothing is culled by a hit, since every hit is wanted) and every triangle of
 * those leaves is tested, with the plain watertight test or with its exactly-once rule
 * (triangle_test.h: tri_watertight_once). The nearest max_hits hits are kept in order of
 * t (ties by prim, so the order is a function of the hits alone), and all are counted.
 * Compiled once, at W = 1, beside the scalar reference whose box and triangle tests it
 * shares. */
#include "kernels.h"
#include "all_sink.h"
#include "box_test.h"
#include "triangle_test.h"

/* The hits of ray i into *k (caller t). */
static void all_one(const rs_scene *s, const rs_node *nodes, const rs_rays *rays, size_t i, int robust,
                    int mt, int once, all_sink *k)
{
    vray r;
    if (!nodes || !ray_setup(&r, rays->org_x[i], rays->org_y[i], rays->org_z[i], rays->dir_x[i], rays->dir_y[i],
                             rays->dir_z[i], rays->tnear[i], rays->tfar[i]))
        return;
    const float tfar = r.tfar;
    uint32_t stack[RS_BVH_MAX_DEPTH + 2];
    int sp = 0;
    float te;
    if (!box_test(&r, tfar, nodes[0].bmin, nodes[0].bmax, (box_mode){ robust, 0 }, &te)) return;
    stack[sp++] = 0;
    while (sp > 0) {
        const rs_node *n = &nodes[stack[--sp]];
        if (n->count > 0) {
            for (uint32_t l = 0; l < n->count; l++) {
                float p[9], t = 0.0f, u = 0.0f, v = 0.0f;
                rs_tri_load(s, n->index, n->count, l, p);
                const int hit = once ? tri_watertight_once(&r, tfar, p, &t, &u, &v)
                              : mt   ? tri_moller_trumbore(&r, tfar, p, &t, &u, &v)
                                     : tri_watertight(&r, tfar, p, &t, &u, &v);
                if (hit) sink_add(k, t * r.tscale, u, v, s->tri_prim[n->index + l]);
            }
            continue;
        }
        const rs_node *c = &nodes[n->index];
        if (box_test(&r, tfar, c[1].bmin, c[1].bmax, (box_mode){ robust, 0 }, &te)) stack[sp++] = n->index + 1;
        if (box_test(&r, tfar, c[0].bmin, c[0].bmax, (box_mode){ robust, 0 }, &te)) stack[sp++] = n->index;
    }
}

void rs_all_hits_w1(const rs_scene *s, const rs_node *nodes, const rs_rays *rays, size_t begin, size_t end,
                    size_t max_hits, rs_hit *hits, uint32_t *counts, int robust, int mt, int once)
{
    for (size_t i = begin; i < end; i++) {
        all_sink k = { hits ? hits + i * max_hits : NULL, hits ? max_hits : 0, 0 };
        all_one(s, nodes, rays, i, robust, mt, once, &k);
        counts[i] = k.count;
        sink_finish(&k);
    }
}
