// A dataset as an ex-post network of a PaddedFeatureView (robot/feature_view.hpp)
// trains on it: θ padded with zeros to the width, poses replaced by their
// features. With no padding and features equal to the pose it is a copy.
#pragma once

#include "innik/data/dataset.hpp"
#include "innik/robot/feature_view.hpp"

namespace innik {

// Throws std::invalid_argument naming "set" when its columns are not the
// view's robot's dof and pose_dim.
Dataset feature_dataset(const PaddedFeatureView& view, const Dataset& set);
DataSplits feature_splits(const PaddedFeatureView& view, const DataSplits& splits);

}  // namespace innik
