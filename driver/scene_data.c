/* Growable arrays of scene_data. */
#include "scene_data.h"

#include <stdlib.h>
#include <string.h>

void scene_data_free(scene_data *s)
{
    free(s->positions);
    free(s->normals);
    free(s->indices);
    free(s->tri_material);
    free(s->base_color);
    memset(s, 0, sizeof *s);
}

/* Resizes *p to cap elements of size sz. */
static int resize(void **p, size_t cap, size_t sz)
{
    void *q = realloc(*p, cap * sz);
    if (!q) return -1;
    *p = q;
    return 0;
}

static size_t next_capacity(size_t cap, size_t need)
{
    size_t c = cap ? cap : 1024;
    while (c < need) c *= 2;
    return c;
}

long scene_data_reserve(scene_data *s, size_t nv, size_t nt, int with_normals)
{
    size_t v0 = s->vertex_count, t0 = s->triangle_count;
    if (nv > ((size_t)1 << 36) || nt > ((size_t)1 << 36)) return -1;
    if (v0 + nv > s->vertex_cap || (with_normals && !s->normals)) {
        size_t cap = next_capacity(s->vertex_cap, v0 + nv);
        if (resize((void **)&s->positions, 3 * cap, sizeof(float))) return -1;
        if (s->normals || with_normals) {
            int fresh = !s->normals;
            if (resize((void **)&s->normals, 3 * cap, sizeof(float))) return -1;
            if (fresh) memset(s->normals, 0, 3 * v0 * sizeof(float));
        }
        s->vertex_cap = cap;
    }
    if (t0 + nt > s->triangle_cap) {
        size_t cap = next_capacity(s->triangle_cap, t0 + nt);
        if (resize((void **)&s->indices, 3 * cap, sizeof(uint32_t)) ||
            resize((void **)&s->tri_material, cap, sizeof(uint32_t)))
            return -1;
        s->triangle_cap = cap;
    }
    if (s->normals) memset(s->normals + 3 * v0, 0, 3 * nv * sizeof(float));
    s->vertex_count += nv;
    s->triangle_count += nt;
    return (long)v0;
}
long scene_data_add_material(scene_data *s, float r, float g, float b)
{
    float *c = realloc(s->base_color, 3 * (s->material_count + 1) * sizeof(float));
    if (!c) return -1;
    s->base_color = c;
    c[3 * s->material_count] = r;
    c[3 * s->material_count + 1] = g;
    c[3 * s->material_count + 2] = b;
    return (long)s->material_count++;
}
