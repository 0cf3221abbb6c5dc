#include "core/memory_budget.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>

namespace lucerna::memory {

namespace {

// The first number in `path` (a cgroup limit file); "max" or no file gives SIZE_MAX.
size_t readLimit(const char* path) {
    std::ifstream in(path);
    std::string text;
    if (!(in >> text)) return std::numeric_limits<size_t>::max();
    uint64_t value = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || end != text.data() + text.size())
        return std::numeric_limits<size_t>::max();
    return size_t(value);
}

// budget() before setBudget: SIZE_MAX stands for "not set yet".
std::atomic<size_t> gBudget{std::numeric_limits<size_t>::max()};
std::atomic<bool> gSet{false};

}  // namespace

size_t defaultBudget() {
    static const size_t value = [] {
        const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
        size_t physical = pages > 0 && page > 0 ? mul(size_t(pages), size_t(page))
                                                : std::numeric_limits<size_t>::max();
        physical = std::min({physical, readLimit("/sys/fs/cgroup/memory.max"),
                             readLimit("/sys/fs/cgroup/memory/memory.limit_in_bytes")});
        return physical == std::numeric_limits<size_t>::max() ? kUnlimited : physical / 2;
    }();
    return value;
}

size_t budget() {
    const size_t b = gBudget.load(std::memory_order_relaxed);
    return b == std::numeric_limits<size_t>::max() ? defaultBudget() : b;
}

void setBudget(size_t bytes) {
    gBudget.store(bytes == std::numeric_limits<size_t>::max() ? bytes - 1 : bytes,
                  std::memory_order_relaxed);
    gSet.store(true, std::memory_order_relaxed);
}

std::string budgetSource() {
    return gSet.load(std::memory_order_relaxed)
               ? "--max-memory"
               : "half the physical memory; --max-memory changes it";
}

size_t parseSize(std::string_view text) {
    const auto bad = [&] {
        fail(
            "expected a size in bytes with an optional unit K, M, G or T (powers of 1024), "
            "e.g. 512M or 4G, or 0 for no limit; got '{}'",
            text);
    };
    double value = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || !std::isfinite(value) || value < 0) bad();
    std::string unit(end, text.data() + text.size());
    for (char& c : unit) c = char(std::toupper(static_cast<unsigned char>(c)));
    if (unit.ends_with("IB"))
        unit.resize(unit.size() - 2);
    else if (unit.ends_with("B"))
        unit.resize(unit.size() - 1);
    static constexpr std::string_view kUnits = "KMGT";
    double scale = 1;
    if (unit.size() == 1 && kUnits.find(unit[0]) != std::string_view::npos)
        scale = std::ldexp(1.0, 10 * int(kUnits.find(unit[0]) + 1));
    else if (!unit.empty())
        bad();
    const double bytes = std::floor(value * scale);
    if (bytes >= 0x1p63) bad();
    return size_t(bytes);
}

std::string formatBytes(size_t bytes) {
    static constexpr const char* kUnits[] = {"KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
    if (bytes < 1024) return fmt::format("{} B", bytes);
    double v = double(bytes) / 1024;
    int unit = 0;
    while (v >= 1024 && unit < 5) v /= 1024, ++unit;
    return fmt::format("{:.1f} {}", v, kUnits[unit]);
}

void check(size_t bytes, std::string_view what, std::string_view purpose) {
    const size_t limit = budget();
    if (limit == kUnlimited || bytes <= limit) return;
    fail("{} needs {} for {}; the budget is {} ({})", what, formatBytes(bytes), purpose,
         formatBytes(limit), budgetSource());
}

}  // namespace lucerna::memory
