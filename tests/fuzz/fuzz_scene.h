/* What the loader fuzz targets do with a scene that loaded: the library builds it (up to
 * 200,000 triangles, to keep each input fast) and traces one ray through it; then the
 * scene is freed. Must never crash, leak or hang. */
#ifndef RS_FUZZ_SCENE_H
#define RS_FUZZ_SCENE_H

#include "raysift.h"
#include "scene_data.h"

static void fuzz_trace_scene(scene_data *sd)
{
    rs_mesh m = scene_data_mesh(sd);
    rs_scene *s = NULL;
    if (sd->triangle_count < 200000 && rs_scene_create(&m, NULL, &s) == RS_OK) {
        float ox = 0.25f, oy = 0.25f, oz = 5, dx = 0, dy = 0, dz = -1, tn = 0, tf = 1e30f;
        rs_rays r = { &ox, &oy, &oz, &dx, &dy, &dz, &tn, &tf };
        rs_hit h;
        rs_trace_closest(s, &r, 1, &h, NULL);
        rs_scene_destroy(s);
    }
    scene_data_free(sd);
}

#endif /* RS_FUZZ_SCENE_H */
