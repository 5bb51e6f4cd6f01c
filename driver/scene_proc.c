/* Built-in procedural scenes: no files needed, deterministic for a given spec.
 *   room            a closed room (floor, walls, ceiling) with boxes, a table and spheres
 *   forest[:N]      ground plane, many small plants, open sky; about N triangles (default 174000)
 *   soup[:N[:SEED]] N random triangles in the unit cube (default 10000, seed 1)
 *   sphere[:K]      a closed UV sphere of 2*K*(K-1) triangles (default K 64), shared vertices
 */
#include "scene_data.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct rng {
    uint64_t s;
} rng;

/* splitmix64: a tiny, well-mixed generator; deterministic across platforms. */
static uint64_t rng_next(rng *r)
{
    uint64_t z = (r->s += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

/* Uniform in [0, 1). */
static float rng_float(rng *r) { return (float)(rng_next(r) >> 40) * 0x1p-24f; }

typedef struct builder {
    scene_data *s;
    int failed;
} builder;

static long add_vertex(builder *b, float x, float y, float z)
{
    long v = scene_data_reserve(b->s, 1, 0, 0);
    if (v < 0) { b->failed = 1; return 0; }
    float *p = b->s->positions + 3 * v;
    p[0] = x; p[1] = y; p[2] = z;
    return v;
}

static void add_tri(builder *b, long a, long c, long d, long mat)
{
    long t0 = (long)b->s->triangle_count;
    if (scene_data_reserve(b->s, 0, 1, 0) < 0) { b->failed = 1; return; }
    uint32_t *ix = b->s->indices + 3 * t0;
    ix[0] = (uint32_t)a; ix[1] = (uint32_t)c; ix[2] = (uint32_t)d;
    b->s->tri_material[t0] = (uint32_t)mat;
}

/* Quad p0 p1 p2 p3 (in order around it) as two triangles. */
static void add_quad(builder *b, const float *p0, const float *p1, const float *p2, const float *p3,
                     long mat)
{
    long a = add_vertex(b, p0[0], p0[1], p0[2]), c = add_vertex(b, p1[0], p1[1], p1[2]);
    long d = add_vertex(b, p2[0], p2[1], p2[2]), e = add_vertex(b, p3[0], p3[1], p3[2]);
    add_tri(b, a, c, d, mat);
    add_tri(b, a, d, e, mat);
}

/* Axis-aligned box lo..hi, closed (12 triangles). */
static void add_box(builder *b, const float lo[3], const float hi[3], long mat)
{
    float c[8][3];
    for (int i = 0; i < 8; i++) {
        c[i][0] = i & 1 ? hi[0] : lo[0];
        c[i][1] = i & 2 ? hi[1] : lo[1];
        c[i][2] = i & 4 ? hi[2] : lo[2];
    }
    long v[8];
    for (int i = 0; i < 8; i++) v[i] = add_vertex(b, c[i][0], c[i][1], c[i][2]);
    static const int f[6][4] = { { 0, 2, 3, 1 }, { 4, 5, 7, 6 }, { 0, 1, 5, 4 },
                                 { 2, 6, 7, 3 }, { 0, 4, 6, 2 }, { 1, 3, 7, 5 } };
    for (int i = 0; i < 6; i++) {
        add_tri(b, v[f[i][0]], v[f[i][1]], v[f[i][2]], mat);
        add_tri(b, v[f[i][0]], v[f[i][2]], v[f[i][3]], mat);
    }
}

/* Closed UV sphere with shared vertices (poles are single vertices): 2*k*(k-1) triangles. */
static void add_sphere(builder *b, float cx, float cy, float cz, float r, int k, long mat)
{
    long north = add_vertex(b, cx, cy + r, cz);
    long first = (long)b->s->vertex_count;
    for (int i = 1; i < k; i++) {
        double th = M_PI * i / k;
        for (int j = 0; j < 2 * k; j++) {
            double ph = M_PI * j / k;
            add_vertex(b, cx + (float)(r * sin(th) * cos(ph)), cy + (float)(r * cos(th)),
                       cz + (float)(r * sin(th) * sin(ph)));
        }
    }
    long south = add_vertex(b, cx, cy - r, cz);
    int w = 2 * k;
    for (int j = 0; j < w; j++) add_tri(b, north, first + (j + 1) % w, first + j, mat);
    for (int i = 0; i < k - 2; i++)
        for (int j = 0; j < w; j++) {
            long a = first + i * w + j, c = first + i * w + (j + 1) % w;
            long d = a + w, e = c + w;
            add_tri(b, a, c, e, mat);
            add_tri(b, a, e, d, mat);
        }
    long last = first + (long)(k - 2) * w;
    for (int j = 0; j < w; j++) add_tri(b, south, last + j, last + (j + 1) % w, mat);
}

static void set_camera(scene_data *s, float ex, float ey, float ez, float ax, float ay, float az,
                       float fov)
{
    s->has_camera = 1;
    s->cam = (camera){ { ex, ey, ez }, { ax, ay, az }, { 0, 1, 0 }, fov };
}

static void make_room(builder *b)
{
    scene_data *s = b->s;
    long white = scene_data_add_material(s, 0.75f, 0.75f, 0.75f);
    long red = scene_data_add_material(s, 0.7f, 0.15f, 0.1f);
    long green = scene_data_add_material(s, 0.15f, 0.6f, 0.2f);
    long wood = scene_data_add_material(s, 0.55f, 0.35f, 0.2f);
    long blue = scene_data_add_material(s, 0.2f, 0.3f, 0.7f);
    float L = 10, H = 4, D = 8;
    /* floor, ceiling, walls: each a grid of 8x8 quads so the room has shared edges */
    for (int i = 0; i < 8; i++)
        for (int j = 0; j < 8; j++) {
            float x0 = L * i / 8, x1 = L * (i + 1) / 8, z0 = D * j / 8, z1 = D * (j + 1) / 8;
            add_quad(b, (float[]){ x0, 0, z0 }, (float[]){ x0, 0, z1 }, (float[]){ x1, 0, z1 },
                     (float[]){ x1, 0, z0 }, white);
            add_quad(b, (float[]){ x0, H, z0 }, (float[]){ x1, H, z0 }, (float[]){ x1, H, z1 },
                     (float[]){ x0, H, z1 }, white);
        }
    add_quad(b, (float[]){ 0, 0, 0 }, (float[]){ L, 0, 0 }, (float[]){ L, H, 0 }, (float[]){ 0, H, 0 }, white);
    add_quad(b, (float[]){ 0, 0, D }, (float[]){ 0, H, D }, (float[]){ L, H, D }, (float[]){ L, 0, D }, white);
    add_quad(b, (float[]){ 0, 0, 0 }, (float[]){ 0, H, 0 }, (float[]){ 0, H, D }, (float[]){ 0, 0, D }, red);
    add_quad(b, (float[]){ L, 0, 0 }, (float[]){ L, 0, D }, (float[]){ L, H, D }, (float[]){ L, H, 0 }, green);
    /* a table: top and four legs */
    add_box(b, (float[]){ 3, 0.9f, 2.5f }, (float[]){ 7, 1.0f, 5.5f }, wood);
    float legs[4][2] = { { 3.1f, 2.6f }, { 6.8f, 2.6f }, { 3.1f, 5.3f }, { 6.8f, 5.3f } };
    for (int i = 0; i < 4; i++)
        add_box(b, (float[]){ legs[i][0], 0, legs[i][1] }, (float[]){ legs[i][0] + 0.1f, 0.9f, legs[i][1] + 0.1f }, wood);
    add_box(b, (float[]){ 0.8f, 0, 5.5f }, (float[]){ 2.0f, 2.2f, 7.2f }, blue);
    add_sphere(b, 4.2f, 1.4f, 3.6f, 0.4f, 24, red);
    add_sphere(b, 5.8f, 1.3f, 4.4f, 0.3f, 16, green);
    add_sphere(b, 8.0f, 0.8f, 2.0f, 0.8f, 32, white);
    set_camera(s, 9.5f, 2.8f, 7.5f, 4.5f, 1.0f, 3.5f, 60.0f);
}

/* Ground plane and plants; the plant count is chosen so the total is close to target. */
static void make_forest(builder *b, size_t target, uint64_t seed)
{
    scene_data *s = b->s;
    long ground = scene_data_add_material(s, 0.35f, 0.3f, 0.2f);
    long leaf = scene_data_add_material(s, 0.2f, 0.5f, 0.15f);
    long bark = scene_data_add_material(s, 0.4f, 0.25f, 0.15f);
    long flower = scene_data_add_material(s, 0.8f, 0.7f, 0.2f);
    rng r = { seed };
    float size = 100.0f;
    int g = 64; /* ground grid: 2*64*64 = 8192 triangles, gently rolling */
    long base = (long)s->vertex_count;
    for (int i = 0; i <= g; i++)
        for (int j = 0; j <= g; j++) {
            float x = size * i / g - size / 2, z = size * j / g - size / 2;
            add_vertex(b, x, 0.3f * sinf(0.13f * x) * cosf(0.11f * z), z);
        }
    for (int i = 0; i < g; i++)
        for (int j = 0; j < g; j++) {
            long a = base + i * (g + 1) + j;
            add_tri(b, a, a + 1, a + g + 2, ground);
            add_tri(b, a, a + g + 2, a + g + 1, ground);
        }
    /* a plant: a 5-sided trunk (10 triangles) and 3 crossed leaf cards of 2x3 quads
       (36 triangles), or a small flower tuft (12 triangles) */
    size_t remaining = target > s->triangle_count ? target - s->triangle_count : 0;
    while (remaining >= 12 && !b->failed) {
        float px = (rng_float(&r) - 0.5f) * size * 0.98f, pz = (rng_float(&r) - 0.5f) * size * 0.98f;
        float py = 0.3f * sinf(0.13f * px) * cosf(0.11f * pz);
        float h = 0.3f + 1.7f * rng_float(&r) * rng_float(&r), w = 0.15f * h;
        float rot = 6.2831853f * rng_float(&r);
        if (remaining >= 46 && rng_float(&r) < 0.7f) {
            long tb = (long)s->vertex_count;
            for (int k = 0; k < 5; k++) {
                float a = rot + 1.2566371f * k;
                add_vertex(b, px + 0.08f * w * cosf(a), py - 0.05f, pz + 0.08f * w * sinf(a));
                add_vertex(b, px + 0.05f * w * cosf(a), py + 0.5f * h, pz + 0.05f * w * sinf(a));
            }
            for (int k = 0; k < 5; k++) {
                long a0 = tb + 2 * k, a1 = tb + 2 * ((k + 1) % 5);
                add_tri(b, a0, a1, a1 + 1, bark);
                add_tri(b, a0, a1 + 1, a0 + 1, bark);
            }
            for (int c = 0; c < 3; c++) {
                float a = rot + 1.0471976f * c, ca = cosf(a), sa = sinf(a);
                long cb = (long)s->vertex_count;
                for (int yy = 0; yy <= 3; yy++)
                    for (int xx = 0; xx <= 2; xx++) {
                        float u = (xx - 1.0f) * 2.0f * w * (1.0f - yy / 4.0f), hy = 0.3f * h + 0.7f * h * yy / 3.0f;
                        add_vertex(b, px + u * ca, py + hy, pz + u * sa);
                    }
                for (int yy = 0; yy < 3; yy++)
                    for (int xx = 0; xx < 2; xx++) {
                        long a0 = cb + yy * 3 + xx;
                        add_tri(b, a0, a0 + 1, a0 + 4, leaf);
                        add_tri(b, a0, a0 + 4, a0 + 3, leaf);
                    }
            }
            remaining -= 46;
        } else {
            long cb = (long)s->vertex_count;
            add_vertex(b, px, py + 0.4f * h, pz);
            for (int k = 0; k < 6; k++) {
                float a = rot + 1.0471976f * k;
                add_vertex(b, px + 0.6f * w * cosf(a), py, pz + 0.6f * w * sinf(a));
                add_vertex(b, px + 1.2f * w * cosf(a + 0.5f), py + 0.25f * h, pz + 1.2f * w * sinf(a + 0.5f));
            }
            for (int k = 0; k < 6; k++) {
                long a0 = cb + 1 + 2 * k, a1 = cb + 1 + 2 * ((k + 1) % 6);
                add_tri(b, a0, a1, a0 + 1, leaf);
                add_tri(b, a0 + 1, cb, a1, flower);
            }
            remaining -= 12;
        }
    }
    set_camera(s, -30.0f, 4.0f, -30.0f, 0.0f, 1.0f, 0.0f, 60.0f);
}

static void make_soup(builder *b, size_t n, uint64_t seed)
{
    long mat = scene_data_add_material(b->s, 0.7f, 0.7f, 0.7f);
    rng r = { seed };
    for (size_t i = 0; i < n && !b->failed; i++) {
        float c[3] = { rng_float(&r), rng_float(&r), rng_float(&r) };
        float sz = 0.002f + 0.05f * rng_float(&r) * rng_float(&r);
        long v[3];
        for (int k = 0; k < 3; k++)
            v[k] = add_vertex(b, c[0] + sz * (rng_float(&r) - 0.5f), c[1] + sz * (rng_float(&r) - 0.5f),
                              c[2] + sz * (rng_float(&r) - 0.5f));
        add_tri(b, v[0], v[1], v[2], mat);
    }
    set_camera(b->s, 0.5f, 0.5f, 2.2f, 0.5f, 0.5f, 0.5f, 45.0f);
}

/* Parses "name[:a[:b]]" numbers; returns the number of fields read after the name. */
static int parse_args(const char *spec, size_t namelen, unsigned long long *a, unsigned long long *b,
                      char *err, size_t errlen)
{
    const char *p = spec + namelen;
    int got = 0;
    unsigned long long *dst[2] = { a, b };
    while (*p == ':' && got < 2) {
        char *end;
        p++;
        if (*p < '0' || *p > '9') break;
        unsigned long long v = strtoull(p, &end, 10);
        *dst[got++] = v;
        p = end;
    }
    if (*p != '\0') {
        snprintf(err, errlen, "proc:%s: expected %.*s[:N[:SEED]] with whole numbers", spec, (int)namelen, spec);
        return -1;
    }
    return got;
}

int scene_make_procedural(const char *spec, scene_data *out, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    snprintf(out->source, sizeof out->source, "proc:%s", spec);
    builder b = { out, 0 };
    unsigned long long a = 0, c = 1;
    const size_t max_tris = 100000000ull;
    if (strncmp(spec, "room", 4) == 0 && (spec[4] == 0)) {
        make_room(&b);
    } else if (strncmp(spec, "forest", 6) == 0 && (spec[6] == 0 || spec[6] == ':')) {
        a = 174000;
        if (parse_args(spec, 6, &a, &c, err, errlen) < 0) return -1;
        if (a < 10000 || a > max_tris) {
            snprintf(err, errlen, "proc:%s: forest size must be 10000..%zu triangles", spec, max_tris);
            return -1;
        }
        make_forest(&b, (size_t)a, c);
    } else if (strncmp(spec, "soup", 4) == 0 && (spec[4] == 0 || spec[4] == ':')) {
        a = 10000;
        if (parse_args(spec, 4, &a, &c, err, errlen) < 0) return -1;
        if (a < 1 || a > max_tris) {
            snprintf(err, errlen, "proc:%s: soup size must be 1..%zu triangles", spec, max_tris);
            return -1;
        }
        make_soup(&b, (size_t)a, c);
    } else if (strncmp(spec, "sphere", 6) == 0 && (spec[6] == 0 || spec[6] == ':')) {
        a = 64;
        if (parse_args(spec, 6, &a, &c, err, errlen) < 0) return -1;
        if (a < 3 || a > 4096) {
            snprintf(err, errlen, "proc:%s: sphere resolution must be 3..4096", spec);
            return -1;
        }
        add_sphere(&b, 0, 0, 0, 1, (int)a, scene_data_add_material(out, 0.7f, 0.7f, 0.7f));
        set_camera(out, 0, 0, 3.5f, 0, 0, 0, 45.0f);
    } else {
        snprintf(err, errlen, "proc:%s: unknown procedural scene (expected room, forest[:N], soup[:N[:SEED]], sphere[:K])", spec);
        return -1;
    }
    if (b.failed) {
        scene_data_free(out);
        snprintf(err, errlen, "proc:%s: out of memory", spec);
        return -1;
    }
    return 0;
}
