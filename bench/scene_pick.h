/* Scene loading for the bench programs: a manifest scene, or its procedural stand-in
 * (the manifest's "fallback") when the asset is absent, said on stderr and in the name. */
#ifndef RS_BENCH_SCENE_PICK_H
#define RS_BENCH_SCENE_PICK_H

#include <stddef.h>
#include "scene_data.h"

/* Loads name (manifest, path or proc:) into sd; used receives the display name.
   Returns 0, or -1 with a message on stderr. */
int bench_load_scene(const char *name, scene_data *sd, char *used, size_t ulen);

#endif /* RS_BENCH_SCENE_PICK_H */
