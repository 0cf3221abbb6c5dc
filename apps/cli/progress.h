// One updating progress line for long CLI work (the bench modes): what is done of the total,
// the rate, the elapsed time, the time left and what is being measured now, e.g.
//
//   pipelines  37/120  forward-plus 4096 lights small  0.82/s  elapsed 0:45  ETA 1:43
//
// redrawn in place with "\r" and cleared by finish(). It is drawn only when the sink is a
// terminal; otherwise nothing at all is written, so logs and pipes see only the program's own
// output. The line is redrawn when a step starts or ends (no thread, no timer), and cut to the
// terminal's width so that "\r" always returns to its start.
//
// The total is known up front; work that will not run after all (a pipeline's line that stops
// at the time budget) is taken off it with skip(), so the ETA stays honest. The ETA is the
// remaining steps at the mean rate so far: steps of very different cost (1 light against
// 16384) make it rough early on.
//
// The clock, the sink and terminal-ness are injectable for tests; the default constructor
// writes to stderr and asks isatty().
#pragma once

#include <cstdio>
#include <functional>
#include <string>
#include <string_view>

namespace lucerna::cli {

class Progress {
public:
    using Clock = std::function<double()>;  // seconds, monotonic
    using Sink = std::function<void(std::string_view)>;

    // To stderr, drawn only when stderr is a terminal; `label` names the work ("pipelines").
    Progress(std::string label, int total);
    // For tests: `terminal` decides whether anything is written, `width` is its width in
    // columns.
    Progress(std::string label, int total, Sink sink, bool terminal, Clock clock, int width = 80);
    ~Progress();  // finish()
    Progress(const Progress&) = delete;
    Progress& operator=(const Progress&) = delete;

    // Step `what` begins (shown until the next begin).
    void begin(std::string what);
    // `n` steps are done.
    void done(int n = 1);
    // `n` steps of the total will not run.
    void skip(int n);
    // Clears the line (before the program prints a line of its own; the next begin or done
    // redraws it).
    void clear();
    // Clears the line for good: nothing is drawn after it.
    void finish();

    bool enabled() const { return terminal_ && !finished_; }
    int doneCount() const { return done_; }
    int total() const { return total_; }
    // The line as it would be drawn now, without "\r" and not cut to the width.
    std::string line() const;

private:
    void draw();

    std::string label_, what_;
    int total_ = 0, done_ = 0;
    Sink sink_;
    bool terminal_ = false, finished_ = false, drawn_ = false;
    Clock clock_;
    int width_ = 80;
    double start_ = 0;
};

// "m:ss", or "h:mm:ss" from an hour on; negative or non-finite times as "?".
std::string formatDuration(double seconds);

}  // namespace lucerna::cli
