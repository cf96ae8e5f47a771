// Atomic whole-file writes for programs built on innik (the CLI's plots and
// reports): the same temporary-file-then-rename the library uses for models,
// checkpoints and datasets.
#pragma once

#include <string>
#include <string_view>

namespace innik {

// Writes `bytes` to `path` atomically: a unique temporary file (mkstemp) in
// the same directory, flushed to disk, renamed over `path`, and the
// directory flushed, so readers see either the old file or the whole new
// one, even after a power cut. Refuses to replace anything but a regular
// file (see check_writable_file). Throws FileError naming the path when
// it cannot be written (missing directory, no permission, disk full).
void write_file_atomically(const std::string& path, std::string_view bytes);

// Throws FileError naming `path` unless write_file_atomically(path, ...)
// can succeed as far as is known before the bytes exist: `path` is not an
// existing directory, device, fifo or socket (only a regular file is
// replaced), its directory exists and is writable, and its name and the
// temporary name beside it fit the file system (NAME_MAX, PATH_MAX). Called
// before long work, so that no finished result is lost to its name.
void check_writable_file(const std::string& path);

}  // namespace innik
