/* rsbench-filter: one node's stream filter by GCC vector extensions against the same
 * filter written with `#pragma omp simd` alone (kernels/trace/filter_omp.c; issue 20), at
 * W = 4, 8, 16, one thread, on a scene's diffuse bounce rays: every ray against each of
 * the 8 octants of the scene's box, then each octant's survivors (a sparse substream)
 * against its own 8 octants, as a two-level traversal filters. Ray tests per second,
 * median of RUNS (min..max); both forms' outputs compared.
 *
 * usage: rsbench-filter OUT.csv RES RUNS SCENE
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../kernels/kernels.h"
#include "raygen.h"
#include "scene_pick.h"
#include "timing.h"

typedef size_t (*filter_fn)(const rs_filter_rays *, const int32_t *, size_t, const float *, int32_t *);

typedef struct job {
    filter_fn fn;
    const rs_filter_rays *r;
    const int32_t *all;
    size_t n;
    int32_t *sub, *out;
    float boxes[8][6], sub_boxes[8][8][6];
    uint64_t tests, kept, sum;
} job;

static void run(void *arg)
{
    job *j = arg;
    j->tests = j->kept = j->sum = 0;
    for (int o = 0; o < 8; o++) {
        size_t m = j->fn(j->r, j->all, j->n, j->boxes[o], j->sub);
        j->tests += j->n;
        for (int k = 0; k < 16; k++) j->sub[m + k] = 0;
        for (int s = 0; s < 8; s++) {
            size_t q = j->fn(j->r, j->sub, m, j->sub_boxes[o][s], j->out);
            j->tests += m;
            j->kept += q;
            for (size_t i = 0; i < q; i++) j->sum = j->sum * 31 + (uint64_t)j->out[i];
        }
    }
}

static void octant(const float *lo, const float *hi, int o, float *b)
{
    for (int k = 0; k < 3; k++) {
        float mid = 0.5f * (lo[k] + hi[k]);
        b[k] = (o >> k) & 1 ? mid : lo[k];
        b[3 + k] = (o >> k) & 1 ? hi[k] : mid;
    }
}

int main(int argc, char **argv)
{
    if (argc != 5) { fprintf(stderr, "usage: %s OUT.csv RES RUNS SCENE\n", argv[0]); return 2; }
    FILE *csv = fopen(argv[1], "w");
    if (!csv) { perror(argv[1]); return 2; }
    int res = atoi(argv[2]), runs = atoi(argv[3]);
    scene_data sd;
    char used[512];
    if (bench_load_scene(argv[4], &sd, used, sizeof used) != 0) return 2;
    rs_mesh mesh = scene_data_mesh(&sd);
    rs_scene *s = NULL;
    if (rs_scene_create(&mesh, NULL, &s) != RS_OK) return 2;
    ray_buffer cam, rb;
    if (raygen_camera(&sd.cam, res, res, 1, 1, &cam) != 0 || raygen_diffuse(s, &sd, &cam, 1, &rb, NULL) != 0) return 2;
    size_t n = rb.count;
    float *ix = malloc(n * sizeof *ix), *iy = malloc(n * sizeof *iy), *iz = malloc(n * sizeof *iz);
    for (size_t i = 0; i < n; i++) {
        ix[i] = 1.0f / rb.dir_x[i];
        iy[i] = 1.0f / rb.dir_y[i];
        iz[i] = 1.0f / rb.dir_z[i];
    }
    rs_filter_rays r = { rb.org_x, rb.org_y, rb.org_z, ix, iy, iz, rb.tnear, rb.tfar };
    int32_t *all = malloc((n + 16) * sizeof *all), *sub = malloc((n + 16) * sizeof *sub), *out = malloc((n + 16) * sizeof *out);
    for (size_t i = 0; i < n + 16; i++) all[i] = i < n ? (int32_t)i : 0;
    rs_scene_info info;
    rs_scene_get_info(s, &info);
    job j;
    memset(&j, 0, sizeof j);
    j.r = &r; j.all = all; j.n = n; j.sub = sub; j.out = out;
    for (int o = 0; o < 8; o++) {
        octant(info.bounds_min, info.bounds_max, o, j.boxes[o]);
        for (int q = 0; q < 8; q++) octant(j.boxes[o], j.boxes[o] + 3, q, j.sub_boxes[o][q]);
    }
    const filter_fn fns[2][3] = { { rs_filter_box_vec_w4, rs_filter_box_vec_w8, rs_filter_box_vec_w16 },
                                  { rs_filter_box_omp_w4, rs_filter_box_omp_w8, rs_filter_box_omp_w16 } };
    fprintf(csv, "scene,rays,width,form,mtests_per_s,min,max,kept,same_output\n");
    for (int w = 0; w < 3; w++) {
        uint64_t sums[2] = { 0, 0 }, kept[2] = { 0, 0 };
        timing tm[2];
        for (int f = 0; f < 2; f++) {
            j.fn = fns[f][w];
            tm[f] = time_runs(run, &j, runs);
            sums[f] = j.sum;
            kept[f] = j.kept;
        }
        for (int f = 0; f < 2; f++) {
            fprintf(csv, "\"%s\",%zu,%d,%s,%.1f,%.1f,%.1f,%llu,%s\n", used, n, 4 << w, f ? "omp simd" : "vector extensions",
                    j.tests / tm[f].median * 1e-6, j.tests / tm[f].max * 1e-6, j.tests / tm[f].min * 1e-6,
                    (unsigned long long)kept[f], sums[0] == sums[1] && kept[0] == kept[1] ? "yes" : "no");
            printf("W=%d %s: %.1f Mtests/s\n", 4 << w, f ? "omp simd" : "vector extensions", j.tests / tm[f].median * 1e-6);
        }
    }
    fclose(csv);
    return 0;
}
