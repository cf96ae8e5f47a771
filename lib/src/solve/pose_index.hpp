// Private: a nanoflann k-d tree over the rows of a pose matrix (P×m), shared
// by the lookup baseline (lookup.cpp) and the reference posterior
// (solution_metrics.cpp). nanoflann stays behind the .cpp files.
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nanoflann.hpp>

#include "innik/robot/kinematics.hpp"

namespace innik::detail {

class PoseIndex {
 public:
  // Indexes the rows of poses, which must outlive the index and stay
  // unchanged. Not copyable or movable (the tree points at the adaptor);
  // hold it by unique_ptr. Throws std::invalid_argument naming `what` when
  // there are no rows, no columns, non-finite values, or more rows than a
  // 32-bit index holds.
  PoseIndex(const RowMatrixXd& poses, const char* what)
      : cloud_{&poses},
        tree_(static_cast<int>(checked_cols(poses, what)), cloud_,
              nanoflann::KDTreeSingleIndexAdaptorParams(16)) {}
  PoseIndex(const PoseIndex&) = delete;
  PoseIndex& operator=(const PoseIndex&) = delete;

  Eigen::Index size() const { return cloud_.poses->rows(); }
  // Bytes the tree holds (its nodes and index array), the poses not counted.
  // nanoflann's usedMemory only reads, but takes the tree by reference.
  std::size_t memory_bytes() const {
    Tree& tree = const_cast<Tree&>(tree_);
    return tree.usedMemory(tree);
  }

  // The k nearest rows to query (m values), nearest first: their indices and
  // squared Euclidean distances (k entries each, k <= size()). Thread-safe.
  void nearest(const double* query, int k, std::uint32_t* indices, double* dist_sq) const {
    tree_.knnSearch(query, static_cast<std::size_t>(k), indices, dist_sq);
  }

  // Every row with ‖row − query‖ < radius (strictly), in increasing index
  // order, into *indices (overwritten). Thread-safe.
  void within(const double* query, double radius, std::vector<std::uint32_t>* indices) const {
    std::vector<std::pair<std::uint32_t, double>> found;
    nanoflann::SearchParams params;
    params.sorted = false;
    tree_.radiusSearch(query, radius * radius, found, params);
    indices->clear();
    indices->reserve(found.size());
    for (const auto& f : found) indices->push_back(f.first);
    std::sort(indices->begin(), indices->end());
  }

 private:
  // nanoflann's dataset adaptor over the pose rows.
  struct Cloud {
    const RowMatrixXd* poses;
    std::size_t kdtree_get_point_count() const { return static_cast<std::size_t>(poses->rows()); }
    double kdtree_get_pt(std::size_t i, std::size_t d) const {
      return (*poses)(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(d));
    }
    template <class BBox>
    bool kdtree_get_bbox(BBox&) const {
      return false;  // let nanoflann compute it
    }
  };
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>,
                                                   Cloud, -1, std::uint32_t>;

  static Eigen::Index checked_cols(const RowMatrixXd& poses, const char* what) {
    if (poses.rows() < 1 || poses.cols() < 1) {
      throw std::invalid_argument(std::string(what) + ": no poses to index (" +
                                  std::to_string(poses.rows()) + "×" +
                                  std::to_string(poses.cols()) + ")");
    }
    if (poses.rows() > static_cast<Eigen::Index>(std::numeric_limits<std::uint32_t>::max())) {
      throw std::invalid_argument(std::string(what) + ": at most 2^32 − 1 poses, got " +
                                  std::to_string(poses.rows()));
    }
    if (!poses.allFinite()) {
      throw std::invalid_argument(std::string(what) + ": poses must be finite");
    }
    return poses.cols();
  }

  Cloud cloud_;
  Tree tree_;
};

}  // namespace innik::detail
