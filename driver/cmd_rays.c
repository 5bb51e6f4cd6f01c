/* raysift rays: writes an RSRAYS01 file of random, camera or diffuse-bounce rays. */
#include "cli.h"
#include "raygen.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "scene_paths.h"

static const char *const kinds[] = { "random", "camera", "diffuse", NULL };

static void usage(void)
{
    printf("usage: raysift rays --scene S --kind K --out OUT [options]\n"
           "\n"
           "Generates rays for scene S and writes them as an RSRAYS01 file.\n"
           "\n"
           "  --kind K       random: origins uniform in the scene box, directions uniform\n"
           "                 camera: pinhole rays from the scene's camera (jittered if spp > 1)\n"
           "                 diffuse: one cosine-weighted bounce per camera ray that hits\n"
           "  --count N      random rays, 1..1e9 (default 1000000)\n"
           "  --res W[xH]    camera resolution, 1..16384 (default 1024; H defaults to W)\n"
           "  --spp N        camera samples per pixel, 1..1024 (default 1)\n"
           "  --seed N       random seed (default 1)\n"
           "  --eye X,Y,Z --at X,Y,Z --up X,Y,Z --fov DEG   override the scene's camera\n"
           "  --lenient      load what can be read of a damaged scene file (skipped parts\n"
           "                 warned about on stderr); default: refuse it\n"
           "  --quiet        no warnings\n");
}

int cmd_rays(int argc, char **argv)
{
    const char *scene = NULL, *out = NULL;
    int kind = -1, w = 1024, h = 1024, spp = 1, cam_override = 0;
    unsigned load_flags = 0;
    unsigned long long count = 1000000, seed = 1;
    camera cam = { { 0, 0, 0 }, { 0, 0, -1 }, { 0, 1, 0 }, 60 };
    int have[4] = { 0, 0, 0, 0 };
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { usage(); return 0; }
        else if (!strcmp(a, "--scene")) scene = cli_value("rays", argc, argv, &i);
        else if (!strcmp(a, "--lenient")) load_flags |= SCENE_LENIENT;
        else if (!strcmp(a, "--quiet")) load_flags |= SCENE_QUIET;
        else if (!strcmp(a, "--out")) out = cli_value("rays", argc, argv, &i);
        else if (!strcmp(a, "--kind")) kind = cli_choice("rays", a, cli_value("rays", argc, argv, &i), kinds);
        else if (!strcmp(a, "--count")) count = cli_uint("rays", a, cli_value("rays", argc, argv, &i), 1, 1000000000ull);
        else if (!strcmp(a, "--res")) cli_res("rays", cli_value("rays", argc, argv, &i), &w, &h);
        else if (!strcmp(a, "--spp")) spp = (int)cli_uint("rays", a, cli_value("rays", argc, argv, &i), 1, 1024);
        else if (!strcmp(a, "--seed")) seed = cli_uint("rays", a, cli_value("rays", argc, argv, &i), 0, ~0ull);
        else if (!strcmp(a, "--eye")) { cli_vec3("rays", a, cli_value("rays", argc, argv, &i), cam.eye); have[0] = cam_override = 1; }
        else if (!strcmp(a, "--at")) { cli_vec3("rays", a, cli_value("rays", argc, argv, &i), cam.at); have[1] = cam_override = 1; }
        else if (!strcmp(a, "--up")) { cli_vec3("rays", a, cli_value("rays", argc, argv, &i), cam.up); have[2] = cam_override = 1; }
        else if (!strcmp(a, "--fov")) { cam.fovy_deg = (float)cli_double("rays", a, cli_value("rays", argc, argv, &i), 0.01, 179.0); have[3] = cam_override = 1; }
        else cli_fail("rays", "unknown option '%s' (see 'raysift rays --help')", a);
    }
    if (!scene || !out || kind < 0) cli_fail("rays", "--scene, --kind and --out are required (see 'raysift rays --help')");
    if ((size_t)w * (size_t)h * (size_t)spp > 1000000000ull) cli_fail("rays", "--res x --spp gives more than 1e9 rays");
    scene_data sd;
    rs_scene *s = cli_load_scene("rays", scene, &sd, 2, load_flags);
    if (kind > 0) {
        if (!sd.has_camera && !have[0]) cli_fail("rays", "%s has no camera: give --eye and --at", scene);
        if (cam_override) {
            camera c = sd.has_camera ? sd.cam : cam;
            if (have[0]) memcpy(c.eye, cam.eye, sizeof c.eye);
            if (have[1]) memcpy(c.at, cam.at, sizeof c.at);
            if (have[2]) memcpy(c.up, cam.up, sizeof c.up);
            if (have[3]) c.fovy_deg = cam.fovy_deg;
            sd.cam = c;
        }
    }
    ray_buffer rb;
    int rc;
    if (kind == 0) {
        rc = raygen_random(s, (size_t)count, seed, &rb);
    } else {
        ray_buffer cr;
        rc = raygen_camera(&sd.cam, w, h, spp, seed, &cr);
        if (rc == 0 && kind == 2) {
            rc = raygen_diffuse(s, &sd, &cr, seed, &rb, NULL);
            ray_buffer_free(&cr);
        } else {
            rb = cr;
        }
    }
    if (rc != 0) cli_fail("rays", "out of memory");
    char err[1024];
    if (rayfile_write(out, &rb, err, sizeof err) != 0) cli_fail("rays", "%s", err);
    ray_buffer_free(&rb);
    rs_scene_destroy(s);
    scene_data_free(&sd);
    return 0;
}

int cmd_scenes(int argc, char **argv)
{
    if (argc > 1 && (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h"))) {
        printf("usage: raysift scenes\n\nLists the scene manifests, whether each asset is present, and the procedural scenes.\n");
        return 0;
    }
    if (argc > 1) cli_fail("scenes", "unexpected argument '%s'", argv[1]);
    char dir[4096], assets[4096];
    int have_assets = scene_asset_dir(assets, sizeof assets) == 0;
    printf("assets: %s%s\n", assets, have_assets ? "" : " (missing: set RAYSIFT_SCENES)");
    if (scene_manifest_dir(dir, sizeof dir) != 0) cli_fail("scenes", "no manifest directory found");
    DIR *d = opendir(dir);
    if (!d) cli_fail("scenes", "%s: cannot list", dir);
    struct dirent *de;
    char *names[256];
    int n = 0;
    while ((de = readdir(d)) && n < 256) {
        size_t l = strlen(de->d_name);
        if (l > 6 && !strcmp(de->d_name + l - 6, ".scene")) {
            names[n] = strndup(de->d_name, l - 6);
            if (names[n]) n++;
        }
    }
    closedir(d);
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++)
            if (strcmp(names[i], names[j]) > 0) { char *t = names[i]; names[i] = names[j]; names[j] = t; }
    for (int i = 0; i < n; i++) {
        manifest m;
        char err[1024], path[8192];
        if (manifest_read(names[i], &m, err, sizeof err) != 0) { printf("  %-22s (%s)\n", names[i], err); free(names[i]); continue; }
        snprintf(path, sizeof path, "%s/%s", assets, m.file);
        FILE *f = fopen(path, "rb");
        printf("  %-22s %-8s %s\n", names[i], f ? "present" : "absent", m.title);
        if (f) fclose(f);
        free(names[i]);
    }
    printf("procedural: proc:room  proc:forest[:N]  proc:soup[:N[:SEED]]  proc:sphere[:K]\n");
    return 0;
}
