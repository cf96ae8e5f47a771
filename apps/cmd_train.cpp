// innik train: options to TrainModelOptions, progress lines, Ctrl-C, the
// model file; train_model (the library) does the work.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "common.hpp"
#include "innik/train/recipe.hpp"
#include "innik/train/train_model.hpp"
#include "memory.hpp"
#include "train_command.hpp"
#include "train_conditional.hpp"

namespace innik::cli {
namespace {

std::string format_seconds(double s) {
  char buf[32];
  if (s < 0) return "?";
  if (s < 120)
    std::snprintf(buf, sizeof buf, "%.0fs", s);
  else if (s < 7200)
    std::snprintf(buf, sizeof buf, "%.1fm", s / 60);
  else
    std::snprintf(buf, sizeof buf, "%.1fh", s / 3600);
  return buf;
}

// Every file the run will write, checked before any work: none replaces a
// device or one of the run's inputs, every name fits, and an interrupted
// run's checkpoint is never deleted by a fresh run.
void check_train_paths(const TrainArgs& a, const std::string& checkpoint) {
  check_output_path(
      "--out", a.out,
      {{"--resume", a.resume}, {"--data-cache", a.data_cache}, {"--checkpoint", checkpoint}});
  check_output_path("--checkpoint", checkpoint, {{"--data-cache", a.data_cache}});
  if (!a.data_cache.empty())
    check_output_path("--data-cache", a.data_cache, {{"--resume", a.resume}});
  std::error_code ec;
  if (std::filesystem::exists(checkpoint, ec) &&
      (a.resume.empty() || !std::filesystem::equivalent(checkpoint, a.resume, ec))) {
    throw std::invalid_argument("--checkpoint: " + checkpoint +
                                " exists (an unfinished run?): continue it with --resume " +
                                checkpoint + ", or delete it to start afresh");
  }
}

// The library's field names in its refusals, as innik train's options.
std::string as_option(const std::string& message) {
  static const std::pair<const char*, const char*> kFlags[] = {
      {"recipe:", "--method:"},
      {"optimizer:", "--optimizer:"},
      {"density:", "--density:"},
      {"width:", "--width:"},
      {"softflow:", "--softflow:"},
      {"resample_cap:", "--resample-cap:"},
      {"samples:", "--samples:"},
      {"fresh_data: cannot be combined with resample",
       "--fresh-data: cannot be combined with --resample"}};
  for (const auto& [field, flag] : kFlags) {
    const std::string f = field;
    if (message.rfind(f, 0) == 0) return flag + message.substr(f.size());
  }
  return message;
}

// f(), its refusal naming the options.
template <class F>
auto with_option_names(F f) {
  try {
    return f();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(as_option(e.what()));
  }
}

// What --method and the other flags describe (paths and stop flag aside).
// Over 80 lines: one statement per option.
TrainModelOptions model_options(const TrainArgs& a) {
  TrainModelOptions m;
  m.recipe = a.method;
  TrainOptions& o = m.train;
  o = recipe_train_options(a.method);
  if (a.method == "bidirectional") {
    if (a.w_forward >= 0) o.bidirectional.w_forward = a.w_forward;
    if (a.w_mmd_latent >= 0) o.bidirectional.w_latent = a.w_mmd_latent;
    if (a.w_mmd_backward >= 0) o.bidirectional.w_backward = a.w_mmd_backward;
    if (a.w_rec >= 0) o.bidirectional.w_reconstruction = a.w_rec;
    o.mmd_ramp_steps = a.mmd_ramp;
  }
  if (a.w_supervised >= 0) o.weights.supervised = a.w_supervised;
  if (a.w_latent >= 0) o.weights.latent = a.w_latent;
  if (a.w_rec >= 0) o.weights.reconstruction = a.w_rec;
  if (a.w_logdet >= 0) o.weights.log_det = a.w_logdet;
  if (a.w_cycle >= 0) o.weights.cycle = a.w_cycle;
  o.epochs = a.epochs;
  o.batch = a.batch;
  o.max_seconds = a.max_seconds;
  o.schedule.kind = lr_schedule_from_name(a.schedule);
  o.schedule.lr = a.lr;
  o.schedule.warmup_steps = a.warmup;
  o.adam.clip_norm = a.clip;
  o.adam.weight_decay = a.weight_decay;
  o.seed = a.seed;
  o.threads = a.threads;
  set_optimizer_spec(a.optimizer, o);
  o.nlopt.batch = a.nlopt_batch;
  o.nlopt.max_evaluations = a.nlopt_maxeval;
  o.nlopt_rounds = a.nlopt_rounds;
  o.checkpoint_path = a.checkpoint.empty() ? a.out + ".ckpt" : a.checkpoint;
  o.checkpoint_minutes = a.checkpoint_minutes;
  o.resume_from = a.resume;
  m.prior = a.prior;
  m.samples = a.samples;
  m.seed = a.seed;
  m.data_cache = a.data_cache;
  m.width = a.width;
  m.hidden = a.hidden;
  m.blocks = a.blocks;
  m.hidden_layers = a.hidden_layers;
  m.clamp = a.clamp;
  m.density = a.density;
  m.softflow = a.softflow;
  m.resample = a.resample;
  m.fresh_data = a.fresh_data;
  m.resample_cap = a.resample_cap;
  m.pad_std = a.pad_std;
  return m;
}

// Stopped or failed runs end here: exit 130 after a stop, one error line
// otherwise, each with the checkpoint to continue from.
void check_finished(const TrainSummary& summary, const TrainArgs& a) {
  const bool stopped = summary.termination == TrainTermination::kStopped ||
                       summary.termination == TrainTermination::kForcedStop;
  // NLopt's failure with rounds done leaves usable weights (the best point
  // found): the model is written and the failure named in its summary.
  const bool failed = summary.termination == TrainTermination::kFailure && summary.history.empty();
  if (summary.termination == TrainTermination::kFailure && !failed && !a.quiet) {
    std::fprintf(stderr, "innik: warning: %s\n", summary.brief_report().c_str());
  }
  const std::string resume_hint =
      summary.checkpoint.empty()
          ? std::string()
          : "; checkpoint " + summary.checkpoint + " (" +
                (a.continue_hint.empty() ? "continue with --resume " + summary.checkpoint
                                         : a.continue_hint) +
                ")";
  if (stopped) {
    std::fprintf(stderr, "innik: training %s: %s%s\n", train_termination_name(summary.termination),
                 summary.brief_report().c_str(), resume_hint.c_str());
    throw ExitStatus(130);
  }
  if (failed || summary.termination == TrainTermination::kNonFinite) {
    // One error, one line: main() prints it.
    throw std::runtime_error(std::string("training ") + (failed ? "failed: " : "diverged: ") +
                             summary.message + resume_hint);
  }
}

}  // namespace

void write_trained_model(const TrainArgs& a, const TrainedModel& trained,
                         const std::string& checkpoint) {
  save_model(a.out, *trained.model);
  const TrainSummary& summary = trained.summary;
  if (summary.termination == TrainTermination::kTimeBudget) {
    // A budget-capped run can go on: keep its checkpoint.
    if (!a.quiet) {
      std::fprintf(stderr, "innik: time budget reached; continue with --resume %s\n",
                   checkpoint.c_str());
    }
  } else {
    std::remove(checkpoint.c_str());  // the model supersedes it
  }
  if (a.json) {
    std::cout << nlohmann::json::parse(trained.model->provenance().summary_json).dump(2) << "\n";
  } else if (!a.quiet) {
    std::fprintf(stderr, "%s\nwrote %s\n", summary.brief_report().c_str(), a.out.c_str());
  }
}

void run_train(const TrainArgs& a) {
  if (a.out.empty()) throw std::invalid_argument("--out: a model file name is required");
  const std::shared_ptr<const Robot> robot = load_robot_or_paper_arm(a.robot, a.dof);
  robot_prior(a.prior, *robot);  // refused naming --prior; train_model draws from it
  TrainModelOptions m = with_option_names([&] { return model_options(a); });
  check_train_paths(a, m.train.checkpoint_path);
  check_memory("--samples " + std::to_string(a.samples),
               dataset_bytes(a.samples, robot->dof(), robot->pose_dim()));
  // Every refusal before any work.
  const TrainPlan plan = with_option_names([&] { return plan_training(*robot, m); });
  if (a.method == "conditional") return run_train_conditional(a, robot, std::move(m));

  m.on_start = [&](const TrainPlan& p) {
    if (!a.quiet) {
      std::fprintf(stderr,
                   "training %s on %s with %s: width %d, %lld parameters, %lld training samples, "
                   "%d epochs (NLopt: one per round)\n",
                   a.method.c_str(), robot->id().c_str(), a.optimizer.c_str(), p.width,
                   static_cast<long long>(p.parameters), static_cast<long long>(p.training_samples),
                   p.epochs);
    }
    install_interrupt_handlers();
  };
  m.train.stop = &interrupted();
  const TrainedModel trained = train_model(robot, m, [&](const EpochReport& r) {
    if (!a.quiet) {
      std::fprintf(stderr,
                   "epoch %3d/%d  loss %.5f  val %.5f  val RMSE %.4f  lr %.2e  %.0f samples/s  "
                   "%s  ETA %s\n",
                   r.epoch, plan.epochs, r.train_loss, r.val_loss, r.val_rmse, r.lr,
                   r.samples_per_second, format_seconds(r.seconds).c_str(),
                   format_seconds(r.eta_seconds).c_str());
    }
    return true;
  });
  restore_interrupt_handlers();  // past this point Ctrl-C ends the process
  check_finished(trained.summary, a);
  if (!trained.density_notice.empty() && !a.quiet) {
    std::fprintf(stderr, "innik: %s\n", trained.density_notice.c_str());
  }
  write_trained_model(a, trained, m.train.checkpoint_path);
}

// Over 80 lines: innik train's option list, one statement per option.
void add_train_command(CLI::App& app) {
  auto a = std::make_shared<TrainArgs>();
  CLI::App* cmd = app.add_subcommand("train", "Train an INN and fit its ex-post latent density");
  auto* dof = cmd->add_option("--dof", a->dof, "Joints of the paper's planar arm")
                  ->check(CLI::Range(2, 64));
  add_robot_options(cmd, &a->robot, false);
  dof->excludes(cmd->get_option("--robot"));
  cmd->add_option("--prior", a->prior,
                  "Joint prior: uniform (within the limits; default with --robot) or gaussian "
                  "(the paper's N(0, 0.5^2), default for planar arms)");
  cmd->add_option("--method", a->method,
                  "expost (L_s + L_r + reconstruction + inverse consistency, the variant "
                  "that works), expost-literal (the paper's INN 2: L_s + L_r) or "
                  "bidirectional (INN 1: Ardizzone et al.'s MMD training) or conditional "
                  "(a conditional INN trained by maximum likelihood, docs/conditional.md)");
  cmd->add_option("--softflow", a->softflow,
                  "conditional: SoftFlow noise s ~ U(0, S) on the joints, given to the subnets "
                  "(0: off)");
  cmd->add_flag("--resample", a->resample,
                "conditional: train on poses resampled by 1/density (even workspace coverage)");
  cmd->add_flag("--fresh-data", a->fresh_data,
                "conditional: draw new joint configurations from the prior every epoch "
                "(as many as --samples leaves for training) instead of cycling one dataset");
  cmd->add_option("--resample-cap", a->resample_cap,
                  "conditional: largest weight ratio of --resample (default 100)");
  cmd->add_option("--pad-std", a->pad_std,
                  "conditional: std of the noise in the padding dimensions (default 0.01)");
  cmd->add_option("--width", a->width,
                  "ex-post: the network's width, joints plus zero padding (default: pose "
                  "features + the solution set's dimension, at least the joints)")
      ->check(CLI::Range(1, 64));
  cmd->add_option("--hidden", a->hidden, "Units per hidden layer of each subnet")
      ->check(CLI::Range(1, 8192));
  cmd->add_option("--blocks", a->blocks, "Coupling blocks")->check(CLI::Range(1, 64));
  cmd->add_option("--hidden-layers", a->hidden_layers, "Hidden layers per subnet")
      ->check(CLI::Range(0, 16));
  cmd->add_option("--clamp", a->clamp, "Soft clamp c of the log-scales");
  cmd->add_option("--epochs", a->epochs, "Epochs (Adam)")->check(CLI::Range(1, 1000000));
  cmd->add_option("--batch", a->batch, "Minibatch size")->check(CLI::Range(1, 1 << 20));
  cmd->add_option("--lr", a->lr, "Peak learning rate (Adam)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--schedule", a->schedule, "constant, step or cosine");
  cmd->add_option("--warmup", a->warmup, "Linear warm-up steps")->check(CLI::NonNegativeNumber);
  cmd->add_option("--clip", a->clip, "Clip the gradient norm to this (0: off)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--weight-decay", a->weight_decay, "Decoupled weight decay")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--max-seconds", a->max_seconds, "Stop after this wall time (0: no limit)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--w-supervised", a->w_supervised, "Weight of L_s (default: method's)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--w-latent", a->w_latent, "Weight of L_r (default: method's)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--w-rec", a->w_rec, "Weight of the reconstruction loss (default: method's)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--w-logdet", a->w_logdet, "Weight of (log det J)^2 (default 0)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--w-cycle", a->w_cycle,
                  "Weight of the inverse-consistency loss |f(g^-1([x, z_other])) - x|^2 "
                  "(default: method's)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--samples", a->samples, "Dataset size (paper: 2^20)")
      ->check(CLI::Range(std::int64_t{1000}, std::int64_t{1} << 31));
  cmd->add_option("--seed", a->seed, "Seed of the dataset, the weights and the shuffling")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--threads", a->threads, "Threads (1 gives bit-identical runs)")
      ->check(CLI::Range(1, 256));
  cmd->add_option("--density", a->density,
                  "Latent density stored in the model: gaussian (ex-post, the paper's INN 2), "
                  "conditional-gaussian, gmm[:K], conditional-gmm[:K] (EM mixtures on 65536 "
                  "training latents, K by BIC over 1..10 unless given), standard-normal "
                  "(default for bidirectional: INN 1)");
  cmd->add_option("--w-forward", a->w_forward, "bidirectional: weight of L_y (default 5)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--w-mmd-latent", a->w_mmd_latent, "bidirectional: weight of L_z (default 300)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--w-mmd-backward", a->w_mmd_backward,
                  "bidirectional: weight of L_x (default 300)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--mmd-ramp", a->mmd_ramp,
                  "bidirectional: steps over which the MMD terms ramp up (-1: a quarter of "
                  "training, 0: none)")
      ->check(CLI::Range(std::int64_t{-1}, std::numeric_limits<std::int64_t>::max()));
  cmd->add_option("--out", a->out, "Model file to write")->required();
  cmd->add_option("--checkpoint", a->checkpoint, "Checkpoint file (default: OUT.ckpt)");
  cmd->add_option("--checkpoint-minutes", a->checkpoint_minutes, "Minutes between checkpoints");
  cmd->add_option("--resume", a->resume, "Continue from this checkpoint")->check(CLI::ExistingFile);
  cmd->add_option("--data-cache", a->data_cache, "Cache the dataset in this file");
  cmd->add_option("--optimizer", a->optimizer,
                  "adam, nlopt:ALG or adam+nlopt:ALG (Adam for --epochs, then NLopt), ALG one "
                  "of lbfgs, mma, ccsaq, tnewton, var2, slsqp (small nets only)");
  cmd->add_option("--nlopt-batch", a->nlopt_batch,
                  "NLopt: training samples per outer round (0: the whole training set)")
      ->check(CLI::Range(std::int64_t{0}, std::int64_t{1} << 31));
  cmd->add_option("--nlopt-maxeval", a->nlopt_maxeval,
                  "NLopt: objective evaluations per round (0: no limit)")
      ->check(CLI::Range(0, 100000000));
  cmd->add_option("--nlopt-rounds", a->nlopt_rounds, "NLopt: outer rounds (one epoch each)")
      ->check(CLI::Range(1, 1000000));
  cmd->add_flag("--json", a->json, "Print the training summary as JSON");
  cmd->add_flag("--quiet", a->quiet, "No progress lines");
  cmd->callback([a] { run_train(*a); });
}

}  // namespace innik::cli
