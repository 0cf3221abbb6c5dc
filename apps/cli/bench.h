// `lucerna bench`: benchmark modes of the CLI.
#pragma once

#include <string>
#include <vector>

struct BenchOptions {
    std::string mode;
    std::string size;
    std::vector<int> threads;
    int frames = 15;
    std::vector<std::string> scenes;
    std::string json;
};

// Returns the process exit code.
int runBench(const BenchOptions& options, int width, int height);
