// Google Benchmark of the ray-traced shadows (src/raytrace/shadow_rays.h): shadow rays per
// second on the built-in atrium (205,704 triangles, RTC_SCENE_FLAG_ROBUST, build quality high).
// The receivers are the first hits of 1280×720 camera rays from the atrium's camera (intersect,
// so the points are exactly on the triangles); rays are counted per surface point (misses cast
// none). Variants, each on 1 and 2 threads:
//   BM_HardPoint        one point light in the hall, 16-ray packets (rtcOccluded16)
//   BM_HardPointSingle  the same, one rtcOccluded1 call per ray
//   BM_HardSun          a directional light (rays with tfar = ∞), packets
//   BM_SoftRect16       a 2 m × 2 m rectangle light, N = 16 stratified rays per point, packets
//   BM_Primary          the camera rays themselves (rtcIntersect1, closest hit), for comparison
// Measured (2-core Zen 5, shared and loaded machine; medians of nine invocations of three
// repetitions; rays/s on 1 thread, wall clock, and per CPU-second in brackets):
//   HardPoint 17.4 M (25.0 M)   HardPointSingle 4.9 M (7.3 M)   HardSun 19.3 M (34.1 M)
//   SoftRect16 18.1 M (32.6 M)  Primary 2.4 M (3.2 M)
// 2 threads gained little only because the machine was saturated while measuring (see
// docs/techniques/raytraced-shadows.md).
//
// The renderer against raw Embree on the same rays (docs/techniques/ray-tracing-speed.md): the
// camera rays of the Whitted method's primary pass (1 spp, pixel centres, 4×4 blocks of 16 in
// 16×16 tiles, global::CameraRays) and the shadow rays the illumination kernel asks for at
// their hits (groups of four lights skipped when no lane is in range, as accumulateRuns does;
// 3,700,560 on the atrium, the renderer's own count):
//   BM_WhittedPrimaryShadow  the renderer's Whitted frame (1 spp) of the atrium with every
//                            material's reflectivity 0 and opacity 1, timed by its trace pass
//                            (hits, shading, shadow rays; not the BVH build)
//   BM_RawPrimaryShadow16    rtcIntersect16 over the camera rays, then rtcOccluded16 over the
//                            shadow rays (the hit points computed once, outside the timing)
//   BM_RawPrimary16          rtcIntersect16 over the camera rays alone
//   BM_RawPrimary1           the same rays, one rtcIntersect1 call each
// Measured (2-core Zen 5, AVX-512; medians of three repetitions; primary + shadow rays per
// second, wall clock):
//   1 thread:  WhittedPrimaryShadow 29.8 M (155 ms)  RawPrimaryShadow16 40.2 M (115 ms): 74 %
//   2 threads: WhittedPrimaryShadow 54.3 M (85 ms)   RawPrimaryShadow16 65.7 M (70 ms): 83 %
//   camera rays alone, 1 thread: RawPrimary16 34.5 M/s, RawPrimary1 7.1 M/s (4.8× for packets)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <limits>
#include <vector>

#include "core/frame_stats.h"
#include "core/parallel.h"
#include "global/camera_rays.h"
#include "raytrace/embree_scene.h"
#include "raytrace/primary_hits.h"
#include "raytrace/shadow_rays.h"
#include "render/renderer.h"
#include "scene/builtin_scenes.h"
#include "shading/illumination.h"

using namespace lucerna;
using namespace lucerna::raytrace;

namespace {

constexpr int kWidth = 1280, kHeight = 720;

// Built once: the scene, its BVH (on 2 threads) and the receivers.
struct Atrium {
    Scene scene = makeBuiltinScene("atrium");
    ThreadPool buildPool{2};
    EmbreeScene rt{scene, buildPool};
    PrimaryHits hits =
        tracePrimaryHits(rt, scene.cameras[size_t(scene.activeCamera)], kWidth, kHeight, buildPool);
    std::vector<float> out = std::vector<float>(hits.px.size());
};
Atrium& atrium() {
    static Atrium a;
    return a;
}

Light pointLight() {
    Light l;
    l.shape = PointLight{{-6.0f, 7.5f, 1.5f}};
    return l;
}
Light sun() {
    Light l;
    l.shape = DirectionalLight{{-0.35f, -1.0f, -0.25f}};
    return l;
}
Light rectLight() {
    Light l;
    AreaLight a;
    a.position = {0.0f, 12.0f, 0.0f};
    a.normal = {0, -1, 0};
    a.halfWidth = a.halfHeight = 1.0f;
    l.shape = a;
    return l;
}
shading::PreparedLight prepared(const Light& light) {
    return shading::prepareLights(std::span<const Light>(&light, 1)).at(0);
}

void setRate(benchmark::State& state, double raysPerIteration) {
    state.counters["rays/s"] =
        benchmark::Counter(raysPerIteration, benchmark::Counter::kIsIterationInvariantRate);
    state.counters["points"] = double(atrium().hits.hitCount);
}

void hard(benchmark::State& state, const Light& light, RayMode mode) {
    Atrium& a = atrium();
    ThreadPool pool(int(state.range(0)));
    const shading::PreparedLight pl = prepared(light);
    for (auto _ : state) {
        hardShadows(a.rt, a.hits.points(), pl, a.out, pool, mode);
        benchmark::DoNotOptimize(a.out.data());
    }
    setRate(state, double(a.hits.hitCount));
}

void BM_HardPoint(benchmark::State& state) {
    hard(state, pointLight(), RayMode::Packet16);
}
void BM_HardPointSingle(benchmark::State& state) {
    hard(state, pointLight(), RayMode::Single);
}
void BM_HardSun(benchmark::State& state) {
    hard(state, sun(), RayMode::Packet16);
}

void BM_SoftRect16(benchmark::State& state) {
    Atrium& a = atrium();
    ThreadPool pool(int(state.range(0)));
    const Light light = rectLight();
    SoftShadowOptions options;
    options.samples = 16;
    for (auto _ : state) {
        softShadows(a.rt, a.hits.points(), light, options, a.out, pool);
        benchmark::DoNotOptimize(a.out.data());
    }
    setRate(state, double(a.hits.hitCount) * options.samples);
}

void BM_Primary(benchmark::State& state) {
    Atrium& a = atrium();
    ThreadPool pool(int(state.range(0)));
    const Camera& camera = a.scene.cameras[size_t(a.scene.activeCamera)];
    for (auto _ : state) {
        PrimaryHits hits = tracePrimaryHits(a.rt, camera, kWidth, kHeight, pool);
        benchmark::DoNotOptimize(hits.hitCount);
    }
    state.counters["rays/s"] =
        benchmark::Counter(double(kWidth) * kHeight, benchmark::Counter::kIsIterationInvariantRate);
}

// ---------------------------------------------------------------------------------------------
// The renderer against raw Embree on the same rays: the camera rays of Whitted's primary pass
// (1 spp, pixel centres, 4×4 blocks of 16 in 16×16 tiles, global::CameraRays) and the shadow
// rays from their hits to every light that casts shadows.

using simd::FloatL;
using simd::MaskL;
using Vec3L = shading::Vec3T<FloatL>;

// The atrium whose materials neither reflect nor transmit: a Whitted frame of it traces the
// camera rays and the shadow rays of their hits, nothing else.
Scene flatAtrium() {
    Scene s = atrium().scene;
    for (Material& m : s.materials) m.reflectivity = 0.0f, m.opacity = 1.0f;
    return s;
}

// The camera, the shadowed lights and the hits of the camera rays (position, geometric normal
// on the ray's side; NaN for a miss), built once.
struct WhittedRays {
    global::CameraRays camera{atrium().scene.cameras[size_t(atrium().scene.activeCamera)], kWidth,
                              kHeight};
    std::vector<shading::PreparedLight> lights;
    std::vector<uint8_t> casts;  // per scene light
    std::vector<float> points;
    int64_t shadowRays = 0;

    WhittedRays() {
        const Scene& scene = atrium().scene;
        const RenderSettings settings;
        casts.assign(scene.lights.size(), 0);
        int count = 0;
        for (size_t i = 0; i < scene.lights.size(); ++i)
            if (scene.lights[i].castsShadows && count < settings.shadowOptions.maxLights)
                casts[i] = 1, ++count;
        lights = shading::prepareLights(scene.lights, settings.shadowOptions.areaSamples);
        const EmbreeScene& rt = atrium().rt;
        points.assign(size_t(kWidth) * kHeight * 6, std::numeric_limits<float>::quiet_NaN());
        global::forEachBlock(camera, atrium().buildPool, [&](int bx, int by) {
            MaskL active;
            const RayL ray = camera.blockRays(bx, by, active);
            const HitL hits = rt.intersect(ray, active, true);
            for (int j = 0; j < simd::kLanes; ++j) {
                const Hit h = hits.lane(j);
                if (!h.valid()) continue;
                const Vec3f x = rt.hitPoint(h);
                Vec3f n = rt.geometricNormal(h);
                if (dot(n, Vec3f{ray.direction.x[j], ray.direction.y[j], ray.direction.z[j]}) > 0)
                    n = n * -1.0f;
                float* q =
                    points.data() + 6 * (size_t(by + (j >> 2)) * kWidth + size_t(bx + (j & 3)));
                q[0] = x.x, q[1] = x.y, q[2] = x.z, q[3] = n.x, q[4] = n.y, q[5] = n.z;
            }
        });
        shadowRays = occludedPass(atrium().buildPool);
    }

    // The lights the renderer's kernel traces shadow rays to at a packet (illumination.h,
    // accumulateRuns, Interleaved4): groups of four, then one by one; a group is skipped when
    // no lane is within the range of any of its lights; lights that cast shadows only.
    std::vector<uint8_t> lightsTraced(const Vec3L& p, const MaskL& surface) const {
        const int count = int(lights.size());
        std::vector<uint8_t> inRange(lights.size(), 0), traced(lights.size(), 0);
        for (int k = 0; k < count; ++k) {
            const shading::PreparedLight& l = lights[size_t(k)];
            const Vec3L L{FloatL(l.position.x) - p.x * FloatL(l.w),
                          FloatL(l.position.y) - p.y * FloatL(l.w),
                          FloatL(l.position.z) - p.z * FloatL(l.w)};
            inRange[size_t(k)] = simd::any(surface && dot(L, L) < FloatL(l.range2));
        }
        int k = 0;
        for (; k + 4 <= count; k += 4) {
            const bool any = inRange[size_t(k)] || inRange[size_t(k) + 1] ||
                             inRange[size_t(k) + 2] || inRange[size_t(k) + 3];
            for (int j = k; j < k + 4; ++j) traced[size_t(j)] = any;
        }
        for (; k < count; ++k) traced[size_t(k)] = inRange[size_t(k)];
        for (int j = 0; j < count; ++j)
            traced[size_t(j)] = traced[size_t(j)] && casts[size_t(lights[size_t(j)].source)];
        return traced;
    }

    // rtcOccluded16 for every block and the lights the kernel would trace; returns the rays.
    int64_t occludedPass(const ThreadPool& pool) const {
        const EmbreeScene& rt = atrium().rt;
        const float scale = rt.triangleScale();
        std::atomic<int64_t> rays{0};
        global::forEachBlock(camera, pool, [&](int bx, int by) {
            float lanes[6][simd::kLanes];
            for (int j = 0; j < simd::kLanes; ++j) {
                const int x = bx + (j & 3), y = by + (j >> 2);
                const bool inside = x < kWidth && y < kHeight;
                const float* q = points.data() + 6 * (size_t(y) * kWidth + size_t(x));
                for (int c = 0; c < 6; ++c)
                    lanes[c][j] = inside ? q[c] : std::numeric_limits<float>::quiet_NaN();
            }
            const Vec3L p{simd::loadUnaligned(lanes[0]), simd::loadUnaligned(lanes[1]),
                          simd::loadUnaligned(lanes[2])};
            const Vec3L ng{simd::loadUnaligned(lanes[3]), simd::loadUnaligned(lanes[4]),
                           simd::loadUnaligned(lanes[5])};
            const MaskL surface = isSurface(p, ng);
            if (simd::none(surface)) return;
            int64_t n = 0;
            const std::vector<uint8_t> traced = lightsTraced(p, surface);
            for (size_t k = 0; k < lights.size(); ++k) {
                if (!traced[k]) continue;
                const RayL ray = shadowRay(p, ng, lights[k], scale);
                const MaskL valid = surface && (ray.tfar > ray.tnear);
                benchmark::DoNotOptimize(rt.occluded(ray, valid, true));
                n += simd::popcount(valid);
            }
            rays.fetch_add(n, std::memory_order_relaxed);
        });
        return rays.load();
    }

    void primary16(const ThreadPool& pool) const {
        global::forEachBlock(camera, pool, [&](int bx, int by) {
            MaskL active;
            const RayL ray = camera.blockRays(bx, by, active);
            benchmark::DoNotOptimize(atrium().rt.intersect(ray, active, true));
        });
    }

    void primary1(const ThreadPool& pool) const {
        global::forEachBlock(camera, pool, [&](int bx, int by) {
            MaskL active;
            const RayL ray = camera.blockRays(bx, by, active);
            const uint32_t bits = simd::bitsFromMask(active);
            for (int j = 0; j < simd::kLanes; ++j) {
                if (!((bits >> j) & 1u)) continue;
                Ray one;
                one.origin = {ray.origin.x[j], ray.origin.y[j], ray.origin.z[j]};
                one.direction = {ray.direction.x[j], ray.direction.y[j], ray.direction.z[j]};
                one.tnear = ray.tnear[j];
                one.tfar = ray.tfar[j];
                benchmark::DoNotOptimize(atrium().rt.intersect(one));
            }
        });
    }
};
WhittedRays& whittedRays() {
    static WhittedRays w;
    return w;
}

void setPrimaryShadowRate(benchmark::State& state, double rays) {
    state.counters["rays/s"] =
        benchmark::Counter(rays, benchmark::Counter::kIsIterationInvariantRate);
}

// The renderer's Whitted frame of the flat atrium, timed by its trace pass (the BVH build and
// the average and resolve passes left out): the primary and shadow rays it traced per second.
void BM_WhittedPrimaryShadow(benchmark::State& state) {
    const Scene scene = flatAtrium();
    Renderer renderer(int(state.range(0)));
    RenderSettings settings;
    settings.width = kWidth;
    settings.height = kHeight;
    settings.method = RenderMethod::Whitted;
    settings.trace.spp = 1;
    Frame frame;
    renderer.render(scene, settings, frame);  // warm-up
    int64_t rays = 0;
    for (auto _ : state) {
        renderer.render(scene, settings, frame);
        state.SetIterationTime(passMs(frame.stats, "trace") * 1e-3);
        rays = frame.stats.primaryRays + frame.stats.shadowRays;
    }
    setPrimaryShadowRate(state, double(rays));
    state.counters["shadow rays"] = double(frame.stats.shadowRays);
}

// Raw Embree on the same rays: rtcIntersect16 over the camera rays, then rtcOccluded16 over the
// shadow rays of their hits.
void BM_RawPrimaryShadow16(benchmark::State& state) {
    const WhittedRays& w = whittedRays();
    ThreadPool pool(int(state.range(0)));
    for (auto _ : state) {
        w.primary16(pool);
        benchmark::DoNotOptimize(w.occludedPass(pool));
    }
    setPrimaryShadowRate(state, double(kWidth) * kHeight + double(w.shadowRays));
    state.counters["shadow rays"] = double(w.shadowRays);
}

// The camera rays alone: rtcIntersect16 packets, and one rtcIntersect1 call per ray.
void BM_RawPrimary16(benchmark::State& state) {
    const WhittedRays& w = whittedRays();
    ThreadPool pool(int(state.range(0)));
    for (auto _ : state) w.primary16(pool);
    setPrimaryShadowRate(state, double(kWidth) * kHeight);
}
void BM_RawPrimary1(benchmark::State& state) {
    const WhittedRays& w = whittedRays();
    ThreadPool pool(int(state.range(0)));
    for (auto _ : state) w.primary1(pool);
    setPrimaryShadowRate(state, double(kWidth) * kHeight);
}

}  // namespace

BENCHMARK(BM_WhittedPrimaryShadow)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RawPrimaryShadow16)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RawPrimary16)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RawPrimary1)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

BENCHMARK(BM_HardPoint)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_HardPointSingle)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_HardSun)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SoftRect16)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Primary)
    ->ArgName("threads")
    ->Arg(1)
    ->Arg(2)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
