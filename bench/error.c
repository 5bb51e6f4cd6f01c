/* rsbench-error: speed against error. For each raysift variant (watertight or
 * Moller-Trumbore test x robust or fast box test, wide kernel W = 16) and for Embree
 * (default and robust scenes):
 *   - holes per million rays: rays that cross a closed sphere (shared vertices, 2K(K-1)
 *     triangles) exactly at its vertices and at points of its edges must all hit
 *     (tests/hardcases.c), from origins 1000 triangle sizes away; the sphere is at the
 *     origin and translated to 1e4, 1e5, 1e6; and rays exactly through the vertices and
 *     edges of a 32^3 grid cube (dyadic inputs, so the crossing is exact);
 *   - on the diffuse bounce rays of a scene: the wrong-primitive rate on clear interior
 *     hits and the relative t error |t - t*| / t* (p50, p99, max) against the
 *     double-precision reference (tests/exact_ref.c);
 *   - throughput on those diffuse rays (2 threads, 16,384-ray streams, median of runs).
 *
 * usage: rsbench-error OUT.csv SPHERE_K NRAYS RES RUNS SCENE
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "embree_ref.h"
#include "exact_ref.h"
#include "hardcases.h"
#include "raygen.h"
#include "sampling.h"
#include "scene_pick.h"
#include "timing.h"

typedef struct variant {
    const char *name;
    int embree, robust_embree;
    rs_isect isect;
    int robust;
} variant;

static const variant variants[] = {
    { "raysift watertight robust", 0, 0, RS_ISECT_WATERTIGHT, 1 },
    { "raysift watertight fast", 0, 0, RS_ISECT_WATERTIGHT, 0 },
    { "raysift moller-trumbore robust", 0, 0, RS_ISECT_MOLLER_TRUMBORE, 1 },
    { "raysift moller-trumbore fast", 0, 0, RS_ISECT_MOLLER_TRUMBORE, 0 },
    { "embree default", 1, 0, 0, 0 },
    { "embree robust", 1, 1, 0, 0 },
};
#define NV (sizeof variants / sizeof *variants)

typedef struct tracer {
    rs_scene *s;
    embree_ref *e[2];
} tracer;

static int tracer_make(tracer *t, const scene_data *sd)
{
    rs_mesh m = { sd->positions, sd->vertex_count, sd->indices, sd->triangle_count };
    char err[256];
    t->s = NULL;
    if (rs_scene_create(&m, NULL, &t->s) != RS_OK) return -1;
    t->e[0] = embree_ref_create(&m, 0, 0, 2, err, sizeof err);
    t->e[1] = embree_ref_create(&m, 1, 0, 2, err, sizeof err);
    return t->e[0] && t->e[1] ? 0 : -1;
}

static void tracer_free(tracer *t)
{
    rs_scene_destroy(t->s);
    embree_ref_destroy(t->e[0]);
    embree_ref_destroy(t->e[1]);
}

typedef struct job {
    const tracer *t;
    const variant *v;
    const rs_rays *r;
    size_t n;
    rs_hit *h;
} job;

static void run(void *p)
{
    job *j = p;
    if (j->v->embree) {
        embree_ref_trace(j->t->e[j->v->robust_embree], j->r, j->n, j->h, 0, EMBREE_1, 2);
        return;
    }
    rs_options o;
    rs_options_default(&o);
    o.kernel = RS_KERNEL_WIDE;
    o.width = 16;
    o.isect = j->v->isect;
    o.robust_bounds = j->v->robust;
    o.threads = 2;
    o.stream_size = 16384; /* several streams, so both threads work on these few rays */
    rs_trace_closest(j->t->s, j->r, j->n, j->h, &o);
}

/* Holes per million rays of every variant on a closed mesh: the share of rays that miss. */
static void hole_rates(const scene_data *sd, const ray_buffer *rb, double out[NV])
{
    tracer t;
    tracer_make(&t, sd);
    rs_rays rr = ray_buffer_view(rb);
    rs_hit *h = malloc((rb->count ? rb->count : 1) * sizeof *h);
    for (size_t v = 0; v < NV; v++) {
        job j = { &t, &variants[v], &rr, rb->count, h };
        run(&j);
        size_t miss = 0;
        for (size_t i = 0; i < rb->count; i++) miss += h[i].prim == RS_INVALID;
        out[v] = rb->count ? 1e6 * (double)miss / (double)rb->count : 0.0;
    }
    free(h);
    tracer_free(&t);
}

static int cmpd(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv)
{
    if (argc < 7) { fprintf(stderr, "usage: %s OUT.csv SPHERE_K NRAYS RES RUNS SCENE\n", argv[0]); return 2; }
    FILE *csv = fopen(argv[1], "w");
    if (!csv) { perror(argv[1]); return 2; }
    int K = atoi(argv[2]), res = atoi(argv[4]), runs = atoi(argv[5]);
    size_t nrays = (size_t)atoll(argv[3]);
    double holes[NV][4], exact_holes[NV][4];
    const double offsets[4] = { 0, 1e4, 1e5, 1e6 };
    for (int oi = 0; oi < 4; oi++) {
        scene_data sd;
        /* radius 1, or 1e-4 of the distance from the origin: far away, float spacing
           (2^-4 at 1e6) must stay below the triangles' size or the mesh collapses */
        double c[3] = { offsets[oi], 0.5 * offsets[oi], -0.25 * offsets[oi] }, radius = fmax(1.0, 1e-4 * offsets[oi]);
        hard_sphere(K, c, radius, &sd);
        solid_desc sol = { 0, { c[0], c[1], c[2] }, { radius, 0, 0 } };
        ray_buffer rb;
        double hs[NV], he[NV];
        hard_aim_rays(&sd, c, solid_inside, &sol, nrays, 7, &rb);
        hole_rates(&sd, &rb, hs);
        ray_buffer_free(&rb);
        scene_data_free(&sd);
        /* the grid cube: rays exactly through its vertices and edges */
        double go[3] = { offsets[oi], 0.5 * offsets[oi], -0.25 * offsets[oi] };
        hard_grid_cube(32, go, &sd);
        hard_grid_rays(32, go, nrays, 5, 0, &rb);
        hole_rates(&sd, &rb, he);
        for (size_t v = 0; v < NV; v++) {
            holes[v][oi] = hs[v];
            exact_holes[v][oi] = he[v];
            printf("offset %-7g %-32s holes per million: sphere (near edges) %.1f, grid cube (exactly on edges) %.1f\n",
                   offsets[oi], variants[v].name, holes[v][oi], exact_holes[v][oi]);
        }
        fflush(stdout);
        ray_buffer_free(&rb);
        scene_data_free(&sd);
    }

    scene_data sd;
    char used[512];
    if (bench_load_scene(argv[6], &sd, used, sizeof used) != 0) return 1;
    tracer t;
    tracer_make(&t, &sd);
    ray_buffer cam, dr;
    raygen_camera(&sd.cam, res, res, 1, 1, &cam);
    raygen_diffuse(t.s, &sd, &cam, 2, &dr, NULL);
    rs_mesh m = { sd.positions, sd.vertex_count, sd.indices, sd.triangle_count };
    exact_ref *ref = exact_ref_create(&m);
    size_t n = dr.count;
    exact_result *er = malloc(n * sizeof *er);
    rs_rays rr = ray_buffer_view(&dr);
    exact_ref_classify(ref, &rr, n, er);
    rs_hit *h = malloc(n * sizeof *h);
    double *rel = malloc(n * sizeof *rel);
    fprintf(csv, "variant,holes_pm_0,holes_pm_1e4,holes_pm_1e5,holes_pm_1e6,holes_pm_all,sphere_holes_pm_all,wrong_prim_pm,t_err_p50,t_err_p99,t_err_max,mrays,mrays_min,mrays_max,scene\n");
    for (size_t v = 0; v < NV; v++) {
        job j = { &t, &variants[v], &rr, n, h };
        timing tm = time_runs(run, &j, runs);
        size_t clear = 0, wrong = 0, nr = 0;
        for (size_t i = 0; i < n; i++) {
            if (er[i].cls != CLEAR_HIT || h[i].prim == er[i].start_prim) continue;
            clear++;
            if (h[i].prim != er[i].prim) { wrong++; continue; }
            rel[nr++] = fabs((double)h[i].t - er[i].t) / er[i].t;
        }
        qsort(rel, nr, sizeof *rel, cmpd);
        double p50 = nr ? rel[nr / 2] : 0, p99 = nr ? rel[(size_t)(0.99 * (double)(nr - 1))] : 0, mx = nr ? rel[nr - 1] : 0;
        double all = 0.25 * (exact_holes[v][0] + exact_holes[v][1] + exact_holes[v][2] + exact_holes[v][3]);
        double sall = 0.25 * (holes[v][0] + holes[v][1] + holes[v][2] + holes[v][3]);
        fprintf(csv, "%s,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%.3g,%.3g,%.3g,%.3f,%.3f,%.3f,\"%s\"\n", variants[v].name, exact_holes[v][0],
                exact_holes[v][1], exact_holes[v][2], exact_holes[v][3], all, sall, clear ? 1e6 * (double)wrong / (double)clear : 0, p50, p99, mx,
                (double)n / tm.median * 1e-6, (double)n / tm.max * 1e-6, (double)n / tm.min * 1e-6, used);
        printf("%-32s %s diffuse: %.2f Mrays/s, wrong prim %zu of %zu clear hits, t error p50 %.2g p99 %.2g max %.2g\n",
               variants[v].name, used, (double)n / tm.median * 1e-6, wrong, clear, p50, p99, mx);
        fflush(stdout);
    }
    fclose(csv);
    free(h);
    free(rel);
    free(er);
    exact_ref_destroy(ref);
    tracer_free(&t);
    ray_buffer_free(&cam);
    ray_buffer_free(&dr);
    scene_data_free(&sd);
    return 0;
}
