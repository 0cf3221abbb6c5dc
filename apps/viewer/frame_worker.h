// Renders the viewer's frames on a thread of its own, so the window shows frame N − 1 (texture
// upload, panels, present) while frame N renders: one frame of latency buys the display's
// time back on a machine with an idle core between the render's parallel passes.
#pragma once

#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "io/settings_json.h"
#include "render/renderer.h"

namespace lucerna::viewer {

class FrameWorker {
public:
    static constexpr double kPassMs = 150;  // the longest progressive pass aimed at

    // Copies `scene` once (meshes, materials, textures); each frame brings only what the viewer
    // changes: lights, camera, fog, ambient, settings.
    explicit FrameWorker(const Scene& scene);
    ~FrameWorker();
    FrameWorker(const FrameWorker&) = delete;
    FrameWorker& operator=(const FrameWorker&) = delete;

    // Starts rendering `view` (its lights, camera, fog and ambient set; settings validated).
    // The previous frame must have been waited for. The ray-traced methods render
    // progressively: a view like the last one adds samples to its image (1, then passes that
    // double while they stay under kPassMs) up to the settings' samples per pixel, after which
    // the frame is the finished image again; any change starts over with one sample.
    void submit(const SavedView& view);
    bool busy() const;                // a frame was submitted and not waited for yet
    bool ready() const;               // ... and it is finished: wait() returns at once
    bool waitReady(double ms) const;  // ready(), waiting up to `ms` for it
    // Waits for the frame the last submit started and returns it with the view it shows;
    // both stay valid until the next submit. Rethrows the render's Error.
    const Frame& wait(double& renderMs);
    const SavedView& frameView() const { return shownView_; }

private:
    void loop();
    Scene scene_;
    std::unique_ptr<Renderer> renderer_;
    int threads_ = -1;
    Frame frames_[2];
    int back_ = 0;  // the frame being rendered; the other one is shown
    SavedView pending_, shownView_, renderingView_;
    double renderMs_ = 0;
    // Progressive rendering of the ray-traced methods: the view the accumulated image shows,
    // its samples per pixel so far, and the last pass's time per sample.
    std::string accumulatedView_;
    int64_t accumulated_ = 0;
    double msPerSample_ = 0;
    std::exception_ptr error_;
    mutable std::mutex mutex_;
    mutable std::condition_variable cv_;
    bool hasJob_ = false, done_ = false, quit_ = false;
    std::thread thread_;
};

}  // namespace lucerna::viewer
