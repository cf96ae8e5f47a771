// The robot as an ex-post network sees it (paper Sec. 3, carried to spatial
// arms): θ padded with zeros to the network's width, and the pose replaced
// by its continuous features (Robot::pose_features). A full 6-D pose of a
// 7-joint arm leaves no room for latents in the arm's own width (7 joints,
// 7 pose numbers), so the network is wider than the arm, as Ardizzone et
// al. pad their INNs: width = features + the solution set's dimension
// (expost_width). Planar arms and position-only tasks need no padding and
// their features are the pose: the view is then the robot itself.
//
// The ex-post training pipeline runs unchanged on this view (its dof is the
// width, its pose the features); IkSolver inverts [features(x*), z] and keeps
// the first dof outputs.
#pragma once

#include <memory>

#include "innik/robot/kinematics.hpp"

namespace innik {

// feature_dim + dof − error_dim (at least dof): the latents then match the
// dimension of a target's solution set (7 − 6 = 1 for Panda's full pose).
int expost_width(const Robot& robot);
// Whether an ex-post network of this width fits the robot: at least its
// joints, and at least one latent beside its pose features.
bool expost_width_fits(const Robot& robot, int width);

class PaddedFeatureView final : public Robot {
 public:
  // Throws std::invalid_argument naming "robot" (null) or "width" (< dof, or
  // leaving no latent dimension beside the features).
  PaddedFeatureView(std::shared_ptr<const Robot> robot, int width);

  int dof() const override { return width_; }
  int pose_dim() const override { return robot_->pose_feature_dim(); }
  std::string id() const override;
  // The features of θ's first robot.dof() entries; the padding's Jacobian
  // columns are zero.
  void evaluate(const double* theta, double* features, double* J) const override;
  double reach() const override { return robot_->reach(); }
  const Robot& robot() const { return *robot_; }

 private:
  std::shared_ptr<const Robot> robot_;
  int width_;
};

}  // namespace innik
