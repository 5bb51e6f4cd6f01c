/* SIMD ray stream traversal (Wald, Gribble, Boulos & Kensler, "SIMD Ray Stream Tracing",
 * 2007; Gribble & Ramani, "Coherent Ray Tracing via Stream Filtering", 2008), compiled
 * once per width W (4, 8, 16) and once more with the counters (stats.h).
 *
 * A stream of up to cfg->stream_size rays is set up once into structure-of-arrays storage
 * (ray.h). Substreams are arrays of ray indices. The whole stream enters at the root; at
 * an inner node the node's substream is filtered against the near child's box (W rays at
 * a time, survivors compacted in order, filter.h) and the child is visited; then the same
 * substream is filtered against the far child, with the distances the near child found,
 * so rays whose hit is now closer than the far box are dropped. Near is decided by the
 * substream's dominant direction along the split axis (counted while filtering). At a
 * leaf the substream's rays are tested W at a time against each of its triangles.
 *
 * Memory: one workspace per call (per thread): the rays (a 32-byte record per ray with
 * everything a box test gathers, so a lane's gathers hit one cache line: +20 % at W = 8
 * against pure structure of arrays, measured on conference diffuse rays), and a pool in which each
 * level of the depth-first walk keeps one substream; it is allocated once with room for
 * 4 streams and grows geometrically if a deep walk ever needs more (never per node).
 */
#include <stdlib.h>
#include <string.h>

#include "box_test.h"
#include "filter.h"
#include "scene.h"
#include "stats.h"
#include "leaf.h"

/* Ray storage of one stream (scaled parametrisation, see ray.h): what the box tests and
 * the leaves always need as one record per ray, the rest as structure of arrays. */
typedef struct stream_ws {
    float *dx, *dy, *dz, *oix, *oiy, *oiz;
    float *sx, *sy, *sz, *tscale, *ht, *hu, *hv;
    int32_t *kpack, *prim; /* kpack: kx | ky << 2 | kz << 4 (one gather instead of three) */
    float *rec;    /* per ray, one 32-byte record: ox oy oz tnear ix iy iz tfar (what every
                      box test gathers, in one cache line per ray) */
    float *block;  /* one allocation behind every array above */
    int32_t *pool; /* substreams */
    size_t pool_cap, cap;
} stream_ws;

static int ws_init(stream_ws *w, size_t cap)
{
    const size_t stride = cap + RS_W;
    w->cap = cap;
    w->block = malloc(23 * stride * sizeof(float));
    w->pool_cap = 4 * stride;
    w->pool = malloc(w->pool_cap * sizeof(int32_t));
    if (!w->block || !w->pool) return -1;
    float **f[13] = { &w->dx, &w->dy, &w->dz, &w->oix, &w->oiy, &w->oiz, &w->sx, &w->sy, &w->sz,
                      &w->tscale, &w->ht, &w->hu, &w->hv };
    for (int k = 0; k < 13; k++) *f[k] = w->block + (size_t)k * stride;
    int32_t **g[2] = { &w->kpack, &w->prim };
    for (int k = 0; k < 2; k++) *g[k] = (int32_t *)(w->block + (size_t)(13 + k) * stride);
    w->rec = w->block + 15 * stride; /* 8 floats per ray */
    return 0;
}

static void ws_free(stream_ws *w)
{
    free(w->block);
    free(w->pool);
}

/* Makes room for need more pool entries (plus slack) above top. */
static int pool_reserve(stream_ws *w, size_t top, size_t need)
{
    if (top + need + RS_W <= w->pool_cap) return 0;
    size_t c = w->pool_cap;
    while (top + need + RS_W > c) c *= 2;
    int32_t *p = realloc(w->pool, c * sizeof(int32_t));
    if (!p) return -1;
    w->pool = p;
    w->pool_cap = c;
    return 0;
}

/* Sets up rays [b, b+n) into the workspace; returns the number of valid rays, whose
   indices are written to idx (in order). */
static size_t setup_stream(stream_ws *w, const rs_rays *rays, size_t b, size_t n, int32_t *idx)
{
    size_t k = 0;
    const float *const src[8] = { rays->org_x, rays->org_y, rays->org_z, rays->dir_x, rays->dir_y, rays->dir_z, rays->tnear, rays->tfar };
    for (size_t i = 0; i < n; i += RS_W) {
        int m = n - i < (size_t)RS_W ? (int)(n - i) : RS_W;
        vray r;
        vmask ok = ray_load_group(src, b + i, m, &r);
        vstore(w->dx + i, r.dx); vstore(w->dy + i, r.dy); vstore(w->dz + i, r.dz);
        vstore(w->oix + i, r.oix); vstore(w->oiy + i, r.oiy); vstore(w->oiz + i, r.oiz);
        vstore(w->sx + i, r.sx); vstore(w->sy + i, r.sy); vstore(w->sz + i, r.sz);
        vstorei(w->kpack + i, r.kx | (r.ky << 2) | (r.kz << 4));
        vstore(w->tscale + i, r.tscale);
        for (int l = 0; l < RS_W; l++) {
            float *q = w->rec + 8 * (i + (size_t)l);
            q[0] = r.ox[l]; q[1] = r.oy[l]; q[2] = r.oz[l]; q[3] = r.tnear[l];
            q[4] = r.ix[l]; q[5] = r.iy[l]; q[6] = r.iz[l]; q[7] = r.tfar[l];
        }
        vstorei(w->prim + i, vspliti((int32_t)RS_INVALID));
        k += vcompress(idx + k, viota() + (int32_t)i, vmovemask(ok));
    }
    return k;
}

/* Gathers what the box test needs for the rays idx. */
static inline void gather_box(const stream_ws *w, vint idx, int robust, vray *r)
{
    vint i8 = idx << 3;
    r->ix = vgather(w->rec + 4, i8); r->iy = vgather(w->rec + 5, i8); r->iz = vgather(w->rec + 6, i8);
    r->tnear = vgather(w->rec + 3, i8);
    if (robust) {
        r->ox = vgather(w->rec, i8); r->oy = vgather(w->rec + 1, i8); r->oz = vgather(w->rec + 2, i8);
    } else {
        r->oix = vgather(w->oix, idx); r->oiy = vgather(w->oiy, idx); r->oiz = vgather(w->oiz, idx);
    }
}

typedef struct box_ctx {
    const stream_ws *w;
    const rs_node *node;
    int axis;              /* the node's split axis, or -1 for a leaf */
    size_t neg;            /* survivors whose direction is negative along it */
    rs_stats *st;
} box_ctx;

static inline __attribute__((always_inline)) vmask box_group(box_ctx *c, vint idx, vmask lanes,
                                                              int robust)
{
    vray r;
    memset(&r, 0, sizeof r);
    gather_box(c->w, idx, robust, &r);
    vfloat te;
    vmask hit = box_test(&r, vgather(c->w->rec + 7, idx << 3), c->node->bmin, c->node->bmax, robust, &te) & lanes;
    if (c->axis >= 0) { /* the sign of 1/d is the sign of d (-0 gives -inf): no extra gather */
        vfloat inv = c->axis == 0 ? r.ix : c->axis == 1 ? r.iy : r.iz;
        c->neg += (size_t)__builtin_popcount(vmovemask(hit & (inv < 0.0f)));
    }
    RS_COUNT(c->st, box_ops, 1);
    RS_COUNT(c->st, box_issued, RS_W);
    RS_COUNT(c->st, box_active, __builtin_popcount(vmovemask(lanes)));
    return hit;
}
static vmask box_group_robust(void *c, vint idx, vmask lanes) { return box_group(c, idx, lanes, 1); }
static vmask box_group_fast(void *c, vint idx, vmask lanes) { return box_group(c, idx, lanes, 0); }

/* Filters the substream in[0..n) against node's box into out; returns the survivors and
   counts (in *neg) those whose direction is negative along the node's split axis. */
static size_t filter_node(const stream_ws *w, const rs_node *node, const int32_t *in, size_t n,
                          int32_t *out, int robust, size_t *neg, rs_stats *st)
{
    box_ctx c = { w, node, node->count == 0 ? (int)node->axis : -1, 0, st };
    size_t k = robust ? stream_filter(in, n, out, box_group_robust, &c, 1)
                      : stream_filter(in, n, out, box_group_fast, &c, 1);
    *neg = c.neg;
    return k;
}

/* Tests the substream's rays, W at a time, against every triangle of a leaf. */
static void intersect_leaf(stream_ws *w, const rs_scene *s, const rs_node *leaf, const int32_t *in,
                           size_t n, int mt, int any, rs_stats *st)
{
    const vint iota = viota();
    (void)st;
    for (size_t i = 0; i < n; i += RS_W) {
        int m = n - i < (size_t)RS_W ? (int)(n - i) : RS_W;
        vmask lanes = iota < m;
        vint idx = vseli(lanes, vloadi(in + i), vspliti(0));
        vray r;
        memset(&r, 0, sizeof r); /* fields the chosen test does not read stay defined */
        vint i8 = idx << 3;
        r.ox = vgather(w->rec, i8); r.oy = vgather(w->rec + 1, i8); r.oz = vgather(w->rec + 2, i8);
        r.tnear = vgather(w->rec + 3, i8);
        if (mt) {
            r.dx = vgather(w->dx, idx); r.dy = vgather(w->dy, idx); r.dz = vgather(w->dz, idx);
        } else {
            r.sx = vgather(w->sx, idx); r.sy = vgather(w->sy, idx); r.sz = vgather(w->sz, idx);
            vint kp = vgatheri(w->kpack, idx);
            r.kx = kp & 3; r.ky = (kp >> 2) & 3; r.kz = (kp >> 4) & 3;
        }
        vfloat tf = vgather(w->rec + 7, i8);
        leaf_best best = { tf, vsplat(0.0f), vsplat(0.0f), vspliti((int32_t)RS_INVALID) };
        vmask hitany = leaf_intersect(s, leaf, &r, lanes, mt, any, m, st, &tf, &best);
        unsigned bits = vmovemask(hitany);
        while (bits) {
            int l = __builtin_ctz(bits);
            bits &= bits - 1;
            int32_t j = idx[l];
            w->rec[8 * (size_t)j + 7] = tf[l];
            w->ht[j] = best.t[l];
            w->hu[j] = best.u[l];
            w->hv[j] = best.v[l];
            w->prim[j] = best.prim[l];
        }
    }
}

/* One level of the depth-first walk: a node, its substream in the pool, and how far the
   visit has gone (0: near child next, 1: far child next, 2: done). */
typedef struct frame {
    uint32_t node, near_first;
    size_t off, len, neg;
    int stage;
} frame;

static int trace_stream(stream_ws *w, const rs_scene *s, const rs_rays *rays, size_t b, size_t n,
                        rs_hit *hits, const rs_trace_cfg *cfg, int any, rs_stats *st)
{
    const int robust = cfg->robust, mt = cfg->isect == RS_ISECT_MOLLER_TRUMBORE;
    size_t top = 0;
    if (pool_reserve(w, 0, 2 * n)) return -1;
    /* indices of the valid rays, then the root's substream after them */
    size_t nv = setup_stream(w, rays, b, n, w->pool);
    if (s->nodes && nv > 0) {
        frame stack[RS_BVH_MAX_DEPTH + 2];
        int sp = 0;
        size_t neg;
        size_t len = filter_node(w, &s->nodes[0], w->pool, nv, w->pool + nv, robust, &neg, st);
        top = nv;
        stack[sp++] = (frame){ 0, 0, top, len, neg, 0 };
        top += len;
        while (sp > 0) {
            frame *f = &stack[sp - 1];
            const rs_node *nd = &s->nodes[f->node];
            RS_COUNT(st, nodes_active, f->stage == 0 ? f->len : 0);
            if (nd->count > 0) {
                intersect_leaf(w, s, nd, w->pool + f->off, f->len, mt, any, st);
                top = f->off;
                sp--;
                continue;
            }
            if (f->stage == 2) {
                top = f->off;
                sp--;
                continue;
            }
            if (f->stage == 0) f->near_first = 2 * f->neg > f->len ? 1u : 0u; /* 1: right child first */
            uint32_t child = nd->index + (f->stage == 0 ? f->near_first : 1u - f->near_first);
            f->stage++;
            if (pool_reserve(w, top, f->len)) return -1;
            const int32_t *in = w->pool + f->off;
            size_t cl = filter_node(w, &s->nodes[child], in, f->len, w->pool + top, robust, &neg, st);
            if (cl == 0) continue;
            stack[sp++] = (frame){ child, 0, top, cl, neg, 0 };
            top += cl;
        }
    }
    for (size_t i = 0; i < n; i++) {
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
    return 0;
}

/* Runs the streams of [begin, end); on allocation failure falls back to the scalar
   reference kernel for the rest (same answers, no crash). */
static void run(const rs_scene *s, const rs_rays *rays, size_t begin, size_t end, rs_hit *hits,
                const rs_trace_cfg *cfg, int any, rs_stats *st)
{
    size_t ss = cfg->stream_size ? cfg->stream_size : 65536;
    if (ss > end - begin) ss = end - begin;
    stream_ws w;
    int ok = ss > 0 && ws_init(&w, ss) == 0;
    size_t b = begin;
    while (ok && b < end) {
        size_t n = end - b < ss ? end - b : ss;
        if (trace_stream(&w, s, rays, b, n, hits, cfg, any, st) != 0) break;
        RS_COUNT(st, rays, n);
        b += n;
    }
    if (ss > 0) ws_free(&w);
    if (b < end) {
        if (any) rs_scalar_any_w1(s, rays, b, end, hits, cfg, NULL);
        else rs_scalar_closest_w1(s, rays, b, end, hits, cfg, NULL);
    }
}

RS_DEFINE_ENTRY_POINTS(stream)
