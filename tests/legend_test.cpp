// The colour keys of the palette-coded debug views (render/legend.h): with the legend on, its bar
// holds the palette's exact colours in order, its swatches the view's exact colours, and its
// text is there; everywhere outside the legend's box the image is the legend-off image, bit for
// bit; legend off (or an image too small for it) is the view alone.
#include <gtest/gtest.h>

#include <string>

#include "pipelines/light_culling.h"
#include "render/debug_views.h"
#include "render/legend.h"
#include "render/renderer.h"
#include "scene/builtin_scenes.h"

using namespace lucerna;

namespace {

RenderSettings viewSettings(DebugView view, int w, int h) {
    RenderSettings s;
    s.width = w;
    s.height = h;
    s.view = view;
    s.threads = 2;
    if (view == DebugView::LightHeatmap) s.pipeline = PipelineKind::ForwardPlus;
    if (isShadowView(view)) s.shadows = ShadowTechnique::Map, s.shadowOptions.mapSize = 512;
    return s;
}

bool inside(const LegendLayout& g, int x, int y) {
    return x >= g.x && x < g.x + g.width && y >= g.y && y < g.y + g.height;
}

struct Case {
    DebugView view;
    int width, height;
};

class LegendViews : public ::testing::TestWithParam<Case> {};

}  // namespace

TEST_P(LegendViews, BarIsThePaletteAndTheRestIsTheViewAlone) {
    const Case c = GetParam();
    const Scene scene = makeBuiltinScene("demo");
    Renderer r(2);
    RenderSettings s = viewSettings(c.view, c.width, c.height);
    s.legend = false;
    Frame off;
    off.wantRgba8 = true;
    r.render(scene, s, off);
    s.legend = true;
    Frame on;
    on.wantRgba8 = true;
    r.render(scene, s, on);

    const std::optional<Legend> legend = legendFor(c.view, s, on.stats);
    ASSERT_TRUE(legend);
    const LegendLayout g = legendLayout(*legend, c.width, c.height);
    ASSERT_TRUE(g.fits);
    // Readable (text at least 10 px), and small: at most 27 % of a 320 × 180 image (the
    // shadow error's two rows of swatches), 10 % from 640 × 360 up.
    EXPECT_GE(g.fontPx, 10.0);
    EXPECT_LE(double(g.width) * g.height, (c.width <= 320 ? 0.27 : 0.1) * c.width * c.height);

    // Outside the box: the legend-off image, bit for bit; inside it: something drawn.
    size_t outsideDiffer = 0, insideDiffer = 0, bright = 0;
    for (int y = 0; y < c.height; ++y)
        for (int x = 0; x < c.width; ++x) {
            const bool same = on.image.at(x, y) == off.image.at(x, y);
            if (inside(g, x, y)) {
                insideDiffer += !same;
                const Vec4f p = on.image.at(x, y);
                if (y < g.barY)  // the title's row: white text on the dark backing
                    bright += p.x > 0.75f && p.y > 0.75f && p.z > 0.75f;
            } else {
                outsideDiffer += !same;
            }
        }
    EXPECT_EQ(outsideDiffer, 0u);
    EXPECT_GT(insideDiffer, size_t(g.width) * size_t(g.height) / 4);
    EXPECT_GT(bright, size_t(5 * g.fontPx)) << "the title's white text";

    if (legend->colorAt) {
        // Every pixel of the bar is the palette's colour of its column, exactly.
        for (int x = 0; x < g.barWidth; ++x) {
            const Vec3f want = legend->colorAt((x + 0.5) / g.barWidth);
            for (int y = 0; y < g.barHeight; ++y)
                ASSERT_EQ(on.image.at(g.barX + x, g.barY + y).xyz(), want)
                    << "bar column " << x << " row " << y;
        }
    } else {
        // The swatches hold the view's colours, exactly, each at least a few pixels.
        for (const LegendSwatch& w : legend->swatches) {
            size_t n = 0;
            for (int y = g.y; y < g.y + g.height; ++y)
                for (int x = g.x; x < g.x + g.width; ++x) n += on.image.at(x, y).xyz() == w.color;
            EXPECT_GE(n, size_t(g.fontPx * g.fontPx / 2)) << w.label;
        }
    }
    // The viewer's 8-bit rows are the image's, legend included.
    EXPECT_EQ(on.rgba8, encode8(on.image, on.encoding));
    EXPECT_EQ(off.rgba8, encode8(off.image, off.encoding));
}

INSTANTIATE_TEST_SUITE_P(
    Views, LegendViews,
    ::testing::Values(Case{DebugView::Overdraw, 320, 180}, Case{DebugView::Overdraw, 1920, 1080},
                      Case{DebugView::LightHeatmap, 320, 180},
                      Case{DebugView::LightHeatmap, 1280, 720}, Case{DebugView::Penumbra, 640, 360},
                      Case{DebugView::ShadowMask, 640, 360}, Case{DebugView::ShadowError, 320, 180},
                      Case{DebugView::ShadowError, 1920, 1080},
                      Case{DebugView::IzbSamples, 640, 360}),
    [](const auto& param) {
        std::string name = toString(param.param.view);
        std::erase(name, '-');
        return name + "_" + std::to_string(param.param.width);
    });

// The bars read left to right in the palette's order: the colour under each tick is the
// palette's colour of the tick's number.
TEST(Legend, TicksSitOnTheirColours) {
    const RenderSettings s;
    FrameStats stats;
    stats.lightListCell = "tile";
    stats.lightsPerCellMax = 37;
    const Legend heat = *legendFor(DebugView::LightHeatmap, s, stats);
    EXPECT_NE(heat.title.find("max 37"), std::string::npos) << heat.title;
    for (const LegendTick& t : heat.ticks)
        EXPECT_EQ(heat.colorAt(t.at), pipelines::heatmapColor(std::stoi(t.label))) << t.label;
    const Legend over = *legendFor(DebugView::Overdraw, s, stats);
    ASSERT_EQ(over.ticks.size(), 9u);
    for (int n = 0; n < 9; ++n) EXPECT_EQ(over.colorAt(over.ticks[size_t(n)].at), overdrawColor(n));
    EXPECT_EQ(over.ticks.back().label, "8+");
    const Legend izb = *legendFor(DebugView::IzbSamples, s, stats);
    for (const LegendTick& t : izb.ticks)
        EXPECT_EQ(izb.colorAt(t.at), izbHeat(uint32_t(std::stoi(t.label)))) << t.label;
    const Legend pen = *legendFor(DebugView::Penumbra, s, stats);
    EXPECT_EQ(pen.colorAt(0.0), kPenumbraUmbraColor);
    EXPECT_EQ(pen.colorAt(1.0), kPenumbraLitColor);
    EXPECT_EQ(pen.colorAt(0.5), penumbraColor(0.5f));
    // The penumbra's visibility rises along the bar (red → yellow).
    for (double u = 0.2; u < 0.8; u += 0.05) EXPECT_LT(pen.colorAt(u).y, pen.colorAt(u + 0.05).y);
    // Views without a palette have no legend.
    for (DebugView v : {DebugView::Shaded, DebugView::Depth, DebugView::Normal})
        EXPECT_FALSE(legendFor(v, s, stats)) << toString(v);
}

// An image too small for legible text keeps no legend: the view alone.
TEST(Legend, LeftOutOfTinyImages) {
    const Scene scene = makeBuiltinScene("cube");
    Renderer r(2);
    RenderSettings s = viewSettings(DebugView::Overdraw, 128, 72);
    const Frame on = r.render(scene, s);
    s.legend = false;
    const Frame off = r.render(scene, s);
    EXPECT_TRUE(on.image.pixels() == off.image.pixels());
}
