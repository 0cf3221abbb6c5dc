// Atomic writes under signals (src/io/image_io.cpp, writeFileAtomic): a SIGINT, SIGTERM or
// SIGHUP that arrives between writing the temporary file and renaming it removes the temporary
// file and still ends the process with that signal. Each case runs in a child process that
// raises the signal itself at that moment (the test hook), so the timing is exact.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "io/image_io.h"
#include "support/golden.h"

namespace lucerna {
namespace {

namespace fs = std::filesystem;

int gSignal = 0;

// Writes `target` in a child that raises `signal` just before the rename, with the signal's
// disposition `disposition` (SIG_DFL or SIG_IGN). Returns the child's wait status.
int writeInChild(const std::string& target, int signal, void (*disposition)(int)) {
    const pid_t child = ::fork();
    if (child == 0) {
        ::signal(signal, disposition);
        gSignal = signal;
        setBeforeRenameHookForTests([] { ::raise(gSignal); });
        try {
            writeFileAtomic(target, std::string(1 << 16, 'x'));
        } catch (...) {
            ::_exit(3);
        }
        ::_exit(0);
    }
    int status = 0;
    ::waitpid(child, &status, 0);
    return status;
}

std::vector<std::string> filesIn(const fs::path& folder) {
    std::vector<std::string> names;
    for (const fs::directory_entry& e : fs::directory_iterator(folder))
        names.push_back(e.path().filename().string());
    return names;
}

TEST(AtomicWrite, ASignalBeforeTheRenameRemovesTheTemporaryFile) {
    for (int signal : {SIGINT, SIGTERM, SIGHUP}) {
        SCOPED_TRACE(strsignal(signal));
        const fs::path folder =
            fs::path(test::testOutputPath("atomic_write/" + std::to_string(signal) + "/x"))
                .parent_path();
        fs::remove_all(folder);
        fs::create_directories(folder);
        const int status = writeInChild((folder / "out.png").string(), signal, SIG_DFL);
        ASSERT_TRUE(WIFSIGNALED(status)) << "the child was not ended by the signal";
        EXPECT_EQ(WTERMSIG(status), signal);
        const std::vector<std::string> left = filesIn(folder);
        EXPECT_TRUE(left.empty()) << "left behind: " << left.front();
    }
}

TEST(AtomicWrite, AnIgnoredSignalLetsTheWriteComplete) {
    const fs::path folder = fs::path(test::testOutputPath("atomic_write/ignored/x")).parent_path();
    fs::remove_all(folder);
    fs::create_directories(folder);
    const int status = writeInChild((folder / "out.png").string(), SIGTERM, SIG_IGN);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0);
    EXPECT_EQ(filesIn(folder), std::vector<std::string>{"out.png"});
    EXPECT_EQ(fs::file_size(folder / "out.png"), size_t(1) << 16);
}

TEST(AtomicWrite, OutputFoldersAreCheckedBeforeAnyWork) {
    const fs::path folder = fs::path(test::testOutputPath("atomic_write/check/x")).parent_path();
    fs::create_directories(folder);
    EXPECT_NO_THROW(checkOutputFolder((folder / "a.png").string()));
    auto message = [](const std::string& path) {
        try {
            checkOutputFolder(path);
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(message((folder / "missing" / "a.png").string()).find("does not exist"),
              std::string::npos);
    EXPECT_NE(message(folder.string()).find("is a folder"), std::string::npos);
    EXPECT_NE(message("").find("empty path"), std::string::npos);
    EXPECT_TRUE(isWritableImagePath("a.PNG"));
    EXPECT_TRUE(isWritableImagePath("dir.x/a.exr"));
    EXPECT_FALSE(isWritableImagePath("a.jpg"));
    EXPECT_FALSE(isWritableImagePath("a"));
}

}  // namespace
}  // namespace lucerna
