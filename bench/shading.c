/* rsbench-shading: the renderer's shading stage alone, before and after issue 20: the
 * scalar twin (shade_ref.c, one hit at a time) against the SPMD stages (shade.c, omp simd
 * loops over SoA blocks), on the same traced tiles (64x64 pixels x SPP samples of the
 * scene's camera, the renderer's layout), one thread. Shaded samples per second of stage
 * 1 (bounce rays) + stage 2 (radiance), median of RUNS (min..max), checked bit for bit
 * against each other, and the shading SIMD efficiency each counts: the twin's material
 * groups of W (the paper's notion), the SPMD loops' lanes (active hits over the lanes of
 * whole vectors).
 *
 * usage: rsbench-shading OUT.csv RES SPP RUNS SCENE...
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../kernels/clock.h"
#include "raygen.h"
#include "scene_pick.h"
#include "shade.h"
#include "timing.h"

typedef struct tile {
    ray_buffer prim, bounce;
    rs_hit *h1, *h2;
    sample_id *ids;
    uint32_t *src, *order, *bounce_of;
    float *rgb;
} tile;

typedef struct job {
    tile *t;
    size_t ntiles;
    const shade_ctx *c;
    int ref;
    rs_stats st;
} job;

static void shade_all(void *arg)
{
    job *j = arg;
    memset(&j->st, 0, sizeof j->st);
    shade_ctx c = *j->c;
    c.stats = &j->st;
    for (size_t k = 0; k < j->ntiles; k++) {
        tile *t = &j->t[k];
        if (j->ref) {
            shade_ref_spawn_bounces(&c, &t->prim, t->h1, t->ids, 0, &t->bounce, t->src, t->order);
            shade_ref_radiance(&c, &t->prim, t->h1, &t->bounce, t->h2, t->bounce_of, t->order, t->rgb);
        } else {
            shade_spawn_bounces(&c, &t->prim, t->h1, t->ids, 0, &t->bounce, t->src, t->order);
            shade_radiance(&c, &t->prim, t->h1, &t->bounce, t->h2, t->bounce_of, t->order, t->rgb);
        }
    }
}

int main(int argc, char **argv)
{
    if (argc < 6) { fprintf(stderr, "usage: %s OUT.csv RES SPP RUNS SCENE...\n", argv[0]); return 2; }
    FILE *csv = fopen(argv[1], "w");
    if (!csv) { perror(argv[1]); return 2; }
    int res = atoi(argv[2]), spp = atoi(argv[3]), runs = atoi(argv[4]);
    fprintf(csv, "scene,samples,hits,stage,msamples_per_s,min,max,shade_eff,same_bits\n");
    for (int a = 5; a < argc; a++) {
        scene_data sd;
        char used[512];
        if (bench_load_scene(argv[a], &sd, used, sizeof used) != 0) continue;
        rs_mesh m = scene_data_mesh(&sd);
        rs_scene *s = NULL;
        if (rs_scene_create(&m, NULL, &s) != RS_OK) { scene_data_free(&sd); continue; }
        shade_ctx c = shade_context(&sd, s, 8, 1); /* the renderer's, at W = 8 */
        const int T = 64, ntx = (res + T - 1) / T;
        size_t ntiles = (size_t)ntx * (size_t)ntx, n = (size_t)T * T * (size_t)spp, samples = 0, hits = 0;
        tile *tl = calloc(ntiles, sizeof *tl);
        uint32_t *pix = malloc((size_t)T * T * sizeof *pix);
        for (size_t k = 0; k < ntiles; k++) { /* the renderer's tiles (row-major pixels inside) */
            tile *t = &tl[k];
            size_t np = 0;
            int x0 = (int)(k % (size_t)ntx) * T, y0 = (int)(k / (size_t)ntx) * T;
            for (int y = y0; y < y0 + T && y < res; y++)
                for (int x = x0; x < x0 + T && x < res; x++) pix[np++] = (uint32_t)y * (uint32_t)res + (uint32_t)x;
            size_t nr = np * (size_t)spp;
            ray_buffer_alloc(&t->prim, nr);
            ray_buffer_alloc(&t->bounce, nr);
            t->h1 = malloc(nr * sizeof *t->h1); t->h2 = malloc(nr * sizeof *t->h2);
            t->ids = malloc(nr * sizeof *t->ids);
            t->src = malloc(nr * sizeof *t->src); t->order = malloc(nr * sizeof *t->order);
            t->bounce_of = malloc(nr * sizeof *t->bounce_of); t->rgb = malloc(3 * nr * sizeof *t->rgb);
            for (int si = 0; si < spp; si++) {
                raygen_camera_rays(&sd.cam, res, res, pix, np, si, spp > 1, 1, &t->prim, (size_t)si * np);
                for (size_t p = 0; p < np; p++) t->ids[(size_t)si * np + p] = (sample_id){ pix[p], (uint32_t)si };
            }
            rs_rays r = ray_buffer_view(&t->prim);
            rs_options o;
            rs_options_default(&o);
            o.threads = 2;
            rs_trace_closest(s, &r, nr, t->h1, &o);
            size_t nb = shade_spawn_bounces(&c, &t->prim, t->h1, t->ids, 0, &t->bounce, t->src, t->order);
            rs_rays br = ray_buffer_view(&t->bounce);
            rs_trace_closest(s, &br, nb, t->h2, &o);
            for (size_t i = 0; i < nr; i++) t->bounce_of[i] = UINT32_MAX;
            for (size_t j = 0; j < nb; j++) t->bounce_of[t->src[j]] = (uint32_t)j;
            samples += nr;
            hits += nb;
        }
        (void)n;
        job ref = { tl, ntiles, &c, 1, { 0 } }, spmd = { tl, ntiles, &c, 0, { 0 } };
        /* the two stages' outputs, compared bit for bit */
        shade_all(&ref);
        float **keep = malloc(ntiles * sizeof *keep);
        for (size_t k = 0; k < ntiles; k++) {
            keep[k] = malloc(3 * tl[k].prim.count * sizeof(float));
            memcpy(keep[k], tl[k].rgb, 3 * tl[k].prim.count * sizeof(float));
        }
        shade_all(&spmd);
        int same = 1;
        for (size_t k = 0; k < ntiles; k++) {
            same &= memcmp(keep[k], tl[k].rgb, 3 * tl[k].prim.count * sizeof(float)) == 0;
            free(keep[k]);
        }
        free(keep);
        for (int pass = 0; pass < 2; pass++) {
            job *j = pass ? &spmd : &ref;
            timing tm = time_runs(shade_all, j, runs);
            double eff = j->st.shade_issued ? 100.0 * (double)j->st.shade_active / (double)j->st.shade_issued : 0;
            fprintf(csv, "\"%s\",%zu,%zu,%s,%.2f,%.2f,%.2f,%.1f,%s\n", used, samples, hits,
                    pass ? "SPMD (omp simd)" : "scalar twin", samples / tm.median * 1e-6, samples / tm.max * 1e-6,
                    samples / tm.min * 1e-6, eff, same ? "yes" : "no");
            printf("%s %s: %.2f Msamples/s (shading efficiency %.1f%%)\n", used, pass ? "SPMD" : "twin",
                   samples / tm.median * 1e-6, eff);
        }
        for (size_t k = 0; k < ntiles; k++) {
            tile *t = &tl[k];
            ray_buffer_free(&t->prim); ray_buffer_free(&t->bounce);
            free(t->h1); free(t->h2); free(t->ids); free(t->src); free(t->order); free(t->bounce_of); free(t->rgb);
        }
        free(tl);
        free(pix);
        rs_scene_destroy(s);
        scene_data_free(&sd);
    }
    fclose(csv);
    return 0;
}
