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

struct render_deal;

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
    const struct render_deal *deal; /* NULL: this process renders every tile (raysift-mpi:
                                       the ranks share them, driver/mpi/render_deal.c) */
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
    uint64_t tiles_done;        /* tiles rendered so far (the progress bar); atomic */
} render_result;

/* How the tiles are dealt when several processes render one image (raysift-mpi). Tiles
   are numbered in scan order, 0 .. render_tile_count - 1. */
typedef struct render_deal {
    void *ctx;
    /* Once the outputs exist, before any tile: out is the image being rendered (a dealer
       may write other processes' tiles into it and add to its counters). 0, or -1 with err. */
    int (*start)(void *ctx, render_result *out, char *err, size_t errlen);
    /* The next tile for this process, or -1 when none is left. Any render thread may call it. */
    long (*next)(void *ctx);
    /* Tile t is rendered into out: its rays (primary, bounce). Any render thread may call it. */
    void (*done)(void *ctx, long t, const render_result *out, uint64_t primary, uint64_t bounce);
    /* After this process's last tile (ok: 0 if it failed): waits for the tiles the others
       render (rank 0) or says it is finished. 0, or -1 with err. */
    int (*finish)(void *ctx, int ok, char *err, size_t errlen);
} render_deal;

/* Tiles of the image in scan order. */
long render_tile_count(const render_cfg *cfg);
/* 1 if tile t is rendered (--region-stride). */
int render_tile_selected(const render_cfg *cfg, long t);
/* The next selected tile from a counter shared by every thread that takes tiles (an atomic
   increment: any thread may call it), or -1 when none is left. Start *next at 0. */
long render_tile_take(const render_cfg *cfg, long *next);
/* The pixels (row-major indices) of tile t in the order the renderer traces them; pix
   holds tile*tile entries. Returns their count. */
size_t render_tile_pixels(const render_cfg *cfg, long t, uint32_t *pix);

/* Renders; s (raysift kernels) or e (Embree) must be given for the chosen kernel.
   Returns 0, or -1 when out of memory (err says so). */
int render(const rs_scene *s, const embree_ref *e, const scene_data *sd, const render_cfg *cfg,
           render_result *out, char *err, size_t errlen);
void render_result_free(render_result *r);

/* Per-pixel traversal cost: box tests of the single-ray (scalar) traversal of each
   pixel's centre ray, w*h floats. Returns NULL when out of memory. */
float *render_cost_map(const rs_scene *s, const camera *cam, int w, int h, unsigned threads);

#endif /* RS_RENDER_H */
