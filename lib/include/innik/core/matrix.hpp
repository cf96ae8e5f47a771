// The matrix aliases every stage shares (the one home for them).
//
// Batches are matrices of row vectors: B items of n values are B×n,
// row-major, so one item is one contiguous row.
#pragma once

#include <type_traits>

#include <Eigen/Core>

namespace innik {

template <typename T>
using RowMat = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
template <typename T>
using Vec = Eigen::Matrix<T, Eigen::Dynamic, 1>;
template <typename T>
using RowMatRef = Eigen::Ref<RowMat<T>>;
template <typename T>
using ConstRowMatRef = Eigen::Ref<const RowMat<T>>;
// Blocks convert to Refs only where T is not deduced from them.
template <typename T>
using NoDeduce = typename std::common_type<T>::type;

// Double batches: joint vectors, poses, latents outside the network.
using RowMatrixXd = RowMat<double>;

}  // namespace innik
