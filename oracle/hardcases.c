/* Hard-case geometry and rays (see hardcases.h). */
#include "hardcases.h"
#include "sampling.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int hard_sphere(int k, const double c[3], double radius, scene_data *out)
{
    char spec[64], err[256];
    snprintf(spec, sizeof spec, "sphere:%d", k);
    if (scene_make_procedural(spec, out, err, sizeof err) != 0) return -1;
    for (size_t i = 0; i < out->vertex_count; i++)
        for (int q = 0; q < 3; q++) out->positions[3 * i + q] = (float)(c[q] + radius * out->positions[3 * i + q]);
    return 0;
}

int hard_bipyramid(int k, const double c[3], double radius, scene_data *out)
{
    memset(out, 0, sizeof *out);
    snprintf(out->source, sizeof out->source, "bipyramid %d", k);
    if (k < 3 || scene_data_add_material(out, 0.7f, 0.7f, 0.7f) < 0) return -1;
    if (scene_data_reserve(out, (size_t)k + 2, 0, 0) < 0) return -1;
    for (int i = 0; i < k; i++) {
        double a = 6.283185307179586 * i / k;
        out->positions[3 * i] = (float)(c[0] + radius * cos(a));
        out->positions[3 * i + 1] = (float)c[1];
        out->positions[3 * i + 2] = (float)(c[2] + radius * sin(a));
    }
    for (int s = 0; s < 2; s++) {
        out->positions[3 * (k + s)] = (float)c[0];
        out->positions[3 * (k + s) + 1] = (float)(c[1] + (s ? -radius : radius));
        out->positions[3 * (k + s) + 2] = (float)c[2];
    }
    for (int i = 0; i < k; i++)
        for (int s = 0; s < 2; s++) {
            long t = (long)out->triangle_count;
            if (scene_data_reserve(out, 0, 1, 0) < 0) return -1;
            uint32_t *ix = out->indices + 3 * t;
            ix[0] = (uint32_t)(k + s);
            ix[1] = (uint32_t)(s ? (i + 1) % k : i);
            ix[2] = (uint32_t)(s ? i : (i + 1) % k);
            out->tri_material[t] = 0;
        }
    return 0;
}

int hard_grid_cube(int n, const double off[3], scene_data *out)
{
    memset(out, 0, sizeof *out);
    snprintf(out->source, sizeof out->source, "grid cube %d", n);
    size_t g = (size_t)n + 1;
    /* vertices of the cube's surface on the integer grid, indexed by (x, y, z) */
    long *id = malloc(g * g * g * sizeof *id);
    if (!id) return -1;
    for (size_t i = 0; i < g * g * g; i++) id[i] = -1;
    if (scene_data_add_material(out, 0.7f, 0.7f, 0.7f) < 0) return -1;
#define VID(x, y, z) id[((size_t)(x) * g + (size_t)(y)) * g + (size_t)(z)]
    for (int x = 0; x <= n; x++)
        for (int y = 0; y <= n; y++)
            for (int z = 0; z <= n; z++) {
                if (x != 0 && x != n && y != 0 && y != n && z != 0 && z != n) continue;
                long v = scene_data_reserve(out, 1, 0, 0);
                if (v < 0) return -1;
                out->positions[3 * v] = (float)(off[0] + x);
                out->positions[3 * v + 1] = (float)(off[1] + y);
                out->positions[3 * v + 2] = (float)(off[2] + z);
                VID(x, y, z) = v;
            }
    /* each face: axis a fixed at 0 or n, the other two axes b, c spanning the grid */
    for (int a = 0; a < 3; a++)
        for (int side = 0; side < 2; side++)
            for (int i = 0; i < n; i++)
                for (int j = 0; j < n; j++) {
                    int p[4][3];
                    for (int k = 0; k < 4; k++) {
                        int di = k == 1 || k == 2, dj = k >= 2;
                        p[k][a] = side ? n : 0;
                        p[k][(a + 1) % 3] = i + di;
                        p[k][(a + 2) % 3] = j + dj;
                    }
                    long v[4];
                    for (int k = 0; k < 4; k++) v[k] = VID(p[k][0], p[k][1], p[k][2]);
                    long t = (long)out->triangle_count;
                    if (scene_data_reserve(out, 0, 2, 0) < 0) return -1;
                    uint32_t *ix = out->indices + 3 * t;
                    ix[0] = (uint32_t)v[0]; ix[1] = (uint32_t)v[1]; ix[2] = (uint32_t)v[2];
                    ix[3] = (uint32_t)v[0]; ix[4] = (uint32_t)v[2]; ix[5] = (uint32_t)v[3];
                    out->tri_material[t] = out->tri_material[t + 1] = 0;
                }
#undef VID
    free(id);
    return 0;
}

int solid_inside(const double q[3], const void *p)
{
    const solid_desc *s = p;
    if (s->kind == 0) {
        double d2 = 0;
        for (int k = 0; k < 3; k++) d2 += (q[k] - s->a[k]) * (q[k] - s->a[k]);
        double r = s->b[0] * (1.0 - 1e-6);
        return d2 < r * r;
    }
    for (int k = 0; k < 3; k++)
        if (!(q[k] > s->a[k] && q[k] < s->b[k])) return 0;
    return 1;
}

/* Whether float f holds x exactly. */
static int float_is(float f, double x) { return (double)f == x; }

int solid_inside_convex(const double q[3], const void *p)
{
    const scene_data *sd = p;
    double c[3] = { 0, 0, 0 }, lo = INFINITY, hi = -INFINITY;
    for (size_t i = 0; i < sd->vertex_count; i++)
        for (int k = 0; k < 3; k++) {
            c[k] += sd->positions[3 * i + k] / (double)sd->vertex_count;
            lo = fmin(lo, sd->positions[3 * i + k]);
            hi = fmax(hi, sd->positions[3 * i + k]);
        }
    for (size_t t = 0; t < sd->triangle_count; t++) {
        const float *a = sd->positions + 3 * (size_t)sd->indices[3 * t];
        const float *b = sd->positions + 3 * (size_t)sd->indices[3 * t + 1];
        const float *d = sd->positions + 3 * (size_t)sd->indices[3 * t + 2];
        double e1[3], e2[3], n[3];
        for (int k = 0; k < 3; k++) { e1[k] = (double)b[k] - a[k]; e2[k] = (double)d[k] - a[k]; }
        n[0] = e1[1] * e2[2] - e1[2] * e2[1];
        n[1] = e1[2] * e2[0] - e1[0] * e2[2];
        n[2] = e1[0] * e2[1] - e1[1] * e2[0];
        double nl = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        if (!(nl > 0)) continue;
        double sq = 0, sc = 0;
        for (int k = 0; k < 3; k++) { sq += (q[k] - a[k]) * n[k] / nl; sc += (c[k] - a[k]) * n[k] / nl; }
        /* the centroid is on the inner side: q must be on it too, by the margin */
        if (!(sq * (sc < 0 ? -1.0 : 1.0) > 1e-9 * (hi - lo))) return 0;
    }
    return 1;
}

void hard_aim_rays(const scene_data *sd, const double in[3], solid_inside_fn inside, const void *ctx,
                   size_t n, uint64_t seed, ray_buffer *rb)
{
    const hard_aim_opts old = { 0.5, 10.0, 90.0, 1000.0, 0 };
    hard_aim_rays_opt(sd, in, inside, ctx, &old, n, seed, rb);
}

void hard_aim_rays_opt(const scene_data *sd, const double in[3], solid_inside_fn inside, const void *ctx,
                       const hard_aim_opts *opt, size_t n, uint64_t seed, ray_buffer *rb)
{
    ray_buffer_alloc(rb, n);
    const double lo_sin = sin(opt->min_deg * 3.141592653589793 / 180.0);
    const double hi_sin = sin(opt->max_deg * 3.141592653589793 / 180.0) + 1e-12;
    /* vertex rays spread evenly: ray m goes through a vertex when floor((m + 1) * share)
       steps (share 0.5: every other ray, the first through an edge point) */
    size_t made = 0;
    for (uint64_t i = 0; made < n && i < 1000 * (uint64_t)n + 1000; i++) {
        uint64_t h = hash64(seed ^ (i * 7 + 3));
        size_t t = (size_t)(h % sd->triangle_count);
        const uint32_t *ix = sd->indices + 3 * t;
        int k = (int)((h >> 32) % 3);
        const float *a = sd->positions + 3 * (size_t)ix[k], *b = sd->positions + 3 * (size_t)ix[(k + 1) % 3];
        const float *c = sd->positions + 3 * (size_t)ix[(k + 2) % 3];
        float u[2], w[2];
        const int is_vertex = floor((double)(made + 1) * opt->vertex_share) > floor((double)made * opt->vertex_share);
        hash_uniform2(seed, i, 1, 0, u);
        hash_uniform2(seed, i, 2, 0, w);
        double p[3], nrm[3], e1[3], e2[3], size = 0;
        for (int q = 0; q < 3; q++) {
            p[q] = is_vertex ? (double)a[q] : (double)(float)((double)a[q] + (double)u[0] * ((double)b[q] - a[q]));
            e1[q] = (double)b[q] - a[q];
            e2[q] = (double)c[q] - a[q];
            size = fmax(size, fabs(e1[q]));
        }
        nrm[0] = e1[1] * e2[2] - e1[2] * e2[1];
        nrm[1] = e1[2] * e2[0] - e1[0] * e2[2];
        nrm[2] = e1[0] * e2[1] - e1[1] * e2[0];
        double nl = sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
        if (!(nl > 0)) continue;
        double out_dir = (p[0] - in[0]) * nrm[0] + (p[1] - in[1]) * nrm[1] + (p[2] - in[2]) * nrm[2];
        for (int q = 0; q < 3; q++) nrm[q] *= (out_dir < 0 ? -1.0 : 1.0) / nl;
        /* a direction within 80 degrees of the outward normal of this triangle */
        double z = 1.0 - 2.0 * w[0], r = sqrt(fmax(0.0, 1.0 - z * z)), ph = 6.283185307179586 * w[1];
        double v[3] = { r * cos(ph), r * sin(ph), z };
        double vn = v[0] * nrm[0] + v[1] * nrm[1] + v[2] * nrm[2];
        if (vn < 0) { for (int q = 0; q < 3; q++) v[q] -= 2 * vn * nrm[q]; vn = -vn; }
        if (vn < lo_sin || vn > hi_sin) continue; /* the angle to the plane: asin(vn) */
        double past[3];
        for (int q = 0; q < 3; q++) past[q] = p[q] - 0.05 * size * v[q];
        if (!inside(past, ctx)) continue; /* would only touch the solid at an edge */
        float o[3], d[3];
        int exact = 1;
        for (int q = 0; q < 3; q++) {
            /* volatile: GCC 12 at -O3 otherwise computed dd from the unrounded sum
               (seen here: rays the check below had to reject) */
            volatile float of = (float)(p[q] + opt->origin_sizes * size * v[q]);
            o[q] = of;
            double dd = p[q] - (double)o[q]; /* exact in double: both are floats */
            d[q] = (float)dd;
            exact &= float_is(d[q], dd);
        }
        if (opt->exact && !exact) continue;
        ray_buffer_set(rb, made++, o, d, 0.0f, INFINITY);
    }
    rb->count = made; /* fewer than n only if the mesh offers no such crossing */
}

void hard_grid_rays(int nc, const double off[3], size_t n, uint64_t seed, int axis_aligned, ray_buffer *rb)
{
    ray_buffer_alloc(rb, n);
    /* spacing of floats at the cube's largest coordinate: fractions are multiples of it */
    double big = 0;
    for (int q = 0; q < 3; q++) big = fmax(big, fabs(off[q]) + nc + 8);
    int ex;
    frexp(big, &ex);
    double ulp = ldexp(1.0, ex - 24), cells = 1.0 / ulp;
    for (size_t i = 0; i < n; i++) {
        uint64_t h = hash64(seed ^ (i * 0x9e37u + 11));
        int face = (int)(h % 6), kind = (int)((h >> 8) % 3); /* 0 vertex, 1 grid edge, 2 diagonal */
        int a = face / 2, side = face % 2;
        int ci = 1 + (int)((h >> 16) % (uint64_t)(nc - 2)), cj = 1 + (int)((h >> 32) % (uint64_t)(nc - 2));
        double s = cells > 2 ? (double)(1 + (hash64(h) % (uint64_t)(cells - 1))) * ulp : 0.5;
        double u = kind == 0 ? 0 : s, v = kind == 0 ? 0 : kind == 1 ? 0 : s;
        if (kind == 1 && (h >> 40) % 2) { v = s; u = 0; } /* an edge along the other axis */
        double p[3];
        p[a] = off[a] + (side ? nc : 0);
        p[(a + 1) % 3] = off[(a + 1) % 3] + ci + u;
        p[(a + 2) % 3] = off[(a + 2) % 3] + cj + v;
        /* direction: inward along axis a, tangential parts in quarters in [-1, 1] */
        double d[3];
        d[a] = side ? -1.0 : 1.0;
        uint64_t g = hash64(h ^ 0x5bd1e995u);
        if (axis_aligned) {
            d[(a + 1) % 3] = (g & 1) ? -0.0 : 0.0;
            d[(a + 2) % 3] = (g & 2) ? -0.0 : 0.0;
        } else {
            d[(a + 1) % 3] = ((double)(int)(g % 9) - 4.0) / 4.0;
            d[(a + 2) % 3] = ((double)(int)((g >> 8) % 9) - 4.0) / 4.0;
        }
        float o[3], df[3];
        for (int q = 0; q < 3; q++) {
            o[q] = (float)(p[q] - 4.0 * d[q]);
            df[q] = (float)d[q];
        }
        ray_buffer_set(rb, i, o, df, 0.0f, INFINITY);
    }
}
