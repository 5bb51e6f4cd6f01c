/* One node's stream filter written twice (issue 20; docs/performance.md, "The filter, by
 * hand and by the compiler"): test a substream's rays against one box and compact the
 * survivors, in order, into the output stream (Wald et al. 2007; Gribble & Ramani 2008).
 *   rs_filter_box_vec: GCC vector extensions, W rays a step (simd.h: gathers by index,
 *     the slab test on vectors, compaction by vcompress), as the kernels filter;
 *   rs_filter_box_omp: plain C under `#pragma omp simd` only: a loop of the test writing
 *     one flag per ray, then the compaction as an OpenMP scan (reduction(inscan, +)).
 * The same box formula on the same floats (min/max as the SIMD min/max instructions
 * define them, the second operand on NaN), so both give the same output. Compiled per
 * width (simdlen(W) for the OpenMP form); used by the bench and the tests, not by traces. */
#include "filter.h"
#include "kernels.h"
#include "stats.h"

#if RS_W > 1
/* minps/maxps semantics: a < b ? a : b (b when either is NaN) */
static inline float smin(float a, float b) { return a < b ? a : b; }
static inline float smax(float a, float b) { return a > b ? a : b; }

size_t RS_SYM(rs_filter_box_vec)(const rs_filter_rays *r, const int32_t *in, size_t n, const float box[6],
                                 int32_t *out)
{
    const vint iota = viota();
    const vfloat lx = vsplat(box[0]), ly = vsplat(box[1]), lz = vsplat(box[2]);
    const vfloat hx = vsplat(box[3]), hy = vsplat(box[4]), hz = vsplat(box[5]);
    size_t k = 0;
    for (size_t i = 0; i < n; i += RS_W) {
        int m = n - i < (size_t)RS_W ? (int)(n - i) : RS_W;
        vmask lanes = iota < m;
        vint idx = vseli(lanes, vloadi(in + i), vspliti(in[i]));
        vfloat ox = vgather(r->ox, idx), oy = vgather(r->oy, idx), oz = vgather(r->oz, idx);
        vfloat ix = vgather(r->ix, idx), iy = vgather(r->iy, idx), iz = vgather(r->iz, idx);
        vfloat t0x = (lx - ox) * ix, t1x = (hx - ox) * ix;
        vfloat t0y = (ly - oy) * iy, t1y = (hy - oy) * iy;
        vfloat t0z = (lz - oz) * iz, t1z = (hz - oz) * iz;
        vfloat te = vmax(vmax(vmax(vmin(t0x, t1x), vmin(t0y, t1y)), vmin(t0z, t1z)), vgather(r->tnear, idx));
        vfloat tx = vmin(vmin(vmin(vmax(t0x, t1x), vmax(t0y, t1y)), vmax(t0z, t1z)), vgather(r->tfar, idx));
        k += vcompress(out + k, idx, vle_bits(te, tx, vmovemask(lanes)));
    }
    return k;
}

enum { OMP_BLOCK = 1024 };

size_t RS_SYM(rs_filter_box_omp)(const rs_filter_rays *r, const int32_t *in, size_t n, const float box[6],
                                 int32_t *out)
{
    const float lx = box[0], ly = box[1], lz = box[2], hx = box[3], hy = box[4], hz = box[5];
    int32_t flag[OMP_BLOCK];
    size_t k = 0;
    for (size_t b = 0; b < n; b += OMP_BLOCK) {
        const size_t m = n - b < OMP_BLOCK ? n - b : OMP_BLOCK;
        const int32_t *idx = in + b;
#pragma omp simd simdlen(RS_W)
        for (size_t i = 0; i < m; i++) { /* the test */
            const int32_t j = idx[i];
            float t0x = (lx - r->ox[j]) * r->ix[j], t1x = (hx - r->ox[j]) * r->ix[j];
            float t0y = (ly - r->oy[j]) * r->iy[j], t1y = (hy - r->oy[j]) * r->iy[j];
            float t0z = (lz - r->oz[j]) * r->iz[j], t1z = (hz - r->oz[j]) * r->iz[j];
            float te = smax(smax(smax(smin(t0x, t1x), smin(t0y, t1y)), smin(t0z, t1z)), r->tnear[j]);
            float tx = smin(smin(smin(smax(t0x, t1x), smax(t0y, t1y)), smax(t0z, t1z)), r->tfar[j]);
            flag[i] = te <= tx;
        }
        size_t kk = k;
#pragma omp simd simdlen(RS_W) reduction(inscan, + : kk)
        for (size_t i = 0; i < m; i++) { /* the compaction: an exclusive scan of the flags */
            if (flag[i]) out[kk] = idx[i];
#pragma omp scan exclusive(kk)
            kk += (size_t)flag[i];
        }
        k = kk;
    }
    return k;
}
#endif
