/* Ray generation for tests, tools and the bench: random rays through a scene's box,
 * pinhole camera rays, and one cosine-weighted diffuse bounce per camera ray that hits. */
#ifndef RS_RAYGEN_H
#define RS_RAYGEN_H

#include <stdint.h>
#include "rayfile.h"
#include "scene_data.h"

/* n rays with origins uniform in the scene's box (enlarged by 10%) and directions uniform
   on the sphere; tnear 0, tfar +inf. Returns 0, or -1 when out of memory. */
int raygen_random(const rs_scene *scene, size_t n, uint64_t seed, ray_buffer *out);

/* Camera ray of pixel (x, y), sample s of a w x h image: jittered when jitter is set
   (the jitter depends only on pixel, sample and seed), else through the pixel centre. */
void raygen_camera_ray(const camera *c, int w, int h, int x, int y, int s, int jitter,
                       uint64_t seed, float o[3], float d[3]);

/* raygen_camera_ray's rays (the same bits) for sample s of the npix pixels pix (row-major
   indices), written to rb's rays [first, first + npix) with tnear 0 and tfar +inf; an
   SPMD loop (the renderer's ray generation). */
void raygen_camera_rays(const camera *c, int w, int h, const uint32_t *pix, size_t npix, int s, int jitter,
                        uint64_t seed, ray_buffer *rb, size_t first);

/* w*h*spp camera rays, pixel-major in rows (pixel (x,y), samples consecutive). */
int raygen_camera(const camera *c, int w, int h, int spp, uint64_t seed, ray_buffer *out);

/* The diffuse bounce of each camera ray that hits, made by the renderer's bounce stage
   (shade.c: hit point from barycentrics, offset off the surface on the incoming side,
   cosine-weighted direction), grouped by material. prim_out (optional, malloc'd)
   receives each bounce's source triangle. */
int raygen_diffuse(const rs_scene *scene, const scene_data *sd, const ray_buffer *camera_rays,
                   uint64_t seed, ray_buffer *out, uint32_t **prim_out);

#endif /* RS_RAYGEN_H */
