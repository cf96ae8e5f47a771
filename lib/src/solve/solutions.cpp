#include "innik/solve/solutions.hpp"

#include <cmath>

namespace innik {

int Solutions::num_converged() const {
  int n = 0;
  for (const auto& s : solutions) n += s.converged ? 1 : 0;
  return n;
}

double Solutions::rmse_unrefined() const {
  if (solutions.empty()) return -1;
  double sum = 0;
  for (const auto& s : solutions) sum += s.seed_error * s.seed_error;
  return std::sqrt(sum / solutions.size());
}

double Solutions::rmse_refined() const {
  if (solutions.empty()) return -1;
  double sum = 0;
  for (const auto& s : solutions) sum += s.error * s.error;
  return std::sqrt(sum / solutions.size());
}

}  // namespace innik
