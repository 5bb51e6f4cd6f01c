/* raysift render: the paper's experiment as an image (see render.h). */
#include "cli.h"
#include "embree_ref.h"
#include "image.h"
#include "cmd_render.h"
#include "render.h"
#include "stats_print.h"

#include <libgen.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const char *const isects[] = { "watertight", "mt", NULL };
static const char *const bounds[] = { "robust", "fast", NULL };

static void usage(void)
{
    printf("usage: raysift render --scene S [options]\n"
           "\n"
           "Renders S with the paper's experiment: jittered pinhole samples, one cosine-weighted\n"
           "diffuse bounce per primary hit, a sky and a simple sky-light term (docs/design.md).\n"
           "A tile of TxT pixels x spp samples is one ray stream.\n"
           "\n"
           "  --scene S          a .glb/.gltf/.obj file, a manifest name, or proc:SPEC\n"
           "  --res W[xH]        resolution, 1..16384 (default 1024; H defaults to W)\n"
           "  --spp N            samples per pixel, 1..4096 (default 16)\n"
           "  --tile T           tile size: 32 | 64 (default 64)\n"
           "  --kernel K         wide (default: stream filtering over a W-ary tree) | stream\n"
           "                     (binary tree) | packet | wide-packet (packets over the W-ary tree) |\n"
           "                     scalar | embree\n"
           "  --width W          SIMD width and packet block: 4 (2x2) | 8 (4x2) | 16 (4x4) (default:\n"
           "                     the library's, 16 where built for AVX-512, else 8)\n"
           "  --single-below N   wide: substreams under N rays go one ray at a time, 1..16777216\n"
           "                     (default 1: never) | always\n"
           "  --threads N        OpenMP threads over tiles, 1..256 (default 2)\n"
           "  --out F            image: .exr (linear float) or .png (sRGB 8-bit); default render.png\n"
           "  --depth-out F      primary hit distance (EXR: raw; PNG: scaled to the farthest hit)\n"
           "  --prim-out F       primary triangle id in false colour\n"
           "  --heatmap-out F    box tests of each pixel's single-ray traversal, blue (few) to red\n"
           "  --eye X,Y,Z --at X,Y,Z --up X,Y,Z --fov DEG   camera (default: the scene's)\n"
           "  --seed N           sample seed (default 1)\n"
           "  --isect T          watertight (default) | mt;  --bounds robust (default) | fast\n"
           "  --stats            print SIMD efficiency of the primary and the bounce rays\n"
           "  --region-stride K  render only every K-th 64x64 region (scan order), 1..64 (default 1:\n"
           "                     all); the bench's efficiency table uses 2 at 1024x1024\n"
           "  --quiet            no progress and no summary\n"
           "  --lenient          load what can be read of a damaged scene file (skipped parts\n"
           "                     counted, one warning per kind); default: refuse it\n"
           "\n"
           "Exit status: 0 on success, 2 on bad arguments, unreadable scenes or unwritable output.\n");
}

static void check_out(const char *opt, const char *path)
{
    if (!path) return;
    if (!image_format_ok(path)) cli_fail("render", "%s %s: unknown image type (use .exr or .png)", opt, path);
    char buf[4096];
    snprintf(buf, sizeof buf, "%s", path);
    const char *dir = dirname(buf);
    if (access(dir, W_OK) != 0) cli_fail("render", "%s: cannot write: directory %s is not writable", path, dir);
}

static void write_or_fail(const char *path, int w, int h, const float *rgb)
{
    char err[1024];
    if (image_write_rgb(path, w, h, rgb, err, sizeof err) != 0) cli_fail("render", "%s", err);
}

/* Blue -> cyan -> green -> yellow -> red for x in [0, 1]. */
static void heat(float x, float *c)
{
    x = fmaxf(0.0f, fminf(1.0f, x));
    c[0] = fminf(1.0f, fmaxf(0.0f, 4.0f * x - 2.0f));
    c[1] = x < 0.25f ? 4.0f * x : x > 0.75f ? 4.0f - 4.0f * x : 1.0f;
    c[2] = fminf(1.0f, fmaxf(0.0f, 2.0f - 4.0f * x));
}

int render_args_parse(int argc, char **argv, render_args *ra)
{
    memset(ra, 0, sizeof *ra);
    ra->out = "render.png";
    render_cfg *cp = &ra->c;
    render_cfg c;
    memset(&c, 0, sizeof c);
    c.w = c.h = 1024;
    c.spp = 16;
    c.tile = 64;
    c.kernel = RK_WIDE;
    const char *kernel_name = "wide";
    rs_options lib_defaults;
    rs_options_default(&lib_defaults);
    c.width = lib_defaults.width; /* the native width: 16 lanes elsewhere are GCC's emulation */
    c.threads = 2;
    c.seed = 1;
    c.robust = 1;
    int quiet = 0, isect = 0, bnd = 0, lenient = 0;
    int *have = ra->have;
    camera cam = { { 0, 0, 0 }, { 0, 0, -1 }, { 0, 1, 0 }, 60 };
    const char *scene = NULL, *out = ra->out, *depth_out = NULL, *prim_out = NULL, *heat_out = NULL;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { if (cli_rank == 0) usage(); return 1; }
        else if (!strcmp(a, "--scene")) scene = cli_value("render", argc, argv, &i);
        else if (!strcmp(a, "--res")) cli_res("render", cli_value("render", argc, argv, &i), &c.w, &c.h);
        else if (!strcmp(a, "--spp")) c.spp = (int)cli_uint("render", a, cli_value("render", argc, argv, &i), 1, 4096);
        else if (!strcmp(a, "--tile")) {
            const char *v = cli_value("render", argc, argv, &i);
            c.tile = (int)cli_uint("render", a, v, 32, 64);
            if (c.tile != 32 && c.tile != 64) cli_fail("render", "--tile expects 32 or 64, got '%s'", v);
        }
        else if (!strcmp(a, "--kernel")) {
            const cli_kernel *k = cli_kernel_parse("render", cli_value("render", argc, argv, &i), 0);
            c.kernel = k->lib < 0 ? RK_EMBREE : k->lib == RS_KERNEL_SCALAR ? RK_SCALAR : k->lib == RS_KERNEL_STREAM ? RK_STREAM
                     : k->lib == RS_KERNEL_PACKET ? RK_PACKET : k->lib == RS_KERNEL_WIDE ? RK_WIDE : RK_WIDE_PACKET;
            kernel_name = k->name;
        }
        else if (!strcmp(a, "--single-below")) {
            const char *v = cli_value("render", argc, argv, &i);
            c.single_below = !strcmp(v, "always") ? SIZE_MAX : (size_t)cli_uint("render", a, v, 1, 16777216);
        }
        else if (!strcmp(a, "--width")) {
            const char *v = cli_value("render", argc, argv, &i);
            c.width = (unsigned)cli_uint("render", a, v, 4, 16);
            if (c.width != 4 && c.width != 8 && c.width != 16) cli_fail("render", "--width expects 4, 8 or 16, got '%s'", v);
        }
        else if (!strcmp(a, "--threads")) c.threads = (unsigned)cli_uint("render", a, cli_value("render", argc, argv, &i), 1, 256);
        else if (!strcmp(a, "--out")) out = cli_value("render", argc, argv, &i);
        else if (!strcmp(a, "--depth-out")) depth_out = cli_value("render", argc, argv, &i);
        else if (!strcmp(a, "--prim-out")) prim_out = cli_value("render", argc, argv, &i);
        else if (!strcmp(a, "--heatmap-out")) heat_out = cli_value("render", argc, argv, &i);
        else if (!strcmp(a, "--seed")) c.seed = cli_uint("render", a, cli_value("render", argc, argv, &i), 0, ~0ull);
        else if (!strcmp(a, "--isect")) isect = cli_choice("render", a, cli_value("render", argc, argv, &i), isects);
        else if (!strcmp(a, "--bounds")) bnd = cli_choice("render", a, cli_value("render", argc, argv, &i), bounds);
        else if (!strcmp(a, "--eye")) { cli_vec3("render", a, cli_value("render", argc, argv, &i), cam.eye); have[0] = 1; }
        else if (!strcmp(a, "--at")) { cli_vec3("render", a, cli_value("render", argc, argv, &i), cam.at); have[1] = 1; }
        else if (!strcmp(a, "--up")) { cli_vec3("render", a, cli_value("render", argc, argv, &i), cam.up); have[2] = 1; }
        else if (!strcmp(a, "--fov")) { cam.fovy_deg = (float)cli_double("render", a, cli_value("render", argc, argv, &i), 0.01, 179.0); have[3] = 1; }
        else if (!strcmp(a, "--stats")) c.stats = 1;
        else if (!strcmp(a, "--region-stride")) c.tile_stride = (int)cli_uint("render", a, cli_value("render", argc, argv, &i), 1, 64);
        else if (!strcmp(a, "--quiet")) quiet = 1;
        else if (!strcmp(a, "--lenient")) lenient = 1;
        else cli_fail("render", "unknown option '%s' (see 'raysift render --help')", a);
    }
    if (!scene) cli_fail("render", "--scene is required (see 'raysift render --help')");
    if (c.stats && c.kernel == RK_EMBREE) cli_fail("render", "--stats is not available for --kernel embree");
    check_out("--out", out);
    check_out("--depth-out", depth_out);
    check_out("--prim-out", prim_out);
    check_out("--heatmap-out", heat_out);
    c.isect = isect ? RS_ISECT_MOLLER_TRUMBORE : RS_ISECT_WATERTIGHT;
    c.robust = bnd == 0;
    if (c.kernel == RK_EMBREE) c.width = 16; /* Embree traces 4x4 packets of the tile */
    c.progress = quiet ? 0 : isatty(2) ? 2 : 1;

    c.cam = cam;
    *cp = c;
    ra->scene = scene;
    ra->out = out;
    ra->depth_out = depth_out;
    ra->prim_out = prim_out;
    ra->heat_out = heat_out;
    ra->kernel_name = kernel_name;
    ra->cam = cam;
    ra->quiet = quiet;
    ra->lenient = lenient;
    return 0;
}

unsigned render_args_load_flags(const render_args *a)
{
    return (a->quiet ? SCENE_QUIET : 0u) | (a->lenient ? SCENE_LENIENT : 0u);
}

void render_args_camera(render_args *a, const scene_data *sd)
{
    const int *have = a->have;
    if (!sd->has_camera && !have[0]) cli_fail("render", "%s has no camera: give --eye and --at", a->scene);
    camera cam = a->cam;
    a->c.cam = sd->has_camera ? sd->cam : cam;
    if (have[0]) memcpy(a->c.cam.eye, cam.eye, sizeof cam.eye);
    if (have[1]) memcpy(a->c.cam.at, cam.at, sizeof cam.at);
    if (have[2]) memcpy(a->c.cam.up, cam.up, sizeof cam.up);
    if (have[3]) a->c.cam.fovy_deg = cam.fovy_deg;
}

void render_write_outputs(const render_args *a, const rs_scene *s, const render_result *r)
{
    const render_cfg c = a->c;
    const char *out = a->out, *depth_out = a->depth_out, *prim_out = a->prim_out, *heat_out = a->heat_out;
    const int quiet = a->quiet;
    write_or_fail(out, c.w, c.h, r->rgb);
    size_t npx = (size_t)c.w * (size_t)c.h;
    float *aux = malloc(3 * npx * sizeof(float));
    if (!aux) cli_fail("render", "out of memory for the extra outputs");
    if (depth_out) {
        float maxd = 0;
        for (size_t i = 0; i < npx; i++)
            if (isfinite(r->depth[i]) && r->depth[i] > maxd) maxd = r->depth[i];
        int raw = strstr(depth_out, ".exr") != NULL;
        for (size_t i = 0; i < npx; i++) {
            float d = isfinite(r->depth[i]) ? (raw ? r->depth[i] : r->depth[i] / (maxd > 0 ? maxd : 1)) : (raw ? INFINITY : 1.0f);
            aux[3 * i] = aux[3 * i + 1] = aux[3 * i + 2] = d;
        }
        write_or_fail(depth_out, c.w, c.h, aux);
    }
    if (prim_out) {
        for (size_t i = 0; i < npx; i++) {
            uint32_t p = r->prim[i], hsh = p * 2654435761u;
            aux[3 * i] = p == RS_INVALID ? 0 : 0.2f + 0.8f * (float)(hsh & 255) / 255.0f;
            aux[3 * i + 1] = p == RS_INVALID ? 0 : 0.2f + 0.8f * (float)((hsh >> 8) & 255) / 255.0f;
            aux[3 * i + 2] = p == RS_INVALID ? 0 : 0.2f + 0.8f * (float)((hsh >> 16) & 255) / 255.0f;
        }
        write_or_fail(prim_out, c.w, c.h, aux);
    }
    if (heat_out) {
        float *cost = render_cost_map(s, &c.cam, c.w, c.h, c.threads);
        if (!cost) cli_fail("render", "out of memory for the heatmap");
        float maxc = 1;
        for (size_t i = 0; i < npx; i++) maxc = fmaxf(maxc, cost[i]);
        for (size_t i = 0; i < npx; i++) heat(cost[i] / maxc, aux + 3 * i);
        write_or_fail(heat_out, c.w, c.h, aux);
        if (!quiet) fprintf(stderr, "raysift render: heatmap scale: red = %.0f box tests per ray\n", maxc);
        free(cost);
    }
    free(aux);
    if (!quiet) {
        uint64_t rays = r->primary_rays + r->bounce_rays;
        fprintf(stderr, "raysift render: wrote %s: %llu primary + %llu bounce rays in %.2f s, %.2f Mrays/s (shading included)\n",
                out, (unsigned long long)r->primary_rays, (unsigned long long)r->bounce_rays, r->seconds,
                r->seconds > 0 ? (double)rays / r->seconds * 1e-6 : 0.0);
    }
    if (c.stats) {
        printf("[primary rays]\n");
        stats_print(stdout, &r->primary);
        printf("[bounce rays]\n");
        stats_print(stdout, &r->bounce);
    }
}

int cmd_render(int argc, char **argv)
{
    render_args a;
    if (render_args_parse(argc, argv, &a)) return 0;
    scene_data sd;
    if (!a.quiet) fprintf(stderr, "raysift render: loading %s and building the BVH\n", a.scene);
    rs_scene *s = cli_load_scene("render", a.scene, &sd, a.c.threads, render_args_load_flags(&a));
    render_args_camera(&a, &sd);
    embree_ref *e = NULL;
    char err[1024];
    if (a.c.kernel == RK_EMBREE) {
        rs_mesh m = scene_data_mesh(&sd);
        e = embree_ref_create(&m, 0, 0, a.c.threads, err, sizeof err);
        if (!e) cli_fail("render", "%s: %s", a.scene, err);
    }
    if (!a.quiet) fprintf(stderr, "raysift render: %dx%d, %d spp, %dx%d tiles, %s W=%u, %u threads\n", a.c.w, a.c.h,
                          a.c.spp, a.c.tile, a.c.tile, a.kernel_name, a.c.width, a.c.threads);
    render_result r;
    if (render(s, e, &sd, &a.c, &r, err, sizeof err) != 0) cli_fail("render", "%s", err);
    render_write_outputs(&a, s, &r);
    render_result_free(&r);
    embree_ref_destroy(e);
    rs_scene_destroy(s);
    scene_data_free(&sd);
    return 0;
}
