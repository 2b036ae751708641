// The named profiles: valid parameters, the documented values, lookup by
// name and by the identity an index is locked to.
#include "services/extractor/descriptor/record/profile.h"

#include <set>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace radish {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

TEST(Profiles, EveryNamedProfileIsValidAndDistinct) {
  std::set<std::string> names, keys;
  for (const Profile& p : NamedProfiles()) {
    EXPECT_TRUE(ValidateParams(p.params).ok()) << p.name;
    EXPECT_GT(p.ranking.weight_local, 0) << p.name;
    EXPECT_LE(p.ranking.weight_local, 1) << p.name;
    EXPECT_GE(p.ranking.context_k, 0) << p.name;
    names.insert(p.name);
    keys.insert(ParamsKey(p.params));
  }
  EXPECT_EQ(names.size(), NamedProfiles().size());
  // Two profiles with one key could not be told apart from an index.
  EXPECT_EQ(keys.size(), NamedProfiles().size());
  EXPECT_EQ(NamedProfiles().front().name, kDefaultProfile);
}

TEST(Profiles, TheDefaultIsTheMeasuredConfiguration) {
  absl::StatusOr<Profile> p = ProfileNamed("radish");
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->params.align, Alignment::kCpca);
  EXPECT_EQ(p->params.frame_count(), 1);
  EXPECT_TRUE(p->params.sqrt_values);
  EXPECT_EQ(p->params.grid, 2);
  EXPECT_EQ(p->params.gray_offset, 0.25);
  EXPECT_EQ(p->params.views, 26);
  EXPECT_EQ(p->params.cube_cells, 3);
  EXPECT_EQ(p->params.harmonic_size(), 256);
  EXPECT_EQ(p->params.pose_group, 48);
  EXPECT_EQ(p->ranking.weight_local, 0.6);
  EXPECT_EQ(p->ranking.context_k, 20);
}

TEST(Profiles, PaperIsSpecsDefaultsWithPlainRanking) {
  absl::StatusOr<Profile> p = ProfileNamed("paper");
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_TRUE(p->params == DescriptorParams{});
  EXPECT_EQ(ParamsKey(p->params),
            "bin=30,grid=3,offset=0,width=256,align=none,views=13");
  EXPECT_TRUE(p->ranking == Ranking{});
}

TEST(Profiles, AnUnknownNameListsTheKnownOnes) {
  absl::StatusOr<Profile> p = ProfileNamed("fast");
  EXPECT_EQ(p.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(
      p.status().message(),
      AllOf(HasSubstr("'fast'"), HasSubstr("radish"), HasSubstr("paper")));
  EXPECT_FALSE(ProfileNamed("").ok());
  EXPECT_FALSE(ProfileNamed("Radish").ok());  // names are exact
}

TEST(Profiles, DescriptorKindsComeFromTheVersion) {
  EXPECT_EQ(DescriptorKindOfVersion(kDescriptorVersion), "hybrid");
  EXPECT_EQ(DescriptorKindOfVersion("radish-d2/1"), "d2");
  EXPECT_EQ(DescriptorKindOfVersion("radish-spider/2"), "spider");
  EXPECT_EQ(DescriptorKindOfVersion("other-d2/1"), "");
  EXPECT_EQ(DescriptorKindOfVersion("radish-d2"), "");
}

TEST(Profiles, RecordsFindTheirProfileByIdentity) {
  for (const Profile& p : NamedProfiles()) {
    std::optional<Profile> found =
        ProfileOfRecords(kDescriptorVersion, ParamsKey(p.params));
    ASSERT_TRUE(found.has_value()) << p.name;
    EXPECT_EQ(found->name, p.name);
  }
  DescriptorParams other;
  other.grid = 4;
  EXPECT_FALSE(ProfileOfRecords(kDescriptorVersion, ParamsKey(other)));
  // A baseline's records are no hybrid profile's, whatever their key.
  EXPECT_FALSE(ProfileOfRecords("radish-d2/1",
                                ParamsKey(ProfileNamed("paper")->params)));
}

}  // namespace
}  // namespace radish
