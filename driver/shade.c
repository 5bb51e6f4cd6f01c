/* The shading stages as SPMD loops (see shade.h; the light model, the origin offset and
 * their reasons are in the scalar twin, shade_ref.c, which this matches bit for bit).
 *
 * Each stage goes over the hits in blocks of SHADE_BLOCK, grouped by material as the stream
 * filter leaves them (Gribble & Ramani 2008): a gather pass reads each hit's triangle,
 * material and random numbers into SoA arrays (scattered reads: scalar), one
 * `#pragma omp simd` loop does the per-hit arithmetic on them with helpers declared
 * `omp declare simd`, and a scatter pass writes the results where they go. The sine and
 * cosine of the bounce angle are taken in the gather pass: a vectorised sinf (glibc's
 * libmvec, allowed only under -ffast-math) is not the scalar sinf bit for bit, and the
 * images must not change. Same operations in the same order as the twin, no fast-math,
 * no FMA contraction (-ffp-contract=off), so the vector lanes give the twin's bits;
 * fmaxf/fminf are written as comparisons, equal to them on the values that reach them
 * (no NaN, no signed zero that matters: see each). Both sides of a choice are computed
 * and then selected: GCC does not turn a branch around a floating-point operation (which
 * might trap, -ftrapping-math) into a select, and the loop would stay scalar.
 *
 * Lanes: a block is padded to a multiple of SHADE_LANES with inactive lanes (zeros) so the
 * vector loop runs whole vectors only; the counters count the block's lanes as issued and
 * its hits as active (tools/simd_check.sh checks the loops are vectorised). */
#include "shade.h"
#include "shade_groups.h"
#include "sampling.h"

#include <math.h>
#include <string.h>

enum { SHADE_BLOCK = 256, SHADE_LANES = 16 };
#define SHADE_ALIGN _Alignas(64)

/* Unit geometric normal of the triangle (a, b, c), flipped to face against d; the twin's
   facing_normal on values. */
#pragma omp declare simd notinbranch
static inline void normal_v(float ax, float ay, float az, float bx, float by, float bz, float cx, float cy,
                            float cz, float dx, float dy, float dz, float *nx, float *ny, float *nz)
{
    double e1x = (double)bx - ax, e1y = (double)by - ay, e1z = (double)bz - az;
    double e2x = (double)cx - ax, e2y = (double)cy - ay, e2z = (double)cz - az;
    double mx = e1y * e2z - e1z * e2y, my = e1z * e2x - e1x * e2z, mz = e1x * e2y - e1y * e2x;
    double l = sqrt(mx * mx + my * my + mz * mz);
    l = l > 0 ? l : 1;
    double s = mx * dx + my * dy + mz * dz > 0 ? -1.0 : 1.0;
    *nx = (float)(s * mx / l);
    *ny = (float)(s * my / l);
    *nz = (float)(s * mz / l);
}

/* max(s, |x|) as fmaxf(s, fabsf(x)) gives it: s is never NaN, and a NaN x leaves s. */
#pragma omp declare simd notinbranch
static inline float max_abs(float s, float x)
{
    float a = fabsf(x);
    return a > s ? a : s;
}

/* The twin's offset_origin on one coordinate (Waechter & Binder 2019). */
#pragma omp declare simd notinbranch
static inline float offset_coord(float p, float n)
{
    int32_t of = (int32_t)(256.0f * n), bits;
    memcpy(&bits, &p, 4);
    bits += p < 0 ? -of : of;
    float pi, near = p + (1.0f / 65536.0f) * n; /* both computed: a select, not a branch */
    memcpy(&pi, &bits, 4);
    return fabsf(p) < 1.0f / 32.0f ? near : pi;
}

/* The sky's radiance in direction d (the twin's sky). */
#pragma omp declare simd notinbranch
static inline void sky_v(float dx, float dy, float dz, float *r, float *g, float *b)
{
    float l = sqrtf(dx * dx + dy * dy + dz * dz);
    float q = dy / (l > 0 ? l : 1.0f); /* dy / l where l > 0; no division to guard (a select) */
    float y = l > 0 ? q : 0.0f;
    float a = y > 0 ? y : 0.0f;
    *r = 1.0f - 0.4f * a;
    *g = 1.0f - 0.25f * a;
    *b = 1.0f;
}

/* One block of cnt elements run as lanes lanes (cnt padded to SHADE_LANES). */
static size_t count_block(const shade_ctx *c, size_t cnt)
{
    size_t lanes = (cnt + SHADE_LANES - 1) / SHADE_LANES * SHADE_LANES;
    if (c->stats) {
        c->stats->shade_ops += lanes / c->width;
        c->stats->shade_issued += lanes;
        c->stats->shade_active += cnt;
    }
    return lanes;
}

/* Stage 1's SoA block: inputs gathered per hit, outputs scattered. */
typedef struct spawn_block {
    SHADE_ALIGN float ax[SHADE_BLOCK], ay[SHADE_BLOCK], az[SHADE_BLOCK];
    SHADE_ALIGN float bx[SHADE_BLOCK], by[SHADE_BLOCK], bz[SHADE_BLOCK];
    SHADE_ALIGN float cx[SHADE_BLOCK], cy[SHADE_BLOCK], cz[SHADE_BLOCK];
    SHADE_ALIGN float dx[SHADE_BLOCK], dy[SHADE_BLOCK], dz[SHADE_BLOCK];  /* incoming direction */
    SHADE_ALIGN float hu[SHADE_BLOCK], hv[SHADE_BLOCK];                   /* barycentrics */
    SHADE_ALIGN float r0[SHADE_BLOCK], cphi[SHADE_BLOCK], sphi[SHADE_BLOCK]; /* u0, cos, sin of 2 pi u1 */
    SHADE_ALIGN float ox[SHADE_BLOCK], oy[SHADE_BLOCK], oz[SHADE_BLOCK];  /* bounce origin */
    SHADE_ALIGN float qx[SHADE_BLOCK], qy[SHADE_BLOCK], qz[SHADE_BLOCK];  /* bounce direction */
} spawn_block;

/* The per-hit arithmetic of stage 1 over lanes [0, m): normal, hit point, origin offset,
   cosine-weighted direction (the twin's operations in its order). */
static void spawn_lanes(spawn_block *B, size_t m)
{
#pragma omp simd aligned(B : 64)
    for (size_t k = 0; k < m; k++) {
        float nx, ny, nz;
        normal_v(B->ax[k], B->ay[k], B->az[k], B->bx[k], B->by[k], B->bz[k], B->cx[k], B->cy[k], B->cz[k],
                 B->dx[k], B->dy[k], B->dz[k], &nx, &ny, &nz);
        float u = B->hu[k], v = B->hv[k], w0 = 1.0f - u - v;
        float px = w0 * B->ax[k] + u * B->bx[k] + v * B->cx[k];
        float py = w0 * B->ay[k] + u * B->by[k] + v * B->cy[k];
        float pz = w0 * B->az[k] + u * B->bz[k] + v * B->cz[k];
        float scale = max_abs(0.0f, px);
        scale = max_abs(scale, py);
        scale = max_abs(scale, pz);
        scale = max_abs(scale, B->ax[k] - px);
        scale = max_abs(scale, B->bx[k] - px);
        scale = max_abs(scale, B->cx[k] - px);
        scale = max_abs(scale, B->ay[k] - py);
        scale = max_abs(scale, B->by[k] - py);
        scale = max_abs(scale, B->cy[k] - py);
        scale = max_abs(scale, B->az[k] - pz);
        scale = max_abs(scale, B->bz[k] - pz);
        scale = max_abs(scale, B->cz[k] - pz);
        float off = scale * 0x1p-15f;
        float o2x = offset_coord(px, nx), o2y = offset_coord(py, ny), o2z = offset_coord(pz, nz);
        float xx = px + off * nx, xy = py + off * ny, xz = pz + off * nz;
        B->ox[k] = fabsf(xx - px) > fabsf(o2x - px) ? xx : o2x;
        B->oy[k] = fabsf(xy - py) > fabsf(o2y - py) ? xy : o2y;
        B->oz[k] = fabsf(xz - pz) > fabsf(o2z - pz) ? xz : o2z;
        /* onb (Duff et al. 2017) and the cosine-weighted direction */
        float sign = copysignf(1.0f, nz);
        float a = -1.0f / (sign + nz);
        float c = nx * ny * a;
        float tx = 1.0f + sign * nx * nx * a, ty = sign * c, tz = -sign * nx;
        float bx = c, by = sign + ny * ny * a, bz = -ny;
        float r = sqrtf(B->r0[k]);
        float x = r * B->cphi[k], y = r * B->sphi[k];
        float zz = 1.0f - B->r0[k];
        float z = sqrtf(zz > 0.0f ? zz : 0.0f); /* fmaxf(0, 1 - u0): 1 - u0 > 0 for u0 < 1 */
        B->qx[k] = x * tx + y * bx + z * nx;
        B->qy[k] = x * ty + y * by + z * ny;
        B->qz[k] = x * tz + y * bz + z * nz;
    }
}

size_t shade_spawn_bounces(const shade_ctx *c, const ray_buffer *prim, const rs_hit *h1,
                           const sample_id *ids, int keep_layout, ray_buffer *bounce,
                           uint32_t *src, uint32_t *order)
{
    size_t n = prim->count;
    size_t nh = group_hits(c, h1, n, order);
    size_t nb = keep_layout ? n : nh;
    bounce->count = nb;
    if (keep_layout) {
        const float o[3] = { NAN, NAN, NAN }, d[3] = { 0, 0, 0 };
        for (size_t i = 0; i < n; i++) { ray_buffer_set(bounce, i, o, d, 0, 0); src[i] = (uint32_t)i; }
    }
    spawn_block B;
    for (size_t k0 = 0; k0 < nh; k0 += SHADE_BLOCK) {
        size_t cnt = nh - k0 < SHADE_BLOCK ? nh - k0 : SHADE_BLOCK, m = count_block(c, cnt);
        for (size_t k = 0; k < m; k++) { /* gather; padding lanes get zeros */
            if (k >= cnt) {
                B.ax[k] = B.ay[k] = B.az[k] = B.bx[k] = B.by[k] = B.bz[k] = B.cx[k] = B.cy[k] = B.cz[k] = 0;
                B.dx[k] = B.dy[k] = B.dz[k] = B.hu[k] = B.hv[k] = B.r0[k] = B.cphi[k] = B.sphi[k] = 0;
                continue;
            }
            uint32_t i = order[k0 + k];
            const rs_hit *h = &h1[i];
            const float *a = tri_vertex(c->sd, h->prim, 0), *b = tri_vertex(c->sd, h->prim, 1);
            const float *cc = tri_vertex(c->sd, h->prim, 2);
            B.ax[k] = a[0]; B.ay[k] = a[1]; B.az[k] = a[2];
            B.bx[k] = b[0]; B.by[k] = b[1]; B.bz[k] = b[2];
            B.cx[k] = cc[0]; B.cy[k] = cc[1]; B.cz[k] = cc[2];
            B.dx[k] = prim->dir_x[i]; B.dy[k] = prim->dir_y[i]; B.dz[k] = prim->dir_z[i];
            B.hu[k] = h->u; B.hv[k] = h->v;
            float u[2];
            hash_uniform2(c->seed, ids[i].pixel, ids[i].sample, 1, u);
            float phi = 6.28318530718f * u[1];
            B.r0[k] = u[0];
            B.cphi[k] = cosf(phi);
            B.sphi[k] = sinf(phi);
        }
        spawn_lanes(&B, m);
        for (size_t k = 0; k < cnt; k++) { /* scatter */
            uint32_t i = order[k0 + k];
            size_t j = keep_layout ? i : k0 + k;
            const float o[3] = { B.ox[k], B.oy[k], B.oz[k] }, d[3] = { B.qx[k], B.qy[k], B.qz[k] };
            ray_buffer_set(bounce, j, o, d, 0.0f, INFINITY);
            src[j] = i;
        }
    }
    return nb;
}

/* Stage 2's SoA block. kind: 0 no bounce (L = 0), 1 the bounce missed (sky), 2 it hit. */
typedef struct radiance_block {
    SHADE_ALIGN float ax[SHADE_BLOCK], ay[SHADE_BLOCK], az[SHADE_BLOCK];  /* the bounce hit's triangle */
    SHADE_ALIGN float bx[SHADE_BLOCK], by[SHADE_BLOCK], bz[SHADE_BLOCK];
    SHADE_ALIGN float cx[SHADE_BLOCK], cy[SHADE_BLOCK], cz[SHADE_BLOCK];
    SHADE_ALIGN float dx[SHADE_BLOCK], dy[SHADE_BLOCK], dz[SHADE_BLOCK];  /* bounce direction */
    SHADE_ALIGN float t[SHADE_BLOCK];
    SHADE_ALIGN float alb_r[SHADE_BLOCK], alb_g[SHADE_BLOCK], alb_b[SHADE_BLOCK];    /* first hit */
    SHADE_ALIGN float alb2_r[SHADE_BLOCK], alb2_g[SHADE_BLOCK], alb2_b[SHADE_BLOCK]; /* bounce hit */
    SHADE_ALIGN int32_t kind[SHADE_BLOCK];
    SHADE_ALIGN float out_r[SHADE_BLOCK], out_g[SHADE_BLOCK], out_b[SHADE_BLOCK];
} radiance_block;

/* Radiance of lanes [0, m): albedo x (0, the sky, or the bounce hit's light term). */
static void radiance_lanes(radiance_block *B, size_t m, float occ_range)
{
#pragma omp simd aligned(B : 64)
    for (size_t k = 0; k < m; k++) {
        float sr, sg, sb;
        sky_v(B->dx[k], B->dy[k], B->dz[k], &sr, &sg, &sb);
        float nx, ny, nz;
        normal_v(B->ax[k], B->ay[k], B->az[k], B->bx[k], B->by[k], B->bz[k], B->cx[k], B->cy[k], B->cz[k],
                 B->dx[k], B->dy[k], B->dz[k], &nx, &ny, &nz);
        float dl = sqrtf(B->dx[k] * B->dx[k] + B->dy[k] * B->dy[k] + B->dz[k] * B->dz[k]);
        float q = B->t[k] * dl / occ_range;
        float occ = q < 1.0f ? q : 1.0f;              /* fminf(1, q): q is never NaN for a hit */
        float up = nx * 0.0f + ny * 1.0f + nz * 0.0f; /* n2 . (0, 1, 0) as the twin sums it */
        float e = (0.3f + 0.7f * (up > 0.0f ? up : 0.0f)) * occ; /* fmaxf(0, up): a zero's sign
                                                                    is lost in 0.3 + 0.7 x */
        int kd = B->kind[k];
        float hr = B->alb2_r[k] * e, hg = B->alb2_g[k] * e, hb = B->alb2_b[k] * e; /* every lane: selects */
        float lr = kd == 2 ? hr : kd == 1 ? sr : 0.0f;
        float lg = kd == 2 ? hg : kd == 1 ? sg : 0.0f;
        float lb = kd == 2 ? hb : kd == 1 ? sb : 0.0f;
        B->out_r[k] = B->alb_r[k] * lr;
        B->out_g[k] = B->alb_g[k] * lg;
        B->out_b[k] = B->alb_b[k] * lb;
    }
}

/* The sky of lanes [0, m) (the primary misses). */
static void sky_lanes(radiance_block *B, size_t m)
{
#pragma omp simd aligned(B : 64)
    for (size_t k = 0; k < m; k++) sky_v(B->dx[k], B->dy[k], B->dz[k], &B->out_r[k], &B->out_g[k], &B->out_b[k]);
}

void shade_radiance(const shade_ctx *c, const ray_buffer *prim, const rs_hit *h1,
                    const ray_buffer *bounce, const rs_hit *h2, const uint32_t *bounce_of,
                    uint32_t *order, float *rgb)
{
    size_t n = prim->count;
    size_t nh = group_hits(c, h1, n, order);
    radiance_block B;
    /* the primary misses: the sky, a block of them at a time (order[nh..n) lists them) */
    size_t nmiss = 0;
    for (size_t i = 0; i < n; i++)
        if (h1[i].prim == RS_INVALID) order[nh + nmiss++] = (uint32_t)i;
    for (size_t k0 = 0; k0 < nmiss; k0 += SHADE_BLOCK) {
        size_t cnt = nmiss - k0 < SHADE_BLOCK ? nmiss - k0 : SHADE_BLOCK;
        size_t m = (cnt + SHADE_LANES - 1) / SHADE_LANES * SHADE_LANES;
        for (size_t k = 0; k < m; k++) {
            uint32_t i = k < cnt ? order[nh + k0 + k] : 0;
            B.dx[k] = k < cnt ? prim->dir_x[i] : 0;
            B.dy[k] = k < cnt ? prim->dir_y[i] : 0;
            B.dz[k] = k < cnt ? prim->dir_z[i] : 0;
        }
        sky_lanes(&B, m);
        for (size_t k = 0; k < cnt; k++) {
            float *o = rgb + 3 * (size_t)order[nh + k0 + k];
            o[0] = B.out_r[k]; o[1] = B.out_g[k]; o[2] = B.out_b[k];
        }
    }
    for (size_t k0 = 0; k0 < nh; k0 += SHADE_BLOCK) {
        size_t cnt = nh - k0 < SHADE_BLOCK ? nh - k0 : SHADE_BLOCK, m = count_block(c, cnt);
        for (size_t k = 0; k < m; k++) { /* gather; padding lanes and lanes without a bounce hit get zeros */
            B.ax[k] = B.ay[k] = B.az[k] = B.bx[k] = B.by[k] = B.bz[k] = B.cx[k] = B.cy[k] = B.cz[k] = 0;
            B.dx[k] = B.dy[k] = B.dz[k] = B.t[k] = 0;
            B.alb_r[k] = B.alb_g[k] = B.alb_b[k] = B.alb2_r[k] = B.alb2_g[k] = B.alb2_b[k] = 0;
            B.kind[k] = 0;
            if (k >= cnt) continue;
            uint32_t i = order[k0 + k];
            const float *alb = c->sd->base_color + 3 * (size_t)c->sd->tri_material[h1[i].prim];
            B.alb_r[k] = alb[0]; B.alb_g[k] = alb[1]; B.alb_b[k] = alb[2];
            uint32_t j = bounce_of[i];
            if (j == UINT32_MAX) continue;
            B.dx[k] = bounce->dir_x[j]; B.dy[k] = bounce->dir_y[j]; B.dz[k] = bounce->dir_z[j];
            if (h2[j].prim == RS_INVALID) { B.kind[k] = 1; continue; }
            B.kind[k] = 2;
            const float *a = tri_vertex(c->sd, h2[j].prim, 0), *b = tri_vertex(c->sd, h2[j].prim, 1);
            const float *cc = tri_vertex(c->sd, h2[j].prim, 2);
            B.ax[k] = a[0]; B.ay[k] = a[1]; B.az[k] = a[2];
            B.bx[k] = b[0]; B.by[k] = b[1]; B.bz[k] = b[2];
            B.cx[k] = cc[0]; B.cy[k] = cc[1]; B.cz[k] = cc[2];
            B.t[k] = h2[j].t;
            const float *alb2 = c->sd->base_color + 3 * (size_t)c->sd->tri_material[h2[j].prim];
            B.alb2_r[k] = alb2[0]; B.alb2_g[k] = alb2[1]; B.alb2_b[k] = alb2[2];
        }
        radiance_lanes(&B, m, c->occ_range);
        for (size_t k = 0; k < cnt; k++) { /* scatter */
            float *o = rgb + 3 * (size_t)order[k0 + k];
            o[0] = B.out_r[k]; o[1] = B.out_g[k]; o[2] = B.out_b[k];
        }
    }
}
