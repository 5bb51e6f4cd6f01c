/* Every hit along each ray (rs_trace_all, rs_count_crossings, rs_points_inside): one ray
 * at a time over the binary tree, depth first; every box the ray's segment meets is
 * entered (nothing is culled by a hit, since every hit is wanted) and every triangle of
 * those leaves is tested, with the plain watertight test or with its exactly-once rule
 * (triangle_test.h: tri_watertight_once). The nearest max_hits hits are kept in order of
 * t (ties by prim, so the order is a function of the hits alone), and all are counted.
 * Compiled once, at W = 1, beside the scalar reference whose box and triangle tests it
 * shares. */
#include "kernels.h"
#include "box_test.h"
#include "triangle_test.h"

/* Where one ray's hits go: cap records, count all. */
typedef struct all_sink {
    rs_hit *hits;
    size_t cap;
    uint32_t count;
} all_sink;

static inline int hit_before(float t, uint32_t prim, const rs_hit *h)
{
    return t < h->t || (t == h->t && prim < h->prim);
}

/* Counts the hit and keeps it if it is among the cap nearest so far (insertion). */
static void sink_add(all_sink *k, float t, float u, float v, uint32_t prim)
{
    const size_t held = k->count < k->cap ? k->count : k->cap;
    if (k->count < UINT32_MAX) k->count++;
    if (k->cap == 0) return;
    size_t j = held;
    if (held == k->cap) { /* full: the new hit replaces the farthest, if nearer */
        if (!hit_before(t, prim, &k->hits[held - 1])) return;
        j = held - 1;
    }
    while (j > 0 && hit_before(t, prim, &k->hits[j - 1])) {
        k->hits[j] = k->hits[j - 1];
        j--;
    }
    k->hits[j] = (rs_hit){ t, u, v, prim };
}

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
        for (size_t j = k.count; j < k.cap; j++) rs_hit_miss(&k.hits[j]);
    }
}
