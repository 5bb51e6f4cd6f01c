/* glTF import (driver/scene_gltf.cpp), on files written here: node transforms (TRS and
 * matrix, nested), indexed and non-indexed primitives, several primitives and materials,
 * strips, fans, skipped lines, NaN vertices (dropped and counted by the library), the .glb
 * container, and broken or hostile files: refused with one line naming the file and the
 * first problem (strict, the default), or loaded with the broken parts skipped and counted
 * (SCENE_LENIENT); an out-of-range index refused, or with SCENE_LENIENT dropped and counted
 * by the library; required extensions refused by name; no crash. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tap.h"
#include "rayfile.h"
#include "testutil.h"

static unsigned char bin[4096];
static size_t binlen;

static size_t put_f(const float *v, size_t n)
{
    size_t off = binlen;
    memcpy(bin + binlen, v, n * 4);
    binlen += n * 4;
    return off;
}

static size_t put_raw(const void *v, size_t n)
{
    size_t off = binlen;
    memcpy(bin + binlen, v, n);
    binlen += (n + 3) & ~(size_t)3;
    return off;
}

/* Writes NAME.gltf (json with %BIN% replaced by the bin file's name) and NAME.bin. */
static const char *write_gltf(const char *name, const char *json)
{
    static char gpath[512];
    char binname[256], bpath[512];
    snprintf(binname, sizeof binname, "%s.bin", name);
    snprintf(bpath, sizeof bpath, "%s", tu_path(binname));
    tu_write_file(bpath, bin, binlen);
    char *out = malloc(strlen(json) + 512);
    const char *m = strstr(json, "%BIN%");
    if (m) sprintf(out, "%.*s%s%s", (int)(m - json), json, binname, m + 5);
    else strcpy(out, json);
    char gname[256];
    snprintf(gname, sizeof gname, "%s.gltf", name);
    snprintf(gpath, sizeof gpath, "%s", tu_path(gname));
    tu_write_file(gpath, out, strlen(out));
    free(out);
    return gpath;
}

/* Writes NAME.glb: the json (whose buffer has no uri) and the bin chunk. */
static const char *write_glb(const char *name, const char *json, size_t truncate_to)
{
    static char path[512];
    size_t jl = (strlen(json) + 3) & ~(size_t)3, bl = (binlen + 3) & ~(size_t)3;
    size_t total = 12 + 8 + jl + 8 + bl;
    unsigned char *g = calloc(1, total);
    uint32_t h[3] = { 0x46546C67u, 2, (uint32_t)total };
    memcpy(g, h, 12);
    uint32_t c0[2] = { (uint32_t)jl, 0x4E4F534Au };
    memcpy(g + 12, c0, 8);
    memset(g + 20, ' ', jl);
    memcpy(g + 20, json, strlen(json));
    uint32_t c1[2] = { (uint32_t)bl, 0x004E4942u };
    memcpy(g + 20 + jl, c1, 8);
    memcpy(g + 28 + jl, bin, binlen);
    char n[256];
    snprintf(n, sizeof n, "%s.glb", name);
    snprintf(path, sizeof path, "%s", tu_path(n));
    tu_write_file(path, g, truncate_to ? truncate_to : total);
    free(g);
    return path;
}

static int near3(const float *p, float x, float y, float z)
{
    return fabsf(p[0] - x) < 1e-5f && fabsf(p[1] - y) < 1e-5f && fabsf(p[2] - z) < 1e-5f;
}

static const float *vtx(const scene_data *s, size_t t, int k) { return s->positions + 3 * (size_t)s->indices[3 * t + k]; }

static const char *HIER_JSON =
    "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0,2]}],"
    "\"nodes\":[{\"translation\":[10,0,0],\"children\":[1]},"
    "{\"scale\":[2,2,2],\"rotation\":[0,0,0.70710678,0.70710678],\"mesh\":0},"
    "{\"matrix\":[1,0,0,0,0,1,0,0,0,0,1,0,0,0,5,1],\"mesh\":1}],"
    "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1,\"material\":0}]},"
    "{\"primitives\":[{\"attributes\":{\"POSITION\":2,\"NORMAL\":4},\"material\":1},{\"attributes\":{\"POSITION\":3}}]}],"
    "\"materials\":[{\"pbrMetallicRoughness\":{\"baseColorFactor\":[1,0,0,1]}},{\"pbrMetallicRoughness\":{\"baseColorFactor\":[0,0.5,1,1]}}],"
    "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
    "{\"bufferView\":1,\"componentType\":5123,\"count\":3,\"type\":\"SCALAR\"},"
    "{\"bufferView\":2,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
    "{\"bufferView\":2,\"byteOffset\":36,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"},"
    "{\"bufferView\":3,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}],"
    "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":36,\"byteLength\":6},"
    "{\"buffer\":0,\"byteOffset\":44,\"byteLength\":72},{\"buffer\":0,\"byteOffset\":116,\"byteLength\":36}],"
    "\"buffers\":[{\"byteLength\":152%URI%}]}";

static char *with_uri(const char *json, const char *uri)
{
    char *out = malloc(strlen(json) + 64);
    const char *m = strstr(json, "%URI%");
    sprintf(out, "%.*s%s%s", (int)(m - json), json, uri, m + 5);
    return out;
}

/* Reads a whole small file into buf; its size. */
static size_t slurp(const char *path, unsigned char *buf, size_t cap)
{
    FILE *f = fopen(path, "rb");
    size_t n = f ? fread(buf, 1, cap, f) : 0;
    if (f) fclose(f);
    return n;
}

static void put32(unsigned char *p, uint32_t v) { memcpy(p, &v, 4); }

/* Strict loading of the glb container and of what a file requires: variants of a valid glb
   (json: the hierarchy scene) with one thing wrong, each refused in one line naming the
   file and the problem; a chunk of an unknown type is skipped, as the spec says. */
static void container(const char *json)
{
    static unsigned char good[8192], b[8192 + 64];
    const size_t n = slurp(write_glb("good", json, 0), good, sizeof good);
    /* lenient: the triangles --lenient loads (-1: refused too: a container that cannot be
       read is not a part to skip) */
    struct { const char *name, *want; long lenient; } cases[] = {
        { "v1", "version 1", -1 }, { "short", "declares", -1 }, { "long", "declares", -1 }, { "chunkpast", "past the end", -1 },
        { "binfirst", "not JSON", -1 }, { "twobins", "more than one BIN", -1 }, { "tail", "truncated chunk header", -1 },
        { "unknown", NULL, 3 },
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        size_t m = n;
        memcpy(b, good, n);
        const char *c = cases[i].name;
        if (!strcmp(c, "v1")) put32(b + 4, 1);
        else if (!strcmp(c, "short")) { memset(b + n, 0, 8); m = n + 8; }                 /* header says fewer bytes */
        else if (!strcmp(c, "long")) put32(b + 8, (uint32_t)n + 8);                         /* header says more */
        else if (!strcmp(c, "chunkpast")) put32(b + 12, (uint32_t)n);                       /* JSON chunk too long */
        else if (!strcmp(c, "binfirst")) put32(b + 16, 0x004E4942u);
        else if (!strcmp(c, "twobins") || !strcmp(c, "unknown")) {                         /* a chunk appended */
            put32(b + n, 4); put32(b + n + 4, !strcmp(c, "twobins") ? 0x004E4942u : 0x12345678u); put32(b + n + 8, 0);
            m = n + 12; put32(b + 8, (uint32_t)m);
        } else if (!strcmp(c, "tail")) { memset(b + n, 0, 4); m = n + 4; put32(b + 8, (uint32_t)m); }
        char name[64], err[1024];
        snprintf(name, sizeof name, "%s.glb", c);
        tu_write_file(tu_path(name), b, m);
        scene_data s;
        int rc = scene_load_gltf(tu_path(name), &s, 1, err, sizeof err);
        tu_cli_scene(tu_path(name), cases[i].want ? -1 : 3, cases[i].lenient);
        if (!cases[i].want)
            ok(rc == 0 && s.triangle_count == 3, "glb %s: a chunk of an unknown type is skipped (%s)", c, rc ? err : "ok");
        else
            ok(rc == -1 && strstr(err, cases[i].want) && strstr(err, name) && !strchr(err, '\n'),
               "glb %s: refused in one line naming the file (%s)", c, err);
        if (rc == 0) scene_data_free(&s);
    }
    /* a required extension this loader does not implement: refused by name; lenient loads */
    const char *ext = "{\"extensionsRequired\":[\"KHR_draco_mesh_compression\"],\"extensionsUsed\":[\"KHR_draco_mesh_compression\"],";
    char *j = malloc(strlen(json) + strlen(ext) + 1);
    sprintf(j, "%s%s", ext, json + 1);
    scene_data s;
    char err[1024];
    const char *path = write_glb("required", j, 0);
    int rc = scene_load_gltf(path, &s, 1, err, sizeof err);
    ok(rc == -1 && strstr(err, "KHR_draco_mesh_compression") && strstr(err, "required.glb"),
       "a required extension not implemented is refused by name (%s)", err);
    if (rc == 0) scene_data_free(&s);
    rc = scene_load_gltf(path, &s, SCENE_QUIET | SCENE_LENIENT, err, sizeof err);
    ok(rc == 0 && s.triangle_count == 3 && s.skipped_unreadable == 1, "lenient: loaded, the requirement counted (%s)", rc ? err : "ok");
    if (rc == 0) scene_data_free(&s);
    tu_cli_scene(path, -1, 3);
    char cmd_err[1024];
    const unsigned char no_rays[16] = { 'R', 'S', 'R', 'A', 'Y', 'S', '0', '1' }; /* count 0 */
    tu_write_file(tu_path("none.rays"), no_rays, sizeof no_rays);
    char rays_path[512];
    snprintf(rays_path, sizeof rays_path, "%s", tu_path("none.rays"));
    rc = tu_run(cmd_err, sizeof cmd_err, "%s trace --scene '%s' --rays '%s' --out '%s'", tu_raysift(), path, rays_path,
                tu_path("x.hits"));
    ok(rc == 2 && strstr(cmd_err, "KHR_draco_mesh_compression") && !tu_exists(tu_path("x.hits")),
       "raysift trace refuses it: exit 2, no output (%s)", cmd_err);
    free(j);
}

static void hierarchy(void)
{
    binlen = 0;
    const float a[9] = { 0, 0, 0, 1, 0, 0, 0, 1, 0 };
    const uint16_t ia[3] = { 0, 1, 2 };
    const float b[18] = { 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 0, 1, 1 };
    const float nb[9] = { 0, 0, 1, 0, 0, 1, 0, 0, 1 };
    put_f(a, 9);
    put_raw(ia, 6);
    put_f(b, 18);
    put_f(nb, 9);
    char *j = with_uri(HIER_JSON, ",\"uri\":\"%BIN%\"");
    const char *path = write_gltf("hier", j);
    free(j);
    scene_data s;
    char err[1024];
    int rc = scene_load_gltf(path, &s, 1, err, sizeof err);
    tu_cli_scene(path, 3, 3);
    if (!ok(rc == 0, "node hierarchy file loads (%s)", rc ? err : "ok")) return;
    ok(s.triangle_count == 3 && s.vertex_count == 9, "3 triangles from 3 primitives in 2 meshes (got %zu)", s.triangle_count);
    ok(near3(vtx(&s, 0, 0), 10, 0, 0) && near3(vtx(&s, 0, 1), 10, 2, 0) && near3(vtx(&s, 0, 2), 8, 0, 0),
       "nested translation * rotation * scale applied");
    ok(near3(vtx(&s, 1, 0), 0, 0, 5) && near3(vtx(&s, 2, 2), 0, 1, 6), "a node matrix (column-major) applied");
    const float *c0 = s.base_color + 3 * s.tri_material[0], *c1 = s.base_color + 3 * s.tri_material[1];
    const float *c2 = s.base_color + 3 * s.tri_material[2];
    ok(near3(c0, 1, 0, 0) && near3(c1, 0, 0.5f, 1) && near3(c2, 0.8f, 0.8f, 0.8f), "base colours per material, grey default");
    ok(s.normals && near3(s.normals + 3 * s.indices[3], 0, 0, 1) && near3(s.normals + 3 * s.indices[6], 0, 0, 0),
       "normals where given, zero where a primitive has none");
    scene_data_free(&s);

    char *jg = with_uri(HIER_JSON, "");
    const char *glb = write_glb("hier", jg, 0);
    rc = scene_load_gltf(glb, &s, 1, err, sizeof err);
    ok(rc == 0 && s.triangle_count == 3 && near3(vtx(&s, 0, 1), 10, 2, 0), "the same scene as .glb loads the same");
    scene_data_free(&s);
    tu_cli_scene(glb, 3, 3);
    glb = write_glb("trunc", jg, 60);
    tu_cli_scene(glb, -1, -1);
    rc = scene_load_gltf(glb, &s, 1, err, sizeof err);
    ok(rc == -1 && strstr(err, "trunc.glb"), "a truncated .glb is a clear error (%s)", err);
    container(jg);
    free(jg);
}

static void modes(void)
{
    binlen = 0;
    const float p[15] = { 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 2, 0, 0 };
    put_f(p, 15);
    const char *json =
        "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
        "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"mode\":5},{\"attributes\":{\"POSITION\":0},\"mode\":6},"
        "{\"attributes\":{\"POSITION\":0},\"mode\":1},{\"attributes\":{\"POSITION\":0},\"mode\":0}]}],"
        "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":5,\"type\":\"VEC3\"}],"
        "\"bufferViews\":[{\"buffer\":0,\"byteLength\":60}],\"buffers\":[{\"byteLength\":60,\"uri\":\"%BIN%\"}]}";
    scene_data s;
    char err[1024];
    const char *path = write_gltf("modes", json);
    tu_cli_scene(path, 6, 6);
    int rc = scene_load_gltf(path, &s, 1, err, sizeof err);
    if (!ok(rc == 0, "strip/fan/lines/points file loads (%s)", rc ? err : "ok")) return;
    ok(s.triangle_count == 6, "a 5-vertex strip and a 5-vertex fan give 3 triangles each (got %zu)", s.triangle_count);
    ok(s.skipped_primitives == 2, "lines and points are skipped and counted (%zu)", s.skipped_primitives);
    /* strip triangle 1 is (v2, v1, v3): winding kept alternating; fan triangle 0 is (v1, v2, v0) */
    ok(near3(vtx(&s, 1, 0), 0, 1, 0) && near3(vtx(&s, 1, 1), 1, 0, 0) && near3(vtx(&s, 1, 2), 1, 1, 0), "strip winding alternates");
    ok(near3(vtx(&s, 3, 0), 1, 0, 0) && near3(vtx(&s, 3, 2), 0, 0, 0), "fan triangles share the first vertex");
    scene_data_free(&s);
}

static void bad_geometry(void)
{
    binlen = 0;
    const float p[12] = { 0, 0, 0, 1, 0, 0, 0, 1, 0, NAN, 0, 0 };
    const uint32_t ix[9] = { 0, 1, 2, 0, 1, 3, 0, 1, 7 };
    put_f(p, 12);
    put_raw(ix, 36);
    const char *json =
        "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
        "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1}]}],"
        "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":4,\"type\":\"VEC3\"},"
        "{\"bufferView\":1,\"componentType\":5125,\"count\":9,\"type\":\"SCALAR\"}],"
        "\"bufferViews\":[{\"buffer\":0,\"byteLength\":48},{\"buffer\":0,\"byteOffset\":48,\"byteLength\":36}],"
        "\"buffers\":[{\"byteLength\":84,\"uri\":\"%BIN%\"}]}";
    scene_data s;
    char err[1024];
    const char *nan_path = write_gltf("nan", json);
    tu_cli_scene(nan_path, -1, 1); /* lenient: 3 triangles, one with a NaN vertex, one with index 7: 1 kept */
    int rc = scene_load_gltf(nan_path, &s, 1, err, sizeof err);
    ok(rc == -1 && strstr(err, "index 7") && strstr(err, "mesh 0, primitive 0, accessor 1"),
       "strict: an index past the vertices is refused, named (%s)", err);
    if (rc == 0) scene_data_free(&s);
    rc = scene_load_gltf(nan_path, &s, SCENE_QUIET | SCENE_LENIENT, err, sizeof err);
    if (!ok(rc == 0 && s.triangle_count == 3 && s.skipped_unreadable == 0,
            "lenient: a file with a NaN vertex and a bad index loads (%s)", rc ? err : "ok"))
        return;
    rs_mesh m = scene_data_mesh(&s);
    rs_scene *sc = NULL;
    ok(rs_scene_create(&m, NULL, &sc) == RS_OK, "and builds");
    rs_scene_info in;
    rs_scene_get_info(sc, &in);
    ok(in.dropped_nonfinite == 1 && in.dropped_index == 1, "one triangle dropped for NaN, one for its index (%zu, %zu)",
       in.dropped_nonfinite, in.dropped_index);
    float ox = 0.2f, oy = 0.2f, oz = 1, dx = 0, dy = 0, dz = -1, tn = 0, tf = INFINITY;
    rs_rays r = { &ox, &oy, &oz, &dx, &dy, &dz, &tn, &tf };
    rs_hit h;
    rs_trace_closest(sc, &r, 1, &h, NULL);
    ok(h.prim == 0, "the remaining triangle is hit");
    rs_scene_destroy(sc);
    scene_data_free(&s);
    char cmd_err[1024];
    rc = tu_run(cmd_err, sizeof cmd_err, "%s info --lenient '%s' > '%s'", tu_raysift(), tu_path("nan.gltf"), tu_path("info.txt"));
    ok(rc == 0, "raysift info --lenient reads it");
    rc = tu_run(cmd_err, sizeof cmd_err, "%s info '%s' > '%s'", tu_raysift(), tu_path("nan.gltf"), tu_path("info.txt"));
    ok(rc == 2 && strstr(cmd_err, "nan.gltf") && strstr(cmd_err, "index 7") && !strchr(strchr(cmd_err, '\n') + 1, '\n'),
       "raysift info refuses it: exit 2, one line (%s)", cmd_err);
}

static void hostile(void)
{
    scene_data s;
    char err[1024];
    binlen = 0;
    const float p[9] = { 0, 0, 0, 1, 0, 0, 0, 1, 0 };
    put_f(p, 9);
    /* load_ok: refused strictly with want in the message (NULL: any), loaded leniently
       with the broken part skipped */
    struct { const char *name, *json, *want; int load_ok; } cases[] = {
        { "badjson", "{\"asset\":{\"version\":\"2.0\"}, nodes: [", "not a readable glTF", 0 },
        { "overrun",
          "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
          "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
          "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":1000,\"type\":\"VEC3\"}],"
          "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36}],\"buffers\":[{\"byteLength\":36,\"uri\":\"%BIN%\"}]}",
          NULL, 1 },
        { "viewbeyond",
          "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
          "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
          "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}],"
          "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":1000000,\"byteLength\":36}],\"buffers\":[{\"byteLength\":36,\"uri\":\"%BIN%\"}]}",
          NULL, 1 },
        { "cycle",
          "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"children\":[1]},{\"children\":[0]}]}",
          "cycle", 0 },
        { "nobin",
          "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":36,\"uri\":\"missing.bin\"}]}",
          "not a readable glTF", 0 },
        { "badindex",
          "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[0,7,-3]}],\"nodes\":[{\"mesh\":4}]}",
          NULL, 1 },
        /* the rest of the list: a bufferView longer than its buffer, a POSITION count
           of 2^40, a VEC2 and an UNSIGNED_BYTE POSITION (no KHR_mesh_quantization), and a
           file whose first problem is a warning (lines skipped) and then a fatal one */
        { "viewlong",
          "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
          "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
          "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}],"
          "\"bufferViews\":[{\"buffer\":0,\"byteLength\":4000}],\"buffers\":[{\"byteLength\":36,\"uri\":\"%BIN%\"}]}",
          NULL, 1 },
        { "count2p40",
          "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
          "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
          "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":1099511627776,\"type\":\"VEC3\"}],"
          "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36}],\"buffers\":[{\"byteLength\":36,\"uri\":\"%BIN%\"}]}",
          NULL, 1 },
        { "vec2",
          "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
          "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
          "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC2\"}],"
          "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36}],\"buffers\":[{\"byteLength\":36,\"uri\":\"%BIN%\"}]}",
          "VEC2", 1 },
        { "ubyte",
          "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
          "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
          "\"accessors\":[{\"bufferView\":0,\"componentType\":5121,\"count\":3,\"type\":\"VEC3\"}],"
          "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36}],\"buffers\":[{\"byteLength\":36,\"uri\":\"%BIN%\"}]}",
          "KHR_mesh_quantization", 1 },
        { "warnfatal",
          "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
          "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"mode\":1},"
          "{\"attributes\":{\"POSITION\":0},\"indices\":0}]}],"
          "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}],"
          "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36}],\"buffers\":[{\"byteLength\":36,\"uri\":\"%BIN%\"}]}",
          "indices", 1 },
    };
    for (size_t i = 0; i < sizeof cases / sizeof *cases; i++) {
        const char *path = write_gltf(cases[i].name, cases[i].json);
        /* lenient: a scene reaching no mesh loads empty; the rest are refused */
        tu_cli_scene(path, -1, cases[i].load_ok && !strstr(cases[i].json, "POSITION") ? 0 : -1);
        int rc = scene_load_gltf(path, &s, 1, err, sizeof err);
        ok(rc == -1 && (!cases[i].want || strstr(err, cases[i].want)) && strstr(err, cases[i].name) &&
               strchr(err, '\n') == NULL,
           "%s: strict: a one-line error naming the file (%s)", cases[i].name, err);
        if (rc == 0) scene_data_free(&s);
        if (!cases[i].load_ok) continue;
        rc = scene_load_gltf(path, &s, SCENE_QUIET | SCENE_LENIENT, err, sizeof err);
        /* every case's only primitive is broken: lenient, it is skipped, and a scene
           whose meshes give no triangle is refused even so ("no triangles"); a scene that
           reaches no mesh loads empty */
        const int reaches_mesh = strstr(cases[i].json, "POSITION") != NULL;
        if (reaches_mesh)
            ok(rc == -1 && strstr(err, "no triangles"), "%s: lenient: skipped, and then no triangles: refused (%s)",
               cases[i].name, err);
        else
            ok(rc == 0 && s.triangle_count == 0 && s.skipped_unreadable > 0, "%s: lenient: loads with the broken part skipped (%s)",
               cases[i].name, rc ? err : "ok");
        if (rc == 0) scene_data_free(&s);
    }
    const char junk[] = "glTF\2\0\0\0\xff\xff\xff\x7f garbage garbage";
    tu_write_file(tu_path("junk.glb"), junk, sizeof junk);
    int rc = scene_load_gltf(tu_path("junk.glb"), &s, 1, err, sizeof err);
    ok(rc == -1, "a garbage .glb is an error (%s)", err);
    tu_cli_scene(tu_path("junk.glb"), -1, -1);
    char cmd_err[1024];
    rc = tu_run(cmd_err, sizeof cmd_err, "%s info '%s'", tu_raysift(), tu_path("junk.glb"));
    ok(rc == 2 && strstr(cmd_err, "junk.glb"), "raysift info on it: exit 2 naming the file");
    rc = tu_run(cmd_err, sizeof cmd_err, "%s info '%s'", tu_raysift(), tu_path("cycle.gltf"));
    ok(rc == 2 && strstr(cmd_err, "cycle"), "raysift info on a node cycle: exit 2");
}

/* --- sparse accessors, accessors without a bufferView, KHR_mesh_quantization --- */

/* A glb of one mesh (POSITION accessor 0, indices accessor 1 if with_indices) under one node
   (its TRS given as JSON members, may be ""), with the accessors and bufferViews given. */
static const char *geometry_glb(const char *name, const char *ext, const char *node, const char *accessors,
                                const char *views, int with_indices)
{
    char *j = malloc(8192);
    snprintf(j, 8192,
             "{\"asset\":{\"version\":\"2.0\"},%s\"scene\":0,\"scenes\":[{\"nodes\":[0]}],"
             "\"nodes\":[{%s%s\"mesh\":0}],\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}%s}]}],"
             "\"accessors\":[%s],\"bufferViews\":[%s],\"buffers\":[{\"byteLength\":%zu}]}",
             ext, node, *node ? "," : "", with_indices ? ",\"indices\":1" : "", accessors, views, (binlen + 3) & ~(size_t)3);
    const char *path = write_glb(name, j, 0);
    free(j);
    return path;
}

/* The scene's positions equal want[0..3n) bit for bit. */
static int same_positions(const scene_data *s, const float *want, size_t n)
{
    return s->vertex_count == n && memcmp(s->positions, want, 3 * n * sizeof(float)) == 0;
}

/* raysift trace of the same random rays through two scene files gives the same hits. */
static int same_hits(const char *a, const char *b)
{
    char e[1024], ra[512], ha[512], hb[512];
    snprintf(ra, sizeof ra, "%s", tu_path("geom.rays"));
    snprintf(ha, sizeof ha, "%s", tu_path("geom_a.hits"));
    snprintf(hb, sizeof hb, "%s", tu_path("geom_b.hits"));
    if (tu_run(e, sizeof e, "%s rays --scene '%s' --kind random --count 4000 --seed 9 --out '%s'", tu_raysift(), a, ra)) return 0;
    if (tu_run(e, sizeof e, "%s trace --scene '%s' --rays '%s' --out '%s' --quiet", tu_raysift(), a, ra, ha)) return 0;
    if (tu_run(e, sizeof e, "%s trace --scene '%s' --rays '%s' --out '%s' --quiet", tu_raysift(), b, ra, hb)) return 0;
    size_t na = 0, nb = 0;
    rs_hit *x = NULL, *y = NULL;
    int same = hitfile_read(ha, &x, &na, e, sizeof e) == 0 && hitfile_read(hb, &y, &nb, e, sizeof e) == 0 && na == nb &&
               memcmp(x, y, na * sizeof *x) == 0;
    size_t hits = 0;
    for (size_t i = 0; same && i < na; i++) hits += x[i].prim != RS_INVALID;
    free(x);
    free(y);
    return same && hits > 0;
}

static void quantized(void)
{
    /* a 3x3 grid of vertices (8 triangles) in each integer type, normalized or not, under a
       node that scales and moves it (the dequantisation transform), against the same
       positions as floats under no transform */
    struct { int ctype; int norm; const char *name; int csize; } types[8] = {
        { 5120, 0, "BYTE", 1 }, { 5120, 1, "BYTE normalized", 1 }, { 5121, 0, "UNSIGNED_BYTE", 1 },
        { 5121, 1, "UNSIGNED_BYTE normalized", 1 }, { 5122, 0, "SHORT", 2 }, { 5122, 1, "SHORT normalized", 2 },
        { 5123, 0, "UNSIGNED_SHORT", 2 }, { 5123, 1, "UNSIGNED_SHORT normalized", 2 } };
    const int g[9][3] = { { 0, 0, 3 }, { 60, 0, 3 }, { 120, 0, 3 }, { 0, 60, 5 }, { 60, 60, 7 },
                          { 120, 60, 5 }, { 0, 120, 3 }, { 60, 120, 5 }, { 120, 127, 3 } };
    const uint16_t tri[24] = { 0, 1, 4, 0, 4, 3, 1, 2, 5, 1, 5, 4, 3, 4, 7, 3, 7, 6, 4, 5, 8, 4, 8, 7 };
    const char *ext = "\"extensionsUsed\":[\"KHR_mesh_quantization\"],\"extensionsRequired\":[\"KHR_mesh_quantization\"],";
    for (int t = 0; t < 8; t++) {
        binlen = 0;
        unsigned char q[9 * 8];
        memset(q, 0, sizeof q);
        float want[27];
        for (int v = 0; v < 9; v++)
            for (int k = 0; k < 3; k++) {
                int c = g[v][k] * (types[t].ctype == 5120 || types[t].ctype == 5122 ? (v % 2 ? -1 : 1) : 1);
                double x;
                if (types[t].csize == 1) { int8_t b8 = (int8_t)c; uint8_t u8 = (uint8_t)c; memcpy(q + 4 * v + k, types[t].ctype == 5120 ? (void *)&b8 : (void *)&u8, 1); }
                else { int16_t s16 = (int16_t)(c * 200); uint16_t u16 = (uint16_t)(c * 200); memcpy(q + 8 * v + 2 * k, types[t].ctype == 5122 ? (void *)&s16 : (void *)&u16, 2); c *= 200; }
                double div = types[t].ctype == 5120 ? 127.0 : types[t].ctype == 5121 ? 255.0 : types[t].ctype == 5122 ? 32767.0 : 65535.0;
                x = types[t].norm ? fmax(c / div, -1.0) : (double)c;
                const double sc[3] = { 0.5, 0.25, 2.0 }, tr[3] = { 1.0, -2.0, 0.125 };
                want[3 * v + k] = (float)(sc[k] * x + tr[k]);
            }
        size_t stride = types[t].csize == 1 ? 4 : 8; /* elements 4-byte aligned, as the spec asks */
        size_t qo = put_raw(q, 9 * stride), io = put_raw(tri, sizeof tri);
        char acc[512], views[256];
        snprintf(acc, sizeof acc,
                 "{\"bufferView\":0,\"componentType\":%d,\"normalized\":%s,\"count\":9,\"type\":\"VEC3\"},"
                 "{\"bufferView\":1,\"componentType\":5123,\"count\":24,\"type\":\"SCALAR\"}",
                 types[t].ctype, types[t].norm ? "true" : "false");
        snprintf(views, sizeof views, "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":%zu,\"byteStride\":%zu},"
                 "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":48}", qo, 9 * stride, stride, io);
        char qname[64];
        snprintf(qname, sizeof qname, "quant%d", t);
        char qpath[512];
        snprintf(qpath, sizeof qpath, "%s",
                 geometry_glb(qname, ext, "\"translation\":[1,-2,0.125],\"scale\":[0.5,0.25,2]", acc, views, 1));
        scene_data s;
        char err[1024];
        tu_cli_scene(qpath, 8, 8);
        int rc = scene_load_gltf(qpath, &s, 0, err, sizeof err);
        ok(rc == 0 && s.triangle_count == 8 && same_positions(&s, want, 9),
           "KHR_mesh_quantization %s POSITION: 8 triangles, positions dequantised then transformed (%s)", types[t].name,
           rc ? err : "ok");
        if (rc == 0) scene_data_free(&s);
        /* the float equivalent */
        binlen = 0;
        size_t fo = put_f(want, 27), fio = put_raw(tri, sizeof tri);
        char facc[512], fviews[256];
        snprintf(facc, sizeof facc, "{\"bufferView\":0,\"componentType\":5126,\"count\":9,\"type\":\"VEC3\"},"
                 "{\"bufferView\":1,\"componentType\":5123,\"count\":24,\"type\":\"SCALAR\"}");
        snprintf(fviews, sizeof fviews, "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":108},"
                 "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":48}", fo, fio);
        char fname[64], fpath[512];
        snprintf(fname, sizeof fname, "quantf%d", t);
        snprintf(fpath, sizeof fpath, "%s", geometry_glb(fname, "", "", facc, fviews, 1));
        ok(same_hits(qpath, fpath), "KHR_mesh_quantization %s: the same hits as its float equivalent", types[t].name);
        if (t == 4) { /* without the extension: refused, naming it */
            binlen = 0;
            put_raw(q, 9 * stride);
            put_raw(tri, sizeof tri);
            const char *np = geometry_glb("quant_noext", "", "", acc, views, 1);
            tu_cli_scene(np, -1, -1);
            rc = scene_load_gltf(np, &s, 0, err, sizeof err);
            ok(rc == -1 && strstr(err, "KHR_mesh_quantization") && strstr(err, "POSITION"),
               "an integer POSITION without KHR_mesh_quantization: refused, naming it (%s)", err);
            if (rc == 0) scene_data_free(&s);
        }
    }
}

static void sparse(void)
{
    const float base[9] = { 0, 0, 0, 1, 0, 0, 0, 1, 0 };
    const float repl[6] = { 5, 5, 5, 7, 0, 1 };
    const uint16_t at[2] = { 0, 2 };
    scene_data s;
    char err[1024];
    /* sparse POSITION over a bufferView: vertices 0 and 2 replaced */
    binlen = 0;
    size_t bo = put_f(base, 9), ao = put_raw(at, 4), ro = put_f(repl, 6);
    char acc[512], views[512];
    snprintf(acc, sizeof acc, "{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\","
             "\"sparse\":{\"count\":2,\"indices\":{\"bufferView\":1,\"componentType\":5123},\"values\":{\"bufferView\":2}}}");
    snprintf(views, sizeof views, "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":4},"
             "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":24}", bo, ao, ro);
    const char *p = geometry_glb("sparse_pos", "", "", acc, views, 0);
    tu_cli_scene(p, 1, 1);
    const float want[9] = { 5, 5, 5, 1, 0, 0, 7, 0, 1 };
    int rc = scene_load_gltf(p, &s, 0, err, sizeof err);
    ok(rc == 0 && s.triangle_count == 1 && same_positions(&s, want, 3), "sparse POSITION: the values substituted (%s)",
       rc ? err : "ok");
    if (rc == 0) scene_data_free(&s);
    /* no bufferView: zeros, then the sparse values (vertices 1 and 2) */
    const uint8_t at8[2] = { 1, 2 };
    const float r2[6] = { 1, 0, 0, 0, 1, 0 };
    binlen = 0;
    ao = put_raw(at8, 2);
    ro = put_f(r2, 6);
    snprintf(acc, sizeof acc, "{\"componentType\":5126,\"count\":3,\"type\":\"VEC3\","
             "\"sparse\":{\"count\":2,\"indices\":{\"bufferView\":0,\"componentType\":5121},\"values\":{\"bufferView\":1}}}");
    snprintf(views, sizeof views, "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":2},{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":24}", ao, ro);
    p = geometry_glb("sparse_zero", "", "", acc, views, 0);
    tu_cli_scene(p, 1, 1);
    rc = scene_load_gltf(p, &s, 0, err, sizeof err);
    ok(rc == 0 && s.triangle_count == 1 && same_positions(&s, base, 3),
       "POSITION without a bufferView: zeros, then the sparse values (%s)", rc ? err : "ok");
    if (rc == 0) scene_data_free(&s);
    /* sparse indices: a quad's second triangle rewired by a sparse substitution */
    const float quad[12] = { 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0 };
    const uint16_t idx[6] = { 0, 1, 2, 0, 0, 0 }, iat[2] = { 4, 5 }, ival[2] = { 2, 3 };
    binlen = 0;
    size_t qo = put_f(quad, 12), io = put_raw(idx, 12), iao = put_raw(iat, 4), ivo = put_raw(ival, 4);
    snprintf(acc, sizeof acc, "{\"bufferView\":0,\"componentType\":5126,\"count\":4,\"type\":\"VEC3\"},"
             "{\"bufferView\":1,\"componentType\":5123,\"count\":6,\"type\":\"SCALAR\","
             "\"sparse\":{\"count\":2,\"indices\":{\"bufferView\":2,\"componentType\":5123},\"values\":{\"bufferView\":3}}}");
    snprintf(views, sizeof views, "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":48},{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":12},"
             "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":4},{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":4}", qo, io, iao, ivo);
    p = geometry_glb("sparse_idx", "", "", acc, views, 1);
    tu_cli_scene(p, 2, 2);
    rc = scene_load_gltf(p, &s, 0, err, sizeof err);
    ok(rc == 0 && s.triangle_count == 2 && s.indices[3] == 0 && s.indices[4] == 2 && s.indices[5] == 3,
       "sparse indices: the second triangle is (0, 2, 3) (%s)", rc ? err : "ok");
    if (rc == 0) scene_data_free(&s);
    /* broken sparse data: refused in one line */
    const uint16_t bad_at[2][2] = { { 2, 1 }, { 0, 3 } };
    const char *what[2] = { "not increasing", "not below the count" };
    for (int b = 0; b < 2; b++) {
        binlen = 0;
        bo = put_f(base, 9);
        ao = put_raw(bad_at[b], 4);
        ro = put_f(repl, 6);
        snprintf(acc, sizeof acc, "{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\","
                 "\"sparse\":{\"count\":2,\"indices\":{\"bufferView\":1,\"componentType\":5123},\"values\":{\"bufferView\":2}}}");
        snprintf(views, sizeof views, "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":36},{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":4},"
                 "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":24}", bo, ao, ro);
        p = geometry_glb("sparse_bad", "", "", acc, views, 0);
        tu_cli_scene(p, -1, -1);
        rc = scene_load_gltf(p, &s, 0, err, sizeof err);
        ok(rc == -1 && strstr(err, what[b]) && strstr(err, "accessor 0") && !strchr(err, '\n'),
           "sparse indices %s: refused in one line (%s)", what[b], err);
        if (rc == 0) scene_data_free(&s);
    }
}

/* a .gltf whose unused buffer has no uri (an extension's fallback, say): loads; a used one
   without a uri: refused in one line */
static void uriless_buffer(void)
{
    const float tri[9] = { 0, 0, 0, 1, 0, 0, 0, 1, 0 };
    binlen = 0;
    put_f(tri, 9);
    /* buffer 0 has no uri; the bufferView uses buffer 1 (the .bin) or buffer 0 */
    const char *head =
        "{\"asset\":{\"version\":\"2.0\"},\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
        "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
        "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}],";
    const char *tail = "\"buffers\":[{\"byteLength\":4096},{\"byteLength\":36,\"uri\":\"%BIN%\"}]}";
    for (int used = 0; used <= 1; used++) {
        char j[2048];
        snprintf(j, sizeof j, "%s\"bufferViews\":[{\"buffer\":%d,\"byteLength\":36}],%s", head, used ? 0 : 1, tail);
        const char *path = write_gltf(used ? "uriless_used" : "uriless_unused", j);
        tu_cli_scene(path, used ? -1 : 1, used ? -1 : 1);
        scene_data s;
        char err[1024];
        int rc = scene_load_gltf(path, &s, 0, err, sizeof err);
        if (!used)
            ok(rc == 0 && s.triangle_count == 1, "a .gltf whose unused buffer has no uri loads (%s)", rc ? err : "ok");
        else
            ok(rc == -1 && strstr(err, "uriless_used.gltf") && !strchr(err, '\n'),
               "a .gltf whose used buffer has no uri: refused in one line (%s)", err);
        if (rc == 0) scene_data_free(&s);
    }
}

/* Base64 of the bin buffer (RFC 4648), for a data: URI. */
static char *bin_base64(void)
{
    static const char al[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    char *o = malloc(4 * (binlen / 3 + 1) + 1), *q = o;
    for (size_t i = 0; i < binlen; i += 3) {
        const uint32_t v = (uint32_t)bin[i] << 16 | (i + 1 < binlen ? (uint32_t)bin[i + 1] << 8 : 0) |
                           (i + 2 < binlen ? bin[i + 2] : 0);
        *q++ = al[v >> 18 & 63];
        *q++ = al[v >> 12 & 63];
        *q++ = i + 1 < binlen ? al[v >> 6 & 63] : '=';
        *q++ = i + 2 < binlen ? al[v & 63] : '=';
    }
    *q = 0;
    return o;
}

/* The default scene ("scene") or else the first; one mesh instanced under two nodes; the
   buffer as a base64 data: URI. Triangle counts and positions computed here. */
static void scenes_instances_data_uri(void)
{
    binlen = 0;
    const float p[9] = { 0, 0, 0, 1, 0, 0, 0, 1, 0 };
    put_f(p, 9);
    char *b64 = bin_base64();
    const char *fmt =
        "{\"asset\":{\"version\":\"2.0\"},%s\"scenes\":[{\"nodes\":[0]},{\"nodes\":[1,2]}],"
        "\"nodes\":[{\"mesh\":0},{\"translation\":[0,0,5],\"mesh\":0},{\"translation\":[0,0,-5],\"mesh\":0}],"
        "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0}}]}],"
        "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":3,\"type\":\"VEC3\"}],"
        "\"bufferViews\":[{\"buffer\":0,\"byteLength\":36}],"
        "\"buffers\":[{\"byteLength\":36,\"uri\":\"data:application/octet-stream;base64,%s\"}]}";
    for (int dflt = 0; dflt <= 1; dflt++) {
        char j[4096];
        snprintf(j, sizeof j, fmt, dflt ? "\"scene\":1," : "", b64);
        const char *path = write_gltf(dflt ? "scene1_data" : "scene_first_data", j);
        char kept[512];
        snprintf(kept, sizeof kept, "%s", path);
        scene_data s;
        char err[1024];
        int rc = scene_load_gltf(kept, &s, 0, err, sizeof err);
        if (!dflt)
            ok(rc == 0 && s.triangle_count == 1 && near3(vtx(&s, 0, 1), 1, 0, 0),
               "no default scene: the first scene's one node (data: URI buffer) (%s)", rc ? err : "ok");
        else
            ok(rc == 0 && s.triangle_count == 2 && near3(vtx(&s, 0, 1), 1, 0, 5) && near3(vtx(&s, 1, 2), 0, 1, -5),
               "\"scene\": 1: one mesh instanced under two nodes, each with its translation (%s)", rc ? err : "ok");
        if (rc == 0) scene_data_free(&s);
        tu_cli_scene(kept, dflt ? 2 : 1, dflt ? 2 : 1);
    }
    free(b64);
}

int main(void)
{
    scenes_instances_data_uri();
    uriless_buffer();
    quantized();
    sparse();
    hierarchy();
    modes();
    bad_geometry();
    hostile();
    return tap_done();
}
