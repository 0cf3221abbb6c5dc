// The irregular z-buffer (`--shadows izb`): exact per-pixel hard shadows, no
// resolution aliasing and no depth bias. A shadow map samples the occluders on a regular grid
// of the light's image plane and asks each camera pixel to look its nearest texel up, which is
// where its jagged edges and its acne come from. The irregular z-buffer turns this around: the
// grid stores the camera's own samples — the points the pixels actually see — at their exact
// light-space positions (irregular positions inside the cells), and the occluders are
// rasterized conservatively into that grid, so every occluder meets every sample it could hide
// and the sample is tested exactly against the triangle.
//
// Sources: G. Johnson, W. Mark, C. Burns, "The Irregular Z-Buffer: Hardware Acceleration for
// Irregular Data Structures", ACM TOG 24(4), 2005 (the data structure, §3–4); C. Wyman,
// R. Hoetzlein, A. Lefohn, "Frustum-Traced Raster Shadows: Revisiting Irregular Z-Buffers",
// I3D 2015 (conservative rasterization into the light-space grid, an exact per-sample test,
// the lists built by count / prefix sum / fill).
//
// Algorithm, per shadowed light (computeMask):
//   1. Samples: every covered camera pixel (CameraSamples) becomes a shadow segment, built with
//      raytrace::shadowRay — the same origin offset δ along the geometric normal, direction
//      and end short of the light as the ray-traced ground truth (shadow_rays.h), so the two
//      agree by construction wherever the geometry does not sit exactly on a segment.
//   2. Light views: directional lights, one orthographic view along the light, fitted to the
//      samples' light-space bounds; spot lights, one perspective view along the spot's axis
//      when every sample lies within 75° of it, otherwise the cube below; point lights and area
//      lights (from the area's centre: the IZB is a hard-shadow technique), a cube of six 90°
//      perspective faces, each sample in the face of its major axis. A point light usually has
//      samples all around it, and one frustum cannot hold directions more than 90° apart; the
//      cube needs no fitting and its faces never stretch a cell more than 3√3 times, whereas
//      one wide frustum fitted to the samples would (tan of the half-angle grows without
//      bound). Faces without samples cost nothing. Each view's grid covers the bounding box
//      of its samples' projections.
//   3. Lists (counting sort, flat arrays): count the samples per cell, prefix-sum the counts
//      into offsets, fill one index array; no per-cell containers.
//   4. Occluders: every triangle of every object (the set the ray-traced shadow uses) is
//      clipped to the part in front of the light (perspective views), projected, and its
//      cells are found conservatively: the cells of its bounding box whose rectangle is not
//      entirely outside one of its edges (padded by kCellPad cells); each not yet shadowed
//      sample of such a cell is tested exactly: does its segment cross the triangle
//      (Möller–Trumbore in double precision, 0 < t < tfar)? A hit marks the sample shadowed.
// Parallel over fixed chunks of triangles; a sample's flag only goes from lit to shadowed, so
// the result does not depend on the order or the thread count (deterministic).
//
// Parameters: ShadowOptions::izbGrid, cells per side of the longer side of each view's grid;
// 0 (default) matches the cells to the view's samples (about one sample per cell).
// Memory (per light, transient): 32 bytes per covered pixel (segment origin, direction, end,
// flag, list entry) plus 4 bytes per cell; at 1280×720 about 33 MB; shadows::Shadows keeps the
// mask (4 bytes per pixel per light) in ScreenShadows.
// Artifacts: none by design. It differs from the ray-traced mask only where a segment passes
// within rounding distance of a triangle's edge (double here, Embree's float watertight test
// there): a few pixels on exact edges (tests/izb_test.cpp measures it). Points the camera does
// not see (transparent surfaces, hidden fragments) are not in the grid: ScreenShadows answers
// them with shadow rays.
// Cost: linear in samples plus the cells the occluders cover plus the sample tests; measured in
// docs/techniques/irregular-zbuffer.md. Debug view: `--view izb-samples` (samples per cell).
#pragma once

#include <cstdint>
#include <map>
#include <vector>

#include "scene/render_settings.h"
#include "shadows/screen_shadows.h"

namespace lucerna::shadows {

class IrregularZBuffer final : public ScreenTechnique {
public:
    // Cells are padded by this fraction of a cell on every side in the conservative raster.
    static constexpr double kCellPad = 0.05;

    explicit IrregularZBuffer(const ShadowOptions& options) : options_(options) {}

    void computeMask(const ScreenInputs& frame, int source, std::span<float> out) override;
    const char* name() const override { return "izb"; }

    // Samples per cell of light `source`'s first view that holds samples (row-major, row 0
    // first), for the izb-samples view; empty before computeMask(source).
    struct CellCounts {
        int width = 0, height = 0;
        std::vector<uint32_t> counts;
    };
    const CellCounts* cellCounts(int source) const;

    // Totals of the last computeMask: samples, non-empty cells, triangle–cell pairs visited,
    // exact sample tests.
    struct Counters {
        int64_t samples = 0, cells = 0, triangleCells = 0, tests = 0;
    };
    const Counters& counters() const { return counters_; }
    size_t memoryBytes() const { return peakBytes_; }

private:
    void prepareTriangles(const Scene& scene);

    ShadowOptions options_;
    const Scene* preparedFor_ = nullptr;
    std::vector<Vec3f> triangles_;  // world space, three vertices per triangle
    float triangleScale_ = 0.0f;    // as raytrace::EmbreeScene::triangleScale
    std::map<int, CellCounts> cellCounts_;
    Counters counters_;
    size_t peakBytes_ = 0;
};

}  // namespace lucerna::shadows
