// The file readers every loader uses (src/io/loader_util.h): readWholeFile and fileProblem say
// what a path that is no readable regular file is — not found, a directory, a FIFO, a device,
// a symlink loop, unreadable — and never block on a FIFO.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <future>
#include <string>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "core/error.h"
#include "io/loader_util.h"
#include "support/test_util.h"

namespace lucerna {
namespace {

using test::errorOf;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

// A fresh folder under the test output for one test's files.
std::string freshFolder(const std::string& name) {
    const std::string dir = test::testOutputPath("io_file/" + name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

std::string readError(const std::string& path) {
    return errorOf([&] { loader::readWholeFile(path); });
}

TEST(FileReader, RegularFileIsReadWhole) {
    const std::string path = test::writeTestFile("io_file_regular.bin", std::string("a\0b", 3));
    EXPECT_EQ(loader::readWholeFile(path), std::string("a\0b", 3));
    EXPECT_EQ(loader::fileProblem(path), "");
    EXPECT_TRUE(loader::isRegularFile(path));
    EXPECT_THAT(errorOf([&] { loader::readWholeFile(path, 2); }),
                HasSubstr("io_file_regular.bin: file is 3 bytes, more than the 2 bytes accepted"));
}

TEST(FileReader, MissingFileAndFolderSayWhatTheyAre) {
    const std::string dir = freshFolder("kinds");
    EXPECT_THAT(readError(dir + "/nothere.png"), HasSubstr("nothere.png: file not found"));
    EXPECT_EQ(loader::fileProblem(dir + "/nothere.png"), "file not found");
    EXPECT_THAT(readError(dir), HasSubstr("kinds: is a directory, expected a file"));
    EXPECT_EQ(loader::fileProblem(dir), "is a directory, expected a file");
    EXPECT_FALSE(loader::isRegularFile(dir));
}

TEST(FileReader, SymlinkLoopIsNotNotFound) {
    const std::string dir = freshFolder("loop");
    fs::create_symlink(dir + "/b", dir + "/a");
    fs::create_symlink(dir + "/a", dir + "/b");
    EXPECT_THAT(readError(dir + "/a"), HasSubstr("a: symlink loop"));
    EXPECT_THAT(loader::fileProblem(dir + "/a"), HasSubstr("symlink loop"));
    // A dangling link is missing.
    fs::create_symlink(dir + "/gone", dir + "/dangling");
    EXPECT_THAT(readError(dir + "/dangling"), HasSubstr("dangling: file not found"));
}

TEST(FileReader, DeviceIsNotARegularFile) {
    EXPECT_THAT(readError("/dev/zero"),
                HasSubstr("/dev/zero: is not a regular file (character device)"));
    EXPECT_EQ(loader::fileProblem("/dev/zero"), "is not a regular file (character device)");
}

// Opening a FIFO without a writer blocks in a plain open(2); the reader must refuse it at once.
TEST(FileReader, FifoIsRefusedWithoutBlocking) {
    const std::string fifo = freshFolder("fifo") + "/pipe.obj";
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    EXPECT_EQ(loader::fileProblem(fifo), "is not a regular file (FIFO)");
    auto reading = std::async(std::launch::async, [&] { return readError(fifo); });
    if (reading.wait_for(std::chrono::seconds(10)) != std::future_status::ready) {
        // Release every open that blocks (a reader may open the FIFO more than once).
        while (reading.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
            const int writer = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
            if (writer >= 0) ::close(writer);
        }
        FAIL() << "readWholeFile blocked on a FIFO";
    }
    EXPECT_THAT(reading.get(), HasSubstr("pipe.obj: is not a regular file (FIFO)"));
}

TEST(FileReader, UnreadableFileIsPermissionDenied) {
    if (::geteuid() == 0) GTEST_SKIP() << "root reads every file";
    const std::string path = test::writeTestFile("io_file_secret.txt", "x");
    ASSERT_EQ(::chmod(path.c_str(), 0), 0);
    EXPECT_THAT(readError(path), HasSubstr("io_file_secret.txt: permission denied"));
    EXPECT_EQ(loader::fileProblem(path), "permission denied");
    ::chmod(path.c_str(), 0644);
}

}  // namespace
}  // namespace lucerna
