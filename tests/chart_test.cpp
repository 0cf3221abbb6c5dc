// The benchmark chart (apps/cli/chart.h): one Cairo drawing as PNG and as SVG.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "chart.h"
#include "io/image_io.h"

using namespace lucerna;

namespace {

const Color3f kRed{0.84f, 0.15f, 0.16f}, kBlue{0.12f, 0.47f, 0.71f};

chart::Chart sample(const std::string& title = "Many lights") {
    chart::Chart c;
    c.title = title;
    c.xLabel = "lights";
    c.yLabel = "frame time (ms)";
    c.budget = 1000;
    for (const char* range : {"small", "large"}) {
        chart::Panel p;
        p.title = range;
        chart::Series fast{"fast", kBlue, {{1, 5}, {16, 8}, {256, 20}, {4096, 60}}};
        chart::Series slow{"slow", kRed, {{1, 10}, {16, 90}, {256, 1500}}, true};
        p.series = {fast, slow};
        c.panels.push_back(p);
    }
    return c;
}

// Pixels within 0.04 of `c` in each channel.
int countNear(const Image& img, Color3f c) {
    int n = 0;
    for (const Vec4f& p : img.pixels())
        n += std::fabs(p.x - c.x) < 0.04f && std::fabs(p.y - c.y) < 0.04f &&
             std::fabs(p.z - c.z) < 0.04f;
    return n;
}

// Well-formed XML: every element closed in order (declarations, comments and CDATA skipped).
// Returns the element names in document order.
std::vector<std::string> elements(const std::string& xml) {
    std::vector<std::string> open, all;
    size_t i = 0;
    while ((i = xml.find('<', i)) != std::string::npos) {
        if (xml.compare(i, 4, "<!--") == 0) {
            i = xml.find("-->", i);
            EXPECT_NE(i, std::string::npos) << "comment not closed";
            if (i == std::string::npos) break;
            continue;
        }
        const size_t end = xml.find('>', i);
        EXPECT_NE(end, std::string::npos) << "tag not closed at " << i;
        if (end == std::string::npos) break;
        const std::string tag = xml.substr(i + 1, end - i - 1);
        i = end;
        if (tag.empty() || tag[0] == '?' || tag[0] == '!') continue;
        if (tag[0] == '/') {
            EXPECT_FALSE(open.empty()) << "</" << tag << "> closes nothing";
            if (open.empty()) break;
            EXPECT_EQ(open.back(), tag.substr(1));
            open.pop_back();
            continue;
        }
        const std::string name = tag.substr(0, tag.find_first_of(" \t\n/"));
        all.push_back(name);
        if (tag.back() != '/') open.push_back(name);
    }
    EXPECT_TRUE(open.empty()) << open.size() << " elements left open";
    return all;
}

size_t countOf(const std::vector<std::string>& names, const std::string& name) {
    return size_t(std::count(names.begin(), names.end(), name));
}

}  // namespace

TEST(Chart, PngOfTheStatedSizeWithLinesAndText) {
    const chart::Chart c = sample();
    EXPECT_EQ(chart::chartSize(c), (std::pair{1120, 500}));
    const std::string png = chart::toPng(c);
    ASSERT_GT(png.size(), 8u);
    EXPECT_EQ(png.substr(1, 3), "PNG");
    const Image img = decodeImage(reinterpret_cast<const unsigned char*>(png.data()), png.size(),
                                  "chart.png", false);
    ASSERT_EQ(img.width(), 1120);
    ASSERT_EQ(img.height(), 500);
    EXPECT_EQ(img.at(0, 0).x, 1.0f);  // white background
    EXPECT_EQ(img.at(1119, 499).z, 1.0f);
    // Each series' line in both panels and the legend.
    EXPECT_GT(countNear(img, kRed), 400);
    EXPECT_GT(countNear(img, kBlue), 400);
    // Text: dark pixels in the title band (antialiased glyphs, not blocks).
    int dark = 0, grey = 0;
    for (int y = 0; y < 40; ++y)
        for (int x = 0; x < img.width(); ++x) {
            dark += img.at(x, y).x < 0.3f;
            grey += img.at(x, y).x > 0.35f && img.at(x, y).x < 0.9f;
        }
    EXPECT_GT(dark, 100);
    EXPECT_GT(grey, 50);
}

TEST(Chart, EmptyChartIsStillAPicture) {
    chart::Chart c;
    c.title = "nothing yet";
    const std::string png = chart::toPng(c);
    const Image img = decodeImage(reinterpret_cast<const unsigned char*>(png.data()), png.size(),
                                  "chart.png", false);
    EXPECT_EQ(img.width(), 560);
    EXPECT_EQ(img.height(), 500);
    EXPECT_NO_THROW(elements(chart::toSvg(c)));
}

TEST(Chart, SvgIsWellFormedWithTextAsGlyphs) {
    const std::string svg = chart::toSvg(sample());
    EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
    EXPECT_NE(svg.find("viewBox=\"0 0 1120 500\""), std::string::npos);
    const std::vector<std::string> names = elements(svg);
    ASSERT_FALSE(names.empty());
    EXPECT_EQ(names.front(), "svg");
    EXPECT_GT(countOf(names, "path"), 40u);  // grid, lines, markers, glyph outlines
    // Cairo writes each glyph once and places it with <use> per character: a title longer by
    // 10 letters places 10 more.
    const size_t uses = countOf(names, "use");
    EXPECT_GT(uses, 150u);
    const std::vector<std::string> longer = elements(chart::toSvg(sample("Many lightsabcdefghij")));
    EXPECT_EQ(countOf(longer, "use"), uses + 10);
}
