/* Bench scene loading with procedural stand-ins (see scene_pick.h). */
#include "scene_pick.h"
#include "scene_paths.h"

#include <stdio.h>

int bench_load_scene(const char *name, scene_data *sd, char *used, size_t ulen)
{
    char err[1024];
    snprintf(used, ulen, "%s", name);
    if (scene_load(name, sd, 1, err, sizeof err) == 0) return 0;
    manifest m;
    if (manifest_read(name, &m, err, sizeof err) == 0 && m.fallback[0]) {
        fprintf(stderr, "rsbench: %s is absent: using its procedural stand-in %s\n", name, m.fallback);
        snprintf(used, ulen, "%s (stand-in: %s)", name, m.fallback);
        camera cam = m.cam;
        if (scene_load(m.fallback, sd, 1, err, sizeof err) == 0) {
            (void)cam; /* the stand-in keeps its own camera */
            return 0;
        }
    }
    fprintf(stderr, "rsbench: %s\n", err);
    return -1;
}
