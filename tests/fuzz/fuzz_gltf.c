/* libFuzzer target: arbitrary bytes as a glTF file (binary or JSON), then, if it loads,
 * the library builds and traces the scene. Must never crash, leak or hang. */
#include <stdint.h>
#include <stdlib.h>

#include "raysift.h"
#include "scene_data.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    scene_data sd;
    char err[512];
    if (scene_load_gltf_memory(data, size, &sd, 1, err, sizeof err) != 0) return 0;
    rs_mesh m = scene_data_mesh(&sd);
    rs_scene *s = NULL;
    if (sd.triangle_count < 200000 && rs_scene_create(&m, NULL, &s) == RS_OK) {
        float ox = 0, oy = 0, oz = 5, dx = 0, dy = 0, dz = -1, tn = 0, tf = 1e30f;
        rs_rays r = { &ox, &oy, &oz, &dx, &dy, &dz, &tn, &tf };
        rs_hit h;
        rs_trace_closest(s, &r, 1, &h, NULL);
        rs_scene_destroy(s);
    }
    scene_data_free(&sd);
    return 0;
}
