// Light culling against brute force: for random scenes rasterized by the
// raster core and random lights of every kind, every pixel whose interpolated world point a
// light reaches (d² < range² and inside its cone, judged a little more generously than the
// kernel) has that light in its Forward+ tile list (opaque, and transparent for transparent
// fragments) and in its cluster's list. The scenes have depth discontinuities inside tiles
// (small near triangles over a far backdrop), lights that straddle the near plane or hold the
// eye, spots of both cone kinds, one- and two-sided area lights, directional and infinite-range
// lights; perspective and orthographic cameras. Also the geometric tests one by one (points
// sampled inside random cells), the screen rectangles, the depth conversions, the slice lookup
// and the heat-map ramp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "core/rng.h"
#include "pipelines/clustered.h"
#include "pipelines/forward_plus.h"
#include "pipelines/light_culling.h"
#include "pipelines/scene_view.h"
#include "raster/rasterizer.h"
#include "raster/vertex_transform.h"
#include "scene/builtin_scenes.h"
#include "scene/camera.h"
#include "scene/light_generator.h"
#include "scene/scene.h"
#include "shading/illumination.h"

using namespace lucerna;
using namespace lucerna::pipelines;

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// A fragment as the shading pass sees it: its pixel, its window depth, its world point.
struct Sample {
    int x, y;
    float depth;
    Vec3f p;
};

struct Soup {
    std::vector<Vec3f> positions;
    std::vector<uint32_t> indices;
    void add(Vec3f a, Vec3f b, Vec3f c) {
        const uint32_t base = uint32_t(positions.size());
        positions.insert(positions.end(), {a, b, c});
        indices.insert(indices.end(), {base, base + 1, base + 2});
    }
    void quad(Vec3f o, Vec3f u, Vec3f v) {
        add(o, o + u, o + u + v);
        add(o, o + u + v, o + v);
    }
};

// Records every fragment that passes the depth test: the world point interpolated with the
// fragment's perspective-correct barycentrics, exactly as LitProgram computes it. Samples go to
// the list of their 64×64 raster tile, which one thread owns.
struct RecordProgram {
    static constexpr bool kShades = true;
    std::span<const Soup> soups;  // by draw id
    std::vector<std::vector<Sample>>* perTile;
    int rasterTilesX;
    void shade(const Fragments& f, ColorL& out) const {
        const Soup& soup = soups[f.triangle->drawId];
        const uint32_t* idx = soup.indices.data() + 3 * size_t(f.triangle->primitiveId);
        const std::vector<Vec3f>& v = soup.positions;
        const Vec3L p = interpolate(f, v[idx[0]], v[idx[1]], v[idx[2]]);
        auto& samples = (*perTile)[size_t(f.y / raster::kTileSize) * size_t(rasterTilesX) +
                                   size_t(f.x / raster::kTileSize)];
        for (int i = 0; i < simd::kLanes; ++i)
            if (f.active[i])
                samples.push_back({f.x + raster::laneX(i),
                                   f.y + raster::laneY(i),
                                   f.depth[i],
                                   {p.x[i], p.y[i], p.z[i]}});
        out = {FloatL(0.0f), FloatL(0.0f), FloatL(0.0f), FloatL(0.0f)};
    }
};

// A random scene seen by `cam`: a far backdrop and a floor, triangles of all sizes scattered
// through the view (slivers among them), and small near triangles in front of far ones, so
// that many tiles hold a depth discontinuity. Opaque and transparent soups.
struct TestScene {
    Camera camera;
    int width = 320, height = 180;
    Soup opaque, transparent;
    std::vector<shading::PreparedLight> lights;
};

Vec3f randomIn(Rng& rng, Vec3f lo, Vec3f hi) {
    return {rng.uniform(lo.x, hi.x), rng.uniform(lo.y, hi.y), rng.uniform(lo.z, hi.z)};
}

Vec3f randomDirection(Rng& rng) {
    for (;;) {
        const Vec3f v = randomIn(rng, Vec3f(-1.0f), Vec3f(1.0f));
        const float l2 = dot(v, v);
        if (l2 > 1e-3f && l2 <= 1.0f) return v * (1.0f / std::sqrt(l2));
    }
}

TestScene randomScene(uint64_t seed, bool orthographic) {
    Rng rng(seed);
    TestScene s;
    Camera& c = s.camera;
    c.eye = randomIn(rng, {-2, 1, 6}, {2, 4, 10});
    c.target = randomIn(rng, {-1, 0, -2}, {1, 2, 0});
    if (orthographic) {
        c.projection = Camera::Projection::Orthographic;
        c.orthoHeight = rng.uniform(6.0f, 14.0f);
        c.zNear = rng.uniform() < 0.5f ? -2.0f : 0.5f;
        c.zFar = 40.0f;
    } else {
        c.fovYDeg = rng.uniform(35.0f, 80.0f);
        c.zNear = rng.uniform(0.05f, 0.6f);
        c.zFar = rng.uniform(30.0f, 60.0f);
    }
    // The world as the camera frames it: view-space helpers.
    const Mat4f worldFromView = inverse(c.viewFromWorld());
    const float aspect = float(s.width) / float(s.height);
    const auto world = [&](float sx, float sy, float depth) {
        // (sx, sy) in [-1, 1]² of the screen at view depth `depth`.
        const float h =
            orthographic ? c.orthoHeight * 0.5f : depth * std::tan(radians(c.fovYDeg) * 0.5f);
        return worldFromView.point({sx * h * aspect, sy * h, -depth});
    };
    // Backdrop and floor.
    const float back = c.zFar * 0.8f;
    const Vec3f b00 = world(-1.5f, -1.5f, back), b10 = world(1.5f, -1.5f, back),
                b01 = world(-1.5f, 1.5f, back);
    s.opaque.quad(b00, b10 - b00, b01 - b00);
    s.opaque.quad({-40, -0.5f, -40}, {0, 0, 80}, {80, 0, 0});
    // Scattered triangles, slivers and near triangles.
    for (int i = 0; i < 120; ++i) {
        const float depth = i < 30 ? rng.uniform(0.3f, 3.0f) + std::max(c.zNear, 0.0f)
                                   : rng.uniform(1.0f, back * 0.9f);
        const Vec3f centre = world(rng.uniform(-1.1f, 1.1f), rng.uniform(-1.1f, 1.1f), depth);
        const float size = i % 7 == 0 ? rng.uniform(2.0f, 8.0f) : rng.uniform(0.05f, 1.5f);
        const Vec3f a = centre + randomDirection(rng) * size;
        Vec3f b = centre + randomDirection(rng) * size;
        Vec3f cc = centre + randomDirection(rng) * size;
        if (i % 11 == 0) cc = a + (b - a) * 0.5f + randomDirection(rng) * (size * 0.01f);  // sliver
        (i % 5 == 4 ? s.transparent : s.opaque).add(a, b, cc);
    }

    // Lights.
    std::vector<Light> lights;
    const auto point = [&](Vec3f p, float range) {
        Light l;
        l.shape = PointLight{p};
        l.attenuation.model = Attenuation::Model(rng.next() % 3);
        l.attenuation.range = range;
        lights.push_back(l);
    };
    const Vec3f forward = normalize(c.target - c.eye);
    for (int i = 0; i < 160; ++i) {
        const float u = rng.uniform();
        const float range = u < 0.45f  ? rng.uniform(0.1f, 1.5f)
                            : u < 0.9f ? rng.uniform(1.0f, 5.0f)
                                       : rng.uniform(10.0f, 40.0f);
        point(world(rng.uniform(-1.3f, 1.3f), rng.uniform(-1.3f, 1.3f),
                    rng.uniform(-3.0f, back * 1.1f)),
              range);
    }
    // Straddling the near plane (centre within the range of it, behind or in front), holding
    // the eye.
    for (int i = 0; i < 12; ++i) {
        const float r = rng.uniform(0.3f, 2.0f);
        point(c.eye + forward * (c.zNear + rng.uniform(-r, r)) +
                  randomDirection(rng) * rng.uniform(0.0f, 1.5f),
              r);
    }
    for (int i = 0; i < 4; ++i)
        point(c.eye + randomDirection(rng) * rng.uniform(0.0f, 1.0f), rng.uniform(1.0f, 4.0f));
    // Spots of both kinds, narrow and wide.
    for (int i = 0; i < 40; ++i) {
        Light l;
        SpotLight sp;
        sp.position = world(rng.uniform(-1.2f, 1.2f), rng.uniform(-1.2f, 1.2f),
                            rng.uniform(-1.0f, back * 0.8f));
        sp.direction = randomDirection(rng);
        if (i % 2 == 0) {
            sp.cone = SpotLight::Cone::OpenGL;
            sp.cutoffDeg = i % 8 == 0 ? 90.0f : rng.uniform(2.0f, 80.0f);
            sp.exponent = rng.uniform(0.0f, 20.0f);
        } else {
            sp.cone = SpotLight::Cone::Smooth;
            sp.outerDeg = i % 7 == 1 ? rng.uniform(90.0f, 150.0f) : rng.uniform(2.0f, 80.0f);
            sp.innerDeg = rng.uniform(0.0f, sp.outerDeg);
        }
        l.shape = sp;
        l.attenuation.model = Attenuation::Model::InverseSquare;
        l.attenuation.range = rng.uniform(1.0f, 15.0f);
        lights.push_back(l);
    }
    // Area lights, one- and two-sided.
    for (int i = 0; i < 4; ++i) {
        Light l;
        AreaLight a;
        a.shape = i % 2 ? AreaLight::Shape::Disk : AreaLight::Shape::Rectangle;
        a.position = world(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(2.0f, 15.0f));
        a.normal = randomDirection(rng);
        a.uAxis = randomDirection(rng);
        a.samples = 4;
        a.twoSided = i >= 2;
        l.shape = a;
        l.attenuation.range = rng.uniform(2.0f, 8.0f);
        lights.push_back(l);
    }
    // Everywhere: a directional light and a point light of infinite range.
    Light sun;
    sun.shape = DirectionalLight{normalize(Vec3f{0.3f, -1.0f, -0.2f})};
    lights.push_back(sun);
    point({0, 5, 0}, kInf);
    s.lights = shading::prepareLights(lights);
    return s;
}

// The raster results of a scene: the frame buffer after the opaque depth pass, the visible
// opaque samples (one per covered pixel) and every transparent fragment in front of them.
struct Rasterized {
    raster::Framebuffer fb;
    std::vector<Sample> opaque, transparent;
};

std::vector<Sample> record(const ThreadPool& pool, raster::Rasterizer& rasterizer,
                           raster::Framebuffer& fb, std::span<const Soup> soups,
                           std::span<const raster::DrawCall> draws,
                           const raster::PassState& state) {
    std::vector<std::vector<Sample>> perTile(size_t(fb.tileCount()));
    const RecordProgram program{soups, &perTile, fb.tilesX()};
    rasterizer.draw(pool, draws, state, program, fb);
    std::vector<Sample> all;
    for (const auto& t : perTile) all.insert(all.end(), t.begin(), t.end());
    return all;
}

Rasterized rasterize(const ThreadPool& pool, const TestScene& s) {
    Rasterized r;
    r.fb.resize(s.width, s.height);
    r.fb.clear(pool, {0, 0, 0, 1});
    const Mat4f clipFromWorld = s.camera.clipFromWorld(float(s.width) / float(s.height));
    raster::ClipVertices opaqueClip, transparentClip;
    raster::transformToClip(pool, clipFromWorld, s.opaque.positions, opaqueClip);
    raster::transformToClip(pool, clipFromWorld, s.transparent.positions, transparentClip);
    raster::DrawCall opaque{&opaqueClip, s.opaque.indices, raster::CullMode::None, 0};
    raster::DrawCall transparent{&transparentClip, s.transparent.indices, raster::CullMode::None,
                                 0};
    raster::Rasterizer rasterizer;
    rasterizer.draw(pool, std::span(&opaque, 1), raster::PassState{}, raster::DepthOnlyProgram{},
                    r.fb);
    raster::PassState equal;
    equal.depthFunc = raster::CompareFunc::Equal;
    equal.depthWrite = false;
    equal.colorWrite = false;
    r.opaque =
        record(pool, rasterizer, r.fb, std::span(&s.opaque, 1), std::span(&opaque, 1), equal);
    raster::PassState blended;
    blended.depthWrite = false;
    blended.colorWrite = false;
    r.transparent = record(pool, rasterizer, r.fb, std::span(&s.transparent, 1),
                           std::span(&transparent, 1), blended);
    return r;
}

// Whether `light` reaches world point p, judged more generously than the kernel (a list that
// passes this holds every light the kernel could find non-zero): d² < range²·(1 + 1e-6) in
// double, and inside the cone with 1e-6 of slack in the cosine.
bool reaches(const shading::PreparedLight& light, Vec3f p) {
    using K = shading::PreparedLight;
    if (light.kind == K::Kind::Directional) return true;
    const double lx = double(light.position.x) - p.x, ly = double(light.position.y) - p.y,
                 lz = double(light.position.z) - p.z;
    const double d2 = lx * lx + ly * ly + lz * lz;
    if (light.rangeLimited() && !(d2 < double(light.range2) * (1.0 + 1e-6))) return false;
    if (light.cone == K::Cone::None || d2 == 0) return true;
    const double d = std::sqrt(d2);
    const double c = -(lx * light.axis.x + ly * light.axis.y + lz * light.axis.z) / d;
    constexpr double kSlack = 1e-6;
    switch (light.cone) {
        case K::Cone::OpenGL:
            return c >= light.cosCutoff - kSlack;
        case K::Cone::Smooth:
            return c > light.cosOuter - kSlack && c >= light.cosCutoff - kSlack;
        case K::Cone::Lambert:
            return light.twoSided || c > -kSlack;
        default:
            return true;
    }
}

struct Check {
    size_t pairs = 0, listed = 0, samples = 0, misses = 0;
    std::string firstMisses;
};

// Every (sample, light) pair where the light reaches the sample's point must be in `list`. A
// miss is reported with where the sample's point projects, its view depth against the one its
// stored window depth gives, and its distance to the light.
template <class ListOf>
Check checkLists(const std::vector<Sample>& samples, std::span<const shading::PreparedLight> lights,
                 const CullingView& view, const ListOf& listOf) {
    Check c;
    for (const Sample& s : samples) {
        const std::span<const uint32_t> list = listOf(s);
        EXPECT_TRUE(std::is_sorted(list.begin(), list.end())) << "lists keep the light order";
        ++c.samples;
        c.listed += list.size();
        for (uint32_t i = 0; i < lights.size(); ++i) {
            if (!reaches(lights[i], s.p)) continue;
            ++c.pairs;
            if (std::binary_search(list.begin(), list.end(), i)) continue;
            if (++c.misses <= 5) {
                std::ostringstream m;
                const Vec3f v = view.viewFromWorld().point(s.p);
                m.precision(9);
                m << "light " << i << " missing at pixel (" << s.x << ", " << s.y << ") depth "
                  << s.depth << " (view depth " << view.viewDepth(s.depth) << "; the point " << -v.z
                  << " at pixel " << view.pixelX(v) << ", " << view.pixelY(v) << ", distance "
                  << length(lights[i].position - s.p) << " of range " << lights[i].range << "); ";
                c.firstMisses += m.str();
            }
        }
    }
    return c;
}

void runScene(uint64_t seed, bool orthographic) {
    const ThreadPool pool(2);
    const TestScene s = randomScene(seed, orthographic);
    const Rasterized r = rasterize(pool, s);
    ASSERT_GT(r.opaque.size(), size_t(s.width * s.height / 2));
    ASSERT_GT(r.transparent.size(), 100u);
    const float aspect = float(s.width) / float(s.height);
    const CullingView view(s.camera.clipFromView(aspect), s.camera.viewFromWorld(), s.width,
                           s.height);
    const std::string what = std::string(orthographic ? "orthographic" : "perspective") + " seed " +
                             std::to_string(seed);

    // Forward+: opaque lists for the visible points, transparent lists for transparent ones.
    ForwardPlusPipeline fp;
    fp.cull(pool, s.lights, view, r.fb, true);
    constexpr int T = ForwardPlusPipeline::kTileSize;
    const Check opaque = checkLists(r.opaque, s.lights, view, [&](const Sample& x) {
        return fp.opaqueIndices(x.x / T, x.y / T);
    });
    EXPECT_EQ(opaque.misses, 0u) << what << " Forward+ opaque: " << opaque.firstMisses;
    EXPECT_GT(opaque.pairs, opaque.samples) << what << ": lights reach the scene";
    const Check transparent = checkLists(r.transparent, s.lights, view, [&](const Sample& x) {
        return fp.transparentIndices(x.x / T, x.y / T);
    });
    EXPECT_EQ(transparent.misses, 0u)
        << what << " Forward+ transparent: " << transparent.firstMisses;
    // The copies are the indexed lights, in order.
    for (int ty = 0; ty < fp.tilesY(); ty += 3)
        for (int tx = 0; tx < fp.tilesX(); tx += 3) {
            const auto idx = fp.opaqueIndices(tx, ty);
            const auto copies = fp.opaqueLights(tx, ty);
            ASSERT_EQ(idx.size(), copies.size());
            for (size_t k = 0; k < idx.size(); ++k)
                EXPECT_EQ(copies[k].position, s.lights[idx[k]].position);
        }

    // Clustered: every fragment reads the cluster of its own depth; lists for every cluster,
    // and for the occupied ones only (from the depth pre-pass, as the pipeline runs).
    Check clusters;
    for (bool occupiedOnly : {false, true}) {
        ClusteredPipeline cl;
        cl.cull(pool, s.lights, view, occupiedOnly ? &r.fb : nullptr, true);
        const auto clusterList = [&](const Sample& x) {
            return cl.clusterIndices(cl.clusterOf(x.x, x.y, x.depth));
        };
        const std::string how = occupiedOnly ? " (occupied clusters)" : " (all clusters)";
        clusters = checkLists(r.opaque, s.lights, view, clusterList);
        EXPECT_EQ(clusters.misses, 0u)
            << what << " clustered" << how << ": " << clusters.firstMisses;
        const Check t = checkLists(r.transparent, s.lights, view, clusterList);
        EXPECT_EQ(t.misses, 0u) << what << " clustered transparent" << how << ": " << t.firstMisses;
    }

    // Tightness, for the record: lights listed per sample against lights reaching it.
    std::cout << what << ": lights reaching a visible point "
              << double(opaque.pairs) / opaque.samples << " on average; listed per Forward+ tile "
              << double(opaque.listed) / opaque.samples << ", per cluster "
              << double(clusters.listed) / clusters.samples << " (of " << s.lights.size() << ")\n";
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Exactness against brute force.

TEST(LightCullingExact, PerspectiveRandomScenes) {
    for (uint64_t seed : {1u, 2u, 3u, 4u, 5u}) runScene(seed, false);
}

TEST(LightCullingExact, OrthographicRandomScenes) {
    for (uint64_t seed : {11u, 12u, 13u}) runScene(seed, true);
}

TEST(LightCullingExact, AtriumThroughItsOwnCamera) {
    // The benchmark hall: floors that run from behind the eye into the distance (clipped at the
    // near plane), columns and arches in front of far walls; generated lights of small and large
    // range and spots inside the hall.
    const ThreadPool pool(2);
    const Scene scene = makeBuiltinScene("atrium");
    const int width = 480, height = 270;
    const Camera& cam = scene.cameras[size_t(scene.activeCamera)];
    const Mat4f clipFromWorld = cam.clipFromWorld(float(width) / float(height));
    std::vector<Soup> soups(scene.objects.size());
    std::vector<raster::ClipVertices> clip(scene.objects.size());
    std::vector<raster::DrawCall> draws;
    for (size_t i = 0; i < scene.objects.size(); ++i) {
        const Object& o = scene.objects[i];
        const Mesh& mesh = scene.meshes[size_t(o.mesh)];
        soups[i].indices = mesh.indices;
        for (const Vec3f& v : mesh.positions)
            soups[i].positions.push_back(o.worldFromObject.point(v));
        raster::transformToClip(pool, clipFromWorld, soups[i].positions, clip[i]);
        draws.push_back({&clip[i], soups[i].indices, raster::CullMode::None, uint32_t(i)});
    }
    raster::Framebuffer fb(width, height);
    fb.clear(pool, {0, 0, 0, 1});
    raster::Rasterizer rasterizer;
    rasterizer.draw(pool, draws, raster::PassState{}, raster::DepthOnlyProgram{}, fb);
    raster::PassState equal;
    equal.depthFunc = raster::CompareFunc::Equal;
    equal.depthWrite = false;
    equal.colorWrite = false;
    const std::vector<Sample> samples = record(pool, rasterizer, fb, soups, draws, equal);
    ASSERT_GT(samples.size(), size_t(width * height / 2));

    std::vector<Light> lights;
    for (const auto& [count, lo, hi] :
         {std::tuple{256, 1.0f, 2.0f}, std::tuple{32, 35.0f, 40.0f}}) {
        LightGeneratorSpec spec;
        spec.count = count;
        spec.seed = 2012;
        spec.bounds = atriumLightBounds();
        spec.rangeMin = lo;
        spec.rangeMax = hi;
        const std::vector<Light> more = generateLights(spec);
        lights.insert(lights.end(), more.begin(), more.end());
    }
    Rng rng(9);
    const Bounds3f hall = atriumLightBounds();
    for (int i = 0; i < 24; ++i) {
        Light l;
        SpotLight sp;
        sp.position = randomIn(rng, hall.lo, hall.hi);
        sp.direction = randomDirection(rng);
        sp.cone = i % 2 ? SpotLight::Cone::Smooth : SpotLight::Cone::OpenGL;
        sp.cutoffDeg = rng.uniform(3.0f, 60.0f);
        sp.outerDeg = sp.cutoffDeg;
        sp.innerDeg = sp.outerDeg * 0.5f;
        l.shape = sp;
        l.attenuation.range = rng.uniform(3.0f, 20.0f);
        lights.push_back(l);
    }
    const std::vector<shading::PreparedLight> prepared = shading::prepareLights(lights);
    const CullingView view(cam.clipFromView(float(width) / float(height)), cam.viewFromWorld(),
                           width, height);

    ForwardPlusPipeline fp;
    fp.cull(pool, prepared, view, fb, false);
    const Check tiles = checkLists(samples, prepared, view, [&](const Sample& x) {
        return fp.opaqueIndices(x.x / ForwardPlusPipeline::kTileSize,
                                x.y / ForwardPlusPipeline::kTileSize);
    });
    EXPECT_EQ(tiles.misses, 0u) << "Forward+: " << tiles.firstMisses;
    EXPECT_GT(tiles.pairs, 4 * tiles.samples);
    for (bool occupiedOnly : {false, true}) {
        ClusteredPipeline cl;
        cl.cull(pool, prepared, view, occupiedOnly ? &fb : nullptr, false);
        const Check c = checkLists(samples, prepared, view, [&](const Sample& x) {
            return cl.clusterIndices(cl.clusterOf(x.x, x.y, x.depth));
        });
        EXPECT_EQ(c.misses, 0u) << "clustered: " << c.firstMisses;
        if (occupiedOnly)
            std::cout << "atrium: lights reaching a visible point "
                      << double(tiles.pairs) / tiles.samples << " on average; listed per Forward+ "
                      << "tile " << double(tiles.listed) / tiles.samples << ", per cluster "
                      << double(c.listed) / c.samples << " (of " << prepared.size() << ")\n";
    }
}

TEST(LightCullingExact, DepthDiscontinuityInsideOneTile) {
    // A far wall and, in front of it, a thin near post covering a few columns of one tile; a
    // light that reaches only the wall behind the post and one that reaches only the post:
    // both must be in the tile's list (its depth range spans post to wall) and each in its
    // own cluster only.
    const ThreadPool pool(1);
    TestScene s;
    s.width = 64, s.height = 64;
    s.camera.eye = {0, 0, 10};
    s.camera.target = {0, 0, 0};
    s.camera.zNear = 0.5f;
    s.camera.zFar = 50.0f;
    s.opaque.quad({-20, -20, -20}, {40, 0, 0}, {0, 40, 0});   // the wall, depth 30
    s.opaque.quad({-0.1f, -5, 5}, {0.2f, 0, 0}, {0, 10, 0});  // the post, depth 5
    std::vector<Light> lights(2);
    lights[0].shape = PointLight{{3.0f, 0.0f, -19.0f}};  // lights the wall only
    lights[0].attenuation.range = 2.0f;
    lights[1].shape = PointLight{{0.0f, 0.0f, 5.5f}};  // lights the post only
    lights[1].attenuation.range = 0.7f;
    s.lights = shading::prepareLights(lights);
    const Rasterized r = rasterize(pool, s);
    const CullingView view(s.camera.clipFromView(1.0f), s.camera.viewFromWorld(), 64, 64);
    ForwardPlusPipeline fp;
    fp.cull(pool, s.lights, view, r.fb, false);
    // The tile holding the post's columns spans both depths and lists both lights.
    const TileDepth& d = fp.tileDepth(2, 1);
    EXPECT_LT(view.viewDepth(d.min), 6.0);
    EXPECT_GT(view.viewDepth(d.max), 29.0);
    const Check c = checkLists(r.opaque, s.lights, view, [&](const Sample& x) {
        return fp.opaqueIndices(x.x / 16, x.y / 16);
    });
    EXPECT_EQ(c.misses, 0u) << c.firstMisses;
    EXPECT_GT(c.pairs, 0u);
    ClusteredPipeline cl;
    cl.cull(pool, s.lights, view);
    const Check k = checkLists(r.opaque, s.lights, view, [&](const Sample& x) {
        return cl.clusterIndices(cl.clusterOf(x.x, x.y, x.depth));
    });
    EXPECT_EQ(k.misses, 0u) << k.firstMisses;
    // Clusters separate them: the post's cluster does not list the wall's light.
    const float postDepth = float(view.windowDepth(5.0));
    const auto post = cl.clusterIndices(cl.clusterOf(32, 32, postDepth));
    EXPECT_TRUE(std::find(post.begin(), post.end(), 0u) == post.end());
    EXPECT_TRUE(std::find(post.begin(), post.end(), 1u) != post.end());
}

// ---------------------------------------------------------------------------------------------
// The pieces.

TEST(LightCulling, DepthConversionsInvertEachOther) {
    for (bool ortho : {false, true}) {
        Camera c;
        c.projection = ortho ? Camera::Projection::Orthographic : Camera::Projection::Perspective;
        c.zNear = ortho ? -1.0f : 0.1f;
        c.zFar = 80.0f;
        const CullingView v(c.clipFromView(16.0f / 9.0f), c.viewFromWorld(), 1280, 720);
        EXPECT_EQ(v.orthographic(), ortho);
        EXPECT_NEAR(v.nearDepth(), c.zNear, 1e-4);
        EXPECT_NEAR(v.farDepth(), c.zFar, 1e-2);
        for (double d : {0.0, 0.1, 0.5, 0.9, 0.999, 1.0})
            EXPECT_NEAR(v.windowDepth(v.viewDepth(d)), d, 1e-9);
        float lo, hi;
        v.viewDepthRange(0.5, 0.5, lo, hi);
        EXPECT_LT(lo, v.viewDepth(0.5));
        EXPECT_GT(hi, v.viewDepth(0.5));
        // viewPoint lands on its pixel.
        const Vec3f p = v.viewPoint(100.5, 600.25, 7.0);
        EXPECT_NEAR(v.pixelX(p), 100.5, 1e-3);
        EXPECT_NEAR(v.pixelY(p), 600.25, 1e-3);
        EXPECT_NEAR(-p.z, 7.0f, 1e-5f);
    }
}

TEST(LightCulling, IntersectsNeverMissesAPointOfTheCell) {
    // Random cells and lights; points sampled inside each cell; a point inside the light's
    // sphere and cone means intersects() must hold (and contains() must imply intersects()).
    Rng rng(7);
    for (bool ortho : {false, true}) {
        Camera cam;
        cam.projection = ortho ? Camera::Projection::Orthographic : Camera::Projection::Perspective;
        cam.orthoHeight = 10.0f;
        cam.zNear = 0.2f;
        cam.zFar = 60.0f;
        const CullingView view(cam.clipFromView(16.0f / 9.0f), Mat4f::identity(), 320, 180);
        size_t tested = 0, hits = 0;
        for (int trial = 0; trial < 3000; ++trial) {
            const int size = 1 << (4 + int(rng.next() % 3));
            const int px0 = int(rng.next() % uint32_t(320 / size)) * size;
            const int py0 = int(rng.next() % uint32_t(180 / size + 1)) * size;
            const int px1 = std::min(px0 + size, 320), py1 = std::min(py0 + size, 180);
            if (py0 >= 180) continue;
            const float d0 = rng.uniform(0.2f, 40.0f), d1 = d0 + rng.uniform(0.0f, 20.0f);
            const FrustumCell cell = frustumCell(view, px0, py0, px1, py1, d0, d1);
            Light light;
            const Vec3f centre = view.viewPoint(rng.uniform(-50, 370), rng.uniform(-50, 230),
                                                rng.uniform(-2.0f, 65.0f));
            if (trial % 3 == 0) {
                SpotLight sp;
                sp.position = centre;
                sp.direction = randomDirection(rng);
                sp.cone = trial % 2 ? SpotLight::Cone::Smooth : SpotLight::Cone::OpenGL;
                sp.cutoffDeg = rng.uniform(1.0f, 90.0f);
                sp.outerDeg = rng.uniform(1.0f, 120.0f);
                sp.innerDeg = sp.outerDeg * 0.5f;
                light.shape = sp;
            } else {
                light.shape = PointLight{centre};
            }
            light.attenuation.range = rng.uniform(0.1f, 8.0f);
            const shading::PreparedLight pl = shading::prepareLights(std::span(&light, 1))[0];
            const CullLight cl = cullLight(pl, view);
            const bool says = intersects(cl, cell);
            if (contains(cl, cell)) {
                EXPECT_TRUE(says);
            }
            for (int k = 0; k < 64; ++k) {
                const Vec3f p =
                    view.viewPoint(rng.uniform(float(px0), float(px1)),
                                   rng.uniform(float(py0), float(py1)), rng.uniform(d0, d1));
                ++tested;
                if (!reaches(pl, p)) continue;
                ++hits;
                ASSERT_TRUE(says) << "trial " << trial << ": a point of the cell is lit";
            }
        }
        EXPECT_GT(hits, tested / 100) << "the test means something";
    }
}

TEST(LightCulling, TheCornerCaseIsRejected) {
    // A sphere beside a tile frustum's corner: inside the half-space of each of the four side
    // planes, yet touching no point of the frustum. The box test rejects it.
    Camera cam;
    cam.zNear = 0.1f;
    cam.zFar = 100.0f;
    const CullingView view(cam.clipFromView(1.0f), Mat4f::identity(), 256, 256);
    const FrustumCell cell = frustumCell(view, 128, 128, 144, 144, 10.0f, 10.5f);
    // The corner at (px 144, py 144, depth 10); move diagonally outwards in x and y.
    const Vec3f corner = view.viewPoint(144, 144, 10.0);
    const float r = 0.2f;
    Light l;
    l.shape = PointLight{corner + Vec3f{0.19f, -0.19f, 0.0f}};
    l.attenuation.range = r;
    const CullLight c = cullLight(shading::prepareLights(std::span(&l, 1))[0], view);
    int insideAll = 0;
    for (const Vec4f& p : cell.planes) insideAll += dot(p.xyz(), c.center) + p.w > -c.radius;
    EXPECT_EQ(insideAll, 4) << "the planes alone would keep it";
    EXPECT_FALSE(intersects(c, cell));
}

TEST(LightCulling, TileRectanglesHoldEveryTileTheSphereCovers) {
    Rng rng(3);
    Camera cam;
    cam.zNear = 0.1f;
    cam.zFar = 80.0f;
    cam.fovYDeg = 60.0f;
    const CullingView view(cam.clipFromView(16.0f / 9.0f), Mat4f::identity(), 1280, 720);
    for (int trial = 0; trial < 2000; ++trial) {
        Light l;
        l.shape = PointLight{view.viewPoint(rng.uniform(-300, 1580), rng.uniform(-300, 1020),
                                            rng.uniform(-3.0f, 70.0f))};
        l.attenuation.range = rng.uniform(0.05f, 10.0f);
        const CullLight c = cullLight(shading::prepareLights(std::span(&l, 1))[0], view);
        const TileRect rect = tileRect(c, view, 16, 80, 45);
        // Points of the sphere beyond the near plane project into the rectangle's tiles.
        for (int k = 0; k < 200; ++k) {
            const Vec3f p =
                c.center + randomDirection(rng) * (l.attenuation.range * std::cbrt(rng.uniform()));
            if (-p.z < cam.zNear || -p.z > cam.zFar) continue;
            const double px = view.pixelX(p), py = view.pixelY(p);
            if (px < 0 || px >= 1280 || py < 0 || py >= 720) continue;
            const int tx = int(px) / 16, ty = int(py) / 16;
            ASSERT_TRUE(tx >= rect.x0 && tx <= rect.x1 && ty >= rect.y0 && ty <= rect.y1)
                << "trial " << trial << " tile " << tx << "," << ty;
        }
    }
}

TEST(LightCulling, ClusterSlicesAreMonotoneAndCoverTheDepthRange) {
    const ThreadPool pool(1);
    Camera cam;
    cam.zNear = 0.1f;
    cam.zFar = 80.0f;
    const CullingView view(cam.clipFromView(16.0f / 9.0f), Mat4f::identity(), 1280, 720);
    ClusteredPipeline cl;
    cl.cull(pool, {}, view);
    EXPECT_EQ(cl.tilesX(),
              (1280 + ClusteredPipeline::kTileSize - 1) / ClusteredPipeline::kTileSize);
    EXPECT_EQ(cl.tilesY(), (720 + ClusteredPipeline::kTileSize - 1) / ClusteredPipeline::kTileSize);
    EXPECT_EQ(cl.sliceOf(0.0f), 0);
    EXPECT_EQ(cl.sliceOf(1.0f), ClusteredPipeline::kSlices - 1);
    int previous = 0;
    for (float d = 0.0f; d <= 1.0f; d += 1e-4f) {
        const int s = cl.sliceOf(d);
        EXPECT_GE(s, previous);
        EXPECT_GE(d, cl.sliceBound(s));
        EXPECT_LT(d, cl.sliceBound(s + 1));
        previous = s;
    }
    // Exponential slices: each about (far/near)^(1/32) = 1.23 deeper than the last.
    for (int s = 1; s + 1 < ClusteredPipeline::kSlices; ++s) {
        const double a = view.viewDepth(cl.sliceBound(s)), b = view.viewDepth(cl.sliceBound(s + 1));
        EXPECT_NEAR(b / a, std::pow(800.0, 1.0 / 32.0), 1e-3);
    }
    // The cells of the first and last slices reach the near and far planes.
    EXPECT_LE(cl.clusterCell(0).depthMin, cam.zNear);
    EXPECT_GE(cl.clusterCell(ClusteredPipeline::kSlices - 1).depthMax, cam.zFar);
}

TEST(LightCulling, HeatmapRamp) {
    EXPECT_EQ(heatmapColor(0), Vec3f(0.0f));
    EXPECT_EQ(heatmapColor(kHeatmapMax), Vec3f(1.0f));
    EXPECT_EQ(heatmapColor(100000), Vec3f(1.0f));
    const Vec3f one = heatmapColor(1);
    EXPECT_EQ(one.x, 0.0f);
    EXPECT_EQ(one.y, 0.0f);
    EXPECT_GT(one.z, 0.3f);  // dark blue
    // Past blue towards green, then yellow and red, by 255.
    EXPECT_GT(heatmapColor(8).y, 0.0f);
    EXPECT_GT(heatmapColor(60).x, 0.5f);
    EXPECT_GT(heatmapColor(255).y, 0.9f);
}
