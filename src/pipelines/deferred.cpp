// Deferred shading (the lecture's "Deferred shading", "optimised lighting"):
// the illumination model is evaluated once per visible pixel and light, never for fragments
// that a nearer one hides, and each light only over the pixels its volume can reach.
// `--pipeline deferred`; Phong (per-pixel) shading only.
//
//  1. Geometry pass ("gbuffer"): the opaque objects in scene order, early z, writing the
//     G-buffer (gbuffer.h: world position, world normal, mD, mS and h, mA when a light needs it)
//     and, into the frame's colour, E = mE + sA⊗mA, the part of the equation no light adds to.
//     The pass runs packed (PassState::packFragments): per 64×64 tile the depth test runs for
//     every triangle first, then only each pixel's last passing fragment writes the G-buffer,
//     several small triangles to a pack; the G-buffer holds what writing as drawn would leave.
//  2. Light volumes ("culling"): per light a screen rectangle and a view-depth interval that
//     contain every point it reaches (lightVolume: the tangent planes of the sphere of its
//     range, or of the smaller sphere around a spot's cone; the whole viewport for lights that
//     reach the near plane or hold the eye, and for directional and infinite-range lights).
//     Lights are binned into 64×64 tiles by their rectangles, in light order.
//  3. Lighting pass ("lighting", parallel over tiles): a tile keeps the lights whose depth
//     interval meets the tile's depth range; each 4×4 pack of pixels then evaluates the lights
//     whose rectangle touches the pack and whose depth bounds hold at least one of its pixels
//     (the depth-bounds test per pixel, D ∈ [zMin, zMax]; a pixel of the pack that fails it gets
//     exactly 0 from that light, so the pack's 16 lanes run together at no cost in exactness).
//     The passing lights are shaded with shading::shade in runs (consecutive lights of the
//     tile's list; a gap of up to kMaxGap failing lights stays in the run, since the kernel
//     interleaves four lights and skips a group none of whose lanes it reaches), added to E in
//     light order, then fogged. Every pixel sees each light that reaches it exactly once and in
//     the same order for any thread count. With shadows (ShadingContext::shadows) each run
//     passes the kernel a PackShadow over the G-buffer's position and geometric normal, as
//     forward shading does per fragment.
//  4. Transparent pass ("transparent"): frame.transparent (far to near), forward-shaded and
//     blended over the lit image with the lights that reach each object (LitProgram,
//     ObjectLightLists), as in the forward pipeline: the G-buffer holds one surface per pixel.
//
// Equivalence: the same equation on the same inputs as forward (gbuffer.h, Precision), summed
// in another order: within 1/255 of forward per channel (tests/deferred_test.cpp).
// Views: the term views and albedo as in forward; the G-buffer views (gbuffer-depth, -normal,
// -diffuse, -specular, -shininess, -emission) write one channel of the opaque surfaces as
// display values (transparent objects are not in the G-buffer and are not drawn).
//
// Cost: geometry = forward's raster + 52–76 bytes stored per fragment; lighting ≈ Σ over packs
// of the lights whose volume touches the pack, × 16 lanes, each pack's G-buffer read once (the
// kernel, not the 52 bytes, bounds it). Memory: the G-buffer (gbuffer.h: 51.1 MB at
// 1280×720), 4 bytes per (tile, light) entry of the tile lists, 24 bytes per light volume.
// Measured (docs/techniques/deferred.md; atrium, 1280×720, 2 threads, from CPU time on a busy
// machine): ~39 ms with 1024 small lights (the geometry pass is most of it), ~127 ms with 256
// large ones (~198 M pixel-light evaluations: the kernel bounds it).
// Artifacts and limits: no MSAA (one surface per pixel); one illumination model and the
// materials' parameters are what the G-buffer holds; transparent objects are shaded forward.
#include "pipelines/deferred.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/error.h"
#include "core/timer.h"
#include "pipelines/forward.h"
#include "shading/fast_math.h"
#include "simd/float_mode.h"

namespace lucerna::pipelines {

namespace {

using shading::PreparedLight;
using simd::MaskL;

constexpr float kInf = std::numeric_limits<float>::infinity();
// Failing lights tolerated inside a run of passing ones (see step 3 above).
constexpr int kMaxGap = 3;

// The inclusive pixel range whose centres X + 0.5 lie in [lo, hi] (window coordinates), one
// pixel wider on each side for rounding, clipped to [0, size − 1].
void pixelRange(double lo, double hi, int size, int& first, int& last) {
    lo = std::clamp(std::floor(lo - 0.5) - 1.0, -1.0, double(size));
    hi = std::clamp(std::ceil(hi - 0.5) + 1.0, -1.0, double(size));
    first = std::max(0, int(lo));
    last = std::min(size - 1, int(hi));
}

// The tile's lights and their volumes, SoA, for the per-pack tests.
struct TileLights {
    std::vector<PreparedLight> lights;
    std::vector<int> x0, y0, x1, y1;
    std::vector<float> zMin, zMax;
    std::vector<uint8_t> full;  // the volume holds the whole tile: no per-pack test
    std::vector<uint8_t> pass;  // this pack's verdicts
    void clear() {
        lights.clear(), x0.clear(), y0.clear(), x1.clear(), y1.clear();
        zMin.clear(), zMax.clear(), full.clear();
    }
};

Vec3L loadVec3(const float* x, const float* y, const float* z, int offset, const MaskL& m) {
    const FloatL zero(0.0f);
    return {simd::select(m, simd::load(x + offset), zero),
            simd::select(m, simd::load(y + offset), zero),
            simd::select(m, simd::load(z + offset), zero)};
}

// p[i] = v[i] for the lanes of m (a 64-byte aligned block of 16 floats).
void storeMasked(float* p, const FloatL& v, const MaskL& m) {
    simd::store(simd::select(m, v, simd::load(p)), p);
}

Vec3L broadcastL(Vec3f v) {
    return shading::broadcast<FloatL>(v);
}

// View depth D = −z_view of world points.
struct ViewDepth {
    float x, y, z, w;
    explicit ViewDepth(const Mat4f& viewFromWorld)
        : x(-viewFromWorld(2, 0)),
          y(-viewFromWorld(2, 1)),
          z(-viewFromWorld(2, 2)),
          w(-viewFromWorld(2, 3)) {}
    FloatL operator()(const Vec3L& p) const { return p.x * x + p.y * y + p.z * z + w; }
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// Light volumes.

LightVolume lightVolume(const PreparedLight& light, const VolumeView& view) {
    const LightVolume everywhere{0, 0, view.width - 1, view.height - 1, -kInf, kInf};
    if (light.kind == PreparedLight::Kind::Directional || !light.rangeLimited()) return everywhere;

    // The sphere around the light's support: the range sphere, or for a one-sided cone of half
    // angle θ < 90° the smallest sphere around its spherical sector (apex, radius r): centre
    // r/(2cosθ) along the axis with that radius for θ < 45°, else the rim's centre r·cosθ with
    // radius r·sinθ. θ is widened by 1e-3 rad against rounding in the kernel's cone test.
    Vec3f centre = light.position;
    double radius = light.range;
    double cosTheta = -1.0;
    if (light.cone == PreparedLight::Cone::OpenGL) cosTheta = light.cosCutoff;
    if (light.cone == PreparedLight::Cone::Smooth) cosTheta = light.cosOuter;
    if (!light.twoSided && cosTheta > 0.0) {
        const double theta = std::acos(std::min(cosTheta, 1.0)) + 1e-3;
        constexpr double pi = std::numbers::pi;
        if (theta < pi / 4) {
            const double c = radius / (2.0 * std::cos(theta));
            centre = light.position + light.axis * float(c);
            radius = c;
        } else if (theta < pi / 2) {
            centre = light.position + light.axis * float(radius * std::cos(theta));
            radius = radius * std::sin(theta);
        }
    }
    const Vec3f c = view.viewFromWorld.point(centre);
    radius = radius * (1.0 + 1e-5) + 1e-6 * (std::abs(c.x) + std::abs(c.y) + std::abs(c.z));
    const double depth = -double(c.z);  // view depth of the centre

    LightVolume v = everywhere;
    v.zMin = float(depth - radius);
    v.zMax = float(depth + radius);
    // Wholly in front of the near plane (behind the eye, say): nothing visible is that near.
    if (depth + radius < double(view.zNear) - 1e-3 * (std::abs(view.zNear) + radius))
        return LightVolume{};
    const Mat4f& p = view.clipFromView;
    const double w = view.width, h = view.height;
    // Window X from NDC x, window Y from NDC y (row 0 at the top).
    const auto windowX = [&](double ndc) { return (ndc + 1.0) * 0.5 * w; };
    const auto windowY = [&](double ndc) { return (1.0 - ndc) * 0.5 * h; };
    double xLo, xHi, yLo, yHi;
    if (view.orthographic) {
        xLo = windowX(p(0, 0) * (c.x - radius) + p(0, 3));
        xHi = windowX(p(0, 0) * (c.x + radius) + p(0, 3));
        yLo = windowY(p(1, 1) * (c.y + radius) + p(1, 3));
        yHi = windowY(p(1, 1) * (c.y - radius) + p(1, 3));
    } else {
        // Reaches the near plane (or holds the eye): the whole viewport, with depth bounds.
        if (depth - radius <= double(view.zNear)) return v;
        // The tangent planes through the eye: the slopes s = u/D of the lines from the eye that
        // touch the circle (u_c, D) of radius R in the (u, depth) plane solve
        // (D² − R²)s² − 2·D·u_c·s + u_c² − R² = 0.
        const auto slopes = [&](double u, double& lo, double& hi) {
            const double a = depth * depth - radius * radius;
            const double root =
                radius * std::sqrt(std::max(0.0, depth * depth + u * u - radius * radius));
            lo = (depth * u - root) / a;
            hi = (depth * u + root) / a;
        };
        double sxLo, sxHi, syLo, syHi;
        slopes(c.x, sxLo, sxHi);
        slopes(c.y, syLo, syHi);
        // NDC x = P00·s − P02 (clip w = D), likewise y.
        xLo = windowX(p(0, 0) * sxLo - p(0, 2));
        xHi = windowX(p(0, 0) * sxHi - p(0, 2));
        yLo = windowY(p(1, 1) * syHi - p(1, 2));
        yHi = windowY(p(1, 1) * syLo - p(1, 2));
    }
    pixelRange(xLo, xHi, view.width, v.x0, v.x1);
    pixelRange(yLo, yHi, view.height, v.y0, v.y1);
    return v;
}

// ---------------------------------------------------------------------------------------------

void DeferredPipeline::render(PipelineContext& frame) {
    raster::Framebuffer& fb = frame.framebuffer;
    const std::span<const PreparedLight> lights = frame.shading.lights;
    const bool ambient = std::any_of(lights.begin(), lights.end(),
                                     [](const PreparedLight& l) { return l.hasAmbient; });
    gbuffer_.resize(fb.tileCount(), ambient, frame.shading.shadows != nullptr);
    frame.log.memory.emplace_back("gbuffer", gbuffer_.memoryBytes());

    const GBufferProgram program{frame.view, &frame.shading, &gbuffer_, fb.tilesX()};
    raster::PassState state;
    state.packFragments = true;
    frame.pass("gbuffer", frame.opaque, state, program);
    if (isPipelineView(frame.settings.view)) {
        gbufferView(frame);
        return;
    }
    if (frame.settings.view != DebugView::Albedo) {
        cullLights(frame);
        lightingPass(frame);
    }
    transparentPass(frame);
}

void DeferredPipeline::cullLights(PipelineContext& frame) {
    Timer timer;
    const raster::Framebuffer& fb = frame.framebuffer;
    const std::span<const PreparedLight> lights = frame.shading.lights;
    const VolumeView view{frame.viewFromWorld,
                          frame.clipFromView,
                          frame.camera.projection == Camera::Projection::Orthographic,
                          frame.camera.zNear,
                          fb.width(),
                          fb.height()};
    volumes_.resize(lights.size());
    frame.pool.parallelFor(int64_t(lights.size()), 256, [&](int64_t begin, int64_t end) {
        for (int64_t k = begin; k < end; ++k)
            volumes_[size_t(k)] = lightVolume(lights[size_t(k)], view);
    });
    // Bin by rectangle, one row of tiles per task, lights in order.
    const int tilesX = fb.tilesX();
    tileLights_.resize(size_t(fb.tileCount()));
    frame.pool.parallelFor(fb.tilesY(), 1, [&](int64_t begin, int64_t end) {
        for (int64_t ty = begin; ty < end; ++ty) {
            for (int tx = 0; tx < tilesX; ++tx) tileLights_[size_t(ty * tilesX + tx)].clear();
            const int y0 = int(ty) * raster::kTileSize, y1 = y0 + raster::kTileSize - 1;
            for (size_t k = 0; k < volumes_.size(); ++k) {
                const LightVolume& v = volumes_[k];
                if (v.empty() || v.y1 < y0 || v.y0 > y1) continue;
                for (int tx = v.x0 / raster::kTileSize; tx <= v.x1 / raster::kTileSize; ++tx)
                    tileLights_[size_t(ty * tilesX + tx)].push_back(uint32_t(k));
            }
        }
    });
    size_t entries = 0;
    for (const auto& t : tileLights_) entries += t.size();
    frame.log.memory.emplace_back(
        "light lists", entries * sizeof(uint32_t) + volumes_.size() * sizeof(LightVolume));
    frame.log.add("culling", timer.elapsedMs());
}

// ---------------------------------------------------------------------------------------------
// The lighting pass (step 3 above) in its steps, per tile and per 4×4 pack.

namespace {

// The G-buffer planes of one tile the lighting reads, and the tile's colour (E, then lit).
struct TilePlanes {
    const float* windowDepth;
    const float *posX, *posY, *posZ;
    const float *nx, *ny, *nz;
    const float *dr, *dg, *db;
    const float *sr, *sg, *sb, *sh;
    const float *ar, *ag, *ab;  // mA; nullptr when the G-buffer has none
    const float *gx, *gy, *gz;  // the geometric normal (shadows)
    float *cr, *cg, *cb;
    TilePlanes(const GBuffer& g, raster::Framebuffer& fb, int tile, bool hasAmbient) {
        const auto planeOf = [&](GChannel c) { return g.plane(tile, c); };
        windowDepth = fb.depth(tile);
        posX = planeOf(GChannel::PositionX), posY = planeOf(GChannel::PositionY);
        posZ = planeOf(GChannel::PositionZ);
        nx = planeOf(GChannel::NormalX), ny = planeOf(GChannel::NormalY);
        nz = planeOf(GChannel::NormalZ);
        dr = planeOf(GChannel::DiffuseR), dg = planeOf(GChannel::DiffuseG);
        db = planeOf(GChannel::DiffuseB);
        sr = planeOf(GChannel::SpecularR), sg = planeOf(GChannel::SpecularG);
        sb = planeOf(GChannel::SpecularB), sh = planeOf(GChannel::Shininess);
        ar = ag = ab = nullptr;
        if (hasAmbient) {
            ar = planeOf(GChannel::AmbientR), ag = planeOf(GChannel::AmbientG);
            ab = planeOf(GChannel::AmbientB);
        }
        gx = gy = gz = nullptr;
        cr = fb.color(tile, 0), cg = fb.color(tile, 1), cb = fb.color(tile, 2);
    }
};

// Step 3a. The tile's view-depth range over its covered pixels; lo > hi when none is covered.
std::pair<float, float> tileDepthRange(const TilePlanes& t, const ViewDepth& viewDepth) {
    using raster::kBlocksPerTileSide;
    FloatL lo(kInf), hi(-kInf);
    for (int b = 0; b < kBlocksPerTileSide * kBlocksPerTileSide; ++b) {
        const MaskL covered = simd::load(t.windowDepth + b * simd::kLanes) < 1.0f;
        if (simd::none(covered)) continue;
        const FloatL d = viewDepth(loadVec3(t.posX, t.posY, t.posZ, b * simd::kLanes, covered));
        lo = simd::min(lo, simd::select(covered, d, FloatL(kInf)));
        hi = simd::max(hi, simd::select(covered, d, FloatL(-kInf)));
    }
    return {simd::hmin(lo), simd::hmax(hi)};
}

// Step 3b. The tile's lights: of those binned to it, the ones whose depth bounds meet the
// tile's range [tileLo, tileHi], in light order, each marked full when its volume holds the
// whole tile (pixels [ox, tx1] × [oy, ty1]). Returns whether every one is full.
bool gatherTileLights(std::span<const uint32_t> binned, std::span<const LightVolume> volumes,
                      std::span<const PreparedLight> lights, int ox, int oy, int tx1, int ty1,
                      float tileLo, float tileHi, TileLights& tl) {
    tl.clear();
    for (uint32_t k : binned) {
        const LightVolume& v = volumes[k];
        if (v.zMax < tileLo || v.zMin > tileHi) continue;
        tl.lights.push_back(lights[k]);
        tl.x0.push_back(v.x0), tl.y0.push_back(v.y0);
        tl.x1.push_back(v.x1), tl.y1.push_back(v.y1);
        tl.zMin.push_back(v.zMin), tl.zMax.push_back(v.zMax);
        tl.full.push_back(v.x0 <= ox && v.y0 <= oy && v.x1 >= tx1 && v.y1 >= ty1 &&
                          v.zMin <= tileLo && v.zMax >= tileHi);
    }
    tl.pass.resize(tl.lights.size());
    return std::all_of(tl.full.begin(), tl.full.end(), [](uint8_t f) { return f != 0; });
}

// Step 3c. Light volumes against the pack at pixel (px, py) with view depths d: rectangle,
// then depth bounds (scalar on the pack's range first, per pixel where the bounds cut through
// it). Writes tl.pass, returns the number of passing lights.
int testPackLights(TileLights& tl, const MaskL& covered, const FloatL& d, int px, int py) {
    using raster::kBlockSize;
    const float packLo = simd::hmin(simd::select(covered, d, FloatL(kInf)));
    const float packHi = simd::hmax(simd::select(covered, d, FloatL(-kInf)));
    int passing = 0;
    for (size_t j = 0; j < tl.lights.size(); ++j) {
        bool in = tl.full[j];
        if (!in && tl.x0[j] <= px + kBlockSize - 1 && tl.x1[j] >= px &&
            tl.y0[j] <= py + kBlockSize - 1 && tl.y1[j] >= py) {
            const float zLo = tl.zMin[j], zHi = tl.zMax[j];
            if (zLo <= packLo && zHi >= packHi)
                in = true;
            else if (zHi >= packLo && zLo <= packHi)
                in = simd::any(covered && d >= zLo && d <= zHi);
        }
        tl.pass[j] = in;
        passing += in;
    }
    return passing;
}

// Step 3d. The pack's surface from the G-buffer at its world positions p.
shading::SurfaceT<FloatL> packSurface(const TilePlanes& t, int offset, const MaskL& covered,
                                      const Vec3L& p, const ShadingContext& ctx) {
    shading::SurfaceT<FloatL> s;
    s.position = p;
    s.normal = loadVec3(t.nx, t.ny, t.nz, offset, covered);
    s.view = ctx.orthographic ? broadcastL(ctx.towardsViewer) : normalizeL(broadcastL(ctx.eye) - p);
    s.diffuse = loadVec3(t.dr, t.dg, t.db, offset, covered);
    s.specular = loadVec3(t.sr, t.sg, t.sb, offset, covered);
    s.shininess = simd::select(covered, simd::load(t.sh + offset), FloatL(0.0f));
    const FloatL zero(0.0f);
    s.ambient = t.ar ? loadVec3(t.ar, t.ag, t.ab, offset, covered) : Vec3L{zero, zero, zero};
    s.emission = {zero, zero, zero};  // in E already
    return s;
}

// Step 3e. The runs of passing lights (tl.pass; a gap of up to maxGap failing lights stays in
// a run) shaded for the pack and added to c in light order; with shadows, each run gets a
// PackShadow over the pack's positions p and geometric normals ng.
Vec3L addLightRuns(Vec3L c, const TileLights& tl, int maxGap, const shading::SurfaceT<FloatL>& s,
                   const ShadingContext& ctx, const Vec3L& p, const Vec3L& ng, const MaskL& covered,
                   int px, int py, int width, int height) {
    const int count = int(tl.lights.size());
    for (int j = 0; j < count;) {
        if (!tl.pass[size_t(j)]) {
            ++j;
            continue;
        }
        const int first = j;
        int last = j;
        for (++j; j < count && j - last <= maxGap; ++j)
            if (tl.pass[size_t(j)]) last = j;
        j = last + 1;
        const std::span<const PreparedLight> run(tl.lights.data() + first,
                                                 size_t(last + 1 - first));
        if (ctx.shadows) {
            const shadows::PackShadow shadow{
                ctx.shadows, run, &p, &ng, covered, shadows::blockPixels(px, py, width, height)};
            c = c + ctx.selected(shading::shade(s, Color3f(0.0f), run, ctx.specular, covered,
                                                shading::LightLoop::Interleaved4, shadow));
        } else {
            c = c + ctx.selected(shading::shade(s, Color3f(0.0f), run, ctx.specular, covered));
        }
    }
    return c;
}

}  // namespace

void DeferredPipeline::lightingPass(PipelineContext& frame) {
    Timer timer;
    raster::Framebuffer& fb = frame.framebuffer;
    const ShadingContext& ctx = frame.shading;
    const ViewDepth viewDepth(frame.viewFromWorld);
    const bool fogged = ctx.fogged();
    const bool hasAmbient = gbuffer_.has(GChannel::AmbientR);
    // Shadowed lights cost a lookup each, reached or not: no failing lights inside runs then.
    const int maxGap = ctx.shadows ? 0 : kMaxGap;
    const int tilesX = fb.tilesX(), width = fb.width(), height = fb.height();
    using namespace raster;

    frame.pool.parallelFor(fb.tileCount(), 1, [&](int64_t begin, int64_t end) {
        const simd::FlushDenormals ftz;  // on this worker, for the kernel (float_mode.h)
        TileLights tl;
        for (int64_t tileIndex = begin; tileIndex < end; ++tileIndex) {
            const int tile = int(tileIndex);
            const int ox = (tile % tilesX) * kTileSize, oy = (tile / tilesX) * kTileSize;
            TilePlanes t(gbuffer_, fb, tile, hasAmbient);
            const auto [tileLo, tileHi] = tileDepthRange(t, viewDepth);
            if (!(tileLo <= tileHi)) continue;  // nothing covered

            const int tx1 = std::min(ox + kTileSize, width) - 1;
            const int ty1 = std::min(oy + kTileSize, height) - 1;
            const bool allFull =
                gatherTileLights(tileLights_[size_t(tile)], volumes_, frame.shading.lights, ox, oy,
                                 tx1, ty1, tileLo, tileHi, tl);
            const int count = int(tl.lights.size());
            if (count == 0 && !fogged) continue;  // the colour already holds E
            // Every volume holds the whole tile (large lights): no per-pack test.
            if (allFull) std::fill(tl.pass.begin(), tl.pass.end(), uint8_t(1));
            if (ctx.shadows) {
                t.gx = gbuffer_.plane(tile, GChannel::GeometricX);
                t.gy = gbuffer_.plane(tile, GChannel::GeometricY);
                t.gz = gbuffer_.plane(tile, GChannel::GeometricZ);
            }

            for (int by = 0; by < kBlocksPerTileSide; ++by)
                for (int bx = 0; bx < kBlocksPerTileSide; ++bx) {
                    const int offset = (by * kBlocksPerTileSide + bx) * simd::kLanes;
                    const MaskL covered = simd::load(t.windowDepth + offset) < 1.0f;
                    if (simd::none(covered)) continue;
                    const Vec3L p = loadVec3(t.posX, t.posY, t.posZ, offset, covered);
                    const FloatL d = viewDepth(p);
                    const int px = ox + bx * kBlockSize, py = oy + by * kBlockSize;
                    const int passing = allFull ? count : testPackLights(tl, covered, d, px, py);
                    if (passing == 0 && !fogged) continue;

                    const shading::SurfaceT<FloatL> s = packSurface(t, offset, covered, p, ctx);
                    const FloatL zero(0.0f);
                    const Vec3L ng = ctx.shadows ? loadVec3(t.gx, t.gy, t.gz, offset, covered)
                                                 : Vec3L{zero, zero, zero};
                    Vec3L c = addLightRuns(loadVec3(t.cr, t.cg, t.cb, offset, covered), tl, maxGap,
                                           s, ctx, p, ng, covered, px, py, width, height);
                    if (fogged) c = ctx.withFog(ctx.fogFactor(p), c);
                    storeMasked(t.cr + offset, c.x, covered);
                    storeMasked(t.cg + offset, c.y, covered);
                    storeMasked(t.cb + offset, c.z, covered);
                }
        }
    });
    frame.log.add("lighting", timer.elapsedMs());
}

void DeferredPipeline::transparentPass(PipelineContext& frame) {
    if (frame.transparent.empty()) return;
    // Per-object light lists of the transparent objects, as the forward pipeline makes them.
    Timer timer;
    transparentLists_.resize(frame.scene.objects.size());
    for (const raster::DrawCall& d : frame.transparent) {
        std::vector<PreparedLight>& list = transparentLists_[d.drawId];
        list.clear();
        const Bounds3f bounds = frame.view.worldBounds(d.drawId);
        for (const PreparedLight& l : frame.shading.lights)
            if (reachesBounds(l, bounds)) list.push_back(l);
    }
    frame.log.add("culling", timer.elapsedMs());
    const ObjectLightLists lights{&transparentLists_};
    withLitProgram(frame, lights, [&](const auto& program) {
        frame.pass("transparent", frame.transparent, blendedState(), program);
    });
}

// The G-buffer views: one channel of the covered pixels as a display value in [0, 1].
void DeferredPipeline::gbufferView(PipelineContext& frame) {
    Timer timer;
    raster::Framebuffer& fb = frame.framebuffer;
    const DebugView view = frame.settings.view;
    const ViewDepth viewDepth(frame.viewFromWorld);
    using namespace raster;
    constexpr int kBlocks = kBlocksPerTileSide * kBlocksPerTileSide;

    // Depth: normalised over the covered pixels as the depth view is (nearest 1, farthest 0.15).
    float lo = kInf, hi = -kInf;
    if (view == DebugView::GBufferDepth) {
        std::vector<float> tileLo(size_t(fb.tileCount()), kInf),
            tileHi(size_t(fb.tileCount()), -kInf);
        frame.pool.parallelFor(fb.tileCount(), 8, [&](int64_t begin, int64_t end) {
            for (int64_t t = begin; t < end; ++t) {
                for (int b = 0; b < kBlocks; ++b) {
                    const int offset = b * simd::kLanes;
                    const MaskL covered = simd::load(fb.depth(int(t)) + offset) < 1.0f;
                    if (simd::none(covered)) continue;
                    const FloatL d = viewDepth(loadVec3(gbuffer_.plane(int(t), GChannel::PositionX),
                                                        gbuffer_.plane(int(t), GChannel::PositionY),
                                                        gbuffer_.plane(int(t), GChannel::PositionZ),
                                                        offset, covered));
                    tileLo[size_t(t)] = std::min(
                        tileLo[size_t(t)], simd::hmin(simd::select(covered, d, FloatL(kInf))));
                    tileHi[size_t(t)] = std::max(
                        tileHi[size_t(t)], simd::hmax(simd::select(covered, d, FloatL(-kInf))));
                }
            }
        });
        for (size_t t = 0; t < tileLo.size(); ++t)
            lo = std::min(lo, tileLo[t]), hi = std::max(hi, tileHi[t]);
    }
    const float span = hi > lo ? hi - lo : 1.0f;

    frame.pool.parallelFor(fb.tileCount(), 4, [&](int64_t begin, int64_t end) {
        for (int64_t t = begin; t < end; ++t) {
            const int tile = int(t);
            const auto plane = [&](GChannel c) { return gbuffer_.plane(tile, c); };
            for (int b = 0; b < kBlocks; ++b) {
                const int offset = b * simd::kLanes;
                const MaskL covered = simd::load(fb.depth(tile) + offset) < 1.0f;
                if (simd::none(covered)) continue;
                const auto at = [&](GChannel c) { return simd::load(plane(c) + offset); };
                FloatL r, g, bl;
                switch (view) {
                    case DebugView::GBufferDepth:
                        r = g = bl = 1.0f - 0.85f *
                                                (viewDepth(Vec3L{at(GChannel::PositionX),
                                                                 at(GChannel::PositionY),
                                                                 at(GChannel::PositionZ)}) -
                                                 lo) /
                                                span;
                        break;
                    case DebugView::GBufferNormal:
                        r = at(GChannel::NormalX) * 0.5f + 0.5f;
                        g = at(GChannel::NormalY) * 0.5f + 0.5f;
                        bl = at(GChannel::NormalZ) * 0.5f + 0.5f;
                        break;
                    case DebugView::GBufferDiffuse:
                        r = at(GChannel::DiffuseR), g = at(GChannel::DiffuseG),
                        bl = at(GChannel::DiffuseB);
                        break;
                    case DebugView::GBufferSpecular:
                        r = at(GChannel::SpecularR), g = at(GChannel::SpecularG),
                        bl = at(GChannel::SpecularB);
                        break;
                    case DebugView::GBufferShininess: {
                        const FloatL h = at(GChannel::Shininess);
                        r = g = bl = FloatL([&](auto i) {
                            return std::log2(1.0f + std::max(h[i], 0.0f)) / std::log2(1025.0f);
                        });
                        break;
                    }
                    default:  // GBufferEmission: the geometry pass wrote mE as the colour
                        r = simd::load(fb.color(tile, 0) + offset);
                        g = simd::load(fb.color(tile, 1) + offset);
                        bl = simd::load(fb.color(tile, 2) + offset);
                        break;
                }
                const auto store = [&](int channel, const FloatL& v) {
                    storeMasked(fb.color(tile, channel) + offset,
                                simd::min(simd::max(v, FloatL(0.0f)), FloatL(1.0f)), covered);
                };
                store(0, r);
                store(1, g);
                store(2, bl);
                store(3, FloatL(1.0f));
            }
        }
    });
    frame.log.add("gbuffer view", timer.elapsedMs());
}

}  // namespace lucerna::pipelines
