// TOML scene files (docs/scene-format.md is the reference; keep the two in step).
//
// Parsing is by toml++ 3.3; this file maps its tables onto the scene model, reading each
// through a loader::TomlReader (toml_reader.h, field_reader.h), which checks every value and
// refuses unknown keys. Contracts:
// - Every error names the file, the line and column of the offending key or value (toml++'s
//   source regions), the dotted field path (`lights[2].type`, 0-based indices) and what was
//   expected; a TOML syntax error reports toml++'s own line and column.
// - Unknown keys are errors (they are nearly always typos); the message lists the keys that are
//   valid at that place, which depends on the table's kind (a spot light accepts `cutoff`, a
//   point light does not).
// - Numbers must be finite (TOML allows nan and inf; a scene never wants them) and fit a float.
// - Defaults are the scene model's member initialisers; the format adds none of its own.
// - Transforms: worldFromObject = T·R·S with R = Rz·Ry·Rx, i.e. the Euler angles
//   `rotate = [x, y, z]` (degrees) turn about the fixed world x axis first, then y, then z.
#include <toml++/toml.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/memory_budget.h"
#include "io/loader_util.h"
#include "io/scene_loader.h"
#include "io/settings_reader.h"
#include "io/toml_reader.h"
#include "scene/light_generator.h"
#include "scene/primitives.h"

namespace lucerna {

namespace {

using Reader = loader::TomlReader;
constexpr Range kUnit{0, 1, false, false};

// Names of the choices that belong to this format alone.
constexpr EnumName<TextureMapping> kMappingNames[] = {{TextureMapping::Uv, "uv"},
                                                      {TextureMapping::Planar, "planar"},
                                                      {TextureMapping::Cylindrical, "cylindrical"},
                                                      {TextureMapping::Spherical, "spherical"},
                                                      {TextureMapping::Box, "box"}};
constexpr EnumName<TextureWrap> kWrapNames[] = {{TextureWrap::Repeat, "repeat"},
                                                {TextureWrap::Clamp, "clamp"}};
enum class Shape { Plane, Box, Sphere, Cylinder, Cone, Torus };
constexpr EnumName<Shape> kShapeNames[] = {{Shape::Plane, "plane"},   {Shape::Box, "box"},
                                           {Shape::Sphere, "sphere"}, {Shape::Cylinder, "cylinder"},
                                           {Shape::Cone, "cone"},     {Shape::Torus, "torus"}};

// Limits on procedural tessellation, so that a typo cannot ask for billions of triangles.
constexpr int kMaxSegments = 4096;
constexpr int kMaxDivisions = 1024;

class SceneParser {
public:
    SceneParser(const std::string& file, LoadedScene& out) : file_(file), out_(out) {}

    void parse(const toml::table& root) {
        Scene& scene = out_.scene;
        Reader top(file_, root, "");
        top.allow({"name", "ambient", "background", "active_camera", "render", "camera", "cameras",
                   "fog", "materials", "objects", "lights", "light_generators"});
        top.finish("at the top level");

        scene.name = top.string("name", loader::fileStem(file_));
        if (auto c = top.color("ambient")) scene.ambient = *c;
        if (auto c = top.color("background")) scene.background = *c;
        if (const auto* t = top.table("render")) {
            Reader r(file_, *t, "render");
            parseRender(r);
        }
        if (top.present("camera") && top.present("cameras"))
            top.failKey("cameras",
                        "give either one [camera] table or [[cameras]] entries, not both");
        if (const auto* t = top.table("camera")) {
            Reader r(file_, *t, "camera");
            scene.cameras.push_back(parseCamera(r, "camera"));
        }
        {
            auto cameras = top.tables("cameras");
            for (size_t i = 0; i < cameras.size(); ++i)
                scene.cameras.push_back(parseCamera(cameras[i], fmt::format("camera{}", i)));
        }
        if (const auto* t = top.table("fog")) {
            Reader r(file_, *t, "fog");
            parseFog(r);
        }
        for (Reader& r : top.tables("materials")) parseMaterial(r);
        {
            auto objects = top.tables("objects");
            for (size_t i = 0; i < objects.size(); ++i) parseObject(objects[i], i);
        }
        {
            auto lights = top.tables("lights");
            for (size_t i = 0; i < lights.size(); ++i)
                scene.lights.push_back(parseLight(lights[i], i));
        }
        for (Reader& r : top.tables("light_generators")) parseGenerator(r);

        if (scene.cameras.empty())
            fail(
                "{}: the scene has no camera, expected a [camera] table or [[cameras]] entries "
                "(or a glTF mesh that brings one)",
                file_);
        parseActiveCamera(top);
        try {
            scene.validate();
        } catch (const Error& e) {
            fail("{}: {}", file_, e.what());
        }
    }

private:
    void parseRender(Reader& r) {
        loader::readSettings(r, out_.settings);
        r.finish("in the [render] table");
        try {
            out_.settings.validate();
        } catch (const Error& e) {
            fail("{}: [render]: {}", r.where(), e.what());
        }
    }

    Camera parseCamera(Reader& r, std::string defaultName) {
        Camera c;
        c.name = r.string("name", std::move(defaultName));
        c.projection = r.named<Camera::Projection>("projection").value_or(c.projection);
        const bool perspective = c.projection == Camera::Projection::Perspective;
        c.eye = r.vec3("eye").value_or(c.eye);
        c.target = r.vec3("target").value_or(c.target);
        c.up = r.vec3("up").value_or(c.up);
        if (perspective)
            c.fovYDeg = r.number("fov", c.fovYDeg, Range{0, 180, true, true});
        else
            c.orthoHeight = r.number("height", c.orthoHeight, kPositive);
        c.zNear = r.number("near", c.zNear, perspective ? kPositive : kAnyNumber);
        c.zFar = r.number("far", c.zFar);
        c.aperture = r.number("aperture", c.aperture, kNonNegative);
        c.focusDistance = r.number("focus_distance", c.focusDistance, kNonNegative);
        r.finish(perspective ? "for a perspective camera" : "for an orthographic camera");
        c.validate(r.where() + ": " + r.path());
        return c;
    }

    void parseFog(Reader& r) {
        Fog& f = out_.scene.fog;
        loader::readFog(r, f);
        r.finish("in the [fog] table");
        if (f.mode == Fog::Mode::Linear && !(f.end > f.start))
            r.failKey("end", fmt::format("linear fog needs end > start, got start {} and end {}",
                                         f.start, f.end));
    }

    // A texture map: a path, or a table { file = PATH, wrap, uv_scale, uv_offset } whose keys
    // override the material's for this map alone.
    struct MapEntry {
        TextureSlot slot;
        std::optional<TextureWrap> wrap;
        std::optional<Vec2f> scale, offset;
    };
    MapEntry textureSlot(Reader& r, std::string_view key, bool srgb) {
        MapEntry entry;
        TextureSlot& slot = entry.slot;
        std::optional<std::string> relative;
        const toml::node* node = r.get(key);
        if (node && node->is_table()) {
            Reader map = *r.child(key);
            relative = map.string("file");
            if (!relative) map.failHere("a texture map table needs a `file`");
            entry.wrap = map.choice<TextureWrap>("wrap", "texture wrap", kWrapNames);
            entry.scale = map.vec2("uv_scale");
            entry.offset = map.vec2("uv_offset");
            map.finish("for a texture map");
        } else {
            relative = r.string(key);
        }
        if (!relative) return entry;
        const std::string path = loader::resolveBeside(file_, *relative);
        if (const std::string problem = loader::fileProblem(path); !problem.empty())
            r.failKey(key, fmt::format("texture file '{}' (resolved to '{}'): {}", *relative, path,
                                       problem));
        try {
            slot.texture = loader::addTextureFile(out_.scene, path, srgb);
        } catch (const Error& e) {
            r.failKey(key, e.what());
        }
        return entry;
    }

    void parseMaterial(Reader& r) {
        Material m;
        auto name = r.string("name");
        if (!name || name->empty())
            r.failHere("a material needs a non-empty `name` (objects refer to materials by name)");
        if (auto it = materials_.find(*name); it != materials_.end())
            r.failKey("name", fmt::format("material '{}' is already defined at {}", *name,
                                          it->second.where));
        m.name = *name;
        m.ambient = r.color("ambient").value_or(m.ambient);
        m.diffuse = r.color("diffuse").value_or(m.diffuse);
        m.specular = r.color("specular").value_or(m.specular);
        m.shininess = r.number("shininess", m.shininess, kNonNegative);
        m.emission = r.color("emission").value_or(m.emission);
        const MapEntry maps[] = {textureSlot(r, "diffuse_map", true),
                                 textureSlot(r, "specular_map", false),
                                 textureSlot(r, "emission_map", true)};
        m.mapping = r.choice<TextureMapping>("mapping", "texture mapping", kMappingNames)
                        .value_or(m.mapping);
        const auto wrap = r.choice<TextureWrap>("wrap", "texture wrap", kWrapNames);
        const auto uvScale = r.vec2("uv_scale");
        const auto uvOffset = r.vec2("uv_offset");
        TextureSlot* slots[] = {&m.diffuseMap, &m.specularMap, &m.emissionMap};
        for (size_t i = 0; i < 3; ++i) {
            TextureSlot& slot = *slots[i];
            slot = maps[i].slot;
            // The map's own keys over the material's.
            if (auto w = maps[i].wrap ? maps[i].wrap : wrap) slot.wrap = *w;
            if (auto v = maps[i].scale ? maps[i].scale : uvScale) slot.scale = *v;
            if (auto v = maps[i].offset ? maps[i].offset : uvOffset) slot.offset = *v;
        }
        m.reflectivity = r.number("reflectivity", m.reflectivity, kUnit);
        if (r.present("opacity") && r.present("transparency"))
            r.failKey("transparency", "opacity and transparency (= 1 - opacity) are exclusive");
        m.opacity = r.number("opacity", m.opacity, kUnit);
        if (auto t = r.number("transparency", kUnit)) m.opacity = 1.0f - *t;
        m.ior = r.number("ior", m.ior, kPositive);
        m.doubleSided = r.boolean("double_sided").value_or(m.doubleSided);
        r.finish("for a material");
        const std::string key = m.name;
        materials_[key] = {out_.scene.addMaterial(std::move(m)), r.where()};
    }

    int materialIndex(Reader& r, std::string_view key, const std::string& name) {
        auto it = materials_.find(name);
        if (it == materials_.end()) {
            std::vector<std::string> names;
            for (const auto& [n, entry] : materials_) names.push_back("'" + n + "'");
            r.failKey(key,
                      fmt::format("unknown material '{}', {}", name,
                                  names.empty() ? std::string("no [[materials]] are defined")
                                                : "expected one of: " + loader::joinNames(names)));
        }
        return it->second.index;
    }

    // The material of objects that name none: a material named "default" when the file defines
    // one, else the scene model's default Material, added once.
    int defaultMaterial() {
        if (auto it = materials_.find("default"); it != materials_.end()) return it->second.index;
        if (defaultMaterial_ < 0) defaultMaterial_ = out_.scene.addMaterial(Material{});
        return defaultMaterial_;
    }

    Mat4f parseTransform(Reader& r) {
        const bool hasMatrix = r.present("matrix");
        if (hasMatrix)
            for (std::string_view k : {"translate", "rotate", "scale"})
                if (r.present(k))
                    r.failKey(k,
                              "`matrix` and translate/rotate/scale are exclusive, give one form");
        Mat4f m;
        if (const toml::node* node = r.get("matrix")) {
            auto v = r.numbers(*node, r.field("matrix"), 16, kAnyNumber,
                               "an array of 16 numbers (row-major 4x4 matrix)");
            for (int i = 0; i < 16; ++i) m.m[i / 4][i % 4] = v[size_t(i)];
            if (m.m[3][0] != 0 || m.m[3][1] != 0 || m.m[3][2] != 0 || m.m[3][3] != 1)
                r.failKey("matrix",
                          "expected an affine matrix: the last row (elements 13 to 16) must be "
                          "0, 0, 0, 1");
            bool invertible = true;
            inverse(m, &invertible);
            if (!invertible) r.failKey("matrix", "the matrix is singular (not invertible)");
        }
        const Vec3f t = r.vec3("translate").value_or(Vec3f{0.0f});
        const Vec3f angles = r.vec3("rotate").value_or(Vec3f{0.0f});
        const Vec3f s = r.scalarOrVec3("scale", kAnyNumber, "a scale").value_or(Vec3f{1.0f});
        if (s.x == 0 || s.y == 0 || s.z == 0)
            r.failKey("scale", "scale factors must be non-zero (a zero scale flattens the object)");
        if (hasMatrix) return m;
        // R = Rz·Ry·Rx: about world x first, then y, then z.
        const Mat4f rotation =
            rotate(angles.z, {0, 0, 1}) * rotate(angles.y, {0, 1, 0}) * rotate(angles.x, {1, 0, 0});
        return translate(t) * rotation * scale(s);
    }

    void parseObject(Reader& r, size_t index) {
        Scene& scene = out_.scene;
        const bool hasShape = r.present("shape"), hasMesh = r.present("mesh");
        if (hasShape && hasMesh) r.failKey("mesh", "give either `shape` or `mesh`, not both");
        if (!hasShape && !hasMesh)
            r.failHere(
                "an object needs a `shape` (plane, box, sphere, cylinder, cone, torus) or "
                "a `mesh` file");
        const std::string name = r.string("name", fmt::format("object{}", index));
        const auto materialName = r.string("material");
        const Mat4f worldFromObject = parseTransform(r);

        if (hasMesh) {
            r.allow({"shape"});
            const std::string relative = *r.string("mesh");
            const std::string path = loader::resolveBeside(file_, relative);
            r.finish("for a mesh object");
            const std::string ext = loader::lowerExtension(path);
            if (ext != ".obj" && ext != ".gltf" && ext != ".glb")
                r.failKey("mesh", fmt::format("unsupported mesh file extension '{}' in '{}', "
                                              "expected {}",
                                              ext, relative, loader::kMeshExtensions));
            if (const std::string problem = loader::fileProblem(path); !problem.empty())
                r.failKey("mesh", fmt::format("mesh file '{}' (resolved to '{}'): {}", relative,
                                              path, problem));
            const int override = materialName ? materialIndex(r, "material", *materialName) : -1;
            std::vector<int> added;
            // An OBJ file brings only meshes and materials: objects that name the same file
            // again share them (one read, one copy in memory). A glTF file is read each time,
            // since each instance brings its own lights and cameras.
            if (auto it = objParts_.find(path); it != objParts_.end()) {
                for (const Object& part : it->second)
                    added.push_back(
                        scene.addObject(part.mesh, part.material, worldFromObject, part.name));
            } else {
                try {
                    added = loader::loadMeshFileInto(scene, path, worldFromObject, &out_.warnings);
                } catch (const Error& e) {
                    r.failKey("mesh", e.what());
                }
                if (ext == ".obj")
                    for (int o : added) objParts_[path].push_back(scene.objects[size_t(o)]);
            }
            for (int o : added) {
                Object& object = scene.objects[size_t(o)];
                object.name = name + "/" + object.name;
                if (override >= 0) object.material = override;
            }
            return;
        }

        r.allow({"mesh"});
        const Shape shape = *r.choice<Shape>("shape", "shape", kShapeNames);
        Mesh mesh;
        const char* shapeName = "";
        // A sphere's or torus's `segments` around and `second` count along it (the last keys of
        // their tables), checked together against the mesh-size limit.
        auto grid = [&](const char* second, int secondDefault, int secondMin, auto meshSize) {
            const int segments = r.integer("segments", 32, 3, kMaxSegments);
            const int other = r.integer(second, secondDefault, secondMin, kMaxSegments);
            r.finish(fmt::format("for a {} object", shapeName));
            checkPrimitive(r, meshSize(segments, other),
                           fmt::format("{} × {} = {}×{}", r.field("segments"), r.field(second),
                                       segments, other));
            return std::pair{segments, other};
        };
        switch (shape) {
            case Shape::Plane: {
                shapeName = "plane";
                const float size = r.number("size", 1.0f, kPositive);
                const int divisions = r.integer("divisions", 1, 1, kMaxDivisions);
                r.finish("for a plane object");
                checkPrimitive(r, planeSize(divisions),
                               fmt::format("{} = {}", r.field("divisions"), divisions));
                mesh = makePlane(size, divisions);
                break;
            }
            case Shape::Box: {
                shapeName = "box";
                const Vec3f extents =
                    r.scalarOrVec3("extents", kPositive, "box extents").value_or(Vec3f{1.0f});
                r.finish("for a box object");
                mesh = makeBox(extents);
                break;
            }
            case Shape::Sphere: {
                shapeName = "sphere";
                const float radius = r.number("radius", 0.5f, kPositive);
                const auto [segments, rings] = grid("rings", 16, 2, sphereSize);
                mesh = makeSphere(radius, segments, rings);
                break;
            }
            case Shape::Cylinder:
            case Shape::Cone: {
                const bool cylinder = shape == Shape::Cylinder;
                shapeName = cylinder ? "cylinder" : "cone";
                const float radius = r.number("radius", 0.5f, kPositive);
                const float height = r.number("height", 1.0f, kPositive);
                const int segments = r.integer("segments", 32, 3, kMaxSegments);
                r.finish(cylinder ? "for a cylinder object" : "for a cone object");
                checkPrimitive(r, cylinder ? cylinderSize(segments) : coneSize(segments),
                               fmt::format("{} = {}", r.field("segments"), segments));
                mesh = cylinder ? makeCylinder(radius, height, segments)
                                : makeCone(radius, height, segments);
                break;
            }
            case Shape::Torus: {
                shapeName = "torus";
                const float major = r.number("major", 0.5f, kPositive);
                const float minor = r.number("minor", 0.2f, kPositive);
                const auto [segments, sides] = grid("sides", 16, 3, torusSize);
                mesh = makeTorus(major, minor, segments, sides);
                break;
            }
        }
        const int material =
            materialName ? materialIndex(r, "material", *materialName) : defaultMaterial();
        if (mesh.name.empty()) mesh.name = shapeName;
        scene.addObject(scene.addMesh(std::move(mesh)), material, worldFromObject, name);
    }

    // A procedural mesh's size against the memory budget, before generating it: the meshes
    // already in the scene and this one together (core/memory_budget.h).
    void checkPrimitive(const Reader& r, const MeshSize& size, const std::string& field) const {
        size_t bytes = size.bytes();
        for (const Mesh& m : out_.scene.meshes)
            bytes = memory::add(bytes, MeshSize{m.vertexCount(), m.triangleCount()}.bytes());
        memory::check(bytes, fmt::format("{}: {}", r.where(), field),
                      fmt::format("its {} vertices and {} triangles and the meshes before it",
                                  size.vertices, size.triangles));
    }

    void parseAttenuation(Reader& r, Light& light) {
        Attenuation& a = light.attenuation;
        a.model = r.named<Attenuation::Model>("attenuation").value_or(a.model);
        const bool polynomial = a.model == Attenuation::Model::Polynomial;
        for (std::string_view k : {"constant", "linear", "quadratic"})
            if (!polynomial && r.present(k))
                r.failKey(k, fmt::format("{} is a coefficient of attenuation = \"polynomial\"", k));
        a.constant = r.number("constant", a.constant, kNonNegative);
        a.linear = r.number("linear", a.linear, kNonNegative);
        a.quadratic = r.number("quadratic", a.quadratic, kNonNegative);
        if (polynomial && a.constant == 0 && a.linear == 0 && a.quadratic == 0)
            r.failHere(
                "polynomial attenuation needs a positive constant, linear or quadratic "
                "coefficient");
        a.range = r.number("range", a.range, kPositive);
    }

    Light parseLight(Reader& r, size_t index) {
        Light light;
        light.name = r.string("name", fmt::format("light{}", index));
        const auto type = r.named<LightType>("type");
        if (!type) r.failHere("a light needs a `type`, one of: " + enumList<LightType>());
        if (r.present("color"))
            for (std::string_view k : {"diffuse", "specular"})
                if (r.present(k))
                    r.failKey(k, fmt::format("`color` already sets diffuse and specular; give "
                                             "either color or diffuse/specular, not both"));
        if (auto c = r.color("color")) light.setColor(*c);
        light.ambient = r.color("ambient").value_or(light.ambient);
        light.diffuse = r.color("diffuse").value_or(light.diffuse);
        light.specular = r.color("specular").value_or(light.specular);
        light.intensity = r.number("intensity", light.intensity, kNonNegative);
        light.castsShadows = r.boolean("cast_shadows").value_or(light.castsShadows);

        switch (*type) {
            case LightType::Directional: {
                DirectionalLight d;
                d.direction = r.unitDirection("direction").value_or(d.direction);
                r.finish("for a directional light");
                light.shape = d;
                break;
            }
            case LightType::Point: {
                PointLight p;
                p.position = r.vec3("position").value_or(p.position);
                parseAttenuation(r, light);
                r.finish("for a point light");
                light.shape = p;
                break;
            }
            case LightType::Spot: {
                light.shape = parseSpot(r);
                parseAttenuation(r, light);
                r.finish("for a spot light");
                break;
            }
            case LightType::Area: {
                light.shape = parseArea(r);
                parseAttenuation(r, light);
                r.finish(std::get<AreaLight>(light.shape).shape == AreaLight::Shape::Disk
                             ? "for a disk area light"
                             : "for a rectangle area light");
                break;
            }
        }
        return light;
    }

    SpotLight parseSpot(Reader& r) {
        SpotLight s;
        s.position = r.vec3("position").value_or(s.position);
        s.direction = r.unitDirection("direction").value_or(s.direction);
        const bool openglKeys = r.present("cutoff") || r.present("exponent");
        const bool smoothKeys = r.present("inner") || r.present("outer");
        auto cone = r.named<SpotLight::Cone>("cone");
        if (!cone) {
            if (openglKeys && smoothKeys)
                r.failHere(
                    "cutoff/exponent (cone = \"opengl\") and inner/outer (cone = "
                    "\"smooth\") are exclusive");
            cone = openglKeys ? SpotLight::Cone::OpenGL
                              : (smoothKeys ? SpotLight::Cone::Smooth : s.cone);
        }
        s.cone = *cone;
        const bool opengl = s.cone == SpotLight::Cone::OpenGL;
        for (std::string_view k : {"cutoff", "exponent"})
            if (!opengl && r.present(k))
                r.failKey(k, fmt::format("{} belongs to cone = \"opengl\", this spot light has "
                                         "cone = \"smooth\" (inner, outer)",
                                         k));
        for (std::string_view k : {"inner", "outer"})
            if (opengl && r.present(k))
                r.failKey(k, fmt::format("{} belongs to cone = \"smooth\", this spot light has "
                                         "cone = \"opengl\" (cutoff, exponent)",
                                         k));
        s.cutoffDeg = r.number("cutoff", s.cutoffDeg, Range{0, 90, true, false});
        s.exponent = r.number("exponent", s.exponent, kNonNegative);
        s.innerDeg = r.number("inner", s.innerDeg, Range{0, 90, false, true});
        s.outerDeg = r.number("outer", s.outerDeg, Range{0, 90, true, false});
        if (!opengl && !(s.innerDeg < s.outerDeg))
            r.failKey(r.present("outer") ? "outer" : "inner",
                      fmt::format("expected inner < outer, got inner {} and outer {} degrees",
                                  s.innerDeg, s.outerDeg));
        return s;
    }

    AreaLight parseArea(Reader& r) {
        AreaLight a;
        a.shape = r.named<AreaLight::Shape>("shape").value_or(a.shape);
        const bool disk = a.shape == AreaLight::Shape::Disk;
        a.position = r.vec3("position").value_or(a.position);
        a.normal = r.unitDirection("normal").value_or(a.normal);
        a.samples = r.integer("samples", a.samples, 1, 4096);
        a.twoSided = r.boolean("two_sided").value_or(a.twoSided);
        if (disk) {
            a.radius = r.number("radius", a.radius, kPositive);
        } else {
            const bool givenAxis = r.present("u_axis");
            Vec3f u = r.unitDirection("u_axis").value_or(a.uAxis);
            u = u - a.normal * dot(u, a.normal);
            if (length(u) < 1e-4f) {
                if (givenAxis) r.failKey("u_axis", "u_axis must not be parallel to normal");
                // The default axis is parallel to the given normal: take any perpendicular.
                u = std::abs(a.normal.x) < 0.9f ? cross(a.normal, {1, 0, 0})
                                                : cross(a.normal, {0, 1, 0});
            }
            a.uAxis = loader::unitVector(u);
            a.halfWidth = 0.5f * r.number("width", 2.0f * a.halfWidth, kPositive);
            a.halfHeight = 0.5f * r.number("height", 2.0f * a.halfHeight, kPositive);
        }
        return a;
    }

    void parseGenerator(Reader& r) {
        LightGeneratorSpec s;
        s.count = r.integer("count", s.count, 0, 1 << 20);
        s.seed = uint64_t(
            r.integer("seed", 0, std::numeric_limits<int64_t>::max()).value_or(int64_t(s.seed)));
        s.bounds.lo = r.vec3("min").value_or(s.bounds.lo);
        s.bounds.hi = r.vec3("max").value_or(s.bounds.hi);
        if (const toml::node* node = r.get("range")) {
            auto v = r.numbers(*node, r.field("range"), 2, kPositive,
                               "an array of 2 positive numbers [min, max]");
            s.rangeMin = v[0];
            s.rangeMax = v[1];
            if (!(s.rangeMin <= s.rangeMax))
                r.failKey("range", fmt::format("expected min <= max, got [{}, {}]", v[0], v[1]));
        }
        s.colorMin = r.color("color_min").value_or(s.colorMin);
        s.colorMax = r.color("color_max").value_or(s.colorMax);
        s.intensity = r.number("intensity", s.intensity, kNonNegative);
        s.attenuation = r.named<Attenuation::Model>("attenuation").value_or(s.attenuation);
        r.finish("for a light generator");
        for (int axis = 0; axis < 3; ++axis)
            if (!(s.bounds.lo[axis] <= s.bounds.hi[axis]))
                r.failKey("max", fmt::format("expected min <= max on every axis, got min [{}, {}, "
                                             "{}] and max [{}, {}, {}]",
                                             s.bounds.lo.x, s.bounds.lo.y, s.bounds.lo.z,
                                             s.bounds.hi.x, s.bounds.hi.y, s.bounds.hi.z));
        try {
            for (Light& l : generateLights(s)) out_.scene.lights.push_back(std::move(l));
        } catch (const Error& e) {
            r.failHere(e.what());
        }
    }

    void parseActiveCamera(Reader& top) {
        Scene& scene = out_.scene;
        const toml::node* node = top.get("active_camera");
        if (!node) return;
        if (const auto* i = node->as_integer()) {
            if (i->get() < 0 || size_t(i->get()) >= scene.cameras.size())
                top.failAt(*node, "active_camera",
                           fmt::format("camera index {} out of range, expected 0..{}", i->get(),
                                       scene.cameras.size() - 1));
            scene.activeCamera = int(i->get());
            return;
        }
        const auto* s = node->as_string();
        if (!s)
            top.failAt(*node, "active_camera",
                       fmt::format("expected a camera name or index, got {}",
                                   loader::TomlFormat::describe(*node)));
        std::vector<std::string> names;
        for (size_t c = 0; c < scene.cameras.size(); ++c) {
            if (scene.cameras[c].name == s->get()) {
                scene.activeCamera = int(c);
                return;
            }
            names.push_back("'" + scene.cameras[c].name + "'");
        }
        top.failAt(*node, "active_camera",
                   fmt::format("unknown camera '{}', expected one of: {}", s->get(),
                               loader::joinNames(names)));
    }

    struct MaterialEntry {
        int index = 0;
        std::string where;
    };

    const std::string& file_;
    LoadedScene& out_;
    std::map<std::string, MaterialEntry> materials_;
    std::map<std::string, std::vector<Object>> objParts_;  // by resolved path, as first loaded
    int defaultMaterial_ = -1;
};

}  // namespace

LoadedScene parseTomlScene(const std::string& text, const std::string& path) {
    toml::table root;
    try {
        root = toml::parse(text, path);
    } catch (const toml::parse_error& e) {
        fail("{}:{}:{}: TOML syntax error: {}", path, e.source().begin.line,
             e.source().begin.column, e.description());
    }
    LoadedScene loaded;
    try {
        SceneParser(path, loaded).parse(root);
    } catch (Error& e) {
        // The warnings collected so far (a mesh file's skipped primitives, ...) may say why.
        e.warnings.insert(e.warnings.begin(), loaded.warnings.begin(), loaded.warnings.end());
        throw;
    }
    return loaded;
}

LoadedScene loadTomlScene(const std::string& path) {
    // Scene files are written by hand; 64 MiB is far beyond any real one.
    return parseTomlScene(loader::readWholeFile(path, size_t(64) << 20), path);
}

}  // namespace lucerna
