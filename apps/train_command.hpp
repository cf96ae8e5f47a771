// innik train's core, shared with innik reproduce.
#pragma once

#include <cstdint>
#include <string>

#include "robot_option.hpp"

namespace innik::cli {

// Every option of innik train (see its --help).
struct TrainArgs {
  int dof = 4;        // the paper's planar arm, unless robot.urdf is given
  RobotArgs robot;    // --robot FILE (a URDF chain), --base, --tip, --position-only
  std::string prior;  // uniform or gaussian; empty: the robot's default
  std::string method = "expost";
  int hidden = 512, blocks = 6, hidden_layers = 2;
  int width = 0;  // ex-post: the network's width (0: expost_width of the robot)
  double clamp = 2.0;
  int epochs = 10, batch = 500;
  double lr = 1e-3;
  std::string schedule = "cosine";
  std::int64_t warmup = 0;
  double clip = 0, weight_decay = 0, max_seconds = 0;
  double w_supervised = -1, w_latent = -1, w_rec = -1, w_logdet = -1, w_cycle = -1;  // -1: method's
  std::int64_t samples = std::int64_t{1} << 20;
  std::uint64_t seed = 0;
  int threads = 1;
  std::string density;  // default: gaussian, standard-normal for bidirectional
  double w_forward = -1, w_mmd_latent = -1, w_mmd_backward = -1;
  std::int64_t mmd_ramp = -1;
  std::string out, checkpoint, resume, data_cache;
  double checkpoint_minutes = 10;
  bool json = false, quiet = false;
  // How to continue an interrupted run, in its messages (default:
  // "continue with --resume CHECKPOINT"; reproduce has its own).
  std::string continue_hint;
  // adam, nlopt:ALGORITHM (lbfgs, mma, ccsaq, tnewton, var2, slsqp) or
  // adam+nlopt:ALGORITHM; NLopt's rounds, samples and evaluations per round.
  std::string optimizer = "adam";
  std::int64_t nlopt_batch = 20000;
  int nlopt_maxeval = 100, nlopt_rounds = 5;
  // --method conditional: SoftFlow's s_max (0: off), resampling ∝ 1/p̂(x)
  // with its weight-ratio cap, the padding noise, new rows every epoch.
  double softflow = 0;
  bool resample = false, fresh_data = false;
  double resample_cap = 100, pad_std = 0.01;
};

// Trains and writes a.out (see innik train --help); exits with status 130
// when interrupted (after checkpointing), throws on errors.
void run_train(const TrainArgs& a);

}  // namespace innik::cli
