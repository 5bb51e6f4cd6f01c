/* Wide trees of a scene, collapsed on first use so that scenes traced only by the binary
 * kernels never pay for them, with the structure-of-arrays triangle copy their single-ray
 * phase loads W triangles from. */
#include <stdlib.h>

#include "scene.h"

static int build_soa(rs_scene *s)
{
    if (s->tri_soa) return 0;
    float *a = calloc(9 * s->tri_count + 16, sizeof(float));
    if (!a) return -1;
    for (size_t i = 0; i < s->node_count; i++) {
        const rs_node *nd = &s->nodes[i];
        if (nd->count == 0) continue;
        float *blk = a + 9 * (size_t)nd->index;
        for (uint32_t l = 0; l < nd->count; l++)
            for (int k = 0; k < 9; k++)
                blk[(size_t)k * nd->count + l] = s->tri_verts[9 * ((size_t)nd->index + l) + (size_t)k];
    }
    s->tri_soa = a;
    return 0;
}

const rs_wbvh *rs_scene_wide(const rs_scene *cs, unsigned n)
{
    int k = n == 4 ? 0 : n == 8 ? 1 : n == 16 ? 2 : -1;
    if (k < 0 || !cs->nodes) return NULL;
    rs_scene *s = (rs_scene *)cs; /* the lazily built tree is not part of the scene's value */
    pthread_mutex_lock(&s->wide_lock);
    if (s->wide_state[k] == 0) {
        int ok = build_soa(s) == 0 && rs_wbvh_build(s->nodes, s->node_count, n, &s->wide[k]) == 0;
        s->wide_state[k] = ok ? 1 : -1;
    }
    const rs_wbvh *w = s->wide_state[k] == 1 ? &s->wide[k] : NULL;
    pthread_mutex_unlock(&s->wide_lock);
    return w;
}
