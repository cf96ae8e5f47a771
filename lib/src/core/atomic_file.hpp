// Atomic writes (private to the library).
#pragma once

#include <string>
#include <string_view>

namespace innik::detail {

// Writes `bytes` to `path` atomically: a temporary file in the same
// directory, flushed to disk (fsync), then renamed over `path`. A crash or a
// kill at any moment leaves either the old file or the new one, never a
// half-written one. Throws FileError naming the path on failure.
void write_file_atomically(const std::string& path, std::string_view bytes);

// See innik::check_writable_file (write_file.hpp).
void check_writable_file(const std::string& path);

}  // namespace innik::detail
