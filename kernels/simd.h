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

#define RS_CAT2_(a, b) a##_w##b
#define RS_CAT2(a, b) RS_CAT2_(a, b)
/* RS_FN(trace) is trace_w1, trace_w4, ... : every width's symbols coexist in one library. */
#define RS_FN(name) RS_CAT2(name, RS_W)

#if RS_W == 1
typedef float vfloat;
typedef int32_t vint;
typedef int vmask; /* 0 or 1 */
#define VLANE(v, i) (v)
static inline vfloat vsel(vmask m, vfloat a, vfloat b) { return m ? a : b; }
static inline vint vseli(vmask m, vint a, vint b) { return m ? a : b; }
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
typedef float vfloat __attribute__((vector_size(4 * RS_W)));
typedef int32_t vint __attribute__((vector_size(4 * RS_W)));
typedef vint vmask; /* lanes 0 or -1 */
#define VLANE(v, i) ((v)[i])
static inline vfloat vsel(vmask m, vfloat a, vfloat b)
{
    return (vfloat)((m & (vint)a) | (~m & (vint)b));
}
static inline vint vseli(vmask m, vint a, vint b) { return (m & a) | (~m & b); }
/* Bit i set where lane i of m is set. */
static inline unsigned vmovemask(vmask m)
{
    unsigned r = 0;
    for (int i = 0; i < RS_W; i++) r |= (unsigned)(m[i] < 0) << i;
    return r;
}
static inline int vany(vmask m) { return vmovemask(m) != 0; }
static inline int vall(vmask m) { return vmovemask(m) == (1u << RS_W) - 1u; }
static inline vfloat vsplat(float a)
{
    vfloat r;
    for (int i = 0; i < RS_W; i++) r[i] = a;
    return r;
}
static inline vint vspliti(int32_t a)
{
    vint r;
    for (int i = 0; i < RS_W; i++) r[i] = a;
    return r;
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

/* Complement of a mask, in either representation. */
#define vnot(m) ((m) == 0)

/* min/max that return b when a comparison involves NaN (x86 minps/maxps order). */
static inline vfloat vmin(vfloat a, vfloat b) { return vsel(a < b, a, b); }
static inline vfloat vmax(vfloat a, vfloat b) { return vsel(a > b, a, b); }

/* x if k == 0, y if k == 1, z otherwise: a per-lane axis permutation. */
static inline vfloat vperm3(vint k, vfloat x, vfloat y, vfloat z)
{
    return vsel(k == 0, x, vsel(k == 1, y, z));
}

#endif /* RS_SIMD_H */
