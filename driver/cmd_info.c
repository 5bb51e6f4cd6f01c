/* raysift info: what a scene holds and what its BVH costs. */
#include "cli.h"

#include <stdio.h>
#include <string.h>

static void usage(void)
{
    printf("usage: raysift info SCENE [--threads N] [--leaf N] [--kernel K] [--width W] [--lenient] [--quiet]\n"
           "\n"
           "Loads SCENE (a .glb/.gltf/.obj file, a manifest name, or proc:SPEC), builds its BVH and\n"
           "prints triangle counts (kept, dropped, degenerate), the bounding box, memory of the\n"
           "scene and the BVH (bytes per triangle), BVH statistics and the build time; then\n"
           "builds what kernel K at width W needs on its first call (the wide tree, for the\n"
           "wide kernels: rs_scene_prepare) and prints what the scene holds once it is ready\n"
           "to be traced by it, and the time until then.\n"
           "\n"
           "  --threads N   BVH build threads, 1..256 (default 2)\n"
           "  --leaf N      largest BVH leaf, 1..255 (default 4)\n"
           "  --kernel K    scalar|stream|packet|wide|wide-packet (default wide, the library's default)\n"
           "  --width W     4, 8 or 16 (default: the library's, 16 where built for AVX-512, else 8)\n"
           "  --lenient     load what can be read of a damaged scene file and report what was\n"
           "                skipped; default: refuse it\n");
}

int cmd_info(int argc, char **argv)
{
    const char *scene = NULL;
    unsigned threads = 2, leaf = 4;
    int lenient = 0, quiet = 0;
    rs_options to;
    rs_options_default(&to);
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { usage(); return 0; }
        else if (!strcmp(a, "--lenient")) lenient = 1;
        else if (!strcmp(a, "--quiet")) quiet = 1;
        else if (!strcmp(a, "--threads")) threads = (unsigned)cli_uint("info", a, cli_value("info", argc, argv, &i), 1, 256);
        else if (!strcmp(a, "--leaf")) leaf = (unsigned)cli_uint("info", a, cli_value("info", argc, argv, &i), 1, 255);
        else if (!strcmp(a, "--kernel")) {
            const cli_kernel *k = cli_kernel_parse("info", cli_value("info", argc, argv, &i), 0);
            if (k->lib < 0) cli_fail("info", "--kernel %s: info describes the library's kernels", k->name);
            to.kernel = (rs_kernel)k->lib;
        } else if (!strcmp(a, "--width")) {
            to.width = (unsigned)cli_uint("info", a, cli_value("info", argc, argv, &i), 4, 16);
            if (to.width != 4 && to.width != 8 && to.width != 16) cli_fail("info", "--width expects 4, 8 or 16");
        } else if (a[0] == '-' && a[1] == '-') cli_fail("info", "unknown option '%s' (see 'raysift info --help')", a);
        else if (scene) cli_fail("info", "more than one scene given ('%s' and '%s')", scene, a);
        else scene = a;
    }
    if (!scene) cli_fail("info", "no scene given (see 'raysift info --help')");
    scene_data sd;
    char err[1024];
    if (scene_load(scene, &sd, (lenient ? SCENE_LENIENT : 0u) | (quiet ? SCENE_QUIET : 0u), err, sizeof err) != 0) cli_fail("info", "%s", err);
    rs_build_options bo;
    rs_build_options_default(&bo);
    bo.threads = threads;
    bo.max_leaf_size = leaf;
    rs_mesh m = scene_data_mesh(&sd);
    rs_scene *s = NULL;
    rs_status st = rs_scene_create(&m, &bo, &s);
    if (st != RS_OK) cli_fail("info", "%s: cannot build the scene: %s", scene, rs_status_string(st));
    rs_scene_info in;
    rs_scene_get_info(s, &in);
    size_t kept = in.triangles - in.dropped_index - in.dropped_nonfinite - in.degenerate;
    printf("scene:            %s\n", sd.source);
    printf("triangles:        %zu\n", in.triangles);
    printf("  in the BVH:     %zu\n", kept);
    printf("  degenerate:     %zu (zero area, never hit)\n", in.degenerate);
    printf("  dropped:        %zu (%zu out-of-range index, %zu NaN/Inf/huge vertex)\n",
           in.dropped_index + in.dropped_nonfinite, in.dropped_index, in.dropped_nonfinite);
    printf("vertices:         %zu\n", sd.vertex_count);
    printf("materials:        %zu\n", sd.material_count);
    printf("normals:          %s\n", sd.normals ? "per vertex" : "none (face normals)");
    if (sd.skipped_primitives) printf("skipped:          %zu point/line primitives\n", sd.skipped_primitives);
    if (sd.skipped_unreadable) printf("skipped (lenient): %zu unreadable parts (the warnings name them)\n", sd.skipped_unreadable);
    printf("bounds:           (%g, %g, %g) .. (%g, %g, %g)\n", in.bounds_min[0], in.bounds_min[1],
           in.bounds_min[2], in.bounds_max[0], in.bounds_max[1], in.bounds_max[2]);
    double per = kept ? 1.0 / (double)kept : 0.0;
    printf("scene memory:     %zu bytes (%.1f bytes/triangle)\n", in.scene_bytes, in.scene_bytes * per);
    printf("bvh memory:       %zu bytes (%.1f bytes/triangle)\n", in.bvh_bytes, in.bvh_bytes * per);
    printf("bvh nodes:        %zu (%zu leaves, %.2f triangles/leaf)\n", in.nodes, in.leaves,
           in.leaves ? (double)kept / (double)in.leaves : 0.0);
    printf("bvh depth:        %u\n", in.max_depth);
    printf("bvh sah cost:     %.2f\n", in.sah_cost);
    printf("bvh build:        %.3f s (%u threads)\n", in.build_seconds, threads);
    st = rs_scene_prepare(s, &to);
    if (st != RS_OK) cli_fail("info", "%s: cannot prepare the scene: %s", scene, rs_status_string(st));
    rs_scene_get_info(s, &in);
    printf("wide trees:       %zu bytes (%.1f bytes/triangle), built in %.3f s\n", in.wide_bytes,
           in.wide_bytes * per, in.wide_seconds);
    printf("ready (%s W=%u): %zu bytes held (%.1f bytes/triangle), %.3f s from the start of the build\n",
           to.kernel == RS_KERNEL_SCALAR ? "scalar" : to.kernel == RS_KERNEL_STREAM ? "stream" :
           to.kernel == RS_KERNEL_PACKET ? "packet" : to.kernel == RS_KERNEL_WIDE ? "wide" : "wide-packet",
           to.width, in.held_bytes, in.held_bytes * per, in.build_seconds + in.wide_seconds);
    printf("trace workspace:  %zu bytes per ray in flight, per thread (stream and wide kernels: a\n"
           "                  stream of up to stream_size rays per thread, freed by each call)\n",
           in.workspace_bytes_per_ray);
    printf("stream size:      %zu rays by default (%.1f MB of workspace per thread)\n", in.stream_size,
           (double)in.stream_size * (double)in.workspace_bytes_per_ray / 1e6);
    if (sd.has_camera)
        printf("camera:           eye (%g, %g, %g) at (%g, %g, %g) up (%g, %g, %g) fovy %g\n",
               sd.cam.eye[0], sd.cam.eye[1], sd.cam.eye[2], sd.cam.at[0], sd.cam.at[1], sd.cam.at[2],
               sd.cam.up[0], sd.cam.up[1], sd.cam.up[2], sd.cam.fovy_deg);
    rs_scene_destroy(s);
    scene_data_free(&sd);
    return 0;
}
