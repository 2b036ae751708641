// The shape histograms' records store z = Lᵀx (A = LLᵀ) so that the index's
// L2 over z is the paper's quadratic form: checked against BaselineDistance
// on random and on real (shapes-dev) histograms.
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "services/extractor/descriptor/baselines/baseline.h"
#include "services/extractor/descriptor/baselines/shape_histograms.h"
#include "services/extractor/descriptor/mesh/reader.h"
#include "tests/testing/shared_data.h"

namespace radish {
namespace {

constexpr const char* kHistogramBaselines[] = {"shell", "sector", "spider"};

HistogramLayout LayoutOf(const std::string& name) {
  if (name == "shell") return kShellLayout;
  if (name == "sector") return kSectorLayout;
  return kSpiderLayout;
}

template <typename T>
double L2(const std::vector<T>& a, const std::vector<T>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const double d = double{a[i]} - double{b[i]};
    s += d * d;
  }
  return std::sqrt(s);
}

// A random histogram summing to 1, optionally concentrated on a few bins
// (as real ones are) so that pairs range from near to far.
std::vector<float> RandomHistogram(std::mt19937_64& rng, int n, bool peaked) {
  std::exponential_distribution<double> e(1);
  std::vector<double> v(static_cast<size_t>(n));
  for (double& x : v) x = e(rng);
  if (peaked) {
    for (double& x : v) x = x * x * x * x;
  }
  double sum = 0;
  for (double x : v) sum += x;
  std::vector<float> out(v.size());
  for (size_t i = 0; i < v.size(); ++i) out[i] = static_cast<float>(v[i] / sum);
  return out;
}

TEST(QuadraticFormEmbedding, EveryLayoutFactorsByCholesky) {
  for (const char* name : kHistogramBaselines) {
    EXPECT_TRUE(QuadraticFormDistance(LayoutOf(name)).cholesky()) << name;
  }
}

TEST(QuadraticFormEmbedding, L2OfEmbeddingsIsTheQuadraticFormOnRandomData) {
  std::mt19937_64 rng(11);
  for (const char* name : kHistogramBaselines) {
    const QuadraticFormDistance qf(LayoutOf(name));
    const int n = LayoutOf(name).size();
    double worst = 0;
    for (int t = 0; t < 200; ++t) {
      const std::vector<float> x = RandomHistogram(rng, n, t % 2 == 0);
      std::vector<float> y = RandomHistogram(rng, n, t % 3 == 0);
      if (t % 4 == 0) {
        // A near pair: y a small perturbation of x.
        for (int i = 0; i < n; ++i) y[i] = x[i] * (1 + 0.01f * (y[i] - 0.5f));
      }
      const double want = *BaselineDistance(name, x, y);
      ASSERT_GT(want, 0) << name << " " << t;
      const double got = L2(qf.Embed(x), qf.Embed(y));
      worst = std::max(worst, std::abs(got - want) / want);
      EXPECT_NEAR(got, want, 1e-6 * want) << name << " pair " << t;
    }
    // Identical histograms are at distance 0 either way.
    const std::vector<float> x = RandomHistogram(rng, n, false);
    EXPECT_EQ(L2(qf.Embed(x), qf.Embed(x)), 0);
    RecordProperty(std::string(name) + "_worst_relative",
                   std::to_string(worst));
  }
}

TEST(QuadraticFormEmbedding, L2OfRecordsIsTheQuadraticFormOnRealMeshes) {
  RADISH_REQUIRE_SHARED_DATA(dir);
  const std::vector<std::string> models = testing::ShapesDevModels(dir);
  ASSERT_GE(models.size(), 60u);
  for (const char* name : kHistogramBaselines) {
    const QuadraticFormDistance qf(LayoutOf(name));
    std::vector<std::vector<float>> features, records;
    // Six models spread over the classes (models.txt lists them by class).
    for (size_t m = 0; m < 60; m += 10) {
      absl::StatusOr<Mesh> mesh =
          ReadMeshFile(dir + "/meshes/" + models[m] + ".obj");
      ASSERT_TRUE(mesh.ok()) << mesh.status();
      absl::StatusOr<std::vector<float>> f =
          DescribeBaseline(name, *std::move(mesh), {.align = Alignment::kCpca});
      ASSERT_TRUE(f.ok()) << f.status();
      absl::StatusOr<std::vector<float>> r = BaselineRecordVector(name, *f);
      ASSERT_TRUE(r.ok()) << r.status();
      features.push_back(*f);
      records.push_back(*r);
    }
    for (size_t i = 0; i < features.size(); ++i) {
      for (size_t j = i + 1; j < features.size(); ++j) {
        const double want = *BaselineDistance(name, features[i], features[j]);
        ASSERT_GT(want, 0) << name;
        // In double, the factor is exact to rounding.
        EXPECT_NEAR(L2(qf.Embed(features[i]), qf.Embed(features[j])), want,
                    1e-6 * want)
            << name << " " << i << "," << j;
        // As stored (float), what the index compares.
        EXPECT_NEAR(L2(records[i], records[j]), want, 1e-5 * want)
            << name << " " << i << "," << j;
      }
    }
  }
}

TEST(QuadraticFormEmbedding, RecordsDeclareTheirMetric) {
  EXPECT_EQ(FindBaseline("d2")->metric, DescriptorMetric::kMeanL1);
  for (const char* name : kHistogramBaselines) {
    EXPECT_EQ(FindBaseline(name)->metric, DescriptorMetric::kL2) << name;
    EXPECT_EQ(std::string(FindBaseline(name)->version).back(), '2') << name;
  }
  // D2 stores its feature as it is; a wrong size or name is refused.
  const std::vector<float> d2(64, 0.25f);
  absl::StatusOr<std::vector<float>> r = BaselineRecordVector("d2", d2);
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_EQ(*r, d2);
  EXPECT_EQ(BaselineRecordVector("shell", d2).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(BaselineRecordVector("cone", d2).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace radish
