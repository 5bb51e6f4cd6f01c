/* libFuzzer target: arbitrary bytes as a glTF file (binary or JSON), then, if it loads,
 * the library builds and traces the scene (fuzz_scene.h). */
#include <stdint.h>
#include <stdlib.h>

#include "fuzz_scene.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    scene_data sd;
    char err[512];
    if (scene_load_gltf_memory(data, size, &sd, 1, err, sizeof err) == 0) fuzz_trace_scene(&sd);
    return 0;
}
