// Atomic writes refuse what they must not replace and check names up front
// (issue 17, cases 1 and 7).
#include "core/atomic_file.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include "innik/core/file_error.hpp"
#include "innik/core/write_file.hpp"

namespace innik {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class AtomicFile : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = (fs::temp_directory_path() / "innik-atomic-XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  static std::string read(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  // Files other than `keep` in the directory (left-over temporary files).
  std::vector<std::string> others(const std::string& keep) const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_)) {
      if (e.path().filename() != keep) out.push_back(e.path().filename().string());
    }
    return out;
  }
  std::string dir_;
};

void expect_refused(const std::string& p, const std::string& keyword) {
  try {
    check_writable_file(p);
    ADD_FAILURE() << p << " was accepted";
  } catch (const FileError& e) {
    EXPECT_THAT(e.what(), HasSubstr(keyword));
    EXPECT_EQ(e.path(), p);
  }
  EXPECT_THROW(write_file_atomically(p, "x"), FileError);
}

TEST_F(AtomicFile, WritesAndReplacesRegularFiles) {
  write_file_atomically(path("a"), "one");
  write_file_atomically(path("a"), "two");
  EXPECT_EQ(read(path("a")), "two");
  EXPECT_TRUE(others("a").empty());
}

TEST_F(AtomicFile, RefusesFifoDirectoryAndDevice) {
  ASSERT_EQ(::mkfifo(path("fifo").c_str(), 0644), 0);
  expect_refused(path("fifo"), "fifo");
  struct stat st;
  ASSERT_EQ(::stat(path("fifo").c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode)) << "the fifo was replaced";
  fs::create_directory(path("dir"));
  expect_refused(path("dir"), "directory");
  EXPECT_TRUE(fs::is_directory(path("dir")));
  // /dev/null itself: a root run would otherwise replace the device.
  expect_refused("/dev/null", "character device");
  ASSERT_EQ(::stat("/dev/null", &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
}

TEST_F(AtomicFile, RefusesMissingDirectoryAndNamesTooLongForTheTemporaryFile) {
  expect_refused(path("no/such/file"), "does not exist");
  const long name_max = ::pathconf(dir_.c_str(), _PC_NAME_MAX);
  ASSERT_GT(name_max, 20);
  // Fits as a name, but its temporary name (".tmp.XXXXXX" more) does not.
  const std::string longest(static_cast<std::size_t>(name_max) - 3, 'n');
  expect_refused(path(longest), "name too long");
  EXPECT_TRUE(others("").empty());
  const std::string fits(static_cast<std::size_t>(name_max) - 11, 'n');
  EXPECT_NO_THROW(write_file_atomically(path(fits), "ok"));
  EXPECT_EQ(read(path(fits)), "ok");
}

// Two threads of one process writing one path: distinct temporary files
// (mkstemp), and the result is one whole write, never a mix.
TEST_F(AtomicFile, ConcurrentWritersOfOnePathNeverCollide) {
  const std::string a(1 << 20, 'a'), b(1 << 20, 'b');
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 10; ++i) write_file_atomically(path("shared"), t % 2 ? a : b);
    });
  }
  for (auto& t : threads) t.join();
  const std::string got = read(path("shared"));
  EXPECT_TRUE(got == a || got == b);
  EXPECT_TRUE(others("shared").empty());
}

}  // namespace
}  // namespace innik
