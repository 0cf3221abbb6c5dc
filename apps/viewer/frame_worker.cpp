#include "frame_worker.h"

#include <algorithm>
#include <chrono>

#include "core/error.h"
#include "core/timer.h"

namespace lucerna::viewer {

FrameWorker::FrameWorker(const Scene& scene) : scene_(scene) {
    for (Frame& f : frames_) f.wantRgba8 = true;  // the texture's bytes, made in the resolve
    thread_ = std::thread([this] { loop(); });
}

FrameWorker::~FrameWorker() {
    {
        std::lock_guard lock(mutex_);
        quit_ = true;
    }
    cv_.notify_all();
    thread_.join();
}

void FrameWorker::submit(const SavedView& view) {
    {
        std::lock_guard lock(mutex_);
        if (hasJob_) fail("FrameWorker::submit: the previous frame was not waited for");
        pending_ = view;
        hasJob_ = true;
        done_ = false;
    }
    cv_.notify_all();
}

bool FrameWorker::busy() const {
    std::lock_guard lock(mutex_);
    return hasJob_;
}

bool FrameWorker::ready() const {
    std::lock_guard lock(mutex_);
    return hasJob_ && done_;
}

bool FrameWorker::waitReady(double ms) const {
    std::unique_lock lock(mutex_);
    return cv_.wait_for(lock, std::chrono::duration<double, std::milli>(ms),
                        [&] { return hasJob_ && done_; });
}

const Frame& FrameWorker::wait(double& renderMs) {
    std::unique_lock lock(mutex_);
    cv_.wait(lock, [&] { return done_; });
    hasJob_ = false;
    done_ = false;
    if (error_) {
        std::exception_ptr e = error_;
        error_ = nullptr;
        std::rethrow_exception(e);
    }
    renderMs = renderMs_;
    shownView_ = std::move(renderingView_);
    back_ ^= 1;  // the frame just rendered is shown; the next renders into the other one
    return frames_[back_ ^ 1];
}

void FrameWorker::loop() {
    for (;;) {
        {
            std::unique_lock lock(mutex_);
            cv_.wait(lock, [&] { return quit_ || (hasJob_ && !done_); });
            if (quit_) return;
            renderingView_ = std::move(pending_);
        }
        std::exception_ptr error;
        double ms = 0;
        try {
            const SavedView& v = renderingView_;
            if (v.lights) scene_.lights = *v.lights;
            if (v.fog) scene_.fog = *v.fog;
            if (v.ambient) scene_.ambient = *v.ambient;
            RenderSettings settings = v.settings;
            if (v.camera) {
                scene_.cameras.back() = *v.camera;  // the viewer's own slot
                settings.camera = int(scene_.cameras.size()) - 1;
            }
            if (!renderer_ || threads_ != settings.threads) {
                renderer_ = std::make_unique<Renderer>(settings.threads);
                threads_ = settings.threads;
            }
            Frame& frame = frames_[back_];
            const Timer timer;
            if (settings.method == RenderMethod::Raster) {
                accumulatedView_.clear();
                renderer_->render(scene_, settings, frame);
            } else {
                const std::string key = savedViewToJson(v);
                const int64_t target = settings.trace.samples(settings.method);
                const bool same = key == accumulatedView_;
                if (same && accumulated_ >= target) {
                    // Converged: show the finished image (the other buffer holds it).
                    frame = frames_[back_ ^ 1];
                    std::this_thread::sleep_for(std::chrono::milliseconds(15));
                } else {
                    int64_t pass = 1;
                    if (same && msPerSample_ > 0)
                        pass = std::clamp<int64_t>(int64_t(kPassMs / msPerSample_), 1,
                                                   std::max<int64_t>(1, accumulated_));
                    pass = std::min(pass, target - (same ? accumulated_ : 0));
                    frame.accumulate = same;
                    frame.passSamples = int(pass);
                    renderer_->render(scene_, settings, frame);
                    accumulated_ = frame.stats.samplesPerPixel;
                    accumulatedView_ = key;
                    msPerSample_ = passMs(frame.stats, "trace") / double(pass);
                }
            }
            ms = timer.elapsedMs();
        } catch (...) {
            error = std::current_exception();
        }
        {
            std::lock_guard lock(mutex_);
            error_ = error;
            renderMs_ = ms;
            done_ = true;
        }
        cv_.notify_all();
    }
}

}  // namespace lucerna::viewer
