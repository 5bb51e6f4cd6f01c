/* rsbench-throughput: Mrays/s of each raysift kernel and of Embree's calls on the same
 * rays, in the same process, for primary and diffuse-bounce rays, closest and any hit,
 * 1 and 2 threads; medians of repeated runs after a warm-up; every result validated
 * against the double-precision reference after timing. Writes a CSV and prints a table.
 *
 * usage: rsbench-throughput OUT.csv RES RUNS SCENE...
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "embree_ref.h"
#include "exact_ref.h"
#include "raygen.h"
#include "scene_paths.h"
#include "timing.h"

typedef struct job {
    const rs_scene *s;
    const embree_ref *e;
    const rs_rays *rays;
    size_t n;
    rs_hit *hits;
    int any, embree_call, threads;
    rs_options opt;
} job;

static void run_job(void *p)
{
    job *j = p;
    if (j->e) embree_ref_trace(j->e, j->rays, j->n, j->hits, j->any, (embree_call)j->embree_call, (unsigned)j->threads);
    else if (j->any) rs_trace_any(j->s, j->rays, j->n, j->hits, &j->opt);
    else rs_trace_closest(j->s, j->rays, j->n, j->hits, &j->opt);
}

/* Loads a manifest scene, or its procedural fallback when the asset is absent. */
static int load(const char *name, scene_data *sd, char *used, size_t ulen)
{
    char err[1024];
    snprintf(used, ulen, "%s", name);
    if (scene_load(name, sd, 1, err, sizeof err) == 0) return 0;
    manifest m;
    if (manifest_read(name, &m, err, sizeof err) == 0 && m.fallback[0]) {
        fprintf(stderr, "rsbench: %s absent, using its stand-in %s\n", name, m.fallback);
        snprintf(used, ulen, "%s (stand-in: %s)", name, m.fallback);
        if (scene_load(m.fallback, sd, 1, err, sizeof err) == 0) return 0;
    }
    fprintf(stderr, "rsbench: %s\n", err);
    return -1;
}

int main(int argc, char **argv)
{
    if (argc < 5) { fprintf(stderr, "usage: %s OUT.csv RES RUNS SCENE...\n", argv[0]); return 2; }
    FILE *csv = fopen(argv[1], "w");
    if (!csv) { perror(argv[1]); return 2; }
    int res = atoi(argv[2]), runs = atoi(argv[3]);
    fprintf(csv, "scene,rays,query,backend,threads,nrays,mrays_median,mrays_min,mrays_max,wrong_prim,lost,false_hit,clear_hits\n");
    printf("%-28s %-8s %-7s %-16s %3s %10s %16s %s\n", "scene", "rays", "query", "backend", "thr", "Mrays/s", "min..max", "check");
    for (int a = 4; a < argc; a++) {
        scene_data sd;
        char used[512];
        if (load(argv[a], &sd, used, sizeof used) != 0) continue;
        rs_mesh m = { sd.positions, sd.vertex_count, sd.indices, sd.triangle_count };
        rs_scene *s = NULL;
        if (rs_scene_create(&m, NULL, &s) != RS_OK) continue;
        char err[256];
        embree_ref *e = embree_ref_create(&m, 0, 0, 2, err, sizeof err);
        exact_ref *ref = exact_ref_create(&m);
        ray_buffer prim, diff;
        raygen_camera(&sd.cam, res, res, 1, 1, &prim);
        raygen_diffuse(s, &sd, &prim, 2, &diff, NULL);
        const ray_buffer *sets[2] = { &prim, &diff };
        const char *set_names[2] = { "primary", "diffuse" };
        for (int r = 0; r < 2; r++) {
            rs_rays rays = ray_buffer_view(sets[r]);
            size_t n = sets[r]->count;
            exact_result *er = malloc((n ? n : 1) * sizeof *er);
            exact_ref_classify(ref, &rays, n, er);
            rs_hit *hits = malloc((n ? n : 1) * sizeof *hits);
            for (int any = 0; any < 2; any++)
                for (int threads = 1; threads <= 2; threads++) {
                    /* backends: raysift scalar, then Embree's calls */
                    const int calls[] = { -1, EMBREE_1, EMBREE_4, EMBREE_8, EMBREE_16, EMBREE_16C, EMBREE_1M };
                    for (size_t c = 0; c < sizeof calls / sizeof *calls; c++) {
                        job j = { s, calls[c] < 0 ? NULL : e, &rays, n, hits, any, calls[c], threads, { 0 } };
                        rs_options_default(&j.opt);
                        j.opt.threads = (unsigned)threads;
                        timing t = time_runs(run_job, &j, runs);
                        char backend[64];
                        if (calls[c] < 0) snprintf(backend, sizeof backend, "raysift-scalar");
                        else snprintf(backend, sizeof backend, "embree-%s", embree_call_name((embree_call)calls[c]));
                        /* validation after timing: hit/miss always; prim only where the
                           backend reports it (closest hit) */
                        exact_score sc = exact_score_hits(er, hits, n);
                        size_t wrong = any ? 0 : sc.wrong_prim;
                        const char *verdict = wrong == 0 && sc.lost == 0 && sc.false_hit == 0 ? "ok" : "MISMATCH";
                        printf("%-28.28s %-8s %-7s %-16s %3d %10.2f %7.2f..%-7.2f %s\n", used, set_names[r],
                               any ? "any" : "closest", backend, threads, n / t.median * 1e-6, n / t.max * 1e-6,
                               n / t.min * 1e-6, verdict);
                        fprintf(csv, "\"%s\",%s,%s,%s,%d,%zu,%.4f,%.4f,%.4f,%zu,%zu,%zu,%zu\n", used, set_names[r],
                                any ? "any" : "closest", backend, threads, n, n / t.median * 1e-6, n / t.max * 1e-6,
                                n / t.min * 1e-6, wrong, sc.lost, sc.false_hit, sc.clear_hit);
                        fflush(stdout);
                    }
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
