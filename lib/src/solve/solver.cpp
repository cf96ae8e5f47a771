#include "innik/solve/solver.hpp"

#include "innik/core/parallel.hpp"
#include "innik/core/random_streams.hpp"
#include "solve/checks.hpp"
#include "solve/refine_unchecked.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <exception>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace innik {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

bool SolveOptions::is_valid(std::string* why) const {
  if (!(temperature > 0 && temperature <= kMaxTemperature)) {
    std::ostringstream msg;
    msg << "temperature: must be > 0 and <= " << kMaxTemperature << ", got " << temperature;
    if (why) *why = msg.str();
    return false;
  }
  return refine.is_valid(why);
}

IkSolver::IkSolver(std::shared_ptr<const IkModel> model, SolveOptions options)
    : model_(std::move(model)), options_(std::move(options)) {
  // An IkModel is checked whole when built and cannot change after.
  if (!model_) throw std::invalid_argument("model: is null");
  std::string why;
  if (!options_.is_valid(&why)) throw std::invalid_argument(why);
}

IkSolver::IkSolver(std::shared_ptr<const IkModel> model, const Robot& robot, SolveOptions options)
    : IkSolver(std::move(model), std::move(options)) {
  if (model_->robot().id() != robot.id()) {
    throw std::invalid_argument("model: trained for " + model_->robot().id() +
                                ", not for the robot " + robot.id());
  }
}

Solutions IkSolver::solve(const Eigen::VectorXd& pose, int k) const {
  // One workspace per thread, reused from call to call: fresh buffers cost
  // more than the solve itself at large k (each large allocation is a fresh
  // mapping whose pages fault in: 4x the time at k = 100). Workspaces follow
  // the network they are used with, so one serves every model. Beyond
  // kKeptK rows the buffers are not kept (a 128-wide net at k = 10^5 would
  // hold on to about a gigabyte).
  constexpr int kKeptK = 4096;
  thread_local SolveWorkspace kept;
  Solutions out;
  if (k <= kKeptK) {
    solve(pose, k, out, kept);
  } else {
    SolveWorkspace once;
    solve(pose, k, out, once);
  }
  return out;
}

void IkSolver::solve(const Eigen::VectorXd& pose, int k, Solutions& out, SolveWorkspace& ws) const {
  detail::check_pose(pose, model_->pose_dim());
  detail::check_k(k, kMaxSolutions);
  const auto t0 = Clock::now();
  const IkModel& model = *model_;
  const Robot& robot = model.robot();
  const int n = model.dof(), m = model.pose_dim();

  // k latent draws, one k-row inverse pass.
  Rng rng(stream_seed(options_.seed, StreamDomain::kSolveLatents, pose_hash(pose.data(), m)));
  if (const ConditionalInn<float>* conditional = model.conditional()) {
    sample_conditional(*conditional, robot, pose.data(), k, options_.temperature, rng,
                       ws.conditional);
    ws.seeds.resize(k, n);
    ws.seeds = ws.conditional.theta.leftCols(n);
  } else {
    // [features(x*), z] through the inverse; the joints are the first n of
    // its width (the rest is padding: robot/feature_view.hpp).
    const int w = model.network_width(), f = robot.pose_feature_dim(), d = w - f;
    ws.features.resize(f);
    robot.pose_features(pose.data(), ws.features.data());
    ws.z.resize(k, d);
    model.density().sample(rng, k, ws.features.data(), ws.z.data());
    ws.in.resize(k, w);
    ws.seeds.resize(k, w);
    for (int c = 0; c < f; ++c) ws.in.col(c).setConstant(static_cast<float>(ws.features[c]));
    ws.in.rightCols(d) = ws.z.cast<float>();
    model.inn().inverse(ws.in, ws.seeds, ws.inn);
  }

  out.pose = pose;
  out.solutions.resize(k);
  const JointPrior* limits = model.prior().has_limits() ? &model.prior() : nullptr;
  // Options were validated when the solver was built and the pose above:
  // the k refinements run unchecked.
  for (int i = 0; i < k; ++i) {
    const auto ti = Clock::now();
    Solution& s = out.solutions[i];
    s.seed = ws.seeds.row(i).head(n).cast<double>().transpose();
    s.joints.resize(n);
    if (options_.refine_seeds) {
      const RefineSummary r = detail::refine_unchecked(robot, limits, pose.data(), s.seed.data(),
                                                       s.joints.data(), options_.refine);
      s.seed_error = r.initial_error;
      s.error = r.final_error;
      s.converged = r.converged;
      s.termination = r.termination;
      s.iterations = r.iterations;
    } else {
      s.seed_error = detail::pose_error_norm(robot, s.seed.data(), pose.data());
      s.joints = s.seed;
      s.error = s.seed_error;
      s.converged =
          is_converged(s.error, !limits || limits->within_limits(s.joints.data()), options_.refine);
      s.termination = RefineTermination::kNotRun;
      s.iterations = 0;
    }
    s.seconds = seconds_since(ti);
  }
  out.seconds = seconds_since(t0);
}

std::vector<Solutions> IkSolver::solve_batch(const RowMatrixXd& poses, int k, int threads) const {
  if (poses.cols() != model_->pose_dim()) {
    throw std::invalid_argument("poses: expected " + std::to_string(model_->pose_dim()) +
                                " columns, got " + std::to_string(poses.cols()));
  }
  // Check every argument before starting, so errors surface on the caller's
  // thread with their names.
  const int workers = resolve_threads(threads);
  detail::check_k(k, kMaxSolutions);
  const Eigen::Index P = poses.rows();
  for (Eigen::Index i = 0; i < P; ++i) detail::check_pose(poses.row(i).transpose(), poses.cols());
  std::vector<Solutions> out(P);
  std::vector<SolveWorkspace> ws(static_cast<std::size_t>(std::max(1, workers)));
  std::vector<Eigen::VectorXd> pose(ws.size(), Eigen::VectorXd(poses.cols()));
  // Runs of 8 consecutive poses: threads then write to distinct cache lines
  // of `out` instead of alternating elements.
  parallel_for(P, workers, 8, [&](int w, std::int64_t begin, std::int64_t end) {
    for (std::int64_t i = begin; i < end; ++i) {
      pose[w] = poses.row(i).transpose();
      solve(pose[w], k, out[i], ws[w]);
    }
  });
  return out;
}

}  // namespace innik
