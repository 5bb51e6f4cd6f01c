/* Every kernel (scalar reference, stream and packet at widths 4, 8, 16) on hand-made
 * cases whose answers are known exactly:
 * hit values, both faces, the tnear < t <= tfar convention at its boundaries, invalid rays
 * (miss record, neighbours unaffected), tiny and huge directions, shared-edge rays, and the
 * API's argument checks. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "tap.h"
#include "testutil.h"
#include "raysift.h"

static rs_scene *one_triangle(void)
{
    static const float p[9] = { 0, 0, 0, 1, 0, 0, 0, 1, 0 };
    rs_mesh m = { p, 3, NULL, 1 };
    rs_scene *s = NULL;
    rs_scene_create(&m, NULL, &s);
    return s;
}

/* Traces one ray with the scalar reference (watertight, robust) and returns its record;
   *modes_agree says whether every other kernel, width, test and bounds mode, closest and
   any hit, agrees on hit/miss, and every watertight/robust closest hit gives the
   reference's record bit for bit. */
static rs_hit trace1(const rs_scene *s, float ox, float oy, float oz, float dx, float dy, float dz,
                     float tn, float tf, int *modes_agree)
{
    rs_rays r = { &ox, &oy, &oz, &dx, &dy, &dz, &tn, &tf };
    rs_hit h, g;
    rs_options o;
    rs_options_default(&o);
    o.kernel = RS_KERNEL_SCALAR;
    rs_trace_closest(s, &r, 1, &h, &o);
    *modes_agree = 1;
    for (int kk = 0; kk < TEST_KINDS; kk++)
        for (int wi = 0; wi < 3; wi++)
            for (int isect = 0; isect < 2; isect++)
                for (int rob = 0; rob < 2; rob++) {
                    test_kind_options(&o, kk, 4u << wi);
                    o.isect = (rs_isect)isect;
                    o.robust_bounds = rob;
                    rs_trace_closest(s, &r, 1, &g, &o);
                    *modes_agree &= (g.prim == RS_INVALID) == (h.prim == RS_INVALID);
                    if (isect == 0 && rob == 1) *modes_agree &= memcmp(&g, &h, sizeof g) == 0;
                    rs_trace_any(s, &r, 1, &g, &o);
                    *modes_agree &= (g.prim == RS_INVALID) == (h.prim == RS_INVALID);
                }
    return h;
}

static int is_miss(const rs_hit *h)
{
    return h->prim == RS_INVALID && h->t == INFINITY && h->u == 0 && h->v == 0;
}

int main(void)
{
    rs_scene *s = one_triangle();
    ok(s != NULL, "one-triangle scene builds");
    int agree;
    rs_hit h = trace1(s, 0.25f, 0.5f, 2, 0, 0, -1, 0, INFINITY, &agree);
    ok(h.prim == 0 && h.t == 2.0f && h.u == 0.25f && h.v == 0.5f, "front hit: prim 0, t 2, u 0.25, v 0.5 (got %u %g %g %g)", h.prim, h.t, h.u, h.v);
    ok(agree, "every test and bounds mode agrees");
    h = trace1(s, 0.25f, 0.5f, -3, 0, 0, 1, 0, INFINITY, &agree);
    ok(h.prim == 0 && h.t == 3.0f && agree, "back face is hit too (t 3)");
    h = trace1(s, 0.25f, 0.5f, 2, 0, 0, -1, 0, 2.0f, &agree);
    ok(h.prim == 0 && agree, "t == tfar hits (t <= tfar)");
    h = trace1(s, 0.25f, 0.5f, 2, 0, 0, -1, 0, nextafterf(2.0f, 0), &agree);
    ok(is_miss(&h) && agree, "t just beyond tfar misses");
    h = trace1(s, 0.25f, 0.5f, 2, 0, 0, -1, 2.0f, INFINITY, &agree);
    ok(is_miss(&h) && agree, "t == tnear misses (tnear < t)");
    h = trace1(s, 0.25f, 0.5f, 2, 0, 0, -1, nextafterf(2.0f, 0), INFINITY, &agree);
    ok(h.prim == 0 && agree, "t just beyond tnear hits");
    h = trace1(s, 0.25f, 0.5f, 2, 0, 0, 1, -5.0f, INFINITY, &agree);
    ok(h.prim == 0 && h.t == -2.0f && agree, "negative tnear reaches behind the origin (t -2)");
    h = trace1(s, 0.25f, 0.5f, 2, 0, 0, 1, 0, INFINITY, &agree);
    ok(is_miss(&h) && agree, "pointing away misses");
    h = trace1(s, 0.25f, 0.5f, 2, 0, 0, -1e-20f, 0, INFINITY, &agree);
    ok(h.prim == 0 && h.t == 2e20f && agree, "tiny direction 1e-20: t 2e20 (got %g)", h.t);
    h = trace1(s, 0.25f, 0.5f, 2, 0, 0, -1e20f, 0, INFINITY, &agree);
    ok(h.prim == 0 && fabsf(h.t - 2e-20f) <= 2e-26f && agree, "huge direction 1e20: t 2e-20 (got %g)", h.t);
    h = trace1(s, 0.25f, 0.5f, 2, 0, 0, -1e-35f, 0, INFINITY, &agree);
    ok(is_miss(&h), "direction below 2^-100 is invalid: miss record");
    h = trace1(s, 0.25f, 0.5f, 0, 1, 0, 0, -1, 1, &agree);
    ok(is_miss(&h) && agree, "a ray in the triangle's plane never hits");
    h = trace1(s, 0.5f, 0.5f, 1, 0, 0, -1, 0, INFINITY, &agree);
    ok(h.prim == 0 && agree, "a ray exactly through the hypotenuse hits (edges are inclusive)");
    h = trace1(s, 0, 0, 1, 0, 0, -1, 0, INFINITY, &agree);
    ok(h.prim == 0 && agree, "a ray exactly through a vertex hits");
    h = trace1(s, 0, 0, 1, -0.0f, -0.0f, -1, 0, INFINITY, &agree);
    ok(h.prim == 0 && agree, "a ray with -0 components, on two box faces, through a vertex hits");
    h = trace1(s, 1, 0, 1, -0.0f, 0.0f, -1, 0.5f, INFINITY, &agree);
    ok(h.prim == 0 && agree, "origin on the box's far faces (x = max, y = min) with +-0 components: hits");
    h = trace1(s, 0.5f, 0.25f, 0, 1, 0, 0, -1, 1, &agree);
    ok(is_miss(&h) && agree, "a ray lying in the triangle's plane, inside it, never hits");

    /* invalid rays among valid ones: each a miss, the neighbours unchanged */
    enum { N = 12 };
    float ox[N], oy[N], oz[N], dx[N], dy[N], dz[N], tn[N], tf[N];
    for (int i = 0; i < N; i++) {
        ox[i] = 0.2f; oy[i] = 0.2f; oz[i] = 1; dx[i] = 0; dy[i] = 0; dz[i] = -1; tn[i] = 0; tf[i] = INFINITY;
    }
    ox[1] = NAN; dy[2] = INFINITY; dx[3] = dy[3] = dz[3] = 0; tn[4] = NAN; tf[5] = NAN; tn[6] = INFINITY;
    tn[7] = 5; tf[7] = 1; oz[8] = -INFINITY; dz[9] = -NAN; tf[10] = -INFINITY;
    rs_rays r = { ox, oy, oz, dx, dy, dz, tn, tf };
    rs_hit hs[N];
    int good = 1, traced = 1;
    for (int kk = 0; kk < TEST_KINDS; kk++)
        for (unsigned w = 4; w <= 16; w *= 2)
            for (int any = 0; any < 2; any++) {
                rs_options ko;
                test_kind_options(&ko, kk, w);
                traced &= (any ? rs_trace_any(s, &r, N, hs, &ko) : rs_trace_closest(s, &r, N, hs, &ko)) == RS_OK;
                for (int i = 0; i < N; i++) {
                    int valid = i == 0 || i == 11;
                    good &= valid ? (hs[i].prim == 0 && hs[i].t == 1.0f) : is_miss(&hs[i]);
                }
            }
    ok(traced, "streams with invalid rays trace (every kernel and width, closest and any)");
    ok(good, "NaN/Inf origin, direction, tnear, tfar; zero direction; tnear > tfar: miss records; valid neighbours hit");

    /* API contract */
    rs_options o;
    rs_options_default(&o);
    ok(rs_trace_closest(NULL, &r, 1, hs, NULL) == RS_ERR_ARGUMENT, "NULL scene: RS_ERR_ARGUMENT");
    ok(rs_trace_closest(s, NULL, 1, hs, NULL) == RS_ERR_ARGUMENT, "NULL rays: RS_ERR_ARGUMENT");
    ok(rs_trace_closest(s, &r, 1, NULL, NULL) == RS_ERR_ARGUMENT, "NULL hits: RS_ERR_ARGUMENT");
    ok(rs_trace_closest(s, &r, 0, NULL, NULL) == RS_OK, "zero rays: RS_OK");
    o.width = 5;
    ok(rs_trace_closest(s, &r, 1, hs, &o) == RS_ERR_ARGUMENT, "width 5: RS_ERR_ARGUMENT");
    rs_options_default(&o);
    o.isect = (rs_isect)7;
    ok(rs_trace_closest(s, &r, 1, hs, &o) == RS_ERR_ARGUMENT, "unknown test: RS_ERR_ARGUMENT");
    rs_rays partial = r;
    partial.tfar = NULL;
    ok(rs_trace_any(s, &partial, 1, hs, NULL) == RS_ERR_ARGUMENT, "a NULL ray array: RS_ERR_ARGUMENT");
    rs_scene *e = NULL;
    ok(rs_scene_create(NULL, NULL, &e) == RS_ERR_ARGUMENT && e == NULL, "NULL mesh: RS_ERR_ARGUMENT");
    static const float p1[3] = { 0, 0, 0 };
    rs_mesh big = { p1, 1, NULL, (size_t)1 << 31 };
    ok(rs_scene_create(&big, NULL, &e) == RS_ERR_TOO_LARGE && e == NULL, "2^31 triangles: RS_ERR_TOO_LARGE");
    rs_mesh empty = { NULL, 0, NULL, 0 };
    ok(rs_scene_create(&empty, NULL, &e) == RS_OK && e, "an empty mesh is a valid scene");
    ok(rs_trace_closest(e, &r, N, hs, NULL) == RS_OK && is_miss(&hs[0]), "an empty scene: every ray misses");
    rs_scene_destroy(e);
    rs_build_options bo;
    rs_build_options_default(&bo);
    bo.max_leaf_size = 300;
    ok(rs_scene_create(&empty, &bo, &e) == RS_ERR_ARGUMENT, "leaf size 300: RS_ERR_ARGUMENT");
    ok(strlen(rs_status_string(RS_ERR_NO_MEMORY)) > 0 && strlen(rs_status_string((rs_status)99)) > 0, "status strings");
    rs_scene_destroy(s);

    /* two triangles sharing an edge: rays exactly through points of the shared edge */
    static const float q[12] = { 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0 };
    static const uint32_t qi[6] = { 0, 1, 2, 0, 2, 3 };
    rs_mesh qm = { q, 4, qi, 2 };
    rs_scene_create(&qm, NULL, &s);
    int holes[2] = { 0, 0 }, rays = 0;
    for (int k = 0; k <= 1000; k++) {
        float t = (float)k / 1000.0f;
        /* exactly through the diagonal point (t, t) (vertical), and obliquely for the
           interior points (the oblique origin's rounding moves the target by ~1e-8, so
           the end points could fall just outside the quad: those are skipped) */
        for (int oblique = 0; oblique < 2; oblique++) {
            if (oblique && (k == 0 || k == 1000)) continue;
            float a = oblique ? 0.1f : 0.0f, b = oblique ? -0.07f : 0.0f;
            float oxv = t + a, oyv = t + b, ozv = 1, dxv = -a, dyv = -b, dzv = -1, tnv = 0, tfv = INFINITY;
            rs_rays rr = { &oxv, &oyv, &ozv, &dxv, &dyv, &dzv, &tnv, &tfv };
            rs_hit hh;
            rays++;
            for (int m = 0; m < 2; m++)
                for (int kk = 0; kk < TEST_KINDS; kk++) {
                    test_kind_options(&o, kk, 16);
                    o.isect = (rs_isect)m;
                    rs_trace_closest(s, &rr, 1, &hh, &o);
                    holes[m] += hh.prim == RS_INVALID;
                }
        }
    }
    ok(holes[0] == 0, "watertight, every kernel: no holes on %d rays through the shared diagonal (%d)", rays, holes[0]);
    diag("Moller-Trumbore holes on the same rays: %d", holes[1]);
    rs_scene_destroy(s);
    return tap_done();
}
