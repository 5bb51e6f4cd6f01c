/* rsbench-efficiency: the paper's Table 1 (Wald et al. 2007): SIMD efficiency of the
 * diffuse bounce rays (primary rays excluded), traversal / intersection, for packets
 * (2x2, 4x2, 4x4 pixels at W = 4, 8, 16) and streams of 32x32 and 64x64-pixel tiles at
 * W = 4, 8, 16, with the work per ray beside each (and the single-ray work of the
 * scalar kernel on the same bounce rays), from full renders with the counters on.
 *
 * usage: rsbench-efficiency OUT.csv RES SPP TILE_STRIDE SCENE...
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "render.h"
#include "scene_pick.h"

static double pct(uint64_t a, uint64_t b) { return b ? 100.0 * (double)a / (double)b : 0; }
static double per(uint64_t a, uint64_t n) { return n ? (double)a / (double)n : 0; }

int main(int argc, char **argv)
{
    if (argc < 6) { fprintf(stderr, "usage: %s OUT.csv RES SPP TILE_STRIDE SCENE...\n", argv[0]); return 2; }
    FILE *csv = fopen(argv[1], "w");
    if (!csv) { perror(argv[1]); return 2; }
    int res = atoi(argv[2]), spp = atoi(argv[3]), stride = atoi(argv[4]);
    fprintf(csv, "scene,triangles,config,kernel,width,tile,bounce_rays,trav_eff,isect_eff,box_per_ray,tri_per_ray,nodes_per_ray,"
                 "primary_trav_eff,primary_isect_eff,shade_eff,seconds\n");
    struct { render_kernel k; unsigned w; int tile; const char *name; } cfgs[] = {
        { RK_SCALAR, 16, 64, "single ray" },
        { RK_PACKET, 4, 64, "packet 2x2" }, { RK_PACKET, 8, 64, "packet 4x2" }, { RK_PACKET, 16, 64, "packet 4x4" },
        { RK_STREAM, 4, 32, "stream 32x32" }, { RK_STREAM, 4, 64, "stream 64x64" },
        { RK_STREAM, 8, 32, "stream 32x32" }, { RK_STREAM, 8, 64, "stream 64x64" },
        { RK_STREAM, 16, 32, "stream 32x32" }, { RK_STREAM, 16, 64, "stream 64x64" },
        { RK_WIDE, 4, 64, "wide 64x64" }, { RK_WIDE, 8, 64, "wide 64x64" }, { RK_WIDE, 16, 64, "wide 64x64" },
        { RK_WIDE_PACKET, 16, 64, "wide packet 4x4" },
    };
    for (int a = 5; a < argc; a++) {
        scene_data sd;
        char used[512];
        if (bench_load_scene(argv[a], &sd, used, sizeof used) != 0) continue;
        rs_mesh m = scene_data_mesh(&sd);
        rs_scene *s = NULL;
        if (rs_scene_create(&m, NULL, &s) != RS_OK || !sd.has_camera) { fprintf(stderr, "rsbench: %s: no scene/camera\n", used); continue; }
        for (size_t c = 0; c < sizeof cfgs / sizeof *cfgs; c++) {
            render_cfg rc;
            memset(&rc, 0, sizeof rc);
            rc.w = rc.h = res; rc.spp = spp; rc.tile = cfgs[c].tile; rc.kernel = cfgs[c].k; rc.width = cfgs[c].w;
            rc.threads = 2; rc.seed = 1; rc.cam = sd.cam; rc.isect = RS_ISECT_WATERTIGHT; rc.robust = 1;
            rc.stats = 1; rc.tile_stride = stride;
            render_result r;
            char err[256];
            if (render(s, NULL, &sd, &rc, &r, err, sizeof err) != 0) { fprintf(stderr, "rsbench: %s\n", err); continue; }
            const rs_stats *b = &r.bounce, *p = &r.primary;
            fprintf(csv, "\"%s\",%zu,%s,%s,%u,%d,%llu,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%.3f\n", used, sd.triangle_count,
                    cfgs[c].name, cfgs[c].k == RK_SCALAR ? "scalar" : cfgs[c].k == RK_PACKET ? "packet" : cfgs[c].k == RK_WIDE ? "wide" : cfgs[c].k == RK_WIDE_PACKET ? "wide-packet" : "stream",
                    cfgs[c].k == RK_SCALAR ? 1u : cfgs[c].w,
                    cfgs[c].tile, (unsigned long long)b->rays, pct(b->box_active, b->box_issued), pct(b->tri_active, b->tri_issued),
                    per(b->box_active, b->rays), per(b->tri_active, b->rays), per(b->nodes_active, b->rays),
                    pct(p->box_active, p->box_issued), pct(p->tri_active, p->tri_issued),
                    pct(p->shade_active + b->shade_active, p->shade_issued + b->shade_issued), r.seconds);
            fflush(csv);
            printf("%-34.34s %-13s W=%-2u bounce: trav %5.1f%% isect %5.1f%%  box/ray %6.2f tri/ray %5.2f  (%.1f s)\n", used,
                   cfgs[c].name, cfgs[c].w, pct(b->box_active, b->box_issued), pct(b->tri_active, b->tri_issued),
                   per(b->box_active, b->rays), per(b->tri_active, b->rays), r.seconds);
            fflush(stdout);
            render_result_free(&r);
        }
        rs_scene_destroy(s);
        scene_data_free(&sd);
    }
    fclose(csv);
    return 0;
}
