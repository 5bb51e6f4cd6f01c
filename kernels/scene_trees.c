/* The trees of a scene after rs_scene_create, each built when a kernel first needs it, so
 * that a scene holds only what the kernels that ran need ("model only what a scene
 * needs", docs/design.md):
 *   - the wide tree of arity 4, 8 or 16, collapsed from the binary tree on the first call
 *     of a wide kernel at that width (or rs_scene_prepare);
 *   - the binary tree, built by rs_scene_create, is dropped once a wide tree has been
 *     collapsed from it if no binary kernel has asked for it yet, and rebuilt on the first
 *     call of a binary kernel after that (or for another width's collapse). The build is
 *     deterministic, so the rebuilt tree is the tree rs_scene_create built, node for node,
 *     with the same leaves over the same leaf-ordered triangles (checked here, and by
 *     tests/test_bvh); from then on it is kept.
 * One lock guards both; kernels get the trees through rs_trace_cfg, resolved by api.c
 * before any ray is traced, so no tree is dropped while a kernel could read it. */
#define _POSIX_C_SOURCE 199309L /* clock_gettime */
#include <stdlib.h>

#include "bvh/occlusion.h"
#include "clock.h"
#include "scene.h"

/* Index of the built wide tree (any arity), or -1. */
static int some_wide(const rs_scene *s)
{
    for (int k = 0; k < 3; k++)
        if (s->wide_state[k] == 1) return k;
    return -1;
}

/* Rebuilds the dropped binary tree from the triangles (lock held): the builder's input is
   the kept triangles' boxes in the caller's order, as rs_scene_create gave it; the leaves
   are read from a wide tree. Returns 0, or -1 (memory, or a tree that would not match the
   triangles' leaf order: then nothing changes). */
static int rebuild_binary(rs_scene *s)
{
    const int k = some_wide(s);
    const size_t m = s->tri_count, n = s->info.triangles;
    if (k < 0 || m == 0) return -1;
    uint32_t *pos = malloc(n * sizeof *pos);           /* caller index -> leaf position */
    rs_prim_bounds *pb = malloc(m * sizeof *pb);       /* in the caller's order */
    rs_prim_bounds *at = malloc(m * sizeof *at);       /* by leaf position */
    int rc = -1;
    if (!pos || !pb || !at) goto out;
    const rs_wbvh *w = &s->wide[k];
    const unsigned a = w->arity;
    for (size_t i = 0; i < w->node_count; i++) {
        const uint32_t *nd = rs_wbvh_node(w, (uint32_t)i);
        for (unsigned j = 0; j < a; j++) {
            const uint32_t c = nd[RS_WN_COUNT * a + j], f = nd[RS_WN_CHILD * a + j];
            for (uint32_t l = 0; l < c; l++) {
                float p[9];
                rs_tri_load(s, f, c, l, p);
                at[f + l] = rs_tri_box(p, p + 3, p + 6);
            }
        }
    }
    for (size_t c = 0; c < n; c++) pos[c] = UINT32_MAX;
    for (size_t i = 0; i < m; i++) pos[s->tri_prim[i]] = (uint32_t)i;
    size_t j = 0;
    for (size_t c = 0; c < n; c++)
        if (pos[c] != UINT32_MAX) { pb[j] = at[pos[c]]; pos[j++] = pos[c]; } /* pos[j]: kept j's place */
    rs_bvh bvh;
    if (rs_bvh_build(pb, m, &s->build_params, &bvh) != 0) goto out;
    int same = bvh.node_count == s->info.nodes;
    for (size_t i = 0; same && i < m; i++) same = pos[bvh.order[i]] == i;
    if (same) {
        free(bvh.order);
        s->nodes = bvh.nodes;
        s->node_count = bvh.node_count;
        rc = 0;
    } else {
        rs_bvh_free(&bvh);
    }
out:
    free(pos);
    free(pb);
    free(at);
    return rc;
}

/* The binary tree, rebuilt if it was dropped (lock held); NULL without memory. */
static const rs_node *binary_locked(rs_scene *s)
{
    if (!s->nodes) {
        const double t0 = rs_clock_seconds();
        if (rebuild_binary(s) != 0) return NULL;
        s->info.rebuild_seconds += rs_clock_seconds() - t0;
    }
    return s->nodes;
}

const rs_node *rs_scene_binary(const rs_scene *cs)
{
    if (cs->tri_count == 0) return NULL;
    rs_scene *s = (rs_scene *)cs; /* the lazily built trees are not part of the scene's value */
    pthread_mutex_lock(&s->wide_lock);
    s->binary_used = 1;
    const rs_node *b = binary_locked(s);
    pthread_mutex_unlock(&s->wide_lock);
    return b;
}

/* The area of triangle l of a leaf of the scene (bvh/occlusion.h's scores). */
static double tri_area(const void *ctx, const rs_node *leaf, uint32_t l)
{
    return rs_tri_area(ctx, leaf->index, leaf->count, l);
}

/* The wide tree of arity n, its slots in occlusion-first order (bvh/occlusion.h); without
   memory for the scores, in the collapse's order (the same answers, any hit slower). */
static int collapse(const rs_scene *s, const rs_node *b, unsigned n, rs_wbvh *out)
{
    float *score = malloc(s->node_count * sizeof *score);
    if (score && rs_bvh_occlusion_scores(b, s->node_count, tri_area, s, score) != 0) {
        free(score);
        score = NULL;
    }
    const int r = rs_wbvh_build(b, s->node_count, n, score, out);
    free(score);
    return r;
}

const rs_wbvh *rs_scene_wide(const rs_scene *cs, unsigned n)
{
    int k = n == 4 ? 0 : n == 8 ? 1 : n == 16 ? 2 : -1;
    if (k < 0 || cs->tri_count == 0) return NULL;
    rs_scene *s = (rs_scene *)cs;
    pthread_mutex_lock(&s->wide_lock);
    if (s->wide_state[k] == 0) {
        const rs_node *b = binary_locked(s);
        const double t0 = rs_clock_seconds();
        int ok = b && collapse(s, b, n, &s->wide[k]) == 0;
        s->wide_state[k] = ok ? 1 : -1;
        s->info.wide_seconds += rs_clock_seconds() - t0;
        if (ok) s->info.wide_bytes += rs_wbvh_bytes(&s->wide[k]);
        if (ok && !s->binary_used) { /* no binary kernel needs it (yet) */
            free(s->nodes);
            s->nodes = NULL;
        }
    }
    const rs_wbvh *w = s->wide_state[k] == 1 ? &s->wide[k] : NULL;
    pthread_mutex_unlock(&s->wide_lock);
    return w;
}
