/* One node's filter by vector extensions and by `#pragma omp simd` alone (the bench's
 * comparison, kernels/trace/filter_omp.c): at W = 4, 8, 16 both keep exactly the rays a
 * scalar slab test keeps, in order, on random rays (some parallel to a slab, some with
 * tnear > tfar, some NaN) against random boxes, for whole, sparse and short substreams. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "kernels.h"
#include "tap.h"

static float smin(float a, float b) { return a < b ? a : b; }
static float smax(float a, float b) { return a > b ? a : b; }

static size_t reference(const rs_filter_rays *r, const int32_t *in, size_t n, const float *b, int32_t *out)
{
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        int32_t j = in[i];
        float t0x = (b[0] - r->ox[j]) * r->ix[j], t1x = (b[3] - r->ox[j]) * r->ix[j];
        float t0y = (b[1] - r->oy[j]) * r->iy[j], t1y = (b[4] - r->oy[j]) * r->iy[j];
        float t0z = (b[2] - r->oz[j]) * r->iz[j], t1z = (b[5] - r->oz[j]) * r->iz[j];
        float te = smax(smax(smax(smin(t0x, t1x), smin(t0y, t1y)), smin(t0z, t1z)), r->tnear[j]);
        float tx = smin(smin(smin(smax(t0x, t1x), smax(t0y, t1y)), smax(t0z, t1z)), r->tfar[j]);
        if (te <= tx) out[k++] = j;
    }
    return k;
}

static float frand(uint64_t *s)
{
    *s = *s * 6364136223846793005ull + 1442695040888963407ull;
    return (float)(*s >> 40) * 0x1p-24f;
}

int main(void)
{
    enum { N = 5000 };
    float *a[8];
    for (int k = 0; k < 8; k++) a[k] = malloc(N * sizeof(float));
    uint64_t seed = 7;
    for (int i = 0; i < N; i++) {
        for (int k = 0; k < 3; k++) a[k][i] = 4 * frand(&seed) - 2;
        for (int k = 3; k < 6; k++) {
            float d = 2 * frand(&seed) - 1;
            a[k][i] = i % 17 == k ? INFINITY : i % 19 == k ? -INFINITY : 1.0f / d; /* slab-parallel rays */
        }
        a[6][i] = i % 23 == 0 ? 5.0f : 0.0f;
        a[7][i] = i % 29 == 0 ? NAN : i % 31 == 0 ? 0.5f : INFINITY;
    }
    rs_filter_rays r = { a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7] };
    int32_t *in = malloc((N + 16) * sizeof *in), *ref = malloc((N + 16) * sizeof *ref);
    int32_t *o1 = malloc((N + 16) * sizeof *o1), *o2 = malloc((N + 16) * sizeof *o2);
    size_t (*vec[3])(const rs_filter_rays *, const int32_t *, size_t, const float *, int32_t *) = {
        rs_filter_box_vec_w4, rs_filter_box_vec_w8, rs_filter_box_vec_w16 };
    size_t (*omp[3])(const rs_filter_rays *, const int32_t *, size_t, const float *, int32_t *) = {
        rs_filter_box_omp_w4, rs_filter_box_omp_w8, rs_filter_box_omp_w16 };
    const size_t lens[4] = { N, N / 2, 37, 3 };
    for (int trial = 0; trial < 6; trial++) {
        float lo[3], hi[3], box[6];
        for (int k = 0; k < 3; k++) {
            float x = 4 * frand(&seed) - 2, y = 4 * frand(&seed) - 2;
            lo[k] = x < y ? x : y;
            hi[k] = x < y ? y : x;
            box[k] = lo[k];
            box[3 + k] = hi[k];
        }
        for (int l = 0; l < 4; l++) {
            size_t n = 0;
            for (int i = 0; i < N && n < lens[l]; i++)
                if (l != 1 || (i * 7) % 3 == 0) in[n++] = i; /* l = 1: a sparse substream */
            for (int k = 0; k < 16; k++) in[n + k] = 0;
            size_t nr = reference(&r, in, n, box, ref);
            for (int w = 0; w < 3; w++) {
                size_t n1 = vec[w](&r, in, n, box, o1), n2 = omp[w](&r, in, n, box, o2);
                ok(n1 == nr && n2 == nr && memcmp(o1, ref, nr * sizeof *ref) == 0 && memcmp(o2, ref, nr * sizeof *ref) == 0,
                   "box %d, %zu rays: W = %d: vector extensions keep %zu, omp simd %zu, the scalar test %zu, in order",
                   trial, n, 4 << w, n1, n2, nr);
            }
        }
    }
    for (int k = 0; k < 8; k++) free(a[k]);
    free(in); free(ref); free(o1); free(o2);
    return tap_done();
}
