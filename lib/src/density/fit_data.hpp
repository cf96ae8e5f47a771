// The check of the samples a latent density is fitted to, shared by the
// Gaussian fits (density.cpp) and the mixture fits (gaussian_mixture.cpp).
#pragma once

#include "innik/core/matrix.hpp"

namespace innik::detail {

// Throws std::invalid_argument naming arg unless data has at least 2 rows,
// at least 1 column and only finite values; `purpose` ends the first
// message ("to fit a covariance").
void check_fit_data(const RowMatrixXd& data, const char* arg, const char* purpose);

}  // namespace innik::detail
