/* The public trace entry points: validate arguments, resolve options, split the rays
 * over OpenMP threads when asked, and dispatch to a kernel (and to its counting variant
 * when the caller wants statistics). */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#ifdef _OPENMP
#include <omp.h>
#else
static int omp_get_thread_num(void) { return 0; }
#endif

#include "kernels.h"
#include "ray_source.h"

void rs_options_default(rs_options *opt)
{
    opt->isect = RS_ISECT_WATERTIGHT;
    opt->robust_bounds = 1;
    opt->kernel = RS_KERNEL_WIDE;
    /* 16 lanes where the library was built for AVX-512, else 8 (docs/performance.md) */
#ifdef __AVX512F__
    opt->width = 16;
#else
    opt->width = 8;
#endif
    opt->stream_size = 0; /* the scene's choice */
    opt->threads = 1;
    opt->stats = NULL;
    opt->single_below = 0;
}

/* One kernel at one width: [closest/any][plain/stats], from the list in kernels.h. */
typedef struct kernel_set {
    const char *kind;
    unsigned width;
    rs_kernel_fn fn[2][2];
} kernel_set;

#define RS_KERNEL_SET_(kind, W)                                                                   \
    { #kind, W, { { RS_KERNEL_SYM(kind, W, closest, ), RS_KERNEL_SYM(kind, W, closest, s) },     \
                  { RS_KERNEL_SYM(kind, W, any, ), RS_KERNEL_SYM(kind, W, any, s) } } },
static const kernel_set kernel_sets[] = { RS_KERNEL_LIST(RS_KERNEL_SET_) };

/* The set of kind at width w (the scalar kernel at any width), or NULL. */
static const kernel_set *find_set(const char *kind, unsigned w)
{
    for (size_t i = 0; i < sizeof kernel_sets / sizeof *kernel_sets; i++)
        if (strcmp(kernel_sets[i].kind, kind) == 0 && (kernel_sets[i].width == w || kernel_sets[i].width == 1))
            return &kernel_sets[i];
    return NULL;
}

/* Adds a thread's counters to the caller's, atomically (no lock, no shared symbol). */
static void add_stats(rs_stats *to, const rs_stats *from)
{
    uint64_t *a = (uint64_t *)to;
    const uint64_t *b = (const uint64_t *)from;
    for (size_t i = 0; i < sizeof(rs_stats) / sizeof(uint64_t); i++) {
#pragma omp atomic
        a[i] += b[i];
    }
}

/* The caller's options (NULL: defaults) into *o and the kernel set they name into *ks;
   RS_ERR_ARGUMENT if they name an unknown kernel, test or width. */
static rs_status resolve(const rs_options *opt, rs_options *o, const kernel_set **ks)
{
    rs_options_default(o);
    if (opt) *o = *opt;
    if ((o->isect != RS_ISECT_WATERTIGHT && o->isect != RS_ISECT_MOLLER_TRUMBORE) ||
        (o->width != 4 && o->width != 8 && o->width != 16))
        return RS_ERR_ARGUMENT;
    const char *kind;
    switch (o->kernel) {
    case RS_KERNEL_SCALAR: kind = "scalar"; break;
    case RS_KERNEL_STREAM: kind = "stream"; break;
    case RS_KERNEL_PACKET: kind = "packet"; break;
    case RS_KERNEL_WIDE: kind = "wide"; break;
    case RS_KERNEL_WIDE_PACKET: kind = "wide_packet"; break;
    default: return RS_ERR_ARGUMENT;
    }
    *ks = find_set(kind, o->width);
    return *ks ? RS_OK : RS_ERR_ARGUMENT;
}

static int wide_kind(rs_kernel k) { return k == RS_KERNEL_WIDE || k == RS_KERNEL_WIDE_PACKET; }

rs_status rs_scene_prepare(const rs_scene *s, const rs_options *opt)
{
    rs_options o;
    const kernel_set *ks;
    if (!s) return RS_ERR_ARGUMENT;
    rs_status st = resolve(opt, &o, &ks);
    if (st != RS_OK) return st;
    if (s->tri_count == 0) return RS_OK;
    if (wide_kind(o.kernel)) return rs_scene_wide(s, o.width) ? RS_OK : RS_ERR_NO_MEMORY;
    return rs_scene_binary(s) ? RS_OK : RS_ERR_NO_MEMORY;
}

/* 1 when every array of r is there. */
static int rays_ok(const rs_rays *r)
{
    return r && r->org_x && r->org_y && r->org_z && r->dir_x && r->dir_y && r->dir_z && r->tnear && r->tfar;
}

/* 1 when the rays of src can be read. */
static int source_ok(const ray_source *src)
{
    if (src->soa) return rays_ok(src->soa);
    return src->arrays->org && src->arrays->dir;
}

/* Workspace for a source's chunks: none for SoA rays, else one chunk's SoA arrays per
   thread (ray_source.h). 0, or -1 when out of memory. */
static int source_buffers(const ray_source *src, size_t chunk, size_t threads, float **buf)
{
    *buf = NULL;
    if (src->soa) return 0;
    *buf = malloc(chunk * threads * RS_SOURCE_FLOATS_PER_RAY * sizeof(float));
    return *buf ? 0 : -1;
}

/* Rays [b, e) of src as SoA arrays: src's own, where ray b is *first = b, or the chunk
   transposed into buf (*tmp), where it is *first = 0. */
static const rs_rays *source_chunk(const ray_source *src, size_t b, size_t e, float *buf, rs_rays *tmp, size_t *first)
{
    if (src->soa) { *first = b; return src->soa; }
    source_transpose(src->arrays, b, e - b, buf, tmp);
    *first = 0;
    return tmp;
}

/* Kernel fn on rays [b, e) of src (their hits at hits + b). */
static void run_chunk(rs_kernel_fn fn, const rs_scene *s, const ray_source *src, size_t b, size_t e, rs_hit *hits,
                      const rs_trace_cfg *cfg, rs_stats *st, float *buf)
{
    rs_rays tmp;
    size_t f;
    const rs_rays *r = source_chunk(src, b, e, buf, &tmp, &f);
    fn(s, r, f, f + (e - b), hits + b - f, cfg, st);
}

static rs_status trace(const rs_scene *s, const ray_source *src, size_t n, rs_hit *hits,
                       const rs_options *opt, int any)
{
    if (!s || (n > 0 && (!hits || !source_ok(src)))) return RS_ERR_ARGUMENT;
    rs_options o;
    const kernel_set *ks;
    rs_status status = resolve(opt, &o, &ks);
    if (status != RS_OK) return status;
    /* the n rays in streams of equal size (the last up to one ray per stream shorter), as
       few as stream_size allows, their number rounded up to a multiple of the threads,
       which take whole streams: full streams and a short last one left a thread idle at
       the end (docs/performance.md). Only ties between triangles can depend on it. */
    const size_t max_stream = o.stream_size ? o.stream_size : s->info.stream_size;
    const size_t nthreads = o.threads > 1 ? o.threads : 1;
    size_t nstreams = n > 0 ? (n - 1) / max_stream + 1 : 1;
    nstreams = (nstreams + nthreads - 1) / nthreads * nthreads;
    rs_trace_cfg cfg = { (int)o.isect, o.robust_bounds != 0, (n + nstreams - 1) / nstreams,
                         o.single_below ? o.single_below : RS_SINGLE_BELOW_DEFAULT, NULL, NULL };
    if (cfg.stream_size == 0) cfg.stream_size = 1;
    /* the kernel's tree, built now if this is its first call (scene_trees.c) */
    if (s->tri_count > 0) {
        if (wide_kind(o.kernel)) {
            cfg.wide = rs_scene_wide(s, o.width);
            /* no memory for the wide tree: the binary kernels give the same answers */
            if (!cfg.wide) ks = find_set(o.kernel == RS_KERNEL_WIDE ? "stream" : "packet", o.width);
        }
        if (!cfg.wide && !(cfg.nodes = rs_scene_binary(s))) return RS_ERR_NO_MEMORY;
    }
    rs_kernel_fn fn = ks->fn[any ? 1 : 0][o.stats ? 1 : 0];
    /* Chunks: whole streams for the stream kernel, 1024 rays (a multiple of every packet
       width, so packets never straddle chunks) otherwise. SoA rays on one thread go in
       one call (the kernel splits them the same way); other sources a chunk at a time. */
    size_t chunk = o.kernel == RS_KERNEL_STREAM || o.kernel == RS_KERNEL_WIDE ? cfg.stream_size : 1024;
    const int parallel = o.threads > 1 && n > chunk;
    if (chunk > n) chunk = n > 0 ? n : 1;
    float *buf;
    if (source_buffers(src, chunk, parallel ? o.threads : 1, &buf) != 0) return RS_ERR_NO_MEMORY;
    const long nchunks = (long)((n + chunk - 1) / chunk);
    if (!parallel && src->soa) {
        fn(s, src->soa, 0, n, hits, &cfg, o.stats);
    } else { /* the chunks over the threads (one thread: in order, on the calling thread) */
#pragma omp parallel num_threads(parallel ? o.threads : 1) if (parallel)
        {
            rs_stats local;
            memset(&local, 0, sizeof local);
            float *mine = buf ? buf + (size_t)omp_get_thread_num() * chunk * RS_SOURCE_FLOATS_PER_RAY : NULL;
#pragma omp for schedule(dynamic, 1)
            for (long c = 0; c < nchunks; c++) {
                size_t b = (size_t)c * chunk, e = b + chunk < n ? b + chunk : n;
                run_chunk(fn, s, src, b, e, hits, &cfg, o.stats ? &local : NULL, mine);
            }
            if (o.stats) add_stats(o.stats, &local);
        }
    }
    free(buf);
    return RS_OK;
}

rs_status rs_trace_closest(const rs_scene *s, const rs_rays *rays, size_t n, rs_hit *hits,
                           const rs_options *opt)
{
    if (!rays) return RS_ERR_ARGUMENT;
    const ray_source src = { rays, NULL };
    return trace(s, &src, n, hits, opt, 0);
}

rs_status rs_trace_any(const rs_scene *s, const rs_rays *rays, size_t n, rs_hit *hits,
                       const rs_options *opt)
{
    if (!rays) return RS_ERR_ARGUMENT;
    const ray_source src = { rays, NULL };
    return trace(s, &src, n, hits, opt, 1);
}

/* Which all-hits walk runs: over the wide tree of a width (wide != NULL), else over the
   binary tree; the same records either way (trace/all_wide.c). */
typedef struct all_walk {
    const rs_node *nodes;
    const rs_wbvh *wide;
    unsigned width;
    int robust, mt, once;
} all_walk;

static void all_run(const all_walk *w, const rs_scene *s, const rs_rays *r, size_t b, size_t e, size_t max_hits,
                    rs_hit *hits, uint32_t *counts)
{
    if (!w->wide) { rs_all_hits_w1(s, w->nodes, r, b, e, max_hits, hits, counts, w->robust, w->mt, w->once); return; }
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

/* The all-hits walk over n rays, chunks of 1,024 rays over the threads. */
static rs_status all_hits(const rs_scene *s, const ray_source *src, size_t n, size_t max_hits, rs_hit *hits,
                          uint32_t *counts, unsigned flags, const rs_options *opt)
{
    if (!s || (n > 0 && (!source_ok(src) || !counts || (max_hits > 0 && !hits)))) return RS_ERR_ARGUMENT;
    if (max_hits > 0 && n > SIZE_MAX / max_hits / sizeof(rs_hit)) return RS_ERR_ARGUMENT;
    if (max_hits == 0) hits = NULL;
    rs_options o;
    const kernel_set *ks;
    rs_status st = resolve(opt, &o, &ks);
    if (st != RS_OK) return st;
    const int once = (flags & RS_ALL_EXACTLY_ONCE) != 0, mt = o.isect == RS_ISECT_MOLLER_TRUMBORE;
    if ((flags & ~RS_ALL_EXACTLY_ONCE) || (once && mt)) return RS_ERR_ARGUMENT;
    /* the wide kernels' walk over their tree (built now if this is its first use), the
       other kernels' over the binary tree */
    all_walk w = { NULL, NULL, o.width, o.robust_bounds != 0, mt, once };
    if (s->tri_count > 0 && n > 0) {
        if (wide_kind(o.kernel)) w.wide = rs_scene_wide(s, o.width);
        if (!w.wide && !(w.nodes = rs_scene_binary(s))) return RS_ERR_NO_MEMORY;
    }
    const size_t chunk = 1024;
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
    const ray_source src = { rays, NULL };
    return all_hits(s, &src, n, max_hits, hits, counts, flags, opt);
}

rs_status rs_count_crossings(const rs_scene *s, const rs_rays *rays, size_t n, uint32_t *counts, unsigned flags,
                             const rs_options *opt)
{
    return rs_trace_all(s, rays, n, 0, NULL, counts, flags, opt);
}

rs_status rs_trace_arrays(const rs_scene *s, const rs_ray_arrays *r, size_t n, rs_query query, size_t max_hits,
                          rs_hit *hits, uint32_t *counts, unsigned flags, const rs_options *opt)
{
    if (!r || (r->type != RS_REAL_FLOAT32 && r->type != RS_REAL_FLOAT64)) return RS_ERR_ARGUMENT;
    const ray_source src = { NULL, r };
    switch (query) {
    case RS_QUERY_CLOSEST: return trace(s, &src, n, hits, opt, 0);
    case RS_QUERY_ANY: return trace(s, &src, n, hits, opt, 1);
    case RS_QUERY_ALL: return all_hits(s, &src, n, max_hits, hits, counts, flags, opt);
    }
    return RS_ERR_ARGUMENT;
}

rs_status rs_points_inside(const rs_scene *s, const float *points, size_t n, uint8_t *inside, const rs_options *opt)
{
    if (!s || (n > 0 && (!points || !inside))) return RS_ERR_ARGUMENT;
    rs_options o;
    const kernel_set *ks;
    rs_status st = resolve(opt, &o, &ks);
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
        const ray_source sb = { NULL, &rb };
        st = all_hits(s, &sb, m, 0, NULL, cnt, RS_ALL_EXACTLY_ONCE, &o);
        for (size_t i = 0; st == RS_OK && i < m; i++) inside[b + i] = (uint8_t)(cnt[i] & 1u);
    }
    free(cnt);
    return st;
}
