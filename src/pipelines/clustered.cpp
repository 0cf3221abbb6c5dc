// Clustered forward shading. `--pipeline clustered`.
//
// Source: O. Olsson, M. Billeter, U. Assarsson, "Clustered Deferred and Forward Shading", HPG
// 2012: §3 the clusters (screen tiles × slices of view depth, the slices spaced exponentially,
// eq. 1: k = ⌊log(−z/near) / log(1 + 2·tan θ / S_y)⌋), §4 light assignment, §5 shading reads the
// fragment's cluster. Unlike a tile's min/max (Forward+), a cluster's bounds do not depend on the
// depth distribution inside the tile, so a depth discontinuity costs nothing extra.
//
// Clusters: 32×32-pixel tiles (Olsson's size) × kSlices = 32 slices. Slice k spans view depths
// near·(far/near)^(k/32) .. near·(far/near)^((k+1)/32) (orthographic cameras: equal slices of
// [near, far]). This is Olsson's geometric spacing with the count fixed instead of derived from
// the tile's angle: his eq. 1 for 32-pixel tiles at 60° and 720 lines gives ~134 slices for the
// atrium's near/far of 0.1/80 (cubic clusters), most of them in front of anything visible. With
// 32 slices each is (far/near)^(1/32) = 1.23 times deeper than the last, 0.23·z deep against a
// tile width of 0.05·z: a small light (range 1–2) spans one to three slices at the atrium's
// depths, and 32 slices are one bit each in a tile's 32-bit occupancy mask. 40 × 23 × 32 =
// 29,440 clusters at 1280×720. The slice of a fragment is found from its stored window depth
// against the 31 inner boundaries converted to window depth once per frame (no logarithm per
// pixel; the same numbers bound the clusters in the light assignment, so lookup and assignment
// agree).
//
// Passes:
//   depth prepass  the opaque objects, depth only;
//   culling    slice boundaries; the occupied clusters (per 4×4 block of the pre-pass's depths
//              the slices from its nearest to its farthest depth; with transparent objects also
//              every slice in front of the tile's farthest opaque depth, all of them over
//              background); their frusta; light assignment (LightAssigner, light_culling.h: the
//              light's screen rectangle, 64×64 groups of 2×2 tiles, then tiles; per cluster the
//              depth interval, containment, the side planes, the box, the cone) into index lists;
//   lighting   the visible fragments (shadeVisible, pipeline_context.h: those the pre-pass kept, or
//   with
//              --rasterize-twice the opaque objects again with depth test EQUAL; without the
//              pre-pass the opaque objects shaded as drawn): per 4×4 pack the lanes are grouped by
//              slice (one slice nearly always, two or three at silhouettes) and the kernel runs
//              once per cluster present, with those lanes;
//   transparent  the transparent objects with the same clusters (a cluster's list holds every
//              light that reaches any point of it, so they need no list of their own).
// The depth pre-pass (Options::depthPrepass, on): Olsson's clusters need no depth bounds and work
// without one, but here a lit fragment costs several times a depth-only one (interpolation,
// normalisation, the kernel's fixed part), and the atrium's overdraw is 1.46 (1,227,896 shaded
// fragments without, 843,307 with), so the second pass of geometry pays for itself at every
// light count, and it lets only occupied clusters get lists (1,967 of 29,440 in the atrium).
// Measured, process CPU ms per frame on one thread (atrium 1280×720, Phong, lights of range 1–2
// unless noted; a shared machine, ±10%):
//     variant                 16 lights   1024    4096   16384   256 large
//     32 px, pre-pass            54.5     63.2    81.5   146     519
//     32 px, no pre-pass          —       65.0    90.9    —       —
//     64 px, pre-pass            59.4     62.5    87.2   158     537
//     64 px, no pre-pass          —       66.1    93.8    —       —
//
// Light lists: light indices per cluster (4 bytes per entry). The kernel reads a contiguous span
// of PreparedLight, so the first fragment pack that needs a cluster in a frame copies its lights
// into an arena of its raster tile, in list order, and later packs reuse them. Cluster tiles
// nest in the raster's 64×64 tiles, which one thread rasterizes at a time, so the arenas need
// no lock, and only clusters that are shaded are ever copied.
//
// Debug view `light-heatmap`: after the depth pre-pass, each pixel shows the light count of its
// cluster (heatmapColor(), the same ramp as Forward+); background pixels are black.
//
// Artifacts: none in the image (conservative lists, exactly zero beyond a light's reach).
// Cost: clusters far from the camera are wide (a 32-pixel tile at depth 50 is 2.6 units
// across), so lists there hold more lights than a 16-pixel Forward+ tile on a flat wall; near
// depth discontinuities clustered lists are the shorter ones.
#include "pipelines/clustered.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/timer.h"

namespace lucerna::pipelines {

void ClusteredPipeline::markOccupied(const ThreadPool& pool, const raster::Framebuffer& fb,
                                     bool transparent) {
    using simd::FloatL;
    using simd::MaskL;
    constexpr float kInf = std::numeric_limits<float>::infinity();
    const auto slices = [](int lo, int hi) {  // bits lo..hi
        const uint32_t upTo = hi >= 31 ? ~0u : (2u << hi) - 1u;
        return upTo & ~((1u << lo) - 1u);
    };
    occupied_.assign(size_t(tilesX_) * size_t(tilesY_), 0u);
    raster::forEachDepthSquare(pool, fb, kTileSize, [&](int x0, int y0, const auto& blocks) {
        uint32_t bits = 0;
        bool background = false;
        float farthest = -kInf;
        blocks([&](const FloatL& d, const MaskL& valid) {
            const MaskL covered = valid && d < 1.0f;
            background = background || simd::any(valid && !covered);
            if (simd::none(covered)) return;
            // The block's slices, lo to hi (a few more than its pixels hold at most: only ever
            // extra clusters).
            const float lo = simd::hmin(simd::select(covered, d, FloatL(kInf)));
            const float hi = simd::hmax(simd::select(covered, d, FloatL(-kInf)));
            bits |= slices(sliceOf(lo), sliceOf(hi));
            farthest = std::max(farthest, hi);
        });
        // Transparent fragments lie in front of the opaque ones: every slice up to the farthest
        // opaque one, or all of them over background.
        if (transparent)
            bits |= background || farthest == -kInf ? ~0u : slices(0, sliceOf(farthest));
        occupied_[size_t(y0 / kTileSize) * size_t(tilesX_) + size_t(x0 / kTileSize)] = bits;
    });
}

void ClusteredPipeline::cull(const ThreadPool& pool, std::span<const shading::PreparedLight> lights,
                             const CullingView& view, const raster::Framebuffer* depth,
                             bool transparentLists) {
    tilesX_ = (view.width() + kTileSize - 1) / kTileSize;
    tilesY_ = (view.height() + kTileSize - 1) / kTileSize;

    // Slice boundaries in window depth: exponential in view depth (linear for orthographic
    // cameras or a near plane at or behind the eye).
    constexpr float kInf = std::numeric_limits<float>::infinity();
    const double near = view.nearDepth(), far = view.farDepth();
    const bool exponential = !view.orthographic() && near > 0;
    bounds_.assign(kSlices + 1, 0.0f);
    bounds_[0] = -kInf;
    bounds_[kSlices] = kInf;
    for (int k = 1; k < kSlices; ++k) {
        const double t = double(k) / kSlices;
        const double z = exponential ? near * std::pow(far / near, t) : near + (far - near) * t;
        bounds_[size_t(k)] = float(view.windowDepth(z));
    }

    // Occupied clusters: from the pre-pass's depths, or all.
    if (depth) {
        markOccupied(pool, *depth, transparentLists);
    } else {
        occupied_.assign(size_t(tilesX_) * size_t(tilesY_), ~0u);
    }

    // Cluster frusta: tile rectangle × the slice's depth interval (widened as every cell is);
    // empty where no fragment can be.
    const size_t clusters = size_t(tilesX_) * size_t(tilesY_) * kSlices;
    cells_.resize(clusters);
    pool.parallelFor(int64_t(tilesX_) * tilesY_, 8, [&](int64_t begin, int64_t end) {
        for (int64_t t = begin; t < end; ++t) {
            const int px0 = int(t % tilesX_) * kTileSize, py0 = int(t / tilesX_) * kTileSize;
            const int px1 = std::min(px0 + kTileSize, view.width());
            const int py1 = std::min(py0 + kTileSize, view.height());
            for (int s = 0; s < kSlices; ++s) {
                if (!(occupied_[size_t(t)] >> s & 1u)) {
                    cells_[size_t(t) * kSlices + size_t(s)] = FrustumCell{};
                    continue;
                }
                const double d0 = s == 0 ? 0.0 : bounds_[size_t(s)];
                const double d1 = s == kSlices - 1 ? 1.0 : bounds_[size_t(s) + 1];
                float lo, hi;
                view.viewDepthRange(d0, d1, lo, hi);
                cells_[size_t(t) * kSlices + size_t(s)] =
                    frustumCell(view, px0, py0, px1, py1, lo, hi);
            }
        }
    });

    // Light assignment.
    const CellLayout layout{kTileSize, tilesX_, tilesY_, kSlices};
    assigner_.assign(pool, lights, view, layout, cells_, grid_);

    // A new frame for the gathered copies.
    lights_ = lights;
    if (cache_.size() != clusters || ++stamp_ == 0) {
        cache_.assign(clusters, CacheEntry{});
        stamp_ = 1;
    }
    constexpr int kPerRasterTile = raster::kTileSize / kTileSize;
    rasterTilesX_ = (tilesX_ + kPerRasterTile - 1) / kPerRasterTile;
    arenas_.resize(size_t(rasterTilesX_) * size_t((tilesY_ + kPerRasterTile - 1) / kPerRasterTile));
    for (auto& arena : arenas_) arena.clear();
}

int ClusteredPipeline::sliceOf(float windowDepth) const {
    return int(std::upper_bound(bounds_.begin() + 1, bounds_.begin() + kSlices, windowDepth) -
               (bounds_.begin() + 1));
}

std::span<const shading::PreparedLight> ClusteredPipeline::gathered(size_t cluster) {
    constexpr int kPerRasterTile = raster::kTileSize / kTileSize;
    CacheEntry& e = cache_[cluster];
    const int tile = int(cluster / kSlices), tx = tile % tilesX_, ty = tile / tilesX_;
    std::vector<shading::PreparedLight>& arena =
        arenas_[size_t(ty / kPerRasterTile) * size_t(rasterTilesX_) + size_t(tx / kPerRasterTile)];
    if (e.stamp != stamp_) {
        const std::span<const uint32_t> indices = grid_.cell(cluster);
        e.offset = uint32_t(arena.size());
        e.count = uint32_t(indices.size());
        for (const uint32_t i : indices) arena.push_back(lights_[i]);
        e.stamp = stamp_;
    }
    return {arena.data() + e.offset, e.count};
}

void ClusteredPipeline::render(PipelineContext& frame) {
    raster::Framebuffer& fb = frame.framebuffer;
    const bool heatmap = frame.settings.view == DebugView::LightHeatmap;
    const bool withPrepass = options.depthPrepass || heatmap;
    raster::RetainedPass prepass;
    if (withPrepass) prepass = depthPrepass(frame, "depth prepass", frame.opaque, heatmap);
    Timer cullTimer;
    const CullingView view(frame.clipFromView, frame.viewFromWorld, fb.width(), fb.height());
    cull(frame.pool, frame.shading.lights, view, withPrepass ? &fb : nullptr,
         !frame.transparent.empty() && !heatmap);
    frame.log.add("culling", cullTimer.elapsedMs());
    frame.log.lightLists(grid_.stats("cluster"));

    if (heatmap) {
        Timer heatTimer;
        writeHeatmap(frame.pool, fb, [&](int x, int y, float depth) {
            return depth < 1.0f ? int(clusterIndices(clusterOf(x, y, depth)).size()) : 0;
        });
        frame.log.add("heatmap", heatTimer.elapsedMs());
        frame.log.memory.emplace_back("light lists", listBytes());
        frame.log.memory.emplace_back("light culling scratch", scratchBytes());
        return;
    }

    const ClusterLightLists lights{this};
    withLitProgram(frame, lights, [&](const auto& program) {
        if (withPrepass)
            shadeVisible(frame, prepass, "lighting", frame.opaque, program);
        else
            frame.pass("lighting", frame.opaque, raster::PassState{}, program);
        frame.pass("transparent", frame.transparent, blendedState(), program);
    });
    frame.log.memory.emplace_back("light lists", listBytes());
    frame.log.memory.emplace_back("light culling scratch", scratchBytes());
}

size_t ClusteredPipeline::listBytes() const {
    size_t bytes = grid_.bytes();
    for (const auto& arena : arenas_) bytes += arena.capacity() * sizeof(shading::PreparedLight);
    return bytes;
}

size_t ClusteredPipeline::scratchBytes() const {
    return assigner_.scratchBytes() + cells_.capacity() * sizeof(FrustumCell) +
           cache_.capacity() * sizeof(CacheEntry) + occupied_.capacity() * sizeof(uint32_t);
}

}  // namespace lucerna::pipelines
