#include "innik/solve/lookup.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "solve/checks.hpp"
#include "solve/pose_index.hpp"
#include "solve/refine_unchecked.hpp"

namespace innik {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

// ---------------------------------------------------------------- PoseLookup

struct PoseLookup::Impl {
  Dataset data;
  std::unique_ptr<detail::PoseIndex> index;
};

PoseLookup::PoseLookup(Dataset data) : impl_(std::make_unique<Impl>()) {
  if (data.theta.rows() != data.pose.rows()) {
    throw std::invalid_argument("data: theta has " + std::to_string(data.theta.rows()) +
                                " rows but pose " + std::to_string(data.pose.rows()));
  }
  if (data.theta.cols() < 1) throw std::invalid_argument("data: theta has no columns");
  if (!data.theta.allFinite()) throw std::invalid_argument("data: theta must be finite");
  impl_->data = std::move(data);
  impl_->index = std::make_unique<detail::PoseIndex>(impl_->data.pose, "data");
}

PoseLookup::~PoseLookup() = default;
PoseLookup::PoseLookup(PoseLookup&&) noexcept = default;
PoseLookup& PoseLookup::operator=(PoseLookup&&) noexcept = default;

const Dataset& PoseLookup::data() const { return impl_->data; }

std::vector<std::int64_t> PoseLookup::nearest(const Eigen::VectorXd& pose, int k) const {
  detail::check_pose(pose, pose_dim());
  detail::check_k(k, size(), "the table's size");
  std::vector<std::uint32_t> idx(static_cast<std::size_t>(k));
  std::vector<double> dist_sq(static_cast<std::size_t>(k));
  impl_->index->nearest(pose.data(), k, idx.data(), dist_sq.data());
  return std::vector<std::int64_t>(idx.begin(), idx.end());
}

RowMatrixXd PoseLookup::lookup_seeds(const Eigen::VectorXd& pose, int k) const {
  const std::vector<std::int64_t> idx = nearest(pose, k);
  const RowMatrixXd& theta = impl_->data.theta;
  RowMatrixXd seeds(k, theta.cols());
  for (int i = 0; i < k; ++i) seeds.row(i) = theta.row(idx[i]);
  return seeds;
}

// ---------------------------------------------------------------- LookupSolver

namespace {

// The checks of LookupSolver's arguments that must run before the table is
// built; returns train unchanged.
Dataset checked_train(const std::shared_ptr<const Robot>& robot, const JointPrior& prior,
                      Dataset train) {
  if (!robot) throw std::invalid_argument("robot: is null");
  if (prior.dof() != robot->dof()) {
    throw std::invalid_argument("prior: expected " + std::to_string(robot->dof()) +
                                " joints (the robot's), got " + std::to_string(prior.dof()));
  }
  if (train.theta.cols() != robot->dof() || train.pose.cols() != robot->pose_dim()) {
    std::ostringstream msg;
    msg << "train: expected " << robot->dof() << " joint and " << robot->pose_dim()
        << " pose columns (the robot's), got " << train.theta.cols() << " and "
        << train.pose.cols();
    throw std::invalid_argument(msg.str());
  }
  if (train.size() < 1) throw std::invalid_argument("train: is empty");
  return train;
}

}  // namespace

LookupSolver::LookupSolver(std::shared_ptr<const Robot> robot, JointPrior prior, Dataset train,
                           LookupOptions options)
    : robot_(std::move(robot)),
      prior_(std::move(prior)),
      table_(checked_train(robot_, prior_, std::move(train))),
      options_(std::move(options)) {
  std::string why;
  if (!options_.is_valid(&why)) throw std::invalid_argument(why);
}

Solutions LookupSolver::solve(const Eigen::VectorXd& pose, int k) const {
  detail::check_pose(pose, robot_->pose_dim());
  detail::check_k(k, std::min<std::int64_t>(kMaxSolutions, table_.size()),
                  "at most kMaxSolutions and the training table's size");
  const auto t0 = Clock::now();
  const int n = robot_->dof();
  const RowMatrixXd seeds = table_.lookup_seeds(pose, k);
  const JointPrior* limits = prior_.has_limits() ? &prior_ : nullptr;

  Solutions out;
  out.pose = pose;
  out.solutions.resize(static_cast<std::size_t>(k));
  for (int i = 0; i < k; ++i) {
    const auto ti = Clock::now();
    Solution& s = out.solutions[static_cast<std::size_t>(i)];
    s.seed = seeds.row(i).transpose();
    s.joints.resize(n);
    const RefineSummary r = detail::refine_unchecked(*robot_, limits, pose.data(), s.seed.data(),
                                                     s.joints.data(), options_.refine);
    s.seed_error = r.initial_error;
    s.error = r.final_error;
    s.converged = r.converged;
    s.termination = r.termination;
    s.iterations = r.iterations;
    s.seconds = seconds_since(ti);
  }
  out.seconds = seconds_since(t0);
  return out;
}

}  // namespace innik
