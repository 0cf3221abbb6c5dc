// The inputs the fuzzers found (docs/fuzzing.md), each fed to the entry point of the fuzz target
// that found it (fuzz/entry_points.h): tests/data/fuzz/TARGET/FILE must load or be refused with
// lucerna::Error, never crash, hang or throw anything else (under the ASan build: no memory
// error either). Inputs whose defect is not fixed yet lie in tests/data/fuzz/TARGET/pending/
// and run in a DISABLED_ test (--gtest_also_run_disabled_tests runs it); fixing one means
// moving its file up a folder.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "core/error.h"
#include "entry_points.h"
#include "io/loader_util.h"

namespace {
namespace fs = std::filesystem;

const fs::path kFolder = fs::path(LUCERNA_TEST_DATA) / "fuzz";

struct KeptInput {
    std::string target;  // the entry point's name: the folder under tests/data/fuzz
    fs::path file;
};

// Every file of tests/data/fuzz/TARGET/ (or of its pending/ folder), sorted. Read when the test
// runs, so a file added there needs no rebuild.
std::vector<KeptInput> keptInputs(bool pending) {
    std::vector<KeptInput> inputs;
    std::error_code ec;
    for (const auto& target : fs::directory_iterator(kFolder, ec)) {
        if (!target.is_directory()) continue;
        const fs::path folder = pending ? target.path() / "pending" : target.path();
        for (const auto& f : fs::directory_iterator(folder, ec))
            if (f.is_regular_file())
                inputs.push_back({target.path().filename().string(), f.path()});
    }
    std::sort(inputs.begin(), inputs.end(),
              [](const KeptInput& a, const KeptInput& b) { return a.file < b.file; });
    return inputs;
}

// Feeds each input to its entry point; the file's name goes to stderr first, so that a crash's
// report follows the name of the input that caused it.
void feedEach(const std::vector<KeptInput>& inputs) {
    for (const KeptInput& in : inputs) {
        SCOPED_TRACE(in.file.string());
        std::fprintf(stderr, "fuzz_regression_test: %s\n", in.file.c_str());
        const lucerna::fuzz::EntryPoint entry = lucerna::fuzz::entryPoint(in.target);
        ASSERT_NE(entry, nullptr) << "tests/data/fuzz/" << in.target << " names no fuzz target";
        const std::string bytes = lucerna::loader::readWholeFile(in.file.string());
        try {
            entry(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
        } catch (const lucerna::Error&) {
            // a clean refusal
        }
    }
}

TEST(FuzzRegression, KeptInputsLoadOrAreRefusedWithAnError) {
    feedEach(keptInputs(false));
}

// The inputs of defects not fixed yet; run with --gtest_also_run_disabled_tests.
TEST(FuzzRegression, DISABLED_PendingInputsLoadOrAreRefusedWithAnError) {
    feedEach(keptInputs(true));
}

// Every folder under tests/data/fuzz is named after a fuzz target (else its inputs would not run).
TEST(FuzzRegression, EveryFolderNamesAFuzzTarget) {
    std::error_code ec;
    for (const auto& target : fs::directory_iterator(kFolder, ec)) {
        if (target.is_directory()) {
            EXPECT_NE(lucerna::fuzz::entryPoint(target.path().filename().string()), nullptr)
                << target.path();
        }
    }
}

// The entry points themselves: a valid input of each format loads, a broken one is refused
// with an Error, and an input over the size bound is skipped.
TEST(FuzzEntryPoints, AcceptValidAndRefuseBrokenInputs) {
    using lucerna::fuzz::entryPoint;
    auto feed = [](const char* target, const std::string& s) {
        entryPoint(target)(reinterpret_cast<const uint8_t*>(s.data()), s.size());
    };
    feed("settings", "width = 64\nheight = 32\n");
    feed("settings", "{\"width\": 64, \"shadow_options\": {\"pcf\": 1}}");
    EXPECT_THROW(feed("settings", "width = -1\n"), lucerna::Error);
    EXPECT_THROW(feed("settings", "{\"widht\": 64}"), lucerna::Error);
    feed("toml", "[camera]\neye = [0, 1, 5]\n[[objects]]\nshape = \"sphere\"\n");
    EXPECT_THROW(feed("toml", "[camera\n"), lucerna::Error);
    feed("view", "{\"lucerna_view\": 2, \"scene\": \"builtin:demo\"}");
    EXPECT_THROW(feed("view", "[]"), lucerna::Error);
    feed("obj", std::string("mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n") + '\0' +
                    "newmtl a\nKd 1 0 0\n");
    EXPECT_THROW(feed("obj", "v 0 0 0\nf 1 2 3\n"), lucerna::Error);
    EXPECT_THROW(feed("gltf", "{\"asset\": {\"version\": \"1.0\"}}"), lucerna::Error);
    EXPECT_THROW(feed("glb", "glTF"), lucerna::Error);
    EXPECT_THROW(feed("image", "\x89PNG\r\n\x1a\n"), lucerna::Error);
    feed("image", std::string(lucerna::fuzz::kMaxInput + 1, 'x'));  // over the bound: skipped
}

}  // namespace
