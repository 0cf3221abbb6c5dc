// The one exception type of the library. Loaders and validation throw it with a message that
// names the file, the line or field, and what was expected; the CLI prints it and exits 1
// (or 2 for usage errors).
#pragma once

#include <fmt/format.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace lucerna {

class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;

    // Warnings collected before the failure (a loader's skipped elements, ...), oldest first,
    // for the caller to print before the message: they may explain it.
    std::vector<std::string> warnings;
};

// throw Error(fmt::format(...)) in one call.
template <class... Args>
[[noreturn]] void fail(fmt::format_string<Args...> format, Args&&... args) {
    throw Error(fmt::format(format, std::forward<Args>(args)...));
}

}  // namespace lucerna
