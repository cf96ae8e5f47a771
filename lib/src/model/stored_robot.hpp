// The robot a model file carries (docs/model-format.md): a URDF chain's
// text, exactly, in metadata "urdf" and the options that pick its chain in
// "urdf_options", so that load_model rebuilds the chain without its file. A
// planar arm needs neither: its id() is its whole specification.
//
//   urdf          the URDF file's bytes (UTF-8; at most kMaxStoredUrdfBytes)
//   urdf_options  JSON {"base", "tip", "task": "full" | "position",
//                 "weights": {"position", "rotation"}} (UrdfOptions, base
//                 and tip resolved)
// Both or neither; rebuilt, the chain must have the file's "robot" id.
#pragma once

#include <cstddef>
#include <map>
#include <memory>
#include <string>

#include "innik/robot/kinematics.hpp"
#include "innik/robot/spatial_chain.hpp"

namespace innik::detail {

// Far above any robot's URDF (Panda's is 3 KB); it bounds what a corrupted
// length costs to parse.
inline constexpr std::size_t kMaxStoredUrdfBytes = std::size_t{4} << 20;

// Adds "urdf" and "urdf_options" when robot is a chain parsed from a URDF
// (SpatialChain::urdf()) whose text is UTF-8 (the header is JSON) and
// within kMaxStoredUrdfBytes; otherwise nothing, and the file then needs its
// robot to load, as files written before the text was stored.
void add_stored_robot(const Robot& robot, std::map<std::string, std::string>* metadata);

// The chain that "urdf" and "urdf_options" rebuild, checked to have the id
// `robot_id`; null when the file holds neither. Throws FileError naming
// path and the key when one is missing, too long, malformed, or gives
// another robot.
std::shared_ptr<const SpatialChain> read_stored_robot(
    const std::map<std::string, std::string>& metadata, const std::string& robot_id,
    const std::string& path);

}  // namespace innik::detail
