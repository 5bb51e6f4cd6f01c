/* Deterministic sampling helpers shared by ray generation and the renderer: a counter-based
 * hash (so a sample's random numbers depend only on pixel, sample and bounce), an
 * orthonormal basis, cosine-weighted hemisphere directions, and the self-intersection
 * offset of Waechter & Binder, "A Fast and Robust Method for Avoiding Self-Intersection"
 * (Ray Tracing Gems, 2019). */
#ifndef RS_SAMPLING_H
#define RS_SAMPLING_H

#include <math.h>
#include <stdint.h>
#include <string.h>

/* A 64-bit mix of the key (splitmix64 finaliser). */
static inline uint64_t hash64(uint64_t x)
{
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
}

/* Two uniform numbers in [0, 1) for (seed, a, b, c, dimension pair). */
static inline void hash_uniform2(uint64_t seed, uint64_t a, uint64_t b, uint64_t c, float out[2])
{
    uint64_t h = hash64(seed ^ hash64(a ^ hash64(b ^ hash64(c))));
    out[0] = (float)(h >> 40) * 0x1p-24f;
    out[1] = (float)((h >> 16) & 0xffffff) * 0x1p-24f;
}

/* Orthonormal basis (t, b) around unit n: Duff et al., "Building an Orthonormal Basis,
   Revisited", JCGT 2017. */
static inline void onb(const float n[3], float t[3], float b[3])
{
    float sign = copysignf(1.0f, n[2]);
    float a = -1.0f / (sign + n[2]);
    float c = n[0] * n[1] * a;
    t[0] = 1.0f + sign * n[0] * n[0] * a; t[1] = sign * c; t[2] = -sign * n[0];
    b[0] = c; b[1] = sign + n[1] * n[1] * a; b[2] = -n[1];
}

/* Cosine-weighted direction about unit normal n from uniforms u. */
static inline void cosine_direction(const float n[3], const float u[2], float d[3])
{
    float t[3], b[3];
    onb(n, t, b);
    float r = sqrtf(u[0]), phi = 6.28318530718f * u[1];
    float x = r * cosf(phi), y = r * sinf(phi), z = sqrtf(fmaxf(0.0f, 1.0f - u[0]));
    for (int k = 0; k < 3; k++) d[k] = x * t[k] + y * b[k] + z * n[k];
}

/* Moves p off its surface along n (pointing to the side the new ray leaves): by a number
   of ulps that grows with |p| (integer offset on the float's bits), or by a small absolute
   amount near the origin where ulps are tiny. Waechter & Binder 2019. */
static inline void offset_origin(const float p[3], const float n[3], float out[3])
{
    const float origin = 1.0f / 32.0f, float_scale = 1.0f / 65536.0f, int_scale = 256.0f;
    for (int k = 0; k < 3; k++) {
        int32_t of = (int32_t)(int_scale * n[k]);
        int32_t bits;
        memcpy(&bits, &p[k], 4);
        bits += p[k] < 0 ? -of : of;
        float pi;
        memcpy(&pi, &bits, 4);
        out[k] = fabsf(p[k]) < origin ? p[k] + float_scale * n[k] : pi;
    }
}

#endif /* RS_SAMPLING_H */
