// glTF 2.0 import: a thin C++ adapter over tinygltf (Debian's libtinygltf) and GLM with a
// C interface (scene_load_gltf in scene_data.h). The node hierarchy of the default scene
// is flattened into world-space triangles; every accessor is bounds-checked here, never
// trusted, so a hostile file gives a clear error instead of a crash.
//
// Strict by default: a file is loaded whole and right or refused with one line naming the
// first problem (mesh, primitive, accessor): a glb container that is not version 2 or
// whose lengths disagree with the file, an accessor a primitive needs that is out of
// bounds or of a type not allowed for its use, an index past the vertices, an
// extensionsRequired entry this loader does not implement, a scene whose meshes give no
// triangle. SCENE_LENIENT: what cannot be read is skipped, counted (skipped_unreadable)
// and warned about once per kind of problem, with its count. Points and lines are valid
// glTF that a triangle tracer ignores: skipped and counted in either mode.
#include <tiny_gltf.h>
#include <nlohmann/json.hpp>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <map>
#include <string>
#include <vector>

extern "C" {
#include "scene_data.h"
}

namespace {

const size_t kMaxTriangles = 0x7fffffffu;
const int kMaxNodeDepth = 256;

struct Importer {
    const tinygltf::Model &model;
    scene_data *out;
    unsigned flags; // SCENE_QUIET, SCENE_LENIENT
    std::string error;
    std::vector<long> material_of; // glTF material index -> scene material, -1 = not yet
    long default_material = -1;
    std::map<std::string, size_t> skipped; // lenient: kind of problem -> times
    size_t reached_primitives = 0;         // primitives of meshes the scene reaches

    bool lenient() const { return (flags & SCENE_LENIENT) != 0; }

    // A problem at where: strict, the load fails with it (returns false); lenient, it is
    // counted by kind and the part skipped (returns true).
    bool problem(const std::string &where, const std::string &what)
    {
        if (!lenient()) {
            error = where + ": " + what;
            return false;
        }
        skipped[what]++;
        out->skipped_unreadable++;
        return true;
    }

    // Lenient: one warning per kind of problem, with its count.
    void report() const
    {
        if (flags & SCENE_QUIET) return;
        for (const auto &k : skipped)
            std::fprintf(stderr, "raysift: warning: %s: skipped %zu time%s (--lenient): %s\n", out->source, k.second,
                         k.second == 1 ? "" : "s", k.first.c_str());
    }

    // What an accessor is read for: the component types each use allows (glTF 2.0 3.7.2.1;
    // KHR_mesh_quantization adds integer positions and normals when the file uses it).
    enum Use { USE_POSITION, USE_NORMAL, USE_INDICES };

    bool quantized() const
    {
        for (const std::string &e : model.extensionsUsed)
            if (e == "KHR_mesh_quantization") return true;
        for (const std::string &e : model.extensionsRequired)
            if (e == "KHR_mesh_quantization") return true;
        return false;
    }

    bool allowed(Use use, int component, bool normalized) const
    {
        const int B = TINYGLTF_COMPONENT_TYPE_BYTE, UB = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
                  S = TINYGLTF_COMPONENT_TYPE_SHORT, US = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
                  UI = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, F = TINYGLTF_COMPONENT_TYPE_FLOAT;
        switch (use) {
        case USE_INDICES: return !normalized && (component == UB || component == US || component == UI);
        case USE_POSITION:
            return component == F ? !normalized
                                  : quantized() && (component == B || component == UB || component == S || component == US);
        case USE_NORMAL: return component == F ? !normalized : quantized() && normalized && (component == B || component == S);
        }
        return false;
    }

    static const char *use_name(Use use)
    {
        return use == USE_POSITION ? "POSITION" : use == USE_NORMAL ? "NORMAL" : "indices";
    }

    // Component value c of type `component` as a number: normalized integers as glTF 2.0
    // defines them (3.11: signed c / (2^(b-1) - 1) clamped at -1, unsigned c / (2^b - 1)).
    static double component_value(const unsigned char *p, int component, bool normalized)
    {
        switch (component) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: { float f; std::memcpy(&f, p, 4); return f; }
        case TINYGLTF_COMPONENT_TYPE_BYTE: { int8_t c; std::memcpy(&c, p, 1); return normalized ? std::fmax(c / 127.0, -1.0) : c; }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? *p / 255.0 : *p;
        case TINYGLTF_COMPONENT_TYPE_SHORT: { int16_t c; std::memcpy(&c, p, 2); return normalized ? std::fmax(c / 32767.0, -1.0) : c; }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { uint16_t c; std::memcpy(&c, p, 2); return normalized ? c / 65535.0 : c; }
        default: { uint32_t c; std::memcpy(&c, p, 4); return c; } // UNSIGNED_INT (indices)
        }
    }

    // The bytes of count elements of elem bytes each at byteOffset in bufferView bv (its
    // byteStride, or elem when it has none: tight_only forces tight packing, as sparse
    // data is): *base and *stride, or false with why.
    bool view_bytes(int bv_index, size_t byte_offset, size_t count, size_t elem, bool tight_only,
                    const unsigned char **base, size_t *stride, std::string &why)
    {
        if (bv_index < 0 || (size_t)bv_index >= model.bufferViews.size()) { why = "bufferView index out of range"; return false; }
        const tinygltf::BufferView &bv = model.bufferViews[bv_index];
        if (bv.buffer < 0 || (size_t)bv.buffer >= model.buffers.size()) { why = "bufferView with an invalid buffer"; return false; }
        const std::vector<unsigned char> &data = model.buffers[bv.buffer].data;
        size_t st = bv.byteStride && !tight_only ? bv.byteStride : elem;
        if (st < elem) { why = "byteStride smaller than the element"; return false; }
        if (bv.byteOffset > data.size() || bv.byteLength > data.size() - bv.byteOffset) { why = "bufferView beyond its buffer"; return false; }
        if (byte_offset > bv.byteLength) { why = "accessor offset beyond its bufferView"; return false; }
        size_t room = bv.byteLength - byte_offset;
        if (count > 0 && (room < elem || (count - 1) > (room - elem) / st)) { why = "accessor reads beyond its bufferView"; return false; }
        *base = data.data() + bv.byteOffset + byte_offset;
        *stride = st;
        return true;
    }

    // Accessor `index`, of glTF type `type`, read for `use`: its count and its values
    // (count x components, as numbers): the bufferView's elements, or zeros without one,
    // then the sparse substitutions (glTF 2.0 3.6.2.3: indices strictly increasing and
    // below count, values of the accessor's component type). False with why.
    static std::string type_name(int t)
    {
        switch (t) {
        case TINYGLTF_TYPE_SCALAR: return "SCALAR";
        case TINYGLTF_TYPE_VEC2: return "VEC2";
        case TINYGLTF_TYPE_VEC3: return "VEC3";
        case TINYGLTF_TYPE_VEC4: return "VEC4";
        case TINYGLTF_TYPE_MAT2: return "MAT2";
        case TINYGLTF_TYPE_MAT3: return "MAT3";
        case TINYGLTF_TYPE_MAT4: return "MAT4";
        default: return "(unknown)";
        }
    }

    bool decode(int index, int type, Use use, size_t &count, std::vector<double> &vals, std::string &why)
    {
        if (index < 0 || (size_t)index >= model.accessors.size()) { why = "accessor index out of range"; return false; }
        const tinygltf::Accessor &a = model.accessors[index];
        if (a.type != type) {
            why = "type " + type_name(a.type) + " is not allowed here (" + type_name(type) + " needed)";
            return false;
        }
        if (!allowed(use, a.componentType, a.normalized)) {
            why = "component type " + std::to_string(a.componentType) + (a.normalized ? " (normalized)" : "") +
                  " is not allowed for " + use_name(use) +
                  (use == USE_INDICES ? " (unsigned integers)"
                   : quantized() ? ""
                                 : " (FLOAT; integer types need KHR_mesh_quantization)");
            return false;
        }
        const int csize = tinygltf::GetComponentSizeInBytes((uint32_t)a.componentType);
        const int ncomp = tinygltf::GetNumComponentsInType((uint32_t)a.type);
        if (csize <= 0 || ncomp <= 0) { why = "accessor with an unknown component type"; return false; }
        const size_t elem = (size_t)csize * (size_t)ncomp;
        if (a.count > 0xfffffffeu) { why = "count " + std::to_string(a.count) + " is more than 2^32-2 elements"; return false; }
        count = a.count;
        try {
            vals.assign(count * (size_t)ncomp, 0.0);
        } catch (const std::bad_alloc &) {
            why = "out of memory for " + std::to_string(count) + " elements";
            return false;
        }
        if (a.bufferView >= 0) {
            const unsigned char *base;
            size_t stride;
            if (!view_bytes(a.bufferView, a.byteOffset, count, elem, false, &base, &stride, why)) return false;
            for (size_t i = 0; i < count; i++)
                for (int k = 0; k < ncomp; k++)
                    vals[i * ncomp + k] = component_value(base + i * stride + (size_t)k * csize, a.componentType, a.normalized);
        } else if (!a.sparse.isSparse && a.byteOffset != 0) {
            why = "byteOffset without a bufferView";
            return false;
        }
        if (!a.sparse.isSparse) return true;
        const int ic = a.sparse.indices.componentType;
        if (a.sparse.count < 1 || (size_t)a.sparse.count > count) { why = "sparse count out of range"; return false; }
        if (ic != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && ic != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
            ic != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT) {
            why = "sparse indices are not unsigned integers";
            return false;
        }
        const size_t ns = (size_t)a.sparse.count, isize = (size_t)tinygltf::GetComponentSizeInBytes((uint32_t)ic);
        const unsigned char *ib, *vb;
        size_t istride, vstride;
        if (a.sparse.indices.byteOffset < 0 || a.sparse.values.byteOffset < 0) { why = "sparse byteOffset is negative"; return false; }
        if (!view_bytes(a.sparse.indices.bufferView, (size_t)a.sparse.indices.byteOffset, ns, isize, true, &ib, &istride, why) ||
            !view_bytes(a.sparse.values.bufferView, (size_t)a.sparse.values.byteOffset, ns, elem, true, &vb, &vstride, why)) {
            why = "sparse: " + why;
            return false;
        }
        double prev = -1;
        for (size_t s = 0; s < ns; s++) {
            double at = component_value(ib + s * istride, ic, false);
            if (!(at > prev) || at >= (double)count) {
                why = "sparse index " + std::to_string((uint64_t)at) + " at " + std::to_string(s) +
                      " is not increasing or not below the count " + std::to_string(count);
                return false;
            }
            prev = at;
            for (int k = 0; k < ncomp; k++)
                vals[(size_t)at * ncomp + k] = component_value(vb + s * vstride + (size_t)k * csize, a.componentType, a.normalized);
        }
        return true;
    }

    long material(int m)
    {
        if (m < 0 || (size_t)m >= model.materials.size()) {
            if (default_material < 0) default_material = scene_data_add_material(out, 0.8f, 0.8f, 0.8f);
            return default_material;
        }
        if (material_of[m] < 0) {
            const std::vector<double> &c = model.materials[m].pbrMetallicRoughness.baseColorFactor;
            float rgb[3] = { 0.8f, 0.8f, 0.8f };
            if (c.size() >= 3)
                for (int k = 0; k < 3; k++) rgb[k] = (float)c[k];
            material_of[m] = scene_data_add_material(out, rgb[0], rgb[1], rgb[2]);
        }
        return material_of[m];
    }

    static std::string accessor_at(int index, const char *use)
    {
        return ", accessor " + std::to_string(index) + " (" + use + ")";
    }

    bool primitive(const tinygltf::Primitive &p, const glm::dmat4 &xf, size_t mesh_index, size_t prim_index)
    {
        const std::string where = "mesh " + std::to_string(mesh_index) + ", primitive " + std::to_string(prim_index);
        if (p.mode != TINYGLTF_MODE_TRIANGLES && p.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
            p.mode != TINYGLTF_MODE_TRIANGLE_FAN && p.mode != -1) {
            out->skipped_primitives++; // points and lines: valid, not triangles
            return true;
        }
        reached_primitives++;
        auto pos = p.attributes.find("POSITION");
        if (pos == p.attributes.end()) return problem(where, "no POSITION attribute");
        std::vector<double> P, N, I;
        size_t np = 0, nn = 0, ni = 0;
        std::string why;
        if (!decode(pos->second, TINYGLTF_TYPE_VEC3, USE_POSITION, np, P, why))
            return problem(where + accessor_at(pos->second, "POSITION"), why);
        bool normals = false;
        auto nrm = p.attributes.find("NORMAL");
        if (nrm != p.attributes.end()) {
            why.clear();
            normals = decode(nrm->second, TINYGLTF_TYPE_VEC3, USE_NORMAL, nn, N, why) && nn == np;
            if (!normals && !problem(where + accessor_at(nrm->second, "NORMAL"),
                                     why.empty() ? "not one normal per POSITION" : why))
                return false;
        }
        std::vector<uint32_t> idx;
        if (p.indices >= 0) {
            why.clear();
            if (!decode(p.indices, TINYGLTF_TYPE_SCALAR, USE_INDICES, ni, I, why))
                return problem(where + accessor_at(p.indices, "indices"), why);
            idx.resize(ni);
            for (size_t i = 0; i < ni; i++) {
                idx[i] = (uint32_t)I[i];
                if (idx[i] >= np && !lenient())
                    return problem(where + accessor_at(p.indices, "indices"),
                                   "index " + std::to_string(idx[i]) + " at " + std::to_string(i) +
                                       " is not below the vertex count " + std::to_string(np));
            }
        } else {
            idx.resize(np);
            for (size_t i = 0; i < np; i++) idx[i] = (uint32_t)i;
        }
        // Triangles as index triples into this primitive's vertices.
        std::vector<uint32_t> tri;
        size_t n = idx.size();
        if (p.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
            for (size_t i = 0; i + 2 < n; i++) {
                if (i % 2 == 0) tri.insert(tri.end(), { idx[i], idx[i + 1], idx[i + 2] });
                else tri.insert(tri.end(), { idx[i + 1], idx[i], idx[i + 2] });
            }
        } else if (p.mode == TINYGLTF_MODE_TRIANGLE_FAN) {
            for (size_t i = 1; i + 1 < n; i++) tri.insert(tri.end(), { idx[i], idx[i + 1], idx[0] });
        } else {
            if (n % 3 && !problem(where, "index count " + std::to_string(n) + " is not a multiple of 3")) return false;
            tri.assign(idx.begin(), idx.begin() + (long)(n - n % 3));
        }
        size_t nt = tri.size() / 3;
        if (out->triangle_count + nt > kMaxTriangles || np > 0xfffffffeu ||
            out->vertex_count + np > 0xfffffffeu) {
            error = "scene too large: more than 2^31-1 triangles or 2^32-2 vertices after flattening";
            return false;
        }
        long mat = material(p.material);
        long v0 = scene_data_reserve(out, np, nt, normals);
        if (v0 < 0 || mat < 0) { error = "out of memory"; return false; }
        glm::dmat3 nxf = glm::transpose(glm::inverse(glm::dmat3(xf)));
        for (size_t i = 0; i < np; i++) {
            glm::dvec4 q = xf * glm::dvec4(P[3 * i], P[3 * i + 1], P[3 * i + 2], 1.0);
            float *dst = out->positions + 3 * ((size_t)v0 + i);
            dst[0] = (float)q.x; dst[1] = (float)q.y; dst[2] = (float)q.z;
            if (normals) {
                glm::dvec3 m = nxf * glm::dvec3(N[3 * i], N[3 * i + 1], N[3 * i + 2]);
                double len = glm::length(m);
                float *nd = out->normals + 3 * ((size_t)v0 + i);
                if (len > 0 && std::isfinite(len)) { nd[0] = (float)(m.x / len); nd[1] = (float)(m.y / len); nd[2] = (float)(m.z / len); }
            }
        }
        size_t t0 = out->triangle_count - nt;
        for (size_t t = 0; t < nt; t++) {
            for (int k = 0; k < 3; k++) {
                uint32_t j = tri[3 * t + k];
                out->indices[3 * (t0 + t) + k] = j < np ? (uint32_t)v0 + j : 0xFFFFFFFFu;
            }
            out->tri_material[t0 + t] = (uint32_t)mat;
        }
        return true;
    }

    static glm::dmat4 local_matrix(const tinygltf::Node &n)
    {
        if (n.matrix.size() == 16) return glm::make_mat4(n.matrix.data());
        glm::dmat4 m(1.0);
        if (n.translation.size() == 3) m = glm::translate(m, glm::dvec3(n.translation[0], n.translation[1], n.translation[2]));
        if (n.rotation.size() == 4) m = m * glm::mat4_cast(glm::dquat(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]));
        if (n.scale.size() == 3) m = glm::scale(m, glm::dvec3(n.scale[0], n.scale[1], n.scale[2]));
        return m;
    }

    bool node(int index, const glm::dmat4 &parent, std::vector<int> &path)
    {
        if (index < 0 || (size_t)index >= model.nodes.size()) return problem("node " + std::to_string(index), "no such node");
        for (int p : path)
            if (p == index) { error = "node hierarchy has a cycle"; return false; }
        if ((int)path.size() >= kMaxNodeDepth) { error = "node hierarchy deeper than 256"; return false; }
        const tinygltf::Node &n = model.nodes[index];
        glm::dmat4 xf = parent * local_matrix(n);
        if (n.mesh >= 0) {
            if ((size_t)n.mesh >= model.meshes.size()) {
                if (!problem("node " + std::to_string(index), "mesh " + std::to_string(n.mesh) + " does not exist")) return false;
            } else {
                const std::vector<tinygltf::Primitive> &prims = model.meshes[n.mesh].primitives;
                for (size_t k = 0; k < prims.size(); k++)
                    if (!primitive(prims[k], xf, (size_t)n.mesh, k)) return false;
            }
        }
        path.push_back(index);
        for (int c : n.children)
            if (!node(c, xf, path)) return false;
        path.pop_back();
        return true;
    }

    bool run()
    {
        // required extensions: KHR_mesh_quantization is implemented; any other
        // (KHR_draco_mesh_compression ...) is refused by name
        for (const std::string &e : model.extensionsRequired)
            if (e != "KHR_mesh_quantization" && !problem("extensionsRequired", "extension " + e + " is required and not supported by this loader"))
                return false;
        material_of.assign(model.materials.size(), -1);
        std::vector<int> roots;
        if (!model.scenes.empty()) {
            size_t s = model.defaultScene >= 0 && (size_t)model.defaultScene < model.scenes.size() ? (size_t)model.defaultScene : 0;
            roots = model.scenes[s].nodes;
        } else {
            std::vector<char> is_child(model.nodes.size(), 0);
            for (const tinygltf::Node &n : model.nodes)
                for (int c : n.children)
                    if (c >= 0 && (size_t)c < is_child.size()) is_child[c] = 1;
            for (size_t i = 0; i < model.nodes.size(); i++)
                if (!is_child[i]) roots.push_back((int)i);
        }
        std::vector<int> path;
        for (int r : roots)
            if (!node(r, glm::dmat4(1.0), path)) return false;
        if (reached_primitives > 0 && out->triangle_count == 0) {
            error = "no triangles: the scene's " + std::to_string(reached_primitives) + " triangle primitive" +
                    (reached_primitives == 1 ? "" : "s") + " gave none" + (lenient() ? " (all skipped)" : "");
            return false;
        }
        return true;
    }
};

// The glb container (glTF 2.0, section "Binary glTF Layout"): a 12-byte header (magic,
// version 2, total length = the file's size), then chunks of an 8-byte header (length,
// type) and data, each within the file: the JSON chunk first, at most one BIN chunk,
// second; other chunk types are skipped (as the spec says). Returns "" or the problem.
std::string glb_problem(const unsigned char *d, size_t n)
{
    auto u32 = [&](size_t at) { uint32_t v; std::memcpy(&v, d + at, 4); return v; };
    if (n < 12) return "shorter than the 12-byte glb header";
    if (std::memcmp(d, "glTF", 4) != 0) return "not a glb file (no glTF magic)";
    if (u32(4) != 2) return "glb version " + std::to_string(u32(4)) + ", not 2";
    if (u32(8) != n)
        return "glb header declares " + std::to_string(u32(8)) + " bytes, the file has " + std::to_string(n);
    size_t at = 12;
    int chunk = 0, bins = 0;
    while (at < n) {
        if (n - at < 8) return "truncated chunk header at byte " + std::to_string(at);
        const uint32_t len = u32(at), type = u32(at + 4);
        if (len > n - at - 8)
            return "chunk " + std::to_string(chunk) + " of " + std::to_string(len) + " bytes runs past the end of the file";
        if (chunk == 0 && type != 0x4E4F534Au) return "the first chunk is not JSON";
        if (chunk > 0 && type == 0x4E4F534Au) return "a second JSON chunk";
        if (type == 0x004E4942u) {
            if (++bins > 1) return "more than one BIN chunk";
            if (chunk != 1) return "the BIN chunk is not the second chunk";
        }
        at += 8 + (size_t)len;
        chunk++;
    }
    if (chunk == 0) return "no JSON chunk";
    return "";
}

// Images are not needed for geometry: accept them without decoding.
bool skip_image(tinygltf::Image *, const int, std::string *, std::string *, int, int,
                const unsigned char *, int, void *)
{
    return true;
}

} // namespace

/* Loads through tinygltf with load(loader, model, err, warn), then flattens. */
template <typename Load>
static int load_with(const char *name, scene_data *out, unsigned flags, char *err, size_t errlen, Load load)
{
    std::memset(out, 0, sizeof *out);
    std::snprintf(out->source, sizeof out->source, "%s", name);
    try {
        tinygltf::TinyGLTF loader;
        loader.SetImageLoader(skip_image, nullptr);
        tinygltf::Model model;
        std::string e, w;
        if (!load(loader, model, e, w)) {
            for (char &c : e) if (c == '\n' || c == '\r') c = ' ';
            while (!e.empty() && e.back() == ' ') e.pop_back();
            std::snprintf(err, errlen, "%s: not a readable glTF file: %s", name, e.empty() ? "parse error" : e.c_str());
            return -1;
        }
        Importer im{ model, out, flags, {}, {}, -1, {}, 0 };
        if (!im.run()) {
            std::snprintf(err, errlen, "%s: %s", name, im.error.c_str());
            scene_data_free(out);
            return -1;
        }
        im.report();
        if (out->material_count == 0 && scene_data_add_material(out, 0.8f, 0.8f, 0.8f) < 0) {
            std::snprintf(err, errlen, "%s: out of memory", name);
            scene_data_free(out);
            return -1;
        }
        return 0;
    } catch (const std::bad_alloc &) {
        std::snprintf(err, errlen, "%s: out of memory while parsing", name);
    } catch (const std::exception &x) {
        std::snprintf(err, errlen, "%s: not a readable glTF file: %s", name, x.what());
    }
    scene_data_free(out);
    std::snprintf(out->source, sizeof out->source, "%s", name);
    return -1;
}

// A .gltf (JSON) may hold a buffer without a uri that no bufferView uses (a fallback
// buffer of an extension, say: the spec lets a buffer without uri be the GLB's BIN chunk
// only, so tinygltf refuses the whole file). An object the scene does not reach must not
// fail a load: such buffers are taken out of the JSON (and the bufferViews' buffer
// indices after them renumbered) before tinygltf parses it. A used buffer without a uri is
// left for tinygltf to refuse. Returns the text unchanged when there is nothing to do or
// the JSON does not parse (tinygltf then says why).
static std::string without_unused_uriless_buffers(const std::string &text)
{
    nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("buffers") || !j["buffers"].is_array()) return text;
    nlohmann::json &buffers = j["buffers"];
    std::vector<char> used(buffers.size(), 0);
    if (j.contains("bufferViews") && j["bufferViews"].is_array())
        for (const nlohmann::json &bv : j["bufferViews"])
            if (bv.is_object() && bv.contains("buffer") && bv["buffer"].is_number_integer()) {
                long b = bv["buffer"].get<long>();
                if (b >= 0 && (size_t)b < used.size()) used[(size_t)b] = 1;
            }
    std::vector<long> renumber(buffers.size(), -1);
    nlohmann::json kept = nlohmann::json::array();
    bool dropped = false;
    for (size_t b = 0; b < buffers.size(); b++) {
        const nlohmann::json &buf = buffers[b];
        if (!used[b] && buf.is_object() && !buf.contains("uri")) { dropped = true; continue; }
        renumber[b] = (long)kept.size();
        kept.push_back(buf);
    }
    if (!dropped) return text;
    buffers = kept;
    if (j.contains("bufferViews") && j["bufferViews"].is_array())
        for (nlohmann::json &bv : j["bufferViews"])
            if (bv.is_object() && bv.contains("buffer") && bv["buffer"].is_number_integer()) {
                long b = bv["buffer"].get<long>();
                if (b >= 0 && (size_t)b < renumber.size()) bv["buffer"] = renumber[(size_t)b];
            }
    return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace); // strings are not read: any bytes
}

extern "C" int scene_load_gltf(const char *path, scene_data *out, unsigned flags, char *err, size_t errlen)
{
    std::memset(out, 0, sizeof *out);
    FILE *f = std::fopen(path, "rb");
    if (!f) {
        std::snprintf(err, errlen, "%s: cannot open", path);
        return -1;
    }
    // the whole file: a glb is checked as a container first, then parsed from memory
    std::vector<unsigned char> bytes;
    unsigned char buf[1 << 16];
    size_t got;
    bool read_error = false;
    try {
        while ((got = std::fread(buf, 1, sizeof buf, f)) > 0) bytes.insert(bytes.end(), buf, buf + got);
        read_error = std::ferror(f) != 0;
    } catch (const std::bad_alloc &) {
        std::fclose(f);
        std::snprintf(err, errlen, "%s: out of memory while reading", path);
        return -1;
    }
    std::fclose(f);
    if (read_error) {
        std::snprintf(err, errlen, "%s: read error", path);
        return -1;
    }
    if (bytes.size() > 0xffffffffu) {
        std::snprintf(err, errlen, "%s: larger than 4 GiB", path);
        return -1;
    }
    size_t len = std::strlen(path);
    bool binary = (len >= 4 && (std::strcmp(path + len - 4, ".glb") == 0 || std::strcmp(path + len - 4, ".GLB") == 0)) ||
                  (bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0);
    if (binary) {
        std::string why = glb_problem(bytes.data(), bytes.size());
        if (!why.empty()) {
            std::snprintf(err, errlen, "%s: %s", path, why.c_str());
            return -1;
        }
    }
    std::string dir(path);
    size_t slash = dir.find_last_of('/');
    dir = slash == std::string::npos ? "." : dir.substr(0, slash);
    return load_with(path, out, flags, err, errlen, [&](tinygltf::TinyGLTF &l, tinygltf::Model &m, std::string &e, std::string &w) {
        if (binary) return l.LoadBinaryFromMemory(&m, &e, &w, bytes.data(), (unsigned int)bytes.size(), dir);
        std::string text = without_unused_uriless_buffers(std::string(reinterpret_cast<const char *>(bytes.data()), bytes.size()));
        return l.LoadASCIIFromString(&m, &e, &w, text.c_str(), (unsigned int)text.size(), dir);
    });
}

extern "C" int scene_load_gltf_memory(const unsigned char *data, size_t size, scene_data *out, unsigned flags, char *err,
                                      size_t errlen)
{
    bool binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
    std::memset(out, 0, sizeof *out);
    if (size > 0xffffffffu) {
        std::snprintf(err, errlen, "(memory): larger than 4 GiB");
        return -1;
    }
    if (binary) {
        std::string why = glb_problem(data, size);
        if (!why.empty()) {
            std::snprintf(err, errlen, "(memory): %s", why.c_str());
            return -1;
        }
    }
    return load_with("(memory)", out, flags, err, errlen, [&](tinygltf::TinyGLTF &l, tinygltf::Model &m, std::string &e, std::string &w) {
        if (binary) return l.LoadBinaryFromMemory(&m, &e, &w, data, (unsigned int)size, "");
        std::string text = without_unused_uriless_buffers(std::string(reinterpret_cast<const char *>(data), size));
        return l.LoadASCIIFromString(&m, &e, &w, text.c_str(), (unsigned int)text.size(), "");
    });
}
