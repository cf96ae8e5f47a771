// The network's matrix types: row-major batches (B×features) and Refs that
// bind to them, to their blocks and to maps of the flat parameter vector.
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

}  // namespace innik
