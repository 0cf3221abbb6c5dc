// Textures in the renderer and the term views: known-answer renders of
// a textured plane seen straight from above in every shading mode, the emission map, the
// seam of the spherical mapping, the filter setting, the mip-chain cache, and the term views
// adding up to the shaded image.
#include <gtest/gtest.h>

#include <cmath>

#include "render/renderer.h"
#include "scene/builtin_scenes.h"
#include "scene/primitives.h"

using namespace lucerna;

namespace {

constexpr int kSize = 64;

// A 4×4 texture with a distinct colour per texel (in [0.1, 0.8]), rows from the top.
Texture distinctTexels() {
    Texture t;
    t.srgb = false;
    t.image = Image(4, 4);  // float texels, edited in place below
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x)
            t.image.floats().at(x, y) = {0.1f + 0.2f * float(x), 0.1f + 0.2f * float(y),
                                         0.8f - 0.1f * float(x + y), 1.0f};
    return t;
}

// The 2 × 2 plane filling an orthographic view from above: image right = +x, image up = −z, so
// pixel (px, py) sees uv = ((px + ½)/64, 1 − (py + ½)/64): the texture appears upright.
Scene planeFromAbove(const Material& material, Texture texture) {
    Scene s;
    s.ambient = Color3f{0.1f};
    s.background = {0, 0, 0};
    s.textures.push_back(std::move(texture));
    const int m = s.addMaterial(material);
    s.addObject(s.addMesh(makePlane(2.0f, 4)), m, Mat4f::identity(), "plane");
    Light sun;
    sun.shape = DirectionalLight{{0, -1, 0}};
    sun.setColor({1, 1, 1});
    s.lights.push_back(sun);
    Camera c;
    c.projection = Camera::Projection::Orthographic;
    c.eye = {0, 5, 0};
    c.target = {0, 0, 0};
    c.up = {0, 0, -1};
    c.orthoHeight = 2.0f;
    c.zNear = 1.0f;
    c.zFar = 10.0f;
    s.cameras.push_back(c);
    return s;
}

Material textured(TextureSlot Material::*slot) {
    Material m;
    m.ambient = Color3f{1.0f};
    m.diffuse = Color3f{1.0f};
    m.specular = Color3f{0.0f};
    (m.*slot).texture = 0;
    return m;
}

RenderSettings settings(DebugView view = DebugView::Shaded, int w = kSize, int h = kSize) {
    RenderSettings s;
    s.width = w;
    s.height = h;
    s.view = view;
    s.encoding = Encoding::Linear;
    return s;
}

}  // namespace

TEST(TexturedRender, DiffuseMapIsTexelTimesLightingInEveryShadingMode) {
    // mA = mD = T, a light straight down: I = sA⊗T + lD⊗T·1 = 1.1·T at every pixel. Gouraud and
    // flat shading must give it too (the vertex stage keeps the map's part apart).
    Scene scene = planeFromAbove(textured(&Material::diffuseMap), distinctTexels());
    const Image& tex = scene.textures[0].image.floats();
    Renderer r(2);
    for (ShadingMode mode : {ShadingMode::Phong, ShadingMode::Gouraud, ShadingMode::Flat}) {
        RenderSettings s = settings();
        s.shading = mode;
        s.textureFilter = TextureFilter::Nearest;
        Frame f = r.render(scene, s);
        for (int y = 0; y < kSize; ++y)
            for (int x = 0; x < kSize; ++x) {
                const Vec3f expected = tex.at(x / 16, y / 16).xyz() * 1.1f;
                const Vec3f got = f.image.at(x, y).xyz();
                ASSERT_NEAR(got.x, expected.x, 1e-5f) << toString(mode) << " at " << x << "," << y;
                ASSERT_NEAR(got.y, expected.y, 1e-5f) << toString(mode) << " at " << x << "," << y;
                ASSERT_NEAR(got.z, expected.z, 1e-5f) << toString(mode) << " at " << x << "," << y;
            }
    }
}

TEST(TexturedRender, AlbedoViewIsTheDiffuseColourTimesTheMap) {
    Material m = textured(&Material::diffuseMap);
    m.diffuse = {0.5f, 1.0f, 0.25f};
    Scene scene = planeFromAbove(m, distinctTexels());
    RenderSettings s = settings(DebugView::Albedo);
    s.textureFilter = TextureFilter::Nearest;
    Frame f = Renderer(1).render(scene, s);
    for (int y = 0; y < kSize; y += 5)
        for (int x = 0; x < kSize; x += 5) {
            const Vec3f expected = scene.textures[0].image.texel(x / 16, y / 16).xyz() * m.diffuse;
            EXPECT_NEAR(f.image.at(x, y).x, expected.x, 1e-6f);
            EXPECT_NEAR(f.image.at(x, y).y, expected.y, 1e-6f);
            EXPECT_NEAR(f.image.at(x, y).z, expected.z, 1e-6f);
        }
}

TEST(TexturedRender, EmissionAndSpecularMapsMultiplyTheirTerms) {
    // Emission map only, no light reaching the plane's colour: I = sA⊗mA + mE⊗T_e.
    Material m;
    m.ambient = Color3f{0.0f};
    m.diffuse = Color3f{0.0f};
    m.specular = Color3f{0.0f};
    m.emission = {1.0f, 0.5f, 1.0f};
    m.emissionMap.texture = 0;
    Scene scene = planeFromAbove(m, distinctTexels());
    Renderer r(2);
    for (ShadingMode mode : {ShadingMode::Phong, ShadingMode::Gouraud}) {
        RenderSettings s = settings();
        s.shading = mode;
        s.textureFilter = TextureFilter::Nearest;
        Frame f = r.render(scene, s);
        const Vec3f expected = scene.textures[0].image.texel(2, 1).xyz() * m.emission;
        const Vec3f got = f.image.at(2 * 16 + 5, 16 + 7).xyz();
        EXPECT_NEAR(got.x, expected.x, 1e-5f) << toString(mode);
        EXPECT_NEAR(got.y, expected.y, 1e-5f) << toString(mode);
        EXPECT_NEAR(got.z, expected.z, 1e-5f) << toString(mode);
    }
    // Specular map: the specular view of a white-specular plane under the map, seen with the
    // light and the viewer straight above (Σ = 1): lS⊗mS⊗T_s.
    Material spec;
    spec.ambient = Color3f{0.0f};
    spec.diffuse = Color3f{0.0f};
    spec.specular = Color3f{1.0f};
    spec.shininess = 8.0f;
    spec.specularMap.texture = 0;
    Scene shiny = planeFromAbove(spec, distinctTexels());
    for (ShadingMode mode : {ShadingMode::Phong, ShadingMode::Gouraud, ShadingMode::Flat}) {
        RenderSettings s = settings(DebugView::Specular);
        s.shading = mode;
        s.textureFilter = TextureFilter::Nearest;
        Frame f = r.render(shiny, s);
        const Vec3f expected = shiny.textures[0].image.texel(3, 2).xyz();
        const Vec3f got = f.image.at(3 * 16 + 8, 2 * 16 + 8).xyz();
        EXPECT_NEAR(got.x, expected.x, 1e-4f) << toString(mode);
        EXPECT_NEAR(got.y, expected.y, 1e-4f) << toString(mode);
        EXPECT_NEAR(got.z, expected.z, 1e-4f) << toString(mode);
    }
}

TEST(TexturedRender, SphericalMappingSeamDoesNotReadAsMinification) {
    // Eight vertical stripes, blue at u ∈ [1/8, 2/8) and [6/8, 7/8), red elsewhere: across the
    // seam (u = 1 → 0) the colour is red on both sides. Without the seam-aware derivative, the
    // quads on the seam would see ∂u ≈ 1 and sample the coarsest mip level, the texture's mean
    // (¾ red + ¼ blue): a visible line.
    Texture stripes;
    stripes.srgb = false;
    stripes.image = Image(128, 32);
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 128; ++x)
            stripes.image.floats().at(x, y) =
                x / 16 == 1 || x / 16 == 6 ? Vec4f{0, 0, 1, 1} : Vec4f{1, 0, 0, 1};
    Scene s;
    s.background = {0, 0, 0};
    s.textures.push_back(stripes);
    Material m;
    m.ambient = m.diffuse = m.specular = Color3f{0.0f};
    m.emission = Color3f{1.0f};
    m.emissionMap.texture = 0;
    m.mapping = TextureMapping::Spherical;
    // Moved by one pixel (0.0227 units at this distance) so the seam runs through the middle of
    // a column of 2×2 quads instead of between two.
    s.addObject(s.addMesh(makeSphere(1.0f, 128, 64)), s.addMaterial(m), translate({0.0227f, 0, 0}));
    Camera c;  // looking at the seam (x = 0, z < 0) from −z
    c.eye = {0, 0, -4};
    c.target = {0, 0, 0};
    c.fovYDeg = 40.0f;
    s.cameras.push_back(c);
    Frame f = Renderer(2).render(s, settings(DebugView::Shaded, 128, 128));
    int checked = 0;
    for (int y = 40; y < 88; ++y)
        for (int x = 58; x < 70; ++x) {
            const Vec4f p = f.image.at(x, y);
            ASSERT_NEAR(p.x, 1.0f, 0.02f) << x << "," << y;
            ASSERT_NEAR(p.z, 0.0f, 0.02f) << x << "," << y;
            ++checked;
        }
    EXPECT_EQ(checked, 48 * 12);
    // The blue stripe is visible on the sides, so the mapping did run.
    bool blue = false;
    for (int x = 0; x < 128; ++x) blue = blue || f.image.at(x, 64).z > 0.9f;
    EXPECT_TRUE(blue);
}

TEST(TexturedRender, TrilinearFilteringRemovesTheAliasingOfNearestSampling) {
    // A fine checker on a plane seen at a grazing angle: far away, many texels fall in one
    // pixel. Nearest sampling aliases (pixels jump between the two colours); the mipmapped
    // filter converges to their mean, so the far rows vary much less.
    Texture checker;
    checker.srgb = false;
    checker.image = Image(256, 256);
    for (int y = 0; y < 256; ++y)
        for (int x = 0; x < 256; ++x)
            checker.image.floats().at(x, y) =
                ((x / 2 + y / 2) % 2) ? Vec4f{1, 1, 1, 1} : Vec4f{0, 0, 0, 1};
    Material m;
    m.ambient = m.diffuse = m.specular = Color3f{0.0f};
    m.emission = Color3f{1.0f};
    m.emissionMap.texture = 0;
    Scene s;
    s.textures.push_back(checker);
    s.addObject(s.addMesh(makePlane(40.0f, 8)), s.addMaterial(m), Mat4f::identity());
    Camera c;
    c.eye = {0, 1.0f, 20.0f};
    c.target = {0, 0, -20.0f};
    s.cameras.push_back(c);
    auto farVariance = [&](TextureFilter filter) {
        RenderSettings rs = settings(DebugView::Shaded, 160, 90);
        rs.textureFilter = filter;
        Frame f = Renderer(2).render(s, rs);
        double sum = 0, sum2 = 0;
        int n = 0;
        for (int y = 46; y < 53; ++y)  // the far floor: rows just below the centre (row 45)
            for (int x = 20; x < 140; ++x) {
                const double v = f.image.at(x, y).x;
                sum += v, sum2 += v * v, ++n;
            }
        const double mean = sum / n;
        return sum2 / n - mean * mean;
    };
    const double nearest = farVariance(TextureFilter::Nearest);
    const double trilinear = farVariance(TextureFilter::Trilinear);
    EXPECT_GT(nearest, 0.05);
    EXPECT_LT(trilinear, nearest * 0.2);
}

TEST(TexturedRender, ChangedTexturesAreRebuiltBetweenFrames) {
    Scene scene = planeFromAbove(textured(&Material::diffuseMap), distinctTexels());
    Renderer r(1);
    RenderSettings s = settings(DebugView::Albedo);
    s.textureFilter = TextureFilter::Nearest;
    const Vec4f before = r.render(scene, s).image.at(8, 8);
    for (Vec4f& t : scene.textures[0].image.floats().pixels()) t = {0.25f, 0.5f, 0.75f, 1.0f};
    const Vec4f after = r.render(scene, s).image.at(8, 8);
    EXPECT_NE(before.xyz(), after.xyz());
    EXPECT_NEAR(after.x, 0.25f, 1e-6f);
    EXPECT_NEAR(after.z, 0.75f, 1e-6f);
}

TEST(TermViews, AddUpToTheShadedImageInEveryShadingMode) {
    // The demo (textured floor and box, every light type) without fog: ambient +
    // diffuse + specular + emission = shaded, wherever the shaded pixel is not clipped by the
    // tone curve.
    Scene scene = makeBuiltinScene("demo");
    scene.fog.mode = Fog::Mode::None;
    scene.background = {0, 0, 0};
    Renderer r(2);
    for (ShadingMode mode : {ShadingMode::Phong, ShadingMode::Gouraud, ShadingMode::Flat}) {
        auto render = [&](DebugView v) {
            RenderSettings s = settings(v, 200, 112);
            s.shading = mode;
            return r.render(scene, s).image;
        };
        const Image shaded = render(DebugView::Shaded);
        const Image a = render(DebugView::Ambient), d = render(DebugView::Diffuse),
                    sp = render(DebugView::Specular), e = render(DebugView::Emission);
        int compared = 0, specularPixels = 0, emissive = 0;
        for (size_t i = 0; i < shaded.pixels().size(); ++i) {
            const Vec3f total = shaded.pixels()[i].xyz();
            if (std::max({total.x, total.y, total.z}) >= 0.999f) continue;
            const Vec3f sum = a.pixels()[i].xyz() + d.pixels()[i].xyz() + sp.pixels()[i].xyz() +
                              e.pixels()[i].xyz();
            ASSERT_NEAR(sum.x, total.x, 2e-5f) << toString(mode) << " pixel " << i;
            ASSERT_NEAR(sum.y, total.y, 2e-5f) << toString(mode) << " pixel " << i;
            ASSERT_NEAR(sum.z, total.z, 2e-5f) << toString(mode) << " pixel " << i;
            ++compared;
            specularPixels += sp.pixels()[i].x > 0.01f;
            emissive += e.pixels()[i].x > 0.05f;
        }
        EXPECT_GT(compared, 200 * 112 / 2) << toString(mode);
        EXPECT_GT(specularPixels, 40) << toString(mode);
        EXPECT_GT(emissive, 50) << toString(mode);  // the glowing torus
    }
}
