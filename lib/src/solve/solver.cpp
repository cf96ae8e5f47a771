#include "innik/solve/solver.hpp"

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

std::uint64_t pose_stream_seed(std::uint64_t seed, const double* pose, int size) {
  std::uint64_t h = seed;
  for (int i = 0; i < size; ++i) {
    const double v = pose[i] == 0.0 ? 0.0 : pose[i];  // -0.0 and 0.0 alike
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    h = derive_seed(h, bits);
  }
  return h;
}

bool SolveOptions::is_valid(std::string* why) const {
  if (!(temperature > 0) || !std::isfinite(temperature)) {
    if (why) *why = "temperature: must be finite and > 0, got " + std::to_string(temperature);
    return false;
  }
  return refine.is_valid(why);
}

IkSolver::IkSolver(std::shared_ptr<const IkModel> model, SolveOptions options)
    : model_(std::move(model)), options_(std::move(options)) {
  if (!model_) throw std::invalid_argument("model: is null");
  try {
    model_->validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("model: ") + e.what());
  }
  std::string why;
  if (!options_.is_valid(&why)) throw std::invalid_argument(why);
}

IkSolver::IkSolver(std::shared_ptr<const IkModel> model, const Robot& robot, SolveOptions options)
    : IkSolver(std::move(model), std::move(options)) {
  if (model_->robot->id() != robot.id()) {
    throw std::invalid_argument("model: trained for " + model_->robot->id() +
                                ", not for the robot " + robot.id());
  }
}

void IkSolver::check_pose(const Eigen::VectorXd& pose) const {
  const int m = model_->pose_dim();
  if (pose.size() != m) {
    throw std::invalid_argument("pose: expected " + std::to_string(m) + " values, got " +
                                std::to_string(pose.size()));
  }
  for (int i = 0; i < m; ++i) {
    if (!std::isfinite(pose[i])) {
      std::ostringstream msg;
      msg << "pose[" << i << "]: must be finite, got " << pose[i];
      throw std::invalid_argument(msg.str());
    }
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
  check_pose(pose);
  if (k < 1 || k > SolveOptions::kMaxSolutions) {
    throw std::invalid_argument("k: must be in [1, " + std::to_string(SolveOptions::kMaxSolutions) +
                                "], got " + std::to_string(k));
  }
  const auto t0 = Clock::now();
  const IkModel& model = *model_;
  const Robot& robot = *model.robot;
  const int n = model.dof(), m = model.pose_dim(), d = n - m;

  // k latent draws, one k-row inverse pass.
  Rng rng(pose_stream_seed(options_.seed, pose.data(), m));
  if (model.conditional) {
    sample_conditional(*model.conditional, robot, pose.data(), k, options_.temperature, rng,
                       ws.conditional);
    ws.seeds.resize(k, n);
    ws.seeds = ws.conditional.theta.leftCols(n);
  } else {
    ws.z.resize(k, d);
    model.density->sample(rng, k, pose.data(), ws.z.data());
    ws.in.resize(k, n);
    ws.seeds.resize(k, n);
    for (int c = 0; c < m; ++c) ws.in.col(c).setConstant(static_cast<float>(pose[c]));
    ws.in.rightCols(d) = ws.z.cast<float>();
    model.inn.inverse(ws.in, ws.seeds, ws.inn);
  }

  out.pose = pose;
  out.solutions.resize(k);
  const JointPrior* limits = model.prior.has_limits() ? &model.prior : nullptr;
  // The summary's strings are not needed here (and would allocate).
  RefineOptions refine_options = options_.refine;
  refine_options.describe = false;
  constexpr int kStack = 16;
  double reached_stack[kStack];
  Eigen::VectorXd reached_heap;
  double* reached = reached_stack;
  if (m > kStack) {
    reached_heap.resize(m);
    reached = reached_heap.data();
  }
  for (int i = 0; i < k; ++i) {
    const auto ti = Clock::now();
    Solution& s = out.solutions[i];
    s.seed = ws.seeds.row(i).cast<double>().transpose();
    robot.evaluate(s.seed.data(), reached, nullptr);
    double err2 = 0;
    for (int c = 0; c < m; ++c) err2 += (reached[c] - pose[c]) * (reached[c] - pose[c]);
    s.seed_error = std::sqrt(err2);
    s.joints.resize(n);
    if (options_.refine_seeds && s.seed.allFinite()) {
      const RefineSummary r =
          refine(robot, limits, pose.data(), s.seed.data(), s.joints.data(), refine_options);
      s.error = r.final_error;
      s.converged = r.converged;
      s.iterations = r.iterations;
    } else {
      s.joints = s.seed;
      s.error = s.seed_error;
      s.converged = std::isfinite(s.error) && s.error <= options_.refine.tolerance &&
                    (!limits || limits->within_limits(s.joints.data()));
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
  if (threads < 0) throw std::invalid_argument("threads: must be >= 0 (0 = all cores)");
  const Eigen::Index P = poses.rows();
  std::vector<Solutions> out(P);
  int t =
      threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  t = static_cast<int>(std::min<Eigen::Index>(t, std::max<Eigen::Index>(P, 1)));
  // Check every argument before starting, so errors surface on the caller's
  // thread instead of terminating a worker.
  if (k < 1 || k > SolveOptions::kMaxSolutions) {
    throw std::invalid_argument("k: must be in [1, " + std::to_string(SolveOptions::kMaxSolutions) +
                                "], got " + std::to_string(k));
  }
  for (Eigen::Index i = 0; i < P; ++i) check_pose(poses.row(i).transpose());
  std::atomic<Eigen::Index> next{0};
  std::mutex failure_mutex;
  std::exception_ptr failure;
  // A failure in any thread (e.g. out of memory) stops the others and is
  // rethrown here, never terminating the process.
  auto work = [&]() noexcept {
    try {
      SolveWorkspace ws;  // one per thread
      Eigen::VectorXd pose(poses.cols());
      // Runs of kChunk consecutive poses: threads then write to distinct
      // cache lines of `out` instead of alternating elements.
      constexpr Eigen::Index kChunk = 8;
      for (Eigen::Index start; (start = next.fetch_add(kChunk)) < P;) {
        for (Eigen::Index i = start; i < std::min(start + kChunk, P); ++i) {
          pose = poses.row(i).transpose();
          solve(pose, k, out[i], ws);
        }
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = std::current_exception();
      next = P;
    }
  };
  std::vector<std::thread> pool;
  try {
    for (int i = 1; i < t; ++i) pool.emplace_back(work);
  } catch (...) {  // could not start a thread: run on the ones we have
  }
  work();
  for (auto& th : pool) th.join();
  if (failure) std::rethrow_exception(failure);
  return out;
}

}  // namespace innik
