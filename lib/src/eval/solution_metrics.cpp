#include "innik/eval/solution_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "innik/core/random_streams.hpp"
#include "solve/pose_index.hpp"

namespace innik {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2 * kPi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The joints of the solutions with finite entries, wrapped, one per row.
RowMatrixXd wrapped_joints(const Solutions& solutions, Eigen::Index dof) {
  RowMatrixXd out(solutions.size(), dof);
  Eigen::Index rows = 0;
  for (const Solution& s : solutions.solutions) {
    if (s.joints.size() != dof) {
      std::ostringstream msg;
      msg << "solutions: expected " << dof << " joints per solution, got " << s.joints.size();
      throw std::invalid_argument(msg.str());
    }
    if (!s.joints.allFinite()) continue;
    for (Eigen::Index j = 0; j < dof; ++j) out(rows, j) = wrap_angle(s.joints[j]);
    ++rows;
  }
  out.conservativeResize(rows, dof);
  return out;
}

RowMatrixXd wrap_rows(const RowMatrixXd& m) {
  return m.unaryExpr([](double a) { return wrap_angle(a); });
}

void check_widths(const std::vector<double>& widths_sq) {
  if (widths_sq.empty()) {
    throw std::invalid_argument("widths_sq: expected at least one squared width, got none");
  }
  for (std::size_t h = 0; h < widths_sq.size(); ++h) {
    if (!(widths_sq[h] > 0) || !std::isfinite(widths_sq[h])) {
      std::ostringstream msg;
      msg << "widths_sq: expected positive finite values, got widths_sq[" << h
          << "] = " << widths_sq[h];
      throw std::invalid_argument(msg.str());
    }
  }
}

// k(a, b) = Σ_h h² / (h² + ‖a − b‖²), a and b `dim` values each.
double imq_kernel(const double* a, const double* b, Eigen::Index dim,
                  const std::vector<double>& widths_sq) {
  double r2 = 0;
  for (Eigen::Index j = 0; j < dim; ++j) {
    const double d = a[j] - b[j];
    r2 += d * d;
  }
  double k = 0;
  for (const double h2 : widths_sq) k += h2 / (h2 + r2);
  return k;
}

// 1/(n(n−1)) Σ_{i≠j} k(x_i, x_j), n >= 2.
double within_term(const RowMatrixXd& x, const std::vector<double>& widths_sq) {
  const Eigen::Index n = x.rows(), d = x.cols();
  double sum = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = i + 1; j < n; ++j) {
      sum += imq_kernel(x.row(i).data(), x.row(j).data(), d, widths_sq);
    }
  }
  return 2 * sum / (static_cast<double>(n) * static_cast<double>(n - 1));
}

TimeStats time_stats(std::vector<double> seconds) {
  seconds.erase(std::remove_if(seconds.begin(), seconds.end(),
                               [](double s) { return !(s >= 0) || !std::isfinite(s); }),
                seconds.end());
  TimeStats t;
  t.count = static_cast<std::int64_t>(seconds.size());
  if (seconds.empty()) return t;
  for (double& s : seconds) s *= 1e6;
  t.median_us = quantile(seconds, 0.5);
  t.p99_us = quantile(std::move(seconds), 0.99);
  return t;
}

}  // namespace

// ---------------------------------------------------------------- angles

double wrap_angle(double a) {
  if (!std::isfinite(a)) return kNaN;
  double r = std::remainder(a, kTwoPi);  // in [−π, π]
  if (r <= -kPi) r += kTwoPi;            // −π → π
  return r;
}

Eigen::VectorXd wrap_angles(const Eigen::VectorXd& theta) {
  return theta.unaryExpr([](double a) { return wrap_angle(a); });
}

double wrapped_distance(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  if (a.size() != b.size()) {
    throw std::invalid_argument("b: expected " + std::to_string(a.size()) + " values like a, got " +
                                std::to_string(b.size()));
  }
  double sum = 0;
  for (Eigen::Index j = 0; j < a.size(); ++j) {
    const double d = wrap_angle(a[j] - b[j]);
    sum += d * d;
  }
  return std::sqrt(sum);
}

// ---------------------------------------------------------------- success

SuccessRate success_rate(const std::vector<Solutions>& results, double threshold) {
  if (!(threshold > 0) || !std::isfinite(threshold)) {
    std::ostringstream msg;
    msg << "threshold: must be finite and > 0, got " << threshold;
    throw std::invalid_argument(msg.str());
  }
  SuccessRate r;
  r.threshold = threshold;
  std::int64_t ok_solutions = 0, ok_poses = 0;
  for (const Solutions& pose : results) {
    bool any = false;
    for (const Solution& s : pose.solutions) {
      const bool ok = std::isfinite(s.error) && s.error >= 0 && s.error <= threshold;
      ok_solutions += ok ? 1 : 0;
      any = any || ok;
    }
    ok_poses += any ? 1 : 0;
    r.solutions += pose.size();
    ++r.poses;
  }
  if (r.solutions > 0) r.solution_rate = static_cast<double>(ok_solutions) / r.solutions;
  if (r.poses > 0) r.pose_rate = static_cast<double>(ok_poses) / r.poses;
  return r;
}

double solution_rmse(const std::vector<Solutions>& results) {
  double sum = 0;
  std::int64_t count = 0;
  for (const Solutions& pose : results) {
    for (const Solution& s : pose.solutions) {
      sum += s.error * s.error;
      ++count;
    }
  }
  return count > 0 ? std::sqrt(sum / static_cast<double>(count)) : kNaN;
}

// ---------------------------------------------------------------- times

SolveTimes solve_times(const std::vector<Solutions>& results) {
  std::vector<double> per_pose, per_solution;
  per_pose.reserve(results.size());
  for (const Solutions& pose : results) {
    per_pose.push_back(pose.seconds);
    for (const Solution& s : pose.solutions) per_solution.push_back(s.seconds);
  }
  return {time_stats(std::move(per_pose)), time_stats(std::move(per_solution))};
}

// ---------------------------------------------------------------- diversity

Diversity diversity(const Solutions& solutions) {
  Diversity d;
  if (solutions.solutions.empty()) return d;
  const Eigen::Index dof = solutions.solutions.front().joints.size();
  const RowMatrixXd x = wrapped_joints(solutions, dof);
  const Eigen::Index k = x.rows();
  if (k < 2) return d;
  Eigen::VectorXd nearest = Eigen::VectorXd::Constant(k, std::numeric_limits<double>::infinity());
  double sum = 0;
  for (Eigen::Index i = 0; i < k; ++i) {
    for (Eigen::Index j = i + 1; j < k; ++j) {
      double s2 = 0;
      for (Eigen::Index c = 0; c < dof; ++c) {
        const double diff = wrap_angle(x(i, c) - x(j, c));
        s2 += diff * diff;
      }
      const double dist = std::sqrt(s2);
      sum += dist;
      nearest[i] = std::min(nearest[i], dist);
      nearest[j] = std::min(nearest[j], dist);
    }
  }
  d.mean_pairwise = 2 * sum / (static_cast<double>(k) * static_cast<double>(k - 1));
  d.mean_nearest = nearest.mean();
  d.poses = 1;
  return d;
}

Diversity mean_diversity(const std::vector<Solutions>& results) {
  Diversity out;
  double pairwise = 0, nearest = 0;
  for (const Solutions& pose : results) {
    const Diversity d = diversity(pose);
    if (d.poses == 0) continue;
    pairwise += d.mean_pairwise;
    nearest += d.mean_nearest;
    ++out.poses;
  }
  if (out.poses > 0) {
    out.mean_pairwise = pairwise / static_cast<double>(out.poses);
    out.mean_nearest = nearest / static_cast<double>(out.poses);
  }
  return out;
}

// ---------------------------------------------------------------- posterior

bool ReferencePosteriorOptions::is_valid(std::string* why) const {
  std::ostringstream msg;
  if (samples < 1 ||
      samples > static_cast<std::int64_t>(std::numeric_limits<std::uint32_t>::max())) {
    msg << "samples: must be in [1, 2^32 − 1], got " << samples;
  } else if (!(radius > 0) || !std::isfinite(radius)) {
    msg << "radius: must be finite and > 0, got " << radius;
  } else if (max_per_target != 0 && max_per_target < kMinReferenceSamples) {
    msg << "max_per_target: must be 0 (no cap) or >= " << kMinReferenceSamples << ", got "
        << max_per_target;
  } else {
    return true;
  }
  if (why) *why = msg.str();
  return false;
}

PosteriorTarget::PosteriorTarget(const RowMatrixXd& reference, const std::vector<double>& widths_sq,
                                 std::int64_t in_radius)
    : widths_sq_(widths_sq), in_radius_(in_radius) {
  if (reference.cols() < 1) {
    throw std::invalid_argument("reference: expected at least 1 joint column, got 0");
  }
  if (!reference.allFinite()) {
    throw std::invalid_argument("reference: joint vectors must be finite");
  }
  check_widths(widths_sq_);
  reference_ = wrap_rows(reference);
  if (defined()) yy_term_ = within_term(reference_, widths_sq_);
}

double PosteriorTarget::mmd(const Solutions& solutions) const {
  const RowMatrixXd x = wrapped_joints(solutions, reference_.cols());
  if (!defined() || x.rows() < 2) return kNaN;
  const Eigen::Index n = x.rows(), m = reference_.rows(), d = x.cols();
  double xy = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < m; ++j) {
      xy += imq_kernel(x.row(i).data(), reference_.row(j).data(), d, widths_sq_);
    }
  }
  xy /= static_cast<double>(n) * static_cast<double>(m);
  return within_term(x, widths_sq_) + yy_term_ - 2 * xy;
}

double posterior_mmd(const Solutions& solutions, const RowMatrixXd& reference,
                     const std::vector<double>& widths_sq) {
  if (reference.cols() < 1) {
    throw std::invalid_argument("reference: expected at least 1 joint column, got 0");
  }
  if (!reference.allFinite()) {
    throw std::invalid_argument("reference: joint vectors must be finite");
  }
  check_widths(widths_sq);
  const RowMatrixXd x = wrapped_joints(solutions, reference.cols());
  if (reference.rows() < kMinReferenceSamples || x.rows() < 2) return kNaN;
  return mmd2(x, wrap_rows(reference), widths_sq, MmdEstimator::kUnbiased);
}

struct ReferencePosterior::Impl {
  std::shared_ptr<const Robot> robot;
  JointPrior prior;
  ReferencePosteriorOptions options;
  RowMatrixXd theta;  // N×dof, the prior draws
  RowMatrixXd pose;   // N×pose_dim, their poses
  std::unique_ptr<detail::PoseIndex> index;

  Impl(std::shared_ptr<const Robot> r, JointPrior p, ReferencePosteriorOptions o)
      : robot(std::move(r)), prior(std::move(p)), options(o) {}
};

ReferencePosterior::ReferencePosterior(std::shared_ptr<const Robot> robot, JointPrior prior,
                                       ReferencePosteriorOptions options) {
  if (!robot) throw std::invalid_argument("robot: is null");
  if (prior.dof() != robot->dof()) {
    throw std::invalid_argument("prior: expected " + std::to_string(robot->dof()) +
                                " joints (the robot's), got " + std::to_string(prior.dof()));
  }
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument(why);
  impl_ = std::make_unique<Impl>(std::move(robot), std::move(prior), options);
  Impl& s = *impl_;
  const Eigen::Index n = s.robot->dof(), m = s.robot->pose_dim();
  s.theta.resize(options.samples, n);
  s.pose.resize(options.samples, m);
  Rng rng(stream_seed(options.seed, StreamDomain::kReferencePosterior));
  for (Eigen::Index i = 0; i < options.samples; ++i) {
    s.prior.sample(rng, s.theta.row(i).data());
    s.robot->evaluate(s.theta.row(i).data(), s.pose.row(i).data(), nullptr);
  }
  s.index = std::make_unique<detail::PoseIndex>(s.pose, "reference");
}

ReferencePosterior::~ReferencePosterior() = default;
ReferencePosterior::ReferencePosterior(ReferencePosterior&&) noexcept = default;
ReferencePosterior& ReferencePosterior::operator=(ReferencePosterior&&) noexcept = default;

const Robot& ReferencePosterior::robot() const { return *impl_->robot; }
const ReferencePosteriorOptions& ReferencePosterior::options() const { return impl_->options; }

RowMatrixXd ReferencePosterior::samples_near(const Eigen::VectorXd& pose,
                                             std::int64_t* in_radius) const {
  const Impl& s = *impl_;
  const Eigen::Index m = s.robot->pose_dim();
  if (pose.size() != m) {
    throw std::invalid_argument("pose: expected " + std::to_string(m) + " values, got " +
                                std::to_string(pose.size()));
  }
  if (!pose.allFinite()) {
    throw std::invalid_argument("pose: values must be finite (no NaN or inf)");
  }
  std::vector<std::uint32_t> found;
  s.index->within(pose.data(), s.options.radius, &found);
  if (in_radius) *in_radius = static_cast<std::int64_t>(found.size());
  std::size_t keep = found.size();
  if (s.options.max_per_target > 0) {
    keep = std::min(keep, static_cast<std::size_t>(s.options.max_per_target));
  }
  RowMatrixXd out(static_cast<Eigen::Index>(keep), s.theta.cols());
  for (std::size_t i = 0; i < keep; ++i) {
    out.row(static_cast<Eigen::Index>(i)) = s.theta.row(found[i]);
  }
  return out;
}

PosteriorTarget ReferencePosterior::target(const Eigen::VectorXd& pose,
                                           const std::vector<double>& widths_sq) const {
  std::int64_t count = 0;
  const RowMatrixXd samples = samples_near(pose, &count);
  return PosteriorTarget(samples, widths_sq, count);
}

// ---------------------------------------------------------------- summary

SolutionReport summarize_solutions(const std::vector<Solutions>& results,
                                   const std::vector<PosteriorTarget>* targets) {
  if (targets && targets->size() != results.size()) {
    throw std::invalid_argument("targets: expected one per result (" +
                                std::to_string(results.size()) + "), got " +
                                std::to_string(targets->size()));
  }
  SolutionReport r;
  r.poses = static_cast<std::int64_t>(results.size());
  for (const Solutions& pose : results) r.solutions += pose.size();
  r.success = success_rate(results, kSuccessThreshold);
  r.success_strict = success_rate(results, kStrictSuccessThreshold);
  r.rmse = solution_rmse(results);
  r.times = solve_times(results);
  r.diversity = mean_diversity(results);
  if (targets) {
    double sum = 0;
    for (std::size_t i = 0; i < results.size(); ++i) {
      const double v = (*targets)[i].mmd(results[i]);
      if (std::isnan(v)) continue;
      sum += v;
      ++r.posterior_poses;
    }
    if (r.posterior_poses > 0) r.posterior_mmd = sum / static_cast<double>(r.posterior_poses);
  }
  return r;
}

}  // namespace innik
