/* W hit records at once, from the lanes of a kernel's best hits (packet_hits.h,
 * write_hits.h). */
#ifndef RS_TRACE_HIT_RECORDS_H
#define RS_TRACE_HIT_RECORDS_H

#include "kernels.h"
#include "simd_transpose.h"

/* 1 when rs_hit is the four 32-bit fields {t, u, v, prim} that hit_records_store writes. */
#define RS_HIT_QUADS (sizeof(rs_hit) == 16)

/* Writes out[0..W): lane l's hit (t already in the caller's parametrisation), or, where
   prim is RS_INVALID, the miss record rs_hit_miss writes. Only where RS_HIT_QUADS. */
static inline void hit_records_store(rs_hit *out, vfloat t, vfloat u, vfloat v, vint prim)
{
    const vmask hit = prim != (int32_t)RS_INVALID;
    const vfloat g[4] = { vsel(hit, t, vsplat(__builtin_inff())), vsel(hit, u, vsplat(0.0f)), vsel(hit, v, vsplat(0.0f)),
                          vasfloat(prim) };
    store_quads((float *)out, g);
}

#endif /* RS_TRACE_HIT_RECORDS_H */
