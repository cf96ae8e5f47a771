#include "robot/kdl_chain.hpp"

#include <kdl/frames.hpp>
#include <kdl/joint.hpp>
#include <kdl/segment.hpp>

namespace innik {
namespace {

KDL::Frame to_kdl(const Eigen::Isometry3d& T) {
  const Eigen::Matrix3d& R = T.linear();
  const Eigen::Vector3d& p = T.translation();
  return KDL::Frame(KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0),
                                  R(2, 1), R(2, 2)),
                    KDL::Vector(p.x(), p.y(), p.z()));
}

}  // namespace

KDL::Chain to_kdl_chain(const SpatialChain& chain) {
  KDL::Chain out;
  for (const SpatialJoint& j : chain.joints()) {
    out.addSegment(
        KDL::Segment(j.name + "_origin", KDL::Joint(KDL::Joint::None), to_kdl(j.origin)));
    const KDL::Vector axis(j.axis.x(), j.axis.y(), j.axis.z());
    const KDL::Joint::JointType type =
        j.type == SpatialJoint::Type::kRevolute ? KDL::Joint::RotAxis : KDL::Joint::TransAxis;
    out.addSegment(KDL::Segment(j.name, KDL::Joint(j.name, KDL::Vector::Zero(), axis, type)));
  }
  out.addSegment(KDL::Segment("tip", KDL::Joint(KDL::Joint::None), to_kdl(chain.tip_transform())));
  return out;
}

}  // namespace innik
