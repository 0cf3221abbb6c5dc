#include "progress.h"

#include <fmt/format.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace lucerna::cli {

namespace {

double steadySeconds() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

int stderrColumns() {
    winsize size{};
    if (::ioctl(STDERR_FILENO, TIOCGWINSZ, &size) == 0 && size.ws_col > 0) return size.ws_col;
    return 80;
}

std::string formatRate(double perSecond) {
    if (!(perSecond > 0) || !std::isfinite(perSecond)) return "-/s";
    if (perSecond >= 10) return fmt::format("{:.0f}/s", perSecond);
    if (perSecond >= 1) return fmt::format("{:.1f}/s", perSecond);
    return fmt::format("{:.2f}/s", perSecond);
}

}  // namespace

std::string formatDuration(double seconds) {
    if (!(seconds >= 0) || !std::isfinite(seconds) || seconds > 1e8) return "?";
    const long s = long(std::lround(seconds));
    if (s >= 3600) return fmt::format("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60);
    return fmt::format("{}:{:02}", s / 60, s % 60);
}

Progress::Progress(std::string label, int total)
    : Progress(
          std::move(label), total,
          [](std::string_view s) {
              std::fwrite(s.data(), 1, s.size(), stderr);
              std::fflush(stderr);
          },
          ::isatty(STDERR_FILENO) == 1, steadySeconds, stderrColumns()) {}

Progress::Progress(std::string label, int total, Sink sink, bool terminal, Clock clock, int width)
    : label_(std::move(label)),
      total_(std::max(0, total)),
      sink_(std::move(sink)),
      terminal_(terminal),
      clock_(std::move(clock)),
      width_(std::max(8, width)),
      start_(clock_()) {}

Progress::~Progress() {
    finish();
}

void Progress::begin(std::string what) {
    what_ = std::move(what);
    draw();
}

void Progress::done(int n) {
    done_ = std::min(total_, done_ + std::max(0, n));
    draw();
}

void Progress::skip(int n) {
    total_ = std::max(done_, total_ - std::max(0, n));
    draw();
}

void Progress::clear() {
    if (!enabled() || !drawn_) return;
    sink_("\r\033[K");  // back to the line's start, erase to its end
    drawn_ = false;
}

void Progress::finish() {
    clear();
    finished_ = true;
}

std::string Progress::line() const {
    const double elapsed = std::max(0.0, clock_() - start_);
    const double rate = elapsed > 0 ? double(done_) / elapsed : 0;
    const double eta = done_ >= total_ ? 0 : rate > 0 ? double(total_ - done_) / rate : -1;
    std::string s = fmt::format("{}  {}/{}", label_, done_, total_);
    if (!what_.empty()) s += "  " + what_;
    s += fmt::format("  {}  elapsed {}  ETA {}", formatRate(rate), formatDuration(elapsed),
                     formatDuration(eta));
    return s;
}

void Progress::draw() {
    if (!enabled()) return;
    std::string s = line();
    // One column is left free: a line that fills the terminal wraps on some terminals, and "\r"
    // would then return to the wrong line.
    if (int(s.size()) > width_ - 1) s.resize(size_t(width_ - 1));
    sink_("\r" + s + "\033[K");
    drawn_ = true;
}

}  // namespace lucerna::cli
