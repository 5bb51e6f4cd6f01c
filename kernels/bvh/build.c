/* Binned SAH BVH construction: Wald, "On fast Construction of SAH-based Bounding Volume
 * Hierarchies", IEEE Symposium on Interactive Ray Tracing 2007.
 *
 * At each node the primitive centroids are binned along each axis; a sweep over the bins
 * evaluates cost = C_trav + (A_left*N_left + A_right*N_right) / A_node (one triangle test
 * costs 1), and the node is split at the cheapest plane or made a leaf when that is
 * cheaper (and small enough). Subtrees are built as OpenMP tasks. Each subtree over the
 * primitive range [b, e) writes only its own slots of a 2n-1 node scratch array, so the
 * tree is the same whatever the thread count; a final depth-first pass compacts it.
 */
#include "bvh.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define MAX_BINS 256
/* Below this depth SAH decides; past it object-median splits bound the depth. */
#define SAH_DEPTH_LIMIT (RS_BVH_MAX_DEPTH - 40)
#define TASK_MIN_PRIMS 4096

typedef struct box {
    float lo[3], hi[3];
} box;

typedef struct build_ctx {
    const rs_prim_bounds *prims;
    float *centroid; /* 3 per primitive */
    uint32_t *refs;
    rs_node *scratch;
    rs_bvh_params p;
} build_ctx;

static void box_empty(box *b)
{
    for (int k = 0; k < 3; k++) { b->lo[k] = INFINITY; b->hi[k] = -INFINITY; }
}

/* Branch-free (min and max instructions, unconditional stores): the binning's inner loop
   grows boxes whose outcome a branch predictor cannot guess. No NaN reaches a box. */
static inline void box_grow(box *b, const float *lo, const float *hi)
{
    for (int k = 0; k < 3; k++) {
        b->lo[k] = lo[k] < b->lo[k] ? lo[k] : b->lo[k];
        b->hi[k] = hi[k] > b->hi[k] ? hi[k] : b->hi[k];
    }
}

/* Half surface area, in double: coordinates up to 2^64 would overflow a float area. */
static double box_area(const box *b)
{
    double dx = (double)b->hi[0] - b->lo[0], dy = (double)b->hi[1] - b->lo[1];
    double dz = (double)b->hi[2] - b->lo[2];
    if (dx < 0 || dy < 0 || dz < 0) return 0.0;
    return dx * dy + dy * dz + dz * dx;
}

/* Bin of a centroid coordinate: floor((c - lo) * scale) clamped to [0, bins-1]. scale can
   be +inf when the extent is tiny (bins / denormal), and the product then inf or NaN: both
   clamp instead of overflowing an int. Used by the binning and the partition alike. */
static inline int bin_of(float c, float lo, float scale, unsigned bins)
{
    float f = (c - lo) * scale;
    const float top = (float)(bins - 1);
    f = f > 0.0f ? f : 0.0f;  /* NaN and negatives: 0 */
    f = f < top ? f : top;    /* +inf and past the last bin: the last (branch-free) */
    return (int)f;
}

typedef struct split {
    int axis, bin; /* left side: bins < bin */
    double cost;
    box nb[2]; /* the two sides' boxes (unions of their bins) */
} split;

/* Per axis, each bin's box (valid where its count is not 0) and primitive count. */
typedef struct bin_set {
    box bins[3][MAX_BINS];
    uint32_t counts[3][MAX_BINS];
} bin_set;

/* Bins refs[b, e) along the axes in use into *set (counts cleared here); a bin's box
   starts as its first primitive's. */
static void bin_range(const build_ctx *c, size_t b, size_t e, const box *cb, const float *scale,
                      const int *use, unsigned K, bin_set *set)
{
    for (int axis = 0; axis < 3; axis++) {
        memset(set->counts[axis], 0, K * sizeof set->counts[axis][0]);
        for (unsigned k = 0; k < K; k++) box_empty(&set->bins[axis][k]);
    }
    for (size_t i = b; i < e; i++) {
        const uint32_t r = c->refs[i];
        const float *lo = c->prims[r].bmin, *hi = c->prims[r].bmax, *cen = &c->centroid[3 * (size_t)r];
        for (int axis = 0; axis < 3; axis++) {
            if (!use[axis]) continue;
            const int bi = bin_of(cen[axis], cb->lo[axis], scale[axis], K);
            set->counts[axis][bi]++;
            box_grow(&set->bins[axis][bi], lo, hi);
        }
    }
}

/* Finds the cheapest binned split of refs[b, e); cost is +inf when none exists. One pass
   bins every primitive along all three axes at once, so each primitive is read once per
   node; a bin's box starts as its first primitive's (no per-node clearing of every bin).
   The sweeps visit the non-empty bins only: a plane behind an empty bin splits the
   primitives exactly as the plane before it, at the same cost, and the strict comparison
   keeps the first, so the result is the one every plane would give. The sides' boxes
   follow from the bins (handed to the children, which need no pass of their own). Not
   inlined: its bins must not sit in every frame of the recursion. */
static __attribute__((noinline)) split find_split(const build_ctx *c, size_t b, size_t e, const box *cb,
                                                  double node_area)
{
    split best;
    memset(&best, 0, sizeof best);
    best.axis = -1;
    best.cost = INFINITY;
    const unsigned K = c->p.bins;
    float scale[3];
    int use[3];
    bin_set set;
    for (int axis = 0; axis < 3; axis++) {
        float extent = cb->hi[axis] - cb->lo[axis];
        use[axis] = extent > 0.0f;
        scale[axis] = use[axis] ? (float)K / extent : 0.0f;
    }
    bin_range(c, b, e, cb, scale, use, K, &set);
    box (*bins)[MAX_BINS] = set.bins;
    uint32_t (*counts)[MAX_BINS] = set.counts;
    for (int axis = 0; axis < 3; axis++) {
        if (!use[axis]) continue;
        unsigned idx[MAX_BINS], m = 0; /* the non-empty bins, in order */
        for (unsigned i = 0; i < K; i++)
            if (counts[axis][i]) idx[m++] = i;
        double right_area[MAX_BINS]; /* of bins idx[j..m) */
        size_t right_count[MAX_BINS];
        box acc;
        box_empty(&acc);
        size_t n = 0;
        for (int j = (int)m - 1; j > 0; j--) {
            box_grow(&acc, bins[axis][idx[j]].lo, bins[axis][idx[j]].hi);
            n += counts[axis][idx[j]];
            right_area[j] = box_area(&acc);
            right_count[j] = n;
        }
        box_empty(&acc);
        n = 0;
        for (unsigned j = 1; j < m; j++) { /* the plane just after bin idx[j - 1] */
            box_grow(&acc, bins[axis][idx[j - 1]].lo, bins[axis][idx[j - 1]].hi);
            n += counts[axis][idx[j - 1]];
            double cost = c->p.traversal_cost +
                          (box_area(&acc) * (double)n + right_area[j] * (double)right_count[j]) /
                              node_area;
            if (cost < best.cost) { best.cost = cost; best.axis = axis; best.bin = (int)idx[j - 1] + 1; }
        }
    }
    if (best.axis >= 0) {
        box_empty(&best.nb[0]);
        box_empty(&best.nb[1]);
        for (unsigned i = 0; i < K; i++)
            if (counts[best.axis][i])
                box_grow(&best.nb[i < (unsigned)best.bin ? 0 : 1], bins[best.axis][i].lo, bins[best.axis][i].hi);
    }
    return best;
}

/* A reference with its centroid along the split axis: sorted by (key, ref), a total order,
   so the sort's result does not depend on the sort (nor on threads: no shared state). */
typedef struct keyed_ref {
    float key;
    uint32_t ref;
} keyed_ref;

static int cmp_keyed(const void *a, const void *b)
{
    const keyed_ref *x = a, *y = b;
    if (x->key < y->key) return -1;
    if (x->key > y->key) return 1;
    return (x->ref > y->ref) - (x->ref < y->ref);
}

/* Object-median split along the widest centroid axis (deep or degenerate nodes). */
static size_t median_split(build_ctx *c, size_t b, size_t e, const box *cb, int *axis_out)
{
    int axis = 0;
    for (int k = 1; k < 3; k++)
        if (cb->hi[k] - cb->lo[k] > cb->hi[axis] - cb->lo[axis]) axis = k;
    /* qsort's comparator has no context argument: the keys travel with the references */
    keyed_ref *k = malloc((e - b) * sizeof *k);
    if (k) { /* without memory the split keeps the current order: still a valid tree */
        for (size_t i = b; i < e; i++) k[i - b] = (keyed_ref){ c->centroid[3 * (size_t)c->refs[i] + axis], c->refs[i] };
        qsort(k, e - b, sizeof *k, cmp_keyed);
        for (size_t i = b; i < e; i++) c->refs[i] = k[i - b].ref;
        free(k);
    }
    *axis_out = axis;
    return b + (e - b) / 2;
}

/* Builds the subtree over refs[b, e) into scratch[slot]; known: the range's box and
   centroid box when the parent's split found them (NULL: computed here). */
static void build_node(build_ctx *c, uint32_t slot, uint32_t desc, size_t b, size_t e,
                       unsigned depth, const box *known_nb, const box *known_cb)
{
    box nb, cb;
    if (known_nb) {
        nb = *known_nb;
        cb = *known_cb;
    } else {
        box_empty(&nb);
        box_empty(&cb);
        for (size_t i = b; i < e; i++) {
            uint32_t r = c->refs[i];
            box_grow(&nb, c->prims[r].bmin, c->prims[r].bmax);
            box_grow(&cb, &c->centroid[3 * r], &c->centroid[3 * r]);
        }
    }
    rs_node *node = &c->scratch[slot];
    memcpy(node->bmin, nb.lo, sizeof nb.lo);
    memcpy(node->bmax, nb.hi, sizeof nb.hi);
    size_t n = e - b;
    size_t mid = 0;
    int axis = 0;
    int leaf = n == 1;
    split s;
    memset(&s, 0, sizeof s);
    s.axis = -1;
    s.cost = INFINITY;
    int have_sides = 0;
    box side_cb[2]; /* the sides' centroid boxes, found by the partition */
    if (!leaf) {
        if (depth < SAH_DEPTH_LIMIT) s = find_split(c, b, e, &cb, box_area(&nb) > 0 ? box_area(&nb) : 1.0);
        if (n <= c->p.max_leaf && !(s.cost < (double)n)) {
            leaf = 1;
        } else if (s.axis >= 0) {
            axis = s.axis;
            float scale = (float)c->p.bins / (cb.hi[axis] - cb.lo[axis]);
            size_t i = b, j = e;
            box_empty(&side_cb[0]);
            box_empty(&side_cb[1]);
            while (i < j) { /* and the sides' centroid boxes */
                uint32_t r = c->refs[i];
                const float *cen = &c->centroid[3 * (size_t)r];
                int bi = bin_of(cen[axis], cb.lo[axis], scale, c->p.bins);
                box_grow(&side_cb[bi < s.bin ? 0 : 1], cen, cen);
                if (bi < s.bin) i++;
                else { c->refs[i] = c->refs[--j]; c->refs[j] = r; }
            }
            mid = i;
            have_sides = 1;
        } else {
            mid = median_split(c, b, e, &cb, &axis);
        }
    }
    if (leaf) {
        node->index = (uint32_t)b;
        node->count = (uint16_t)n;
        node->axis = 0;
        return;
    }
    size_t nl = mid - b;
    node->index = desc;
    node->count = 0;
    node->axis = (uint16_t)axis;
    uint32_t left_desc = desc + 2, right_desc = desc + (uint32_t)(2 * nl);
    const box *lnb = have_sides ? &s.nb[0] : NULL, *lcb = have_sides ? &side_cb[0] : NULL;
    const box *rnb = have_sides ? &s.nb[1] : NULL, *rcb = have_sides ? &side_cb[1] : NULL;
    if (n >= TASK_MIN_PRIMS && c->p.threads > 1) {
        /* the left side as a task that owns copies of its boxes, and no wait for it: the
           children write only their own slots and nothing here reads them, and the build's
           parallel region ends in a barrier that waits for every task. (A taskwait here
           let this thread run only its own child tasks, not their descendants: with
           libgomp, the thread that took the root's left side then built that whole side
           alone while the other waited; the conference's build 1.2x faster with 2
           threads than 1, docs/performance.md, session 19.) */
        const int known = have_sides;
        const box lnb_v = known ? s.nb[0] : nb, lcb_v = known ? side_cb[0] : cb;
#pragma omp task default(none) firstprivate(c, desc, left_desc, b, mid, depth, known, lnb_v, lcb_v)
        build_node(c, desc, left_desc, b, mid, depth + 1, known ? &lnb_v : NULL, known ? &lcb_v : NULL);
        build_node(c, desc + 1, right_desc, mid, e, depth + 1, rnb, rcb);
    } else {
        build_node(c, desc, left_desc, b, mid, depth + 1, lnb, lcb);
        build_node(c, desc + 1, right_desc, mid, e, depth + 1, rnb, rcb);
    }
}

/* Depth-first compaction of the scratch tree; also computes the statistics. */
static int compact(build_ctx *c, size_t n, rs_bvh *out)
{
    size_t cap = 2 * n - 1;
    rs_node *nodes = malloc(cap * sizeof *nodes);
    if (!nodes) return -1;
    struct item { uint32_t from, to, depth; } stack[2 * RS_BVH_MAX_DEPTH + 4];
    int sp = 0;
    size_t next = 1;
    nodes[0] = c->scratch[0];
    stack[sp++] = (struct item){ 0, 0, 0 };
    double root_area = 0, cost = 0;
    {
        box rb;
        memcpy(rb.lo, nodes[0].bmin, sizeof rb.lo);
        memcpy(rb.hi, nodes[0].bmax, sizeof rb.hi);
        root_area = box_area(&rb);
    }
    out->leaves = 0;
    out->max_depth = 0;
    while (sp > 0) {
        struct item it = stack[--sp];
        rs_node *nd = &nodes[it.to];
        box bb;
        memcpy(bb.lo, nd->bmin, sizeof bb.lo);
        memcpy(bb.hi, nd->bmax, sizeof bb.hi);
        if (nd->count > 0) {
            out->leaves++;
            if (it.depth > out->max_depth) out->max_depth = it.depth;
            cost += box_area(&bb) * nd->count;
            continue;
        }
        cost += box_area(&bb) * c->p.traversal_cost;
        uint32_t l = nd->index;
        nodes[next] = c->scratch[l];
        nodes[next + 1] = c->scratch[l + 1];
        nd->index = (uint32_t)next;
        stack[sp++] = (struct item){ l + 1, (uint32_t)next + 1, it.depth + 1 };
        stack[sp++] = (struct item){ l, (uint32_t)next, it.depth + 1 };
        next += 2;
    }
    rs_node *shrunk = realloc(nodes, next * sizeof *nodes);
    out->nodes = shrunk ? shrunk : nodes;
    out->node_count = next;
    out->sah_cost = root_area > 0 ? cost / root_area : 0.0;
    return 0;
}

int rs_bvh_build(const rs_prim_bounds *prims, size_t n, const rs_bvh_params *params, rs_bvh *out)
{
    memset(out, 0, sizeof *out);
    if (n == 0) return 0;
    build_ctx c;
    c.prims = prims;
    c.p = *params;
    if (c.p.bins < 2) c.p.bins = 2;
    if (c.p.bins > MAX_BINS) c.p.bins = MAX_BINS;
    if (c.p.max_leaf < 1) c.p.max_leaf = 1;
    c.centroid = malloc(3 * n * sizeof(float));
    c.refs = malloc(n * sizeof(uint32_t));
    c.scratch = malloc((2 * n - 1) * sizeof(rs_node));
    int rc = -1;
    if (c.centroid && c.refs && c.scratch) {
        for (size_t i = 0; i < n; i++) {
            c.refs[i] = (uint32_t)i;
            for (int k = 0; k < 3; k++)
                c.centroid[3 * i + k] = 0.5f * prims[i].bmin[k] + 0.5f * prims[i].bmax[k];
        }
        if (c.p.threads > 1) {
#pragma omp parallel num_threads(c.p.threads)
#pragma omp single
            build_node(&c, 0, 1, 0, n, 0, NULL, NULL);
        } else {
            build_node(&c, 0, 1, 0, n, 0, NULL, NULL);
        }
        rc = compact(&c, n, out);
    }
    free(c.centroid);
    free(c.scratch);
    if (rc == 0) out->order = c.refs;
    else free(c.refs);
    return rc;
}

void rs_bvh_free(rs_bvh *bvh)
{
    free(bvh->nodes);
    free(bvh->order);
    memset(bvh, 0, sizeof *bvh);
}
