#include "render/legend.h"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "pipelines/light_culling.h"
#include "render/debug_views.h"
#include "shadows/shadows.h"

namespace lucerna {

namespace {

// The palettes' keys, one function per view.

// light-heatmap: heatmapColor() over log2(1 + n) / log2(1 + kHeatmapMax); a column shows the
// colour of the whole light count nearest its position.
Legend heatmapLegend(const FrameStats& stats) {
    Legend l;
    const std::string cell = stats.lightListCell.empty() ? "tile" : stats.lightListCell;
    l.title = "lights per " + cell + ", log scale (frame max " +
              std::to_string(stats.lightsPerCellMax) + ")";
    const double top = std::log2(1.0 + pipelines::kHeatmapMax);
    l.colorAt = [top](double u) {
        return pipelines::heatmapColor(int(std::lround(std::exp2(u * top) - 1.0)));
    };
    for (int n : {0, 1, 4, 16, 64, pipelines::kHeatmapMax}) {
        std::string label = std::to_string(n);
        if (n == pipelines::kHeatmapMax) label += "+";
        l.ticks.push_back({std::log2(1.0 + n) / top, label});
    }
    return l;
}

// A bar of `cells` equal cells, cell i the palette's colour of i; ticks at the named cells.
template <class Palette>
void cellBar(Legend& l, int cells, const Palette& palette, std::initializer_list<int> named) {
    l.colorAt = [cells, palette](double u) { return palette(std::min(cells - 1, int(u * cells))); };
    for (int i : named)
        l.ticks.push_back(
            {(i + 0.5) / cells, std::to_string(i) + (i == cells - 1 ? "+" : std::string())});
}

// Overdraw and depth complexity share the palette; the title says which count it is.
Legend fragmentCountLegend(const char* title) {
    Legend l;
    l.title = title;
    cellBar(l, 9, [](int n) { return overdrawColor(n); }, {0, 1, 2, 3, 4, 5, 6, 7, 8});
    return l;
}

Legend izbLegend() {
    Legend l;
    l.title = "camera samples per IZB grid cell";
    cellBar(l, 17, [](int n) { return izbHeat(uint32_t(n)); }, {0, 1, 4, 8, 12, 16});
    return l;
}

// penumbra: the umbra's colour, then (1, v, 0) for 0 < v < 1, then the lit colour.
Legend penumbraLegend() {
    Legend l;
    l.title = "penumbra: light visibility v";
    constexpr double kEnd = 0.14;  // each end cell's share of the bar
    l.colorAt = [](double u) {
        if (u < kEnd) return penumbraColor(0.0f);
        if (u > 1.0 - kEnd) return penumbraColor(1.0f);
        return penumbraColor(std::clamp(float((u - kEnd) / (1.0 - 2.0 * kEnd)), 1e-6f, 0.999999f));
    };
    l.ticks = {{kEnd / 2, "umbra"},
               {kEnd + 0.25 * (1 - 2 * kEnd), "0.25"},
               {0.5, "0.5"},
               {kEnd + 0.75 * (1 - 2 * kEnd), "0.75"},
               {1 - kEnd / 2, "lit"}};
    return l;
}

Legend shadowMaskLegend() {
    Legend l;
    l.title = "light visibility (0 shadowed, 1 lit)";
    l.colorAt = [](double u) { return Vec3f(float(u)); };
    for (double v : {0.0, 0.25, 0.5, 0.75, 1.0}) {
        char label[16];
        std::snprintf(label, sizeof label, "%g", v);
        l.ticks.push_back({v, label});
    }
    return l;
}

Legend shadowErrorLegend(const RenderSettings& settings) {
    Legend l;
    l.title = std::string("shadow error: ") + toString(shadows::techniqueFor(settings)) +
              " vs ray-traced shadows";
    l.swatches = {{kFalseShadowColor, "false shadow"},
                  {kFalseLightColor, "false light"},
                  {kAgreeLitColor, "agree: lit"},
                  {kAgreeShadowedColor, "agree: shadowed"},
                  {Vec3f(0.0f), "no surface"}};
    return l;
}

// Cairo's toy text API with the legend's face.
void selectFont(cairo_t* cr, double px) {
    cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, px);
}

double textWidth(cairo_t* cr, const std::string& s) {
    cairo_text_extents_t e;
    cairo_text_extents(cr, s.c_str(), &e);
    return e.x_advance;
}

struct CairoDeleter {
    void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
    void operator()(cairo_t* c) const { cairo_destroy(c); }
};
using Surface = std::unique_ptr<cairo_surface_t, CairoDeleter>;
using Context = std::unique_ptr<cairo_t, CairoDeleter>;

// Sizes in units of the font's pixel size f.
constexpr double kPad = 0.55, kMargin = 0.6, kTitleLine = 1.35, kBarHeight = 1.1,
                 kTickLength = 0.35, kLabelLine = 1.3, kSwatch = 0.95, kSwatchGap = 0.35,
                 kSwatchSpacing = 1.1;
constexpr int kMinWidth = 160, kMinHeight = 90;

// The swatches flowed into rows no wider than `maxWidth`: each row's swatch indices.
std::vector<std::vector<size_t>> swatchRows(cairo_t* cr, const Legend& l, double f, double maxWidth,
                                            double& widest) {
    std::vector<std::vector<size_t>> rows(1);
    double x = 0;
    widest = 0;
    for (size_t i = 0; i < l.swatches.size(); ++i) {
        const double w = (kSwatch + kSwatchGap) * f + textWidth(cr, l.swatches[i].label);
        if (x > 0 && x + kSwatchSpacing * f + w > maxWidth) rows.emplace_back(), x = 0;
        x += (x > 0 ? kSwatchSpacing * f : 0) + w;
        rows.back().push_back(i);
        widest = std::max(widest, x);
    }
    return rows;
}

LegendLayout layout(cairo_t* cr, const Legend& l, int width, int height) {
    LegendLayout g;
    if (width < kMinWidth || height < kMinHeight) return g;
    const double f = std::max(10.0, std::round(height / 40.0));
    g.fontPx = f;
    selectFont(cr, f);
    const int margin = int(std::lround(kMargin * f)), pad = int(std::lround(kPad * f));
    const int room = width - 2 * margin - 2 * pad;  // the widest content
    int contentW = int(std::ceil(textWidth(cr, l.title)));
    int contentH = int(std::lround(kTitleLine * f));
    if (l.colorAt) {
        g.barWidth = std::min(room, int(std::lround(18 * f)));
        g.barHeight = int(std::lround(kBarHeight * f));
        contentW = std::max(contentW, g.barWidth);
        contentH += g.barHeight + int(std::lround((kTickLength + kLabelLine) * f));
    } else {
        double widest = 0;
        const size_t rows = swatchRows(cr, l, f, room, widest).size();
        contentW = std::max(contentW, int(std::ceil(widest)));
        contentH += int(std::lround(double(rows) * kLabelLine * f));
    }
    g.width = std::min(contentW, room) + 2 * pad;
    g.height = contentH + 2 * pad;
    g.x = margin;
    g.y = height - margin - g.height;
    g.barX = g.x + pad;
    g.barY = g.y + pad + int(std::lround(kTitleLine * f));
    g.fits = g.y >= margin && contentW <= room;
    return g;
}

// The image's display value of a channel (what its encoding writes) and back.
float toDisplay(float v, Encoding e) {
    return e == Encoding::Linear ? v : linearToSrgb(std::clamp(v, 0.0f, 1.0f));
}
float fromDisplay(float v, Encoding e) {
    return e == Encoding::Linear ? v : srgbToLinear(v);
}

}  // namespace

std::optional<Legend> legendFor(DebugView view, const RenderSettings& settings,
                                const FrameStats& stats) {
    switch (view) {
        case DebugView::LightHeatmap:
            return heatmapLegend(stats);
        case DebugView::Overdraw:
            return fragmentCountLegend("fragments shaded per pixel");
        case DebugView::DepthComplexity:
            return fragmentCountLegend("fragments rasterized per pixel, hidden ones too");
        case DebugView::IzbSamples:
            return izbLegend();
        case DebugView::Penumbra:
            return penumbraLegend();
        case DebugView::ShadowMask:
            return shadowMaskLegend();
        case DebugView::ShadowError:
            return shadowErrorLegend(settings);
        default:
            return std::nullopt;
    }
}

LegendLayout legendLayout(const Legend& legend, int width, int height) {
    const Surface scratch(cairo_image_surface_create(CAIRO_FORMAT_ARGB32, 1, 1));
    const Context cr(cairo_create(scratch.get()));
    return layout(cr.get(), legend, width, height);
}

LegendLayout drawLegend(const Legend& l, Frame& frame) {
    Image& img = frame.image;
    const LegendLayout g = legendLayout(l, img.width(), img.height());
    if (!g.fits) return g;

    // Backing, title, tick marks and labels (or swatches) in Cairo, in the box's coordinates.
    const Surface surface(cairo_image_surface_create(CAIRO_FORMAT_ARGB32, g.width, g.height));
    const Context context(cairo_create(surface.get()));
    cairo_t* cr = context.get();
    const double f = g.fontPx, pad = g.barX - g.x;
    const double rr = 0.35 * f;  // corner radius
    cairo_new_sub_path(cr);
    cairo_arc(cr, g.width - rr, rr, rr, -M_PI / 2, 0);
    cairo_arc(cr, g.width - rr, g.height - rr, rr, 0, M_PI / 2);
    cairo_arc(cr, rr, g.height - rr, rr, M_PI / 2, M_PI);
    cairo_arc(cr, rr, rr, rr, M_PI, 3 * M_PI / 2);
    cairo_close_path(cr);
    cairo_set_source_rgba(cr, 0.08, 0.08, 0.08, 0.72);
    cairo_fill(cr);

    selectFont(cr, f);
    cairo_font_extents_t fe;
    cairo_font_extents(cr, &fe);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_move_to(cr, pad, pad + fe.ascent);
    cairo_show_text(cr, l.title.c_str());

    const double barX = g.barX - g.x, barY = g.barY - g.y;
    struct SwatchRect {
        int x, y, size;
        Vec3f color;
    };
    std::vector<SwatchRect> swatchRects;  // inside each swatch's frame, in image pixels
    if (l.colorAt) {
        // A 1-pixel frame around the bar (outside it), ticks and their numbers under it.
        cairo_set_line_width(cr, 1);
        cairo_set_source_rgb(cr, 0.85, 0.85, 0.85);
        cairo_rectangle(cr, barX - 0.5, barY - 0.5, g.barWidth + 1, g.barHeight + 1);
        cairo_stroke(cr);
        const double tickTop = barY + g.barHeight + 1, tickEnd = tickTop + kTickLength * f;
        for (const LegendTick& t : l.ticks) {
            const double x = std::floor(barX + t.at * g.barWidth) + 0.5;
            cairo_move_to(cr, x, tickTop);
            cairo_line_to(cr, x, tickEnd);
            cairo_stroke(cr);
            const double w = textWidth(cr, t.label);
            const double lx = std::clamp(x - w / 2, pad * 0.5, g.width - pad * 0.5 - w);
            cairo_move_to(cr, lx, tickEnd + fe.ascent);
            cairo_show_text(cr, t.label.c_str());
        }
    } else {
        double widest = 0;
        const auto rows = swatchRows(cr, l, f, g.width - 2 * pad, widest);
        double y = barY;
        for (const auto& row : rows) {
            double x = barX;
            for (size_t i : row) {
                const LegendSwatch& s = l.swatches[i];
                const double top = y + (kLabelLine - kSwatch) * f / 2;
                // The swatch's colour as the image will show it (display values).
                cairo_set_source_rgb(cr, toDisplay(s.color.x, frame.encoding),
                                     toDisplay(s.color.y, frame.encoding),
                                     toDisplay(s.color.z, frame.encoding));
                cairo_rectangle(cr, std::round(x) + 0.5, std::round(top) + 0.5,
                                std::round(kSwatch * f), std::round(kSwatch * f));
                swatchRects.push_back({g.x + int(std::round(x)) + 1, g.y + int(std::round(top)) + 1,
                                       int(std::round(kSwatch * f)) - 1, s.color});
                cairo_fill_preserve(cr);
                cairo_set_source_rgb(cr, 0.85, 0.85, 0.85);
                cairo_set_line_width(cr, 1);
                cairo_stroke(cr);
                x += (kSwatch + kSwatchGap) * f;
                cairo_set_source_rgb(cr, 1, 1, 1);
                cairo_move_to(cr, x, y + (kLabelLine * f - fe.height) / 2 + fe.ascent);
                cairo_show_text(cr, s.label.c_str());
                x += textWidth(cr, s.label) + kSwatchSpacing * f;
            }
            y += kLabelLine * f;
        }
    }
    cairo_surface_flush(surface.get());

    // Composite (Cairo's pixels are premultiplied 0xAARRGGBB words in display values) over the
    // image in its encoding.
    const unsigned char* data = cairo_image_surface_get_data(surface.get());
    const int stride = cairo_image_surface_get_stride(surface.get());
    for (int y = 0; y < g.height; ++y) {
        const auto* row = reinterpret_cast<const uint32_t*>(data + size_t(y) * size_t(stride));
        for (int x = 0; x < g.width; ++x) {
            const uint32_t px = row[x];
            const float a = float(px >> 24) / 255.0f;
            if (a == 0.0f) continue;
            const float src[3] = {float((px >> 16) & 0xff) / 255.0f,
                                  float((px >> 8) & 0xff) / 255.0f, float(px & 0xff) / 255.0f};
            Vec4f& p = img.at(g.x + x, g.y + y);
            for (int c = 0; c < 3; ++c)
                p[c] = fromDisplay(src[c] + (1.0f - a) * toDisplay(p[c], frame.encoding),
                                   frame.encoding);
            p[3] = 1.0f;
        }
    }
    // The bar: the palette's own colours, as floats.
    if (l.colorAt)
        for (int x = 0; x < g.barWidth; ++x) {
            const Vec3f c = l.colorAt((x + 0.5) / g.barWidth);
            for (int y = 0; y < g.barHeight; ++y)
                img.at(g.barX + x, g.barY + y) = {c.x, c.y, c.z, 1};
        }
    for (const SwatchRect& r : swatchRects)
        for (int y = r.y; y < r.y + r.size; ++y)
            for (int x = r.x; x < r.x + r.size; ++x)
                img.at(x, y) = {r.color.x, r.color.y, r.color.z, 1};
    if (frame.wantRgba8)
        for (int y = g.y; y < g.y + g.height; ++y) encodeRgba8Row(frame, y, g.x, g.width);
    return g;
}

}  // namespace lucerna
