/* rsbench-error: speed against error. For each raysift variant (watertight or
 * Moller-Trumbore test x robust or fast box test; wide kernel at the default width) and for
 * Embree (default and robust scenes, called plainly through the yardstick):
 *   - holes per million rays that must hit a closed mesh (oracle/hardcases.c), by kind:
 *       vertex near: exactly through a shared vertex (origin + 1 * direction is the vertex,
 *         in float), the origin 4 triangle sizes away; on a UV sphere (poles: K triangles
 *         meet) and a bipyramid (apexes: K triangles meet), half the rays each;
 *       vertex far: at a vertex from 1000 triangle sizes (the direction rounded, so the ray
 *         passes within rounding of the vertex);
 *       edge: at points of edges (rounded to float) from 1000 sizes, 10..90 degrees;
 *       grazing: at vertices and edge points of the bipyramid, exactly, 0.5..3 degrees
 *         from the plane;
 *       grid: exactly through vertices and edges of a 32^3 integer-grid cube, oblique
 *         and axis-aligned (+-0 components) directions (not at 1e7, where float spacing
 *         is 1 and edges have no interior points);
 *     each with the mesh at the origin and translated to 1e4, 1e5, 1e6 and 1e7 (sphere and
 *     bipyramid radius 1, or 1e-4 of the distance, so float spacing stays below a
 *     triangle's size);
 *   - on the diffuse bounce rays of a scene: wrong primitives on clear interior hits and
 *     the relative t error |t - t*| / t* (p50, p99, max) against the double-precision
 *     reference (oracle/exact_ref.c); self-hits (the source triangle hit again) of the
 *     renderer's offset bounce rays and of the same rays started on the surface without
 *     an offset (the origin projected onto the source triangle's plane);
 *   - throughput on those offset bounce rays (2 threads, median of runs).
 *
 * usage: rsbench-error OUT.csv HOLES.csv SPHERE_K NRAYS RES RUNS SCENE
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "embree_ref.h"
#include "exact_ref.h"
#include "hardcases.h"
#include "raygen.h"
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

enum { CASE_VERTEX_NEAR, CASE_VERTEX_FAR, CASE_EDGE, CASE_GRAZING, CASE_GRID, NCASE };
static const char *case_names[NCASE] = { "vertex near", "vertex far", "edge", "grazing", "grid" };
#define NOFF 5
static const double offsets[NOFF] = { 0, 1e4, 1e5, 1e6, 1e7 };

typedef struct tracer {
    rs_scene *s;
    embree_ref *e[2];
} tracer;

static int tracer_make(tracer *t, const scene_data *sd)
{
    rs_mesh m = scene_data_mesh(sd);
    char err[256];
    t->s = NULL;
    t->e[0] = t->e[1] = NULL;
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
    embree_call call;
    int plain; /* Embree: the rays are fit to be handed over as they are (checked once) */
} job;

/* A job on n rays, with the rays' fitness for the plain Embree call checked once, before
   any timing. */
static job make_job(const tracer *t, const variant *v, const rs_rays *r, size_t n, rs_hit *h, embree_call call)
{
    job j = { t, v, r, n, h, call, v->embree && embree_plain_first_unfit(r, n) == n };
    return j;
}

static void run(void *p)
{
    job *j = p;
    if (j->v->embree) {
        const embree_ref *e = j->t->e[j->v->robust_embree];
        /* as users call it; rays it must not be handed go through the validated path */
        if (j->plain) embree_plain_trace(e, j->r, j->n, j->h, 0, j->call, 2, 0);
        else embree_ref_trace(e, j->r, j->n, j->h, 0, EMBREE_1, 2);
        return;
    }
    rs_options o;
    rs_options_default(&o);
    o.kernel = RS_KERNEL_WIDE;
    o.isect = j->v->isect;
    o.robust_bounds = j->v->robust;
    o.threads = 2;
    o.stream_size = 16384; /* several streams, so both threads work on these few rays */
    rs_trace_closest(j->t->s, j->r, j->n, j->h, &o);
}

/* Misses of every variant on rays that must all hit the closed mesh. */
static void count_holes(const scene_data *sd, const ray_buffer *rb, size_t out[NV])
{
    tracer t;
    if (tracer_make(&t, sd) != 0) {
        fprintf(stderr, "rsbench-error: could not build %s\n", sd->source);
        exit(1);
    }
    rs_rays rr = ray_buffer_view(rb);
    rs_hit *h = malloc((rb->count ? rb->count : 1) * sizeof *h);
    for (size_t v = 0; v < NV; v++) {
        job j = make_job(&t, &variants[v], &rr, rb->count, h, EMBREE_1);
        run(&j);
        out[v] = 0;
        for (size_t i = 0; i < rb->count; i++) out[v] += h[i].prim == RS_INVALID;
    }
    free(h);
    tracer_free(&t);
}

/* One hole case at one offset: adds each variant's holes and the rays to the totals. */
static void hole_case(int kind, double off, int K, size_t nrays, size_t holes[NV], size_t *rays)
{
    double c[3] = { off, 0.5 * off, -0.25 * off }, radius = fmax(1.0, 1e-4 * off);
    scene_data sd;
    ray_buffer rb;
    size_t hv[NV];
    if (kind == CASE_GRID) {
        /* exact while the cube's coordinates keep fractions: up to 1e6 (spacing 2^-4);
           at 1e7 the spacing is 1 and no edge has interior points, so no grid rays there */
        if (off > 4e6) return;
        for (int aa = 0; aa < 2; aa++) {
            hard_grid_cube(32, c, &sd);
            hard_grid_rays(32, c, nrays / 2, 5 + (uint64_t)aa, aa, &rb);
            count_holes(&sd, &rb, hv);
            for (size_t v = 0; v < NV; v++) holes[v] += hv[v];
            *rays += rb.count;
            ray_buffer_free(&rb);
            scene_data_free(&sd);
        }
        return;
    }
    hard_aim_opts opt = { 0.5, 10.0, 90.0, 1000.0, 0 };
    if (kind == CASE_VERTEX_NEAR) opt = (hard_aim_opts){ 1.0, 10.0, 90.0, 4.0, 1 };
    if (kind == CASE_VERTEX_FAR) opt = (hard_aim_opts){ 1.0, 10.0, 90.0, 1000.0, 0 };
    if (kind == CASE_EDGE) opt = (hard_aim_opts){ 0.0, 10.0, 90.0, 1000.0, 0 };
    if (kind == CASE_GRAZING) opt = (hard_aim_opts){ 0.5, 0.5, 3.0, 4.0, 1 };
    /* grazing rays on the bipyramid alone: inside the UV sphere's true sphere is not inside
       its polyhedron, which only matters within a hair of the surface, where grazing
       rays run (its exact inside test per candidate would cost O(triangles)) */
    for (int mesh = kind == CASE_GRAZING; mesh < 2; mesh++) {
        solid_desc sol = { 0, { c[0], c[1], c[2] }, { radius, 0, 0 } };
        if (mesh == 0) hard_sphere(K, c, radius, &sd);
        else hard_bipyramid(K, c, radius, &sd);
        size_t want = kind == CASE_GRAZING ? nrays : nrays / 2;
        if (mesh == 0) hard_aim_rays_opt(&sd, c, solid_inside, &sol, &opt, want, 7 + (uint64_t)kind, &rb);
        else hard_aim_rays_opt(&sd, c, solid_inside_convex, &sd, &opt, want, 7 + (uint64_t)kind, &rb);
        count_holes(&sd, &rb, hv);
        for (size_t v = 0; v < NV; v++) holes[v] += hv[v];
        *rays += rb.count;
        ray_buffer_free(&rb);
        scene_data_free(&sd);
    }
}

static int cmpd(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The bounce rays started on the surface: each origin projected onto its source
   triangle's plane (in double, rounded to float), tnear 0. */
static void unoffset(const scene_data *sd, const uint32_t *src, ray_buffer *rb)
{
    for (size_t i = 0; i < rb->count; i++) {
        const uint32_t *ix = sd->indices + 3 * (size_t)src[i];
        const float *a = sd->positions + 3 * (size_t)ix[0], *b = sd->positions + 3 * (size_t)ix[1];
        const float *c = sd->positions + 3 * (size_t)ix[2];
        double e1[3], e2[3], n[3], o[3] = { rb->org_x[i], rb->org_y[i], rb->org_z[i] };
        for (int k = 0; k < 3; k++) { e1[k] = (double)b[k] - a[k]; e2[k] = (double)c[k] - a[k]; }
        n[0] = e1[1] * e2[2] - e1[2] * e2[1];
        n[1] = e1[2] * e2[0] - e1[0] * e2[2];
        n[2] = e1[0] * e2[1] - e1[1] * e2[0];
        double nn = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
        if (!(nn > 0)) continue;
        double s = ((o[0] - a[0]) * n[0] + (o[1] - a[1]) * n[1] + (o[2] - a[2]) * n[2]) / nn;
        rb->org_x[i] = (float)(o[0] - s * n[0]);
        rb->org_y[i] = (float)(o[1] - s * n[1]);
        rb->org_z[i] = (float)(o[2] - s * n[2]);
        rb->tnear[i] = 0.0f;
    }
}

int main(int argc, char **argv)
{
    if (argc < 8) { fprintf(stderr, "usage: %s OUT.csv HOLES.csv SPHERE_K NRAYS RES RUNS SCENE\n", argv[0]); return 2; }
    FILE *csv = fopen(argv[1], "w"), *hcsv = fopen(argv[2], "w");
    if (!csv || !hcsv) { perror(argv[1]); return 2; }
    int K = atoi(argv[3]), res = atoi(argv[5]), runs = atoi(argv[6]);
    /* the UV sphere's rays are kept by the true sphere's inside test (hardcases.h), which is
       the polyhedron's only while its dihedral angles stay below the rays' 10-degree
       minimum: K >= 48 (at K = 16, 7 of 10,000 exact vertex rays skimmed between sphere
       and polyhedron and missed for every variant) */
    if (K < 48) { fprintf(stderr, "%s: SPHERE_K must be at least 48 (got %d)\n", argv[0], K); return 2; }
    size_t nrays = (size_t)atoll(argv[4]);
    size_t holes[NCASE][NOFF][NV], rays[NCASE][NOFF];
    memset(holes, 0, sizeof holes);
    memset(rays, 0, sizeof rays);
    fprintf(hcsv, "variant,case,offset,rays,holes,holes_pm\n");
    for (int kind = 0; kind < NCASE; kind++)
        for (int oi = 0; oi < NOFF; oi++) {
            hole_case(kind, offsets[oi], K, nrays, holes[kind][oi], &rays[kind][oi]);
            for (size_t v = 0; v < NV; v++) {
                double pm = rays[kind][oi] ? 1e6 * (double)holes[kind][oi][v] / (double)rays[kind][oi] : 0;
                fprintf(hcsv, "%s,%s,%g,%zu,%zu,%.2f\n", variants[v].name, case_names[kind], offsets[oi],
                        rays[kind][oi], holes[kind][oi][v], pm);
                printf("%-12s offset %-6g %-32s holes %zu of %zu (%.1f per million)\n", case_names[kind], offsets[oi],
                       variants[v].name, holes[kind][oi][v], rays[kind][oi], pm);
            }
            fflush(stdout);
        }
    fclose(hcsv);

    scene_data sd;
    char used[512];
    if (bench_load_scene(argv[7], &sd, used, sizeof used) != 0) return 1;
    tracer t;
    if (tracer_make(&t, &sd) != 0) return 1;
    ray_buffer cam, dr, dr0;
    uint32_t *src = NULL;
    raygen_camera(&sd.cam, res, res, 1, 1, &cam);
    raygen_diffuse(t.s, &sd, &cam, 2, &dr, &src);
    raygen_diffuse(t.s, &sd, &cam, 2, &dr0, NULL);
    unoffset(&sd, src, &dr0);
    rs_mesh m = scene_data_mesh(&sd);
    exact_ref *ref = exact_ref_create(&m);
    size_t n = dr.count;
    exact_result *er = malloc((n ? n : 1) * sizeof *er);
    rs_rays rr = ray_buffer_view(&dr), rr0 = ray_buffer_view(&dr0);
    exact_ref_classify(ref, &rr, n, er);
    rs_hit *h = malloc((n ? n : 1) * sizeof *h);
    double *rel = malloc((n ? n : 1) * sizeof *rel);
    fprintf(csv, "variant,holes_pm_vertex_near,holes_pm_vertex_far,holes_pm_edge,holes_pm_grazing,holes_pm_grid,"
                 "holes_pm_all,wrong_prim_pm,self_hits_pm_offset,self_hits_pm_no_offset,t_err_p50,t_err_p99,t_err_max,"
                 "mrays,mrays_min,mrays_max,scene,embree_call\n");
    for (size_t v = 0; v < NV; v++) {
        /* Embree's timed call on bounce rays: the 16-wide incoherent packets (its best
           incoherent call here with 1M, within noise: REFERENCES.md) */
        job j = make_job(&t, &variants[v], &rr, n, h, EMBREE_16);
        timing tm = time_runs(run, &j, runs);
        size_t clear = 0, wrong = 0, nr = 0, self = 0, self0 = 0;
        for (size_t i = 0; i < n; i++) {
            self += h[i].prim == src[i];
            if (er[i].cls != CLEAR_HIT || h[i].prim == er[i].start_prim) continue;
            clear++;
            if (h[i].prim != er[i].prim) { wrong++; continue; }
            rel[nr++] = fabs((double)h[i].t - er[i].t) / er[i].t;
        }
        job j0 = make_job(&t, &variants[v], &rr0, n, h, EMBREE_16);
        run(&j0);
        for (size_t i = 0; i < n; i++) self0 += h[i].prim == src[i];
        qsort(rel, nr, sizeof *rel, cmpd);
        double p50 = nr ? rel[nr / 2] : 0, p99 = nr ? rel[(size_t)(0.99 * (double)(nr - 1))] : 0, mx = nr ? rel[nr - 1] : 0;
        double pm[NCASE];
        size_t all_h = 0, all_r = 0;
        for (int kind = 0; kind < NCASE; kind++) {
            size_t hs = 0, rs = 0;
            for (int oi = 0; oi < NOFF; oi++) { hs += holes[kind][oi][v]; rs += rays[kind][oi]; }
            pm[kind] = rs ? 1e6 * (double)hs / (double)rs : 0;
            all_h += hs;
            all_r += rs;
        }
        fprintf(csv, "%s,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%.3g,%.3g,%.3g,%.3f,%.3f,%.3f,\"%s\",%s\n", variants[v].name,
                pm[0], pm[1], pm[2], pm[3], pm[4], all_r ? 1e6 * (double)all_h / (double)all_r : 0,
                clear ? 1e6 * (double)wrong / (double)clear : 0, n ? 1e6 * (double)self / (double)n : 0,
                n ? 1e6 * (double)self0 / (double)n : 0, p50, p99, mx, (double)n / tm.median * 1e-6,
                (double)n / tm.max * 1e-6, (double)n / tm.min * 1e-6, used, variants[v].embree ? "plain rtcIntersect16" : "");
        printf("%-32s %s diffuse: %.2f Mrays/s, wrong prim %zu of %zu clear hits, self-hits %zu / %zu without offset, "
               "t error p50 %.2g p99 %.2g max %.2g\n",
               variants[v].name, used, (double)n / tm.median * 1e-6, wrong, clear, self, self0, p50, p99, mx);
        fflush(stdout);
    }
    fclose(csv);
    free(h);
    free(rel);
    free(er);
    free(src);
    exact_ref_destroy(ref);
    tracer_free(&t);
    ray_buffer_free(&cam);
    ray_buffer_free(&dr);
    ray_buffer_free(&dr0);
    scene_data_free(&sd);
    return 0;
}
