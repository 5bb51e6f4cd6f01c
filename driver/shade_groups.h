/* What both forms of the shading stages share (shade.c, the SPMD stages, and shade_ref.c,
 * their scalar twin): a hit's triangle vertices and the grouping of a stream's hits by
 * material, which is how the stream filter hands them to shading (Gribble & Ramani 2008). */
#ifndef RS_SHADE_GROUPS_H
#define RS_SHADE_GROUPS_H

#include <string.h>
#include "shade.h"

/* Vertex k (0..2) of triangle prim. */
static inline const float *tri_vertex(const scene_data *sd, uint32_t prim, int k)
{
    return sd->positions + 3 * (size_t)sd->indices[3 * (size_t)prim + k];
}

/* Counting sort of the hits by material: order[0..nh) lists the hit rays grouped by
   material, stably (in ray order when there are more than 256 materials). Returns nh. */
static inline size_t group_hits(const shade_ctx *c, const rs_hit *h, size_t n, uint32_t *order)
{
    size_t nm = c->sd->material_count ? c->sd->material_count : 1;
    size_t counts[257];
    size_t nh = 0;
    if (nm > 256) {
        for (size_t i = 0; i < n; i++)
            if (h[i].prim != RS_INVALID) order[nh++] = (uint32_t)i;
        return nh;
    }
    memset(counts, 0, sizeof counts);
    for (size_t i = 0; i < n; i++)
        if (h[i].prim != RS_INVALID) counts[c->sd->tri_material[h[i].prim] + 1]++;
    for (size_t m = 1; m <= nm; m++) counts[m] += counts[m - 1];
    for (size_t i = 0; i < n; i++)
        if (h[i].prim != RS_INVALID) order[counts[c->sd->tri_material[h[i].prim]]++] = (uint32_t)i;
    return counts[nm - 1];
}

#endif /* RS_SHADE_GROUPS_H */
