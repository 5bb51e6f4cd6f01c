/* BVH invariants (kernels/bvh.h): every kept triangle in exactly one leaf, boxes nested
 * and tight enough to contain their triangles, leaf sizes and depth within bounds; the
 * tree is identical whatever the build thread count, and after a drop and rebuild
 * (scene_trees.c); awkward inputs (one triangle, many
 * identical triangles, leaf size 1 and 255, 2 and 256 bins) build and trace correctly. */
#include <stdio.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "exact_ref.h"
#include "raygen.h"
#include "scene.h"
#include "tap.h"
#include "testutil.h"

static int inside(const float *p, const rs_node *n)
{
    for (int k = 0; k < 3; k++)
        if (!(p[k] >= n->bmin[k] && p[k] <= n->bmax[k])) return 0;
    return 1;
}

static int nested(const rs_node *c, const rs_node *p)
{
    for (int k = 0; k < 3; k++)
        if (c->bmin[k] < p->bmin[k] || c->bmax[k] > p->bmax[k]) return 0;
    return 1;
}

/* Walks the tree; returns 1 if every invariant holds. */
static int check_tree(const rs_scene *s, unsigned max_leaf, const char *name)
{
    if (s->tri_count == 0) return ok(s->node_count == 0, "%s: empty tree", name);
    unsigned char *seen = calloc(s->tri_count, 1);
    struct { uint32_t n, d; } st[2 * RS_BVH_MAX_DEPTH + 4];
    int sp = 0, good = 1;
    unsigned maxd = 0;
    size_t leaves = 0;
    st[sp].n = 0; st[sp++].d = 0;
    while (sp > 0 && good) {
        uint32_t ni = st[--sp].n, d = st[sp].d;
        const rs_node *n = &s->nodes[ni];
        if (d > maxd) maxd = d;
        if (n->count > 0) {
            leaves++;
            good &= n->count <= max_leaf && (size_t)n->index + n->count <= s->tri_count;
            for (uint32_t k = n->index; good && k < n->index + n->count; k++) {
                good &= !seen[k];
                seen[k] = 1;
                float p[9];
                rs_tri_load(s, n->index, n->count, k - n->index, p);
                for (int j = 0; j < 3; j++) good &= inside(&p[3 * j], n);
            }
        } else {
            good &= n->index + 1 < s->node_count && n->axis < 3;
            if (!good) break;
            good &= nested(&s->nodes[n->index], n) && nested(&s->nodes[n->index + 1], n);
            st[sp].n = n->index; st[sp++].d = d + 1;
            st[sp].n = n->index + 1; st[sp++].d = d + 1;
        }
    }
    for (size_t k = 0; good && k < s->tri_count; k++) good &= seen[k];
    free(seen);
    ok(good, "%s: every triangle in exactly one leaf, inside its box; boxes nested; leaves <= %u", name, max_leaf);
    ok(maxd == s->info.max_depth && maxd < RS_BVH_MAX_DEPTH && leaves == s->info.leaves,
       "%s: depth %u (< %d) and %zu leaves as reported", name, maxd, RS_BVH_MAX_DEPTH, leaves);
    return good;
}

static rs_scene *build(const scene_data *sd, unsigned leaf, unsigned bins, unsigned threads)
{
    rs_mesh m = scene_data_mesh(sd);
    rs_build_options bo = { leaf, bins, threads, 0 };
    rs_scene *s = NULL;
    rs_scene_create(&m, &bo, &s);
    return s;
}

/* Traces rays through s and checks them against the exact reference. */
static void check_trace(const scene_data *sd, const rs_scene *s, const char *name)
{
    ray_buffer rb;
    raygen_random(s, tu_fast() ? 5000 : 50000, 3, &rb);
    rs_mesh m = scene_data_mesh(sd);
    exact_ref *ref = exact_ref_create(&m);
    exact_result *er = malloc(rb.count * sizeof *er);
    rs_hit *h = malloc(rb.count * sizeof *h);
    rs_rays rr = ray_buffer_view(&rb);
    exact_ref_classify(ref, &rr, rb.count, er);
    rs_trace_closest(s, &rr, rb.count, h, NULL);
    exact_score sc = exact_score_hits(er, h, rb.count);
    ok(sc.wrong_prim == 0 && sc.lost == 0 && sc.false_hit == 0 && sc.bad_t == 0,
       "%s: traced rays match the exact reference (%zu clear hits, %zu clear misses)", name, sc.clear_hit, sc.clear_miss);
    free(er);
    free(h);
    exact_ref_destroy(ref);
    ray_buffer_free(&rb);
}

/* The binary tree dropped after a wide collapse and rebuilt on demand (scene_trees.c):
   dropped only while no binary kernel has asked for it, held_bytes says so, and the
   rebuilt tree is the created one node for node, as are the wide trees collapsed from it. */
static void check_drop(const rs_mesh *m, const rs_build_options *bo, const char *name)
{
    rs_scene *a = NULL, *b = NULL;
    if (rs_scene_create(m, bo, &a) != RS_OK || rs_scene_create(m, bo, &b) != RS_OK || a->tri_count == 0) {
        ok(0, "%s: scenes for the drop check build", name);
        rs_scene_destroy(a);
        rs_scene_destroy(b);
        return;
    }
    const size_t nb = a->node_count * sizeof(rs_node);
    rs_node *orig = malloc(nb);
    memcpy(orig, a->nodes, nb);
    rs_scene_info i0, i1, i2;
    rs_scene_get_info(a, &i0);
    rs_options o;
    rs_options_default(&o);
    ok(rs_scene_prepare(a, &o) == RS_OK && a->nodes == NULL, "%s: the binary tree is dropped once the default wide tree is built", name);
    rs_scene_get_info(a, &i1);
    ok(i1.held_bytes == i0.held_bytes - nb + i1.wide_bytes && i1.wide_bytes > 0,
       "%s: held bytes %zu -> %zu (binary %zu out, wide %zu in)", name, i0.held_bytes, i1.held_bytes, nb, i1.wide_bytes);
    const rs_node *r = rs_scene_binary(a);
    rs_scene_get_info(a, &i2);
    ok(r && a->node_count * sizeof(rs_node) == nb && !memcmp(r, orig, nb) && i2.held_bytes == i1.held_bytes + nb,
       "%s: the rebuilt binary tree is the created one, node for node", name);
    o.width = o.width == 8 ? 4 : 8; /* another width: collapsed from the kept tree */
    ok(rs_scene_prepare(a, &o) == RS_OK && a->nodes != NULL, "%s: a binary tree a binary kernel asked for is kept", name);
    /* b: a binary kernel first, so never dropped; its wide trees must equal a's */
    ok(rs_scene_binary(b) != NULL, "%s: binary tree", name);
    int same = 1;
    for (unsigned w = 4; w <= 16; w *= 2) {
        const rs_wbvh *wa = rs_scene_wide(a, w), *wb = rs_scene_wide(b, w);
        same &= wa && wb && wa->node_count == wb->node_count &&
                !memcmp(wa->nodes, wb->nodes, rs_wbvh_bytes(wa));
    }
    ok(same && b->nodes != NULL, "%s: wide trees 4, 8, 16 the same with and without the drop", name);
    rs_scene_destroy(a);
    rs_scene_destroy(b);
    /* drops at two widths in a row: each collapse rebuilds the tree, then drops it again */
    rs_scene *c = NULL;
    rs_scene_create(m, bo, &c);
    o.width = 4;
    int okc = c && rs_scene_prepare(c, &o) == RS_OK && c->nodes == NULL;
    o.width = 16;
    okc = okc && rs_scene_prepare(c, &o) == RS_OK && c->nodes == NULL;
    rs_scene_info ic;
    rs_scene_get_info(c, &ic);
    ok(okc && ic.rebuild_seconds > 0.0, "%s: a second width's collapse rebuilds the dropped tree (%.4f s)", name, ic.rebuild_seconds);
    rs_scene_destroy(c);
    free(orig);
}

int main(void)
{
    scene_data sd;
    char err[256];
    const char *specs[] = { "forest:30000", "soup:5000:9", "room" };
    for (int i = 0; i < 3; i++) {
        scene_make_procedural(specs[i], &sd, err, sizeof err);
        rs_scene *a = build(&sd, 4, 32, 1), *b = build(&sd, 4, 32, 2);
        check_tree(a, 4, specs[i]);
        ok(a->node_count == b->node_count && !memcmp(a->nodes, b->nodes, a->node_count * sizeof(rs_node)) &&
               !memcmp(a->tri_prim, b->tri_prim, a->tri_count * sizeof(uint32_t)),
           "%s: 1 and 2 build threads give the identical tree", specs[i]);
        rs_scene_destroy(a);
        rs_scene_destroy(b);
        rs_mesh dm = scene_data_mesh(&sd);
        check_drop(&dm, NULL, specs[i]);
        unsigned leafs[2] = { 1, 255 }, bins[2] = { 2, 256 };
        for (int j = 0; j < 2; j++) {
            char name[128];
            snprintf(name, sizeof name, "%s leaf %u bins %u", specs[i], leafs[j], bins[j]);
            rs_scene *c = build(&sd, leafs[j], bins[j], 2);
            check_tree(c, leafs[j], name);
            check_trace(&sd, c, name);
            rs_scene_destroy(c);
        }
        scene_data_free(&sd);
    }

    /* many identical triangles: no SAH split exists, median splits must bound the depth */
    enum { N = 3000 };
    float *p = malloc(9 * N * sizeof(float));
    for (int i = 0; i < N; i++) {
        const float t[9] = { 0, 0, 0, 1, 0, 0, 0, 1, 0 };
        memcpy(p + 9 * i, t, sizeof t);
    }
    rs_mesh m = { p, 3 * N, NULL, N };
    rs_scene *s = NULL;
    check_drop(&m, NULL, "identical triangles");
    {   /* dropped and degenerate triangles among kept ones: the rebuild sees the kept ones only */
        enum { T = 900 };
        float *q = malloc(9 * T * sizeof(float));
        uint32_t *ix = malloc(3 * T * sizeof(uint32_t));
        uint32_t seed = 7;
        for (int i = 0; i < 9 * T; i++) {
            seed = seed * 1664525u + 1013904223u;
            q[i] = (float)(seed >> 8) / 16777216.0f * 10.0f;
        }
        for (int i = 0; i < 3 * T; i++) ix[i] = (uint32_t)i;
        for (int i = 0; i < T; i += 7) ix[3 * i + 1] = 3 * T + 5;           /* out of range */
        for (int i = 3; i < T; i += 11) q[9 * i + 4] = NAN;                  /* NaN vertex */
        for (int i = 5; i < T; i += 13) memcpy(q + 9 * i + 3, q + 9 * i, 3 * sizeof(float)); /* zero area */
        rs_mesh dm = { q, 3 * T, ix, T };
        check_drop(&dm, NULL, "dropped and degenerate triangles");
        rs_build_options bo1 = { 1, 8, 1, 0 };
        check_drop(&dm, &bo1, "dropped triangles, leaf 1, 8 bins, 1 thread");
        free(q);
        free(ix);
    }
    ok(rs_scene_create(&m, NULL, &s) == RS_OK, "3000 identical triangles build");
    check_tree(s, 4, "identical triangles");
    float ox = 0.2f, oy = 0.2f, oz = 1, dx = 0, dy = 0, dz = -1, tn = 0, tf = INFINITY;
    rs_rays r = { &ox, &oy, &oz, &dx, &dy, &dz, &tn, &tf };
    rs_hit h;
    rs_trace_closest(s, &r, 1, &h, NULL);
    ok(h.prim < N && h.t == 1.0f, "identical triangles: a ray hits one of them (prim %u)", h.prim);
    rs_scene_destroy(s);
    /* found by fuzz_gltf: centroids a denormal apart make bins/extent overflow to +inf */
    {
        float q[18] = { 0, 0, 0, 1, 0, 0, 0, 1, 0, 1e-44f, 0, 0, 1.0f, 0, 0, 1e-44f, 1, 0 };
        rs_mesh dm = { q, 6, NULL, 2 };
        rs_build_options bo = { 1, 32, 1, 0 };
        rs_scene *ds = NULL;
        ok(rs_scene_create(&dm, &bo, &ds) == RS_OK && ds->tri_count == 2, "centroids a denormal apart: builds (no overflowing bin index)");
        check_tree(ds, 1, "denormal extent");
        rs_scene_destroy(ds);
    }
    m.triangle_count = 1;
    ok(rs_scene_create(&m, NULL, &s) == RS_OK && s->node_count == 1 && s->nodes[0].count == 1, "one triangle: a single leaf");
    rs_scene_destroy(s);
    free(p);
    return tap_done();
}
