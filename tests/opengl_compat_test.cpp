// OpenGL compatibility (docs/techniques/opengl-preset.md): under
// `--preset opengl` a Gouraud or flat scene must match what OpenGL's fixed-function lighting and
// fog compute to within 1/255 per channel. The reference is real OpenGL: Mesa's off-screen
// renderer (OSMesa, a compatibility context on llvmpipe), which implements GL 2.1 §2.14.1
// lighting and §3.10 fog in its fixed-function path. Each scene is drawn twice, by Lucerna and
// by glLightfv / glMaterialfv / glFog with the same matrices (glLoadMatrixf), viewport and
// mesh, and the two images are compared pixel by pixel.
//
// Tolerances, stated precisely:
//   - float framebuffer (OSMesa GL_FLOAT, no quantisation on either side): every channel of
//     every compared pixel satisfies |Lucerna − GL| ≤ 1/255;
//   - 8-bit framebuffer (OSMesa GL_UNSIGNED_BYTE against encode8(Lucerna, linear)): every
//     channel differs by at most 2 levels: the 1/255 of the requirement plus up to half a
//     level of rounding on each side.
// Compared pixels: those whose 3×3 neighbourhood shows a single triangle in Lucerna's
// primitive-id view and is covered in GL (alpha 1 over a clear alpha of 0). Coverage on a
// triangle's edges may differ by a pixel (each rasterizer snaps vertices to its own sub-pixel
// grid), interiors may not. The mask must hold at least kMinInteriorFraction of the pixels the
// objects cover, so the test cannot pass on an empty comparison.
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/image.h"
#include "io/image_io.h"
#include "render/renderer.h"
#include "scene/primitives.h"
#include "shading/illumination.h"
#include "support/golden.h"

using namespace lucerna;

// LeakSanitizer (the asan preset runs with detect_leaks=1): libOSMesa keeps the framebuffer
// it creates in each OSMesaMakeCurrent, and state-tracker bookkeeping, past
// OSMesaDestroyContext until exit (a minimal create / make current / destroy program shows the
// same leaks). Allocations made inside libOSMesa are suppressed; everything else is checked.
extern "C" const char* __lsan_default_suppressions() {
    return "leak:libOSMesa.so\n";
}

namespace {

constexpr int kWidth = 480, kHeight = 360;
constexpr float kTolerance = 1.0f / 255.0f;  // float framebuffer, per channel
constexpr int kTolerance8 = 2;               // 8-bit framebuffer, levels per channel
constexpr double kMinInteriorFraction = 0.6;

// ---------------------------------------------------------------------------------------------
// The scenes: a subdivided floor and three UV spheres of different shininess (8, 40, 128 —
// GL's maximum), one emissive; a directional light, a point light with polynomial attenuation
// and an OpenGL spot (cutoff and exponent, polynomial attenuation), each with its own ambient
// colour; the scene's ambient light.
Material material(Color3f ambient, Color3f diffuse, Color3f specular, float shininess,
                  Color3f emission = Color3f(0.0f)) {
    Material m;
    m.ambient = ambient;
    m.diffuse = diffuse;
    m.specular = specular;
    m.shininess = shininess;
    m.emission = emission;
    return m;
}

// floorDivisions: 12 in most tests; 1 makes the floor two large triangles across a wide depth
// range, where interpolating colour affinely instead of perspective-correctly would show.
Scene makeTestScene(Fog::Mode fogMode, int floorDivisions = 12) {
    Scene scene;
    scene.name = "opengl-compat";
    scene.ambient = {0.12f, 0.12f, 0.15f};
    scene.background = {0.0f, 0.0f, 0.0f};

    const int floor = scene.addMesh(makePlane(10.0f, floorDivisions));
    const int sphere = scene.addMesh(makeSphere(0.8f, 32, 16));
    scene.addObject(floor,
                    scene.addMaterial(material({0.3f, 0.3f, 0.28f}, {0.6f, 0.6f, 0.55f},
                                               {0.5f, 0.5f, 0.5f}, 16.0f)),
                    Mat4f::identity(), "floor");
    scene.addObject(sphere,
                    scene.addMaterial(material({0.4f, 0.1f, 0.1f}, {0.8f, 0.15f, 0.1f},
                                               {0.6f, 0.6f, 0.6f}, 8.0f)),
                    translate({-1.8f, 0.8f, 0.0f}), "red");
    scene.addObject(sphere,
                    scene.addMaterial(material({0.1f, 0.3f, 0.3f}, {0.1f, 0.55f, 0.6f},
                                               {0.9f, 0.9f, 0.9f}, 40.0f, {0.05f, 0.0f, 0.1f})),
                    translate({0.0f, 0.8f, -0.6f}) * rotate(30.0f, {0, 1, 0}), "teal");
    scene.addObject(sphere,
                    scene.addMaterial(material({0.25f, 0.2f, 0.05f}, {0.7f, 0.55f, 0.15f},
                                               {1.0f, 0.9f, 0.6f}, 128.0f)),
                    translate({1.8f, 0.8f, 0.5f}) * scale({1.0f, 1.2f, 1.0f}), "gold");

    Light sun;
    sun.name = "sun";
    sun.shape = DirectionalLight{normalize(Vec3f{-0.3f, -1.0f, -0.4f})};
    sun.ambient = {0.05f, 0.05f, 0.05f};
    sun.diffuse = {0.5f, 0.5f, 0.45f};
    sun.specular = {0.6f, 0.6f, 0.6f};
    scene.lights.push_back(sun);

    Light lamp;
    lamp.name = "lamp";
    // With the coarse floor the lamp hangs over its near right corner, so the vertex colours
    // of the two large triangles range from saturated to dark.
    lamp.shape = PointLight{floorDivisions > 1 ? Vec3f{2.5f, 1.8f, 2.0f} : Vec3f{3.5f, 0.5f, 3.5f}};
    lamp.ambient = {0.04f, 0.02f, 0.0f};
    lamp.diffuse = {1.2f, 0.8f, 0.4f};  // saturates the lit colour near the lamp
    lamp.specular = {1.0f, 0.8f, 0.6f};
    lamp.attenuation.model = Attenuation::Model::Polynomial;
    lamp.attenuation.constant = 0.6f;
    lamp.attenuation.linear = 0.15f;
    lamp.attenuation.quadratic = 0.06f;
    scene.lights.push_back(lamp);

    Light spot;
    spot.name = "spot";
    SpotLight cone;
    cone.position = {-1.5f, 4.0f, 2.0f};
    cone.direction = normalize(Vec3f{-1.0f, 0.0f, 0.0f} - cone.position);
    cone.cone = SpotLight::Cone::OpenGL;
    cone.cutoffDeg = 30.0f;
    cone.exponent = 12.0f;
    spot.shape = cone;
    spot.ambient = {0.0f, 0.02f, 0.05f};
    spot.diffuse = {0.3f, 0.5f, 1.0f};
    spot.specular = {0.5f, 0.6f, 1.0f};
    spot.attenuation.model = Attenuation::Model::Polynomial;
    spot.attenuation.constant = 1.0f;
    spot.attenuation.linear = 0.05f;
    spot.attenuation.quadratic = 0.01f;
    scene.lights.push_back(spot);

    Camera camera;
    camera.eye = {0.0f, 3.2f, 7.5f};
    camera.target = {0.0f, 0.3f, 0.0f};
    camera.fovYDeg = 45.0f;
    camera.zNear = 0.5f;
    camera.zFar = 50.0f;
    scene.cameras.push_back(camera);

    scene.fog.mode = fogMode;
    scene.fog.color = {0.6f, 0.65f, 0.7f};
    // The floor spans eye-plane depths of about 2.5 to 13: linear fog saturates on its far part.
    scene.fog.start = 4.0f;
    scene.fog.end = 11.0f;
    scene.fog.density = fogMode == Fog::Mode::Exponential2 ? 0.09f : 0.12f;
    scene.validate();
    return scene;
}

// ---------------------------------------------------------------------------------------------
// The same scene through OpenGL 2.1 fixed function (OSMesa). Returns a top-down image like
// Lucerna's (glReadPixels' row 0 is the bottom). Supports what makeTestScene uses.
void loadMatrix(const Mat4f& m) {
    float columnMajor[16];
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) columnMajor[c * 4 + r] = m(r, c);
    glLoadMatrixf(columnMajor);
}

void setColor(GLenum face, GLenum name, Color3f c, GLenum light = 0) {
    const float v[4] = {c.x, c.y, c.z, 1.0f};
    if (light)
        glLightfv(light, name, v);
    else
        glMaterialfv(face, name, v);
}

struct GlImage {
    Image image;  // RGB from GL; alpha 1 where GL covered the pixel, 0 elsewhere
    bool ok = false;
    std::string error;
};

GlImage renderWithOpenGL(const Scene& scene, ShadingMode shading, bool floatBuffer) {
    GlImage out;
    OSMesaContext context = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
    if (!context) {
        out.error = "OSMesaCreateContextExt failed";
        return out;
    }
    std::vector<float> floats(floatBuffer ? size_t(kWidth) * kHeight * 4 : 0);
    std::vector<uint8_t> bytes(floatBuffer ? 0 : size_t(kWidth) * kHeight * 4);
    void* buffer = floatBuffer ? static_cast<void*>(floats.data()) : bytes.data();
    if (!OSMesaMakeCurrent(context, buffer, floatBuffer ? GL_FLOAT : GL_UNSIGNED_BYTE, kWidth,
                           kHeight)) {
        OSMesaDestroyContext(context);
        out.error = "OSMesaMakeCurrent failed";
        return out;
    }

    const Camera& camera = scene.cameras[size_t(scene.activeCamera)];
    glViewport(0, 0, kWidth, kHeight);
    glClearColor(scene.background.x, scene.background.y, scene.background.z, 0.0f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
    glFrontFace(GL_CCW);
    glShadeModel(shading == ShadingMode::Flat ? GL_FLAT : GL_SMOOTH);

    glMatrixMode(GL_PROJECTION);
    loadMatrix(camera.clipFromView(float(kWidth) / float(kHeight)));
    glMatrixMode(GL_MODELVIEW);
    loadMatrix(camera.viewFromWorld());

    // Lighting: GL transforms light positions and spot directions by the modelview matrix
    // current when they are given, so with the view matrix loaded world coordinates go in and
    // eye coordinates are stored.
    glEnable(GL_LIGHTING);
    glEnable(GL_NORMALIZE);
    glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, GL_TRUE);
    glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_FALSE);
    glLightModeli(GL_LIGHT_MODEL_COLOR_CONTROL, GL_SINGLE_COLOR);
    const float sceneAmbient[4] = {scene.ambient.x, scene.ambient.y, scene.ambient.z, 1.0f};
    glLightModelfv(GL_LIGHT_MODEL_AMBIENT, sceneAmbient);
    for (size_t k = 0; k < scene.lights.size() && k < 8; ++k) {
        const Light& light = scene.lights[k];
        const GLenum id = GLenum(GL_LIGHT0 + k);
        glEnable(id);
        setColor(0, GL_AMBIENT, light.ambient * light.intensity, id);
        setColor(0, GL_DIFFUSE, light.diffuse * light.intensity, id);
        setColor(0, GL_SPECULAR, light.specular * light.intensity, id);
        const Attenuation& a = light.attenuation;
        const bool poly = a.model == Attenuation::Model::Polynomial;
        const bool inverseSquare = a.model == Attenuation::Model::InverseSquare;
        glLightf(id, GL_CONSTANT_ATTENUATION, poly ? a.constant : inverseSquare ? 0.0f : 1.0f);
        glLightf(id, GL_LINEAR_ATTENUATION, poly ? a.linear : 0.0f);
        glLightf(id, GL_QUADRATIC_ATTENUATION, poly ? a.quadratic : inverseSquare ? 1.0f : 0.0f);
        glLightf(id, GL_SPOT_CUTOFF, 180.0f);
        if (const auto* d = std::get_if<DirectionalLight>(&light.shape)) {
            const Vec3f towards = -normalize(d->direction);
            const float position[4] = {towards.x, towards.y, towards.z, 0.0f};
            glLightfv(id, GL_POSITION, position);
        } else if (const auto* p = std::get_if<PointLight>(&light.shape)) {
            const float position[4] = {p->position.x, p->position.y, p->position.z, 1.0f};
            glLightfv(id, GL_POSITION, position);
        } else if (const auto* s = std::get_if<SpotLight>(&light.shape)) {
            const float position[4] = {s->position.x, s->position.y, s->position.z, 1.0f};
            const Vec3f dir = normalize(s->direction);
            const float direction[3] = {dir.x, dir.y, dir.z};
            glLightfv(id, GL_POSITION, position);
            glLightfv(id, GL_SPOT_DIRECTION, direction);
            glLightf(id, GL_SPOT_CUTOFF, s->cutoffDeg);
            glLightf(id, GL_SPOT_EXPONENT, s->exponent);
        }
    }

    // Fog: GL's default fog coordinate is the fragment's eye-plane depth |z_eye| (§3.10).
    if (scene.fog.mode != Fog::Mode::None) {
        glEnable(GL_FOG);
        const GLint mode = scene.fog.mode == Fog::Mode::Linear        ? GL_LINEAR
                           : scene.fog.mode == Fog::Mode::Exponential ? GL_EXP
                                                                      : GL_EXP2;
        glFogi(GL_FOG_MODE, mode);
        glFogf(GL_FOG_START, scene.fog.start);
        glFogf(GL_FOG_END, scene.fog.end);
        glFogf(GL_FOG_DENSITY, scene.fog.density);
        const float fogColor[4] = {scene.fog.color.x, scene.fog.color.y, scene.fog.color.z, 1};
        glFogfv(GL_FOG_COLOR, fogColor);
        glHint(GL_FOG_HINT, GL_NICEST);
    }

    GLint provoking = 0;
    glGetIntegerv(GL_PROVOKING_VERTEX, &provoking);
    if (provoking != GL_LAST_VERTEX_CONVENTION) out.error = "provoking vertex is not the last";

    // Geometry: the meshes' own indices, so triangle t's third index is its provoking vertex.
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_NORMAL_ARRAY);
    for (const Object& o : scene.objects) {
        const Mesh& mesh = scene.meshes[size_t(o.mesh)];
        const Material& m = scene.materials[size_t(o.material)];
        setColor(GL_FRONT_AND_BACK, GL_AMBIENT, m.ambient);
        setColor(GL_FRONT_AND_BACK, GL_DIFFUSE, m.diffuse);  // alpha 1: marks coverage
        setColor(GL_FRONT_AND_BACK, GL_SPECULAR, m.specular);
        setColor(GL_FRONT_AND_BACK, GL_EMISSION, m.emission);
        glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, m.shininess);
        glPushMatrix();
        float columnMajor[16];
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) columnMajor[c * 4 + r] = o.worldFromObject(r, c);
        glMultMatrixf(columnMajor);
        glVertexPointer(3, GL_FLOAT, sizeof(Vec3f), mesh.positions.data());
        glNormalPointer(GL_FLOAT, sizeof(Vec3f), mesh.normals.data());
        glDrawElements(GL_TRIANGLES, GLsizei(mesh.indices.size()), GL_UNSIGNED_INT,
                       mesh.indices.data());
        glPopMatrix();
    }
    glFinish();
    if (glGetError() != GL_NO_ERROR && out.error.empty()) out.error = "a GL call failed";

    out.image = Image(kWidth, kHeight);
    for (int y = 0; y < kHeight; ++y)
        for (int x = 0; x < kWidth; ++x) {
            const size_t i = (size_t(kHeight - 1 - y) * kWidth + size_t(x)) * 4;
            Vec4f& p = out.image.at(x, y);
            for (int c = 0; c < 4; ++c)
                p[c] = floatBuffer ? floats[i + size_t(c)] : float(bytes[i + size_t(c)]) / 255.0f;
        }
    OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
    OSMesaDestroyContext(context);
    out.ok = out.error.empty();
    return out;
}

// ---------------------------------------------------------------------------------------------
struct Comparison {
    float maxDifference = 0;  // float framebuffer, per channel
    int maxDifference8 = 0;   // 8-bit framebuffer, levels
    size_t compared = 0, covered = 0;
    int worstX = -1, worstY = -1;
    Vec4f worstLucerna, worstGl;

    double fraction() const { return covered ? double(compared) / double(covered) : 0.0; }
    bool withinTolerance() const {
        return maxDifference <= kTolerance && maxDifference8 <= kTolerance8;
    }
};

// Pixels whose 3×3 neighbourhood is one triangle in Lucerna's primitive-id view and covered
// in GL; `covered` counts Lucerna's covered pixels.
std::vector<bool> interiorMask(const Image& ids, const Image& gl, size_t& covered) {
    std::vector<bool> mask(size_t(kWidth) * kHeight, false);
    covered = 0;
    for (int y = 0; y < kHeight; ++y)
        for (int x = 0; x < kWidth; ++x) {
            const Vec3f id = ids.at(x, y).xyz();
            if (id == Vec3f(0.0f)) continue;
            ++covered;
            if (x == 0 || y == 0 || x == kWidth - 1 || y == kHeight - 1) continue;
            bool inside = true;
            for (int dy = -1; dy <= 1 && inside; ++dy)
                for (int dx = -1; dx <= 1 && inside; ++dx)
                    inside = ids.at(x + dx, y + dy).xyz() == id && gl.at(x + dx, y + dy).w > 0.5f;
            mask[size_t(y) * kWidth + size_t(x)] = inside;
        }
    return mask;
}

const char* fogName(Fog::Mode mode) {
    switch (mode) {
        case Fog::Mode::None:
            return "nofog";
        case Fog::Mode::Linear:
            return "linear";
        case Fog::Mode::Exponential:
            return "exp";
        case Fog::Mode::Exponential2:
            return "exp2";
    }
    return "?";
}

// The preset at the test's size with the given shading frequency.
RenderSettings presetSettings(ShadingMode shading) {
    RenderSettings settings;
    applyPreset(Preset::OpenGL, settings);
    settings.width = kWidth;
    settings.height = kHeight;
    settings.shading = shading;
    return settings;
}

// Renders `scene` with Lucerna under `settings` and with OpenGL (float and 8-bit framebuffers)
// and compares them over the interior mask. `name` names the images written on failure (or
// always with LUCERNA_WRITE_IMAGES=1) under the test output folder.
Comparison compare(const Scene& scene, const RenderSettings& settings, const std::string& name,
                   bool writeOnFailure) {
    Comparison result;
    Renderer renderer(2);
    const Frame lucerna = renderer.render(scene, settings);
    RenderSettings idSettings = settings;
    idSettings.view = DebugView::PrimitiveId;
    const Frame ids = renderer.render(scene, idSettings);

    const GlImage gl = renderWithOpenGL(scene, settings.shading, true);
    const GlImage gl8 = renderWithOpenGL(scene, settings.shading, false);
    if (!gl.ok || !gl8.ok) {
        ADD_FAILURE() << name << ": " << gl.error << " " << gl8.error;
        return result;
    }

    const std::vector<bool> mask = interiorMask(ids.image, gl.image, result.covered);
    const std::vector<uint8_t> lucerna8 = encode8(lucerna.image, lucerna.encoding);
    Image diff(kWidth, kHeight, {0, 0, 0, 1});
    for (int y = 0; y < kHeight; ++y)
        for (int x = 0; x < kWidth; ++x) {
            if (!mask[size_t(y) * kWidth + size_t(x)]) continue;
            ++result.compared;
            const Vec4f a = lucerna.image.at(x, y), b = gl.image.at(x, y);
            for (int c = 0; c < 3; ++c) {
                const float d = std::abs(a[c] - b[c]);
                if (d > result.maxDifference) {
                    result.maxDifference = d;
                    result.worstX = x, result.worstY = y;
                    result.worstLucerna = a, result.worstGl = b;
                }
                diff.at(x, y)[c] = std::min(1.0f, d * 255.0f / 2.0f);  // white: 2/255 or more
                const int l8 = lucerna8[(size_t(y) * kWidth + size_t(x)) * 4 + size_t(c)];
                const int g8 = int(std::lround(gl8.image.at(x, y)[c] * 255.0f));
                result.maxDifference8 = std::max(result.maxDifference8, std::abs(l8 - g8));
            }
        }
    std::printf(
        "%s: max |Lucerna - GL| = %.6f (%.3f/255) float, %d/255 8-bit, over %zu interior "
        "pixels (%.0f%% of %zu covered)\n",
        name.c_str(), double(result.maxDifference), double(result.maxDifference) * 255.0,
        result.maxDifference8, result.compared, 100.0 * result.fraction(), result.covered);
    if ((writeOnFailure && !result.withinTolerance()) || std::getenv("LUCERNA_WRITE_IMAGES")) {
        writeImage(test::testOutputPath(name + "-lucerna.png"), lucerna.image, Encoding::Linear);
        writeImage(test::testOutputPath(name + "-gl.png"), gl.image, Encoding::Linear);
        writeImage(test::testOutputPath(name + "-diff.png"), diff, Encoding::Linear);
        std::printf("%s: images written to %s\n", name.c_str(),
                    test::testOutputPath(name + "-{lucerna,gl,diff}.png").c_str());
    }
    return result;
}

void expectMatch(ShadingMode shading, Fog::Mode fog, int floorDivisions = 12) {
    std::string name = std::string("opengl-") + toString(shading) + "-" + fogName(fog);
    if (floorDivisions != 12) name += "-floor" + std::to_string(floorDivisions);
    const Comparison r =
        compare(makeTestScene(fog, floorDivisions), presetSettings(shading), name, true);
    ::testing::Test::RecordProperty("max_difference_255",
                                    std::to_string(double(r.maxDifference) * 255.0));
    ::testing::Test::RecordProperty("max_difference_8bit", r.maxDifference8);
    EXPECT_GE(r.fraction(), kMinInteriorFraction) << name << ": the interior mask is too small";
    EXPECT_GT(r.compared, size_t(kWidth) * kHeight / 3) << name;
    const Vec4f a = r.worstLucerna, b = r.worstGl;
    EXPECT_LE(r.maxDifference, kTolerance)
        << name << ": worst pixel (" << r.worstX << ", " << r.worstY << "): Lucerna " << a.x << " "
        << a.y << " " << a.z << ", GL " << b.x << " " << b.y << " " << b.z;
    EXPECT_LE(r.maxDifference8, kTolerance8) << name;
}

}  // namespace

TEST(OpenGLCompat, GouraudLighting) {
    expectMatch(ShadingMode::Gouraud, Fog::Mode::None);
}
// Both interpolate colours perspective-correctly (GL 2.1 §3.5.1; PERSPECTIVE_CORRECTION_HINT
// would let GL interpolate colours affinely, Mesa never does): two floor triangles spanning
// eye depths 2.5 to 13 under the point light. The test first shows that affine interpolation
// would be caught: over those triangles' pixels it moves the colour by more than 4/255.
TEST(OpenGLCompat, GouraudLargeTriangles) {
    const Scene scene = makeTestScene(Fog::Mode::None, 1);
    const Camera& camera = scene.cameras[0];
    const Mat4f clipFromWorld = camera.clipFromWorld(float(kWidth) / float(kHeight));
    const std::vector<shading::PreparedLight> lights = shading::prepareLights(scene.lights);
    const Mesh& floor = scene.meshes[size_t(scene.objects[0].mesh)];
    const Material& m = scene.materials[size_t(scene.objects[0].material)];
    float affineError = 0;
    for (size_t t = 0; t < floor.triangleCount(); ++t) {
        Vec3f screen[3], color[3];
        float w[3];
        for (int k = 0; k < 3; ++k) {  // the vertex colours by the scalar reference, clamped
            const Vec3f p = floor.positions[floor.indices[3 * t + size_t(k)]];
            const Vec4f clip = clipFromWorld * Vec4f{p.x, p.y, p.z, 1.0f};
            w[k] = clip.w;
            screen[k] = {(clip.x / clip.w * 0.5f + 0.5f) * kWidth,
                         (0.5f - clip.y / clip.w * 0.5f) * kHeight, 0.0f};
            const shading::SurfacePoint s{p,          {0, 1, 0},  normalize(camera.eye - p),
                                          m.ambient,  m.diffuse,  m.specular,
                                          m.emission, m.shininess};
            const Color3f c =
                shading::shadeScalar(s, scene.ambient, lights, SpecularModel::Blinn).total();
            color[k] = min(max(c, Color3f(0.0f)), Color3f(1.0f));
        }
        const auto edge = [](Vec3f a, Vec3f b, float x, float y) {
            return (b.x - a.x) * (y - a.y) - (b.y - a.y) * (x - a.x);
        };
        const float area = edge(screen[0], screen[1], screen[2].x, screen[2].y);
        for (int y = 0; y < kHeight; ++y)
            for (int x = 0; x < kWidth; ++x) {
                const float px = float(x) + 0.5f, py = float(y) + 0.5f;
                const float l0 = edge(screen[1], screen[2], px, py) / area;
                const float l1 = edge(screen[2], screen[0], px, py) / area;
                const float l2 = 1.0f - l0 - l1;
                if (l0 < 0 || l1 < 0 || l2 < 0) continue;
                const float q0 = l0 / w[0], q1 = l1 / w[1], q2 = l2 / w[2], sum = q0 + q1 + q2;
                const Vec3f perspective =
                    (color[0] * q0 + color[1] * q1 + color[2] * q2) * (1.0f / sum);
                const Vec3f affine = color[0] * l0 + color[1] * l1 + color[2] * l2;
                affineError = std::max(
                    affineError, maxComponent(max(perspective - affine, affine - perspective)));
            }
    }
    std::printf("affine instead of perspective-correct colour interpolation: up to %.2f/255\n",
                double(affineError) * 255.0);
    EXPECT_GT(affineError, 4.0f / 255.0f);
    expectMatch(ShadingMode::Gouraud, Fog::Mode::None, 1);
}
TEST(OpenGLCompat, FlatLighting) {
    expectMatch(ShadingMode::Flat, Fog::Mode::None);
}
TEST(OpenGLCompat, GouraudLinearFog) {
    expectMatch(ShadingMode::Gouraud, Fog::Mode::Linear);
}
TEST(OpenGLCompat, GouraudExpFog) {
    expectMatch(ShadingMode::Gouraud, Fog::Mode::Exponential);
}
TEST(OpenGLCompat, GouraudExp2Fog) {
    expectMatch(ShadingMode::Gouraud, Fog::Mode::Exponential2);
}
TEST(OpenGLCompat, FlatLinearFog) {
    expectMatch(ShadingMode::Flat, Fog::Mode::Linear);
}
TEST(OpenGLCompat, FlatExpFog) {
    expectMatch(ShadingMode::Flat, Fog::Mode::Exponential);
}
TEST(OpenGLCompat, FlatExp2Fog) {
    expectMatch(ShadingMode::Flat, Fog::Mode::Exponential2);
}

// The comparison can fail: undo one setting of the preset at a time and it must (so each
// setting is needed, and the scenes exercise it).
TEST(OpenGLCompat, EachPresetSettingIsNeeded) {
    struct Case {
        const char* name;
        ShadingMode shading;
        Fog::Mode fog;
        void (*undo)(RenderSettings&);
    };
    const Case cases[] = {
        {"phong-specular", ShadingMode::Gouraud, Fog::Mode::None,
         [](RenderSettings& s) { s.specular = SpecularModel::Phong; }},
        {"centroid", ShadingMode::Flat, Fog::Mode::None,
         [](RenderSettings& s) { s.flatPoint = FlatPoint::Centroid; }},
        {"unclamped", ShadingMode::Gouraud, Fog::Mode::None,
         [](RenderSettings& s) { s.clampVertexColors = false; }},
        {"vertex-fog", ShadingMode::Gouraud, Fog::Mode::Linear,
         [](RenderSettings& s) { s.vertexFog = true; }},
        {"radial-fog", ShadingMode::Flat, Fog::Mode::Exponential,
         [](RenderSettings& s) { s.fog.distance = Fog::Distance::Radial; }},
        {"srgb", ShadingMode::Gouraud, Fog::Mode::None,
         [](RenderSettings& s) { s.encoding = Encoding::Srgb; }},
        {"exposure", ShadingMode::Gouraud, Fog::Mode::None,
         [](RenderSettings& s) { s.exposure = 0.1f; }},
    };
    for (const Case& c : cases) {
        RenderSettings settings = presetSettings(c.shading);
        c.undo(settings);
        const Comparison r =
            compare(makeTestScene(c.fog), settings, std::string("opengl-without-") + c.name, false);
        EXPECT_FALSE(r.withinTolerance())
            << "without the preset's " << c.name << " Lucerna still matches OpenGL";
    }
}

// The preset's contents (the CLI's --preset opengl applies the same function).
TEST(OpenGLCompat, PresetSetsWhatOpenGLComputes) {
    RenderSettings s;
    s.width = 64;
    applyPreset(Preset::OpenGL, s);
    EXPECT_EQ(s.shading, ShadingMode::Gouraud);
    EXPECT_EQ(s.specular, SpecularModel::Blinn);
    EXPECT_EQ(s.flatPoint, FlatPoint::LastVertex);
    EXPECT_TRUE(s.clampVertexColors);
    EXPECT_FALSE(s.vertexFog);
    EXPECT_EQ(s.encoding, Encoding::Linear);
    EXPECT_EQ(s.toneMap, ToneMap::Clamp);
    EXPECT_EQ(s.exposure, 0.0f);
    ASSERT_TRUE(s.fog.distance.has_value());
    EXPECT_EQ(*s.fog.distance, Fog::Distance::Plane);
    EXPECT_EQ(s.width, 64);  // untouched
    EXPECT_EQ(parseEnum<Preset>("opengl"), Preset::OpenGL);
    EXPECT_STREQ(toString(Preset::OpenGL), "opengl");
    try {
        parseEnum<Preset>("vulkan");
        ADD_FAILURE() << "expected an Error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("none, opengl"), std::string::npos) << e.what();
    }
}
