// The table of debug views (src/scene/debug_view.h): one row per DebugView in the enum's order,
// names that round-trip through the parser, columns consistent with one another, the
// categories RenderSettings::validate() enforces against the pipeline and shading mode, and the
// shadow technique each view builds (shadows::techniqueFor).
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "core/error.h"
#include "scene/debug_view.h"
#include "scene/render_settings.h"
#include "shadows/shadows.h"

namespace lucerna {
namespace {

constexpr PipelineKind kPipelines[] = {PipelineKind::Forward, PipelineKind::Deferred,
                                       PipelineKind::ForwardPlus, PipelineKind::Clustered};

bool accepted(const RenderSettings& s) {
    try {
        s.validate();
        return true;
    } catch (const Error&) {
        return false;
    }
}

TEST(DebugViewTable, EveryViewHasItsRowInEnumOrder) {
    ASSERT_EQ(kDebugViews.size(), size_t(DebugView::Penumbra) + 1);
    for (size_t i = 0; i < kDebugViews.size(); ++i) {
        EXPECT_EQ(size_t(kDebugViews[i].view), i);
        EXPECT_EQ(&debugViewInfo(DebugView(i)), &kDebugViews[i]);
    }
}

TEST(DebugViewTable, NamesAreUniqueAndRoundTrip) {
    std::set<std::string> names;
    for (const DebugViewInfo& info : kDebugViews) {
        ASSERT_NE(info.name, nullptr);
        EXPECT_FALSE(std::string(info.name).empty());
        EXPECT_TRUE(names.insert(info.name).second) << info.name;
        EXPECT_STREQ(toString(info.view), info.name);
        EXPECT_EQ(parseEnum<DebugView>(info.name), info.view);
    }
    try {
        parseEnum<DebugView>("no-such-view");
        FAIL() << "parseEnum accepted an unknown name";
    } catch (const Error& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find("unknown view 'no-such-view'"), std::string::npos) << message;
        for (const DebugViewInfo& info : kDebugViews)
            EXPECT_NE(message.find(info.name), std::string::npos) << info.name;
    }
}

TEST(DebugViewTable, ColumnsAgreeWithTheCategories) {
    for (const DebugViewInfo& v : kDebugViews) {
        SCOPED_TRACE(v.name);
        const bool color = v.category == DebugViewCategory::Color;
        EXPECT_EQ(isColorView(v.view), color);
        EXPECT_EQ(isPipelineView(v.view), v.category == DebugViewCategory::Pipeline);
        EXPECT_EQ(isShadowView(v.view), v.category == DebugViewCategory::Shadow);
        // Only the colour views are tone-mapped and encoded like the shaded image.
        EXPECT_EQ(v.encoding == ViewEncoding::Settings, color);
        // The pipelines render the colour and pipeline-buffer views, nothing else.
        EXPECT_EQ(v.pipeline, color || v.category == DebugViewCategory::Pipeline);
        EXPECT_EQ(v.buffer != ViewBuffer::None, v.category == DebugViewCategory::Pipeline);
        // The pipelines sample textures; lighting needs lights, world vertices and shadows.
        EXPECT_EQ(v.textures, v.pipeline);
        if (v.lighting) {
            EXPECT_TRUE(v.lights);
            EXPECT_TRUE(v.worldVertices);
            EXPECT_TRUE(v.shadows);
        }
        // A shadow view shows one light's shadow at the surfaces the camera sees.
        if (v.category == DebugViewCategory::Shadow) {
            EXPECT_TRUE(v.lights);
            EXPECT_TRUE(v.worldVertices);
            EXPECT_TRUE(v.shadows);
            EXPECT_FALSE(v.lighting);
        }
        EXPECT_EQ(v.shadows, v.lighting || v.category == DebugViewCategory::Shadow);
        EXPECT_EQ(v.background, v.view == DebugView::Shaded);
    }
}

// validate(): the views a pipeline renders need per-pixel shading off the forward pipeline;
// a G-buffer view needs deferred, the light heat map forward-plus or clustered.
TEST(DebugViewTable, ValidateEnforcesWhatTheTableSays) {
    for (const DebugViewInfo& v : kDebugViews) {
        for (PipelineKind pipeline : kPipelines) {
            for (ShadingMode shading :
                 {ShadingMode::Flat, ShadingMode::Gouraud, ShadingMode::Phong}) {
                RenderSettings s;
                s.view = v.view;
                s.pipeline = pipeline;
                s.shading = shading;
                bool expected = true;
                if (v.pipeline && pipeline != PipelineKind::Forward &&
                    shading != ShadingMode::Phong)
                    expected = false;
                if (v.buffer == ViewBuffer::GBuffer && pipeline != PipelineKind::Deferred)
                    expected = false;
                if (v.buffer == ViewBuffer::LightLists && pipeline != PipelineKind::ForwardPlus &&
                    pipeline != PipelineKind::Clustered)
                    expected = false;
                EXPECT_EQ(accepted(s), expected)
                    << v.name << " with " << toString(pipeline) << ", " << toString(shading);
            }
        }
    }
}

TEST(DebugViewTable, EachViewBuildsItsShadowTechnique) {
    const auto technique = [](DebugView view, ShadowTechnique selected) {
        RenderSettings s;
        s.view = view;
        s.shadows = selected;
        return shadows::techniqueFor(s);
    };
    using T = ShadowTechnique;
    for (T selected : {T::None, T::Map, T::RayTraced, T::Izb, T::Volume, T::Planar}) {
        SCOPED_TRACE(toString(selected));
        EXPECT_EQ(technique(DebugView::Shaded, selected), selected);
        EXPECT_EQ(technique(DebugView::Diffuse, selected), selected);
        EXPECT_EQ(technique(DebugView::Albedo, selected), T::None);
        EXPECT_EQ(technique(DebugView::Depth, selected), T::None);
        EXPECT_EQ(technique(DebugView::Normal, selected), T::None);
        EXPECT_EQ(technique(DebugView::ShadowMap, selected), T::Map);
        EXPECT_EQ(technique(DebugView::IzbSamples, selected), T::Izb);
        const T shadowView = selected == T::None ? T::Map : selected;
        EXPECT_EQ(technique(DebugView::ShadowMask, selected), shadowView);
        EXPECT_EQ(technique(DebugView::ShadowError, selected), shadowView);
        EXPECT_EQ(technique(DebugView::Penumbra, selected), shadowView);
    }
}

}  // namespace
}  // namespace lucerna
