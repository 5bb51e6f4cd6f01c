/* The wide-packet kernel's frustum test at one width, exported for the tests
 * (tests/test_frustum): what the frustum keeps of a node's children beside what the rays,
 * one by one, meet; and what its leaf cull leaves out beside what the watertight test,
 * ray by ray, accepts. */
#include <string.h>

#include "frustum.h"
#include "kernels.h"
#include "stats.h"
#include "triangle_test.h"

/* The packet of rays [0, n) into r (groups past n invalid) and its frustum; 0 when it
   takes none. */
static int packet_frustum(const rs_rays *rays, size_t n, vray *r, unsigned *valid, frustum *fr)
{
    memset(r, 0, FP_GROUPS * sizeof *r); /* groups past n stay unread (valid 0) */
    for (int g = 0; g < FP_GROUPS; g++) {
        const size_t gb = (size_t)g * RS_W;
        const int m = gb >= n ? 0 : n - gb < (size_t)RS_W ? (int)(n - gb) : RS_W;
        valid[g] = m ? vmovemask(ray_load_group(rays, gb, m, &r[g])) : 0u;
    }
    return frustum_setup(r, valid, fr);
}

int RS_SYM(rs_frustum_cull_check)(const rs_rays *rays, size_t n, const float *tris, int count, unsigned *culled,
                                  unsigned *hit)
{
    if (n > FP_RAYS || count < 1 || count > RS_W) return -1;
    vray r[FP_GROUPS];
    unsigned valid[FP_GROUPS];
    frustum fr;
    if (!packet_frustum(rays, n, r, valid, &fr) || !fr.one_origin) return 0;
    float block[9 * RS_W + RS_W] = { 0 }; /* the leaf's structure-of-arrays block, padded (scene.h) */
    for (int k = 0; k < count; k++)
        for (int c = 0; c < 9; c++) block[c * count + k] = tris[9 * k + c];
    *culled = frustum_cull(&fr, block, (uint32_t)count);
    *hit = 0;
    for (int k = 0; k < count; k++)
        for (int g = 0; g < FP_GROUPS; g++) {
            if (!valid[g]) continue;
            vfloat t, u, v;
            if (vmovemask(tri_watertight(&r[g], r[g].tfar, tris + 9 * k, &t, &u, &v)) & valid[g]) *hit |= 1u << k;
        }
    return 1;
}

int RS_SYM(rs_frustum_check)(const rs_rays *rays, size_t n, const float *boxes, int nc, unsigned *kept,
                             unsigned *met)
{
    if (n > FP_RAYS || nc < 1 || nc > RS_W) return -1;
    vray r[FP_GROUPS];
    unsigned valid[FP_GROUPS];
    frustum fr;
    if (!packet_frustum(rays, n, r, valid, &fr)) return 0;
    wnode nd;
    memset(&nd, 0, sizeof nd);
    for (int c = 0; c < RS_W; c++)
        for (int a = 0; a < 3; a++) {
            nd.plane[PLANE_LO_X + a][c] = c < nc ? boxes[6 * c + a] : __builtin_inff();
            nd.plane[PLANE_HI_X + a][c] = c < nc ? boxes[6 * c + 3 + a] : -__builtin_inff();
        }
    vfloat tf[FP_GROUPS], te;
    for (int g = 0; g < FP_GROUPS; g++) tf[g] = r[g].tfar;
    *kept = frustum_children(&fr, &nd, packet_tfar(tf, valid), &te);
    /* each ray against each child: the robust test of the ray-by-ray path */
    *met = 0;
    for (int c = 0; c < nc; c++)
        for (int g = 0; g < FP_GROUPS; g++) {
            if (!valid[g]) continue;
            const box_bounds b = { vsplat(boxes[6 * c]), vsplat(boxes[6 * c + 1]), vsplat(boxes[6 * c + 2]),
                                   vsplat(boxes[6 * c + 3]), vsplat(boxes[6 * c + 4]), vsplat(boxes[6 * c + 5]) };
            const box_ray br = box_ray_of(&r[g], r[g].tfar);
            vfloat tn, tx;
            box_slabs(&br, box_sides_signed(b, r[g].ix < 0.0f, r[g].iy < 0.0f, r[g].iz < 0.0f), (box_mode){ 1, 1 },
                      &tn, &tx);
            if (vle_bits(tn, tx, valid[g])) *met |= 1u << c;
        }
    return 1;
}
