#include "chart.h"

#include <cairo-svg.h>
#include <cairo.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace lucerna::chart {

namespace {

// Layout in pixels: a header (title, legend) over the panels; inside a panel, margins around the
// plot area for the panel title (top), the y tick labels and axis title (left) and the x tick
// labels and axis title (bottom).
constexpr double kPanelWidth = 560, kPanelHeight = 430, kHeaderHeight = 70;
constexpr double kLeft = 80, kRight = 22, kTop = 34, kBottom = 58;
constexpr double kXPad = 0.25;  // log2 units
constexpr const char* kFont = "DejaVu Sans";

struct Rgb {
    double r, g, b;
};
constexpr Rgb kInk{0.13, 0.13, 0.13}, kMuted{0.4, 0.4, 0.4}, kMajorGrid{0.84, 0.84, 0.84},
    kMinorGrid{0.93, 0.93, 0.93}, kFrame{0.55, 0.55, 0.55};

// Shared axis ranges of every panel, so the panels compare at a glance.
struct Axes {
    double x0 = 0, x1 = 1;  // log2 range (whole powers)
    double y0 = 0, y1 = 1;  // log10 range (whole decades)
};

Axes axesOf(const Chart& c) {
    double xmin = INFINITY, xmax = -INFINITY, ymin = INFINITY, ymax = -INFINITY;
    for (const Panel& p : c.panels)
        for (const Series& s : p.series)
            for (auto [x, y] : s.points) {
                if (!(x > 0 && y > 0) || !std::isfinite(x) || !std::isfinite(y)) continue;
                xmin = std::min(xmin, x), xmax = std::max(xmax, x);
                ymin = std::min(ymin, y), ymax = std::max(ymax, y);
            }
    Axes a;
    if (xmin > xmax) return a;
    a.x0 = std::floor(std::log2(xmin));
    a.x1 = std::max(a.x0 + 1, std::ceil(std::log2(xmax)));
    a.y0 = std::floor(std::log10(ymin));
    a.y1 = std::max(a.y0 + 1, std::ceil(std::log10(ymax)));
    return a;
}

// Pixel position of a data point in panel `panel`.
struct Mapper {
    Axes a;
    int panel;
    double left() const { return panel * kPanelWidth + kLeft; }
    double right() const { return (panel + 1) * kPanelWidth - kRight; }
    double top() const { return kHeaderHeight + kTop; }
    double bottom() const { return kHeaderHeight + kPanelHeight - kBottom; }
    // A quarter of a power of two is left free at either end, so that a point on the first or
    // last power and its marker are not cut by the frame.
    double px(double x) const {
        return left() +
               (std::log2(x) - a.x0 + kXPad) / (a.x1 - a.x0 + 2 * kXPad) * (right() - left());
    }
    double py(double y) const {
        return bottom() - (std::log10(y) - a.y0) / (a.y1 - a.y0) * (bottom() - top());
    }
};

// 0.01, 0.1, 1, 10, 100, 1000, 10000: decades as plain numbers (no exponent notation).
std::string decadeLabel(double log10Value) {
    const int e = int(std::lround(log10Value));
    if (e >= 0) return fmt::format("{:.0f}", std::pow(10.0, e));
    return fmt::format("{:.{}f}", std::pow(10.0, e), -e);
}

void setColor(cairo_t* cr, Rgb c) {
    cairo_set_source_rgb(cr, c.r, c.g, c.b);
}
void setColor(cairo_t* cr, Color3f c) {
    cairo_set_source_rgb(cr, std::clamp(c.x, 0.0f, 1.0f), std::clamp(c.y, 0.0f, 1.0f),
                         std::clamp(c.z, 0.0f, 1.0f));
}

struct Font {
    double size = 12;
    bool bold = false, italic = false;
};

void useFont(cairo_t* cr, Font f) {
    cairo_select_font_face(cr, kFont, f.italic ? CAIRO_FONT_SLANT_ITALIC : CAIRO_FONT_SLANT_NORMAL,
                           f.bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, f.size);
}

double textWidth(cairo_t* cr, const std::string& s, Font f) {
    useFont(cr, f);
    cairo_text_extents_t e;
    cairo_text_extents(cr, s.c_str(), &e);
    return e.x_advance;
}

// Text anchored at (x, y): alignX 0 left, 0.5 centre, 1 right; vertically centred on y (the
// middle of the font's capital height). `angle` in radians about the anchor.
void text(cairo_t* cr, const std::string& s, double x, double y, Font f, double alignX,
          double angle = 0) {
    useFont(cr, f);
    cairo_text_extents_t e;
    cairo_text_extents(cr, s.c_str(), &e);
    cairo_save(cr);
    cairo_translate(cr, x, y);
    cairo_rotate(cr, angle);
    cairo_move_to(cr, -e.x_advance * alignX, 0.36 * f.size);
    cairo_show_text(cr, s.c_str());
    cairo_restore(cr);
}

void line(cairo_t* cr, double x0, double y0, double x1, double y1) {
    cairo_move_to(cr, x0, y0);
    cairo_line_to(cr, x1, y1);
    cairo_stroke(cr);
}

void marker(cairo_t* cr, double x, double y, Color3f c) {
    cairo_arc(cr, x, y, 3.6, 0, 2 * M_PI);
    setColor(cr, c);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_set_line_width(cr, 1.0);
    cairo_stroke(cr);
}

void cross(cairo_t* cr, double x, double y, double r, Color3f c) {
    setColor(cr, c);
    cairo_set_line_width(cr, 2.6);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
    line(cr, x - r, y - r, x + r, y + r);
    line(cr, x - r, y + r, x + r, y - r);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
}

// The legend under the title: one entry per series of the first panel, then the over-budget
// marker when a line stopped, then the note, centred as one row.
void drawLegend(cairo_t* cr, const Chart& c, double width) {
    if (c.panels.empty()) return;
    const Font font{12.5};
    const Font note{12.5, false, true};
    const double y = 52, sample = 26, gap = 22;
    bool anyStopped = false;
    for (const Panel& p : c.panels)
        for (const Series& s : p.series) anyStopped |= s.stoppedAtBudget;
    const std::string stoppedText = "over budget: the line stops";
    const std::string noteText = "lower is better";
    double total = 0;
    for (const Series& s : c.panels.front().series)
        total += sample + 6 + textWidth(cr, s.name, font) + gap;
    if (anyStopped) total += 14 + 6 + textWidth(cr, stoppedText, font) + gap;
    total += 12 + 6 + textWidth(cr, noteText, note);
    double x = std::max(8.0, (width - total) / 2);
    for (const Series& s : c.panels.front().series) {
        setColor(cr, s.color);
        cairo_set_line_width(cr, 2.4);
        line(cr, x, y, x + sample, y);
        marker(cr, x + sample / 2, y, s.color);
        x += sample + 6;
        setColor(cr, kInk);
        text(cr, s.name, x, y, font, 0);
        x += textWidth(cr, s.name, font) + gap;
    }
    if (anyStopped) {
        cross(cr, x + 7, y, 5, {0.25f, 0.25f, 0.25f});
        x += 14 + 6;
        setColor(cr, kInk);
        text(cr, stoppedText, x, y, font, 0);
        x += textWidth(cr, stoppedText, font) + gap;
    }
    // A small down arrow drawn as a path (no dependence on the font having the glyph).
    setColor(cr, kMuted);
    cairo_set_line_width(cr, 1.6);
    line(cr, x + 6, y - 7, x + 6, y + 5);
    cairo_move_to(cr, x + 1.5, y + 1);
    cairo_line_to(cr, x + 6, y + 7);
    cairo_line_to(cr, x + 10.5, y + 1);
    cairo_stroke(cr);
    text(cr, noteText, x + 12 + 6, y, note, 0);
}

void drawPanel(cairo_t* cr, const Chart& c, const Axes& a, int index) {
    const Mapper m{a, index};
    const Panel& p = c.panels[size_t(index)];
    const Font tick{11.5}, axisTitle{12.5}, panelTitle{14, true};

    // Grid: minor lines at 2…9 × each decade, major lines at decades and powers of two.
    cairo_set_line_width(cr, 1);
    setColor(cr, kMinorGrid);
    for (double e = a.y0; e < a.y1; e += 1)
        for (int k = 2; k <= 9; ++k) {
            const double y = std::round(m.py(k * std::pow(10.0, e))) + 0.5;
            line(cr, m.left(), y, m.right(), y);
        }
    setColor(cr, kMajorGrid);
    for (double e = a.y0; e <= a.y1 + 1e-9; e += 1) {
        const double y = std::round(m.py(std::pow(10.0, e))) + 0.5;
        line(cr, m.left(), y, m.right(), y);
    }
    const bool everyPower = a.x1 - a.x0 <= 8;
    for (double e = a.x0; e <= a.x1 + 1e-9; e += 1) {
        const double x = std::round(m.px(std::pow(2.0, e))) + 0.5;
        setColor(cr, kMajorGrid);
        line(cr, x, m.top(), x, m.bottom());
        setColor(cr, kInk);
        line(cr, x, m.bottom(), x, m.bottom() + 4);
        if (everyPower || int(e - a.x0) % 2 == 0)
            text(cr, fmt::format("{:.0f}", std::pow(2.0, e)), x, m.bottom() + 15, tick, 0.5);
    }
    setColor(cr, kInk);
    for (double e = a.y0; e <= a.y1 + 1e-9; e += 1) {
        const double y = std::round(m.py(std::pow(10.0, e))) + 0.5;
        line(cr, m.left() - 4, y, m.left(), y);
        text(cr, decadeLabel(e), m.left() - 7, y, tick, 1);
    }
    setColor(cr, kFrame);
    cairo_rectangle(cr, std::round(m.left()) + 0.5, std::round(m.top()) + 0.5,
                    std::round(m.right() - m.left()), std::round(m.bottom() - m.top()));
    cairo_stroke(cr);

    // Titles: the panel's above, the axes' below and left (the y title on every panel: each
    // has its own tick labels and may be read alone).
    setColor(cr, kInk);
    text(cr, p.title, (m.left() + m.right()) / 2, m.top() - 16, panelTitle, 0.5);
    text(cr, c.xLabel, (m.left() + m.right()) / 2, m.bottom() + 38, axisTitle, 0.5);
    text(cr, c.yLabel, m.left() - 56, (m.top() + m.bottom()) / 2, axisTitle, 0.5, -M_PI / 2);

    // The budget line, where it falls inside the axes.
    const double yBudget = c.budget > 0 ? std::log10(c.budget) : -INFINITY;
    if (yBudget >= a.y0 && yBudget <= a.y1) {
        const double y = m.py(c.budget);
        const double dash[] = {5, 4};
        cairo_set_dash(cr, dash, 2, 0);
        cairo_set_line_width(cr, 1.2);
        setColor(cr, kMuted);
        line(cr, m.left(), y, m.right(), y);
        cairo_set_dash(cr, nullptr, 0, 0);
        const Font budgetFont{10.5, false, true};
        text(cr, fmt::format("budget {:g} ms", c.budget), m.left() + 6, y - 8, budgetFont, 0);
    }

    // The lines, clipped to the plot area, then their markers and over-budget crosses.
    cairo_save(cr);
    cairo_rectangle(cr, m.left(), m.top() - 8, m.right() - m.left(), m.bottom() - m.top() + 16);
    cairo_clip(cr);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    for (const Series& s : p.series) {
        if (s.points.empty()) continue;
        cairo_new_path(cr);
        for (auto [x, y] : s.points) cairo_line_to(cr, m.px(x), m.py(y));
        setColor(cr, s.color);
        cairo_set_line_width(cr, 2.4);
        cairo_stroke(cr);
    }
    for (const Series& s : p.series)
        for (size_t i = 0; i < s.points.size(); ++i) {
            const double x = m.px(s.points[i].first), y = m.py(s.points[i].second);
            if (i + 1 == s.points.size() && s.stoppedAtBudget)
                cross(cr, x, y, 5.5, s.color);
            else
                marker(cr, x, y, s.color);
        }
    cairo_restore(cr);

    // "over budget" above the crosses: one label for crosses close together, above the
    // highest of them.
    std::vector<std::pair<double, double>> crosses;  // pixel positions
    for (const Series& s : p.series)
        if (s.stoppedAtBudget && !s.points.empty())
            crosses.emplace_back(m.px(s.points.back().first), m.py(s.points.back().second));
    std::sort(crosses.begin(), crosses.end(), [](auto u, auto v) { return u.second < v.second; });
    const Font font{10.5, false, true};
    const double w = textWidth(cr, "over budget", font);
    std::vector<std::pair<double, double>> labelled;  // centres of the labels placed
    for (auto [cx, cy] : crosses) {
        // Centred on the cross, kept inside the plot area.
        const double x = std::clamp(cx, m.left() + w / 2 + 2, m.right() - w / 2 - 2);
        const double y = std::max(cy - 15, m.top() - 4);
        if (std::any_of(labelled.begin(), labelled.end(), [&](auto q) {
                return std::fabs(q.first - x) < w + 6 && std::fabs(q.second - y) < 48;
            }))
            continue;
        labelled.emplace_back(x, y);
        setColor(cr, kMuted);
        text(cr, "over budget", x, y, font, 0.5);
    }
}

void draw(cairo_t* cr, const Chart& c) {
    const auto [width, height] = chartSize(c);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    setColor(cr, kInk);
    text(cr, c.title, width / 2.0, 24, {17, true}, 0.5);
    drawLegend(cr, c, width);
    const Axes a = axesOf(c);
    for (size_t i = 0; i < c.panels.size(); ++i) drawPanel(cr, c, a, int(i));
}

cairo_status_t appendTo(void* closure, const unsigned char* data, unsigned int length) {
    static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
    return CAIRO_STATUS_SUCCESS;
}

void check(cairo_status_t status, const char* what) {
    if (status != CAIRO_STATUS_SUCCESS) fail("chart: {}: {}", what, cairo_status_to_string(status));
}

}  // namespace

std::pair<int, int> chartSize(const Chart& c) {
    return {int(kPanelWidth) * int(std::max<size_t>(1, c.panels.size())),
            int(kHeaderHeight + kPanelHeight)};
}

std::string toSvg(const Chart& c) {
    const auto [width, height] = chartSize(c);
    std::string svg;
    cairo_surface_t* surface = cairo_svg_surface_create_for_stream(appendTo, &svg, width, height);
    cairo_t* cr = cairo_create(surface);
    draw(cr, c);
    const cairo_status_t drawn = cairo_status(cr);
    cairo_destroy(cr);
    cairo_surface_finish(surface);  // writes the document
    const cairo_status_t written = cairo_surface_status(surface);
    cairo_surface_destroy(surface);
    check(drawn, "drawing the SVG");
    check(written, "writing the SVG");
    return svg;
}

std::string toPng(const Chart& c) {
    const auto [width, height] = chartSize(c);
    cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
    cairo_t* cr = cairo_create(surface);
    draw(cr, c);
    const cairo_status_t drawn = cairo_status(cr);
    cairo_destroy(cr);
    std::string png;
    const cairo_status_t written = cairo_surface_write_to_png_stream(surface, appendTo, &png);
    cairo_surface_destroy(surface);
    check(drawn, "drawing the PNG");
    check(written, "writing the PNG");
    return png;
}

}  // namespace lucerna::chart
