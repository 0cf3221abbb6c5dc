// The bench modes' progress line (apps/cli/progress.h) with a fake clock and a fake terminal.
#include <gtest/gtest.h>

#include <string>

#include "progress.h"

using lucerna::cli::formatDuration;
using lucerna::cli::Progress;

namespace {

struct Fake {
    double now = 100;  // seconds; any origin
    std::string written;
    Progress make(int total, bool terminal, int width = 200) {
        return Progress(
            "pipelines", total, [this](std::string_view s) { written += s; }, terminal,
            [this] { return now; }, width);
    }
};

}  // namespace

TEST(Progress, Durations) {
    EXPECT_EQ(formatDuration(0), "0:00");
    EXPECT_EQ(formatDuration(45.4), "0:45");
    EXPECT_EQ(formatDuration(103), "1:43");
    EXPECT_EQ(formatDuration(3600 + 62), "1:01:02");
    EXPECT_EQ(formatDuration(-1), "?");
    EXPECT_EQ(formatDuration(1.0 / 0.0), "?");
}

TEST(Progress, CountRateElapsedEtaAndStep) {
    Fake f;
    Progress p = f.make(120, true);
    EXPECT_EQ(p.line(), "pipelines  0/120  -/s  elapsed 0:00  ETA ?");
    f.now += 45;
    p.done(36);
    p.begin("forward-plus 4096 lights small");
    // 36 in 45 s: 0.8 per second; 84 left at that rate: 105 s.
    EXPECT_EQ(p.line(),
              "pipelines  36/120  forward-plus 4096 lights small  0.80/s  elapsed 0:45  ETA 1:45");
    f.now += 5;
    p.done(14);  // 50 in 50 s
    EXPECT_EQ(p.line(),
              "pipelines  50/120  forward-plus 4096 lights small  1.0/s  elapsed 0:50  ETA 1:10");
}

TEST(Progress, SkippedStepsShortenTheEta) {
    Fake f;
    Progress p = f.make(10, true);
    f.now += 4;
    p.done(2);  // 0.5 per second, 8 left: 16 s
    EXPECT_NE(p.line().find("ETA 0:16"), std::string::npos) << p.line();
    p.skip(4);  // a line stopped at the budget: 4 left, 8 s
    EXPECT_EQ(p.total(), 6);
    EXPECT_NE(p.line().find("2/6"), std::string::npos) << p.line();
    EXPECT_NE(p.line().find("ETA 0:08"), std::string::npos) << p.line();
    p.skip(100);  // never below what is done
    EXPECT_EQ(p.total(), 2);
    EXPECT_NE(p.line().find("ETA 0:00"), std::string::npos) << p.line();
}

TEST(Progress, DrawnInPlaceAndClearedOnATerminal) {
    Fake f;
    {
        Progress p = f.make(3, true);
        p.begin("a");
        const std::string drawn = std::string("\r").append(p.line()).append("\033[K");
        EXPECT_EQ(f.written, drawn);
        f.written.clear();
        p.clear();
        EXPECT_EQ(f.written, "\r\033[K");
        f.written.clear();
        p.clear();  // nothing drawn: nothing to clear
        EXPECT_EQ(f.written, "");
        p.done();
        EXPECT_EQ(f.written.front(), '\r');
        EXPECT_EQ(f.written.find('\n'), std::string::npos);  // never a new line
        f.written.clear();
    }  // the destructor clears the line
    EXPECT_EQ(f.written, "\r\033[K");
}

TEST(Progress, CutToTheTerminalWidth) {
    Fake f;
    Progress p = f.make(1000, true, 30);
    p.begin("a long description of the step being measured now");
    // "\r", 29 columns, then erase to the end of the line.
    EXPECT_EQ(f.written.size(), 1 + 29 + 3);
    EXPECT_EQ(f.written.substr(1, 29), p.line().substr(0, 29));
}

TEST(Progress, NothingWrittenWhenNotATerminal) {
    Fake f;
    {
        Progress p = f.make(5, false);
        p.begin("x");
        f.now += 1;
        p.done();
        p.skip(1);
        p.clear();
        p.done(3);
        p.finish();
        EXPECT_FALSE(p.enabled());
    }
    EXPECT_EQ(f.written, "");
}

TEST(Progress, NothingAfterFinish) {
    Fake f;
    Progress p = f.make(5, true);
    p.begin("x");
    p.finish();
    f.written.clear();
    p.done();
    p.begin("y");
    EXPECT_EQ(f.written, "");
}
