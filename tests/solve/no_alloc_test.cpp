// The hot paths allocate nothing once warm: IkSolver::solve into a reused
// Solutions and SolveWorkspace, and one training step (loss, gradient, Adam
// update) with a reused loss workspace.
//
// Counted by interposing malloc and its relatives (glibc lets a program
// replace them; operator new and Eigen's aligned allocations end in malloc).
// Stronger than EIGEN_RUNTIME_NO_MALLOC, which sees only Eigen's own
// allocations and only in builds with assertions. Sanitizer builds replace
// malloc themselves: the tests skip there.
#include <gtest/gtest.h>

#include <atomic>
#include <cstddef>
#include <memory>

#include "innik/core/thread_pool.hpp"
#include "innik/data/dataset.hpp"
#include "innik/model/model.hpp"
#include "innik/robot/urdf.hpp"
#include "innik/solve/solver.hpp"
#include "innik/train/bidirectional.hpp"
#include "innik/train/losses.hpp"
#include "innik/train/optim.hpp"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define INNIK_COUNTS_ALLOCATIONS 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(memory_sanitizer)
#define INNIK_COUNTS_ALLOCATIONS 0
#endif
#endif
#ifndef INNIK_COUNTS_ALLOCATIONS
#define INNIK_COUNTS_ALLOCATIONS 1
#endif

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
void count() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
}
}  // namespace

#if INNIK_COUNTS_ALLOCATIONS
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void* malloc(std::size_t n) {
  count();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  count();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  count();
  return __libc_realloc(p, n);
}
void* memalign(std::size_t align, std::size_t n) {
  count();
  return __libc_memalign(align, n);
}
void* aligned_alloc(std::size_t align, std::size_t n) {
  count();
  return __libc_memalign(align, n);
}
int posix_memalign(void** p, std::size_t align, std::size_t n) {
  count();
  *p = __libc_memalign(align, n);
  return *p ? 0 : 12;  // ENOMEM
}
}
#endif

namespace innik {
namespace {

// Allocations made while f runs.
template <typename F>
long allocations_in(F&& f) {
  g_allocations = 0;
  g_counting = true;
  f();
  g_counting = false;
  return g_allocations.load();
}

#define SKIP_WITHOUT_COUNTING() \
  if (!INNIK_COUNTS_ALLOCATIONS) GTEST_SKIP() << "a sanitizer owns malloc in this build"

TEST(NoAlloc, TheCounterSeesEigenAndStdAllocations) {
  SKIP_WITHOUT_COUNTING();
  EXPECT_GE(allocations_in([] {
              Eigen::MatrixXf a(64, 64);
              a.setOnes();
              volatile float x = a(3, 3);
              (void)x;
            }),
            1);
  EXPECT_GE(allocations_in([] { auto p = std::make_unique<std::vector<int>>(100); }), 1);
}

TEST(NoAlloc, WarmSolveAllocatesNothing) {
  SKIP_WITHOUT_COUNTING();
  for (int dof : {4, 5, 6}) {
    SCOPED_TRACE("dof " + std::to_string(dof));
    auto model = std::make_shared<IkModel>(load_model(
        std::string(INNIK_SOURCE_DIR) + "/models/planar" + std::to_string(dof) + "-expost.innik"));
    ASSERT_FALSE(model->density().conditional());
    for (bool refine : {true, false}) {
      SolveOptions o;
      o.refine_seeds = refine;
      const IkSolver solver(model, o);
      Solutions out;
      SolveWorkspace ws;
      Eigen::VectorXd pose(2);
      pose << 1.5, 0.8;
      solver.solve(pose, 10, out, ws);  // warm-up: sizes everything
      pose << -0.7, 1.9;
      const long n = allocations_in([&] { solver.solve(pose, 10, out, ws); });
      EXPECT_EQ(n, 0) << (refine ? "refined" : "seeds only");
      ASSERT_EQ(out.size(), 10);
      if (refine) {
        EXPECT_EQ(out.num_converged(), 10);
      }
      // The same answer as the allocating call.
      const Solutions fresh = solver.solve(pose, 10);
      for (int i = 0; i < 10; ++i) EXPECT_EQ(fresh.solutions[i].joints, out.solutions[i].joints);
    }
  }
}

// One training step as train() takes it: loss and gradient into a reused
// workspace and gradient vector, then the Adam update.
TEST(NoAlloc, WarmTrainingStepAllocatesNothing) {
  SKIP_WITHOUT_COUNTING();
  const PlanarChain arm = paper_arm(4);
  DatasetOptions d;
  d.samples = 2000;
  d.validation = 100;
  d.test = 100;
  const DataSplits data = generate_dataset(arm, JointPrior::paper(4), d);
  const RowMat<float> theta = data.train.theta.topRows(200).cast<float>();
  const RowMat<float> pose = data.train.pose.topRows(200).cast<float>();
  InnConfig c;
  c.dim = 4;
  c.blocks = 3;
  c.hidden = 64;
  Inn<float> inn(c);
  Vec<float> grad(inn.num_params());
  Adam adam(inn.num_params(), AdamOptions{});

  ExPostLossWeights literal;
  ExPostLossWeights full;
  full.reconstruction = 1;
  full.cycle = 1;
  full.log_det = 0.01;
  // On one thread and on two (train --threads 2: data-parallel passes).
  ThreadPool pool(2);
  for (ThreadPool* threads : {static_cast<ThreadPool*>(nullptr), &pool}) {
    for (const ExPostLossWeights& w : {literal, full}) {
      ExPostLossWorkspace<float> ws;
      ws.forward.pool = ws.inverse.pool = ws.cycle.pool = threads;
      auto step = [&] {
        grad.setZero();
        expost_loss<float>(inn, theta, pose, w, ws, grad.data(), &arm);
        adam.step(inn.params().data(), grad.data(), 1e-3);
      };
      step();
      EXPECT_EQ(allocations_in(step), 0)
          << "expost, rec " << w.reconstruction << ", pool " << (threads != nullptr);
    }
  }

  // INN 1 (bidirectional, MMD) on batches of 100: the MMD gradient's
  // B×B-by-B×n products need GEMM blocking buffers of about B²·4 bytes, which
  // Eigen takes from the stack up to EIGEN_STACK_ALLOCATION_LIMIT (128 KB)
  // and from the heap above it (B = 200: 4 allocations per step).
  BidirectionalLossOptions bo;
  BidirectionalWorkspace<float> bws;
  const RowMat<float> noise = RowMat<float>::Constant(100, 2, 0.3f);
  auto step = [&] {
    grad.setZero();
    bidirectional_loss<float>(inn, theta.topRows(100), pose.topRows(100), noise, bo, 1.0, bws,
                              grad.data());
    adam.step(inn.params().data(), grad.data(), 1e-3);
  };
  step();
  EXPECT_EQ(allocations_in(step), 0) << "bidirectional";
}

TEST(NoAlloc, SpatialChainEvaluateAndPoseErrorAllocateNothing) {
  SKIP_WITHOUT_COUNTING();
  for (PoseTask task : {PoseTask::kFull, PoseTask::kPosition}) {
    UrdfOptions options;
    options.task = task;
    const auto chain = load_urdf(std::string(INNIK_SOURCE_DIR) + "/robots/panda.urdf", options);
    const double theta[7] = {0.1, -0.4, 0.3, -1.9, 0.2, 1.5, -0.6};
    const double target[7] = {0.4, 0.1, 0.5, 0.0, 1.0, 0.0, 0.0};
    double pose[7], e[6], J[7 * 7];
    const long n = allocations_in([&] {
      chain->evaluate(theta, pose, J);
      chain->evaluate(theta, pose, nullptr);
      chain->pose_error(theta, target, e, J);
      chain->pose_error(theta, target, e, nullptr);
    });
    EXPECT_EQ(n, 0);
  }
}

}  // namespace
}  // namespace innik
