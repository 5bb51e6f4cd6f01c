/* The workspace of one stream (stream kernels: stream.c over the binary tree, wide.c over
 * the wide tree): its named layout, and the operations on its rays' records.
 *
 * Memory: one workspace per call (per thread): the rays (a 32-byte record per ray with
 * everything a box test gathers, so a lane's gathers hit one cache line: +20 % at W = 8
 * against pure structure of arrays, measured on conference diffuse rays; a 16-byte record
 * with what the watertight leaf test adds, 1-2 % over three arrays and a fourth), and a pool of
 * substreams (ray indices), allocated once with room for 4 streams and grown
 * geometrically if a deep walk ever needs more (never per node).
 */
#ifndef RS_TRACE_WORKSPACE_H
#define RS_TRACE_WORKSPACE_H

#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "leaf.h"
#include "kernels.h"
#include "simd_transpose.h"
#include "stats.h"

/* A ray's box-test record (stream_ws.rec: REC_FLOATS floats per ray, one cache line for
   every field a box test gathers), in the scaled parametrisation of ray.h. */
enum rec_field {
    REC_OX, REC_OY, REC_OZ, /* origin */
    REC_TNEAR,
    REC_IX, REC_IY, REC_IZ, /* 1 / direction */
    REC_TFAR,               /* the segment's end: the best hit so far, -inf once any hit is found */
    REC_FLOATS
};

/* A ray's leaf record (stream_ws.lrec: LREC_FLOATS floats per ray): what the watertight
   test adds to the box-test record. */
enum lrec_field {
    LREC_SX, LREC_SY, LREC_SZ, /* shear constants */
    LREC_AXES,                 /* kx | ky << 2 | kz << 4, an int's bits */
    LREC_FLOATS
};

/* The workspace block: one allocation of regions, each a whole number of strides
   (stride = capacity + RS_W floats, the padding for a last partial group), in this order:
     region        strides       holds (per ray of the stream)
     dx dy dz      3             scaled direction (Moller-Trumbore leaf test; written and
                                 read only when that test runs: setup_stream)
     oix oiy oiz   3             origin * (1 / direction) (fast box test; likewise)
     tscale        1             t_caller = t_scaled * tscale
     ht hu hv      3             best hit so far: scaled t, u, v
     prim          1             its triangle (int32; RS_INVALID: none)
     rec           REC_FLOATS    box-test records, REC_FLOATS floats per ray
     lrec          LREC_FLOATS   leaf records, LREC_FLOATS floats per ray
     done          1/32 + 1      any hit: one bit per ray, set once it has found its hit */
enum ws_region {
    WS_DX = 0, WS_DY, WS_DZ, WS_OIX, WS_OIY, WS_OIZ, WS_TSCALE, WS_HT, WS_HU, WS_HV,
    WS_PRIM,
    WS_REC,
    WS_LREC = WS_REC + REC_FLOATS,
    WS_DONE = WS_LREC + LREC_FLOATS
};

/* Ray storage of one stream (scaled parametrisation, see ray.h): what the box tests and
 * the leaves always need as one record per ray, the rest as structure of arrays. */
typedef struct stream_ws {
    float *dx, *dy, *dz, *oix, *oiy, *oiz;
    float *tscale, *ht, *hu, *hv;
    int32_t *prim;
    float *rec;    /* per ray, one box-test record (enum rec_field) */
    float *lrec;   /* per ray, one leaf record (enum lrec_field) */
    float *block;  /* one allocation behind every array above (enum ws_region) */
    int32_t *pool; /* substreams */
    size_t pool_cap, cap;
    uint32_t *done;  /* any-hit: bit j set once ray j has found its hit (cap bits: 8 KB for
                        65,536 rays, so the test of a substream stays in the L1 cache where
                        its records may not) */
    size_t finished; /* any-hit: rays that have found their hit so far (they stay in the
                        substreams still pending, and a kernel may drop them) */
    atomic_int *gifts_out; /* with the call's share (kernels/share.h): gifts walking rays of
                              this workspace, whose records stay here; the stream's hits are
                              written back once none is left. NULL: none can be made */
} stream_ws;

/* the block's regions and 4 pool entries per ray (and the any-hit bit, an eighth of a byte) */
_Static_assert(RS_WS_BYTES_PER_RAY == (WS_DONE + 4) * sizeof(float),
               "RS_WS_BYTES_PER_RAY (scene.h) names this layout's bytes per ray");

static int ws_init(stream_ws *w, size_t cap)
{
    const size_t stride = cap + RS_W;
    w->cap = cap;
    w->gifts_out = NULL;
    w->block = rs_big_alloc((WS_DONE * stride + stride / 32 + 1) * sizeof(float));
    w->pool_cap = 4 * stride;
    w->pool = malloc(w->pool_cap * sizeof(int32_t));
    if (!w->block || !w->pool) return -1;
    float **f[WS_PRIM] = { &w->dx, &w->dy, &w->dz, &w->oix, &w->oiy, &w->oiz,
                           &w->tscale, &w->ht, &w->hu, &w->hv };
    for (int k = 0; k < WS_PRIM; k++) *f[k] = w->block + (size_t)k * stride;
    w->prim = (int32_t *)(w->block + WS_PRIM * stride);
    w->rec = w->block + WS_REC * stride;
    w->lrec = w->block + WS_LREC * stride;
    w->done = (uint32_t *)(w->block + WS_DONE * stride);
    return 0;
}

/* The field of ray j's box-test record. */
static inline float *ws_rec(const stream_ws *w, int32_t j, enum rec_field f)
{
    return w->rec + REC_FLOATS * (size_t)j + f;
}

/* Lane offsets of rays idx into the box-test records (for vgather(w->rec + field, ...)). */
static inline vint rec_offsets(vint idx) { return idx * REC_FLOATS; }

/* The box-test records at lane offsets i8 (rec_offsets), field f into r[f]. */
static inline void load_records(const stream_ws *w, vint i8, vfloat r[REC_FLOATS])
{
    _Static_assert(REC_FLOATS == 8, "a box-test record is 8 fields (load_octets)");
    load_octets(w->rec, i8, r);
}

/* The box-test records of the W rays ix[0..W) (a whole group of a substream in memory),
   as load_records: the indices read as scalars, not extracted from a vector. */
static inline void load_records_at(const stream_ws *w, const int32_t *ix, vfloat r[REC_FLOATS])
{
    _Static_assert(REC_FLOATS == 8, "a box-test record is 8 fields (load_octets_at scales the indices by 8)");
    load_octets_at(w->rec, ix, r);
}

/* Lane offsets of rays idx into the leaf records. */
static inline vint lrec_offsets(vint idx) { return idx * LREC_FLOATS; }

/* The leaf records at lane offsets i4 (lrec_offsets), field f into r[f]. */
static inline void load_leaf_records(const stream_ws *w, vint i4, vfloat r[LREC_FLOATS])
{
    _Static_assert(LREC_FLOATS == 4, "a leaf record is 4 fields (load_quads)");
    load_quads(w->lrec, i4, r);
}

static void ws_free(stream_ws *w)
{
    free(w->block);
    free(w->pool);
}

/* Any hit: ray j has found its hit. */
static inline void ws_finish(stream_ws *w, int32_t j)
{
    w->done[(uint32_t)j >> 5] |= 1u << ((uint32_t)j & 31u);
    w->finished++;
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

/* Asks for the box-test records of rays in[i..min(i + RS_W, n)) ahead of their gathers
   (the substreams are sparse over the stream's records, which fill the L2 cache at the
   default stream size, so the gathers of a group otherwise wait on memory). */
static inline void prefetch_records(const stream_ws *w, const int32_t *in, size_t i, size_t n)
{
    if (i + RS_W <= n) { /* a whole group: a loop of constant count, unrolled (three instructions a ray) */
        for (int k = 0; k < RS_W; k++) __builtin_prefetch(ws_rec(w, in[i + (size_t)k], REC_OX));
        return;
    }
    for (; i < n; i++) __builtin_prefetch(ws_rec(w, in[i], REC_OX));
}

/* Ray j's new closest hit (scaled t, u, v, primitive): its tfar becomes t, or -inf for any
   hit (the ray is then finished). */
static inline void ws_set_hit(stream_ws *w, int32_t j, int any, float t, float u, float v,
                              int32_t prim)
{
    *ws_rec(w, j, REC_TFAR) = any ? -__builtin_inff() : t;
    if (any) ws_finish(w, j);
    w->ht[j] = t;
    w->hu[j] = u;
    w->hv[j] = v;
    w->prim[j] = prim;
}

/* Ray j's hit (scaled t, u, v, primitive) from a test against the ray's tfar of that
   moment: stored (ws_set_hit) where the tie rule (triangle_test.h) puts it before the
   ray's best hit so far, which the test's lanes did not hold (a nearer hit from an earlier
   pair of a batch, or one at the same t of a smaller primitive); else dropped. */
static inline void ws_offer_hit(stream_ws *w, int32_t j, int any, float t, float u, float v,
                                int32_t prim)
{
    if (closer_hit1(t, prim, *ws_rec(w, j, REC_TFAR), w->prim[j])) ws_set_hit(w, j, any, t, u, v, prim);
}

/* The leaf test's data of rays idx (one per lane) into *r: origin and tnear, and the
   shear constants and axes (watertight) or the direction (Moller-Trumbore; mt); returns
   their tfar. Fields the chosen test does not read are zero. */
static inline vfloat gather_leaf_rays(const stream_ws *w, vint idx, int mt, vray *r)
{
    vfloat rf[REC_FLOATS];
    load_records(w, rec_offsets(idx), rf);
    /* a compound literal, not a memset: stores to fields no test reads are dropped
       once this is inlined (a memset of the whole vray was a library call per group) */
    *r = (vray){ .ox = rf[REC_OX], .oy = rf[REC_OY], .oz = rf[REC_OZ], .tnear = rf[REC_TNEAR] };
    if (mt) {
        r->dx = vgather(w->dx, idx); r->dy = vgather(w->dy, idx); r->dz = vgather(w->dz, idx);
    } else {
        vfloat lf[LREC_FLOATS];
        load_leaf_records(w, lrec_offsets(idx), lf);
        r->sx = lf[LREC_SX]; r->sy = lf[LREC_SY]; r->sz = lf[LREC_SZ];
        const vint kp = vasint(lf[LREC_AXES]);
        r->kx = kp & 3; r->ky = (kp >> 2) & 3; r->kz = (kp >> 4) & 3;
    }
    return rf[REC_TFAR];
}

#endif /* RS_TRACE_WORKSPACE_H */
