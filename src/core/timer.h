// Wall-clock timing of passes, in milliseconds.
#pragma once

#include <chrono>

namespace lucerna {

class Timer {
public:
    Timer() : start_(Clock::now()) {}
    double elapsedMs() const {
        return std::chrono::duration<double, std::milli>(Clock::now() - start_).count();
    }
    void reset() { start_ = Clock::now(); }

private:
    using Clock = std::chrono::steady_clock;
    Clock::time_point start_;
};

}  // namespace lucerna
