// Line charts for `lucerna bench pipelines`, in the style of the lecture's comparison slides:
// frame time against light count, one line per pipeline, one panel per light range, the panels
// side by side on shared axes. Both axes are logarithmic: x in powers of two, y in decades
// (with 2…9 as minor grid lines).
//
// One drawing path (Cairo, text in DejaVu Sans through Cairo's toy font API, fontconfig picks
// a fallback where it is missing) renders to an SVG surface and to an image surface for PNG,
// so the two files show the same chart. Besides the lines: the title, each panel's title,
// axis titles with units, tick labels, one legend of the series, a "lower is better" note,
// the time budget as a dashed line, and a ✕ labelled "over budget" where a line stopped
// because its last point exceeded the budget.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "math/vec.h"

namespace lucerna::chart {

struct Series {
    std::string name;
    Color3f color;                                  // sRGB, each in [0, 1]
    std::vector<std::pair<double, double>> points;  // (x, y), both > 0; sorted by x
    bool stoppedAtBudget = false;  // the last point exceeded the budget; the line ends there
};

struct Panel {
    std::string title;
    std::vector<Series> series;  // the same names and colours in every panel (one legend)
};

struct Chart {
    std::string title, xLabel, yLabel;  // axis titles with their units: "frame time (ms)"
    double budget = 0;                  // drawn as a dashed line where > 0, in y's units
    std::vector<Panel> panels;          // side by side
};

// Size of the chart in pixels (SVG user units): 560 per panel (at least one) by 500.
std::pair<int, int> chartSize(const Chart& chart);
// The chart as a standalone SVG document (text as glyph outlines).
std::string toSvg(const Chart& chart);
// The chart as the bytes of a PNG file of chartSize(chart), 8-bit RGB(A), white background.
std::string toPng(const Chart& chart);

}  // namespace lucerna::chart
