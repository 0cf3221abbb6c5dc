// The one parallel layer (STYLE §10): techniques call parallelFor / parallelFor2D and never
// spawn threads. A ThreadPool is a oneTBB task_arena of a fixed size, so `--threads N` bounds
// the concurrency of everything run inside it. Work is split into fixed-size chunks whose
// boundaries do not depend on the thread count, so results never depend on it either.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>

namespace lucerna {

class ThreadPool {
public:
    // threads <= 0: one per hardware thread.
    explicit ThreadPool(int threads = 0);
    ~ThreadPool();
    ThreadPool(const ThreadPool&) = delete;
    ThreadPool& operator=(const ThreadPool&) = delete;

    int threadCount() const { return threads_; }

    // Calls fn(begin, end) over [0, count) in chunks of `grain` items (the last may be shorter).
    void parallelFor(int64_t count, int64_t grain,
                     const std::function<void(int64_t begin, int64_t end)>& fn) const;
    // Calls fn(x, y) for every cell of a width × height grid (tiles), each exactly once.
    void parallelFor2D(int width, int height, const std::function<void(int x, int y)>& fn) const;

    static int hardwareThreads();

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    int threads_ = 1;
};

}  // namespace lucerna
