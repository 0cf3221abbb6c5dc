// Google Benchmark microbenchmarks of the raster core: the geometry stage (clip, setup, bin)
// and the raster stage (coverage + depth test/write) on synthetic triangle soups, small
// (10–50 pixels) and large, at 1280×720.
#include <benchmark/benchmark.h>

#include "core/rng.h"
#include "raster/rasterizer.h"

using namespace lucerna;
using namespace lucerna::raster;

namespace {

constexpr int kWidth = 1280, kHeight = 720;

// `count` triangles with random screen positions and depths, each spanning about `size`
// pixels per side (area ≈ size²/2), counter-clockwise so back-face culling keeps them.
struct Soup {
    ClipVertices clip;
    std::vector<uint32_t> indices;
    Soup(int count, float size, uint64_t seed) {
        Rng rng(seed);
        for (int i = 0; i < count; ++i) {
            float cx = rng.uniform(0, kWidth), cy = rng.uniform(0, kHeight);
            float z = rng.uniform(-0.9f, 0.9f);
            float ox[3] = {0, size, 0}, oy[3] = {0, 0, size};
            for (int k = 0; k < 3; ++k) {
                float px = cx + ox[k] + rng.uniform(-0.2f, 0.2f) * size;
                float py = cy - oy[k] + rng.uniform(-0.2f, 0.2f) * size;
                clip.x.push_back(2 * px / kWidth - 1);
                clip.y.push_back(1 - 2 * py / kHeight);
                clip.z.push_back(z);
                clip.w.push_back(1);
                indices.push_back(uint32_t(indices.size()));
            }
        }
    }
};

void runDepthPass(benchmark::State& state, int count, float size) {
    const int threads = int(state.range(0));
    Soup soup(count, size, 1);
    ThreadPool pool(threads);
    Framebuffer fb(kWidth, kHeight);
    Rasterizer r;
    DrawCall draw{&soup.clip, soup.indices, CullMode::Back, 0};
    RasterStats s;
    for (auto _ : state) {
        fb.clearDepth(1);
        s = r.draw(pool, {&draw, 1}, PassState{}, DepthOnlyProgram{}, fb);
        benchmark::DoNotOptimize(fb.depth(0));
    }
    state.counters["triangles/s"] =
        benchmark::Counter(double(count), benchmark::Counter::kIsIterationInvariantRate);
    state.counters["setup_ms"] = s.setupMs;
    state.counters["raster_ms"] = s.rasterMs;
}

void BM_DepthPass_1M_SmallTriangles(benchmark::State& state) {
    runDepthPass(state, 1'000'000, 7.0f);  // ~25 px each
}
void BM_DepthPass_2k_LargeTriangles(benchmark::State& state) {
    runDepthPass(state, 2000, 300.0f);  // ~45k px each
}

void BM_SetupAndBin_1M(benchmark::State& state) {
    Soup soup(1'000'000, 7.0f, 2);
    ThreadPool pool(int(state.range(0)));
    BinnedGeometry binned;
    DrawCall draw{&soup.clip, soup.indices, CullMode::Back, 0};
    for (auto _ : state) {
        setupAndBin(pool, {&draw, 1}, kWidth, kHeight, binned);
        benchmark::DoNotOptimize(binned.batches.data());
    }
    state.counters["triangles/s"] =
        benchmark::Counter(1e6, benchmark::Counter::kIsIterationInvariantRate);
}

}  // namespace

BENCHMARK(BM_DepthPass_1M_SmallTriangles)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_DepthPass_2k_LargeTriangles)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_SetupAndBin_1M)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
