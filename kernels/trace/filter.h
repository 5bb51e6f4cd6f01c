/* The stream filter primitive (Wald et al. 2007; Gribble & Ramani 2008): test W elements
 * of an input stream at a time, build the mask, and compact the passing elements into the
 * output stream, preserving their order. Streams hold ray indices of any length; the
 * last group is padded with inactive lanes (index 0, never kept).
 *
 * Buffers: in and out need RS_W elements of slack past their ends (a group is loaded
 * whole, and the compaction stores whole groups: vcompress_full, or the portable path).
 * out may equal in.
 */
#ifndef RS_FILTER_H
#define RS_FILTER_H

#include <stddef.h>
#include "simd.h"

#if RS_W > 1
/* The per-group test: mask of lanes to keep, given the group's indices and valid lanes. */
typedef vmask (*filter_test_fn)(void *ctx, vint idx, vmask lanes);

static inline __attribute__((always_inline)) size_t stream_filter(const int32_t *in, size_t n,
                                                                  int32_t *out,
                                                                  filter_test_fn test, void *ctx,
                                                                  int hardware)
{
    size_t k = 0;
    const vint iota = viota();
    for (size_t i = 0; i < n; i += RS_W) {
        int m = n - i < (size_t)RS_W ? (int)(n - i) : RS_W;
        vmask lanes = iota < m;
        vint idx = vseli(lanes, vloadi(in + i), vspliti(0));
        unsigned bits = vmovemask(test(ctx, idx, lanes) & lanes);
        k += hardware ? vcompress_full(out + k, idx, bits) : vcompress_portable(out + k, idx, bits);
    }
    return k;
}
#endif

#endif /* RS_FILTER_H */
