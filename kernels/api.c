/* The public trace entry points for closest and any hit (every hit: api_all.c): validate
 * arguments, resolve options, split the rays over OpenMP threads when asked, and dispatch
 * to a kernel (and to its counting variant when the caller wants statistics). */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#ifdef _OPENMP
#include <omp.h>
#else
static int omp_get_thread_num(void) { return 0; }
static int omp_get_num_threads(void) { return 1; }
#endif

#include "api.h"
#include "chunks.h"
#include "share.h"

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

rs_status rs_options_resolve(const rs_options *opt, rs_options *o)
{
    const kernel_set *ks;
    return resolve(opt, o, &ks);
}

rs_status rs_scene_prepare(const rs_scene *s, const rs_options *opt)
{
    rs_options o;
    const kernel_set *ks;
    if (!s) return RS_ERR_ARGUMENT;
    rs_status st = resolve(opt, &o, &ks);
    if (st != RS_OK) return st;
    if (s->tri_count == 0) return RS_OK;
    if (rs_kernel_is_wide(o.kernel)) return rs_scene_wide(s, o.width) ? RS_OK : RS_ERR_NO_MEMORY;
    return rs_scene_binary(s) ? RS_OK : RS_ERR_NO_MEMORY;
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
    /* only an any-hit record (which triangle is found first) can depend on the streams
       (rs_stream_rays), and only where a kernel's visit order depends on the rays it
       travels with (the binary stream kernel, the wide kernel's single-ray phase): closest
       hit goes by the tie rule (triangle_test.h) */
    const size_t max_stream = o.stream_size ? o.stream_size : s->info.stream_size;
    rs_trace_cfg cfg = { (int)o.isect, o.robust_bounds != 0, rs_stream_rays(n, max_stream, o.threads),
                         o.single_below ? o.single_below : RS_SINGLE_BELOW_DEFAULT, NULL, NULL, NULL };
    /* the kernel's tree, built now if this is its first call (scene_trees.c) */
    if (s->tri_count > 0) {
        if (rs_kernel_is_wide(o.kernel)) {
            cfg.wide = rs_scene_wide(s, o.width);
            /* no memory for the wide tree: the binary kernels give the same answers */
            if (!cfg.wide) ks = find_set(o.kernel == RS_KERNEL_WIDE ? "stream" : "packet", o.width);
        }
        if (!cfg.wide && !(cfg.nodes = rs_scene_binary(s))) return RS_ERR_NO_MEMORY;
    }
    rs_kernel_fn fn = ks->fn[any ? 1 : 0][o.stats ? 1 : 0];
    /* Chunks: whole streams for the stream kernels; for the packet kernels on SoA rays a
       share of the threads' (rs_packet_chunk), on other sources RS_CHUNK_QUANTUM rays, as
       before (each chunk is transposed into its thread's buffer first; not measured with
       longer chunks). SoA rays on one thread go in one call (the kernel splits them the
       same way); other sources a chunk at a time. */
    const int streams = o.kernel == RS_KERNEL_STREAM || o.kernel == RS_KERNEL_WIDE;
    size_t chunk = streams ? cfg.stream_size : src->soa ? rs_packet_chunk(n, o.threads) : RS_CHUNK_QUANTUM;
    const int parallel = o.threads > 1 && n > chunk;
    if (chunk > n) chunk = n > 0 ? n : 1;
    float *buf;
    if (source_buffers(src, chunk, parallel ? o.threads : 1, &buf) != 0) return RS_ERR_NO_MEMORY;
    const long nchunks = (long)((n + chunk - 1) / chunk);
    /* several threads on the wide kernel: a thread out of streams takes over part of
       another's (share.h); the streams' buffers stay until the team ends. Any hit only
       without the single-ray phase: a ray's any-hit record is the first hit in the order
       it meets its visits, which a gift keeps, but a substream that a gift shortened
       would go one ray at a time (nearest first) sooner. Not with counters: a gift's
       substreams are split where the timing decides, and the counters of a call are a
       function of its rays and options (as its records are) */
    rs_share share;
    if (parallel && o.kernel == RS_KERNEL_WIDE && cfg.wide && (!any || cfg.single_below <= 1) && !o.stats)
        cfg.share = &share;
    if (!parallel && src->soa) {
        fn(s, src->soa, 0, n, hits, &cfg, o.stats);
    } else { /* the chunks over the threads (one thread: in order, on the calling thread) */
#pragma omp parallel num_threads(parallel ? o.threads : 1) if (parallel)
        {
            rs_stats local;
            memset(&local, 0, sizeof local);
            float *mine = buf ? buf + (size_t)omp_get_thread_num() * chunk * RS_SOURCE_FLOATS_PER_RAY : NULL;
            if (cfg.share) {
#pragma omp single
                rs_share_init(cfg.share, omp_get_num_threads()); /* the team as it is */
            }
#pragma omp for schedule(dynamic, 1) nowait
            for (long c = 0; c < nchunks; c++) {
                size_t b = (size_t)c * chunk, e = b + chunk < n ? b + chunk : n;
                run_chunk(fn, s, src, b, e, hits, &cfg, o.stats ? &local : NULL, mine);
            }
            if (cfg.share) rs_share_help(cfg.share, o.stats ? &local : NULL);
            if (o.stats) add_stats(o.stats, &local);
        }
    }
    if (cfg.share) rs_share_free(cfg.share);
    free(buf);
    return RS_OK;
}

rs_status rs_trace_closest(const rs_scene *s, const rs_rays *rays, size_t n, rs_hit *hits,
                           const rs_options *opt)
{
    if (!rays) return RS_ERR_ARGUMENT;
    const ray_source src = { rays, NULL, NULL };
    return trace(s, &src, n, hits, opt, 0);
}

rs_status rs_trace_any(const rs_scene *s, const rs_rays *rays, size_t n, rs_hit *hits,
                       const rs_options *opt)
{
    if (!rays) return RS_ERR_ARGUMENT;
    const ray_source src = { rays, NULL, NULL };
    return trace(s, &src, n, hits, opt, 1);
}

rs_status rs_trace_arrays(const rs_scene *s, const rs_ray_arrays *r, size_t n, rs_query query, size_t max_hits,
                          rs_hit *hits, uint32_t *counts, unsigned flags, const rs_options *opt)
{
    return rs_trace_arrays_shifted(s, r, NULL, n, query, max_hits, hits, counts, flags, opt);
}

rs_status rs_trace_arrays_shifted(const rs_scene *s, const rs_ray_arrays *r, const double *shift, size_t n,
                                  rs_query query, size_t max_hits, rs_hit *hits, uint32_t *counts, unsigned flags,
                                  const rs_options *opt)
{
    if (!rs_arrays_ok(r, shift)) return RS_ERR_ARGUMENT;
    const ray_source src = { NULL, r, shift };
    switch (query) {
    case RS_QUERY_CLOSEST: return trace(s, &src, n, hits, opt, 0);
    case RS_QUERY_ANY: return trace(s, &src, n, hits, opt, 1);
    case RS_QUERY_ALL: return rs_all_hits_source(s, &src, n, max_hits, hits, counts, flags, opt);
    }
    return RS_ERR_ARGUMENT;
}
