/* The tiled renderer (see render.h). Per tile: primary rays in packet-block order
 * (2x2 pixels at W = 4, 4x2 at W = 8, 4x4 at W = 16, sample-major), traced as one stream;
 * shading stage 1 spawns the bounces (shade.c); the bounces are traced as one stream; stage
 * 2 computes radiance; pixels sum their samples in sample order. */
#include "../kernels/clock.h"
#include "render.h"
#include "raygen.h"
#include "sampling.h"
#include "shade.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

/* Per-thread buffers, sized for one tile. */
typedef struct tile_ws {
    ray_buffer prim, bounce;
    rs_hit *h1, *h2;
    sample_id *ids;
    uint32_t *src, *order, *bounce_of, *pix;
    float *rgb;
} tile_ws;

static int ws_alloc(tile_ws *w, size_t nrays, size_t npix)
{
    memset(w, 0, sizeof *w);
    if (ray_buffer_alloc(&w->prim, nrays) || ray_buffer_alloc(&w->bounce, nrays)) return -1;
    w->h1 = malloc(nrays * sizeof *w->h1);
    w->h2 = malloc(nrays * sizeof *w->h2);
    w->ids = malloc(nrays * sizeof *w->ids);
    w->src = malloc(nrays * sizeof *w->src);
    w->order = malloc(nrays * sizeof *w->order);
    w->bounce_of = malloc(nrays * sizeof *w->bounce_of);
    w->pix = malloc(npix * sizeof *w->pix);
    w->rgb = malloc(3 * nrays * sizeof *w->rgb);
    return w->h1 && w->h2 && w->ids && w->src && w->order && w->bounce_of && w->pix && w->rgb ? 0 : -1;
}

static void ws_free(tile_ws *w)
{
    ray_buffer_free(&w->prim);
    ray_buffer_free(&w->bounce);
    free(w->h1); free(w->h2); free(w->ids); free(w->src); free(w->order); free(w->bounce_of);
    free(w->pix); free(w->rgb);
}

/* Pixels of tile (x0, y0) in packet-block order; returns the count. */
static size_t tile_pixels(const render_cfg *c, int x0, int y0, uint32_t *pix)
{
    int bw = c->width == 4 ? 2 : 4, bh = c->width == 16 ? 4 : 2;
    size_t n = 0;
    for (int by = 0; by < c->tile; by += bh)
        for (int bx = 0; bx < c->tile; bx += bw)
            for (int j = 0; j < bw * bh; j++) {
                int x = x0 + bx + j % bw, y = y0 + by + j / bw;
                if (x < c->w && y < c->h) pix[n++] = (uint32_t)y * (uint32_t)c->w + (uint32_t)x;
            }
    return n;
}

static void trace(const rs_scene *s, const embree_ref *e, const render_cfg *c, const ray_buffer *rb,
                  rs_hit *h, rs_stats *st)
{
    rs_rays r = ray_buffer_view(rb);
    if (c->kernel == RK_EMBREE) {
        embree_ref_trace(e, &r, rb->count, h, 0, EMBREE_16, 1);
        return;
    }
    rs_options o;
    rs_options_default(&o);
    o.kernel = c->kernel == RK_SCALAR ? RS_KERNEL_SCALAR : c->kernel == RK_STREAM ? RS_KERNEL_STREAM
             : c->kernel == RK_WIDE ? RS_KERNEL_WIDE : c->kernel == RK_WIDE_PACKET ? RS_KERNEL_WIDE_PACKET
             : RS_KERNEL_PACKET;
    o.width = c->width;
    o.single_below = c->single_below;
    o.isect = c->isect;
    o.robust_bounds = c->robust;
    o.stream_size = rb->count ? rb->count : 1;
    o.threads = 1;
    o.stats = st;
    rs_trace_closest(s, &r, rb->count, h, &o);
}

static void render_tile(const rs_scene *s, const embree_ref *e, const render_cfg *c,
                        int tx, int ty, tile_ws *w, render_result *out, const shade_ctx *sc0,
                        rs_stats *pst, rs_stats *bst, uint64_t *nprimary, uint64_t *nbounce)
{
    size_t npix = tile_pixels(c, tx * c->tile, ty * c->tile, w->pix);
    size_t n = npix * (size_t)c->spp;
    w->prim.count = n;
    for (int sidx = 0; sidx < c->spp; sidx++) {
        raygen_camera_rays(&c->cam, c->w, c->h, w->pix, npix, sidx, c->spp > 1, c->seed, &w->prim, (size_t)sidx * npix);
        for (size_t p = 0; p < npix; p++) w->ids[(size_t)sidx * npix + p] = (sample_id){ w->pix[p], (uint32_t)sidx };
    }
    trace(s, e, c, &w->prim, w->h1, pst);
    shade_ctx sc = *sc0;
    sc.stats = pst;
    size_t nb = shade_spawn_bounces(&sc, &w->prim, w->h1, w->ids, c->kernel == RK_PACKET || c->kernel == RK_WIDE_PACKET, &w->bounce, w->src, w->order);
    w->bounce.count = nb;
    trace(s, e, c, &w->bounce, w->h2, bst);
    for (size_t i = 0; i < n; i++) w->bounce_of[i] = UINT32_MAX;
    for (size_t j = 0; j < nb; j++)
        if (w->h1[w->src[j]].prim != RS_INVALID) w->bounce_of[w->src[j]] = (uint32_t)j;
    sc.stats = bst;
    shade_radiance(&sc, &w->prim, w->h1, &w->bounce, w->h2, w->bounce_of, w->order, w->rgb);
    for (size_t p = 0; p < npix; p++) {
        double acc[3] = { 0, 0, 0 };
        uint64_t sig = 0x9e3779b97f4a7c15ull, psig = sig;
        for (int sidx = 0; sidx < c->spp; sidx++) {
            size_t i = (size_t)sidx * npix + p;
            const float *v = w->rgb + 3 * i;
            for (int q = 0; q < 3; q++) acc[q] += v[q];
            uint32_t tb, t2b = 0, p2 = RS_INVALID;
            memcpy(&tb, &w->h1[i].t, 4);
            if (w->bounce_of[i] != UINT32_MAX) {
                memcpy(&t2b, &w->h2[w->bounce_of[i]].t, 4);
                p2 = w->h2[w->bounce_of[i]].prim;
            }
            sig = hash64(sig ^ (((uint64_t)w->h1[i].prim << 32) | tb));
            sig = hash64(sig ^ (((uint64_t)p2 << 32) | t2b));
            psig = hash64(psig ^ (((uint64_t)w->h1[i].prim << 32) | p2));
        }
        uint32_t pix = w->pix[p];
        for (int q = 0; q < 3; q++) out->rgb[3 * (size_t)pix + q] = (float)(acc[q] / c->spp);
        out->depth[pix] = w->h1[p].prim == RS_INVALID ? INFINITY : w->h1[p].t;
        out->prim[pix] = w->h1[p].prim;
        out->hitsig[pix] = sig;
        out->primsig[pix] = psig;
    }
    size_t hits = 0;
    for (size_t i = 0; i < n; i++) hits += w->h1[i].prim != RS_INVALID;
    *nprimary = n;
    *nbounce = hits;
    __atomic_add_fetch(&out->primary_rays, (uint64_t)n, __ATOMIC_RELAXED);
    __atomic_add_fetch(&out->bounce_rays, (uint64_t)hits, __ATOMIC_RELAXED);
}

static void progress(const render_cfg *c, size_t done, size_t total, uint64_t rays, double t0, int final)
{
    double dt = rs_clock_seconds() - t0;
    double rate = dt > 0 ? (double)rays / dt : 0;
    double eta = done ? dt * (double)(total - done) / (double)done : 0;
    if (c->progress == 2) {
        int bar = (int)(30.0 * (double)done / (double)total);
        fprintf(stderr, "\rraysift render: [%.*s%*s] %3d%%  %6.2f Mrays/s  %4.0f s left ", bar,
                "==============================", 30 - bar, "", (int)(100.0 * (double)done / (double)total), rate * 1e-6, eta);
        if (final) fputc('\n', stderr);
    } else if (c->progress == 1 && final) {
        fprintf(stderr, "raysift render: traced %llu rays in %.2f s (%.2f Mrays/s)\n", (unsigned long long)rays, dt, rate * 1e-6);
    }
}

/* With tile_stride k > 1, only every k-th 64x64-pixel region (scan order) is rendered, so
   32- and 64-pixel tiles cover the same pixels. */
static int region_selected(const render_cfg *c, int tx, int ty)
{
    if (c->tile_stride <= 1) return 1;
    int per = c->tile == 32 ? 2 : 1, nrx = (c->w + 63) / 64;
    int region = (ty / per) * nrx + tx / per;
    return region % c->tile_stride == 0;
}

static int tiles_x(const render_cfg *c) { return (c->w + c->tile - 1) / c->tile; }

long render_tile_count(const render_cfg *c)
{
    return (long)tiles_x(c) * (long)((c->h + c->tile - 1) / c->tile);
}

int render_tile_selected(const render_cfg *c, long t)
{
    return region_selected(c, (int)(t % tiles_x(c)), (int)(t / tiles_x(c)));
}

size_t render_tile_pixels(const render_cfg *c, long t, uint32_t *pix)
{
    return tile_pixels(c, (int)(t % tiles_x(c)) * c->tile, (int)(t / tiles_x(c)) * c->tile, pix);
}

long render_tile_take(const render_cfg *c, long *next)
{
    const long total = render_tile_count(c);
    for (;;) {
        long t = __atomic_fetch_add(next, 1, __ATOMIC_RELAXED);
        if (t >= total) return -1;
        if (render_tile_selected(c, t)) return t;
    }
}

int render(const rs_scene *s, const embree_ref *e, const scene_data *sd, const render_cfg *c,
           render_result *out, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    size_t npx = (size_t)c->w * (size_t)c->h;
    out->rgb = calloc(3 * npx, sizeof(float));
    out->depth = malloc(npx * sizeof(float));
    out->prim = malloc(npx * sizeof(uint32_t));
    out->hitsig = malloc(npx * sizeof(uint64_t));
    out->primsig = malloc(npx * sizeof(uint64_t));
    if (!out->rgb || !out->depth || !out->prim || !out->hitsig || !out->primsig) {
        render_result_free(out);
        snprintf(err, errlen, "out of memory for a %dx%d image", c->w, c->h);
        return -1;
    }
    shade_ctx sc = shade_context(sd, s, c->width, c->seed);
    const long total = render_tile_count(c);
    long selected = 0;
    for (long t = 0; t < total; t++) selected += render_tile_selected(c, t);
    long next_tile = 0; /* one process: its threads take the tiles in turn */
    const render_deal *deal = c->deal;
    if (deal && deal->start(deal->ctx, out, err, errlen) != 0) {
        render_result_free(out);
        return -1;
    }
    int failed = 0;
    double t0 = rs_clock_seconds();
    size_t tpix = (size_t)c->tile * (size_t)c->tile;
#pragma omp parallel num_threads(c->threads)
    {
        tile_ws w;
        rs_stats pst, bst;
        memset(&pst, 0, sizeof pst);
        memset(&bst, 0, sizeof bst);
        int ok = ws_alloc(&w, tpix * (size_t)c->spp, tpix) == 0;
        if (!ok) {
#pragma omp atomic write
            failed = 1;
        }
        /* a thread without buffers takes no tile (the others render them all) */
        for (long t; ok && (t = deal ? deal->next(deal->ctx) : render_tile_take(c, &next_tile)) >= 0;) {
            uint64_t pr = 0, br = 0;
            render_tile(s, e, c, (int)(t % tiles_x(c)), (int)(t / tiles_x(c)), &w, out, &sc, c->stats ? &pst : NULL,
                        c->stats ? &bst : NULL, &pr, &br);
            if (deal) deal->done(deal->ctx, t, out, pr, br);
            uint64_t d = __atomic_add_fetch(&out->tiles_done, 1, __ATOMIC_RELAXED);
            if (c->progress == 2 && omp_get_thread_num() == 0)
                progress(c, (size_t)d, (size_t)selected, out->primary_rays + out->bounce_rays, t0, 0);
        }
        if (c->stats) {
#pragma omp critical(render_stats)
            {
                uint64_t *a = (uint64_t *)&out->primary, *b = (uint64_t *)&pst;
                uint64_t *x = (uint64_t *)&out->bounce, *y = (uint64_t *)&bst;
                for (size_t k = 0; k < sizeof(rs_stats) / sizeof(uint64_t); k++) { a[k] += b[k]; x[k] += y[k]; }
            }
        }
        ws_free(&w);
    }
    if (deal && deal->finish(deal->ctx, !failed, err, errlen) != 0) {
        render_result_free(out);
        return -1;
    }
    out->seconds = rs_clock_seconds() - t0;
    if (failed) {
        render_result_free(out);
        snprintf(err, errlen, "out of memory for the tile buffers (tile %d, spp %d)", c->tile, c->spp);
        return -1;
    }
    progress(c, (size_t)selected, (size_t)selected, out->primary_rays + out->bounce_rays, t0, 1);
    return 0;
}

void render_result_free(render_result *r)
{
    free(r->rgb);
    free(r->depth);
    free(r->prim);
    free(r->hitsig);
    free(r->primsig);
    r->rgb = r->depth = NULL;
    r->prim = NULL;
    r->hitsig = r->primsig = NULL;
}

float *render_cost_map(const rs_scene *s, const camera *cam, int w, int h, unsigned threads)
{
    float *m = malloc((size_t)w * (size_t)h * sizeof *m);
    if (!m) return NULL;
#pragma omp parallel for schedule(dynamic, 16) num_threads(threads)
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            float o[3], d[3], tn = 0, tf = INFINITY;
            raygen_camera_ray(cam, w, h, x, y, 0, 0, 0, o, d);
            rs_rays r = { &o[0], &o[1], &o[2], &d[0], &d[1], &d[2], &tn, &tf };
            rs_hit hit;
            rs_stats st;
            memset(&st, 0, sizeof st);
            rs_options opt;
            rs_options_default(&opt);
            opt.kernel = RS_KERNEL_SCALAR;
            opt.stats = &st;
            rs_trace_closest(s, &r, 1, &hit, &opt);
            m[(size_t)y * (size_t)w + (size_t)x] = (float)st.box_active;
        }
    return m;
}
