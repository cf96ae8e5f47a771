// A robot shipped in robots/ (panda, iiwa7, ur5), loaded for a pose task.
#pragma once

#include <memory>
#include <string>

#include "innik/robot/urdf.hpp"

namespace innik::testing {

inline std::shared_ptr<const SpatialChain> shipped_robot(const std::string& name,
                                                         PoseTask task = PoseTask::kFull) {
  UrdfOptions o;
  o.task = task;
  return load_urdf(std::string(INNIK_SOURCE_DIR) + "/robots/" + name + ".urdf", o);
}

}  // namespace innik::testing
