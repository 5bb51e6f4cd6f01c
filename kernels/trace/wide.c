/* Stream filtering over a wide tree, with single-ray traversal for small substreams;
 * compiled once per width W (4, 8, 16), where W is both the number of rays a stream filter
 * tests at once and the arity of the tree (bvh_wide.h), and once more with the counters.
 *
 * Stream phase (Tsakok, "Faster Incoherent Rays: Multi-BVH Ray Stream Tracing", HPG 2009):
 * a node's substream is read W rays at a time; each group's ray data is gathered once and
 * tested against every child box of the node, and the survivors of each child are
 * compacted into that child's substream. One gather serves up to W box tests, where the
 * binary stream kernel gathers once per child visit. Children are then visited in order
 * of their survivors' mean entry distance (nearest first), so closer hits shrink tfar
 * before farther children are filtered.
 *
 * Single-ray phase (Benthin, Wald, Woop, Ernst & Mark, "Combining Single and Packet-Ray
 * Tracing for Arbitrary Ray Distributions on the Intel MIC Architecture", TVCG 2012): a
 * substream with fewer than cfg->single_below rays is finished one ray at a time, from
 * the node where it stands: the ray meets all W children in one W-wide test, hit children
 * are visited nearest first with a per-ray stack, and a leaf's triangles are tested W at
 * a time against the one ray (one triangle per lane).
 *
 * Both phases use the same box formula (box_test_planes) and the same triangle
 * arithmetic as every other kernel, so a ray's result for a given box or triangle never
 * depends on the phase or the lane it was computed in.
 */
#include "box_test.h"
#include "stream_ws.h"

/* A child reference: inner node (count 0) or leaf triangles [first, first + count). */
typedef struct wref {
    uint32_t child, count;
} wref;

/* ---- single-ray phase ------------------------------------------------------------- */

/* One ray of the workspace, prepared for the single-ray phase: broadcast into every lane
   for the box test of W children, the near/far plane arrays chosen once by the signs of its
   direction, and its origin permuted to the watertight test's axes (kx, ky, kz). */
typedef struct one_ray {
    vfloat ox, oy, oz, ix, iy, iz, oix, oiy, oiz, tnear;
    int nonneg;            /* tnear >= 0 (box_slabs) */
    int plane[6];          /* node arrays of the near x, far x, near y, far y, near z, far z planes */
    int k[3];              /* watertight axes kx, ky, kz */
    vfloat po[3], sx, sy, sz; /* origin in the permuted axes, shear constants */
    vfloat dx, dy, dz;     /* direction (Moller-Trumbore) */
} one_ray;

static inline void load_one(const stream_ws *w, int32_t j, one_ray *r)
{
    const float *q = w->rec + 8 * (size_t)j;
    r->ox = vsplat(q[0]); r->oy = vsplat(q[1]); r->oz = vsplat(q[2]); r->tnear = vsplat(q[3]);
    r->ix = vsplat(q[4]); r->iy = vsplat(q[5]); r->iz = vsplat(q[6]);
    r->nonneg = q[3] >= 0.0f;
    r->oix = vsplat(w->oix[j]); r->oiy = vsplat(w->oiy[j]); r->oiz = vsplat(w->oiz[j]);
    for (int a = 0; a < 3; a++) {
        int neg = q[4 + a] < 0.0f;
        r->plane[2 * a] = neg ? 3 + a : a;
        r->plane[2 * a + 1] = neg ? a : 3 + a;
    }
    const float *e = w->lrec + 4 * (size_t)j;
    int32_t kp;
    memcpy(&kp, &e[3], sizeof kp);
    r->k[0] = kp & 3; r->k[1] = (kp >> 2) & 3; r->k[2] = (kp >> 4) & 3;
    for (int a = 0; a < 3; a++) r->po[a] = vsplat(q[r->k[a]]);
    r->sx = vsplat(e[0]); r->sy = vsplat(e[1]); r->sz = vsplat(e[2]);
    r->dx = vsplat(w->dx[j]); r->dy = vsplat(w->dy[j]); r->dz = vsplat(w->dz[j]);
}

/* The ray against the W children of node nd: hit mask and entry distances. */
static inline unsigned children_one(const one_ray *r, const uint32_t *nd, float tfar, int robust,
                                    vfloat *te)
{
    const float *f = (const float *)nd;
    vmask hit = box_test_planes(r->ox, r->oy, r->oz, r->ix, r->iy, r->iz, r->oix, r->oiy, r->oiz,
                                r->tnear, vsplat(tfar), vload(f + r->plane[0] * RS_W),
                                vload(f + r->plane[1] * RS_W), vload(f + r->plane[2] * RS_W),
                                vload(f + r->plane[3] * RS_W), vload(f + r->plane[4] * RS_W),
                                vload(f + r->plane[5] * RS_W), robust, r->nonneg, te);
    return vmovemask(hit);
}

/* The ray against the leaf's triangles, W per operation (one per lane), loaded from the
   leaf's structure-of-arrays block (scene.h). For the watertight test the coordinates are
   loaded already permuted to the ray's axes and the ray given the identity permutation:
   the same selections, made once per ray instead of per lane. Updates *tfar and the best
   hit; returns 1 if a triangle was hit. */
static int leaf_one(const rs_scene *s, const one_ray *r, wref leaf, int mt, int any, float *tfar,
                    float *bt, float *bu, float *bv, int32_t *bp, rs_stats *st)
{
    const vint iota = viota();
    const size_t stride = leaf.count;
    int found = 0;
    (void)st;
    vray rr;
    memset(&rr, 0, sizeof rr);
    rr.tnear = r->tnear;
    if (mt) {
        rr.ox = r->ox; rr.oy = r->oy; rr.oz = r->oz;
        rr.dx = r->dx; rr.dy = r->dy; rr.dz = r->dz;
    } else {
        rr.ox = r->po[0]; rr.oy = r->po[1]; rr.oz = r->po[2];
        rr.sx = r->sx; rr.sy = r->sy; rr.sz = r->sz;
        rr.kx = vspliti(0); rr.ky = vspliti(1); rr.kz = vspliti(2);
    }
    for (uint32_t b = 0; b < leaf.count; b += RS_W) {
        uint32_t m = leaf.count - b < RS_W ? leaf.count - b : RS_W;
        vmask lanes = iota < (int32_t)m;
        /* lanes past the leaf read the block's next values (the array is padded) and are
           masked off */
        const float *base = s->tri_soa + 9 * (size_t)leaf.child + b;
        vfloat p[9];
        for (int v = 0; v < 3; v++)
            for (int a = 0; a < 3; a++)
                p[3 * v + a] = vload(base + (size_t)(3 * v + (mt ? a : r->k[a])) * stride);
        vfloat t = vsplat(0.0f), u = t, v = t;
        vfloat tf = vsplat(*tfar);
        vmask h = (mt ? tri_moller_trumbore_v(&rr, tf, p, &t, &u, &v)
                      : tri_watertight_v(&rr, tf, p, &t, &u, &v)) & lanes;
        RS_COUNT(st, tri_ops, 1);
        RS_COUNT(st, tri_issued, RS_W);
        RS_COUNT(st, tri_active, m);
        unsigned bits = vmovemask(h);
        if (!bits) continue;
        /* the nearest lane; at equal t the later triangle, as the one-triangle-at-a-time
           loops do (each accepts t <= tfar) */
        int l = -1;
        while (bits) {
            int i = __builtin_ctz(bits);
            bits &= bits - 1;
            if (l < 0 || t[i] <= t[l]) l = i;
        }
        *tfar = any ? -__builtin_inff() : t[l];
        *bt = t[l]; *bu = u[l]; *bv = v[l];
        *bp = (int32_t)s->tri_prim[leaf.child + b + (uint32_t)l];
        found = 1;
        if (any) return 1;
    }
    return found;
}

/* Finishes ray j from the subtree at ref: per-ray stack, children nearest first. */
static void trace_one(stream_ws *w, const rs_scene *s, const rs_wbvh *t, int32_t j, wref ref,
                      int robust, int mt, int any, rs_stats *st)
{
    one_ray r;
    (void)st;
    load_one(w, j, &r);
    float tfar = w->rec[8 * (size_t)j + 7];
    float bt = 0.0f, bu = 0.0f, bv = 0.0f;
    int32_t bp = (int32_t)RS_INVALID;
    int found = 0;
    /* each level of the tree leaves at most W - 1 entries behind */
    struct { wref ref; float t; } stack[RS_BVH_MAX_DEPTH * (RS_W - 1) + 2];
    int sp = 0;
    wref cur = ref;
    for (;;) {
        RS_COUNT(st, nodes_active, 1);
        if (cur.count > 0) {
            found |= leaf_one(s, &r, cur, mt, any, &tfar, &bt, &bu, &bv, &bp, st);
            if (any && found) break;
        } else {
            const uint32_t *nd = rs_wbvh_node(t, cur.child);
            vfloat te;
            unsigned bits = children_one(&r, nd, tfar, robust, &te);
            RS_COUNT(st, box_ops, 1);
            RS_COUNT(st, box_issued, RS_W);
            RS_COUNT(st, box_active, 1);
            if (bits) {
                int i = __builtin_ctz(bits);
                bits &= bits - 1;
                if (!bits) { /* one child: straight on */
                    cur.child = nd[6 * RS_W + i];
                    cur.count = nd[7 * RS_W + i];
                    continue;
                }
                /* several: push them sorted so that the nearest is on top, then pop it */
                int first = sp;
                for (;;) {
                    float ti = te[i];
                    int k = sp++;
                    while (k > first && stack[k - 1].t < ti) { stack[k] = stack[k - 1]; k--; }
                    stack[k].ref.child = nd[6 * RS_W + i];
                    stack[k].ref.count = nd[7 * RS_W + i];
                    stack[k].t = ti;
                    if (!bits) break;
                    i = __builtin_ctz(bits);
                    bits &= bits - 1;
                }
            }
        }
        /* next entry whose box the ray can still reach: its entry distance against tfar,
           enlarged as the box test enlarges it (box_test.h), so that a hit exactly at tfar
           on the box's face is never culled */
        const float cull = robust ? tfar * (tfar >= 0.0f ? RS_FAR_UP : RS_FAR_DOWN) : tfar;
        while (sp > 0 && stack[sp - 1].t > cull) sp--;
        if (sp == 0) break;
        cur = stack[--sp].ref;
    }
    if (found) ws_set_hit(w, j, any, bt, bu, bv, bp);
}

/* ---- stream phase ----------------------------------------------------------------- */

/* Number of used child slots (unused ones have lo > hi and come last). */
static inline int children_used(const uint32_t *nd)
{
    const float *f = (const float *)nd;
    int k = 0;
    while (k < RS_W && f[k] <= f[3 * RS_W + k]) k++;
    return k;
}

/* Tests one gathered group (lanes in bits `lanes`) against the nc children of node f and
   appends each child's survivors to its substream (see filter_children). nonneg: every
   lane's tnear >= 0 (box_slabs); a constant in each call, so each variant is compiled
   without the test. */
static inline void filter_group(const float *f, int nc, vint idx, unsigned lanes, vfloat ox,
                                vfloat oy, vfloat oz, vfloat ix, vfloat iy, vfloat iz, vfloat oix,
                                vfloat oiy, vfloat oiz, vfloat tnear, vfloat tfar, int32_t *out,
                                size_t stride, size_t *cnt, vfloat *acc, int robust, int nonneg,
                                int any)
{
    vmask nx = ix < 0.0f, ny = iy < 0.0f, nz = iz < 0.0f;
    for (int c = 0; c < nc; c++) {
        vfloat bx0 = vsplat(f[c]), by0 = vsplat(f[RS_W + c]), bz0 = vsplat(f[2 * RS_W + c]);
        vfloat bx1 = vsplat(f[3 * RS_W + c]), by1 = vsplat(f[4 * RS_W + c]), bz1 = vsplat(f[5 * RS_W + c]);
        vfloat te, tx;
        box_slabs_signed(ox, oy, oz, ix, iy, iz, oix, oiy, oiz, tnear, tfar, nx, ny, nz, bx0, by0, bz0,
                         bx1, by1, bz1, robust, nonneg, &te, &tx);
        unsigned hit = vle_bits(te, tx, lanes);
        if (!any) acc[c] = acc[c] + vkeep(hit, te); /* any hit orders by count */
        cnt[c] += vcompress(out + (size_t)c * stride + cnt[c], idx, hit);
    }
}

/* A group of m rays with m * nc <= W against the nc children of node f as ray/child pairs,
   one per lane (lane l: ray l / nc of the group, child l % nc), so that a small substream
   fills one operation instead of nc nearly empty ones; the same box formula, so each
   ray's hits and entry distances are those filter_group computes. The group's ray data
   (lanes = rays) is permuted to the pairs, the node's plane arrays to their children. */
static inline void filter_pairs(const float *f, int nc, int m, vint idx, vfloat ox, vfloat oy,
                                vfloat oz, vfloat ix, vfloat iy, vfloat iz, vfloat oix, vfloat oiy,
                                vfloat oiz, vfloat tnear, vfloat tfar, int32_t *out, size_t stride,
                                size_t *cnt, vfloat *acc, int robust, int nonneg, int any)
{
    const vint iota = viota();
    const int np = m * nc;
    /* (l + 1/2) / nc in float is at least 1/(2 nc) from an integer, far beyond the
       rounding; idle lanes repeat pair 0 */
    vint ray = __builtin_convertvector((__builtin_convertvector(iota, vfloat) + 0.5f) *
                                           (1.0f / (float)nc), vint);
    ray = vseli(iota < np, ray, vspliti(0));
    const vint child = vseli(iota < np, iota - ray * nc, vspliti(0));
    const vint pidx = vpermutei(idx, ray);
    if (robust) {
        ox = vpermute(ox, ray); oy = vpermute(oy, ray); oz = vpermute(oz, ray);
    } else {
        oix = vpermute(oix, ray); oiy = vpermute(oiy, ray); oiz = vpermute(oiz, ray);
    }
    ix = vpermute(ix, ray); iy = vpermute(iy, ray); iz = vpermute(iz, ray);
    tnear = vpermute(tnear, ray); tfar = vpermute(tfar, ray);
    const vfloat bx0 = vpermute(vload(f), child), by0 = vpermute(vload(f + RS_W), child);
    const vfloat bz0 = vpermute(vload(f + 2 * RS_W), child), bx1 = vpermute(vload(f + 3 * RS_W), child);
    const vfloat by1 = vpermute(vload(f + 4 * RS_W), child), bz1 = vpermute(vload(f + 5 * RS_W), child);
    const vmask nx = ix < 0.0f, ny = iy < 0.0f, nz = iz < 0.0f;
    vfloat te, tx;
    box_slabs_signed(ox, oy, oz, ix, iy, iz, oix, oiy, oiz, tnear, tfar, nx, ny, nz, bx0, by0, bz0, bx1,
                     by1, bz1, robust, nonneg, &te, &tx);
    const unsigned hit = vle_bits(te, tx, (unsigned)((1ull << np) - 1u));
    /* child c's lanes: c, c + nc, c + 2 nc, ... (its rays in group order) */
    unsigned lanes_c = 0;
    for (int k = 0; k < m; k++) lanes_c |= 1u << (k * nc);
    for (int c = 0; c < nc; c++, lanes_c <<= 1) {
        const unsigned h = hit & lanes_c;
        if (!any) acc[c] = acc[c] + vkeep(h, te);
        cnt[c] += vcompress(out + (size_t)c * stride + cnt[c], pidx, h);
    }
}

/* Filters in[0..n) against every child of nd: child c's survivors go to out + c*stride
   (stride >= n + RS_W), their count to cnt[c] and, for closest hit, their summed entry
   distance to tsum[c]. A group whose rays x children fit in W lanes (a small substream,
   or the last group of one) is tested as ray/child pairs (filter_pairs). */
static void filter_children(const stream_ws *w, const uint32_t *nd, int nc, const int32_t *in,
                            size_t n, int32_t *out, size_t stride, size_t *cnt, float *tsum,
                            int robust, int any, rs_stats *st)
{
    const float *f = (const float *)nd;
    const vint iota = viota();
    vfloat acc[RS_W];
    (void)st;
    for (int c = 0; c < nc; c++) { cnt[c] = 0; acc[c] = vsplat(0.0f); }
    for (size_t i = 0; i < n; i += RS_W) {
        int m = n - i < (size_t)RS_W ? (int)(n - i) : RS_W;
        vmask lanes = iota < m;
        unsigned lane_bits = vmovemask(lanes);
        vint idx = vseli(lanes, vloadi(in + i), vspliti(in[i]));
        prefetch_records(w, in, i + RS_W, n); /* the next group */
        vint i8 = idx << 3;
        vfloat ix = vgather(w->rec + 4, i8), iy = vgather(w->rec + 5, i8), iz = vgather(w->rec + 6, i8);
        vfloat tnear = vgather(w->rec + 3, i8), tfar = vgather(w->rec + 7, i8);
        vfloat ox, oy, oz, oix, oiy, oiz;
        if (robust) {
            ox = vgather(w->rec, i8); oy = vgather(w->rec + 1, i8); oz = vgather(w->rec + 2, i8);
            oix = oiy = oiz = vsplat(0.0f);
        } else {
            oix = vgather(w->oix, idx); oiy = vgather(w->oiy, idx); oiz = vgather(w->oiz, idx);
            ox = oy = oz = vsplat(0.0f);
        }
        /* the idle lanes copy lane 0's ray, so "every lane" is "every ray of the group" */
        const int nonneg = vall(tnear >= 0.0f);
        if (m * nc <= RS_W && nc > 1) {
            if (nonneg)
                filter_pairs(f, nc, m, idx, ox, oy, oz, ix, iy, iz, oix, oiy, oiz, tnear, tfar, out,
                             stride, cnt, acc, robust, 1, any);
            else
                filter_pairs(f, nc, m, idx, ox, oy, oz, ix, iy, iz, oix, oiy, oiz, tnear, tfar, out,
                             stride, cnt, acc, robust, 0, any);
            RS_COUNT(st, box_ops, 1);
            RS_COUNT(st, box_issued, RS_W);
            RS_COUNT(st, box_active, (size_t)nc * (size_t)m);
            continue;
        }
        if (nonneg)
            filter_group(f, nc, idx, lane_bits, ox, oy, oz, ix, iy, iz, oix, oiy, oiz, tnear, tfar,
                         out, stride, cnt, acc, robust, 1, any);
        else
            filter_group(f, nc, idx, lane_bits, ox, oy, oz, ix, iy, iz, oix, oiy, oiz, tnear, tfar,
                         out, stride, cnt, acc, robust, 0, any);
        RS_COUNT(st, box_ops, nc);
        RS_COUNT(st, box_issued, (size_t)nc * RS_W);
        RS_COUNT(st, box_active, (size_t)nc * (size_t)m);
    }
    for (int c = 0; c < nc; c++) {
        float sum = 0.0f;
        if (!any) /* any hit orders by count: no sums */
            for (int l = 0; l < RS_W; l++) sum += acc[c][l];
        tsum[c] = sum;
    }
}

/* Asks for a subtree's first cache lines (node, or leaf triangles) ahead of its visit. */
static inline void prefetch_ref(const rs_scene *s, const rs_wbvh *t, wref r)
{
    const char *p;
    size_t bytes;
    if (r.count == 0) {
        p = (const char *)rs_wbvh_node(t, r.child);
        bytes = RS_WNODE_WORDS(RS_W) * 4;
    } else {
        p = (const char *)(s->tri_verts + 9 * (size_t)r.child);
        bytes = 36 * (size_t)r.count;
        __builtin_prefetch(s->tri_prim + r.child); /* read for every hit */
    }
    for (size_t o = 0; o < bytes; o += 64) __builtin_prefetch(p + o);
}

/* Visit order of a node's children (smallest key first; measured in docs/performance.md):
   leaf children before inner ones, since their hits shorten tfar (closest hit) or finish
   rays (any hit) before the inner children are filtered; then, for closest hit, the
   nearest mean entry distance of the child's rays, and for any hit, the most rays. */
typedef struct visit_key {
    int inner;
    float k;
} visit_key;

static inline visit_key make_key(int leaf, size_t count, float tsum, int any)
{
    return (visit_key){ !leaf, any ? -(float)count : tsum / (float)count };
}

/* 1 if a is to be visited after b */
static inline int key_after(visit_key a, visit_key b)
{
    return a.inner != b.inner ? a.inner > b.inner : a.k > b.k;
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
    return u->ref.count > 0 && u->len < RS_W && u->len >= single_below &&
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
        if (RS_HW_COMPRESS) { /* writes only the kept entries, at or before this group */
            k += vcompress(in + k, idx, vmovemask(live));
        } else {
            /* through a buffer: the portable compress stores all W lanes, and past the last
               group they would overwrite the next substream of the pool */
            int32_t kept[RS_W];
            unsigned c = vcompress(kept, idx, vmovemask(live));
            memcpy(in + k, kept, c * sizeof(int32_t));
            k += c;
        }
    }
    return k;
}

static int trace_stream(stream_ws *w, const rs_scene *s, const rs_rays *rays, size_t b, size_t n,
                        rs_hit *hits, const rs_trace_cfg *cfg, int any, rs_stats *st)
{
    const int robust = cfg->robust, mt = cfg->isect == RS_ISECT_MOLLER_TRUMBORE;
    const rs_wbvh *t = cfg->wide;
    const size_t single_below = cfg->single_below;
    if (pool_reserve(w, 0, n)) return -1;
    size_t nv = setup_stream(w, rays, b, n, w->pool);
    if (t && nv > 0) {
        /* each level of the tree leaves at most W - 1 visits behind */
        const size_t cap = RS_BVH_MAX_DEPTH * (RS_W - 1) + 2;
        visit *stack = malloc(cap * sizeof *stack);
        if (!stack) return -1;
        size_t sp = 0;
        w->finished = 0;
        stack[sp++] = (visit){ { 0, 0 }, 0, nv, nv, 0 };
        while (sp > 0) {
            visit v = stack[--sp];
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
                    int32_t pe[RS_PAIR_BATCH + RS_W], pt[RS_PAIR_BATCH + RS_W];
                    size_t np = append_pairs(pe, pt, 0, in, v.len, v.ref.child, v.ref.count);
                    while (sp > 0 && joins_batch(&stack[sp - 1], np, single_below)) {
                        const visit u = stack[--sp];
                        RS_COUNT(st, nodes_active, u.len);
                        np = append_pairs(pe, pt, np, w->pool + u.off, u.len, u.ref.child, u.ref.count);
                    }
                    if (sp > 0) prefetch_ref(s, t, stack[sp - 1].ref);
                    intersect_pairs(w, s, pe, pt, np, any, st);
                    continue;
                }
                intersect_leaf(w, s, v.ref.child, v.ref.count, in, v.len, mt, any, st);
                continue;
            }
            const uint32_t *nd = rs_wbvh_node(t, v.ref.child);
            const int nc = children_used(nd);
            const size_t stride = v.len + RS_W;
            if (pool_reserve(w, top, (size_t)nc * stride)) { free(stack); return -1; }
            in = w->pool + v.off; /* the pool may have moved */
            int32_t *out = w->pool + top;
            size_t cnt[RS_W];
            float tsum[RS_W];
            filter_children(w, nd, nc, in, v.len, out, stride, cnt, tsum, robust, any, st);
            /* the child substreams stay where the filter wrote them (child c at out +
               c * stride) when the pool as it is holds them and a next level of W such
               regions (a child's stride is at most this one), so that leaving them
               unpacked never grows the pool by itself; otherwise they are packed
               contiguously (memmove). Then they are pushed in decreasing key order (the
               smallest key is visited first). */
            const int pack = top + (size_t)(nc + RS_W) * stride > w->pool_cap;
            size_t pos = top, k = 0;
            visit kids[RS_W];
            visit_key key[RS_W];
            for (int c = 0; c < nc; c++) {
                if (cnt[c] == 0) continue;
                if (!pack)
                    pos = top + (size_t)c * stride;
                else if (pos != top + (size_t)c * stride)
                    memmove(w->pool + pos, w->pool + top + (size_t)c * stride, cnt[c] * sizeof(int32_t));
                visit kv = { { nd[6 * RS_W + c], nd[7 * RS_W + c] }, pos, cnt[c], 0, w->finished };
                visit_key kc = make_key(nd[7 * RS_W + c] > 0, cnt[c], tsum[c], any);
                size_t q = k++;
                while (q > 0 && key_after(kc, key[q - 1])) { kids[q] = kids[q - 1]; key[q] = key[q - 1]; q--; }
                kids[q] = kv;
                key[q] = kc;
                pos += cnt[c];
            }
            if (!pack) pos = top + (size_t)nc * stride;
            for (size_t q = 0; q < k; q++) {
                kids[q].release = pos;
                stack[sp++] = kids[q];
            }
            /* and the one visited right now, which nobody has asked for yet */
            if (k > 0) prefetch_ref(s, t, kids[k - 1].ref);
        }
        free(stack);
    }
    stream_write_hits(w, b, n, hits);
    return 0;
}

RS_DEFINE_STREAM_KERNEL(wide)
