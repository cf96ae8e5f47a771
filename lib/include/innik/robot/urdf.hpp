// Serial chains from URDF files (parsed with urdfdom, which stays behind the
// .cpp).
//
// Supported: revolute, continuous (unbounded revolute) and prismatic joints,
// and fixed joints, which fold into the neighbouring link transforms. The
// chain runs from a base link to a tip link; limits come from <limit>.
// Refused: mimic, floating and planar joints on the chain, a tree that
// branches when no tip is chosen, and a chain with no movable joint.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

#include "innik/core/input_file.hpp"
#include "innik/robot/spatial_chain.hpp"

namespace innik {

// The deepest element nesting a URDF may have: real ones nest 4 to 8 levels
// (robot/link/visual/geometry/mesh, gazebo plugins); the check runs before
// the XML parser, which recurses once per level (40 000 levels overflowed
// its stack). Files are at most kMaxUrdfBytes (input_file.hpp).
inline constexpr std::size_t kMaxUrdfDepth = 100;

// The largest |value| of a joint <origin>'s xyz (metres) and of a <limit>'s
// lower/upper (radians or metres): beyond it, products of the chain's
// transforms and poses built from them could overflow to inf.
inline constexpr double kMaxUrdfLength = 1e4;

struct UrdfOptions {
  // Link the chain starts at; empty: the URDF's root link.
  std::string base;
  // Link the chain ends at; empty: the end of the only chain below base
  // (refused when the tree branches there).
  std::string tip;
  PoseTask task = PoseTask::kFull;
  PoseWeights weights;
};

// What a chain was parsed from (SpatialChain::urdf()): parse_urdf(xml, ...,
// options) rebuilds the same chain, with the same id(). A model file stores
// it, so that the model loads without its URDF file.
struct UrdfSource {
  std::string xml;      // the file's bytes, exactly (the id hashes them)
  UrdfOptions options;  // base and tip resolved: never empty
};

// Reads and parses the file (checked first: a regular file of at most
// kMaxUrdfBytes, see read_input_file); the chain keeps its UrdfSource. The
// chain's id() is
// "urdf[<hash>,<base>,<tip>]:<task>", hash = FNV-1a 64 of the file's bytes
// (16 hex digits), so a model trained on one URDF refuses another. Every
// problem (missing or unreadable file, malformed XML, unknown link, an
// unsupported joint, zero axis, non-finite number, an origin or limit
// beyond kMaxUrdfLength, lower > upper, nesting deeper than kMaxUrdfDepth)
// throws std::invalid_argument whose message starts with the path, names
// the element and is one line (control characters and bytes that are not
// UTF-8 escaped, see one_line).
std::unique_ptr<SpatialChain> load_urdf(const std::string& path, const UrdfOptions& options = {});

// The same from the text of a URDF; path_for_errors names it in messages.
std::unique_ptr<SpatialChain> parse_urdf(std::string_view xml, const std::string& path_for_errors,
                                         const UrdfOptions& options = {});

// The 16-hex-digit FNV-1a 64 hash used in the ids.
std::string urdf_content_hash(std::string_view bytes);

}  // namespace innik
