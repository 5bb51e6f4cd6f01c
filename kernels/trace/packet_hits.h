/* Hit write-back of the packet kernels (packet.c, wide_packet.c): a packet's best hits as
 * the caller's hit records. */
#ifndef RS_TRACE_PACKET_HITS_H
#define RS_TRACE_PACKET_HITS_H

#include "leaf.h"
#include "hit_records.h"

/* Writes lanes 0..m-1 of a packet's best hits (scaled t back to the caller's) to
   hits[b..b+m). */
static inline void packet_write_hits(const leaf_best *best, const vray *r, size_t b, int m, rs_hit *hits)
{
    if (m == RS_W && RS_HIT_QUADS) { /* the W records at once */
        hit_records_store(hits + b, best->t * r->tscale, best->u, best->v, best->prim);
        return;
    }
    for (int i = 0; i < m; i++) {
        rs_hit *h = &hits[b + (size_t)i];
        if (VLANE(best->prim, i) == (int32_t)RS_INVALID) {
            rs_hit_miss(h);
        } else {
            h->t = VLANE(best->t, i) * VLANE(r->tscale, i);
            h->u = VLANE(best->u, i);
            h->v = VLANE(best->v, i);
            h->prim = (uint32_t)VLANE(best->prim, i);
        }
    }
}

#endif /* RS_TRACE_PACKET_HITS_H */
