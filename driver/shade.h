/* The renderer's shading stages, run as stream filters (Gribble & Ramani 2008): the
 * traced primary stream is split into hits and misses, the hits are grouped by material,
 * and each group is processed W elements at a time, first to spawn one diffuse bounce ray
 * per hit, then to compute each sample's radiance, as `#pragma omp simd` loops over SoA
 * blocks (shade.c). Lane use is counted in rs_stats' shade_* fields: the lanes of those
 * vector loops, a block's padding lanes issued but inactive. */
#ifndef RS_SHADE_H
#define RS_SHADE_H

#include <stdint.h>
#include "raysift.h"
#include "rayfile.h"
#include "scene_data.h"

typedef struct shade_ctx {
    const scene_data *sd;
    unsigned width;     /* W of the shading groups */
    uint64_t seed;
    float occ_range;    /* distance at which a bounce hit counts as fully lit (see shade.c) */
    rs_stats *stats;    /* NULL: no counting */
} shade_ctx;

/* The renderer's context for scene sd (built as s): shading width W, the sample seed, and
   an occlusion range of a tenth of the scene box's diagonal; no counting. */
shade_ctx shade_context(const scene_data *sd, const rs_scene *s, unsigned width, uint64_t seed);

/* Per-ray identity of a sample: the pixel (global index) and the sample number, the only
   inputs of its random numbers. */
typedef struct sample_id {
    uint32_t pixel, sample;
} sample_id;

/* Stage 1: for each primary hit, writes one bounce ray into bounce. With keep_layout the
   bounce stream has the primary stream's length and order, misses becoming invalid rays
   (inactive packet lanes, as in the paper's packet tracer); otherwise it holds only the
   hits, grouped by material. src[j] is the primary ray of bounce ray j. Returns the
   bounce stream's length. order is scratch of n entries. */
size_t shade_spawn_bounces(const shade_ctx *c, const ray_buffer *prim, const rs_hit *h1,
                           const sample_id *ids, int keep_layout, ray_buffer *bounce,
                           uint32_t *src, uint32_t *order);

/* Stage 2: the radiance of every primary ray into rgb (3 per ray): sky on a primary miss;
   otherwise albedo * (sky on a bounce miss, else the bounce hit's albedo times a simple
   sky-light term). bounce_of[i] is ray i's bounce index or UINT32_MAX; order is scratch. */
void shade_radiance(const shade_ctx *c, const ray_buffer *prim, const rs_hit *h1,
                    const ray_buffer *bounce, const rs_hit *h2, const uint32_t *bounce_of,
                    uint32_t *order, float *rgb);

/* The scalar twin of both stages (shade_ref.c): one hit at a time, the same records and
   radiance bit for bit; its counters count one W-wide operation per W hits of one
   material (the stages above count the lanes of their vector loops: shade.c). */
size_t shade_ref_spawn_bounces(const shade_ctx *c, const ray_buffer *prim, const rs_hit *h1,
                               const sample_id *ids, int keep_layout, ray_buffer *bounce,
                               uint32_t *src, uint32_t *order);
void shade_ref_radiance(const shade_ctx *c, const ray_buffer *prim, const rs_hit *h1,
                        const ray_buffer *bounce, const rs_hit *h2, const uint32_t *bounce_of,
                        uint32_t *order, float *rgb);

#endif /* RS_SHADE_H */
