/* A scene as the driver holds it before the library builds its BVH: everything rendering
 * needs and nothing more (positions, indices, optional per-vertex normals, one base
 * colour per material) plus the camera the manifest suggests. */
#ifndef RS_SCENE_DATA_H
#define RS_SCENE_DATA_H

#include <stddef.h>
#include <stdint.h>

#include "raysift.h"

typedef struct camera {
    float eye[3], at[3], up[3];
    float fovy_deg; /* vertical field of view */
} camera;

typedef struct scene_data {
    float *positions;       /* 3 per vertex */
    float *normals;         /* 3 per vertex, or NULL; a zero normal means "use the face's" */
    size_t vertex_count;
    uint32_t *indices;      /* 3 per triangle; 0xFFFFFFFF marks an index that was out of range */
    uint32_t *tri_material; /* per triangle, into base_color */
    size_t triangle_count;
    float *base_color;      /* 3 per material (linear RGB) */
    size_t material_count;
    size_t skipped_primitives; /* points and lines, which a triangle tracer ignores */
    size_t skipped_unreadable; /* SCENE_LENIENT: parts skipped because they could not be read */
    int has_camera;
    camera cam;
    char source[1024];      /* file path or procedural name */
    size_t vertex_cap, triangle_cap; /* allocated capacities (private to scene_data.c) */
} scene_data;

/* Frees every array and zeroes the struct. */
void scene_data_free(scene_data *s);

/* The library's view of the scene's triangles (no copy: valid while s is). */
static inline rs_mesh scene_data_mesh(const scene_data *s)
{
    rs_mesh m = { s->positions, s->vertex_count, s->indices, s->triangle_count };
    return m;
}

/* Appends room for nv vertices and nt triangles (amortised growth). Returns the first new
   vertex index, or -1 when out of memory. */
long scene_data_reserve(scene_data *s, size_t nv, size_t nt, int with_normals);

/* Adds a material and returns its index, or -1 when out of memory. */
long scene_data_add_material(scene_data *s, float r, float g, float b);

/* Loader flags. */
#define SCENE_QUIET 1u   /* no warnings on stderr */
#define SCENE_LENIENT 2u /* skip what cannot be read (counted, warned once per kind) instead of
                            refusing the file */

/* Loads a glTF 2.0 file (.glb or .gltf) through tinygltf (driver/scene_gltf.cpp): strict
   (the file whole and right, or refused) unless flags has SCENE_LENIENT.
   Returns 0, or -1 with a one-line reason in err naming the file and the first problem. */
int scene_load_gltf(const char *path, scene_data *out, unsigned flags, char *err, size_t errlen);

/* The same from bytes in memory (binary if they start with "glTF", else JSON; external
   files are not read). */
int scene_load_gltf_memory(const unsigned char *data, size_t size, scene_data *out, unsigned flags, char *err,
                           size_t errlen);

/* Loads a Wavefront OBJ file through tinyobjloader (driver/scene_obj.cpp): polygons
   triangulated, usemtl as materials (MTL Kd as the colour, libraries read beside the file);
   strict unless SCENE_LENIENT, with the glTF loader's rules. Same return contract. */
int scene_load_obj(const char *path, scene_data *out, unsigned flags, char *err, size_t errlen);

/* The same from text in memory (no material libraries are read). */
int scene_load_obj_memory(const char *data, size_t size, scene_data *out, unsigned flags, char *err, size_t errlen);

/* Builds a procedural scene from a spec such as "room", "forest:200000", "soup:1000:7"
   (driver/scene_proc.c). Returns 0, or -1 with a reason in err. */
int scene_make_procedural(const char *spec, scene_data *out, char *err, size_t errlen);

/* Resolves a scene argument (driver/scene_load.c): a .glb/.gltf/.obj path, a manifest name from
   scenes/ (assets under $RAYSIFT_SCENES, else ../shared/scenes), or "proc:SPEC". */
int scene_load(const char *arg, scene_data *out, unsigned flags, char *err, size_t errlen);

#endif /* RS_SCENE_DATA_H */
