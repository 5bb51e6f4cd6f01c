/* Where scene manifests and assets are found, and the manifest format (driver/scene_load.c). */
#ifndef RS_SCENE_PATHS_H
#define RS_SCENE_PATHS_H

#include <stddef.h>
#include "scene_data.h"

/* One scenes/NAME.scene file. */
typedef struct manifest {
    char name[128];
    char title[256];
    char file[512];     /* asset path relative to the asset directory */
    char fallback[256]; /* procedural stand-in when the asset is absent (bench), or "" */
    int has_camera;
    camera cam;
} manifest;

/* Manifest directory: $RAYSIFT_MANIFESTS, else scenes/ beside the executable's parent.
   Returns 0 if it exists. */
int scene_manifest_dir(char *out, size_t len);
/* Asset directory: $RAYSIFT_SCENES, else ../shared/scenes. Returns 0 if it exists. */
int scene_asset_dir(char *out, size_t len);
/* Reads scenes/NAME.scene. Returns 0, or -1 with a one-line reason. */
int manifest_read(const char *name, manifest *m, char *err, size_t errlen);

#endif /* RS_SCENE_PATHS_H */
