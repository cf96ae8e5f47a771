#include <cstdio>
#include <cstdlib>

#include "common.hpp"
#include "train_conditional.hpp"

namespace innik::cli {

void run_train_conditional(const TrainArgs& a, const std::shared_ptr<const Robot>& robot,
                           TrainModelOptions m) {
  m.on_start = [&](const TrainPlan& p) {
    if (!a.quiet) {
      std::fprintf(
          stderr,
          "training conditional on %s: width %d, %lld parameters, %lld training samples%s, "
          "%d epochs\n",
          robot->id().c_str(), p.width, static_cast<long long>(p.parameters),
          static_cast<long long>(p.training_samples),
          m.resample     ? " (resampled by 1/density)"
          : m.fresh_data ? " (fresh from the prior every epoch)"
                         : "",
          m.train.epochs);
    }
    install_interrupt_handlers();
  };
  m.train.stop = &interrupted();
  const TrainedModel trained = train_model(robot, m, [&](const EpochReport& r) {
    if (!a.quiet) {
      std::fprintf(stderr,
                   "epoch %3d/%d  NLL %.4f  val NLL %.4f  val RMSE %.4f  lr %.2e  %.0f samples/s  "
                   "%.0fs  ETA %.0fs\n",
                   r.epoch, m.train.epochs, r.train_loss, r.val_loss, r.val_rmse, r.lr,
                   r.samples_per_second, r.seconds, r.eta_seconds);
    }
    return true;
  });
  restore_interrupt_handlers();
  const TrainSummary& summary = trained.summary;
  if (!trained.model) {
    std::fprintf(stderr, "innik: training %s: %s\n", train_termination_name(summary.termination),
                 summary.brief_report().c_str());
    if (!summary.checkpoint.empty()) {
      std::fprintf(stderr, "innik: checkpoint %s; continue with --resume %s\n",
                   summary.checkpoint.c_str(), summary.checkpoint.c_str());
    }
    if (summary.termination == TrainTermination::kStopped) std::exit(130);
    throw std::runtime_error("training diverged: " + summary.message);
  }
  write_trained_model(a, trained, m.train.checkpoint_path);
}

}  // namespace innik::cli
