// Wavefront OBJ import: a thin C++ adapter over tinyobjloader (Debian's
// libtinyobjloader-dev) with a C interface (scene_load_obj in scene_data.h). Polygons are
// triangulated by tinyobjloader; `usemtl` gives each face its material (the renderer's
// shading groups), an MTL file's Kd its colour.
//
// tinyobjloader reads what it can and passes over what it cannot (a number it cannot
// parse, an index past the vertices, an unknown statement), so a check of our own goes
// first, line by line, with the same rules as the glTF loader (docs/design.md, Scenes):
// strict by default, a file is loaded whole and right or refused with one line naming the
// file, the line and the problem; SCENE_LENIENT skips what cannot be read (a bad line, a
// face with a bad index, free-form geometry, a missing material library), counts it and
// warns once per kind. Points and lines (p, l) are valid and skipped, as in glTF.
#include <tiny_obj_loader.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <sstream>
#include <string>
#include <vector>

extern "C" {
#include "scene_data.h"
}

namespace {

struct Checker {
    std::string name;          // the file, for messages
    unsigned flags;
    std::string error;
    std::map<std::string, size_t> skipped;
    std::map<size_t, std::string> bad_lines; // lenient: line -> what tinyobjloader sees instead
    std::vector<size_t> bad_vertices;         // lenient: unreadable vertices (0-based), made NaN
    size_t vertices = 0, lines_points = 0;

    bool lenient() const { return (flags & SCENE_LENIENT) != 0; }

    // A problem on a line: strict, the load fails with it; lenient, it is counted by kind
    // and the line replaced by `instead` (a placeholder keeps the later indices right).
    bool problem(size_t line, const std::string &what, const std::string &kind, const std::string &instead = "")
    {
        if (!lenient()) {
            error = name + ":" + std::to_string(line) + ": " + what;
            return false;
        }
        skipped[kind]++;
        if (line) bad_lines[line] = instead;
        return true;
    }

    static bool number(const std::string &t)
    {
        if (t.empty()) return false;
        char *end;
        errno = 0;
        double v = std::strtod(t.c_str(), &end);
        return *end == 0 && errno != ERANGE && std::isfinite(v);
    }

    // A face vertex "v", "v/t", "v//n" or "v/t/n": its position index, resolved (0-based),
    // or false. Negative indices count back from the vertices read so far.
    bool face_ref(const std::string &t, size_t total, long &at) const
    {
        std::string v = t.substr(0, t.find('/'));
        char *end;
        errno = 0;
        long i = std::strtol(v.c_str(), &end, 10);
        if (v.empty() || *end || errno || i == 0) return false;
        if (i > 0) at = i - 1;
        else at = (long)vertices + i;
        size_t slashes = 0;
        for (char c : t) slashes += c == '/';
        if (slashes > 2) return false;
        return at >= 0 && (size_t)at < total;
    }

    // Checks the text; total_vertices: the file's count of v lines (a first pass).
    bool check(const std::string &text, size_t total_vertices, std::vector<std::string> *mtllibs)
    {
        static const char *freeform[] = { "vp", "curv", "curv2", "surf", "cstype", "deg", "bmat", "step", "parm",
                                          "trim", "hole", "scrv", "sp", "end", "con", nullptr };
        static const char *ignored[] = { "g", "o", "s", "mg", "usemtl", "mtllib", "bevel", "c_interp", "d_interp",
                                         "lod", "shadow_obj", "trace_obj", "ctech", "stech", "maplib", "usemap",
                                         nullptr };
        std::istringstream in(text);
        std::string line;
        size_t ln = 0;
        while (std::getline(in, line)) {
            ln++;
            if (!line.empty() && line.back() == '\r') line.pop_back();
            std::istringstream ls(line);
            std::string key;
            if (!(ls >> key) || key[0] == '#') continue;
            std::vector<std::string> tok;
            for (std::string t; ls >> t;) tok.push_back(t);
            if (key == "v") {
                vertices++;
                bool ok = tok.size() == 3 || tok.size() == 4 || tok.size() == 6 || tok.size() == 7;
                for (size_t k = 0; ok && k < tok.size(); k++) ok = number(tok[k]);
                if (!ok) {
                    if (!problem(ln, "a vertex needs 3 finite numbers (4 with w, 6 with a colour)", "unreadable vertex",
                                 "v 0 0 0"))
                        return false;
                    bad_vertices.push_back(vertices - 1); /* its triangles are dropped (NaN) */
                }
            } else if (key == "vn" || key == "vt") {
                bool ok = key == "vn" ? tok.size() == 3 : tok.size() >= 1 && tok.size() <= 3;
                for (size_t k = 0; ok && k < tok.size(); k++) ok = number(tok[k]);
                if (!ok && !problem(ln, key + " needs " + (key == "vn" ? "3" : "1 to 3") + " finite numbers", "unreadable " + key,
                                    key == "vn" ? "vn 0 0 1" : "vt 0 0"))
                    return false;
            } else if (key == "f") {
                if (tok.size() < 3) {
                    if (!problem(ln, "a face needs at least 3 vertices", "face with fewer than 3 vertices")) return false;
                    continue;
                }
                for (const std::string &t : tok) {
                    long at;
                    if (!face_ref(t, total_vertices, at)) {
                        if (!problem(ln, "face vertex '" + t + "' is not an index of one of the " +
                                             std::to_string(total_vertices) + " vertices",
                                     "face with a bad vertex index"))
                            return false;
                        break;
                    }
                }
            } else if (key == "l" || key == "p") {
                lines_points++;
            } else if (key == "mtllib") {
                if (mtllibs)
                    for (const std::string &t : tok) mtllibs->push_back(t);
            } else {
                bool known = false;
                for (int k = 0; ignored[k]; k++) known |= key == ignored[k];
                if (known) continue;
                bool ff = false;
                for (int k = 0; freeform[k]; k++) ff |= key == freeform[k];
                if (!problem(ln, ff ? "free-form geometry ('" + key + "') is not supported" : "unknown statement '" + key + "'",
                             ff ? "free-form geometry" : "unknown statement"))
                    return false;
            }
        }
        return true;
    }

    // The text without the lines a lenient check left out.
    std::string kept(const std::string &text) const
    {
        if (bad_lines.empty()) return text;
        std::istringstream in(text);
        std::string line, out;
        size_t ln = 0;
        while (std::getline(in, line)) {
            ln++;
            auto b = bad_lines.find(ln);
            out += b == bad_lines.end() ? line : b->second;
            out += '\n';
        }
        return out;
    }

    void report(scene_data *s) const
    {
        for (const auto &k : skipped) s->skipped_unreadable += k.second;
        if (flags & SCENE_QUIET) return;
        for (const auto &k : skipped)
            std::fprintf(stderr, "raysift: warning: %s: skipped %zu time%s (--lenient): %s\n", name.c_str(), k.second,
                         k.second == 1 ? "" : "s", k.first.c_str());
    }
};

size_t count_vertices(const std::string &text)
{
    size_t n = 0;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) {
        size_t i = line.find_first_not_of(" \t");
        if (i != std::string::npos && line.compare(i, 2, "v ") == 0) n++;
        else if (i != std::string::npos && line.compare(i, 2, "v\t") == 0) n++;
    }
    return n;
}

std::string dir_of(const std::string &path)
{
    size_t s = path.rfind('/');
    return s == std::string::npos ? std::string("./") : path.substr(0, s + 1);
}

int load(const std::string &name, const std::string &text, const std::string *dir, scene_data *out, unsigned flags,
         char *err, size_t errlen)
{
    std::memset(out, 0, sizeof *out);
    std::snprintf(out->source, sizeof out->source, "%s", name.c_str());
    Checker c;
    c.name = name;
    c.flags = flags;
    std::vector<std::string> mtllibs;
    if (!c.check(text, count_vertices(text), &mtllibs)) {
        std::snprintf(err, errlen, "%s", c.error.c_str());
        return -1;
    }
    // the material libraries: beside the file (none from memory)
    std::string mtl_text;
    for (const std::string &m : mtllibs) {
        if (!dir) break;
        std::string p = *dir + m;
        FILE *f = std::fopen(p.c_str(), "rb");
        if (!f) {
            if (!c.problem(0, "material library " + m + " cannot be read (" + std::strerror(errno) + ")",
                           "missing material library")) {
                std::snprintf(err, errlen, "%s: material library %s cannot be read (use --lenient to load it without)",
                              name.c_str(), p.c_str());
                return -1;
            }
            continue;
        }
        char buf[65536];
        size_t k;
        while ((k = std::fread(buf, 1, sizeof buf, f)) > 0) mtl_text.append(buf, k);
        std::fclose(f);
        mtl_text += '\n';
    }
    tinyobj::ObjReaderConfig cfg;
    cfg.triangulate = true;
    cfg.vertex_color = false;
    tinyobj::ObjReader reader;
    if (!reader.ParseFromString(c.kept(text), mtl_text, cfg)) {
        std::string e = reader.Error();
        for (char &ch : e) if (ch == '\n') ch = ' ';
        std::snprintf(err, errlen, "%s: %s", name.c_str(), e.empty() ? "cannot be read" : e.c_str());
        return -1;
    }
    const tinyobj::attrib_t &at = reader.GetAttrib();
    const std::vector<tinyobj::material_t> &mats = reader.GetMaterials();
    std::map<std::string, int> mat_index;
    for (size_t m = 0; m < mats.size(); m++) mat_index[mats[m].name] = (int)m;
    // a usemtl naming no material of the libraries
    {
        std::istringstream in(text);
        std::string line;
        size_t ln = 0;
        while (std::getline(in, line)) {
            ln++;
            std::istringstream ls(line);
            std::string key, m;
            if (ls >> key && key == "usemtl" && ls >> m && !mat_index.count(m) && dir &&
                !c.problem(ln, "usemtl " + m + ": no such material in the material libraries", "unknown material")) {
                std::snprintf(err, errlen, "%s", c.error.c_str());
                return -1;
            }
        }
    }
    const size_t nv = at.vertices.size() / 3;
    size_t nt = 0;
    for (const tinyobj::shape_t &s : reader.GetShapes()) nt += s.mesh.indices.size() / 3;
    if (nv > 0xfffffffeu || nt > 0x7fffffffu) {
        std::snprintf(err, errlen, "%s: scene too large: more than 2^31-1 triangles or 2^32-2 vertices", name.c_str());
        return -1;
    }
    if (nt == 0 || nv == 0) { /* lenient: faces may remain that index no vertex at all */
        std::snprintf(err, errlen, "%s: no triangles%s", name.c_str(), c.skipped.empty() ? "" : " (all skipped)");
        scene_data_free(out);
        return -1;
    }
    long v0 = scene_data_reserve(out, nv, nt, 0);
    if (v0 < 0) {
        std::snprintf(err, errlen, "%s: out of memory", name.c_str());
        scene_data_free(out);
        return -1;
    }
    std::memcpy(out->positions, at.vertices.data(), nv * 3 * sizeof(float));
    for (size_t b : c.bad_vertices)
        if (b < nv)
            for (int k = 0; k < 3; k++) out->positions[3 * b + k] = NAN; /* the library drops their triangles */
    std::vector<long> scene_mat(mats.size(), -1);
    long default_mat = -1;
    size_t t = 0;
    for (const tinyobj::shape_t &s : reader.GetShapes()) {
        for (size_t f = 0; f < s.mesh.indices.size() / 3; f++, t++) {
            int m = f < s.mesh.material_ids.size() ? s.mesh.material_ids[f] : -1;
            long sm;
            if (m < 0 || (size_t)m >= mats.size()) {
                if (default_mat < 0) default_mat = scene_data_add_material(out, 0.8f, 0.8f, 0.8f);
                sm = default_mat;
            } else {
                if (scene_mat[m] < 0)
                    scene_mat[m] = scene_data_add_material(out, mats[m].diffuse[0], mats[m].diffuse[1], mats[m].diffuse[2]);
                sm = scene_mat[m];
            }
            if (sm < 0) {
                std::snprintf(err, errlen, "%s: out of memory", name.c_str());
                scene_data_free(out);
                return -1;
            }
            for (int k = 0; k < 3; k++) {
                int vi = s.mesh.indices[3 * f + k].vertex_index;
                out->indices[3 * t + k] = vi >= 0 && (size_t)vi < nv ? (uint32_t)vi : 0xFFFFFFFFu;
            }
            out->tri_material[t] = (uint32_t)sm;
        }
    }
    out->skipped_primitives += c.lines_points;
    c.report(out);
    return 0;
}

} // namespace

extern "C" int scene_load_obj(const char *path, scene_data *out, unsigned flags, char *err, size_t errlen)
{
    try {
        FILE *f = std::fopen(path, "rb");
        if (!f) {
            std::snprintf(err, errlen, "%s: cannot open: %s", path, std::strerror(errno));
            std::memset(out, 0, sizeof *out);
            return -1;
        }
        std::string text;
        char buf[65536];
        size_t k;
        while ((k = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, k);
        bool bad = std::ferror(f) != 0;
        std::fclose(f);
        if (bad) {
            std::snprintf(err, errlen, "%s: read error", path);
            std::memset(out, 0, sizeof *out);
            return -1;
        }
        if (text.find('\0') != std::string::npos) {
            std::snprintf(err, errlen, "%s: not an OBJ text file (a NUL byte)", path);
            std::memset(out, 0, sizeof *out);
            return -1;
        }
        std::string dir = dir_of(path);
        return load(path, text, &dir, out, flags, err, errlen);
    } catch (const std::exception &x) {
        std::snprintf(err, errlen, "%s: cannot load: %s", path, x.what());
    }
    return -1;
}

extern "C" int scene_load_obj_memory(const char *data, size_t size, scene_data *out, unsigned flags, char *err,
                                     size_t errlen)
{
    try {
        std::string text(data, size);
        if (text.find('\0') != std::string::npos) {
            std::snprintf(err, errlen, "(memory): not an OBJ text (a NUL byte)");
            std::memset(out, 0, sizeof *out);
            return -1;
        }
        return load("(memory)", text, nullptr, out, flags, err, errlen);
    } catch (const std::exception &x) {
        std::snprintf(err, errlen, "(memory): cannot load: %s", x.what());
    }
    return -1;
}
