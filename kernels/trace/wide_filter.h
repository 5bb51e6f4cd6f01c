/* The wide kernel's stream filter (Tsakok 2009): a node's substream, W rays at a time,
 * against every child box of the node, each child's survivors compacted into its own
 * substream; groups too small to fill the lanes are tested as ray/child pairs. Included by
 * wide.c (compiled per width). */
#ifndef RS_TRACE_WIDE_FILTER_H
#define RS_TRACE_WIDE_FILTER_H

#include "box_test.h"
#include "workspace.h"
#include "wnode.h"

/* Where a node's filter writes: child c's next survivor to end[c] (its substream begins
   at out + c * stride; filter_children turns the ends into counts). */
typedef struct child_streams {
    int32_t **end;
} child_streams;

/* Tests one gathered group r (lanes in bits `lanes`, ray indices idx) against the nc
   children of node nd and appends each child's survivors to its substream (see
   filter_children); the mode's flags are constants in each call (RS_FOLD_MODE). */
static inline void filter_group(const wnode *nd, int nc, vint idx, unsigned lanes, const box_ray *r,
                                child_streams o, box_mode mode)
{
    for (int c = 0; c < nc; c++) {
        const box_bounds b = { vsplat(nd->plane[PLANE_LO_X][c]), vsplat(nd->plane[PLANE_LO_Y][c]),
                               vsplat(nd->plane[PLANE_LO_Z][c]), vsplat(nd->plane[PLANE_HI_X][c]),
                               vsplat(nd->plane[PLANE_HI_Y][c]), vsplat(nd->plane[PLANE_HI_Z][c]) };
        vfloat te, tx;
        box_slabs(r, box_sides_sign(b, r->ix, r->iy, r->iz), mode, &te, &tx);
        unsigned hit = vle_bits(te, tx, lanes);
        o.end[c] += vcompress_full(o.end[c], idx, hit);
    }
}

/* A group of m rays with m * nc <= W against the nc children of node f as ray/child pairs,
   one per lane (lane l: ray l / nc of the group, child l % nc), so that a small substream
   fills one operation instead of nc nearly empty ones; the same box formula, so each
   ray's hits and entry distances are those filter_group computes. The group's ray data
   (lanes = rays) is permuted to the pairs, the node's plane arrays to their children. */
static inline void filter_pairs(const wnode *nd, int nc, int m, vint idx, const box_ray *g,
                                child_streams o, box_mode mode)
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
    box_ray r = *g;
    if (mode.robust) {
        r.ox = vpermute(g->ox, ray); r.oy = vpermute(g->oy, ray); r.oz = vpermute(g->oz, ray);
    } else {
        r.oix = vpermute(g->oix, ray); r.oiy = vpermute(g->oiy, ray); r.oiz = vpermute(g->oiz, ray);
    }
    r.ix = vpermute(g->ix, ray); r.iy = vpermute(g->iy, ray); r.iz = vpermute(g->iz, ray);
    r.tnear = vpermute(g->tnear, ray); r.tfar = vpermute(g->tfar, ray);
    const box_bounds b = { vpermute(vload(nd->plane[PLANE_LO_X]), child), vpermute(vload(nd->plane[PLANE_LO_Y]), child),
                           vpermute(vload(nd->plane[PLANE_LO_Z]), child), vpermute(vload(nd->plane[PLANE_HI_X]), child),
                           vpermute(vload(nd->plane[PLANE_HI_Y]), child), vpermute(vload(nd->plane[PLANE_HI_Z]), child) };
    vfloat te, tx;
    box_slabs(&r, box_sides_signed(b, r.ix < 0.0f, r.iy < 0.0f, r.iz < 0.0f), mode, &te, &tx);
    const unsigned hit = vle_bits(te, tx, (unsigned)((1ull << np) - 1u));
    /* child c's lanes: c, c + nc, c + 2 nc, ... (its rays in group order) */
    unsigned lanes_c = 0;
    for (int k = 0; k < m; k++) lanes_c |= 1u << (k * nc);
    for (int c = 0; c < nc; c++, lanes_c <<= 1) {
        const unsigned h = hit & lanes_c;
        o.end[c] += vcompress_full(o.end[c], pidx, h);
    }
}

/* Filters in[0..n) against every child of nd: child c's survivors go to out + c*stride
   (stride >= n + RS_W), their count to cnt[c]. A group whose rays x children fit in W lanes (a small substream,
   or the last group of one) is tested as ray/child pairs (filter_pairs). */
static void filter_children(const stream_ws *w, const wnode *nd, int nc, const int32_t *in,
                            size_t n, int32_t *out, size_t stride, size_t *cnt, int robust, rs_stats *st)
{
    const vint iota = viota();
    int32_t *end[RS_W];
    for (int c = 0; c < nc; c++) end[c] = out + (size_t)c * stride;
    for (size_t i = 0; i < n; i += RS_W) {
        int m = n - i < (size_t)RS_W ? (int)(n - i) : RS_W;
        vmask lanes = iota < m;
        unsigned lane_bits = vmovemask(lanes);
        vint idx = vseli(lanes, vloadi(in + i), vspliti(in[i]));
        prefetch_records(w, in, i + RS_W, n); /* the next group */
        vfloat rf[REC_FLOATS]; /* the group's whole records, one vector per field */
        if (m == RS_W)
            load_records_at(w, in + i, rf);
        else
            load_records(w, rec_offsets(idx), rf);
        vfloat ix = rf[REC_IX], iy = rf[REC_IY], iz = rf[REC_IZ];
        vfloat tnear = rf[REC_TNEAR], tfar = rf[REC_TFAR];
        vfloat ox, oy, oz, oix, oiy, oiz;
        if (robust) {
            ox = rf[REC_OX]; oy = rf[REC_OY]; oz = rf[REC_OZ];
            oix = oiy = oiz = vsplat(0.0f);
        } else {
            oix = vgather(w->oix, idx); oiy = vgather(w->oiy, idx); oiz = vgather(w->oiz, idx);
            ox = oy = oz = vsplat(0.0f);
        }
        const box_ray g = { ox, oy, oz, ix, iy, iz, oix, oiy, oiz, tnear, tfar };
        const child_streams o = { end };
        /* the idle lanes copy lane 0's ray, so "every lane" is "every ray of the group" */
        const int nonneg = vall(tnear >= 0.0f);
        if (m * nc <= RS_W && nc > 1) {
            RS_FOLD_MODE(robust, nonneg, filter_pairs(nd, nc, m, idx, &g, o, (box_mode){ R_, N_ }));
            RS_COUNT(st, box_ops, 1);
            RS_COUNT(st, box_issued, RS_W);
            RS_COUNT(st, box_active, (size_t)nc * (size_t)m);
            continue;
        }
        RS_FOLD_MODE(robust, nonneg, filter_group(nd, nc, idx, lane_bits, &g, o, (box_mode){ R_, N_ }));
        RS_COUNT(st, box_ops, nc);
        RS_COUNT(st, box_issued, (size_t)nc * RS_W);
        RS_COUNT(st, box_active, (size_t)nc * (size_t)m);
    }
    for (int c = 0; c < nc; c++) cnt[c] = (size_t)(end[c] - (out + (size_t)c * stride));
}

#endif /* RS_TRACE_WIDE_FILTER_H */
