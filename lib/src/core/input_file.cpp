#include "innik/core/input_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "innik/core/file_error.hpp"

namespace innik {
namespace {

// Closes the descriptor on every path out, exceptions included.
struct Descriptor {
  int fd;
  ~Descriptor() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

std::string file_kind(unsigned mode) {
  return S_ISDIR(mode)    ? "a directory"
         : S_ISCHR(mode)  ? "a character device"
         : S_ISBLK(mode)  ? "a block device"
         : S_ISFIFO(mode) ? "a fifo"
         : S_ISSOCK(mode) ? "a socket"
         : S_ISREG(mode)  ? "a regular file"
                          : "not a regular file";
}

std::string read_input_file(const std::string& path, std::uint64_t max_bytes,
                            const std::string& what) {
  if (path.empty()) throw FileError("(empty path)", "no file name given");
  // O_NONBLOCK: opening a FIFO with no writer returns at once instead of
  // waiting for one; fstat of the open descriptor then refuses it, and the
  // file checked is the file read (no race with a rename in between).
  const Descriptor file{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY)};
  if (file.fd < 0) throw FileError(path, std::string("cannot open: ") + std::strerror(errno));
  struct stat st;
  if (::fstat(file.fd, &st) != 0) {
    throw FileError(path, std::string("cannot stat: ") + std::strerror(errno));
  }
  if (!S_ISREG(st.st_mode)) {
    throw FileError(path, "is " + file_kind(st.st_mode) + ", not a regular file");
  }
  const auto size = static_cast<std::uint64_t>(st.st_size);
  if (size > max_bytes) {
    throw FileError(path, "is " + std::to_string(size) + " bytes, more than the " +
                              std::to_string(max_bytes) + " " + what + " may have");
  }
  std::string bytes(static_cast<std::size_t>(size), '\0');
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::read(file.fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw FileError(path, std::string("read failed: ") + std::strerror(errno));
    if (n == 0) throw FileError(path, "read failed: the file shrank while it was read");
    done += static_cast<std::size_t>(n);
  }
  char extra;
  if (::read(file.fd, &extra, 1) > 0) {
    throw FileError(path, "read failed: the file grew while it was read");
  }
  return bytes;
}

}  // namespace innik
