#include "innik/nn/inn_batch.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace innik {
namespace {

constexpr Eigen::Index kChunk = 4096;  // rows per INN pass

}  // namespace

RowMatrixXd invert_poses(const Inn<float>& inn, const RowMatrixXd& poses, const RowMatrixXd& z,
                         int samples_per_pose) {
  const int n = inn.dim(), m = static_cast<int>(poses.cols()), d = n - m;
  const Eigen::Index rows = poses.rows() * samples_per_pose;
  if (samples_per_pose < 1 || z.rows() != rows || z.cols() != d) {
    throw std::invalid_argument("z: expected " + std::to_string(rows) + "×" + std::to_string(d) +
                                " latents");
  }
  RowMatrixXd out(rows, n);
  Inn<float>::Workspace ws;
  RowMat<float> in, res;
  for (Eigen::Index start = 0; start < rows; start += kChunk) {
    const Eigen::Index b = std::min(kChunk, rows - start);
    in.resize(b, n);
    res.resize(b, n);
    for (Eigen::Index r = 0; r < b; ++r) {
      in.row(r).head(m) = poses.row((start + r) / samples_per_pose).cast<float>();
      in.row(r).tail(d) = z.row(start + r).cast<float>();
    }
    inn.inverse(in, res, ws);
    out.middleRows(start, b) = res.cast<double>();
  }
  return out;
}

RowMatrixXd forward_inn(const Inn<float>& inn, const RowMatrixXd& thetas) {
  const int n = inn.dim();
  if (thetas.cols() != n) throw std::invalid_argument("thetas: wrong number of joints");
  RowMatrixXd out(thetas.rows(), n);
  Inn<float>::Workspace ws;
  RowMat<float> in, res;
  for (Eigen::Index start = 0; start < thetas.rows(); start += kChunk) {
    const Eigen::Index b = std::min(kChunk, thetas.rows() - start);
    in = thetas.middleRows(start, b).cast<float>();
    res.resize(b, n);
    inn.forward(in, res, ws);
    out.middleRows(start, b) = res.cast<double>();
  }
  return out;
}

}  // namespace innik
