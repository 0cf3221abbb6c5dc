// Frame statistics (core/frame_stats.h) as JSON, the same keys wherever they are printed:
// `render --stats json`, `view --stats json`, the bench modes' JSON files.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <utility>
#include <vector>

#include "core/frame_stats.h"
#include "core/statistics.h"

namespace lucerna {

// {name: value, ...} in order (passes in ms, memory in bytes).
template <class T>
nlohmann::ordered_json namedJson(const std::vector<std::pair<std::string, T>>& values) {
    nlohmann::ordered_json j = nlohmann::ordered_json::object();
    for (const auto& [name, v] : values) j[name] = v;
    return j;
}

// The median of each pass over the frames `times` holds, {name: ms, ...}.
inline nlohmann::ordered_json medianPassesJson(const PassTimes& times) {
    nlohmann::ordered_json j = nlohmann::ordered_json::object();
    for (const auto& [name, samples] : times.samples) j[name] = median(samples);
    return j;
}

// Forward+ and clustered: {"cell", "cells", "mean_lights", "max_lights"}; null otherwise.
inline nlohmann::ordered_json lightListsJson(const FrameStats& s) {
    if (s.lightListCell.empty()) return nullptr;
    return {{"cell", s.lightListCell},
            {"cells", s.lightListCells},
            {"mean_lights", s.lightsPerCellMean},
            {"max_lights", s.lightsPerCellMax}};
}

// Every field of one frame's statistics.
inline nlohmann::ordered_json frameStatsJson(const FrameStats& s) {
    nlohmann::ordered_json j;
    j["frame_ms"] = s.frameMs;
    j["passes"] = namedJson(s.passes);
    j["triangles_in"] = s.trianglesIn;
    j["triangles_rasterized"] = s.trianglesRasterized;
    j["objects_culled"] = s.objectsCulled;
    j["triangles_culled"] = s.trianglesCulled;
    j["pixels"] = s.pixels;
    j["fragments"] = s.fragments;
    j["non_finite_values"] = s.nonFiniteValues;
    j["shadow_fallback_lanes"] = s.shadowFallbackLanes;
    j["memory_bytes"] = namedJson(s.memory);
    if (!s.lightListCell.empty()) j["light_lists"] = lightListsJson(s);
    if (s.samplesPerPixel > 0)
        j["rays"] = {{"samples_per_pixel", s.samplesPerPixel},
                     {"primary", s.primaryRays},
                     {"secondary", s.secondaryRays},
                     {"shadow", s.shadowRays},
                     {"path_vertices", s.pathVertices}};
    j["threads"] = s.threads;
    return j;
}

}  // namespace lucerna
