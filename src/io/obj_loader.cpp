// Wavefront OBJ/MTL through tinyobjloader 2.0rc10, with the checks it does not make.
//
// tinyobjloader is lenient: it reads "v nan 0 0" as (0, 0, 0), keeps out-of-range face indices,
// reports them (if at all) as a warning with the last line number, and trusts tag counts. So
// this file first validates the text itself, line by line, and only then hands it over:
// - every v / vn line has 3 finite numbers, every vt line 1 to 3;
// - every face has 3 to 255 vertices, each `v`, `v/t`, `v//n` or `v/t/n` with non-zero
//   integer indices, positive ones within the file's element counts and negative (relative)
//   ones within the elements defined so far;
// - NUL bytes (a binary file) are an error; a UTF-8 byte order mark, `t` (tag) and `vw` (skin
//   weight) lines, `l` / `p` elements and trailing comments on element lines are blanked out
//   before tinyobjloader sees the text (the last three with a warning where they drop data).
// Each error names the file and the line.
//
// Mapping onto the scene model:
// - polygons are triangulated in their best-fit plane (math/polygon_triangulation.h: a convex
//   quad along its shorter diagonal, other polygons by ear clipping that keeps rings and
//   keyholes, drawn as one loop with a bridge, open); a face that gives fewer than n − 2
//   triangles is a warning naming its line; vertices are welded by their (v, vt, vn) triple;
// - one Mesh and one Object per material used (groups and objects `g` / `o` are merged);
// - Ka Kd Ks Ns Ke → ambient, diffuse, specular, shininess, emission; d (or Tr = 1 − d) →
//   opacity; Ni → ior; illum 1 → no specular; illum ≥ 3 → reflectivity = max(Ks);
// - material names are whole lines (`newmtl My Material`, `usemtl My Material`), trimmed;
// - map_Kd / map_Ke (sRGB) and map_Ks (linear) are resolved against the MTL file's folder
//   (a path with backslashes, as Windows exporters write them, also with forward slashes);
//   their -s and -o options set the slot's uv scale and offset, -clamp on sets clamp wrap;
// - texture coordinates are kept as they are: OBJ and Lucerna (primitives.h) both put the uv
//   origin at the image's lower left (OpenGL);
// - a missing MTL file or texture, or an unknown material name, is a warning: the default
//   material (or no texture) is used;
// - normals are normalised (kept as written when already of unit length to float precision);
//   vertices without normals get Mesh::computeNormals.
#include <tiny_obj_loader.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <map>
#include <sstream>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "core/error.h"
#include "io/loader_util.h"
#include "io/scene_loader.h"
#include "math/polygon_triangulation.h"

namespace lucerna {

namespace {

// Text files only: 1 GiB of OBJ is beyond anything this renderer would draw.
constexpr size_t kMaxObjBytes = size_t(1) << 30;
constexpr size_t kMaxMtlBytes = size_t(64) << 20;
// Ear clipping is O(n³) in a face's vertex count at worst, and tinyobjloader counts a face's
// vertices in an unsigned char: larger faces are refused rather than left to run long.
constexpr size_t kMaxFaceVertices = 255;

bool isSpace(char c) {
    return c == ' ' || c == '\t';
}

// Splits `line` at spaces and tabs.
std::vector<std::string_view> tokens(std::string_view line) {
    std::vector<std::string_view> out;
    size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && isSpace(line[i])) ++i;
        size_t start = i;
        while (i < line.size() && !isSpace(line[i])) ++i;
        if (i > start) out.push_back(line.substr(start, i - start));
    }
    return out;
}

bool parseDouble(std::string_view s, double& out) {
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    return ec == std::errc() && end == s.data() + s.size();
}

bool parseInt(std::string_view s, long long& out) {
    if (!s.empty() && s.front() == '+') s.remove_prefix(1);
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    return ec == std::errc() && end == s.data() + s.size();
}

// One line of the text: [begin, end) without the line break.
struct Line {
    size_t begin, end;
    size_t number;  // 1-based
};

// Lines split at \n, \r\n or a lone \r (tinyobjloader's safeGetline accepts all three).
std::vector<Line> splitLines(const std::string& text) {
    std::vector<Line> lines;
    size_t begin = 0, number = 1;
    for (size_t i = 0; i < text.size(); ++i) {
        if (text[i] != '\n' && text[i] != '\r') continue;
        lines.push_back({begin, i, number++});
        if (text[i] == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
        begin = i + 1;
    }
    if (begin < text.size()) lines.push_back({begin, text.size(), number});
    return lines;
}

// tinyobjloader reads `usemtl` up to the first space and `newmtl` to the end of the line, so
// a material name with spaces is handed to it with each inner space or tab as this byte, and
// given back with spaces once it is loaded.
constexpr char kNameSpace = '\x1f';

// `name` without surrounding blanks, its inner blanks as kNameSpace.
std::string encodeName(std::string_view name) {
    const size_t begin = name.find_first_not_of(" \t");
    if (begin == std::string_view::npos) return {};
    std::string out(name.substr(begin, name.find_last_not_of(" \t") + 1 - begin));
    for (char& c : out)
        if (isSpace(c)) c = kNameSpace;
    return out;
}

std::string decodeName(std::string name) {
    for (char& c : name)
        if (c == kNameSpace) c = ' ';
    return name;
}

// The MTL text with each `newmtl` name encoded (encodeName).
std::string encodeMtlNames(const std::string& text) {
    std::string out;
    out.reserve(text.size());
    for (const Line& l : splitLines(text)) {
        std::string_view line(text.data() + l.begin, l.end - l.begin);
        const size_t start = line.find_first_not_of(" \t");
        if (start != std::string_view::npos && line.substr(start).starts_with("newmtl") &&
            line.size() > start + 6 && isSpace(line[start + 6]))
            out.append("newmtl ").append(encodeName(line.substr(start + 7)));
        else
            out.append(line);
        out.push_back('\n');
    }
    return out;
}

struct ElementCounts {
    long long v = 0, vt = 0, vn = 0;
    std::vector<size_t> faceLines;  // the line number of each face, in order
};

// Validates and sanitises `text` in place (see the file comment). Returns the counts.
ElementCounts validateObjText(const std::string& path, std::string& text,
                              std::vector<std::string>* warnings) {
    if (size_t nul = text.find('\0'); nul != std::string::npos)
        fail("{}: byte {} is a NUL character: this is not a text OBJ file", path, nul);
    if (text.starts_with("\xEF\xBB\xBF")) text.replace(0, 3, "   ");
    const std::vector<Line> lines = splitLines(text);
    auto blank = [&](const Line& l, size_t from) {
        for (size_t i = l.begin + from; i < l.end; ++i) text[i] = ' ';
    };

    // Pass 1: sanitise, check attribute lines, count elements (positive face indices may refer
    // to elements defined further down, so the totals are needed before faces are checked).
    ElementCounts total;
    size_t droppedPrimitives = 0;
    for (const Line& l : lines) {
        std::string_view line(text.data() + l.begin, l.end - l.begin);
        const std::vector<std::string_view> t = tokens(line);
        if (t.empty() || t[0].front() == '#') continue;
        const std::string_view cmd = t[0];
        const bool element = cmd == "v" || cmd == "vt" || cmd == "vn" || cmd == "f";
        size_t count = t.size();
        if (element) {
            // tinyobjloader would parse a trailing "# comment" as data.
            for (size_t i = 1; i < t.size(); ++i)
                if (t[i].front() == '#') {
                    blank(l, size_t(t[i].data() - line.data()));
                    count = i;
                    break;
                }
        }
        if (cmd == "usemtl" && t.size() > 1) {
            // The whole name, spaces and all (encodeName); the length stays the same.
            const size_t from = l.begin + size_t(t[1].data() - line.data());
            const std::string name = encodeName(std::string_view(text).substr(from, l.end - from));
            text.replace(from, name.size(), name);
            continue;
        }
        if (cmd == "t" || cmd == "vw") {
            blank(l, 0);
            continue;
        }
        if (cmd == "l" || cmd == "p") {
            ++droppedPrimitives;
            blank(l, 0);
            continue;
        }
        if (cmd == "v" || cmd == "vn" || cmd == "vt") {
            const size_t need = cmd == "vt" ? 1 : 3;
            if (count - 1 < need)
                fail("{}:{}: '{}' needs {} {}, got {}", path, l.number, cmd,
                     cmd == "vt" ? "at least 1" : "3", cmd == "vt" ? "coordinate" : "coordinates",
                     count - 1);
            const size_t checked =
                cmd == "v" ? std::min<size_t>(count - 1, 7) : std::min<size_t>(count - 1, 3);
            for (size_t i = 1; i <= checked; ++i) {
                double value = 0;
                if (!parseDouble(t[i], value))
                    fail("{}:{}: '{}' coordinate {} is '{}', expected a number", path, l.number,
                         cmd, i, t[i]);
                if (!std::isfinite(value) || std::abs(value) > 3.0e38)
                    fail("{}:{}: '{}' coordinate {} is '{}', expected a finite number", path,
                         l.number, cmd, i, t[i]);
            }
            (cmd == "v" ? total.v : cmd == "vt" ? total.vt : total.vn) += 1;
        }
    }
    if (droppedPrimitives > 0)
        loader::warn(warnings,
                     fmt::format("{}: ignored {} line/point element{} (l, p): only faces "
                                 "are rendered",
                                 path, droppedPrimitives, droppedPrimitives == 1 ? "" : "s"));

    // Pass 2: faces, with the running counts that relative (negative) indices refer to.
    ElementCounts sofar;
    for (const Line& l : lines) {
        std::string_view line(text.data() + l.begin, l.end - l.begin);
        const std::vector<std::string_view> t = tokens(line);
        if (t.empty()) continue;
        if (t[0] == "v") ++sofar.v;
        if (t[0] == "vt") ++sofar.vt;
        if (t[0] == "vn") ++sofar.vn;
        if (t[0] != "f") continue;
        if (t.size() < 4)
            fail("{}:{}: face has {} vertices, expected at least 3", path, l.number, t.size() - 1);
        if (t.size() - 1 > kMaxFaceVertices)
            fail("{}:{}: face has {} vertices, more than the {} accepted", path, l.number,
                 t.size() - 1, kMaxFaceVertices);
        total.faceLines.push_back(l.number);
        for (size_t i = 1; i < t.size(); ++i) {
            const std::string_view ref = t[i];
            std::string_view parts[3];
            size_t n = 0, start = 0;
            for (size_t c = 0; c <= ref.size(); ++c) {
                if (c < ref.size() && ref[c] != '/') continue;
                if (n == 3)
                    fail(
                        "{}:{}: face vertex '{}' has more than 3 parts, expected v, v/t, v//n "
                        "or v/t/n",
                        path, l.number, ref);
                parts[n++] = ref.substr(start, c - start);
                start = c + 1;
            }
            static constexpr const char* kWhat[3] = {"vertex", "texture coordinate", "normal"};
            static constexpr const char* kWhats[3] = {"vertices", "texture coordinates", "normals"};
            const long long totals[3] = {total.v, total.vt, total.vn};
            const long long defined[3] = {sofar.v, sofar.vt, sofar.vn};
            for (size_t k = 0; k < n; ++k) {
                if (parts[k].empty() && k > 0) continue;  // v//n, or a trailing slash
                long long index = 0;
                if (!parseInt(parts[k], index) || index == 0)
                    fail(
                        "{}:{}: face vertex '{}': {} index '{}' is not a non-zero integer "
                        "(indices start at 1)",
                        path, l.number, ref, kWhat[k], parts[k]);
                if (index > 0 && index > totals[k])
                    fail(
                        "{}:{}: face vertex '{}': {} index {} is out of range, the file has {} "
                        "{}",
                        path, l.number, ref, kWhat[k], index, totals[k],
                        totals[k] == 1 ? kWhat[k] : kWhats[k]);
                if (index < 0 && -index > defined[k])
                    fail(
                        "{}:{}: face vertex '{}': relative {} index {} reaches before the first "
                        "{} ({} defined so far)",
                        path, l.number, ref, kWhat[k], index, kWhat[k], defined[k]);
            }
        }
    }
    return total;
}

// Reads MTL files beside the OBJ and remembers which file each material came from, so that
// texture paths resolve against the MTL's own folder. A missing MTL is a warning.
class MtlReader : public tinyobj::MaterialReader {
public:
    MtlReader(const std::string& objPath, std::vector<std::string>* warnings)
        : objPath_(objPath), warnings_(warnings) {}

    bool operator()(const std::string& name, std::vector<tinyobj::material_t>* materials,
                    std::map<std::string, int>* byName, std::string* warn,
                    std::string* err) override {
        const std::string path = loader::resolveBeside(objPath_, name);
        if (const std::string problem = loader::fileProblem(path); !problem.empty()) {
            loader::warn(warnings_, fmt::format("{}: material library '{}' (resolved to '{}'): "
                                                "{}, using the default material",
                                                objPath_, name, path, problem));
            return false;
        }
        std::string text;
        try {
            text = loader::readWholeFile(path, kMaxMtlBytes);
        } catch (const Error& e) {
            loader::warn(warnings_,
                         fmt::format("{}: {}; using the default material", objPath_, e.what()));
            return false;
        }
        if (text.find('\0') != std::string::npos) {
            loader::warn(warnings_, fmt::format("{}: is not a text MTL file (NUL bytes); using "
                                                "the default material",
                                                path));
            return false;
        }
        std::istringstream in(encodeMtlNames(text));
        const size_t before = materials->size();
        tinyobj::LoadMtl(byName, materials, &in, warn, err);
        sources_.resize(before, std::string());
        sources_.resize(materials->size(), path);
        return true;
    }

    // The MTL file that defined material `index` (empty if unknown).
    const std::string& source(size_t index) const {
        static const std::string kNone;
        return index < sources_.size() ? sources_[index] : kNone;
    }

private:
    std::string objPath_;
    std::vector<std::string>* warnings_;
    std::vector<std::string> sources_;
};

Color3f color3(const float c[3]) {
    return {c[0], c[1], c[2]};
}

TextureSlot objTexture(Scene& scene, const std::string& mtlPath, const std::string& objPath,
                       const std::string& name, const tinyobj::texture_option_t& option, bool srgb,
                       std::vector<std::string>* warnings) {
    TextureSlot slot;
    if (name.empty()) return slot;
    const std::string& base = mtlPath.empty() ? objPath : mtlPath;
    std::string path = loader::resolveBeside(base, name);
    if (!loader::isRegularFile(path) && name.find('\\') != std::string::npos) {
        // A Windows path (`map_Kd .\tex\wood.jpg`): the same with forward slashes.
        std::string portable = name;
        std::replace(portable.begin(), portable.end(), '\\', '/');
        path = loader::resolveBeside(base, portable);
    }
    if (const std::string problem = loader::fileProblem(path); !problem.empty()) {
        loader::warn(warnings, fmt::format("{}: texture '{}' (resolved to '{}'): {}, ignoring it",
                                           base, name, path, problem));
        return slot;
    }
    try {
        slot.texture = loader::addTextureFile(scene, path, srgb);
    } catch (const Error& e) {
        loader::warn(warnings, fmt::format("{}: {}; ignoring the texture", base, e.what()));
        return slot;
    }
    slot.scale = {option.scale[0], option.scale[1]};
    slot.offset = {option.origin_offset[0], option.origin_offset[1]};
    if (option.clamp) slot.wrap = TextureWrap::Clamp;
    return slot;
}

Material convertMaterial(Scene& scene, const tinyobj::material_t& src, const std::string& mtlPath,
                         const std::string& objPath, std::vector<std::string>* warnings) {
    const std::string& where = mtlPath.empty() ? objPath : mtlPath;
    auto finiteColor = [&](const float c[3], const char* key) {
        Color3f v = color3(c);
        if (!isFinite(v) || v.x < 0 || v.y < 0 || v.z < 0)
            fail("{}: material '{}': {} is ({}, {}, {}), expected finite non-negative values",
                 where, src.name, key, v.x, v.y, v.z);
        return v;
    };
    auto finiteNumber = [&](float v, const char* key, float lo, float hi) {
        if (!std::isfinite(v) || v < lo || v > hi)
            fail("{}: material '{}': {} is {}, expected a number in [{}, {}]", where, src.name, key,
                 v, lo, hi);
        return v;
    };
    Material m;
    m.name = src.name.empty() ? "unnamed" : src.name;
    m.ambient = finiteColor(src.ambient, "Ka");
    m.diffuse = finiteColor(src.diffuse, "Kd");
    m.specular = finiteColor(src.specular, "Ks");
    m.emission = finiteColor(src.emission, "Ke");
    m.shininess = finiteNumber(src.shininess, "Ns", 0.0f, 1.0e6f);
    m.opacity = finiteNumber(src.dissolve, "d (or 1 - Tr)", 0.0f, 1.0f);
    m.ior = src.ior > 0 ? finiteNumber(src.ior, "Ni", 0.0f, 100.0f) : 1.0f;
    if (src.illum == 1) m.specular = Color3f{0.0f};  // "colour on, ambient on": no highlight
    if (src.illum >= 3) m.reflectivity = std::clamp(maxComponent(m.specular), 0.0f, 1.0f);
    m.diffuseMap = objTexture(scene, mtlPath, objPath, src.diffuse_texname, src.diffuse_texopt,
                              true, warnings);
    m.specularMap = objTexture(scene, mtlPath, objPath, src.specular_texname, src.specular_texopt,
                               false, warnings);
    m.emissionMap = objTexture(scene, mtlPath, objPath, src.emissive_texname, src.emissive_texopt,
                               true, warnings);
    return m;
}

// The (v, vt, vn) triple that identifies a welded vertex.
struct VertexKey {
    int v, vt, vn;
    bool operator==(const VertexKey&) const = default;
};
struct VertexKeyHash {
    size_t operator()(const VertexKey& k) const {
        uint64_t h = uint64_t(uint32_t(k.v)) * 0x9E3779B97F4A7C15ULL;
        h ^= (uint64_t(uint32_t(k.vt)) + 0x632BE59BD9B4E019ULL) * 0xC2B2AE3D27D4EB4FULL;
        h ^= (uint64_t(uint32_t(k.vn)) + 0x165667B19E3779F9ULL) * 0x27D4EB2F165667C5ULL;
        return size_t(h ^ (h >> 29));
    }
};

// The triangles of one material, being welded into a Mesh.
struct Group {
    int material = -1;  // tinyobj material id, -1: default
    Mesh mesh;
    std::unordered_map<VertexKey, uint32_t, VertexKeyHash> welded;
    size_t withNormal = 0, withUv = 0;
};

size_t faceCount(const std::vector<tinyobj::shape_t>& shapes) {
    size_t n = 0;
    for (const tinyobj::shape_t& shape : shapes) n += shape.mesh.num_face_vertices.size();
    return n;
}

}  // namespace

std::vector<int> loadObjInto(Scene& scene, const std::string& path, const Mat4f& worldFromFile,
                             std::vector<std::string>* warnings) {
    std::string text = loader::readWholeFile(path, kMaxObjBytes);
    if (text.find_first_not_of(" \t\r\n") == std::string::npos)
        fail("{}: the file is empty, expected OBJ text with vertices (v) and faces (f)", path);
    const ElementCounts counts = validateObjText(path, text, warnings);

    tinyobj::attrib_t attrib;
    std::vector<tinyobj::shape_t> shapes;
    std::vector<tinyobj::material_t> materials;
    std::string warn, err;
    MtlReader mtlReader(path, warnings);
    std::istringstream in(text);
    const bool ok = tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, &in, &mtlReader,
                                     /*triangulate*/ false, /*default_vcols_fallback*/ false);
    {
        std::istringstream lines(warn);
        for (std::string line; std::getline(lines, line);) {
            if (line.empty() || line.find("Failed to load material file") != std::string::npos)
                continue;
            loader::warn(warnings, fmt::format("{}: {}", path, line));
        }
    }
    if (!ok || !err.empty()) {
        while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) err.pop_back();
        fail("{}: {}", path, err.empty() ? "tinyobjloader could not parse the file" : err);
    }
    for (tinyobj::material_t& m : materials) m.name = decodeName(std::move(m.name));
    const size_t nv = attrib.vertices.size() / 3, nvt = attrib.texcoords.size() / 2,
                 nvn = attrib.normals.size() / 3;
    if (nv != size_t(counts.v) || nvt != size_t(counts.vt) || nvn != size_t(counts.vn))
        fail(
            "{}: tinyobjloader read {} vertices, {} texture coordinates and {} normals where the "
            "file has {}, {} and {}",
            path, nv, nvt, nvn, counts.v, counts.vt, counts.vn);

    // Triangulate each face and group the triangles by material, welding vertices by their
    // index triple.
    std::vector<Group> groups;
    std::map<int, size_t> groupOf;
    size_t faceNumber = 0;  // over all shapes: tinyobjloader keeps the file's face order
    const bool linesKnown = counts.faceLines.size() == faceCount(shapes);
    std::vector<Vec3f> corners;
    for (const tinyobj::shape_t& shape : shapes) {
        const tinyobj::mesh_t& mesh = shape.mesh;
        size_t offset = 0;
        for (size_t f = 0; f < mesh.num_face_vertices.size(); ++f, ++faceNumber) {
            const size_t n = mesh.num_face_vertices[f];
            if (offset + n > mesh.indices.size())
                fail("{}: tinyobjloader returned inconsistent face data", path);
            int material = f < mesh.material_ids.size() ? mesh.material_ids[f] : -1;
            if (material < 0 || size_t(material) >= materials.size()) material = -1;
            auto [it, inserted] = groupOf.try_emplace(material, groups.size());
            if (inserted) groups.push_back(Group{material, {}, {}, 0, 0});
            Group& g = groups[it->second];
            corners.clear();
            for (size_t k = 0; k < n; ++k) {
                const tinyobj::index_t& idx = mesh.indices[offset + k];
                // The text was validated; these guard against any disagreement with it.
                if (idx.vertex_index < 0 || size_t(idx.vertex_index) >= nv ||
                    idx.texcoord_index >= int(nvt) || idx.normal_index >= int(nvn))
                    fail("{}: face {} of '{}' has an index out of range", path, f, shape.name);
                const float* p = &attrib.vertices[3 * size_t(idx.vertex_index)];
                corners.push_back({p[0], p[1], p[2]});
            }
            const PolygonTriangulation polygon = triangulatePolygon(corners);
            if (!polygon.complete || polygon.triangles.size() < n - 2) {
                const std::string where =
                    linesKnown ? fmt::format("{}:{}", path, counts.faceLines[faceNumber])
                               : fmt::format("{}: face {} of '{}'", path, f + 1, shape.name);
                loader::warn(warnings,
                             fmt::format("{}: the {}-vertex face gives {} triangle{} instead of "
                                         "{}: it is degenerate, not planar or crosses itself",
                                         where, n, polygon.triangles.size(),
                                         polygon.triangles.size() == 1 ? "" : "s", n - 2));
            }
            for (const std::array<uint32_t, 3>& triangle : polygon.triangles)
                for (uint32_t corner : triangle) {
                    const tinyobj::index_t& idx = mesh.indices[offset + corner];
                    const VertexKey key{idx.vertex_index, std::max(idx.texcoord_index, -1),
                                        std::max(idx.normal_index, -1)};
                    auto [w, added] = g.welded.try_emplace(key, uint32_t(g.mesh.positions.size()));
                    if (added) {
                        g.mesh.positions.push_back(corners[corner]);
                        if (key.vn >= 0) {
                            const float* q = &attrib.normals[3 * size_t(key.vn)];
                            g.mesh.normals.push_back(loader::unitVector(Vec3f{q[0], q[1], q[2]}));
                            ++g.withNormal;
                        } else {
                            g.mesh.normals.push_back({});
                        }
                        if (key.vt >= 0) {
                            const float* t = &attrib.texcoords[2 * size_t(key.vt)];
                            g.mesh.uvs.push_back({t[0], t[1]});
                            ++g.withUv;
                        } else {
                            g.mesh.uvs.push_back({});
                        }
                    }
                    g.mesh.indices.push_back(w->second);
                }
            offset += n;
        }
    }
    size_t triangles = 0;
    for (const Group& g : groups) triangles += g.mesh.triangleCount();
    if (triangles == 0)
        fail("{}: contains no faces (f lines), expected at least one triangle", path);

    // One Mesh, Material and Object per group.
    std::vector<int> added;
    int defaultMaterial = -1;
    const std::string stem = loader::fileStem(path);
    for (Group& g : groups) {
        Mesh& mesh = g.mesh;
        const size_t count = mesh.positions.size();
        bool zeroNormal = false;
        for (const Vec3f& n : mesh.normals) zeroNormal |= n == Vec3f{};
        if (g.withNormal < count || zeroNormal) {
            if (g.withNormal > 0)
                loader::warn(warnings, fmt::format("{}: some vertices have no (or a zero) normal; "
                                                   "computing smooth normals for all of them",
                                                   path));
            mesh.normals.clear();
            mesh.computeNormals();
        }
        if (g.withUv == 0) {
            mesh.uvs.clear();
        } else if (g.withUv < count) {
            loader::warn(warnings, fmt::format("{}: some vertices have no texture coordinate; "
                                               "they get (0, 0)",
                                               path));
        }
        int material = 0;
        if (g.material >= 0) {
            const tinyobj::material_t& src = materials[size_t(g.material)];
            material = scene.addMaterial(
                convertMaterial(scene, src, mtlReader.source(size_t(g.material)), path, warnings));
        } else {
            if (defaultMaterial < 0) defaultMaterial = scene.addMaterial(Material{});
            material = defaultMaterial;
        }
        mesh.name = stem + "/" + scene.materials[size_t(material)].name;
        mesh.validate(path);
        const std::string name = mesh.name;
        const int meshIndex = scene.addMesh(std::move(mesh));
        added.push_back(scene.addObject(meshIndex, material, worldFromFile, name));
    }
    return added;
}

}  // namespace lucerna
