/* Where one ray's hits go in the all-hits walks (all.c over the binary tree, all_wide.c
 * over the wide tree): every hit counted, the nearest cap kept in order of t, ties by
 * prim, so the kept list is a function of the set of hits alone, whatever order a walk
 * finds them in. */
#ifndef RS_TRACE_ALL_SINK_H
#define RS_TRACE_ALL_SINK_H

#include "kernels.h"

typedef struct all_sink {
    rs_hit *hits; /* cap records */
    size_t cap;
    uint32_t count; /* every hit (saturating) */
} all_sink;

static inline int hit_before(float t, uint32_t prim, const rs_hit *h)
{
    return t < h->t || (t == h->t && prim < h->prim);
}

/* Counts the hit and keeps it if it is among the cap nearest so far (insertion). */
static inline void sink_add(all_sink *k, float t, float u, float v, uint32_t prim)
{
    const size_t held = k->count < k->cap ? k->count : k->cap;
    if (k->count < UINT32_MAX) k->count++;
    if (k->cap == 0) return;
    size_t j = held;
    if (held == k->cap) { /* full: the new hit replaces the farthest, if nearer */
        if (!hit_before(t, prim, &k->hits[held - 1])) return;
        j = held - 1;
    }
    while (j > 0 && hit_before(t, prim, &k->hits[j - 1])) {
        k->hits[j] = k->hits[j - 1];
        j--;
    }
    k->hits[j] = (rs_hit){ t, u, v, prim };
}

/* The rest of the ray's slots get the miss record. */
static inline void sink_finish(all_sink *k)
{
    for (size_t j = k->count; j < k->cap; j++) rs_hit_miss(&k->hits[j]);
}

#endif /* RS_TRACE_ALL_SINK_H */
