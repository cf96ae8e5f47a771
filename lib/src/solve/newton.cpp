#include "innik/solve/newton.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "innik/core/random_streams.hpp"
#include "innik/solve/restarts.hpp"
#include "solve/checks.hpp"

namespace innik {
namespace {

using Clock = std::chrono::steady_clock;

// Solves (J Jᵀ + λ² I) y = e for y, J row-major m × n, by Cholesky of the
// m × m matrix (m <= kMaxPoseDim, so on the stack). λ > 0 makes the matrix
// positive definite, so the factorisation cannot break down on finite J.
void solve_damped(const double* J, int m, int n, double lambda2, const double* e, double* y) {
  constexpr int kM = NewtonRaphsonSolver::kMaxPoseDim;
  double L[kM * kM];
  for (int i = 0; i < m; ++i) {
    const double* Ji = J + i * n;
    for (int k = 0; k <= i; ++k) {
      const double* Jk = J + k * n;
      double a = (i == k) ? lambda2 : 0.0;
      for (int j = 0; j < n; ++j) a += Ji[j] * Jk[j];
      // Cholesky–Crout: L(i,k) from row i of A and the rows of L above.
      for (int p = 0; p < k; ++p) a -= L[i * kM + p] * L[k * kM + p];
      L[i * kM + k] = (i == k) ? std::sqrt(a) : a / L[k * kM + k];
    }
  }
  // L z = e, then Lᵀ y = z (y holds z in between).
  for (int i = 0; i < m; ++i) {
    double s = e[i];
    for (int p = 0; p < i; ++p) s -= L[i * kM + p] * y[p];
    y[i] = s / L[i * kM + i];
  }
  for (int i = m - 1; i >= 0; --i) {
    double s = y[i];
    for (int p = i + 1; p < m; ++p) s -= L[p * kM + i] * y[p];
    y[i] = s / L[i * kM + i];
  }
}

}  // namespace

bool NewtonOptions::is_valid(std::string* why) const {
  std::ostringstream msg;
  auto positive = [](double v) { return v > 0 && std::isfinite(v); };
  if (!positive(damping)) {
    msg << "damping: must be finite and > 0, got " << damping;
  } else if (!positive(tolerance)) {
    msg << "tolerance: must be finite and > 0, got " << tolerance;
  } else if (max_iterations < 0) {
    msg << "max_iterations: must be >= 0, got " << max_iterations;
  } else if (!positive(max_step)) {
    msg << "max_step: must be finite and > 0, got " << max_step;
  } else {
    return true;
  }
  if (why) *why = msg.str();
  return false;
}

NewtonRaphsonSolver::NewtonRaphsonSolver(std::shared_ptr<const Robot> robot, JointPrior prior,
                                         NewtonOptions options)
    : robot_(std::move(robot)), prior_(std::move(prior)), options_(options) {
  if (!robot_) throw std::invalid_argument("robot: null");
  if (robot_->dof() > kMaxDof || robot_->pose_dim() > kMaxPoseDim ||
      robot_->error_dim() > kMaxPoseDim) {
    std::ostringstream msg;
    msg << "robot: at most " << kMaxDof << " joints and " << kMaxPoseDim
        << " pose values supported, got " << robot_->dof() << " and " << robot_->pose_dim();
    throw std::invalid_argument(msg.str());
  }
  if (prior_.dof() != robot_->dof()) {
    std::ostringstream msg;
    msg << "prior: expected " << robot_->dof() << " joints (the robot's), got " << prior_.dof();
    throw std::invalid_argument(msg.str());
  }
  std::string why;
  if (!options_.is_valid(&why)) throw std::invalid_argument(why);
}

NewtonRun NewtonRaphsonSolver::iterate(const double* pose, const double* start,
                                       double* theta) const {
  const int n = robot_->dof(), m = robot_->error_dim();
  const bool clamp = prior_.has_limits();
  const double* lower = prior_.lower().data();
  const double* upper = prior_.upper().data();
  const double lambda2 = options_.damping * options_.damping;
  const double max_step2 = options_.max_step * options_.max_step;

  double e[kMaxPoseDim], y[kMaxPoseDim];
  double J[kMaxPoseDim * kMaxDof], step[kMaxDof];
  if (theta != start) std::copy(start, start + n, theta);
  if (clamp) {
    for (int j = 0; j < n; ++j) {
      theta[j] = std::clamp(theta[j], lower[j], upper[j]);
    }
  }

  NewtonRun run;
  for (int it = 0;; ++it) {
    // The step drives the pose error e(θ; x*) (fk(θ) − x* for a planar arm)
    // to zero: negated, it is the x* − f(θ) of the update above.
    robot_->pose_error(theta, pose, e, J);
    double err2 = 0.0;
    for (int i = 0; i < m; ++i) {
      e[i] = -e[i];
      err2 += e[i] * e[i];
    }
    const double err = std::sqrt(err2);
    if (it == 0) run.start_error = err;
    if (err <= options_.tolerance || it == options_.max_iterations) {
      run.iterations = it;
      run.error = err;
      return run;
    }
    solve_damped(J, m, n, lambda2, e, y);
    double norm2 = 0.0;
    for (int j = 0; j < n; ++j) {
      double s = 0.0;
      for (int i = 0; i < m; ++i) s += J[i * n + j] * y[i];
      step[j] = s;
      norm2 += s * s;
    }
    const double scale = norm2 > max_step2 ? options_.max_step / std::sqrt(norm2) : 1.0;
    for (int j = 0; j < n; ++j) theta[j] += scale * step[j];
    if (clamp) {
      for (int j = 0; j < n; ++j) {
        theta[j] = std::clamp(theta[j], lower[j], upper[j]);
      }
    }
  }
}

Solutions NewtonRaphsonSolver::solve(const Eigen::VectorXd& pose, int k) const {
  const auto t0 = Clock::now();
  const int n = robot_->dof(), m = robot_->pose_dim();
  detail::check_pose(pose, m);
  detail::check_k(k, kMaxSolutions);

  Rng rng(stream_seed(options_.seed, StreamDomain::kNewtonStarts,
                      pose_hash(pose.data(), static_cast<int>(pose.size()))));
  Solutions out;
  out.pose = pose;
  out.solutions.resize(static_cast<std::size_t>(k));
  for (Solution& s : out.solutions) {
    s.seed.resize(n);
    s.joints.resize(n);
    prior_.sample(rng, s.seed.data());
    const auto start = Clock::now();
    const NewtonRun run = iterate(pose.data(), s.seed.data(), s.joints.data());
    s.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    s.seed_error = run.start_error;
    s.error = run.error;
    s.iterations = run.iterations;
    s.converged = run.error <= options_.tolerance &&
                  (!prior_.has_limits() || prior_.within_limits(s.joints.data()));
    s.termination = run.error <= options_.tolerance ? RefineTermination::kReachedTolerance
                                                    : RefineTermination::kMaxIterations;
  }
  out.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return out;
}

}  // namespace innik

namespace innik {
namespace {

// NewtonRaphsonSolver as the restart loop's local method; its prior only
// carries the robot's limits (the loop draws the starts).
class NewtonIk final : public LocalIk {
 public:
  NewtonIk(std::shared_ptr<const Robot> robot, NewtonOptions options)
      : solver_(robot, limits_prior(*robot), options) {}
  std::string name() const override { return "newton"; }
  const Robot& robot() const override { return solver_.robot(); }
  LocalRun run(const double* target, const double* start, double* theta) const override {
    const NewtonRun r = solver_.iterate(target, start, theta);
    // As NewtonRaphsonSolver::solve reports it.
    return LocalRun{r.start_error, r.error, r.iterations,
                    r.error <= solver_.options().tolerance ? RefineTermination::kReachedTolerance
                                                           : RefineTermination::kMaxIterations};
  }

 private:
  static JointPrior limits_prior(const Robot& robot) {
    const Eigen::VectorXd lo = robot.lower_limits(), hi = robot.upper_limits();
    Eigen::VectorXd mean = mid_limits(robot), std(robot.dof());
    for (int j = 0; j < robot.dof(); ++j) {
      std[j] = std::isfinite(hi[j] - lo[j]) ? std::max(hi[j] - lo[j], 1e-3) : 1.0;
    }
    return JointPrior(mean, std, lo, hi);
  }
  NewtonRaphsonSolver solver_;
};

}  // namespace

std::unique_ptr<LocalIk> make_newton_ik(std::shared_ptr<const Robot> robot, double tolerance,
                                        int max_iterations, double damping) {
  if (!robot) throw std::invalid_argument("robot: null");
  NewtonOptions options;
  options.tolerance = tolerance;
  options.max_iterations = max_iterations;
  options.damping = damping;
  return std::make_unique<NewtonIk>(std::move(robot), options);
}

}  // namespace innik
