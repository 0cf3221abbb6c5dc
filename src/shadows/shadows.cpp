#include "shadows/shadows.h"

#include "core/timer.h"

namespace lucerna::shadows {

ShadowTechnique techniqueFor(const RenderSettings& settings) {
    const DebugViewInfo& view = debugViewInfo(settings.view);
    if (view.category != DebugViewCategory::Shadow)
        return view.lighting ? settings.shadows : ShadowTechnique::None;
    if (settings.view == DebugView::IzbSamples) return ShadowTechnique::Izb;
    if (settings.view == DebugView::ShadowMap || settings.shadows == ShadowTechnique::None)
        return ShadowTechnique::Map;
    return settings.shadows;
}

std::optional<double> Shadows::build(const ShadowInputs& in) {
    const ShadowOptions& options = in.settings.shadowOptions;
    technique_ = techniqueFor(in.settings);
    provider_ = nullptr;
    // The shadow-error view compares against the ray-traced mask.
    if (in.settings.view == DebugView::ShadowError && technique_ != ShadowTechnique::RayTraced)
        rays_.build(in.scene, options, in.pool);
    if (technique_ == ShadowTechnique::None) return std::nullopt;
    Timer timer;
    switch (technique_) {
        case ShadowTechnique::Map:
            maps_.build(in.scene, options, in.pool, &in.clipFromWorld);
            provider_ = &maps_;
            break;
        case ShadowTechnique::RayTraced:
            rays_.build(in.scene, options, in.pool);
            provider_ = &rays_;
            break;
        case ShadowTechnique::Izb:
            // The IZB caches the scene's triangles by the scene's address: a fresh one per
            // frame, holding only the frame's options.
            izb_ = IrregularZBuffer(options);
            buildScreen(in, izb_);
            break;
        case ShadowTechnique::Volume:
            buildScreen(in, volumes_);
            break;
        case ShadowTechnique::Planar:
            buildScreen(in, planar_);
            break;
        case ShadowTechnique::None:
            break;
    }
    return timer.elapsedMs();
}

// Screen-space shadows: the camera samples of the opaque draws, then a mask per light.
void Shadows::buildScreen(const ShadowInputs& in, ScreenTechnique& technique) {
    sampleTarget_.resize(in.settings.width, in.settings.height);
    // The world positions per draw, lent without a copy and handed back.
    std::vector<raster::ObjectVertices>& vertices = in.vertices.vertices;
    std::vector<std::vector<Vec3f>> world(vertices.size());
    for (size_t i = 0; i < world.size(); ++i) world[i].swap(vertices[i].positions);
    renderCameraSamples(in.pool, in.rasterizer, in.vertices.draws, world, sampleTarget_,
                        cameraSamples_);
    for (size_t i = 0; i < world.size(); ++i) world[i].swap(vertices[i].positions);
    const ScreenInputs frame{in.scene,         in.pool,        in.rasterizer,
                             in.clipFromWorld, cameraSamples_, sampleTarget_};
    screen_.build(frame, technique, in.settings.shadowOptions);
    provider_ = &screen_;
}

int Shadows::viewLight(const Scene& scene, int debugLight) const {
    if (!provider_) return -1;
    for (int i = 0; i < int(scene.lights.size()); ++i)
        if (provider_->casts(i) && (debugLight < 0 || debugLight == i)) return i;
    return -1;
}

const LightView* Shadows::shadowMapView(int source) const {
    if (provider_ != &maps_) return nullptr;
    const ShadowMap* m = maps_.mapOf(source);
    return m && !m->views.empty() ? &m->views[0] : nullptr;
}

const IrregularZBuffer::CellCounts* Shadows::izbCellCounts(int source) const {
    return technique_ == ShadowTechnique::Izb ? izb_.cellCounts(source) : nullptr;
}

void Shadows::addMemory(std::vector<std::pair<std::string, size_t>>& memory) const {
    if (provider_ == &maps_) {
        memory.emplace_back("shadow maps", maps_.memoryBytes());
    } else if (provider_ == &rays_) {
        memory.emplace_back("shadow bvh", rays_.memoryBytes());
    } else if (provider_ == &screen_) {
        memory.emplace_back("camera samples", cameraSamples_.memoryBytes());
        memory.emplace_back("shadow masks", screen_.memoryBytes());
        if (technique_ == ShadowTechnique::Izb) memory.emplace_back("izb grid", izb_.memoryBytes());
    }
}

size_t Shadows::fallbackLanes() const {
    return provider_ == &screen_ ? size_t(screen_.fallbackLanes()) : 0;
}

}  // namespace lucerna::shadows
