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
 * Each level of the depth-first walk keeps one substream in the workspace's pool
 * (workspace.h).
 */
#include "box_test.h"
#include "filter.h"
#include "streams.h"

/* Loads what the box test needs for the rays idx (their whole records); returns their tfar. */
static inline vfloat gather_box(const stream_ws *w, vint idx, int robust, vray *r)
{
    vfloat rf[REC_FLOATS];
    load_records(w, rec_offsets(idx), rf);
    r->ix = rf[REC_IX]; r->iy = rf[REC_IY]; r->iz = rf[REC_IZ];
    r->tnear = rf[REC_TNEAR];
    if (robust) {
        r->ox = rf[REC_OX]; r->oy = rf[REC_OY]; r->oz = rf[REC_OZ];
    } else {
        r->oix = vgather(w->oix, idx); r->oiy = vgather(w->oiy, idx); r->oiz = vgather(w->oiz, idx);
    }
    return rf[REC_TFAR];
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
    const vfloat tfar = gather_box(c->w, idx, robust, &r);
    vfloat te;
    vmask hit = box_test(&r, tfar, c->node->bmin, c->node->bmax, (box_mode){ robust, 0 }, &te) & lanes;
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
    size_t nv = setup_stream(w, rays, b, n, w->pool, robust, mt);
    if (cfg->nodes && nv > 0) {
        frame stack[RS_BVH_MAX_DEPTH + 2];
        int sp = 0;
        size_t neg;
        size_t len = filter_node(w, &cfg->nodes[0], w->pool, nv, w->pool + nv, robust, &neg, st);
        top = nv;
        stack[sp++] = (frame){ 0, 0, top, len, neg, 0 };
        top += len;
        while (sp > 0) {
            frame *f = &stack[sp - 1];
            const rs_node *nd = &cfg->nodes[f->node];
            RS_COUNT(st, nodes_active, f->stage == 0 ? f->len : 0);
            if (nd->count > 0) {
                intersect_leaf(w, s, nd->index, nd->count, w->pool + f->off, f->len, mt, any, st);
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
            size_t cl = filter_node(w, &cfg->nodes[child], in, f->len, w->pool + top, robust, &neg, st);
            if (cl == 0) continue;
            stack[sp++] = (frame){ child, 0, top, cl, neg, 0 };
            top += cl;
        }
    }
    stream_write_hits(w, b, n, hits);
    return 0;
}

RS_DEFINE_STREAM_KERNEL(stream)
