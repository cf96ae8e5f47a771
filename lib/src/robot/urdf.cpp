#include "innik/robot/urdf.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include "core/xml_depth.hpp"
#include "innik/core/file_error.hpp"
#include "innik/core/input_file.hpp"
#include "innik/core/one_line.hpp"

namespace innik {
namespace {

// urdfdom reports parse errors through console_bridge's global log; while
// one parse runs, its messages are collected for the exception instead of
// being printed.
class CaptureLog : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && !text.empty()) {
      if (!messages.empty()) messages += "; ";
      // One line: the CLI prints the message as its single error line.
      for (char c : text) messages += (c == '\n' || c == '\r') ? ' ' : c;
    }
  }
  std::string messages;
};

urdf::ModelInterfaceSharedPtr parse_capturing(std::string_view xml, std::string* errors) {
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  CaptureLog capture;
  console_bridge::OutputHandler* previous = console_bridge::getOutputHandler();
  console_bridge::useOutputHandler(&capture);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(std::string(xml));
  } catch (const std::exception& e) {
    capture.messages += (capture.messages.empty() ? "" : "; ") + std::string(e.what());
    model.reset();
  }
  console_bridge::useOutputHandler(previous);
  *errors = capture.messages;
  return model;
}

// Names in the file may hold newlines or bytes that are not UTF-8: the
// message stays one printable line.
struct Fail {
  const std::string& path;
  std::invalid_argument operator()(const std::string& what) const {
    return std::invalid_argument(one_line(path + ": " + what));
  }
};

Eigen::Isometry3d to_isometry(const urdf::Pose& pose) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const urdf::Rotation& r = pose.rotation;
  const Eigen::Quaterniond q(r.w, r.x, r.y, r.z);
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return T;
}

// Finite, and the position within kMaxUrdfLength, so that no product of
// the chain's transforms overflows to inf or NaN.
bool bounded_pose(const urdf::Pose& pose) {
  const urdf::Vector3& p = pose.position;
  const urdf::Rotation& r = pose.rotation;
  for (double v : {r.x, r.y, r.z, r.w}) {
    if (!std::isfinite(v)) return false;
  }
  for (double v : {p.x, p.y, p.z}) {
    if (!(std::abs(v) <= kMaxUrdfLength)) return false;
  }
  return true;
}

// The joints from base down to tip, in order.
std::vector<urdf::JointConstSharedPtr> chain_joints(const urdf::ModelInterface& model,
                                                    const std::string& base, std::string* tip,
                                                    const Fail& fail) {
  std::vector<urdf::JointConstSharedPtr> joints;
  if (tip->empty()) {
    urdf::LinkConstSharedPtr link = model.getLink(base);
    while (!link->child_joints.empty()) {
      if (link->child_joints.size() > 1) {
        std::string names;
        for (const auto& j : link->child_joints) names += (names.empty() ? "" : ", ") + j->name;
        throw fail("link '" + link->name + "': the tree branches here (joints " + names +
                   "); choose a tip link");
      }
      joints.push_back(link->child_joints.front());
      link = model.getLink(joints.back()->child_link_name);
    }
    *tip = link->name;
    return joints;
  }
  urdf::LinkConstSharedPtr link = model.getLink(*tip);
  if (!link) throw fail("link '" + *tip + "' (tip): no such link");
  while (link->name != base) {
    if (!link->parent_joint) {
      throw fail("link '" + *tip + "' (tip): not below base link '" + base + "'");
    }
    joints.insert(joints.begin(), link->parent_joint);
    link = model.getLink(link->parent_joint->parent_link_name);
  }
  return joints;
}

SpatialJoint movable_joint(const urdf::Joint& j, const Fail& fail) {
  const std::string where = "joint '" + j.name + "'";
  SpatialJoint out;
  out.name = j.name;
  out.type = j.type == urdf::Joint::PRISMATIC ? SpatialJoint::Type::kPrismatic
                                              : SpatialJoint::Type::kRevolute;
  out.axis = Eigen::Vector3d(j.axis.x, j.axis.y, j.axis.z);
  if (!std::isfinite(out.axis.norm())) throw fail(where + ": <axis> is not finite");
  if (out.axis.norm() < 1e-12) throw fail(where + ": <axis> is zero");
  if (j.type == urdf::Joint::CONTINUOUS) {
    out.lower = -std::numeric_limits<double>::infinity();
    out.upper = std::numeric_limits<double>::infinity();
    return out;
  }
  if (!j.limits) throw fail(where + ": <limit> is missing");
  out.lower = j.limits->lower;
  out.upper = j.limits->upper;
  if (!(std::abs(out.lower) <= kMaxUrdfLength) || !(std::abs(out.upper) <= kMaxUrdfLength)) {
    std::ostringstream msg;
    msg << where << ": <limit> lower/upper must be finite and within +-" << kMaxUrdfLength
        << ", got " << out.lower << " and " << out.upper;
    throw fail(msg.str());
  }
  if (out.lower > out.upper) {
    std::ostringstream msg;
    msg << where << ": <limit> lower " << out.lower << " is above upper " << out.upper;
    throw fail(msg.str());
  }
  return out;
}

}  // namespace

std::string urdf_content_hash(std::string_view bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
  return text;
}

std::unique_ptr<SpatialChain> parse_urdf(std::string_view xml, const std::string& path,
                                         const UrdfOptions& options) {
  const Fail fail{path};
  if (xml.size() > kMaxUrdfBytes) {
    throw fail("is " + std::to_string(xml.size()) + " bytes, more than the " +
               std::to_string(kMaxUrdfBytes) + " a URDF file may have");
  }
  // Before the XML parser sees the text: it recurses once per level.
  if (detail::xml_depth(xml, kMaxUrdfDepth) > kMaxUrdfDepth) {
    throw fail("elements nest more than " + std::to_string(kMaxUrdfDepth) +
               " levels deep; not a URDF");
  }
  std::string errors;
  const urdf::ModelInterfaceSharedPtr model = parse_capturing(xml, &errors);
  if (!model) throw fail("not a valid URDF: " + (errors.empty() ? "parse failed" : errors));
  if (!model->getRoot()) throw fail("the URDF has no root link");
  const std::string base = options.base.empty() ? model->getRoot()->name : options.base;
  if (!model->getLink(base)) throw fail("link '" + base + "' (base): no such link");
  std::string tip = options.tip;
  const auto path_joints = chain_joints(*model, base, &tip, fail);

  std::vector<SpatialJoint> joints;
  Eigen::Isometry3d pending = Eigen::Isometry3d::Identity();  // fixed joints so far
  for (const urdf::JointConstSharedPtr& j : path_joints) {
    const std::string where = "joint '" + j->name + "'";
    if (!bounded_pose(j->parent_to_joint_origin_transform)) {
      std::ostringstream msg;
      msg << where << ": <origin> must be finite with xyz within +-" << kMaxUrdfLength << " m";
      throw fail(msg.str());
    }
    pending = pending * to_isometry(j->parent_to_joint_origin_transform);
    if (j->mimic) throw fail(where + ": mimic joints are not supported");
    switch (j->type) {
      case urdf::Joint::FIXED:
        continue;
      case urdf::Joint::REVOLUTE:
      case urdf::Joint::CONTINUOUS:
      case urdf::Joint::PRISMATIC:
        break;
      case urdf::Joint::FLOATING:
        throw fail(where + ": floating joints are not supported");
      case urdf::Joint::PLANAR:
        throw fail(where + ": planar joints are not supported");
      default:
        throw fail(where + ": unknown joint type");
    }
    SpatialJoint joint = movable_joint(*j, fail);
    joint.origin = pending;
    pending.setIdentity();
    joints.push_back(std::move(joint));
  }
  if (joints.empty()) {
    throw fail("the chain from link '" + base + "' to link '" + tip + "' has no movable joint");
  }
  const std::string source = "urdf[" + urdf_content_hash(xml) + "," + base + "," + tip + "]";
  auto urdf = std::make_shared<UrdfSource>();
  urdf->xml = std::string(xml);
  urdf->options = options;
  urdf->options.base = base;
  urdf->options.tip = tip;
  try {
    return std::make_unique<SpatialChain>(std::move(joints), pending, options.task, options.weights,
                                          source, std::move(urdf));
  } catch (const std::invalid_argument& e) {
    throw fail(e.what());
  }
}

std::unique_ptr<SpatialChain> load_urdf(const std::string& path, const UrdfOptions& options) {
  std::string text;
  try {
    text = read_input_file(path, kMaxUrdfBytes, "a URDF file");
  } catch (const FileError& e) {
    throw std::invalid_argument(one_line(e.what()));
  }
  return parse_urdf(text, path, options);
}

}  // namespace innik
