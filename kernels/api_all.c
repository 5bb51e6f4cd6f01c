/* The public entry points for every hit along the rays (closest and any hit: api.c):
 * rs_trace_all (caller-sized slots per ray), rs_trace_all_list (packed, sized by the
 * library), rs_trace_all_parts (the same records left in the threads' parts, for
 * rs_hit_parts_columns), rs_count_crossings and rs_points_inside. Each splits the rays into chunks of
 * 1,024 that the threads take dynamically and runs one all-hits walk on each
 * (trace/all.c over the binary tree, trace/all_wide.c over a wide tree: the same records). */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#ifdef _OPENMP
#include <omp.h>
#else
static int omp_get_thread_num(void) { return 0; }
#endif

#include "api.h"
#include "chunks.h"

/* Which all-hits walk runs: by stream filtering over the wide tree of a width (wide !=
   NULL, stream > 0: the wide kernel), one ray at a time over it (wide != NULL, stream 0:
   wide-packet), else over the binary tree; the same records every way (trace/all.c,
   all_wide.c, all_stream.c). */
typedef struct all_walk {
    const rs_node *nodes;
    const rs_wbvh *wide;
    unsigned width;
    int robust, mt, once;
    size_t stream; /* rays per stream of the stream walk */
} all_walk;

static void all_run(const all_walk *w, const rs_scene *s, const rs_rays *r, size_t b, size_t e, size_t max_hits,
                    rs_hit *hits, uint32_t *counts)
{
    if (!w->wide) { rs_all_hits_w1(s, w->nodes, r, b, e, max_hits, hits, counts, w->robust, w->mt, w->once); return; }
    if (w->stream) {
        void (*sf)(const rs_scene *, const rs_wbvh *, const rs_rays *, size_t, size_t, size_t, rs_hit *, uint32_t *,
                   int, int, int, size_t) = w->width == 4   ? rs_all_hits_stream_w4
                                            : w->width == 8 ? rs_all_hits_stream_w8
                                                            : rs_all_hits_stream_w16;
        sf(s, w->wide, r, b, e, max_hits, hits, counts, w->robust, w->mt, w->once, w->stream);
        return;
    }
    void (*fn)(const rs_scene *, const rs_wbvh *, const rs_rays *, size_t, size_t, size_t, rs_hit *, uint32_t *, int,
               int, int) = w->width == 4 ? rs_all_hits_wide_w4 : w->width == 8 ? rs_all_hits_wide_w8 : rs_all_hits_wide_w16;
    fn(s, w->wide, r, b, e, max_hits, hits, counts, w->robust, w->mt, w->once);
}

/* The all-hits walk on rays [b, e) of src (their records at hits + b * max_hits). */
static void all_chunk(const all_walk *w, const rs_scene *s, const ray_source *src, size_t b, size_t e,
                      size_t max_hits, rs_hit *hits, uint32_t *counts, float *buf)
{
    rs_rays tmp;
    size_t f;
    const rs_rays *r = source_chunk(src, b, e, buf, &tmp, &f);
    all_run(w, s, r, f, f + (e - b), max_hits, hits ? hits + (b - f) * max_hits : NULL, counts + b - f);
}

/* The options and flags of an all-hits call into the walk *w and the resolved options *o,
   with the walk's tree (built now if this is its first use: the wide kernels' over their
   tree, the others' over the binary tree). */
static rs_status all_setup(const rs_scene *s, size_t n, unsigned flags, const rs_options *opt, all_walk *w,
                           rs_options *o)
{
    rs_status st = rs_options_resolve(opt, o);
    if (st != RS_OK) return st;
    const int once = (flags & RS_ALL_EXACTLY_ONCE) != 0, mt = o->isect == RS_ISECT_MOLLER_TRUMBORE;
    if ((flags & ~RS_ALL_EXACTLY_ONCE) || (once && mt)) return RS_ERR_ARGUMENT;
    *w = (all_walk){ NULL, NULL, o->width, o->robust_bounds != 0, mt, once, 0 };
    if (s->tri_count > 0 && n > 0) {
        if (rs_kernel_is_wide(o->kernel)) w->wide = rs_scene_wide(s, o->width);
        if (!w->wide && !(w->nodes = rs_scene_binary(s))) return RS_ERR_NO_MEMORY;
        if (w->wide && o->kernel == RS_KERNEL_WIDE) w->stream = o->stream_size ? o->stream_size : s->info.stream_size;
    }
    return RS_OK;
}

/* Rays per chunk of the one-ray walks: the unit the threads take, the packet kernels'
   smallest chunk (chunks.h), as rs_trace_closest's for rays it transposes. */
enum { ALL_CHUNK = RS_CHUNK_QUANTUM };

/* The rays of a chunk the threads take: for the stream walk a stream, as rs_trace_closest
   splits a call (rs_stream_rays); else ALL_CHUNK. */
static size_t all_chunk_rays(const all_walk *w, size_t n, unsigned threads)
{
    if (!w->stream || n == 0) return ALL_CHUNK;
    return rs_stream_rays(n, w->stream, threads);
}

/* The all-hits walk over n rays, chunks (all_chunk_rays) over the threads. */
rs_status rs_all_hits_source(const rs_scene *s, const ray_source *src, size_t n, size_t max_hits, rs_hit *hits,
                             uint32_t *counts, unsigned flags, const rs_options *opt)
{
    if (!s || (n > 0 && (!source_ok(src) || !counts || (max_hits > 0 && !hits)))) return RS_ERR_ARGUMENT;
    if (max_hits > 0 && n > SIZE_MAX / max_hits / sizeof(rs_hit)) return RS_ERR_ARGUMENT;
    if (max_hits == 0) hits = NULL;
    rs_options o;
    all_walk w;
    rs_status st = all_setup(s, n, flags, opt, &w, &o);
    if (st != RS_OK) return st;
    const size_t chunk = all_chunk_rays(&w, n, o.threads);
    const int parallel = o.threads > 1 && n > chunk;
    float *buf;
    if (source_buffers(src, chunk, parallel ? o.threads : 1, &buf) != 0) return RS_ERR_NO_MEMORY;
    const long nchunks = (long)((n + chunk - 1) / chunk);
    /* the chunks over the threads (one thread: in order, on the calling thread) */
#pragma omp parallel num_threads(parallel ? o.threads : 1) if (parallel)
    {
        float *mine = buf ? buf + (size_t)omp_get_thread_num() * chunk * RS_SOURCE_FLOATS_PER_RAY : NULL;
#pragma omp for schedule(dynamic, 1)
        for (long c = 0; c < nchunks; c++) {
            size_t b = (size_t)c * chunk, e = b + chunk < n ? b + chunk : n;
            all_chunk(&w, s, src, b, e, max_hits, hits, counts, mine);
        }
    }
    free(buf);
    return RS_OK;
}

rs_status rs_trace_all(const rs_scene *s, const rs_rays *rays, size_t n, size_t max_hits, rs_hit *hits,
                       uint32_t *counts, unsigned flags, const rs_options *opt)
{
    if (!rays) return RS_ERR_ARGUMENT;
    const ray_source src = { rays, NULL, NULL };
    return rs_all_hits_source(s, &src, n, max_hits, hits, counts, flags, opt);
}

rs_status rs_count_crossings(const rs_scene *s, const rs_rays *rays, size_t n, uint32_t *counts, unsigned flags,
                             const rs_options *opt)
{
    return rs_trace_all(s, rays, n, 0, NULL, counts, flags, opt);
}

rs_status rs_points_inside(const rs_scene *s, const float *points, size_t n, uint8_t *inside, const rs_options *opt)
{
    if (!s || (n > 0 && (!points || !inside))) return RS_ERR_ARGUMENT;
    rs_options o;
    rs_status st = rs_options_resolve(opt, &o);
    if (st != RS_OK) return st;
    o.isect = RS_ISECT_WATERTIGHT;
    /* the rays from the points along +x, t in (0, inf]; their counts in blocks */
    static const float plus_x[3] = { 1.0f, 0.0f, 0.0f };
    const rs_ray_arrays r = { RS_REAL_FLOAT32, points, plus_x, 3 * sizeof(float), 0, NULL, NULL, 0, 0 };
    enum { BLOCK = 65536 };
    uint32_t *cnt = n ? malloc((size_t)(n < BLOCK ? n : BLOCK) * sizeof(uint32_t)) : NULL;
    if (n && !cnt) return RS_ERR_NO_MEMORY;
    for (size_t b = 0; b < n && st == RS_OK; b += BLOCK) {
        const size_t m = n - b < BLOCK ? n - b : BLOCK;
        /* block b of the points: the same arrays, shifted */
        rs_ray_arrays rb = r;
        rb.org = points + 3 * b;
        const ray_source sb = { NULL, &rb, NULL };
        st = rs_all_hits_source(s, &sb, m, 0, NULL, cnt, RS_ALL_EXACTLY_ONCE, &o);
        for (size_t i = 0; st == RS_OK && i < m; i++) inside[b + i] = (uint8_t)(cnt[i] & 1u);
    }
    free(cnt);
    return st;
}

/* rs_trace_all_list with a one-ray walk: slots per ray of a chunk's first walk; a ray with
   more hits (and room for more) is walked once more, alone, with room for all it keeps.
   The stream walk logs its hits and packs them itself (trace/all_stream.c). */
enum { LIST_SLOTS = 16 };

int rs_hit_buf_reserve(rs_hit_buf *b, size_t more)
{
    if (b->cap - b->size >= more) return 1;
    if (more > SIZE_MAX / sizeof(rs_hit) / 2 - b->size) return 0;
    size_t cap = b->cap ? b->cap : 4096;
    while (cap - b->size < more) cap *= 2;
    rs_hit *h = realloc(b->h, cap * sizeof(rs_hit));
    if (!h) return 0;
    b->h = h;
    b->cap = cap;
    return 1;
}

/* The records rays [b, e) keep: each ray's hits up to cap (min(counts[i], cap) each). */
static size_t kept_records(const uint32_t *counts, size_t b, size_t e, size_t cap)
{
    size_t k = 0;
    for (size_t i = b; i < e; i++) k += counts[i] < cap ? counts[i] : cap;
    return k;
}

/* Where one chunk's records are: rays [b, e) of the call, in thread `thread`'s buffer from
   `off`, `size` of them. */
typedef struct list_part {
    size_t b, e, off, size;
    int thread;
} list_part;

/* Every kept record of a call, as the threads left them (rs_hit_parts in raysift.h): the
   chunks in ray order, each chunk's records in its thread's buffer and, at place[c], where
   they begin in the packed list. */
struct rs_hit_parts {
    size_t n, max_hits, total, nchunks;
    int nthreads;
    rs_hit_buf *bufs; /* one per thread */
    list_part *parts; /* one per chunk */
    size_t *place;    /* one per chunk */
};

/* A thread's scratch for the one-ray walks: the first walk's slots and the second walk's
   (the stream walk needs none). */
typedef struct list_scratch {
    rs_hit *slots;      /* LIST_SLOTS per ray of an ALL_CHUNK chunk, allocated on first use */
    rs_hit *one;        /* one ray's, one_cap of them */
    size_t one_cap;
} list_scratch;

/* The rays of r from ray i on, as rays 0, 1, ... */
static rs_rays rays_from(const rs_rays *r, size_t i)
{
    return (rs_rays){ r->org_x + i, r->org_y + i, r->org_z + i, r->dir_x + i, r->dir_y + i, r->dir_z + i,
                      r->tnear + i, r->tfar + i };
}

/* The records of rays [b, e) of src appended to *out (0 when out of memory). */
static int list_chunk(const all_walk *w, const rs_scene *s, const ray_source *src, size_t b, size_t e,
                      size_t max_hits, uint32_t *counts, float *buf, list_scratch *sc, rs_hit_buf *out)
{
    rs_rays tmp;
    size_t f;
    const rs_rays *r = source_chunk(src, b, e, buf, &tmp, &f);
    const size_t m = e - b, slots = max_hits < LIST_SLOTS ? max_hits : LIST_SLOTS;
    const rs_rays chunk_rays = rays_from(r, f);
    if (w->wide && w->stream) { /* the stream walk packs its records itself */
        int (*lf)(const rs_scene *, const rs_wbvh *, const rs_rays *, size_t, size_t, size_t, uint32_t *, int, int,
                  int, size_t, rs_hit_buf *) = w->width == 4   ? rs_all_list_stream_w4
                                               : w->width == 8 ? rs_all_list_stream_w8
                                                               : rs_all_list_stream_w16;
        return lf(s, w->wide, &chunk_rays, 0, m, max_hits, counts + b, w->robust, w->mt, w->once, w->stream, out) == 0;
    }
    if (!sc->slots && !(sc->slots = malloc(ALL_CHUNK * slots * sizeof(rs_hit)))) return 0;
    all_run(w, s, &chunk_rays, 0, m, slots, sc->slots, counts + b);
    if (!rs_hit_buf_reserve(out, kept_records(counts, b, b + m, max_hits))) return 0;
    for (size_t j = 0; j < m; j++) {
        const size_t keep = counts[b + j] < max_hits ? counts[b + j] : max_hits;
        const rs_hit *from = sc->slots + j * slots;
        if (keep > slots) { /* more than the slots held: this ray alone, with room for keep */
            if (keep > sc->one_cap) {
                rs_hit *h = realloc(sc->one, keep * sizeof(rs_hit));
                if (!h) return 0;
                sc->one = h;
                sc->one_cap = keep;
            }
            const rs_rays one = rays_from(r, f + j);
            uint32_t again;
            all_run(w, s, &one, 0, 1, keep, sc->one, &again);
            from = sc->one;
        }
        memcpy(out->h + out->size, from, keep * sizeof(rs_hit));
        out->size += keep;
    }
    return 1;
}

void rs_hit_parts_free(rs_hit_parts *p)
{
    if (!p) return;
    for (int t = 0; p->bufs && t < p->nthreads; t++) free(p->bufs[t].h);
    free(p->bufs);
    free(p->parts);
    free(p->place);
    free(p);
}

size_t rs_hit_parts_size(const rs_hit_parts *p) { return p ? p->total : 0; }

/* The all-hits walk of rays [0, n) of src, every chunk's kept records left in its
   thread's buffer (*out: NULL on any error). */
static rs_status all_parts(const rs_scene *s, const ray_source *src, size_t n, size_t max_hits, uint32_t *counts,
                           unsigned flags, const rs_options *opt, rs_hit_parts **out)
{
    *out = NULL;
    if (!s || max_hits == 0 || (n > 0 && (!source_ok(src) || !counts))) return RS_ERR_ARGUMENT;
    rs_options o;
    all_walk w;
    rs_status st = all_setup(s, n, flags, opt, &w, &o);
    if (st != RS_OK) return st;
    const size_t chunk = all_chunk_rays(&w, n, o.threads);
    const int parallel = o.threads > 1 && n > chunk;
    const int nthreads = parallel ? (int)o.threads : 1;
    const size_t nchunks = (n + chunk - 1) / chunk;
    rs_hit_parts *p = calloc(1, sizeof *p);
    float *buf = NULL;
    if (!p) return RS_ERR_NO_MEMORY;
    *p = (rs_hit_parts){ n, max_hits, 0, nchunks, nthreads, calloc((size_t)nthreads, sizeof(rs_hit_buf)),
                         calloc(nchunks ? nchunks : 1, sizeof(list_part)),
                         malloc((nchunks ? nchunks : 1) * sizeof(size_t)) };
    if (!p->bufs || !p->parts || !p->place || source_buffers(src, chunk, (size_t)nthreads, &buf) != 0) {
        rs_hit_parts_free(p);
        return RS_ERR_NO_MEMORY;
    }
    int failed = 0;
    /* the chunks over the threads, each appending to its own buffer */
#pragma omp parallel num_threads(nthreads) if (parallel)
    {
        const int t = omp_get_thread_num();
        float *mine = buf ? buf + (size_t)t * chunk * RS_SOURCE_FLOATS_PER_RAY : NULL;
        list_scratch sc = { NULL, NULL, 0 };
#pragma omp for schedule(dynamic, 1)
        for (long c = 0; c < (long)nchunks; c++) {
            int stop;
#pragma omp atomic read
            stop = failed;
            if (stop) continue;
            const size_t b = (size_t)c * chunk, e = b + chunk < n ? b + chunk : n;
            p->parts[c] = (list_part){ b, e, p->bufs[t].size, 0, t };
            if (!list_chunk(&w, s, src, b, e, max_hits, counts, mine, &sc, &p->bufs[t])) {
#pragma omp atomic write
                failed = 1;
            }
            p->parts[c].size = p->bufs[t].size - p->parts[c].off;
        }
        free(sc.slots);
        free(sc.one);
    }
    free(buf);
    if (failed) {
        rs_hit_parts_free(p);
        return RS_ERR_NO_MEMORY;
    }
    for (size_t c = 0; c < nchunks; c++) {
        p->place[c] = p->total;
        p->total += p->parts[c].size;
    }
    *out = p;
    return RS_OK;
}

/* Whether a pass over the parts' records (gather, columns) runs over the threads. */
static int parts_parallel(const rs_hit_parts *p, unsigned threads)
{
    return threads > 1 && p->total > 65536 && p->nchunks > 1;
}

static rs_status all_list(const rs_scene *s, const ray_source *src, size_t n, size_t max_hits, uint32_t *counts,
                          unsigned flags, const rs_options *opt, rs_hit_list *out)
{
    if (out) *out = (rs_hit_list){ NULL, 0 };
    if (!out) return RS_ERR_ARGUMENT;
    rs_hit_parts *p;
    rs_status st = all_parts(s, src, n, max_hits, counts, flags, opt, &p);
    if (st != RS_OK || n == 0) {
        rs_hit_parts_free(p);
        return st;
    }
    /* the parts gathered in ray order, over the threads */
    rs_hit *all = NULL;
    if (p->total > 0 && !(all = rs_big_alloc(p->total * sizeof(rs_hit)))) {
        rs_hit_parts_free(p);
        return RS_ERR_NO_MEMORY;
    }
    const int par = parts_parallel(p, (unsigned)p->nthreads);
#pragma omp parallel for num_threads(par ? p->nthreads : 1) if (par) schedule(dynamic, 1)
    for (long c = 0; c < (long)p->nchunks; c++) {
        const list_part *q = &p->parts[c];
        if (q->size) memcpy(all + p->place[c], p->bufs[q->thread].h + q->off, q->size * sizeof(rs_hit));
    }
    *out = (rs_hit_list){ all, p->total };
    rs_hit_parts_free(p);
    return RS_OK;
}

/* Columns of the records h[0..m) of rays [rb, re) (their kept counts min(counts[i], mh)),
   written from index `at` on: rs_hit_list_columns' and rs_hit_parts_columns' one pass. */
static void write_columns(const rs_hit *h, size_t m, size_t at, const uint32_t *counts, size_t rb, size_t re,
                          size_t mh, int64_t *ray, float *t, float *u, float *v, int64_t *prim)
{
    if (ray) {
        size_t k = at;
        for (size_t i = rb; i < re; i++) {
            const size_t c = counts[i] < mh ? counts[i] : mh;
            for (size_t j = 0; j < c; j++) ray[k + j] = (int64_t)i;
            k += c;
        }
    }
    /* one loop per column: each a contiguous stream of writes */
    if (t) for (size_t k = 0; k < m; k++) t[at + k] = h[k].t;
    if (u) for (size_t k = 0; k < m; k++) u[at + k] = h[k].u;
    if (v) for (size_t k = 0; k < m; k++) v[at + k] = h[k].v;
    if (prim) for (size_t k = 0; k < m; k++) prim[at + k] = (int64_t)h[k].prim;
}

rs_status rs_trace_all_list(const rs_scene *s, const rs_rays *rays, size_t n, size_t max_hits, uint32_t *counts,
                            unsigned flags, const rs_options *opt, rs_hit_list *out)
{
    if (!rays) {
        if (out) *out = (rs_hit_list){ NULL, 0 };
        return RS_ERR_ARGUMENT;
    }
    const ray_source src = { rays, NULL, NULL };
    return all_list(s, &src, n, max_hits, counts, flags, opt, out);
}

rs_status rs_trace_all_list_arrays(const rs_scene *s, const rs_ray_arrays *r, size_t n, size_t max_hits,
                                   uint32_t *counts, unsigned flags, const rs_options *opt, rs_hit_list *out)
{
    return rs_trace_all_list_arrays_shifted(s, r, NULL, n, max_hits, counts, flags, opt, out);
}

rs_status rs_trace_all_list_arrays_shifted(const rs_scene *s, const rs_ray_arrays *r, const double *shift, size_t n,
                                           size_t max_hits, uint32_t *counts, unsigned flags, const rs_options *opt,
                                           rs_hit_list *out)
{
    if (!rs_arrays_ok(r, shift)) {
        if (out) *out = (rs_hit_list){ NULL, 0 };
        return RS_ERR_ARGUMENT;
    }
    const ray_source src = { NULL, r, shift };
    return all_list(s, &src, n, max_hits, counts, flags, opt, out);
}

rs_status rs_trace_all_parts(const rs_scene *s, const rs_ray_arrays *r, const double *shift, size_t n,
                             size_t max_hits, uint32_t *counts, unsigned flags, const rs_options *opt,
                             rs_hit_parts **out)
{
    if (!out) return RS_ERR_ARGUMENT;
    *out = NULL;
    if (!rs_arrays_ok(r, shift)) return RS_ERR_ARGUMENT;
    const ray_source src = { NULL, r, shift };
    return all_parts(s, &src, n, max_hits, counts, flags, opt, out);
}

rs_status rs_hit_parts_columns(const rs_hit_parts *p, const uint32_t *counts, int64_t *ray, float *t, float *u,
                               float *v, int64_t *prim, const rs_options *opt)
{
    if (!p || (p->n > 0 && !counts)) return RS_ERR_ARGUMENT;
    rs_options o;
    rs_status st = rs_options_resolve(opt, &o);
    if (st != RS_OK) return st;
    /* counts must describe the parts: each chunk's kept records its part's size */
    const size_t mh = p->max_hits;
    for (size_t c = 0; c < p->nchunks; c++)
        if (kept_records(counts, p->parts[c].b, p->parts[c].e, mh) != p->parts[c].size) return RS_ERR_ARGUMENT;
    const int par = parts_parallel(p, o.threads);
#pragma omp parallel for num_threads(par ? o.threads : 1) if (par) schedule(dynamic, 1)
    for (long c = 0; c < (long)p->nchunks; c++) {
        const list_part *q = &p->parts[c];
        const size_t at = p->place[c], m = q->size;
        write_columns(m ? p->bufs[q->thread].h + q->off : NULL, m, at, counts, q->b, q->e, mh, ray, t, u, v, prim);
    }
    return RS_OK;
}

void rs_hit_list_free(rs_hit_list *list)
{
    if (!list) return;
    free(list->hits);
    *list = (rs_hit_list){ NULL, 0 };
}

rs_status rs_hit_list_columns(const rs_hit_list *list, const uint32_t *counts, size_t n, size_t max_hits,
                              int64_t *ray, float *t, float *u, float *v, int64_t *prim, const rs_options *opt)
{
    if (!list || (n > 0 && !counts) || (list->size > 0 && !list->hits)) return RS_ERR_ARGUMENT;
    rs_options o;
    rs_status st = rs_options_resolve(opt, &o);
    if (st != RS_OK) return st;
    /* where each block of rays' records begin: the check that counts describe the list,
       and each thread's share (blocks of rays, so that the ray column needs no search) */
    enum { BLOCK = 4096 };
    const size_t nblocks = (n + BLOCK - 1) / BLOCK;
    size_t *at = malloc((nblocks + 1) * sizeof *at);
    if (!at) return RS_ERR_NO_MEMORY;
    size_t total = 0;
    for (size_t b = 0; b < nblocks; b++) {
        at[b] = total;
        total += kept_records(counts, b * BLOCK, (b + 1) * BLOCK < n ? (b + 1) * BLOCK : n, max_hits);
    }
    at[nblocks] = total;
    if (total != list->size) {
        free(at);
        return RS_ERR_ARGUMENT;
    }
    const rs_hit *h = list->hits;
    const int parallel = o.threads > 1 && total > 65536;
#pragma omp parallel for num_threads(parallel ? o.threads : 1) if (parallel) schedule(static)
    for (long b = 0; b < (long)nblocks; b++) {
        const size_t rb = (size_t)b * BLOCK, re = rb + BLOCK < n ? rb + BLOCK : n;
        write_columns(h ? h + at[b] : NULL, at[b + 1] - at[b], at[b], counts, rb, re, max_hits, ray, t, u, v, prim);
    }
    free(at);
    return RS_OK;
}
