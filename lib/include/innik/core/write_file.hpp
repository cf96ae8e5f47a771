// Atomic whole-file writes for programs built on innik (the CLI's plots and
// reports): the same temporary-file-then-rename the library uses for models,
// checkpoints and datasets.
#pragma once

#include <string>
#include <string_view>

namespace innik {

// Writes `bytes` to `path` atomically: a temporary file in the same
// directory, flushed to disk, then renamed over `path`, so readers see either
// the old file or the whole new one. Throws FileError naming the path when
// it cannot be written (missing directory, no permission, disk full).
void write_file_atomically(const std::string& path, std::string_view bytes);

}  // namespace innik
