/* Every hit along each ray by stream filtering over the wide tree (rs_trace_all and what
 * builds on it, with the wide kernel: the default): the wide kernel's stream phase
 * (wide.c; Tsakok, HPG 2009) with nothing culled by a hit. A node's substream is read W
 * rays at a time, each group tested against every child box and its survivors compacted
 * into the children's substreams (wide_filter.h); a leaf's triangles are tested one at a
 * time against W rays of its substream, and every hit goes to its ray's sink
 * (all_sink.h). tfar never shrinks, so the order of the visits changes nothing and the
 * children are visited as they come.
 *
 * The records are those of the one-ray walks (all.c, all_wide.c), bit for bit: the box
 * tests only decide which triangles are tested (robust bounds never skip one that is hit),
 * the triangle tests are the same arithmetic on the same set-up (a ray's t, u, v do not
 * depend on its lane), and the sink keeps a function of the set of hits alone
 * (tests/test_all). Compiled once per width (rs_all_hits_stream_w4, _w8, _w16). */
#include <stdlib.h>

#include "all_sink.h"
#include "setup.h"
#include "wide_filter.h"
#include "wnode.h"

#define ALL_STREAM_SYM_(W) rs_all_hits_stream_w##W
#define ALL_STREAM_SYM(W) ALL_STREAM_SYM_(W)
#define ALL_WIDE_SYM_(W) rs_all_hits_wide_w##W
#define ALL_WIDE_SYM(W) ALL_WIDE_SYM_(W)

/* One logged hit: stream ray j's record (rs_trace_all_list's walk). */
typedef struct log_entry {
    int32_t ray;
    rs_hit h;
} log_entry;

/* A stream's hits in the order they are found. */
typedef struct hit_log {
    log_entry *e;
    size_t size, cap;
    int failed; /* an append found no memory (the log is then incomplete) */
} hit_log;

/* Where a stream's hits go: to the log (log != NULL), or ray j of the stream, ray b + j of
   the call, into its sink: its slots at hits + (b + j) * cap (none when hits is NULL),
   its count at counts[b + j]. */
typedef struct stream_sinks {
    rs_hit *hits;
    size_t cap;
    uint32_t *counts;
    size_t b;
    hit_log *log;
} stream_sinks;

/* Appends a hit to the log (sets failed when there is no room to be had). */
static void log_add(hit_log *g, int32_t j, rs_hit h)
{
    if (g->size == g->cap) {
        const size_t cap = g->cap ? 2 * g->cap : 4096;
        log_entry *e = g->failed || cap > SIZE_MAX / sizeof *e ? NULL : realloc(g->e, cap * sizeof *e);
        if (!e) { g->failed = 1; return; }
        g->e = e;
        g->cap = cap;
    }
    g->e[g->size++] = (log_entry){ j, h };
}

/* One hit (caller's t) of stream ray j into its sink. */
static inline void stream_sink_add(const stream_sinks *o, int32_t j, float t, float u, float v, uint32_t prim)
{
    if (o->log) { log_add(o->log, j, (rs_hit){ t, u, v, prim }); return; }
    const size_t i = o->b + (size_t)j;
    all_sink k = { o->hits ? o->hits + i * o->cap : NULL, o->hits ? o->cap : 0, o->counts[i] };
    sink_add(&k, t, u, v, prim);
    o->counts[i] = k.count;
}

/* The substream in[0..n), W rays at a time, against the leaf's triangles [first, first +
   count), one triangle against W rays per test; every hit into its ray's sink. */
static void all_leaf(const stream_ws *w, const rs_scene *s, uint32_t first, uint32_t count, const int32_t *in,
                     size_t n, int mt, int once, const stream_sinks *o)
{
    const vint iota = viota();
    for (size_t i = 0; i < n; i += RS_W) {
        const int m = n - i < (size_t)RS_W ? (int)(n - i) : RS_W;
        const vmask lanes = iota < m;
        const vint idx = vseli(lanes, vloadi(in + i), vspliti(in[i]));
        vray r;
        const vfloat tf = gather_leaf_rays(w, idx, mt, &r);
        const vfloat tscale = vgather(w->tscale, idx);
        for (uint32_t k = 0; k < count; k++) {
            float p[9];
            rs_tri_load(s, first, count, k, p);
            vfloat t = vsplat(0.0f), u = t, v = t;
            const vmask h = (once ? tri_watertight_once(&r, tf, p, &t, &u, &v)
                             : mt ? tri_moller_trumbore(&r, tf, p, &t, &u, &v)
                                  : tri_watertight(&r, tf, p, &t, &u, &v)) & lanes;
            for (unsigned bits = vmovemask(h); bits; bits &= bits - 1) {
                const int l = __builtin_ctz(bits);
                stream_sink_add(o, idx[l], VLANE(t, l) * VLANE(tscale, l), VLANE(u, l), VLANE(v, l),
                                s->tri_prim[first + k]);
            }
        }
    }
}

/* A pending visit: a subtree and its substream pool[off, off + len); release is the pool
   top while it is visited (everything above belongs to finished visits). */
typedef struct all_visit {
    wref ref;
    size_t off, len, release;
} all_visit;

/* Every hit of the stream of rays [b, b + n) into o; 0, or -1 if memory ran out (then
   nothing of this stream is final). */
static int all_stream(stream_ws *w, const rs_scene *s, const rs_wbvh *t, const rs_rays *rays, size_t b, size_t n,
                      int robust, int mt, int once, const stream_sinks *o)
{
    if (pool_reserve(w, 0, n)) return -1;
    const size_t nv = setup_stream(w, rays, b, n, w->pool, robust, mt);
    if (nv == 0) return 0;
    /* each level of the tree leaves at most W - 1 visits behind */
    all_visit stack[RS_BVH_MAX_DEPTH * (RS_W - 1) + 2];
    size_t sp = 0;
    stack[sp++] = (all_visit){ { 0, 0 }, 0, nv, nv };
    while (sp > 0) {
        const all_visit v = stack[--sp];
        if (sp > 0 && stack[sp - 1].ref.count == 0) prefetch_ref(s, t, stack[sp - 1].ref); /* the visit after this one */
        if (v.ref.count > 0) {
            all_leaf(w, s, v.ref.child, v.ref.count, w->pool + v.off, v.len, mt, once, o);
            continue;
        }
        const wnode *nd = wnode_at(t, v.ref.child);
        const int nc = children_used(nd);
        const size_t top = v.release, stride = v.len + RS_W;
        if (pool_reserve(w, top, (size_t)nc * stride)) return -1;
        size_t cnt[RS_W];
        filter_children(w, nd, nc, w->pool + v.off, v.len, w->pool + top, stride, cnt, robust, NULL);
        /* the children's substreams packed from top, then pushed (any order will do) */
        size_t pos = top;
        const size_t first = sp;
        for (int c = 0; c < nc; c++) {
            if (cnt[c] == 0) continue;
            if (pos != top + (size_t)c * stride)
                memmove(w->pool + pos, w->pool + top + (size_t)c * stride, cnt[c] * sizeof(int32_t));
            if (nd->count[c] > 0) rs_leaf_prefetch(s, nd->child[c], nd->count[c]); /* as the wide kernel does */
            stack[sp++] = (all_visit){ { nd->child[c], nd->count[c] }, pos, cnt[c], 0 };
            pos += cnt[c];
        }
        for (size_t q = first; q < sp; q++) stack[q].release = pos;
    }
    return 0;
}

void ALL_STREAM_SYM(RS_W)(const rs_scene *s, const rs_wbvh *tree, const rs_rays *rays, size_t begin, size_t end,
                          size_t max_hits, rs_hit *hits, uint32_t *counts, int robust, int mt, int once,
                          size_t stream_size)
{
    size_t ss = stream_size ? stream_size : RS_STREAM_SIZE_DEFAULT;
    if (ss > end - begin) ss = end - begin;
    stream_ws w;
    size_t b = begin;
    const int have = tree && ss > 0;
    if (have && ws_init(&w, ss) == 0) {
        while (b < end) {
            const size_t n = end - b < ss ? end - b : ss;
            const stream_sinks o = { hits, max_hits, counts, b, NULL };
            for (size_t i = b; i < b + n; i++) counts[i] = 0;
            if (all_stream(&w, s, tree, rays, b, n, robust, mt, once, &o) != 0) break;
            for (size_t i = b; i < b + n; i++) {
                all_sink k = { hits ? hits + i * max_hits : NULL, hits ? max_hits : 0, counts[i] };
                sink_finish(&k);
            }
            b += n;
        }
    }
    if (have) ws_free(&w);
    /* no tree (no triangle), or no memory for a stream: the one-ray walk, the same records */
    if (b < end) ALL_WIDE_SYM(RS_W)(s, tree, rays, b, end, max_hits, hits, counts, robust, mt, once);
}

/* qsort's form of hit_before (no two hits of a ray share t and prim). */
static int hit_order(const void *a, const void *b)
{
    const rs_hit *x = a, *y = b;
    return hit_before(x->t, x->prim, y) ? -1 : hit_before(y->t, y->prim, x) ? 1 : 0;
}

/* The log's hits ordered by ray (a counting sort: start[j] is where ray j's begin, the
   rays' counts[j] their numbers), each ray's nearest max_hits by t, ties by prim (the
   order of rs_trace_all's sink) appended to out; 0, or -1 when out cannot grow. When
   every hit is kept the counting sort writes into out itself; else through sorted (room
   for the log's hits; NULL when max_hits is SIZE_MAX, which cuts no ray). */
static int log_pack(const hit_log *g, size_t n, size_t max_hits, uint32_t *counts, size_t *start, rs_hit *sorted,
                    rs_hit_buf *out)
{
    for (size_t j = 0; j < n; j++) counts[j] = 0;
    for (size_t k = 0; k < g->size; k++) counts[g->e[k].ray]++;
    size_t at = 0, keep = 0;
    int cut = 0; /* some ray keeps fewer than its hits */
    for (size_t j = 0; j < n; j++) {
        start[j] = at;
        at += counts[j];
        keep += counts[j] < max_hits ? counts[j] : max_hits;
        cut |= counts[j] > max_hits;
    }
    if (!rs_hit_buf_reserve(out, keep)) return -1;
    /* by ray: straight into out when every hit is kept (ray j's hits then lie where its
       records go), else into sorted, each ray's nearest taken from there */
    rs_hit *const dst = cut ? sorted : out->h + out->size;
    for (size_t k = 0; k < g->size; k++) dst[start[g->e[k].ray]++] = g->e[k].h;
    for (size_t j = 0, b = 0; j < n; b += counts[j], j++) {
        rs_hit *h = dst + b;
        const size_t c = counts[j], k = c < max_hits ? c : max_hits;
        if (c > 32) { /* many hits: sorted whole (the sink's insertion would be quadratic) */
            qsort(h, c, sizeof *h, hit_order);
            if (cut) memcpy(out->h + out->size, h, k * sizeof *h);
        } else if (!cut) { /* few, all kept: in place (the sink's order, by t, ties by prim:
                              a total order on a ray's hits, so any sort gives the same) */
            for (size_t x = 1; x < c; x++) {
                const rs_hit y = h[x];
                size_t q = x;
                for (; q > 0 && hit_before(y.t, y.prim, &h[q - 1]); q--) h[q] = h[q - 1];
                h[q] = y;
            }
        } else { /* few (most rays): the sink rs_trace_all keeps them with, writing in place */
            all_sink ks = { out->h + out->size, k, 0 };
            for (size_t x = 0; x < c; x++) sink_add(&ks, h[x].t, h[x].u, h[x].v, h[x].prim);
        }
        out->size += k;
    }
    return 0;
}

#define ALL_LIST_SYM_(W) rs_all_list_stream_w##W
#define ALL_LIST_SYM(W) ALL_LIST_SYM_(W)

int ALL_LIST_SYM(RS_W)(const rs_scene *s, const rs_wbvh *tree, const rs_rays *rays, size_t begin, size_t end,
                       size_t max_hits, uint32_t *counts, int robust, int mt, int once, size_t stream_size,
                       rs_hit_buf *out)
{
    size_t ss = stream_size ? stream_size : RS_STREAM_SIZE_DEFAULT;
    if (ss > end - begin) ss = end - begin;
    if (!tree || ss == 0) {
        for (size_t i = begin; i < end; i++) counts[i] = 0;
        return 0;
    }
    stream_ws w;
    hit_log g = { NULL, 0, 0, 0 };
    rs_hit *sorted = NULL;
    size_t *start = malloc(ss * sizeof *start);
    int rc = start && ws_init(&w, ss) == 0 ? 0 : -1;
    for (size_t b = begin; rc == 0 && b < end;) {
        const size_t n = end - b < ss ? end - b : ss;
        const stream_sinks o = { NULL, 0, NULL, 0, &g };
        g.size = 0;
        rc = all_stream(&w, s, tree, rays, b, n, robust, mt, once, &o);
        if (rc == 0 && g.failed) rc = -1;
        /* the copy the counting sort goes through when a ray keeps fewer than its hits
           (max_hits SIZE_MAX: never) */
        if (rc == 0 && g.size > 0 && max_hits < SIZE_MAX) {
            rs_hit *t = realloc(sorted, g.size * sizeof *t);
            if (!t) rc = -1;
            else sorted = t;
        }
        if (rc == 0) rc = log_pack(&g, n, max_hits, counts + b, start, sorted, out);
        b += n;
    }
    if (start) ws_free(&w);
    free(start);
    free(sorted);
    free(g.e);
    return rc;
}
