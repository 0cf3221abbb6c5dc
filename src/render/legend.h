// The colour key of a palette-coded debug view, drawn into the frame's image: a one-line title
// saying what the colours measure, and either a bar of the palette's colours with numbers under
// it (light-heatmap, overdraw, izb-samples, penumbra, shadow-mask) or a row of labelled swatches
// (shadow-error). The bar's pixels are the palette function's own colours, written as floats
// into the image, so the key is true to the last bit; the title, the numbers and the translucent
// backing are drawn with Cairo (the toy text API, "DejaVu Sans") and composited over the image
// in its display encoding. The legend sits in the bottom-left corner, sized by the image height
// (text ≈ height / 40 pixels, at least 10), and is left out of images too small to hold it
// legibly: under 160 × 90, or narrower than its title at that size (about 300 pixels for the
// longest titles at 10-pixel text). RenderSettings::legend (CLI `--no-legend`) leaves it out for
// machine comparison: the image is then exactly the view's without any legend.
// Cost: one Cairo surface the size of the legend (4-6 % of a 1920 × 1080 image), a few text
// runs, one pass over its pixels: 0.3 ms at 960 × 540 (the viewer's "legend" pass).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "math/vec.h"
#include "render/renderer.h"
#include "scene/render_settings.h"

namespace lucerna {

struct LegendTick {
    double at;  // along the bar, 0 (left end) to 1 (right end)
    std::string label;
};

struct LegendSwatch {
    Vec3f color;
    std::string label;
};

// What a view's key says.
struct Legend {
    std::string title;
    // A bar: colorAt(u) is the palette's colour at u in [0, 1] along it (the bar's column x of
    // width w shows colorAt((x + 0.5) / w)), with numbers at the ticks. Empty: swatches.
    std::function<Vec3f(double u)> colorAt;
    std::vector<LegendTick> ticks;
    std::vector<LegendSwatch> swatches;
};

// The key of `view` for a frame rendered with `settings` whose statistics are `stats` (the
// heat map's title gives the frame's largest light count); none for a view that needs none
// (the colour views, depth, normal, primitive id, the G-buffer channels, the shadow map).
std::optional<Legend> legendFor(DebugView view, const RenderSettings& settings,
                                const FrameStats& stats);

// Where a legend goes in a width × height image (pixels, top-left origin).
struct LegendLayout {
    int x = 0, y = 0, width = 0, height = 0;              // the backing box
    int barX = 0, barY = 0, barWidth = 0, barHeight = 0;  // the bar (bars only)
    double fontPx = 0;
    bool fits = false;  // false: the image is too small, nothing is drawn
};
LegendLayout legendLayout(const Legend& legend, int width, int height);

// Draws `legend` into frame.image (in frame.encoding) and re-encodes the rows it covers into
// frame.rgba8 when frame.wantRgba8. Returns the layout it used.
LegendLayout drawLegend(const Legend& legend, Frame& frame);

}  // namespace lucerna
