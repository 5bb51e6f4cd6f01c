/* libFuzzer target: arbitrary bits as rays (8 floats each) traced by every kernel at every
 * width, closest and any hit, into a fixed procedural scene. Invariants: a miss is the
 * documented record; a hit names a real triangle with finite t, u, v and tnear <= t <= tfar;
 * any-hit agrees with closest-hit on hit/miss for the same kernel. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "raysift.h"
#include "scene_data.h"

static rs_scene *scene;
static size_t ntri;

static void setup(void)
{
    scene_data sd;
    char err[256];
    if (scene_make_procedural("soup:300:5", &sd, err, sizeof err) != 0) abort();
    rs_mesh m = scene_data_mesh(&sd);
    if (rs_scene_create(&m, NULL, &scene) != RS_OK) abort();
    ntri = sd.triangle_count;
    scene_data_free(&sd);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (!scene) setup();
    size_t n = size / 32;
    if (n == 0 || n > 4096) return 0;
    float *a = malloc(n * 32);
    memcpy(a, data, n * 32);
    float *c[8];
    for (int k = 0; k < 8; k++) {
        c[k] = malloc(n * sizeof(float));
        for (size_t i = 0; i < n; i++) c[k][i] = a[8 * i + (size_t)k];
    }
    rs_rays r = { c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7] };
    rs_hit *h = malloc(n * sizeof *h), *g = malloc(n * sizeof *g);
    const rs_kernel kinds[7] = { RS_KERNEL_SCALAR, RS_KERNEL_STREAM, RS_KERNEL_PACKET,
                                 RS_KERNEL_WIDE, RS_KERNEL_WIDE, RS_KERNEL_WIDE, RS_KERNEL_WIDE_PACKET };
    const size_t single[7] = { 0, 0, 0, 1, SIZE_MAX, 0, 0 };
    for (int k = 0; k < 7; k++)
        for (unsigned w = 4; w <= 16; w *= 2) {
            rs_options o;
            rs_options_default(&o);
            o.kernel = kinds[k];
            o.width = w;
            o.single_below = single[k];
            o.stream_size = 1 + (size % 97);
            o.isect = (size & 1) ? RS_ISECT_MOLLER_TRUMBORE : RS_ISECT_WATERTIGHT;
            o.robust_bounds = (size & 2) == 0;
            if (rs_trace_closest(scene, &r, n, h, &o) != RS_OK) abort();
            if (rs_trace_any(scene, &r, n, g, &o) != RS_OK) abort();
            for (size_t i = 0; i < n; i++) {
                if (h[i].prim == RS_INVALID) {
                    if (!(h[i].t == INFINITY && h[i].u == 0 && h[i].v == 0)) abort();
                } else {
                    if (h[i].prim >= ntri || !isfinite(h[i].t) || !isfinite(h[i].u) || !isfinite(h[i].v)) abort();
                    if (!(h[i].t >= r.tnear[i] && h[i].t <= r.tfar[i])) abort();
                }
                if ((h[i].prim == RS_INVALID) != (g[i].prim == RS_INVALID)) abort();
            }
        }
    free(h);
    free(g);
    for (int k = 0; k < 8; k++) free(c[k]);
    free(a);
    return 0;
}
