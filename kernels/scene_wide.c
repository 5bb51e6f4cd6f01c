/* Wide trees of a scene, collapsed on first use so that scenes traced only by the binary
 * kernels never pay for them. */
#include <stdlib.h>

#include "scene.h"

const rs_wbvh *rs_scene_wide(const rs_scene *cs, unsigned n)
{
    int k = n == 4 ? 0 : n == 8 ? 1 : n == 16 ? 2 : -1;
    if (k < 0 || !cs->nodes) return NULL;
    rs_scene *s = (rs_scene *)cs; /* the lazily built tree is not part of the scene's value */
    pthread_mutex_lock(&s->wide_lock);
    if (s->wide_state[k] == 0) {
        int ok = rs_wbvh_build(s->nodes, s->node_count, n, &s->wide[k]) == 0;
        s->wide_state[k] = ok ? 1 : -1;
    }
    const rs_wbvh *w = s->wide_state[k] == 1 ? &s->wide[k] : NULL;
    pthread_mutex_unlock(&s->wide_lock);
    return w;
}
