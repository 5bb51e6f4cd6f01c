/* rsbench-scaling: how the lead holds as scenes grow, and what the stream size does.
 *
 * Triangles: procedural forests of N triangles, RAYS random rays (origins uniform in the
 * scene box, directions uniform: `raysift rays --kind random`), 2 threads: raysift's wide
 * kernel at the default width with the scene's own stream size (rs_scene_info.stream_size)
 * and with fixed sizes 16,384 .. 1,048,576 (the curve triangles x stream size), against
 * Embree's best incoherent call (1, 16, 1M), each the median of RUNS after a warm-up, all
 * eight timed in the same rounds (time_interleaved); and
 * the time until each library can trace the scene (raysift: create + the wide tree, as the
 * first call would build it; Embree: its HIGH build).
 *
 * Stream length: raysift alone on LENGTH_SCENE's diffuse bounce rays, 1 thread (so that
 * long streams are not also fewer parallel tasks), 256 .. 262,144 rays.
 *
 * usage: rsbench-scaling TRIS.csv STREAMS.csv LENGTHS.csv RAYS RES RUNS LENGTH_SCENE N1 N2 ...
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

static int load(const char *name, scene_data *sd, rs_scene **s, embree_ref **e, char *used)
{
    if (bench_load_scene(name, sd, used, 512) != 0) return -1;
    rs_mesh m = scene_data_mesh(sd);
    char err[256];
    if (rs_scene_create(&m, NULL, s) != RS_OK) return -1;
    rs_scene_prepare(*s, NULL); /* what the first call would build, counted in its info */
    *e = embree_ref_create(&m, 0, 0, 2, err, sizeof err);
    return *e ? 0 : -1;
}

static int setup(const char *name, scene_data *sd, rs_scene **s, embree_ref **e, ray_buffer *dr, int res, char *used)
{
    if (load(name, sd, s, e, used) != 0) return -1;
    ray_buffer cam;
    raygen_camera(&sd->cam, res, res, 1, 1, &cam);
    raygen_diffuse(*s, sd, &cam, 2, dr, NULL);
    ray_buffer_free(&cam);
    return 0;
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
    if (argc < 9) {
        fprintf(stderr, "usage: %s TRIS.csv STREAMS.csv LENGTHS.csv RAYS RES RUNS LENGTH_SCENE N...\n", argv[0]);
        return 2;
    }
    FILE *tc = fopen(argv[1], "w"), *sc = fopen(argv[2], "w"), *lc = fopen(argv[3], "w");
    if (!tc || !sc || !lc) { perror(argv[1]); return 2; }
    size_t nrays = (size_t)atol(argv[4]);
    int res = atoi(argv[5]), runs = atoi(argv[6]);
    rs_options defaults;
    rs_options_default(&defaults);
    fprintf(tc, "triangles,raysift_ns_per_ray,embree_ns_per_ray,embree_call,rays,stream_size,raysift_ready_s,embree_build_s,raysift_bytes,embree_bytes\n");
    fprintf(sc, "triangles,stream_size,raysift_ns_per_ray\n");
    for (int a = 8; a < argc; a++) {
        char spec[64], used[512];
        snprintf(spec, sizeof spec, "proc:forest:%s", argv[a]);
        scene_data sd;
        rs_scene *s;
        embree_ref *e;
        ray_buffer rb;
        if (load(spec, &sd, &s, &e, used) != 0 || raygen_random(s, nrays, 1, &rb) != 0) continue;
        rs_rays rr = ray_buffer_view(&rb);
        rs_hit *h = malloc((rb.count ? rb.count : 1) * sizeof *h);
        rs_scene_info in;
        rs_scene_get_info(s, &in);
        const double per = 1e9 / (double)(rb.count ? rb.count : 1);
        /* the default, the four fixed stream sizes and Embree's three calls, timed in the
           same rounds (time_interleaved) */
        const size_t streams[4] = { 16384, 65536, 262144, 1048576 };
        const embree_call calls[3] = { EMBREE_1, EMBREE_16, EMBREE_1M };
        job jobs[8] = { { s, NULL, EMBREE_1, &rr, rb.count, 0, h, 2 } };
        for (int k = 0; k < 4; k++) jobs[1 + k] = (job){ s, NULL, EMBREE_1, &rr, rb.count, streams[k], h, 2 };
        for (int c = 0; c < 3; c++) jobs[5 + c] = (job){ NULL, e, calls[c], &rr, rb.count, 0, h, 2 };
        void (*fns[8])(void *);
        void *ctxs[8];
        timing tm[8];
        for (int k = 0; k < 8; k++) {
            fns[k] = run;
            ctxs[k] = &jobs[k];
        }
        if (time_interleaved(fns, ctxs, 8, runs, tm) != 0) {
            fprintf(stderr, "rsbench-scaling: out of memory\n");
            return 1;
        }
        timing tr = tm[0];
        for (int k = 0; k < 4; k++) {
            fprintf(sc, "%zu,%zu,%.2f\n", sd.triangle_count, streams[k], tm[1 + k].median * per);
            fflush(sc);
        }
        double best = 1e30;
        embree_call bc = EMBREE_1;
        for (int c = 0; c < 3; c++)
            if (tm[5 + c].median < best) { best = tm[5 + c].median; bc = calls[c]; }
        fprintf(tc, "%zu,%.2f,%.2f,%s,%zu,%zu,%.3f,%.3f,%zu,%zu\n", sd.triangle_count, tr.median * per, best * per,
                embree_call_name(bc), rb.count, in.stream_size, in.build_seconds + in.wide_seconds,
                embree_ref_build_seconds(e), in.held_bytes, embree_ref_bytes(e));
        fflush(tc);
        printf("forest %9zu triangles: raysift wide W=%u (stream %zu) %.1f ns/ray, Embree best (%s) %.1f ns/ray; "
               "ready %.2f s / Embree build %.2f s\n", sd.triangle_count, defaults.width, in.stream_size,
               tr.median * per, embree_call_name(bc), best * per, in.build_seconds + in.wide_seconds,
               embree_ref_build_seconds(e));
        fflush(stdout);
        teardown(&sd, s, e, &rb, h);
    }
    fclose(tc);
    fclose(sc);
    fprintf(lc, "stream_length,raysift_ns_per_ray_1thread,scene\n");
    scene_data sd;
    rs_scene *s;
    embree_ref *e;
    ray_buffer dr;
    char used[512];
    if (setup(argv[7], &sd, &s, &e, &dr, res, used) == 0) {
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
