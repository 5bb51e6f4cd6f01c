/* The renderer: the same scene by every kernel and width gives the same image wherever
 * the hits are the same (each pixel carries a signature of all its samples' hits: equal
 * signatures must give bit-identical pixels), and the pixels whose hits differ are few
 * (ties and edge rays: at most 1% of pixels); 1 and 2 threads give bit-identical images;
 * Embree's render differs only where its hits differ, on a bounded share of pixels; bad
 * arguments fail with exit 2, a message and no output file. */
#include <stdio.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "render.h"
#include "tap.h"
#include "testutil.h"

static int render_with(const rs_scene *s, const embree_ref *e, const scene_data *sd, render_kernel k, unsigned w,
                       unsigned threads, int res, render_result *r)
{
    render_cfg c;
    memset(&c, 0, sizeof c);
    c.w = res; c.h = res; c.spp = 4; c.tile = 32;
    c.kernel = k; c.width = w; c.threads = threads; c.seed = 3;
    c.cam = sd->cam; c.isect = RS_ISECT_WATERTIGHT; c.robust = 1;
    char err[256];
    return render(s, e, sd, &c, r, err, sizeof err);
}

/* Pixels with different hit signatures, and pixels with equal signatures but different colours. */
static void diff(const render_result *a, const render_result *b, size_t npx, size_t *sigdiff, size_t *bad)
{
    *sigdiff = *bad = 0;
    for (size_t i = 0; i < npx; i++) {
        if (a->hitsig[i] != b->hitsig[i]) { (*sigdiff)++; continue; }
        *bad += memcmp(a->rgb + 3 * i, b->rgb + 3 * i, 3 * sizeof(float)) != 0;
    }
}

static void check_scene(const char *arg, int res)
{
    scene_data sd;
    rs_scene *s;
    if (tu_load(arg, &sd, &s) != 0) return;
    size_t npx = (size_t)res * (size_t)res;
    render_result ref;
    if (!ok(render_with(s, NULL, &sd, RK_SCALAR, 16, 2, res, &ref) == 0, "%s: scalar render", arg)) return;
    const render_kernel ks[4] = { RK_STREAM, RK_PACKET, RK_WIDE, RK_WIDE_PACKET };
    const char *kn[4] = { "stream", "packet", "wide", "wide-packet" };
    for (int k = 0; k < 4; k++)
        for (unsigned w = 4; w <= 16; w *= 2) {
            render_result r;
            render_with(s, NULL, &sd, ks[k], w, 2, res, &r);
            size_t sd_, bad;
            diff(&ref, &r, npx, &sd_, &bad);
            ok(bad == 0, "%s %s W=%u: every pixel with the reference's hits has the reference's colour", arg, kn[k], w);
            ok(sd_ * 100 <= npx, "%s %s W=%u: pixels whose hits differ (ties, edges): %zu of %zu (<= 1%%)", arg, kn[k], w, sd_, npx);
            render_result_free(&r);
        }
    render_result one, two;
    render_with(s, NULL, &sd, RK_STREAM, 8, 1, res, &one);
    render_with(s, NULL, &sd, RK_STREAM, 8, 2, res, &two);
    ok(memcmp(one.rgb, two.rgb, 3 * npx * sizeof(float)) == 0 && memcmp(one.hitsig, two.hitsig, npx * 8) == 0,
       "%s: 1 and 2 threads give bit-identical images", arg);
    render_result_free(&one);
    render_result_free(&two);
    char err[256];
    rs_mesh m = scene_data_mesh(&sd);
    embree_ref *e = embree_ref_create(&m, 0, 0, 2, err, sizeof err);
    render_result er;
    render_with(s, e, &sd, RK_EMBREE, 16, 2, res, &er);
    /* Embree's t, u, v come from an approximate reciprocal, so equal triangles give
       colours equal to within 1e-3 (relative), not bit for bit */
    size_t sd_ = 0, bad = 0;
    for (size_t i = 0; i < npx; i++) {
        if (ref.primsig[i] != er.primsig[i]) { sd_++; continue; }
        for (int q = 0; q < 3; q++) {
            float a = ref.rgb[3 * i + q], b = er.rgb[3 * i + q];
            bad += fabsf(a - b) > 1e-3f * fmaxf(fabsf(a), 1e-3f);
        }
    }
    ok(bad == 0, "%s embree: where the triangles hit are the same, colours agree to 1e-3 (%zu channels beyond)", arg, bad);
    ok(sd_ * 100 <= npx, "%s embree: pixels whose triangles differ: %zu of %zu (<= 1%%)", arg, sd_, npx);
    render_result_free(&er);
    embree_ref_destroy(e);
    render_result_free(&ref);
    rs_scene_destroy(s);
    scene_data_free(&sd);
}

static void bad_args(void)
{
    const char *R = tu_raysift();
    char err[2048], out[512];
    snprintf(out, sizeof out, "%s", tu_path("r.png"));
    struct { const char *args, *want; } cases[] = {
        { "--scene nosuch", "unknown scene" },
        { "--scene proc:room --res 0", "--res expects" },
        { "--scene proc:room --spp 0", "--spp expects" },
        { "--scene proc:room --tile 48", "--tile expects 32 or 64" },
        { "--scene proc:room --width 5", "--width expects" },
        { "--scene proc:room --kernel gpu", "--kernel expects" },
        { "--scene proc:room --fov 0", "--fov expects" },
        { "--spp 4", "--scene is required" },
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        remove(out);
        int rc = tu_run(err, sizeof err, "%s render %s --out '%s' --quiet", R, cases[i].args, out);
        ok(rc == 2 && strstr(err, cases[i].want) && !tu_exists(out), "render %s: exit 2, '%s', no image", cases[i].args, cases[i].want);
    }
    int rc = tu_run(err, sizeof err, "%s render --scene proc:room --res 16 --spp 1 --out '%s/no/dir/x.png' --quiet", R, tu_tmpdir());
    ok(rc == 2 && strstr(err, "cannot write"), "render into a missing directory: exit 2 (%.80s)", err);
    rc = tu_run(err, sizeof err, "%s render --scene proc:room --res 16 --spp 1 --out '%s/x.txt' --quiet", R, tu_tmpdir());
    ok(rc == 2 && strstr(err, "unknown image type"), "render to an unknown image type: exit 2");
    rc = tu_run(err, sizeof err, "%s render --scene proc:room --res 40x24 --spp 2 --tile 32 --out '%s' --depth-out '%s' --prim-out '%s' --heatmap-out '%s' --quiet",
                R, out, tu_path("d.exr"), tu_path("p.png"), tu_path("h.png"));
    ok(rc == 0 && tu_exists(out) && tu_exists(tu_path("d.exr")) && tu_exists(tu_path("p.png")) && tu_exists(tu_path("h.png")),
       "a 40x24 render (partial tiles) writes the image, depth, prim and heatmap outputs");
    /* the command without its image module beside it (driver/image_module.c): one line
       naming the module, exit 2, no image; the other commands run without it */
    char lone[1024];
    snprintf(lone, sizeof lone, "%s", tu_path("lone"));
    rc = tu_run(NULL, 0, "mkdir -p '%s' && cp '%s' '%s/raysift'", lone, R, lone);
    remove(out);
    char err2[1024];
    rc = rc == 0 ? tu_run(err2, sizeof err2, "'%s/raysift' render --scene proc:room --res 16 --spp 1 --out '%s' --quiet", lone, out) : -2;
    int lines = 0;
    for (const char *c = err2; rc != -2 && *c; c++) lines += *c == '\n';
    ok(rc == 2 && lines == 1 && strstr(err2, "libraysift-image.so") && !tu_exists(out),
       "render without the image module: exit 2, one line naming it, no image (%.120s)", rc == -2 ? "copy failed" : err2);
    rc = tu_run(err2, sizeof err2, "'%s/raysift' info proc:room --quiet >/dev/null", lone);
    ok(rc == 0, "raysift info without the image module runs (%.80s)", err2);
}

int main(void)
{
    int fast = tu_fast();
    check_scene("proc:room", fast ? 32 : 96);
    check_scene("cornellbox-glossy", fast ? 32 : 96);
    if (!fast) check_scene("conference", 96);
    bad_args();
    return tap_done();
}
