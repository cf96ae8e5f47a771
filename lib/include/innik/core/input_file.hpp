// What innik reads: every input file (URDF, model, checkpoint, dataset
// cache) is checked for what it is before a byte of it is read, in this one
// place, so a FIFO, a device, a directory or an endless stream is refused the
// same way by every loader and every command, without blocking.
#pragma once

#include <cstdint>
#include <string>

namespace innik {

// The largest file each loader reads (docs/reliability.md). Real URDFs are
// kilobytes (meshes are separate files); models are megabytes; a dataset
// cache of the largest dataset a 128 GiB machine can train on is tens of GiB.
inline constexpr std::uint64_t kMaxUrdfBytes = std::uint64_t{64} << 20;     // 64 MiB
inline constexpr std::uint64_t kMaxModelBytes = std::uint64_t{4} << 30;     // 4 GiB
inline constexpr std::uint64_t kMaxDatasetBytes = std::uint64_t{64} << 30;  // 64 GiB

// "a directory", "a fifo", "a character device", ... for a stat() mode.
std::string file_kind(unsigned mode);

// Reads `path` whole. Throws FileError naming the path, before reading,
// unless it is a regular file (opened without blocking, so a FIFO is refused,
// not waited on) of at most `max_bytes`: "is a fifo, not a regular file",
// "is 70000000 bytes, more than the 67108864 a URDF file may have". A file that
// grows while it is read is refused too.
std::string read_input_file(const std::string& path, std::uint64_t max_bytes,
                            const std::string& what);

}  // namespace innik
