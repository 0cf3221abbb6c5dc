#include "scene/debug_view.h"

#include "core/error.h"

namespace lucerna {

const char* toString(DebugView view) {
    const size_t i = size_t(view);
    return i < kDebugViews.size() ? kDebugViews[i].name : "?";
}

DebugView parseDebugView(const std::string& name) {
    std::string valid;
    for (const DebugViewInfo& info : kDebugViews) {
        if (name == info.name) return info.view;
        valid += valid.empty() ? info.name : std::string(", ") + info.name;
    }
    fail("unknown {} '{}', expected one of: {}", "view", name, valid);
}

}  // namespace lucerna
