/* raysift: SIMD ray stream tracing.
 *
 * How to use (five lines):
 *   rs_scene *s; rs_scene_create(&(rs_mesh){verts, nverts, idx, ntris}, NULL, &s);
 *   rs_rays r = { ox, oy, oz, dx, dy, dz, tnear, tfar };     // SoA, any length n
 *   rs_trace_closest(s, &r, n, hits, NULL);                  // NULL options: defaults
 *   ... hits[i].prim, hits[i].t, hits[i].u, hits[i].v ...
 *   rs_scene_destroy(s);
 *
 * Conventions (shared with Embree 3, see docs/design.md):
 *   - prim is the triangle's index in the order given to rs_scene_create; RS_INVALID on a miss.
 *   - hit point = (1-u-v)*v0 + u*v1 + v*v2.
 *   - both faces of a triangle are hit; a hit needs tnear < t <= tfar.
 *   - a miss writes t = +inf, u = v = 0, prim = RS_INVALID.
 *   - invalid rays (NaN anywhere, Inf in origin or direction, zero direction, NaN or +Inf tnear)
 *     are misses; they cost O(1) and never disturb the other rays of the stream.
 * The header is C11 and also compiles as C++.
 */
#ifndef RAYSIFT_H
#define RAYSIFT_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define RAYSIFT_VERSION "0.3.0"

/* Marks the library's exported functions: the library is built with hidden visibility,
   so its shared object exports these and nothing else. */
#if defined(__GNUC__) || defined(__clang__)
#define RS_API __attribute__((visibility("default")))
#else
#define RS_API
#endif

/* prim value of a miss. */
#define RS_INVALID 0xFFFFFFFFu

/* Status codes returned by functions that can fail. */
typedef enum rs_status {
    RS_OK = 0,
    RS_ERR_ARGUMENT = 1,  /* a NULL pointer or a count out of range */
    RS_ERR_NO_MEMORY = 2, /* an allocation failed */
    RS_ERR_TOO_LARGE = 3  /* more triangles or vertices than the 32-bit indices can address */
} rs_status;

/* Returns a static, human-readable description of a status code (never NULL). */
RS_API const char *rs_status_string(rs_status status);

/* A triangle mesh as the caller holds it: positions xyz packed, 3 indices per triangle.
   Triangles whose indices are out of range or whose vertices are NaN, Inf or larger in
   magnitude than RS_MAX_COORD are dropped (never hit) and counted in rs_scene_info. */
typedef struct rs_mesh {
    const float *positions;    /* 3 * vertex_count floats */
    size_t vertex_count;
    const uint32_t *indices;   /* 3 * triangle_count indices; NULL: triangle i is 3i,3i+1,3i+2 */
    size_t triangle_count;
} rs_mesh;

/* Largest vertex coordinate magnitude accepted (2^64). Beyond it products inside the
   triangle tests could overflow; such triangles are dropped. */
#define RS_MAX_COORD 1.8446744073709552e19f

/* BVH build options. NULL means defaults (listed beside each field). */
typedef struct rs_build_options {
    unsigned max_leaf_size; /* largest leaf; 0 = default 4 (range 1..255) */
    unsigned bins;          /* binned-SAH bins per axis; 0 = default 32 (range 2..256) */
    unsigned threads;       /* build threads (OpenMP); 0 = default 2 */
    float traversal_cost;   /* SAH cost of one node visit relative to one triangle test;
                               0 = default 2.0 (measured best for the wide kernel,
                               docs/performance.md) */
} rs_build_options;

/* Fills *opt with the defaults. */
RS_API void rs_build_options_default(rs_build_options *opt);

/* Opaque scene: the triangles and their BVH. Immutable once built; safe to trace from
   any number of threads at once. */
typedef struct rs_scene rs_scene;

/* Builds a scene. Copies what it needs from mesh (the caller's arrays may be freed after).
   On success writes *out and returns RS_OK; on failure writes *out = NULL and returns the
   reason. A mesh with zero triangles is valid (every ray misses). */
RS_API rs_status rs_scene_create(const rs_mesh *mesh, const rs_build_options *opt, rs_scene **out);

/* Frees a scene; NULL is ignored. */
RS_API void rs_scene_destroy(rs_scene *scene);

/* What a scene holds and what it cost to build. */
typedef struct rs_scene_info {
    size_t triangles;           /* triangles given to rs_scene_create */
    size_t dropped_index;       /* dropped: an index >= vertex_count */
    size_t dropped_nonfinite;   /* dropped: a vertex coordinate NaN, Inf or beyond RS_MAX_COORD */
    size_t degenerate;          /* kept but zero-area (exactly collinear in float): never hit */
    float bounds_min[3], bounds_max[3]; /* of the kept triangles; min > max when none */
    size_t scene_bytes;         /* triangle storage */
    size_t bvh_bytes;           /* binary BVH nodes (held while a binary kernel may need them:
                                   see held_bytes) */
    size_t nodes, leaves;       /* BVH node count, leaf count */
    unsigned max_depth;         /* deepest leaf (root = 0) */
    double sah_cost;            /* SAH cost of the tree, root area normalised */
    double build_seconds;       /* wall time of the BVH build */
    /* Since 0.2 (fields are only ever added here, at the end). A scene holds what the
       kernels that ran need (docs/design.md): the wide tree of a width is collapsed on the
       first call of a wide kernel at it (or by rs_scene_prepare); the binary tree is then
       dropped if no binary kernel has asked for it, and rebuilt, identical, on the first
       call of one. All of it is counted as it happens: */
    size_t wide_bytes;          /* the wide trees built so far (one per width a wide kernel ran at) */
    double wide_seconds;        /* wall time spent building them */
    double rebuild_seconds;     /* wall time spent rebuilding the binary tree after a drop */
    size_t held_bytes;          /* everything the scene holds now: triangles and their indices,
                                   the binary tree if held, every wide tree (the rs_scene struct
                                   itself aside) */
    size_t workspace_bytes_per_ray; /* stream and wide kernels: workspace per ray in flight, per
                                   thread (a stream of stream_size rays per thread at a time),
                                   allocated by each call and freed before it returns */
    size_t stream_size;         /* the stream size traces with rs_options.stream_size 0 use: long
                                   enough that the nodes a stream fetches from memory serve many
                                   rays in a scene larger than the caches, so it grows with the
                                   scene: the workspace of one stream is at most an eighth of the
                                   triangles' and binary tree's bytes (half of them when they
                                   exceed the last-level cache, as Linux describes cpu0's),
                                   between
                                   RS_STREAM_SIZE_DEFAULT and RS_STREAM_SIZE_MAX_DEFAULT rays
                                   (docs/performance.md, "Stream size") */
} rs_scene_info;

/* Fills *info (all zero for a NULL scene). Thread-safe. */
RS_API void rs_scene_get_info(const rs_scene *scene, rs_scene_info *info);

/* A stream of n rays, structure of arrays. Ray i is org + t*dir for tnear < t <= tfar.
   Every pointer must address n floats. */
typedef struct rs_rays {
    const float *org_x, *org_y, *org_z;
    const float *dir_x, *dir_y, *dir_z;
    const float *tnear, *tfar;
} rs_rays;

/* One result; the same 16 bytes as a record of an RSHITS01 file. */
typedef struct rs_hit {
    float t, u, v;
    uint32_t prim;
} rs_hit;

/* Which ray/triangle test the kernels use. */
typedef enum rs_isect {
    RS_ISECT_WATERTIGHT = 0,       /* Woop, Benthin & Wald, JCGT 2013: no holes at shared edges */
    RS_ISECT_MOLLER_TRUMBORE = 1   /* Moller & Trumbore 1997: faster setup, can leak at edges */
} rs_isect;

/* Which traversal kernel runs. */
typedef enum rs_kernel {
    RS_KERNEL_SCALAR = 0,  /* one ray at a time: the reference every SIMD kernel is checked against */
    RS_KERNEL_STREAM = 1,  /* SIMD stream filtering (Wald et al. 2007) */
    RS_KERNEL_PACKET = 2,  /* SIMD packets of W consecutive rays (the paper's baseline); the
                              caller orders rays so that a packet is a pixel block */
    RS_KERNEL_WIDE = 3,    /* stream filtering over a W-ary tree: each W-ray group tested against
                              every child box in one pass (Tsakok 2009); substreams smaller
                              than single_below continue one ray at a time, each ray against
                              all W children at once (Benthin et al. 2012) */
    RS_KERNEL_WIDE_PACKET = 4 /* packets over the W-ary tree, for coherent rays laid out as pixel
                              blocks (like the packet kernel): 16 consecutive rays at W = 4,
                              32 at W = 8, 64 at W = 16 (4x4 blocks one after another),
                              sharing direction signs, meet all W children of a node in one
                              frustum test; other packets, W rays each, test every child
                              against each ray */
} rs_kernel;

/* SIMD-efficiency and work counters (definitions in docs/performance.md). A W-wide
   ray/box or ray/triangle operation issues W lanes; a lane is active when it carries a ray
   of the packet's active mask (packet kernel) or of the current substream (stream kernel);
   the scalar kernel issues 1 active lane per test. Efficiency = active / issued. Work per
   ray = *_active / rays. Counting runs a separately compiled variant of each kernel; the
   default variant has no counting code at all. */
typedef struct rs_stats {
    uint64_t rays;                            /* rays given to the trace call */
    uint64_t box_ops, box_issued, box_active; /* ray/box operations and their lanes */
    uint64_t tri_ops, tri_issued, tri_active; /* ray/triangle operations and their lanes */
    uint64_t nodes_active;                    /* node visits, summed over rays */
    uint64_t shade_ops, shade_issued, shade_active; /* shading stage (renderer) */
} rs_stats;

/* Trace options. NULL means defaults (listed beside each field). */
typedef struct rs_options {
    rs_isect isect;       /* default RS_ISECT_WATERTIGHT */
    int robust_bounds;    /* 1 (default): Ize 2013 conservative box test; 0: fast, can miss boxes */
    rs_kernel kernel;     /* default RS_KERNEL_WIDE (the fastest, docs/performance.md) */
    unsigned width;       /* SIMD width of the stream/wide/packet kernels: 4, 8 or 16 (default
                             16 when the library was built for AVX-512, else 8) */
    size_t stream_size;   /* most rays per stream (stream and wide kernels); 0 (what
                             rs_options_default sets) = the scene's choice,
                             rs_scene_info.stream_size (RS_STREAM_SIZE_DEFAULT for scenes up
                             to about 200,000 triangles, more for larger ones);
                             a call's n rays go in streams of equal size (to one ray), as few
                             as this allows, their number a multiple of threads */
    unsigned threads;     /* OpenMP threads splitting the rays; 0 or 1 = the calling thread only */
    rs_stats *stats;      /* NULL (default): no counting; else the counters are added to it */
    size_t single_below;  /* wide kernel: substreams of fewer rays go one ray at a time;
                             0 = default (RS_SINGLE_BELOW_DEFAULT), 1 = never, SIZE_MAX = always */
} rs_options;

/* Default of rs_options.single_below, chosen by measurement (docs/performance.md). */
#define RS_SINGLE_BELOW_DEFAULT 1
/* Smallest stream size a scene chooses (16,384 rays: 32x32-pixel tiles at 16 spp; 1.8 MB
   of workspace per thread, where 65,536 rays' 7.1 MB competed with the scene and the other
   threads for the shared last-level cache; docs/performance.md, "Stream size"), and the
   largest (2^20 rays). */
#define RS_STREAM_SIZE_DEFAULT 16384
#define RS_STREAM_SIZE_MAX_DEFAULT 1048576

/* Fills *opt with the defaults. */
RS_API void rs_options_default(rs_options *opt);

/* Closest hit for each of n rays (n may be 0 or any size): writes hits[0..n-1].
   A hit record gives the nearest t among tnear < t <= tfar; of triangles hit at the same t,
   the one of the smallest primitive index, so the records do not depend on the kernel,
   width, streams or threads. Invalid rays and misses write the miss record. Thread-safe.
   Returns RS_ERR_ARGUMENT (writing nothing) if scene, rays, a ray array or hits is NULL,
   or if the options name an unknown kernel, test or width. The first call of a kernel may
   build its tree (rs_scene_prepare); a wide kernel whose tree cannot be built (memory) runs
   as the binary kernel of its family (wide: stream, wide packet: packet), which gives the
   same answers; RS_ERR_NO_MEMORY (writing nothing) if no tree can be had. */
RS_API rs_status rs_trace_closest(const rs_scene *scene, const rs_rays *rays, size_t n, rs_hit *hits,
                           const rs_options *opt);

/* Any hit for each of n rays: like rs_trace_closest, but stops at the first triangle found
   with tnear < t <= tfar, so prim is some hit triangle (not necessarily the nearest) and
   t, u, v are that triangle's. Hit/miss always agrees with rs_trace_closest. */
RS_API rs_status rs_trace_any(const rs_scene *scene, const rs_rays *rays, size_t n, rs_hit *hits,
                       const rs_options *opt);

/* rs_trace_all flags. */
#define RS_ALL_EXACTLY_ONCE 1u /* a ray through an edge or vertex shared by triangles it
                                  crosses counts that crossing once (a ray grazing a
                                  silhouette counts it 0 or 2 times); the watertight test
                                  only (docs/robustness.md, "Exactly once") */

/* Every hit of each of n rays in (tnear, tfar], nearest first: ray i's hits go to
   hits[i * max_hits + k], k < min(counts[i], max_hits), sorted by t (ties by prim), its
   unused slots get the miss record, and counts[i] is its total number of hits (more than
   max_hits when some were left out: the nearest are kept). Both faces count; a triangle is
   hit at most once per ray. flags: 0 or RS_ALL_EXACTLY_ONCE. From opt: isect,
   robust_bounds, threads, stream_size, and kernel and width: the wide kernel (the
   default) filters streams of rays over its wide tree, W rays against a child box at a
   time (trace/all_stream.c; workspace as rs_trace_closest's), wide-packet walks that tree
   one ray against W child boxes at a time, the others the binary tree; the records are
   the same, bit for bit. hits may be NULL
   when max_hits is 0. Invalid rays have no hits. Thread-safe. Returns RS_ERR_ARGUMENT
   (writing nothing) for NULL pointers, unknown flags or options, RS_ALL_EXACTLY_ONCE with
   Moller-Trumbore, or n * max_hits beyond SIZE_MAX; RS_ERR_NO_MEMORY if the tree cannot
   be had. */
RS_API rs_status rs_trace_all(const rs_scene *scene, const rs_rays *rays, size_t n, size_t max_hits,
                              rs_hit *hits, uint32_t *counts, unsigned flags, const rs_options *opt);

/* counts[i] = the number of triangles ray i crosses in (tnear, tfar]: rs_trace_all with no
   hit kept (the same flags, options and errors). */
RS_API rs_status rs_count_crossings(const rs_scene *scene, const rs_rays *rays, size_t n, uint32_t *counts,
                                    unsigned flags, const rs_options *opt);

/* inside[i] = 1 if point i (points[3i .. 3i+2]) is inside the closed mesh, else 0: the
   parity of the exactly-once crossings of the ray from the point along +x (t > 0). Exact
   for every point whose ray crossings are at t clearly above 0: a point on the surface, or
   within float rounding of it along +x, is classified as the point an infinitesimal step
   along +x from it. For an open mesh the result is that parity, a documented function of
   the input, not a containment. A point with a NaN or Inf coordinate gets 0. From opt:
   robust_bounds, threads, and kernel and width (which walk: as rs_trace_all, the same
   answers). Returns RS_ERR_ARGUMENT for NULL pointers or bad options,
   RS_ERR_NO_MEMORY if the tree cannot be had. */
RS_API rs_status rs_points_inside(const rs_scene *scene, const float *points, size_t n, uint8_t *inside,
                                  const rs_options *opt);

/* Rays as callers outside C often hold them (numpy's (n, 3) arrays, an array of ray
   structs): element type and byte strides instead of eight float arrays. Since 0.2. */
typedef enum rs_real {
    RS_REAL_FLOAT32 = 0,
    RS_REAL_FLOAT64 = 1  /* rounded to the nearest float (what the kernels trace) as read */
} rs_real;

typedef struct rs_ray_arrays {
    rs_real type;                 /* element type of all four arrays */
    const void *org, *dir;        /* ray i: x, y, z consecutive at org + i * org_stride bytes */
    ptrdiff_t org_stride, dir_stride;
    const void *tnear, *tfar;     /* NULL: 0 and +inf for every ray */
    ptrdiff_t tnear_stride, tfar_stride; /* bytes; 0: the value at tnear (tfar) serves every ray */
} rs_ray_arrays;

/* What rs_trace_arrays answers. */
typedef enum rs_query {
    RS_QUERY_CLOSEST = 0, /* rs_trace_closest */
    RS_QUERY_ANY = 1,     /* rs_trace_any */
    RS_QUERY_ALL = 2      /* rs_trace_all (max_hits 0 and hits NULL: rs_count_crossings) */
} rs_query;

/* The query on n rays read from rs_ray_arrays in place: the answers of the SoA call on the
   same rays (float64 values rounded to float first), bit for bit. CLOSEST and ANY write
   hits[0..n-1] and ignore max_hits, counts and flags; ALL writes as rs_trace_all. Each
   thread transposes the rays of the stream (or 1,024-ray chunk) it takes into SoA arrays
   of its own: workspace 32 bytes per ray of a stream (rs_scene_info.stream_size), per
   thread, freed before returning. Errors as the SoA call's (writing nothing), and
   RS_ERR_ARGUMENT for an unknown type or query or a NULL org or dir. Thread-safe. */
RS_API rs_status rs_trace_arrays(const rs_scene *scene, const rs_ray_arrays *rays, size_t n, rs_query query,
                                 size_t max_hits, rs_hit *hits, uint32_t *counts, unsigned flags,
                                 const rs_options *opt);

/* rs_trace_arrays on origins translated by -shift: origin coordinate k of every ray is
   read as the float nearest to (x - shift[k]) computed in double (a float32 x widened
   first), so that a caller who built the scene from vertices translated the same way (in
   double, then rounded: to keep a mesh far from the origin precise) need not make a
   translated copy of its rays; the same records as rs_trace_arrays on such a copy, bit for
   bit. shift NULL: rs_trace_arrays. RS_ERR_ARGUMENT also for a shift that is not finite.
   Since 0.3. */
RS_API rs_status rs_trace_arrays_shifted(const rs_scene *scene, const rs_ray_arrays *rays, const double *shift,
                                         size_t n, rs_query query, size_t max_hits, rs_hit *hits, uint32_t *counts,
                                         unsigned flags, const rs_options *opt);

/* Every hit of a call, packed: no per-ray slots to size beforehand. Since 0.3. */
typedef struct rs_hit_list {
    rs_hit *hits; /* size records, ray-major (ray 0's first), each ray's sorted as in
                     rs_trace_all; allocated by the library (rs_hit_list_free) */
    size_t size;  /* the sum over the rays of min(counts[i], max_hits) */
} rs_hit_list;

/* rs_trace_all without a per-ray capacity: ray i's nearest min(counts[i], max_hits) hits
   (max_hits SIZE_MAX: all of them), in rs_trace_all's order, packed one ray after another
   into out->hits, which the library allocates (NULL when out->size is 0); counts[i] is ray
   i's total, as in rs_trace_all, so ray i's records start at the sum of min(counts[j],
   max_hits) over j < i. The same records as rs_trace_all with max_hits slots per ray, bit
   for bit; the same flags and options. Workspace, per thread: with the wide kernel (the
   default) the stream's, as rs_trace_closest's, and a log of the stream's hits (20 bytes
   a hit) sorted into the list (through a copy of 16 bytes a hit when max_hits cuts a
   ray's hits); with the others 16 slots per ray of a
   1,024-ray chunk (a ray with more hits is walked once more, alone, with room for all);
   and the kept records, held per thread until they are gathered into out->hits (the
   records twice at the peak). Thread-safe. On any error out is {NULL, 0} and nothing is
   held; errors as rs_trace_all's (RS_ERR_ARGUMENT also for a NULL out or counts, and for
   max_hits 0: use rs_count_crossings), RS_ERR_NO_MEMORY when the records or the
   workspace cannot be had. */
RS_API rs_status rs_trace_all_list(const rs_scene *scene, const rs_rays *rays, size_t n, size_t max_hits,
                                   uint32_t *counts, unsigned flags, const rs_options *opt, rs_hit_list *out);

/* The same on rays read from rs_ray_arrays in place (as rs_trace_arrays reads them: the
   same records as rs_trace_all_list on the SoA rays, float64 rounded to float first). */
RS_API rs_status rs_trace_all_list_arrays(const rs_scene *scene, const rs_ray_arrays *rays, size_t n,
                                          size_t max_hits, uint32_t *counts, unsigned flags,
                                          const rs_options *opt, rs_hit_list *out);

/* The same with origins translated by -shift, as rs_trace_arrays_shifted reads them (shift
   NULL: rs_trace_all_list_arrays; a shift that is not finite: RS_ERR_ARGUMENT, out
   {NULL, 0}). Since 0.3. */
RS_API rs_status rs_trace_all_list_arrays_shifted(const rs_scene *scene, const rs_ray_arrays *rays,
                                                  const double *shift, size_t n, size_t max_hits, uint32_t *counts,
                                                  unsigned flags, const rs_options *opt, rs_hit_list *out);

/* Frees what a list holds and sets it to {NULL, 0}; NULL, or an empty list: nothing. */
RS_API void rs_hit_list_free(rs_hit_list *list);

/* The records of a list as columns, the form numpy and data-frame users take them in:
   for record k, ray[k] the index of its ray, t[k], u[k], v[k] its fields and prim[k] its
   triangle (as int64: a listed record always has one). counts[0..n) and max_hits must be
   those of the call that made the list (record k belongs to the ray whose records, packed
   ray after ray, span k); a column pointer may be NULL (not written). One pass over the
   records, over opt's threads (NULL: defaults; only its thread count is read). Returns
   RS_OK, or RS_ERR_ARGUMENT (list NULL, counts NULL with n > 0, the sum over the rays
   of min(counts[i], max_hits) not list->size), nothing written. Since 0.3. */
RS_API rs_status rs_hit_list_columns(const rs_hit_list *list, const uint32_t *counts, size_t n, size_t max_hits,
                                     int64_t *ray, float *t, float *u, float *v, int64_t *prim,
                                     const rs_options *opt);

/* Every hit of a call as the library holds it once the walk is done: in parts, one per
   chunk of rays the threads took, not yet packed. For a caller that takes the records as
   columns (rs_hit_parts_columns) without the packed copy rs_trace_all_list makes (a
   third less memory at the peak, one pass over the records less). Since 0.3. */
typedef struct rs_hit_parts rs_hit_parts;

/* rs_trace_all_list_arrays_shifted, the records left in parts: *out the parts (free them
   with rs_hit_parts_free), or NULL on any error (then nothing is held). The same walk, the
   same counts, the same records (in rs_hit_parts_columns' columns, the same order as
   rs_trace_all_list's), the same errors (RS_ERR_ARGUMENT also for a NULL out). Since 0.3. */
RS_API rs_status rs_trace_all_parts(const rs_scene *scene, const rs_ray_arrays *rays, const double *shift,
                                    size_t n, size_t max_hits, uint32_t *counts, unsigned flags,
                                    const rs_options *opt, rs_hit_parts **out);

/* The number of records the parts hold (what rs_trace_all_list's out->size would be); 0
   for NULL. Since 0.3. */
RS_API size_t rs_hit_parts_size(const rs_hit_parts *parts);

/* The parts' records as columns, as rs_hit_list_columns writes a list's: record k of
   rs_hit_parts_size(parts) in ray order, ray[k] its ray's index, t, u, v, prim (int64) its
   fields; a column may be NULL (not written). counts must be the call's (each chunk's
   kept records are checked against them). Over opt's threads (NULL: defaults; only the
   thread count is read). RS_OK, or RS_ERR_ARGUMENT (parts NULL, counts NULL with rays,
   counts that do not describe the parts), nothing written. Since 0.3. */
RS_API rs_status rs_hit_parts_columns(const rs_hit_parts *parts, const uint32_t *counts, int64_t *ray, float *t,
                                      float *u, float *v, int64_t *prim, const rs_options *opt);

/* Frees what the parts hold; NULL: nothing. Since 0.3. */
RS_API void rs_hit_parts_free(rs_hit_parts *parts);

/* Builds now what a trace with options opt (NULL: defaults) needs and the scene does not
   hold yet (the wide tree of the width, for the wide kernels), which the first such trace
   call would otherwise build; counted in rs_scene_info. Thread-safe. Returns RS_OK,
   RS_ERR_ARGUMENT (NULL scene, or options naming an unknown kernel, test or width) or
   RS_ERR_NO_MEMORY (then the trace calls fall back as documented at rs_trace_closest). */
RS_API rs_status rs_scene_prepare(const rs_scene *scene, const rs_options *opt);

#ifdef __cplusplus
}
#endif

#endif /* RAYSIFT_H */
