/* raysift render's options and outputs, shared by raysift and raysift-mpi (driver/mpi/),
 * so that both take exactly the same options and write exactly the same files. */
#ifndef RS_CMD_RENDER_H
#define RS_CMD_RENDER_H

#include "render.h"

typedef struct render_args {
    const char *scene, *out, *depth_out, *prim_out, *heat_out;
    const char *kernel_name;
    render_cfg c;               /* the render; c.cam is set by render_args_camera */
    camera cam;                 /* --eye/--at/--up/--fov as given ... */
    int have[4];                /* ... and which of them were */
    int quiet, lenient;
} render_args;

/* Parses raysift render's options into *a (a failure names the option, exit status 2).
   Returns 1 if --help was asked (the usage is printed on stdout), else 0. */
int render_args_parse(int argc, char **argv, render_args *a);

/* The scene-load flags the options ask for (SCENE_QUIET, SCENE_LENIENT). */
unsigned render_args_load_flags(const render_args *a);

/* Sets a->c.cam from the scene's camera and the options; fails if there is neither. */
void render_args_camera(render_args *a, const scene_data *sd);

/* Writes the image and the extra outputs the options name (the heatmap traces s), then,
   unless quiet, the summary line (stderr) and with --stats the counters (stdout). Fails
   (exit status 2) if a file cannot be written. */
void render_write_outputs(const render_args *a, const rs_scene *s, const render_result *r);

#endif /* RS_CMD_RENDER_H */
