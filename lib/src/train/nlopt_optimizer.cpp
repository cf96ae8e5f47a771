#include "innik/train/nlopt_optimizer.hpp"

#include <algorithm>
#include <new>
#include <nlopt.hpp>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "innik/core/random_streams.hpp"

namespace innik {
namespace {

nlopt::algorithm nlopt_algorithm(NloptAlgorithm a) {
  switch (a) {
    case NloptAlgorithm::kLbfgs:
      return nlopt::LD_LBFGS;
    case NloptAlgorithm::kMma:
      return nlopt::LD_MMA;
    case NloptAlgorithm::kCcsaq:
      return nlopt::LD_CCSAQ;
    case NloptAlgorithm::kTnewton:
      return nlopt::LD_TNEWTON_PRECOND_RESTART;
    case NloptAlgorithm::kVar2:
      return nlopt::LD_VAR2;
    case NloptAlgorithm::kSlsqp:
      return nlopt::LD_SLSQP;
  }
  throw std::invalid_argument("nlopt: unknown algorithm");
}

NloptStatus status_of(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS:
      return NloptStatus::kSuccess;
    case nlopt::STOPVAL_REACHED:
      return NloptStatus::kStopvalReached;
    case nlopt::FTOL_REACHED:
      return NloptStatus::kFtolReached;
    case nlopt::XTOL_REACHED:
      return NloptStatus::kXtolReached;
    case nlopt::MAXEVAL_REACHED:
      return NloptStatus::kMaxEvaluations;
    case nlopt::MAXTIME_REACHED:
      return NloptStatus::kMaxTime;
    case nlopt::ROUNDOFF_LIMITED:
      return NloptStatus::kRoundoffLimited;
    case nlopt::FORCED_STOP:
      return NloptStatus::kForcedStop;
    default:
      return NloptStatus::kFailure;  // FAILURE, INVALID_ARGS, OUT_OF_MEMORY
  }
}

const char* result_name(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS:
      return "NLOPT_SUCCESS";
    case nlopt::STOPVAL_REACHED:
      return "NLOPT_STOPVAL_REACHED";
    case nlopt::FTOL_REACHED:
      return "NLOPT_FTOL_REACHED";
    case nlopt::XTOL_REACHED:
      return "NLOPT_XTOL_REACHED";
    case nlopt::MAXEVAL_REACHED:
      return "NLOPT_MAXEVAL_REACHED";
    case nlopt::MAXTIME_REACHED:
      return "NLOPT_MAXTIME_REACHED";
    case nlopt::FAILURE:
      return "NLOPT_FAILURE";
    case nlopt::INVALID_ARGS:
      return "NLOPT_INVALID_ARGS";
    case nlopt::OUT_OF_MEMORY:
      return "NLOPT_OUT_OF_MEMORY";
    case nlopt::ROUNDOFF_LIMITED:
      return "NLOPT_ROUNDOFF_LIMITED";
    case nlopt::FORCED_STOP:
      return "NLOPT_FORCED_STOP";
    default:
      return "NLOPT_?";
  }
}

template <typename T>
struct CallbackData {
  NloptObjective<T>* objective = nullptr;
  nlopt::opt* opt = nullptr;
  const std::atomic<bool>* stop = nullptr;
  bool stopped = false;  // force_stop called for the stop flag
  std::string error;     // an exception from the objective
};

// NLopt's C callback: exceptions must not cross it, so they are kept and the
// run is stopped.
template <typename T>
double callback(unsigned n, const double* x, double* grad, void* data) {
  auto& d = *static_cast<CallbackData<T>*>(data);
  (void)n;
  double f = HUGE_VAL;
  try {
    f = (*d.objective)(x, grad);
  } catch (const std::exception& e) {
    d.error = e.what();
    d.opt->force_stop();
    return HUGE_VAL;
  }
  if (d.stop && d.stop->load() && !d.stopped) {
    d.stopped = true;
    d.opt->force_stop();
  }
  return f;
}

}  // namespace

const char* nlopt_algorithm_name(NloptAlgorithm a) {
  switch (a) {
    case NloptAlgorithm::kLbfgs:
      return "lbfgs";
    case NloptAlgorithm::kMma:
      return "mma";
    case NloptAlgorithm::kCcsaq:
      return "ccsaq";
    case NloptAlgorithm::kTnewton:
      return "tnewton";
    case NloptAlgorithm::kVar2:
      return "var2";
    case NloptAlgorithm::kSlsqp:
      return "slsqp";
  }
  return "?";
}

NloptAlgorithm nlopt_algorithm_from_name(const std::string& name) {
  for (NloptAlgorithm a :
       {NloptAlgorithm::kLbfgs, NloptAlgorithm::kMma, NloptAlgorithm::kCcsaq,
        NloptAlgorithm::kTnewton, NloptAlgorithm::kVar2, NloptAlgorithm::kSlsqp}) {
    if (name == nlopt_algorithm_name(a)) return a;
  }
  throw std::invalid_argument("nlopt: unknown algorithm '" + name +
                              "' (expected lbfgs, mma, ccsaq, tnewton, var2 or slsqp)");
}

const char* nlopt_status_name(NloptStatus s) {
  switch (s) {
    case NloptStatus::kSuccess:
      return "success";
    case NloptStatus::kStopvalReached:
      return "stopval-reached";
    case NloptStatus::kFtolReached:
      return "converged-ftol";
    case NloptStatus::kXtolReached:
      return "converged-xtol";
    case NloptStatus::kMaxEvaluations:
      return "max-evaluations";
    case NloptStatus::kMaxTime:
      return "max-time";
    case NloptStatus::kRoundoffLimited:
      return "roundoff-limited";
    case NloptStatus::kForcedStop:
      return "forced-stop";
    case NloptStatus::kFailure:
      return "failure";
  }
  return "?";
}

void check_nlopt_size(NloptAlgorithm a, Eigen::Index num_params) {
  if (a == NloptAlgorithm::kSlsqp && num_params > kSlsqpMaxParams) {
    const double mb = double(num_params) * double(num_params) * 8 / 1e6;
    std::ostringstream msg;
    msg << "nlopt: LD_SLSQP is refused for this net: it has " << num_params
        << " parameters, more than " << kSlsqpMaxParams
        << "; SLSQP keeps a dense n x n matrix, O(n^2) memory (here " << mb
        << " MB and more), so use lbfgs, var2 or tnewton instead";
    throw std::invalid_argument(msg.str());
  }
}

bool NloptOptions::is_valid(std::string* why) const {
  std::ostringstream msg;
  if (batch < 0)
    msg << "nlopt batch: must be >= 0 (0: whole training set), got " << batch;
  else if (max_evaluations < 0)
    msg << "nlopt max_evaluations: must be >= 0, got " << max_evaluations;
  else if (!(max_seconds >= 0))
    msg << "nlopt max_seconds: must be >= 0, got " << max_seconds;
  else if (!(ftol_rel >= 0))
    msg << "nlopt ftol_rel: must be >= 0, got " << ftol_rel;
  else if (!(xtol_rel >= 0))
    msg << "nlopt xtol_rel: must be >= 0, got " << xtol_rel;
  else if (max_evaluations == 0 && max_seconds == 0 && ftol_rel == 0 && xtol_rel == 0)
    msg << "nlopt: no stopping criterion (set max_evaluations, max_seconds, ftol_rel or xtol_rel)";
  else
    return true;
  if (why) *why = msg.str();
  return false;
}

// Over 80 lines: one NLopt run: its setup, the call and the mapping of what it returned.
template <typename T>
NloptRunResult run_nlopt(NloptObjective<T>& objective, const NloptOptions& o, double max_seconds,
                         const std::atomic<bool>* stop) {
  std::string why;
  if (!o.is_valid(&why)) throw std::invalid_argument(why);
  const Eigen::Index n = objective.size();
  check_nlopt_size(o.algorithm, n);
  if (n < 1) throw std::invalid_argument("nlopt: no parameters to optimise");

  NloptRunResult result;
  const std::int64_t evals_before = objective.evaluations();
  const Vec<T> start = objective.params();
  std::ostringstream msg;
  msg << "NLopt LD_" << nlopt_algorithm_name(o.algorithm) << ": ";
  nlopt::result code = nlopt::FAILURE;
  std::string exception_text;
  CallbackData<T> data;
  try {
    nlopt::opt opt(nlopt_algorithm(o.algorithm), static_cast<unsigned>(n));
    data.objective = &objective;
    data.opt = &opt;
    data.stop = stop;
    opt.set_min_objective(&callback<T>, &data);
    if (o.max_evaluations > 0) opt.set_maxeval(o.max_evaluations);
    double seconds = o.max_seconds;
    if (max_seconds > 0) seconds = seconds > 0 ? std::min(seconds, max_seconds) : max_seconds;
    if (seconds > 0) opt.set_maxtime(seconds);
    if (o.ftol_rel > 0) opt.set_ftol_rel(o.ftol_rel);
    if (o.xtol_rel > 0) opt.set_xtol_rel(o.xtol_rel);
    std::vector<double> x(static_cast<std::size_t>(n));
    for (Eigen::Index i = 0; i < n; ++i) x[i] = static_cast<double>(start[i]);
    double f = 0;
    try {
      code = opt.optimize(x, f);
    } catch (const nlopt::roundoff_limited& e) {
      code = nlopt::ROUNDOFF_LIMITED;
      exception_text = e.what();
    } catch (const nlopt::forced_stop& e) {
      code = nlopt::FORCED_STOP;
      exception_text = e.what();
    } catch (const std::bad_alloc& e) {
      code = nlopt::OUT_OF_MEMORY;
      exception_text = e.what();
    } catch (const std::invalid_argument& e) {
      code = nlopt::INVALID_ARGS;
      exception_text = e.what();
    } catch (const std::exception& e) {
      code = opt.last_optimize_result();
      if (code >= 0) code = nlopt::FAILURE;
      exception_text = e.what();
    }
  } catch (const std::exception& e) {  // setting the problem up
    code = nlopt::FAILURE;
    exception_text = e.what();
  }
  result.status = status_of(code);
  result.fatal = code == nlopt::INVALID_ARGS || code == nlopt::OUT_OF_MEMORY ||
                 (code == nlopt::FAILURE && objective.evaluations() == evals_before);
  if (!data.error.empty()) {  // our objective threw: a failure, not a user stop
    result.status = NloptStatus::kFailure;
    result.fatal = true;
    msg << "the objective threw: " << data.error;
  } else {
    msg << result_name(code);
    if (!exception_text.empty()) msg << " (" << exception_text << ")";
    if (data.stopped) msg << ", stop requested";
  }
  result.evaluations = objective.evaluations() - evals_before;
  msg << " after " << result.evaluations << " evaluations";
  // The best finite point evaluated; NLopt's own x is the same for most
  // algorithms, but not after every exception.
  if (objective.has_best()) {
    objective.params() = objective.best_params();
    result.value = objective.best_value();
  } else {
    objective.params() = start;
    result.value = HUGE_VAL;
    // Whatever NLopt said (LD_LBFGS reports success on a NaN start), there
    // is no point to continue from.
    result.status = NloptStatus::kFailure;
    result.fatal = true;
    msg << "; no finite objective value";
  }
  result.message = msg.str();
  return result;
}

template NloptRunResult run_nlopt<float>(NloptObjective<float>&, const NloptOptions&, double,
                                         const std::atomic<bool>*);
template NloptRunResult run_nlopt<double>(NloptObjective<double>&, const NloptOptions&, double,
                                          const std::atomic<bool>*);

namespace {

TrainTermination termination_of(const NloptRunResult& r) {
  switch (r.status) {
    case NloptStatus::kSuccess:
    case NloptStatus::kStopvalReached:
      return TrainTermination::kConverged;
    case NloptStatus::kFtolReached:
      return TrainTermination::kConvergedFtol;
    case NloptStatus::kXtolReached:
      return TrainTermination::kConvergedXtol;
    case NloptStatus::kMaxEvaluations:
      return TrainTermination::kMaxEvaluations;
    case NloptStatus::kMaxTime:
      return TrainTermination::kMaxTime;
    case NloptStatus::kRoundoffLimited:
      return TrainTermination::kRoundoffLimited;
    case NloptStatus::kForcedStop:
      return TrainTermination::kForcedStop;
    case NloptStatus::kFailure:
      return r.fatal ? TrainTermination::kFailure : TrainTermination::kNoProgress;
  }
  return TrainTermination::kFailure;
}

}  // namespace

NloptOptimizer::NloptOptimizer(const NloptOptions& options, Eigen::Index num_params, int sub_batch)
    : options_(options), sub_batch_(sub_batch), sub_grad_(num_params) {
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument(why);
  check_nlopt_size(options.algorithm, num_params);
  if (sub_batch < 1) {
    throw std::invalid_argument("batch: must be >= 1, got " + std::to_string(sub_batch));
  }
}

std::string NloptOptimizer::name() const {
  return std::string("nlopt:") + nlopt_algorithm_name(options_.algorithm);
}

void NloptOptimizer::load_state(const OptimizerState& state) {
  if (!state.tensors.empty() || !state.values.empty()) {
    throw std::invalid_argument("nlopt state: expected none (NLopt keeps no state between rounds)");
  }
}

EpochOutcome NloptOptimizer::run_epoch(TrainingObjective& objective, const EpochControl& c) {
  const Eigen::Index N = objective.num_samples();
  if (N < 1) throw std::invalid_argument("nlopt: the training split is empty");
  const Eigen::Index chunk = options_.batch == 0 ? N : std::min<Eigen::Index>(options_.batch, N);
  if (static_cast<Eigen::Index>(order_.size()) != N || order_seed_ != c.seed) {
    order_.resize(static_cast<std::size_t>(N));
    std::iota(order_.begin(), order_.end(), 0);
    Rng order_rng(stream_seed(c.seed, StreamDomain::kNloptShuffle));
    shuffle(order_rng, order_.data(), N);
    order_seed_ = c.seed;
  }
  rows_.resize(static_cast<std::size_t>(chunk));
  const std::int64_t round = c.phase_epoch;
  for (Eigen::Index r = 0; r < chunk; ++r) rows_[r] = order_[(round * chunk + r) % N];
  // Sub-batches of at least 4096 rows: GEMM efficiency, bounded memory.
  const Eigen::Index sub = std::min<Eigen::Index>(chunk, std::max<Eigen::Index>(sub_batch_, 4096));
  // The same noise at every evaluation of the round (sub-batch i of round r:
  // stream (r, first row)), so its objective is deterministic.
  const std::uint64_t noise =
      stream_seed(c.seed, StreamDomain::kNloptNoise, static_cast<std::uint64_t>(round));
  NloptObjective<float> f(objective.params(), [&](float* g) {
    double total = 0;
    for (Eigen::Index start = 0; start < chunk; start += sub) {
      const Eigen::Index b = std::min<Eigen::Index>(sub, chunk - start);
      if (g) sub_grad_.setZero();
      const double loss = objective.loss(rows_.data() + start, b,
                                         derive_seed(noise, static_cast<std::uint64_t>(start)),
                                         c.step, true, g ? sub_grad_.data() : nullptr);
      const double w = double(b) / double(chunk);
      total += w * loss;
      if (g) Eigen::Map<Vec<float>>(g, sub_grad_.size()) += static_cast<float>(w) * sub_grad_;
    }
    return total;
  });
  const NloptRunResult result = run_nlopt(f, options_, c.seconds_left, c.stop);
  EpochOutcome out;
  out.end = termination_of(result);
  out.complete = out.end != TrainTermination::kForcedStop && out.end != TrainTermination::kFailure;
  out.train_loss = result.value;
  out.steps = result.evaluations;
  out.samples = result.evaluations * chunk;
  out.message = result.message;
  return out;
}

}  // namespace innik
