// A toy TrainingObjective for optimiser tests: row r of N holds a target
// c_r; the loss over some rows is the mean of ½‖p − c_r‖². It records what
// the optimiser asked for.
#pragma once

#include <cmath>
#include <cstdint>

#include "innik/train/optim.hpp"

namespace innik::testing {

class RowQuadratic final : public TrainingObjective {
 public:
  RowQuadratic(int dim, Eigen::Index rows) : p_(Vec<float>::Zero(dim)), c_(rows, dim) {
    for (Eigen::Index r = 0; r < rows; ++r) {
      for (int j = 0; j < dim; ++j) c_(r, j) = std::sin(0.37 * double(r) + j);
    }
  }
  Vec<float>& params() override { return p_; }
  Eigen::Index num_samples() const override { return c_.rows(); }
  double loss(const std::int64_t* rows, Eigen::Index count, std::uint64_t, std::int64_t, bool exact,
              float* grad) override {
    ++calls;
    any_exact = any_exact || exact;
    double sum = 0;
    for (Eigen::Index k = 0; k < count; ++k) {
      for (Eigen::Index j = 0; j < p_.size(); ++j) {
        const double e = double(p_[j]) - c_(rows[k], j);
        sum += 0.5 * e * e / double(count);
        if (grad) grad[j] += float(e / double(count));
      }
    }
    return sum;
  }
  // The minimiser over all rows: their mean.
  Eigen::VectorXd minimiser() const { return c_.colwise().mean().transpose(); }
  int calls = 0;
  bool any_exact = false;

 private:
  Vec<float> p_;
  Eigen::MatrixXd c_;
};

}  // namespace innik::testing
