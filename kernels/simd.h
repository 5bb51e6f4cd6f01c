/* The vocabulary every kernel speaks, for one width RS_W (1, 4, 8 or 16).
 *
 * SPMD style: a kernel is written once for one lane; "varying" values are vfloat/vint
 * (one value per lane), "uniform" values are plain float/int (one value for all lanes).
 * GCC vector extensions make + - * / < == & | work lane-wise and broadcast a uniform
 * operand. RS_W = 1 turns every varying type into its scalar: that instantiation is the
 * scalar reference, so the SIMD kernels and the reference share one source for the box
 * and triangle tests.
 *
 * Masks: a comparison yields a mask. At W = 1 it is the C int 0/1, at W > 1 a vint of
 * 0/-1 lanes. Kernels only combine masks with & | vnot vsel vany vall, never with
 * arithmetic, so both representations give the same answers.
 *
 * Floating-point contract: kernels are compiled with -ffp-contract=off (no FMA), and
 * never with -ffast-math: NaN and signed zero are part of the semantics (Ize 2013).
 */
#ifndef RS_SIMD_H
#define RS_SIMD_H

#include <stdint.h>
#include <string.h>

#ifndef RS_W
#error "RS_W (1, 4, 8 or 16) must be defined when compiling a kernel"
#endif

#if RS_W == 1
typedef float vfloat;
typedef int32_t vint;
typedef int vmask; /* 0 or 1 */
#define VLANE(v, i) (v)
static inline vfloat vsel(vmask m, vfloat a, vfloat b) { return m ? a : b; }
static inline vint vseli(vmask m, vint a, vint b) { return m ? a : b; }
static inline vfloat vsel_sign(vfloat s, vfloat a, vfloat b) { return __builtin_signbit(s) ? a : b; }
static inline int vany(vmask m) { return m != 0; }
static inline int vall(vmask m) { return m != 0; }
static inline unsigned vmovemask(vmask m) { return m ? 1u : 0u; }
static inline vfloat vsplat(float a) { return a; }
static inline vint vspliti(int32_t a) { return a; }
static inline vfloat vload(const float *p) { return *p; }
static inline vint vloadi(const int32_t *p) { return *p; }
static inline void vstore(float *p, vfloat v) { *p = v; }
static inline void vstorei(int32_t *p, vint v) { *p = v; }
static inline vfloat vabs(vfloat a) { return __builtin_fabsf(a); }
static inline vint vasint(vfloat a) { vint r; memcpy(&r, &a, sizeof r); return r; }
static inline vfloat vasfloat(vint a) { vfloat r; memcpy(&r, &a, sizeof r); return r; }
#else
#if RS_W != 4 && RS_W != 8 && RS_W != 16
#error "RS_W must be 1, 4, 8 or 16"
#endif
#include <immintrin.h>
typedef float vfloat __attribute__((vector_size(4 * RS_W)));
typedef int32_t vint __attribute__((vector_size(4 * RS_W)));
typedef vint vmask; /* lanes 0 or -1 */
#define VLANE(v, i) ((v)[i])
/* Lane-wise m ? a : b. A mask blend where the target has AVX-512 (GCC's and/or form
   became three xors per pair of selections in the wide kernel's child loop). */
static inline vfloat vsel(vmask m, vfloat a, vfloat b)
{
#if RS_W == 16 && defined(__AVX512DQ__)
    return (vfloat)_mm512_mask_blend_ps(_mm512_movepi32_mask((__m512i)m), (__m512)b, (__m512)a);
#elif RS_W == 8 && defined(__AVX512DQ__) && defined(__AVX512VL__)
    return (vfloat)_mm256_mask_blend_ps(_mm256_movepi32_mask((__m256i)m), (__m256)b, (__m256)a);
#elif RS_W == 4 && defined(__AVX512DQ__) && defined(__AVX512VL__)
    return (vfloat)_mm_mask_blend_ps(_mm_movepi32_mask((__m128i)m), (__m128)b, (__m128)a);
#else
    return (vfloat)((m & (vint)a) | (~m & (vint)b));
#endif
}
/* Lane-wise (sign bit of s set) ? a : b: one blend that reads the sign bits of s itself,
   so no mask register is held for it (vblendvps; a mask blend with AVX-512). */
static inline vfloat vsel_sign(vfloat s, vfloat a, vfloat b)
{
#if (RS_W == 16 && defined(__AVX512DQ__)) || (RS_W <= 8 && defined(__AVX512DQ__) && defined(__AVX512VL__))
    return vsel((vmask)s, a, b); /* vsel's mask blend reads only the sign bits */
#elif RS_W == 8 && defined(__AVX__)
    return (vfloat)_mm256_blendv_ps((__m256)b, (__m256)a, (__m256)s);
#elif RS_W == 4 && defined(__SSE4_1__)
    return (vfloat)_mm_blendv_ps((__m128)b, (__m128)a, (__m128)s);
#else
    return vsel((vint)s < 0, a, b);
#endif
}
static inline vint vseli(vmask m, vint a, vint b)
{
#if RS_W == 16 && defined(__AVX512DQ__)
    return (vint)_mm512_mask_blend_epi32(_mm512_movepi32_mask((__m512i)m), (__m512i)b, (__m512i)a);
#elif RS_W == 8 && defined(__AVX512DQ__) && defined(__AVX512VL__)
    return (vint)_mm256_mask_blend_epi32(_mm256_movepi32_mask((__m256i)m), (__m256i)b, (__m256i)a);
#elif RS_W == 4 && defined(__AVX512DQ__) && defined(__AVX512VL__)
    return (vint)_mm_mask_blend_epi32(_mm_movepi32_mask((__m128i)m), (__m128i)b, (__m128i)a);
#else
    return (m & a) | (~m & b);
#endif
}
/* Bit i set where lane i of m is set. */
static inline unsigned vmovemask(vmask m)
{
#if RS_W == 16 && defined(__AVX512DQ__)
    return (unsigned)_mm512_movepi32_mask((__m512i)m);
#elif RS_W == 8 && defined(__AVX__)
    const unsigned r = (unsigned)_mm256_movemask_ps((__m256)m);
    if (r > 255u) __builtin_unreachable(); /* what GCC does not know: the masks' `& 255`s fold */
    return r;
#elif RS_W == 4 && defined(__SSE__)
    const unsigned r = (unsigned)_mm_movemask_ps((__m128)m);
    if (r > 15u) __builtin_unreachable();
    return r;
#else
    unsigned r = 0;
    for (int i = 0; i < RS_W; i++) r |= (unsigned)(m[i] < 0) << i;
    return r;
#endif
}
static inline int vany(vmask m) { return vmovemask(m) != 0; }
static inline int vall(vmask m) { return vmovemask(m) == (1u << RS_W) - 1u; }
/* Bit i set where lane i is in lanes and a[i] <= b[i] (false for NaN): vmovemask(a <= b)
   & lanes, computed straight into a mask register where the target has AVX-512 (GCC
   otherwise turns the comparison's mask into a vector and back). */
static inline unsigned vle_bits(vfloat a, vfloat b, unsigned lanes)
{
#if RS_W == 16 && defined(__AVX512F__)
    return (unsigned)_mm512_mask_cmp_ps_mask((__mmask16)lanes, (__m512)a, (__m512)b, _CMP_LE_OQ);
#elif RS_W == 8 && defined(__AVX512VL__)
    return (unsigned)_mm256_mask_cmp_ps_mask((__mmask8)lanes, (__m256)a, (__m256)b, _CMP_LE_OQ);
#elif RS_W == 4 && defined(__AVX512VL__)
    return (unsigned)_mm_mask_cmp_ps_mask((__mmask8)lanes, (__m128)a, (__m128)b, _CMP_LE_OQ);
#else
    return vmovemask(a <= b) & lanes;
#endif
}
/* Lane i = a[i] where bit i of bits is set, else 0. */
static inline vfloat vkeep(unsigned bits, vfloat a)
{
#if RS_W == 16 && defined(__AVX512F__)
    return (vfloat)_mm512_maskz_mov_ps((__mmask16)bits, (__m512)a);
#elif RS_W == 8 && defined(__AVX512VL__)
    return (vfloat)_mm256_maskz_mov_ps((__mmask8)bits, (__m256)a);
#elif RS_W == 4 && defined(__AVX512VL__)
    return (vfloat)_mm_maskz_mov_ps((__mmask8)bits, (__m128)a);
#else
    /* the bits as a lane mask, and the float's bits under it (a lane-by-lane select here
       compiled to a scalar loop: 26 % of the wide kernel's samples on AVX2) */
    vint lane;
    for (int i = 0; i < RS_W; i++) lane[i] = i;
    const vint m = ((((vint){ 0 } + (int32_t)bits) >> lane) & 1) != 0;
    return (vfloat)((vint)a & m);
#endif
}
/* Broadcasts. The set1 intrinsics where the target has the width, because GCC may build
   the loop form lane by lane (vinsertps chains, measured in the wide kernel's single-ray
   loop); bit-exact either way (-0 stays -0). */
static inline vfloat vsplat(float a)
{
#if RS_W == 16 && defined(__AVX512F__)
    return (vfloat)_mm512_set1_ps(a);
#elif RS_W == 8 && defined(__AVX__)
    return (vfloat)_mm256_set1_ps(a);
#elif RS_W == 4 && defined(__SSE__)
    return (vfloat)_mm_set1_ps(a);
#else
    vfloat r;
    for (int i = 0; i < RS_W; i++) r[i] = a;
    return r;
#endif
}
static inline vint vspliti(int32_t a)
{
#if RS_W == 16 && defined(__AVX512F__)
    return (vint)_mm512_set1_epi32(a);
#elif RS_W == 8 && defined(__AVX__)
    return (vint)_mm256_set1_epi32(a);
#elif RS_W == 4 && defined(__SSE2__)
    return (vint)_mm_set1_epi32(a);
#else
    vint r;
    for (int i = 0; i < RS_W; i++) r[i] = a;
    return r;
#endif
}
static inline vfloat vload(const float *p) { vfloat r; memcpy(&r, p, sizeof r); return r; }
static inline vint vloadi(const int32_t *p) { vint r; memcpy(&r, p, sizeof r); return r; }
static inline void vstore(float *p, vfloat v) { memcpy(p, &v, sizeof v); }
static inline void vstorei(int32_t *p, vint v) { memcpy(p, &v, sizeof v); }
static inline vfloat vabs(vfloat a) { return (vfloat)((vint)a & 0x7fffffff); }
/* Bit casts (the same bits read as the other type). */
static inline vint vasint(vfloat a) { return (vint)a; }
static inline vfloat vasfloat(vint a) { return (vfloat)a; }
#endif

#if RS_W > 1
/* lane i = base[idx[i]]. AVX2/AVX-512 gather instructions where the target has them. */
static inline vfloat vgather(const float *base, vint idx)
{
#if RS_W == 16 && defined(__AVX512F__)
    return (vfloat)_mm512_i32gather_ps((__m512i)idx, base, 4);
#elif RS_W == 8 && defined(__AVX2__)
    return (vfloat)_mm256_i32gather_ps(base, (__m256i)idx, 4);
#elif RS_W == 4 && defined(__AVX2__)
    return (vfloat)_mm_i32gather_ps(base, (__m128i)idx, 4);
#else
    vfloat r;
    for (int i = 0; i < RS_W; i++) r[i] = base[idx[i]];
    return r;
#endif
}
static inline vint vgatheri(const int32_t *base, vint idx)
{
    return vasint(vgather((const float *)base, idx));
}

/* Lane i = v[sel[i]] (0 <= sel[i] < RS_W): a lane permutation of integers. */
static inline vint vpermutei(vint v, vint sel)
{
#if RS_W == 16 && defined(__AVX512F__)
    return (vint)_mm512_permutexvar_epi32((__m512i)sel, (__m512i)v);
#elif RS_W == 8 && defined(__AVX2__)
    return (vint)_mm256_permutevar8x32_epi32((__m256i)v, (__m256i)sel);
#elif RS_W == 4 && defined(__AVX__)
    return (vint)_mm_castps_si128(_mm_permutevar_ps(_mm_castsi128_ps((__m128i)v), (__m128i)sel));
#else
    vint r;
    for (int i = 0; i < RS_W; i++) r[i] = v[sel[i] & (RS_W - 1)];
    return r;
#endif
}

/* The same permutation of floats (bits moved unchanged). */
static inline vfloat vpermute(vfloat v, vint sel)
{
    return vasfloat(vpermutei(vasint(v), sel));
}

/* Portable compaction: writes the lanes of v whose bit is set in bits to out, in lane
   order; returns how many. Branch-free: every lane is stored, the count advances by the
   bit, so out needs room for RS_W elements. */
static inline unsigned vcompress_portable(int32_t *out, vint v, unsigned bits)
{
    unsigned k = 0;
    for (int i = 0; i < RS_W; i++) {
        out[k] = v[i];
        k += (bits >> i) & 1u;
    }
    return k;
}

#if (RS_W == 8 || RS_W == 4) && defined(__AVX2__) && !defined(__AVX512VL__)
/* Compaction without a compress instruction (AVX2): the kept lanes moved to the front by
   one lane permutation, its indices from a table of every lane subset, then one store.
   Entry b holds, a byte each from the lowest, the indices of the set bits of b in order
   (so that permutation lane k takes the k-th kept lane), read with one zero-extending
   load (2 KB; it once packed 3 bits an index into 1 KB, which took a broadcast, a shift
   and a mask more per compaction); built by the preprocessor. */
#define RS_POP8(x) (((x) & 1) + (((x) >> 1) & 1) + (((x) >> 2) & 1) + (((x) >> 3) & 1) + \
                    (((x) >> 4) & 1) + (((x) >> 5) & 1) + (((x) >> 6) & 1) + (((x) >> 7) & 1))
#define RS_CPB(b, i) ((((b) >> (i)) & 1) ? (uint64_t)(i) << (8 * RS_POP8((b) & ((1u << (i)) - 1u))) : 0u)
#define RS_CPE(b) (RS_CPB(b, 0) | RS_CPB(b, 1) | RS_CPB(b, 2) | RS_CPB(b, 3) | RS_CPB(b, 4) | RS_CPB(b, 5) | \
                   RS_CPB(b, 6) | RS_CPB(b, 7))
#define RS_CP4(b) RS_CPE(b), RS_CPE((b) + 1), RS_CPE((b) + 2), RS_CPE((b) + 3)
#define RS_CP16(b) RS_CP4(b), RS_CP4((b) + 4), RS_CP4((b) + 8), RS_CP4((b) + 12)
#define RS_CP64(b) RS_CP16(b), RS_CP16((b) + 16), RS_CP16((b) + 32), RS_CP16((b) + 48)
static const uint64_t rs_compress_idx[256] = { RS_CP64(0), RS_CP64(64), RS_CP64(128), RS_CP64(192) };
#endif

/* Compaction with the hardware compress-store (AVX-512F, and AVX-512VL for 4 and 8 lanes)
   where the target has it, else (AVX2) a table-driven permutation and one full store, else
   the portable path. Same contract as vcompress_portable except that the hardware path
   touches only the written elements. */
static inline unsigned vcompress(int32_t *out, vint v, unsigned bits)
{
#if RS_W == 16 && defined(__AVX512F__)
    _mm512_mask_compressstoreu_epi32(out, (__mmask16)bits, (__m512i)v);
    return (unsigned)__builtin_popcount(bits);
#elif RS_W == 8 && defined(__AVX512VL__)
    _mm256_mask_compressstoreu_epi32(out, (__mmask8)bits, (__m256i)v);
    return (unsigned)__builtin_popcount(bits);
#elif RS_W == 4 && defined(__AVX512VL__)
    _mm_mask_compressstoreu_epi32(out, (__mmask8)bits, (__m128i)v);
    return (unsigned)__builtin_popcount(bits);
#elif RS_W == 8 && defined(__AVX2__)
    const __m256i sel = _mm256_cvtepu8_epi32(_mm_loadl_epi64((const __m128i *)(const void *)&rs_compress_idx[bits & 255u]));
    _mm256_storeu_si256((__m256i *)out, _mm256_permutevar8x32_epi32((__m256i)v, sel));
    return (unsigned)__builtin_popcount(bits & 255u);
#elif RS_W == 4 && defined(__AVX2__)
    const __m128i sel = _mm_cvtepu8_epi32(_mm_cvtsi32_si128((int)(uint32_t)rs_compress_idx[bits & 15u]));
    _mm_storeu_si128((__m128i *)out, (__m128i)_mm_permutevar_ps((__m128)v, sel));
    return (unsigned)__builtin_popcount(bits & 15u);
#else
    return vcompress_portable(out, v, bits);
#endif
}

/* vcompress where out has room for RS_W elements past the kept ones (a filter's
   substream region): the kept lanes moved to the front in a register and all RS_W lanes
   stored, as the AVX2 and portable paths do, instead of the compress-store to memory. */
static inline unsigned vcompress_full(int32_t *out, vint v, unsigned bits)
{
#if RS_W == 16 && defined(__AVX512F__)
    _mm512_storeu_si512((void *)out, _mm512_maskz_compress_epi32((__mmask16)bits, (__m512i)v));
    return (unsigned)__builtin_popcount(bits);
#elif RS_W == 8 && defined(__AVX512VL__)
    _mm256_storeu_si256((__m256i *)out, _mm256_maskz_compress_epi32((__mmask8)bits, (__m256i)v));
    return (unsigned)__builtin_popcount(bits);
#elif RS_W == 4 && defined(__AVX512VL__)
    _mm_storeu_si128((__m128i *)out, _mm_maskz_compress_epi32((__mmask8)bits, (__m128i)v));
    return (unsigned)__builtin_popcount(bits);
#else
    return vcompress(out, v, bits);
#endif
}

/* 1 when vcompress uses a hardware instruction at this width and target. */
#if (RS_W == 16 && defined(__AVX512F__)) || (RS_W <= 8 && defined(__AVX512VL__))
#define RS_HW_COMPRESS 1
#else
#define RS_HW_COMPRESS 0
#endif

/* Lane indices 0, 1, ..., RS_W-1. */
static inline vint viota(void)
{
    vint r;
    for (int i = 0; i < RS_W; i++) r[i] = i;
    return r;
}

/* The lanes whose bit is set in bits, as a vector mask (the inverse of vmovemask). */
static inline vmask lanes_of(unsigned bits)
{
    return ((vspliti((int32_t)bits) >> viota()) & 1) != 0;
}
#endif

/* Complement of a mask, in either representation. */
#define vnot(m) ((m) == 0)

/* min/max that return b when a comparison involves NaN or both are zeros: exactly
   a < b ? a : b and a > b ? a : b, which is what x86 minps/maxps compute (one instruction
   where the target has it, instead of a compare and a blend). */
#if RS_W == 16 && defined(__AVX512F__)
static inline vfloat vmin(vfloat a, vfloat b) { return (vfloat)_mm512_min_ps((__m512)a, (__m512)b); }
static inline vfloat vmax(vfloat a, vfloat b) { return (vfloat)_mm512_max_ps((__m512)a, (__m512)b); }
#elif RS_W == 8 && defined(__AVX__)
static inline vfloat vmin(vfloat a, vfloat b) { return (vfloat)_mm256_min_ps((__m256)a, (__m256)b); }
static inline vfloat vmax(vfloat a, vfloat b) { return (vfloat)_mm256_max_ps((__m256)a, (__m256)b); }
#elif RS_W == 4 && defined(__SSE__)
static inline vfloat vmin(vfloat a, vfloat b) { return (vfloat)_mm_min_ps((__m128)a, (__m128)b); }
static inline vfloat vmax(vfloat a, vfloat b) { return (vfloat)_mm_max_ps((__m128)a, (__m128)b); }
#else
static inline vfloat vmin(vfloat a, vfloat b) { return vsel(a < b, a, b); }
static inline vfloat vmax(vfloat a, vfloat b) { return vsel(a > b, a, b); }
#endif

#if RS_W > 1
/* The smallest and the largest lane (no NaN among the lanes; of zeros of both signs either
   may come back, which no comparison tells apart): a butterfly of log2(W) lane swaps, each
   a vmin/vmax with the lanes i ^ k, where the target has the shuffles; else a loop. */
static inline float vhmin(vfloat x)
{
#if RS_W == 16 && defined(__AVX512F__)
    return _mm512_reduce_min_ps((__m512)x);
#elif RS_W == 8 && defined(__AVX__)
    x = vmin(x, (vfloat)_mm256_permute2f128_ps((__m256)x, (__m256)x, 1));
    x = vmin(x, (vfloat)_mm256_permute_ps((__m256)x, 0x4e));
    x = vmin(x, (vfloat)_mm256_permute_ps((__m256)x, 0xb1));
    return x[0];
#elif RS_W == 4 && defined(__SSE__)
    x = vmin(x, (vfloat)_mm_shuffle_ps((__m128)x, (__m128)x, 0x4e));
    x = vmin(x, (vfloat)_mm_shuffle_ps((__m128)x, (__m128)x, 0xb1));
    return x[0];
#else
    float m = x[0];
    for (int i = 1; i < RS_W; i++) m = x[i] < m ? x[i] : m;
    return m;
#endif
}

static inline float vhmax(vfloat x)
{
#if RS_W == 16 && defined(__AVX512F__)
    return _mm512_reduce_max_ps((__m512)x);
#elif RS_W == 8 && defined(__AVX__)
    x = vmax(x, (vfloat)_mm256_permute2f128_ps((__m256)x, (__m256)x, 1));
    x = vmax(x, (vfloat)_mm256_permute_ps((__m256)x, 0x4e));
    x = vmax(x, (vfloat)_mm256_permute_ps((__m256)x, 0xb1));
    return x[0];
#elif RS_W == 4 && defined(__SSE__)
    x = vmax(x, (vfloat)_mm_shuffle_ps((__m128)x, (__m128)x, 0x4e));
    x = vmax(x, (vfloat)_mm_shuffle_ps((__m128)x, (__m128)x, 0xb1));
    return x[0];
#else
    float m = x[0];
    for (int i = 1; i < RS_W; i++) m = x[i] > m ? x[i] : m;
    return m;
#endif
}
#endif

/* x if k == 0, y if k == 1, z otherwise: a per-lane axis permutation. */
static inline vfloat vperm3(vint k, vfloat x, vfloat y, vfloat z)
{
    return vsel(k == 0, x, vsel(k == 1, y, z));
}

#endif /* RS_SIMD_H */
