// Small helpers shared by the test suites.
#pragma once

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "core/error.h"
#include "core/memory_budget.h"
#include "math/vec.h"
#include "support/golden.h"

namespace lucerna::test {

// The message of the Error that `f` throws; a test failure if it throws none, or something
// other than an Error.
template <class F>
std::string errorOf(F&& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "threw a non-Error exception: " << e.what();
        return {};
    }
    ADD_FAILURE() << "expected an Error, none was thrown";
    return {};
}

// Sets the memory budget (core/memory_budget.h) for one scope and puts the one in force back.
class ScopedBudget {
public:
    explicit ScopedBudget(size_t bytes) : saved_(memory::budget()) { memory::setBudget(bytes); }
    ~ScopedBudget() { memory::setBudget(saved_); }
    ScopedBudget(const ScopedBudget&) = delete;
    ScopedBudget& operator=(const ScopedBudget&) = delete;

private:
    size_t saved_;
};

// Writes `bytes` to `relativePath` under the test output folder and returns the full path.
inline std::string writeTestFile(const std::string& relativePath, const std::string& bytes) {
    const std::string path = testOutputPath(relativePath);
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << bytes;
    return path;
}

// Component-wise EXPECT_NEAR of two vectors.
inline void expectNear(Vec3f actual, Vec3f expected, float tolerance = 1e-5f) {
    EXPECT_NEAR(actual.x, expected.x, tolerance);
    EXPECT_NEAR(actual.y, expected.y, tolerance);
    EXPECT_NEAR(actual.z, expected.z, tolerance);
}

// The element of `items` whose `name` is `name`; a test failure (and a default element) if
// there is none.
template <class Range>
const typename Range::value_type& named(const Range& items, const std::string& name) {
    for (const auto& item : items)
        if (item.name == name) return item;
    ADD_FAILURE() << "nothing named " << name;
    static const typename Range::value_type kNone{};
    return kNone;
}

}  // namespace lucerna::test
