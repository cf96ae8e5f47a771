#include "innik/solve/lookup_ik.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "innik/core/random_streams.hpp"
#include "innik/robot/prior.hpp"
#include "solve/checks.hpp"
#include "solve/pose_index.hpp"

namespace innik {

bool PoseTableOptions::is_valid(std::string* why) const {
  std::ostringstream msg;
  if (rows < 1 || rows > static_cast<std::int64_t>(std::numeric_limits<std::uint32_t>::max())) {
    msg << "rows: must be in [1, 2^32 - 1], got " << rows;
  } else if (!(length >= 0) || !std::isfinite(length)) {
    msg << "length: must be finite and >= 0 (0: the robot's reach), got " << length;
  } else if (starts_per_k < 1) {
    msg << "starts_per_k: must be >= 1, got " << starts_per_k;
  } else {
    return true;
  }
  if (why) *why = msg.str();
  return false;
}

// ---------------------------------------------------------------- PoseTable

struct PoseTable::Impl {
  std::shared_ptr<const Robot> robot;
  PoseTableOptions options;
  double length = 1;
  RowMatrixXd theta, features;
  std::unique_ptr<detail::PoseIndex> index;

  // Scaled features of pose (pose_dim values) into out (feature dim).
  void scaled_features(const double* pose, double* out) const {
    robot->pose_features(pose, out);
    const int positions = std::min(3, robot->pose_feature_dim());
    for (int i = 0; i < positions; ++i) out[i] /= length;
  }
};

PoseTable::PoseTable(std::shared_ptr<const Robot> robot, const PoseTableOptions& options)
    : impl_(std::make_unique<Impl>()) {
  if (!robot) throw std::invalid_argument("robot: is null");
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument(why);
  Impl& m = *impl_;
  m.robot = std::move(robot);
  m.options = options;
  m.length = options.length > 0 ? options.length : m.robot->reach();
  if (!(m.length > 0) || !std::isfinite(m.length)) {
    throw std::invalid_argument("robot: its reach (" + std::to_string(m.length) +
                                ") cannot scale the table; give length");
  }
  const int n = m.robot->dof(), f = m.robot->pose_feature_dim();
  const auto rows = static_cast<Eigen::Index>(options.rows);
  // The robot's prior: uniform within its limits (one turn where unbounded).
  const JointPrior prior = JointPrior::uniform(m.robot->lower_limits(), m.robot->upper_limits());
  Rng rng(stream_seed(options.seed, StreamDomain::kLookupTable));
  m.theta.resize(rows, n);
  m.features.resize(rows, f);
  Eigen::VectorXd pose(m.robot->pose_dim());
  for (Eigen::Index i = 0; i < rows; ++i) {
    prior.sample(rng, m.theta.row(i).data());
    m.robot->evaluate(m.theta.row(i).data(), pose.data(), nullptr);
    m.scaled_features(pose.data(), m.features.row(i).data());
  }
  m.index = std::make_unique<detail::PoseIndex>(m.features, "robot");
}

PoseTable::~PoseTable() = default;
PoseTable::PoseTable(PoseTable&&) noexcept = default;
PoseTable& PoseTable::operator=(PoseTable&&) noexcept = default;

Eigen::VectorXd PoseTable::features(const Eigen::VectorXd& pose) const {
  detail::check_pose(pose, impl_->robot->pose_dim());
  Eigen::VectorXd out(impl_->robot->pose_feature_dim());
  impl_->scaled_features(pose.data(), out.data());
  return out;
}

std::vector<std::int64_t> PoseTable::nearest(const Eigen::VectorXd& pose, int k) const {
  const Eigen::VectorXd query = features(pose);
  detail::check_k(k, size(), "the table's size");
  std::vector<std::uint32_t> idx(static_cast<std::size_t>(k));
  std::vector<double> dist_sq(static_cast<std::size_t>(k));
  impl_->index->nearest(query.data(), k, idx.data(), dist_sq.data());
  return std::vector<std::int64_t>(idx.begin(), idx.end());
}

const Robot& PoseTable::robot() const { return *impl_->robot; }
std::int64_t PoseTable::size() const { return impl_->theta.rows(); }
double PoseTable::length() const { return impl_->length; }
const PoseTableOptions& PoseTable::options() const { return impl_->options; }
const RowMatrixXd& PoseTable::theta() const { return impl_->theta; }
const RowMatrixXd& PoseTable::table_features() const { return impl_->features; }

std::size_t PoseTable::memory_bytes() const {
  const auto doubles = impl_->theta.size() + impl_->features.size();
  return static_cast<std::size_t>(doubles) * sizeof(double) + impl_->index->memory_bytes();
}

// ---------------------------------------------------------------- LookupIk

namespace {

class LookupIk final : public LocalIk {
 public:
  // robot is local's (shared so that the table may hold it).
  LookupIk(std::unique_ptr<LocalIk> local, std::shared_ptr<const Robot> robot,
           const PoseTableOptions& options)
      : local_(std::move(local)), table_(std::move(robot), options) {}

  // "lookup" with the fast bounded LM; "lookup+<method>" with another.
  std::string name() const override {
    const std::string inner = local_->name();
    return inner == "bounded-lm" ? "lookup" : "lookup+" + inner;
  }
  const Robot& robot() const override { return local_->robot(); }
  LocalRun run(const double* target, const double* start, double* theta) const override {
    return local_->run(target, start, theta);
  }
  std::vector<Eigen::VectorXd> preferred_starts(const double* target, int k) const override {
    const Robot& r = robot();
    const std::int64_t want =
        static_cast<std::int64_t>(table_.options().starts_per_k) * std::max(1, k);
    const int count = static_cast<int>(std::min<std::int64_t>(want, table_.size()));
    const Eigen::VectorXd pose = Eigen::Map<const Eigen::VectorXd>(target, r.pose_dim());
    std::vector<Eigen::VectorXd> starts;
    starts.reserve(static_cast<std::size_t>(count));
    for (std::int64_t row : table_.nearest(pose, count)) {
      starts.push_back(table_.theta().row(row).transpose());
    }
    return starts;
  }
  const PoseTable& table() const { return table_; }

 private:
  std::unique_ptr<LocalIk> local_;
  PoseTable table_;
};

}  // namespace

std::unique_ptr<LocalIk> make_lookup_ik(std::shared_ptr<const Robot> robot, double tolerance,
                                        const PoseTableOptions& options, int max_iterations) {
  if (!robot) throw std::invalid_argument("robot: is null");
  // The cheap checks (tolerance, iterations) run before the table is built.
  auto lm = make_bounded_lm_ik(robot, tolerance, max_iterations);
  return std::make_unique<LookupIk>(std::move(lm), std::move(robot), options);
}

std::unique_ptr<LocalIk> make_lookup_ik(std::unique_ptr<LocalIk> local,
                                        const PoseTableOptions& options) {
  if (!local) throw std::invalid_argument("local: is null");
  // The table needs a shared_ptr; it does not outlive local, which owns the
  // robot's lifetime for the caller (a non-owning alias).
  std::shared_ptr<const Robot> robot(std::shared_ptr<const Robot>{}, &local->robot());
  return std::make_unique<LookupIk>(std::move(local), std::move(robot), options);
}

const PoseTable* lookup_table(const LocalIk& local) {
  const auto* lookup = dynamic_cast<const LookupIk*>(&local);
  return lookup ? &lookup->table() : nullptr;
}

}  // namespace innik
