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
#include <benchmark/benchmark.h>

#include <vector>

#include "core/parallel.h"
#include "raytrace/embree_scene.h"
#include "raytrace/primary_hits.h"
#include "raytrace/shadow_rays.h"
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

}  // namespace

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
