/* raysift's renderer: the paper's experiment as a picture. Tiles of T x T pixels x spp
 * samples are one ray stream each (32x32x16 = 16,384 rays, 64x64x16 = 65,536); every
 * primary hit spawns exactly one diffuse bounce; tiles are spread over OpenMP threads.
 * A sample's random numbers depend only on its pixel, sample and bounce, and each pixel
 * sums its samples in a fixed order, so the image does not depend on the thread count,
 * and two kernels give the same pixel wherever they give the same hits. */
#ifndef RS_RENDER_H
#define RS_RENDER_H

#include <stdint.h>
#include "embree_ref.h"
#include "raysift.h"
#include "scene_data.h"

typedef enum render_kernel { RK_SCALAR = 0, RK_STREAM, RK_PACKET, RK_EMBREE, RK_WIDE, RK_WIDE_PACKET } render_kernel;

typedef struct render_cfg {
    int w, h, spp, tile;        /* resolution, samples per pixel, tile size */
    render_kernel kernel;
    unsigned width;             /* SIMD width (stream/packet), also the packet pixel block */
    size_t single_below;        /* wide kernel: rs_options.single_below (0 = default) */
    unsigned threads;
    uint64_t seed;
    camera cam;
    rs_isect isect;
    int robust;
    int progress;               /* 0 quiet, 1 a line per stage, 2 a live bar (terminal) */
    int stats;                  /* count SIMD efficiency (primary and bounce separately) */
    int tile_stride;            /* render only every k-th 64x64 region in scan order (0 or 1: all) */
} render_cfg;

typedef struct render_result {
    float *rgb;                 /* w*h*3, linear */
    float *depth;               /* w*h: primary hit distance of sample 0 (inf on a miss) */
    uint32_t *prim;             /* w*h: primary triangle of sample 0 */
    uint64_t *hitsig;           /* w*h: a hash of every sample's primary and bounce hit
                                   (prim and t bits): equal signatures mean equal hits */
    uint64_t *primsig;          /* w*h: the same over the triangles only */
    uint64_t primary_rays, bounce_rays;
    double seconds;             /* wall time of the whole render */
    rs_stats primary, bounce;   /* counters when cfg->stats */
} render_result;

/* Renders; s (raysift kernels) or e (Embree) must be given for the chosen kernel.
   Returns 0, or -1 when out of memory (err says so). */
int render(const rs_scene *s, const embree_ref *e, const scene_data *sd, const render_cfg *cfg,
           render_result *out, char *err, size_t errlen);
void render_result_free(render_result *r);

/* Per-pixel traversal cost: box tests of the single-ray (scalar) traversal of each
   pixel's centre ray, w*h floats. Returns NULL when out of memory. */
float *render_cost_map(const rs_scene *s, const camera *cam, int w, int h, unsigned threads);

#endif /* RS_RENDER_H */
