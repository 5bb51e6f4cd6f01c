/* Stream filtering over a wide tree, with single-ray traversal for small substreams;
 * compiled once per width W (4, 8, 16), where W is both the number of rays a stream filter
 * tests at once and the arity of the tree (bvh/wide.h), and once more with the counters.
 *
 * Stream phase (Tsakok, "Faster Incoherent Rays: Multi-BVH Ray Stream Tracing", HPG 2009):
 * a node's substream is read W rays at a time; each group's ray data is gathered once and
 * tested against every child box of the node, and the survivors of each child are
 * compacted into that child's substream. One gather serves up to W box tests, where the
 * binary stream kernel gathers once per child visit. Closest hit then visits leaf
 * children first (their hits shrink tfar before the inner children are filtered), then
 * the child with the most rays; any hit visits them in slot order, occlusion-first (Ize
 * & Hansen 2011, bvh/occlusion.h).
 *
 * Single-ray phase (Benthin, Wald, Woop, Ernst & Mark, "Combining Single and Packet-Ray
 * Tracing for Arbitrary Ray Distributions on the Intel MIC Architecture", TVCG 2012): a
 * substream with fewer than cfg->single_below rays is finished one ray at a time, from
 * the node where it stands: the ray meets all W children in one W-wide test, hit children
 * are visited nearest first with a per-ray stack, and a leaf's triangles are tested W at
 * a time against the one ray (one triangle per lane).
 *
 * Both phases use the same box formula (box_slabs) and the same triangle
 * arithmetic as every other kernel, so a ray's result for a given box or triangle never
 * depends on the phase or the lane it was computed in.
 */
#include "share.h"
#include "streams.h"
#include "wide_filter.h"
#include "wide_single.h"
#include "wnode.h"

/* Visit order of a node's children (smallest key first; measured in docs/performance.md).
   Closest hit: leaf children before inner ones, since their hits shorten tfar before the
   inner children are filtered; then the child with the most rays. (It once took the
   nearest mean entry distance of the child's rays: the filter then summed every
   survivor's entry, which cost more than the better order saved.) Children of as many
   rays go in slot order. The key is one integer, inner child << 63 | (2^32 - 1 - rays)
   << 5 | slot (a stream has fewer than 2^32 rays), so that its low 5 bits name the child
   and a sort moves integers, not visits. Any hit: slot order, which the collapse made
   occlusion-first (bvh/occlusion.h: the child most likely to finish its rays per unit of
   work first), for every ray of the stream alike; no key is needed. */
static inline uint64_t closest_key(int leaf, size_t rays, int slot)
{
    return (uint64_t)!leaf << 63 | (uint64_t)(UINT32_MAX - rays) << 5 | (uint64_t)slot;
}

/* A pending visit: a subtree and its substream pool[off, off+len); release is the pool
   top while it is being visited (everything above belongs to finished visits). */
typedef struct visit {
    wref ref;
    size_t off, len, release;
    size_t finished; /* w->finished when it was pushed */
} visit;

/* 1 when visit u, a leaf met by fewer than W rays that the stream phase tests (not the
   single-ray phase: single_below), joins a batch of np ray/triangle pairs without taking
   it past RS_PAIR_BATCH. */
static inline int joins_batch(const visit *u, size_t np, size_t single_below)
{
    return u->ref.count > 0 && u->len > 0 && u->len < RS_W && u->len >= single_below &&
           np + u->len * u->ref.count <= RS_PAIR_BATCH;
}

/* Drops the rays of in[0..n) that have finished (any hit: their bit in w->done), in place;
   returns how many remain. */
static size_t drop_finished(const stream_ws *w, int32_t *in, size_t n)
{
    const vint iota = viota();
    size_t k = 0;
    for (size_t i = 0; i < n; i += RS_W) {
        int m = n - i < (size_t)RS_W ? (int)(n - i) : RS_W;
        vmask lanes = iota < m;
        vint idx = vseli(lanes, vloadi(in + i), vspliti(in[i]));
        vint word = vgatheri((const int32_t *)w->done, idx >> 5); /* ray indices are >= 0 */
        vmask live = (((word >> (idx & 31)) & 1) == 0) & lanes;
        if (RS_HW_COMPRESS || i + RS_W <= n) {
            /* the hardware compress writes only the kept entries, at or before this group;
               the portable one stores all W lanes at in + k, k <= i, which stays inside
               in[0, n) unless this is a last, partial group */
            k += vcompress(in + k, idx, vmovemask(live));
        } else {
            /* through a buffer: past the last group the W lanes would overwrite the next
               substream of the pool (a variable-length copy for every group took 4 % of the
               forest's any-hit instructions) */
            int32_t kept[RS_W];
            unsigned c = vcompress(kept, idx, vmovemask(live));
            memcpy(in + k, kept, c * sizeof(int32_t));
            k += c;
        }
    }
    return k;
}

/* Finishes the pending visits stack[0..sp) one ray at a time (the single-ray phase, which
   needs no memory: the same records, by the tie rule), where the walk has no memory left. */
static void drain(stream_ws *w, const visit *stack, size_t sp, const rs_scene *s, const rs_trace_cfg *cfg, int any,
                  rs_stats *st)
{
    const int robust = cfg->robust, mt = cfg->isect == RS_ISECT_MOLLER_TRUMBORE;
    while (sp > 0) {
        const visit v = stack[--sp];
        for (size_t i = 0; i < v.len; i++) {
            const int32_t j = w->pool[v.off + i];
            if (any && (w->done[(uint32_t)j >> 5] >> ((uint32_t)j & 31u) & 1u)) continue;
            trace_one(w, s, cfg->wide, j, v.ref, robust, mt, any, st);
        }
    }
}

static int give(stream_ws *w, visit *stack, size_t sp, size_t b, size_t n, const rs_scene *s,
                const rs_trace_cfg *cfg, int any, rs_hit *hits);

/* Walks the pending visits stack[0..sp) of the stream [b, b+n) held by w to the end; the
   stack has room for a walk from the root. Where gifts can be made (w->gifts_out: the
   call's share), gives part of them to a thread that waits (give). */
static void walk(stream_ws *w, visit *stack, size_t sp, size_t b, size_t n, const rs_scene *s,
                 const rs_trace_cfg *cfg, int any, rs_hit *hits, rs_stats *st)
{
    const int robust = cfg->robust, mt = cfg->isect == RS_ISECT_MOLLER_TRUMBORE;
    const rs_wbvh *t = cfg->wide;
    const size_t single_below = cfg->single_below;
    int offer = w->gifts_out != NULL; /* where the call shares (api.c) */
    while (sp > 0) {
        if (offer && rs_share_wanted(cfg->share)) offer = give(w, stack, sp, b, n, s, cfg, any, hits);
        visit v = stack[--sp];
        if (v.len == 0) continue; /* every ray of it given away */
        if (sp > 0) prefetch_ref(s, t, stack[sp - 1].ref); /* the visit after this one */
        size_t top = v.release;
        /* any-hit: rays that finished since the visit was pushed leave it first */
        if (any && w->finished != v.finished) {
            v.len = drop_finished(w, w->pool + v.off, v.len);
            if (v.len == 0) continue;
        }
        const int32_t *in = w->pool + v.off;
        if (v.len < single_below) {
            for (size_t i = 0; i < v.len; i++) trace_one(w, s, t, in[i], v.ref, robust, mt, any, st);
            continue;
        }
        RS_COUNT(st, nodes_active, v.len);
        if (v.ref.count > 0) {
            /* small leaf visits that come next (a node's leaf children are pushed
               last, so they are popped one after the other) are tested together as
               ray/triangle pairs, filling operations that one leaf alone leaves
               nearly empty: the same tests in the same order (intersect_pairs); any
               hit: rays that an earlier visit of the batch finished are not dropped
               first, and their pairs cannot hit (tfar is -inf) */
            const size_t np0 = v.len * v.ref.count;
            if (!mt && joins_batch(&v, 0, 0) && sp > 0 && joins_batch(&stack[sp - 1], np0, single_below)) {
                int32_t pe[RS_PAIR_BATCH + RS_W], pt[RS_PAIR_BATCH + RS_W], pl[RS_PAIR_BATCH + RS_W];
                size_t np = append_pairs(pe, pt, pl, 0, in, v.len, v.ref.child, v.ref.count);
                while (sp > 0 && joins_batch(&stack[sp - 1], np, single_below)) {
                    const visit u = stack[--sp];
                    RS_COUNT(st, nodes_active, u.len);
                    np = append_pairs(pe, pt, pl, np, w->pool + u.off, u.len, u.ref.child, u.ref.count);
                }
                if (sp > 0) prefetch_ref(s, t, stack[sp - 1].ref);
                intersect_pairs(w, s, pe, pt, pl, np, any, st);
                continue;
            }
            intersect_leaf(w, s, v.ref.child, v.ref.count, in, v.len, mt, any, st);
            continue;
        }
        const wnode *nd = wnode_at(t, v.ref.child);
        const int nc = children_used(nd);
        const size_t stride = v.len + RS_W;
        if (pool_reserve(w, top, (size_t)nc * stride)) {
            stack[sp++] = v; /* no memory for its children: this visit and every other one left */
            drain(w, stack, sp, s, cfg, any, st);
            return;
        }
        in = w->pool + v.off; /* the pool may have moved */
        int32_t *out = w->pool + top;
        size_t cnt[RS_W];
        filter_children(w, nd, nc, in, v.len, out, stride, cnt, robust, st);
        /* the child substreams stay where the filter wrote them (child c at out +
           c * stride) when the pool as it is holds them and a next level of W such
           regions (a child's stride is at most this one), so that leaving them
           unpacked never grows the pool by itself; otherwise they are packed
           contiguously (memmove). Then they are pushed in decreasing key order (the
           smallest key is visited first). */
        const int pack = top + (size_t)(nc + RS_W) * stride > w->pool_cap;
        size_t pos = top, k = 0;
        visit kids[RS_W]; /* by slot */
        uint64_t key[RS_W]; /* closest hit: the children's keys, decreasing; any hit: their slots, increasing */
        for (int c = 0; c < nc; c++) {
            if (cnt[c] == 0) continue;
            if (!pack)
                pos = top + (size_t)c * stride;
            else if (pos != top + (size_t)c * stride)
                memmove(w->pool + pos, w->pool + top + (size_t)c * stride, cnt[c] * sizeof(int32_t));
            kids[c] = (visit){ { nd->child[c], nd->count[c] }, pos, cnt[c], 0, w->finished };
            if (any) {
                key[k++] = (uint64_t)c;
            } else {
                const uint64_t kc = closest_key(nd->count[c] > 0, cnt[c], c);
                size_t q = k++;
                while (q > 0 && kc > key[q - 1]) { key[q] = key[q - 1]; q--; }
                key[q] = kc;
            }
            pos += cnt[c];
        }
        if (!pack) pos = top + (size_t)nc * stride;
        /* pushed largest key first (any hit: the highest slot), so the smallest is on
           top; every leaf child's triangles asked for now (its visit is near: leaf
           children come first in the closest-hit order and are batched; the
           leaf-stage gathers waited on memory otherwise: the dragon's bounce rays
           1.19x at W = 16, docs/performance.md, session 17) */
        for (size_t q = 0; q < k; q++) {
            visit *u = &kids[key[any ? k - 1 - q : q] & 31];
            u->release = pos;
            if (u->ref.count > 0) rs_leaf_prefetch(s, u->ref.child, u->ref.count);
            stack[sp++] = *u;
        }
        /* and the inner node visited right now, which nobody has asked for yet */
        if (k > 0 && stack[sp - 1].ref.count == 0) prefetch_ref(s, t, stack[sp - 1].ref);
    }
}

/* each level of the tree leaves at most W - 1 visits behind */
#define STACK_CAP (RS_BVH_MAX_DEPTH * (RS_W - 1) + 2)

/* Visits given to another thread: a view of the giver's workspace (the rays' records stay
   there, and the giver writes their hits back once every gift of its stream is done) with
   the gift's own substreams, and its pending visits. */
typedef struct wide_gift {
    rs_gift base; /* first: rs_share_help calls base.run */
    stream_ws w;  /* the giver's, but for the pool */
    visit *stack;
    size_t sp, b, n;
    const rs_scene *s;
    const rs_trace_cfg *cfg;
    rs_hit *hits;
    int any;
} wide_gift;

static void run_gift(rs_gift *gift, rs_stats *st)
{
    wide_gift *g = (wide_gift *)gift;
    walk(&g->w, g->stack, g->sp, g->b, g->n, g->s, g->cfg, g->any, g->hits, st);
    atomic_int *done = g->w.gifts_out;
    rs_share_put_pool(g->cfg->share, g->w.pool, g->w.pool_cap);
    free(g->stack);
    free(g);
    atomic_fetch_sub_explicit(done, 1, memory_order_release); /* last: the giver may now go on */
}

/* The first of in[0..len) (ascending) that is >= x, or len. */
static size_t lower_bound(const int32_t *in, size_t len, int32_t x)
{
    size_t lo = 0, hi = len;
    while (lo < hi) {
        const size_t mid = lo + (hi - lo) / 2;
        if (in[mid] < x) lo = mid + 1;
        else hi = mid;
    }
    return lo;
}

/* The gift of the rays of index >= mid of the pending visits stack[0..sp), where mid
   splits the visits' ray entries about in half (their indices in 256 bins) and is a
   multiple of 32, so that giver and gift never write one word of the any-hit bitmap
   (w->done); each visit keeps its substream's part below mid (substreams are ascending)
   and the gift takes the rest, in the same stack order, so that no ray is walked by two
   threads and every ray meets its visits in the order it would have met them without the
   gift (its any-hit record, the first hit in that order, is the same). NULL without
   memory. */
static rs_gift *make_gift(stream_ws *w, visit *stack, size_t sp, size_t b, size_t n, const rs_scene *s,
                          const rs_trace_cfg *cfg, int any, rs_hit *hits)
{
    enum { BINS = 256 };
    size_t bin[BINS] = { 0 }, total = 0;
    for (size_t i = 0; i < sp; i++) {
        const int32_t *in = w->pool + stack[i].off;
        for (size_t k = 0; k < stack[i].len; k++) bin[(size_t)in[k] * BINS / n]++;
        total += stack[i].len;
    }
    size_t c = BINS, above = 0; /* entries in bins >= c: indices >= ceil(c n / BINS) */
    while (c > 1 && above < total / 2) above += bin[--c];
    const int32_t mid = (int32_t)(((c * n + BINS - 1) / BINS + 31) / 32 * 32);
    size_t entries = 0;
    for (size_t i = 0; i < sp; i++)
        entries += stack[i].len - lower_bound(w->pool + stack[i].off, stack[i].len, mid);
    if (entries == 0) return NULL;
    wide_gift *g = malloc(sizeof *g);
    if (!g) return NULL;
    g->w = *w;
    g->w.pool = rs_share_take_pool(cfg->share, &g->w.pool_cap, 0);
    if (!g->w.pool) { /* none kept: room for the given part and a few levels below it */
        g->w.pool_cap = 4 * (entries + RS_W);
        g->w.pool = malloc(g->w.pool_cap * sizeof(int32_t));
    }
    g->stack = malloc(STACK_CAP * sizeof *g->stack);
    if (!g->stack || !g->w.pool || pool_reserve(&g->w, 0, entries)) {
        rs_share_put_pool(cfg->share, g->w.pool, g->w.pool_cap);
        free(g->stack);
        free(g);
        return NULL;
    }
    size_t top = 0;
    g->sp = 0;
    for (size_t i = 0; i < sp; i++) {
        visit *v = &stack[i];
        const int32_t *in = w->pool + v->off;
        const size_t lb = lower_bound(in, v->len, mid), len = v->len - lb;
        if (len == 0) continue;
        memcpy(g->w.pool + top, in + lb, len * sizeof(int32_t));
        /* released at its own end: the visits above it in the stack lie above it in the pool */
        g->stack[g->sp++] = (visit){ v->ref, top, len, top + len, 0 };
        top += len;
        v->len = lb;
    }
    g->b = b;
    g->n = n;
    g->s = s;
    g->cfg = cfg;
    g->hits = hits;
    g->any = any;
    g->base.run = run_gift;
    atomic_fetch_add_explicit(w->gifts_out, 1, memory_order_relaxed); /* before the post */
    return &g->base;
}

/* Below this many pending ray visits a walk stops offering work: a gift's set-up (passes
   over the visits, a copy of the given part) is not worth it. */
#define GIFT_MIN_VISITS 256

/* Offers part of the pending visits to a waiting thread (share.h); returns 0 when the walk
   should stop offering (too little left, or no memory), else 1. */
static int give(stream_ws *w, visit *stack, size_t sp, size_t b, size_t n, const rs_scene *s,
                const rs_trace_cfg *cfg, int any, rs_hit *hits)
{
    size_t total = 0;
    for (size_t i = 0; i < sp; i++) total += stack[i].len;
    if (total < GIFT_MIN_VISITS) return 0;
    if (!rs_share_begin(cfg->share)) return 1;
    rs_gift *g = make_gift(w, stack, sp, b, n, s, cfg, any, hits);
    rs_share_post(cfg->share, g);
    return g != NULL;
}

static int trace_stream(stream_ws *w, const rs_scene *s, const rs_rays *rays, size_t b, size_t n,
                        rs_hit *hits, const rs_trace_cfg *cfg, int any, rs_stats *st)
{
    if (pool_reserve(w, 0, n)) return -1;
    size_t nv = setup_stream(w, rays, b, n, w->pool, cfg->robust, cfg->isect == RS_ISECT_MOLLER_TRUMBORE);
    if (cfg->wide && nv > 0) {
        visit *stack = malloc(STACK_CAP * sizeof *stack);
        if (!stack) return -1;
        atomic_int pending;
        atomic_init(&pending, 0);
        w->gifts_out = cfg->share ? &pending : NULL;
        w->finished = 0;
        stack[0] = (visit){ { 0, 0 }, 0, nv, nv, 0 };
        walk(w, stack, 1, b, n, s, cfg, any, hits, st);
        free(stack);
        if (w->gifts_out) rs_share_wait(cfg->share, &pending, st); /* the given rays' records */
        w->gifts_out = NULL;
    }
    stream_write_hits(w, b, n, hits);
    return 0;
}

RS_DEFINE_STREAM_KERNEL(wide)
