#include "services/extractor/descriptor/baselines/shape_histograms.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace radish {
namespace {

// The bin centres in space (see the header).
std::vector<Vec3> BinCentres(HistogramLayout layout) {
  const std::vector<Vec3> directions = SectorDirections(layout.sectors);
  std::vector<Vec3> centres;
  centres.reserve(layout.size());
  for (int s = 0; s < layout.shells; ++s) {
    const double r = (s + 0.5) / layout.shells;
    for (int k = 0; k < layout.sectors; ++k) {
      if (layout.sectors == 1) {
        centres.push_back({r, 0, 0});
      } else if (layout.shells == 1) {
        centres.push_back(directions[k]);
      } else {
        centres.push_back(r * directions[k]);
      }
    }
  }
  return centres;
}

// Index of the direction with the largest dot product (smallest angle),
// the lowest on a tie.
int NearestDirection(const std::vector<Vec3>& directions, const Vec3& p) {
  int best = 0;
  double best_dot = Dot(directions[0], p);
  for (int k = 1; k < static_cast<int>(directions.size()); ++k) {
    const double d = Dot(directions[k], p);
    if (d > best_dot) {
      best_dot = d;
      best = k;
    }
  }
  return best;
}

}  // namespace

std::vector<Vec3> SectorDirections(int count) {
  std::vector<Vec3> out;
  out.reserve(count);
  const double golden_angle = std::numbers::pi * (3 - std::sqrt(5.0));
  for (int i = 0; i < count; ++i) {
    const double z = 1 - (2 * i + 1) / static_cast<double>(count);
    const double rho = std::sqrt(std::max(0.0, 1 - z * z));
    const double phi = golden_angle * i;
    out.push_back({rho * std::cos(phi), rho * std::sin(phi), z});
  }
  return out;
}

absl::StatusOr<std::vector<float>> ShapeHistogram(const Mesh& mesh,
                                                  HistogramLayout layout,
                                                  int64_t samples,
                                                  uint64_t seed) {
  if (layout.shells < 1 || layout.sectors < 1 || samples < 1) {
    return absl::InvalidArgumentError(absl::StrCat(
        "shape histogram: need at least one shell, sector and ", "sample; got ",
        layout.shells, ", ", layout.sectors, ", ", samples));
  }
  absl::StatusOr<SurfaceSampler> sampler = SurfaceSampler::Create(mesh);
  if (!sampler.ok()) return sampler.status();
  const std::vector<Vec3> directions = SectorDirections(layout.sectors);
  std::vector<int64_t> counts(static_cast<size_t>(layout.size()), 0);
  std::mt19937_64 rng(seed);
  for (int64_t i = 0; i < samples; ++i) {
    const Vec3 p = sampler->Sample(rng);
    const double r = Norm(p);
    const int shell =
        std::min(static_cast<int>(r * layout.shells), layout.shells - 1);
    const int sector = (layout.sectors == 1 || r < 1e-12)
                           ? 0
                           : NearestDirection(directions, p);
    ++counts[shell * layout.sectors + sector];
  }
  std::vector<float> histogram(counts.size());
  for (size_t b = 0; b < counts.size(); ++b) {
    histogram[b] = static_cast<float>(static_cast<double>(counts[b]) / samples);
  }
  return histogram;
}

QuadraticFormDistance::QuadraticFormDistance(HistogramLayout layout,
                                             double sigma)
    : n_(layout.size()), a_(static_cast<size_t>(n_) * n_) {
  const std::vector<Vec3> c = BinCentres(layout);
  double d_max = 0;
  for (int i = 0; i < n_; ++i)
    for (int j = 0; j < n_; ++j) d_max = std::max(d_max, Norm(c[i] - c[j]));
  for (int i = 0; i < n_; ++i) {
    for (int j = 0; j < n_; ++j) {
      a_[i * n_ + j] =
          d_max > 0 ? std::exp(-sigma * Norm(c[i] - c[j]) / d_max) : 1.0;
    }
  }
  // The factor F with FᵀF = A, once per layout (the header's Embed).
  const Eigen::Map<const Eigen::MatrixXd> a(a_.data(), n_, n_);  // symmetric
  Eigen::MatrixXd f;
  Eigen::LLT<Eigen::MatrixXd> llt(a);
  if (llt.info() == Eigen::Success) {
    f = llt.matrixU();  // Lᵀ: A = LLᵀ = (Lᵀ)ᵀLᵀ
  } else {
    cholesky_ = false;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(a);
    const Eigen::VectorXd root = eig.eigenvalues().cwiseMax(0.0).cwiseSqrt();
    f = root.asDiagonal() * eig.eigenvectors().transpose();
  }
  factor_.resize(a_.size());
  for (int i = 0; i < n_; ++i)
    for (int j = 0; j < n_; ++j) factor_[i * n_ + j] = f(i, j);
}

std::vector<double> QuadraticFormDistance::Embed(
    std::span<const float> x) const {
  std::vector<double> z(static_cast<size_t>(n_), 0.0);
  for (int i = 0; i < n_; ++i) {
    const double* row = &factor_[static_cast<size_t>(i) * n_];
    double s = 0;
    for (int j = 0; j < n_; ++j) s += row[j] * x[j];
    z[i] = s;
  }
  return z;
}

double QuadraticFormDistance::operator()(std::span<const float> a,
                                         std::span<const float> b) const {
  std::vector<double> diff(static_cast<size_t>(n_));
  for (int i = 0; i < n_; ++i) diff[i] = double{a[i]} - b[i];
  double q = 0;
  for (int i = 0; i < n_; ++i) {
    if (diff[i] == 0) continue;
    const double* row = &a_[static_cast<size_t>(i) * n_];
    double s = 0;
    for (int j = 0; j < n_; ++j) s += row[j] * diff[j];
    q += diff[i] * s;
  }
  // q ≥ 0 in exact arithmetic; rounding can leave a tiny negative.
  return std::sqrt(std::max(0.0, q));
}

}  // namespace radish
