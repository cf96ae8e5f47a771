#include "core/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "innik/core/file_error.hpp"
#include "innik/core/write_file.hpp"

namespace innik::detail {
namespace {

std::string errno_text() { return std::strerror(errno); }

}  // namespace

void write_file_atomically(const std::string& path, std::string_view bytes) {
  if (path.empty()) throw FileError("(empty path)", "no file name given");
  // A unique temporary name in the target's directory, so rename() is atomic.
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw FileError(path, "cannot create temporary file " + tmp + ": " + errno_text());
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
}

std::string read_whole_file(const std::string& path) {
  if (path.empty()) throw FileError("(empty path)", "no file name given");
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) {
    throw FileError(path, "cannot open: " + errno_text());
  }
  if (S_ISDIR(st.st_mode)) throw FileError(path, "is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path, "cannot open for reading: " + errno_text());
  std::string bytes;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) throw FileError(path, "cannot determine the file's size");
  bytes.resize(static_cast<std::size_t>(size));
  in.seekg(0, std::ios::beg);
  in.read(bytes.data(), size);
  if (in.gcount() != size) throw FileError(path, "read failed");
  return bytes;
}

}  // namespace innik::detail

namespace innik {

void write_file_atomically(const std::string& path, std::string_view bytes) {
  detail::write_file_atomically(path, bytes);
}

}  // namespace innik
