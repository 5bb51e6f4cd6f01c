/* Scene construction: validates the caller's triangles, builds the BVH, and stores the
 * kept triangles in leaf order, each leaf's as one structure-of-arrays block (scene.h). */
#define _POSIX_C_SOURCE 199309L /* clock_gettime */
#include "clock.h"
#include "big_alloc.h"
#include "scene.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

const char *rs_status_string(rs_status status)
{
    switch (status) {
    case RS_OK: return "ok";
    case RS_ERR_ARGUMENT: return "invalid argument";
    case RS_ERR_NO_MEMORY: return "out of memory";
    case RS_ERR_TOO_LARGE: return "scene too large (at most 2^31-1 triangles and 2^32-1 vertices)";
    }
    return "unknown status";
}

void rs_build_options_default(rs_build_options *opt)
{
    opt->max_leaf_size = 4;
    opt->bins = 32;
    opt->threads = 2;
    opt->traversal_cost = 2.0f;
}

static int coord_ok(float x) { return isfinite(x) && fabsf(x) <= RS_MAX_COORD; }

/* Zero area exactly: the cross product of the float edges, in double, is zero. */
static int zero_area(const float *a, const float *b, const float *c)
{
    double e1[3], e2[3];
    for (int k = 0; k < 3; k++) { e1[k] = (double)b[k] - a[k]; e2[k] = (double)c[k] - a[k]; }
    double nx = e1[1] * e2[2] - e1[2] * e2[1];
    double ny = e1[2] * e2[0] - e1[0] * e2[2];
    double nz = e1[0] * e2[1] - e1[1] * e2[0];
    return nx == 0.0 && ny == 0.0 && nz == 0.0;
}

/* Bytes of the last-level cache as Linux describes cpu0's caches (the largest level that
   holds data), taken as every core's; 0 where it cannot be read. (glibc's
   sysconf(_SC_LEVEL3_CACHE_SIZE) can report the whole socket's: 384 MB for this VM's 32 MB
   core complex.) Read once per process (llc_value), not at every rs_scene_create: a
   dozen sysfs files opened for each small mesh a caller builds. */
static size_t llc_value;
static pthread_once_t llc_once = PTHREAD_ONCE_INIT;

static void read_last_level_cache(void)
{
    size_t best = 0;
    int best_level = 0;
    for (int i = 0; i < 16; i++) {
        char path[96], buf[32];
        int level = 0;
        snprintf(path, sizeof path, "/sys/devices/system/cpu/cpu0/cache/index%d/level", i);
        FILE *f = fopen(path, "r");
        if (!f) break;
        const int got = fscanf(f, "%d", &level) == 1;
        fclose(f);
        snprintf(path, sizeof path, "/sys/devices/system/cpu/cpu0/cache/index%d/type", i);
        if (!got || !(f = fopen(path, "r"))) continue;
        const int data = fgets(buf, sizeof buf, f) && strncmp(buf, "Instruction", 11) != 0;
        fclose(f);
        snprintf(path, sizeof path, "/sys/devices/system/cpu/cpu0/cache/index%d/size", i);
        unsigned long v = 0;
        char unit = 0;
        if (!data || !(f = fopen(path, "r"))) continue;
        const int n = fscanf(f, "%lu%c", &v, &unit);
        fclose(f);
        if (n < 1) continue;
        const size_t bytes = (size_t)v * (n == 2 && unit == 'K' ? 1024u : n == 2 && unit == 'M' ? 1048576u : 1u);
        if (level > best_level) { best_level = level; best = bytes; }
    }
    llc_value = best;
}

static size_t last_level_cache_bytes(void)
{
    pthread_once(&llc_once, read_last_level_cache);
    return llc_value;
}

/* The scene's stream size (rs_scene_info.stream_size) for a scene of this many bytes: a
   stream's workspace at most an eighth of them, or half of them when they exceed the
   last-level cache. A scene the cache holds is read from it whatever the stream, and a
   short stream's workspace stays in the core's own cache (the conference's bounce rays at
   2 threads: 40,636-ray streams 0.88x against 20,318); a larger scene is fetched from
   memory node by node, and a longer stream shares each fetch among more rays (the dragon's
   bounce rays, 63,075 -> 252,300 rays: 1.19x closest, 1.33x any at 1 thread, 1.07x both at
   2; the 1M-triangle forest's random rays, 70,718 -> 282,872: 1.35x at 2 threads:
   docs/performance.md, session 18). Where the cache size cannot be read, an eighth. */
static size_t rs_stream_size_for(size_t scene_bytes)
{
    const size_t llc = last_level_cache_bytes();
    const size_t share = llc > 0 && scene_bytes > llc ? 2 : 8;
    size_t n = scene_bytes / (share * (size_t)RS_WS_BYTES_PER_RAY);
    return n < RS_STREAM_SIZE_DEFAULT ? RS_STREAM_SIZE_DEFAULT : n > RS_STREAM_SIZE_MAX_DEFAULT ? RS_STREAM_SIZE_MAX_DEFAULT : n;
}

rs_status rs_scene_create(const rs_mesh *mesh, const rs_build_options *opt, rs_scene **out)
{
    if (!out) return RS_ERR_ARGUMENT;
    *out = NULL;
    if (!mesh || (mesh->triangle_count > 0 && !mesh->positions)) return RS_ERR_ARGUMENT;
    if (mesh->triangle_count > 0x7fffffffu || mesh->vertex_count > 0xffffffffu)
        return RS_ERR_TOO_LARGE;
    rs_build_options o;
    rs_build_options_default(&o);
    if (opt) {
        if (opt->max_leaf_size) o.max_leaf_size = opt->max_leaf_size;
        if (opt->bins) o.bins = opt->bins;
        if (opt->threads) o.threads = opt->threads;
        if (opt->traversal_cost > 0) o.traversal_cost = opt->traversal_cost;
    }
    if (o.max_leaf_size > 255 || o.bins > 256 || o.bins < 2 || !(o.traversal_cost < INFINITY))
        return RS_ERR_ARGUMENT;

    rs_scene *s = calloc(1, sizeof *s);
    if (!s) return RS_ERR_NO_MEMORY;
    pthread_mutex_init(&s->wide_lock, NULL);
    size_t n = mesh->triangle_count, nv = mesh->vertex_count;
    rs_scene_info *info = &s->info;
    info->triangles = n;
    for (int k = 0; k < 3; k++) { info->bounds_min[k] = INFINITY; info->bounds_max[k] = -INFINITY; }

    rs_prim_bounds *pb = n ? malloc(n * sizeof *pb) : NULL;
    uint32_t *kept = n ? malloc(n * sizeof *kept) : NULL;
    if (n && (!pb || !kept)) { free(pb); free(kept); rs_scene_destroy(s); return RS_ERR_NO_MEMORY; }
    size_t m = 0;
    for (size_t i = 0; i < n; i++) {
        size_t idx[3];
        int bad_index = 0;
        for (int j = 0; j < 3; j++) {
            idx[j] = mesh->indices ? mesh->indices[3 * i + j] : 3 * i + j;
            if (idx[j] >= nv) bad_index = 1;
        }
        if (bad_index) { info->dropped_index++; continue; }
        const float *v[3] = { mesh->positions + 3 * idx[0], mesh->positions + 3 * idx[1],
                              mesh->positions + 3 * idx[2] };
        int finite = 1;
        for (int j = 0; j < 3; j++)
            for (int k = 0; k < 3; k++) finite &= coord_ok(v[j][k]);
        if (!finite) { info->dropped_nonfinite++; continue; }
        if (zero_area(v[0], v[1], v[2])) { info->degenerate++; continue; }
        pb[m] = rs_tri_box(v[0], v[1], v[2]);
        for (int k = 0; k < 3; k++) {
            if (pb[m].bmin[k] < info->bounds_min[k]) info->bounds_min[k] = pb[m].bmin[k];
            if (pb[m].bmax[k] > info->bounds_max[k]) info->bounds_max[k] = pb[m].bmax[k];
        }
        kept[m++] = (uint32_t)i;
    }

    rs_bvh_params bp = { o.max_leaf_size, o.bins, o.threads, o.traversal_cost };
    s->build_params = bp;
    rs_bvh bvh;
    double t0 = rs_clock_seconds();
    int rc = rs_bvh_build(pb, m, &bp, &bvh);
    info->build_seconds = rs_clock_seconds() - t0;
    free(pb);
    if (rc != 0) { free(kept); rs_scene_destroy(s); return RS_ERR_NO_MEMORY; }

    s->tri_count = m;
    s->tri = m ? rs_big_alloc((9 * m + RS_TRI_PAD) * sizeof(float)) : NULL;
    /* on huge pages when large (big_alloc.h); every leaf's block is written below, the pad
       is zeroed here */
    if (s->tri) memset(s->tri + 9 * m, 0, RS_TRI_PAD * sizeof(float));
    s->tri_prim = m ? malloc(m * sizeof(uint32_t)) : NULL;
    if (m && (!s->tri || !s->tri_prim)) {
        free(kept); rs_bvh_free(&bvh); rs_scene_destroy(s);
        return RS_ERR_NO_MEMORY;
    }
    /* each leaf's triangles as one structure-of-arrays block (scene.h) */
    for (size_t ni = 0; ni < bvh.node_count; ni++) {
        const rs_node *nd = &bvh.nodes[ni];
        for (uint32_t l = 0; l < nd->count; l++) {
            size_t i = (size_t)nd->index + l;
            uint32_t prim = kept[bvh.order[i]];
            s->tri_prim[i] = prim;
            float *b = s->tri + 9 * (size_t)nd->index + l;
            for (int j = 0; j < 3; j++) {
                size_t vi = mesh->indices ? mesh->indices[3 * (size_t)prim + j] : 3 * (size_t)prim + j;
                for (int k = 0; k < 3; k++) b[(size_t)(3 * j + k) * nd->count] = mesh->positions[3 * vi + (size_t)k];
            }
        }
    }
    free(kept);
    s->nodes = bvh.nodes;
    s->node_count = bvh.node_count;
    free(bvh.order);
    info->scene_bytes = m ? (9 * m + RS_TRI_PAD) * sizeof(float) + m * sizeof(uint32_t) : 0;
    info->bvh_bytes = bvh.node_count * sizeof(rs_node);
    info->stream_size = rs_stream_size_for(info->scene_bytes + info->bvh_bytes);
    info->nodes = bvh.node_count;
    info->leaves = bvh.leaves;
    info->max_depth = bvh.max_depth;
    info->sah_cost = bvh.sah_cost;
    *out = s;
    return RS_OK;
}

void rs_scene_destroy(rs_scene *s)
{
    if (!s) return;
    free(s->nodes);
    free(s->tri);
    free(s->tri_prim);
    for (int k = 0; k < 3; k++) rs_wbvh_free(&s->wide[k]);
    pthread_mutex_destroy(&s->wide_lock);
    free(s);
}

void rs_scene_get_info(const rs_scene *s, rs_scene_info *info)
{
    if (!s) { memset(info, 0, sizeof *info); return; }
    rs_scene *w = (rs_scene *)s; /* the lock guards what the kernels build on first use */
    pthread_mutex_lock(&w->wide_lock);
    *info = s->info;
    info->held_bytes = info->scene_bytes + (s->nodes ? s->node_count * sizeof(rs_node) : 0) + info->wide_bytes;
    pthread_mutex_unlock(&w->wide_lock);
    info->workspace_bytes_per_ray = RS_WS_BYTES_PER_RAY;
}
