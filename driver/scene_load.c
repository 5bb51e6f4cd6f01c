/* Scene arguments: a glTF path, a manifest name, or "proc:SPEC".
 *
 * Manifests are small text files scenes/NAME.scene in the repository (installed to
 * PREFIX/share/raysift/scenes): "key value" lines naming the asset file (relative to the
 * scene asset directory) and the camera. The asset directory is $RAYSIFT_SCENES, else
 * ../shared/scenes relative to the working directory, else relative to the repository. */
#include "scene_data.h"
#include "scene_paths.h"

#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static int is_file(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0 && S_ISREG(st.st_mode);
}

static int is_dir(const char *p)
{
    struct stat st;
    return stat(p, &st) == 0 && S_ISDIR(st.st_mode);
}

/* Directory of the running executable (no trailing slash), or "." */
static void exe_dir(char *out, size_t len)
{
    char buf[PATH_MAX];
    ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
    if (n <= 0) { snprintf(out, len, "."); return; }
    buf[n] = 0;
    char *slash = strrchr(buf, '/');
    if (slash) *slash = 0;
    snprintf(out, len, "%s", buf);
}

int scene_manifest_dir(char *out, size_t len)
{
    const char *env = getenv("RAYSIFT_MANIFESTS");
    if (env && *env) { snprintf(out, len, "%s", env); return is_dir(out) ? 0 : -1; }
    char ed[PATH_MAX];
    exe_dir(ed, sizeof ed);
    const char *cands[] = { "%s/../scenes", "%s/../share/raysift/scenes", "%s/scenes" };
    for (size_t i = 0; i < sizeof cands / sizeof *cands; i++) {
        snprintf(out, len, cands[i], ed);
        if (is_dir(out)) return 0;
    }
    snprintf(out, len, "scenes");
    return is_dir(out) ? 0 : -1;
}

int scene_asset_dir(char *out, size_t len)
{
    const char *env = getenv("RAYSIFT_SCENES");
    if (env && *env) { snprintf(out, len, "%s", env); return is_dir(out) ? 0 : -1; }
    snprintf(out, len, "../shared/scenes");
    if (is_dir(out)) return 0;
    char ed[PATH_MAX];
    exe_dir(ed, sizeof ed);
    snprintf(out, len, "%s/../../shared/scenes", ed);
    if (is_dir(out)) return 0;
    snprintf(out, len, "../shared/scenes");
    return -1;
}

int manifest_read(const char *name, manifest *m, char *err, size_t errlen)
{
    memset(m, 0, sizeof *m);
    for (const char *p = name; *p; p++)
        if (!((*p >= 'a' && *p <= 'z') || (*p >= '0' && *p <= '9') || *p == '-' || *p == '_')) {
            snprintf(err, errlen, "%s: not a scene file (no .glb/.gltf/.obj ending), manifest name or proc: scene", name);
            return -1;
        }
    char dir[PATH_MAX], path[PATH_MAX + 300];
    if (scene_manifest_dir(dir, sizeof dir) != 0) {
        snprintf(err, errlen, "%s: no scene manifests found (looked for scenes/ beside the executable; set RAYSIFT_MANIFESTS)", name);
        return -1;
    }
    snprintf(path, sizeof path, "%s/%s.scene", dir, name);
    FILE *f = fopen(path, "r");
    if (!f) {
        snprintf(err, errlen, "%s: unknown scene (no manifest %s; see 'raysift scenes')", name, path);
        return -1;
    }
    snprintf(m->name, sizeof m->name, "%s", name);
    m->cam.up[1] = 1.0f;
    m->cam.fovy_deg = 60.0f;
    char line[1024];
    int lineno = 0, bad = 0;
    while (fgets(line, sizeof line, f)) {
        lineno++;
        char key[64], val[900];
        char *hash = strchr(line, '#');
        if (hash) *hash = 0;
        if (sscanf(line, "%63s %899[^\n]", key, val) < 2) {
            if (sscanf(line, "%63s", key) == 1) bad = lineno;
            continue;
        }
        camera *c = &m->cam;
        if (strcmp(key, "file") == 0) snprintf(m->file, sizeof m->file, "%s", val);
        else if (strcmp(key, "fallback") == 0) snprintf(m->fallback, sizeof m->fallback, "%s", val);
        else if (strcmp(key, "title") == 0) snprintf(m->title, sizeof m->title, "%s", val);
        else if (strcmp(key, "eye") == 0) { if (sscanf(val, "%f %f %f", &c->eye[0], &c->eye[1], &c->eye[2]) != 3) bad = lineno; else m->has_camera = 1; }
        else if (strcmp(key, "at") == 0) { if (sscanf(val, "%f %f %f", &c->at[0], &c->at[1], &c->at[2]) != 3) bad = lineno; }
        else if (strcmp(key, "up") == 0) { if (sscanf(val, "%f %f %f", &c->up[0], &c->up[1], &c->up[2]) != 3) bad = lineno; }
        else if (strcmp(key, "fov") == 0) { if (sscanf(val, "%f", &c->fovy_deg) != 1) bad = lineno; }
        else bad = lineno;
        if (bad) break;
    }
    fclose(f);
    if (bad) { snprintf(err, errlen, "%s:%d: malformed manifest line", path, bad); return -1; }
    if (!m->file[0]) { snprintf(err, errlen, "%s: manifest names no file", path); return -1; }
    return 0;
}

static int has_suffix(const char *s, const char *suf)
{
    size_t a = strlen(s), b = strlen(suf);
    return a >= b && strcasecmp(s + a - b, suf) == 0;
}

int scene_load(const char *arg, scene_data *out, unsigned flags, char *err, size_t errlen)
{
    memset(out, 0, sizeof *out);
    if (!arg || !*arg) { snprintf(err, errlen, "empty scene argument"); return -1; }
    if (strncmp(arg, "proc:", 5) == 0) return scene_make_procedural(arg + 5, out, err, errlen);
    if (has_suffix(arg, ".glb") || has_suffix(arg, ".gltf") || has_suffix(arg, ".obj") || strchr(arg, '/')) {
        if (!is_file(arg)) { snprintf(err, errlen, "%s: no such scene file", arg); return -1; }
        return has_suffix(arg, ".obj") ? scene_load_obj(arg, out, flags, err, errlen)
                                       : scene_load_gltf(arg, out, flags, err, errlen);
    }
    manifest m;
    if (manifest_read(arg, &m, err, errlen) != 0) return -1;
    char dir[PATH_MAX], path[2 * PATH_MAX];
    int have = scene_asset_dir(dir, sizeof dir) == 0;
    snprintf(path, sizeof path, "%s/%s", dir, m.file);
    if (!have || !is_file(path)) {
        snprintf(err, errlen, "%s: asset %s not found (set RAYSIFT_SCENES to the scene directory)", arg, path);
        return -1;
    }
    if ((has_suffix(path, ".obj") ? scene_load_obj(path, out, flags, err, errlen)
                                  : scene_load_gltf(path, out, flags, err, errlen)) != 0)
        return -1;
    if (m.has_camera) { out->has_camera = 1; out->cam = m.cam; }
    return 0;
}
