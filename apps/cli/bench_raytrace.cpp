// `lucerna bench raytrace`: the ray-traced methods (src/global) on built-in scenes, and Embree's
// raw throughput on the same rays, so that the renderer's overhead is a measured ratio.
//
// For each scene (default builtin:cornell, builtin:glass, builtin:atrium) and each method
// (default whitted, distributed, path) at 1280×720, --threads (default 2), max depth 6 and the
// method's samples per pixel (whitted 1, distributed 16, path 16; --spp overrides all): the
// median over --frames timed frames (default 5, after one warm-up) of the trace pass and of the
// whole frame (the BVH is built in every frame: "build"), and the rays per second by kind —
// primary, shadow, secondary (reflected and refracted), path vertices — each count divided by
// the median trace time.
//
// Then, per scene, the renderer against raw Embree on the rays of Whitted's primary pass:
//   whitted-primary-shadow  the renderer's Whitted frame on a copy of the scene whose materials
//                           neither reflect nor transmit (reflectivity 0, opacity 1): it
//                           traces only the camera rays and the shadow rays of their hits;
//   embree-intersect16      rtcIntersect16 (EmbreeScene::intersect(RayL)) over exactly those
//                           camera rays: 1 spp at the pixel centres, 4×4 blocks of 16 in 16×16
//                           tiles, built by global::CameraRays as src/global/whitted.cpp does;
//   embree-intersect1       rtcIntersect1 over the same rays, one call per ray;
//   embree-occluded16       rtcOccluded16 packets of the shadow rays from those hits to every
//                           prepared light that casts shadows (raytrace::shadowRay);
//   embree-primary-shadow   intersect16 + occluded16: the pure Embree cost of the rays the
//                           Whitted frame traces.
// "ratio" is the renderer's primary+shadow rays per second over raw Embree's on the same rays.
//
// A scene or method this build does not have (a built-in scene not added yet, a method that
// throws) is skipped with a message on stderr; the rest is measured. Output: a table on stdout,
// --out DIR writes DIR/raytrace.csv and DIR/raytrace.json, --json FILE the JSON; each is
// rewritten atomically after every row, so an interrupted run keeps what it measured.
#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>

#include "bench.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/statistics.h"
#include "core/timer.h"
#include "global/camera_rays.h"
#include "io/image_io.h"
#include "io/scene_loader.h"
#include "option_checks.h"
#include "progress.h"
#include "raytrace/embree_scene.h"
#include "raytrace/shadow_rays.h"
#include "render/renderer.h"
#include "scene/builtin_scenes.h"
#include "simd/simd.h"
#include "timed_frames.h"

using namespace lucerna;

namespace {

using raytrace::HitL;
using raytrace::RayL;
using simd::FloatL;
using simd::MaskL;
using Vec3L = shading::Vec3T<FloatL>;

std::vector<std::string> methodList(const BenchOptions& o) {
    return o.methods.empty() ? std::vector<std::string>{"whitted", "distributed", "path"}
                             : o.methods;
}

int samplesFor(const BenchOptions& o, RenderMethod m) {
    if (o.sppGiven) return o.spp;
    return m == RenderMethod::Whitted ? 1 : 16;
}

// One row of the table and of the files.
struct Row {
    std::string scene, method;
    int spp = 0, frames = 0;
    double frameMs = 0, traceMs = 0, buildMs = 0;
    int64_t primary = 0, shadow = 0, secondary = 0, pathVertices = 0;
    std::optional<double> ratio;  // whitted-primary-shadow: over embree-primary-shadow
};

double perSecond(int64_t count, double ms) {
    return ms > 0 ? double(count) / (ms * 1e-3) : 0.0;
}

struct Output {
    int width, height, threads, maxDepth;
};

nlohmann::ordered_json rowJson(const Row& r, const Output& out) {
    nlohmann::ordered_json j;
    j["scene"] = r.scene;
    j["method"] = r.method;
    j["width"] = out.width;
    j["height"] = out.height;
    j["threads"] = out.threads;
    j["frames"] = r.frames;
    j["spp"] = r.spp;
    j["max_depth"] = out.maxDepth;
    j["frame_ms"] = r.frameMs;
    j["trace_ms"] = r.traceMs;
    j["build_ms"] = r.buildMs;
    nlohmann::ordered_json rays;
    rays["primary"] = r.primary;
    rays["shadow"] = r.shadow;
    rays["secondary"] = r.secondary;
    rays["path_vertices"] = r.pathVertices;
    j["rays"] = rays;
    nlohmann::ordered_json rates;
    rates["primary"] = perSecond(r.primary, r.traceMs);
    rates["shadow"] = perSecond(r.shadow, r.traceMs);
    rates["secondary"] = perSecond(r.secondary, r.traceMs);
    rates["path_vertices"] = perSecond(r.pathVertices, r.traceMs);
    rates["all"] = perSecond(r.primary + r.shadow + r.secondary + r.pathVertices, r.traceMs);
    j["per_second"] = rates;
    if (r.ratio) j["ratio_to_raw"] = *r.ratio;
    return j;
}

void writeOutputs(const BenchOptions& o, const Output& out, const std::vector<Row>& rows) {
    std::string csv =
        "scene,method,width,height,threads,frames,spp,max_depth,frame_ms,trace_ms,build_ms,"
        "primary_rays,shadow_rays,secondary_rays,path_vertices,primary_per_s,shadow_per_s,"
        "secondary_per_s,path_vertices_per_s,rays_per_s,ratio_to_raw\n";
    nlohmann::ordered_json json = nlohmann::ordered_json::array();
    for (const Row& r : rows) {
        csv += fmt::format(
            "{},{},{},{},{},{},{},{},{:.3f},{:.3f},{:.3f},{},{},{},{},{:.0f},{:.0f},{:.0f},{:.0f},"
            "{:.0f},{}\n",
            r.scene, r.method, out.width, out.height, out.threads, r.frames, r.spp, out.maxDepth,
            r.frameMs, r.traceMs, r.buildMs, r.primary, r.shadow, r.secondary, r.pathVertices,
            perSecond(r.primary, r.traceMs), perSecond(r.shadow, r.traceMs),
            perSecond(r.secondary, r.traceMs), perSecond(r.pathVertices, r.traceMs),
            perSecond(r.primary + r.shadow + r.secondary + r.pathVertices, r.traceMs),
            r.ratio ? fmt::format("{:.4f}", *r.ratio) : std::string());
        json.push_back(rowJson(r, out));
    }
    const std::string text = json.dump(2) + "\n";
    if (!o.out.empty()) {
        writeFileAtomic(o.out + "/raytrace.csv", csv);
        writeFileAtomic(o.out + "/raytrace.json", text);
    }
    if (!o.json.empty()) writeFileAtomic(o.json, text);
}

// "12.3 M" for a rate; "-" for none.
std::string rate(int64_t count, double ms) {
    if (count == 0) return "-";
    return fmt::format("{:.2f} M", perSecond(count, ms) * 1e-6);
}

void printRow(const Row& r) {
    fmt::print("{:<18} {:<22} {:>4} {:>10.2f} {:>10.2f} {:>10} {:>10} {:>10} {:>10}{}\n", r.scene,
               r.method, r.spp, r.frameMs, r.traceMs, rate(r.primary, r.traceMs),
               rate(r.shadow, r.traceMs), rate(r.secondary, r.traceMs),
               rate(r.pathVertices, r.traceMs),
               r.ratio ? fmt::format("   {:.1f} % of raw", 100.0 * *r.ratio) : std::string());
    std::fflush(stdout);
}

// ---------------------------------------------------------------------------------------------
// Raw Embree on the rays of Whitted's primary pass.

// The shadow rays the renderer's kernel asks for at a packet of hits (shading/illumination.h,
// accumulateRuns with LightLoop::Interleaved4): the prepared lights in groups of four, then one
// by one; a group is skipped when no hit lane is within the range of any of its lights, and
// otherwise every light of it that casts shadows gets a packet of rays.
std::vector<uint8_t> lightsTraced(std::span<const shading::PreparedLight> lights,
                                  const std::vector<uint8_t>& casts, const Vec3L& p,
                                  const MaskL& surface) {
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
        const bool any = inRange[size_t(k)] || inRange[size_t(k) + 1] || inRange[size_t(k) + 2] ||
                         inRange[size_t(k) + 3];
        for (int j = k; j < k + 4; ++j) traced[size_t(j)] = any;
    }
    for (; k < count; ++k) traced[size_t(k)] = inRange[size_t(k)];
    for (int j = 0; j < count; ++j)
        traced[size_t(j)] = traced[size_t(j)] && casts[size_t(lights[size_t(j)].source)];
    return traced;
}

// One timed pass of each kind over the rays of Whitted's primary pass, in ms.
struct RawSample {
    double intersect16 = 0, intersect1 = 0, occluded16 = 0;
    int64_t primary = 0, shadow = 0;
};

class RawEmbree {
public:
    RawEmbree(const Scene& scene, const RenderSettings& settings, const ThreadPool& pool)
        : rt_(scene, pool),
          camera_(cameraOf(scene, settings), settings.width, settings.height),
          pool_(pool),
          lights_(shading::prepareLights(scene.lights, settings.shadowOptions.areaSamples)) {
        // The lights that cast: the first shadowOptions.maxLights lights that cast shadows
        // (shadows/raytraced.cpp).
        casts_.assign(scene.lights.size(), 0);
        int count = 0;
        for (size_t i = 0; i < scene.lights.size(); ++i)
            if (scene.lights[i].castsShadows && count < settings.shadowOptions.maxLights)
                casts_[i] = 1, ++count;
        // The hits as surface points (untimed): position and geometric normal on the ray's
        // side, NaN where the ray missed.
        const size_t pixels = size_t(settings.width) * size_t(settings.height);
        point_.assign(pixels * 6, std::numeric_limits<float>::quiet_NaN());
        global::forEachBlock(camera_, pool_, [&](int bx, int by) {
            MaskL active;
            const RayL ray = camera_.blockRays(bx, by, active);
            const HitL hits = rt_.intersect(ray, active, true);
            for (int j = 0; j < simd::kLanes; ++j) {
                const raytrace::Hit h = hits.lane(j);
                if (!h.valid()) continue;
                const size_t p =
                    size_t(by + (j >> 2)) * size_t(camera_.width) + size_t(bx + (j & 3));
                const Vec3f x = rt_.hitPoint(h);
                Vec3f n = rt_.geometricNormal(h);
                const Vec3f d{ray.direction.x[j], ray.direction.y[j], ray.direction.z[j]};
                if (dot(n, d) > 0) n = n * -1.0f;
                float* q = point_.data() + 6 * p;
                q[0] = x.x, q[1] = x.y, q[2] = x.z, q[3] = n.x, q[4] = n.y, q[5] = n.z;
            }
        });
    }

    RawSample run() const {
        RawSample r;
        std::atomic<int64_t> primary{0}, shadow{0};
        Timer t16;
        global::forEachBlock(camera_, pool_, [&](int bx, int by) {
            MaskL active;
            const RayL ray = camera_.blockRays(bx, by, active);
            const HitL hits = rt_.intersect(ray, active, true);
            sink_.fetch_add(hits.object[0], std::memory_order_relaxed);
            primary.fetch_add(simd::popcount(active), std::memory_order_relaxed);
        });
        r.intersect16 = t16.elapsedMs();
        Timer t1;
        global::forEachBlock(camera_, pool_, [&](int bx, int by) {
            MaskL active;
            const RayL ray = camera_.blockRays(bx, by, active);
            const uint32_t bits = simd::bitsFromMask(active);
            int hit = 0;
            for (int j = 0; j < simd::kLanes; ++j) {
                if (!((bits >> j) & 1u)) continue;
                raytrace::Ray one;
                one.origin = {ray.origin.x[j], ray.origin.y[j], ray.origin.z[j]};
                one.direction = {ray.direction.x[j], ray.direction.y[j], ray.direction.z[j]};
                one.tnear = ray.tnear[j];
                one.tfar = ray.tfar[j];
                hit += rt_.intersect(one).valid();
            }
            sink_.fetch_add(hit, std::memory_order_relaxed);
        });
        r.intersect1 = t1.elapsedMs();
        const float scale = rt_.triangleScale();
        const float nan = std::numeric_limits<float>::quiet_NaN();
        Timer to;
        global::forEachBlock(camera_, pool_, [&](int bx, int by) {
            float lanes[6][simd::kLanes];
            for (int j = 0; j < simd::kLanes; ++j) {
                const int x = bx + (j & 3), y = by + (j >> 2);
                const bool inside = x < camera_.width && y < camera_.height;
                const float* q =
                    inside ? point_.data() + 6 * (size_t(y) * size_t(camera_.width) + size_t(x))
                           : nullptr;
                for (int c = 0; c < 6; ++c) lanes[c][j] = inside ? q[c] : nan;
            }
            const Vec3L p{simd::loadUnaligned(lanes[0]), simd::loadUnaligned(lanes[1]),
                          simd::loadUnaligned(lanes[2])};
            const Vec3L ng{simd::loadUnaligned(lanes[3]), simd::loadUnaligned(lanes[4]),
                           simd::loadUnaligned(lanes[5])};
            const MaskL surface = raytrace::isSurface(p, ng);
            if (simd::none(surface)) return;
            const std::vector<uint8_t> traced = lightsTraced(lights_, casts_, p, surface);
            int64_t n = 0, blocked = 0;
            for (size_t k = 0; k < lights_.size(); ++k) {
                if (!traced[k]) continue;
                const RayL ray = raytrace::shadowRay(p, ng, lights_[k], scale);
                const MaskL valid = surface && (ray.tfar > ray.tnear);
                blocked += simd::popcount(rt_.occluded(ray, valid, true));
                n += simd::popcount(valid);
            }
            shadow.fetch_add(n, std::memory_order_relaxed);
            sink_.fetch_add(blocked, std::memory_order_relaxed);
        });
        r.occluded16 = to.elapsedMs();
        r.primary = primary.load(), r.shadow = shadow.load();
        return r;
    }

private:
    static const Camera& cameraOf(const Scene& scene, const RenderSettings& settings) {
        const int index = settings.camera >= 0 ? settings.camera : scene.activeCamera;
        if (index < 0 || size_t(index) >= scene.cameras.size())
            fail("camera {} does not exist: the scene has {} camera(s)", index,
                 scene.cameras.size());
        return scene.cameras[size_t(index)];
    }

    raytrace::EmbreeScene rt_;
    global::CameraRays camera_;
    const ThreadPool& pool_;
    std::vector<shading::PreparedLight> lights_;
    std::vector<uint8_t> casts_;
    std::vector<float> point_;
    mutable std::atomic<int64_t> sink_{0};  // keeps the answers alive
};

}  // namespace

void checkRaytraceOptions(const BenchOptions& o) {
    for (const std::string& m : o.methods) {
        RenderMethod method{};
        try {
            method = parseEnum<RenderMethod>(m);
        } catch (const Error& e) {
            throw CLI::ValidationError("--methods", e.what());
        }
        if (method == RenderMethod::Raster)
            throw CLI::ValidationError(
                "--methods", "'raster' is not ray traced; expected whitted, distributed or path");
    }
    if (o.sppGiven && (o.spp < 1 || o.spp > (1 << 20)))
        throw CLI::ValidationError(
            "--spp", fmt::format("expected an integer in [1, {}], got '{}'", 1 << 20, o.spp));
    if (o.maxDepth < 0 || o.maxDepth > 64)
        throw CLI::ValidationError(
            "--max-depth", fmt::format("expected an integer in [0, 64], got '{}'", o.maxDepth));
    if (o.threads.size() > 1) throw CLI::ValidationError("--threads", "expected one thread count");
    if (o.outGiven) cli::checkOutputDirectory(o.out, "--out", true);
}

int benchRaytrace(const BenchOptions& o, int width, int height) {
    if (o.frames < 1) fail("--frames must be >= 1, got {}", o.frames);
    const std::vector<std::string> scenes =
        o.scenes.empty()
            ? std::vector<std::string>{"builtin:cornell", "builtin:glass", "builtin:atrium"}
            : o.scenes;
    std::vector<RenderMethod> methods;
    for (const std::string& m : methodList(o)) methods.push_back(parseEnum<RenderMethod>(m));
    const int threads = o.threads.empty() ? 2 : o.threads.front();
    if (!o.out.empty()) std::filesystem::create_directories(o.out);

    Renderer renderer(threads);
    const ThreadPool pool(threads);
    const Output output{width, height, renderer.threadCount(), o.maxDepth};
    fmt::print(
        "machine: simd {} ({} lanes per kernel, {} native float lanes), {} hardware "
        "threads; {} threads, {}x{}, max depth {}, {} frames (median)\n",
        simd::targetName(), simd::kLanes, simd::nativeLanes(), ThreadPool::hardwareThreads(),
        renderer.threadCount(), width, height, o.maxDepth, o.frames);
    fmt::print("{:<18} {:<22} {:>4} {:>10} {:>10} {:>10} {:>10} {:>10} {:>10}\n", "scene", "method",
               "spp", "frame ms", "trace ms", "primary/s", "shadow/s", "second/s", "vertex/s");
    std::fflush(stdout);

    std::vector<Row> rows;
    cli::Progress progress("raytrace", int(scenes.size() * (methods.size() + 1)));
    for (const std::string& name : scenes) {
        progress.begin(fmt::format("{} (loading)", name));
        std::optional<LoadedScene> loaded;
        try {
            loaded = loadScene(name);
        } catch (const Error& e) {
            progress.clear();
            fmt::print(stderr, "skipped {}: {}\n", name, e.what());
            progress.skip(int(methods.size() + 1));
            continue;
        }
        RenderSettings settings = loaded->settings;
        settings.width = width;
        settings.height = height;
        settings.threads = threads;
        settings.view = DebugView::Shaded;
        settings.trace.maxDepth = o.maxDepth;
        auto timed = [&](const Scene& scene, RenderMethod method, const std::string& label,
                         int spp) -> std::optional<Row> {
            settings.method = method;
            settings.trace.spp = spp;
            TimedFrames t;
            try {
                t = timeFrames(renderer, scene, settings, o.frames);
            } catch (const Error& e) {
                progress.clear();
                fmt::print(stderr, "skipped {} {}: {}\n", name, label, e.what());
                return std::nullopt;
            }
            Row r;
            r.scene = name;
            r.method = label;
            r.spp = spp;
            r.frames = int(t.frameMs.size());
            r.frameMs = median(t.frameMs);
            for (const auto& [pass, samples] : t.passes.samples) {
                if (pass == "trace") r.traceMs = median(samples);
                if (pass == "build") r.buildMs = median(samples);
            }
            r.primary = t.last.primaryRays;
            r.shadow = t.last.shadowRays;
            r.secondary = t.last.secondaryRays;
            r.pathVertices = t.last.pathVertices;
            return r;
        };
        auto emit = [&](const Row& r) {
            progress.clear();
            printRow(r);
            rows.push_back(r);
            writeOutputs(o, output, rows);
        };
        for (RenderMethod method : methods) {
            progress.begin(fmt::format("{} {}", name, toString(method)));
            if (std::optional<Row> r = timed(loaded->scene, method, std::string(toString(method)),
                                             samplesFor(o, method)))
                emit(*r);
            progress.done();
        }

        // The renderer's primary + shadow rays against raw Embree's on the same rays, frame by
        // frame alternately (a loaded machine slows both alike).
        progress.begin(fmt::format("{} whitted primary+shadow against raw Embree", name));
        Scene flat = loaded->scene;
        for (Material& m : flat.materials) m.reflectivity = 0.0f, m.opacity = 1.0f;
        settings.method = RenderMethod::Whitted;
        settings.trace.spp = 1;
        std::optional<Row> mine;
        std::vector<double> i16, i1, o16, frameMs, traceMs, buildMs;
        RawSample raw;
        try {
            const RawEmbree embree(flat, settings, pool);
            Frame frame;
            for (int f = 0; f < o.frames + 1; ++f) {
                renderer.render(flat, settings, frame);
                const RawSample r = embree.run();
                if (f == 0) continue;  // warm-up
                frameMs.push_back(frame.stats.frameMs);
                traceMs.push_back(passMs(frame.stats, "trace"));
                buildMs.push_back(passMs(frame.stats, "build"));
                i16.push_back(r.intersect16), i1.push_back(r.intersect1);
                o16.push_back(r.occluded16);
                raw = r;
            }
            Row m;
            m.scene = name;
            m.method = "whitted-primary-shadow";
            m.spp = 1;
            m.frames = o.frames;
            m.frameMs = median(frameMs), m.traceMs = median(traceMs), m.buildMs = median(buildMs);
            m.primary = frame.stats.primaryRays, m.shadow = frame.stats.shadowRays;
            m.secondary = frame.stats.secondaryRays;
            mine = m;
        } catch (const Error& e) {
            progress.clear();
            fmt::print(stderr, "skipped {} raw Embree: {}\n", name, e.what());
            progress.done();
            continue;
        }
        auto rawRow = [&](const std::string& label, double ms, int64_t primary, int64_t shadow) {
            Row r;
            r.scene = name;
            r.method = label;
            r.spp = 1;
            r.frames = o.frames;
            r.frameMs = ms;
            r.traceMs = ms;
            r.primary = primary;
            r.shadow = shadow;
            return r;
        };
        std::vector<double> both;
        for (size_t i = 0; i < i16.size(); ++i) both.push_back(i16[i] + o16[i]);
        const Row bothRow = rawRow("embree-primary-shadow", median(both), raw.primary, raw.shadow);
        mine->ratio = perSecond(mine->primary + mine->shadow, mine->traceMs) /
                      perSecond(bothRow.primary + bothRow.shadow, bothRow.traceMs);
        emit(*mine);
        emit(rawRow("embree-intersect16", median(i16), raw.primary, 0));
        emit(rawRow("embree-intersect1", median(i1), raw.primary, 0));
        emit(rawRow("embree-occluded16", median(o16), 0, raw.shadow));
        emit(bothRow);
        progress.done();
    }
    progress.finish();
    if (rows.empty()) writeOutputs(o, output, rows);
    if (!o.out.empty()) fmt::print("wrote {}/raytrace.csv, .json\n", o.out);
    return 0;
}
