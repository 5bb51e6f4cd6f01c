/* Scalar reference kernel and Embree against the double-precision reference, on
 * procedural scenes and on every real scene that is present, with random and camera rays.
 *
 * Must hold for raysift's scalar kernel (watertight test, robust bounds):
 *   every CLEAR_HIT ray reports the reference's prim with |t - t*| <= tol, every
 *   CLEAR_MISS ray misses, and any-hit agrees with closest-hit on hit/miss for every ray.
 * Must hold for Embree (default and robust scenes): the same on CLEAR_HIT/CLEAR_MISS rays
 *   (the margins make these cases immune to rounding; see exact_ref.c).
 * Guard against a vacuous pass: fewer than 2% of the rays may be AMBIGUOUS. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "embree_ref.h"
#include "exact_ref.h"
#include "raygen.h"
#include "tap.h"
#include "testutil.h"

static void report(const char *what, const exact_score *s)
{
    diag("%s: %zu clear hits, %zu clear misses, %zu ambiguous; wrong prim %zu, lost %zu, false hits %zu, t beyond bound %zu, hits on a triangle at the start %zu, max t err %.3f of bound",
         what, s->clear_hit, s->clear_miss, s->ambiguous, s->wrong_prim, s->lost, s->false_hit,
         s->bad_t, s->start_hits, s->max_t_err_rel);
}

static int score_ok(const exact_score *s)
{
    return s->wrong_prim == 0 && s->lost == 0 && s->false_hit == 0 && s->bad_t == 0;
}

static void check_rays(const char *scene, const char *kind, const scene_data *sd, const rs_scene *s,
                       const exact_ref *ref, embree_ref *const emb[2], const ray_buffer *rb)
{
    size_t n = rb->count;
    rs_rays rays = ray_buffer_view(rb);
    exact_result *er = malloc(n * sizeof *er);
    rs_hit *h = malloc(n * sizeof *h), *ha = malloc(n * sizeof *ha);
    exact_ref_classify(ref, &rays, n, er);
    (void)sd;

    rs_options opt;
    rs_options_default(&opt);
    opt.kernel = RS_KERNEL_SCALAR;
    opt.threads = 2;
    ok(rs_trace_closest(s, &rays, n, h, &opt) == RS_OK, "%s %s: rs_trace_closest returns RS_OK", scene, kind);
    exact_score sc = exact_score_hits(er, h, n);
    char what[256];
    snprintf(what, sizeof what, "%s %s scalar watertight", scene, kind);
    report(what, &sc);
    ok(score_ok(&sc), "%s %s: scalar kernel matches the exact reference on every clear ray", scene, kind);
    ok(sc.ambiguous * 50 <= n, "%s %s: at most 2%% of rays ambiguous (%zu of %zu)", scene, kind, sc.ambiguous, n);

    rs_trace_any(s, &rays, n, ha, &opt);
    size_t disagree = 0;
    for (size_t i = 0; i < n; i++) disagree += (h[i].prim == RS_INVALID) != (ha[i].prim == RS_INVALID);
    ok(disagree == 0, "%s %s: any-hit agrees with closest-hit on hit/miss (%zu disagree)", scene, kind, disagree);

    opt.isect = RS_ISECT_MOLLER_TRUMBORE;
    rs_trace_closest(s, &rays, n, h, &opt);
    sc = exact_score_hits(er, h, n);
    snprintf(what, sizeof what, "%s %s scalar moller-trumbore", scene, kind);
    report(what, &sc);
    ok(score_ok(&sc), "%s %s: Moller-Trumbore kernel matches on every clear ray", scene, kind);

    for (int m = 0; m < 2; m++) {
        embree_ref_trace(emb[m], &rays, n, h, 0, EMBREE_1, 2);
        sc = exact_score_hits(er, h, n);
        snprintf(what, sizeof what, "%s %s embree %s", scene, kind, m ? "robust" : "default");
        report(what, &sc);
        ok(score_ok(&sc), "%s %s: Embree (%s) matches on every clear ray", scene, kind, m ? "robust" : "default");
    }
    free(er);
    free(h);
    free(ha);
}

static void check_scene(const char *arg, size_t nrandom, int res)
{
    scene_data sd;
    rs_scene *s;
    if (tu_load(arg, &sd, &s) != 0) return;
    rs_mesh m = scene_data_mesh(&sd);
    exact_ref *ref = exact_ref_create(&m);
    char err[256];
    embree_ref *emb[2] = { embree_ref_create(&m, 0, 0, 2, err, sizeof err),
                           embree_ref_create(&m, 1, 0, 2, err, sizeof err) };
    if (!ok(ref && emb[0] && emb[1], "%s: reference and Embree scenes built", arg)) return;
    ray_buffer rb;
    raygen_random(s, nrandom, 7, &rb);
    check_rays(arg, "random", &sd, s, ref, emb, &rb);
    ray_buffer_free(&rb);
    if (sd.has_camera) {
        raygen_camera(&sd.cam, res, res, 1, 3, &rb);
        check_rays(arg, "camera", &sd, s, ref, emb, &rb);
        ray_buffer dr;
        raygen_diffuse(s, &sd, &rb, 5, &dr, NULL);
        check_rays(arg, "diffuse", &sd, s, ref, emb, &dr);
        ray_buffer_free(&dr);
        ray_buffer_free(&rb);
    }
    exact_ref_destroy(ref);
    embree_ref_destroy(emb[0]);
    embree_ref_destroy(emb[1]);
    rs_scene_destroy(s);
    scene_data_free(&sd);
}

int main(void)
{
    int fast = tu_fast();
    size_t n = fast ? 20000 : 200000;
    int res = fast ? 64 : 256;
    check_scene("proc:room", n, res);
    check_scene("proc:forest:50000", n, res);
    check_scene("proc:soup:20000", n, res);
    check_scene("proc:sphere:200", n, res);
    check_scene("cornellbox-glossy", n, res);
    if (!fast) {
        check_scene("sibenik", n, res);
        check_scene("conference", n, res);
        check_scene("dragon", n, res);
    }
    return tap_done();
}
