/* OBJ import (driver/scene_obj.cpp, issue 17): a corpus of files this test writes, valid
 * and broken, through the loader and through raysift info / trace. Every valid file gives
 * the triangle count computed here (polygons of n vertices: n - 2 triangles); every broken
 * one is refused in one line naming the file and the line, with exit status 2 from the
 * command and no output; --lenient loads what it can and counts what it skipped. Then OBJ
 * copies of procedural and (when present) shared scenes, written here from their loaded
 * triangles with usemtl / MTL colours, load to the same positions, triangles and
 * materials and give the same hits, bit for bit, as the originals. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "raygen.h"
#include "tap.h"
#include "testutil.h"

static const char *write_text(const char *name, const char *text)
{
    static char p[512];
    snprintf(p, sizeof p, "%s", tu_path(name));
    tu_write_file(p, text, strlen(text));
    return p;
}

typedef struct valid_case {
    const char *name, *text;
    size_t triangles, materials, skipped_primitives;
} valid_case;

static void valid(void)
{
    write_text("two.mtl", "newmtl red\nKd 1 0 0\n\nnewmtl blue\r\nKd 0 0 1\r\n");
    const valid_case cases[] = {
        { "tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", 1, 1, 0 },
        { "quad.obj", "# a quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n\nf 1 2 3 4\n", 2, 1, 0 },
        { "pentagon.obj", "v 0 0 0\nv 2 0 0\nv 3 1 0\nv 1 2 0\nv -1 1 0\nf 1 2 3 4 5\n", 3, 1, 0 },
        { "negative.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 0 0 1\nf -4 -3 -1\n", 2, 1, 0 },
        { "slashes.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\n"
                         "f 1/1 2/2 3/3\nf 1//1 2//1 3//1\nf 1/1/1 2/2/1 3/3/1\n", 3, 1, 0 },
        { "groups.obj", "o thing\ng a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\ns 1\nf 1 2 3\ng b\ns off\nf 2 4 3\n", 2, 1, 0 },
        { "crlf.obj", "v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 2 3\r\n", 1, 1, 0 },
        { "w_colour.obj", "v 0 0 0 1\nv 1 0 0 1 0 0\nv 0 1 0 0 1 0\nf 1 2 3\n", 1, 1, 0 },
        { "materials.obj", "mtllib two.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nusemtl red\nf 1 2 3\nusemtl blue\nf 2 4 3\n"
                           "usemtl red\nf 1 2 4\n", 3, 2, 0 },
        { "lines.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nl 1 2\np 3\nf 1 2 3\n", 1, 1, 2 },
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        const char *p = write_text(cases[i].name, cases[i].text);
        char path[512];
        snprintf(path, sizeof path, "%s", p);
        scene_data s;
        char err[1024];
        int rc = scene_load_obj(path, &s, 0, err, sizeof err);
        ok(rc == 0 && s.triangle_count == cases[i].triangles && s.material_count == cases[i].materials &&
               s.skipped_primitives == cases[i].skipped_primitives,
           "%s: %zu triangles, %zu materials, %zu points and lines skipped (%s)", cases[i].name, cases[i].triangles,
           cases[i].materials, cases[i].skipped_primitives, rc ? err : "ok");
        if (rc == 0) {
            if (!strcmp(cases[i].name, "materials.obj"))
                ok(s.base_color[3 * s.tri_material[0]] == 1.0f && s.base_color[3 * s.tri_material[1] + 2] == 1.0f &&
                       s.tri_material[2] == s.tri_material[0],
                   "materials.obj: usemtl gives each face its MTL Kd colour");
            if (!strcmp(cases[i].name, "negative.obj"))
                ok(s.indices[3] == 0 && s.indices[4] == 1 && s.indices[5] == 3, "negative.obj: relative indices resolved");
            scene_data_free(&s);
        }
        tu_cli_scene(path, (long)cases[i].triangles, (long)cases[i].triangles);
    }
}

typedef struct bad_case {
    const char *name, *text, *want;
    size_t lenient_triangles; /* kept (an unreadable vertex is NaN: its triangles dropped); 0: none */
} bad_case;

static void broken(void)
{
    const bad_case cases[] = {
        { "bad_number.obj", "v 0 0 0\nv 1 x 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 1 3 4\n", ":2: a vertex needs 3", 1 },
        { "few_coords.obj", "v 0 0 0\nv 1 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 1 3 4\n", ":2: a vertex needs", 1 },
        { "index_zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\nf 1 2 3\n", ":4: face vertex '0'", 1 },
        { "index_past.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n", ":5: face vertex '9'", 1 },
        { "negative_far.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 -2 -1\nf 1 2 3\n", ":4: face vertex '-4'", 1 },
        { "two_vertices.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\nf 1 2 3\n", ":4: a face needs at least 3", 1 },
        { "unknown.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nfrobnicate 1 2\nf 1 2 3\n", ":4: unknown statement 'frobnicate'", 1 },
        { "freeform.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\ncstype bezier\ncurv 0 1 1 2\nf 1 2 3\n", ":4: free-form geometry", 1 },
        { "no_mtl.obj", "mtllib missing.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "material library", 1 },
        { "no_material.obj", "mtllib two.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl green\nf 1 2 3\n", ":5: usemtl green", 1 },
        { "empty.obj", "# nothing\n", "no triangles", 0 },
        { "only_lines.obj", "v 0 0 0\nv 1 0 0\nl 1 2\n", "no triangles", 0 },
        { "no_vertices.obj", "f 1 2 3\nf 1 2 3\n", ":1: face vertex '1'", 0 }, /* fuzz_obj found: lenient kept them */
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        char path[512];
        snprintf(path, sizeof path, "%s", write_text(cases[i].name, cases[i].text));
        scene_data s;
        char err[1024];
        int rc = scene_load_obj(path, &s, 0, err, sizeof err);
        ok(rc == -1 && strstr(err, cases[i].want) && strstr(err, cases[i].name) && !strchr(err, '\n'),
           "%s: refused in one line naming the file and the problem (%s)", cases[i].name, err);
        if (rc == 0) scene_data_free(&s);
        rc = scene_load_obj(path, &s, SCENE_LENIENT | SCENE_QUIET, err, sizeof err);
        if (cases[i].lenient_triangles) {
            rs_scene *rs = NULL;
            rs_scene_info info;
            memset(&info, 0, sizeof info);
            if (rc == 0) {
                rs_mesh m = scene_data_mesh(&s);
                if (rs_scene_create(&m, NULL, &rs) == RS_OK) rs_scene_get_info(rs, &info);
            }
            ok(rc == 0 && s.skipped_unreadable >= 1 && info.triangles - info.dropped_index - info.dropped_nonfinite == cases[i].lenient_triangles,
               "%s --lenient: %zu triangle(s) kept, the rest counted as skipped or dropped (%s)", cases[i].name,
               cases[i].lenient_triangles, rc ? err : "ok");
            rs_scene_destroy(rs);
        } else {
            ok(rc == -1 && strstr(err, "no triangles"), "%s --lenient: still no triangles, refused (%s)", cases[i].name, err);
        }
        if (rc == 0) scene_data_free(&s);
        tu_cli_scene(path, -1, cases[i].lenient_triangles ? (long)cases[i].lenient_triangles : -1);
    }
    /* bytes that are not text */
    const char nul[] = "v 0 0 0\nv 1 0 0\0\nv 0 1 0\nf 1 2 3\n";
    char path[512];
    snprintf(path, sizeof path, "%s", tu_path("nul.obj"));
    tu_write_file(path, nul, sizeof nul - 1);
    scene_data s;
    char err[1024];
    int rc = scene_load_obj(path, &s, SCENE_LENIENT, err, sizeof err);
    ok(rc == -1 && strstr(err, "NUL"), "a NUL byte: not an OBJ text file, refused even --lenient (%s)", err);
    if (rc == 0) scene_data_free(&s);
}

/* Writes sd as OBJ (+ MTL: one material per scene material, Kd its colour) at path; the
   floats printed with 9 significant digits, which read back to the same float. */
static void write_obj(const scene_data *sd, const char *path, const char *mtl_name)
{
    char mtl_path[600];
    snprintf(mtl_path, sizeof mtl_path, "%s", path);
    char *slash = strrchr(mtl_path, '/');
    snprintf(slash + 1, sizeof mtl_path - (size_t)(slash + 1 - mtl_path), "%s", mtl_name);
    FILE *m = fopen(mtl_path, "w");
    for (size_t k = 0; k < sd->material_count; k++)
        fprintf(m, "newmtl m%zu\nKd %.9g %.9g %.9g\n", k, sd->base_color[3 * k], sd->base_color[3 * k + 1],
                sd->base_color[3 * k + 2]);
    fclose(m);
    FILE *f = fopen(path, "w");
    fprintf(f, "# written by tests/test_obj from %s\nmtllib %s\n", sd->source, mtl_name);
    for (size_t v = 0; v < sd->vertex_count; v++)
        fprintf(f, "v %.9g %.9g %.9g\n", sd->positions[3 * v], sd->positions[3 * v + 1], sd->positions[3 * v + 2]);
    uint32_t cur = UINT32_MAX;
    for (size_t t = 0; t < sd->triangle_count; t++) {
        if (sd->tri_material[t] != cur) fprintf(f, "usemtl m%u\n", cur = sd->tri_material[t]);
        fprintf(f, "f %u %u %u\n", sd->indices[3 * t] + 1, sd->indices[3 * t + 1] + 1, sd->indices[3 * t + 2] + 1);
    }
    fclose(f);
}

static void round_trip(const char *arg)
{
    scene_data a;
    rs_scene *sa;
    if (tu_load(arg, &a, &sa) != 0) return;
    char name[128], path[512];
    snprintf(name, sizeof name, "copy_%s.obj", arg);
    for (char *c = name; *c; c++)
        if (*c == ':') *c = '_';
    snprintf(path, sizeof path, "%s", tu_path(name));
    write_obj(&a, path, "copy.mtl");
    scene_data b;
    char err[1024];
    int rc = scene_load_obj(path, &b, 0, err, sizeof err);
    if (!ok(rc == 0, "%s as OBJ loads (%s)", arg, rc ? err : "ok")) {
        rs_scene_destroy(sa);
        scene_data_free(&a);
        return;
    }
    int same_tris = a.triangle_count == b.triangle_count && a.vertex_count == b.vertex_count &&
                    memcmp(a.positions, b.positions, 3 * a.vertex_count * sizeof(float)) == 0 &&
                    memcmp(a.indices, b.indices, 3 * a.triangle_count * sizeof(uint32_t)) == 0;
    int same_colours = 1;
    for (size_t t = 0; same_colours && t < a.triangle_count; t++)
        same_colours = memcmp(a.base_color + 3 * a.tri_material[t], b.base_color + 3 * b.tri_material[t], 12) == 0;
    ok(same_tris && same_colours, "%s as OBJ: the same %zu vertices (bit for bit), %zu triangles and their colours", arg,
       a.vertex_count, a.triangle_count);
    rs_mesh mb = scene_data_mesh(&b);
    rs_scene *sb = NULL;
    rs_scene_create(&mb, NULL, &sb);
    ray_buffer rays;
    raygen_random(sa, tu_fast() ? 20000 : 200000, 5, &rays);
    rs_rays r = ray_buffer_view(&rays);
    rs_hit *ha = malloc(rays.count * sizeof *ha), *hb = malloc(rays.count * sizeof *hb);
    rs_trace_closest(sa, &r, rays.count, ha, NULL);
    rs_trace_closest(sb, &r, rays.count, hb, NULL);
    size_t hits = 0;
    for (size_t i = 0; i < rays.count; i++) hits += ha[i].prim != RS_INVALID;
    ok(memcmp(ha, hb, rays.count * sizeof *ha) == 0, "%s as OBJ: %zu random rays, %zu hits, the same records bit for bit",
       arg, rays.count, hits);
    free(ha);
    free(hb);
    ray_buffer_free(&rays);
    rs_scene_destroy(sb);
    rs_scene_destroy(sa);
    scene_data_free(&a);
    scene_data_free(&b);
}

int main(void)
{
    valid();
    broken();
    round_trip("proc:room");
    round_trip("proc:forest:20000");
    round_trip("cornellbox-glossy");
    if (!tu_fast()) {
        round_trip("conference");
        round_trip("sibenik");
        round_trip("dragon");
    }
    return tap_done();
}
