#include "solve/bounded_lm.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace innik {
namespace {

constexpr int kR = kBoundedLmMaxResiduals;
constexpr int kN = kBoundedLmMaxParameters;
using JacobianT = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor, kR, kN>;
using VecR = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kR, 1>;
using VecN = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kN, 1>;
using MatN = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kN, kN>;

// Levenberg's damping grows by nu on a rejected step; past this the step is
// zero in double precision and the run has stalled.
constexpr double kMaxDamping = 1e32;

struct Point {
  VecR r;
  JacobianT J;
  double cost = 0;
};

void evaluate(const LeastSquares& problem, const VecN& theta, Point* p) {
  problem.evaluate(theta.data(), p->r.data(), p->J.data());
  p->cost = std::isfinite(p->r.squaredNorm()) ? 0.5 * p->r.squaredNorm()
                                              : std::numeric_limits<double>::infinity();
}

}  // namespace

// Over 80 lines: one Levenberg–Marquardt loop; step, trust and stop rules share its state.
BoundedLmResult bounded_lm(const LeastSquares& problem, const double* lower, const double* upper,
                           const BoundedLmOptions& options, double* theta_io) {
  const int m = problem.num_residuals(), n = problem.num_parameters();
  if (m > kR || n > kN || m < 1 || n < 1) {
    std::ostringstream msg;
    msg << "problem: bounded_lm handles 1.." << kR << " residuals and 1.." << kN
        << " parameters, got " << m << " and " << n;
    throw std::invalid_argument(msg.str());
  }
  const double inf = std::numeric_limits<double>::infinity();
  VecN lo(n), hi(n), theta(n), trial(n), g(n), step(n);
  for (int j = 0; j < n; ++j) {
    lo[j] = lower ? lower[j] : -inf;
    hi[j] = upper ? upper[j] : inf;
    theta[j] = std::clamp(theta_io[j], lo[j], hi[j]);
  }
  Point points[2];
  for (Point& p : points) {
    p.r.resize(m);
    p.J.resize(m, n);
  }
  int cur = 0;
  evaluate(problem, theta, &points[cur]);

  BoundedLmResult result;
  MatN JtJ(n, n), A;
  int free_index[kN];
  double mu = -1, nu = 2;
  bool fresh = true;  // JᵀJ and g need recomputing at the current point
  for (;;) {
    const Point& p = points[cur];
    if (p.cost < options.cost_threshold) {
      result.termination = RefineTermination::kReachedTolerance;
      break;
    }
    if (result.iterations >= options.max_iterations) {
      result.termination = RefineTermination::kMaxIterations;
      break;
    }
    if (fresh) {
      JtJ.noalias() = p.J.transpose() * p.J;
      g.noalias() = p.J.transpose() * p.r;
      if (mu < 0) mu = 1e-3 * std::max(JtJ.diagonal().maxCoeff(), 1e-12);
      fresh = false;
      double projected = 0;
      for (int j = 0; j < n; ++j) {
        projected =
            std::max(projected, std::abs(theta[j] - std::clamp(theta[j] - g[j], lo[j], hi[j])));
      }
      if (projected <= options.gradient_tolerance) {
        result.termination = RefineTermination::kGradientTolerance;
        break;
      }
    }
    // Free joints: not held on a bound by a gradient pointing out of the box.
    bool held[kN];
    for (int j = 0; j < n; ++j) {
      held[j] = (theta[j] <= lo[j] && g[j] > 0) || (theta[j] >= hi[j] && g[j] < 0);
    }
    // A joint on a bound that the damped Gauss–Newton step would push out
    // is held too and the step solved again: projecting such a step instead
    // cuts it every iteration, and a solution on a joint limit (a target
    // reached with one joint at its stop) was then approached sublinearly,
    // often not within 25 iterations (solve_near's misses: docs/spatial.md).
    for (int pass = 0; pass <= n; ++pass) {
      int nf = 0;
      for (int j = 0; j < n; ++j) {
        if (!held[j]) free_index[nf++] = j;
      }
      A.resize(nf, nf);
      VecN b(nf);
      for (int a = 0; a < nf; ++a) {
        for (int c = 0; c < nf; ++c) A(a, c) = JtJ(free_index[a], free_index[c]);
        A(a, a) += mu;
        b[a] = -g[free_index[a]];
      }
      const VecN d = A.llt().solve(b);
      step.setZero();
      bool pushed_out = false;
      for (int a = 0; a < nf; ++a) {
        const int j = free_index[a];
        step[j] = d[a];
        if ((theta[j] <= lo[j] && d[a] < 0) || (theta[j] >= hi[j] && d[a] > 0)) {
          held[j] = pushed_out = true;
        }
      }
      if (!pushed_out) break;
    }
    for (int j = 0; j < n; ++j) trial[j] = std::clamp(theta[j] + step[j], lo[j], hi[j]);
    step = trial - theta;  // the projected step: the model is taken at it
    ++result.iterations;
    const double step_norm = step.norm();
    if (step_norm <= options.parameter_tolerance * (theta.norm() + options.parameter_tolerance)) {
      result.termination = RefineTermination::kParameterTolerance;
      break;
    }
    Point& q = points[1 - cur];
    evaluate(problem, trial, &q);
    const double predicted = -g.dot(step) - 0.5 * (p.J * step).squaredNorm();
    const double actual = p.cost - q.cost;
    if (predicted > 0 && actual > 0) {
      const double rho = actual / predicted;
      mu *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
      nu = 2;
      theta = trial;
      cur = 1 - cur;
      fresh = true;
      if (actual < options.function_tolerance * p.cost) {
        result.termination = RefineTermination::kFunctionTolerance;
        break;
      }
    } else {
      mu *= nu;
      nu *= 2;
      if (mu > kMaxDamping) {
        result.termination = RefineTermination::kFailure;
        break;
      }
    }
  }
  for (int j = 0; j < n; ++j) theta_io[j] = theta[j];
  return result;
}

}  // namespace innik
