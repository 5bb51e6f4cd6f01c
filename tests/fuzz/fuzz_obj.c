/* libFuzzer target: arbitrary bytes as an OBJ file, strict and lenient, then, if it loads,
 * the library builds and traces the scene. Must never crash, leak or hang. */
#include <stdint.h>
#include <stdlib.h>

#include "raysift.h"
#include "scene_data.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    for (unsigned flags = SCENE_QUIET; flags <= (SCENE_QUIET | SCENE_LENIENT); flags += SCENE_LENIENT) {
        scene_data sd;
        char err[512];
        if (scene_load_obj_memory((const char *)data, size, &sd, flags, err, sizeof err) != 0) continue;
        rs_mesh m = scene_data_mesh(&sd);
        rs_scene *s = NULL;
        if (sd.triangle_count < 200000 && rs_scene_create(&m, NULL, &s) == RS_OK) {
            float ox = 0.25f, oy = 0.25f, oz = 5, dx = 0, dy = 0, dz = -1, tn = 0, tf = 1e30f;
            rs_rays r = { &ox, &oy, &oz, &dx, &dy, &dz, &tn, &tf };
            rs_hit h;
            rs_trace_closest(s, &r, 1, &h, NULL);
            rs_scene_destroy(s);
        }
        scene_data_free(&sd);
    }
    return 0;
}
