// Line charts for `lucerna bench pipelines`, in the style of the lecture's comparison slides:
// frame time against light count, one line per pipeline, one panel per light range. The same
// layout is written as SVG (text) and drawn into an Image for PNG (lines, markers and labels;
// the labels use stb_easy_font's built-in stroke font, so no font file is needed).
// Axes are logarithmic: x in powers of two, y in decades.
#pragma once

#include <string>
#include <vector>

#include "core/image.h"
#include "math/vec.h"

namespace lucerna::chart {

struct Series {
    std::string name;
    Color3f color;
    std::vector<std::pair<double, double>> points;  // (x, y), both > 0; sorted by x
};

struct Panel {
    std::string title;
    std::vector<Series> series;
};

struct Chart {
    std::string title, xLabel, yLabel;
    std::vector<Panel> panels;  // side by side
};

// The chart as a standalone SVG document.
std::string toSvg(const Chart& chart);
// The chart drawn into an image of the same layout (linear RGB, white background).
Image toImage(const Chart& chart);

}  // namespace lucerna::chart
