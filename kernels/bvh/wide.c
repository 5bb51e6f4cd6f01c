/* Collapse of the binary BVH into wide nodes (see wide.h). */
#include "wide.h"
#include "../big_alloc.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static float half_area(const rs_node *n)
{
    float dx = n->bmax[0] - n->bmin[0], dy = n->bmax[1] - n->bmin[1], dz = n->bmax[2] - n->bmin[2];
    return dx * dy + dy * dz + dz * dx;
}

/* Writes slot k of the arity-n node at w: box and child reference. */
static void set_slot(uint32_t *w, unsigned n, unsigned k, const rs_node *b, uint32_t child, uint32_t count)
{
    float *f = (float *)w;
    for (int a = 0; a < 3; a++) {
        f[(RS_WN_LO_X + a) * n + k] = b->bmin[a];
        f[(RS_WN_HI_X + a) * n + k] = b->bmax[a];
    }
    w[RS_WN_CHILD * n + k] = child;
    w[RS_WN_COUNT * n + k] = count;
}

static void clear_node(uint32_t *w, unsigned n)
{
    float *f = (float *)w;
    for (unsigned k = 0; k < n; k++) {
        for (int a = 0; a < 3; a++) {
            f[(RS_WN_LO_X + a) * n + k] = INFINITY;
            f[(RS_WN_HI_X + a) * n + k] = -INFINITY;
        }
        w[RS_WN_CHILD * n + k] = 0;
        w[RS_WN_COUNT * n + k] = 0;
    }
}

/* Replaces slot j (an inner binary node) by the leaves of its subtree, in depth-first
   order (the first in slot j, the others appended from slot k, room for them assumed);
   returns the new slot count. */
static unsigned absorb(const rs_node *nodes, uint32_t *slot, unsigned j, unsigned k)
{
    uint32_t stack[RS_BVH_MAX_DEPTH + 2];
    int sp = 0, first = 1;
    stack[sp++] = slot[j];
    while (sp > 0) {
        const uint32_t x = stack[--sp];
        if (nodes[x].count == 0) {
            stack[sp++] = nodes[x].index + 1;
            stack[sp++] = nodes[x].index;
        } else if (first) {
            slot[j] = x;
            first = 0;
        } else {
            slot[k++] = x;
        }
    }
    return k;
}

int rs_wbvh_build(const rs_node *nodes, size_t node_count, unsigned n, const float *order, rs_wbvh *out)
{
    memset(out, 0, sizeof *out);
    if (n != 4 && n != 8 && n != 16) return -1;
    if (!nodes || node_count == 0) return 0;
    const size_t words = RS_WNODE_WORDS(n);
    /* every wide node but the root stands for a distinct binary inner node */
    size_t cap = node_count / 2 + 2;
    size_t bytes = cap * words * sizeof(uint32_t);
    /* 64-byte aligned (wide.h); a large tree on huge pages (big_alloc.h: 2 MiB aligned,
       unless that failed and malloc's block came instead) */
    uint32_t *w = bytes >= RS_BIG_ALLOC_FROM ? rs_big_alloc(bytes) : NULL;
    if (w && ((uintptr_t)w & 63u)) {
        free(w);
        w = NULL;
    }
    if (!w) w = aligned_alloc(64, (bytes + 63) / 64 * 64);
    /* pending (binary node, wide node) pairs; at most one per wide node */
    uint32_t *todo = malloc(2 * cap * sizeof(uint32_t));
    if (!w || !todo) { free(w); free(todo); return -1; }
    /* leaves under each binary node (children come after their parent) */
    uint32_t *nleaf = malloc(node_count * sizeof(uint32_t));
    if (!nleaf) { free(w); free(todo); return -1; }
    for (size_t i = node_count; i-- > 0;)
        nleaf[i] = nodes[i].count > 0 ? 1u : nleaf[nodes[i].index] + nleaf[nodes[i].index + 1];
    size_t used = 1, ntodo = 0;
    todo[ntodo++] = 0;
    todo[ntodo++] = 0;
    while (ntodo > 0) {
        uint32_t wi = todo[--ntodo], bi = todo[--ntodo];
        const rs_node *b = &nodes[bi];
        uint32_t slot[16];
        unsigned k = 0;
        if (b->count > 0) {
            slot[k++] = bi; /* a root that is a leaf */
        } else {
            slot[k++] = b->index;
            slot[k++] = b->index + 1;
        }
        while (k < n) {
            int best = -1;
            float best_area = -1.0f;
            for (unsigned j = 0; j < k; j++) {
                const rs_node *c = &nodes[slot[j]];
                if (c->count == 0 && half_area(c) > best_area) { best = (int)j; best_area = half_area(c); }
            }
            if (best < 0) break;
            if (nleaf[slot[best]] - 1 <= n - k) {
                k = absorb(nodes, slot, (unsigned)best, k);
                continue;
            }
            uint32_t c = nodes[slot[best]].index;
            slot[best] = c;
            slot[k++] = c + 1;
        }
        if (order) /* decreasing order[], stable (insertion sort of at most 16) */
            for (unsigned a = 1; a < k; a++) {
                const uint32_t x = slot[a];
                unsigned q = a;
                for (; q > 0 && order[slot[q - 1]] < order[x]; q--) slot[q] = slot[q - 1];
                slot[q] = x;
            }
        uint32_t *wn = w + (size_t)wi * words;
        clear_node(wn, n);
        uint32_t child[16];
        for (unsigned j = 0; j < k; j++) {
            const rs_node *c = &nodes[slot[j]];
            child[j] = c->count > 0 ? c->index : (uint32_t)used++;
            set_slot(wn, n, j, c, child[j], c->count > 0 ? c->count : 0);
        }
        /* the inner slots' subtrees laid out in slot order, depth first (the lowest slot's
           nodes next): the order the kernels visit them in when nothing else decides */
        for (unsigned j = k; j-- > 0;)
            if (nodes[slot[j]].count == 0) {
                todo[ntodo++] = slot[j];
                todo[ntodo++] = child[j];
            }
    }
    free(todo);
    free(nleaf);
    out->nodes = w;
    out->node_count = used;
    out->arity = n;
    return 0;
}

void rs_wbvh_free(rs_wbvh *w)
{
    free(w->nodes);
    memset(w, 0, sizeof *w);
}
