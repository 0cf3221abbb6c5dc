#include "core/parallel.h"

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <memory>

namespace lucerna {

struct ThreadPool::Impl {
    // oneTBB caps workers at the hardware concurrency unless told otherwise; a pool asked for
    // more threads (determinism tests run 7 on 2 cores) raises the cap while it lives.
    std::unique_ptr<tbb::global_control> allowMore;
    tbb::task_arena arena;
    explicit Impl(int n) : arena(n) {
        if (n > tbb::info::default_concurrency())
            allowMore = std::make_unique<tbb::global_control>(
                tbb::global_control::max_allowed_parallelism, size_t(n));
    }
};

ThreadPool::ThreadPool(int threads) {
    threads_ = threads > 0 ? threads : hardwareThreads();
    impl_ = std::make_unique<Impl>(threads_);
}

ThreadPool::~ThreadPool() = default;

int ThreadPool::hardwareThreads() {
    return std::max(1, tbb::info::default_concurrency());
}

void ThreadPool::parallelFor(int64_t count, int64_t grain,
                             const std::function<void(int64_t, int64_t)>& fn) const {
    if (count <= 0) return;
    grain = std::max<int64_t>(1, grain);
    const int64_t chunks = (count + grain - 1) / grain;
    if (threads_ == 1 || chunks == 1) {
        for (int64_t c = 0; c < chunks; ++c) fn(c * grain, std::min(count, (c + 1) * grain));
        return;
    }
    impl_->arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<int64_t>(0, chunks, 1),
                          [&](const tbb::blocked_range<int64_t>& r) {
                              for (int64_t c = r.begin(); c < r.end(); ++c)
                                  fn(c * grain, std::min(count, (c + 1) * grain));
                          });
    });
}

void ThreadPool::parallelFor2D(int width, int height,
                               const std::function<void(int, int)>& fn) const {
    parallelFor(int64_t(width) * height, 1, [&](int64_t begin, int64_t end) {
        for (int64_t i = begin; i < end; ++i) fn(int(i % width), int(i / width));
    });
}

}  // namespace lucerna
