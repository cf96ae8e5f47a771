// Every input file is checked for what it is before it is read (issue 26):
// a FIFO, a device or a directory is refused at once, never waited on or
// read without end, and a file over its kind's limit is refused unread.
#include "innik/core/input_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>

#include "innik/core/file_error.hpp"

namespace innik {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

// The FileError's message; fails the test when none is thrown.
std::string refusal(const std::string& path, std::uint64_t limit = 1000) {
  try {
    read_input_file(path, limit, "a test file");
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), path);
    return e.what();
  }
  ADD_FAILURE() << path << " was read";
  return "";
}

class InputFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("innik-input-file-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

TEST_F(InputFile, ReadsARegularFileWhole) {
  std::ofstream(path("a.txt"), std::ios::binary) << std::string("ab\0c", 4);
  EXPECT_EQ(read_input_file(path("a.txt"), 4, "a test file"), std::string("ab\0c", 4));
  EXPECT_EQ(read_input_file(path("a.txt"), 1000, "a test file").size(), 4u);
}

TEST_F(InputFile, FileOverTheLimitIsRefusedNamingBoth) {
  std::ofstream(path("big.txt")) << "12345";
  EXPECT_EQ(refusal(path("big.txt"), 4),
            path("big.txt") + ": is 5 bytes, more than the 4 a test file may have");
}

TEST_F(InputFile, FifoIsRefusedWithoutWaitingForAWriter) {
  ASSERT_EQ(::mkfifo(path("fifo").c_str(), 0644), 0);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_EQ(refusal(path("fifo")), path("fifo") + ": is a fifo, not a regular file");
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
}

TEST_F(InputFile, DevicesAndDirectoriesAreRefused) {
  EXPECT_EQ(refusal("/dev/zero"), "/dev/zero: is a character device, not a regular file");
  EXPECT_EQ(refusal("/dev/null"), "/dev/null: is a character device, not a regular file");
  EXPECT_EQ(refusal(dir_.string()), dir_.string() + ": is a directory, not a regular file");
}

TEST_F(InputFile, MissingFileAndEmptyPathAreRefused) {
  EXPECT_THAT(refusal(path("none")), HasSubstr("cannot open: No such file or directory"));
  EXPECT_THROW(read_input_file("", 10, "a test file"), FileError);
}

TEST_F(InputFile, SymlinkReachesTheFileItNames) {
  std::ofstream(path("target")) << "xyz";
  fs::create_symlink(path("target"), path("link"));
  EXPECT_EQ(read_input_file(path("link"), 10, "a test file"), "xyz");
  fs::create_symlink("/dev/zero", path("zero-link"));
  EXPECT_THAT(refusal(path("zero-link")), HasSubstr("is a character device"));
}

TEST(FileKind, NamesEachKind) {
  EXPECT_EQ(file_kind(S_IFREG), "a regular file");
  EXPECT_EQ(file_kind(S_IFDIR), "a directory");
  EXPECT_EQ(file_kind(S_IFIFO), "a fifo");
  EXPECT_EQ(file_kind(S_IFSOCK), "a socket");
  EXPECT_EQ(file_kind(S_IFBLK), "a block device");
}

}  // namespace
}  // namespace innik
