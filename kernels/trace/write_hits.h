/* Hit write-back of the stream kernels: the workspace's best hits of a stream as the
 * caller's hit records (t back in the caller's parametrisation, misses as rs_hit_miss). */
#ifndef RS_TRACE_WRITE_HITS_H
#define RS_TRACE_WRITE_HITS_H

#include "hit_records.h"
#include "workspace.h"

/* Writes the hits of rays [b, b+n) from the workspace. */
static void stream_write_hits(const stream_ws *w, size_t b, size_t n, rs_hit *hits)
{
    size_t i0 = 0;
    if (RS_HIT_QUADS) /* W records at a time */
        for (; i0 + RS_W <= n; i0 += RS_W)
            hit_records_store(hits + b + i0, vload(w->ht + i0) * vload(w->tscale + i0), vload(w->hu + i0),
                              vload(w->hv + i0), vloadi(w->prim + i0));
    for (size_t i = i0; i < n; i++) {
        rs_hit *h = &hits[b + i];
        if (w->prim[i] == (int32_t)RS_INVALID) {
            rs_hit_miss(h);
        } else {
            h->t = w->ht[i] * w->tscale[i];
            h->u = w->hu[i];
            h->v = w->hv[i];
            h->prim = (uint32_t)w->prim[i];
        }
    }
}

#endif /* RS_TRACE_WRITE_HITS_H */
