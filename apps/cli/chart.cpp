#include "chart.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "stb/stb_easy_font.h"

namespace lucerna::chart {

namespace {

constexpr double kPanelWidth = 560, kPanelHeight = 420, kTitleHeight = 36;
constexpr double kLeft = 76, kRight = 24, kTop = 40, kBottom = 64;

// Shared axis ranges of every panel, so the panels compare at a glance.
struct Axes {
    double x0 = 1, x1 = 2;  // log2 range
    double y0 = 0, y1 = 1;  // log10 range (whole decades)
};

Axes axesOf(const Chart& c) {
    double xmin = INFINITY, xmax = -INFINITY, ymin = INFINITY, ymax = -INFINITY;
    for (const Panel& p : c.panels)
        for (const Series& s : p.series)
            for (auto [x, y] : s.points) {
                if (!(x > 0 && y > 0)) continue;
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

// Pixel position of a data point in panel `i`.
struct Mapper {
    Axes a;
    int panel;
    double px(double x) const {
        const double w = kPanelWidth - kLeft - kRight;
        return panel * kPanelWidth + kLeft + (std::log2(x) - a.x0) / (a.x1 - a.x0) * w;
    }
    double py(double y) const {
        const double h = kPanelHeight - kTop - kBottom;
        return kTitleHeight + kTop + h - (std::log10(y) - a.y0) / (a.y1 - a.y0) * h;
    }
    double left() const { return panel * kPanelWidth + kLeft; }
    double right() const { return (panel + 1) * kPanelWidth - kRight; }
    double top() const { return kTitleHeight + kTop; }
    double bottom() const { return kTitleHeight + kPanelHeight - kBottom; }
};

std::string hex(Color3f c) {
    auto ch = [](float v) { return int(std::lround(std::clamp(v, 0.0f, 1.0f) * 255)); };
    return fmt::format("#{:02x}{:02x}{:02x}", ch(c.x), ch(c.y), ch(c.z));
}

std::string escape(const std::string& s) {
    std::string out;
    for (char ch : s) {
        if (ch == '<')
            out += "&lt;";
        else if (ch == '>')
            out += "&gt;";
        else if (ch == '&')
            out += "&amp;";
        else
            out += ch;
    }
    return out;
}

std::string tickLabel(double log10Value) {
    const double v = std::pow(10.0, log10Value);
    return v >= 1 ? fmt::format("{:g}", v) : fmt::format("{:.{}f}", v, int(-log10Value));
}

// ---- raster drawing for the PNG -----------------------------------------------------------

struct Canvas {
    Image& img;
    void dot(double cx, double cy, double r, Color3f c) {
        const int x0 = int(std::floor(cx - r)), x1 = int(std::ceil(cx + r));
        const int y0 = int(std::floor(cy - r)), y1 = int(std::ceil(cy + r));
        for (int y = std::max(0, y0); y <= std::min(img.height() - 1, y1); ++y)
            for (int x = std::max(0, x0); x <= std::min(img.width() - 1, x1); ++x) {
                const double dx = x + 0.5 - cx, dy = y + 0.5 - cy;
                if (dx * dx + dy * dy <= r * r) img.at(x, y) = {c.x, c.y, c.z, 1.0f};
            }
    }
    void line(double x0, double y0, double x1, double y1, double width, Color3f c) {
        const double len = std::hypot(x1 - x0, y1 - y0);
        const int steps = std::max(1, int(std::ceil(len * 2)));
        for (int i = 0; i <= steps; ++i) {
            const double t = double(i) / steps;
            dot(x0 + (x1 - x0) * t, y0 + (y1 - y0) * t, width * 0.5, c);
        }
    }
    void rect(double x0, double y0, double x1, double y1, Color3f c) {
        for (int y = std::max(0, int(std::floor(y0)));
             y < std::min(img.height(), int(std::ceil(y1))); ++y)
            for (int x = std::max(0, int(std::floor(x0)));
                 x < std::min(img.width(), int(std::ceil(x1))); ++x)
                img.at(x, y) = {c.x, c.y, c.z, 1.0f};
    }
    // Text with its anchor: align 0 left, 0.5 centre, 1 right; `scale` × stb_easy_font's size
    // (about 6 × 7 pixels per character at scale 1).
    void text(const std::string& s, double x, double y, double scale, double align, Color3f c,
              bool vertical = false) {
        std::string t = s;
        static thread_local std::vector<float> buffer(99999);
        const int quads = stb_easy_font_print(0, 0, t.data(), nullptr, buffer.data(),
                                              int(buffer.size() * sizeof(float)));
        const double w = stb_easy_font_width(t.data()) * scale;
        for (int q = 0; q < quads; ++q) {
            const float* v = buffer.data() + q * 16;  // 4 vertices of x, y, z, colour
            double ax = v[0] * scale - w * align, ay = v[1] * scale - 3.5 * scale;
            double bx = v[8] * scale - w * align, by = v[9] * scale - 3.5 * scale;
            if (vertical)
                rect(x + ay, y - bx, x + by, y - ax, c);
            else
                rect(x + ax, y + ay, x + bx, y + by, c);
        }
    }
};

}  // namespace

std::string toSvg(const Chart& c) {
    const Axes a = axesOf(c);
    const double width = kPanelWidth * double(std::max<size_t>(1, c.panels.size()));
    const double height = kTitleHeight + kPanelHeight;
    std::string s = fmt::format(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" viewBox=\"0 0 {} "
        "{}\" "
        "font-family=\"sans-serif\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
        width, height, width, height);
    s += fmt::format("<text x=\"{}\" y=\"24\" font-size=\"18\" text-anchor=\"middle\">{}</text>\n",
                     width / 2, escape(c.title));
    for (size_t i = 0; i < c.panels.size(); ++i) {
        const Mapper m{a, int(i)};
        const Panel& p = c.panels[i];
        s += fmt::format(
            "<text x=\"{}\" y=\"{}\" font-size=\"15\" text-anchor=\"middle\">{}</text>\n",
            (m.left() + m.right()) / 2, m.top() - 12, escape(p.title));
        // Grid and ticks.
        for (double e = a.y0; e <= a.y1 + 1e-9; e += 1) {
            const double y = m.py(std::pow(10.0, e));
            s += fmt::format("<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"#ddd\"/>\n",
                             m.left(), y, m.right(), y);
            s += fmt::format(
                "<text x=\"{}\" y=\"{}\" font-size=\"12\" text-anchor=\"end\">{}</text>\n",
                m.left() - 6, y + 4, tickLabel(e));
        }
        for (double e = a.x0; e <= a.x1 + 1e-9; e += 1) {
            const double x = m.px(std::pow(2.0, e));
            s += fmt::format("<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"#eee\"/>\n", x,
                             m.top(), x, m.bottom());
            if (int(e) % 2 == 0 || a.x1 - a.x0 <= 8)
                s += fmt::format(
                    "<text x=\"{}\" y=\"{}\" font-size=\"12\" text-anchor=\"middle\">{:g}</text>\n",
                    x, m.bottom() + 16, std::pow(2.0, e));
        }
        s += fmt::format(
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\"/>\n",
            m.left(), m.top(), m.right() - m.left(), m.bottom() - m.top());
        s += fmt::format(
            "<text x=\"{}\" y=\"{}\" font-size=\"13\" text-anchor=\"middle\">{}</text>\n",
            (m.left() + m.right()) / 2, m.bottom() + 36, escape(c.xLabel));
        s += fmt::format(
            "<text x=\"{}\" y=\"{}\" font-size=\"13\" text-anchor=\"middle\" "
            "transform=\"rotate(-90 {} {})\">{}</text>\n",
            m.left() - 52, (m.top() + m.bottom()) / 2, m.left() - 52, (m.top() + m.bottom()) / 2,
            escape(c.yLabel));
        // Lines, markers, legend.
        for (size_t k = 0; k < p.series.size(); ++k) {
            const Series& se = p.series[k];
            std::string pts;
            for (auto [x, y] : se.points) pts += fmt::format("{:.1f},{:.1f} ", m.px(x), m.py(y));
            s += fmt::format(
                "<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"2.5\"/>\n", pts,
                hex(se.color));
            for (auto [x, y] : se.points)
                s += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"3.5\" fill=\"{}\"/>\n",
                                 m.px(x), m.py(y), hex(se.color));
            const double ly = m.top() + 16 + 18 * double(k);
            s += fmt::format(
                "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{}\" "
                "stroke-width=\"3\"/>\n",
                m.left() + 10, ly, m.left() + 32, ly, hex(se.color));
            s += fmt::format("<text x=\"{}\" y=\"{}\" font-size=\"12\">{}</text>\n", m.left() + 38,
                             ly + 4, escape(se.name));
        }
    }
    s += "</svg>\n";
    return s;
}

Image toImage(const Chart& c) {
    const Axes a = axesOf(c);
    const int width = int(kPanelWidth) * int(std::max<size_t>(1, c.panels.size()));
    const int height = int(kTitleHeight + kPanelHeight);
    Image img(width, height, {1, 1, 1, 1});
    Canvas cv{img};
    const Color3f black{0, 0, 0}, grid{0.87f, 0.87f, 0.87f}, faint{0.93f, 0.93f, 0.93f};
    cv.text(c.title, width / 2.0, 18, 2.0, 0.5, black);
    for (size_t i = 0; i < c.panels.size(); ++i) {
        const Mapper m{a, int(i)};
        const Panel& p = c.panels[i];
        cv.text(p.title, (m.left() + m.right()) / 2, m.top() - 16, 1.6, 0.5, black);
        for (double e = a.x0; e <= a.x1 + 1e-9; e += 1) {
            const double x = m.px(std::pow(2.0, e));
            cv.line(x, m.top(), x, m.bottom(), 1, faint);
            if (int(e) % 2 == 0 || a.x1 - a.x0 <= 8)
                cv.text(fmt::format("{:g}", std::pow(2.0, e)), x, m.bottom() + 14, 1.4, 0.5, black);
        }
        for (double e = a.y0; e <= a.y1 + 1e-9; e += 1) {
            const double y = m.py(std::pow(10.0, e));
            cv.line(m.left(), y, m.right(), y, 1, grid);
            cv.text(tickLabel(e), m.left() - 8, y, 1.4, 1.0, black);
        }
        cv.line(m.left(), m.top(), m.right(), m.top(), 1, black);
        cv.line(m.left(), m.bottom(), m.right(), m.bottom(), 1, black);
        cv.line(m.left(), m.top(), m.left(), m.bottom(), 1, black);
        cv.line(m.right(), m.top(), m.right(), m.bottom(), 1, black);
        cv.text(c.xLabel, (m.left() + m.right()) / 2, m.bottom() + 38, 1.5, 0.5, black);
        cv.text(c.yLabel, m.left() - 56, (m.top() + m.bottom()) / 2, 1.5, 0.5, black, true);
        for (size_t k = 0; k < p.series.size(); ++k) {
            const Series& se = p.series[k];
            for (size_t j = 1; j < se.points.size(); ++j)
                cv.line(m.px(se.points[j - 1].first), m.py(se.points[j - 1].second),
                        m.px(se.points[j].first), m.py(se.points[j].second), 2.5, se.color);
            for (auto [x, y] : se.points) cv.dot(m.px(x), m.py(y), 3.5, se.color);
            const double ly = m.top() + 16 + 18 * double(k);
            cv.line(m.left() + 10, ly, m.left() + 32, ly, 3, se.color);
            cv.text(se.name, m.left() + 38, ly, 1.4, 0.0, black);
        }
    }
    return img;
}

}  // namespace lucerna::chart
