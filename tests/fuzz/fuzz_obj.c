/* libFuzzer target: arbitrary bytes as an OBJ file, strict and lenient, then, if it loads,
 * the library builds and traces the scene (fuzz_scene.h). */
#include <stdint.h>
#include <stdlib.h>

#include "fuzz_scene.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    for (unsigned flags = SCENE_QUIET; flags <= (SCENE_QUIET | SCENE_LENIENT); flags += SCENE_LENIENT) {
        scene_data sd;
        char err[512];
        if (scene_load_obj_memory((const char *)data, size, &sd, flags, err, sizeof err) == 0) fuzz_trace_scene(&sd);
    }
    return 0;
}
