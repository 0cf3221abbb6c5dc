// The libFuzzer target of one entry point (entry_points.h), chosen at compile time by
// LUCERNA_FUZZ_ENTRY (fuzz/CMakeLists.txt builds one executable per name). A clean refusal
// (lucerna::Error) is a pass; anything else escapes to libFuzzer and is reported as a crash.
// With LUCERNA_FUZZ_VERBOSE set in the environment, each refusal's message goes to stderr (to
// see why a seed is refused).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "core/error.h"
#include "core/memory_budget.h"
#include "entry_points.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const lucerna::fuzz::EntryPoint entry = [] {
        // Inputs the budget allows must fit libFuzzer's -rss_limit_mb (tools/fuzz: 2048 MB)
        // with ASan's shadow and quarantine on top, so an out-of-memory finding is an estimate
        // that fell short, not an input the default budget (half the machine) would allow.
        lucerna::memory::setBudget(lucerna::fuzz::kBudgetBytes);
        const auto e = lucerna::fuzz::entryPoint(LUCERNA_FUZZ_ENTRY);
        if (!e) {
            std::fprintf(stderr, "fuzz: no entry point named %s\n", LUCERNA_FUZZ_ENTRY);
            std::abort();
        }
        return e;
    }();
    static const bool verbose = std::getenv("LUCERNA_FUZZ_VERBOSE") != nullptr;
    try {
        entry(data, size);
        if (verbose) std::fprintf(stderr, "fuzz: accepted\n");
    } catch (const lucerna::Error& e) {
        if (verbose) std::fprintf(stderr, "fuzz: refused: %s\n", e.what());
    }
    return 0;
}
