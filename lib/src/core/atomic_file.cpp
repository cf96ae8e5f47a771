#include "core/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "innik/core/file_error.hpp"
#include "innik/core/input_file.hpp"
#include "innik/core/write_file.hpp"

namespace innik::detail {
namespace {

std::string errno_text() { return std::strerror(errno); }

// mkstemp's pattern, appended to the target's name.
constexpr char kTempSuffix[] = ".tmp.XXXXXX";

std::string directory_of(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

std::string name_of(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// Flushes the directory entry of a rename; file systems that cannot sync a
// directory (EINVAL) have nothing to flush.
void sync_directory(const std::string& path) {
  const std::string dir = directory_of(path);
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw FileError(path, "cannot open directory " + dir + ": " + errno_text());
  const bool synced = ::fsync(fd) == 0 || errno == EINVAL;
  const std::string why = synced ? "" : errno_text();
  ::close(fd);
  if (!synced) throw FileError(path, "cannot flush directory " + dir + ": " + why);
}

}  // namespace

void check_writable_file(const std::string& path) {
  if (path.empty()) throw FileError("(empty path)", "no file name given");
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    throw FileError(path, "is " + file_kind(st.st_mode) + "; only a regular file is replaced");
  }
  const std::string dir = directory_of(path), name = name_of(path);
  if (name.empty() || name == "." || name == "..") {
    throw FileError(path, "names a directory, expected a file name");
  }
  struct stat dst;
  if (::stat(dir.c_str(), &dst) != 0 || !S_ISDIR(dst.st_mode)) {
    throw FileError(path, "directory " + dir + " does not exist");
  }
  if (::access(dir.c_str(), W_OK | X_OK) != 0) {
    throw FileError(path, "directory " + dir + " is not writable: " + errno_text());
  }
  const long name_max = ::pathconf(dir.c_str(), _PC_NAME_MAX);
  const std::size_t temp_name = name.size() + sizeof(kTempSuffix) - 1;
  if (name_max > 0 && temp_name > static_cast<std::size_t>(name_max)) {
    throw FileError(path, "name too long: " + std::to_string(name.size()) +
                              " characters and the temporary name " + std::to_string(temp_name) +
                              ", the file system allows " + std::to_string(name_max));
  }
  const long path_max = ::pathconf(dir.c_str(), _PC_PATH_MAX);
  const std::size_t temp_path = path.size() + sizeof(kTempSuffix) - 1;
  if (path_max > 0 && temp_path >= static_cast<std::size_t>(path_max)) {
    throw FileError(path, "path too long: the temporary path has " + std::to_string(temp_path) +
                              " characters, the file system allows " +
                              std::to_string(path_max - 1));
  }
}

void write_file_atomically(const std::string& path, std::string_view bytes) {
  check_writable_file(path);
  // A unique temporary name in the target's directory, so rename() is
  // atomic and two writers of one path never share a temporary file.
  std::string tmp = path + kTempSuffix;
  const int fd = ::mkstemp(tmp.data());
  if (fd < 0) throw FileError(path, "cannot create temporary file " + tmp + ": " + errno_text());
  ::fchmod(fd, 0644);  // mkstemp's 0600 would hide models from their group
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string why = errno_text();
      ::close(fd);
      ::unlink(tmp.c_str());
      throw FileError(path, "write failed: " + why);
    }
    done += static_cast<std::size_t>(n);
  }
  const bool synced = ::fsync(fd) == 0;
  const std::string sync_error = synced ? "" : errno_text();
  const bool closed = ::close(fd) == 0;  // always close, even after a failed fsync
  if (!synced || !closed) {
    const std::string why = synced ? errno_text() : sync_error;
    ::unlink(tmp.c_str());
    throw FileError(path, "flush failed: " + why);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = errno_text();
    ::unlink(tmp.c_str());
    throw FileError(path, "cannot replace file: " + why);
  }
  sync_directory(path);
}

}  // namespace innik::detail

namespace innik {

void write_file_atomically(const std::string& path, std::string_view bytes) {
  detail::write_file_atomically(path, bytes);
}

void check_writable_file(const std::string& path) { detail::check_writable_file(path); }

}  // namespace innik
