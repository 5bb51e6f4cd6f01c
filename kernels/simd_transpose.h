/* In-register transposes between W lanes and W records (part of the SIMD vocabulary,
 * simd.h): writing, with AVX-512 at W = 16 and AVX at W = 8 a group of lanes is
 * transposed in registers and stored a vector at a time, elsewhere lane by lane (GCC
 * compiles the lane-by-lane form into inserts and scalar stores); reading 8-field records,
 * with AVX at W = 8 one load per record and a transpose instead of eight gathers (AVX2's
 * gathers are slow on AMD cores: docs/performance.md). */
#ifndef RS_SIMD_TRANSPOSE_H
#define RS_SIMD_TRANSPOSE_H

#include <string.h>

#include "simd.h"

#if RS_W == 16 && defined(__AVX512F__)
/* a in the low 256 bits, b in the high (AVX-512F alone: the 64-bit insert) */
static inline __m512 join256(__m256 a, __m256 b)
{
    return _mm512_castpd_ps(_mm512_insertf64x4(_mm512_castpd256_pd512(_mm256_castps_pd(a)), _mm256_castps_pd(b), 1));
}

/* Within each 128-bit lane j: out[k] = (a, b, c, d)[4j + k], a 4x4 transpose per lane. */
static inline void transpose4_lanes(__m512 a, __m512 b, __m512 c, __m512 d, __m512 out[4])
{
    const __m512 t0 = _mm512_unpacklo_ps(a, b), t1 = _mm512_unpackhi_ps(a, b);
    const __m512 t2 = _mm512_unpacklo_ps(c, d), t3 = _mm512_unpackhi_ps(c, d);
    out[0] = _mm512_shuffle_ps(t0, t2, _MM_SHUFFLE(1, 0, 1, 0));
    out[1] = _mm512_shuffle_ps(t0, t2, _MM_SHUFFLE(3, 2, 3, 2));
    out[2] = _mm512_shuffle_ps(t1, t3, _MM_SHUFFLE(1, 0, 1, 0));
    out[3] = _mm512_shuffle_ps(t1, t3, _MM_SHUFFLE(3, 2, 3, 2));
}
#elif RS_W == 8 && defined(__AVX__)
/* Within each 128-bit half j: out[k] = (a, b, c, d)[4j + k], a 4x4 transpose per half. */
static inline void transpose4_halves(__m256 a, __m256 b, __m256 c, __m256 d, __m256 out[4])
{
    const __m256 t0 = _mm256_unpacklo_ps(a, b), t1 = _mm256_unpackhi_ps(a, b);
    const __m256 t2 = _mm256_unpacklo_ps(c, d), t3 = _mm256_unpackhi_ps(c, d);
    out[0] = _mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(1, 0, 1, 0));
    out[1] = _mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(3, 2, 3, 2));
    out[2] = _mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(1, 0, 1, 0));
    out[3] = _mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(3, 2, 3, 2));
}
#endif

/* Writes W records of four 32-bit fields (fields g[0..4), record l from lane l) to out[0..4W)
   (any 32-bit fields: stored as bits, never read as floats): with
   AVX-512 at W = 16 and AVX at W = 8 transposed in registers and stored a vector at a time,
   otherwise lane by lane. */
static inline void store_quads(float *out, const vfloat g[4])
{
#if RS_W == 16 && defined(__AVX512F__)
    __m512 c[4];
    transpose4_lanes((__m512)g[0], (__m512)g[1], (__m512)g[2], (__m512)g[3], c); /* c[k] lane j: record 4j+k */
    const __m512 p0 = _mm512_shuffle_f32x4(c[0], c[1], _MM_SHUFFLE(1, 0, 1, 0));
    const __m512 p1 = _mm512_shuffle_f32x4(c[2], c[3], _MM_SHUFFLE(1, 0, 1, 0));
    const __m512 q0 = _mm512_shuffle_f32x4(c[0], c[1], _MM_SHUFFLE(3, 2, 3, 2));
    const __m512 q1 = _mm512_shuffle_f32x4(c[2], c[3], _MM_SHUFFLE(3, 2, 3, 2));
    _mm512_storeu_ps(out, _mm512_shuffle_f32x4(p0, p1, _MM_SHUFFLE(2, 0, 2, 0)));      /* records 0-3 */
    _mm512_storeu_ps(out + 16, _mm512_shuffle_f32x4(p0, p1, _MM_SHUFFLE(3, 1, 3, 1))); /* 4-7 */
    _mm512_storeu_ps(out + 32, _mm512_shuffle_f32x4(q0, q1, _MM_SHUFFLE(2, 0, 2, 0))); /* 8-11 */
    _mm512_storeu_ps(out + 48, _mm512_shuffle_f32x4(q0, q1, _MM_SHUFFLE(3, 1, 3, 1))); /* 12-15 */
#elif RS_W == 8 && defined(__AVX__)
    __m256 c[4];
    transpose4_halves((__m256)g[0], (__m256)g[1], (__m256)g[2], (__m256)g[3], c); /* c[k] half j: record 4j+k */
    _mm256_storeu_ps(out, _mm256_permute2f128_ps(c[0], c[1], 0x20));      /* records 0, 1 */
    _mm256_storeu_ps(out + 8, _mm256_permute2f128_ps(c[2], c[3], 0x20));  /* 2, 3 */
    _mm256_storeu_ps(out + 16, _mm256_permute2f128_ps(c[0], c[1], 0x31)); /* 4, 5 */
    _mm256_storeu_ps(out + 24, _mm256_permute2f128_ps(c[2], c[3], 0x31)); /* 6, 7 */
#else
    for (int l = 0; l < RS_W; l++)
        for (int k = 0; k < 4; k++) {
            const float x = g[k][l]; /* any 32-bit field: copied as bits */
            memcpy(out + 4 * l + k, &x, sizeof x);
        }
#endif
}

/* f[k] lane l = base[off[l] + k], k = 0..7: W records of 8 consecutive 32-bit fields
   (fields copied as bits), each record's start given per lane. With AVX at W = 8 and
   AVX-512 at W = 16 one unaligned 32-byte load per record and an 8x8 transpose in
   registers, elsewhere eight gathers. load_octets_at: the same with the records' indices
   read from memory (off[l] = 8 ix[l]), scalar loads instead of lane extractions. */
#if RS_W == 16 && defined(__AVX512F__)
/* r[l]: record l in the low 256 bits, record 8 + l in the high; then the W = 8 transpose
   in each 256-bit half (unpack and shuffle work within 128-bit lanes), and one two-source
   permutation per field joins its four quarter rows */
static inline void octets_transpose(const __m512 r[8], vfloat f[8])
{
    const __m512 t0 = _mm512_unpacklo_ps(r[0], r[1]), t1 = _mm512_unpackhi_ps(r[0], r[1]);
    const __m512 t2 = _mm512_unpacklo_ps(r[2], r[3]), t3 = _mm512_unpackhi_ps(r[2], r[3]);
    const __m512 t4 = _mm512_unpacklo_ps(r[4], r[5]), t5 = _mm512_unpackhi_ps(r[4], r[5]);
    const __m512 t6 = _mm512_unpacklo_ps(r[6], r[7]), t7 = _mm512_unpackhi_ps(r[6], r[7]);
    /* u[k] 128-bit lane 0: field k of records 0-3, lane 1: field k + 4 of records 0-3,
       lanes 2 and 3 the same for records 8-11 (u[4 + k]: records 4-7 and 12-15) */
    const __m512 u0 = _mm512_shuffle_ps(t0, t2, _MM_SHUFFLE(1, 0, 1, 0)), u1 = _mm512_shuffle_ps(t0, t2, _MM_SHUFFLE(3, 2, 3, 2));
    const __m512 u2 = _mm512_shuffle_ps(t1, t3, _MM_SHUFFLE(1, 0, 1, 0)), u3 = _mm512_shuffle_ps(t1, t3, _MM_SHUFFLE(3, 2, 3, 2));
    const __m512 u4 = _mm512_shuffle_ps(t4, t6, _MM_SHUFFLE(1, 0, 1, 0)), u5 = _mm512_shuffle_ps(t4, t6, _MM_SHUFFLE(3, 2, 3, 2));
    const __m512 u6 = _mm512_shuffle_ps(t5, t7, _MM_SHUFFLE(1, 0, 1, 0)), u7 = _mm512_shuffle_ps(t5, t7, _MM_SHUFFLE(3, 2, 3, 2));
    /* field k: lane 0 of a, lane 0 of b, lane 2 of a, lane 2 of b (k < 4); lanes 1 and 3 for k + 4 */
    const __m512i lo = _mm512_setr_epi32(0, 1, 2, 3, 16, 17, 18, 19, 8, 9, 10, 11, 24, 25, 26, 27);
    const __m512i hi = _mm512_setr_epi32(4, 5, 6, 7, 20, 21, 22, 23, 12, 13, 14, 15, 28, 29, 30, 31);
    f[0] = (vfloat)_mm512_permutex2var_ps(u0, lo, u4);
    f[1] = (vfloat)_mm512_permutex2var_ps(u1, lo, u5);
    f[2] = (vfloat)_mm512_permutex2var_ps(u2, lo, u6);
    f[3] = (vfloat)_mm512_permutex2var_ps(u3, lo, u7);
    f[4] = (vfloat)_mm512_permutex2var_ps(u0, hi, u4);
    f[5] = (vfloat)_mm512_permutex2var_ps(u1, hi, u5);
    f[6] = (vfloat)_mm512_permutex2var_ps(u2, hi, u6);
    f[7] = (vfloat)_mm512_permutex2var_ps(u3, hi, u7);
}
#elif RS_W == 8 && defined(__AVX__)
static inline void octets_transpose(const __m256 r[8], vfloat f[8])
{
    const __m256 t0 = _mm256_unpacklo_ps(r[0], r[1]), t1 = _mm256_unpackhi_ps(r[0], r[1]);
    const __m256 t2 = _mm256_unpacklo_ps(r[2], r[3]), t3 = _mm256_unpackhi_ps(r[2], r[3]);
    const __m256 t4 = _mm256_unpacklo_ps(r[4], r[5]), t5 = _mm256_unpackhi_ps(r[4], r[5]);
    const __m256 t6 = _mm256_unpacklo_ps(r[6], r[7]), t7 = _mm256_unpackhi_ps(r[6], r[7]);
    /* u[k] half 0: field k of records 0-3, half 1: field k + 4 (k = 0..3; u[4 + k] records 4-7) */
    const __m256 u0 = _mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(1, 0, 1, 0)), u1 = _mm256_shuffle_ps(t0, t2, _MM_SHUFFLE(3, 2, 3, 2));
    const __m256 u2 = _mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(1, 0, 1, 0)), u3 = _mm256_shuffle_ps(t1, t3, _MM_SHUFFLE(3, 2, 3, 2));
    const __m256 u4 = _mm256_shuffle_ps(t4, t6, _MM_SHUFFLE(1, 0, 1, 0)), u5 = _mm256_shuffle_ps(t4, t6, _MM_SHUFFLE(3, 2, 3, 2));
    const __m256 u6 = _mm256_shuffle_ps(t5, t7, _MM_SHUFFLE(1, 0, 1, 0)), u7 = _mm256_shuffle_ps(t5, t7, _MM_SHUFFLE(3, 2, 3, 2));
    f[0] = (vfloat)_mm256_permute2f128_ps(u0, u4, 0x20);
    f[1] = (vfloat)_mm256_permute2f128_ps(u1, u5, 0x20);
    f[2] = (vfloat)_mm256_permute2f128_ps(u2, u6, 0x20);
    f[3] = (vfloat)_mm256_permute2f128_ps(u3, u7, 0x20);
    f[4] = (vfloat)_mm256_permute2f128_ps(u0, u4, 0x31);
    f[5] = (vfloat)_mm256_permute2f128_ps(u1, u5, 0x31);
    f[6] = (vfloat)_mm256_permute2f128_ps(u2, u6, 0x31);
    f[7] = (vfloat)_mm256_permute2f128_ps(u3, u7, 0x31);
}
#endif

static inline void load_octets(const float *base, vint off, vfloat f[8])
{
#if RS_W == 16 && defined(__AVX512F__)
    __m512 r[8];
    for (int l = 0; l < 8; l++)
        r[l] = join256(_mm256_loadu_ps(base + off[l]), _mm256_loadu_ps(base + off[8 + l]));
    octets_transpose(r, f);
#elif RS_W == 8 && defined(__AVX__)
    __m256 r[8];
    for (int l = 0; l < 8; l++) r[l] = _mm256_loadu_ps(base + off[l]);
    octets_transpose(r, f);
#else
    for (int k = 0; k < 8; k++) f[k] = vgather(base + k, off);
#endif
}

static inline void load_octets_at(const float *base, const int32_t *ix, vfloat f[8])
{
#if RS_W == 16 && defined(__AVX512F__)
    __m512 r[8];
    for (int l = 0; l < 8; l++)
        r[l] = join256(_mm256_loadu_ps(base + 8 * (size_t)ix[l]), _mm256_loadu_ps(base + 8 * (size_t)ix[8 + l]));
    octets_transpose(r, f);
#elif RS_W == 8 && defined(__AVX__)
    __m256 r[8];
    for (int l = 0; l < 8; l++) r[l] = _mm256_loadu_ps(base + 8 * (size_t)ix[l]);
    octets_transpose(r, f);
#else
    const vint off = vloadi(ix) * 8;
    for (int k = 0; k < 8; k++) f[k] = vgather(base + k, off);
#endif
}

/* f[k] lane l = base[off[l] + k], k = 0..3: W records of 4 consecutive 32-bit fields, as
   load_octets (with AVX at W = 8 and AVX-512 at W = 16 one 16-byte load per record and a
   transpose). */
static inline void load_quads(const float *base, vint off, vfloat f[4])
{
#if RS_W == 16 && defined(__AVX512F__)
    __m512 q[4]; /* q[k]: records k, 4 + k, 8 + k, 12 + k in its four 128-bit lanes */
    for (int k = 0; k < 4; k++) {
        const __m256 a = _mm256_set_m128(_mm_loadu_ps(base + off[4 + k]), _mm_loadu_ps(base + off[k]));
        const __m256 b = _mm256_set_m128(_mm_loadu_ps(base + off[12 + k]), _mm_loadu_ps(base + off[8 + k]));
        q[k] = join256(a, b);
    }
    __m512 t[4];
    transpose4_lanes(q[0], q[1], q[2], q[3], t); /* t[k] lane j: field k of records 4j..4j+3 */
    for (int k = 0; k < 4; k++) f[k] = (vfloat)t[k];
#elif RS_W == 8 && defined(__AVX__)
    __m256 q[4]; /* q[k]: record k in the low half, record 4 + k in the high half */
    for (int k = 0; k < 4; k++) q[k] = _mm256_set_m128(_mm_loadu_ps(base + off[4 + k]), _mm_loadu_ps(base + off[k]));
    __m256 t[4];
    transpose4_halves(q[0], q[1], q[2], q[3], t); /* t[k] half j: field k of records 4j..4j+3 */
    for (int k = 0; k < 4; k++) f[k] = (vfloat)t[k];
#else
    for (int k = 0; k < 4; k++) f[k] = vgather(base + k, off);
#endif
}

#endif /* RS_SIMD_TRANSPOSE_H */
