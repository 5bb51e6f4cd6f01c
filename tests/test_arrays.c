/* rs_trace_arrays (rays by element type and byte strides) against the SoA calls on the
 * same rays, record for record (memcmp):
 *   - float32 (n, 3) arrays (stride 12), float64 (n, 3) arrays (stride 24, values that
 *     are floats, so no rounding), an array of 40-byte ray structs holding both;
 *   - tnear/tfar: NULL (0, +inf), one value for all (stride 0), one per ray;
 *   - closest, any, all (kept hits and counts), counts only; every kernel at W = 8, and
 *     2 threads; more rays than one stream, on one thread and on two;
 *   - float64 values that are not floats are rounded to nearest as read;
 *   - rs_trace_arrays_shifted and rs_trace_all_list_arrays_shifted against the same calls
 *     on a copy of the origins translated in double and rounded (float64 and float32
 *     origins about 1e5 from the origin), record for record;
 *   - bad arguments are refused. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "raygen.h"
#include "tap.h"
#include "testutil.h"

/* An array-of-structs ray as a C caller may hold one. */
typedef struct aos_ray {
    float org[3], tnear;
    float dir[3], tfar;
} aos_ray;

typedef struct layouts {
    float *f32_org, *f32_dir, *f32_tn, *f32_tf;
    double *f64_org, *f64_dir;
    aos_ray *aos;
} layouts;

static void make_layouts(const rs_rays *r, size_t n, layouts *L)
{
    L->f32_org = malloc(n * 3 * sizeof(float)); L->f32_dir = malloc(n * 3 * sizeof(float));
    L->f32_tn = malloc(n * sizeof(float)); L->f32_tf = malloc(n * sizeof(float));
    L->f64_org = malloc(n * 3 * sizeof(double)); L->f64_dir = malloc(n * 3 * sizeof(double));
    L->aos = malloc(n * sizeof(aos_ray));
    for (size_t i = 0; i < n; i++) {
        const float o[3] = { r->org_x[i], r->org_y[i], r->org_z[i] }, d[3] = { r->dir_x[i], r->dir_y[i], r->dir_z[i] };
        for (int k = 0; k < 3; k++) {
            L->f32_org[3 * i + k] = o[k]; L->f32_dir[3 * i + k] = d[k];
            L->f64_org[3 * i + k] = o[k]; L->f64_dir[3 * i + k] = d[k];
            L->aos[i].org[k] = o[k]; L->aos[i].dir[k] = d[k];
        }
        L->f32_tn[i] = L->aos[i].tnear = r->tnear[i];
        L->f32_tf[i] = L->aos[i].tfar = r->tfar[i];
    }
}

static void free_layouts(layouts *L)
{
    free(L->f32_org); free(L->f32_dir); free(L->f32_tn); free(L->f32_tf);
    free(L->f64_org); free(L->f64_dir); free(L->aos);
}

/* Layout 0: float32 (n, 3) arrays and per-ray tnear/tfar arrays; 1: float64 (n, 3)
   arrays, tnear/tfar NULL (0, +inf); 2: the struct array. */
static rs_ray_arrays view(const layouts *L, int layout)
{
    const ptrdiff_t S = (ptrdiff_t)sizeof(aos_ray);
    if (layout == 0) return (rs_ray_arrays){ RS_REAL_FLOAT32, L->f32_org, L->f32_dir, 12, 12, L->f32_tn, L->f32_tf, 4, 4 };
    if (layout == 1) return (rs_ray_arrays){ RS_REAL_FLOAT64, L->f64_org, L->f64_dir, 24, 24, NULL, NULL, 0, 0 };
    return (rs_ray_arrays){ RS_REAL_FLOAT32, L->aos[0].org, L->aos[0].dir, S, S, &L->aos[0].tnear, &L->aos[0].tfar, S, S };
}

static int same_hits(const rs_hit *a, const rs_hit *b, size_t n) { return memcmp(a, b, n * sizeof *a) == 0; }

static void check_scene(const char *spec, size_t nrays, int kind0, int kinds, unsigned threads)
{
    scene_data sd;
    rs_scene *s = NULL;
    if (tu_load(spec, &sd, &s) != 0) { ok(0, "%s loads", spec); return; }
    ray_buffer rb;
    raygen_random(s, nrays, 5, &rb);
    rs_rays r = ray_buffer_view(&rb);
    const size_t n = rb.count;
    /* the same rays with tnear 0 and tfar +inf, as NULL tnear/tfar means */
    float *zeros = calloc(n, sizeof(float)), *infs = malloc(n * sizeof(float));
    for (size_t i = 0; i < n; i++) infs[i] = __builtin_inff();
    rs_rays r_open = r;
    r_open.tnear = zeros; r_open.tfar = infs;
    layouts L;
    make_layouts(&r, n, &L);
    rs_hit *want = malloc(n * sizeof *want), *got = malloc(n * sizeof *got);
    for (int kind = kind0; kind < kind0 + kinds; kind++) {
        rs_options o;
        test_kind_options(&o, kind, 8);
        o.threads = threads;
        int bad = 0;
        for (int any = 0; any < 2; any++) {
            rs_status (*soa)(const rs_scene *, const rs_rays *, size_t, rs_hit *, const rs_options *) =
                any ? rs_trace_any : rs_trace_closest;
            const rs_query q = any ? RS_QUERY_ANY : RS_QUERY_CLOSEST;
            soa(s, &r, n, want, &o);
            rs_ray_arrays a = view(&L, 0);
            bad += rs_trace_arrays(s, &a, n, q, 0, got, NULL, 0, &o) != RS_OK || !same_hits(want, got, n);
            a = view(&L, 2);
            bad += rs_trace_arrays(s, &a, n, q, 0, got, NULL, 0, &o) != RS_OK || !same_hits(want, got, n);
            soa(s, &r_open, n, want, &o);
            a = view(&L, 1);
            bad += rs_trace_arrays(s, &a, n, q, 0, got, NULL, 0, &o) != RS_OK || !same_hits(want, got, n);
            /* one tnear/tfar for every ray (stride 0) */
            const float tn = 0.0f, tf = __builtin_inff();
            a = view(&L, 0);
            a.tnear = &tn; a.tfar = &tf;
            a.tnear_stride = a.tfar_stride = 0;
            bad += rs_trace_arrays(s, &a, n, q, 0, got, NULL, 0, &o) != RS_OK || !same_hits(want, got, n);
        }
        ok(bad == 0, "%s, %s, %u thread(s): closest and any hit of float32, float64 and struct strides = the SoA call's (%d differ)",
           spec, test_kind_name(kind), threads, bad);
    }
    /* every hit and the counts */
    const size_t cap = 4;
    rs_hit *wall = malloc(n * cap * sizeof *wall), *gall = malloc(n * cap * sizeof *gall);
    uint32_t *wc = malloc(n * sizeof *wc), *gc = malloc(n * sizeof *gc), *gc2 = malloc(n * sizeof *gc2);
    rs_options o;
    rs_options_default(&o);
    o.threads = 2;
    for (unsigned flags = 0; flags <= RS_ALL_EXACTLY_ONCE; flags++) {
        rs_trace_all(s, &r, n, cap, wall, wc, flags, &o);
        rs_ray_arrays a = view(&L, 0);
        int st = rs_trace_arrays(s, &a, n, RS_QUERY_ALL, cap, gall, gc, flags, &o) == RS_OK &&
                 rs_trace_arrays(s, &a, n, RS_QUERY_ALL, 0, NULL, gc2, flags, &o) == RS_OK;
        ok(st && same_hits(wall, gall, n * cap) && !memcmp(wc, gc, n * sizeof *wc) && !memcmp(wc, gc2, n * sizeof *wc),
           "%s: all hits (%s) and counts of float32 strides = rs_trace_all's", spec, flags ? "exactly once" : "plain");
    }
    free(wall); free(gall); free(wc); free(gc); free(gc2);
    free(want); free(got); free(zeros); free(infs);
    free_layouts(&L);
    ray_buffer_free(&rb);
    rs_scene_destroy(s);
    scene_data_free(&sd);
}

/* float64 values are rounded to nearest, as (float) does. */
static void check_rounding(void)
{
    const float pos[9] = { -1, -1, 0, 3, -1, 0, -1, 3, 0 };
    rs_mesh m = { pos, 3, NULL, 1 };
    rs_scene *s = NULL;
    rs_scene_create(&m, NULL, &s);
    const double org[3] = { 0.1, 0.2, -1.0 / 3.0 }, dir[3] = { 1e-3 / 3, 0.0, 1.0 };
    const double tn = -0.0, tf = 1e300; /* tf: beyond float, rounds to +inf */
    rs_ray_arrays a = { RS_REAL_FLOAT64, org, dir, 24, 24, &tn, &tf, 0, 0 };
    rs_hit h, hw;
    const float fo[3] = { (float)org[0], (float)org[1], (float)org[2] }, fd[3] = { (float)dir[0], 0.0f, 1.0f };
    const float ftn = -0.0f, ftf = __builtin_inff();
    const rs_rays r = { &fo[0], &fo[1], &fo[2], &fd[0], &fd[1], &fd[2], &ftn, &ftf };
    rs_trace_closest(s, &r, 1, &hw, NULL);
    const int st = rs_trace_arrays(s, &a, 1, RS_QUERY_CLOSEST, 0, &h, NULL, 0, NULL) == RS_OK;
    ok(st && same_hits(&h, &hw, 1) && hw.prim == 0,
       "float64 rays are the nearest float rays (t %.9g, the float ray's %.9g)", (double)h.t, (double)hw.t);
    rs_scene_destroy(s);
}

static void check_arguments(void)
{
    const float pos[9] = { -1, -1, 0, 3, -1, 0, -1, 3, 0 };
    rs_mesh m = { pos, 3, NULL, 1 };
    rs_scene *s = NULL;
    rs_scene_create(&m, NULL, &s);
    const float org[3] = { 0, 0, -1 }, dir[3] = { 0, 0, 1 };
    rs_ray_arrays a = { RS_REAL_FLOAT32, org, dir, 12, 12, NULL, NULL, 0, 0 };
    rs_hit h[4];
    uint32_t c;
    rs_options bad;
    rs_options_default(&bad);
    bad.width = 5;
    ok(rs_trace_arrays(NULL, &a, 1, RS_QUERY_CLOSEST, 0, h, NULL, 0, NULL) == RS_ERR_ARGUMENT, "NULL scene refused");
    ok(rs_trace_arrays(s, NULL, 1, RS_QUERY_CLOSEST, 0, h, NULL, 0, NULL) == RS_ERR_ARGUMENT, "NULL rays refused");
    ok(rs_trace_arrays(s, &a, 1, RS_QUERY_CLOSEST, 0, NULL, NULL, 0, NULL) == RS_ERR_ARGUMENT, "NULL hits refused");
    ok(rs_trace_arrays(s, &a, 1, (rs_query)7, 0, h, NULL, 0, NULL) == RS_ERR_ARGUMENT, "unknown query refused");
    ok(rs_trace_arrays(s, &a, 1, RS_QUERY_ALL, 4, h, NULL, 0, NULL) == RS_ERR_ARGUMENT, "NULL counts refused");
    ok(rs_trace_arrays(s, &a, 1, RS_QUERY_ALL, 4, h, &c, 8, NULL) == RS_ERR_ARGUMENT, "unknown flags refused");
    ok(rs_trace_arrays(s, &a, 1, RS_QUERY_ANY, 0, h, NULL, 0, &bad) == RS_ERR_ARGUMENT, "bad options refused");
    ok(rs_trace_arrays(s, &a, 0, RS_QUERY_ANY, 0, NULL, NULL, 0, &bad) == RS_ERR_ARGUMENT, "bad options refused with no rays");
    ok(rs_trace_arrays(s, &a, SIZE_MAX / 2, RS_QUERY_ALL, 4, h, &c, 0, NULL) == RS_ERR_ARGUMENT, "n * max_hits overflowing refused");
    rs_ray_arrays t = a;
    t.type = (rs_real)3;
    ok(rs_trace_arrays(s, &t, 1, RS_QUERY_CLOSEST, 0, h, NULL, 0, NULL) == RS_ERR_ARGUMENT, "unknown type refused");
    t = a;
    t.dir = NULL;
    ok(rs_trace_arrays(s, &t, 1, RS_QUERY_CLOSEST, 0, h, NULL, 0, NULL) == RS_ERR_ARGUMENT, "NULL dir refused");
    ok(rs_trace_arrays(s, &a, 0, RS_QUERY_CLOSEST, 0, NULL, NULL, 0, NULL) == RS_OK, "no rays: nothing needed");
    ok(rs_trace_arrays(s, &a, 1, RS_QUERY_ALL, 4, h, &c, 0, NULL) == RS_OK && c == 1 && h[0].prim == 0 &&
           h[1].prim == RS_INVALID,
       "one ray, one hit: count 1, the rest of its slots misses");
    rs_scene_destroy(s);
}

/* Origins translated in double and rounded, by the library (the shifted calls) and by the
   caller (a translated copy): the same records. */
static void check_shifted(void)
{
    scene_data sd;
    rs_scene *s0 = NULL;
    if (tu_load("proc:sphere:100", &sd, &s0) != 0) { ok(0, "proc:sphere:100 loads"); return; }
    /* the caller's world: the scene stands about 1e5 from the origin there, and was built
       relative to the point at (rays given in world coordinates) */
    const double at[3] = { 1.0e5 + 0.3, -2.5e4 - 0.7, 3.3e4 + 0.1 };
    ray_buffer rb;
    raygen_random(s0, tu_fast() ? 5000 : 20000, 11, &rb);
    const size_t n = rb.count;
    const rs_rays r = ray_buffer_view(&rb);
    double *wo = malloc(n * 3 * sizeof(double)), *wd = malloc(n * 3 * sizeof(double));
    float *wo32 = malloc(n * 3 * sizeof(float)), *so = malloc(n * 3 * sizeof(float)), *so32 = malloc(n * 3 * sizeof(float));
    float *sd32 = malloc(n * 3 * sizeof(float));
    for (size_t i = 0; i < n; i++) {
        const float o[3] = { r.org_x[i], r.org_y[i], r.org_z[i] }, d[3] = { r.dir_x[i], r.dir_y[i], r.dir_z[i] };
        for (int k = 0; k < 3; k++) {
            wo[3 * i + k] = (double)o[k] + at[k] + 1.0 / 7.0; /* not a float: rounding matters */
            wd[3 * i + k] = d[k];
            sd32[3 * i + k] = d[k];
            wo32[3 * i + k] = (float)wo[3 * i + k];
            so[3 * i + k] = (float)(wo[3 * i + k] - at[k]);            /* the caller's copy */
        }
    }
    /* the copy of the float32 origins, in a loop of its own: computed in the loop above,
       GCC 12 at -O3 gave it the float64 copy's values (the rounding to float32 lost) */
    for (size_t j = 0; j < 3 * n; j++) so32[j] = (float)((double)wo32[j] - at[j % 3]);
    const rs_ray_arrays w64 = { RS_REAL_FLOAT64, wo, wd, 24, 24, NULL, NULL, 0, 0 };
    const rs_ray_arrays w32 = { RS_REAL_FLOAT32, wo32, sd32, 12, 12, NULL, NULL, 0, 0 };
    const rs_ray_arrays c64 = { RS_REAL_FLOAT32, so, sd32, 12, 12, NULL, NULL, 0, 0 };
    const rs_ray_arrays c32 = { RS_REAL_FLOAT32, so32, sd32, 12, 12, NULL, NULL, 0, 0 };
    rs_hit *want = malloc(n * sizeof *want), *got = malloc(n * sizeof *got);
    uint32_t *wc = malloc(n * sizeof *wc), *gc = malloc(n * sizeof *gc);
    int bad = 0, hits = 0;
    for (int kind = 0; kind < TEST_KINDS; kind++) {
        rs_options o;
        test_kind_options(&o, kind, 8);
        o.threads = 2;
        for (int q = 0; q < 2; q++) {
            const rs_query query = q ? RS_QUERY_ANY : RS_QUERY_CLOSEST;
            bad += rs_trace_arrays(s0, &c64, n, query, 0, want, NULL, 0, &o) != RS_OK;
            bad += rs_trace_arrays_shifted(s0, &w64, at, n, query, 0, got, NULL, 0, &o) != RS_OK || !same_hits(want, got, n);
            bad += rs_trace_arrays(s0, &c32, n, query, 0, want, NULL, 0, &o) != RS_OK;
            bad += rs_trace_arrays_shifted(s0, &w32, at, n, query, 0, got, NULL, 0, &o) != RS_OK || !same_hits(want, got, n);
            for (size_t i = 0; i < n; i++) hits += want[i].prim != RS_INVALID;
        }
    }
    ok(bad == 0 && hits > 0, "shifted closest and any hit (float64 and float32 origins, every kernel) = the calls on a "
       "translated copy (%d differ; %d hits)", bad, hits);
    rs_options o;
    rs_options_default(&o);
    o.threads = 2;
    rs_hit_list lw = { NULL, 0 }, lg = { NULL, 0 };
    int st = rs_trace_all_list_arrays(s0, &c64, n, SIZE_MAX, wc, RS_ALL_EXACTLY_ONCE, &o, &lw) == RS_OK &&
             rs_trace_all_list_arrays_shifted(s0, &w64, at, n, SIZE_MAX, gc, RS_ALL_EXACTLY_ONCE, &o, &lg) == RS_OK;
    ok(st && lw.size == lg.size && lw.size > 0 && !memcmp(wc, gc, n * sizeof *wc) &&
           (lw.size == 0 || !memcmp(lw.hits, lg.hits, lw.size * sizeof *lw.hits)),
       "shifted list of every hit = the list on a translated copy (%zu hits)", lw.size);
    rs_hit_list_free(&lw);
    rs_hit_list_free(&lg);
    bad = rs_trace_arrays_shifted(s0, &w64, NULL, n, RS_QUERY_CLOSEST, 0, got, NULL, 0, &o) != RS_OK;
    rs_trace_arrays(s0, &w64, n, RS_QUERY_CLOSEST, 0, want, NULL, 0, &o);
    ok(!bad && same_hits(want, got, n), "shift NULL: rs_trace_arrays");
    const double nan3[3] = { 0.0, __builtin_nan(""), 0.0 }, inf3[3] = { __builtin_inf(), 0.0, 0.0 };
    rs_hit_list l = { (rs_hit *)1, 7 };
    ok(rs_trace_arrays_shifted(s0, &w64, nan3, n, RS_QUERY_CLOSEST, 0, got, NULL, 0, &o) == RS_ERR_ARGUMENT &&
           rs_trace_arrays_shifted(s0, &w64, inf3, n, RS_QUERY_ANY, 0, got, NULL, 0, &o) == RS_ERR_ARGUMENT &&
           rs_trace_all_list_arrays_shifted(s0, &w64, nan3, n, 4, gc, 0, &o, &l) == RS_ERR_ARGUMENT && !l.hits && !l.size,
       "a shift that is not finite is refused");
    free(wo); free(wd); free(wo32); free(so); free(so32); free(sd32);
    free(want); free(got); free(wc); free(gc);
    ray_buffer_free(&rb);
    rs_scene_destroy(s0);
    scene_data_free(&sd);
}

int main(void)
{
    check_scene("proc:sphere:200", tu_fast() ? 3000 : 20000, 0, TEST_KINDS, 2);
    check_scene("proc:forest:20000", tu_fast() ? 3000 : 20000, 0, TEST_KINDS, 2);
    check_scene("proc:forest:20000", tu_fast() ? 3000 : 20000, 0, TEST_KINDS, 1);
    /* more rays than one stream (the default wide kernel), one thread and two */
    const size_t many = tu_fast() ? 140000 : 300000;
    check_scene("proc:sphere:50", many, 5, 1, 1);
    check_scene("proc:sphere:50", many, 5, 1, 2);
    check_rounding();
    check_shifted();
    check_arguments();
    return tap_done();
}
