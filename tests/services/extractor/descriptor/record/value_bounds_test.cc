// HybridValueBounds (value_bounds.h): the bounds hold for what the describer
// produces on real meshes and on shapes that reach them, and have the
// record's layout.
#include "services/extractor/descriptor/record/value_bounds.h"

#include <algorithm>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "services/extractor/descriptor/describe.h"
#include "services/extractor/descriptor/mesh/reader.h"
#include "tests/bench/default_record.h"
#include "tests/testing/mesh_factory.h"
#include "tests/testing/shared_data.h"

namespace radish {
namespace {

std::unique_ptr<Describer> MakeDescriber() {
  auto d = Describer::Create(RendererKind::kCpu);
  EXPECT_TRUE(d.ok()) << d.status();
  return d.ok() ? *std::move(d) : nullptr;
}

DescriptorParams Paper() { return {}; }

// The largest value / bound over each part: G's histogram cells, the
// harmonic energies, L.
struct Ratios {
  double g = 0, harmonics = 0, l = 0;
};

Ratios CheckWithin(const Descriptor& d, const RecordValueBounds& b,
                   const std::string& what) {
  Ratios r;
  EXPECT_EQ(d.global.size(), b.global_max.size()) << what;
  EXPECT_EQ(d.local.size(), b.local_max.size()) << what;
  const size_t cells = d.global.size() - d.params.harmonic_size();
  for (size_t i = 0; i < d.global.size() && i < b.global_max.size(); ++i) {
    EXPECT_GE(d.global[i], 0.0f) << what << " G[" << i << "]";
    EXPECT_LE(d.global[i], b.global_max[i]) << what << " G[" << i << "]";
    double& ratio = i < cells ? r.g : r.harmonics;
    ratio = std::max(ratio, double(d.global[i]) / b.global_max[i]);
  }
  for (size_t i = 0; i < d.local.size() && i < b.local_max.size(); ++i) {
    EXPECT_GE(d.local[i], 0.0f) << what << " L[" << i << "]";
    EXPECT_LE(d.local[i], b.local_max[i]) << what << " L[" << i << "]";
    r.l = std::max(r.l, double(d.local[i]) / b.local_max[i]);
  }
  return r;
}

TEST(HybridValueBounds, HaveTheRecordsLayout) {
  for (const DescriptorParams& p : {Paper(), bench::DefaultRecordParams()}) {
    auto b = HybridValueBounds(p);
    ASSERT_TRUE(b.ok()) << b.status();
    EXPECT_EQ(b->global_max.size(), size_t(p.global_size()));
    EXPECT_EQ(b->local_max.size(), size_t(p.local_size()));
  }
  auto paper = HybridValueBounds(Paper());
  ASSERT_TRUE(paper.ok());
  // G: distances in the unit ball; L: |A_00| <= 1, |A_10,m| <= 11.
  EXPECT_FLOAT_EQ(paper->global_max.front(), 1 + kValueBoundSlack);
  EXPECT_FLOAT_EQ(paper->local_max.front(), 1 + kValueBoundSlack);
  EXPECT_FLOAT_EQ(paper->local_max[35], 11 * (1 + kValueBoundSlack));
  DescriptorParams bad;
  bad.views = 5;
  EXPECT_FALSE(HybridValueBounds(bad).ok());
}

// A sphere's centroids all lie near distance 1 and its gray images fill the
// disc: the G bound is nearly reached, so it is no looser than it says.
TEST(HybridValueBounds, HoldOnShapesThatReachThem) {
  auto describer = MakeDescriber();
  ASSERT_NE(describer, nullptr);
  for (const DescriptorParams& p : {Paper(), bench::DefaultRecordParams()}) {
    auto bounds = HybridValueBounds(p);
    ASSERT_TRUE(bounds.ok());
    auto sphere = describer->Describe(testing::Icosphere(4), p);
    ASSERT_TRUE(sphere.ok()) << sphere.status();
    const Ratios r = CheckWithin(*sphere, *bounds, "sphere");
    EXPECT_GT(r.g, 0.9);
    auto box = describer->Describe(testing::Box({1, 0.5, 0.2}), p);
    ASSERT_TRUE(box.ok()) << box.status();
    CheckWithin(*box, *bounds, "box");
  }
}

TEST(HybridValueBounds, HoldOnTheDevSet) {
  RADISH_REQUIRE_SHARED_DATA(dir);
  auto describer = MakeDescriber();
  ASSERT_NE(describer, nullptr);
  const std::vector<std::string> models = testing::ShapesDevModels(dir);
  for (const DescriptorParams& p : {Paper(), bench::DefaultRecordParams()}) {
    auto bounds = HybridValueBounds(p);
    ASSERT_TRUE(bounds.ok());
    Ratios most;
    // Every 10th model keeps the test short.
    for (size_t i = 0; i < models.size(); i += 10) {
      auto mesh = ReadMeshFile(dir + "/meshes/" + models[i] + ".obj");
      ASSERT_TRUE(mesh.ok()) << mesh.status();
      auto d = describer->Describe(*std::move(mesh), p);
      ASSERT_TRUE(d.ok()) << d.status();
      const Ratios r = CheckWithin(*d, *bounds, models[i]);
      most.g = std::max(most.g, r.g);
      most.harmonics = std::max(most.harmonics, r.harmonics);
      most.l = std::max(most.l, r.l);
    }
    // Real models come close to G's bound.
    EXPECT_GT(most.g, 0.8);
    EXPECT_GT(most.l, 0.0);
  }
}

}  // namespace
}  // namespace radish
