#include "innik/train/expost.hpp"

#include <algorithm>
#include <stdexcept>

#include "innik/nn/inn_batch.hpp"
#include "innik/robot/ik_error.hpp"

namespace innik {
namespace {

bool is_mixture(DensityKind kind) {
  return kind == DensityKind::kGaussianMixture || kind == DensityKind::kConditionalGaussianMixture;
}

}  // namespace

std::unique_ptr<LatentDensity> fit_expost_density(DensityKind kind, const Inn<float>& inn,
                                                  const Dataset& train, GaussianFitReport* report) {
  ExPostDensitySpec spec;
  spec.kind = kind;
  ExPostFitReport r;
  std::unique_ptr<LatentDensity> density = fit_expost_density(spec, inn, train, &r);
  if (report != nullptr) {
    *report = r.gaussian;
    if (is_mixture(kind)) {
      report->samples = r.mixture.samples;
      report->regularized = r.regularized;
      report->message = r.message;
    }
  }
  return density;
}

ExPostDensitySpec parse_density_spec(const std::string& text) {
  ExPostDensitySpec spec;
  const std::size_t colon = text.find(':');
  const std::string name = text.substr(0, colon);
  try {
    spec.kind = density_kind_from_name(name);
  } catch (const std::invalid_argument&) {
    throw std::invalid_argument("density: unknown '" + text +
                                "' (expected standard-normal, gaussian, conditional-gaussian, "
                                "gmm[:K] or conditional-gmm[:K])");
  }
  if (colon == std::string::npos) return spec;
  const std::string count = text.substr(colon + 1);
  if (!is_mixture(spec.kind)) {
    throw std::invalid_argument("density: '" + text +
                                "': only gmm and conditional-gmm take a component count");
  }
  int k = 0;
  bool ok = !count.empty() && count.size() <= 3;
  for (const char c : count) ok = ok && c >= '0' && c <= '9';
  if (ok) k = std::stoi(count);
  if (!ok || k < 1 || k > kMaxMixtureComponents) {
    throw std::invalid_argument("density: '" + text + "': K must be an integer in 1.." +
                                std::to_string(kMaxMixtureComponents));
  }
  spec.components = k;
  return spec;
}

std::string density_spec_name(const ExPostDensitySpec& spec) {
  std::string name = density_kind_name(spec.kind);
  if (spec.components > 0) name += ":" + std::to_string(spec.components);
  return name;
}

std::unique_ptr<LatentDensity> fit_expost_density(const ExPostDensitySpec& spec,
                                                  const Inn<float>& inn, const Dataset& train,
                                                  ExPostFitReport* report) {
  if (spec.components < 0 || (spec.components > 0 && !is_mixture(spec.kind))) {
    throw std::invalid_argument("spec: components " + std::to_string(spec.components) +
                                " given for density " + density_kind_name(spec.kind) +
                                " (only mixtures take K >= 1; 0 chooses it)");
  }
  if (spec.max_samples < 0) {
    throw std::invalid_argument("spec: max_samples must be >= 0 (0: all), got " +
                                std::to_string(spec.max_samples));
  }
  const int m = static_cast<int>(train.pose.cols()), d = inn.dim() - m;
  if (train.theta.cols() != inn.dim() || d < 1 || train.pose.rows() != train.theta.rows()) {
    throw std::invalid_argument("train: " + std::to_string(train.theta.cols()) + " joints and " +
                                std::to_string(m) + " pose values do not fit an INN of dim " +
                                std::to_string(inn.dim()));
  }
  ExPostFitReport r;
  std::unique_ptr<LatentDensity> density;
  if (spec.kind == DensityKind::kStandardNormal) {
    density = std::make_unique<StandardNormal>(d);
    r.samples = 0;
    r.message = "standard normal: nothing fitted";
  } else {
    const Eigen::Index n = spec.max_samples > 0
                               ? std::min<Eigen::Index>(spec.max_samples, train.size())
                               : train.size();
    const RowMatrixXd z = forward_inn(inn, train.theta.topRows(n)).rightCols(d);
    const RowMatrixXd poses = train.pose.topRows(n);
    r.samples = n;
    switch (spec.kind) {
      case DensityKind::kGaussian:
        density = std::make_unique<Gaussian>(Gaussian::fit(z, {}, &r.gaussian));
        break;
      case DensityKind::kConditionalGaussian:
        density = std::make_unique<ConditionalGaussian>(
            ConditionalGaussian::fit(poses, z, {}, &r.gaussian));
        break;
      case DensityKind::kGaussianMixture:
        density = std::make_unique<GaussianMixture>(
            spec.components > 0 ? GaussianMixture::fit(z, spec.components, spec.mixture, &r.mixture)
                                : GaussianMixture::fit_best(z, spec.mixture, &r.mixture));
        break;
      case DensityKind::kConditionalGaussianMixture:
        density = std::make_unique<ConditionalGaussianMixture>(
            spec.components > 0
                ? ConditionalGaussianMixture::fit(poses, z, spec.components, spec.mixture,
                                                  &r.mixture)
                : ConditionalGaussianMixture::fit_best(poses, z, spec.mixture, &r.mixture));
        break;
      case DensityKind::kStandardNormal:
        break;
    }
    if (is_mixture(spec.kind)) {
      r.regularized = r.mixture.regularized_components > 0;
      r.message = r.mixture.message;
    } else {
      r.regularized = r.gaussian.regularized;
      r.message = r.gaussian.message;
    }
  }
  if (report != nullptr) *report = std::move(r);
  return density;
}

}  // namespace innik
