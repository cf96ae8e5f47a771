// The small conditional setting shared by the conditional training, model
// file and radius-band tests: a 4-block, 32-wide conditional network of the
// paper's 4-joint arm, its condition normalised on the tiny training data
// (tiny_training_data.hpp), and the training options they run it with.
#pragma once

#include "innik/train/conditional_train.hpp"
#include "tiny_training_data.hpp"

namespace innik::testing {

// Untrained (θ = z ~ N(0, I) at first); softflow adds the noise condition.
inline ConditionalInn<float> tiny_conditional_net(bool softflow = false) {
  ConditionalInnConfig c;
  c.dof = 4;
  c.dim = 4;
  c.softflow = softflow;
  c.cond_dim = 2 + (softflow ? 1 : 0);
  c.blocks = 4;
  c.hidden = 32;
  c.seed = 3;
  ConditionalInn<float> net(c);
  fit_condition_normalization(net, tiny_robot(), tiny_data().train);
  return net;
}

inline TrainOptions tiny_conditional_options(int epochs) {
  TrainOptions o;
  o.epochs = epochs;
  o.batch = 200;
  o.schedule.lr = 3e-3;
  o.seed = 5;
  o.validation_samples = 2000;
  return o;
}

}  // namespace innik::testing
