/* Stream set-up: the rays [b, b+n) of a call prepared (ray.h) into the workspace's records,
 * W at a time, and the indices of the valid ones written as the stream's first substream. */
#ifndef RS_TRACE_SETUP_H
#define RS_TRACE_SETUP_H

#include "simd_transpose.h"
#include "workspace.h"

/* Writes W rays' box-test records (rec: REC_FLOATS per ray, fields f[0..8) lane by lane,
   in enum rec_field order) and leaf records (lrec: LREC_FLOATS per ray, fields g[0..4)). With AVX-512 at W = 16 and AVX at
   W = 8 the lanes are transposed in registers and stored a vector at a time (GCC compiled
   the lane-by-lane form into inserts and scalar stores, most of a set-up that took 7-19 % of
   the time on sibenik, the conference and the cornell box: docs/performance.md); otherwise
   lane by lane. */
static inline void store_records(float *rec, const vfloat f[8], float *lrec, const vfloat g[4])
{
#if RS_W == 16 && defined(__AVX512F__)
    __m512 a[4], b[4];
    transpose4_lanes((__m512)f[0], (__m512)f[1], (__m512)f[2], (__m512)f[3], a); /* a[k] lane j: ray 4j+k, fields 0-3 */
    transpose4_lanes((__m512)f[4], (__m512)f[5], (__m512)f[6], (__m512)f[7], b); /* fields 4-7 */
    for (int h = 0; h < 2; h++) { /* rays 8h .. 8h+7: lanes 2h and 2h+1 */
        __m512 m[4];
        for (int k = 0; k < 4; k++)
            m[k] = h ? _mm512_shuffle_f32x4(a[k], b[k], _MM_SHUFFLE(3, 2, 3, 2))
                     : _mm512_shuffle_f32x4(a[k], b[k], _MM_SHUFFLE(1, 0, 1, 0));
        /* m[k] = a[k].lane(2h), a[k].lane(2h+1), b[k].lane(2h), b[k].lane(2h+1) */
        float *o = rec + 64 * h;
        _mm512_storeu_ps(o, _mm512_shuffle_f32x4(m[0], m[1], _MM_SHUFFLE(2, 0, 2, 0)));      /* rays 8h+0, 1 */
        _mm512_storeu_ps(o + 16, _mm512_shuffle_f32x4(m[2], m[3], _MM_SHUFFLE(2, 0, 2, 0))); /* 8h+2, 3 */
        _mm512_storeu_ps(o + 32, _mm512_shuffle_f32x4(m[0], m[1], _MM_SHUFFLE(3, 1, 3, 1))); /* 8h+4, 5 */
        _mm512_storeu_ps(o + 48, _mm512_shuffle_f32x4(m[2], m[3], _MM_SHUFFLE(3, 1, 3, 1))); /* 8h+6, 7 */
    }
#elif RS_W == 8 && defined(__AVX__)
    __m256 a[4], b[4];
    transpose4_halves((__m256)f[0], (__m256)f[1], (__m256)f[2], (__m256)f[3], a); /* a[k] half j: ray 4j+k, fields 0-3 */
    transpose4_halves((__m256)f[4], (__m256)f[5], (__m256)f[6], (__m256)f[7], b); /* fields 4-7 */
    for (int k = 0; k < 4; k++) {
        _mm256_storeu_ps(rec + 8 * k, _mm256_permute2f128_ps(a[k], b[k], 0x20));      /* ray k */
        _mm256_storeu_ps(rec + 8 * (4 + k), _mm256_permute2f128_ps(a[k], b[k], 0x31)); /* ray 4+k */
    }
#else
    for (int l = 0; l < RS_W; l++)
        for (int k = 0; k < 8; k++) rec[8 * l + k] = f[k][l];
#endif
    store_quads(lrec, g);
}

/* Sets up rays [b, b+n) into the workspace; returns the number of valid rays, whose
   indices are written to idx (in order). The regions only one test reads are written for
   it alone: the direction (dx dy dz) for the Moller-Trumbore leaf test (mt), origin *
   (1 / direction) (oix oiy oiz) for the fast box test (!robust); with the defaults
   (watertight, robust) those 24 bytes a ray are left untouched (not read, not cached). */
static size_t setup_stream(stream_ws *w, const rs_rays *rays, size_t b, size_t n, int32_t *idx, int robust, int mt)
{
    size_t k = 0;
    memset(w->done, 0, (n / 32 + 1) * sizeof(uint32_t));
    for (size_t i = 0; i < n; i += RS_W) {
        int m = n - i < (size_t)RS_W ? (int)(n - i) : RS_W;
        vray r;
        vmask ok = ray_load_group(rays, b + i, m, &r);
        if (mt) { vstore(w->dx + i, r.dx); vstore(w->dy + i, r.dy); vstore(w->dz + i, r.dz); }
        if (!robust) { vstore(w->oix + i, r.oix); vstore(w->oiy + i, r.oiy); vstore(w->oiz + i, r.oiz); }
        vint kp = r.kx | (r.ky << 2) | (r.kz << 4);
        vstore(w->tscale + i, r.tscale);
        const vfloat rf[REC_FLOATS] = { r.ox, r.oy, r.oz, r.tnear, r.ix, r.iy, r.iz, r.tfar }; /* enum rec_field */
        const vfloat lf[LREC_FLOATS] = { r.sx, r.sy, r.sz, vasfloat(kp) }; /* enum lrec_field */
        store_records(w->rec + REC_FLOATS * i, rf, w->lrec + LREC_FLOATS * i, lf);
        vstorei(w->prim + i, vspliti((int32_t)RS_INVALID));
        k += vcompress(idx + k, viota() + (int32_t)i, vmovemask(ok));
    }
    return k;
}

#endif /* RS_TRACE_SETUP_H */
