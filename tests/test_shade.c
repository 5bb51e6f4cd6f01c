/* The SPMD stages against their scalar twins, bit for bit (issue 20): camera rays
 * (raygen_camera_rays against raygen_camera_ray), the bounce rays of shading stage 1 in
 * both layouts (the hits grouped, and the primary layout with invalid lanes), and stage
 * 2's radiance, on procedural scenes whose hits cover many materials, triangle sizes,
 * misses and bounce misses; and the SPMD counters' lane accounting (active = hits, issued
 * = whole vectors). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "raygen.h"
#include "shade.h"
#include "tap.h"
#include "testutil.h"

static int same_rays(const ray_buffer *a, const ray_buffer *b)
{
    if (a->count != b->count) return 0;
    const float *x[8] = { a->org_x, a->org_y, a->org_z, a->dir_x, a->dir_y, a->dir_z, a->tnear, a->tfar };
    const float *y[8] = { b->org_x, b->org_y, b->org_z, b->dir_x, b->dir_y, b->dir_z, b->tnear, b->tfar };
    for (int k = 0; k < 8; k++)
        if (a->count && memcmp(x[k], y[k], a->count * sizeof(float)) != 0) return 0;
    return 1;
}

static void check_scene(const char *arg, int res, int spp)
{
    scene_data sd;
    rs_scene *s;
    if (tu_load(arg, &sd, &s) != 0) return;
    /* one tile of res x res pixels, spp samples, in the renderer's order (sample-major) */
    size_t npix = (size_t)res * (size_t)res, n = npix * (size_t)spp;
    uint32_t *pix = malloc(npix * sizeof *pix);
    for (size_t p = 0; p < npix; p++) pix[p] = (uint32_t)p;
    ray_buffer a, b;
    ray_buffer_alloc(&a, n);
    ray_buffer_alloc(&b, n);
    sample_id *ids = malloc(n * sizeof *ids);
    for (int si = 0; si < spp; si++) {
        raygen_camera_rays(&sd.cam, res, res, pix, npix, si, spp > 1, 11, &a, (size_t)si * npix);
        for (size_t p = 0; p < npix; p++) {
            float o[3], d[3];
            raygen_camera_ray(&sd.cam, res, res, (int)(p % (size_t)res), (int)(p / (size_t)res), si, spp > 1, 11, o, d);
            ray_buffer_set(&b, (size_t)si * npix + p, o, d, 0.0f, INFINITY);
            ids[(size_t)si * npix + p] = (sample_id){ (uint32_t)p, (uint32_t)si };
        }
    }
    ok(same_rays(&a, &b), "%s: %zu camera rays of the SPMD loop are raygen_camera_ray's, bit for bit", arg, n);
    rs_hit *h1 = malloc(n * sizeof *h1), *h2 = malloc(n * sizeof *h2);
    rs_rays rr = ray_buffer_view(&a);
    rs_trace_closest(s, &rr, n, h1, NULL);
    size_t nhit = 0;
    for (size_t i = 0; i < n; i++) nhit += h1[i].prim != RS_INVALID;
    diag("%s: %zu of %zu camera rays hit", arg, nhit, n);
    uint32_t *src_a = malloc(n * sizeof *src_a), *src_b = malloc(n * sizeof *src_b), *order = malloc(n * sizeof *order);
    for (int keep = 0; keep <= 1; keep++) {
        for (unsigned width = 4; width <= 16; width *= 4) {
            rs_stats st;
            memset(&st, 0, sizeof st);
            shade_ctx c = { &sd, width, 5, 0.3f, &st };
            ray_buffer ba, bb;
            ray_buffer_alloc(&ba, n);
            ray_buffer_alloc(&bb, n);
            size_t na = shade_spawn_bounces(&c, &a, h1, ids, keep, &ba, src_a, order);
            c.stats = NULL;
            size_t nb = shade_ref_spawn_bounces(&c, &a, h1, ids, keep, &bb, src_b, order);
            ok(na == nb && same_rays(&ba, &bb) && memcmp(src_a, src_b, na * sizeof *src_a) == 0,
               "%s: %s: %zu bounce rays the twin's, bit for bit (W = %u)", arg, keep ? "primary layout" : "grouped", na,
               width);
            ok(st.shade_active == nhit && st.shade_issued >= nhit && st.shade_issued < nhit + 16 * (nhit / 256 + 1) &&
                   st.shade_issued % 16 == 0 && st.shade_ops * width == st.shade_issued,
               "%s: stage 1 counts %llu active of %llu issued lanes in %llu ops (whole 16-lane blocks)", arg,
               (unsigned long long)st.shade_active, (unsigned long long)st.shade_issued,
               (unsigned long long)st.shade_ops);
            if (!keep && width == 4) {
                rs_rays br = ray_buffer_view(&ba);
                rs_trace_closest(s, &br, na, h2, NULL);
                uint32_t *bounce_of = malloc(n * sizeof *bounce_of);
                for (size_t i = 0; i < n; i++) bounce_of[i] = UINT32_MAX;
                size_t nb2 = 0;
                for (size_t j = 0; j < na; j++) { bounce_of[src_a[j]] = (uint32_t)j; nb2 += h2[j].prim != RS_INVALID; }
                /* some hits without a bounce: every 7th (the radiance's "no bounce" lanes) */
                for (size_t i = 0; i < n; i += 7) bounce_of[i] = UINT32_MAX;
                float *ra = malloc(3 * n * sizeof *ra), *rb = malloc(3 * n * sizeof *rb);
                memset(ra, 0xff, 3 * n * sizeof *ra);
                memset(rb, 0xee, 3 * n * sizeof *rb);
                shade_radiance(&c, &a, h1, &ba, h2, bounce_of, order, ra);
                shade_ref_radiance(&c, &a, h1, &ba, h2, bounce_of, order, rb);
                ok(memcmp(ra, rb, 3 * n * sizeof *ra) == 0,
                   "%s: radiance of %zu samples the twin's, bit for bit (%zu bounce hits, %zu bounce misses)", arg, n,
                   nb2, na - nb2);
                free(ra);
                free(rb);
                free(bounce_of);
            }
            ray_buffer_free(&ba);
            ray_buffer_free(&bb);
        }
    }
    free(src_a); free(src_b); free(order); free(h1); free(h2); free(ids); free(pix);
    ray_buffer_free(&a);
    ray_buffer_free(&b);
    rs_scene_destroy(s);
    scene_data_free(&sd);
}

int main(void)
{
    check_scene("proc:room", 48, 3);
    check_scene("proc:forest:20000", 40, 2);
    check_scene("proc:soup:3000:7", 40, 1);
    check_scene("proc:sphere:24", 33, 2); /* a block size that is not a multiple of anything */
    return tap_done();
}
