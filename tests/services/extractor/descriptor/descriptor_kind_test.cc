// The descriptor-kind registry: every kind by name, unknown names refused,
// and each kind's Describe() equal to the library function it wraps.
#include "services/extractor/descriptor/descriptor_kind.h"

#include <set>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/extractor/descriptor/baselines/baseline.h"
#include "tests/testing/mesh_factory.h"

namespace radish {
namespace {

using ::testing::HasSubstr;

TEST(DescriptorKinds, EveryKindIsFoundByItsNameOnce) {
  std::vector<std::string> names;
  std::set<std::string> versions;
  for (const DescriptorKind* k : DescriptorKinds()) {
    names.emplace_back(k->name());
    versions.emplace(k->version());
    EXPECT_EQ(FindDescriptorKind(k->name()), k) << k->name();
  }
  EXPECT_EQ(names, (std::vector<std::string>{"hybrid", "d2", "shell", "sector",
                                             "spider"}));
  EXPECT_EQ(versions.size(), names.size()) << "versions must differ";
  EXPECT_EQ(FindDescriptorKind(""), FindDescriptorKind("hybrid"));
  EXPECT_EQ(FindDescriptorKind("hybrid")->version(), kDescriptorVersion);
  EXPECT_TRUE(FindDescriptorKind("hybrid")->has_local());
  EXPECT_TRUE(FindDescriptorKind("hybrid")->supports_poses());
  EXPECT_EQ(FindDescriptorKind("d2")->version(), "radish-d2/1");
  EXPECT_EQ(FindDescriptorKind("spider")->version(), "radish-spider/2");
  EXPECT_FALSE(FindDescriptorKind("shell")->has_local());
  EXPECT_FALSE(FindDescriptorKind("shell")->supports_poses());
  EXPECT_EQ(FindDescriptorKind("sector")->reads(), "align");
  EXPECT_EQ(FindDescriptorKind("d2")->reads(), "none");
  EXPECT_EQ(DescriptorKindNames(), "hybrid, d2, shell, sector, spider");
}

TEST(DescriptorKinds, UnknownNamesAreRefusedNamingTheKnownOnes) {
  for (const char* bad : {"D2", "global", "local", "lightfield", " d2"}) {
    EXPECT_EQ(FindDescriptorKind(bad), nullptr) << bad;
    absl::StatusOr<const DescriptorKind*> k = DescriptorKindNamed(bad);
    ASSERT_FALSE(k.ok()) << bad;
    EXPECT_EQ(k.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(k.status().message(),
                HasSubstr("hybrid, d2, shell, sector, spider"));
  }
}

TEST(DescriptorKinds, BaselineKindsEqualDescribeBaselineBitForBit) {
  auto describer = Describer::Create(RendererKind::kCpu);
  ASSERT_TRUE(describer.ok()) << describer.status();
  const Mesh blob = testing::AsymmetricBlob(2);
  for (const BaselineSpec& spec : Baselines()) {
    for (Alignment align : {Alignment::kNone, Alignment::kCpca}) {
      const DescriptorKind* kind = FindDescriptorKind(spec.name);
      ASSERT_NE(kind, nullptr) << spec.name;
      DescriptorParams params;
      params.align = align;
      params.grid = 2;  // a hybrid parameter: ignored
      absl::StatusOr<Descriptor> d =
          kind->Describe(**describer, blob, params, nullptr);
      ASSERT_TRUE(d.ok()) << spec.name << ": " << d.status();
      BaselineOptions options;
      options.align = align;
      absl::StatusOr<std::vector<float>> want =
          DescribeBaseline(spec.name, blob, options);
      ASSERT_TRUE(want.ok()) << want.status();
      // The stored vector: D2's feature, a histogram's z = Lᵀx; bit for bit.
      absl::StatusOr<std::vector<float>> stored =
          BaselineRecordVector(spec.name, *want);
      ASSERT_TRUE(stored.ok()) << stored.status();
      EXPECT_EQ(d->global, *stored) << spec.name;
      EXPECT_EQ(d->metric, spec.metric) << spec.name;
      EXPECT_EQ(d->metric == DescriptorMetric::kL2, spec.name != "d2")
          << spec.name;
      EXPECT_TRUE(d->local.empty()) << spec.name;
      EXPECT_EQ(d->version, spec.version);
      const Alignment used = spec.pose_dependent ? align : Alignment::kNone;
      EXPECT_EQ(d->params.align, used) << spec.name;
      EXPECT_EQ(d->params_key, BaselineParamsKey(spec, used));
      EXPECT_EQ(d->params_key.find("align=") != std::string::npos,
                spec.pose_dependent)
          << d->params_key;
      // The facts describe the mesh as given, as the hybrid's do.
      EXPECT_EQ(d->facts.triangles, blob.triangles.size());
      EXPECT_GT(d->facts.total_area, 0);
      EXPECT_GT(d->facts.bounding_ball.radius, 0);
    }
  }
}

TEST(DescriptorKinds, TheHybridKindIsDescriberDescribe) {
  auto describer = Describer::Create(RendererKind::kCpu);
  ASSERT_TRUE(describer.ok()) << describer.status();
  const Mesh blob = testing::AsymmetricBlob(1);
  DescriptorParams params;
  params.grid = 2;
  absl::StatusOr<Descriptor> d = FindDescriptorKind("hybrid")->Describe(
      **describer, blob, params, nullptr);
  absl::StatusOr<Descriptor> want = (*describer)->Describe(blob, params);
  ASSERT_TRUE(d.ok() && want.ok());
  EXPECT_EQ(d->global, want->global);
  EXPECT_EQ(d->local, want->local);
  EXPECT_EQ(d->version, kDescriptorVersion);
  EXPECT_TRUE(d->params_key.empty());
  EXPECT_EQ(d->params, params);
}

TEST(DescriptorKinds, EveryKindRefusesABadMesh) {
  auto describer = Describer::Create(RendererKind::kCpu);
  ASSERT_TRUE(describer.ok()) << describer.status();
  Mesh empty;
  Mesh flat;  // every triangle degenerate
  flat.vertices = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  flat.triangles = {{0, 1, 2}};
  for (const DescriptorKind* k : DescriptorKinds()) {
    std::vector<Mesh> bad_meshes = {empty};
    // Sampling needs area; the hybrid renders a flat mesh as it is.
    if (!k->has_local()) bad_meshes.push_back(flat);
    for (const Mesh& bad : bad_meshes) {
      absl::StatusOr<Descriptor> d =
          k->Describe(**describer, bad, DescriptorParams{}, nullptr);
      ASSERT_FALSE(d.ok()) << k->name();
      EXPECT_EQ(d.status().code(), absl::StatusCode::kInvalidArgument)
          << k->name() << ": " << d.status();
    }
  }
}

}  // namespace
}  // namespace radish
