// The index's profile: its encoding, how an index gets one (SetProfile or
// its first records), that it then takes only the records it describes, and
// that it survives reopening, including an index filled before profiles.
#include "index/index_profile.h"

#include <unistd.h>

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "index/error_reason.h"
#include "index/index.h"
#include "index/storage/memory_store.h"
#include "tests/index/test_descriptors.h"

namespace radish::index {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using testing::DescriptorGenerator;
using ::testing::HasSubstr;

IndexProfile Named(const std::string& name, double w = 0.6, int k = 20) {
  return {.name = name,
          .version = testing::kVersion,
          .params = testing::kParams,
          .weight_local = w,
          .context_k = k};
}

// What the index service supplies: a named profile for the test records,
// "custom" for any other identity.
std::optional<IndexProfile> ProfileOfRecords(const DescriptorIdentity& id) {
  if (id.version == testing::kVersion && id.params == testing::kParams) {
    return Named("test");
  }
  return IndexProfile{
      .name = "custom", .version = id.version, .params = id.params};
}

IndexOptions Options(bool with_profiles = true) {
  IndexOptions o;
  o.backend.background_rebuild = false;
  if (with_profiles) o.profile_of_records = ProfileOfRecords;
  return o;
}

std::string FreshDir(const std::string& name) {
  const std::string dir = (fs::temp_directory_path() /
                           absl::StrCat("radish-profile-", name, "-", getpid()))
                              .string();
  fs::remove_all(dir);
  return dir;
}

TEST(IndexProfileText, RoundTripsExactly) {
  const IndexProfile p = Named("radish", 0.1 + 0.2, 7);
  absl::StatusOr<IndexProfile> back = DecodeProfile(EncodeProfile(p));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(*back, p);
  EXPECT_EQ(back->weight_local, 0.1 + 0.2);  // bit for bit
}

TEST(IndexProfileText, RefusesWhatEncodeDidNotWrite) {
  for (const char* text :
       {"", "radish", "radish-index-profile/2\na\nb\nc\n0.5\n0",
        "radish-index-profile/1\na\nb\nc\nhalf\n0",
        "radish-index-profile/1\na\nb\nc\n0.5\n0\nextra",
        "radish-index-profile/1\na\nb\nc\n0\n0",  // w outside (0, 1]
        "radish-index-profile/1\n\nb\nc\n0.5\n0"}) {
    absl::StatusOr<IndexProfile> p = DecodeProfile(text);
    EXPECT_EQ(p.status().code(), absl::StatusCode::kDataLoss) << text;
  }
}

TEST(IndexProfileText, ValidationNamesTheField) {
  IndexProfile p = Named("radish");
  p.weight_local = 1.5;
  EXPECT_THAT(ValidateProfile(p).message(), HasSubstr("weight_local"));
  p = Named("radish", 0.5, 1001);
  EXPECT_THAT(ValidateProfile(p).message(), HasSubstr("context_k"));
  p = Named("two\nlines");
  EXPECT_EQ(ValidateProfile(p).code(), absl::StatusCode::kInvalidArgument);
  EXPECT_TRUE(ValidateProfile(Named("radish")).ok());
}

TEST(IndexProfile, TheFirstRecordsGiveAnIndexItsProfile) {
  auto index = Index::Create(NewMemoryStore(), Options());
  ASSERT_TRUE(index.ok()) << index.status();
  EXPECT_FALSE((*index)->Stats().profile.has_value());
  DescriptorGenerator gen(1);
  ASSERT_TRUE((*index)->Upsert(gen.Records(0, 3)).ok());
  const std::optional<IndexProfile> p = (*index)->Stats().profile;
  ASSERT_TRUE(p.has_value());
  EXPECT_EQ(*p, Named("test"));
}

TEST(IndexProfile, ASetProfileTakesOnlyItsRecordsAndChangesNothingElse) {
  auto index = Index::Create(NewMemoryStore(), Options());
  ASSERT_TRUE(index.ok());
  IndexProfile other = Named("radish");
  other.params = "bin=30,grid=2,offset=0.25,width=256,align=cpca,views=26";
  ASSERT_TRUE((*index)->SetProfile(other).ok());
  EXPECT_TRUE((*index)->SetProfile(other).ok());  // the same again: OK
  DescriptorGenerator gen(2);
  absl::Status s = (*index)->Upsert(gen.Records(0, 2));
  EXPECT_EQ(s.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(ErrorReasonOf(s), ErrorReason::kIdentityMismatch);
  EXPECT_THAT(s.message(),
              AllOf(HasSubstr("item 'm0000000'"), HasSubstr(testing::kParams),
                    HasSubstr("profile is radish"), HasSubstr("grid=2")));
  const IndexStats stats = (*index)->Stats();
  EXPECT_EQ(stats.count, 0u);
  EXPECT_FALSE(stats.identity.has_value());
  EXPECT_EQ(stats.profile, other);
}

TEST(IndexProfile, AnIndexKeepsItsProfileForLife) {
  auto index = Index::Create(NewMemoryStore(), Options());
  ASSERT_TRUE(index.ok());
  ASSERT_TRUE((*index)->SetProfile(Named("a")).ok());
  absl::Status s = (*index)->SetProfile(Named("a", 0.5, 0));
  EXPECT_EQ(s.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(ErrorReasonOf(s), ErrorReason::kIdentityMismatch);
  EXPECT_THAT(s.message(), AllOf(HasSubstr("context k 20"),
                                 HasSubstr("no contextual ranking")));
  EXPECT_EQ((*index)->Stats().profile, Named("a"));
  EXPECT_EQ((*index)->SetProfile(Named("")).code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(IndexProfile, AProfileForOtherRecordsThanTheStoredOnesIsRefused) {
  // Filled without profiles: no profile, records of the test identity.
  auto index = Index::Create(NewMemoryStore(), Options(false));
  ASSERT_TRUE(index.ok());
  DescriptorGenerator gen(3);
  ASSERT_TRUE((*index)->Upsert(gen.Records(0, 2)).ok());
  EXPECT_FALSE((*index)->Stats().profile.has_value());
  IndexProfile other = Named("b");
  other.params = "bin=30,grid=4,offset=0,width=256,align=none,views=13";
  absl::Status s = (*index)->SetProfile(other);
  EXPECT_EQ(s.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(s.message(), AllOf(HasSubstr("holds"), HasSubstr("grid=3")));
  EXPECT_FALSE((*index)->Stats().profile.has_value());
  // One that takes them is accepted.
  ASSERT_TRUE((*index)->SetProfile(Named("b")).ok());
  EXPECT_EQ((*index)->Stats().profile, Named("b"));
  ASSERT_TRUE((*index)->Upsert(gen.Records(2, 2)).ok());
}

TEST(IndexProfile, SurvivesReopeningSetOrTakenFromTheFirstRecords) {
  const std::string set_dir = FreshDir("set");
  const std::string taken_dir = FreshDir("taken");
  DescriptorGenerator gen(4);
  {
    auto set = Index::Open(set_dir, Options());
    ASSERT_TRUE(set.ok()) << set.status();
    ASSERT_TRUE((*set)->SetProfile(Named("set", 0.7, 5)).ok());
    auto taken = Index::Open(taken_dir, Options());
    ASSERT_TRUE(taken.ok()) << taken.status();
    ASSERT_TRUE((*taken)->Upsert(gen.Records(0, 3)).ok());
  }
  // Reopened without a profile_of_records: what was stored is read back.
  auto set = Index::Open(set_dir, Options(false));
  ASSERT_TRUE(set.ok()) << set.status();
  EXPECT_EQ((*set)->Stats().profile, Named("set", 0.7, 5));
  EXPECT_EQ((*set)->Stats().count, 0u);
  auto taken = Index::Open(taken_dir, Options(false));
  ASSERT_TRUE(taken.ok()) << taken.status();
  EXPECT_EQ((*taken)->Stats().profile, Named("test"));
  // And survives a compaction (the snapshot keeps the meta entries).
  ASSERT_TRUE((*taken)->Compact().ok());
  taken->reset();
  taken = Index::Open(taken_dir, Options(false));
  ASSERT_TRUE(taken.ok()) << taken.status();
  EXPECT_EQ((*taken)->Stats().profile, Named("test"));
  fs::remove_all(set_dir);
  fs::remove_all(taken_dir);
}

TEST(IndexProfile, AnIndexFilledBeforeProfilesGetsOneAndWritesItNextWrite) {
  const std::string dir = FreshDir("legacy");
  DescriptorGenerator gen(5);
  {
    auto old = Index::Open(dir, Options(false));
    ASSERT_TRUE(old.ok()) << old.status();
    ASSERT_TRUE((*old)->Upsert(gen.Records(0, 3)).ok());
    EXPECT_FALSE((*old)->Stats().profile.has_value());
  }
  {
    auto index = Index::Open(dir, Options());
    ASSERT_TRUE(index.ok()) << index.status();
    EXPECT_EQ((*index)->Stats().profile, Named("test"));
    ASSERT_TRUE((*index)->Delete({testing::IdOf(0)}).ok());
  }
  auto index = Index::Open(dir, Options(false));
  ASSERT_TRUE(index.ok()) << index.status();
  EXPECT_EQ((*index)->Stats().profile, Named("test"));
  EXPECT_EQ((*index)->Stats().count, 2u);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace radish::index
