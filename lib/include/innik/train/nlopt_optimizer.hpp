// NLopt (Johnson, "The NLopt nonlinear-optimization package") as an
// alternative to Adam for training: a gradient-based NLopt algorithm runs over
// the network's flat parameter vector, with objective and gradient from our
// own forward and backward passes.
//
// Quasi-Newton methods need a deterministic objective, so train() runs NLopt
// in outer rounds, each over one fixed chunk of the training set (and, for
// bidirectional training, one fixed noise stream), with per-round evaluation
// and time limits. NLopt itself stays behind the .cpp: this header uses Eigen
// only.
#pragma once

#include <atomic>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>

#include "innik/nn/nn.hpp"
#include "innik/train/optim.hpp"

namespace innik {

// The gradient-based algorithms offered (NLopt's LD_* names).
enum class NloptAlgorithm {
  kLbfgs,    // LD_LBFGS: limited-memory BFGS
  kMma,      // LD_MMA: method of moving asymptotes
  kCcsaq,    // LD_CCSAQ: CCSA with quadratic approximations
  kTnewton,  // LD_TNEWTON_PRECOND_RESTART: preconditioned truncated Newton
  kVar2,     // LD_VAR2: shifted limited-memory variable metric, rank 2
  kSlsqp,    // LD_SLSQP: sequential quadratic programming, O(n²) memory
};
const char* nlopt_algorithm_name(NloptAlgorithm a);                 // "lbfgs", "mma", ...
NloptAlgorithm nlopt_algorithm_from_name(const std::string& name);  // invalid_argument

// LD_SLSQP keeps a dense n×n quasi-Newton matrix (and its workspace grows
// with n²): 5000 parameters are already ~200 MB in double, an INN of the
// paper's size (~10^6 parameters) would need terabytes. Larger nets are
// refused.
constexpr Eigen::Index kSlsqpMaxParams = 5000;

// Throws std::invalid_argument, saying why, when algorithm a cannot run on a
// net of num_params parameters.
void check_nlopt_size(NloptAlgorithm a, Eigen::Index num_params);

struct NloptOptions {
  NloptAlgorithm algorithm = NloptAlgorithm::kLbfgs;
  std::int64_t batch = 20000;  // samples per outer round; 0 = the whole training set
  int max_evaluations = 100;   // per round; 0 = no limit
  double max_seconds = 0;      // per round; 0 = no limit
  double ftol_rel = 1e-8;      // 0 = off
  double xtol_rel = 0;         // 0 = off
  bool is_valid(std::string* why) const;
};

// How one NLopt run ended: NLopt's result codes, and its exceptions.
enum class NloptStatus {
  kSuccess,          // NLOPT_SUCCESS (generic)
  kStopvalReached,   // NLOPT_STOPVAL_REACHED
  kFtolReached,      // NLOPT_FTOL_REACHED
  kXtolReached,      // NLOPT_XTOL_REACHED
  kMaxEvaluations,   // NLOPT_MAXEVAL_REACHED
  kMaxTime,          // NLOPT_MAXTIME_REACHED
  kRoundoffLimited,  // NLOPT_ROUNDOFF_LIMITED / nlopt::roundoff_limited
  kForcedStop,       // NLOPT_FORCED_STOP / nlopt::forced_stop
  kFailure,          // NLOPT_FAILURE, invalid arguments, out of memory, other exceptions
};
const char* nlopt_status_name(NloptStatus s);

// The objective NLopt sees: x (double) is copied into the float (or double)
// parameters, loss(grad) evaluates there, and its gradient is copied back.
// loss must add dL/dparams to grad (zeroed here) when grad is not null, and
// be deterministic. Tracks the best finite point evaluated.
template <typename T>
class NloptObjective {
 public:
  using Loss = std::function<double(T* grad)>;
  NloptObjective(Vec<T>& params, Loss loss)
      : params_(params), loss_(std::move(loss)), grad_(params.size()) {}

  Eigen::Index size() const { return params_.size(); }
  // f(x); writes df/dx to grad when grad is not null. x and grad hold size()
  // values.
  double operator()(const double* x, double* grad) {
    const Eigen::Index n = params_.size();
    for (Eigen::Index i = 0; i < n; ++i) params_[i] = static_cast<T>(x[i]);
    if (grad) grad_.setZero();
    const double f = loss_(grad ? grad_.data() : nullptr);
    if (grad) {
      for (Eigen::Index i = 0; i < n; ++i) grad[i] = static_cast<double>(grad_[i]);
    }
    ++evaluations_;
    if (std::isfinite(f) && (!has_best_ || f < best_value_)) {
      has_best_ = true;
      best_value_ = f;
      best_params_ = params_;
    }
    return f;
  }

  std::int64_t evaluations() const { return evaluations_; }
  bool has_best() const { return has_best_; }
  double best_value() const { return best_value_; }
  const Vec<T>& best_params() const { return best_params_; }
  Vec<T>& params() { return params_; }

 private:
  Vec<T>& params_;
  Loss loss_;
  Vec<T> grad_;
  std::int64_t evaluations_ = 0;
  bool has_best_ = false;
  double best_value_ = 0;
  Vec<T> best_params_;
};

struct NloptRunResult {
  NloptStatus status = NloptStatus::kFailure;
  std::string message;           // NLopt's algorithm, result and any exception text
  double value = 0;              // best objective value found
  std::int64_t evaluations = 0;  // in this run
  // kFailure that leaves nothing to continue from: the objective threw,
  // NLopt refused the problem or ran out of memory, or no evaluated value was
  // finite. NLopt's generic NLOPT_FAILURE after finite evaluations (L-BFGS's
  // line search giving up on a float-precision objective) is not fatal: the
  // best point is kept.
  bool fatal = false;
};

// Minimises the objective with NLopt from the current parameters, leaving the
// parameters at the best finite point evaluated (where none was, as they
// were). max_seconds (0: none) caps the run on top of o.max_seconds. When
// *stop becomes true the objective calls NLopt's force_stop (kForcedStop).
// Throws std::invalid_argument for invalid options or a refused size; every
// NLopt result code and exception is reported in the result, none thrown.
template <typename T>
NloptRunResult run_nlopt(NloptObjective<T>& objective, const NloptOptions& o,
                         double max_seconds = 0, const std::atomic<bool>* stop = nullptr);

extern template NloptRunResult run_nlopt<float>(NloptObjective<float>&, const NloptOptions&, double,
                                                const std::atomic<bool>*);
extern template NloptRunResult run_nlopt<double>(NloptObjective<double>&, const NloptOptions&,
                                                 double, const std::atomic<bool>*);

// NLopt as an Optimizer for train(): epoch r (0-based within the phase) runs
// the algorithm once on chunk r of the training set (options.batch rows,
// consecutive chunks of one shuffle by the run's seed, wrapping around; the
// whole set when 0), with the loss evaluated in sub-batches of at least
// max(sub_batch, 4096) rows and its exact gradient (TrainingObjective's
// `exact`). The round ends on NLopt's own criteria (complete), on the stop
// flag (kForcedStop) or on a fatal failure (kFailure); the parameters are
// left at the best point evaluated. It keeps no state between rounds, so an
// interrupted round restarts from the weights it had reached.
class NloptOptimizer final : public Optimizer {
 public:
  // Throws std::invalid_argument for invalid options, a refused size
  // (check_nlopt_size) or sub_batch < 1.
  NloptOptimizer(const NloptOptions& options, Eigen::Index num_params, int sub_batch);
  std::string name() const override;
  EpochOutcome run_epoch(TrainingObjective& objective, const EpochControl& control) override;
  OptimizerState save_state() const override { return {}; }
  void load_state(const OptimizerState& state) override;

 private:
  NloptOptions options_;
  int sub_batch_;
  std::vector<std::int64_t> order_, rows_;
  std::uint64_t order_seed_ = 0;
  Vec<float> sub_grad_;
};

}  // namespace innik
