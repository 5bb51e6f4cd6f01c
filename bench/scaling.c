/* rsbench-scaling: time per ray against triangle count (procedural forests; raysift's
 * wide kernel W = 16 with 65,536-ray streams and Embree's best incoherent call, 2
 * threads) and against stream length (raysift alone, 1 thread, so that long streams are
 * not also fewer parallel tasks), on diffuse bounce rays, medians of runs.
 *
 * usage: rsbench-scaling TRIS.csv LENGTHS.csv RES RUNS LENGTH_SCENE N1 N2 ...
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "embree_ref.h"
#include "raygen.h"
#include "scene_pick.h"
#include "timing.h"

typedef struct job {
    const rs_scene *s;
    const embree_ref *e;
    embree_call call;
    const rs_rays *r;
    size_t n, stream;
    rs_hit *h;
    unsigned threads;
} job;

static void run(void *p)
{
    job *j = p;
    if (j->e) { embree_plain_trace(j->e, j->r, j->n, j->h, 0, j->call, 2, 0); return; }
    rs_options o;
    rs_options_default(&o);
    o.kernel = RS_KERNEL_WIDE;
    o.threads = j->threads;
    o.stream_size = j->stream;
    rs_trace_closest(j->s, j->r, j->n, j->h, &o);
}

static int setup(const char *name, scene_data *sd, rs_scene **s, embree_ref **e, ray_buffer *dr, int res, char *used)
{
    if (bench_load_scene(name, sd, used, 512) != 0) return -1;
    rs_mesh m = scene_data_mesh(sd);
    char err[256];
    if (rs_scene_create(&m, NULL, s) != RS_OK) return -1;
    *e = embree_ref_create(&m, 0, 0, 2, err, sizeof err);
    ray_buffer cam;
    raygen_camera(&sd->cam, res, res, 1, 1, &cam);
    raygen_diffuse(*s, sd, &cam, 2, dr, NULL);
    ray_buffer_free(&cam);
    return *e ? 0 : -1;
}

static void teardown(scene_data *sd, rs_scene *s, embree_ref *e, ray_buffer *dr, rs_hit *h)
{
    free(h);
    ray_buffer_free(dr);
    embree_ref_destroy(e);
    rs_scene_destroy(s);
    scene_data_free(sd);
}

int main(int argc, char **argv)
{
    if (argc < 7) { fprintf(stderr, "usage: %s TRIS.csv LENGTHS.csv RES RUNS LENGTH_SCENE N...\n", argv[0]); return 2; }
    FILE *tc = fopen(argv[1], "w"), *lc = fopen(argv[2], "w");
    if (!tc || !lc) { perror(argv[1]); return 2; }
    int res = atoi(argv[3]), runs = atoi(argv[4]);
    fprintf(tc, "triangles,raysift_ns_per_ray,embree_ns_per_ray,embree_call,rays\n");
    for (int a = 6; a < argc; a++) {
        char spec[64], used[512];
        snprintf(spec, sizeof spec, "proc:forest:%s", argv[a]);
        scene_data sd;
        rs_scene *s;
        embree_ref *e;
        ray_buffer dr;
        if (setup(spec, &sd, &s, &e, &dr, res, used) != 0) continue;
        rs_rays rr = ray_buffer_view(&dr);
        rs_hit *h = malloc((dr.count ? dr.count : 1) * sizeof *h);
        job j = { s, NULL, EMBREE_1, &rr, dr.count, RS_STREAM_SIZE_DEFAULT, h, 2 };
        timing tr = time_runs(run, &j, runs);
        double best = 1e30;
        embree_call bc = EMBREE_1;
        const embree_call calls[3] = { EMBREE_1, EMBREE_16, EMBREE_1M };
        for (int c = 0; c < 3; c++) {
            job je = { NULL, e, calls[c], &rr, dr.count, 0, h, 2 };
            timing te = time_runs(run, &je, runs);
            if (te.median < best) { best = te.median; bc = calls[c]; }
        }
        fprintf(tc, "%zu,%.2f,%.2f,%s,%zu\n", sd.triangle_count, tr.median / (double)dr.count * 1e9, best / (double)dr.count * 1e9,
                embree_call_name(bc), dr.count);
        printf("forest %9zu triangles: raysift wide W=16 %.1f ns/ray, Embree best (%s) %.1f ns/ray\n", sd.triangle_count,
               tr.median / (double)dr.count * 1e9, embree_call_name(bc), best / (double)dr.count * 1e9);
        fflush(stdout);
        teardown(&sd, s, e, &dr, h);
    }
    fclose(tc);
    fprintf(lc, "stream_length,raysift_ns_per_ray_1thread,scene\n");
    scene_data sd;
    rs_scene *s;
    embree_ref *e;
    ray_buffer dr;
    char used[512];
    if (setup(argv[5], &sd, &s, &e, &dr, res, used) == 0) {
        rs_rays rr = ray_buffer_view(&dr);
        rs_hit *h = malloc((dr.count ? dr.count : 1) * sizeof *h);
        for (size_t len = 256; len <= 262144; len *= 4) {
            job j = { s, NULL, EMBREE_1, &rr, dr.count, len, h, 1 };
            timing t = time_runs(run, &j, runs);
            fprintf(lc, "%zu,%.2f,\"%s\"\n", len, t.median / (double)dr.count * 1e9, used);
            printf("%s: stream length %6zu: %.1f ns/ray\n", used, len, t.median / (double)dr.count * 1e9);
            fflush(stdout);
        }
        teardown(&sd, s, e, &dr, h);
    }
    fclose(lc);
    return 0;
}
