/* Hard numerical cases shared by the tests and the bench: closed meshes and rays aimed
 * exactly at their edges and vertices. */
#ifndef RS_HARDCASES_H
#define RS_HARDCASES_H

#include <stddef.h>
#include <stdint.h>
#include "rayfile.h"
#include "scene_data.h"

/* Closed UV sphere (shared vertices, 2K(K-1) triangles) of the given radius and centre. */
int hard_sphere(int k, const double center[3], double radius, scene_data *out);

/* Closed bipyramid: a regular k-gon of the given radius in the xz-plane through the centre
   and two apexes at +-radius on y, 2k triangles with shared vertices; each apex is a vertex
   of k triangles (a fan where rounding has k chances to open a hole). */
int hard_bipyramid(int k, const double center[3], double radius, scene_data *out);

/* A closed cube [0, n]^3 whose faces are n x n grids of unit squares (2 triangles each):
   every vertex on the integer grid, then translated by offset (exact while |offset| + n
   fits in 24 bits of a float). */
int hard_grid_cube(int n, const double offset[3], scene_data *out);

/* Whether point q lies strictly inside a solid (used to keep only rays that enter it). */
typedef int (*solid_inside_fn)(const double q[3], const void *ctx);

/* A sphere or a box as a solid, for hard_aim_rays. */
typedef struct solid_desc {
    int kind;             /* 0 sphere (center, radius), 1 box (lo, hi) */
    double a[3], b[3];    /* sphere: a = centre, b[0] = radius; box: a = lo, b = hi */
} solid_desc;
int solid_inside(const double q[3], const void *solid_desc_ptr);
/* Inside a closed convex mesh (ctx: the scene_data; its triangles oriented by its
   centroid): strictly on the inner side of every triangle's plane, by a margin of 1e-9 of
   the mesh's size. */
int solid_inside_convex(const double q[3], const void *scene_data_ptr);

/* What rays hard_aim_rays_opt makes. */
typedef struct hard_aim_opts {
    double vertex_share;      /* share of rays through a vertex; the rest through edge points */
    double min_deg, max_deg;  /* angle between the ray and the crossed triangle's plane */
    double origin_sizes;      /* origin this many triangle sizes from the crossing point */
    int exact;                /* 0: direction = point - float origin, rounded; 1: only rays
                                 for which that difference is exact (origin + 1 * direction
                                 is the point) */
} hard_aim_opts;

/* n rays that cross the closed mesh's surface at one of its vertices (every other ray) or
   at a point of one of its edges (the others, the point rounded to float), from outside,
   at least 10 degrees away from grazing the triangle, and going on into the solid (checked
   with inside at a short distance past the point), so every one must hit: a miss is a
   hole. center is a point inside the mesh, used to orient the triangles' normals. The
   inside test decides what "into the solid" means: solid_inside_convex is the mesh's own;
   solid_inside's sphere is a UV sphere's only while the mesh's dihedral angles stay below
   the rays' 10-degree minimum (K >= 48), else a ray may skim between the two and miss
   legitimately. */
void hard_aim_rays(const scene_data *sd, const double center[3], solid_inside_fn inside,
                   const void *ctx, size_t n, uint64_t seed, ray_buffer *out);
/* The same with chosen kinds of rays (hard_aim_rays: vertex share 0.5, 10..90 degrees,
   1000 sizes, not exact). Fewer than n rays only if the mesh offers no such crossing. */
void hard_aim_rays_opt(const scene_data *sd, const double center[3], solid_inside_fn inside,
                       const void *ctx, const hard_aim_opts *opt, size_t n, uint64_t seed,
                       ray_buffer *out);

/* n rays that pass exactly (in exact arithmetic on their float inputs) through a vertex,
   a grid edge or a diagonal edge of an interior cell of hard_grid_cube(n_cells, offset),
   entering the cube from outside at 10+ degrees from grazing: the inputs are dyadic, so
   origin = point - 4 * direction is exact. Every ray must hit; a miss is a hole. With
   axis_aligned, the directions are (+-0, +-0, +-1)-like: axis-aligned rays, including
   -0 components. */
void hard_grid_rays(int n_cells, const double offset[3], size_t n, uint64_t seed, int axis_aligned,
                    ray_buffer *out);

#endif /* RS_HARDCASES_H */
