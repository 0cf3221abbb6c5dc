// Gouraud and flat shading's lighting (DESIGN §3 step 2): the illumination
// model evaluated at the vertices (Gouraud: each vertex with its normal) or once per triangle
// (flat: the centroid with the geometric normal, or OpenGL's provoking vertex, FlatPoint), after
// the vertex stage (src/raster/vertex_stage.h) and the shadow technique, before any pass. The
// fragments of LitProgram (lit_program.h) then interpolate or hold the colours.
// Source: Gouraud, "Continuous Shading of Curved Surfaces", IEEE Trans. Computers C-20(6),
// 1971; OpenGL 2.1 §2.14 (two-sided lighting, colour clamping §2.14.6, provoking vertex
// §2.14.7). CLI: `--shading gouraud|flat` (flat point and clamping: `--preset opengl`).
// Cost: one evaluation of the illumination model per vertex (Gouraud) or triangle (flat) and
// per lit side, in packs of simd::kLanes points; 12 bytes per lit point and side (24 for a
// textured material: its specular sum is kept apart), 4 per vertex for the fog factor.
#pragma once

#include <span>
#include <vector>

#include "core/parallel.h"
#include "pipelines/lit_program.h"
#include "raster/vertex_stage.h"
#include "scene/render_settings.h"
#include "scene/scene.h"

namespace lucerna::pipelines {

// Fills ObjectVertices::lit (and vertexFog, with fog per vertex) of `objects` for the settings'
// shading mode; Phong shading lights nothing here. ctx holds the frame's prepared lights, its
// shadow provider and the view's term selection.
void lightVertices(const ThreadPool& pool, const Scene& scene, const RenderSettings& settings,
                   const ShadingContext& ctx, std::span<const size_t> objects,
                   std::vector<ObjectVertices>& vertices);

}  // namespace lucerna::pipelines
