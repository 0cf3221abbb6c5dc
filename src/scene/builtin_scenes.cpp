// Built-in scenes (builtin_scenes.h), so a fresh machine renders without any asset and the
// benchmarks have fixed, documented workloads. Conventions: right-handed, y up, units are
// metres; every camera's near and far planes are sized to its scene and frame it at 16:9
// (1280×720), but the Cornell box's (the published square camera, 512×512); materials use
// the Phong parameters with ambient = diffuse; only open geometry that is seen from both
// sides (the banners) is double-sided. Fog is off except in the demo. Textures are
// procedural (generated here in linear RGB), so no asset is needed.
//
//   demo          13,228 triangles: floor (checker texture, UV), sphere, box (tile texture,
//                 box mapping), torus (emissive), cone, cylinder, a chrome mirror sphere; a
//                 directional light, a point light, a smooth spot light, a rectangular area
//                 light, a faint exponential-squared fog
//   atrium        205,704 triangles: a 60 × 24 × 16 m Sponza-like hall, two storeys of columns
//                 and arcades, a gallery, balustrades, banners, spheres; 8 point lights. The
//                 many-light benchmark (DESIGN §7) adds lights inside atriumLightBounds()
//   triangles-1m  1,000,000 triangles in one mesh: 16 wavy sheets that each fill the view,
//                 so each pixel is covered 16 times by triangles of about 15 pixels
//   cornell       the Cornell box from its published data (room, two blocks, camera), its
//                 light as a rectangular area light; diffuse only, 34 triangles
//   glass         reflection and refraction: a mirror sphere, a glass sphere over a caustic,
//                 a glass slab on a checker floor under a rectangular area light
//   cube          a unit box, a camera, one directional light (tests)
//   spheres       three spheres on a plane, two lights (tests)
#include "scene/builtin_scenes.h"

#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "core/error.h"
#include "core/rng.h"
#include "scene/primitives.h"
#include "scene/scene_builder.h"

namespace lucerna {

namespace {

Camera makeCamera(Vec3f eye, Vec3f target, float fovYDeg, float zNear, float zFar) {
    Camera c;
    c.name = "main";
    c.eye = eye;
    c.target = target;
    c.up = {0, 1, 0};
    c.fovYDeg = fovYDeg;
    c.zNear = zNear;
    c.zFar = zFar;
    return c;
}

Light makeDirectionalLight(std::string name, Vec3f direction, Color3f color, float intensity) {
    Light l;
    l.name = std::move(name);
    l.shape = DirectionalLight{normalize(direction)};
    l.setColor(color);
    l.intensity = intensity;
    return l;
}

// An inverse-square point light, windowed to exactly zero at `range`.
Light makePointLight(std::string name, Vec3f position, Color3f color, float intensity,
                     float range) {
    Light l;
    l.name = std::move(name);
    l.shape = PointLight{position};
    l.setColor(color);
    l.intensity = intensity;
    l.attenuation.model = Attenuation::Model::InverseSquare;
    l.attenuation.range = range;
    return l;
}

// An inverse-square spot light with glTF's smooth cone (full inside innerDeg, none beyond
// outerDeg), windowed to exactly zero at `range` when it is finite.
Light makeSmoothSpotLight(std::string name, Vec3f position, Vec3f direction, float innerDeg,
                          float outerDeg, Color3f color, float intensity,
                          float range = std::numeric_limits<float>::infinity()) {
    Light l;
    l.name = std::move(name);
    l.shape = SpotLight{.position = position,
                        .direction = normalize(direction),
                        .cone = SpotLight::Cone::Smooth,
                        .innerDeg = innerDeg,
                        .outerDeg = outerDeg};
    l.setColor(color);
    l.intensity = intensity;
    l.attenuation.model = Attenuation::Model::InverseSquare;
    l.attenuation.range = range;
    return l;
}

// ---------------------------------------------------------------------------------------------
// A size × size texture of `cells` × `cells` squares alternating between colours a and b.
Texture makeCheckerTexture(std::string name, int size, int cells, Color3f a, Color3f b) {
    Texture t;
    t.path = "builtin:" + name;
    t.srgb = false;
    Image image(size, size);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const bool odd = ((x * cells / size) + (y * cells / size)) % 2 != 0;
            const Color3f c = odd ? b : a;
            image.at(x, y) = {c.x, c.y, c.z, 1.0f};
        }
    t.image = std::move(image);
    return t;
}

// Square tiles of colour `tile` separated by `grout` lines `line` texels wide (cells × cells).
Texture makeTileTexture(std::string name, int size, int cells, int line, Color3f tile,
                        Color3f grout) {
    Texture t;
    t.path = "builtin:" + name;
    t.srgb = false;
    Image image(size, size);
    const int cell = size / cells;
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const bool onGrout = x % cell < line || y % cell < line;
            // A little variation per tile, so the map reads as a texture and not a grid.
            const float shade = 0.85f + 0.15f * float(((x / cell) * 7 + (y / cell) * 3) % 5) / 4.0f;
            const Color3f c = onGrout ? grout : tile * shade;
            image.at(x, y) = {c.x, c.y, c.z, 1.0f};
        }
    t.image = std::move(image);
    return t;
}

// demo: the lecture at a glance, 1280×720. A low sun (21° above the horizon) rakes the scene
// and throws long shadows to the left; a spot light's cone lights a pool of floor with the box's
// shadow in it; a rectangular area light high behind the objects gives them soft shadows
// towards the camera, a penumbra widening away from the contact; a warm point light fills the
// front.
// The floor is textured, the box tiled (box-mapped), the sphere, the torus (which glows) and
// the cylinder shiny; a chrome sphere in the front right is a mirror for the ray-traced methods
// (in the raster image a dark sphere with a sharp highlight). Exponential-squared haze of the
// background's colour swallows the floor's far edge. Its render defaults (builtinSceneSettings)
// turn shadow maps on.
Scene makeDemo() {
    Scene s;
    s.name = "demo";
    s.ambient = Color3f{0.06f};
    s.background = {0.30f, 0.34f, 0.42f};
    s.fog.mode = Fog::Mode::Exponential2;
    s.fog.color = s.background;
    s.fog.density = 0.055f;  // haze 1 − f: 17 % at 8 m, 54 % at 16 m, 85 % at 25 m

    s.textures.push_back(
        makeCheckerTexture("checker", 512, 8, {0.55f, 0.55f, 0.52f}, {0.2f, 0.2f, 0.21f}));
    s.textures.push_back(
        makeTileTexture("tiles", 256, 4, 6, {0.9f, 0.9f, 0.95f}, {0.25f, 0.22f, 0.2f}));
    Material floor = makePhongMaterial("floor", Color3f{1.0f}, Color3f{0.05f}, 8.0f);
    floor.diffuseMap.texture = 0;
    floor.diffuseMap.scale = {7.5f, 7.5f};  // 60 × 60 squares of 0.5 m over the 30 m floor
    const int floorMat = s.addMaterial(floor);
    const int redMat = s.addMaterial(
        makePhongMaterial("red plastic", {0.75f, 0.08f, 0.06f}, Color3f{0.6f}, 96.0f));
    Material blue = makePhongMaterial("blue tiles", {0.12f, 0.25f, 0.7f}, Color3f{0.05f}, 4.0f);
    blue.diffuseMap.texture = 1;
    blue.mapping = TextureMapping::Box;  // the box mesh's UVs are ignored: each face by its axis
    const int blueMat = s.addMaterial(blue);
    const int goldMat = s.addMaterial(makePhongMaterial(
        "glowing gold", {0.55f, 0.4f, 0.12f}, {0.9f, 0.75f, 0.4f}, 48.0f, {0.25f, 0.14f, 0.03f}));
    const int greenMat =
        s.addMaterial(makePhongMaterial("green satin", {0.15f, 0.55f, 0.2f}, Color3f{0.3f}, 24.0f));
    const int ivoryMat =
        s.addMaterial(makePhongMaterial("ivory", {0.85f, 0.8f, 0.7f}, Color3f{0.8f}, 256.0f));
    // A mirror for the ray-traced methods: dark local terms and a tight highlight, which is all
    // the raster path shows of it (it ignores reflectivity).
    Material chrome = makePhongMaterial("chrome", Color3f{0.04f}, Color3f{0.9f}, 512.0f);
    chrome.reflectivity = 0.85f;
    const int chromeMat = s.addMaterial(chrome);

    s.addObject(s.addMesh(makePlane(30.0f, 40)), floorMat, Mat4f::identity(), "floor");
    s.addObject(s.addMesh(makeSphere(0.75f, 64, 32)), redMat, translate({0, 0.75f, 0}), "sphere");
    s.addObject(s.addMesh(makeBox({1, 1, 1})), blueMat,
                translate({-2.1f, 0.5f, 2.15f}) * rotate(30.0f, {0, 1, 0}), "box");
    // Standing up: the torus's axis turned from y to z, its lowest point on the floor.
    s.addObject(
        s.addMesh(makeTorus(0.6f, 0.2f, 64, 32)), goldMat,
        translate({2.75f, 0.8f, -1.25f}) * rotate(10.0f, {0, 1, 0}) * rotate(90.0f, {1, 0, 0}),
        "torus");
    s.addObject(s.addMesh(makeCone(0.5f, 1.2f, 64)), greenMat, translate({-2.6f, 0.6f, -0.15f}),
                "cone");
    s.addObject(s.addMesh(makeCylinder(0.4f, 1.6f, 64)), ivoryMat, translate({0.1f, 0.8f, -2.6f}),
                "cylinder");
    s.addObject(s.addMesh(makeSphere(0.45f, 64, 32)), chromeMat, translate({2.35f, 0.45f, 1.1f}),
                "mirror sphere");

    // The key light: travelling left, towards the camera, 21° above the horizon.
    s.lights.push_back(
        makeDirectionalLight("sun", {-0.8f, -0.36f, 0.45f}, {1.0f, 0.93f, 0.82f}, 1.3f));
    s.lights.push_back(makeSmoothSpotLight("spot", {-3.4f, 4.5f, 0.4f}, {1.6f, -4.5f, 2.6f}, 17.0f,
                                           22.0f, {0.75f, 0.85f, 1.0f}, 22.0f, 15.0f));
    Light panel;
    panel.name = "panel";
    panel.shape = AreaLight{.shape = AreaLight::Shape::Rectangle,
                            .position = {0.0f, 3.6f, -4.0f},
                            .normal = {0, -1, 0},
                            .uAxis = {1, 0, 0},
                            .halfWidth = 0.9f,
                            .halfHeight = 0.45f,
                            .samples = 16};
    panel.setColor({1.0f, 0.85f, 0.65f});
    panel.intensity = 40.0f;
    panel.attenuation.model = Attenuation::Model::InverseSquare;
    panel.attenuation.range = 12.0f;
    s.lights.push_back(panel);
    s.lights.push_back(makePointLight("warm", {2.6f, 1.4f, 1.8f}, {1.0f, 0.6f, 0.3f}, 1.2f, 6.0f));

    s.cameras.push_back(makeCamera({4.8f, 3.1f, 5.6f}, {-0.1f, 0.5f, -0.2f}, 45.0f, 0.1f, 40.0f));
    return s;
}

// ---------------------------------------------------------------------------------------------
// atrium: the many-light benchmark hall. Plan (metres): the hall spans x ∈ [−30, 30],
// z ∈ [−12, 12], y ∈ [0, 16], open to the sky. Along z = ±8, 14 columns 4 m apart
// (x = −26..26) carry an arcade on each storey: the ground storey's arches spring at 6.5 m
// and carry the gallery floor (8.5..9 m) over the aisles; the gallery's columns carry a second
// arcade (springing at 13.4 m) and the gallery roof (15.4..15.8 m). The floor and walls are
// finely gridded (0.25 m and 0.5 m) so that per-vertex lighting from small lights still works.
// Triangles: floor 46,080, walls 21,504, columns 65,856 (56 of 1,176), arcades 11,984,
// balustrades 11,256, slabs 48, banners 768, spheres 48,208 (22, seeded): 205,704.
constexpr float kHallHalfLength = 30.0f, kHallHalfWidth = 12.0f, kHallHeight = 16.0f;
constexpr float kColumnLine = 8.0f;  // |z| of the column rows
constexpr float kBaySpan = 4.0f;
constexpr int kBays = 13;  // 14 columns per row
constexpr float kGalleryFloor = 9.0f, kGalleryRoof = 15.4f;

struct ColumnSpec {
    float plinth, plinthHeight;  // square base: side, height
    float shaftRadius, shaftHeight;
    float capital, capitalHeight;  // square capital: side, height
};

// A column with its foot at y = 0: plinth, a torus moulding on it, the shaft, a torus necking
// under the capital, the capital. The parts overlap (solid union), each closed.
Mesh makeColumn(const ColumnSpec& c) {
    Mesh m;
    m.name = "column";
    const float shaftTop = c.plinthHeight + c.shaftHeight;
    appendMesh(m, makeBox({c.plinth, c.plinthHeight, c.plinth}),
               translate({0, 0.5f * c.plinthHeight, 0}));
    const float torusMinor = 0.2f * c.shaftRadius;
    appendMesh(m, makeTorus(c.shaftRadius + 0.5f * torusMinor, torusMinor, 32, 8),
               translate({0, c.plinthHeight + torusMinor, 0}));
    appendMesh(m, makeCylinder(c.shaftRadius, c.shaftHeight + 0.02f, 32),
               translate({0, c.plinthHeight + 0.5f * c.shaftHeight, 0}));
    appendMesh(m, makeTorus(c.shaftRadius + 0.3f * torusMinor, 0.8f * torusMinor, 32, 8),
               translate({0, shaftTop - 0.15f, 0}));
    appendMesh(m, makeBox({c.capital, c.capitalHeight, c.capital}),
               translate({0, shaftTop + 0.5f * c.capitalHeight, 0}));
    return m;
}

// The gallery railing along x at z = 0: a handrail over the whole row and 9 balusters in each
// bay between the column plinths; its foot at y = 0.
Mesh makeBalustrade() {
    Mesh m;
    m.name = "balustrade";
    const float railLength = float(kBays) * kBaySpan;
    appendMesh(m, makeBox({railLength, 0.12f, 0.16f}), translate({0, 1.0f, 0}));
    const Mesh baluster = makeCylinder(0.06f, 0.95f, 12);
    for (int b = 0; b < kBays; ++b) {
        const float centre = (float(b) - 0.5f * float(kBays - 1)) * kBaySpan;
        for (int i = -4; i <= 4; ++i)
            appendMesh(m, baluster, translate({centre + 0.33f * float(i), 0.475f, 0}));
    }
    return m;
}

Scene makeAtrium() {
    Scene s;
    s.name = "atrium";
    s.ambient = Color3f{0.06f};
    s.background = {0.35f, 0.45f, 0.6f};  // the sky over the open roof

    const int marble = s.addMaterial(
        makePhongMaterial("marble floor", {0.55f, 0.52f, 0.48f}, Color3f{0.35f}, 80.0f));
    const int plaster =
        s.addMaterial(makePhongMaterial("plaster", {0.78f, 0.72f, 0.62f}, Color3f{0.04f}, 8.0f));
    const int stone =
        s.addMaterial(makePhongMaterial("sandstone", {0.72f, 0.64f, 0.52f}, Color3f{0.12f}, 20.0f));
    const int bronze = s.addMaterial(
        makePhongMaterial("bronze", {0.42f, 0.28f, 0.14f}, {0.65f, 0.5f, 0.3f}, 60.0f));
    const int bannerRed = s.addMaterial(makePhongMaterial(
        "banner red", {0.6f, 0.06f, 0.05f}, Color3f{0.02f}, 4.0f, Color3f{0.0f}, true));
    const int bannerBlue = s.addMaterial(makePhongMaterial(
        "banner blue", {0.08f, 0.12f, 0.5f}, Color3f{0.02f}, 4.0f, Color3f{0.0f}, true));
    const int glazes[4] = {
        s.addMaterial(makePhongMaterial("red glaze", {0.7f, 0.12f, 0.1f}, Color3f{0.5f}, 120.0f)),
        s.addMaterial(makePhongMaterial("teal glaze", {0.1f, 0.5f, 0.5f}, Color3f{0.5f}, 120.0f)),
        s.addMaterial(makePhongMaterial("ochre", {0.7f, 0.5f, 0.15f}, Color3f{0.2f}, 30.0f)),
        s.addMaterial(
            makePhongMaterial("polished steel", {0.5f, 0.52f, 0.55f}, Color3f{0.9f}, 200.0f)),
    };

    // Floor and walls, facing into the hall.
    const float length = 2 * kHallHalfLength, width = 2 * kHallHalfWidth;
    s.addObject(s.addMesh(makeGrid(length, width, 240, 96)), marble, Mat4f::identity(), "floor");
    const int sideWall = s.addMesh(makeGrid(length, kHallHeight, 120, 32));
    const int endWall = s.addMesh(makeGrid(kHallHeight, width, 32, 48));
    const float midHeight = 0.5f * kHallHeight;
    s.addObject(sideWall, plaster,
                translate({0, midHeight, -kHallHalfWidth}) * rotate(90, {1, 0, 0}), "wall south");
    s.addObject(sideWall, plaster,
                translate({0, midHeight, kHallHalfWidth}) * rotate(-90, {1, 0, 0}), "wall north");
    s.addObject(endWall, plaster,
                translate({-kHallHalfLength, midHeight, 0}) * rotate(-90, {0, 0, 1}), "wall west");
    s.addObject(endWall, plaster,
                translate({kHallHalfLength, midHeight, 0}) * rotate(90, {0, 0, 1}), "wall east");

    // Columns: one merged mesh per storey, both rows.
    const ColumnSpec lower{1.1f, 0.4f, 0.36f, 5.5f, 1.1f, 0.6f};  // top at 6.5
    const ColumnSpec upper{0.9f, 0.3f, 0.28f, 3.7f, 0.9f, 0.4f};  // 9.0 + 4.4 = 13.4
    const float lowerSpring = lower.plinthHeight + lower.shaftHeight + lower.capitalHeight;
    const float upperSpring =
        kGalleryFloor + upper.plinthHeight + upper.shaftHeight + upper.capitalHeight;
    auto columnRows = [&](const ColumnSpec& spec, float footY, const char* name) {
        const Mesh column = makeColumn(spec);
        Mesh rows;
        rows.name = name;
        for (float z : {-kColumnLine, kColumnLine})
            for (int k = 0; k <= kBays; ++k)
                appendMesh(rows, column,
                           translate({(float(k) - 0.5f * kBays) * kBaySpan, footY, z}));
        s.addObject(s.addMesh(std::move(rows)), stone, Mat4f::identity(), name);
    };
    columnRows(lower, 0.0f, "columns ground");
    columnRows(upper, kGalleryFloor, "columns gallery");

    // Arcades: the same row of 13 arches on both storeys and both sides; the wall above each
    // arch reaches span/2 = 2 m above the springing.
    const int arcade = s.addMesh(makeArcade(kBays, kBaySpan, 1.6f, 1.0f, 32));
    for (float z : {-kColumnLine, kColumnLine}) {
        const char* side = z < 0 ? "south" : "north";
        s.addObject(arcade, stone, translate({0, lowerSpring, z}),
                    std::string("arcade ground ") + side);
        s.addObject(arcade, stone, translate({0, upperSpring, z}),
                    std::string("arcade gallery ") + side);
    }

    // Gallery floor and roof slabs over the aisles, from the arcade's nave face to the wall.
    const float slabInner = kColumnLine - 0.6f;
    const float slabDepth = kHallHalfWidth - slabInner;
    const float lowerArcadeTop = lowerSpring + 0.5f * kBaySpan;  // 8.5
    const int galleryFloor =
        s.addMesh(makeBox({length, kGalleryFloor - lowerArcadeTop, slabDepth}));
    const int galleryRoof = s.addMesh(makeBox({length, 0.4f, slabDepth}));
    for (float sign : {-1.0f, 1.0f}) {
        const float zc = sign * (slabInner + 0.5f * slabDepth);
        s.addObject(galleryFloor, stone,
                    translate({0, 0.5f * (lowerArcadeTop + kGalleryFloor), zc}),
                    sign < 0 ? "gallery floor south" : "gallery floor north");
        s.addObject(galleryRoof, stone, translate({0, kGalleryRoof + 0.2f, zc}),
                    sign < 0 ? "gallery roof south" : "gallery roof north");
    }
    // Balustrades on the gallery edge, between the upper columns.
    const int balustrade = s.addMesh(makeBalustrade());
    s.addObject(balustrade, bronze, translate({0, kGalleryFloor, -kColumnLine}),
                "balustrade south");
    s.addObject(balustrade, bronze, translate({0, kGalleryFloor, kColumnLine}), "balustrade north");

    // Banners hanging in every other gallery arch, in front of the arcade's nave face.
    const int banner = s.addMesh(makeGrid(2.2f, 4.8f, 4, 8));
    for (int b = 1; b < kBays; b += 2) {
        const float x = (float(b) - 0.5f * float(kBays - 1)) * kBaySpan;
        const int mat = (b / 2) % 2 == 0 ? bannerRed : bannerBlue;
        s.addObject(banner, mat, translate({x, 12.8f, -7.3f}) * rotate(90, {1, 0, 0}),
                    "banner south " + std::to_string(b));
        s.addObject(banner, mat, translate({x, 12.8f, 7.3f}) * rotate(-90, {1, 0, 0}),
                    "banner north " + std::to_string(b));
    }

    // Spheres resting on the nave floor: seeded, non-overlapping, clear of the camera's
    // foreground; one mesh per size, finer for the larger ones.
    struct SphereSize {
        float radius;
        int segments;
    };
    constexpr SphereSize kSizes[4] = {{0.35f, 32}, {0.6f, 40}, {0.9f, 48}, {1.3f, 64}};
    int sizeMesh[4];
    for (int i = 0; i < 4; ++i)
        sizeMesh[i] =
            s.addMesh(makeSphere(kSizes[i].radius, kSizes[i].segments, kSizes[i].segments / 2));
    constexpr int kSpheres = 22;
    Rng rng(2024);
    std::vector<Vec3f> placed;  // x, z, radius
    for (int attempt = 0; attempt < 10000 && int(placed.size()) < kSpheres; ++attempt) {
        const int size = int(rng.next() % 4);
        const float r = kSizes[size].radius;
        const float x = rng.uniform(-27.0f + r, 27.0f - r);
        const float z = rng.uniform(-6.5f + r, 6.5f - r);
        if (x - r < -19.0f) continue;
        bool clear = true;
        for (const Vec3f& p : placed) {
            const float dx = p.x - x, dz = p.y - z, gap = p.z + r + 0.4f;
            clear = clear && dx * dx + dz * dz > gap * gap;
        }
        if (!clear) continue;
        placed.push_back({x, z, r});
        s.addObject(sizeMesh[size], glazes[placed.size() % 4], translate({x, r, z}),
                    "sphere " + std::to_string(placed.size() - 1));
    }

    // Eight lamps down the nave, 7.5 m apart and 6 m up, each reaching 14 m.
    for (int k = 0; k < 8; ++k) {
        const float x = -26.25f + 7.5f * float(k);
        const Color3f warm = k % 2 == 0 ? Color3f{1.0f, 0.85f, 0.65f} : Color3f{1.0f, 0.75f, 0.5f};
        s.lights.push_back(
            makePointLight("lamp" + std::to_string(k), {x, 6.0f, 0.0f}, warm, 14.0f, 14.0f));
    }

    // From the west end, a little above eye height, looking down the nave.
    s.cameras.push_back(makeCamera({-27.5f, 3.0f, 0.0f}, {0.0f, 4.5f, 0.0f}, 60.0f, 0.1f, 80.0f));
    return s;
}

// ---------------------------------------------------------------------------------------------
// triangles-1m: 16 sheets of 250 × 125 quads (62,500 triangles each) facing the camera at
// depths 4, 4.5, .. 11.5 m. Each sheet is 1% larger than the view's cross-section at its depth
// (fov 60°, 16:9), so at 1280×720 it fills the view and a triangle covers about
// 1280·720 · 1.01² / 62,500 ≈ 15.0 pixels (scene_test measures 15.04 over the 97% of
// triangles wholly in view); every pixel is covered by all 16 sheets. A gentle
// wave (±0.1 m, under half the 0.5 m spacing, so sheets never touch) keeps the depths and
// normals varied. The sheets are emitted in the depth order rank = (9 + 5k) mod 16 (rank 0
// nearest), so 5 of the 16 layers pass a less-than depth test at a pixel: neither the best
// (front to back) nor the worst (back to front) case.
Scene makeTriangles1m() {
    constexpr int kSheets = 16, kColumns = 250, kRows = 125;
    constexpr float kFovY = 60.0f, kAspect = 16.0f / 9.0f, kMargin = 1.01f, kAmplitude = 0.1f;
    const float tanHalf = std::tan(radians(0.5f * kFovY));
    Mesh mesh;
    mesh.name = "sheets";
    const size_t vertices = size_t(kSheets) * (kColumns + 1) * (kRows + 1);
    mesh.positions.reserve(vertices);
    mesh.normals.reserve(vertices);
    mesh.uvs.reserve(vertices);
    mesh.indices.reserve(size_t(kSheets) * kColumns * kRows * 6);
    for (int k = 0; k < kSheets; ++k) {
        const int rank = (9 + 5 * k) % kSheets;
        const float depth = 4.0f + 0.5f * float(rank);
        const float halfH = depth * tanHalf * kMargin, halfW = halfH * kAspect;
        const float phase = 0.37f * float(rank);
        const auto base = uint32_t(mesh.positions.size());
        for (int r = 0; r <= kRows; ++r) {
            const float v = float(r) / float(kRows);
            for (int c = 0; c <= kColumns; ++c) {
                const float u = float(c) / float(kColumns);
                // z = −depth + A·sin(a)·sin(b), a = 2π(3u + phase), b = 2π(2v + phase).
                const float a = 2 * kPi * (3 * u + phase), b = 2 * kPi * (2 * v + phase);
                const float x = (2 * u - 1) * halfW, y = (2 * v - 1) * halfH;
                const float z = -depth + kAmplitude * std::sin(a) * std::sin(b);
                // Normal: (−∂z/∂x, −∂z/∂y, 1), facing the camera at the origin.
                const float dzdx =
                    kAmplitude * std::cos(a) * std::sin(b) * 2 * kPi * 3 / (2 * halfW);
                const float dzdy =
                    kAmplitude * std::sin(a) * std::cos(b) * 2 * kPi * 2 / (2 * halfH);
                addVertex(mesh, {x, y, z}, normalize(Vec3f{-dzdx, -dzdy, 1}), {u, v});
            }
        }
        auto at = [base](int r, int c) { return base + uint32_t(r * (kColumns + 1) + c); };
        for (int r = 0; r < kRows; ++r)
            for (int c = 0; c < kColumns; ++c)
                addQuad(mesh, at(r, c), at(r, c + 1), at(r + 1, c + 1), at(r + 1, c));
    }

    Scene s;
    s.name = "triangles-1m";
    s.ambient = Color3f{0.1f};
    const int mat =
        s.addMaterial(makePhongMaterial("grey", {0.6f, 0.6f, 0.62f}, Color3f{0.3f}, 32.0f));
    s.addObject(s.addMesh(std::move(mesh)), mat, Mat4f::identity(), "sheets");
    s.lights.push_back(makeDirectionalLight("key", {0.3f, -0.4f, -1.0f}, Color3f{1.0f}, 0.9f));
    s.cameras.push_back(makeCamera({0, 0, 0}, {0, 0, -1}, kFovY, 1.0f, 20.0f));
    return s;
}

// ---------------------------------------------------------------------------------------------
// cube: a unit box at the origin, seen from above-right-front; one directional light from the
// same side lights the three visible faces with n·l = 0.6/|l|, 1/|l|, 0.4/|l| (+x, +y, +z
// for l = (0.6, 1, 0.4)).
Scene makeCube() {
    Scene s;
    s.name = "cube";
    s.ambient = Color3f{0.1f};
    const int mat = s.addMaterial(makePhongMaterial("white", Color3f{0.8f}, Color3f{0.0f}, 1.0f));
    s.addObject(s.addMesh(makeBox({1, 1, 1})), mat, Mat4f::identity(), "cube");
    s.lights.push_back(makeDirectionalLight("sun", {-0.6f, -1.0f, -0.4f}, Color3f{1.0f}, 1.0f));
    s.cameras.push_back(makeCamera({1.6f, 1.2f, 2.8f}, {0, 0, 0}, 45.0f, 0.1f, 10.0f));
    return s;
}

// spheres: red, green and blue unit-diameter spheres resting on a 10 m plane.
Scene makeSpheres() {
    Scene s;
    s.name = "spheres";
    s.ambient = Color3f{0.1f};
    const int ground =
        s.addMaterial(makePhongMaterial("ground", Color3f{0.6f}, Color3f{0.0f}, 1.0f));
    const int sphere = s.addMesh(makeSphere(0.5f, 48, 24));
    const Color3f colors[3] = {{0.8f, 0.1f, 0.1f}, {0.1f, 0.7f, 0.15f}, {0.1f, 0.2f, 0.8f}};
    const float shininess[3] = {16.0f, 64.0f, 256.0f};
    s.addObject(s.addMesh(makePlane(10.0f, 10)), ground, Mat4f::identity(), "ground");
    for (int i = 0; i < 3; ++i) {
        const int mat = s.addMaterial(makePhongMaterial("sphere " + std::to_string(i), colors[i],
                                                        Color3f{0.5f}, shininess[i]));
        s.addObject(sphere, mat, translate({1.3f * float(i - 1), 0.5f, 0}),
                    "sphere " + std::to_string(i));
    }
    s.lights.push_back(makeDirectionalLight("sun", {-0.3f, -1.0f, -0.5f}, Color3f{0.8f}, 1.0f));
    s.lights.push_back(makePointLight("lamp", {1.5f, 2.0f, 2.0f}, {1.0f, 0.9f, 0.8f}, 3.0f, 8.0f));
    s.cameras.push_back(makeCamera({0, 1.8f, 4.5f}, {0, 0.4f, 0}, 45.0f, 0.1f, 30.0f));
    return s;
}

// lowpoly: the shading frequencies' lesson. The spheres of `spheres`, coarsely tessellated (12
// segments, 6 rings), and a floor of 2.5 m quads under a spot light whose cone falls between
// the floor's vertices: flat shading shows the facets, Gouraud a polygonal highlight on each
// sphere and no pool of light at all on the floor (its vertices lie outside the cone), Phong
// round highlights and the round pool.
Scene makeLowpoly() {
    Scene s;
    s.name = "lowpoly";
    s.ambient = Color3f{0.1f};
    const int ground =
        s.addMaterial(makePhongMaterial("ground", Color3f{0.6f}, Color3f{0.0f}, 1.0f));
    const int sphere = s.addMesh(makeSphere(0.5f, 12, 6));
    const Color3f colors[3] = {{0.8f, 0.1f, 0.1f}, {0.1f, 0.7f, 0.15f}, {0.1f, 0.2f, 0.8f}};
    const float shininess[3] = {16.0f, 64.0f, 256.0f};
    s.addObject(s.addMesh(makePlane(10.0f, 4)), ground, Mat4f::identity(), "ground");
    for (int i = 0; i < 3; ++i) {
        const int mat = s.addMaterial(makePhongMaterial("sphere " + std::to_string(i), colors[i],
                                                        Color3f{0.6f}, shininess[i]));
        s.addObject(sphere, mat, translate({1.3f * float(i - 1), 0.5f, 0}),
                    "sphere " + std::to_string(i));
    }
    s.lights.push_back(makeDirectionalLight("sun", {-0.3f, -1.0f, -0.5f}, Color3f{0.8f}, 0.8f));
    s.lights.push_back(makeSmoothSpotLight("spot", {0.0f, 3.5f, 2.6f}, {0.0f, -3.5f, -1.2f}, 12.0f,
                                           16.0f, {1.0f, 0.9f, 0.7f}, 10.0f));
    s.cameras.push_back(makeCamera({0, 1.8f, 4.5f}, {0, 0.4f, 0}, 45.0f, 0.1f, 30.0f));
    return s;
}

// ---------------------------------------------------------------------------------------------
// cornell: the Cornell box as the Cornell Program of Computer Graphics publishes it ("Cornell
// Box Data", www.graphics.cornell.edu/online/box/data.html), in millimetres there and in metres
// here (every published number / 1000). The room is 556 × 548.8 × 559.2 mm with the measured,
// slightly irregular corners (the floor's far right corner at x = 549.6, the red wall leaning
// from x = 552.8 at the floor to 556 at the ceiling); the open side faces the camera at z = 0.
// The published quads are kept vertex for vertex and split into two triangles each; the two
// blocks get a bottom face on the floor (the data has none), so that they are closed solids.
// Colours: the measured reflectance spectra reduced to linear RGB as in B. Bitterli's
// "Rendering Resources" (2016) cornell-box scene: white (0.725, 0.71, 0.68), red (0.63, 0.065,
// 0.05), green (0.14, 0.45, 0.091); no specular term. Seen from the camera, red is on the left
// (x ≈ 556) and green on the right (x = 0).
constexpr float kCornellMm = 0.001f;  // published millimetres to metres

Vec3f cornellPoint(float x, float y, float z) {
    return Vec3f{x, y, z} * kCornellMm;
}

// Appends the published quad a-b-c-d as the triangles (a, b, c), (a, c, d), each with its own
// flat normal (the measured walls are not quite planar), wound so that the quad faces
// `towards` (a point on its front side: the room's centre for the walls). The quad's
// orientation is decided once from its Newell normal, so both triangles agree.
void addCornellQuad(Mesh& m, Vec3f a, Vec3f b, Vec3f c, Vec3f d, Vec3f towards) {
    const Vec3f newell = cross(c - a, d - b);
    if (dot(newell, towards - a) < 0) std::swap(b, d);
    for (const auto& [p, q, r] : {std::array{a, b, c}, std::array{a, c, d}}) {
        const Vec3f n = normalize(cross(q - p, r - p));
        const uint32_t i = addVertex(m, p, n, {0, 0});
        addVertex(m, q, n, {1, 0});
        addVertex(m, r, n, {1, 1});
        addTriangle(m, i, i + 1, i + 2);
    }
}

// A published block: its top quad (four corners at height `h`) and the four sides down to the
// floor, plus the bottom, each facing away from the block's centre.
Mesh makeCornellBlock(std::string name, const std::array<Vec3f, 4>& top) {
    Mesh m;
    m.name = std::move(name);
    std::array<Vec3f, 4> bottom = top;
    for (Vec3f& p : bottom) p.y = 0;
    Vec3f centre{0, 0, 0};
    for (int i = 0; i < 4; ++i) centre = centre + (top[i] + bottom[i]) * 0.125f;
    auto away = [&](Vec3f a, Vec3f b, Vec3f c, Vec3f d) {
        const Vec3f mid = (a + b + c + d) * 0.25f;
        addCornellQuad(m, a, b, c, d, mid + (mid - centre));
    };
    away(top[0], top[1], top[2], top[3]);
    away(bottom[0], bottom[1], bottom[2], bottom[3]);
    for (int i = 0; i < 4; ++i) {
        const int j = (i + 1) % 4;
        away(bottom[i], top[i], top[j], bottom[j]);
    }
    return m;
}

// The light: a rectangular area light of the published opening's 130 × 105 mm (x 213..343,
// z 227..332), centred under it 1 mm below the ceiling, facing down, inverse-square, 64 samples
// for smooth penumbrae. Its colour is a warm (1, 0.78, 0.5) scaled to unit luminance (Rec. 709
// weights), so `intensity` alone sets how bright it is. At 0.25 the raster render's direct
// light puts the floor under the light at about 0.6 and the walls' brightest at about 0.7 (only
// the short block's top, 0.38 m from the light, clips), leaving headroom for the indirect light
// a path tracer adds.
constexpr float kCornellLightIntensity = 0.25f;

Scene makeCornell() {
    Scene s;
    s.name = "cornell";
    s.ambient = Color3f{0.02f};
    s.background = Color3f{0.0f};
    const int white =
        s.addMaterial(makePhongMaterial("white", {0.725f, 0.71f, 0.68f}, Color3f{0.0f}, 1.0f));
    const int red =
        s.addMaterial(makePhongMaterial("red", {0.63f, 0.065f, 0.05f}, Color3f{0.0f}, 1.0f));
    const int green =
        s.addMaterial(makePhongMaterial("green", {0.14f, 0.45f, 0.091f}, Color3f{0.0f}, 1.0f));

    const Vec3f inside = cornellPoint(278.0f, 274.4f, 279.6f);
    auto wall = [&](const char* name, int material, Vec3f a, Vec3f b, Vec3f c, Vec3f d) {
        Mesh m;
        m.name = "wall";  // open: seen from inside the room only
        addCornellQuad(m, a, b, c, d, inside);
        s.addObject(s.addMesh(std::move(m)), material, Mat4f::identity(), name);
    };
    const auto P = cornellPoint;
    wall("floor", white, P(552.8f, 0.0f, 0.0f), P(0.0f, 0.0f, 0.0f), P(0.0f, 0.0f, 559.2f),
         P(549.6f, 0.0f, 559.2f));
    wall("ceiling", white, P(556.0f, 548.8f, 0.0f), P(556.0f, 548.8f, 559.2f),
         P(0.0f, 548.8f, 559.2f), P(0.0f, 548.8f, 0.0f));
    wall("back wall", white, P(549.6f, 0.0f, 559.2f), P(0.0f, 0.0f, 559.2f),
         P(0.0f, 548.8f, 559.2f), P(556.0f, 548.8f, 559.2f));
    wall("green wall", green, P(0.0f, 0.0f, 559.2f), P(0.0f, 0.0f, 0.0f), P(0.0f, 548.8f, 0.0f),
         P(0.0f, 548.8f, 559.2f));
    wall("red wall", red, P(552.8f, 0.0f, 0.0f), P(549.6f, 0.0f, 559.2f), P(556.0f, 548.8f, 559.2f),
         P(556.0f, 548.8f, 0.0f));
    s.addObject(s.addMesh(makeCornellBlock("short block",
                                           {P(130.0f, 165.0f, 65.0f), P(82.0f, 165.0f, 225.0f),
                                            P(240.0f, 165.0f, 272.0f), P(290.0f, 165.0f, 114.0f)})),
                white, Mat4f::identity(), "short block");
    s.addObject(s.addMesh(makeCornellBlock("tall block",
                                           {P(423.0f, 330.0f, 247.0f), P(265.0f, 330.0f, 296.0f),
                                            P(314.0f, 330.0f, 456.0f), P(472.0f, 330.0f, 406.0f)})),
                white, Mat4f::identity(), "tall block");

    Light light;
    light.name = "ceiling light";
    light.shape = AreaLight{.shape = AreaLight::Shape::Rectangle,
                            .position = P(278.0f, 547.8f, 279.5f),
                            .normal = {0, -1, 0},
                            .uAxis = {1, 0, 0},
                            .halfWidth = 0.5f * 130.0f * kCornellMm,
                            .halfHeight = 0.5f * 105.0f * kCornellMm,
                            .samples = 64};
    const Color3f warm{1.0f, 0.78f, 0.5f};
    light.setColor(warm * (1.0f / (0.2126f * warm.x + 0.7152f * warm.y + 0.0722f * warm.z)));
    light.intensity = kCornellLightIntensity;
    light.attenuation.model = Attenuation::Model::InverseSquare;
    s.lights.push_back(light);

    // The published camera: at (278, 273, −800) mm looking along +z, a 35 mm lens on a
    // 25 × 25 mm film: vertical fov 2·atan(12.5 / 35) ≈ 39.31°, a square image.
    const float fovY = 2.0f * std::atan(12.5f / 35.0f) * 180.0f / std::numbers::pi_v<float>;
    s.cameras.push_back(
        makeCamera(P(278.0f, 273.0f, -800.0f), P(278.0f, 273.0f, 0.0f), fovY, 0.05f, 2.0f));
    return s;
}

// ---------------------------------------------------------------------------------------------
// glass: reflection and refraction for the ray-traced methods (16:9). On a checker floor of
// 0.25 m squares (so a refracted view visibly displaces its lines) before a tiled back wall
// and a plain terracotta side wall: a mirror sphere (reflectivity 0.9) on the left, a clear
// glass sphere (ior 1.5, opacity 0.05) resting on the floor straight under a rectangular area
// light, so that a path tracer focuses the light through it into a bright caustic in its
// shadow, and a glass slab (a 0.9 × 0.7 × 0.08 m box, ior 1.5) standing on the right, turned
// to the view, that shifts the checker lines behind it. A small orange cube behind the
// glass sphere shows up in it upside down; a weak point light near the camera fills the front.
// Nothing is emissive: the area light is the one emitter a path tracer can hit.
Scene makeGlass() {
    Scene s;
    s.name = "glass";
    s.ambient = Color3f{0.03f};
    s.background = Color3f{0.0f};

    s.textures.push_back(
        makeCheckerTexture("glass-checker", 256, 4, {0.8f, 0.8f, 0.78f}, {0.12f, 0.12f, 0.14f}));
    s.textures.push_back(
        makeTileTexture("glass-tiles", 256, 4, 8, {0.35f, 0.55f, 0.8f}, {0.85f, 0.83f, 0.8f}));
    Material floor = makePhongMaterial("checker floor", Color3f{1.0f}, Color3f{0.05f}, 16.0f);
    floor.diffuseMap.texture = 0;
    floor.diffuseMap.scale = {10.0f, 10.0f};  // 40 × 40 squares of 0.25 m over the 10 m floor
    const int floorMat = s.addMaterial(floor);
    Material tiles = makePhongMaterial("tiled wall", Color3f{1.0f}, Color3f{0.1f}, 32.0f);
    tiles.diffuseMap.texture = 1;
    tiles.diffuseMap.scale = {5.0f, 1.5f};  // tiles of 0.5 m over the 10 × 3 m wall
    const int tileMat = s.addMaterial(tiles);
    const int sideMat = s.addMaterial(
        makePhongMaterial("terracotta wall", {0.7f, 0.32f, 0.2f}, Color3f{0.02f}, 4.0f));
    const int orangeMat =
        s.addMaterial(makePhongMaterial("orange", {0.9f, 0.45f, 0.08f}, Color3f{0.2f}, 24.0f));
    Material mirror = makePhongMaterial("mirror", Color3f{0.03f}, Color3f{0.6f}, 400.0f);
    mirror.reflectivity = 0.9f;
    const int mirrorMat = s.addMaterial(mirror);
    Material glass = makePhongMaterial("glass", Color3f{0.0f}, Color3f{0.8f}, 300.0f);
    glass.opacity = 0.05f;
    glass.ior = 1.5f;
    glass.reflectivity = 0.05f;  // about Fresnel's 4 % at normal incidence
    const int glassMat = s.addMaterial(glass);
    Material slab = makePhongMaterial("glass slab", {0.02f, 0.04f, 0.03f}, Color3f{0.6f}, 200.0f);
    slab.opacity = 0.1f;
    slab.ior = 1.5f;
    slab.reflectivity = 0.05f;
    const int slabMat = s.addMaterial(slab);

    s.addObject(s.addMesh(makePlane(10.0f, 20)), floorMat, Mat4f::identity(), "floor");
    s.addObject(s.addMesh(makeGrid(10.0f, 3.0f, 20, 6)), tileMat,
                translate({0, 1.5f, -2.5f}) * rotate(90, {1, 0, 0}), "back wall");
    s.addObject(s.addMesh(makeGrid(3.0f, 8.0f, 6, 16)), sideMat,
                translate({-3.5f, 1.5f, 1.5f}) * rotate(-90, {0, 0, 1}), "side wall");
    const int sphere = s.addMesh(makeSphere(0.5f, 96, 48));
    s.addObject(sphere, mirrorMat, translate({-1.35f, 0.5f, -0.6f}), "mirror sphere");
    s.addObject(sphere, glassMat, translate({0.0f, 0.5f, 0.0f}), "glass sphere");
    s.addObject(s.addMesh(makeBox({0.9f, 0.7f, 0.08f})), slabMat,
                translate({1.45f, 0.35f, 0.35f}) * rotate(-35.0f, {0, 1, 0}), "glass slab");
    s.addObject(s.addMesh(makeBox({0.4f, 0.4f, 0.4f})), orangeMat,
                translate({0.15f, 0.2f, -1.3f}) * rotate(20.0f, {0, 1, 0}), "cube");

    Light panel;
    panel.name = "panel";
    panel.shape = AreaLight{.shape = AreaLight::Shape::Rectangle,
                            .position = {0.0f, 2.6f, 0.0f},
                            .normal = {0, -1, 0},
                            .uAxis = {1, 0, 0},
                            .halfWidth = 0.4f,
                            .halfHeight = 0.25f,
                            .samples = 64};
    panel.setColor({1.0f, 0.95f, 0.88f});
    panel.intensity = 5.0f;
    panel.attenuation.model = Attenuation::Model::InverseSquare;
    s.lights.push_back(panel);
    s.lights.push_back(
        makePointLight("fill", {2.5f, 2.5f, 4.5f}, {0.8f, 0.85f, 1.0f}, 2.0f, 15.0f));

    s.cameras.push_back(makeCamera({0.35f, 1.3f, 3.7f}, {0.0f, 0.5f, -0.4f}, 40.0f, 0.1f, 15.0f));
    return s;
}

// Cornell and glass: soft shadows from their area lights, ray traced (exact); the Cornell box
// at the published camera's square 512 × 512.
void cornellSettings(RenderSettings& r) {
    r.shadows = ShadowTechnique::RayTraced;
    r.width = 512;
    r.height = 512;
}

void glassSettings(RenderSettings& r) {
    r.shadows = ShadowTechnique::RayTraced;
}

// The demo's render defaults: its image has shadows. Shadow maps, because they are what a
// real-time renderer uses for every light type (a cube map for the point light, PCSS for the
// area light's penumbra) and the frame stays well under a second; `--shadows raytraced` is the
// exact answer to compare them with. 1024 texels a side: the point and area lights have six
// faces each, and at 2048 the 13 maps would take 300 MB and most of the frame's time.
void demoSettings(RenderSettings& r) {
    r.shadows = ShadowTechnique::Map;
    r.shadowOptions.mapSize = 1024;
}

struct BuiltinEntry {
    const char* name;
    Scene (*make)();
    void (*settings)(RenderSettings&) = nullptr;  // the defaults a [render] table would change
};

const BuiltinEntry kBuiltins[] = {
    {"demo", makeDemo, demoSettings},
    {"atrium", makeAtrium},
    {"triangles-1m", makeTriangles1m},
    {"cube", makeCube},
    {"spheres", makeSpheres},
    {"lowpoly", makeLowpoly},
    {"cornell", makeCornell, cornellSettings},
    {"glass", makeGlass, glassSettings},
};

const BuiltinEntry& builtinEntry(const std::string& name) {
    for (const BuiltinEntry& e : kBuiltins)
        if (name == e.name) return e;
    std::string valid;
    for (const BuiltinEntry& e : kBuiltins)
        valid += (valid.empty() ? "" : ", ") + std::string(e.name);
    fail("unknown built-in scene '{}', expected one of: {}", name, valid);
}

}  // namespace

std::vector<std::string> builtinSceneNames() {
    std::vector<std::string> names;
    for (const BuiltinEntry& e : kBuiltins) names.emplace_back(e.name);
    return names;
}

Scene makeBuiltinScene(const std::string& name) {
    Scene scene = builtinEntry(name).make();
    scene.validate();
    return scene;
}

RenderSettings builtinSceneSettings(const std::string& name) {
    RenderSettings settings;
    if (const auto set = builtinEntry(name).settings) set(settings);
    return settings;
}

Bounds3f atriumLightBounds() {
    return {{-kHallHalfLength + 0.5f, 0.25f, -kHallHalfWidth + 0.5f},
            {kHallHalfLength - 0.5f, kHallHeight - 0.5f, kHallHalfWidth - 0.5f}};
}

Bounds3f generatedLightBounds(const std::string& source, const Scene& scene) {
    if (source == "builtin:atrium") return atriumLightBounds();
    const Bounds3f b = scene.bounds();
    return b.empty() ? Bounds3f{{-5, -5, -5}, {5, 5, 5}} : b;
}

}  // namespace lucerna
