// Google Benchmark of the illumination kernel (src/shading/illumination.h): pixel-light
// evaluations per second for Blinn-Phong with per-pixel shininess and range-windowed inverse-
// square attenuation, over a 1280×720 SoA G-buffer-like set of points and 64 point lights.
// Every point lies inside every light's range (the window is evaluated, never skipped), so the
// rate counts real evaluations. Variants: the scalar reference (std::pow; run on 1/16 of the
// points, the rate is per evaluation all the same), the lanes one light at a time, the lanes
// four lights interleaved, and the interleaved lanes without FTZ/DAZ; 1 and 2 threads.
//
// Measured (2-core AMD Zen 5, AVX-512, GCC 12, -O3; a shared machine where other builds ran
// most of the time: best of 6–9 invocations of the median of 3 repetitions, before and after
// the rewrite of the kernel run alternately), pixel-light evaluations per second:
//                                  before (PR 3)          now
//   scalar reference (std::pow)   0.031e9 / 0.059e9      0.031e9 / 0.054e9     (1 / 2 threads)
//   lanes, one light at a time    0.50e9  / 0.91e9       0.90e9  / 1.74e9
//   lanes, four interleaved       0.50e9  / 0.95e9       1.23e9  / 2.27e9
//   lanes, interleaved, no FTZ    0.35e9                 0.95e9
// The target, 2e9 on 2 threads, is met in quiet moments (2.08–2.27e9); with another
// build on the second core the 2-thread figure drops to ~1.1e9. Typical medians on the busy
// machine: 1.03–1.23e9 on one thread.
//
// AVX2 without AVX-512 (2-core AMD Zen 3, GCC 12, -O3 -march=native; load average ~3–4 from two
// other builds, so the 2-thread figures do not scale): medians of 5 repetitions, two rounds,
// before (FloatL = two __m256 with bitset masks) and after the kernel ran on native 8-lane
// halves (illumination.h, detail::shadeParts), pixel-light evaluations per second:
//                                  before                 after                  (1 / 2 threads)
//   scalar reference (std::pow)   0.015–0.018e9          0.016e9
//   lanes, one light at a time    0.10e9  / 0.10e9       0.19–0.21e9 / 0.18–0.22e9
//   lanes, four interleaved       0.13e9  / 0.13–0.14e9  0.40–0.42e9 / 0.37–0.39e9
// On this machine four interleaved lights beat two (1.1×) and one (1.3×) on the halves too,
// although four lights' temporaries spill some of the 16 ymm registers.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "core/aligned.h"
#include "core/parallel.h"
#include "core/rng.h"
#include "shading/fast_math.h"
#include "shading/illumination.h"
#include "simd/float_mode.h"

using namespace lucerna;
using namespace lucerna::shading;

namespace {

constexpr int kWidth = 1280, kHeight = 720, kLights = 64;

struct GBuffer {
    AlignedVector<float> c[22];  // position, normal, view, mA, mD, mS, mE (xyz each), h
    AlignedVector<float> out[3];
    int64_t count = 0;
    explicit GBuffer(int64_t n) : count(n) {
        for (auto& v : c) v.resize(size_t(n));
        for (auto& v : out) v.resize(size_t(n));
        Rng rng(7);
        const Vec3f eye{0, 8, 30};
        for (int64_t i = 0; i < n; ++i) {
            const size_t k = size_t(i);
            // A 40 × 22 floor seen from the eye; normals tilted a little.
            const Vec3f p{-20 + 40 * float(i % kWidth) / kWidth, rng.uniform(-0.05f, 0.05f),
                          -11 + 22 * float((i / kWidth) % kHeight) / kHeight};
            const Vec3f nrm =
                normalize(Vec3f{rng.uniform(-0.2f, 0.2f), 1, rng.uniform(-0.2f, 0.2f)});
            const Vec3f v = normalize(eye - p);
            const Vec3f vals[7] = {p,           nrm,        v, Vec3f{0.1f}, Vec3f{0.7f, 0.6f, 0.5f},
                                   Vec3f{0.5f}, Vec3f{0.0f}};
            for (int a = 0; a < 7; ++a)
                for (int b = 0; b < 3; ++b) c[3 * a + b][k] = vals[a][b];
            c[21][k] = rng.uniform(1, 128);  // per-pixel shininess
        }
    }
    SurfaceArrays arrays() const {
        const auto ch = [&](int a) {
            return InputChannels{c[3 * a].data(), c[3 * a + 1].data(), c[3 * a + 2].data()};
        };
        return {ch(0), ch(1), ch(2), ch(3), ch(4), ch(5), ch(6), c[21].data()};
    }
    ShadeOutputs outputs() {
        ShadeOutputs o;
        o.total = {out[0].data(), out[1].data(), out[2].data()};
        return o;
    }
};

std::vector<PreparedLight> benchLights() {
    Rng rng(11);
    std::vector<Light> lights;
    for (int i = 0; i < kLights; ++i) {
        Light l;
        l.shape = PointLight{{rng.uniform(-20, 20), rng.uniform(2, 6), rng.uniform(-11, 11)}};
        l.setColor({rng.uniform(), rng.uniform(), rng.uniform()});
        l.intensity = 10;
        l.attenuation.model = Attenuation::Model::InverseSquare;
        l.attenuation.range = 60;  // > the largest light-point distance (~47): always inside
        lights.push_back(l);
    }
    return prepareLights(lights);
}

enum class Variant { Scalar, Lanes, Lanes4, Lanes4NoFtz };

void run(benchmark::State& state, Variant variant) {
    const int threads = int(state.range(0));
    static GBuffer gbuffer(int64_t(kWidth) * kHeight);
    static const std::vector<PreparedLight> lights = benchLights();
    const int64_t points = variant == Variant::Scalar ? gbuffer.count / 16 : gbuffer.count;
    ThreadPool pool(threads);
    const SurfaceArrays in = gbuffer.arrays();
    const ShadeOutputs out = gbuffer.outputs();
    const Color3f sA{0.02f};
    for (auto _ : state) {
        pool.parallelFor(points, 4096, [&](int64_t begin, int64_t end) {
            const simd::FlushDenormals ftz(variant != Variant::Lanes4NoFtz);
            switch (variant) {
                case Variant::Scalar:
                    shadePointsScalar(in, begin, end, sA, lights, SpecularModel::Blinn, out);
                    break;
                case Variant::Lanes:
                    shadePoints(in, begin, end, sA, lights, SpecularModel::Blinn,
                                LightLoop::OneByOne, out);
                    break;
                case Variant::Lanes4:
                case Variant::Lanes4NoFtz:
                    shadePoints(in, begin, end, sA, lights, SpecularModel::Blinn,
                                LightLoop::Interleaved4, out);
                    break;
            }
        });
        benchmark::DoNotOptimize(gbuffer.out[0].data());
        benchmark::ClobberMemory();
    }
    state.counters["evals/s"] = benchmark::Counter(double(points) * double(lights.size()),
                                                   benchmark::Counter::kIsIterationInvariantRate);
}

void BM_Shade_Scalar(benchmark::State& s) {
    run(s, Variant::Scalar);
}
void BM_Shade_Lanes(benchmark::State& s) {
    run(s, Variant::Lanes);
}
void BM_Shade_Lanes4(benchmark::State& s) {
    run(s, Variant::Lanes4);
}
void BM_Shade_Lanes4_NoFtz(benchmark::State& s) {
    run(s, Variant::Lanes4NoFtz);
}

}  // namespace

BENCHMARK(BM_Shade_Scalar)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Shade_Lanes)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Shade_Lanes4)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Shade_Lanes4_NoFtz)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
