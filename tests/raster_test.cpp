// Properties of the raster core: fill rule, closed meshes, clipping, guard band, perspective-
// correct interpolation, depth and stencil, determinism across thread counts, packed shading.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <mutex>

#include "core/rng.h"
#include "raster/rasterizer.h"
#include "scene/primitives.h"

using namespace lucerna;
using namespace lucerna::raster;
using simd::FloatL;

namespace {

// Adds 1 to red per fragment: with depth test off, red is the per-pixel coverage count.
struct CountProgram {
    static constexpr bool kShades = true;
    void shade(const Fragments&, ColorL& out) const {
        out = {FloatL(1.0f), FloatL(0.0f), FloatL(0.0f), FloatL(0.0f)};
    }
};

// Writes a constant colour per draw id.
struct DrawColorProgram {
    static constexpr bool kShades = true;
    void shade(const Fragments& f, ColorL& out) const {
        out = {FloatL(float(f.triangle->drawId)), FloatL(float(f.triangle->primitiveId)),
               FloatL(0.0f), FloatL(1.0f)};
    }
};

// Interpolates a per-vertex attribute (u, v) with the perspective-correct barycentrics.
struct UvProgram {
    static constexpr bool kShades = true;
    const std::vector<Vec2f>* uv;
    const std::vector<uint32_t>* indices;
    void shade(const Fragments& f, ColorL& out) const {
        const uint32_t* i = indices->data() + 3 * f.triangle->primitiveId;
        Vec2f a = (*uv)[i[0]], b = (*uv)[i[1]], c = (*uv)[i[2]];
        out = {f.b0 * a.x + f.b1 * b.x + f.b2 * c.x, f.b0 * a.y + f.b1 * b.y + f.b2 * c.y,
               FloatL(0.0f), FloatL(1.0f)};
    }
};

PassState countState() {
    PassState s;
    s.depthFunc = CompareFunc::Always;
    s.depthWrite = false;
    s.blend = BlendMode::Additive;
    return s;
}

// Clip-space vertices for screen positions (pixels, y down) at w = 1.
struct ScreenMesh {
    ClipVertices clip;
    std::vector<uint32_t> indices;
    void add(float px, float py, int width, int height, float z = 0.0f) {
        clip.x.push_back(2.0f * px / float(width) - 1.0f);
        clip.y.push_back(1.0f - 2.0f * py / float(height));
        clip.z.push_back(z);
        clip.w.push_back(1.0f);
    }
    DrawCall draw(CullMode cull = CullMode::None, uint32_t id = 0) const {
        return {&clip, indices, cull, id};
    }
};

Framebuffer countCoverage(const ThreadPool& pool, std::span<const DrawCall> draws, int w, int h) {
    Framebuffer fb(w, h);
    fb.clearColor({0, 0, 0, 0});
    fb.clearDepth(1);
    fb.clearStencil(0);
    Rasterizer r;
    r.draw(pool, draws, countState(), CountProgram{}, fb);
    return fb;
}

}  // namespace

TEST(FillRule, JitteredGridCoversEveryPixelExactlyOnce) {
    // A grid of randomly jittered vertices at sub-pixel positions, reaching beyond the screen:
    // every pixel centre must be covered by exactly one triangle (no cracks, no double hits).
    const int w = 203, h = 141, n = 23;
    Rng rng(7);
    ScreenMesh m;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            // Jitter below a quarter of the spacing (≥ 6.5 px), so no triangle folds over.
            float jx = (i == 0 || i == n) ? 0 : rng.uniform(-1.5f, 1.5f);
            float jy = (j == 0 || j == n) ? 0 : rng.uniform(-1.5f, 1.5f);
            m.add(-5 + (w + 10) * float(i) / n + jx, -5 + (h + 10) * float(j) / n + jy, w, h);
        }
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
            // Alternate the diagonal so both edge directions occur.
            if ((i + j) % 2)
                m.indices.insert(m.indices.end(), {a, c, b, b, c, d});
            else
                m.indices.insert(m.indices.end(), {a, c, d, a, d, b});
        }
    ThreadPool pool(2);
    DrawCall d = m.draw();
    Framebuffer fb = countCoverage(pool, {&d, 1}, w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) ASSERT_EQ(fb.pixel(x, y).x, 1.0f) << "pixel " << x << "," << y;
}

TEST(FillRule, SharedEdgeThroughPixelCentresIsOwnedOnce) {
    // Edges exactly through pixel centres (horizontal, vertical, diagonal) are the fill rule's
    // hard cases: a quad split along its diagonal, edges on integer + 0.5 coordinates.
    const int w = 64, h = 64;
    ScreenMesh m;
    m.add(10.5f, 10.5f, w, h);
    m.add(40.5f, 10.5f, w, h);
    m.add(10.5f, 40.5f, w, h);
    m.add(40.5f, 40.5f, w, h);
    m.indices = {0, 2, 1, 1, 2, 3};
    ThreadPool pool(1);
    DrawCall d = m.draw();
    Framebuffer fb = countCoverage(pool, {&d, 1}, w, h);
    int covered = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float c = fb.pixel(x, y).x;
            ASSERT_LE(c, 1.0f) << x << "," << y;
            covered += int(c);
        }
    // Top-left rule: the left and top edges are in, the right and bottom edges out: 30 × 30.
    EXPECT_EQ(covered, 30 * 30);
    EXPECT_EQ(fb.pixel(10, 10).x, 1.0f);
    EXPECT_EQ(fb.pixel(40, 10).x, 0.0f);
    EXPECT_EQ(fb.pixel(10, 40).x, 0.0f);
}

TEST(ClosedMesh, FrontAndBackLayersAlternateWithoutCracksOrDoubleHits) {
    // Along any view ray a closed mesh is entered (front face) and left (back face) in turn,
    // so at every pixel the front-face count equals the back-face count; for a convex mesh
    // both are at most one. A crack breaks the equality; a double hit breaks either.
    const int w = 160, h = 120;
    ThreadPool pool(2);
    for (const Mesh& mesh : {makeSphere(0.8f, 37, 19), makeBox({1.2f, 0.9f, 1.1f}),
                             makeTorus(0.6f, 0.25f, 29, 13), makeCylinder(0.5f, 1.2f, 31)}) {
        Mat4f clipFromObject = perspective(50, float(w) / h, 0.1f, 10) *
                               lookAt({1.3f, 1.1f, 2.2f}, {0, 0, 0}, {0, 1, 0}) *
                               rotate(17, {0.3f, 1, 0.2f});
        ClipVertices cv;
        transformToClip(pool, clipFromObject, mesh.positions, cv);
        DrawCall all{&cv, mesh.indices, CullMode::None, 0};
        DrawCall back{&cv, mesh.indices, CullMode::Back, 0};
        DrawCall front{&cv, mesh.indices, CullMode::Front, 0};
        Framebuffer fa = countCoverage(pool, {&all, 1}, w, h);
        Framebuffer fbk = countCoverage(pool, {&back, 1}, w, h);
        Framebuffer ffr = countCoverage(pool, {&front, 1}, w, h);
        int covered = 0;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                float front1 = fbk.pixel(x, y).x, back1 = ffr.pixel(x, y).x;
                ASSERT_EQ(front1, back1) << mesh.name << " " << x << "," << y;
                if (mesh.name != "torus") {
                    ASSERT_LE(front1, 1.0f) << mesh.name << " " << x << "," << y;
                }
                ASSERT_EQ(fa.pixel(x, y).x, front1 + back1);
                covered += front1 > 0;
            }
        EXPECT_GT(covered, w * h / 10) << mesh.name;
    }
}

TEST(Clipping, TriangleCrossingTheNearPlaneMatchesRayCasting) {
    // A large floor triangle that passes under and behind the camera: the raster must show
    // exactly the pixels whose view ray hits the triangle beyond the near plane.
    const int w = 128, h = 96;
    const float zNear = 0.5f, zFar = 100.0f;
    const Vec3f eye{0, 1, 0};
    Mat4f viewFromWorld = lookAt(eye, {0, 0.6f, -5}, {0, 1, 0});
    Mat4f clipFromWorld = perspective(70, float(w) / h, zNear, zFar) * viewFromWorld;
    std::vector<Vec3f> tri = {{-3, 0, 4}, {5, 0, -20}, {-8, 0, -30}};
    std::vector<uint32_t> indices = {0, 1, 2};
    ThreadPool pool(1);
    ClipVertices cv;
    transformToClip(pool, clipFromWorld, tri, cv);
    DrawCall d{&cv, indices, CullMode::None, 0};
    Framebuffer fb = countCoverage(pool, {&d, 1}, w, h);

    bool ok = false;
    Mat4f worldFromClip = inverse(clipFromWorld, &ok);
    ASSERT_TRUE(ok);
    int mismatches = 0, covered = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float nx = 2 * (x + 0.5f) / w - 1, ny = 1 - 2 * (y + 0.5f) / h;
            Vec4f p = worldFromClip * Vec4f(nx, ny, 1, 1);
            Vec3f dir = normalize(p.xyz() / p.w - eye);
            bool hit = false;
            if (dir.y < 0) {
                float t = -eye.y / dir.y;
                Vec3f q = eye + dir * t;
                float viewZ = -viewFromWorld.point(q).z;
                auto side = [&](Vec3f a, Vec3f b) {
                    return (b.x - a.x) * (q.z - a.z) - (b.z - a.z) * (q.x - a.x);
                };
                float s0 = side(tri[0], tri[1]), s1 = side(tri[1], tri[2]),
                      s2 = side(tri[2], tri[0]);
                bool inside = (s0 >= 0 && s1 >= 0 && s2 >= 0) || (s0 <= 0 && s1 <= 0 && s2 <= 0);
                hit = inside && viewZ >= zNear && viewZ <= zFar;
            }
            bool raster = fb.pixel(x, y).x > 0;
            ASSERT_LE(fb.pixel(x, y).x, 1.0f);
            covered += raster;
            mismatches += raster != hit;
        }
    EXPECT_GT(covered, w * h / 8);
    // Only pixels whose centre lies within float error of an edge may differ.
    EXPECT_LE(mismatches, 3);
}

// Writes the world point the barycentrics interpolate (x, y, z) and 1 in alpha.
struct WorldPointProgram {
    static constexpr bool kShades = true;
    const std::vector<Vec3f>* positions;
    const std::vector<uint32_t>* indices;
    void shade(const Fragments& f, ColorL& out) const {
        const uint32_t* i = indices->data() + 3 * f.triangle->primitiveId;
        const Vec3f a = (*positions)[i[0]], b = (*positions)[i[1]], c = (*positions)[i[2]];
        out = {f.b0 * a.x + f.b1 * b.x + f.b2 * c.x, f.b0 * a.y + f.b1 * b.y + f.b2 * c.y,
               f.b0 * a.z + f.b1 * b.z + f.b2 * c.z, FloatL(1.0f)};
    }
};

TEST(Clipping, LongTrianglesCutByTheNearPlaneInterpolateOnThePixelRay) {
    // Long floor and wall triangles reaching from far behind the camera to far ahead (1/w ranges
    // of hundreds, vertices beyond the guard band): the interpolated world point of every pixel
    // must project back onto that pixel's centre. Interpolating over the clipped, snapped
    // sub-triangle put it up to pixels away; the homogeneous planes keep it within 1e-3 pixel.
    const int w = 1280, h = 720;
    const Vec3f eye{0.3f, 1.7f, 0};
    const Mat4f clipFromWorld =
        perspective(60, float(w) / h, 0.05f, 500) * lookAt(eye, {1.1f, 1.2f, -10}, {0, 1, 0});
    std::vector<Vec3f> positions = {{-40, 0, 60}, {40, 0, 60},    {0, 0, -400},    // floor
                                    {-3, -1, 80}, {-3, -1, -300}, {-3, 30, -300},  // wall
                                    {30, 9, 70},  {-30, 9, 70},   {0, 9, -250}};   // ceiling
    std::vector<uint32_t> indices = {0, 1, 2, 3, 4, 5, 6, 7, 8};
    ThreadPool pool(2);
    ClipVertices cv;
    transformToClip(pool, clipFromWorld, positions, cv);
    DrawCall d{&cv, indices, CullMode::None, 0};
    Framebuffer fb(w, h);
    fb.clearColor({0, 0, 0, 0});
    fb.clearDepth(1);
    Rasterizer r;
    r.draw(pool, {&d, 1}, PassState{}, WorldPointProgram{&positions, &indices}, fb);
    double worst = 0;
    int covered = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const Vec4f c = fb.pixel(x, y);
            if (c.w == 0) continue;
            ++covered;
            const Vec4f q = clipFromWorld * Vec4f(c.x, c.y, c.z, 1);
            const double px = (double(q.x) / q.w + 1) * 0.5 * w - (x + 0.5);
            const double py = (1 - double(q.y) / q.w) * 0.5 * h - (y + 0.5);
            worst = std::max(worst, std::hypot(px, py));
        }
    EXPECT_GT(covered, w * h / 2);
    EXPECT_LT(worst, 2e-2) << "pixels";
    std::printf("worst distance of the interpolated point from its pixel: %.2e px\n", worst);
}

// The depth-only block on native registers (detail::depthOnlyBlock, what the walk runs where
// simd::kNativeDepthBlocks: AVX2) against the generic block (depthStencil), built and compared
// in every build: random edges, depths and references, every compare function, with and
// without depth writes, full blocks and recorded triangles.
TEST(Raster, NativeDepthOnlyBlockMatchesTheGenericBlock) {
    Rng rng(2024);
    const CompareFunc funcs[] = {CompareFunc::Never,     CompareFunc::Less,
                                 CompareFunc::LessEqual, CompareFunc::Equal,
                                 CompareFunc::Greater,   CompareFunc::GreaterEqual,
                                 CompareFunc::NotEqual,  CompareFunc::Always};
    for (int trial = 0; trial < 100; ++trial) {
        IntL steps[3];
        for (auto& st : steps) st = IntL([&](int) { return int32_t(rng.uniform(-3000, 3000)); });
        const FloatL zLane([&](int) { return rng.uniform(-0.01f, 0.01f); });
        const float zBlock = rng.uniform(0.0f, 1.0f);
        const int32_t e[3] = {int32_t(rng.uniform(-2000, 2000)), int32_t(rng.uniform(-2000, 2000)),
                              int32_t(rng.uniform(-2000, 2000))};
        alignas(64) float depth[simd::kLanes];
        alignas(64) int32_t shown[simd::kLanes];
        for (int i = 0; i < simd::kLanes; ++i) {
            // Some lanes hold exactly the fragment's depth, for the Equal tests.
            depth[i] = i % 5 == 0 ? zBlock + float(zLane[i]) : rng.uniform(0.0f, 1.0f);
            shown[i] = i - 3;
        }
        const detail::NativeLanes lanes(steps, zLane);
        for (const CompareFunc func : funcs)
            for (const bool depthWrite : {false, true})
                for (const bool full : {false, true})
                    for (const bool record : {false, true}) {
                        alignas(64) float d1[simd::kLanes], d2[simd::kLanes];
                        alignas(64) int32_t s1[simd::kLanes], s2[simd::kLanes];
                        std::memcpy(d1, depth, sizeof depth);
                        std::memcpy(d2, depth, sizeof depth);
                        std::memcpy(s1, shown, sizeof shown);
                        std::memcpy(s2, shown, sizeof shown);
                        const uint32_t bits =
                            detail::depthOnlyBlock(lanes, func, depthWrite, e, full, zBlock, d1,
                                                   record ? s1 : nullptr, 77);
                        const IntL edges = (IntL(e[0]) + steps[0]) | (IntL(e[1]) + steps[1]) |
                                           (IntL(e[2]) + steps[2]);
                        const MaskL coverage = full ? MaskL(true) : simd::toMask(edges >= 0);
                        PassState st;
                        st.depthFunc = func;
                        st.depthWrite = depthWrite;
                        const MaskL active = detail::depthStencil<false>(
                            st, true, coverage, zBlock + zLane, d2, nullptr);
                        if (record) {
                            // Recorded: the passing lanes, under Equal only those that show
                            // no triangle yet (ties keep the first drawn).
                            const IntL was = simd::load<IntL>(s2);
                            auto take = simd::toIntMask(active);
                            if (func == CompareFunc::Equal) take = take && was < IntL(0);
                            simd::store(simd::select(take, IntL(77), was), s2);
                        }
                        ASSERT_EQ(bits, simd::bitsFromMask(active)) << trial << " " << int(func);
                        for (int i = 0; i < simd::kLanes; ++i) {
                            ASSERT_EQ(d1[i], d2[i]) << trial << " lane " << i;
                            ASSERT_EQ(s1[i], s2[i]) << trial << " lane " << i;
                        }
                    }
    }
}

TEST(Retained, RedrawEqualsASecondDrawAndFallsBackWhenTheHandleIsOutdated) {
    // A depth pre-pass kept with drawRetained, then an EQUAL colour pass by redraw: the same
    // image and fragment count as two ordinary draws; redraw with a handle the rasterizer no
    // longer holds is a plain draw.
    const int w = 200, h = 150;
    ThreadPool pool(2);
    Rng rng(77);
    std::vector<Vec3f> positions;
    std::vector<uint32_t> indices;
    for (int i = 0; i < 600; ++i) {
        const Vec3f c{rng.uniform(-3, 3), rng.uniform(-2, 2), rng.uniform(-9, -3)};
        for (int k = 0; k < 3; ++k) {
            indices.push_back(uint32_t(positions.size()));
            positions.push_back(c +
                                Vec3f{rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)});
        }
    }
    const Mat4f clipFromWorld = perspective(60, float(w) / h, 0.5f, 50);
    ClipVertices cv;
    transformToClip(pool, clipFromWorld, positions, cv);
    const std::vector<DrawCall> draws = {DrawCall{&cv, indices, CullMode::None, 0}};
    PassState equal;
    equal.depthFunc = CompareFunc::Equal;
    equal.depthWrite = false;
    const auto render = [&](bool retained) {
        Framebuffer fb(w, h);
        fb.clearColor({0, 0, 0, 0});
        fb.clearDepth(1);
        Rasterizer r;
        RetainedPass kept;
        if (retained)
            r.drawRetained(pool, draws, PassState{}, DepthOnlyProgram{}, fb, kept);
        else
            r.draw(pool, draws, PassState{}, DepthOnlyProgram{}, fb);
        const RasterStats s = retained ? r.redraw(pool, kept, draws, equal, DrawColorProgram{}, fb)
                                       : r.draw(pool, draws, equal, DrawColorProgram{}, fb);
        if (retained) {
            EXPECT_EQ(s.setupMs, 0.0);
        }
        return std::pair(fb.resolveColor(), s.fragments);
    };
    const auto [twice, fragmentsTwice] = render(false);
    const auto [kept, fragmentsKept] = render(true);
    EXPECT_GT(fragmentsTwice, size_t(w * h / 4));
    EXPECT_EQ(fragmentsKept, fragmentsTwice);
    for (size_t i = 0; i < twice.pixels().size(); ++i)
        ASSERT_EQ(kept.pixels()[i], twice.pixels()[i]) << i;
    // A handle outdated by a later pass's set-up: redraw sets the draws up (a plain draw).
    Framebuffer fb(w, h);
    fb.clearColor({0, 0, 0, 0});
    fb.clearDepth(1);
    Rasterizer r;
    RetainedPass handle;
    r.drawRetained(pool, draws, PassState{}, DepthOnlyProgram{}, fb, handle);
    r.draw(pool, draws, PassState{}, DepthOnlyProgram{}, fb);
    fb.clearDepth(1);
    const RasterStats s = r.redraw(pool, handle, draws, PassState{}, DrawColorProgram{}, fb);
    EXPECT_GT(s.fragments, size_t(w * h / 4));
    EXPECT_GT(s.setupMs, 0.0);
    // So does a handle that keeps nothing, one outdated by a later drawRetained, and one for a
    // frame buffer of another size.
    EXPECT_GT(r.redraw(pool, RetainedPass{}, draws, equal, DepthOnlyProgram{}, fb).setupMs, 0.0);
    r.drawRetained(pool, draws, PassState{}, DepthOnlyProgram{}, fb, handle);
    RetainedPass newer;
    r.drawRetained(pool, draws, PassState{}, DepthOnlyProgram{}, fb, newer);
    EXPECT_GT(r.redraw(pool, handle, draws, equal, DepthOnlyProgram{}, fb).setupMs, 0.0);
    r.drawRetained(pool, draws, PassState{}, DepthOnlyProgram{}, fb, handle);
    Framebuffer wider(w + 70, h);
    wider.clearDepth(1);
    EXPECT_GT(r.redraw(pool, handle, draws, equal, DepthOnlyProgram{}, wider).setupMs, 0.0);
    // The current handle: nothing is set up again, however often it is passed back.
    r.drawRetained(pool, draws, PassState{}, DepthOnlyProgram{}, fb, handle);
    EXPECT_EQ(r.redraw(pool, handle, draws, equal, DepthOnlyProgram{}, fb).setupMs, 0.0);
    EXPECT_EQ(r.redraw(pool, handle, draws, equal, DepthOnlyProgram{}, fb).setupMs, 0.0);
}

TEST(Clipping, TriangleBehindTheCameraRendersNothing) {
    const int w = 64, h = 64;
    Mat4f clipFromWorld = perspective(60, 1, 0.1f, 100) * lookAt({0, 0, 0}, {0, 0, -1}, {0, 1, 0});
    std::vector<Vec3f> tri = {{-1, -1, 2}, {1, -1, 2}, {0, 1, 2}};
    std::vector<uint32_t> indices = {0, 1, 2};
    ThreadPool pool(1);
    ClipVertices cv;
    transformToClip(pool, clipFromWorld, tri, cv);
    DrawCall d{&cv, indices, CullMode::None, 0};
    Framebuffer fb(w, h);
    fb.clearColor({0, 0, 0, 0});
    fb.clearDepth(1);
    Rasterizer r;
    RasterStats s = r.draw(pool, {&d, 1}, countState(), CountProgram{}, fb);
    EXPECT_EQ(s.trianglesSetUp, 0u);
    EXPECT_EQ(s.fragments, 0u);
}

TEST(Clipping, HugeCoordinatesDoNotOverflowTheFixedPointSetup) {
    // Vertices far outside the guard band (up to 1e30 in clip space): the triangle covering
    // the screen must still cover every pixel exactly once, and one that is off-screen none.
    const int w = 100, h = 70;
    ThreadPool pool(1);
    for (float big : {1e5f, 1e9f, 1e30f}) {
        ClipVertices cv;
        cv.x = {-big, big, -big, big};
        cv.y = {-big, -big, big, big};
        cv.z = {0, 0, 0, 0};
        cv.w = {1, 1, 1, 1};
        std::vector<uint32_t> indices = {0, 1, 2, 2, 1, 3};
        DrawCall d{&cv, indices, CullMode::None, 0};
        Framebuffer fb = countCoverage(pool, {&d, 1}, w, h);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                ASSERT_EQ(fb.pixel(x, y).x, 1.0f) << big << " at " << x << "," << y;
    }
}

TEST(Interpolation, PerspectiveCorrectUvOnAGrazingPlane) {
    // A unit-UV quad seen at a grazing angle: the interpolated UV at each pixel must match the
    // ray–plane intersection's UV in closed form.
    const int w = 160, h = 120;
    const Vec3f eye{0, 0.35f, 1.5f};
    Mat4f viewFromWorld = lookAt(eye, {0, 0, -4}, {0, 1, 0});
    Mat4f clipFromWorld = perspective(60, float(w) / h, 0.1f, 50) * viewFromWorld;
    // Floor quad x ∈ [-2, 2], z ∈ [-12, 0] at y = 0; u along x, v along −z.
    std::vector<Vec3f> pos = {{-2, 0, 0}, {2, 0, 0}, {-2, 0, -12}, {2, 0, -12}};
    std::vector<Vec2f> uv = {{0, 0}, {1, 0}, {0, 1}, {1, 1}};
    std::vector<uint32_t> indices = {0, 1, 2, 2, 1, 3};
    ThreadPool pool(2);
    ClipVertices cv;
    transformToClip(pool, clipFromWorld, pos, cv);
    DrawCall d{&cv, indices, CullMode::None, 0};
    Framebuffer fb(w, h);
    fb.clearColor({-1, -1, 0, 0});
    fb.clearDepth(1);
    Rasterizer r;
    r.draw(pool, {&d, 1}, PassState{}, UvProgram{&uv, &indices}, fb);
    bool ok;
    Mat4f worldFromClip = inverse(clipFromWorld, &ok);
    int checked = 0;
    double worst = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            Vec4f c = fb.pixel(x, y);
            if (c.x < 0) continue;
            float nx = 2 * (x + 0.5f) / w - 1, ny = 1 - 2 * (y + 0.5f) / h;
            Vec4f p = worldFromClip * Vec4f(nx, ny, 1, 1);
            Vec3f dir = p.xyz() / p.w - eye;
            float t = -eye.y / dir.y;
            Vec3f q = eye + dir * t;
            float u = (q.x + 2) / 4, v = -q.z / 12;
            worst = std::max({worst, double(std::fabs(c.x - u)), double(std::fabs(c.y - v))});
            ++checked;
        }
    EXPECT_GT(checked, w * h / 8);
    // An affine (not perspective-correct) interpolation errs by ~0.1 here.
    EXPECT_LT(worst, 2e-3);
}

namespace {
// Writes (ddx u, ddy v, ddy u) of the interpolated uv.
struct DerivativeProgram {
    static constexpr bool kShades = true;
    const std::vector<Vec2f>* uv;
    void shade(const Fragments& f, ColorL& out) const {
        const Vec2f a = (*uv)[0], b = (*uv)[1], c = (*uv)[2];
        FloatL u = f.b0 * a.x + f.b1 * b.x + f.b2 * c.x;
        FloatL v = f.b0 * a.y + f.b1 * b.y + f.b2 * c.y;
        out = {ddx(u), ddy(v), ddy(u), FloatL(1.0f)};
    }
};
}  // namespace

TEST(Interpolation, QuadDerivativesMatchTheAttributeGradient) {
    // u = px / 100 and v = py / 50 across a screen-aligned quad at w = 1: ddx(u) = 0.01 and
    // ddy(v) = 0.02 in every lane, also the helper lanes of partly covered quads.
    const int w = 64, h = 64;
    ScreenMesh m;
    std::vector<Vec2f> uv;
    for (auto [px, py] : {std::pair{3.3f, 2.7f}, {60.1f, 4.2f}, {5.6f, 61.9f}}) {
        m.add(px, py, w, h);
        uv.push_back({px / 100.0f, py / 50.0f});
    }
    m.indices = {0, 1, 2};  // CullMode::None: the winding does not matter
    ThreadPool pool(1);
    Framebuffer fb(w, h);
    fb.clearColor({-1, -1, -1, 0});
    fb.clearDepth(1);
    Rasterizer r;
    DrawCall d = m.draw();
    r.draw(pool, {&d, 1}, PassState{}, DerivativeProgram{&uv}, fb);
    int checked = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            Vec4f c = fb.pixel(x, y);
            if (c.w == 0) continue;
            EXPECT_NEAR(c.x, 0.01f, 1e-5f);
            EXPECT_NEAR(c.y, 0.02f, 1e-5f);
            EXPECT_NEAR(c.z, 0.0f, 1e-5f);
            ++checked;
        }
    EXPECT_GT(checked, 1000);
}

TEST(Depth, NearestTriangleWinsInEitherOrder) {
    const int w = 40, h = 40;
    ScreenMesh near, far;
    for (ScreenMesh* m : {&near, &far}) {
        float z = m == &near ? -0.5f : 0.5f;
        m->add(2, 2, w, h, z);
        m->add(38, 2, w, h, z);
        m->add(2, 38, w, h, z);
        m->indices = {0, 2, 1};
    }
    ThreadPool pool(1);
    for (int order = 0; order < 2; ++order) {
        DrawCall draws[2] = {near.draw(CullMode::None, 1), far.draw(CullMode::None, 2)};
        if (order) std::swap(draws[0], draws[1]);
        Framebuffer fb(w, h);
        fb.clearColor({0, 0, 0, 0});
        fb.clearDepth(1);
        Rasterizer r;
        r.draw(pool, draws, PassState{}, DrawColorProgram{}, fb);
        EXPECT_EQ(fb.pixel(10, 10).x, 1.0f) << "order " << order;
        EXPECT_NEAR(fb.depthAt(10, 10), 0.25f, 1e-6f);  // window depth of z_ndc = −0.5
    }
}

TEST(Stencil, IncrementCountsOverlapsAndDepthFailOpsApply) {
    const int w = 32, h = 32;
    ScreenMesh m;
    m.add(0, 0, w, h);
    m.add(40, 0, w, h);
    m.add(0, 40, w, h);
    m.indices = {0, 2, 1, 0, 2, 1, 0, 2, 1};
    ThreadPool pool(1);
    Framebuffer fb(w, h);
    fb.clearColor({0, 0, 0, 0});
    fb.clearDepth(1);
    fb.clearStencil(250);
    PassState st;
    st.depthFunc = CompareFunc::Always;
    st.depthWrite = false;
    st.colorWrite = false;
    st.stencil.enabled = true;
    st.stencil.front.pass = st.stencil.back.pass = StencilOp::IncrementWrap;
    Rasterizer r;
    DrawCall d = m.draw();
    r.draw(pool, {&d, 1}, st, DepthOnlyProgram{}, fb);
    EXPECT_EQ(fb.stencilAt(5, 5), 253);
    // Depth fails everywhere (Never): the depth-fail op runs instead of the pass op.
    st.depthFunc = CompareFunc::Never;
    st.stencil.front.depthFail = st.stencil.back.depthFail = StencilOp::DecrementClamp;
    r.draw(pool, {&d, 1}, st, DepthOnlyProgram{}, fb);
    EXPECT_EQ(fb.stencilAt(5, 5), 250);
    // The stencil test: only pixels equal to 250 pass; Replace writes ref.
    st.depthFunc = CompareFunc::Always;
    st.stencil.func = CompareFunc::Equal;
    st.stencil.ref = 250;
    st.stencil.front.pass = st.stencil.back.pass = StencilOp::Zero;
    r.draw(pool, {&d, 1}, st, DepthOnlyProgram{}, fb);
    EXPECT_EQ(fb.stencilAt(5, 5), 0);
    EXPECT_EQ(fb.stencilAt(31, 31), 250);  // outside the triangle
}

TEST(Determinism, SameImageForAnyThreadCount) {
    const int w = 333, h = 217;
    Rng rng(42);
    ScreenMesh m;
    for (int i = 0; i < 30000; ++i) {
        float cx = rng.uniform(-20, w + 20), cy = rng.uniform(-20, h + 20), z = rng.uniform(-1, 1);
        for (int k = 0; k < 3; ++k)
            m.add(cx + rng.uniform(-15, 15), cy + rng.uniform(-15, 15), w, h,
                  z + rng.uniform(-0.1f, 0.1f));
        m.indices.insert(m.indices.end(),
                         {uint32_t(3 * i), uint32_t(3 * i + 1), uint32_t(3 * i + 2)});
    }
    std::vector<std::vector<float>> results;
    for (int threads : {1, 2, 7}) {
        ThreadPool pool(threads);
        Framebuffer fb(w, h);
        fb.clearColor({0, 0, 0, 0});
        fb.clearDepth(1);
        Rasterizer r;
        DrawCall d = m.draw(CullMode::None, 3);
        r.draw(pool, {&d, 1}, PassState{}, DrawColorProgram{}, fb);
        std::vector<float> values;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                values.push_back(fb.pixel(x, y).y);
                values.push_back(fb.depthAt(x, y));
            }
        results.push_back(std::move(values));
    }
    EXPECT_TRUE(results[0] == results[1]);
    EXPECT_TRUE(results[0] == results[2]);
}

TEST(Viewport, OddSizesNeverWriteOutsideAndPartialTilesResolve) {
    // Sizes that are not multiples of the block or tile: a full-screen quad covers exactly
    // width × height fragments (padding pixels are never counted).
    ThreadPool pool(2);
    for (auto [w, h] : {std::pair{1, 1}, {3, 5}, {65, 63}, {130, 7}}) {
        ScreenMesh m;
        m.add(-10, -10, w, h);
        m.add(float(w) + 10, -10, w, h);
        m.add(-10, float(h) + 10, w, h);
        m.add(float(w) + 10, float(h) + 10, w, h);
        m.indices = {0, 2, 1, 1, 2, 3};
        Framebuffer fb(w, h);
        fb.clearColor({0, 0, 0, 0});
        fb.clearDepth(1);
        Rasterizer r;
        DrawCall d = m.draw();
        RasterStats s = r.draw(pool, {&d, 1}, countState(), CountProgram{}, fb);
        EXPECT_EQ(s.fragments, size_t(w) * h) << w << "x" << h;
        Image img = fb.resolveColor();
        ASSERT_EQ(img.width(), w);
        for (const Vec4f& p : img.pixels()) ASSERT_EQ(p.x, 1.0f);
    }
}

namespace {

// Packed shading test programs: the interpolated vertex position, the depth and the draw, per
// lane; `Packing` accepts packed calls (and counts those with several triangles).
template <bool Packing>
struct PositionProgram {
    static constexpr bool kShades = true;
    const std::vector<Vec3f>* positions;
    const std::vector<uint32_t>* indices;
    std::atomic<int>* multiRunCalls;
    bool packs(uint32_t) const { return Packing; }
    // Out of line: inlined at two sites, GCC may contract the sums differently at each.
    [[gnu::noinline]] FloatL interpolate(const Fragments& f, const TriangleSetup& t, int c) const {
        const uint32_t* i = indices->data() + 3 * t.primitiveId;
        return f.b0 * (*positions)[i[0]][c] + f.b1 * (*positions)[i[1]][c] +
               f.b2 * (*positions)[i[2]][c];
    }
    void shade(const Fragments& f, ColorL& out) const {
        const auto at = [&](const TriangleSetup& t, int c) { return interpolate(f, t, c); };
        FloatL x = at(*f.triangle, 0), y = at(*f.triangle, 1);
        for (const TriangleRun& r : f.runs) {
            EXPECT_EQ(r.triangle->drawId, f.triangle->drawId);
            EXPECT_EQ(r.triangle->frontFacing, f.triangle->frontFacing);
            EXPECT_TRUE(simd::none(r.lanes && !f.active));
            simd::stdx::where(r.lanes, x) = at(*r.triangle, 0);
            simd::stdx::where(r.lanes, y) = at(*r.triangle, 1);
        }
        if (!f.runs.empty()) {
            EXPECT_TRUE(Packing);
            ++*multiRunCalls;
        }
        out = {x, y, f.depth, FloatL(float(f.triangle->drawId) + (f.frontFacing ? 0.5f : 0.0f))};
    }
};

struct PackedScene {
    std::vector<Vec3f> positions;
    std::vector<uint32_t> indices;
    ClipVertices clip;
    std::vector<DrawCall> draws;
};

// Small random triangles in front of the camera, facing either way, some crossing the near
// plane (clipped: the homogeneous barycentrics), in three draws.
PackedScene packedScene(const ThreadPool& pool, int w, int h) {
    PackedScene s;
    Rng rng(5);
    for (int i = 0; i < 9000; ++i) {
        const Vec3f c{rng.uniform(-4, 4), rng.uniform(-3, 3), rng.uniform(-12, -0.2f)};
        for (int k = 0; k < 3; ++k) {
            s.indices.push_back(uint32_t(s.positions.size()));
            s.positions.push_back(c + Vec3f{rng.uniform(-0.4f, 0.4f), rng.uniform(-0.4f, 0.4f),
                                            rng.uniform(-0.4f, 0.4f)});
        }
    }
    transformToClip(pool, perspective(60, float(w) / h, 0.5f, 50), s.positions, s.clip);
    const std::span<const uint32_t> all(s.indices);
    for (uint32_t d = 0; d < 3; ++d)
        s.draws.push_back({&s.clip, all.subspan(d * 9000, 9000), CullMode::None, d});
    return s;
}

}  // namespace

TEST(Packed, ShadesTheVisibleFragmentsAsDrawnShadingWould) {
    // Depth test Less with writes, no pre-pass: packed shading keeps each pixel's last passing
    // fragment and shades it alone; colour, depth and fragment counts equal shading as drawn
    // with the same program, bit for bit, whether it packs several triangles per call or not.
    const int w = 301, h = 203;
    ThreadPool pool(2);
    const PackedScene s = packedScene(pool, w, h);
    std::atomic<int> multi{0};
    const auto render = [&](bool packed, auto program) {
        Framebuffer fb(w, h);
        fb.clearColor({0, 0, 0, 0});
        fb.clearDepth(1);
        PassState st;
        st.packFragments = packed;
        Rasterizer r;
        const RasterStats stats = r.draw(pool, s.draws, st, program, fb);
        std::vector<float> values;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const Vec4f p = fb.pixel(x, y);
                values.insert(values.end(), {p.x, p.y, p.z, p.w, fb.depthAt(x, y)});
            }
        return std::pair(values, stats.fragments);
    };
    const PositionProgram<true> packing{&s.positions, &s.indices, &multi};
    const PositionProgram<false> single{&s.positions, &s.indices, &multi};
    const auto [drawn, drawnFragments] = render(false, packing);
    EXPECT_EQ(multi.load(), 0);  // as drawn: one triangle per call
    const auto [drawnSingle, drawnSingleFragments] = render(false, single);
    const auto [grouped, groupedFragments] = render(true, single);
    EXPECT_EQ(multi.load(), 0);  // a program that does not pack: one triangle per call
    const auto [packed, packedFragments] = render(true, packing);
    EXPECT_GT(multi.load(), 500);  // the scene does pack several triangles per call
    EXPECT_GT(drawnFragments, size_t(w * h / 2));
    EXPECT_EQ(packedFragments, drawnFragments);
    EXPECT_EQ(groupedFragments, drawnFragments);
    size_t covered = 0;
    for (size_t i = 0; i < drawn.size(); ++i) {
        ASSERT_EQ(packed[i], drawn[i]) << "value " << i % 5 << " of pixel " << i / 5;
        ASSERT_EQ(grouped[i], drawnSingle[i]) << "value " << i % 5 << " of pixel " << i / 5;
        if (i % 5 == 4 && drawn[i] < 1) ++covered;
    }
    EXPECT_GT(covered, size_t(w * h / 2));
}

TEST(Packed, EqualDepthAfterAPrepassKeepsTheFirstDrawnAtTies) {
    // The same triangles drawn twice (two draws): after a depth pre-pass both pass an Equal
    // test at every pixel; the packed pass shades the first draw's fragment, the one a single
    // pass with depth test Less leaves (PassState::packFragments). With blending the flag is
    // ignored: an additive pass counts both.
    const int w = 160, h = 120;
    ThreadPool pool(2);
    PackedScene s = packedScene(pool, w, h);
    const std::span<const uint32_t> first(s.indices.data(), 9000 * 3);
    s.draws = {DrawCall{&s.clip, first, CullMode::None, 0},
               DrawCall{&s.clip, first, CullMode::None, 1}};
    std::atomic<int> multi{0};
    const PositionProgram<true> program{&s.positions, &s.indices, &multi};
    PassState equal;
    equal.depthFunc = CompareFunc::Equal;
    equal.depthWrite = false;
    equal.packFragments = true;
    Framebuffer fb(w, h);
    fb.clearColor({0, 0, 0, 0});
    fb.clearDepth(1);
    Rasterizer r;
    RetainedPass kept;
    r.drawRetained(pool, s.draws, PassState{}, DepthOnlyProgram{}, fb, kept);
    const RasterStats st = r.redraw(pool, kept, s.draws, equal, program, fb);
    size_t covered = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            if (fb.depthAt(x, y) < 1) {
                ++covered;
                ASSERT_LT(fb.pixel(x, y).w, 1.0f) << x << ", " << y;  // draw 0's
            }
    EXPECT_GT(covered, size_t(w * h / 2));
    EXPECT_EQ(st.fragments, 2 * covered);

    PassState additive = countState();
    additive.packFragments = true;
    fb.clearColor({0, 0, 0, 0});
    r.redraw(pool, kept, s.draws, additive, CountProgram{}, fb);
    const Framebuffer counted = countCoverage(pool, s.draws, w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) ASSERT_EQ(fb.pixel(x, y).x, counted.pixel(x, y).x);
}

TEST(Packed, ShadingWhatThePrepassKeptEqualsRasterizingAgain) {
    // prepassVisible (depth test Less) then shadeVisible: the image and fragment count of a
    // pre-pass and a packed Equal redraw, bit for bit; the scene draws draw 1's triangles
    // twice (the copy is draw 3), so each of their pixels is an exact depth tie the first
    // draw must win.
    const int w = 250, h = 170;
    ThreadPool pool(2);
    PackedScene s = packedScene(pool, w, h);
    s.draws.push_back({&s.clip, s.draws[1].indices, CullMode::None, 3});
    std::atomic<int> multi{0};
    const PositionProgram<true> program{&s.positions, &s.indices, &multi};
    const PassState less;
    PassState equal;
    equal.depthFunc = CompareFunc::Equal;
    equal.depthWrite = false;
    equal.packFragments = true;
    const auto image = [&](const Framebuffer& fb) {
        std::vector<float> v;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const Vec4f p = fb.pixel(x, y);
                v.insert(v.end(), {p.x, p.y, p.z, p.w, fb.depthAt(x, y)});
            }
        return v;
    };
    const auto fresh = [&] {
        Framebuffer fb(w, h);
        fb.clearColor({0, 0, 0, 0});
        fb.clearDepth(1);
        return fb;
    };
    Framebuffer twice = fresh();
    Rasterizer r;
    RetainedPass handle;
    r.drawRetained(pool, s.draws, less, DepthOnlyProgram{}, twice, handle);
    const RasterStats again = r.redraw(pool, handle, s.draws, equal, program, twice);

    Framebuffer kept = fresh();
    const RasterStats pre = r.prepassVisible(pool, s.draws, less, kept, handle);
    EXPECT_GT(r.visibilityBytes(), size_t(w * h * 4) - 1);
    const RasterStats shaded = r.shadeVisible(pool, handle, s.draws, program, kept);
    EXPECT_GT(multi.load(), 500);
    EXPECT_GT(pre.fragments, size_t(w * h / 2));
    EXPECT_EQ(shaded.setupMs, 0.0);
    EXPECT_EQ(shaded.trianglesSetUp, again.trianglesSetUp);
    size_t covered = 0;
    const std::vector<float> a = image(twice), b = image(kept);
    for (size_t i = 0; i < a.size(); ++i) {
        ASSERT_EQ(b[i], a[i]) << "value " << i % 5 << " of pixel " << i / 5;
        if (i % 5 == 4 && a[i] < 1) ++covered;
        if (i % 5 == 3) {
            ASSERT_GE(std::abs(b[i] - 3.25f), 0.5f) << "draw 3 at a tie, pixel " << i / 5;
        }
    }
    // One fragment per covered pixel, whereas the Equal redraw passed both tied ones.
    EXPECT_EQ(shaded.fragments, covered);
    EXPECT_GT(again.fragments, shaded.fragments);

    // A handle outdated by a later pre-pass: a plain redraw (set up again) with the same image.
    Framebuffer scratch = fresh(), viaDraw = fresh();
    RetainedPass outdated, current;
    r.prepassVisible(pool, s.draws, less, scratch, outdated);
    r.prepassVisible(pool, s.draws, less, viaDraw, current);
    EXPECT_GT(r.shadeVisible(pool, outdated, s.draws, program, viaDraw).setupMs, 0.0);
    const std::vector<float> c = image(viaDraw);
    for (size_t i = 0; i < a.size(); ++i) ASSERT_EQ(c[i], a[i]) << i;
}

namespace {

// Shades nothing but, unlike DepthOnlyProgram, runs the shading pass's block code.
struct NoColorProgram {
    static constexpr bool kShades = true;
    void shade(const Fragments&, ColorL& out) const {
        out = {FloatL(0.0f), FloatL(0.0f), FloatL(0.0f), FloatL(0.0f)};
    }
};

}  // namespace

TEST(Depth, DepthOnlyPassesMatchShadingPassesForEveryCompareFunction) {
    // Depth-only passes (pre-passes, shadow maps) run their blocks in native registers where
    // the machine has them; the depths and fragment counts they leave must be the shading
    // pass's, bit for bit, for every compare function, with and without depth writes, at a size
    // with partial blocks (the generic block there). Every draw goes twice: exact ties.
    const int w = 203, h = 101;
    ThreadPool pool(2);
    const PackedScene s = packedScene(pool, w, h);
    std::vector<DrawCall> twice = s.draws;
    twice.insert(twice.end(), s.draws.begin(), s.draws.end());
    for (CompareFunc func : {CompareFunc::Never, CompareFunc::Less, CompareFunc::LessEqual,
                             CompareFunc::Equal, CompareFunc::Greater, CompareFunc::GreaterEqual,
                             CompareFunc::NotEqual, CompareFunc::Always})
        for (bool write : {true, false}) {
            PassState st;
            st.depthFunc = func;
            st.depthWrite = write;
            st.colorWrite = false;
            const auto run = [&](auto program) {
                Framebuffer fb(w, h);
                fb.clear(pool, {0, 0, 0, 0}, 0.9f);  // some fragments behind, some in front
                Rasterizer r;
                const RasterStats stats = r.draw(pool, twice, st, program, fb);
                std::vector<float> depth = fb.resolveDepth(pool);
                return std::pair(depth, stats.fragments);
            };
            const auto [depthOnly, depthOnlyFragments] = run(DepthOnlyProgram{});
            const auto [shaded, shadedFragments] = run(NoColorProgram{});
            EXPECT_EQ(depthOnlyFragments, shadedFragments) << int(func) << " " << write;
            ASSERT_EQ(depthOnly.size(), shaded.size());
            EXPECT_EQ(
                std::memcmp(depthOnly.data(), shaded.data(), depthOnly.size() * sizeof(float)), 0)
                << int(func) << " " << write;
            if (func == CompareFunc::Less && write) {
                EXPECT_GT(std::count_if(depthOnly.begin(), depthOnly.end(),
                                        [](float d) { return d < 0.9f; }),
                          w * h / 4);  // the scene covers the frame: the test sees real work
            }
        }
}

TEST(Resolve, EveryPixelAndItsFilteredValuesReachTheImage) {
    // The resolve transposes the tiles' blocks into RGBA rows (whole blocks four pixels at a
    // time, partial blocks pixel by pixel) and applies a tile filter first: every pixel of odd
    // sizes must come out as Framebuffer::pixel reads it, filtered.
    ThreadPool pool(2);
    for (auto [w, h] : {std::pair{1, 1}, {6, 3}, {64, 64}, {131, 70}, {256, 9}}) {
        Framebuffer fb(w, h);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const int tile = (y / kTileSize) * fb.tilesX() + x / kTileSize;
                const int o = tileOffset(x % kTileSize, y % kTileSize);
                for (int c = 0; c < 4; ++c) fb.color(tile, c)[o] = float(c * 100000 + y * 300 + x);
            }
        Image plain, filtered;
        fb.resolveColor(pool, plain);
        const Framebuffer::TileFilter doubled = [&](const float* const src[4], float* const dst[4],
                                                    int count) {
            EXPECT_EQ(count % (kTileSize * kBlockSize), 0);  // whole block rows
            EXPECT_GT(count, 0);
            EXPECT_LE(count, kPixelsPerTile);
            for (int c = 0; c < 4; ++c)
                for (int i = 0; i < count; ++i) dst[c][i] = 2.0f * src[c][i] + float(c);
        };
        std::vector<int> rowsSeen(size_t(h), 0);
        std::mutex m;
        fb.resolveColor(pool, filtered, doubled, [&](int y, int x0, int count) {
            std::lock_guard lock(m);
            rowsSeen[size_t(y)] += count;
            EXPECT_EQ(filtered.at(x0 + count - 1, y).x, 2.0f * fb.pixel(x0 + count - 1, y).x);
        });
        for (int y = 0; y < h; ++y) {
            EXPECT_EQ(rowsSeen[size_t(y)], w) << "row " << y;
            for (int x = 0; x < w; ++x) {
                const Vec4f p = fb.pixel(x, y);
                ASSERT_EQ(p.x, float(y * 300 + x));
                for (int c = 0; c < 4; ++c) {
                    ASSERT_EQ(plain.at(x, y)[c], p[c]) << w << "x" << h << " " << x << "," << y;
                    ASSERT_EQ(filtered.at(x, y)[c], 2.0f * p[c] + float(c)) << x << "," << y;
                }
            }
        }
    }
}
