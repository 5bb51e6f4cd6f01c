/* Embedding raysift: build a scene from arrays, trace a stream of rays, read the hits.
 * Uses only include/raysift.h and libraysift. Build: cc embed.c -lraysift -fopenmp -lm */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include <raysift.h>

int main(void)
{
    /* a unit square in the z = 0 plane, as two triangles sharing a diagonal */
    const float positions[] = { 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0 };
    const uint32_t indices[] = { 0, 1, 2, 0, 2, 3 };
    rs_mesh mesh = { positions, 4, indices, 2 };
    rs_scene *scene;
    rs_status st = rs_scene_create(&mesh, NULL, &scene);
    if (st != RS_OK) {
        fprintf(stderr, "embed: %s\n", rs_status_string(st));
        return 1;
    }

    /* a stream of 100 rays straight down, on a 10 x 10 grid that covers the square and
       some space beside it */
    enum { N = 100 };
    float ox[N], oy[N], oz[N], dx[N], dy[N], dz[N], tnear[N], tfar[N];
    for (int i = 0; i < N; i++) {
        ox[i] = -0.25f + 1.5f * (float)(i % 10) / 9.0f;
        oy[i] = -0.25f + 1.5f * (float)(i / 10) / 9.0f;
        oz[i] = 2.0f;
        dx[i] = 0.0f; dy[i] = 0.0f; dz[i] = -1.0f;
        tnear[i] = 0.0f; tfar[i] = INFINITY;
    }
    rs_rays rays = { ox, oy, oz, dx, dy, dz, tnear, tfar };
    rs_hit hits[N];
    rs_options opt;
    rs_options_default(&opt);      /* stream kernel, W = 8, watertight, robust bounds */
    opt.width = 16;
    st = rs_trace_closest(scene, &rays, N, hits, &opt);
    if (st != RS_OK) {
        fprintf(stderr, "embed: %s\n", rs_status_string(st));
        return 1;
    }
    int counts[3] = { 0, 0, 0 };
    for (int i = 0; i < N; i++) {
        if (hits[i].prim == RS_INVALID) counts[2]++;
        else counts[hits[i].prim]++;
        if (hits[i].prim != RS_INVALID && hits[i].t != 2.0f) {
            fprintf(stderr, "embed: ray %d: t %g, expected 2\n", i, hits[i].t);
            return 1;
        }
    }
    printf("triangle 0: %d hits, triangle 1: %d hits, misses: %d\n", counts[0], counts[1], counts[2]);
    rs_scene_destroy(scene);
    /* the grid steps by 1/6 from -0.25: 6 x 6 of its points lie inside the square */
    return counts[0] + counts[1] == 36 ? 0 : 1;
}
