/* rsbench-memory: memory and build cost of both libraries on the same scenes (issue 16's
 * "memory and build" rows).
 *
 * raysift: rs_scene_create, then rs_scene_prepare for the default kernel (what its first
 * trace call would otherwise build): the time until the scene is traceable by the default
 * kernel, and the bytes the scene holds at each point (rs_scene_info.held_bytes), with the
 * resident-set growth of the process around both as a check on that count. Embree: its
 * high-quality build (RTC_BUILD_QUALITY_HIGH, no flags), 2 threads, and the bytes its
 * memory-monitor callback reports (its copies of the vertices and indices included, as a
 * caller handing it the mesh pays them). Median of RUNS builds each, after a warm-up.
 *
 * usage: rsbench-memory OUT.csv RUNS SCENE...
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "embree_ref.h"
#include "scene_pick.h"
#include "timing.h"

/* Resident set of this process in bytes (Linux /proc/self/statm), 0 if unreadable. */
static size_t rss_bytes(void)
{
    FILE *f = fopen("/proc/self/statm", "r");
    if (!f) return 0;
    unsigned long size = 0, res = 0;
    int ok = fscanf(f, "%lu %lu", &size, &res) == 2;
    fclose(f);
    return ok ? (size_t)res * 4096u : 0;
}

typedef struct build_job {
    const rs_mesh *m;
    int embree;
    double seconds; /* of the last run */
} build_job;

static void run_build(void *p)
{
    build_job *j = p;
    if (j->embree) {
        char err[256];
        embree_ref *e = embree_ref_create(j->m, 0, 0, 2, err, sizeof err);
        j->seconds = e ? embree_ref_build_seconds(e) : 0.0;
        embree_ref_destroy(e);
        return;
    }
    rs_scene *s = NULL;
    rs_build_options bo;
    rs_build_options_default(&bo);
    if (rs_scene_create(j->m, &bo, &s) != RS_OK) return;
    rs_scene_prepare(s, NULL);
    rs_scene_info in;
    rs_scene_get_info(s, &in);
    j->seconds = in.build_seconds + in.wide_seconds;
    rs_scene_destroy(s);
}

int main(int argc, char **argv)
{
    if (argc < 4) { fprintf(stderr, "usage: %s OUT.csv RUNS SCENE...\n", argv[0]); return 2; }
    FILE *csv = fopen(argv[1], "w");
    if (!csv) { perror(argv[1]); return 2; }
    int runs = atoi(argv[2]);
    if (runs < 1) runs = 1;
    fprintf(csv, "scene,triangles,rs_create_s,rs_ready_s,rs_ready_min_s,rs_ready_max_s,rs_bytes_tri_create,"
                 "rs_bytes_tri_ready,rs_rss_tri_ready,rs_sah,embree_build_s,embree_build_min_s,embree_build_max_s,"
                 "embree_bytes_tri,workspace_bytes_per_ray\n");
    printf("%-28s %9s %9s %9s %12s %12s %10s %12s\n", "scene", "triangles", "rs ready", "Embree", "rs B/tri",
           "rs RSS B/tri", "Embree B/tri", "ws B/ray");
    for (int a = 3; a < argc; a++) {
        scene_data sd;
        char used[512];
        if (bench_load_scene(argv[a], &sd, used, sizeof used) != 0) continue;
        rs_mesh m = scene_data_mesh(&sd);
        /* one build measured for the bytes, with the resident set around it */
        size_t rss0 = rss_bytes();
        rs_scene *s = NULL;
        if (rs_scene_create(&m, NULL, &s) != RS_OK) { scene_data_free(&sd); continue; }
        rs_scene_info at_create, ready;
        rs_scene_get_info(s, &at_create);
        rs_scene_prepare(s, NULL);
        rs_scene_get_info(s, &ready);
        size_t rss1 = rss_bytes();
        char err[256];
        embree_ref *e = embree_ref_create(&m, 0, 0, 2, err, sizeof err);
        size_t ebytes = e ? embree_ref_bytes(e) : 0;
        embree_ref_destroy(e);
        build_job rj = { &m, 0, 0.0 }, ej = { &m, 1, 0.0 };
        /* the build's own clocks (as rs_scene_info and Embree's commit report them), so
           that loading and copying the mesh are not counted for either */
        double rt[64], et[64];
        int nr = runs < 64 ? runs : 64;
        run_build(&rj);
        run_build(&ej);
        for (int r = 0; r < nr; r++) { run_build(&rj); rt[r] = rj.seconds; run_build(&ej); et[r] = ej.seconds; }
        timing tr = timing_of(rt, nr), te = timing_of(et, nr);
        size_t kept = ready.triangles - ready.dropped_index - ready.dropped_nonfinite - ready.degenerate;
        double per = kept ? 1.0 / (double)kept : 0.0;
        double rss = rss1 > rss0 ? (double)(rss1 - rss0) : 0.0;
        fprintf(csv, "\"%s\",%zu,%.4f,%.4f,%.4f,%.4f,%.1f,%.1f,%.1f,%.2f,%.4f,%.4f,%.4f,%.1f,%zu\n", used, kept,
                at_create.build_seconds, tr.median, tr.min, tr.max, at_create.held_bytes * per,
                ready.held_bytes * per, rss * per, ready.sah_cost, te.median, te.min, te.max, ebytes * per,
                ready.workspace_bytes_per_ray);
        fflush(csv);
        printf("%-28s %9zu %8.3fs %8.3fs %12.1f %12.1f %10.1f %12zu\n", used, kept, tr.median, te.median,
               ready.held_bytes * per, rss * per, ebytes * per, ready.workspace_bytes_per_ray);
        fflush(stdout);
        rs_scene_destroy(s);
        scene_data_free(&sd);
    }
    fclose(csv);
    return 0;
}
