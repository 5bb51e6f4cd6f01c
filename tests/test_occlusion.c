/* The occlusion-first order of the any-hit kernels (kernels/bvh/occlusion.h): the scores
 * follow the stated formulas on a hand-made tree (and stay in [0, 1] for a box of no
 * area and a NaN from the leaf callback); on procedural scenes every wide node of arity
 * 4, 8 and 16 holds its used slots first, in decreasing score of the binary subtrees they
 * stand for, scored here from the triangles' areas. The any-hit answers themselves are checked by
 * test_kernels and test_hard. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bvh/occlusion.h"
#include "scene.h"
#include "scene_data.h"
#include "tap.h"

static double sa_of(const float lo[3], const float hi[3])
{
    const double dx = (double)hi[0] - lo[0], dy = (double)hi[1] - lo[1], dz = (double)hi[2] - lo[2];
    return 2.0 * (dx * dy + dy * dz + dz * dx);
}

/* --- the formulas, on a hand-made tree ------------------------------------------------ */

/* the test's triangles: the areas of leaf k's triangles (k stored in the node's axis) */
static const double table_area[5][3] = { { 0 }, { 0.75, 0.75 }, { 0 }, { 0.5 }, { 0.2, 0.2, 0.2 } };

static double table_tri_area(const void *ctx, const rs_node *leaf, uint32_t l)
{
    const double (*area)[3] = ctx ? ctx : table_area;
    return area[leaf->axis][l];
}

static rs_node box_node(float x0, float y0, float z0, float x1, float y1, float z1, uint32_t index, uint16_t count,
                        uint16_t tag)
{
    return (rs_node){ { x0, y0, z0 }, { x1, y1, z1 }, index, count, tag };
}

static int close_to(double got, double want)
{
    return fabs(got - want) <= 1e-6 * fabs(want) + 1e-12;
}

static void check_formulas(void)
{
    /* 0: inner [0,2]x[0,1]^2 -> 1 (leaf [0,1]^3, 2 triangles), 2 (inner [1,2]x[0,1]^2)
       2 -> 3 (leaf z in [0, 0.5], 1 triangle), 4 (leaf z in [0.5, 1], 3 triangles) */
    rs_node n[5] = { box_node(0, 0, 0, 2, 1, 1, 1, 0, 0), box_node(0, 0, 0, 1, 1, 1, 0, 2, 1),
                     box_node(1, 0, 0, 2, 1, 1, 3, 0, 2), box_node(1, 0, 0, 2, 1, 0.5f, 2, 1, 3),
                     box_node(1, 0, 0.5f, 2, 1, 1, 3, 3, 4) };
    float score[5];
    ok(rs_bvh_occlusion_scores(n, 5, table_tri_area, NULL, score) == 0, "hand-made tree: scored");
    double a[5], c[5], want[5];
    for (int i = 4; i >= 0; i--) {
        if (n[i].count > 0) {
            double miss = 1;
            for (int l = 0; l < n[i].count; l++) miss *= 1 - 2 * table_area[i][l] / sa_of(n[i].bmin, n[i].bmax);
            a[i] = 1 - miss;
            c[i] = n[i].count;
        } else {
            const int l = (int)n[i].index, r = l + 1;
            const double sa = sa_of(n[i].bmin, n[i].bmax), pl = sa_of(n[l].bmin, n[l].bmax) / sa,
                         pr = sa_of(n[r].bmin, n[r].bmax) / sa;
            const int lf = a[l] / c[l] >= a[r] / c[r];
            const double pf = lf ? pl : pr, ps = lf ? pr : pl, af = lf ? a[l] : a[r], as = lf ? a[r] : a[l],
                         cf = lf ? c[l] : c[r], cs = lf ? c[r] : c[l];
            a[i] = 1 - (1 - pf * af) * (1 - ps * as);
            c[i] = 1 + pf * cf + ps * cs * (1 - pf * af);
        }
        want[i] = a[i] / c[i];
    }
    int good = 1;
    for (int i = 0; i < 5; i++) good &= close_to(score[i], want[i]);
    ok(good, "hand-made tree: alpha / C as occlusion.h states (root %.6f, want %.6f; node 2 %.6f, want %.6f)",
       (double)score[0], want[0], (double)score[2], want[2]);
    ok(close_to(score[1], 0.4375 / 2) && close_to(score[3], 0.25) && close_to(score[4], 0.271 / 3),
       "hand-made tree: leaves score 1 - prod(1 - 2A / SA) over their triangles (%.4f, %.4f, %.4f)",
       (double)score[1], (double)score[3], (double)score[4]);

    /* a leaf whose triangle's area is NaN (no hit: alpha 0), a point box (a sure hit:
       alpha 1), an area above half the box's surface (alpha 1); the root [0,1]^3 meets the
       point with probability 0, so its alpha is 0 and C = 1 + 0 + 1 */
    static const double odd_area[4][3] = { { 0 }, { NAN }, { 0.25 }, { 5.0 } };
    rs_node p[4] = { box_node(0, 0, 0, 1, 1, 1, 1, 0, 0), box_node(0, 0, 0, 1, 1, 1, 0, 1, 1),
                     box_node(1, 1, 1, 1, 1, 1, 1, 1, 2), box_node(0, 0, 0, 1, 1, 1, 2, 1, 3) };
    float ps[4];
    rs_bvh_occlusion_scores(p, 3, table_tri_area, odd_area, ps);
    rs_bvh_occlusion_scores(p + 3, 1, table_tri_area, odd_area, ps + 3);
    ok(ps[1] == 0.0f && ps[2] == 1.0f && ps[0] == 0.0f && ps[3] == 1.0f,
       "NaN area, point box, oversized area: scores %.3f %.3f %.3f, root %.3f", (double)ps[1], (double)ps[2],
       (double)ps[3], (double)ps[0]);
}

/* --- the wide trees of scenes ----------------------------------------------------------- */

/* The area of the scene's triangle (scene.h). */
static double scene_tri_area(const void *ctx, const rs_node *leaf, uint32_t l)
{
    return rs_tri_area(ctx, leaf->index, leaf->count, l);
}

/* A subtree is known by the leaf-ordered triangles it holds, [lo, hi): distinct for
   distinct binary nodes (every inner node has two non-empty children). */
typedef struct span_score {
    uint64_t key;
    float score;
} span_score;

static int by_key(const void *a, const void *b)
{
    const uint64_t x = ((const span_score *)a)->key, y = ((const span_score *)b)->key;
    return x < y ? -1 : x > y;
}

static uint64_t span_key(uint32_t lo, uint32_t hi) { return (uint64_t)lo << 32 | hi; }

/* [lo, hi) of binary node i (filled children first: they follow their parent). */
static void binary_spans(const rs_node *nodes, size_t count, uint32_t *lo, uint32_t *hi)
{
    for (size_t i = count; i-- > 0;) {
        if (nodes[i].count > 0) {
            lo[i] = nodes[i].index;
            hi[i] = nodes[i].index + nodes[i].count;
        } else {
            lo[i] = lo[nodes[i].index];
            hi[i] = hi[nodes[i].index + 1];
        }
    }
}

/* [lo, hi) of slot k of wide node w. */
static void wide_span(const rs_wbvh *t, uint32_t w, unsigned k, uint32_t *lo, uint32_t *hi)
{
    const uint32_t *nd = rs_wbvh_node(t, w);
    const unsigned n = t->arity;
    if (nd[RS_WN_COUNT * n + k] > 0) {
        *lo = nd[RS_WN_CHILD * n + k];
        *hi = *lo + nd[RS_WN_COUNT * n + k];
        return;
    }
    uint32_t a = UINT32_MAX, b = 0;
    const uint32_t c = nd[RS_WN_CHILD * n + k];
    const uint32_t *cn = rs_wbvh_node(t, c);
    for (unsigned j = 0; j < n; j++) {
        const float *f = (const float *)cn;
        if (f[RS_WN_LO_X * n + j] > f[RS_WN_HI_X * n + j]) continue; /* unused */
        uint32_t x, y;
        wide_span(t, c, j, &x, &y);
        if (x < a) a = x;
        if (y > b) b = y;
    }
    *lo = a;
    *hi = b;
}

static void check_scene(const char *spec)
{
    scene_data sd;
    char err[256];
    if (scene_make_procedural(spec, &sd, err, sizeof err) != 0) {
        ok(0, "%s: %s", spec, err);
        return;
    }
    rs_mesh m = scene_data_mesh(&sd);
    rs_scene *s = NULL;
    rs_scene_create(&m, NULL, &s);
    const rs_node *b = rs_scene_binary(s);
    const size_t nb = s->node_count;
    float *score = malloc(nb * sizeof *score);
    uint32_t *lo = malloc(nb * sizeof *lo), *hi = malloc(nb * sizeof *hi);
    span_score *map = malloc(nb * sizeof *map);
    rs_bvh_occlusion_scores(b, nb, scene_tri_area, s, score);
    binary_spans(b, nb, lo, hi);
    for (size_t i = 0; i < nb; i++) map[i] = (span_score){ span_key(lo[i], hi[i]), score[i] };
    qsort(map, nb, sizeof *map, by_key);
    for (unsigned n = 4; n <= 16; n *= 2) {
        const rs_wbvh *t = rs_scene_wide(s, n);
        size_t nodes = 0, unsorted = 0, gaps = 0, unknown = 0, slots = 0;
        for (uint32_t w = 0; t && w < t->node_count; w++) {
            const float *f = (const float *)rs_wbvh_node(t, w);
            float prev = INFINITY;
            int ended = 0;
            for (unsigned k = 0; k < n; k++) {
                if (f[RS_WN_LO_X * n + k] > f[RS_WN_HI_X * n + k]) { ended = 1; continue; }
                gaps += ended;
                uint32_t x, y;
                wide_span(t, w, k, &x, &y);
                span_score key = { span_key(x, y), 0 };
                const span_score *e = bsearch(&key, map, nb, sizeof *map, by_key);
                if (!e) { unknown++; continue; }
                unsorted += e->score > prev;
                prev = e->score;
                slots++;
            }
            nodes++;
        }
        ok(t && nodes > 0 && unsorted == 0 && gaps == 0 && unknown == 0,
           "%s, arity %u: %zu nodes, %zu slots in decreasing occlusion score (%zu out of order, %zu after an "
           "empty slot, %zu not a binary subtree)", spec, n, nodes, slots, unsorted, gaps, unknown);
    }
    free(score);
    free(lo);
    free(hi);
    free(map);
    rs_scene_destroy(s);
    scene_data_free(&sd);
}

int main(void)
{
    check_formulas();
    const char *specs[] = { "room", "forest:20000", "soup:3000:5", "sphere:40" };
    for (int i = 0; i < 4; i++) check_scene(specs[i]);
    return tap_done();
}
