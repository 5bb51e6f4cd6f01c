/* Ray generation (see raygen.h). */
#include "raygen.h"
#include "sampling.h"
#include "shade.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int raygen_random(const rs_scene *scene, size_t n, uint64_t seed, ray_buffer *out)
{
    if (ray_buffer_alloc(out, n) != 0) return -1;
    rs_scene_info info;
    rs_scene_get_info(scene, &info);
    float lo[3], ext[3];
    for (int k = 0; k < 3; k++) {
        float a = info.bounds_min[k], b = info.bounds_max[k];
        if (!(a <= b)) { a = -1; b = 1; }
        float m = 0.05f * (b - a);
        lo[k] = a - m;
        ext[k] = (b - a) + 2 * m;
    }
    for (size_t i = 0; i < n; i++) {
        float u[2], w[2];
        hash_uniform2(seed, i, 1, 0, u);
        hash_uniform2(seed, i, 2, 0, w);
        float o[3] = { lo[0] + u[0] * ext[0], lo[1] + u[1] * ext[1], lo[2] + w[0] * ext[2] };
        float v[2];
        hash_uniform2(seed, i, 3, 0, v);
        float z = 1.0f - 2.0f * v[0], r = sqrtf(fmaxf(0.0f, 1.0f - z * z)), phi = 6.28318530718f * v[1];
        float d[3] = { r * cosf(phi), r * sinf(phi), z };
        (void)w[1];
        ray_buffer_set(out, i, o, d, 0.0f, INFINITY);
    }
    return 0;
}

static void normalize3(float v[3])
{
    float l = sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (l > 0) { v[0] /= l; v[1] /= l; v[2] /= l; }
}

static void cross3(const float a[3], const float b[3], float c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

/* The camera's unit forward and right directions and its up (right x forward). */
static void camera_basis(const camera *c, float fwd[3], float right[3], float up[3])
{
    for (int k = 0; k < 3; k++) fwd[k] = c->at[k] - c->eye[k];
    normalize3(fwd);
    cross3(fwd, c->up, right);
    normalize3(right);
    cross3(right, fwd, up);
}

void raygen_camera_ray(const camera *c, int w, int h, int x, int y, int s, int jitter,
                       uint64_t seed, float o[3], float d[3])
{
    float fwd[3], right[3], up[3];
    camera_basis(c, fwd, right, up);
    float th = tanf(0.5f * c->fovy_deg * 3.14159265f / 180.0f), aspect = (float)w / (float)h;
    float j[2] = { 0.5f, 0.5f };
    if (jitter) hash_uniform2(seed, (uint64_t)y * (uint64_t)w + (uint64_t)x, (uint64_t)s, 0, j);
    float px = (2.0f * ((float)x + j[0]) / (float)w - 1.0f) * th * aspect;
    float py = (1.0f - 2.0f * ((float)y + j[1]) / (float)h) * th;
    for (int k = 0; k < 3; k++) {
        o[k] = c->eye[k];
        d[k] = fwd[k] + px * right[k] + py * up[k];
    }
    normalize3(d);
}

/* raygen_camera_ray for a row of pixels, as an SPMD loop: the pixel coordinates and the
   jitter (a 64-bit hash and an integer division per pixel) in a scalar pass, the camera
   arithmetic in a `#pragma omp simd` loop over blocks, the same operations in the same
   order (normalize3's division by 1 where l = 0 leaves d as it is). */
enum { CAM_BLOCK = 256 };

#pragma omp declare simd uniform(fx, fy, fz, rx, ry, rz, ux, uy, uz) notinbranch
static inline void camera_dir(float px, float py, float fx, float fy, float fz, float rx, float ry, float rz,
                              float ux, float uy, float uz, float *dx, float *dy, float *dz)
{
    float x = fx + px * rx + py * ux, y = fy + px * ry + py * uy, z = fz + px * rz + py * uz;
    float l = sqrtf(x * x + y * y + z * z), q = l > 0 ? l : 1.0f;
    *dx = x / q;
    *dy = y / q;
    *dz = z / q;
}

void raygen_camera_rays(const camera *c, int w, int h, const uint32_t *pix, size_t npix, int s, int jitter,
                        uint64_t seed, ray_buffer *rb, size_t first)
{
    float fwd[3], right[3], up[3];
    camera_basis(c, fwd, right, up);
    const float th = tanf(0.5f * c->fovy_deg * 3.14159265f / 180.0f), aspect = (float)w / (float)h;
    const float fw = (float)w, fh = (float)h;
    _Alignas(64) float sx[CAM_BLOCK], sy[CAM_BLOCK];
    for (size_t b = 0; b < npix; b += CAM_BLOCK) {
        size_t m = npix - b < CAM_BLOCK ? npix - b : CAM_BLOCK;
        for (size_t k = 0; k < m; k++) { /* the sample's position in the image */
            uint32_t p = pix[b + k], x = p % (uint32_t)w, y = p / (uint32_t)w;
            float j[2] = { 0.5f, 0.5f };
            if (jitter) hash_uniform2(seed, (uint64_t)y * (uint64_t)w + (uint64_t)x, (uint64_t)s, 0, j);
            sx[k] = (float)x + j[0];
            sy[k] = (float)y + j[1];
        }
        float *dx = rb->dir_x + first + b, *dy = rb->dir_y + first + b, *dz = rb->dir_z + first + b;
        float *ox = rb->org_x + first + b, *oy = rb->org_y + first + b, *oz = rb->org_z + first + b;
        float *tn = rb->tnear + first + b, *tf = rb->tfar + first + b;
#pragma omp simd aligned(sx, sy : 64)
        for (size_t k = 0; k < m; k++) {
            float px = (2.0f * sx[k] / fw - 1.0f) * th * aspect;
            float py = (1.0f - 2.0f * sy[k] / fh) * th;
            camera_dir(px, py, fwd[0], fwd[1], fwd[2], right[0], right[1], right[2], up[0], up[1], up[2], &dx[k],
                       &dy[k], &dz[k]);
            ox[k] = c->eye[0];
            oy[k] = c->eye[1];
            oz[k] = c->eye[2];
            tn[k] = 0.0f;
            tf[k] = INFINITY;
        }
    }
}

int raygen_camera(const camera *c, int w, int h, int spp, uint64_t seed, ray_buffer *out)
{
    size_t n = (size_t)w * (size_t)h * (size_t)spp;
    if (ray_buffer_alloc(out, n) != 0) return -1;
    size_t i = 0;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++)
            for (int s = 0; s < spp; s++, i++) {
                float o[3], d[3];
                raygen_camera_ray(c, w, h, x, y, s, spp > 1, seed, o, d);
                ray_buffer_set(out, i, o, d, 0.0f, INFINITY);
            }
    return 0;
}

int raygen_diffuse(const rs_scene *scene, const scene_data *sd, const ray_buffer *cam,
                   uint64_t seed, ray_buffer *out, uint32_t **prim_out)
{
    size_t n = cam->count, cap = n ? n : 1;
    rs_hit *hits = malloc(cap * sizeof *hits);
    sample_id *ids = malloc(cap * sizeof *ids);
    uint32_t *src = malloc(cap * sizeof *src), *order = malloc(cap * sizeof *order);
    int rc = -1;
    if (hits && ids && src && order && ray_buffer_alloc(out, n) == 0) {
        rs_rays rr = ray_buffer_view(cam);
        rs_options opt;
        rs_options_default(&opt);
        opt.threads = 2;
        rs_trace_closest(scene, &rr, n, hits, &opt);
        for (size_t i = 0; i < n; i++) ids[i] = (sample_id){ (uint32_t)i, 0 };
        /* the renderer's own bounce stage: same offset, same sampling */
        shade_ctx sc = { sd, 8, seed, 1.0f, NULL };
        size_t m = shade_spawn_bounces(&sc, cam, hits, ids, 0, out, src, order);
        out->count = m;
        rc = 0;
        if (prim_out) {
            *prim_out = malloc((m ? m : 1) * sizeof **prim_out);
            if (!*prim_out) rc = -1;
            else
                for (size_t j = 0; j < m; j++) (*prim_out)[j] = hits[src[j]].prim;
        }
    }
    free(hits);
    free(ids);
    free(src);
    free(order);
    return rc;
}
