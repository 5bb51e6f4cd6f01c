/* rsbench-throughput: Mrays/s of each raysift kernel (scalar; stream and packet at
 * W = 4, 8, 16) and of Embree's calls (rtcIntersect1, 4/8/16 incoherent and coherent, 1M;
 * rtcOccluded likewise for any hit), timed through the plain yardstick
 * (embree_plain_trace: fill, call, copy out) with its packing cost beside each row, on the
 * same rays, in the same process, for primary and diffuse-bounce rays, closest and
 * any hit, 1 and 2 threads; medians of repeated runs after a warm-up, every row of a ray
 * set and query (both thread counts) timed in the same rounds (time_interleaved); every result
 * validated against the double-precision reference after timing. Primary rays are laid out
 * in 64x64-pixel tiles of 4x4 blocks whose halves and quarters are the 4x2 and 2x2 blocks,
 * so consecutive rays form the paper's packets at every width; the bounce rays keep that
 * order (grouped by material). (Build time and memory: rsbench-memory.)
 *
 * usage: rsbench-throughput OUT.csv RES RUNS SCENE...
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "embree_ref.h"
#include "exact_ref.h"
#include "rayfile.h"
#include "raygen.h"
#include "scene_pick.h"
#include "timing.h"

/* Pinhole rays of a res x res image in tile / 4x4-block / 2x2-Z order (see above). */
static int tiled_camera_rays(const camera *cam, int res, ray_buffer *rb)
{
    if (ray_buffer_alloc(rb, (size_t)res * (size_t)res) != 0) return -1;
    size_t n = 0;
    for (int ty = 0; ty < res; ty += 64)
        for (int tx = 0; tx < res; tx += 64)
            for (int by = ty; by < ty + 64; by += 4)
                for (int bx = tx; bx < tx + 64; bx += 4)
                    for (int j = 0; j < 16; j++) {
                        int x = bx + (j & 1) + ((j >> 2) & 1) * 2, y = by + ((j >> 1) & 1) + ((j >> 3) & 1) * 2;
                        if (x >= res || y >= res) continue;
                        float o[3], d[3];
                        raygen_camera_ray(cam, res, res, x, y, 0, 0, 0, o, d);
                        ray_buffer_set(rb, n++, o, d, 0.0f, INFINITY);
                    }
    rb->count = n;
    return 0;
}

typedef struct job {
    const rs_scene *s;
    const embree_ref *e;
    const rs_rays *rays;
    size_t n;
    rs_hit *hits;
    int any, embree_call, threads;
    int pack_only; /* Embree rows' self-check: the timed loop without the Embree call */
    rs_options opt;
} job;

/* Every backend the bench times: raysift's kernels, then Embree's calls. */
typedef struct backend_def {
    const char *name;
    rs_kernel kernel;
    unsigned width;
    size_t single_below; /* wide kernel: 0 default, 1 never single, SIZE_MAX always */
    int embree_call;     /* >= 0: an Embree call instead of a raysift kernel */
    int two_threads_only;
} backend_def;

static const backend_def backends[] = {
    { "raysift-scalar", RS_KERNEL_SCALAR, 8, 0, -1, 1 },
    { "raysift-stream4", RS_KERNEL_STREAM, 4, 0, -1, 0 },
    { "raysift-stream8", RS_KERNEL_STREAM, 8, 0, -1, 0 },
    { "raysift-stream16", RS_KERNEL_STREAM, 16, 0, -1, 0 },
    { "raysift-wide4", RS_KERNEL_WIDE, 4, 0, -1, 1 },
    { "raysift-wide8", RS_KERNEL_WIDE, 8, 0, -1, 0 },
    { "raysift-wide16", RS_KERNEL_WIDE, 16, 0, -1, 0 },
    { "raysift-wide8-single", RS_KERNEL_WIDE, 8, SIZE_MAX, -1, 1 },
    { "raysift-widepacket4", RS_KERNEL_WIDE_PACKET, 4, 0, -1, 1 },
    { "raysift-widepacket8", RS_KERNEL_WIDE_PACKET, 8, 0, -1, 0 },
    { "raysift-widepacket16", RS_KERNEL_WIDE_PACKET, 16, 0, -1, 0 },
    { "raysift-packet4", RS_KERNEL_PACKET, 4, 0, -1, 1 },
    { "raysift-packet8", RS_KERNEL_PACKET, 8, 0, -1, 0 },
    { "raysift-packet16", RS_KERNEL_PACKET, 16, 0, -1, 1 },
    { "embree-1", RS_KERNEL_SCALAR, 8, 0, EMBREE_1, 0 },
    { "embree-4", RS_KERNEL_SCALAR, 8, 0, EMBREE_4, 0 },
    { "embree-8", RS_KERNEL_SCALAR, 8, 0, EMBREE_8, 0 },
    { "embree-16", RS_KERNEL_SCALAR, 8, 0, EMBREE_16, 0 },
    { "embree-4c", RS_KERNEL_SCALAR, 8, 0, EMBREE_4C, 0 },
    { "embree-8c", RS_KERNEL_SCALAR, 8, 0, EMBREE_8C, 0 },
    { "embree-16c", RS_KERNEL_SCALAR, 8, 0, EMBREE_16C, 0 },
    { "embree-1M", RS_KERNEL_SCALAR, 8, 0, EMBREE_1M, 0 },
};

/* RSBENCH_RAYS_DIR=DIR: also writes each scene's two ray sets to DIR/SCENE.primary.rays
   and DIR/SCENE.diffuse.rays (RSRAYS01; characters of SCENE outside [A-Za-z0-9._-] become
   '_'), so that `raysift trace` can time a kernel on exactly the bench's rays. */
static void write_ray_sets(const char *scene, const ray_buffer *prim, const ray_buffer *diff)
{
    const char *dir = getenv("RSBENCH_RAYS_DIR");
    if (!dir || !*dir) return;
    char name[256];
    size_t k = 0;
    for (const char *c = scene; *c && k + 1 < sizeof name; c++) {
        int ok = (*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') || (*c >= '0' && *c <= '9') ||
                 *c == '.' || *c == '_' || *c == '-';
        name[k++] = ok ? *c : '_';
    }
    name[k] = 0;
    const ray_buffer *sets[2] = { prim, diff };
    const char *kinds[2] = { "primary", "diffuse" };
    for (int r = 0; r < 2; r++) {
        char path[1024], err[256];
        snprintf(path, sizeof path, "%s/%s.%s.rays", dir, name, kinds[r]);
        if (rayfile_write(path, sets[r], err, sizeof err) != 0)
            fprintf(stderr, "rsbench-throughput: RSBENCH_RAYS_DIR: %s\n", err);
    }
}

/* RSBENCH_BACKENDS="a,b,...": time only the backends named (for quick experiments);
   unset: all of them. */
static int backend_selected(const char *name)
{
    const char *sel = getenv("RSBENCH_BACKENDS");
    if (!sel || !*sel) return 1;
    size_t n = strlen(name);
    for (const char *p = sel; *p;) {
        const char *q = strchr(p, ',');
        size_t len = q ? (size_t)(q - p) : strlen(p);
        if (len == n && !strncmp(p, name, n)) return 1;
        p += len + (q ? 1 : 0);
    }
    return 0;
}

static void run_job(void *p)
{
    job *j = p;
    if (j->e) embree_plain_trace(j->e, j->rays, j->n, j->hits, j->any, (embree_call)j->embree_call, (unsigned)j->threads, j->pack_only);
    else if (j->any) rs_trace_any(j->s, j->rays, j->n, j->hits, &j->opt);
    else rs_trace_closest(j->s, j->rays, j->n, j->hits, &j->opt);
}

int main(int argc, char **argv)
{
    if (argc < 5) { fprintf(stderr, "usage: %s OUT.csv RES RUNS SCENE...\n", argv[0]); return 2; }
    FILE *csv = fopen(argv[1], "w");
    if (!csv) { perror(argv[1]); return 2; }
    int res = atoi(argv[2]), runs = atoi(argv[3]);
    rs_options defaults;
    rs_options_default(&defaults);
    const unsigned native_width = defaults.width; /* 16 where built for AVX-512, else 8 */
    fprintf(csv, "scene,rays,query,backend,threads,nrays,mrays_median,mrays_min,mrays_max,wrong_prim,lost,false_hit,clear_hits,pack_share,mrays_rounds\n");
    printf("%-28s %-8s %-7s %-16s %3s %10s %16s %s\n", "scene", "rays", "query", "backend", "thr", "Mrays/s", "min..max", "check");
    for (int a = 4; a < argc; a++) {
        scene_data sd;
        char used[512];
        if (bench_load_scene(argv[a], &sd, used, sizeof used) != 0) continue;
        rs_mesh m = scene_data_mesh(&sd);
        rs_scene *s = NULL;
        if (rs_scene_create(&m, NULL, &s) != RS_OK) continue;
        char err[256];
        embree_ref *e = embree_ref_create(&m, 0, 0, 2, err, sizeof err);
        exact_ref *ref = exact_ref_create(&m);
        ray_buffer prim, diff;
        tiled_camera_rays(&sd.cam, res, &prim);
        raygen_diffuse(s, &sd, &prim, 2, &diff, NULL);
        write_ray_sets(argv[a], &prim, &diff);
        const ray_buffer *sets[2] = { &prim, &diff };
        const char *set_names[2] = { "primary", "diffuse" };
        for (int r = 0; r < 2; r++) {
            rs_rays rays = ray_buffer_view(sets[r]);
            size_t n = sets[r]->count;
            exact_result *er = malloc((n ? n : 1) * sizeof *er);
            exact_ref_classify(ref, &rays, n, er);
            rs_hit *hits = malloc((n ? n : 1) * sizeof *hits);
            /* the yardstick hands the rays to Embree as they are: checked once, here */
            size_t unfit = embree_plain_first_unfit(&rays, n);
            if (unfit < n)
                fprintf(stderr, "rsbench-throughput: %s %s ray %zu is unfit for Embree: no Embree rows\n", used,
                        set_names[r], unfit);
            for (int any = 0; any < 2; any++) {
                /* every row of this ray set and query, both thread counts, timed in the
                   same rounds (time_interleaved): the ratios and thread gains the report
                   draws from these rows compare runs made at the same time */
                enum { MAXROWS = 2 * (int)(sizeof backends / sizeof *backends) };
                job jobs[2 * MAXROWS];
                const backend_def *rowdef[MAXROWS];
                int nrow = 0;
                for (int threads = 1; threads <= 2; threads++)
                    for (size_t c = 0; c < sizeof backends / sizeof *backends; c++) {
                        const backend_def *bd = &backends[c];
                        /* one thread: the stream kernels, packet8 and Embree's calls (the
                           thread scaling); the slow baselines (scalar, the other packet
                           widths) at 2 threads only */
                        if (threads == 1 && bd->two_threads_only) continue;
                        if (!backend_selected(bd->name)) continue;
                        if (bd->embree_call >= 0 && (!e || unfit < n)) continue;
                        /* 16-lane kernels where the library was not built for 512-bit
                           vectors are GCC's emulation (2-10x slower than W = 8 here),
                           not a SIMD kernel: not timed (the report says so) */
                        if (bd->embree_call < 0 && bd->width == 16 && native_width < 16) continue;
                        job j = { s, bd->embree_call >= 0 ? e : NULL, &rays, n, hits, any, bd->embree_call, threads, 0, { 0 } };
                        rs_options_default(&j.opt);
                        j.opt.threads = (unsigned)threads;
                        j.opt.kernel = bd->kernel;
                        j.opt.width = bd->width;
                        j.opt.single_below = bd->single_below;
                        /* RSBENCH_SINGLE_BELOW=N: the wide kernels' default threshold
                           replaced (for measuring it) */
                        const char *sbv = getenv("RSBENCH_SINGLE_BELOW");
                        if (sbv && *sbv && bd->kernel == RS_KERNEL_WIDE && bd->single_below == 0)
                            j.opt.single_below = (size_t)strtoull(sbv, NULL, 10);
                        rowdef[nrow] = bd;
                        jobs[nrow++] = j;
                    }
                /* the self-check (issue 14): each Embree row's timed loop without the
                   Embree call, as a rival of its own in the same rounds */
                int packof[MAXROWS], nj = nrow;
                for (int i = 0; i < nrow; i++) {
                    packof[i] = -1;
                    if (!jobs[i].e) continue;
                    jobs[nj] = jobs[i];
                    jobs[nj].pack_only = 1;
                    packof[i] = nj++;
                }
                void (*fns[2 * MAXROWS])(void *);
                void *ctxs[2 * MAXROWS];
                timing tm[2 * MAXROWS];
                for (int i = 0; i < nj; i++) {
                    fns[i] = run_job;
                    ctxs[i] = &jobs[i];
                }
                /* each run's time kept by round: the report pairs rivals round by round */
                double *rounds = malloc((size_t)(nj > 0 ? nj : 1) * (size_t)(runs > 0 ? runs : 1) * sizeof *rounds);
                if (!rounds || time_interleaved_rounds(fns, ctxs, nj, runs, tm, rounds) != 0) {
                    fprintf(stderr, "rsbench-throughput: out of memory\n");
                    return 1;
                }
                for (int i = 0; i < nrow; i++) {
                    job *jp = &jobs[i];
                    timing t = tm[i];
                    double pack_share = packof[i] >= 0 ? tm[packof[i]].median / t.median : -1.0;
                    run_job(jp); /* this row's real hits again, for the check below */
                    /* validation after timing: hit/miss always; prim only where the
                       backend reports it (closest hit) */
                    exact_score sc = exact_score_hits(er, hits, n);
                    size_t wrong = any ? 0 : sc.wrong_prim;
                    if (any) {
                        /* Embree's any-hit calls do not say which triangle they hit, so
                           a hit on a triangle at the ray's start (exact_ref.h) cannot be
                           told apart: those rays are left out of the any-hit check */
                        sc.lost = sc.false_hit = 0;
                        for (size_t q = 0; q < n; q++) {
                            if (er[q].start_prim != RS_INVALID) continue;
                            sc.lost += er[q].cls == CLEAR_HIT && hits[q].prim == RS_INVALID;
                            sc.false_hit += er[q].cls == CLEAR_MISS && hits[q].prim != RS_INVALID;
                        }
                    }
                    const char *verdict = wrong == 0 && sc.lost == 0 && sc.false_hit == 0 ? "ok" : "MISMATCH";
                    const char *backend = rowdef[i]->name;
                    const int threads = jp->threads;
                    char pack[32] = "";
                    if (pack_share >= 0) snprintf(pack, sizeof pack, " pack %.1f%%", 100 * pack_share);
                    printf("%-28.28s %-8s %-7s %-16s %3d %10.2f %7.2f..%-7.2f %s%s\n", used, set_names[r],
                           any ? "any" : "closest", backend, threads, n / t.median * 1e-6, n / t.max * 1e-6,
                           n / t.min * 1e-6, verdict, pack);
                    fprintf(csv, "\"%s\",%s,%s,%s,%d,%zu,%.4f,%.4f,%.4f,%zu,%zu,%zu,%zu,%.4f,", used, set_names[r],
                            any ? "any" : "closest", backend, threads, n, n / t.median * 1e-6, n / t.max * 1e-6,
                            n / t.min * 1e-6, wrong, sc.lost, sc.false_hit, sc.clear_hit, pack_share);
                    /* Mrays/s of every round, in round order, ';' between */
                    for (int q = 0; q < t.runs; q++)
                        fprintf(csv, "%s%.4f", q ? ";" : "", n / rounds[(size_t)i * (size_t)t.runs + (size_t)q] * 1e-6);
                    fprintf(csv, "\n");
                    fflush(stdout);
                }
                free(rounds);
            }
            free(er);
            free(hits);
        }
        ray_buffer_free(&prim);
        ray_buffer_free(&diff);
        exact_ref_destroy(ref);
        embree_ref_destroy(e);
        rs_scene_destroy(s);
        scene_data_free(&sd);
    }
    fclose(csv);
    return 0;
}
