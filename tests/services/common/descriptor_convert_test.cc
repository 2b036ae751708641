// services/common/descriptor_convert: DescriptorParams and Descriptor
// messages <-> the library's types, frames and values included.
#include "services/common/descriptor_convert.h"

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace radish {
namespace {

using ::testing::AllOf;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

DescriptorParams TwoFramesSqrt() {
  DescriptorParams p;
  p.grid = 2;
  p.gray_offset = 0.25;
  p.frames = {Alignment::kNone, Alignment::kCpca};
  p.sqrt_values = true;
  return p;
}

TEST(ParamsProto, RoundTripsFramesAndValues) {
  for (const DescriptorParams& p : {DescriptorParams{}, TwoFramesSqrt()}) {
    v1::DescriptorParams proto;
    ParamsToProto(p, &proto);
    absl::StatusOr<DescriptorParams> back = ParamsFromProto(proto);
    ASSERT_TRUE(back.ok()) << back.status();
    EXPECT_TRUE(*back == p) << ParamsKey(p);
    EXPECT_EQ(ParamsKey(*back), ParamsKey(p));
  }
  v1::DescriptorParams proto;
  ParamsToProto(TwoFramesSqrt(), &proto);
  EXPECT_THAT(proto.frames(),
              ElementsAre(v1::ALIGNMENT_NONE, v1::ALIGNMENT_CPCA));
  EXPECT_EQ(proto.align(), v1::ALIGNMENT_NONE);
  EXPECT_EQ(proto.values(), v1::VALUES_SQRT);
}

TEST(ParamsProto, SingleFrameRecordsHaveNoFramesAndRawValues) {
  DescriptorParams p;
  p.frames = {Alignment::kNone};  // the same as empty
  v1::DescriptorParams proto;
  ParamsToProto(p, &proto);
  EXPECT_EQ(proto.frames_size(), 0);
  EXPECT_EQ(proto.align(), v1::ALIGNMENT_NONE);
  EXPECT_EQ(proto.values(), v1::VALUES_RAW);
}

TEST(ParamsProto, FramesWithoutAlignTakeTheFirstAsAlign) {
  v1::DescriptorParams proto;
  proto.add_frames(v1::ALIGNMENT_CPCA);
  proto.add_frames(v1::ALIGNMENT_NONE);
  absl::StatusOr<DescriptorParams> p = ParamsFromProto(proto);
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->align, Alignment::kCpca);
  EXPECT_EQ(p->frame_count(), 2);
  EXPECT_EQ(ParamsKey(*p),
            "bin=30,grid=3,offset=0,width=256,align=cpca+none,views=13");
  // An explicit align must agree with the first frame.
  proto.set_align(v1::ALIGNMENT_NONE);
  p = ParamsFromProto(proto);
  EXPECT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(p.status().message(), HasSubstr("first frame"));
}

TEST(ParamsProto, AlignWithoutFramesOverridesDefaultFrames) {
  const DescriptorParams defaults = TwoFramesSqrt();
  v1::DescriptorParams proto;
  absl::StatusOr<DescriptorParams> p = ParamsFromProto(proto, defaults);
  ASSERT_TRUE(p.ok());
  EXPECT_TRUE(*p == defaults);
  proto.set_align(v1::ALIGNMENT_PCA);
  p = ParamsFromProto(proto, defaults);
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->frame_count(), 1);
  EXPECT_EQ(p->align, Alignment::kPca);
  EXPECT_TRUE(p->sqrt_values);  // values left unset keep the default
  proto.set_values(v1::VALUES_RAW);
  p = ParamsFromProto(proto, defaults);
  ASSERT_TRUE(p.ok());
  EXPECT_FALSE(p->sqrt_values);
}

// Presence, not zero, tells "the server's default" from a value: against
// defaults with a cube map, harmonics and poses, a request that sets them to
// 0 / 1 gets spec's bins, no harmonics and no poses; one that leaves them
// unset gets the defaults'.
TEST(ParamsProto, AFieldSetToZeroIsZeroAndAnUnsetOneTheDefault) {
  DescriptorParams defaults;
  defaults.views = 26;
  defaults.cube_cells = 3;
  defaults.harmonic_shells = 16;
  defaults.harmonic_scale = 4;
  defaults.pose_group = 48;
  defaults.grid = 2;
  v1::DescriptorParams proto;
  absl::StatusOr<DescriptorParams> p = ParamsFromProto(proto, defaults);
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_TRUE(*p == defaults);
  proto.set_cube_cells(0);
  proto.set_harmonic_shells(0);
  proto.set_pose_group(1);
  proto.set_views(13);
  p = ParamsFromProto(proto, defaults);
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->cube_cells, 0);
  EXPECT_EQ(p->harmonic_shells, 0);
  EXPECT_EQ(p->pose_group, 1);
  EXPECT_EQ(p->grid, 2);  // still unset: the default
  // A grid set to 0 is that value, and refused, not read as "default".
  proto.set_grid(0);
  p = ParamsFromProto(proto, defaults);
  EXPECT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(p.status().message(), HasSubstr("grid"));
  // What ParamsToProto writes reads back the same against any defaults.
  v1::DescriptorParams spec;
  ParamsToProto(DescriptorParams{}, &spec);
  p = ParamsFromProto(spec, defaults);
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_TRUE(*p == DescriptorParams{});
}

TEST(ParamsProto, BadFramesAndValuesAreNamed) {
  struct Case {
    const char* name;
    std::vector<int> frames;
    int values;
    std::vector<const char*> message;
  };
  const Case cases[] = {
      {"duplicate", {1, 1}, 0, {"frames", "twice"}},
      {"four", {1, 2, 3, 1}, 0, {"frames", "at most 3"}},
      {"unknown", {1, 42}, 0, {"frames[1] is 42"}},
      {"unspecified", {0, 3}, 0, {"frames[0] is 0"}},
      {"values", {}, 7, {"values is 7", "VALUES_SQRT"}},
  };
  for (const Case& c : cases) {
    v1::DescriptorParams proto;
    for (int f : c.frames) proto.add_frames(static_cast<v1::Alignment>(f));
    proto.set_values(static_cast<v1::Values>(c.values));
    absl::StatusOr<DescriptorParams> p = ParamsFromProto(proto);
    EXPECT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument) << c.name;
    for (const char* part : c.message) {
      EXPECT_THAT(p.status().message(), HasSubstr(part)) << c.name;
    }
  }
}

TEST(DescriptorProto, RoundTripsATwoFrameRecordExactly) {
  Descriptor d;
  d.params = TwoFramesSqrt();
  for (int i = 0; i < d.params.global_size(); ++i) d.global.push_back(i * 0.5f);
  for (int i = 0; i < d.params.local_size(); ++i) d.local.push_back(1.0f / i);
  d.facts.triangles = 12;
  v1::Descriptor proto;
  DescriptorToProto(d, &proto);
  EXPECT_EQ(proto.global_size(), 144);
  EXPECT_EQ(proto.local_size(), 936);
  absl::StatusOr<Descriptor> back = DescriptorFromProto(proto);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_TRUE(back->params == d.params);
  EXPECT_EQ(back->global, d.global);
  EXPECT_EQ(back->local, d.local);
  EXPECT_EQ(back->facts.triangles, 12u);
}

TEST(DescriptorProto, LengthsMustMatchEveryFrame) {
  Descriptor d;
  d.params = TwoFramesSqrt();
  d.global.assign(72, 0.5f);  // one frame's worth
  d.local.assign(936, 0.5f);
  v1::Descriptor proto;
  DescriptorToProto(d, &proto);
  absl::StatusOr<Descriptor> back = DescriptorFromProto(proto);
  EXPECT_EQ(back.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(back.status().message(),
              AllOf(HasSubstr("72 global"), HasSubstr("need 144")));
}

// The metric travels with a keyed record: L2 both ways, mean L1 unset; L2 on
// the hybrid and unknown values are refused.
TEST(DescriptorProto, MetricRoundTripsAndBadOnesAreRefused) {
  Descriptor d;
  d.version = "radish-spider/2";
  d.params_key = "shells=6,sectors=20,samples=2^20,qf-sigma=10,align=cpca";
  d.global = {0.5f, -0.25f};
  d.metric = DescriptorMetric::kL2;
  v1::Descriptor proto;
  DescriptorToProto(d, &proto);
  EXPECT_EQ(proto.metric(), v1::METRIC_L2);
  absl::StatusOr<Descriptor> back = DescriptorFromProto(proto);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->metric, DescriptorMetric::kL2);
  EXPECT_EQ(back->global, d.global);

  d.metric = DescriptorMetric::kMeanL1;
  proto.Clear();
  DescriptorToProto(d, &proto);
  EXPECT_EQ(proto.metric(), v1::METRIC_UNSPECIFIED);
  proto.set_metric(v1::METRIC_MEAN_L1);
  back = DescriptorFromProto(proto);
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->metric, DescriptorMetric::kMeanL1);

  proto.set_metric(static_cast<v1::Metric>(9));
  back = DescriptorFromProto(proto);
  EXPECT_EQ(back.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(back.status().message(), HasSubstr("metric is 9"));

  v1::Descriptor hybrid;
  DescriptorToProto(Descriptor{}, &hybrid);
  hybrid.mutable_global()->Resize(72, 0.0f);
  hybrid.mutable_local()->Resize(468, 0.0f);
  ASSERT_TRUE(DescriptorFromProto(hybrid).ok());
  hybrid.set_metric(v1::METRIC_L2);
  back = DescriptorFromProto(hybrid);
  EXPECT_EQ(back.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(back.status().message(), HasSubstr("METRIC_L2"));
}

}  // namespace
}  // namespace radish
