/* Scalar reference traversal (compiled with RS_W = 1): one ray at a time, depth-first,
 * nearest child first by box entry distance, culling boxes entered beyond the current
 * closest hit. It uses the same box and triangle tests as the SIMD kernels (box_test.h,
 * triangle_test.h), so every SIMD kernel can be checked against it bit for bit. */
#include "kernels.h"
#include "stats.h"
#include "box_test.h"
#include "triangle_test.h"

typedef struct stack_entry {
    uint32_t node;
    float tentry;
} stack_entry;

static inline int isect(const vray *r, float tfar, const float *p, int mt, float *t, float *u,
                        float *v)
{
    return mt ? tri_moller_trumbore(r, tfar, p, t, u, v) : tri_watertight(r, tfar, p, t, u, v);
}

static void trace_one(const rs_scene *s, const rs_rays *rays, size_t i, rs_hit *h,
                      const rs_trace_cfg *cfg, int any, rs_stats *st)
{
    vray r;
    rs_hit_miss(h);
    if (!ray_setup(&r, rays->org_x[i], rays->org_y[i], rays->org_z[i], rays->dir_x[i],
                   rays->dir_y[i], rays->dir_z[i], rays->tnear[i], rays->tfar[i]) ||
        !cfg->nodes)
        return;
    const int robust = cfg->robust, mt = cfg->isect == RS_ISECT_MOLLER_TRUMBORE;
    float tfar = r.tfar, hu = 0.0f, hv = 0.0f;
    uint32_t best = RS_INVALID;
    stack_entry stack[RS_BVH_MAX_DEPTH + 2];
    int sp = 0;
    float te;
    RS_COUNT(st, box_ops, 1); RS_COUNT(st, box_issued, 1); RS_COUNT(st, box_active, 1);
    if (!box_test(&r, tfar, cfg->nodes[0].bmin, cfg->nodes[0].bmax, (box_mode){ robust, 0 }, &te)) return;
    stack[sp++] = (stack_entry){ 0, te };
    while (sp > 0) {
        stack_entry e = stack[--sp];
        /* cull boxes entered beyond the closest hit; the entry distance may be rounded up
           by the box test's own error, so compare with tfar enlarged as in box_test.h */
        if (e.tentry > (robust ? tfar * (tfar >= 0.0f ? RS_FAR_UP : RS_FAR_DOWN) : tfar)) continue;
        const rs_node *n = &cfg->nodes[e.node];
        RS_COUNT(st, nodes_active, 1);
        if (n->count > 0) {
            for (uint32_t k = n->index; k < n->index + n->count; k++) {
                float t = 0.0f, u = 0.0f, v = 0.0f, p[9];
                rs_tri_load(s, n->index, n->count, k - n->index, p);
                RS_COUNT(st, tri_ops, 1); RS_COUNT(st, tri_issued, 1); RS_COUNT(st, tri_active, 1);
                if (isect(&r, tfar, p, mt, &t, &u, &v) &&
                    closer_hit(t, (int32_t)s->tri_prim[k], tfar, (int32_t)best)) { /* the tie rule */
                    tfar = t; hu = u; hv = v;
                    best = s->tri_prim[k];
                    if (any) goto done;
                }
            }
            continue;
        }
        const rs_node *l = &cfg->nodes[n->index], *rn = l + 1;
        float tl, tr;
        RS_COUNT(st, box_ops, 2); RS_COUNT(st, box_issued, 2); RS_COUNT(st, box_active, 2);
        int hl = box_test(&r, tfar, l->bmin, l->bmax, (box_mode){ robust, 0 }, &tl);
        int hr = box_test(&r, tfar, rn->bmin, rn->bmax, (box_mode){ robust, 0 }, &tr);
        if (hl && hr) {
            if (tl <= tr) {
                stack[sp++] = (stack_entry){ n->index + 1, tr };
                stack[sp++] = (stack_entry){ n->index, tl };
            } else {
                stack[sp++] = (stack_entry){ n->index, tl };
                stack[sp++] = (stack_entry){ n->index + 1, tr };
            }
        } else if (hl) {
            stack[sp++] = (stack_entry){ n->index, tl };
        } else if (hr) {
            stack[sp++] = (stack_entry){ n->index + 1, tr };
        }
    }
done:
    if (best != RS_INVALID) {
        h->t = tfar * r.tscale;
        h->u = hu;
        h->v = hv;
        h->prim = best;
    }
}

void RS_SYM(rs_scalar_closest)(const rs_scene *s, const rs_rays *rays, size_t begin, size_t end,
                               rs_hit *hits, const rs_trace_cfg *cfg, rs_stats *st)
{
    for (size_t i = begin; i < end; i++) trace_one(s, rays, i, &hits[i], cfg, 0, st);
    RS_COUNT(st, rays, end - begin);
}

void RS_SYM(rs_scalar_any)(const rs_scene *s, const rs_rays *rays, size_t begin, size_t end,
                           rs_hit *hits, const rs_trace_cfg *cfg, rs_stats *st)
{
    for (size_t i = begin; i < end; i++) trace_one(s, rays, i, &hits[i], cfg, 1, st);
    RS_COUNT(st, rays, end - begin);
}
