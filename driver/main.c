/* raysift: the command-line driver. Each subcommand lives in its own cmd_*.c file and uses
 * only include/raysift.h from the library. */
#include "cli.h"
#include "embree_ref.h"

#include <stdio.h>
#include <string.h>

static void usage(void)
{
    printf("raysift %s: SIMD ray stream tracing\n"
           "\n"
           "usage: raysift COMMAND [options]   (raysift COMMAND --help for each)\n"
           "\n"
           "  trace    trace an RSRAYS01 rays file into an RSHITS01 hits file\n"
           "  render   render an image: tiles as ray streams, one diffuse bounce per hit\n"
           "  rays     generate random, camera or diffuse-bounce rays\n"
           "  info     scene statistics: triangles, bounds, BVH, memory, build time\n"
           "  scenes   list the scene manifests and procedural scenes\n"
           "  compare  how two hits files differ\n"
           "  version  print the version and the Embree version\n"
           "\n"
           "Scenes: a .glb/.gltf/.obj path, a manifest name (scenes/NAME.scene, assets under\n"
           "$RAYSIFT_SCENES or ../shared/scenes), or proc:room, proc:forest:N, proc:soup:N, proc:sphere:K.\n",
           RAYSIFT_VERSION);
}

int main(int argc, char **argv)
{
    if (argc < 2) { usage(); return 2; }
    const char *c = argv[1];
    if (!strcmp(c, "--help") || !strcmp(c, "-h") || !strcmp(c, "help")) { usage(); return 0; }
    if (!strcmp(c, "trace")) return cmd_trace(argc - 1, argv + 1);
    if (!strcmp(c, "rays")) return cmd_rays(argc - 1, argv + 1);
    if (!strcmp(c, "info")) return cmd_info(argc - 1, argv + 1);
    if (!strcmp(c, "scenes")) return cmd_scenes(argc - 1, argv + 1);
    if (!strcmp(c, "compare")) return cmd_compare(argc - 1, argv + 1);
    if (!strcmp(c, "render")) return cmd_render(argc - 1, argv + 1);
    if (!strcmp(c, "version") || !strcmp(c, "--version")) {
        printf("raysift %s (%s)\n", RAYSIFT_VERSION, embree_ref_version());
        return 0;
    }
    cli_fail(NULL, "unknown command '%s' (see 'raysift --help')", c);
}
