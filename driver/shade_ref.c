/* The shading stages' scalar twin (see shade.h): one hit at a time, the reference the SPMD
 * stages of shade.c must match bit for bit (tests/test_shade) and the "before" of the
 * bench's shading throughput. Its counters are the material groups of W (shade.h).
 *
 * The light model is deliberately simple and deterministic: a sky of radiance
 * sky(d) (white at the horizon to light blue at the zenith, +y up), one cosine-weighted
 * bounce from the first hit (so the estimator of reflected radiance is albedo * incoming
 * radiance), and at the bounce hit a white light term: albedo2 * (0.3 + 0.7 * max(0, n2.y))
 * * min(1, distance / occ_range), i.e. surfaces facing up are lit from above and nearby
 * occluders darken, like ambient occlusion with a range.
 *
 * Bounce origins are offset off the surface along the geometric normal, on the side of
 * the incoming ray, by M * 2^-15 where M = max(|p|, largest |v_i - p|) (componentwise
 * maximum): the floating-point scale of both the hit point and the triangle test that
 * will see the new ray. Waechter & Binder (Ray Tracing Gems, 2019) scale with |p| alone;
 * that under-offsets large triangles near the coordinate origin (measured: self-hits on
 * the conference floor). Never fewer than 256 ulps of any coordinate of p moved. */
#include "shade.h"
#include "shade_groups.h"
#include "sampling.h"

#include <math.h>
#include <string.h>

static void sky(const float d[3], float out[3])
{
    float l = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    float y = l > 0 ? d[1] / l : 0.0f;
    float a = y > 0 ? y : 0.0f;
    out[0] = 1.0f - 0.4f * a;
    out[1] = 1.0f - 0.25f * a;
    out[2] = 1.0f;
}

/* Unit geometric normal of prim, flipped to face against d. */
static void facing_normal(const scene_data *sd, uint32_t prim, const float d[3], float n[3])
{
    const float *a = tri_vertex(sd, prim, 0), *b = tri_vertex(sd, prim, 1), *c = tri_vertex(sd, prim, 2);
    double e1[3] = { (double)b[0] - a[0], (double)b[1] - a[1], (double)b[2] - a[2] };
    double e2[3] = { (double)c[0] - a[0], (double)c[1] - a[1], (double)c[2] - a[2] };
    double m[3] = { e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0] };
    double l = sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
    if (!(l > 0)) l = 1;
    double s = m[0] * d[0] + m[1] * d[1] + m[2] * d[2] > 0 ? -1.0 : 1.0;
    for (int k = 0; k < 3; k++) n[k] = (float)(s * m[k] / l);
}

/* Counts one W-wide shading operation per W elements of each material run of order. */
static void count_groups(const shade_ctx *c, const rs_hit *h, const uint32_t *order, size_t nh)
{
    if (!c->stats) return;
    size_t i = 0;
    while (i < nh) {
        uint32_t m = c->sd->tri_material[h[order[i]].prim];
        size_t j = i;
        while (j < nh && c->sd->tri_material[h[order[j]].prim] == m) j++;
        size_t len = j - i, ops = (len + c->width - 1) / c->width;
        c->stats->shade_ops += ops;
        c->stats->shade_issued += ops * c->width;
        c->stats->shade_active += len;
        i = j;
    }
}

size_t shade_ref_spawn_bounces(const shade_ctx *c, const ray_buffer *prim, const rs_hit *h1,
                           const sample_id *ids, int keep_layout, ray_buffer *bounce,
                           uint32_t *src, uint32_t *order)
{
    size_t n = prim->count;
    size_t nh = group_hits(c, h1, n, order);
    count_groups(c, h1, order, nh);
    size_t nb = keep_layout ? n : nh;
    bounce->count = nb;
    if (keep_layout) {
        const float o[3] = { NAN, NAN, NAN }, d[3] = { 0, 0, 0 };
        for (size_t i = 0; i < n; i++) { ray_buffer_set(bounce, i, o, d, 0, 0); src[i] = (uint32_t)i; }
    }
    for (size_t k = 0; k < nh; k++) {
        uint32_t i = order[k];
        const rs_hit *h = &h1[i];
        float din[3] = { prim->dir_x[i], prim->dir_y[i], prim->dir_z[i] };
        float n3[3], p[3];
        facing_normal(c->sd, h->prim, din, n3);
        const float *a = tri_vertex(c->sd, h->prim, 0), *b = tri_vertex(c->sd, h->prim, 1);
        const float *cc = tri_vertex(c->sd, h->prim, 2);
        float w0 = 1.0f - h->u - h->v, scale = 0;
        for (int q = 0; q < 3; q++) {
            p[q] = w0 * a[q] + h->u * b[q] + h->v * cc[q];
            scale = fmaxf(scale, fabsf(p[q]));
        }
        for (int q = 0; q < 3; q++) {
            scale = fmaxf(scale, fabsf(a[q] - p[q]));
            scale = fmaxf(scale, fabsf(b[q] - p[q]));
            scale = fmaxf(scale, fabsf(cc[q] - p[q]));
        }
        float o[3], o2[3], d[3], u[2];
        offset_origin(p, n3, o2); /* at least Waechter & Binder's offset ... */
        float off = scale * 0x1p-15f;
        for (int q = 0; q < 3; q++) {
            float x = p[q] + off * n3[q];  /* ... and at least the local float scale's */
            o[q] = fabsf(x - p[q]) > fabsf(o2[q] - p[q]) ? x : o2[q];
        }
        hash_uniform2(c->seed, ids[i].pixel, ids[i].sample, 1, u);
        cosine_direction(n3, u, d);
        size_t j = keep_layout ? i : k;
        ray_buffer_set(bounce, j, o, d, 0.0f, INFINITY);
        src[j] = i;
    }
    return nb;
}

void shade_ref_radiance(const shade_ctx *c, const ray_buffer *prim, const rs_hit *h1,
                    const ray_buffer *bounce, const rs_hit *h2, const uint32_t *bounce_of,
                    uint32_t *order, float *rgb)
{
    size_t n = prim->count;
    size_t nh = group_hits(c, h1, n, order);
    count_groups(c, h1, order, nh);
    for (size_t i = 0; i < n; i++) {
        if (h1[i].prim != RS_INVALID) continue;
        float d[3] = { prim->dir_x[i], prim->dir_y[i], prim->dir_z[i] };
        sky(d, rgb + 3 * i);
    }
    for (size_t k = 0; k < nh; k++) {
        uint32_t i = order[k];
        const float *alb = c->sd->base_color + 3 * (size_t)c->sd->tri_material[h1[i].prim];
        uint32_t j = bounce_of[i];
        float L[3] = { 0, 0, 0 };
        if (j != UINT32_MAX) {
            float d[3] = { bounce->dir_x[j], bounce->dir_y[j], bounce->dir_z[j] };
            if (h2[j].prim == RS_INVALID) {
                sky(d, L);
            } else {
                float n2[3], up[3] = { 0, 1, 0 };
                facing_normal(c->sd, h2[j].prim, d, n2);
                const float *alb2 = c->sd->base_color + 3 * (size_t)c->sd->tri_material[h2[j].prim];
                float dl = sqrtf(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                float occ = fminf(1.0f, h2[j].t * dl / c->occ_range);
                float e = (0.3f + 0.7f * fmaxf(0.0f, n2[0] * up[0] + n2[1] * up[1] + n2[2] * up[2])) * occ;
                for (int q = 0; q < 3; q++) L[q] = alb2[q] * e;
            }
        }
        for (int q = 0; q < 3; q++) rgb[3 * i + q] = alb[q] * L[q];
    }
}

shade_ctx shade_context(const scene_data *sd, const rs_scene *s, unsigned width, uint64_t seed)
{
    rs_scene_info info;
    rs_scene_get_info(s, &info);
    float diag = 0;
    for (int k = 0; k < 3; k++) {
        float d = info.bounds_max[k] - info.bounds_min[k];
        if (d > 0) diag += d * d;
    }
    return (shade_ctx){ sd, width, seed, 0.1f * sqrtf(diag > 0 ? diag : 1.0f), NULL };
}
